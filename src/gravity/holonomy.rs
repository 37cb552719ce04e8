//! The holonomy method (METHOD §6, beyond the paper): the torsion condition solved
//! symmetrically — at every face once with each corner as bottom-left — in
//! labelling-independent frames; link angles averaged; curvature from the holonomy around
//! each vertex, `K_v = Φ_v / A_v`. Second order, independent of seed and orientation, and
//! `Σ_v Φ_v = 2π χ` exactly on closed meshes.

use glam::{DVec2, DVec3};

use super::four::{self, FaceSide, NO_SIDE};
use super::labelling::{Direction, Labelling};
use super::torsion::{cmul, conj, polar, wrap, Sides, Solver, TorsionProblem};
use super::zweibein::Frame;
use super::{Curvature, FaceRow, FaceValues, Method, Undefined, VertexValues};
use crate::progress::{par_map3, par_map_ids, par_update, Cancelled, Progress, Stage};
use crate::topology::{FaceData, FaceId, HalfedgeId, Topology, VertexData, VertexId};

/// Four torsion solves per face, corner c as bottom-left (start edge c, anticlockwise),
/// each link's reference alongside. The solves share the face's edge vectors: corner c's
/// `u` is edge c+1 in the frame across it, `v` edge c+2 reversed in the frame across that,
/// `w = p_{c+3} − p_{c+1}` in the face's own frame (`−w` of corner c+2's), and the
/// references stay unit complex numbers (no trigonometry) for the closed form, which runs
/// the four solves as four lanes ([`four`]).
fn face_sides(
    topo: &Topology,
    positions: &[DVec3],
    frames: &FaceData<Frame>,
    solver: Solver,
    progress: &dyn Progress,
) -> Result<Sides4, Cancelled> {
    let lanes = four::kernel();
    // Each part of a face's side written to its column where it is computed: the
    // references become the link angles in place, the residuals are the result's column.
    let (reference, estimates, residual) =
        par_map3(topo.num_faces(), Stage::Torsion, progress, |i| {
            let f = FaceId(i as u32);
            let p = topo.faces[f].map(|v| positions[v as usize]);
            let across = std::array::from_fn(|k| topo.across(f, k).map(|(g, _)| &frames[g]));
            let side = match solver {
                Solver::Closed => lanes(p, &frames[f], across),
                Solver::Newton => face_side(p, &frames[f], across, solver),
            };
            let estimates = Estimates {
                offset: side.offset,
                count: side.count,
                iterations: side.iterations,
            };
            (side.reference, estimates, side.residual)
        })?;
    Ok(Sides4 {
        reference: reference.into(),
        estimates: estimates.into(),
        residual: residual.into(),
    })
}

/// Every face's side of its four links ([`FaceSide`]), as columns.
struct Sides4 {
    /// `θ_ref(f ← g)` per half-edge.
    reference: FaceData<[f64; 4]>,
    /// The face's own estimates relative to the references.
    estimates: FaceData<Estimates>,
    /// Largest residual of each face's solves.
    residual: FaceData<f64>,
}

/// A face's own estimates of its four links relative to their references, what the face
/// across reads of it ([`FaceSide`]'s offsets and counts), and its Newton iterations.
#[derive(Clone, Copy)]
struct Estimates {
    offset: [f64; 4],
    count: [u8; 4],
    iterations: u32,
}

