//! The discrete-gravity engine (METHOD §2–6): labelling, zweibein, torsion, curvature.
//!
//! The flow is `labelling → zweibein (frames) → torsion → curvature`; each module takes the
//! previous one's output. [`paper`] is the paper's first-order method (§5), [`holonomy`]
//! the labelling-independent second-order variant (§6), [`mod@reference`] the classical angle
//! defect and the exact curvature of built-in surfaces.

pub mod baseline;
mod four;
pub mod holonomy;
pub mod holonomy2;
pub mod invariants;
pub mod labelling;
mod lanes;
pub mod paper;
mod paper_lanes;
pub mod reference;
pub mod reliability;
pub mod story;
pub mod torsion;
pub mod zweibein;

use std::f64::consts::TAU;

pub use labelling::{Labelling, Orientation};
pub use torsion::Solver;

use rayon::prelude::*;

use crate::progress::{Cancelled, Chunks, Progress, Silent, Stage, CHUNK};
use crate::topology::{FaceData, VertexData};

/// How curvature is computed.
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
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// The paper's method: one torsion solve per cell, R = 4 sin(Φ/2)/A (first order).
    Paper,
    /// Vertex holonomy from four symmetric torsion solves per face (second order).
    #[default]
    Holonomy,
    /// Holonomy divided by the region it measures (the polygon of the faces' normal
    /// points): consistent at any valence and on skewed cells (issue 12).
    #[serde(rename = "holonomy-2")]
    Holonomy2,
    /// The classical angle defect on the quads split along their shorter diagonal, with
    /// Meyer's mixed-Voronoi areas (as libigl computes it).
    AngleDefect,
    /// Least-squares quadric over the 2-ring in the tangent plane (as libigl's
    /// `principal_curvature`).
    Quadric,
    /// The angle defect from the quads' own (non-planar) corner angles over the centroid
    /// dual cells; does not converge on curved quad meshes, kept for comparison.
    QuadAngleDefect,
    /// The exact curvature of a built-in surface (mean of its corners).
    Exact,
}

impl Method {
    /// Its name on the command line and in exports.
    pub fn name(self) -> &'static str {
        match self {
            Method::Paper => "paper",
            Method::Holonomy => "holonomy",
            Method::Holonomy2 => "holonomy-2",
            Method::AngleDefect => "angle-defect",
            Method::Quadric => "quadric",
            Method::QuadAngleDefect => "quad-angle-defect",
            Method::Exact => "exact",
        }
    }

    /// One line on what the method computes (the viewer's tooltips; the CLI's help says the
    /// same from the variants' doc comments).
    pub fn describe(self) -> &'static str {
        match self {
            Method::Paper => {
                "The paper's method: one torsion solve per cell, R = 4 sin(Φ/2)/A (first order)"
            }
            Method::Holonomy => {
                "Vertex holonomy from four symmetric torsion solves per face (second order)"
            }
            Method::Holonomy2 => {
                "Holonomy divided by the region it measures: consistent at any valence and on \
                 skewed cells"
            }
            Method::AngleDefect => {
                "The classical angle defect on the quads split along their shorter diagonal, \
                 with Meyer's mixed-Voronoi areas (as libigl computes it)"
            }
            Method::Quadric => {
                "Least-squares quadric over the 2-ring in the tangent plane (as libigl's \
                 principal_curvature)"
            }
            Method::QuadAngleDefect => {
                "The angle defect from the quads' own corner angles over the centroid dual \
                 cells (does not converge on curved quad meshes; for comparison)"
            }
            Method::Exact => "The exact curvature of a built-in surface (mean of its corners)",
        }
    }
}

/// Why a face has no curvature value (its R and K are NaN).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Undefined {
    /// A neighbour the stencil needs is missing (the face is at or next to the boundary).
    Boundary,
    /// The lattice assumption fails: the plaquette does not close (the vertex it turns
    /// around does not have four faces), or a face of the stencil (the cell, n+1, n+2 and
    /// the neighbours their torsion cells use) has an interior vertex of valence ≠ 4.
    IrregularPlaquette,
    /// A torsion solve had no finite (or, with Newton, no converged) solution.
    SolverFailure,
}

impl Undefined {
    /// Every reason, in the order reports list them.
    pub const ALL: [Undefined; 3] = [
        Undefined::Boundary,
        Undefined::IrregularPlaquette,
        Undefined::SolverFailure,
    ];
    /// Its name in reports.
    pub fn name(self) -> &'static str {
        match self {
            Undefined::Boundary => "boundary",
            Undefined::IrregularPlaquette => "irregular-plaquette",
            Undefined::SolverFailure => "solver-failure",
        }
    }
}

