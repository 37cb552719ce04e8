//! Four-lane arithmetic for the closed-form torsion solves ([`super::four`],
//! [`super::paper_lanes`]): every quantity a `[f64; 4]`, every step the same arithmetic in
//! each lane, written so that the compiler keeps the lanes in vector registers — closures
//! always inlined, lane tests as vector comparisons ([`finite`]) — and the results are
//! those of the scalar code, lane by lane. With a four-lane arctangent ([`atan2`]) within
//! an ulp or two of the C library's.

use glam::DVec2;

/// Four values, one per lane.
pub type Lanes = [f64; 4];

/// `[f(0), f(1), f(2), f(3)]`, written out: `std::array::from_fn` and arrays' `map` go
/// through closures the compiler does not always inline, and one left out of line is
/// compiled without AVX2 (the kernel spent most of its time in three such, two lanes at a
/// time).
#[inline(always)]
pub(super) fn map(f: impl Fn(usize) -> f64) -> Lanes {
    [f(0), f(1), f(2), f(3)]
}

/// `[f(0), f(1), f(2)]`: the three coordinates, as [`map`] does the lanes.
#[inline(always)]
pub(super) fn xyz<T>(f: impl Fn(usize) -> T) -> [T; 3] {
    [f(0), f(1), f(2)]
}

/// `x` finite, as `|x| ≤ f64::MAX`. The lanes' tests are written so that they stay vector
/// comparisons: the compiler turns `is_finite()` and `x < ∞` into integer tests of each
/// lane's bits, one lane at a time, and `&&` / `||` into a branch per lane, while `&` and
/// `|` on comparisons, and `≤ f64::MAX`, are compared in vector registers — the same
/// answers on every value, NaN included. Written so, the holonomy kernel runs 1181
/// instructions a face instead of 1722 (valgrind, cube-sphere k = 40).
#[inline(always)]
pub(super) fn finite(x: f64) -> bool {
    x.abs() <= f64::MAX
}

/// `x` positive and finite (false on NaN), as [`finite`] is written.
#[inline(always)]
pub(super) fn positive(x: f64) -> bool {
    (x > 0.0) & (x <= f64::MAX)
}

/// 1 where `p`, 0 elsewhere: a lane mask.
#[inline(always)]
pub(super) fn mask(p: bool) -> f64 {
    if p {
        1.0
    } else {
        0.0
    }
}

/// A 2D vector in four lanes.
#[derive(Clone, Copy)]
pub(super) struct V2 {
    pub(super) x: Lanes,
    pub(super) y: Lanes,
}

impl V2 {
    #[inline(always)]
    pub(super) fn new(x: Lanes, y: Lanes) -> V2 {
        V2 { x, y }
    }
    /// The complex product `a b̄` (as `cmul(a, conj(b))`).
    #[inline(always)]
    pub(super) fn mul_conj(self, b: V2) -> V2 {
        let (a, by) = (self, map(|i| -b.y[i]));
        V2::new(
            map(|i| a.x[i] * b.x[i] - a.y[i] * by[i]),
            map(|i| a.x[i] * by[i] + a.y[i] * b.x[i]),
        )
    }
    /// The complex product `a b`.
    #[inline(always)]
    pub(super) fn mul(self, b: V2) -> V2 {
        let a = self;
        V2::new(
            map(|i| a.x[i] * b.x[i] - a.y[i] * b.y[i]),
            map(|i| a.x[i] * b.y[i] + a.y[i] * b.x[i]),
        )
    }
    #[inline(always)]
    pub(super) fn length(self) -> Lanes {
        map(|i| (self.x[i] * self.x[i] + self.y[i] * self.y[i]).sqrt())
    }
    /// As glam's `normalize_or(fallback)`, lane by lane.
    #[inline(always)]
    pub(super) fn normalize_or(self, fallback: f64) -> V2 {
        let l = self.length();
        let rcp = map(|i| 1.0 / l[i]);
        // `rcp` finite and positive (NaN is neither), in lanes.
        let ok = |i: usize| positive(rcp[i]);
        V2::new(
            map(|i| if ok(i) { self.x[i] * rcp[i] } else { fallback }),
            map(|i| if ok(i) { self.y[i] * rcp[i] } else { fallback }),
        )
    }
    #[inline(always)]
    pub(super) fn lane(self, i: usize) -> DVec2 {
        DVec2::new(self.x[i], self.y[i])
    }
}

