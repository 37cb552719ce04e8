//! Surfaces from formulas typed as text (issue 18), with their exact Gaussian curvature:
//! height fields `z = f(x, y)` and parametric patches `r(u, v)` on a rectangle.
//!
//! The text is parsed by `evalexpr` (operator precedence as in mathematics: `-x^2` is
//! `-(x^2)`), its operator tree compiled into a small expression of our own, and that is
//! evaluated over second-order jets — a value with its gradient and Hessian, carried through
//! every operation by the chain rule — so the curvature comes from exact derivatives, not
//! differences. Names: the variables (`x`, `y` or `u`, `v`), `pi` and `e`; functions `sin`,
//! `cos`, `tan`, `asin`, `acos`, `atan`, `sinh`, `cosh`, `tanh`, `exp`, `ln` (also `log`),
//! `sqrt`, `abs`; `^` for powers (grouping to the left, as evalexpr reads it: write
//! `2^(3^2)` for a tower).

use std::fmt;

use evalexpr::{DefaultNumericTypes, Node, Operator, Value};
use glam::DVec3;

use super::Surface;
use crate::mesh::QuadMesh;

/// A value with its gradient and Hessian in `N` variables.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Jet<const N: usize> {
    /// The value.
    pub v: f64,
    /// The first derivatives.
    pub d: [f64; N],
    /// The second derivatives (symmetric).
    pub h: [[f64; N]; N],
}

impl<const N: usize> Jet<N> {
    /// A constant.
    pub fn constant(v: f64) -> Self {
        Jet {
            v,
            d: [0.0; N],
            h: [[0.0; N]; N],
        }
    }

    /// Variable `i` at `value`.
    pub fn variable(i: usize, value: f64) -> Self {
        let mut j = Self::constant(value);
        j.d[i] = 1.0;
        j
    }

    /// `f(self)` for a function with value `f0`, first derivative `f1` and second `f2` at
    /// `self.v`: `d = f1 d`, `h = f2 d dᵀ + f1 h`.
    fn chain(self, f0: f64, f1: f64, f2: f64) -> Self {
        let mut out = Self::constant(f0);
        for i in 0..N {
            out.d[i] = f1 * self.d[i];
            for k in 0..N {
                out.h[i][k] = f2 * self.d[i] * self.d[k] + f1 * self.h[i][k];
            }
        }
        out
    }

    fn add(self, o: Self) -> Self {
        let mut out = self;
        out.v += o.v;
        for i in 0..N {
            out.d[i] += o.d[i];
            for k in 0..N {
                out.h[i][k] += o.h[i][k];
            }
        }
        out
    }

    fn scale(self, s: f64) -> Self {
        self.chain(self.v * s, s, 0.0)
    }

    fn mul(self, o: Self) -> Self {
        let mut out = Self::constant(self.v * o.v);
        for i in 0..N {
            out.d[i] = self.v * o.d[i] + o.v * self.d[i];
            for k in 0..N {
                out.h[i][k] = self.v * o.h[i][k]
                    + o.v * self.h[i][k]
                    + self.d[i] * o.d[k]
                    + o.d[i] * self.d[k];
            }
        }
        out
    }

    fn is_constant(&self) -> bool {
        self.d.iter().all(|&x| x == 0.0) && self.h.iter().flatten().all(|&x| x == 0.0)
    }

    fn recip(self) -> Self {
        let r = 1.0 / self.v;
        self.chain(r, -r * r, 2.0 * r * r * r)
    }

    fn powf(self, e: Self) -> Self {
        if e.is_constant() {
            let c = e.v;
            // Integer exponents keep negative bases (x^3 at x < 0).
            if c.fract() == 0.0 && c.abs() < 1e9 {
                let n = c as i32;
                let (p0, p1, p2) = (
                    self.v.powi(n),
                    c * self.v.powi(n - 1),
                    c * (c - 1.0) * self.v.powi(n - 2),
                );
                return self.chain(p0, p1, p2);
            }
            return self.chain(
                self.v.powf(c),
                c * self.v.powf(c - 1.0),
                c * (c - 1.0) * self.v.powf(c - 2.0),
            );
        }
        // a^b = exp(b ln a).
        e.mul(self.unary(Function::Ln)).unary(Function::Exp)
    }