/// Per-face results, one [`FaceData`] per quantity (kept apart so that each can be coloured,
/// exported or summed as a slice).
#[derive(Clone, Debug, Default)]
pub struct FaceValues {
    /// `θ1 = θ_{n←n+1}` across the face's own right edge (under the labelling).
    pub theta1: FaceData<f64>,
    /// `θ2 = θ_{n←n+2}` across the face's own top edge.
    pub theta2: FaceData<f64>,
    /// Largest torsion residual of the face's own solve(s).
    pub residual: FaceData<f64>,
    /// Newton iterations of the face's own solve(s) (0 for the closed form).
    pub iterations: FaceData<u32>,
    /// Plaquette holonomy Φ (paper method; NaN for the vertex-based methods).
    pub phi: FaceData<f64>,
    /// Scalar curvature R = 2K.
    pub r: FaceData<f64>,
    /// Gaussian curvature K.
    pub k: FaceData<f64>,
    /// Why R and K are NaN, where they are.
    pub undefined: FaceData<Option<Undefined>>,
}

impl FaceValues {
    /// `n` faces with every value NaN (iterations 0) and none yet marked undefined: what a
    /// method starts from before it fills in the faces it defines.
    pub fn undefined(n: usize) -> FaceValues {
        FaceValues::par_rows(n, Stage::Curvature, &Silent, |_| FaceRow::UNDEFINED)
            .expect("Silent never cancels")
    }

    /// Face `i`'s values `f(i)` for every face, in parallel chunks (progress of `stage`,
    /// stopping early when cancelled), each value written to its column where it is
    /// computed: no column filled first and written again, no pass per column.
    pub(crate) fn par_rows(
        n: usize,
        stage: Stage,
        progress: &dyn Progress,
        f: impl Fn(usize) -> FaceRow + Sync,
    ) -> Result<FaceValues, Cancelled> {
        let mut c = (
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
        );
        let chunks = Chunks::new(n, stage, progress);
        (
            c.0.spare_capacity_mut()[..n].par_chunks_mut(CHUNK),
            c.1.spare_capacity_mut()[..n].par_chunks_mut(CHUNK),
            c.2.spare_capacity_mut()[..n].par_chunks_mut(CHUNK),
            c.3.spare_capacity_mut()[..n].par_chunks_mut(CHUNK),
            c.4.spare_capacity_mut()[..n].par_chunks_mut(CHUNK),
            c.5.spare_capacity_mut()[..n].par_chunks_mut(CHUNK),
            c.6.spare_capacity_mut()[..n].par_chunks_mut(CHUNK),
            c.7.spare_capacity_mut()[..n].par_chunks_mut(CHUNK),
        )
            .into_par_iter()
            .enumerate()
            .for_each(
                |(k, (theta1, theta2, residual, iterations, phi, r, kk, undefined))| {
                    chunks.run(|| {
                        for i in 0..theta1.len() {
                            let row = f(k * CHUNK + i);
                            theta1[i].write(row.theta1);
                            theta2[i].write(row.theta2);
                            residual[i].write(row.residual);
                            iterations[i].write(row.iterations);
                            phi[i].write(row.phi);
                            r[i].write(row.r);
                            kk[i].write(row.k);
                            undefined[i].write(row.undefined);
                        }
                    })
                },
            );
        chunks.finished()?;
        // SAFETY: no chunk was skipped, so all n slots of every column were written (the
        // types are Copy: nothing to drop on the way).
        unsafe {
            c.0.set_len(n);
            c.1.set_len(n);
            c.2.set_len(n);
            c.3.set_len(n);
            c.4.set_len(n);
            c.5.set_len(n);
            c.6.set_len(n);
            c.7.set_len(n);
        }
        Ok(FaceValues {
            theta1: c.0.into(),
            theta2: c.1.into(),
            residual: c.2.into(),
            iterations: c.3.into(),
            phi: c.4.into(),
            r: c.5.into(),
            k: c.6.into(),
            undefined: c.7.into(),
        })
    }
}

/// One face's values in [`FaceValues`]' columns, as a method computes them together
/// ([`FaceValues::par_rows`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct FaceRow {
    pub theta1: f64,
    pub theta2: f64,
    pub residual: f64,
    pub iterations: u32,
    pub phi: f64,
    pub r: f64,
    pub k: f64,
    pub undefined: Option<Undefined>,
}

impl FaceRow {
    /// Every value NaN (iterations 0), not marked undefined.
    pub const UNDEFINED: FaceRow = FaceRow {
        theta1: f64::NAN,
        theta2: f64::NAN,
        residual: f64::NAN,
        iterations: 0,
        phi: f64::NAN,
        r: f64::NAN,
        k: f64::NAN,
        undefined: None,
    };
}

