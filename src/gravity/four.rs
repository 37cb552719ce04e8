//! The holonomy method's four closed-form solves of a face as four lanes (issue 17).
//!
//! Corner c's solve is lane c: every quantity is a `[f64; 4]` and every step the same
//! arithmetic in each lane, in the order the scalar closed form
//! ([`super::torsion::Sides::closed_offsets`]) does it, so the compiler can keep the lanes
//! in vector registers and the results are those of the scalar form ([`super::lanes`]).
//! The polar angles come from [`atan2`], a four-lane arctangent within an ulp or two of the
//! C library's; a lane it does not cover (a zero or non-finite vector) and a near tie
//! between the two roots fall back to the scalar code.

use glam::DVec3;

use super::lanes::{atan2, dot, fast_polar, finite, map, mask, wrapped, xyz, Lanes, V2};
use super::torsion::polar;
use super::zweibein::Frame;

/// The closed form's root `(e^{iθ1}` unnormalised, `e^{iθ2})` for the sines `±sin α`
/// (each root by a function always inlined: a closure, or an array's `map` over the two,
/// could be left out of line).
#[inline(always)]
fn root([u, v, w, base]: [V2; 4], cos: Lanes, sin: Lanes) -> (V2, V2) {
    let e2 = base.mul(V2::new(cos, sin));
    let turned = v.mul_conj(e2);
    let q = V2::new(map(|c| w.x[c] + turned.x[c]), map(|c| w.y[c] + turned.y[c]));
    (u.mul_conj(q), e2)
}

/// A root `(e1, e2)` with its products `(z1, z2) = (e1·ref1, e2·ref2)` by the references
/// `ref = e^{−i ref}`: the products' angles are the root's offsets from the references.
#[derive(Clone, Copy)]
pub(super) struct Root {
    pub(super) e1: V2,
    pub(super) e2: V2,
    pub(super) z1: V2,
    pub(super) z2: V2,
}

impl Root {
    #[inline(always)]
    fn new((e1, e2): (V2, V2), ref1: V2, ref2: V2) -> Root {
        Root {
            e1,
            e2,
            z1: e1.mul(ref1),
            z2: e2.mul(ref2),
        }
    }

    /// The squared distance from the references, by [`fast_polar`].
    #[inline(always)]
    fn distance(&self) -> Lanes {
        let (d1, d2) = (fast_polar(self.z1), fast_polar(self.z2));
        map(|c| d1[c] * d1[c] + d2[c] * d2[c])
    }

    /// Per lane, 1 where both angles from the references are within 0.4510 rad (`z.x > 0`,
    /// `tan² ≤ 0.2346`: d1² + d2² ≤ 0.4068), and as the second, 1 where one of them is
    /// 0.6600 rad or more (`z.x < 0` or `tan² > 1 / 1.66`: d1² + d2² ≥ 0.4356); zero
    /// vectors (angle 0) and NaN are neither. No square root, no division.
    #[inline(always)]
    fn near_and_far(&self) -> (Lanes, Lanes) {
        // As lane masks (1 or 0), `&` a product and `|` the larger: the compiler turns `|`
        // and `&` of lane comparisons into a branch on one lane, taken half the time.
        let near = |z: V2| {
            let ahead = map(|c| mask(z.x[c] > 0.0));
            map(|c| ahead[c] * mask(z.y[c] * z.y[c] <= 0.2346 * (z.x[c] * z.x[c])))
        };
        let far = |z: V2| {
            let behind = map(|c| mask(z.x[c] < 0.0));
            map(|c| either(behind[c], mask(z.x[c] * z.x[c] < 1.66 * (z.y[c] * z.y[c]))))
        };
        let (near1, near2) = (near(self.z1), near(self.z2));
        let (far1, far2) = (far(self.z1), far(self.z2));
        (
            map(|c| near1[c] * near2[c]),
            map(|c| either(far1[c], far2[c])),
        )
    }
}

/// `a | b` for lane masks (1 or 0).
#[inline(always)]
fn either(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}

