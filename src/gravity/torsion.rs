//! The torsion condition and its solution per cell (METHOD §4).
//!
//! With `Rot(θ) = [[cos θ, sin θ], [−sin θ, cos θ]]` acting on component vectors (it
//! lowers a polar angle by θ), the no-torsion condition at cell n is
//! `Rot(θ1) u = w + Rot(θ2) v` with `u = e_2(n+1)` (the right edge in n+1's frame),
//! `v = e_1(n+2)` (the top edge in n+2's frame) and `w = e_2(n) − e_1(n)`: quad n closes when
//! its right and top edges are carried from the neighbours' frames into its own.
//! `θ1 = θ_{n←n+1}`, `θ2 = θ_{n←n+2}` are the link angles `ℓ^μ ω_μ(n)`.

use glam::{DVec2, DVec3};

use super::labelling::{Direction, Orientation};
use super::zweibein::{Cell, Frame};
use crate::topology::{FaceData, FaceId, Topology};

/// Which method solves the 2 × 2 torsion system.
#[derive(
    Clone,
    Copy,
    Debug,
    PartialEq,
    Eq,
    Hash,
    Default,
    serde::Serialize,
    serde::Deserialize,
    PartialOrd,
    Ord,
)]
#[serde(rename_all = "lowercase")]
pub enum Solver {
    /// The closed form with the Levi-Civita root choice (least squares when no exact root).
    #[default]
    Closed,
    /// Newton's method from the Levi-Civita reference angles (as the paper's nleqslv).
    Newton,
}

/// Newton iterations at most; converged cells need 3–6.
pub const NEWTON_MAX_ITERATIONS: usize = 40;

/// `Rot(θ) x`: lowers the polar angle of `x` by θ.
#[inline]
pub fn rot(theta: f64, x: DVec2) -> DVec2 {
    let (s, c) = theta.sin_cos();
    DVec2::new(c * x.x + s * x.y, -s * x.x + c * x.y)
}

/// `e^{iθ}` as a 2D vector.
#[inline]
fn unit(theta: f64) -> DVec2 {
    let (s, c) = theta.sin_cos();
    DVec2::new(c, s)
}

/// `d/dθ Rot(θ) x`.
#[inline]
fn rot_derivative(theta: f64, x: DVec2) -> DVec2 {
    let (s, c) = theta.sin_cos();
    DVec2::new(-s * x.x + c * x.y, -c * x.x - s * x.y)
}

/// An angle wrapped to (−π, π].
#[inline]
pub fn wrap(x: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    if x > -PI && x <= PI {
        return x;
    }
    let y = x - TAU * (x / TAU).round();
    if y > PI {
        y - TAU
    } else if y <= -PI {
        y + TAU
    } else {
        y
    }
}

/// Complex product of 2D vectors read as complex numbers.
#[inline]
pub(crate) fn cmul(a: DVec2, b: DVec2) -> DVec2 {
    DVec2::new(a.x * b.x - a.y * b.y, a.x * b.y + a.y * b.x)
}

#[inline]
pub(crate) fn conj(a: DVec2) -> DVec2 {
    DVec2::new(a.x, -a.y)
}

/// Polar angle to within 3e-4 rad, without `atan2`: a polynomial on [0, 1] and the
/// octant symmetries. Only for choosing between candidates, never for a result.
#[inline]
fn fast_polar(p: DVec2) -> f64 {
    use std::f64::consts::{FRAC_PI_2, PI};
    let (ax, ay) = (p.x.abs(), p.y.abs());
    let (lo, hi) = (ax.min(ay), ax.max(ay));
    if hi == 0.0 {
        return 0.0;
    }
    let a = lo / hi;
    let s = a * a;
    let mut r = (((-0.0464964749 * s + 0.15931422) * s - 0.327622764) * s) * a + a;
    if ay > ax {
        r = FRAC_PI_2 - r;
    }
    if p.x < 0.0 {
        r = PI - r;
    }
    if p.y < 0.0 {
        -r
    } else {
        r
    }
}

/// Polar angle of a 2D vector.
#[inline]
pub fn polar(x: DVec2) -> f64 {
    x.y.atan2(x.x)
}

