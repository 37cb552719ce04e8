//! A compiled formula as a straight-line program (a tape): every distinct subexpression
//! once, in an order where each operation follows its operands, and a sine and a cosine of
//! one argument as one `sin_cos`. The tape runs over plain numbers or over jets by one set
//! of rules ([`Number`]), with no recursion and no pointer chasing, at one point or over
//! lanes of many ([`Lanes`]): a batch of points, one operation at a time for all of them;
//! or a lattice row, where an operation that does not involve the row's variable is
//! computed once for the row, and one that involves only the row's variable once for the
//! whole lattice. Each lane gets the same operations on the same numbers as a point on its
//! own, so every value is the one a point-by-point evaluation gives, bit for bit.

use std::collections::HashMap;

use super::expr::Expr;
use super::jet::{Function, Jet};

/// One operation; operands are earlier entries of the tape.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Op {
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

/// One operation on numbers: `get` gives an operand's value, `var` a variable's. (Not the
/// pair [`Op::SinCos`], which fills two slots.)
fn step<T: Number>(op: &Op, get: impl Fn(u32) -> T, var: impl Fn(usize) -> T) -> T {
    match *op {
        Op::Const(c) => T::constant(c),
        Op::Var(i) => var(i),
        Op::Neg(a) => get(a).neg(),
        Op::Add(a, b) => get(a).add(get(b)),
        Op::Sub(a, b) => get(a).sub(get(b)),
        Op::Mul(a, b) => get(a).mul(get(b)),
        Op::Div(a, b) => get(a).div(get(b)),
        Op::Pow(a, b) => get(a).pow(get(b)),
        Op::Powi(a, n) => get(a).powi(n),
        Op::Powf(a, c) => get(a).powf(c),
        Op::Call(f, a) => get(a).call(f),
        Op::SinCos { .. } | Op::Filled => unreachable!("filled by the caller"),
    }
}

/// A formula's tape.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Tape {
    ops: Vec<Op>,
    /// Per operation, the variables it involves (bit i for variable i; at most 64 — the
    /// formulas have two or three).
    uses: Vec<u64>,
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
            match *op {
                Op::SinCos { arg, sin, cos } => {
                    let (a, b) = slots[arg as usize].sin_cos();
                    slots[sin as usize] = a;
                    slots[cos as usize] = b;
                }
                Op::Filled => {}
                _ => slots[s] = step(op, |a| slots[a as usize], |i| vars[i]),
            }
        }
        slots[self.ops.len() - 1]
    }
}

/// An operand over lanes: one number for all of them, or one per lane.
#[derive(Clone, Copy)]
enum Src<'a, T> {
    One(T),
    Each(&'a [T]),
}

/// `out[i] = f(a[i])`.
fn map<T: Number>(out: &mut [T], a: Src<T>, f: impl Fn(T) -> T) {
    match a {
        Src::One(a) => out.fill(f(a)),
        Src::Each(a) => out.iter_mut().zip(a).for_each(|(o, &a)| *o = f(a)),
    }
}

/// `out[i] = f(a[i], b[i])`.
fn zip<T: Number>(out: &mut [T], a: Src<T>, b: Src<T>, f: impl Fn(T, T) -> T) {
    match (a, b) {
        (Src::Each(a), Src::Each(b)) => {
            for ((o, &a), &b) in out.iter_mut().zip(a).zip(b) {
                *o = f(a, b);
            }
        }
        (Src::Each(a), Src::One(b)) => out.iter_mut().zip(a).for_each(|(o, &a)| *o = f(a, b)),
        (Src::One(a), Src::Each(b)) => out.iter_mut().zip(b).for_each(|(o, &b)| *o = f(a, b)),
        (Src::One(a), Src::One(b)) => out.fill(f(a, b)),
    }
}