    fn unary(self, f: Function) -> Self {
        let x = self.v;
        let (f0, f1, f2) = match f {
            Function::Sin => (x.sin(), x.cos(), -x.sin()),
            Function::Cos => (x.cos(), -x.sin(), -x.cos()),
            Function::Tan => {
                let t = x.tan();
                let s = 1.0 + t * t;
                (t, s, 2.0 * t * s)
            }
            Function::Asin => {
                let q = 1.0 - x * x;
                (x.asin(), 1.0 / q.sqrt(), x / (q * q.sqrt()))
            }
            Function::Acos => {
                let q = 1.0 - x * x;
                (x.acos(), -1.0 / q.sqrt(), -x / (q * q.sqrt()))
            }
            Function::Atan => {
                let q = 1.0 + x * x;
                (x.atan(), 1.0 / q, -2.0 * x / (q * q))
            }
            Function::Sinh => (x.sinh(), x.cosh(), x.sinh()),
            Function::Cosh => (x.cosh(), x.sinh(), x.cosh()),
            Function::Tanh => {
                let t = x.tanh();
                let s = 1.0 - t * t;
                (t, s, -2.0 * t * s)
            }
            Function::Exp => (x.exp(), x.exp(), x.exp()),
            Function::Ln => (x.ln(), 1.0 / x, -1.0 / (x * x)),
            Function::Sqrt => {
                let r = x.sqrt();
                (r, 0.5 / r, -0.25 / (r * x))
            }
            Function::Abs => (x.abs(), x.signum(), 0.0),
        };
        self.chain(f0, f1, f2)
    }

    /// True when the value and every derivative are finite.
    pub fn is_finite(&self) -> bool {
        self.v.is_finite()
            && self.d.iter().all(|x| x.is_finite())
            && self.h.iter().flatten().all(|x| x.is_finite())
    }
}

/// The functions a formula may call.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Function {
    Sin,
    Cos,
    Tan,
    Asin,
    Acos,
    Atan,
    Sinh,
    Cosh,
    Tanh,
    Exp,
    Ln,
    Sqrt,
    Abs,
}

impl Function {
    fn named(name: &str) -> Option<Function> {
        Some(match name {
            "sin" => Function::Sin,
            "cos" => Function::Cos,
            "tan" => Function::Tan,
            "asin" => Function::Asin,
            "acos" => Function::Acos,
            "atan" => Function::Atan,
            "sinh" => Function::Sinh,
            "cosh" => Function::Cosh,
            "tanh" => Function::Tanh,
            "exp" => Function::Exp,
            "ln" | "log" => Function::Ln,
            "sqrt" => Function::Sqrt,
            "abs" => Function::Abs,
            _ => return None,
        })
    }
}

/// The compiled expression.
#[derive(Clone, Debug, PartialEq)]
enum Expr {
    Const(f64),
    Var(usize),
    Neg(Box<Expr>),
    Add(Box<Expr>, Box<Expr>),
    Sub(Box<Expr>, Box<Expr>),
    Mul(Box<Expr>, Box<Expr>),
    Div(Box<Expr>, Box<Expr>),
    Pow(Box<Expr>, Box<Expr>),
    Call(Function, Box<Expr>),
}

/// Why a formula could not be read: where in the text, and what is wrong.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FormulaError {
    /// The formula as typed.
    pub text: String,
    /// The character (1-based) the error is at.
    pub column: usize,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for FormulaError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{:?}, at character {}: {}",
            self.text, self.column, self.message
        )
    }
}

impl std::error::Error for FormulaError {}

/// A formula in named variables, ready to evaluate with its derivatives.
#[derive(Clone, Debug, PartialEq)]
pub struct Formula {
    text: String,
    expr: Expr,
}

