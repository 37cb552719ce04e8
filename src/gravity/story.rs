//! One cell's way through the construction, every intermediate quantity kept: what the
//! viewer's walkthrough shows (METHOD §2–5, the paper method, for one picked cell).
//!
//! Everything here is computed with the engine's own functions ([`Cell`], [`Frame`],
//! [`cell_system`], [`TorsionProblem::solve`]), so the numbers on screen are the engine's.

use glam::{DVec2, DVec3};

use super::labelling::{CellLabel, Direction, Labelling};
use super::paper::{plaquette_holonomy, scalar_curvature};
use super::torsion::{
    cell_system, rot, CellAt, CellSystem, Solver, TorsionProblem, TorsionSolution,
};
use super::zweibein::{Cell, Frame, Zweibein};
use crate::topology::{FaceData, FaceId, Topology, VertexId};

/// A neighbour of the cell under the labelling propagated from it, with its own torsion
/// solve in that labelling.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Neighbour {
    /// The neighbouring face.
    pub face: FaceId,
    /// The label propagated from the cell (its own label, except across a clash).
    pub label: CellLabel,
    /// Its own triangular-gauge frame, the one the link angles carry.
    pub frame: Frame,
    /// Its torsion solve under that label (None on the boundary).
    pub solution: Option<TorsionSolution>,
}

/// Everything the walkthrough shows for one cell `n`.
#[derive(Clone, Debug, PartialEq)]
pub struct CellStory {
    /// The cell n.
    pub face: FaceId,
    /// Its label (start edge, n1, n2).
    pub label: CellLabel,
    /// Vertex indices of the corners A (bottom-left), B (bottom-right), D (top-right),
    /// C (top-left).
    pub corners: [u32; 4],
    /// Its corners and lower triangle under the labelling.
    pub cell: Cell,
    /// The triangular-gauge frame `N = unit(E1 × E2)`, `t2 = unit(E2)`, `t1 = t2 × N`.
    pub frame: Option<Frame>,
    /// The zweibein `e_a^μ` of the cell in that frame.
    pub zweibein: Option<Zweibein>,
    /// The paper's (x, y)-chart zweibein, where the surface does not turn vertical.
    pub chart: Option<Zweibein>,
    /// n+1 (across the right edge), n+2 (across the top edge), n+1+2 (across n+1's top
    /// edge) and the face across n+2's right edge (the same face when the plaquette closes).
    pub right: Option<Neighbour>,
    /// n+2.
    pub top: Option<Neighbour>,
    /// n+1+2, reached through n+1.
    pub diagonal: Option<FaceId>,
    /// The face across n+2's right edge.
    pub diagonal_from_top: Option<FaceId>,
    /// n+1+2's own triangular-gauge frame.
    pub diagonal_frame: Option<Frame>,
    /// The torsion system `Rot(θ1) u = w + Rot(θ2) v` and its solution.
    pub problem: Option<TorsionProblem>,
    /// Its solution (θ1, θ2).
    pub solution: Option<TorsionSolution>,
    /// `Φ = wrap(θ1(n) + θ2(n+1) − θ1(n+2) − θ2(n))`, when the plaquette closes.
    pub phi: Option<f64>,
    /// Whether every face of the paper method's stencil has only valence-4 interior
    /// corners (the lattice assumption; otherwise Φ and R are undefined).
    pub lattice_stencil: bool,
    /// `R = 4 sin(Φ/2) / A`.
    pub r: Option<f64>,
}

fn neighbour(
    topo: &Topology,
    positions: &[DVec3],
    labelling: &Labelling,
    f: FaceId,
    d: Direction,
    solver: Solver,
) -> Option<Neighbour> {
    let (g, label) = labelling.neighbour(topo, f, d)?;
    let s = label.start_edge as usize;
    // The frame the engine uses for g: from g's own labelling (the propagated one differs
    // only across a labelling clash).
    let frame = own_frame(topo, positions, labelling, g, labelling.cells[g])?;
    let solution = system(topo, positions, labelling, g, s).map(|c| c.solve(solver));
    Some(Neighbour {
        face: g,
        label,
        frame,
        solution,
    })
}

/// The triangular-gauge frame of face `g` under `label`.
fn own_frame(
    topo: &Topology,
    positions: &[DVec3],
    labelling: &Labelling,
    g: FaceId,
    label: CellLabel,
) -> Option<Frame> {
    let c = Cell::new(
        positions,
        &topo.faces[g],
        labelling.orientation,
        label.start_edge as usize,
    );
    Frame::triangular_gauge(c.e1(), c.e2())
}

/// The torsion system of face `g` with start edge `s`, over the paper frames of the faces
/// it touches (each in its own labelling, as the engine computes them).
fn system(
    topo: &Topology,
    positions: &[DVec3],
    labelling: &Labelling,
    g: FaceId,
    s: usize,
) -> Option<CellSystem> {
    let o = labelling.orientation;
    let right = topo.across(g, o.edge(s, Direction::Right))?.0;
    let top = topo.across(g, o.edge(s, Direction::Top))?.0;
    // Only the three frames the system reads are computed.
    let mut frames = FaceData::filled(topo.num_faces(), Frame::NAN);
    for h in [g, right, top] {
        frames[h] = own_frame(topo, positions, labelling, h, labelling.cells[h])?;
    }
    let at = CellAt {
        face: g,
        orientation: o,
        start_edge: s,
    };
    cell_system(topo, positions, &frames, at)
}

