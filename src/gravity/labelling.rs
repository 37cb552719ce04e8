//! The (n1, n2) labelling (METHOD §2): breadth-first propagation of a seed face's
//! orientation and start edge over the mesh.
//!
//! Each face `f` gets a start edge `s(f)` (its local edge on the `-n2`, "bottom", side) and
//! integer labels. The direction → local edge map is, all mod 4:
//!
//! | direction    | anticlockwise | clockwise |
//! |--------------|---------------|-----------|
//! | `-2` bottom  | `s`           | `s`       |
//! | `+1` right   | `s + 1`       | `s - 1`   |
//! | `+2` top     | `s + 2`       | `s - 2`   |
//! | `-1` left    | `s + 3`       | `s - 3`   |

use rayon::prelude::*;
use thiserror::Error;

use crate::topology::{prefetch, FaceData, FaceId, HalfedgeId, Topology};

/// Whether `+n1 → +n2` turns anticlockwise or clockwise relative to the faces' winding.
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
pub enum Orientation {
    #[default]
    #[serde(rename = "ccw")]
    /// `+n1 → +n2` turns anticlockwise seen from the side the winding makes outward.
    Anticlockwise,
    #[serde(rename = "cw")]
    /// It turns clockwise.
    Clockwise,
}

/// The four lattice directions of a cell.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Direction {
    /// `-2`, towards `n2 - 1`.
    Bottom,
    /// `+1`, towards `n1 + 1`.
    Right,
    /// `+2`, towards `n2 + 1`.
    Top,
    /// `-1`, towards `n1 - 1`.
    Left,
}

impl Direction {
    /// The paper's neighbour order -1, +2, +1, -2 (its f2, f3, f4, f5), used by the BFS.
    pub const PAPER_ORDER: [Direction; 4] = [
        Direction::Left,
        Direction::Top,
        Direction::Right,
        Direction::Bottom,
    ];

    /// The direction the other way.
    pub fn opposite(self) -> Direction {
        match self {
            Direction::Bottom => Direction::Top,
            Direction::Right => Direction::Left,
            Direction::Top => Direction::Bottom,
            Direction::Left => Direction::Right,
        }
    }

    /// The change of (n1, n2) when crossing the edge in this direction.
    pub fn step(self) -> (i32, i32) {
        match self {
            Direction::Bottom => (0, -1),
            Direction::Right => (1, 0),
            Direction::Top => (0, 1),
            Direction::Left => (-1, 0),
        }
    }
}

impl Orientation {
    /// Offset of direction `d`'s local edge from the start edge.
    #[inline]
    pub fn offset(self, d: Direction) -> usize {
        match (self, d) {
            (_, Direction::Bottom) => 0,
            (_, Direction::Top) => 2,
            (Orientation::Anticlockwise, Direction::Right)
            | (Orientation::Clockwise, Direction::Left) => 1,
            (Orientation::Anticlockwise, Direction::Left)
            | (Orientation::Clockwise, Direction::Right) => 3,
        }
    }

    /// The local edge in direction `d` of a face with start edge `s`.
    #[inline]
    pub fn edge(self, s: usize, d: Direction) -> usize {
        (s + self.offset(d)) & 3
    }

    /// Local corner indices of the cell's corners (bottom-left A, bottom-right B, top-right
    /// D, top-left C) for start edge `s`.
    #[inline]
    pub fn corners(self, s: usize) -> [usize; 4] {
        let o = match self {
            Orientation::Anticlockwise => [0, 1, 2, 3],
            Orientation::Clockwise => [1, 0, 3, 2],
        };
        [
            (s + o[0]) & 3,
            (s + o[1]) & 3,
            (s + o[2]) & 3,
            (s + o[3]) & 3,
        ]
    }

    /// The start edge a neighbour gets when it is reached across its local edge `k` from
    /// the direction `d` (so that edge is the neighbour's `d.opposite()` edge).
    #[inline]
    pub fn start_edge_across(self, k: usize, d: Direction) -> usize {
        (k + 4 - self.offset(d.opposite())) & 3
    }
}

