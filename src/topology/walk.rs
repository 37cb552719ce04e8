//! Per-vertex work in the order that reads the faces best (issue 17). A vertex's work
//! walks its ring, reading the faces around it. In vertex order, consecutive vertices'
//! rings lie side by side when the mesh was numbered sensibly (grids, remeshes, converted
//! triangle meshes whose triangles came in order), and far apart when its vertices were
//! numbered at random (points triangulated as they came): there every walk reads faces all
//! over the mesh. Such meshes are done face by face instead: each vertex from the face its
//! ring starts in, so that the faces around it are read near those just read. The build
//! decides which ([`scattered`]); either way every vertex gets the same value.

use rayon::prelude::*;

use super::{FaceId, HalfedgeId, RingStarts, Topology, TopologyError, VertexData, VertexId};
use super::{VertexRing, NONE};
use crate::progress::{par_map3, par_scatter3, Cancelled, Columns3, Progress, Scatter3, Stage};

/// How far apart, in faces, consecutive vertices' rings may typically start before the
/// vertices count as numbered without regard to the faces: a few thousand faces' data
/// (tens of bytes each per pass) is what a core's caches hold.
const NEAR: u32 = 2048;

/// Whether the vertices are numbered without regard to the faces: of about 4096 evenly
/// spaced pairs of consecutive vertices, more than one in 16 have rings starting more than
/// [`NEAR`] faces apart. On a regular grid about one pair in a row's length does (a row's
/// end); on the random-Delaunay cap split into quads the first sixth of the vertices (the
/// random points, before the edges' midpoints and the triangles' centroids) do.
pub(super) fn scattered(start: &VertexData<u32>) -> bool {
    let n = start.len();
    let step = (n / 4096).max(1);
    let (mut pairs, mut far) = (0usize, 0usize);
    for v in (0..n.saturating_sub(1)).step_by(step) {
        let (a, b) = (start[v], start[v + 1]);
        if a != NONE && b != NONE {
            pairs += 1;
            far += usize::from((a / 4).abs_diff(b / 4) > NEAR);
        }
    }
    16 * far > pairs
}

/// The corners of face `f` whose ring starts in it (`start[v]`, v's start half-edge, is
/// one of f's).
#[inline]
fn starts_in(
    corners: [u32; 4],
    start: &VertexData<u32>,
    f: FaceId,
) -> impl Iterator<Item = VertexId> + '_ {
    (0..4)
        .filter(move |&k| start[corners[k] as usize] == HalfedgeId::of(f, k).0)
        .map(move |k| VertexId(corners[k]))
}

