//! The topological invariants a curvature result can be checked against (issue 18): the
//! mesh's Euler characteristic χ, the holonomy's total `Σ_v Φ_v / 2π` (exactly χ on a
//! closed mesh) and the integral of the exact curvature `∫ K dA / 2π` (tending to χ on a
//! closed surface as the mesh is refined: Gauss–Bonnet).

use std::f64::consts::TAU;

use glam::DVec3;

use super::holonomy::{dual_area, DualPieces};
use super::Curvature;
use crate::progress::{Cancelled, Progress};
use crate::topology::Topology;

/// χ and the two totals that Gauss–Bonnet ties to it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Invariants {
    /// V − E + F of the mesh (vertices no face uses left out).
    pub euler: i64,
    /// Whether the mesh has no boundary (only then do the totals equal χ).
    pub closed: bool,
    /// `Σ_v Φ_v / 2π` over the interior vertices of a vertex-based result.
    pub holonomy_over_2pi: Option<f64>,
    /// `Σ_v K(v) A_v / 2π`: the exact curvature at the vertices, integrated over their
    /// centroid dual cells (which tile the mesh).
    pub exact_over_2pi: Option<f64>,
}

/// The exact curvature integrated over the mesh, `Σ_v K(v) A_v`, with `A_v` the centroid
/// dual areas (boundary vertices included: their cells cover the faces at the boundary).
pub fn exact_integral(
    topo: &Topology,
    positions: &[DVec3],
    exact_gaussian: &[f64],
    progress: &dyn Progress,
) -> Result<f64, Cancelled> {
    let pieces = DualPieces::of(topo, positions, progress)?;
    Ok(topo
        .vertex_ids()
        .filter(|&v| !topo.is_isolated(v))
        .map(|v| exact_gaussian[v.index()] * dual_area(topo, &pieces, v))
        .sum())
}

impl Invariants {
    /// The invariants of a mesh, with a vertex-based result's holonomy total and the exact
    /// integral (from [`exact_integral`]) where known.
    pub fn of(topo: &Topology, result: Option<&Curvature>, exact_integral: Option<f64>) -> Self {
        Invariants {
            euler: topo.euler_characteristic(),
            closed: topo.is_closed(),
            holonomy_over_2pi: result.and_then(|c| c.summary().total_over_2pi),
            exact_over_2pi: exact_integral.map(|i| i / TAU),
        }
    }
}