/// One cell's torsion system `Rot(θ1) u = w + Rot(θ2) v` with the Levi-Civita reference
/// angles used to choose the root.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TorsionProblem {
    /// The right edge `D − B` in the right neighbour's frame.
    pub u: DVec2,
    /// The top edge `D − C` in the top neighbour's frame.
    pub v: DVec2,
    /// The edge `C − B` in the cell's own frame.
    pub w: DVec2,
    /// `(θ1ref, θ2ref)`: for each link f ← g across shared edge s,
    /// `wrap(angle of s in g's frame − angle of s in f's frame)`.
    pub reference: [f64; 2],
}

/// A solution of one torsion system.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TorsionSolution {
    /// `(θ1, θ2)`, wrapped to (−π, π].
    pub theta: [f64; 2],
    /// `|Rot(θ1) u − Rot(θ2) v − w|`.
    pub residual: f64,
    /// False when the system has no exact root (closed form: least squares) or Newton did
    /// not converge.
    pub converged: bool,
    /// Newton iterations taken (0 for the closed form).
    pub iterations: u32,
}

impl TorsionSolution {
    /// Whether the angles may be used: finite and, for Newton, converged (the closed
    /// form's least-squares answer where no exact root exists is used, as METHOD says).
    pub fn usable(&self, solver: Solver) -> bool {
        self.theta.iter().all(|t| t.is_finite()) && (solver == Solver::Closed || self.converged)
    }

    /// No solution (NaN angles, not converged).
    pub const FAILED: TorsionSolution = TorsionSolution {
        theta: [f64::NAN, f64::NAN],
        residual: f64::NAN,
        converged: false,
        iterations: 0,
    };
}

impl TorsionProblem {
    /// `F(θ) = Rot(θ1) u − Rot(θ2) v − w`.
    #[inline]
    pub fn defect(&self, theta: [f64; 2]) -> DVec2 {
        rot(theta[0], self.u) - rot(theta[1], self.v) - self.w
    }

    #[inline]
    /// `|F(θ)|`, the torsion residual.
    pub fn residual(&self, theta: [f64; 2]) -> f64 {
        self.defect(theta).length()
    }

    /// The solution by `solver`.
    pub fn solve(&self, solver: Solver) -> TorsionSolution {
        match solver {
            Solver::Closed => self.solve_closed(),
            Solver::Newton => self.solve_newton(None),
        }
    }

    /// Closed form: rotations keep length, so
    /// `cos(φ_v − φ_w − θ2) = c = (|u|² − |w|² − |v|²) / (2 |w| |v|)`, giving
    /// `θ2 = φ_v − φ_w ∓ acos c` and `θ1 = φ_u − φ(w + Rot(θ2) v)`; of the two pairs the one
    /// nearest the reference angles is the continuum branch. `|c| > 1` (no exact root) is
    /// clamped, which is the least-squares solution.
    ///
    /// Computed in unit complex numbers (`Rot(θ) x` is `x e^{−iθ}`); the chosen pair costs
    /// two `atan2`, the choice a cheap approximation (exact on near ties).
    pub fn solve_closed(&self) -> TorsionSolution {
        self.solve_closed_from(self.reference.map(unit))
    }

    /// [`TorsionProblem::solve_closed`] with the references also given as the unit complex
    /// numbers `e^{i ref}` they were measured as (no sine and cosine of the angles).
    pub fn solve_closed_from(&self, units: [DVec2; 2]) -> TorsionSolution {
        match self.solve_closed_offsets(units) {
            Some(ClosedOffsets {
                offsets: d,
                residual,
                exact,
            }) => TorsionSolution {
                theta: [
                    wrap(self.reference[0] + d[0]),
                    wrap(self.reference[1] + d[1]),
                ],
                residual,
                converged: exact,
                iterations: 0,
            },
            None => TorsionSolution::FAILED,
        }
    }

