//! The paper's closed-form torsion solves four cells at a time (issue 17): cell `i` of a
//! group in lane `i`, every step the arithmetic of the scalar
//! [`super::torsion::cell_system_with`] and [`super::torsion::Sides::closed_choice`] in
//! the same order, so that the solutions are the scalar ones bit for bit (the arctangent is
//! the same four-lane one; a near tie between the roots falls back to the exact angles, as
//! there).

use glam::DVec3;

use super::four::{choose_root, root_residual};
use super::lanes::{atan2, dot, finite, map, mask, wrapped, xyz, Lanes, V2};
use super::torsion::TorsionSolution;
use super::zweibein::Frame;

/// What one cell's solve reads: its corners B (bottom-right), C (top-left), D (top-right)
/// and the frames of the face, of the right neighbour and of the top neighbour (borrowed:
/// copied into each cell, the frames were a quarter of the torsion stage's time, in
/// `memcpy`).
#[derive(Clone, Copy, Debug)]
pub(super) struct CellInput<'a> {
    pub(super) b: DVec3,
    pub(super) c: DVec3,
    pub(super) d: DVec3,
    pub(super) own: &'a Frame,
    pub(super) right: &'a Frame,
    pub(super) top: &'a Frame,
}

impl CellInput<'static> {
    /// A lane with nothing to solve (its answer is not used).
    pub(super) const NAN: CellInput<'static> = CellInput {
        b: DVec3::NAN,
        c: DVec3::NAN,
        d: DVec3::NAN,
        own: &Frame::NAN,
        right: &Frame::NAN,
        top: &Frame::NAN,
    };
}

/// The lanes' kernel for this processor: [`cells_closed`], compiled for AVX2 where it has
/// it (the same operations in wider registers: the same bits; no fused multiply-add).
pub(super) type Kernel = for<'a> fn(&[CellInput<'a>; 4]) -> [TorsionSolution; 4];

/// [`cells_closed`] for this processor.
pub(super) fn kernel() -> Kernel {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the processor has AVX2.
        return |cells| unsafe { cells_closed_avx2(cells) };
    }
    cells_closed
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn cells_closed_avx2(cells: &[CellInput; 4]) -> [TorsionSolution; 4] {
    cells_closed(cells)
}

/// Four cells' closed-form solves: `u` the right edge D − B in the right neighbour's
/// frame, `v` the top edge D − C in the top neighbour's, `w = C − B` in the face's own, the
/// references measured as unit complex numbers; [`TorsionSolution::FAILED`] where `u`, `v`
/// or `w` vanishes.
#[inline(always)]
pub(super) fn cells_closed(x: &[CellInput; 4]) -> [TorsionSolution; 4] {
    let lanes = |p: fn(&CellInput) -> DVec3| xyz(|a| map(|i| p(&x[i])[a]));
    let (b, c, d) = (lanes(|x| x.b), lanes(|x| x.c), lanes(|x| x.d));
    let minus = |p: [Lanes; 3], q: [Lanes; 3]| xyz(|a| map(|i| p[a][i] - q[a][i]));
    let (right_edge, top_edge, cb) = (minus(d, b), minus(d, c), minus(c, b));
    let (own1, own2) = (lanes(|x| x.own.t1), lanes(|x| x.own.t2));
    let u = V2::new(
        dot(right_edge, lanes(|x| x.right.t1)),
        dot(right_edge, lanes(|x| x.right.t2)),
    );
    let v = V2::new(
        dot(top_edge, lanes(|x| x.top.t1)),
        dot(top_edge, lanes(|x| x.top.t2)),
    );
    let w = V2::new(dot(cb, own1), dot(cb, own2));
    // The references e^{i ref}: each shared edge in the neighbour's frame against the own.
    let r1 = u
        .mul_conj(V2::new(dot(right_edge, own1), dot(right_edge, own2)))
        .normalize_or(f64::NAN);
    let r2 = v
        .mul_conj(V2::new(dot(top_edge, own1), dot(top_edge, own2)))
        .normalize_or(f64::NAN);
    // The sides measured, as `Sides::of`.
    let (lu, lv, lw) = (u.length(), v.length(), w.length());
    let v_unit = V2::new(map(|i| v.x[i] / lv[i]), map(|i| v.y[i] / lv[i]));
    let w_unit = V2::new(map(|i| w.x[i] / lw[i]), map(|i| w.y[i] / lw[i]));
    // The closed form, as `Sides::closed_choice`.
    let valid = map(|i| {
        mask((lv[i] > 0.0) & (lw[i] > 0.0) & (lu[i] > 0.0) & finite(lu[i] + lv[i] + lw[i]))
    });
    let cos = map(|i| (lu[i] * lu[i] - lw[i] * lw[i] - lv[i] * lv[i]) / (2.0 * lw[i] * lv[i]));
    // Beyond rounding (a few ulps of c) there is no exact root.
    let exact = map(|i| mask(cos[i].abs() <= 1.0 + 1e-12));
    let cos = map(|i| cos[i].clamp(-1.0, 1.0));
    let sin = map(|i| (1.0 - cos[i] * cos[i]).max(0.0).sqrt());
    let base = v_unit.mul_conj(w_unit);
    let ref1 = V2::new(r1.x, map(|i| -r1.y[i]));
    let ref2 = V2::new(r2.x, map(|i| -r2.y[i]));
    let sines = [map(|i| -sin[i]), sin];
    let chosen = choose_root([u, v, w, base], cos, sines, [ref1, ref2], valid);
    let (o1, o2) = (chosen.z1, chosen.z2);
    let residual = root_residual([u, v, w], chosen.e1, chosen.e2);
    // θ = ref + offset, each angle from the four-lane arctangent.
    let (a1, a2) = (atan2(r1.y, r1.x), atan2(r2.y, r2.x));
    let (d1, d2) = (atan2(o1.y, o1.x), atan2(o2.y, o2.x));
    // An invalid lane gets `TorsionSolution::FAILED`'s values. Chosen lane by lane without
    // branches: a branch per lane left the residuals scalar, each computed behind its own.
    let or_failed = |x: Lanes| map(|i| if valid[i] != 0.0 { x[i] } else { f64::NAN });
    let theta1 = or_failed(wrapped(map(|i| a1[i] + d1[i])));
    let theta2 = or_failed(wrapped(map(|i| a2[i] + d2[i])));
    let residual = or_failed(residual);
    let solution = |i: usize| TorsionSolution {
        theta: [theta1[i], theta2[i]],
        residual: residual[i],
        converged: (valid[i] != 0.0) & (exact[i] != 0.0),
        iterations: 0,
    };
    [solution(0), solution(1), solution(2), solution(3)]
}
