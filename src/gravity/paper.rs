//! The paper's curvature (METHOD §5): one torsion solve per cell in its own labelling,
//! `Φ(n) = wrap(θ1(n) + θ2(n+1) − θ1(n+2) − θ2(n))` around the plaquette at n's top-right
//! vertex (n → n+1 → n+1+2 → n+2 → n) and `R(n) = 4 sin(Φ/2) / A(n)`, `K = R/2`.
//! First order; depends (at that order) on the seed and orientation.

use glam::DVec3;

use super::labelling::{Direction, Labelling};
use super::paper_lanes::{self, CellInput};
use super::torsion::{
    cell_system, cell_system_with, wrap, CellAt, CellSystem, Solver, TorsionSolution,
};
use super::zweibein::{paper_frame, Cell, Frame};
use super::{Curvature, FaceRow, FaceValues, Method, Undefined};
use crate::progress::{par_fill, par_map_ids, Cancelled, Progress, Stage};
use crate::topology::{FaceData, FaceId, Topology, VertexData};

/// A neighbouring face and the local index there of the edge it shares.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Across {
    /// The face across.
    pub face: FaceId,
    /// The shared edge's local index in that face, 0–3.
    pub edge: u8,
}

impl Across {
    fn of((face, edge): (FaceId, usize)) -> Across {
        Across {
            face,
            edge: edge as u8,
        }
    }
}

/// One cell's torsion solve under a start edge, with the faces it links to (the
/// curvature's view of a solve: the stored solves keep only their solutions, the faces
/// across being the topology's).
#[derive(Clone, Copy, Debug, PartialEq)]
struct CellSolve {
    /// The solve's angles, residual and convergence.
    solution: TorsionSolution,
    /// The face across the right edge (n+1).
    right: Across,
    /// The face across the top edge (n+2).
    top: Across,
}

impl CellSolve {
    fn from_system(system: &CellSystem, solver: Solver) -> CellSolve {
        CellSolve {
            solution: system.solve(solver),
            right: Across::of(system.right),
            top: Across::of(system.top),
        }
    }
}

/// The plaquette holonomy around n's top-right vertex from the link angles `(θ1, θ2)` of
/// the cells n, n+1 and n+2: `Φ(n) = wrap(θ1(n) + θ2(n+1) − θ1(n+2) − θ2(n))`.
#[inline]
pub fn plaquette_holonomy(own: [f64; 2], right: [f64; 2], top: [f64; 2]) -> f64 {
    wrap(own[0] + right[1] - top[0] - own[1])
}

/// The paper's scalar curvature of a cell of area `area` from its plaquette holonomy:
/// `R = 4 sin(Φ/2) / A`.
#[inline]
pub fn scalar_curvature(phi: f64, area: f64) -> f64 {
    4.0 * (0.5 * phi).sin() / area
}

/// The torsion solve of every cell in its own labelling ([`TorsionSolution::FAILED`]
/// where a neighbour is missing); the closed form four cells at a time
/// (`paper_lanes`: the same bits as one at a time).
pub fn torsion(
    topo: &Topology,
    positions: &[DVec3],
    labelling: &Labelling,
    frames: &FaceData<Frame>,
    solver: Solver,
    progress: &dyn Progress,
) -> Result<FaceData<TorsionSolution>, Cancelled> {
    if solver == Solver::Closed {
        let orientation = labelling.orientation;
        // What cell f's solve reads; None on the boundary.
        let input = |f: FaceId| -> Option<CellInput> {
            let s = labelling.cells[f].start_edge as usize;
            let (right, _) = topo.across(f, orientation.edge(s, Direction::Right))?;
            let (top, _) = topo.across(f, orientation.edge(s, Direction::Top))?;
            let cell = Cell::new(positions, &topo.faces[f], orientation, s);
            Some(CellInput {
                b: cell.b,
                c: cell.c,
                d: cell.d,
                own: &frames[f],
                right: &frames[right],
                top: &frames[top],
            })
        };
        let lanes = paper_lanes::kernel();
        return par_fill(
            topo.num_faces(),
            TorsionSolution::FAILED,
            Stage::Torsion,
            progress,
            |start, slots| {
                for (g, group) in slots.chunks_mut(4).enumerate() {
                    let first = start + 4 * g;
                    let mut cells = [CellInput::NAN; 4];
                    let mut present = [false; 4];
                    for i in 0..group.len() {
                        if let Some(c) = input(FaceId((first + i) as u32)) {
                            (cells[i], present[i]) = (c, true);
                        }
                    }
                    let solved = lanes(&cells);
                    for (i, slot) in group.iter_mut().enumerate() {
                        if present[i] {
                            *slot = solved[i];
                        }
                    }
                }
            },
        )
        .map(FaceData::from_vec);
    }
    par_map_ids(
        topo.num_faces(),
        TorsionSolution::FAILED,
        Stage::Torsion,
        progress,
        |f: FaceId| {
            let s = labelling.cells[f].start_edge as usize;
            let at = CellAt {
                face: f,
                orientation: labelling.orientation,
                start_edge: s,
            };
            match cell_system(topo, positions, frames, at) {
                Some(system) => system.solve(solver),
                None => TorsionSolution::FAILED,
            }
        },
    )
}