impl Formula {
    /// Reads `text` as a formula in the variables `vars` (in that order).
    pub fn parse(text: &str, vars: &[&str]) -> Result<Formula, FormulaError> {
        let error = |column: usize, message: String| FormulaError {
            text: text.to_string(),
            column,
            message,
        };
        if text.trim().is_empty() {
            return Err(error(1, "the formula is empty".into()));
        }
        if let Some(column) = unbalanced_parenthesis(text) {
            return Err(error(column, "this parenthesis is not matched".into()));
        }
        let tree = evalexpr::build_operator_tree::<DefaultNumericTypes>(text).map_err(|e| {
            error(
                first_bad_column(text),
                format!("not a formula ({e}); write products as 2*x, powers as x^2"),
            )
        })?;
        let expr = compile(&tree, vars)
            .map_err(|(name, message)| error(column_of(text, &name).unwrap_or(1), message))?;
        Ok(Formula {
            text: text.to_string(),
            expr,
        })
    }

    /// The formula as typed.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// Its value at `at`.
    pub fn eval<const N: usize>(&self, at: [f64; N]) -> f64 {
        self.jet(at).v
    }

    /// Its value with first and second derivatives at `at`.
    pub fn jet<const N: usize>(&self, at: [f64; N]) -> Jet<N> {
        let vars: [Jet<N>; N] = std::array::from_fn(|i| Jet::variable(i, at[i]));
        eval(&self.expr, &vars)
    }
}

fn eval<const N: usize>(e: &Expr, vars: &[Jet<N>; N]) -> Jet<N> {
    match e {
        Expr::Const(c) => Jet::constant(*c),
        Expr::Var(i) => vars[*i],
        Expr::Neg(a) => eval(a, vars).scale(-1.0),
        Expr::Add(a, b) => eval(a, vars).add(eval(b, vars)),
        Expr::Sub(a, b) => eval(a, vars).add(eval(b, vars).scale(-1.0)),
        Expr::Mul(a, b) => eval(a, vars).mul(eval(b, vars)),
        Expr::Div(a, b) => eval(a, vars).mul(eval(b, vars).recip()),
        Expr::Pow(a, b) => eval(a, vars).powf(eval(b, vars)),
        Expr::Call(f, a) => eval(a, vars).unary(*f),
    }
}

/// The tree as our expression; an error names the offending identifier.
fn compile(n: &Node<DefaultNumericTypes>, vars: &[&str]) -> Result<Expr, (String, String)> {
    let kids = n.children();
    let one = |i: usize| compile(&kids[i], vars).map(Box::new);
    // An operator without its operands is named by its symbol (where the text has it).
    let arity = |k: usize, what: &str| {
        if kids.len() == k {
            Ok(())
        } else {
            let operands = if k == 1 { "an operand" } else { "two operands" };
            Err((what.to_string(), format!("{what} needs {operands}")))
        }
    };
    Ok(match n.operator() {
        Operator::RootNode => {
            arity(1, "an expression")?;
            return compile(&kids[0], vars);
        }
        Operator::Add => {
            arity(2, "+")?;
            Expr::Add(one(0)?, one(1)?)
        }
        Operator::Sub => {
            arity(2, "-")?;
            Expr::Sub(one(0)?, one(1)?)
        }
        Operator::Neg => {
            arity(1, "-")?;
            Expr::Neg(one(0)?)
        }
        Operator::Mul => {
            arity(2, "*")?;
            Expr::Mul(one(0)?, one(1)?)
        }
        Operator::Div => {
            arity(2, "/")?;
            Expr::Div(one(0)?, one(1)?)
        }
        Operator::Exp => {
            arity(2, "^")?;
            Expr::Pow(one(0)?, one(1)?)
        }
        Operator::Const { value } => match value {
            Value::Int(i) => Expr::Const(*i as f64),
            Value::Float(f) => Expr::Const(*f),
            other => {
                return Err((
                    String::new(),
                    format!("{other} is not a number; only numbers are allowed"),
                ))
            }
        },
        Operator::VariableIdentifierRead { identifier } => {
            match vars.iter().position(|v| v == identifier) {
                Some(i) => Expr::Var(i),
                None => match identifier.as_str() {
                    "pi" => Expr::Const(std::f64::consts::PI),
                    "e" => Expr::Const(std::f64::consts::E),
                    _ => {
                        return Err((
                            identifier.clone(),
                            format!(
                                "unknown name {identifier:?}, expected a variable ({}), pi or e",
                                vars.join(", ")
                            ),
                        ))
                    }
                },
            }
        }
        Operator::FunctionIdentifier { identifier } => {
            let Some(f) = Function::named(identifier) else {
                return Err((
                    identifier.clone(),
                    format!(
                        "unknown function {identifier:?}, expected sin, cos, tan, asin, acos, \
                         atan, sinh, cosh, tanh, exp, ln, sqrt or abs (or a missing * after \
                         a variable)"
                    ),
                ));
            };
            arity(1, identifier)?;
            Expr::Call(f, one(0)?)
        }
        other => {
            return Err((
                String::new(),
                format!("{other:?} is not allowed in a formula, only + - * / ^ and functions"),
            ))
        }
    })
}

