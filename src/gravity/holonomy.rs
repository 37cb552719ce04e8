//! The holonomy method (METHOD §6, beyond the paper): the torsion condition solved
//! symmetrically — at every face once with each corner as bottom-left — in
//! labelling-independent frames; link angles averaged; curvature from the holonomy around
//! each vertex, `K_v = Φ_v / A_v`. Second order, independent of seed and orientation, and
//! `Σ_v Φ_v = 2π χ` exactly on closed meshes.

use glam::DVec3;

use super::labelling::{Direction, Labelling, Orientation};
use super::torsion::{cell_system_with, link_reference, wrap, CellAt, Solver};
use super::zweibein::Frame;
use super::{Curvature, FaceValues, Method, Undefined, VertexValues};
use crate::progress::{par_map_ids, Cancelled, Progress, Stage};
use crate::topology::{FaceData, FaceId, HalfedgeId, Topology, VertexData, VertexId};

/// The torsion solves of one face, by the local edge whose link they estimate:
/// `estimate[k] = [from corner k−1 (as θ1), from corner k−2 (as θ2)]`, each
/// `θ_{f←g}` for the face g across edge k; NaN where that solve could not run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FaceSolves {
    /// Per local edge k: [θ1 estimate from corner k−1, θ2 estimate from corner k−2].
    pub estimate: [[f64; 2]; 4],
    /// Largest residual of the face's (up to four) solves.
    pub residual: f64,
    /// Most Newton iterations of the face's solves.
    pub iterations: u32,
    /// Whether every solve that ran converged.
    pub converged: bool,
}

const NO_SOLVES: FaceSolves = FaceSolves {
    estimate: [[f64::NAN; 2]; 4],
    residual: f64::NAN,
    iterations: 0,
    converged: false,
};

/// The Levi-Civita reference angle `θ_ref(f ← g)` of every link, per half-edge `4 f + k`
/// (g across edge k); NaN on the boundary.
pub fn link_references(
    topo: &Topology,
    positions: &[DVec3],
    frames: &FaceData<Frame>,
    progress: &dyn Progress,
) -> Result<FaceData<[f64; 4]>, Cancelled> {
    per_link(topo, Stage::Frames, progress, |f, k, g| {
        let face = &topo.faces[f];
        let edge = positions[face[(k + 1) & 3] as usize] - positions[face[k] as usize];
        link_reference(&frames[f], &frames[g], edge)
    })
}

/// Four torsion solves per face, corner c as bottom-left (start edge c, anticlockwise).
pub fn torsion(
    topo: &Topology,
    positions: &[DVec3],
    frames: &FaceData<Frame>,
    references: &FaceData<[f64; 4]>,
    solver: Solver,
    progress: &dyn Progress,
) -> Result<FaceData<FaceSolves>, Cancelled> {
    par_map_ids(
        topo.num_faces(),
        NO_SOLVES,
        Stage::Torsion,
        progress,
        |f: FaceId| {
            let mut out = FaceSolves {
                residual: 0.0,
                converged: true,
                ..NO_SOLVES
            };
            for c in 0..4 {
                // Corner c's right edge is local edge c + 1, its top edge c + 2.
                let r = references[f];
                let reference = Some([r[(c + 1) & 3], r[(c + 2) & 3]]);
                let at = CellAt {
                    face: f,
                    orientation: Orientation::Anticlockwise,
                    start_edge: c,
                };
                let Some(system) = cell_system_with(topo, positions, frames, at, reference) else {
                    continue;
                };
                let s = system.problem.solve(solver);
                let usable = s.usable(solver);
                out.residual = out.residual.max(s.residual);
                out.iterations = out.iterations.max(s.iterations);
                out.converged &= s.converged;
                if usable {
                    out.estimate[(c + 1) & 3][0] = s.theta[0];
                    out.estimate[(c + 2) & 3][1] = s.theta[1];
                }
            }
            out
        },
    )
}