impl CellStory {
    /// The story of cell `f` under `labelling`, computed with the engine's functions.
    pub fn new(
        topo: &Topology,
        positions: &[DVec3],
        labelling: &Labelling,
        solver: Solver,
        f: FaceId,
    ) -> CellStory {
        let label = labelling.cells[f];
        let o = labelling.orientation;
        let s = label.start_edge as usize;
        let q = topo.faces[f];
        let corners = o.corners(s).map(|k| q[k]);
        let cell = Cell::new(positions, &q, o, s);
        let frame = Frame::triangular_gauge(cell.e1(), cell.e2());
        let zweibein = frame.map(|fr| Zweibein::new(&fr, cell.e1(), cell.e2()));
        let chart = Zweibein::in_xy_chart(cell.a, cell.b, cell.c);
        let right = neighbour(topo, positions, labelling, f, Direction::Right, solver);
        let top = neighbour(topo, positions, labelling, f, Direction::Top, solver);
        let across = |n: &Neighbour, d: Direction| {
            let k = o.edge(n.label.start_edge as usize, d);
            topo.across(n.face, k).map(|(h, _)| h)
        };
        let diagonal = right.as_ref().and_then(|n| across(n, Direction::Top));
        let diagonal_from_top = top.as_ref().and_then(|n| across(n, Direction::Right));
        let diagonal_frame =
            diagonal.and_then(|h| own_frame(topo, positions, labelling, h, labelling.cells[h]));
        let own_system = system(topo, positions, labelling, f, s);
        // As the engine solves it (from the references as measured).
        let solution = own_system.as_ref().map(|c| c.solve(solver));
        let problem = own_system.map(|c| c.problem);
        let closes = diagonal.is_some() && diagonal == diagonal_from_top;
        // The engine's lattice rule (paper method): every face of the stencil — n, n+1,
        // n+2 and the faces their torsion cells reach — has only valence-4 interior corners.
        let lattice_vertex = |v: VertexId| topo.is_boundary_vertex(v) || topo.valence(v) == 4;
        let stencil = [
            Some(f),
            right.as_ref().map(|n| n.face),
            top.as_ref().map(|n| n.face),
            right.as_ref().and_then(|n| across(n, Direction::Right)),
            diagonal,
            top.as_ref().and_then(|n| across(n, Direction::Top)),
        ];
        let lattice_stencil = stencil
            .into_iter()
            .flatten()
            .all(|g| topo.corners(g).into_iter().all(lattice_vertex));
        let phi = match (closes && lattice_stencil, solution, right, top) {
            (true, Some(own), Some(r), Some(t)) => match (r.solution, t.solution) {
                (Some(rs), Some(ts)) => Some(plaquette_holonomy(own.theta, rs.theta, ts.theta)),
                _ => None,
            },
            _ => None,
        };
        let r = phi.map(|p| scalar_curvature(p, cell.area()));
        CellStory {
            face: f,
            label,
            corners,
            cell,
            frame,
            zweibein,
            chart,
            right,
            top,
            diagonal,
            diagonal_from_top,
            diagonal_frame,
            problem,
            solution,
            phi,
            lattice_stencil,
            r,
        }
    }

    /// The right edge `u = e_2(n+1)` carried into n's frame by `Rot(θ1)`, and the top edge
    /// `v = e_1(n+2)` by `Rot(θ2)`, as 3D vectors in n's plane: before the rotation (the
    /// components read in n's frame as they are) and after. With the rotations, the quad
    /// closes: `B + Rot(θ1)u = C + Rot(θ2)v` up to the residual.
    pub fn closure(&self) -> Option<[(DVec3, DVec3); 2]> {
        let (frame, p, s) = (self.frame?, self.problem?, self.solution?);
        let to3 = |x: DVec2| frame.t1 * x.x + frame.t2 * x.y;
        Some([
            (to3(p.u), to3(rot(s.theta[0], p.u))),
            (to3(p.v), to3(rot(s.theta[1], p.v))),
        ])
    }

    /// The polar angle, in each face's own frame, of a vector parallel-transported around
    /// the plaquette n → n+1 → n+1+2 → n+2 → n, starting along n's t1: the angles at the
    /// five stops. The last minus the first is Φ (before wrapping).
    pub fn transport_angles(&self) -> Option<[f64; 5]> {
        let own = self.solution?.theta;
        let r = self.right?.solution?.theta;
        let t = self.top?.solution?.theta;
        self.phi?;
        // x_g = Rot(−θ) x_f across a link whose θ carries g's frame into f's, and Rot(θ)
        // lowers a polar angle by θ: each step adds (or, walking a link backwards,
        // subtracts) its θ.
        let a1 = own[0];
        let a2 = a1 + r[1];
        let a3 = a2 - t[0];
        let a4 = a3 - own[1];
        Some([0.0, a1, a2, a3, a4])
    }
}
