//! A compiled formula as a straight-line program (a tape): every distinct subexpression
//! once, in an order where each operation follows its operands, and a sine and a cosine of
//! one argument as one `sin_cos`. The tape runs over plain numbers or over jets by one set
//! of rules ([`Number`]), with no recursion and no pointer chasing, at one point here, over
//! lanes of many in `lanes.rs`.

use std::collections::HashMap;

use super::expr::Expr;
use super::jet::{Function, Jet};

/// One operation; operands are earlier entries of the tape.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Op {
    Const(f64),
    Var(usize),
    Neg(u32),
    Add(u32, u32),
    Sub(u32, u32),
    Mul(u32, u32),
    Div(u32, u32),
    Pow(u32, u32),
    Powi(u32, i32),
    Powf(u32, f64),
    Call(Function, u32),
    /// The sine and cosine of operand `arg`, into the slots `sin` and `cos` (this one and
    /// a later one, which is [`Op::Filled`]).
    SinCos {
        arg: u32,
        sin: u32,
        cos: u32,
    },
    /// Filled by an earlier operation.
    Filled,
}

impl Op {
    /// The operation as a key that is equal exactly when the operations are (constants by
    /// their bits), for finding a subexpression written twice.
    fn key(&self) -> (u8, u64, u64, Option<Function>) {
        match *self {
            Op::Const(c) => (0, c.to_bits(), 0, None),
            Op::Var(i) => (1, i as u64, 0, None),
            Op::Neg(a) => (2, a.into(), 0, None),
            Op::Add(a, b) => (3, a.into(), b.into(), None),
            Op::Sub(a, b) => (4, a.into(), b.into(), None),
            Op::Mul(a, b) => (5, a.into(), b.into(), None),
            Op::Div(a, b) => (6, a.into(), b.into(), None),
            Op::Pow(a, b) => (7, a.into(), b.into(), None),
            Op::Powi(a, n) => (8, a.into(), n as u64, None),
            Op::Powf(a, c) => (9, a.into(), c.to_bits(), None),
            Op::Call(f, a) => (10, a.into(), 0, Some(f)),
            Op::SinCos { .. } | Op::Filled => unreachable!("made after the subexpressions"),
        }
    }

    /// The operands.
    fn operands(&self) -> [Option<u32>; 2] {
        match *self {
            Op::Const(_) | Op::Var(_) | Op::Filled => [None, None],
            Op::Neg(a) | Op::Powi(a, _) | Op::Powf(a, _) | Op::Call(_, a) => [Some(a), None],
            Op::SinCos { arg, .. } => [Some(arg), None],
            Op::Add(a, b) | Op::Sub(a, b) | Op::Mul(a, b) | Op::Div(a, b) | Op::Pow(a, b) => {
                [Some(a), Some(b)]
            }
        }
    }
}

/// What a formula is evaluated over: plain numbers (the value) or jets (with derivatives).
/// Each operation is the one the formula's rules define for that kind of number.
pub(super) trait Number: Copy {
    fn constant(c: f64) -> Self;
    /// Variable `i` at `x`.
    fn variable(i: usize, x: f64) -> Self;
    fn neg(self) -> Self;
    fn add(self, o: Self) -> Self;
    fn sub(self, o: Self) -> Self;
    fn mul(self, o: Self) -> Self;
    fn div(self, o: Self) -> Self;
    /// A power whose exponent holds a variable.
    fn pow(self, e: Self) -> Self;
    fn powi(self, n: i32) -> Self;
    fn powf(self, c: f64) -> Self;
    fn call(self, f: Function) -> Self;
    /// The sine and the cosine, each as [`Number::call`] gives it.
    fn sin_cos(self) -> (Self, Self);
}

/// The value alone, by the same operations as [`Jet`]'s value (a quotient as a product with
/// the reciprocal, a constant integer power by `powi`), so both agree bit for bit — except
/// where an exponent holds a variable yet is constant (`x^(y - y)`): the jet sees its zero
/// derivatives and takes the constant power, this takes `exp(b ln a)`.
impl Number for f64 {
    fn constant(c: f64) -> Self {
        c
    }
    fn variable(_: usize, x: f64) -> Self {
        x
    }
    fn neg(self) -> Self {
        -self
    }
    fn add(self, o: Self) -> Self {
        self + o
    }
    fn sub(self, o: Self) -> Self {
        self - o
    }
    fn mul(self, o: Self) -> Self {
        self * o
    }
    fn div(self, o: Self) -> Self {
        self * (1.0 / o)
    }
    fn pow(self, e: Self) -> Self {
        (e * self.ln()).exp()
    }
    fn powi(self, n: i32) -> Self {
        f64::powi(self, n)
    }
    fn powf(self, c: f64) -> Self {
        f64::powf(self, c)
    }
    fn call(self, f: Function) -> Self {
        f.value(self)
    }
    fn sin_cos(self) -> (Self, Self) {
        f64::sin_cos(self)
    }
}

impl<const N: usize, const M: usize> Number for Jet<N, M> {
    #[inline(always)]
    fn constant(c: f64) -> Self {
        Jet::constant(c)
    }
    #[inline(always)]
    fn variable(i: usize, x: f64) -> Self {
        Jet::variable(i, x)
    }
    #[inline(always)]
    fn neg(self) -> Self {
        self.scale(-1.0)
    }
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Jet::add(self, o)
    }
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Jet::add(self, o.scale(-1.0))
    }
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        Jet::mul(self, o)
    }
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        Jet::mul(self, o.recip())
    }
    #[inline(always)]
    fn pow(self, e: Self) -> Self {
        Jet::powf(self, e)
    }
    #[inline(always)]
    fn powi(self, n: i32) -> Self {
        Jet::powf(self, Jet::constant(n as f64))
    }
    #[inline(always)]
    fn powf(self, c: f64) -> Self {
        Jet::powf(self, Jet::constant(c))
    }
    #[inline(always)]
    fn call(self, f: Function) -> Self {
        self.unary(f)
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        Jet::sin_cos(self)
    }
}