/// Link angles `θ_{f←g}` per half-edge `4 f + k` (g across edge k): the mean of the up to
/// four estimates (two from each side, `θ_{g←f} = −θ_{f←g}`) taken relative to the link's
/// Levi-Civita reference, so that wrapping cannot split them. NaN on the boundary.
pub fn link_angles(
    topo: &Topology,
    references: &FaceData<[f64; 4]>,
    solves: &FaceData<FaceSolves>,
    progress: &dyn Progress,
) -> Result<FaceData<[f64; 4]>, Cancelled> {
    par_map_ids(
        topo.num_faces(),
        [f64::NAN; 4],
        Stage::Curvature,
        progress,
        |f: FaceId| {
            let mut links = [f64::NAN; 4];
            for (k, link) in links.iter_mut().enumerate() {
                let Some((g, kg)) = topo.across(f, k) else {
                    continue;
                };
                let reference = references[f][k];
                let mine = solves[f].estimate[k];
                let theirs = solves[g].estimate[kg];
                let (mut sum, mut n) = (0.0, 0u32);
                for e in [mine[0], mine[1], -theirs[0], -theirs[1]] {
                    if e.is_finite() {
                        sum += wrap(e - reference);
                        n += 1;
                    }
                }
                if n > 0 {
                    *link = reference + sum / n as f64;
                }
            }
            links
        },
    )
}

/// Area of vertex `v`'s dual cell: in each incident quad the quadrilateral (v, midpoint of
/// the next edge, centroid, midpoint of the previous edge), `½ |(c − v) × (m_next − m_prev)|`.
pub fn dual_area(topo: &Topology, positions: &[DVec3], v: VertexId) -> f64 {
    topo.vertex_ring(v)
        .map(|h| {
            let p = topo.faces[h.face()].map(|v| positions[v as usize]);
            crate::geometry::quad_dual_piece(&p, h.local())
        })
        .sum()
}

/// `f(v)` at every interior vertex, in parallel with progress; `fill` at boundary and
/// isolated vertices (whose curvature no method defines).
pub(crate) fn per_interior_vertex<T: Send + Sync + Copy>(
    topo: &Topology,
    progress: &dyn Progress,
    fill: T,
    f: impl Fn(VertexId) -> T + Sync,
) -> Result<VertexData<T>, Cancelled> {
    par_map_ids(topo.num_vertices, fill, Stage::Curvature, progress, |v| {
        if topo.is_boundary_vertex(v) || topo.is_isolated(v) {
            fill
        } else {
            f(v)
        }
    })
}

/// `f(f, k, g)` for every link, per half-edge `4 f + k` (g across face f's edge k); NaN on
/// the boundary.
pub(crate) fn per_link(
    topo: &Topology,
    stage: Stage,
    progress: &dyn Progress,
    link: impl Fn(FaceId, usize, FaceId) -> f64 + Sync,
) -> Result<FaceData<[f64; 4]>, Cancelled> {
    par_map_ids(topo.num_faces(), [f64::NAN; 4], stage, progress, |f| {
        std::array::from_fn(|k| match topo.across(f, k) {
            Some((g, _)) => link(f, k, g),
            None => f64::NAN,
        })
    })
}

/// One vertex's result: its integrated curvature (the holonomy or defect angle Φ_v), its
/// curvature K_v and the area A_v that K_v = Φ_v / A_v divides by (for the quadric fit, K_v
/// and Φ_v = K_v A_v).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct VertexValue {
    pub angle: f64,
    pub k: f64,
    pub area: f64,
}

impl VertexValue {
    /// At boundary and isolated vertices.
    pub const UNDEFINED: VertexValue = VertexValue {
        angle: f64::NAN,
        k: f64::NAN,
        area: f64::NAN,
    };

    /// K_v = angle / area.
    pub fn of_angle(angle: f64, area: f64) -> VertexValue {
        VertexValue {
            angle,
            k: angle / area,
            area,
        }
    }
}

/// Per-vertex values from a per-vertex angle (holonomy or defect): `K_v = angle / A_v`
/// with the centroid dual areas ([`dual_area`]); see [`from_vertex_values`].
pub(crate) fn vertex_curvature(
    method: Method,
    topo: &Topology,
    positions: &[DVec3],
    progress: &dyn Progress,
    angle: impl Fn(VertexId) -> f64 + Sync,
) -> Result<Curvature, Cancelled> {
    let per_vertex = per_interior_vertex(topo, progress, VertexValue::UNDEFINED, |v| {
        VertexValue::of_angle(angle(v), dual_area(topo, positions, v))
    })?;
    Ok(from_vertex_values(method, topo, &per_vertex))
}