/// Errors in the labelling's inputs.
#[derive(Clone, Debug, Error, PartialEq, Eq)]
pub enum LabellingError {
    #[error("seed face {seed} does not exist (the mesh has {num_faces} faces, 0..{num_faces})")]
    /// The seed is not a face of the mesh.
    InvalidSeed {
        /// The seed asked for.
        seed: usize,
        /// The number of faces the mesh has.
        num_faces: usize,
    },
    #[error("start edge {start_edge} is not a local edge of a quad, expected 0, 1, 2 or 3")]
    /// The start edge is not 0–3.
    InvalidStartEdge {
        /// The start edge asked for.
        start_edge: usize,
    },
}

/// How many places on in the search's queue a face's twins are asked for (and half as
/// many, its neighbours' labels): on the 1M-quad cube-sphere the serial search took
/// 45–56 ms asking for nothing ahead, 35–36 ms at 32 (64 no better).
const AHEAD: usize = 32;

/// What a face is given by the labelling: its start edge and (n1, n2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct CellLabel {
    /// The local edge on the face's bottom (`−n2`) side, 0–3.
    pub start_edge: u8,
    /// The face's position along the first lattice direction (the seed is 1).
    pub n1: i32,
    /// The face's position along the second lattice direction (the seed is 1).
    pub n2: i32,
}

/// The labelling of every face from the seed(s).
#[derive(Clone, Debug)]
pub struct Labelling {
    /// Which way round a face its directions right, top, left, bottom run.
    pub orientation: Orientation,
    /// The user's seed face, then one seed per other connected component (its lowest face).
    pub seeds: Vec<FaceId>,
    /// Per face: start edge and (n1, n2).
    pub cells: FaceData<CellLabel>,
    /// The faces in the order the breadth-first search reached them (the viewer animates it).
    pub bfs_order: Vec<FaceId>,
    /// Links where propagation disagrees with the label the far face got first, each as the
    /// half-edge `4 f + k` of its lower-numbered side.
    pub clashes: Vec<HalfedgeId>,
    /// Of those, the links where the start edge (the frame of the labelling) disagrees,
    /// not only the integer labels (as on a torus's wrap-around seam).
    pub frame_clashes: usize,
}