/// One operation at one point, `get` giving an operand's value and `var` a variable's:
/// the values it gives with the slots they go to — its own slot `s`, both slots of a
/// sine–cosine pair, none for a pair's second slot (filled with the first).
pub(super) fn step<T: Number>(
    op: &Op,
    s: usize,
    get: impl Fn(u32) -> T,
    var: impl Fn(usize) -> T,
) -> [Option<(usize, T)>; 2] {
    let one = |v: T| [Some((s, v)), None];
    match *op {
        Op::Const(c) => one(T::constant(c)),
        Op::Var(i) => one(var(i)),
        Op::Neg(a) => one(get(a).neg()),
        Op::Add(a, b) => one(get(a).add(get(b))),
        Op::Sub(a, b) => one(get(a).sub(get(b))),
        Op::Mul(a, b) => one(get(a).mul(get(b))),
        Op::Div(a, b) => one(get(a).div(get(b))),
        Op::Pow(a, b) => one(get(a).pow(get(b))),
        Op::Powi(a, n) => one(get(a).powi(n)),
        Op::Powf(a, c) => one(get(a).powf(c)),
        Op::Call(f, a) => one(get(a).call(f)),
        Op::SinCos { arg, sin, cos } => {
            let (a, b) = get(arg).sin_cos();
            [Some((sin as usize, a)), Some((cos as usize, b))]
        }
        Op::Filled => [None, None],
    }
}

/// A formula's tape.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Tape {
    pub(super) ops: Vec<Op>,
    /// Per operation, the variables it involves (bit i for variable i; at most 64 — the
    /// formulas have two or three).
    pub(super) uses: Vec<u64>,
}

impl Tape {
    /// The tape of `e`, each distinct subexpression once; the last operation is `e`'s.
    pub(super) fn new(e: &Expr) -> Tape {
        let mut tape = Tape {
            ops: Vec::new(),
            uses: Vec::new(),
        };
        let mut seen = HashMap::new();
        let last = tape.emit(e, &mut seen);
        debug_assert_eq!(last as usize, tape.ops.len() - 1);
        // A sine and a cosine of one argument: one pair, at the first of the two.
        let mut trig: HashMap<u32, [Option<u32>; 2]> = HashMap::new();
        for (s, op) in tape.ops.iter().enumerate() {
            match *op {
                Op::Call(Function::Sin, a) => trig.entry(a).or_default()[0] = Some(s as u32),
                Op::Call(Function::Cos, a) => trig.entry(a).or_default()[1] = Some(s as u32),
                _ => {}
            }
        }
        for (arg, pair) in trig {
            if let [Some(sin), Some(cos)] = pair {
                let (first, second) = (sin.min(cos), sin.max(cos));
                tape.ops[first as usize] = Op::SinCos { arg, sin, cos };
                tape.ops[second as usize] = Op::Filled;
            }
        }
        tape
    }

    fn emit(&mut self, e: &Expr, seen: &mut HashMap<(u8, u64, u64, Option<Function>), u32>) -> u32 {
        let mut one = |a: &Expr, tape: &mut Tape| tape.emit(a, seen);
        let op = match e {
            Expr::Const(c) => Op::Const(*c),
            Expr::Var(i) => Op::Var(*i),
            Expr::Neg(a) => Op::Neg(one(a, self)),
            Expr::Add(a, b) => Op::Add(one(a, self), one(b, self)),
            Expr::Sub(a, b) => Op::Sub(one(a, self), one(b, self)),
            Expr::Mul(a, b) => Op::Mul(one(a, self), one(b, self)),
            Expr::Div(a, b) => Op::Div(one(a, self), one(b, self)),
            Expr::Pow(a, b) => Op::Pow(one(a, self), one(b, self)),
            Expr::Powi(a, n) => Op::Powi(one(a, self), *n),
            Expr::Powf(a, c) => Op::Powf(one(a, self), *c),
            Expr::Call(f, a) => Op::Call(*f, one(a, self)),
        };
        *seen.entry(op.key()).or_insert_with(|| {
            let uses = match op {
                Op::Var(i) => 1u64 << i.min(63),
                _ => op
                    .operands()
                    .iter()
                    .flatten()
                    .fold(0, |u, &a| u | self.uses[a as usize]),
            };
            self.ops.push(op);
            self.uses.push(uses);
            (self.ops.len() - 1) as u32
        })
    }

    /// The formula over numbers of type `T` at the variables `vars`; `slots` is scratch
    /// space kept between calls.
    pub(super) fn run<T: Number>(&self, vars: &[T], slots: &mut Vec<T>) -> T {
        slots.clear();
        slots.resize(self.ops.len(), T::constant(0.0));
        for (s, op) in self.ops.iter().enumerate() {
            for (slot, v) in step(op, s, |a| slots[a as usize], |i| vars[i])
                .into_iter()
                .flatten()
            {
                slots[slot] = v;
            }
        }
        slots[self.ops.len() - 1]
    }
}
