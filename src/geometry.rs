//! Shared geometric primitives, written once: the quad normal every stage uses, corner
//! angles, the pieces of the centroid dual cells, and the face sides sorted by edge that
//! every stage scanning edges shares.

use glam::DVec3;

/// The cross product of the quad `p`'s diagonals, (p₂ − p₀) × (p₃ − p₁): its normal, of
/// length twice its area when it is planar (for a non-planar quad, twice the area of its
/// projection onto the plane this normal defines). The convention of METHOD §6's frames.
#[inline]
pub fn quad_normal(p: &[DVec3; 4]) -> DVec3 {
    (p[2] - p[0]).cross(p[3] - p[1])
}

/// The angle at corner `at` between the directions to `a` and `b`, in [0, π].
#[inline]
pub fn corner_angle(at: DVec3, a: DVec3, b: DVec3) -> f64 {
    (a - at).angle_between(b - at)
}

/// The pieces of quad `p`'s centroid dual cell, by corner k: the quadrilateral (corner,
/// midpoint of the next edge, centroid, midpoint of the previous edge), as
/// `½ |(c − p_k) × (m_next − m_prev)|`. The four pieces tile the quad when it is planar; a
/// vertex's dual cell is the sum of its pieces around it.
#[inline]
pub fn quad_dual_pieces(p: &[DVec3; 4]) -> [f64; 4] {
    let centroid = (p[0] + p[1] + p[2] + p[3]) * 0.25;
    std::array::from_fn(|k| dual_piece_about(p, centroid, k))
}

#[inline]
fn dual_piece_about(p: &[DVec3; 4], centroid: DVec3, k: usize) -> f64 {
    let q = |i: usize| p[i & 3];
    let m_next = (q(k) + q(k + 1)) * 0.5;
    let m_prev = (q(k) + q(k + 3)) * 0.5;
    0.5 * (centroid - q(k)).cross(m_next - m_prev).length()
}

/// One side of a face: the edge's two vertices, low then high, the face, and whether the
/// face runs along it from low to high.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct EdgeSide {
    /// The edge's lower vertex.
    pub low: u32,
    /// The edge's higher vertex.
    pub high: u32,
    /// The face this side belongs to.
    pub face: u32,
    /// True when the face runs from `low` to `high`.
    pub forward: bool,
}

/// Every side of every face of a polygon mesh, sorted by edge (then face): the sides on one
/// edge are adjacent. Built once per mesh ([`crate::mesh::PolygonSoup::sorted_edges`]) and
/// handed to each stage that scans edges — the strict check, the triangle pairing, the
/// statistics.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SortedEdges(Vec<EdgeSide>);

impl SortedEdges {
    /// Sorts `sides` (into `EdgeSide`'s order: low, high, face, direction): by a counting
    /// sort on the low vertex (`crate::buckets`) and a small sort of each vertex's sides
    /// (a few, packed as one integer each), O(sides); sparse vertex numbers (more than
    /// twice as many as the sides) or faces past 2³¹ by a comparison sort.
    pub fn new(mut sides: Vec<EdgeSide>) -> SortedEdges {
        use rayon::prelude::*;
        let (keys, faces) = sides
            .par_iter()
            .map(|s| (s.low as usize + 1, s.face as usize + 1))
            .reduce(|| (0, 0), |a, b| (a.0.max(b.0), a.1.max(b.1)));
        let pack = |s: &EdgeSide| (s.high as u64) << 32 | (s.face as u64) << 1 | s.forward as u64;
        let buckets = if keys <= 2 * sides.len() + 1024 && faces <= 1 << 31 {
            crate::buckets::bucket_sort::<1>(sides.len(), keys, |i| {
                [(sides[i].low, pack(&sides[i]))]
            })
        } else {
            None
        };
        let Some(buckets) = buckets else {
            sides.par_sort_unstable();
            return SortedEdges(sides);
        };
        // Each vertex's sides sorted and written back in place, vertices in parallel.
        let crate::buckets::Buckets { start, mut values } = buckets;
        let by_low = crate::buckets::split_like(&start, &mut values);
        let sides_by_low = crate::buckets::split_like(&start, &mut sides);
        by_low
            .into_par_iter()
            .zip(sides_by_low)
            .enumerate()
            .for_each(|(low, (v, s))| {
                v.sort_unstable();
                for (&x, side) in v.iter().zip(s) {
                    *side = EdgeSide {
                        low: low as u32,
                        high: (x >> 32) as u32,
                        face: (x >> 1) as u32 & 0x7FFF_FFFF,
                        forward: x & 1 == 1,
                    };
                }
            });
        SortedEdges(sides)
    }

