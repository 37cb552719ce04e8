//! Reference curvatures on the same quad mesh: the angle defect from the quads' own corner
//! angles (with the holonomy method's dual areas) and the exact curvature of a built-in
//! surface. The classical estimators as the field computes them are in
//! [`super::baseline`].

use std::f64::consts::TAU;

use glam::DVec3;

use super::holonomy::vertex_curvature;
use super::{Curvature, FaceValues, Method, Undefined};
use crate::progress::{Cancelled, Progress};
use crate::topology::{face_of, local_edge, Topology};

/// Quad angle defect `K_v = (2π − Σ quad corner angles at v) / A_v` at interior vertices;
/// faces get the mean of their corners. The corner angles of non-planar quads do not sum
/// to the surface's angles, so this does not converge on curved quad meshes (0.066 on
/// every cube-sphere): use [`super::baseline::angle_defect`].
pub fn quad_angle_defect(
    topo: &Topology,
    positions: &[DVec3],
    progress: &dyn Progress,
) -> Result<Curvature, Cancelled> {
    vertex_curvature(Method::QuadAngleDefect, topo, positions, progress, |v| {
        let angles: f64 = topo
            .vertex_ring(v)
            .map(|h| {
                let face = &topo.faces[face_of(h)];
                let k = local_edge(h);
                let p = |i: usize| positions[face[i & 3] as usize];
                (p(k + 1) - p(k)).angle_between(p(k + 3) - p(k))
            })
            .sum();
        TAU - angles
    })
}

/// The exact curvature of a surface known at its vertices: `K_f` = mean of the four
/// corners' exact K, `R = 2K`.
pub fn exact(topo: &Topology, exact_gaussian: &[f64]) -> Curvature {
    let n = topo.num_faces();
    let k: Vec<f64> = topo
        .faces
        .iter()
        .map(|f| f.iter().map(|&v| exact_gaussian[v as usize]).sum::<f64>() * 0.25)
        .collect();
    Curvature {
        method: Method::Exact,
        faces: FaceValues {
            theta1: vec![f64::NAN; n],
            theta2: vec![f64::NAN; n],
            residual: vec![f64::NAN; n],
            iterations: vec![0; n],
            phi: vec![f64::NAN; n],
            r: k.iter().map(|k| 2.0 * k).collect(),
            undefined: k
                .iter()
                .map(|k| (!k.is_finite()).then_some(Undefined::SolverFailure))
                .collect(),
            k,
        },
        vertices: None,
    }
}
