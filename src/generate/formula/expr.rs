//! A formula's text, read by evalexpr and compiled into a small expression of our own, then
//! into a [`Tape`] that is evaluated over numbers and [`Jet`]s; errors name the character
//! they are at.

use std::fmt;

use evalexpr::{DefaultNumericTypes, Node, Operator, Value};

use super::jet::{integer_exponent, Function, Jet};
use super::lanes::Lanes;
use super::tape::{Number, Tape};

/// The compiled expression.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum Expr {
    Const(f64),
    Var(usize),
    Neg(Box<Expr>),
    Add(Box<Expr>, Box<Expr>),
    Sub(Box<Expr>, Box<Expr>),
    Mul(Box<Expr>, Box<Expr>),
    Div(Box<Expr>, Box<Expr>),
    Pow(Box<Expr>, Box<Expr>),
    /// A power whose exponent is a constant integer (after folding).
    Powi(Box<Expr>, i32),
    /// A power whose exponent is another constant.
    Powf(Box<Expr>, f64),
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
    tape: Tape,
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
        // Bounded, so that neither the parser nor our evaluation (both recursive) can be
        // driven out of stack by a hostile text.
        if text.chars().count() > MAX_LENGTH {
            return Err(error(
                MAX_LENGTH + 1,
                format!("the formula is longer than {MAX_LENGTH} characters"),
            ));
        }
        if let Some(column) = too_deep(text) {
            return Err(error(
                column,
                format!("parentheses nest deeper than {MAX_DEPTH} here"),
            ));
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
            tape: Tape::new(&fold(expr)),
        })
    }

    /// The formula as typed.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// Its value at `at`, without derivatives (the jet's value, by the same operations).
    pub fn eval<const N: usize>(&self, at: [f64; N]) -> f64 {
        self.tape.run(&at, &mut Vec::new())
    }

    /// Its value with first and second derivatives at `at`.
    pub fn jet<const N: usize>(&self, at: [f64; N]) -> Jet<N> {
        self.jet_in(at, &mut Vec::new())
    }

    /// Its value with first derivatives and the second derivatives in the first `M`
    /// variables at `at`, with `scratch` kept between calls (no allocation once it has
    /// grown).
    pub fn jet_in<const N: usize, const M: usize>(
        &self,
        at: [f64; N],
        scratch: &mut Vec<Jet<N, M>>,
    ) -> Jet<N, M> {
        let vars: [Jet<N, M>; N] = std::array::from_fn(|i| Jet::variable(i, at[i]));
        self.tape.run(&vars, scratch)
    }

    /// The formula set up to be evaluated on a lattice row by row along its first
    /// variable, whose values along a row are `xs`.
    pub(super) fn rows(&self, xs: &[f64]) -> Lanes<'_, f64> {
        Lanes::rows(&self.tape, xs)
    }

    /// The formula set up to be evaluated over up to `width` points at a time.
    pub(super) fn lanes<T: Number>(&self, width: usize) -> Lanes<'_, T> {
        Lanes::batch(&self.tape, width)
    }
}

/// The tree with every subtree that holds no variable replaced by its value (computed as
/// the value and the jets compute it, so neither result changes), and powers with a
/// constant exponent marked as such: evaluated millions of times on a lattice, the tree
/// no longer re-derives its constants at every point.
fn fold(e: Expr) -> Expr {
    let constant = |e: &Expr| match e {
        Expr::Const(c) => Some(*c),
        _ => None,
    };
    let folded = match e {
        Expr::Const(_) | Expr::Var(_) => return e,
        Expr::Neg(a) => Expr::Neg(Box::new(fold(*a))),
        Expr::Add(a, b) => Expr::Add(Box::new(fold(*a)), Box::new(fold(*b))),
        Expr::Sub(a, b) => Expr::Sub(Box::new(fold(*a)), Box::new(fold(*b))),
        Expr::Mul(a, b) => Expr::Mul(Box::new(fold(*a)), Box::new(fold(*b))),
        Expr::Div(a, b) => Expr::Div(Box::new(fold(*a)), Box::new(fold(*b))),
        Expr::Pow(a, b) => {
            let (a, b) = (fold(*a), fold(*b));
            // As the jets take a constant power.
            match constant(&b).map(|c| (c, integer_exponent(c))) {
                Some((_, Some(n))) => Expr::Powi(Box::new(a), n),
                Some((c, None)) => Expr::Powf(Box::new(a), c),
                None => Expr::Pow(Box::new(a), Box::new(b)),
            }
        }
        Expr::Powi(a, n) => Expr::Powi(Box::new(fold(*a)), n),
        Expr::Powf(a, c) => Expr::Powf(Box::new(fold(*a)), c),
        Expr::Call(f, a) => Expr::Call(f, Box::new(fold(*a))),
    };
    let has_variable = |e: &Expr| match e {
        Expr::Const(_) => false,
        Expr::Var(_) => true,
        Expr::Neg(a) | Expr::Call(_, a) | Expr::Powi(a, _) | Expr::Powf(a, _) => {
            !matches!(**a, Expr::Const(_))
        }
        Expr::Add(a, b) | Expr::Sub(a, b) | Expr::Mul(a, b) | Expr::Div(a, b) | Expr::Pow(a, b) => {
            !matches!(**a, Expr::Const(_)) || !matches!(**b, Expr::Const(_))
        }
    };
    if has_variable(&folded) {
        folded
    } else {
        Expr::Const(Tape::new(&folded).run::<f64>(&[], &mut Vec::new()))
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

/// The longest formula read, in characters.
pub const MAX_LENGTH: usize = 10_000;
/// The deepest nesting of parentheses read.
pub const MAX_DEPTH: usize = 100;

/// The column (1-based) of the first parenthesis that nests deeper than [`MAX_DEPTH`].
fn too_deep(text: &str) -> Option<usize> {
    let mut depth = 0usize;
    for (i, c) in text.chars().enumerate() {
        match c {
            '(' => {
                depth += 1;
                if depth > MAX_DEPTH {
                    return Some(i + 1);
                }
            }
            ')' => depth = depth.saturating_sub(1),
            _ => {}
        }
    }
    None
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
        // Hostile sizes are refused before anything recursive runs.
        let deep = format!("{}x{}", "(".repeat(100_000), ")".repeat(100_000));
        assert_eq!(col(&deep), MAX_LENGTH + 1);
        let nested = format!("{}x{}", "(".repeat(200), ")".repeat(200));
        assert_eq!(col(&nested), MAX_DEPTH + 1);
        let long_sum = vec!["x"; 4000].join("+");
        assert!(Formula::parse(&long_sum, &["x", "y"]).is_ok());
        let e = Formula::parse("x y", &["x", "y"]).unwrap_err();
        assert!(e.to_string().contains("missing *"), "{e}");
    }
}