/// The column (1-based) of the first parenthesis without a partner.
fn unbalanced_parenthesis(text: &str) -> Option<usize> {
    let mut open = Vec::new();
    for (i, c) in text.chars().enumerate() {
        match c {
            '(' => open.push(i + 1),
            ')' if open.pop().is_none() => return Some(i + 1),
            _ => {}
        }
    }
    open.first().copied()
}

/// Where a text stops being the start of a formula: the first character after the longest
/// prefix that still parses (the error is at or just after it).
fn first_bad_column(text: &str) -> usize {
    let ends: Vec<usize> = text.char_indices().map(|(i, c)| i + c.len_utf8()).collect();
    let parses =
        |end: usize| evalexpr::build_operator_tree::<DefaultNumericTypes>(&text[..end]).is_ok();
    let good = ends
        .iter()
        .rposition(|&end| parses(end))
        .map_or(0, |i| i + 1);
    (good + 1).min(text.chars().count())
}

/// The column (1-based) of `name` as a whole word in `text`.
fn column_of(text: &str, name: &str) -> Option<usize> {
    if name.is_empty() {
        return None;
    }
    let is_word = |c: char| c.is_alphanumeric() || c == '_';
    if !name.chars().all(is_word) {
        // An operator's symbol: its first place, after the first character (a sign there
        // is the formula's own).
        let mut seen = text.char_indices().skip(1);
        return seen
            .find(|(i, _)| text[*i..].starts_with(name))
            .map(|(i, _)| text[..i].chars().count() + 1);
    }
    let mut from = 0;
    while let Some(i) = text[from..].find(name) {
        let at = from + i;
        let before = text[..at].chars().next_back();
        let after = text[at + name.len()..].chars().next();
        if !before.is_some_and(is_word) && !after.is_some_and(is_word) {
            return Some(text[..at].chars().count() + 1);
        }
        from = at + name.len();
    }
    None
}

/// Why a surface could not be made from its formulas.
#[derive(Clone, Debug, PartialEq)]
pub enum SurfaceError {
    /// A formula could not be read.
    Formula(FormulaError),
    /// A formula is not finite (or has no finite derivatives) at a sample.
    NotFinite {
        /// The formula.
        text: String,
        /// The sample's parameters.
        at: [f64; 2],
    },
    /// The domain or resolution is not usable.
    Domain(String),
}