impl Labelling {
    /// Labels `topo` from `seed` (start edge `start_edge`, `(n1, n2) = (1, 1)`), breadth
    /// first in the paper's neighbour order; every other connected component is labelled
    /// from its lowest-index face with start edge 0.
    pub fn build(
        topo: &Topology,
        seed: usize,
        orientation: Orientation,
        start_edge: usize,
    ) -> Result<Labelling, LabellingError> {
        let n = topo.num_faces();
        if seed >= n {
            return Err(LabellingError::InvalidSeed { seed, num_faces: n });
        }
        if start_edge > 3 {
            return Err(LabellingError::InvalidStartEdge { start_edge });
        }
        const UNSET: CellLabel = CellLabel {
            start_edge: u8::MAX,
            n1: 0,
            n2: 0,
        };
        let mut cells = FaceData::par_filled(n, UNSET);
        let mut bfs_order = Vec::with_capacity(n);
        // (The topology's twins are all the search reads: it may run while the topology's
        // vertex rings are still being found — `Topology::build_beside` — and it finds the
        // seeds of the other connected components itself.)
        let mut seeds = Vec::new();
        // The order the search reaches the faces is its queue: faces are appended when
        // labelled and taken from `head` on.
        let mut head = 0;
        let mut next_unlabelled = 0usize;
        let mut current = Some((FaceId::new(seed), start_edge));
        while let Some((s_face, s_edge)) = current {
            seeds.push(s_face);
            cells[s_face] = CellLabel {
                start_edge: s_edge as u8,
                n1: 1,
                n2: 1,
            };
            bfs_order.push(s_face);
            while let Some(&f) = bfs_order.get(head) {
                // Faces come off the queue far apart in the mesh: what the faces a few
                // places on will read is asked for now (their twins, then their
                // neighbours' labels), so that it is at hand when they come.
                if let Some(&ahead) = bfs_order.get(head + AHEAD) {
                    topo.prefetch_twins(ahead);
                }
                if let Some(&near) = bfs_order.get(head + AHEAD / 2) {
                    for k in 0..4 {
                        if let Some((g, _)) = topo.across(near, k) {
                            prefetch(&cells[g]);
                        }
                    }
                }
                head += 1;
                let here = cells[f];
                for d in Direction::PAPER_ORDER {
                    let k = orientation.edge(here.start_edge as usize, d);
                    if let Some((g, kg)) = topo.across(f, k) {
                        if cells[g].start_edge == u8::MAX {
                            cells[g] = propagate(orientation, here, d, kg);
                            bfs_order.push(g);
                        }
                    }
                }
            }
            while next_unlabelled < n && cells[next_unlabelled].start_edge != u8::MAX {
                next_unlabelled += 1;
            }
            current = (next_unlabelled < n).then_some((FaceId::new(next_unlabelled), 0));
        }

        // Every link checked, in parallel ranges of faces (the search above is serial; on
        // a million faces 8.5 → 4.5 ms on two threads): the ranges' clashes in order.
        const RANGE: usize = 1 << 14;
        let ranges: Vec<(Vec<HalfedgeId>, usize)> = (0..n.div_ceil(RANGE))
            .into_par_iter()
            .map(|r| {
                let (mut clashes, mut frame_clashes) = (Vec::new(), 0);
                for f in (r * RANGE..((r + 1) * RANGE).min(n)).map(FaceId::new) {
                    let here = cells[f];
                    for d in Direction::PAPER_ORDER {
                        let k = orientation.edge(here.start_edge as usize, d);
                        let h = HalfedgeId::of(f, k);
                        if let Some(t) = topo.twin(h) {
                            if t < h {
                                continue;
                            }
                            let (g, kg) = (t.face(), t.local());
                            let predicted = propagate(orientation, here, d, kg);
                            if predicted != cells[g] {
                                clashes.push(h);
                                if predicted.start_edge != cells[g].start_edge {
                                    frame_clashes += 1;
                                }
                            }
                        }
                    }
                }
                (clashes, frame_clashes)
            })
            .collect();
        let frame_clashes = ranges.iter().map(|r| r.1).sum();
        let mut clashes: Vec<HalfedgeId> = ranges.into_iter().flat_map(|r| r.0).collect();
        clashes.sort_unstable();
        Ok(Labelling {
            orientation,
            seeds,
            cells,
            bfs_order,
            clashes,
            frame_clashes,
        })
    }

    /// The face across `f`'s edge in direction `d` (under `f`'s own labelling), and the
    /// label it would get by propagation from `f`.
    pub fn neighbour(
        &self,
        topo: &Topology,
        f: FaceId,
        d: Direction,
    ) -> Option<(FaceId, CellLabel)> {
        let here = self.cells[f];
        let k = self.orientation.edge(here.start_edge as usize, d);
        topo.across(f, k)
            .map(|(g, kg)| (g, propagate(self.orientation, here, d, kg)))
    }
}

/// The label face `g` gets when reached from a face labelled `from` across `from`'s edge in
/// direction `d`, which is `g`'s local edge `kg`.
#[inline]
pub fn propagate(orientation: Orientation, from: CellLabel, d: Direction, kg: usize) -> CellLabel {
    let (d1, d2) = d.step();
    CellLabel {
        start_edge: orientation.start_edge_across(kg, d) as u8,
        n1: from.n1 + d1,
        n2: from.n2 + d2,
    }
}

/// The faces of the stencil of `f`: n+1, n+2, n+1+2, n−1, n−2 (walking through shared
/// edges with the propagated labelling).
pub fn stencil(topo: &Topology, l: &Labelling, f: FaceId) -> [Option<FaceId>; 5] {
    let right = l.neighbour(topo, f, Direction::Right);
    let top = l.neighbour(topo, f, Direction::Top);
    let diagonal = right.and_then(|(g, label)| {
        let k = l
            .orientation
            .edge(label.start_edge as usize, Direction::Top);
        topo.across(g, k).map(|(h, _)| h)
    });
    [
        right.map(|x| x.0),
        top.map(|x| x.0),
        diagonal,
        l.neighbour(topo, f, Direction::Left).map(|x| x.0),
        l.neighbour(topo, f, Direction::Bottom).map(|x| x.0),
    ]
}