/// A vertex-based method's result from its per-vertex values (NaN at boundary and isolated
/// vertices): per face `K_f` = mean of its corners, `R = 2K`; faces touching the boundary
/// are undefined.
pub(crate) fn from_vertex_values(
    method: Method,
    topo: &Topology,
    per_vertex: &VertexData<VertexValue>,
) -> Curvature {
    let mut faces = FaceValues::undefined(topo.num_faces());
    for f in topo.face_ids() {
        let corners = topo.corners(f);
        let kf = corners.iter().map(|&v| per_vertex[v].k).sum::<f64>() * 0.25;
        let undefined = if corners.iter().any(|&v| topo.is_boundary_vertex(v)) {
            Some(Undefined::Boundary)
        } else if !kf.is_finite() {
            Some(Undefined::SolverFailure)
        } else {
            None
        };
        if undefined.is_none() {
            faces.k[f] = kf;
            faces.r[f] = 2.0 * kf;
        }
        faces.undefined[f] = undefined;
    }
    Curvature {
        method,
        faces,
        vertices: Some(VertexValues {
            phi: per_vertex.iter().map(|x| x.angle).collect(),
            k: per_vertex.iter().map(|x| x.k).collect(),
            area: per_vertex.iter().map(|x| x.area).collect(),
            fitted: VertexData::default(),
        }),
    }
}

/// The labelling-independent part of the holonomy method: every face's four solves,
/// reduced at once to link angles (the solves themselves are dropped to save memory).
#[derive(Clone, Debug)]
pub struct Links {
    /// `θ_{f←g}` per half-edge `4 f + k`; see [`link_angles`].
    pub angle: FaceData<[f64; 4]>,
    /// Largest residual of each face's solves.
    pub residual: FaceData<f64>,
    /// Most Newton iterations of each face's solves.
    pub iterations: FaceData<u32>,
}

impl Links {
    /// `θ_{face(h) ← face(twin h)}`.
    #[inline]
    pub fn at(&self, h: HalfedgeId) -> f64 {
        self.angle[h.face()][h.local()]
    }
}

/// Frames → four torsion solves per face → link angles.
pub fn links(
    topo: &Topology,
    positions: &[DVec3],
    frames: &FaceData<Frame>,
    solver: Solver,
    progress: &dyn Progress,
) -> Result<Links, Cancelled> {
    let references = link_references(topo, positions, frames, progress)?;
    let solves = torsion(topo, positions, frames, &references, solver, progress)?;
    let angle = link_angles(topo, &references, &solves, progress)?;
    Ok(Links {
        angle,
        residual: solves.iter().map(|s| s.residual).collect(),
        iterations: solves.iter().map(|s| s.iterations).collect(),
    })
}

/// The holonomy method's curvature from the link angles: `Φ_v = wrap(Σ θ_{g←h})` over
/// consecutive faces g → h of v's ring, anticlockwise. The per-face θ1, θ2 reported are the
/// link angles across the face's right and top edges under `labelling`.
pub fn curvature(
    topo: &Topology,
    positions: &[DVec3],
    links: &Links,
    labelling: &Labelling,
    progress: &dyn Progress,
) -> Result<Curvature, Cancelled> {
    let mut result = vertex_curvature(Method::Holonomy, topo, positions, progress, |v| {
        // From outgoing h the next face is across prev(h), the edge ending at v; the link
        // angle stored on prev(h) is θ_{face(h) ← next face}.
        wrap(topo.vertex_ring(v).map(|h| links.at(h.prev())).sum::<f64>())
    })?;
    let o = labelling.orientation;
    for f in topo.face_ids() {
        let s = labelling.cells[f].start_edge as usize;
        result.faces.theta1[f] = links.at(HalfedgeId::of(f, o.edge(s, Direction::Right)));
        result.faces.theta2[f] = links.at(HalfedgeId::of(f, o.edge(s, Direction::Top)));
    }
    result.faces.residual.clone_from(&links.residual);
    result.faces.iterations.clone_from(&links.iterations);
    Ok(result)
}
