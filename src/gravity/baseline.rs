//! The classical estimators, computed as the field computes them, for comparison
//! (issue 12): the angle defect on triangles with Meyer's mixed-Voronoi areas, and the
//! quadric fit. Neither uses the discrete-gravity machinery.

use std::f64::consts::TAU;

use glam::DVec3;

use super::holonomy::{
    dual_area, from_vertex_columns, interior_vertex_values, DualPieces, VertexValue,
};
use super::{Curvature, FaceRow, Method};
pub use crate::mesh::fit::QuadricFit;
use crate::progress::{Cancelled, Progress};
use crate::topology::{Topology, VertexId};

/// The two triangles of quad `face` split along its **shorter diagonal** (corner 1–3 when
/// it is shorter than 0–2 by more than a relative 1e-9, else 0–2, so that equal diagonals —
/// rectangles, isosceles trapezoids — split the same way after any rigid motion), as
/// corner index triples into `face`.
pub fn quad_triangles(positions: &[DVec3], face: &[u32; 4]) -> [[usize; 3]; 2] {
    let p = |i: usize| positions[face[i] as usize];
    if p(1).distance_squared(p(3)) >= p(0).distance_squared(p(2)) * (1.0 - 2e-9) {
        [[0, 1, 2], [0, 2, 3]]
    } else {
        [[1, 2, 3], [1, 3, 0]]
    }
}

/// Meyer et al.'s mixed-Voronoi area of each corner of triangle (a, b, c): the Voronoi
/// part `(|ac|² cot B + |ab|² cot C) / 8` when no angle is obtuse, otherwise half the area
/// to the obtuse corner and a quarter to the others.
pub fn mixed_voronoi(a: DVec3, b: DVec3, c: DVec3) -> [f64; 3] {
    let p = [a, b, c];
    let area = 0.5 * (b - a).cross(c - a).length();
    let dots: [f64; 3] =
        std::array::from_fn(|i| (p[(i + 1) % 3] - p[i]).dot(p[(i + 2) % 3] - p[i]));
    if let Some(obtuse) = (0..3).find(|&i| dots[i] < 0.0) {
        return std::array::from_fn(|i| if i == obtuse { area * 0.5 } else { area * 0.25 });
    }
    // cot of the angle at corner i = dot / |cross| = dot / (2 area).
    let cot = |i: usize| dots[i] / (2.0 * area);
    std::array::from_fn(|i| {
        let (j, k) = ((i + 1) % 3, (i + 2) % 3);
        (p[i].distance_squared(p[k]) * cot(j) + p[i].distance_squared(p[j]) * cot(k)) / 8.0
    })
}

/// Angle defect on the triangulated quads (shorter diagonal, [`quad_triangles`]):
/// `K_v = (2π − Σ triangle angles at v) / A_v` with Meyer's mixed-Voronoi `A_v`
/// (libigl's `gaussian_curvature` divided by its `massmatrix(MASSMATRIX_TYPE_VORONOI)`).
/// Per vertex the defect, K and the mixed-Voronoi area; NaN at boundary and isolated
/// vertices.
pub fn angle_defect(
    topo: &Topology,
    positions: &[DVec3],
    progress: &dyn Progress,
) -> Result<Curvature, Cancelled> {
    let vertices = interior_vertex_values(topo, progress, |v| {
        let (mut angles, mut area) = (0.0, 0.0);
        for h in topo.vertex_ring(v) {
            let face = &topo.faces[h.face()];
            let corner = h.local();
            for t in quad_triangles(positions, face) {
                let Some(i) = t.iter().position(|&c| c == corner) else {
                    continue;
                };
                let q = |j: usize| positions[face[t[(i + j) % 3]] as usize];
                angles += crate::geometry::corner_angle(q(0), q(1), q(2));
                area += mixed_voronoi(q(0), q(1), q(2))[0];
            }
        }
        VertexValue::of_angle(TAU - angles, area)
    })?;
    from_vertex_columns(Method::AngleDefect, topo, vertices, progress, |_| {
        FaceRow::UNDEFINED
    })
}