/// One operation over lanes, into `out` (and, for [`Op::SinCos`], its second slot into
/// `second`): the operation chosen once, then a loop over the lanes.
fn step_lanes<'a, T: Number + 'a>(
    op: &Op,
    src: impl Fn(u32) -> Src<'a, T>,
    var: impl Fn(usize) -> Src<'a, f64>,
    out: &mut [T],
    second: &mut [T],
) {
    match *op {
        Op::Const(c) => out.fill(T::constant(c)),
        Op::Var(i) => match var(i) {
            Src::One(x) => out.fill(T::variable(i, x)),
            Src::Each(xs) => out
                .iter_mut()
                .zip(xs)
                .for_each(|(o, &x)| *o = T::variable(i, x)),
        },
        Op::Neg(a) => map(out, src(a), T::neg),
        Op::Add(a, b) => zip(out, src(a), src(b), T::add),
        Op::Sub(a, b) => zip(out, src(a), src(b), T::sub),
        Op::Mul(a, b) => zip(out, src(a), src(b), T::mul),
        Op::Div(a, b) => zip(out, src(a), src(b), T::div),
        Op::Pow(a, b) => zip(out, src(a), src(b), T::pow),
        Op::Powi(a, n) => map(out, src(a), |x| x.powi(n)),
        Op::Powf(a, c) => map(out, src(a), |x| x.powf(c)),
        Op::Call(f, a) => map(out, src(a), |x| x.call(f)),
        Op::SinCos { arg, sin, cos } => {
            let first_is_sin = sin < cos;
            let fill = |o: &mut T, p: &mut T, x: T| {
                let (s, c) = x.sin_cos();
                (*o, *p) = if first_is_sin { (s, c) } else { (c, s) };
            };
            match src(arg) {
                Src::One(x) => {
                    let (mut o, mut p) = (x, x);
                    fill(&mut o, &mut p, x);
                    out.fill(o);
                    second.fill(p);
                }
                Src::Each(xs) => {
                    for ((o, p), &x) in out.iter_mut().zip(second.iter_mut()).zip(xs) {
                        fill(o, p, x);
                    }
                }
            }
        }
        Op::Filled => {}
    }
}

/// Where an operation's values live when the tape runs over lanes.
#[derive(Clone, Copy, Debug)]
enum Place {
    /// It involves no variable.
    Const(f64),
    /// Only the lanes' own variable (a lattice row's x): computed once, at this offset of
    /// `Lanes::along`.
    Along(usize),
    /// No variable that differs between the lanes: one number for all of them.
    Fixed,
    /// One number per lane, at this offset of the scratch's lanes.
    Each(usize),
}

/// A tape set up to run over lanes of numbers of type `T`.
pub(super) struct Lanes<'t, T> {
    tape: &'t Tape,
    places: Vec<Place>,
    along: Vec<T>,
    width: usize,
    each: usize,
}

/// The scratch space of one thread running lanes.
pub(super) struct LaneScratch<T> {
    fixed: Vec<T>,
    each: Vec<T>,
}