/// `a · b` for 3D vectors in lanes, in glam's order.
#[inline(always)]
pub(super) fn dot(a: [Lanes; 3], b: [Lanes; 3]) -> Lanes {
    map(|i| a[0][i] * b[0][i] + a[1][i] * b[1][i] + a[2][i] * b[2][i])
}

/// `atan2(y, x)` in four lanes. On finite, not both zero, inputs it is within two ulps of
/// the C library's; other lanes are passed to it. The octant symmetries bring the ratio to
/// [0, tan π/8] (above it, `atan t = π/4 + atan((t − 1)/(t + 1))`), where
/// `atan t = t + t³ P(t²)` with P a degree-10 Chebyshev fit (error 3e-17 on P).
#[inline(always)]
pub fn atan2(y: Lanes, x: Lanes) -> Lanes {
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};
    const P: [f64; 11] = [
        -0.01917688711906226,
        0.03923165829558719,
        -0.0508544973794026,
        0.0585814891280221,
        -0.06664511447381948,
        0.07692183190826087,
        -0.09090904578123903,
        0.11111111015256361,
        -0.14285714284666542,
        0.1999999999999552,
        -0.3333333333333333,
    ];
    const TAN_PI_8: f64 = 0.41421356237309503;
    let ax = map(|i| x[i].abs());
    let ay = map(|i| y[i].abs());
    let steep = map(|i| mask(ay[i] > ax[i]));
    let lo = map(|i| if steep[i] != 0.0 { ax[i] } else { ay[i] });
    let hi = map(|i| if steep[i] != 0.0 { ay[i] } else { ax[i] });
    let past = map(|i| mask(lo[i] > TAN_PI_8 * hi[i]));
    // One division: the quotient's operands chosen first (the same quotient, bit for bit,
    // as either division chosen after).
    let num = map(|i| if past[i] != 0.0 { lo[i] - hi[i] } else { lo[i] });
    let den = map(|i| if past[i] != 0.0 { lo[i] + hi[i] } else { hi[i] });
    let t = map(|i| num[i] / den[i]);
    let s = map(|i| t[i] * t[i]);
    let mut p = [P[0]; 4];
    for c in &P[1..] {
        p = map(|i| p[i] * s[i] + c);
    }
    let r = map(|i| {
        let a = t[i] + t[i] * s[i] * p[i];
        let a = if past[i] != 0.0 { FRAC_PI_4 + a } else { a };
        let a = if steep[i] != 0.0 { FRAC_PI_2 - a } else { a };
        let a = if x[i] < 0.0 { PI - a } else { a };
        a.copysign(y[i])
    });
    // Zero and non-finite vectors, and NaN, as the C library has them.
    let plain = |i: usize| positive(hi[i]);
    if plain(0) & plain(1) & plain(2) & plain(3) {
        r
    } else {
        map(|i| if plain(i) { r[i] } else { y[i].atan2(x[i]) })
    }
}

/// [`super::torsion`]'s `fast_polar` in lanes: the polar angle to within 3e-4 rad, for
/// choosing between the roots only. Written out here rather than called lane by lane: the
/// scalar one's early return keeps the lanes apart (the torsion stage 0.44 → 0.49–0.60 s,
/// measured).
#[inline(always)]
pub(super) fn fast_polar(p: V2) -> Lanes {
    use std::f64::consts::{FRAC_PI_2, PI};
    map(|i| {
        let (ax, ay) = (p.x[i].abs(), p.y[i].abs());
        // As `min` and `max` on anything but NaN (a NaN lane's choice is never used: it
        // is not a valid lane), in lanes.
        let (lo, hi) = if ax < ay { (ax, ay) } else { (ay, ax) };
        let a = lo / hi;
        let s = a * a;
        let mut r = (((-0.0464964749 * s + 0.15931422) * s - 0.327622764) * s) * a + a;
        if ay > ax {
            r = FRAC_PI_2 - r;
        }
        if p.x[i] < 0.0 {
            r = PI - r;
        }
        let r = if p.y[i] < 0.0 { -r } else { r };
        if hi == 0.0 {
            0.0
        } else {
            r
        }
    })
}