    /// The closed form relative to references given as unit complex numbers `e^{i ref}`
    /// (the `reference` angles are not read). `None` when `u`, `v` or `w` vanishes.
    pub fn solve_closed_offsets(&self, reference: [DVec2; 2]) -> Option<ClosedOffsets> {
        Sides::of(self.u, self.v, self.w).closed_offsets(reference)
    }

    /// Newton's method on the 2 × 2 system from the reference angles. `history`, when
    /// given, receives the residual before each iteration and after the last.
    pub fn solve_newton(&self, mut history: Option<&mut Vec<f64>>) -> TorsionSolution {
        let scale = self.u.length() + self.v.length() + self.w.length();
        if !(scale > 0.0) || !scale.is_finite() {
            return TorsionSolution::FAILED;
        }
        // Converged when the defect is at rounding level for the cell's size.
        let tolerance = 4.0 * f64::EPSILON * scale;
        let mut theta = self.reference;
        let mut f = self.defect(theta);
        let mut iterations = 0u32;
        let mut converged = false;
        loop {
            let r = f.length();
            if let Some(h) = history.as_deref_mut() {
                h.push(r);
            }
            if r <= tolerance {
                converged = true;
                break;
            }
            if iterations as usize >= NEWTON_MAX_ITERATIONS {
                break;
            }
            let j0 = rot_derivative(theta[0], self.u);
            let j1 = -rot_derivative(theta[1], self.v);
            let det = j0.x * j1.y - j1.x * j0.y;
            if !(det.abs() > 1e-300) {
                break;
            }
            let d0 = -(j1.y * f.x - j1.x * f.y) / det;
            let d1 = -(-j0.y * f.x + j0.x * f.y) / det;
            theta = [theta[0] + d0, theta[1] + d1];
            f = self.defect(theta);
            iterations += 1;
            // A step at rounding level: nothing more to gain.
            if d0.abs().max(d1.abs()) < 1e-15 {
                let r = f.length();
                if let Some(h) = history.as_deref_mut() {
                    h.push(r);
                }
                converged = r <= 1e3 * tolerance;
                break;
            }
        }
        let theta = [wrap(theta[0]), wrap(theta[1])];
        TorsionSolution {
            theta,
            residual: self.residual(theta),
            converged,
            iterations,
        }
    }
}

/// A torsion system's three vectors with their lengths and directions: what the closed
/// form needs, and what the four solves of a face share (each edge vector serves two).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sides {
    /// `u`, `|u|`.
    pub u: (DVec2, f64),
    /// `v`, `|v|`, `v / |v|`.
    pub v: (DVec2, f64, DVec2),
    /// `w`, `|w|`, `w / |w|`.
    pub w: (DVec2, f64, DVec2),
}

impl Sides {
    /// A vector with its length and direction (NaN or infinite where it vanishes).
    #[inline]
    pub fn measure(x: DVec2) -> (DVec2, f64, DVec2) {
        let l = x.length();
        (x, l, x / l)
    }

    /// The sides of `Rot(θ1) u = w + Rot(θ2) v`.
    #[inline]
    pub fn of(u: DVec2, v: DVec2, w: DVec2) -> Sides {
        let (u, lu, _) = Sides::measure(u);
        Sides {
            u: (u, lu),
            v: Sides::measure(v),
            w: Sides::measure(w),
        }
    }

