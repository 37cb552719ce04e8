//! Lattice vectors, frames and the zweibein (METHOD §3).
//!
//! A cell's corners under a labelling are A (bottom-left), B (bottom-right), D (top-right)
//! and C (top-left); the lower triangle is (A, B, C), with lattice vectors `E1 = B − A`
//! (along n1) and `E2 = C − A` (along n2). The zweibein components are `e_μ^a = E_μ · t_a`
//! in the face's frame (t1, t2) and the metric is `g_μν = E_μ · E_ν`.

use glam::{DVec2, DVec3};
use rayon::prelude::*;

use super::labelling::{Labelling, Orientation};
use crate::topology::{FaceData, Topology};

/// An orthonormal tangent frame of a face; `t1 × t2` is its normal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// The first tangent vector.
    pub t1: DVec3,
    /// The second tangent vector.
    pub t2: DVec3,
}

impl Frame {
    /// A frame of NaNs: what a degenerate face gets, so every quantity built on it is NaN.
    pub const NAN: Frame = Frame {
        t1: DVec3::NAN,
        t2: DVec3::NAN,
    };

    /// The unit normal `t1 × t2`.
    pub fn normal(&self) -> DVec3 {
        self.t1.cross(self.t2)
    }

    /// Components of a 3D vector in this frame: `(x · t1, x · t2)` (the projection onto
    /// the frame's plane).
    #[inline]
    pub fn project(&self, x: DVec3) -> DVec2 {
        DVec2::new(x.dot(self.t1), x.dot(self.t2))
    }

    /// The paper's "simplest choice", the triangular gauge `e_2^1 = 0`:
    /// `N = unit(E1 × E2)`, `t2 = unit(E2)`, `t1 = t2 × N`. `None` when E1 ∥ E2.
    pub fn triangular_gauge(e1: DVec3, e2: DVec3) -> Option<Frame> {
        let n = e1.cross(e2).try_normalize()?;
        let t2 = e2.try_normalize()?;
        Some(Frame {
            t1: t2.cross(n),
            t2,
        })
    }

    /// The labelling-independent frame of a quad (holonomy method, METHOD §6): normal =
    /// unit of the cross product of the diagonals, `t1` = local edge 0 projected onto the
    /// plane, `t2 = N × t1`.
    #[inline]
    pub fn of_quad(p: [DVec3; 4]) -> Option<Frame> {
        let n = crate::geometry::quad_normal(&p).try_normalize()?;
        let e0 = p[1] - p[0];
        let t1 = (e0 - e0.dot(n) * n).try_normalize()?;
        Some(Frame {
            t1,
            t2: n.cross(t1),
        })
    }
}

/// A cell's four corner positions under a labelling.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cell {
    /// Bottom-left.
    pub a: DVec3,
    /// Bottom-right.
    pub b: DVec3,
    /// Top-right.
    pub d: DVec3,
    /// Top-left.
    pub c: DVec3,
}

impl Cell {
    /// The corners of quad `face` for start edge `s` and the given orientation.
    #[inline]
    pub fn new(positions: &[DVec3], face: &[u32; 4], orientation: Orientation, s: usize) -> Cell {
        // Written out: an array's `map` here is left out of line in hot loops (measured).
        let [a, b, d, c] = orientation.corners(s);
        let at = |k: usize| positions[face[k] as usize];
        Cell {
            a: at(a),
            b: at(b),
            d: at(d),
            c: at(c),
        }
    }
    /// `E1 = B − A`, along n1.
    pub fn e1(&self) -> DVec3 {
        self.b - self.a
    }
    /// `E2 = C − A`, along n2.
    pub fn e2(&self) -> DVec3 {
        self.c - self.a
    }
    /// `|E1 × E2|`, the area of the parallelogram on the lower triangle (the paper's
    /// ℓ1 ℓ2 per cell).
    pub fn area(&self) -> f64 {
        self.e1().cross(self.e2()).length()
    }
}

/// The zweibein `e_μ^a` of a cell: `e[μ][a]` with μ, a ∈ {0, 1} for 1, 2.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Zweibein {
    /// `e[μ][a]`.
    pub e: [[f64; 2]; 2],
}

