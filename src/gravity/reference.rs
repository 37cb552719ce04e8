//! Reference curvatures on the same quad mesh: the angle defect from the quads' own corner
//! angles (with the holonomy method's dual areas) and the exact curvature of a built-in
//! surface. The classical estimators as the field computes them are in
//! [`super::baseline`].

use std::f64::consts::TAU;

use glam::DVec3;

use super::holonomy::vertex_curvature;
use super::{Curvature, FaceRow, FaceValues, Method, Undefined};
use crate::progress::{Cancelled, Progress, Silent, Stage};
use crate::topology::{FaceId, Topology};

/// Quad angle defect `K_v = (2π − Σ quad corner angles at v) / A_v` at interior vertices;
/// faces get the mean of their corners. The corner angles of non-planar quads do not sum
/// to the surface's angles, so this does not converge on curved quad meshes (0.066 on
/// every cube-sphere): use [`super::baseline::angle_defect`].
pub fn quad_angle_defect(
    topo: &Topology,
    positions: &[DVec3],
    progress: &dyn Progress,
) -> Result<Curvature, Cancelled> {
    vertex_curvature(
        Method::QuadAngleDefect,
        topo,
        positions,
        progress,
        |h| {
            let face = &topo.faces[h.face()];
            let k = h.local();
            let p = |i: usize| positions[face[i & 3] as usize];
            crate::geometry::corner_angle(p(k), p(k + 1), p(k + 3))
        },
        |angles| TAU - angles,
        |_| FaceRow::UNDEFINED,
    )
}

/// The exact curvature of a surface known at its vertices: `K_f` = mean of the four
/// corners' exact K, `R = 2K`.
pub fn exact(topo: &Topology, exact_gaussian: &[f64]) -> Curvature {
    let faces = FaceValues::par_rows(topo.num_faces(), Stage::Curvature, &Silent, |i| {
        // A vertex the exact curvature does not cover (one a conversion added) is NaN.
        let k = topo.faces[FaceId(i as u32)]
            .iter()
            .map(|&v| exact_gaussian.get(v as usize).copied().unwrap_or(f64::NAN))
            .sum::<f64>()
            * 0.25;
        FaceRow {
            k,
            r: 2.0 * k,
            undefined: (!k.is_finite()).then_some(Undefined::SolverFailure),
            ..FaceRow::UNDEFINED
        }
    })
    .expect("Silent never cancels");
    Curvature {
        method: Method::Exact,
        faces,
        vertices: None,
    }
}
