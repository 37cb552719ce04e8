//! Quad connectivity: twins, boundaries, vertex rings, components, Euler characteristic.
//!
//! Half-edge `h = 4 f + k` is face `f`'s local edge `k`, running from corner `k` to corner
//! `k + 1 (mod 4)`. Faces are consistently oriented after [`Topology::build`]: every
//! interior edge is used once in each direction, so `twin(h)` runs the other way.

use glam::DVec3;
use rayon::prelude::*;

use crate::mesh::QuadMesh;

mod error;
mod ids;
mod pairing;
mod walk;
pub use error::TopologyError;
pub use ids::{ElementData, FaceData, FaceId, HalfedgeData, HalfedgeId, VertexData, VertexId};
use pairing::{pair_halfedges, reorient};

/// The "no such element" index in the stored tables (a boundary half-edge's twin, an
/// isolated vertex's edge); the API gives these as `None`.
const NONE: u32 = u32::MAX;

/// (value, count) pairs sorted by value.
pub type Histogram = Vec<(usize, usize)>;

/// Connectivity of a quad mesh. Built once per mesh and shared by every later stage.
#[derive(Clone, Debug)]
pub struct Topology {
    /// The faces, consistently oriented (some may be reversed relative to the input; see
    /// `reoriented_faces`).
    pub faces: FaceData<[u32; 4]>,
    /// Number of vertices (used or not: the positions' length).
    pub num_vertices: usize,
    twin: HalfedgeData<u32>,
    /// For each vertex an outgoing half-edge; for a boundary vertex the one whose edge is on
    /// the boundary, so that walking the ring anticlockwise from it meets every face.
    /// `NONE` for a vertex no face uses.
    vertex_halfedge: VertexData<u32>,
    /// Number of faces around each vertex (0 for a vertex no face uses): its outgoing
    /// half-edges, counted once by the build (the ring check confirms they form one fan).
    valence: VertexData<u32>,
    /// Whether per-vertex work goes through the faces ([`walk`]): the vertices are
    /// numbered without regard to the faces.
    by_faces: bool,
    /// The connected components, found on first use ([`Topology::face_component`]): no
    /// curvature method needs them.
    components: std::sync::OnceLock<(FaceData<u32>, usize)>,
    /// Number of edges, interior and boundary.
    pub num_edges: usize,
    /// Number of edges with a face on one side only.
    pub num_boundary_edges: usize,
    /// Number of closed loops the boundary edges form.
    pub num_boundary_loops: usize,
    /// Number of vertices no face uses (ignored by every later stage).
    pub num_isolated_vertices: usize,
    /// Faces whose winding was reversed to make the orientation consistent.
    pub reoriented_faces: usize,
    /// What the build did that a user should know (reorientation, unused vertices).
    pub notes: Vec<String>,
}

impl Topology {
    /// Builds the connectivity of `mesh`: checks every face (indices in range, four distinct
    /// corners, non-zero area), pairs half-edges into twins by sorting them by their
    /// vertices, reorients faces when the mesh is orientable but inconsistently wound,
    /// then finds vertex rings and boundary loops (the components are found when first
    /// asked for: [`Topology::face_component`]).
    pub fn build(mesh: &QuadMesh) -> Result<Topology, TopologyError> {
        Topology::build_beside(mesh, |_| ()).map(|(topo, ())| topo)
    }