impl fmt::Display for SurfaceError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SurfaceError::Formula(e) => e.fmt(f),
            SurfaceError::NotFinite { text, at } => write!(
                f,
                "{text:?} is not finite (or has no finite derivatives) at ({}, {}): choose a \
                 domain where it is defined and smooth",
                at[0], at[1]
            ),
            SurfaceError::Domain(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for SurfaceError {}

impl From<FormulaError> for SurfaceError {
    fn from(e: FormulaError) -> Self {
        SurfaceError::Formula(e)
    }
}

/// The most samples per side of a formula's domain.
pub const MAX_SAMPLES: usize = 4096;

fn check_grid(domain: [f64; 4], samples: usize) -> Result<(), SurfaceError> {
    let [a0, a1, b0, b1] = domain;
    if !(domain.iter().all(|x| x.is_finite()) && a1 > a0 && b1 > b0) {
        return Err(SurfaceError::Domain(format!(
            "domain {a0},{a1},{b0},{b1}: expected finite bounds with each low below its high"
        )));
    }
    if !(3..=MAX_SAMPLES).contains(&samples) {
        return Err(SurfaceError::Domain(format!(
            "resolution {samples}: expected 3 to {MAX_SAMPLES} samples per side"
        )));
    }
    Ok(())
}

/// The height field `z = f(x, y)` sampled `samples × samples` times on `domain` =
/// `[x0, x1, y0, y1]`, with the exact `K = (f_xx f_yy − f_xy²) / (1 + f_x² + f_y²)²`.
pub fn height_field(text: &str, domain: [f64; 4], samples: usize) -> Result<Surface, SurfaceError> {
    check_grid(domain, samples)?;
    let f = Formula::parse(text, &["x", "y"])?;
    let [x0, x1, y0, y1] = domain;
    let m = samples;
    let at = |i: usize, lo: f64, hi: f64| lo + (hi - lo) * i as f64 / (m - 1) as f64;
    let mut positions = Vec::with_capacity(m * m);
    let mut exact = Vec::with_capacity(m * m);
    for j in 0..m {
        for i in 0..m {
            let (x, y) = (at(i, x0, x1), at(j, y0, y1));
            let z = f.jet([x, y]);
            if !z.is_finite() {
                return Err(SurfaceError::NotFinite {
                    text: text.into(),
                    at: [x, y],
                });
            }
            let (fx, fy) = (z.d[0], z.d[1]);
            let w = 1.0 + fx * fx + fy * fy;
            positions.push(DVec3::new(x, y, z.v));
            exact.push((z.h[0][0] * z.h[1][1] - z.h[0][1] * z.h[0][1]) / (w * w));
        }
    }
    Ok(Surface {
        name: format!("z = {text} on [{x0}, {x1}]×[{y0}, {y1}], {m}×{m}"),
        mesh: QuadMesh {
            positions,
            faces: grid_faces(m, m, false, false),
        },
        exact_gaussian: exact,
    })
}

/// Which parameters of a patch wrap around (the far edge joins the near one).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Periodic {
    /// u wraps: the patch closes like a cylinder around u.
    pub u: bool,
    /// v wraps.
    pub v: bool,
}

/// The parametric patch `r(u, v) = (X, Y, Z)` sampled on `domain` = `[u0, u1, v0, v1]`
/// (`samples` per side; a periodic side's last sample is its first, not repeated), with the
/// exact `K = (LN − M²) / (EG − F²)` from the fundamental forms.
pub fn parametric(
    texts: [&str; 3],
    domain: [f64; 4],
    samples: usize,
    periodic: Periodic,
) -> Result<Surface, SurfaceError> {
    check_grid(domain, samples)?;
    let r: Vec<Formula> = texts
        .iter()
        .map(|t| Formula::parse(t, &["u", "v"]))
        .collect::<Result<_, _>>()?;
    let [u0, u1, v0, v1] = domain;
    let m = samples;
    let (nu, nv) = (m, m);
    let step = |lo: f64, hi: f64, wrap: bool| (hi - lo) / if wrap { m } else { m - 1 } as f64;
    let (du, dv) = (step(u0, u1, periodic.u), step(v0, v1, periodic.v));
    let mut positions = Vec::with_capacity(nu * nv);
    let mut exact = Vec::with_capacity(nu * nv);
    for j in 0..nv {
        for i in 0..nu {
            let (u, v) = (u0 + du * i as f64, v0 + dv * j as f64);
            let c: [Jet<2>; 3] = std::array::from_fn(|k| r[k].jet([u, v]));
            if let Some(k) = (0..3).find(|&k| !c[k].is_finite()) {
                return Err(SurfaceError::NotFinite {
                    text: texts[k].into(),
                    at: [u, v],
                });
            }
            let p = DVec3::new(c[0].v, c[1].v, c[2].v);
            let d = |a: usize| DVec3::new(c[0].d[a], c[1].d[a], c[2].d[a]);
            let dd = |a: usize, b: usize| DVec3::new(c[0].h[a][b], c[1].h[a][b], c[2].h[a][b]);
            let (ru, rv) = (d(0), d(1));
            let n = ru.cross(rv);
            let (e, f, g) = (ru.dot(ru), ru.dot(rv), rv.dot(rv));
            // With the unnormalised normal n, L N − M² carries |n|², and EG − F² = |n|².
            let (l, mm, nn) = (dd(0, 0).dot(n), dd(0, 1).dot(n), dd(1, 1).dot(n));
            let det = e * g - f * f;
            positions.push(p);
            exact.push((l * nn - mm * mm) / (det * det));
        }
    }
    Ok(Surface {
        name: format!(
            "r(u, v) = ({}; {}; {}) on [{u0}, {u1}]×[{v0}, {v1}], {nu}×{nv}",
            texts[0], texts[1], texts[2]
        ),
        mesh: QuadMesh {
            positions,
            faces: grid_faces(nu, nv, periodic.u, periodic.v),
        },
        exact_gaussian: exact,
    })
}