    /// The closed form's root nearest the references (given as unit complex numbers
    /// `e^{i ref}`), as complex numbers; `None` when `u`, `v` or `w` vanishes.
    #[inline]
    pub fn closed_choice(&self, reference: [DVec2; 2]) -> Option<ClosedChoice> {
        let ((u, lu), (v, lv, v_unit), (w, lw, w_unit)) = (self.u, self.v, self.w);
        if !(lv > 0.0 && lw > 0.0 && lu > 0.0 && (lu + lv + lw).is_finite()) {
            return None;
        }
        let c = (lu * lu - lw * lw - lv * lv) / (2.0 * lw * lv);
        // Beyond rounding (a few ulps of c) there is no exact root.
        let exact = c.abs() <= 1.0 + 1e-12;
        let c = c.clamp(-1.0, 1.0);
        let sin_alpha = (1.0 - c * c).max(0.0).sqrt();
        // e^{i(φ_v − φ_w)}
        let base = cmul(v_unit, conj(w_unit));
        let (ref1, ref2) = (conj(reference[0]), conj(reference[1])); // e^{−i ref}
                                                                     // The two candidate pairs, as unit complex numbers e^{iθ1} (unnormalised) and e^{iθ2}.
        let candidate = |sign: f64| {
            // θ2 = φ_v − φ_w + sign α; Rot(θ2) v = v e^{−iθ2}.
            let e2 = cmul(base, DVec2::new(c, sign * sin_alpha));
            let q = w + cmul(v, conj(e2));
            // θ1 = φ_u − φ(q).
            (cmul(u, conj(q)), e2)
        };
        let (a, b) = (candidate(-1.0), candidate(1.0));
        let offsets = |(e1, e2): (DVec2, DVec2), angle: fn(DVec2) -> f64| {
            [angle(cmul(e1, ref1)), angle(cmul(e2, ref2))]
        };
        let distance = |d: [f64; 2]| d[0] * d[0] + d[1] * d[1];
        // Choose with a cheap arctangent (error < 3e-4 rad, so < 4e-3 in a distance d1² + d2²
        // with |d| ≤ π); only a near tie needs the exact one.
        let (da, db) = (
            distance(offsets(a, fast_polar)),
            distance(offsets(b, fast_polar)),
        );
        let first = if (da - db).abs() > 1e-2 {
            da < db
        } else {
            distance(offsets(a, polar)) <= distance(offsets(b, polar))
        };
        let (e1, e2) = if first { a } else { b };
        let offsets = [cmul(e1, ref1), cmul(e2, ref2)];
        let e1 = e1.normalize_or_zero();
        let defect = cmul(u, conj(e1)) - cmul(v, conj(e2)) - w;
        Some(ClosedChoice {
            offsets,
            residual: defect.length(),
            exact,
        })
    }

    /// [`TorsionProblem::solve_closed_offsets`] on these sides.
    #[inline]
    pub fn closed_offsets(&self, reference: [DVec2; 2]) -> Option<ClosedOffsets> {
        let c = self.closed_choice(reference)?;
        Some(ClosedOffsets {
            offsets: c.offsets.map(polar),
            residual: c.residual,
            exact: c.exact,
        })
    }
}

/// The closed form's chosen root before any angle is taken.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClosedChoice {
    /// `e^{i(θ − ref)}` of each link angle, unnormalised: their polar angles are the
    /// offsets from the references.
    pub offsets: [DVec2; 2],
    /// `|Rot(θ1) u − Rot(θ2) v − w|`.
    pub residual: f64,
    /// Whether the root is exact (else the least-squares pair).
    pub exact: bool,
}

/// The closed form's answer relative to the reference angles.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClosedOffsets {
    /// The chosen pair's `wrap(θ − ref)`.
    pub offsets: [f64; 2],
    /// `|Rot(θ1) u − Rot(θ2) v − w|`.
    pub residual: f64,
    /// Whether the root is exact (else the least-squares pair).
    pub exact: bool,
}

/// A cell of the lattice: a face, the orientation of `+n1 → +n2` and the face's local edge
/// on the cell's bottom (−n2) side.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CellAt {
    /// The face.
    pub face: FaceId,
    /// Which way `+n1 → +n2` turns.
    pub orientation: Orientation,
    /// The face's local edge on the cell's bottom (−n2) side, 0–3.
    pub start_edge: usize,
}

/// A cell's torsion system under a labelling, with the faces across its right and top
/// edges.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CellSystem {
    /// The torsion system.
    pub problem: TorsionProblem,
    /// The face across the right edge (n+1) and its local index of that edge.
    pub right: (FaceId, usize),
    /// The face across the top edge (n+2) and its local index of that edge.
    pub top: (FaceId, usize),
    /// The references as unit complex numbers `e^{i ref}`, as measured (the angles in
    /// `problem` are their polar angles).
    pub reference_unit: [DVec2; 2],
    /// The closed form's solution, found with the system: its two references and two
    /// offsets are the four lanes of one arctangent (the holonomy method's four-lane one,
    /// within two ulps of the C library's).
    pub closed: TorsionSolution,
}