/// What a face's plaquette reads: the cells' solves and the faces across their edges.
struct Stencil<'a> {
    topo: &'a Topology,
    positions: &'a [DVec3],
    labelling: &'a Labelling,
    solves: &'a FaceData<TorsionSolution>,
    solver: Solver,
}

impl Stencil<'_> {
    /// Cell g's own solve (in its own labelling), with the faces across its right and top
    /// edges; none on the boundary. Inlined, as `neighbour`: out of line, their results
    /// went through the stack, where the loads stalled on the stores (measured).
    #[inline(always)]
    fn own(&self, g: FaceId) -> Option<CellSolve> {
        let orientation = self.labelling.orientation;
        let s = self.labelling.cells[g].start_edge as usize;
        let across = |d| self.topo.across(g, orientation.edge(s, d)).map(Across::of);
        Some(CellSolve {
            solution: self.solves[g],
            right: across(Direction::Right)?,
            top: across(Direction::Top)?,
        })
    }

    /// The solve at a neighbour under the labelling propagated from n: its own solve when
    /// the labellings agree (everywhere but across a labelling clash), else a fresh one.
    #[inline(always)]
    fn neighbour(&self, across: Across, from: Direction) -> Option<CellSolve> {
        let Across { face: g, edge } = across;
        let s = self
            .labelling
            .orientation
            .start_edge_across(edge as usize, from);
        if s == self.labelling.cells[g].start_edge as usize {
            self.own(g)
        } else {
            clash_solve(self.topo, self.positions, self.labelling, self.solver, g, s)
        }
    }
}

/// Cell `g`'s solve under start edge `s`, which is not its own (across a labelling clash):
/// a fresh one, each face's frame from its own labelling as `paper_frames` made it. Out of
/// line and cold: rare, and its size kept the common path from being inlined (the
/// solves were then passed through the stack, where their loads stalled).
#[cold]
#[inline(never)]
fn clash_solve(
    topo: &Topology,
    positions: &[DVec3],
    labelling: &Labelling,
    solver: Solver,
    g: FaceId,
    s: usize,
) -> Option<CellSolve> {
    let orientation = labelling.orientation;
    let at = CellAt {
        face: g,
        orientation,
        start_edge: s,
    };
    let frame = |h: FaceId| {
        let s = labelling.cells[h].start_edge as usize;
        paper_frame(positions, &topo.faces[h], orientation, s)
    };
    cell_system_with(topo, positions, frame, at)
        .map(|system| CellSolve::from_system(&system, solver))
}