/// The most vertices a 2-ring may hold for a quadric fit: far beyond any real vertex (24 at
/// a regular quad vertex, about 60 at valence 12), it stops the hub of a fan of thousands of
/// faces — whose "fit" would mean nothing — from costing every vertex near it thousands of
/// points.
pub const MAX_RING: usize = 1024;

/// The vertices of a ring so far while it is small: open addressing in a table of 128
/// slots (at most [`SMALL_RING`] + 1 of them filled), which answers "met before?" in a probe
/// or two where a search of the ring took up to 64 comparisons (a regular vertex's two-ring
/// has 24 vertices, met 136 times: that search was most of the quadric fit's time).
struct SmallSet([u32; 128]);

/// Past this many vertices a ring's membership is kept in a hash set.
const SMALL_RING: usize = 64;

impl SmallSet {
    const EMPTY: u32 = u32::MAX;

    fn new() -> SmallSet {
        SmallSet([SmallSet::EMPTY; 128])
    }

    /// Adds `w`; true when it was not there.
    #[inline]
    fn insert(&mut self, w: VertexId) -> bool {
        let mut slot = (w.0.wrapping_mul(0x9e37_79b1) >> 25) as usize;
        loop {
            match self.0[slot] {
                SmallSet::EMPTY => {
                    self.0[slot] = w.0;
                    return true;
                }
                x if x == w.0 => return false,
                _ => slot = (slot + 1) & 127,
            }
        }
    }
}

/// The vertices sharing a face with `v` (its face 1-ring; 8 at a regular quad vertex),
/// appended to `out` without duplicates and without `v`, in the order first met; false when
/// `out` would grow past [`MAX_RING`]. `small` holds what `out` holds until the ring is
/// large, then `seen` takes over (the order, hence every result, is the same either way).
fn face_ring(
    topo: &Topology,
    v: VertexId,
    out: &mut Vec<VertexId>,
    small: &mut SmallSet,
    seen: &mut Option<std::collections::HashSet<VertexId>>,
) -> bool {
    for h in topo.vertex_ring(v) {
        for w in topo.corners(h.face()) {
            if w == v {
                continue;
            }
            let new = match seen {
                Some(s) => s.insert(w),
                None => small.insert(w),
            };
            if new {
                out.push(w);
                if out.len() > MAX_RING {
                    return false;
                }
                if seen.is_none() && out.len() > SMALL_RING {
                    *seen = Some(out.iter().copied().collect());
                }
            }
        }
    }
    true
}

/// The vertices within two face rings of `v` (24 at a regular quad vertex), without `v`;
/// None past [`MAX_RING`] vertices.
pub fn two_ring(topo: &Topology, v: VertexId) -> Option<Vec<VertexId>> {
    let mut ring = Vec::with_capacity(32);
    let (mut small, mut seen) = (SmallSet::new(), None);
    if !face_ring(topo, v, &mut ring, &mut small, &mut seen) {
        return None;
    }
    let first = ring.len();
    for i in 0..first {
        if !face_ring(topo, ring[i], &mut ring, &mut small, &mut seen) {
            return None;
        }
    }
    ring.retain(|&w| w != v);
    Some(ring)
}

/// Area-weighted normal at `v`: the sum of its faces' diagonal cross products.
pub fn vertex_normal(topo: &Topology, positions: &[DVec3], v: VertexId) -> DVec3 {
    topo.vertex_ring(v)
        .map(|h| {
            let f = &topo.faces[h.face()];
            crate::geometry::quad_normal(&f.map(|v| positions[v as usize]))
        })
        .sum::<DVec3>()
        .normalize_or(DVec3::NAN)
}

/// Least-squares quadric through the two face rings of `v` in the tangent plane of its
/// area-weighted normal (libigl's `principal_curvature` does the same on the triangles'
/// 2-ring). `None` with fewer than 5 neighbours, more than [`MAX_RING`], or a singular
/// system.
pub fn quadric_fit(topo: &Topology, positions: &[DVec3], v: VertexId) -> Option<QuadricFit> {
    let ring = two_ring(topo, v)?;
    QuadricFit::new(
        positions[v.index()],
        vertex_normal(topo, positions, v),
        ring.iter().map(|&w| positions[w.index()]),
    )
}