    /// [`Topology::build`], running `beside` while the vertex rings and boundary loops are
    /// found, on the topology as it is then: faces and twins known (`across`, `twin`,
    /// `num_faces`, `face_ids`), nothing about vertices yet. The labelling's search needs
    /// only the twins: it and the serial ring pass run side by side. `beside`'s result is
    /// dropped when the build fails.
    pub(crate) fn build_beside<R: Send>(
        mesh: &QuadMesh,
        beside: impl FnOnce(&Topology) -> R + Send,
    ) -> Result<(Topology, R), TopologyError> {
        let num_faces = mesh.faces.len();
        if num_faces == 0 {
            return Err(TopologyError::Empty);
        }
        if num_faces >= (u32::MAX / 4) as usize {
            return Err(TopologyError::TooLarge {
                count: num_faces,
                limit: (u32::MAX / 4) as usize - 1,
            });
        }
        check_faces(mesh)?;
        let num_vertices = mesh.positions.len();
        let mut faces = mesh.faces.clone();
        let mut pairing = pair_halfedges(&faces, num_vertices)?;
        let mut reoriented = 0;
        let mut notes = Vec::new();
        if pairing.same_direction > 0 {
            reoriented = reorient(&mut faces, &pairing)?;
            notes.push(format!(
                "reoriented {reoriented} faces so that every edge is used once in each direction"
            ));
            pairing = pair_halfedges(&faces, num_vertices)?;
            debug_assert_eq!(pairing.same_direction, 0);
        }
        let twin = HalfedgeData::from_vec(pairing.partner);
        let num_boundary_edges = twin.par_iter().filter(|&&t| t == NONE).count();
        let num_edges = (twin.len() - num_boundary_edges) / 2 + num_boundary_edges;

        let mut topo = Topology {
            faces: FaceData::from_vec(faces),
            num_vertices,
            twin,
            vertex_halfedge: VertexData::default(),
            valence: VertexData::default(),
            by_faces: false,
            components: std::sync::OnceLock::new(),
            num_edges,
            num_boundary_edges,
            num_boundary_loops: 0,
            num_isolated_vertices: 0,
            reoriented_faces: reoriented,
            notes,
        };
        let (rest, beside) = rayon::join(|| topo.vertices_and_loops(), || beside(&topo));
        let Rest {
            vertex_halfedge,
            valence,
            by_faces,
            num_isolated_vertices,
            num_boundary_loops,
        } = rest?;
        topo.vertex_halfedge = vertex_halfedge;
        topo.by_faces = by_faces;
        topo.valence = valence;
        topo.num_isolated_vertices = num_isolated_vertices;
        topo.num_boundary_loops = num_boundary_loops;
        if topo.num_isolated_vertices > 0 {
            topo.notes.push(format!(
                "{} vertices are used by no face and are ignored",
                topo.num_isolated_vertices
            ));
        }
        Ok((topo, beside))
    }

    /// What the build finds once the twins are known: the vertex rings (refusing a vertex
    /// whose faces form more than one fan) and the boundary loops.
    fn vertices_and_loops(&self) -> Result<Rest, TopologyError> {
        let rings = self.ring_starts();
        let by_faces = walk::scattered(&rings.start);
        let num_isolated_vertices = self.check_vertex_rings(&rings, by_faces)?;
        Ok(Rest {
            vertex_halfedge: rings.start,
            valence: rings.outgoing,
            by_faces,
            num_isolated_vertices,
            num_boundary_loops: self.count_boundary_loops(),
        })
    }

    /// Number of faces.
    pub fn num_faces(&self) -> usize {
        self.faces.len()
    }

    /// Number of half-edges (four per face).
    pub fn num_halfedges(&self) -> usize {
        self.twin.len()
    }

    /// Every face, in order.
    pub fn face_ids(&self) -> impl DoubleEndedIterator<Item = FaceId> + ExactSizeIterator {
        FaceId::all(self.num_faces())
    }

    /// Every vertex, used or not, in order.
    pub fn vertex_ids(&self) -> impl DoubleEndedIterator<Item = VertexId> + ExactSizeIterator {
        VertexId::all(self.num_vertices)
    }

    /// The half-edge running the other way along the same edge, in the neighbouring face;
    /// `None` on the boundary.
    #[inline]
    pub fn twin(&self, h: HalfedgeId) -> Option<HalfedgeId> {
        let t = self.twin[h];
        (t != NONE).then_some(HalfedgeId(t))
    }

    /// Asks the processor to start reading face `f`'s twins (the four across its edges)
    /// into its caches, for a walk that will soon need them and would otherwise wait.
    #[inline(always)]
    pub(crate) fn prefetch_twins(&self, f: FaceId) {
        if let Some(t) = self.twin.as_slice().get(4 * f.index()) {
            prefetch(t);
        }
    }