/// One face's four solves one at a time (Newton's method; for the closed form, what the
/// lanes compute, to within the arctangent's last bits).
fn face_side(
    p: [DVec3; 4],
    own: &Frame,
    frames_across: [Option<&Frame>; 4],
    solver: Solver,
) -> FaceSide {
    let mut side = FaceSide {
        residual: 0.0,
        ..NO_SIDE
    };
    // Per local edge: its vector in the frame across it (measured), and the
    // reference as a unit complex number and as an angle.
    let mut across = [None; 4];
    let mut unit = [DVec2::NAN; 4];
    for k in 0..4 {
        let Some(frame) = frames_across[k] else {
            continue;
        };
        let edge = p[(k + 1) & 3] - p[k];
        let there = frame.project(edge);
        unit[k] = cmul(there, conj(own.project(edge))).normalize_or(DVec2::NAN);
        side.reference[k] = polar(unit[k]);
        across[k] = Some(Sides::measure(there));
    }
    let diagonals = [own.project(p[3] - p[1]), own.project(p[0] - p[2])].map(Sides::measure);
    let negate = |(x, l, n): (DVec2, f64, DVec2)| (-x, l, -n);
    for c in 0..4 {
        let (right, top) = ((c + 1) & 3, (c + 2) & 3);
        let (Some((u, lu, _)), Some(v)) = (across[right], across[top]) else {
            continue;
        };
        let w = diagonals[c & 1];
        let sides = Sides {
            u: (u, lu),
            v: negate(v),
            w: if c < 2 { w } else { negate(w) },
        };
        let (offsets, residual, iterations) = match solver {
            Solver::Closed => match sides.closed_offsets([unit[right], unit[top]]) {
                Some(s) => (s.offsets, s.residual, 0),
                None => ([f64::NAN; 2], f64::NAN, 0),
            },
            Solver::Newton => {
                let reference = [side.reference[right], side.reference[top]];
                let problem = TorsionProblem {
                    u: sides.u.0,
                    v: sides.v.0,
                    w: sides.w.0,
                    reference,
                };
                let s = problem.solve_newton(None);
                let offsets = if s.usable(solver) {
                    [0, 1].map(|i| wrap(s.theta[i] - reference[i]))
                } else {
                    [f64::NAN; 2]
                };
                (offsets, s.residual, s.iterations)
            }
        };
        side.residual = side.residual.max(residual);
        side.iterations = side.iterations.max(iterations);
        for (k, d) in [(right, offsets[0]), (top, offsets[1])] {
            if d.is_finite() {
                side.offset[k] += wrap(d);
                side.count[k] += 1;
            }
        }
    }
    side
}

/// Link angles `θ_{f←g}` per half-edge `4 f + k` (g across edge k): the reference plus the
/// mean of the up to four estimates relative to it (two from each side; g's side is
/// relative to `θ_ref(g ← f) = −θ_ref(f ← g)` and estimates `θ_{g←f} = −θ_{f←g}`), so that
/// wrapping cannot split them. NaN on the boundary.
fn link_angles(
    topo: &Topology,
    reference: &mut FaceData<[f64; 4]>,
    estimates: &FaceData<Estimates>,
    progress: &dyn Progress,
) -> Result<(), Cancelled> {
    par_update(
        reference.as_mut_slice(),
        Stage::Curvature,
        progress,
        |i, angle| {
            let f = FaceId(i as u32);
            let mine = &estimates[f];
            for (k, a) in angle.iter_mut().enumerate() {
                *a = match topo.across(f, k) {
                    None => f64::NAN,
                    Some((g, kg)) => {
                        let theirs = &estimates[g];
                        let n = mine.count[k] + theirs.count[kg];
                        if n == 0 {
                            f64::NAN
                        } else {
                            *a + (mine.offset[k] - theirs.offset[kg]) / n as f64
                        }
                    }
                };
            }
        },
    )
}

/// Each vertex's share of each quad: per face, by corner, the quadrilateral (corner,
/// midpoint of the next edge, centroid, midpoint of the previous edge),
/// `½ |(c − v) × (m_next − m_prev)|` ([`crate::geometry::quad_dual_pieces`]), computed once
/// per face for every vertex's [`dual_area`].
#[derive(Clone, Debug)]
pub struct DualPieces(FaceData<[f64; 4]>);

impl DualPieces {
    /// The pieces of every face.
    pub fn of(
        topo: &Topology,
        positions: &[DVec3],
        progress: &dyn Progress,
    ) -> Result<DualPieces, Cancelled> {
        par_map_ids(
            topo.num_faces(),
            [f64::NAN; 4],
            Stage::Curvature,
            progress,
            |f: FaceId| {
                crate::geometry::quad_dual_pieces(&topo.faces[f].map(|v| positions[v as usize]))
            },
        )
        .map(DualPieces)
    }