/// Quadric-fit curvature at every interior vertex ([`quadric_fit`]); per vertex
/// `[K A_v, K, A_v]` with the centroid dual area A_v, so its integrated values can be
/// compared with the holonomy's (they do not sum to 2πχ).
pub fn quadric(
    topo: &Topology,
    positions: &[DVec3],
    progress: &dyn Progress,
) -> Result<Curvature, Cancelled> {
    let pieces = DualPieces::of(topo, positions, progress)?;
    let vertices = interior_vertex_values(topo, progress, |v| {
        let k = quadric_fit(topo, positions, v).map_or(f64::NAN, |q| q.gaussian());
        let area = dual_area(topo, &pieces, v);
        VertexValue {
            angle: k * area,
            k,
            area,
        }
    })?;
    drop(pieces);
    from_vertex_columns(Method::Quadric, topo, vertices, progress, |_| {
        FaceRow::UNDEFINED
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::QuadMesh;

    /// The two face rings as first written: a search of the ring for every vertex met.
    fn two_ring_by_search(topo: &Topology, v: VertexId) -> Option<Vec<VertexId>> {
        let mut ring: Vec<VertexId> = Vec::new();
        let add = |centre: VertexId, ring: &mut Vec<VertexId>| {
            for h in topo.vertex_ring(centre) {
                for w in topo.corners(h.face()) {
                    if w != centre && !ring.contains(&w) {
                        ring.push(w);
                    }
                }
            }
            ring.len() <= MAX_RING
        };
        if !add(v, &mut ring) {
            return None;
        }
        for i in 0..ring.len() {
            if !add(ring[i], &mut ring) {
                return None;
            }
        }
        ring.retain(|&w| w != v);
        Some(ring)
    }

    /// A star of `n` quads around vertex 0: (0, r_i, o_i, r_{i+1}).
    fn star(n: usize) -> QuadMesh {
        let mut positions = vec![DVec3::ZERO];
        let mut faces = Vec::new();
        for i in 0..n {
            let a = std::f64::consts::TAU * i as f64 / n as f64;
            let b = a + std::f64::consts::PI / n as f64;
            positions.push(DVec3::new(a.cos(), a.sin(), 0.1 * (i % 3) as f64));
            positions.push(DVec3::new(2.0 * b.cos(), 2.0 * b.sin(), 0.0));
        }
        for i in 0..n {
            let r = |i: usize| 1 + 2 * (i % n) as u32;
            faces.push([0, r(i), r(i) + 1, r(i + 1)]);
        }
        QuadMesh { positions, faces }
    }

    /// The same vertices in the same order as the search gave, on an irregular mesh (valences
    /// 3–11), and around vertices whose rings pass the small table's 64 (the hash set takes
    /// over) and [`MAX_RING`] (no ring).
    #[test]
    fn two_rings_are_those_the_search_found() {
        let cap = crate::generate::irregular::delaunay_cap(2.0, 400, 3);
        let topo = Topology::build(&cap.mesh).unwrap();
        let mut sizes = std::collections::BTreeSet::new();
        for v in topo.vertex_ids() {
            let ring = two_ring(&topo, v);
            assert_eq!(ring, two_ring_by_search(&topo, v), "vertex {v:?}");
            sizes.insert(ring.map_or(0, |r| r.len()));
        }
        assert!(sizes.len() > 5, "{sizes:?}");
        for n in [20, 40, 600] {
            let mesh = star(n);
            let topo = Topology::build(&mesh).unwrap();
            for v in [0, 1, 2].map(VertexId::new) {
                assert_eq!(two_ring(&topo, v), two_ring_by_search(&topo, v), "star {n}");
            }
            let centre = two_ring(&topo, VertexId::new(0));
            assert_eq!(
                centre.map(|r| r.len()),
                (2 * n <= MAX_RING).then_some(2 * n)
            );
        }
    }
}