impl<'t, T: Number> Lanes<'t, T> {
    /// Up to `width` points at a time, each with its own value of every variable.
    pub(super) fn batch(tape: &'t Tape, width: usize) -> Lanes<'t, T> {
        let mut each = 0;
        let places = (0..tape.ops.len())
            .map(|s| match (tape.ops[s], tape.uses[s]) {
                (Op::Const(c), _) => Place::Const(c),
                _ => {
                    each += 1;
                    Place::Each((each - 1) * width)
                }
            })
            .collect();
        Lanes {
            tape,
            places,
            along: Vec::new(),
            width,
            each,
        }
    }

    pub(super) fn scratch(&self) -> LaneScratch<T> {
        LaneScratch {
            fixed: vec![T::constant(0.0); self.places.len()],
            each: vec![T::constant(0.0); self.each * self.width],
        }
    }

    /// The formula over the first `width` lanes into `out`: variable `i` is `fixed[i]` in
    /// every lane where it is fixed, `lanes[i]` where it differs from lane to lane.
    pub(super) fn run(
        &self,
        width: usize,
        fixed: &[f64],
        lanes: &[&[f64]],
        scratch: &mut LaneScratch<T>,
        out: &mut [T],
    ) {
        let w = width;
        assert!(w <= self.width, "more lanes than the scratch holds");
        if w == 0 {
            return;
        }
        let LaneScratch { fixed: one, each } = scratch;
        for (s, op) in self.tape.ops.iter().enumerate() {
            match self.places[s] {
                Place::Const(_) | Place::Along(_) => {}
                Place::Fixed => match *op {
                    Op::SinCos { arg, sin, cos } => {
                        let x = match self.places[arg as usize] {
                            Place::Const(c) => T::constant(c),
                            _ => one[arg as usize],
                        };
                        (one[sin as usize], one[cos as usize]) = x.sin_cos();
                    }
                    Op::Filled => {}
                    _ => {
                        let get = |a: u32| match self.places[a as usize] {
                            Place::Const(c) => T::constant(c),
                            _ => one[a as usize],
                        };
                        one[s] = step(op, get, |i| T::variable(i, fixed[i]));
                    }
                },
                Place::Each(o) => {
                    let (before, rest) = each.split_at_mut(o);
                    let (out_s, later) = rest.split_at_mut(self.width);
                    // The second slot of a pair (always a later slot, so in `later`).
                    let second: &mut [T] = match *op {
                        Op::SinCos { sin, cos, .. } => match self.places[sin.max(cos) as usize] {
                            Place::Each(p) => &mut later[p - o - self.width..][..w],
                            _ => unreachable!("a pair's slots share their place"),
                        },
                        _ => &mut [],
                    };
                    let one = &*one;
                    let src = |a: u32| match self.places[a as usize] {
                        Place::Const(c) => Src::One(T::constant(c)),
                        Place::Fixed => Src::One(one[a as usize]),
                        Place::Along(p) => Src::Each(&self.along[p..p + w]),
                        Place::Each(p) => Src::Each(&before[p..p + w]),
                    };
                    let var = |i: usize| match lanes.get(i) {
                        Some(l) if !l.is_empty() => Src::Each(&l[..w]),
                        _ => Src::One(fixed[i]),
                    };
                    step_lanes(op, src, var, &mut out_s[..w], second);
                }
            }
        }
        let last = self.places.len() - 1;
        match self.places[last] {
            Place::Const(c) => out[..w].fill(T::constant(c)),
            Place::Fixed => out[..w].fill(one[last]),
            Place::Along(p) => out[..w].copy_from_slice(&self.along[p..p + w]),
            Place::Each(p) => out[..w].copy_from_slice(&each[p..p + w]),
        }
    }
}

impl<'t> Lanes<'t, f64> {
    /// A lattice row by row along variable 0, whose values along a row are `xs`: the
    /// operations in variable 0 alone computed here once, those without it once per row.
    pub(super) fn rows(tape: &'t Tape, xs: &[f64]) -> Lanes<'t, f64> {
        let width = xs.len();
        let mut places: Vec<Place> = Vec::with_capacity(tape.ops.len());
        let (mut along, mut each) = (Vec::new(), 0);
        for (s, op) in tape.ops.iter().enumerate() {
            let place = match (*op, tape.uses[s]) {
                (Op::Const(c), _) => Place::Const(c),
                (_, 1) => {
                    along.resize(along.len() + width, 0.0);
                    Place::Along(along.len() - width)
                }
                (_, u) if u & 1 == 0 => Place::Fixed,
                _ => {
                    each += 1;
                    Place::Each((each - 1) * width)
                }
            };
            places.push(place);
        }
        // The operations in variable 0 alone, lane by lane, in order.
        for (s, op) in tape.ops.iter().enumerate() {
            let Place::Along(at) = places[s] else {
                continue;
            };
            for (i, &x) in xs.iter().enumerate() {
                let get = |a: u32| match places[a as usize] {
                    Place::Const(c) => c,
                    Place::Along(o) => along[o + i],
                    _ => unreachable!("an operand of an operation in x alone"),
                };
                match *op {
                    Op::SinCos { arg, sin, cos } => {
                        let (a, b) = get(arg).sin_cos();
                        let (Place::Along(ps), Place::Along(pc)) =
                            (places[sin as usize], places[cos as usize])
                        else {
                            unreachable!("a pair's slots share their place")
                        };
                        along[ps + i] = a;
                        along[pc + i] = b;
                    }
                    Op::Filled => {}
                    _ => along[at + i] = step(op, get, |_| x),
                }
            }
        }
        Lanes {
            tape,
            places,
            along,
            width,
            each,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::{Formula, Jet};

    /// Formulas with every kind of place: constant parts, parts in x alone, parts without
    /// x, sines and cosines of one argument in either order, variable exponents.
    const FORMULAS: [&str; 10] = [
        "x*y + z",
        "sin(2*x)*cos(2*x) + cos(y)*sin(z) - sin(y)",
        "cos(x*z) + sin(x*z) + cos(x)",
        "x^(y*y + 1) + abs(x - z)^1.5 + 2^z",
        "sqrt(1 + x^2 + y^2) / (2 + sin(z*x)) - ln(3 + y)",
        "exp(-(x^2 + y^2)) - tanh(z) + atan(x)*asin(y/2) + acos(z/3)",
        "y*z - cosh(y)",
        "sin(x) + x + x",
        "2 + pi",
        "(x - 0.5)^3 - 1/x",
    ];

    #[test]
    fn a_lattice_row_is_what_each_of_its_points_gives_bit_for_bit() {
        let xs: Vec<f64> = (0..9).map(|i| -1.1 + 0.3 * i as f64).collect();
        for text in FORMULAS {
            let f = Formula::parse(text, &["x", "y", "z"]).unwrap();
            let rows = f.rows(&xs);
            let mut scratch = rows.scratch();
            let mut out = vec![0.0; xs.len()];
            for (y, z) in [(0.25, -0.7), (-0.9, 0.4), (0.0, 0.0)] {
                rows.run(xs.len(), &[f64::NAN, y, z], &[], &mut scratch, &mut out);
                for (&x, v) in xs.iter().zip(&out) {
                    let want = f.eval([x, y, z]);
                    assert!(
                        v.to_bits() == want.to_bits() || (v.is_nan() && want.is_nan()),
                        "{text} at ({x}, {y}, {z}): row {v}, point {want}"
                    );
                }
            }
        }
    }

    #[test]
    fn a_batch_of_jets_is_what_each_point_gives_and_gradients_agree_across_orders() {
        let points: Vec<[f64; 3]> = (0..37)
            .map(|i| {
                let t = i as f64 * 0.37;
                [t.sin() * 0.9, (2.0 * t).cos() * 0.8, t / 20.0 - 0.3]
            })
            .collect();
        let lane = |a: usize| points.iter().map(|p| p[a]).collect::<Vec<f64>>();
        let (x, y, z) = (lane(0), lane(1), lane(2));
        let bits = |j: &Jet<3, 0>| [j.v, j.d[0], j.d[1], j.d[2]].map(f64::to_bits);
        for text in FORMULAS {
            let f = Formula::parse(text, &["x", "y", "z"]).unwrap();
            // Capacity above the batch, and a batch of a few.
            let first = f.lanes::<Jet<3, 0>>(64);
            let full = f.lanes::<Jet<3>>(64);
            let (mut s1, mut s2) = (first.scratch(), full.scratch());
            for width in [points.len(), 3] {
                let mut a = vec![Jet::<3, 0>::constant(0.0); 64];
                let mut b = vec![Jet::<3>::constant(0.0); 64];
                first.run(width, &[0.0; 3], &[&x, &y, &z], &mut s1, &mut a);
                full.run(width, &[0.0; 3], &[&x, &y, &z], &mut s2, &mut b);
                for (n, p) in points.iter().take(width).enumerate() {
                    let one: Jet<3, 0> = f.jet_in(*p, &mut Vec::new());
                    let all = f.jet(*p);
                    assert_eq!(bits(&a[n]), bits(&one), "{text} at {p:?}");
                    assert_eq!(
                        b[n].h.map(|r| r.map(f64::to_bits)),
                        all.h.map(|r| r.map(f64::to_bits)),
                        "{text} at {p:?}"
                    );
                    // The gradient-only jet and the full one agree on value and gradient.
                    let head = Jet::<3, 0> {
                        v: all.v,
                        d: all.d,
                        h: [],
                    };
                    assert_eq!(bits(&head), bits(&one), "{text} at {p:?}");
                    assert_eq!(f.eval(*p).to_bits(), one.v.to_bits(), "{text} at {p:?}");
                }
            }
        }
    }

    #[test]
    fn a_sine_and_cosine_of_one_argument_keep_their_own_derivatives() {
        // sin(x) cos(x) = sin(2x)/2: derivative cos 2x, second −2 sin 2x.
        let f = Formula::parse("sin(x)*cos(x) + cos(3*y) - sin(3*y)", &["x", "y"]).unwrap();
        let (x, y) = (0.4f64, -1.3f64);
        let j = f.jet([x, y]);
        assert!((j.v - ((2.0 * x).sin() / 2.0 + (3.0 * y).cos() - (3.0 * y).sin())).abs() < 1e-15);
        assert!((j.d[0] - (2.0 * x).cos()).abs() < 1e-15);
        assert!((j.h[0][0] + 2.0 * (2.0 * x).sin()).abs() < 1e-15);
        assert!((j.d[1] + 3.0 * (3.0 * y).sin() + 3.0 * (3.0 * y).cos()).abs() < 1e-14);
        assert!((j.h[1][1] + 9.0 * (3.0 * y).cos() - 9.0 * (3.0 * y).sin()).abs() < 1e-14);
        assert_eq!(j.h[0][1], 0.0);
    }
}