    /// The piece of half-edge `h`'s face that belongs to the vertex `h` starts at.
    #[inline]
    pub fn at(&self, h: HalfedgeId) -> f64 {
        self.0[h.face()][h.local()]
    }
}

/// Area of vertex `v`'s dual cell: the sum of its pieces of the quads around it, in ring
/// order.
pub fn dual_area(topo: &Topology, pieces: &DualPieces, v: VertexId) -> f64 {
    topo.vertex_ring(v).map(|h| pieces.at(h)).sum()
}

/// `f(v)` at every interior vertex, in parallel with progress (in vertex order or face by
/// face, as [`Topology::par_vertex_map`] chooses); `fill` at boundary and isolated vertices
/// (whose curvature no method defines).
pub(crate) fn per_interior_vertex<T: Send + Sync + Copy>(
    topo: &Topology,
    progress: &dyn Progress,
    fill: T,
    f: impl Fn(VertexId) -> T + Sync,
) -> Result<VertexData<T>, Cancelled> {
    topo.par_vertex_map(fill, Stage::Curvature, progress, |v| {
        if topo.is_boundary_vertex(v) {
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
    /// K_v = angle / area.
    pub fn of_angle(angle: f64, area: f64) -> VertexValue {
        VertexValue {
            angle,
            k: angle / area,
            area,
        }
    }
}

/// Per-vertex values from a per-vertex angle (holonomy or defect) that is a sum over the
/// vertex's ring: `angle = finish(Σ term(h))` over its outgoing half-edges `h`, and
/// `K_v = angle / A_v` with the centroid dual areas ([`dual_area`]), both sums in one walk
/// of the ring (each in ring order from −0.0, as `Sum` adds: the same bits as two walks);
/// see [`from_vertex_columns`] (and `row` there).
pub(crate) fn vertex_curvature(
    method: Method,
    topo: &Topology,
    positions: &[DVec3],
    progress: &dyn Progress,
    term: impl Fn(HalfedgeId) -> f64 + Sync,
    finish: impl Fn(f64) -> f64 + Sync,
    row: impl Fn(FaceId) -> FaceRow + Sync,
) -> Result<Curvature, Cancelled> {
    let pieces = DualPieces::of(topo, positions, progress)?;
    let vertices = interior_vertex_values(topo, progress, |v| {
        let (mut angle, mut area) = (-0.0, -0.0);
        for h in topo.vertex_ring(v) {
            angle += term(h);
            area += pieces.at(h);
        }
        VertexValue::of_angle(finish(angle), area)
    })?;
    // Let go of the pieces before the face columns are allocated (the peak of memory).
    drop(pieces);
    from_vertex_columns(method, topo, vertices, progress, row)
}

/// `f(v)` at every interior vertex as the vertex columns, in parallel with progress (each
/// value written to its column where it is computed, in the order
/// [`Topology::par_vertex_map3`] chooses); NaN at boundary and isolated vertices (whose
/// curvature no method defines).
pub(crate) fn interior_vertex_values(
    topo: &Topology,
    progress: &dyn Progress,
    f: impl Fn(VertexId) -> VertexValue + Sync,
) -> Result<VertexValues, Cancelled> {
    let nan = (f64::NAN, f64::NAN, f64::NAN);
    let (phi, k, area) = topo.par_vertex_map3(nan, Stage::Curvature, progress, |v| {
        if topo.is_boundary_vertex(v) {
            return nan;
        }
        let x = f(v);
        (x.angle, x.k, x.area)
    })?;
    Ok(VertexValues {
        phi: phi.into(),
        k: k.into(),
        area: area.into(),
        fitted: VertexData::default(),
    })
}

/// A vertex-based method's result from its vertex columns (NaN at boundary and isolated
/// vertices): per face `K_f` = mean of its corners, `R = 2K`; faces touching the boundary
/// are undefined. The faces' other values (θ1, θ2, residual, iterations, Φ) are `row`'s,
/// written in the same pass ([`FaceRow::UNDEFINED`] for a method that has none).
pub(crate) fn from_vertex_columns(
    method: Method,
    topo: &Topology,
    vertices: VertexValues,
    progress: &dyn Progress,
    row: impl Fn(FaceId) -> FaceRow + Sync,
) -> Result<Curvature, Cancelled> {
    let vk = &vertices.k;
    let faces = FaceValues::par_rows(topo.num_faces(), Stage::Curvature, progress, |i| {
        let f = FaceId(i as u32);
        let corners = topo.faces[f].map(VertexId);
        let kf = corners.iter().map(|&v| vk[v]).sum::<f64>() * 0.25;
        // A boundary corner's K is NaN, so only a face whose mean is not finite asks
        // whether one of its corners is on the boundary.
        let undefined = if kf.is_finite() {
            None
        } else if corners.iter().any(|&v| topo.is_boundary_vertex(v)) {
            Some(Undefined::Boundary)
        } else {
            Some(Undefined::SolverFailure)
        };
        let (k, r) = match undefined {
            None => (kf, 2.0 * kf),
            Some(_) => (f64::NAN, f64::NAN),
        };
        FaceRow {
            k,
            r,
            undefined,
            ..row(f)
        }
    })?;
    Ok(Curvature {
        method,
        faces,
        vertices: Some(vertices),
    })
}

/// The labelling-independent part of the holonomy method: every face's four solves,
/// reduced at once to link angles (the solves themselves are dropped to save memory).
#[derive(Clone, Debug)]
pub struct Links {
    /// `θ_{f←g}` per half-edge `4 f + k` (g across edge k): the link's Levi-Civita
    /// reference plus the mean of its up to four torsion estimates relative to it (two from
    /// each side); NaN on the boundary.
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

/// Frames → four torsion solves per face → link angles. The frames are taken, and let go
/// as soon as the solves are done (the link angles are the peak of memory otherwise).
pub fn links(
    topo: &Topology,
    positions: &[DVec3],
    frames: FaceData<Frame>,
    solver: Solver,
    progress: &dyn Progress,
) -> Result<Links, Cancelled> {
    let Sides4 {
        reference: mut angle,
        estimates,
        residual,
    } = face_sides(topo, positions, &frames, solver, progress)?;
    drop(frames);
    link_angles(topo, &mut angle, &estimates, progress)?;
    Ok(Links {
        angle,
        residual,
        iterations: estimates.par_column(|e| e.iterations),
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
    let o = labelling.orientation;
    vertex_curvature(
        Method::Holonomy,
        topo,
        positions,
        progress,
        // From outgoing h the next face is across prev(h), the edge ending at v; the link
        // angle stored on prev(h) is θ_{face(h) ← next face}.
        |h| links.at(h.prev()),
        wrap,
        |f| {
            let s = labelling.cells[f].start_edge as usize;
            let angle = &links.angle[f];
            FaceRow {
                theta1: angle[o.edge(s, Direction::Right)],
                theta2: angle[o.edge(s, Direction::Top)],
                residual: links.residual[f],
                iterations: links.iterations[f],
                ..FaceRow::UNDEFINED
            }
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gravity::labelling::Orientation;
    use crate::gravity::torsion::{cell_system, CellAt};
    use crate::gravity::zweibein::quad_frames;
    use crate::progress::Silent;

    /// The face's shared-vector solves against each corner's torsion system assembled on
    /// its own (`cell_system`: the cell's corners, its neighbours' frames, the references
    /// as angles): every link angle the mean of its up to four solves, to rounding.
    #[test]
    fn shared_solves_match_each_cells_own_system() {
        let surface = crate::generate::irregular::jittered_torus(12, 0.25, 7);
        let mesh = &surface.mesh;
        let topo = Topology::build(mesh).unwrap();
        let p = &mesh.positions[..];
        let frames = quad_frames(&topo, p);
        for solver in [Solver::Closed, Solver::Newton] {
            let links = links(&topo, p, frames.clone(), solver, &Silent).unwrap();
            // Every estimate of θ_{f←g} (from f's solves, and minus g's of θ_{g←f}).
            let mut estimates = vec![[const { Vec::new() }; 4]; topo.num_faces()];
            for f in topo.face_ids() {
                for c in 0..4 {
                    let at = CellAt {
                        face: f,
                        orientation: Orientation::Anticlockwise,
                        start_edge: c,
                    };
                    let system = cell_system(&topo, p, &frames, at).unwrap();
                    let s = system.problem.solve(solver);
                    assert!(s.usable(solver), "face {f} corner {c}");
                    let (right, top) = (system.right, system.top);
                    estimates[f.index()][(c + 1) & 3].push(s.theta[0]);
                    estimates[f.index()][(c + 2) & 3].push(s.theta[1]);
                    estimates[right.0.index()][right.1].push(-s.theta[0]);
                    estimates[top.0.index()][top.1].push(-s.theta[1]);
                }
            }
            for f in topo.face_ids() {
                for (k, e) in estimates[f.index()].iter().enumerate() {
                    assert_eq!(e.len(), 4);
                    let r = system_reference(&topo, p, &frames, f, k);
                    let mean = r + e.iter().map(|x| wrap(x - r)).sum::<f64>() / 4.0;
                    let got = links.angle[f][k];
                    assert!(
                        (got - mean).abs() < 1e-13,
                        "{solver:?} {f} {k}: {got} {mean}"
                    );
                }
            }
        }
    }

    /// The four solves as lanes against the same solves one at a time, on a jittered torus
    /// and a Delaunay cap (boundary faces, valences 3–12): the residuals and counts the
    /// same bits, the references and offsets within the arctangent's last bits; and the AVX2
    /// build of the lanes the same bits as the plain one.
    #[test]
    fn lanes_match_the_solves_one_at_a_time() {
        let meshes = [
            crate::generate::irregular::jittered_torus(12, 0.25, 7).mesh,
            crate::generate::BuiltIn::DelaunayCap.generate(300).mesh,
        ];
        let mut checked = 0;
        for mesh in &meshes {
            let topo = Topology::build(mesh).unwrap();
            let p = &mesh.positions[..];
            let frames = quad_frames(&topo, p);
            let kernel = four::kernel();
            for f in topo.face_ids() {
                let corners = topo.faces[f].map(|v| p[v as usize]);
                let across = std::array::from_fn(|k| topo.across(f, k).map(|(g, _)| &frames[g]));
                let one = face_side(corners, &frames[f], across, Solver::Closed);
                let lanes = four::face_side(corners, &frames[f], across);
                assert_eq!(one.count, lanes.count, "face {f}");
                assert_eq!(one.residual.to_bits(), lanes.residual.to_bits(), "face {f}");
                for k in 0..4 {
                    for (a, b) in [
                        (one.reference[k], lanes.reference[k]),
                        (one.offset[k], lanes.offset[k]),
                    ] {
                        assert!(
                            a == b
                                || (a - b).abs() <= 8.0 * f64::EPSILON
                                || (a.is_nan() && b.is_nan()),
                            "face {f} edge {k}: {a} against {b}"
                        );
                    }
                }
                let built = kernel(corners, &frames[f], across);
                let bits = |s: &FaceSide| {
                    (
                        s.reference.map(f64::to_bits),
                        s.offset.map(f64::to_bits),
                        s.residual.to_bits(),
                    )
                };
                assert_eq!(bits(&built), bits(&lanes), "face {f}");
                checked += one.count.iter().filter(|&&n| n > 0).count();
            }
        }
        assert!(checked > 3000, "{checked}");
    }

    fn system_reference(
        topo: &Topology,
        p: &[DVec3],
        frames: &FaceData<Frame>,
        f: FaceId,
        k: usize,
    ) -> f64 {
        let (g, _) = topo.across(f, k).unwrap();
        let face = &topo.faces[f];
        let edge = p[face[(k + 1) & 3] as usize] - p[face[k] as usize];
        crate::gravity::torsion::link_reference(&frames[f], &frames[g], edge)
    }
}