/// Per-vertex results of the vertex-based methods (NaN on the boundary and at isolated
/// vertices).
#[derive(Clone, Debug, Default)]
pub struct VertexValues {
    /// Holonomy Φ_v (holonomy method) or angle defect (angle-defect method).
    pub phi: VertexData<f64>,
    /// K_v = Φ_v / A_v.
    pub k: VertexData<f64>,
    /// A_v, the area of the vertex's dual cell (holonomy-2: of the region Φ_v measures).
    pub area: VertexData<f64>,
    /// holonomy-2: true where K_v is the quadric fit's because Φ_v / A_v was
    /// ill-conditioned (see [`holonomy2`]); empty for the other methods.
    pub fitted: VertexData<bool>,
}

/// The result of one curvature method on one mesh.
#[derive(Clone, Debug)]
pub struct Curvature {
    /// The method that computed it.
    pub method: Method,
    /// Per-face values.
    pub faces: FaceValues,
    /// Per-vertex values (vertex-based methods).
    pub vertices: Option<VertexValues>,
}

/// Totals of a [`Curvature`].
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Summary {
    /// Faces with a finite value.
    pub defined_faces: usize,
    /// Undefined faces by reason.
    pub undefined_faces: std::collections::BTreeMap<&'static str, usize>,
    /// Mean R over the defined faces.
    pub mean_r: f64,
    /// Smallest R.
    pub min_r: f64,
    /// Largest R.
    pub max_r: f64,
    /// Σ Φ_v over interior vertices, divided by 2π (vertex-based methods).
    pub total_over_2pi: Option<f64>,
    /// Largest torsion residual.
    pub max_residual: f64,
}

impl Curvature {
    /// Computed on positions × s, given back in the positions' own units: curvature × s²,
    /// areas / s², torsion residuals (lengths) / s; angles and holonomies as they are.
    pub fn to_units(&mut self, s: f64) {
        let s2 = s * s;
        self.faces.r.iter_mut().for_each(|x| *x *= s2);
        self.faces.k.iter_mut().for_each(|x| *x *= s2);
        self.faces.residual.iter_mut().for_each(|x| *x /= s);
        if let Some(v) = &mut self.vertices {
            v.k.iter_mut().for_each(|x| *x *= s2);
            v.area.iter_mut().for_each(|x| *x /= s2);
        }
    }

    /// Counts, mean, extremes and totals over the faces.
    pub fn summary(&self) -> Summary {
        let mut undefined = std::collections::BTreeMap::new();
        for reason in Undefined::ALL {
            undefined.insert(reason.name(), 0);
        }
        let (mut n, mut sum, mut lo, mut hi) = (0usize, 0.0, f64::INFINITY, f64::NEG_INFINITY);
        for (r, u) in self.faces.r.iter().zip(&self.faces.undefined) {
            match u {
                Some(reason) => *undefined.entry(reason.name()).or_insert(0) += 1,
                None => {
                    n += 1;
                    sum += r;
                    lo = lo.min(*r);
                    hi = hi.max(*r);
                }
            }
        }
        let nan_if_empty = |x: f64| if n == 0 { f64::NAN } else { x };
        Summary {
            defined_faces: n,
            undefined_faces: undefined,
            mean_r: nan_if_empty(sum / n as f64),
            min_r: nan_if_empty(lo),
            max_r: nan_if_empty(hi),
            total_over_2pi: self
                .vertices
                .as_ref()
                .map(|v| v.phi.iter().filter(|p| p.is_finite()).sum::<f64>() / TAU),
            max_residual: self
                .faces
                .residual
                .iter()
                .filter(|r| r.is_finite())
                .fold(0.0, |a: f64, &b| a.max(b)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Asks every stage to stop.
    struct Stop;
    impl Progress for Stop {
        fn cancelled(&self) -> bool {
            true
        }
    }

    /// Each face's row lands in every column at that face, over several chunks (the last
    /// one short); a cancelled build gives nothing back.
    #[test]
    fn rows_land_in_their_columns() {
        let n = 2 * CHUNK + 3;
        let row = |i: usize| {
            let x = i as f64;
            FaceRow {
                theta1: x,
                theta2: -x,
                residual: x * 0.5,
                iterations: i as u32 ^ 9,
                phi: x + 0.25,
                r: 2.0 * x,
                k: x * x,
                undefined: (i % 3 == 1).then_some(Undefined::IrregularPlaquette),
            }
        };
        let faces = FaceValues::par_rows(n, Stage::Curvature, &Silent, row).unwrap();
        assert_eq!(faces.k.len(), n);
        for i in 0..n {
            let f = crate::topology::FaceId(i as u32);
            let got = FaceRow {
                theta1: faces.theta1[f],
                theta2: faces.theta2[f],
                residual: faces.residual[f],
                iterations: faces.iterations[f],
                phi: faces.phi[f],
                r: faces.r[f],
                k: faces.k[f],
                undefined: faces.undefined[f],
            };
            assert_eq!(got, row(i), "face {i}");
        }
        let stopped = FaceValues::par_rows(n, Stage::Curvature, &Stop, row);
        assert_eq!(stopped.err(), Some(Cancelled));
    }
}