/// Per-face paper curvature from the cells' own solves. The frames are not needed: the few
/// solves a labelling clash asks for anew make their own (so the frames can go before this
/// stage, which is the method's peak of memory).
pub fn curvature(
    topo: &Topology,
    positions: &[DVec3],
    labelling: &Labelling,
    solves: &FaceData<TorsionSolution>,
    solver: Solver,
    progress: &dyn Progress,
) -> Result<Curvature, Cancelled> {
    let reads = Stencil {
        topo,
        positions,
        labelling,
        solves,
        solver,
    };
    let usable = |s: &CellSolve| s.solution.usable(solver);
    // A vertex where the lattice assumption holds: interior of valence 4 (the boundary is
    // the Boundary reason's business).
    let lattice_vertex: VertexData<bool> =
        par_map_ids(topo.num_vertices, false, Stage::Curvature, progress, |v| {
            topo.is_boundary_vertex(v) || topo.valence(v) == 4
        })?;
    // Once per face (each face is asked about by six stencils).
    let lattice: FaceData<bool> =
        par_map_ids(topo.num_faces(), false, Stage::Curvature, progress, |g| {
            topo.corners(g).iter().all(|&v| lattice_vertex[v])
        })?;
    drop(lattice_vertex);
    let lattice_face = |g: FaceId| lattice[g];
    let lattice_across = |a: Across| lattice_face(a.face);
    // Each face's plaquette and solve written to the result's columns where computed.
    let faces = FaceValues::par_rows(topo.num_faces(), Stage::Curvature, progress, |i| {
        let plaquette = |f: FaceId| {
            let undefined = |reason| FaceRow {
                undefined: Some(reason),
                ..FaceRow::UNDEFINED
            };
            let Some(own) = reads.own(f) else {
                return undefined(Undefined::Boundary);
            };
            let (Some(right), Some(top)) = (
                reads.neighbour(own.right, Direction::Right),
                reads.neighbour(own.top, Direction::Top),
            ) else {
                return undefined(Undefined::Boundary);
            };
            // The plaquette closes when n+1's top neighbour is n+2's right neighbour.
            if right.top.face != top.right.face {
                return undefined(Undefined::IrregularPlaquette);
            }
            // Issue 12: the three torsion cells (n, n+1, n+2) and the cells they reach must
            // all be lattice cells; a stencil touching an irregular vertex closes its
            // plaquette yet is off by O(1) (168× on the split cap).
            let stencil = [own.right, own.top, right.right, right.top, top.top];
            if !lattice_face(f) || !stencil.into_iter().all(lattice_across) {
                return undefined(Undefined::IrregularPlaquette);
            }
            if !(usable(&own) && usable(&right) && usable(&top)) {
                return undefined(Undefined::SolverFailure);
            }
            let phi =
                plaquette_holonomy(own.solution.theta, right.solution.theta, top.solution.theta);
            let s = labelling.cells[f].start_edge as usize;
            let area = Cell::new(positions, &topo.faces[f], labelling.orientation, s).area();
            let r = scalar_curvature(phi, area);
            FaceRow {
                phi,
                r,
                k: 0.5 * r,
                ..FaceRow::UNDEFINED
            }
        };
        let f = FaceId(i as u32);
        let s = &solves[f];
        FaceRow {
            theta1: s.theta[0],
            theta2: s.theta[1],
            residual: s.residual,
            iterations: s.iterations,
            ..plaquette(f)
        }
    })?;
    Ok(Curvature {
        method: Method::Paper,
        faces,
        vertices: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gravity::labelling::Orientation;
    use crate::gravity::zweibein::paper_frames;
    use crate::progress::Silent;

    /// The lanes' closed-form solves are the scalar system's, bit for bit, on irregular
    /// meshes (boundaries, valences 3–7, skewed cells) in both orientations.
    #[test]
    fn four_cells_at_a_time_match_one_at_a_time() {
        let meshes = [
            crate::generate::irregular::jittered_torus(12, 0.25, 7).mesh,
            crate::generate::BuiltIn::DelaunayCap.generate(300).mesh,
        ];
        let mut solved = 0;
        for mesh in &meshes {
            let topo = Topology::build(mesh).unwrap();
            let p = &mesh.positions[..];
            for orientation in [Orientation::Anticlockwise, Orientation::Clockwise] {
                let labelling = Labelling::build(&topo, 0, orientation, 1).unwrap();
                let frames = paper_frames(&topo, p, &labelling);
                let lanes =
                    torsion(&topo, p, &labelling, &frames, Solver::Closed, &Silent).unwrap();
                for f in topo.face_ids() {
                    let at = CellAt {
                        face: f,
                        orientation,
                        start_edge: labelling.cells[f].start_edge as usize,
                    };
                    let one = cell_system(&topo, p, &frames, at)
                        .map_or(TorsionSolution::FAILED, |s| s.solve(Solver::Closed));
                    let bits = |s: &TorsionSolution| {
                        (s.theta.map(f64::to_bits), s.residual.to_bits(), s.converged)
                    };
                    assert_eq!(bits(&lanes[f]), bits(&one), "face {f}, {orientation:?}");
                    solved += one.theta[0].is_finite() as usize;
                }
            }
        }
        assert!(solved > 1500, "{solved}");
    }
}
