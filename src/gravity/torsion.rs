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
use crate::topology::Topology;

/// Which method solves the 2 × 2 torsion system.
#[derive(
    Clone,
    Copy,
    Debug,
    PartialEq,
    Eq,
    Hash,
    Default,
    clap::ValueEnum,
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
fn cmul(a: DVec2, b: DVec2) -> DVec2 {
    DVec2::new(a.x * b.x - a.y * b.y, a.x * b.y + a.y * b.x)
}

#[inline]
fn conj(a: DVec2) -> DVec2 {
    DVec2::new(a.x, -a.y)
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
    pub u: DVec2,
    pub v: DVec2,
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
    pub fn residual(&self, theta: [f64; 2]) -> f64 {
        self.defect(theta).length()
    }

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
    /// Computed in unit complex numbers (`Rot(θ) x` is `x e^{−iθ}`), so each candidate
    /// costs two `atan2` and no other transcendental function.
    pub fn solve_closed(&self) -> TorsionSolution {
        let (lu, lv, lw) = (self.u.length(), self.v.length(), self.w.length());
        if !(lv > 0.0 && lw > 0.0 && lu > 0.0 && (lu + lv + lw).is_finite()) {
            return TorsionSolution::FAILED;
        }
        let c = (lu * lu - lw * lw - lv * lv) / (2.0 * lw * lv);
        // Beyond rounding (a few ulps of c) there is no exact root.
        let exact = c.abs() <= 1.0 + 1e-12;
        let c = c.clamp(-1.0, 1.0);
        let sin_alpha = (1.0 - c * c).max(0.0).sqrt();
        // e^{i(φ_v − φ_w)}
        let base = cmul(self.v / lv, conj(self.w / lw));
        let (s1, c1) = self.reference[0].sin_cos();
        let (s2, c2) = self.reference[1].sin_cos();
        let (ref1, ref2) = (DVec2::new(c1, -s1), DVec2::new(c2, -s2)); // e^{−i ref}
        let mut best = (f64::INFINITY, [0.0; 2], DVec2::ZERO, DVec2::ZERO);
        for sign in [-1.0, 1.0] {
            // θ2 = φ_v − φ_w + sign α; Rot(θ2) v = v e^{−iθ2}.
            let e2 = cmul(base, DVec2::new(c, sign * sin_alpha));
            let q = self.w + cmul(self.v, conj(e2));
            // θ1 = φ_u − φ(q).
            let e1 = cmul(self.u, conj(q));
            let d1 = polar(cmul(e1, ref1));
            let d2 = polar(cmul(e2, ref2));
            let distance = d1 * d1 + d2 * d2;
            if distance < best.0 {
                best = (distance, [d1, d2], e1, e2);
            }
        }
        let (_, [d1, d2], e1, e2) = best;
        let theta = [wrap(self.reference[0] + d1), wrap(self.reference[1] + d2)];
        let e1 = e1.normalize_or_zero();
        let defect = cmul(self.u, conj(e1)) - cmul(self.v, conj(e2)) - self.w;
        TorsionSolution {
            theta,
            residual: defect.length(),
            converged: exact,
            iterations: 0,
        }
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

/// A cell's torsion system under a labelling, with the faces across its right and top
/// edges.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CellSystem {
    pub problem: TorsionProblem,
    /// The face across the right edge (n+1) and its local index of that edge.
    pub right: (usize, usize),
    /// The face across the top edge (n+2) and its local index of that edge.
    pub top: (usize, usize),
}

/// Assembles the torsion system of face `f` with start edge `s`: `u` is the right edge
/// D − B in the right neighbour's frame, `v` the top edge D − C in the top neighbour's
/// frame, `w = C − B` in `f`'s frame. `None` when either neighbour is missing (boundary).
pub fn cell_system(
    topo: &Topology,
    positions: &[DVec3],
    frames: &[Frame],
    f: usize,
    orientation: Orientation,
    s: usize,
) -> Option<CellSystem> {
    cell_system_with(topo, positions, frames, f, orientation, s, None)
}

/// The Levi-Civita reference angle of the link f ← g for a vector `edge` along their
/// shared edge: `wrap(angle of edge in g's frame − angle in f's frame)` (either direction
/// of the edge gives the same angle).
#[inline]
pub fn link_reference(own: &Frame, other: &Frame, edge: DVec3) -> f64 {
    polar(cmul(other.project(edge), conj(own.project(edge))))
}

/// As [`cell_system`], with the two reference angles given when the caller has them.
pub fn cell_system_with(
    topo: &Topology,
    positions: &[DVec3],
    frames: &[Frame],
    f: usize,
    orientation: Orientation,
    s: usize,
    reference: Option<[f64; 2]>,
) -> Option<CellSystem> {
    let right = topo.across(f, orientation.edge(s, Direction::Right))?;
    let top = topo.across(f, orientation.edge(s, Direction::Top))?;
    let cell = Cell::new(positions, &topo.faces[f], orientation, s);
    let (own, fr, ft) = (&frames[f], &frames[right.0], &frames[top.0]);
    let right_edge = cell.d - cell.b;
    let top_edge = cell.d - cell.c;
    let u = fr.project(right_edge);
    let v = ft.project(top_edge);
    let w = own.project(cell.c - cell.b);
    let reference = reference.unwrap_or_else(|| {
        [
            link_reference(own, fr, right_edge),
            link_reference(own, ft, top_edge),
        ]
    });
    Some(CellSystem {
        problem: TorsionProblem { u, v, w, reference },
        right,
        top,
    })
}