    /// The face across face `f`'s local edge `k`, with that edge's local index in it.
    #[inline]
    pub fn across(&self, f: FaceId, k: usize) -> Option<(FaceId, usize)> {
        self.twin(HalfedgeId::of(f, k))
            .map(|t| (t.face(), t.local()))
    }

    /// Face `f`'s four corners, in its (consistent) winding.
    #[inline]
    pub fn corners(&self, f: FaceId) -> [VertexId; 4] {
        self.faces[f].map(VertexId)
    }

    /// The vertex a half-edge starts at.
    #[inline]
    pub fn tail(&self, h: HalfedgeId) -> VertexId {
        VertexId(self.faces[h.face()][h.local()])
    }

    /// The vertex a half-edge ends at.
    #[inline]
    pub fn head(&self, h: HalfedgeId) -> VertexId {
        VertexId(self.faces[h.face()][(h.local() + 1) & 3])
    }

    /// Number of vertices that at least one face uses.
    pub fn num_used_vertices(&self) -> usize {
        self.num_vertices - self.num_isolated_vertices
    }

    /// Euler characteristic V − E + F, counting only vertices that faces use.
    pub fn euler_characteristic(&self) -> i64 {
        self.num_used_vertices() as i64 - self.num_edges as i64 + self.num_faces() as i64
    }

    /// True when every edge has a face on each side.
    pub fn is_closed(&self) -> bool {
        self.num_boundary_edges == 0
    }

    /// True when no face uses vertex `v`.
    pub fn is_isolated(&self, v: VertexId) -> bool {
        self.vertex_halfedge[v] == NONE
    }