impl Zweibein {
    /// `e_μ^a = E_μ · t_a`.
    pub fn new(frame: &Frame, e1: DVec3, e2: DVec3) -> Zweibein {
        let (p1, p2) = (frame.project(e1), frame.project(e2));
        Zweibein {
            e: [[p1.x, p1.y], [p2.x, p2.y]],
        }
    }

    /// The metric `g_μν = e_μ^a e_ν^a`.
    pub fn metric(&self) -> [[f64; 2]; 2] {
        let e = &self.e;
        let g = |m: usize, n: usize| e[m][0] * e[n][0] + e[m][1] * e[n][1];
        [[g(0, 0), g(0, 1)], [g(1, 0), g(1, 1)]]
    }

    /// The paper's zweibein in the global (x, y) chart, from the normal
    /// `n = (α, β, γ) = AB × AC` with `ᾱ = α/γ`, `β̄ = β/γ`:
    /// `e_1 = (sqrt((1+ᾱ²+β̄²)/(1+β̄²)), ᾱβ̄/sqrt(1+β̄²))`, `e_2 = (0, sqrt(1+β̄²))`.
    /// On a height field sampled on an axis-aligned grid of step h (n1 ∥ x, n2 ∥ y) it
    /// equals `E_μ / h` in the triangular-gauge frame. `None` where the surface turns
    /// vertical (|γ| ≤ 1e-12 |n|), where the chart means nothing.
    pub fn in_xy_chart(a: DVec3, b: DVec3, c: DVec3) -> Option<Zweibein> {
        let n = (b - a).cross(c - a);
        if !(n.z.abs() > 1e-12 * n.length()) {
            return None;
        }
        let (al, be) = (n.x / n.z, n.y / n.z);
        let q = (1.0 + be * be).sqrt();
        Some(Zweibein {
            e: [
                [
                    ((1.0 + al * al + be * be) / (1.0 + be * be)).sqrt(),
                    al * be / q,
                ],
                [0.0, q],
            ],
        })
    }

    /// The paper's chart metric `g = [[1+ᾱ², ᾱβ̄], [ᾱβ̄, 1+β̄²]]`, for the same inputs.
    pub fn xy_chart_metric(a: DVec3, b: DVec3, c: DVec3) -> Option<[[f64; 2]; 2]> {
        let n = (b - a).cross(c - a);
        if !(n.z.abs() > 1e-12 * n.length()) {
            return None;
        }
        let (al, be) = (n.x / n.z, n.y / n.z);
        Some([[1.0 + al * al, al * be], [al * be, 1.0 + be * be]])
    }
}

/// Each face's triangular-gauge frame from its own labelling (paper method). Degenerate
/// lower triangles get [`Frame::NAN`].
pub fn paper_frames(
    topo: &Topology,
    positions: &[DVec3],
    labelling: &Labelling,
) -> FaceData<Frame> {
    let frames: Vec<Frame> = topo
        .faces
        .par_iter()
        .zip(labelling.cells.par_iter())
        .map(|(face, label)| {
            paper_frame(
                positions,
                face,
                labelling.orientation,
                label.start_edge as usize,
            )
        })
        .collect();
    frames.into()
}

/// One face's triangular-gauge frame for start edge `s` ([`paper_frames`]' entry for a
/// face labelled so).
#[inline]
pub fn paper_frame(
    positions: &[DVec3],
    face: &[u32; 4],
    orientation: Orientation,
    s: usize,
) -> Frame {
    let cell = Cell::new(positions, face, orientation, s);
    Frame::triangular_gauge(cell.e1(), cell.e2()).unwrap_or(Frame::NAN)
}

/// Each face's labelling-independent frame (holonomy method).
pub fn quad_frames(topo: &Topology, positions: &[DVec3]) -> FaceData<Frame> {
    let frames: Vec<Frame> = topo
        .faces
        .par_iter()
        .map(|face| Frame::of_quad(face.map(|v| positions[v as usize])).unwrap_or(Frame::NAN))
        .collect();
    frames.into()
}