impl Topology {
    /// The vertices whose rings start in face `f` (whose start half-edge, the first of
    /// [`Topology::vertex_ring`], is one of `f`'s): every vertex a face uses is among one
    /// face's, so going through the faces reaches each once.
    #[inline]
    pub fn ring_starts_in(&self, f: FaceId) -> impl Iterator<Item = VertexId> + '_ {
        starts_in(self.faces[f], &self.vertex_halfedge, f)
    }

    /// Whether per-vertex work goes face by face, each vertex from the face its ring
    /// starts in: the build found the vertices numbered without regard to the faces
    /// (consecutive vertices' rings far apart, as when random points are triangulated).
    pub fn walks_by_faces(&self) -> bool {
        self.by_faces
    }

    /// `f(v)` for every vertex a face uses, as three columns (`fill` at isolated
    /// vertices), in parallel with progress of `stage`: in vertex order, or face by face
    /// where the vertices are numbered without regard to the faces (the holonomy method's
    /// ring sums on a cap of 617k quads numbered at random: 0.047–0.067 s in vertex order,
    /// 0.030–0.040 s face by face; on a 1M-quad cube-sphere 0.009–0.012 s in vertex order,
    /// 0.016–0.022 s face by face).
    pub fn par_vertex_map3<A, B, C>(
        &self,
        fill: (A, B, C),
        stage: Stage,
        progress: &dyn Progress,
        f: impl Fn(VertexId) -> (A, B, C) + Sync,
    ) -> Result<Columns3<A, B, C>, Cancelled>
    where
        A: Send + Sync + Copy,
        B: Send + Sync + Copy,
        C: Send + Sync + Copy,
    {
        // `f` is moved into the one closure of the branch taken, so that each calls it
        // from one place (a closure called from two made the ring check nearly three
        // times slower: see `fans_at`).
        if !self.by_faces {
            return par_map3(self.num_vertices, stage, progress, move |i| {
                let v = VertexId(i as u32);
                if self.is_isolated(v) {
                    fill
                } else {
                    f(v)
                }
            });
        }
        let put = move |i: usize, out: &Scatter3<'_, A, B, C>| {
            for v in self.ring_starts_in(FaceId(i as u32)) {
                // SAFETY: face i yields v only at the corner k where v's one start
                // half-edge is 4 i + k: no other face, and no other corner, yields it.
                unsafe { out.put(v.index(), f(v)) };
            }
        };
        // Every vertex is reached when none is isolated (each used one has a start).
        let all = self.num_isolated_vertices == 0;
        let (n, faces) = (self.num_vertices, self.num_faces());
        // SAFETY: `put` puts each vertex at most once (above).
        unsafe { par_scatter3(n, fill, all, faces, stage, progress, put) }
    }

    /// [`Topology::par_vertex_map3`] with one column.
    pub fn par_vertex_map<T: Send + Sync + Copy>(
        &self,
        fill: T,
        stage: Stage,
        progress: &dyn Progress,
        f: impl Fn(VertexId) -> T + Sync,
    ) -> Result<VertexData<T>, Cancelled> {
        let (values, _, _) =
            self.par_vertex_map3((fill, (), ()), stage, progress, |v| (f(v), (), ()))?;
        Ok(VertexData::from_vec(values))
    }

    /// Whether used vertex `v`'s faces form more than one fan: more than one outgoing
    /// boundary half-edge, or a walk from its start that misses some of its faces. Always
    /// inlined: as a closure called from both orders of [`Self::check_vertex_rings`], the
    /// check in vertex order took 0.028 s instead of 0.010 s on the 1M-quad sphere (min of
    /// 15 builds).
    #[inline(always)]
    fn fans_at(&self, rings: &RingStarts, v: VertexId) -> bool {
        let RingStarts {
            start,
            outgoing,
            boundary_out,
        } = rings;
        let ring = VertexRing {
            topo: self,
            start: start[v],
            current: start[v],
        };
        outgoing[v] != 0 && (boundary_out[v] > 1 || ring.count() != outgoing[v] as usize)
    }

    /// The number of vertices no face uses; refuses a vertex whose faces form more than one
    /// fan (walking each ring from its start in `rings`; face by face when `by_faces`:
    /// on the randomly numbered 617k-quad cap the walks took 0.06 s in vertex order).
    pub(super) fn check_vertex_rings(
        &self,
        rings: &RingStarts,
        by_faces: bool,
    ) -> Result<usize, TopologyError> {
        let RingStarts {
            start,
            outgoing,
            boundary_out,
        } = rings;
        let num_isolated = outgoing.iter().filter(|&&n| n == 0).count();
        // The lowest vertex whose faces form more than one fan.
        let fault = if by_faces {
            (0..self.num_faces() as u32)
                .into_par_iter()
                .with_min_len(4096)
                .filter_map(|f| {
                    let f = FaceId(f);
                    starts_in(self.faces[f], start, f)
                        .filter(|&v| self.fans_at(rings, v))
                        .min()
                })
                .min()
        } else {
            (0..self.num_vertices as u32)
                .into_par_iter()
                .map(VertexId)
                .find_first(|&v| self.fans_at(rings, v))
        };
        match fault {
            None => Ok(num_isolated),
            Some(v) => Err(TopologyError::NonManifoldVertex {
                vertex: v.0,
                fans: if boundary_out[v] > 1 {
                    boundary_out[v] as usize
                } else {
                    2
                },
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generate::irregular::Rng;
    use crate::generate::{cube_sphere, BuiltIn};
    use crate::mesh::QuadMesh;
    use crate::progress::Silent;

    /// The mesh with its vertices renumbered by a fixed shuffle (and one unused vertex
    /// added at the end).
    fn shuffled(mesh: &QuadMesh) -> QuadMesh {
        let n = mesh.positions.len();
        let mut order: Vec<u32> = (0..n as u32).collect();
        let mut rng = Rng::new(0x2545_f491_4f6c_dd1d);
        for i in (1..n).rev() {
            order.swap(i, (rng.next_u64() % (i as u64 + 1)) as usize);
        }
        // order[new] = old; new_of[old] = new.
        let mut new_of = vec![0u32; n];
        for (new, &old) in order.iter().enumerate() {
            new_of[old as usize] = new as u32;
        }
        let mut positions: Vec<_> = order.iter().map(|&o| mesh.positions[o as usize]).collect();
        positions.push(glam::DVec3::splat(7.0));
        QuadMesh {
            positions,
            faces: mesh
                .faces
                .iter()
                .map(|f| f.map(|v| new_of[v as usize]))
                .collect(),
        }
    }

    /// Grids and remeshes walk in vertex order; the random-Delaunay cap (random points)
    /// and a shuffled sphere face by face.
    #[test]
    fn randomly_numbered_vertices_are_walked_by_faces() {
        let sphere = cube_sphere(60).mesh;
        let cap = BuiltIn::DelaunayCap.generate(4000).mesh;
        let walks = |m: &QuadMesh| Topology::build(m).unwrap().walks_by_faces();
        assert!(!walks(&sphere));
        assert!(!walks(&BuiltIn::Torus.generate(80).mesh));
        assert!(walks(&shuffled(&sphere)));
        assert!(walks(&cap));
    }

    /// Either way, every vertex the same values (and the fill at an unused one), on a mesh
    /// without unused vertices (no fill first) and on one with.
    #[test]
    fn both_orders_give_the_same_values() {
        for mesh in [
            BuiltIn::DelaunayCap.generate(4000).mesh,
            shuffled(&cube_sphere(20).mesh),
        ] {
            let mut topo = Topology::build(&mesh).unwrap();
            let fill = (f64::NAN, u32::MAX, u32::MAX);
            let columns = |topo: &Topology| {
                let value = |v: VertexId| {
                    let ring: Vec<u32> = topo.vertex_ring(v).map(|h| h.0).collect();
                    (
                        ring.iter().map(|&h| h as f64).sum::<f64>(),
                        ring.len() as u32,
                        v.0,
                    )
                };
                topo.par_vertex_map3(fill, Stage::Curvature, &Silent, value)
                    .unwrap()
            };
            // In the order the build chose, then in the other.
            let chosen = columns(&topo);
            topo.by_faces = !topo.by_faces;
            let other = columns(&topo);
            assert_eq!(chosen.1, other.1);
            assert_eq!(chosen.2, other.2);
            let bits = |c: &Vec<f64>| c.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&chosen.0), bits(&other.0));
            assert!(chosen
                .2
                .iter()
                .enumerate()
                .all(|(v, &w)| { (w == u32::MAX) == topo.is_isolated(VertexId(v as u32)) }));
        }
    }
}