    /// The outgoing half-edges of vertex `v`, anticlockwise around it (seen from the side
    /// the faces' winding makes outward): from an outgoing `h` the next one is
    /// `twin(prev(h))`, the edge of `h`'s face that ends at `v`, crossed. For a boundary
    /// vertex the walk starts at the outgoing boundary edge and stops at the last face.
    pub fn vertex_ring(&self, v: VertexId) -> VertexRing<'_> {
        let start = self.vertex_halfedge[v];
        VertexRing {
            topo: self,
            start,
            current: start,
        }
    }

    /// True when vertex `v` is on the boundary (some edge at it has a face on one side only).
    pub fn is_boundary_vertex(&self, v: VertexId) -> bool {
        let h = self.vertex_halfedge[v];
        h != NONE && self.twin[h as usize] == NONE
    }

    /// Number of faces around vertex `v` (0 for an isolated vertex).
    #[inline]
    pub fn valence(&self, v: VertexId) -> usize {
        self.valence[v] as usize
    }

    /// Histograms of vertex valence (number of faces): (valence, count) for interior
    /// vertices whose valence is not 4, and for boundary vertices whose valence is not 2
    /// (a corner of a grid has valence 1 and counts as irregular too).
    pub fn irregular_vertices(&self) -> (Histogram, Histogram) {
        let mut interior = std::collections::BTreeMap::new();
        let mut boundary = std::collections::BTreeMap::new();
        for v in self.vertex_ids() {
            if self.is_isolated(v) {
                continue;
            }
            let n = self.valence(v);
            if self.is_boundary_vertex(v) {
                if n != 2 {
                    *boundary.entry(n).or_insert(0) += 1;
                }
            } else if n != 4 {
                *interior.entry(n).or_insert(0) += 1;
            }
        }
        (
            interior.into_iter().collect(),
            boundary.into_iter().collect(),
        )
    }

    /// The interior vertices whose valence is not 4.
    pub fn irregular_interior_vertices(&self) -> Vec<VertexId> {
        self.vertex_ids()
            .filter(|&v| {
                !self.is_isolated(v) && !self.is_boundary_vertex(v) && self.valence(v) != 4
            })
            .collect()
    }

    /// Each vertex's outgoing half-edge to start its ring at (the boundary one where there
    /// is one), with the counts of its outgoing and outgoing boundary half-edges.
    fn ring_starts(&self) -> RingStarts {
        let mut start = VertexData::par_filled(self.num_vertices, NONE);
        let mut outgoing: VertexData<u32> = VertexData::filled(self.num_vertices, 0);
        let mut boundary_out: VertexData<u32> = VertexData::filled(self.num_vertices, 0);
        // In half-edge order, a face (its four corners and twins) at a time.
        for (f, (corners, twins)) in self.faces.iter().zip(self.twin.chunks_exact(4)).enumerate() {
            for k in 0..4 {
                let (v, h) = (corners[k] as usize, (4 * f + k) as u32);
                outgoing[v] += 1;
                if twins[k] == NONE {
                    boundary_out[v] += 1;
                    start[v] = h;
                } else if start[v] == NONE {
                    start[v] = h;
                }
            }
        }
        RingStarts {
            start,
            outgoing,
            boundary_out,
        }
    }

    /// The connected component of each face (through shared edges), numbered in the order
    /// of their lowest faces; found on first use, once.
    pub fn face_component(&self) -> &FaceData<u32> {
        &self.components.get_or_init(|| self.components()).0
    }

    /// Number of connected components (through shared edges); found on first use, once.
    pub fn num_components(&self) -> usize {
        self.components.get_or_init(|| self.components()).1
    }

    /// The connected component of each face (through shared edges), numbered in the order
    /// of their lowest faces, and their number.
    fn components(&self) -> (FaceData<u32>, usize) {
        let mut comp = FaceData::par_filled(self.num_faces(), NONE);
        let mut stack = Vec::new();
        let mut count = 0u32;
        for seed in self.face_ids() {
            if comp[seed] != NONE {
                continue;
            }
            comp[seed] = count;
            stack.push(seed);
            while let Some(f) = stack.pop() {
                for k in 0..4 {
                    if let Some((g, _)) = self.across(f, k) {
                        if comp[g] == NONE {
                            comp[g] = count;
                            stack.push(g);
                        }
                    }
                }
            }
            count += 1;
        }
        (comp, count as usize)
    }

    fn count_boundary_loops(&self) -> usize {
        if self.num_boundary_edges == 0 {
            return 0;
        }
        let mut seen: HalfedgeData<bool> = HalfedgeData::filled(self.num_halfedges(), false);
        let mut loops = 0;
        for start in HalfedgeId::all(self.num_halfedges()) {
            if self.twin[start] != NONE || seen[start] {
                continue;
            }
            loops += 1;
            let mut h = start;
            // Walk the boundary: from a boundary half-edge ending at `b`, rotate around `b`
            // through interior edges until the next boundary half-edge leaving `b`.
            loop {
                seen[h] = true;
                let mut n = h.next();
                while let Some(t) = self.twin(n) {
                    n = t.next();
                }
                h = n;
                if h == start || seen[h] {
                    break;
                }
            }
        }
        loops
    }
}

/// What [`Topology::vertices_and_loops`] finds.
struct Rest {
    vertex_halfedge: VertexData<u32>,
    valence: VertexData<u32>,
    by_faces: bool,
    num_isolated_vertices: usize,
    num_boundary_loops: usize,
}

/// What [`Topology::ring_starts`] finds.
struct RingStarts {
    start: VertexData<u32>,
    outgoing: VertexData<u32>,
    boundary_out: VertexData<u32>,
}

/// Asks the processor to start reading `x`'s cache line (nothing where it has no such
/// hint): a hint only, never a read that can fault.
#[inline(always)]
pub(crate) fn prefetch<T>(x: &T) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: a prefetch of any address reads nothing and cannot fault (SSE, which every
    // x86-64 processor has).
    unsafe {
        use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
        _mm_prefetch::<_MM_HINT_T0>(x as *const T as *const i8);
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = x;
}

/// Iterator over a vertex's outgoing half-edges, anticlockwise; see [`Topology::vertex_ring`].
pub struct VertexRing<'a> {
    topo: &'a Topology,
    start: u32,
    current: u32,
}