    /// The sides, sorted.
    pub fn sides(&self) -> &[EdgeSide] {
        &self.0
    }

    /// One run per edge: its sides, in face order (one on the boundary, two on a manifold
    /// interior edge, more on a non-manifold one).
    pub fn runs(&self) -> impl Iterator<Item = &[EdgeSide]> {
        self.0.chunk_by(|a, b| (a.low, a.high) == (b.low, b.high))
    }

    /// The same sides after the mesh's vertices were renumbered by `new_number` (former →
    /// new), which must keep their order (as dropping unused vertices does): the list stays
    /// sorted without sorting again.
    pub fn renumbered(mut self, new_number: impl Fn(u32) -> u32) -> SortedEdges {
        for s in &mut self.0 {
            (s.low, s.high) = (new_number(s.low), new_number(s.high));
        }
        debug_assert!(self.0.is_sorted());
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_quad_normal_is_twice_the_area_along_the_normal() {
        // A 2 × 3 rectangle in z = 1, anticlockwise seen from +z.
        let p = [
            DVec3::new(0.0, 0.0, 1.0),
            DVec3::new(2.0, 0.0, 1.0),
            DVec3::new(2.0, 3.0, 1.0),
            DVec3::new(0.0, 3.0, 1.0),
        ];
        assert_eq!(quad_normal(&p), DVec3::new(0.0, 0.0, 12.0));
    }

    #[test]
    fn the_dual_pieces_tile_a_planar_quad_and_corner_angles_sum_to_two_pi() {
        let p = [
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(3.0, 0.0, 0.0),
            DVec3::new(2.5, 2.0, 0.0),
            DVec3::new(-0.5, 1.5, 0.0),
        ];
        let area = 0.5 * quad_normal(&p).length();
        let pieces: f64 = quad_dual_pieces(&p).iter().sum();
        assert!((pieces - area).abs() < 1e-14 * area, "{pieces} vs {area}");
        let angles: f64 = (0..4)
            .map(|k| corner_angle(p[k], p[(k + 1) % 4], p[(k + 3) % 4]))
            .sum();
        assert!((angles - std::f64::consts::TAU).abs() < 1e-14, "{angles}");
    }

    /// The counting sort gives the comparison sort's order, on sides with repeats, both
    /// directions and many vertices (several runs of buckets), and on sparse vertex
    /// numbers and high face numbers (the comparison sort's cases).
    #[test]
    fn sorted_edges_are_sorted_as_a_comparison_sort_sorts_them() {
        let mut rng = crate::generate::irregular::Rng::new(0x51de5);
        let mut draw = |n: f64| (rng.uniform() * n) as u32;
        for (vertices, faces) in [(40_000.0, 30_000.0), (5.0, 9.0), (4e9, 100.0), (50.0, 3e9)] {
            let sides: Vec<EdgeSide> = (0..60_000)
                .map(|_| {
                    let (a, b) = (draw(vertices), draw(vertices));
                    EdgeSide {
                        low: a.min(b),
                        high: a.max(b),
                        face: draw(faces),
                        forward: a < b,
                    }
                })
                .collect();
            let mut want = sides.clone();
            want.sort();
            assert_eq!(
                SortedEdges::new(sides).sides(),
                &want[..],
                "{vertices} {faces}"
            );
        }
    }

    #[test]
    fn sorted_edges_group_the_faces_of_each_edge_and_survive_a_renumbering() {
        let side = |low, high, face| EdgeSide {
            low,
            high,
            face,
            forward: true,
        };
        let edges = SortedEdges::new(vec![
            side(1, 2, 5),
            side(0, 2, 7),
            side(1, 2, 3),
            side(0, 1, 9),
            side(1, 2, 4),
            side(0, 1, 7),
        ]);
        let runs = |e: &SortedEdges| -> Vec<Vec<u32>> {
            e.runs()
                .map(|r| r.iter().map(|s| s.face).collect())
                .collect()
        };
        assert_eq!(runs(&edges), vec![vec![7, 9], vec![7], vec![3, 4, 5]]);
        // Vertex 1 dropped as unused would renumber 2 → 1: an order-keeping map.
        let moved = edges.clone().renumbered(|v| v * 10);
        assert_eq!(runs(&moved), runs(&edges));
        assert_eq!(moved.sides()[0].high, 10);
    }
}
