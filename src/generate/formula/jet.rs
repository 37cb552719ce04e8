//! Jets: a value with its gradient and Hessian, carried through every operation by the
//! chain rule, so a formula's curvature comes from exact derivatives.

/// A value with its gradient in `N` variables and its Hessian in the first `M` of them:
/// `Jet<N>` carries all second derivatives, `Jet<N, 0>` none (what Newton's method needs,
/// at a fraction of the cost). The value and gradient of both are computed by the same
/// operations, so they agree bit for bit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Jet<const N: usize, const M: usize = N> {
    /// The value.
    pub v: f64,
    /// The first derivatives.
    pub d: [f64; N],
    /// The second derivatives (symmetric).
    pub h: [[f64; M]; M],
}

impl<const N: usize, const M: usize> Jet<N, M> {
    /// A constant.
    #[inline(always)]
    pub fn constant(v: f64) -> Self {
        Jet {
            v,
            d: [0.0; N],
            h: [[0.0; M]; M],
        }
    }

    /// Variable `i` at `value`.
    #[inline(always)]
    pub fn variable(i: usize, value: f64) -> Self {
        // Each entry chosen, not one written at a varying index after the others (which
        // keeps the whole from being read back while the write is in flight).
        Jet {
            v: value,
            d: std::array::from_fn(|k| if k == i { 1.0 } else { 0.0 }),
            h: [[0.0; M]; M],
        }
    }

    /// `f(self)` for a function with value `f0`, first derivative `f1` and second `f2` at
    /// `self.v`: `d = f1 d`, `h = f2 d dᵀ + f1 h`.
    #[inline(always)]
    pub(super) fn chain(self, f0: f64, f1: f64, f2: f64) -> Self {
        let mut out = Self::constant(f0);
        for i in 0..N {
            out.d[i] = f1 * self.d[i];
        }
        for i in 0..M {
            for k in 0..M {
                out.h[i][k] = f2 * self.d[i] * self.d[k] + f1 * self.h[i][k];
            }
        }
        out
    }

    #[inline(always)]
    pub(super) fn add(self, o: Self) -> Self {
        let mut out = self;
        out.v += o.v;
        for i in 0..N {
            out.d[i] += o.d[i];
        }
        for i in 0..M {
            for k in 0..M {
                out.h[i][k] += o.h[i][k];
            }
        }
        out
    }

    #[inline(always)]
    pub(super) fn scale(self, s: f64) -> Self {
        self.chain(self.v * s, s, 0.0)
    }

    #[inline(always)]
    pub(super) fn mul(self, o: Self) -> Self {
        let mut out = Self::constant(self.v * o.v);
        for i in 0..N {
            out.d[i] = self.v * o.d[i] + o.v * self.d[i];
        }
        for i in 0..M {
            for k in 0..M {
                out.h[i][k] = self.v * o.h[i][k]
                    + o.v * self.h[i][k]
                    + self.d[i] * o.d[k]
                    + o.d[i] * self.d[k];
            }
        }
        out
    }

    pub(super) fn is_constant(&self) -> bool {
        self.d.iter().all(|&x| x == 0.0) && self.h.iter().flatten().all(|&x| x == 0.0)
    }

    #[inline(always)]
    pub(super) fn recip(self) -> Self {
        let r = 1.0 / self.v;
        self.chain(r, -r * r, 2.0 * r * r * r)
    }

    pub(super) fn powf(self, e: Self) -> Self {
        if e.is_constant() {
            let c = e.v;
            if let Some(n) = integer_exponent(c) {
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

    pub(super) fn unary(self, f: Function) -> Self {
        let x = self.v;
        // The value as the value-only evaluation takes it; the derivatives reuse it where
        // they are it (each function evaluated once). A sine and a cosine of one argument
        // are one `sin_cos`, whose results are the bits `sin` and `cos` give.
        let (v, (f1, f2)) = match f {
            Function::Sin => {
                let (s, c) = x.sin_cos();
                (s, (c, -s))
            }
            Function::Cos => {
                let (s, c) = x.sin_cos();
                (c, (-s, -c))
            }
            _ => {
                let v = f.value(x);
                (v, derivatives(f, x, v))
            }
        };
        self.chain(v, f1, f2)
    }

    /// The sine and the cosine, from one `sin_cos` of the value: each the jet
    /// [`Jet::unary`] gives.
    #[inline(always)]
    pub(super) fn sin_cos(self) -> (Self, Self) {
        let (s, c) = self.v.sin_cos();
        (self.chain(s, c, -s), self.chain(c, -s, -c))
    }

    /// True when the value and every derivative are finite.
    pub fn is_finite(&self) -> bool {
        self.v.is_finite()
            && self.d.iter().all(|x| x.is_finite())
            && self.h.iter().flatten().all(|x| x.is_finite())
    }
}

/// The first and second derivatives of `f` (not a sine or cosine) at `x`, where its value
/// is `v`.
fn derivatives(f: Function, x: f64, v: f64) -> (f64, f64) {
    match f {
        Function::Sin | Function::Cos => unreachable!("taken with their values"),
        Function::Tan => {
            let s = 1.0 + v * v;
            (s, 2.0 * v * s)
        }
        Function::Asin => {
            let q = 1.0 - x * x;
            (1.0 / q.sqrt(), x / (q * q.sqrt()))
        }
        Function::Acos => {
            let q = 1.0 - x * x;
            (-1.0 / q.sqrt(), -x / (q * q.sqrt()))
        }
        Function::Atan => {
            let q = 1.0 + x * x;
            (1.0 / q, -2.0 * x / (q * q))
        }
        Function::Sinh => (x.cosh(), v),
        Function::Cosh => (x.sinh(), v),
        Function::Tanh => {
            let s = 1.0 - v * v;
            (s, -2.0 * v * s)
        }
        Function::Exp => (v, v),
        Function::Ln => (1.0 / x, -1.0 / (x * x)),
        Function::Sqrt => (0.5 / v, -0.25 / (v * x)),
        Function::Abs => (x.signum(), 0.0),
    }
}

/// A constant exponent taken as an integer power (`powi`), which keeps negative bases
/// (x^3 at x < 0); `None` for any other constant (`powf`). The jets and the folded
/// expressions take constant powers by this one rule.
pub(super) fn integer_exponent(c: f64) -> Option<i32> {
    (c.fract() == 0.0 && c.abs() < 1e9).then_some(c as i32)
}

/// The functions a formula may call.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(super) enum Function {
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
    /// The function's value at `x` (what [`Jet`]'s chain rule takes as its value).
    pub(super) fn value(self, x: f64) -> f64 {
        match self {
            Function::Sin => x.sin(),
            Function::Cos => x.cos(),
            Function::Tan => x.tan(),
            Function::Asin => x.asin(),
            Function::Acos => x.acos(),
            Function::Atan => x.atan(),
            Function::Sinh => x.sinh(),
            Function::Cosh => x.cosh(),
            Function::Tanh => x.tanh(),
            Function::Exp => x.exp(),
            Function::Ln => x.ln(),
            Function::Sqrt => x.sqrt(),
            Function::Abs => x.abs(),
        }
    }

    pub(super) fn named(name: &str) -> Option<Function> {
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