impl Iterator for VertexRing<'_> {
    type Item = HalfedgeId;
    fn next(&mut self) -> Option<HalfedgeId> {
        if self.current == NONE {
            return None;
        }
        let h = HalfedgeId(self.current);
        self.current = match self.topo.twin(h.prev()) {
            Some(t) if t.0 != self.start => t.0,
            _ => NONE,
        };
        Some(h)
    }
}

fn check_faces(mesh: &QuadMesh) -> Result<(), TopologyError> {
    let n = mesh.positions.len();
    // Chunk by chunk, each face's index test and repeat test without branches.
    const CHUNK: usize = 4096;
    let bad_face = |f: &[u32; 4]| {
        let out_of_range = f.iter().fold(false, |a, &v| a | (v as usize >= n));
        let repeated = (f[0] == f[1])
            | (f[0] == f[2])
            | (f[0] == f[3])
            | (f[1] == f[2])
            | (f[1] == f[3])
            | (f[2] == f[3]);
        out_of_range || repeated || quad_is_degenerate(mesh, f)
    };
    let bad = mesh
        .faces
        .par_chunks(CHUNK)
        .enumerate()
        .find_map_first(|(c, chunk)| chunk.iter().position(bad_face).map(|i| c * CHUNK + i));
    let Some(face) = bad else {
        return Ok(());
    };
    let f = &mesh.faces[face];
    if let Some(&v) = f.iter().find(|&&v| v as usize >= n) {
        return Err(TopologyError::VertexOutOfRange {
            face,
            vertex: v,
            num_vertices: n,
        });
    }
    for i in 0..4 {
        for j in i + 1..4 {
            if f[i] == f[j] {
                return Err(TopologyError::RepeatedVertex { face, vertex: f[i] });
            }
        }
    }
    Err(TopologyError::ZeroArea { face })
}

/// The largest squared edge length of a quad.
fn edge_scale(p: &[DVec3; 4]) -> f64 {
    let edge = |i: usize| (p[(i + 1) % 4] - p[i]).length_squared();
    edge(0).max(edge(1)).max(edge(2).max(edge(3)))
}

/// Clearly not degenerate, without a square root: one triangle alone more than twice the
/// bound of [`quad_is_degenerate`], where the edges' squares neither overflow nor underflow
/// (the answer of the careful test at any power-of-two scale).
fn clearly_not_degenerate(p: &[DVec3; 4]) -> bool {
    let scale = edge_scale(p);
    scale > 1e-120
        && scale < 1e120
        && (p[1] - p[0]).cross(p[2] - p[0]).length_squared() > 4e-24 * scale * scale
}

/// A quad is degenerate when both of its triangulations have (relative) zero area.
fn quad_is_degenerate(mesh: &QuadMesh, f: &[u32; 4]) -> bool {
    let at = |k: usize| mesh.positions[f[k] as usize];
    let p = [at(0), at(1), at(2), at(3)];
    // Nearly every face is clearly not degenerate at the mesh's own scale.
    if clearly_not_degenerate(&p) {
        return false;
    }
    // Measured at a unit scale, so that coordinates of extreme magnitude neither overflow
    // nor underflow (exact: a power of two).
    let m = p.iter().fold(0.0f64, |m, x| m.max(x.abs().max_element()));
    let s = if m > 2f64.powi(-100) && m < 2f64.powi(100) {
        1.0
    } else {
        crate::mesh::unit_scale(&p)
    };
    // At s = 1 the quick test was just made on these very corners.
    let p = if s == 1.0 {
        p
    } else {
        let q = p.map(|x| x * s);
        if clearly_not_degenerate(&q) {
            return false;
        }
        q
    };
    let scale = edge_scale(&p);
    let area =
        (p[1] - p[0]).cross(p[2] - p[0]).length() + (p[2] - p[0]).cross(p[3] - p[0]).length();
    let area2 =
        (p[2] - p[1]).cross(p[3] - p[1]).length() + (p[3] - p[1]).cross(p[0] - p[1]).length();
    // 1e-12 relative: far below any real mesh's aspect ratio, far above rounding of exactly
    // collinear corners.
    !(area > 1e-12 * scale || area2 > 1e-12 * scale)
}
