//! Where an estimate is not to be trusted on a given mesh (issue 12): the lattice methods
//! (paper, holonomy, the quad angle defect) are inconsistent at irregular vertices and on
//! skewed (non-parallelogram) cells — their error there does not shrink with refinement.
//! holonomy-2 is consistent everywhere (its fallback is the quadric fit, itself
//! consistent); it only reports how many vertices took that fallback.

use glam::DVec3;

use super::{Curvature, Method};
use crate::topology::{FaceData, Topology, VertexData};

/// A cell is skewed when its diagonals' midpoints are further apart than this fraction of
/// the mean diagonal (0 for a parallelogram; ≈ 0.2 for the quads of a split triangle).
pub const SKEW: f64 = 0.1;

/// Whether quad `face` is skewed (see [`SKEW`]).
pub fn is_skewed(positions: &[DVec3], face: &[u32; 4]) -> bool {
    let p = face.map(|v| positions[v as usize]);
    let (m1, m2) = ((p[0] + p[2]) * 0.5, (p[1] + p[3]) * 0.5);
    let diagonal = 0.5 * (p[0].distance(p[2]) + p[1].distance(p[3]));
    m1.distance(m2) > SKEW * diagonal
}

/// The faces a method's value should not be trusted on, and why.
#[derive(Clone, Debug, PartialEq)]
pub struct Reliability {
    /// The method judged.
    pub method: Method,
    /// Per face: true where the estimate is unreliable.
    pub unreliable: FaceData<bool>,
    /// Interior vertices of valence ≠ 4 (lattice methods).
    pub irregular_vertices: usize,
    /// Skewed cells (lattice methods).
    pub skewed_cells: usize,
    /// Vertices where holonomy-2 used the quadric fit (information, not a warning).
    pub fitted_vertices: usize,
}

impl Reliability {
    /// How many faces are unreliable.
    pub fn unreliable_faces(&self) -> usize {
        self.unreliable.iter().filter(|&&u| u).count()
    }

    /// One line for a status bar: a warning where faces are unreliable, holonomy-2's
    /// fallback count; `None` when there is nothing to say.
    pub fn message(&self) -> Option<String> {
        if self.method == Method::Holonomy2 && self.fitted_vertices > 0 {
            return Some(format!(
                "holonomy-2: quadric fit at {} vertices, where the holonomy ratio is \
                 ill-conditioned (slivers, cancelling regions)",
                self.fitted_vertices
            ));
        }
        let n = self.unreliable_faces();
        if n == 0 {
            return None;
        }
        let total = self.unreliable.len();
        let m = self.method;
        Some(format!(
            "{}: not consistent on {n} of {total} faces ({} irregular vertices, \
                 {} skewed cells) — its error there does not shrink with refinement; \
                 holonomy-2 is consistent",
            m.name(),
            self.irregular_vertices,
            self.skewed_cells
        ))
    }
}

/// Where `curvature` (computed on `topo`, `positions`) is unreliable.
pub fn reliability(topo: &Topology, positions: &[DVec3], curvature: &Curvature) -> Reliability {
    let n = topo.num_faces();
    let mut out = Reliability {
        method: curvature.method,
        unreliable: FaceData::filled(n, false),
        irregular_vertices: 0,
        skewed_cells: 0,
        fitted_vertices: 0,
    };
    match curvature.method {
        // The classical baselines are judged by their own literature, not flagged here.
        Method::Quadric | Method::AngleDefect | Method::Exact => {}
        Method::Holonomy2 => {
            out.fitted_vertices = curvature
                .vertices
                .as_ref()
                .map_or(0, |v| v.fitted.iter().filter(|&&f| f).count());
        }
        Method::Paper | Method::Holonomy | Method::QuadAngleDefect => {
            let irregular: VertexData<bool> = topo
                .vertex_ids()
                .map(|v| {
                    !topo.is_boundary_vertex(v) && !topo.is_isolated(v) && topo.valence(v) != 4
                })
                .collect();
            out.irregular_vertices = irregular.iter().filter(|&&i| i).count();
            for f in topo.face_ids() {
                let skewed = is_skewed(positions, &topo.faces[f]);
                out.skewed_cells += skewed as usize;
                out.unreliable[f] = skewed || topo.corners(f).iter().any(|&v| irregular[v]);
            }
        }
    }
    out
}