/// Of the closed form's two roots (sines `−sin α`, `sin α`), the one nearest the references
/// (`e^{−i ref}`), as [`super::torsion::Sides::closed_choice`] chooses: by the cheap
/// arctangent, a near tie in a `valid` lane by the exact one. Where one root is near the
/// references and the other far ([`Root::near_and_far`]) in every valid lane — nearly
/// always on a smooth mesh — the choice is made by those tests alone: there the distances
/// differ by at least 0.028, so the cheap arctangent (each angle within 3e-4 rad, a
/// distance within 4e-3) finds no near tie and chooses the same root.
#[inline(always)]
pub(super) fn choose_root(
    sides: [V2; 4],
    cos: Lanes,
    sines: [Lanes; 2],
    [ref1, ref2]: [V2; 2],
    valid: Lanes,
) -> Root {
    let a = Root::new(root(sides, cos, sines[0]), ref1, ref2);
    let b = Root::new(root(sides, cos, sines[1]), ref1, ref2);
    let ((near_a, far_a), (near_b, far_b)) = (a.near_and_far(), b.near_and_far());
    let first = map(|c| near_a[c] * far_b[c]);
    let second = map(|c| near_b[c] * far_a[c]);
    let settled = map(|c| either(1.0 - valid[c], either(first[c], second[c])));
    // Summed rather than tested lane by lane: one horizontal sum, no branch per lane.
    let first = if settled[0] + settled[1] + settled[2] + settled[3] == 4.0 {
        first
    } else {
        choose_by_angles(&a, &b, valid)
    };
    let pick = |x: V2, y: V2| {
        V2::new(
            map(|c| if first[c] != 0.0 { x.x[c] } else { y.x[c] }),
            map(|c| if first[c] != 0.0 { x.y[c] } else { y.y[c] }),
        )
    };
    Root {
        e1: pick(a.e1, b.e1),
        e2: pick(a.e2, b.e2),
        z1: pick(a.z1, b.z1),
        z2: pick(a.z2, b.z2),
    }
}

/// Per lane, 1 where root `a` is the nearer to the references by the cheap arctangent's
/// distances, a near tie in a `valid` lane by the exact one's.
#[inline(always)]
fn choose_by_angles(a: &Root, b: &Root, valid: Lanes) -> Lanes {
    let (da, db) = (a.distance(), b.distance());
    let mut first = map(|c| mask(da[c] < db[c]));
    for c in 0..4 {
        if valid[c] != 0.0 && !((da[c] - db[c]).abs() > 1e-2) {
            // A near tie: the exact angles choose, as the scalar form does.
            let exact = |r: &Root| {
                let d = [polar(r.z1.lane(c)), polar(r.z2.lane(c))];
                d[0] * d[0] + d[1] * d[1]
            };
            first[c] = if exact(a) <= exact(b) { 1.0 } else { 0.0 };
        }
    }
    first
}

/// The torsion residual `|Rot(θ1) u − Rot(θ2) v − w|` of a root (`e1` unnormalised), as the
/// scalar closed form measures it.
#[inline(always)]
pub(super) fn root_residual([u, v, w]: [V2; 3], e1: V2, e2: V2) -> Lanes {
    let e1 = e1.normalize_or(0.0);
    let (x1, x2) = (u.mul_conj(e1), v.mul_conj(e2));
    let defect = V2::new(
        map(|c| x1.x[c] - x2.x[c] - w.x[c]),
        map(|c| x1.y[c] - x2.y[c] - w.y[c]),
    );
    defect.length()
}

/// One face's side of its four links: per local edge k, the Levi-Civita reference angle
/// of the link `θ_{f←g}` (g across edge k) and the face's own estimates of that link
/// relative to it — from the solve with corner k−1 as bottom-left (as its θ1) and from
/// the one with corner k−2 (as its θ2) — summed, with their number.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct FaceSide {
    /// `θ_ref(f ← g)` per local edge; NaN on the boundary.
    pub(super) reference: [f64; 4],
    /// Sum of the usable estimates' `wrap(θ − θ_ref)` per local edge.
    pub(super) offset: [f64; 4],
    /// How many estimates the sum holds (0–2).
    pub(super) count: [u8; 4],
    /// Largest residual of the face's (up to four) solves.
    pub(super) residual: f64,
    /// Most Newton iterations of the face's solves.
    pub(super) iterations: u32,
}

pub(super) const NO_SIDE: FaceSide = FaceSide {
    reference: [f64::NAN; 4],
    offset: [0.0; 4],
    count: [0; 4],
    residual: f64::NAN,
    iterations: 0,
};

