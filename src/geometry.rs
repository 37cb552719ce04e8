//! Shared geometric primitives, written once: the quad normal every stage uses, and the
//! scan over face edges sorted by their vertices.

use glam::DVec3;

/// The cross product of the quad `p`'s diagonals, (p₂ − p₀) × (p₃ − p₁): its normal, of
/// length twice its area when it is planar (for a non-planar quad, twice the area of its
/// projection onto the plane this normal defines). The convention of METHOD §6's frames.
#[inline]
pub fn quad_normal(p: &[DVec3; 4]) -> DVec3 {
    (p[2] - p[0]).cross(p[3] - p[1])
}

/// The runs of `sorted` (face edges sorted by the key `ends`, their two vertices low then
/// high) that lie on one edge: one run per edge, its faces adjacent.
pub fn edge_runs<T, K: PartialEq>(
    sorted: &[T],
    ends: impl Fn(&T) -> K,
) -> impl Iterator<Item = &[T]> {
    sorted.chunk_by(move |a, b| ends(a) == ends(b))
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
    fn edge_runs_group_the_faces_of_each_edge() {
        let sorted = [
            (0, 1, 7),
            (0, 1, 9),
            (0, 2, 7),
            (1, 2, 3),
            (1, 2, 4),
            (1, 2, 5),
        ];
        let runs: Vec<Vec<u32>> = edge_runs(&sorted, |e| (e.0, e.1))
            .map(|r| r.iter().map(|e| e.2).collect())
            .collect();
        assert_eq!(runs, vec![vec![7, 9], vec![7], vec![3, 4, 5]]);
    }
}