/// [`super::torsion::wrap`] lane by lane: the lanes already in (−π, π] (every arctangent
/// but one of exactly −π) and NaN are kept as they are, without a branch per lane.
#[inline(always)]
pub(super) fn wrapped(d: Lanes) -> Lanes {
    use std::f64::consts::PI;
    // NaN is kept as wrap keeps it.
    let outside = |c: usize| (d[c] <= -PI) | (d[c] > PI);
    if !(outside(0) | outside(1) | outside(2) | outside(3)) {
        d
    } else {
        map(|c| super::torsion::wrap(d[c]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::generate::irregular::Rng;

    /// The lanes' tests of finiteness answer as the standard library's on every kind of
    /// value.
    #[test]
    fn lane_tests_match_the_standard_library() {
        let values = [
            0.0,
            -0.0,
            f64::MIN_POSITIVE / 4.0,
            -f64::MIN_POSITIVE,
            1.0,
            -2.5,
            f64::MAX,
            f64::MIN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            -f64::NAN,
        ];
        for x in values {
            assert_eq!(finite(x), x.is_finite(), "{x}");
            assert_eq!(positive(x), x > 0.0 && x < f64::INFINITY, "{x}");
        }
    }

    /// The lanes' wrap is the scalar one: −π and 7 wrapped, in-range lanes and NaN kept.
    #[test]
    fn wrapped_lanes_are_wrapped_angles() {
        for (d, want) in [
            (-std::f64::consts::PI, std::f64::consts::PI),
            (7.0, 7.0 - std::f64::consts::TAU),
        ] {
            let got = wrapped([0.5, d, f64::NAN, -3.0]);
            assert_eq!(got[1].to_bits(), super::super::torsion::wrap(d).to_bits());
            assert!((got[1] - want).abs() < 1e-15);
            assert_eq!((got[0], got[3]), (0.5, -3.0));
            assert!(got[2].is_nan());
        }
    }

    /// Within two ulps of the C library's atan2 on every octant and near its edges, and the
    /// library's own answer on zeros, infinities and NaN.
    #[test]
    fn atan2_matches_the_c_library() {
        let mut worst = 0.0f64;
        let mut rng = Rng::new(0x9e3779b97f4a7c15);
        let mut next = || rng.uniform();
        let tan8 = (std::f64::consts::PI / 8.0).tan();
        for n in 0..400_000 {
            let angle = (next() - 0.5) * std::f64::consts::TAU;
            let r = 10f64.powf(next() * 40.0 - 20.0);
            let (mut y, mut x) = (r * angle.sin(), r * angle.cos());
            if n % 4 == 1 {
                // Near the reduction's switch, t = tan π/8.
                x = 1.0;
                y = tan8 * (1.0 + (next() - 0.5) * 1e-12);
            } else if n % 4 == 2 {
                // Tiny angles.
                y = x * 1e-10 * (next() - 0.5);
            }
            let got = atan2([y; 4], [x; 4])[0];
            let want = y.atan2(x);
            let ulp = want.abs().max(f64::MIN_POSITIVE) * f64::EPSILON;
            worst = worst.max((got - want).abs() / ulp);
        }
        assert!(worst <= 2.0, "{worst} ulps");
        // Special lanes beside ordinary ones: each lane gets its own answer.
        let special = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ];
        for &y in &special {
            for &x in &special {
                let got = atan2([y, 1.0, -0.5, y], [x, 2.0, -3.0, x]);
                let want = y.atan2(x);
                for lane in [0, 3] {
                    assert!(
                        got[lane].to_bits() == want.to_bits()
                            || (got[lane].is_nan() && want.is_nan()),
                        "atan2({y}, {x}): {} against {want}",
                        got[lane]
                    );
                }
                for (lane, (y, x)) in [(1, (1.0f64, 2.0)), (2, (-0.5, -3.0))] {
                    assert!((got[lane] - y.atan2(x)).abs() <= 4.0 * f64::EPSILON);
                }
            }
        }
    }
}