/// The lanes' kernel: [`face_side`] for this processor — compiled for AVX2 where it has
/// it (the same operations in wider registers: the same bits; no fused multiply-add).
pub(super) type Kernel = for<'a> fn([DVec3; 4], &'a Frame, [Option<&'a Frame>; 4]) -> FaceSide;

/// [`face_side`] for this processor.
pub(super) fn kernel() -> Kernel {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the processor has AVX2.
        return |p, own, across| unsafe { face_side_avx2(p, own, across) };
    }
    face_side
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn face_side_avx2(p: [DVec3; 4], own: &Frame, across: [Option<&Frame>; 4]) -> FaceSide {
    face_side(p, own, across)
}

/// A face's four closed-form solves (corner c as bottom-left in lane c) with its links'
/// references: `p` the corners, `own` its frame, `across[k]` the frame across edge k (None
/// on the boundary). The same numbers as the scalar solves, the arctangents aside.
#[inline(always)]
pub(super) fn face_side(p: [DVec3; 4], own: &Frame, across: [Option<&Frame>; 4]) -> FaceSide {
    let nan = Frame::NAN;
    let frame = |k: usize| across[k].unwrap_or(&nan);
    let f = [frame(0), frame(1), frame(2), frame(3)];
    let present = [
        across[0].is_some(),
        across[1].is_some(),
        across[2].is_some(),
        across[3].is_some(),
    ];
    // Edge k = p[k+1] − p[k] in lane k.
    let edge = xyz(|a| map(|k| p[(k + 1) & 3][a] - p[k][a]));
    let t1 = xyz(|a| map(|k| f[k].t1[a]));
    let t2 = xyz(|a| map(|k| f[k].t2[a]));
    let there = V2::new(dot(edge, t1), dot(edge, t2));
    let splat = |v: DVec3| [[v.x; 4], [v.y; 4], [v.z; 4]];
    let here = V2::new(dot(edge, splat(own.t1)), dot(edge, splat(own.t2)));
    let unit = there.mul_conj(here).normalize_or(f64::NAN);
    let angle = atan2(unit.y, unit.x);
    let reference = map(|k| if present[k] { angle[k] } else { f64::NAN });
    // Each edge measured in the frame across it.
    let l_there = there.length();
    let n_there = V2::new(
        map(|k| there.x[k] / l_there[k]),
        map(|k| there.y[k] / l_there[k]),
    );
    // The diagonals p3 − p1, p0 − p2 in the face's frame, measured; lane c's w is
    // diagonal c & 1, negated for c ≥ 2.
    let diagonal = [own.project(p[3] - p[1]), own.project(p[0] - p[2])];
    let d_len = [diagonal[0].length(), diagonal[1].length()];
    let d_unit = [diagonal[0] / d_len[0], diagonal[1] / d_len[1]];
    let sign = |c: usize| if c < 2 { 1.0 } else { -1.0 };
    let w = V2::new(
        map(|c| sign(c) * diagonal[c & 1].x),
        map(|c| sign(c) * diagonal[c & 1].y),
    );
    let lw = map(|c| d_len[c & 1]);
    let w_unit = V2::new(
        map(|c| sign(c) * d_unit[c & 1].x),
        map(|c| sign(c) * d_unit[c & 1].y),
    );
    // Lane c: u = edge c+1 across, v = −(edge c+2 across), references of those links.
    let right = |c: usize| (c + 1) & 3;
    let top = |c: usize| (c + 2) & 3;
    let u = V2::new(map(|c| there.x[right(c)]), map(|c| there.y[right(c)]));
    let lu = map(|c| l_there[right(c)]);
    let v = V2::new(map(|c| -there.x[top(c)]), map(|c| -there.y[top(c)]));
    let lv = map(|c| l_there[top(c)]);
    let v_unit = V2::new(map(|c| -n_there.x[top(c)]), map(|c| -n_there.y[top(c)]));
    let ref1 = V2::new(map(|c| unit.x[right(c)]), map(|c| -unit.y[right(c)]));
    let ref2 = V2::new(map(|c| unit.x[top(c)]), map(|c| -unit.y[top(c)]));

    // The closed form, as `Sides::closed_offsets`.
    let valid = map(|c| {
        let ok = (lv[c] > 0.0) & (lw[c] > 0.0) & (lu[c] > 0.0) & finite(lu[c] + lv[c] + lw[c]);
        mask(ok & present[right(c)] & present[top(c)])
    });
    let cos = map(|c| {
        ((lu[c] * lu[c] - lw[c] * lw[c] - lv[c] * lv[c]) / (2.0 * lw[c] * lv[c])).clamp(-1.0, 1.0)
    });
    let sin = map(|c| (1.0 - cos[c] * cos[c]).max(0.0).sqrt());
    let base = v_unit.mul_conj(w_unit);
    let sines = [map(|c| -sin[c]), sin];
    let chosen = choose_root([u, v, w, base], cos, sines, [ref1, ref2], valid);
    let (o1, o2) = (chosen.z1, chosen.z2);
    let d1 = atan2(o1.y, o1.x);
    let d2 = atan2(o2.y, o2.x);
    let residual = root_residual([u, v, w], chosen.e1, chosen.e2);

    // Lane c's estimates go to edges c+1 (d1) and c+2 (d2) where the lane is valid and the
    // estimate finite; edge k sums its two as 0 + (from lane k−1) + (from lane k−2) — in
    // either order the same bits. Lane by lane without branches.
    let usable = |d: Lanes| map(|c| mask((valid[c] != 0.0) & finite(d[c])));
    let (use1, use2) = (usable(d1), usable(d2));
    let (d1, d2) = (wrapped(d1), wrapped(d2));
    let term = |d: Lanes, used: Lanes, c: usize| if used[c] != 0.0 { d[c] } else { 0.0 };
    let from1 = |k: usize| (k + 3) & 3;
    let from2 = |k: usize| (k + 2) & 3;
    // Residuals are lengths: an invalid lane's times 0 is 0 or NaN, and NaN counts as 0, so
    // the maximum over the lanes, from 0, is what `f64::max` gives in lane order. Taken by
    // comparisons in a tree (the compiler leaves a chain of `f64::max` scalar, and with it
    // every residual, each behind a branch of its own).
    let kept = map(|c| {
        let r = residual[c] * valid[c];
        if r >= 0.0 {
            r
        } else {
            0.0
        }
    });
    let larger = |a: f64, b: f64| if a > b { a } else { b };
    let pairs = map(|c| larger(kept[c], kept[c ^ 2]));
    let largest = larger(pairs[0], pairs[1]);
    FaceSide {
        reference,
        offset: map(|k| 0.0 + term(d1, use1, from1(k)) + term(d2, use2, from2(k))),
        count: std::array::from_fn(|k| {
            (use1[from1(k)] != 0.0) as u8 + (use2[from2(k)] != 0.0) as u8
        }),
        residual: largest,
        iterations: 0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::generate::irregular::Rng;

    /// Where [`Root::near_and_far`] settles a lane, the root it takes is the one the distances
    /// choose ([`choose_by_angles`]): random roots at every angle from the references, half
    /// of them near (so that every lane is settled in some draws and not in others).
    #[test]
    fn settled_choice_is_the_distances_choice() {
        let mut rng = Rng::new(0x2545f4914f6cdd1d);
        let mut next = || rng.uniform();
        let (mut first, mut second, mut unsettled) = (0, 0, 0);
        let polar =
            |r: Lanes, a: Lanes| V2::new(map(|c| r[c] * a[c].cos()), map(|c| r[c] * a[c].sin()));
        for _ in 0..100_000 {
            // References e^{−iρ}, and a root's e1 (any length) and e2 (unit) at angles d
            // from them: root a's within ±0.8 rad in half the draws, b's anywhere.
            let rho: [Lanes; 2] = [0, 1]
                .map(|_| std::array::from_fn(|_| (2.0 * next() - 1.0) * std::f64::consts::PI));
            let refs = rho.map(|r| polar([1.0; 4], map(|c| -r[c])));
            let spread = if next() < 0.5 {
                0.8
            } else {
                std::f64::consts::PI
            };
            let mut root = |spread: f64| {
                let d: [Lanes; 2] =
                    [0, 1].map(|_| std::array::from_fn(|_| (2.0 * next() - 1.0) * spread));
                let length = std::array::from_fn(|_| 0.1 + 3.0 * next());
                (
                    polar(length, map(|c| d[0][c] + rho[0][c])),
                    polar([1.0; 4], map(|c| d[1][c] + rho[1][c])),
                )
            };
            let (a, b) = (root(spread), root(std::f64::consts::PI));
            let (a, b) = (
                Root::new(a, refs[0], refs[1]),
                Root::new(b, refs[0], refs[1]),
            );
            let ((near_a, far_a), (near_b, far_b)) = (a.near_and_far(), b.near_and_far());
            let by_angles = choose_by_angles(&a, &b, [1.0; 4]);
            for c in 0..4 {
                if near_a[c] != 0.0 && far_b[c] != 0.0 {
                    assert_eq!(by_angles[c], 1.0);
                    first += 1;
                } else if near_b[c] != 0.0 && far_a[c] != 0.0 {
                    assert_eq!(by_angles[c], 0.0);
                    second += 1;
                } else {
                    unsettled += 1;
                }
            }
        }
        // Both ways settled, and many lanes not (near the thresholds too).
        assert!(
            first > 50_000 && second > 5_000 && unsettled > 50_000,
            "{first} {second} {unsettled}"
        );
    }
}
