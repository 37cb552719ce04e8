//! A formula's tape over lanes of many points ([`Lanes`]): a batch of points, one
//! operation at a time for all of them; or a lattice row, where an operation that does not
//! involve the row's variable is computed once for the row, and one that involves only the
//! row's variable once for the whole lattice. Each lane gets the same operations on the
//! same numbers as a point on its own, so every value is the one a point-by-point
//! evaluation gives, bit for bit.

use super::tape::{step, Number, Op, Tape};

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
                Place::Fixed => {
                    let get = |a: u32| match self.places[a as usize] {
                        Place::Const(c) => T::constant(c),
                        _ => one[a as usize],
                    };
                    let results = step(op, s, get, |i| T::variable(i, fixed[i]));
                    for (slot, v) in results.into_iter().flatten() {
                        one[slot] = v;
                    }
                }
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
            if !matches!(places[s], Place::Along(_)) {
                continue;
            }
            for (i, &x) in xs.iter().enumerate() {
                let get = |a: u32| match places[a as usize] {
                    Place::Const(c) => c,
                    Place::Along(o) => along[o + i],
                    _ => unreachable!("an operand of an operation in x alone"),
                };
                for (slot, v) in step(op, s, get, |_| x).into_iter().flatten() {
                    let Place::Along(o) = places[slot] else {
                        unreachable!("a pair's slots share their place")
                    };
                    along[o + i] = v;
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