impl CellSystem {
    /// The solution by `solver`: the closed form's from the measured unit references, or
    /// Newton's from the reference angles.
    pub fn solve(&self, solver: Solver) -> TorsionSolution {
        match solver {
            Solver::Closed => self.closed,
            Solver::Newton => self.problem.solve_newton(None),
        }
    }
}

/// Assembles the torsion system of the cell `at`: `u` is the right edge D − B in the right
/// neighbour's frame, `v` the top edge D − C in the top neighbour's frame, `w = C − B` in
/// the face's own frame. `None` when either neighbour is missing (boundary).
pub fn cell_system(
    topo: &Topology,
    positions: &[DVec3],
    frames: &FaceData<Frame>,
    at: CellAt,
) -> Option<CellSystem> {
    cell_system_with(topo, positions, |g| frames[g], at)
}

/// The Levi-Civita reference angle of the link f ← g for a vector `edge` along their
/// shared edge: `wrap(angle of edge in g's frame − angle in f's frame)` (either direction
/// of the edge gives the same angle).
#[inline]
pub fn link_reference(own: &Frame, other: &Frame, edge: DVec3) -> f64 {
    polar(link_reference_unit(own, other, edge))
}

/// [`link_reference`] as the unit complex number `e^{i ref}` (no trigonometry). The link
/// the other way gives exactly the conjugate.
#[inline]
pub fn link_reference_unit(own: &Frame, other: &Frame, edge: DVec3) -> DVec2 {
    cmul(other.project(edge), conj(own.project(edge))).normalize_or(DVec2::NAN)
}

/// As [`cell_system`], each face's frame given by `frame` (made when asked, where only a
/// few cells need them).
pub fn cell_system_with(
    topo: &Topology,
    positions: &[DVec3],
    frame: impl Fn(FaceId) -> Frame,
    at: CellAt,
) -> Option<CellSystem> {
    let CellAt {
        face: f,
        orientation,
        start_edge: s,
    } = at;
    let right = topo.across(f, orientation.edge(s, Direction::Right))?;
    let top = topo.across(f, orientation.edge(s, Direction::Top))?;
    let cell = Cell::new(positions, &topo.faces[f], orientation, s);
    let (own, fr, ft) = (&frame(f), &frame(right.0), &frame(top.0));
    let right_edge = cell.d - cell.b;
    let top_edge = cell.d - cell.c;
    let u = fr.project(right_edge);
    let v = ft.project(top_edge);
    let w = own.project(cell.c - cell.b);
    let reference_unit = [
        link_reference_unit(own, fr, right_edge),
        link_reference_unit(own, ft, top_edge),
    ];
    let choice = Sides::of(u, v, w).closed_choice(reference_unit);
    let [o1, o2] = choice.map_or([DVec2::NAN; 2], |c| c.offsets);
    let [r1, r2] = reference_unit;
    // The references' angles and the offsets', in one four-lane arctangent.
    let angle = super::lanes::atan2([r1.y, r2.y, o1.y, o2.y], [r1.x, r2.x, o1.x, o2.x]);
    let reference = [angle[0], angle[1]];
    let closed = match choice {
        Some(c) => TorsionSolution {
            theta: [wrap(angle[0] + angle[2]), wrap(angle[1] + angle[3])],
            residual: c.residual,
            converged: c.exact,
            iterations: 0,
        },
        None => TorsionSolution::FAILED,
    };
    Some(CellSystem {
        problem: TorsionProblem { u, v, w, reference },
        right,
        top,
        reference_unit,
        closed,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_polar_is_within_its_stated_error() {
        let mut worst = 0.0f64;
        for i in 0..100_000 {
            let t = -std::f64::consts::PI + std::f64::consts::TAU * i as f64 / 100_000.0;
            let r = 0.3 + (i % 7) as f64;
            let p = DVec2::new(r * t.cos(), r * t.sin());
            worst = worst.max((fast_polar(p) - polar(p)).abs());
        }
        assert!(worst < 3e-4, "{worst}");
    }
}