/// The quads of an `nu × nv` grid of samples (row-major in u), joining the last column to
/// the first where u wraps and the last row to the first where v wraps.
fn grid_faces(nu: usize, nv: usize, wrap_u: bool, wrap_v: bool) -> Vec<[u32; 4]> {
    let id = |i: usize, j: usize| ((j % nv) * nu + (i % nu)) as u32;
    let (cu, cv) = (
        if wrap_u { nu } else { nu - 1 },
        if wrap_v { nv } else { nv - 1 },
    );
    let mut faces = Vec::with_capacity(cu * cv);
    for j in 0..cv {
        for i in 0..cu {
            faces.push([id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    faces
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jets_carry_exact_derivatives() {
        // f = x^2 y + sin(x) exp(-y^2) at (0.7, -0.3), against hand derivatives.
        let f = Formula::parse("x^2*y + sin(x)*exp(-y^2)", &["x", "y"]).unwrap();
        let (x, y) = (0.7f64, -0.3f64);
        let j = f.jet([x, y]);
        let g = (-y * y).exp();
        assert!((j.v - (x * x * y + x.sin() * g)).abs() < 1e-15);
        assert!((j.d[0] - (2.0 * x * y + x.cos() * g)).abs() < 1e-15);
        assert!((j.d[1] - (x * x - 2.0 * y * x.sin() * g)).abs() < 1e-15);
        assert!((j.h[0][0] - (2.0 * y - x.sin() * g)).abs() < 1e-15);
        assert!((j.h[0][1] - (2.0 * x - 2.0 * y * x.cos() * g)).abs() < 1e-15);
        assert!((j.h[1][1] - x.sin() * g * (4.0 * y * y - 2.0)).abs() < 1e-15);
        assert_eq!(j.h[0][1], j.h[1][0]);
        // Precedence as in mathematics.
        let neg = Formula::parse("-x^2", &["x"]).unwrap();
        assert_eq!(neg.eval([3.0]), -9.0);
        // `^` groups to the left, as evalexpr reads it: 2^3^2 = (2^3)^2 (the help says so).
        assert_eq!(Formula::parse("2^3^2", &["x"]).unwrap().eval([0.0]), 64.0);
        assert!(
            (Formula::parse("pi*e", &["x"]).unwrap().eval([0.0])
                - std::f64::consts::PI * std::f64::consts::E)
                .abs()
                < 1e-15
        );
    }

    #[test]
    fn errors_name_their_place_in_the_text() {
        let col = |t: &str| Formula::parse(t, &["x", "y"]).unwrap_err().column;
        assert_eq!(col("sin(x + 1"), 4);
        assert_eq!(col("x + 1)"), 6);
        assert_eq!(col("x + foo(y)"), 5);
        assert_eq!(col("2*x + z"), 7);
        assert_eq!(col(""), 1);
        let e = Formula::parse("x +* y", &["x", "y"]).unwrap_err();
        assert_eq!(e.column, 4, "{e}");
        let e = Formula::parse("x y", &["x", "y"]).unwrap_err();
        assert!(e.to_string().contains("missing *"), "{e}");
    }

    fn max_error(s: &Surface, exact: impl Fn(DVec3, usize) -> f64) -> f64 {
        s.exact_gaussian
            .iter()
            .enumerate()
            .map(|(i, &k)| (k - exact(s.mesh.positions[i], i)).abs())
            .fold(0.0, f64::max)
    }

    #[test]
    fn parametric_curvature_is_exact_on_the_classical_surfaces() {
        use std::f64::consts::{PI, TAU};
        let n = 24;
        // Sphere of radius 2: K = 1/4 (away from the poles, where the chart degenerates).
        let s = parametric(
            ["2*cos(u)*sin(v)", "2*sin(u)*sin(v)", "2*cos(v)"],
            [0.0, TAU, 0.3, PI - 0.3],
            n,
            Periodic { u: true, v: false },
        )
        .unwrap();
        assert!(max_error(&s, |_, _| 0.25) < 1e-12);
        assert_eq!(s.mesh.faces.len(), n * (n - 1));
        // Torus R = 2, r = 1: K = cos v / (r (R + r cos v)); closed both ways, χ = 0.
        let t = parametric(
            ["(2 + cos(v))*cos(u)", "(2 + cos(v))*sin(u)", "sin(v)"],
            [0.0, TAU, 0.0, TAU],
            n,
            Periodic { u: true, v: true },
        )
        .unwrap();
        let v_of = |i: usize| TAU * (i / n) as f64 / n as f64;
        assert!(max_error(&t, |_, i| v_of(i).cos() / (2.0 + v_of(i).cos())) < 1e-12);
        let topo = crate::topology::Topology::build(&t.mesh).unwrap();
        assert_eq!((topo.euler_characteristic(), topo.is_closed()), (0, true));
        // Catenoid: K = −1 / cosh⁴ v.
        let c = parametric(
            ["cosh(v)*cos(u)", "cosh(v)*sin(u)", "v"],
            [0.0, TAU, -1.0, 1.0],
            n,
            Periodic { u: true, v: false },
        )
        .unwrap();
        assert!(max_error(&c, |p, _| -1.0 / p.z.cosh().powi(4)) < 1e-12);
        // Enneper: K = −4 / (1 + u² + v²)⁴.
        let m = 21;
        let e = parametric(
            ["u - u^3/3 + u*v^2", "v - v^3/3 + v*u^2", "u^2 - v^2"],
            [-1.0, 1.0, -1.0, 1.0],
            m,
            Periodic::default(),
        )
        .unwrap();
        let uv = |i: usize| {
            let at = |k: usize| -1.0 + 2.0 * k as f64 / (m - 1) as f64;
            (at(i % m), at(i / m))
        };
        assert!(
            max_error(&e, |_, i| {
                let (u, v) = uv(i);
                -4.0 / (1.0 + u * u + v * v).powi(4)
            }) < 1e-12
        );
    }

    #[test]
    fn height_field_curvature_is_exact_and_undefined_places_are_refused() {
        // Paraboloid z = (x² + y²)/2: K = 1 / (1 + x² + y²)².
        let s = height_field("(x^2 + y^2)/2", [-1.0, 1.0, -0.5, 2.0], 17).unwrap();
        assert!(max_error(&s, |p, _| 1.0 / (1.0 + p.x * p.x + p.y * p.y).powi(2)) < 1e-12);
        // Monkey saddle z = x³ − 3 x y²: K = −36 (x² + y²) / (1 + 9 (x² + y²)²)².
        let s = height_field("x^3 - 3*x*y^2", [-1.0, 1.0, -1.0, 1.0], 15).unwrap();
        assert!(
            max_error(&s, |p, _| {
                let r2 = p.x * p.x + p.y * p.y;
                -36.0 * r2 / (1.0 + 9.0 * r2 * r2).powi(2)
            }) < 1e-12
        );
        // sqrt of a negative number somewhere: a clear error naming the place.
        let e = height_field("sqrt(x)", [-1.0, 1.0, -1.0, 1.0], 5).unwrap_err();
        assert!(
            matches!(e, SurfaceError::NotFinite { at, .. } if at[0] < 0.0),
            "{e}"
        );
        assert!(height_field("x", [1.0, -1.0, 0.0, 1.0], 5).is_err());
        assert!(height_field("x", [-1.0, 1.0, 0.0, 1.0], 2).is_err());
    }
}
