//! A coarse stand-in for a large mesh, drawn while the camera moves on a slow (software)
//! renderer: vertex clustering (Rossignac–Borrel) on a grid sized to the mesh's area. Every
//! vertex in a cell moves to the cell's first vertex; the triangles that keep three
//! distinct cells remain, once each. The coarse triangles index the mesh's own unwelded
//! vertices (a representative's first corner), so they need no vertex buffer of their own
//! and take their colour, flags and corner values from a face at that corner.

use rayon::prelude::*;

/// Meshes with fewer faces are drawn whole while moving.
pub const COARSE_FROM: usize = 200_000;

/// About how many triangles the coarse mesh has.
pub const COARSE_TRIANGLES: usize = 40_000;

/// The coarse triangles (three indices each into the unwelded vertices, `4 f + k` is face
/// f's corner k) of the mesh `positions`/`faces`, or none for a mesh under
/// [`COARSE_FROM`] faces.
pub fn coarse_triangles(positions: &[[f32; 3]], faces: &[[u32; 4]]) -> Vec<u32> {
    if faces.len() < COARSE_FROM || positions.is_empty() {
        return Vec::new();
    }
    let p = |v: u32| glam::Vec3::from(positions[v as usize]).as_dvec3();
    let area: f64 = faces
        .par_iter()
        .map(|q| 0.5 * (p(q[2]) - p(q[0])).cross(p(q[3]) - p(q[1])).length())
        .sum();
    let (lo, hi) = positions.iter().fold(
        (
            glam::DVec3::splat(f64::INFINITY),
            glam::DVec3::splat(f64::NEG_INFINITY),
        ),
        |(lo, hi), &x| {
            let x = glam::Vec3::from(x).as_dvec3();
            (lo.min(x), hi.max(x))
        },
    );
    let extent = (hi - lo).max_element();
    // About two triangles per occupied cell; at most 2^20 cells a side.
    let cell = (area / (COARSE_TRIANGLES as f64 / 2.0))
        .sqrt()
        .max(extent / (1 << 20) as f64);
    if !(cell > 0.0 && cell.is_finite()) {
        return Vec::new();
    }
    let key = |x: [f32; 3]| {
        let c = ((glam::Vec3::from(x).as_dvec3() - lo) / cell).floor();
        let i = c.as_u64vec3().min(glam::U64Vec3::splat((1 << 21) - 1));
        (i.x << 42) | (i.y << 21) | i.z
    };
    // Each vertex's cell; the cell's first vertex represents it.
    let mut order: Vec<(u64, u32)> = positions
        .par_iter()
        .enumerate()
        .map(|(v, &x)| (key(x), v as u32))
        .collect();
    order.par_sort_unstable();
    let mut rep = vec![0u32; positions.len()];
    let mut first = 0;
    for i in 0..order.len() {
        if order[i].0 != order[first].0 {
            first = i;
        }
        rep[order[i].1 as usize] = order[first].1;
    }
    drop(order);
    // Each vertex's first corner among the unwelded vertices.
    let mut corner = vec![u32::MAX; positions.len()];
    for (f, q) in faces.iter().enumerate() {
        for (k, &v) in q.iter().enumerate() {
            let c = &mut corner[v as usize];
            if *c == u32::MAX {
                *c = (4 * f + k) as u32;
            }
        }
    }
    // The triangles between three distinct cells, each rotated to start at its smallest
    // representative (orientation kept), once each.
    let mut kept: Vec<[u32; 3]> = faces
        .par_iter()
        .flat_map_iter(|q| {
            let r = q.map(|v| rep[v as usize]);
            [[r[0], r[1], r[2]], [r[0], r[2], r[3]]]
                .into_iter()
                .filter(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2])
                .map(|t| {
                    let m = (0..3).min_by_key(|&i| t[i]).unwrap_or(0);
                    [t[m], t[(m + 1) % 3], t[(m + 2) % 3]]
                })
        })
        .collect();
    kept.par_sort_unstable();
    kept.dedup();
    kept.iter()
        .flat_map(|t| t.map(|v| corner[v as usize]))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// On a 240 000-face cube-sphere: about the triangles asked for, every index a corner
    /// of the mesh at a vertex of the sphere, no triangle twice or collapsed, and the
    /// triangles covering the sphere (their area within 3 % of 4π).
    #[test]
    fn a_large_sphere_becomes_a_coarse_closed_cover() {
        let in_f32 = |mesh: &crate::mesh::QuadMesh| -> Vec<[f32; 3]> {
            mesh.positions
                .iter()
                .map(|p| p.as_vec3().to_array())
                .collect()
        };
        let surface = crate::generate::cube_sphere(200);
        let positions = in_f32(&surface.mesh);
        let faces = &surface.mesh.faces;
        let coarse = coarse_triangles(&positions, faces);
        let n = coarse.len() / 3;
        assert!(
            n > COARSE_TRIANGLES / 2 && n < COARSE_TRIANGLES * 2,
            "{n} triangles"
        );
        let at = |i: u32| {
            let (f, k) = (i as usize / 4, i as usize % 4);
            glam::Vec3::from(positions[faces[f][k] as usize]).as_dvec3()
        };
        let mut area = 0.0;
        let mut seen = std::collections::HashSet::new();
        for t in coarse.chunks(3) {
            assert!(t.iter().all(|&i| (i as usize) < 4 * faces.len()));
            let [a, b, c] = [at(t[0]), at(t[1]), at(t[2])];
            assert!(a != b && b != c && a != c);
            for x in [a, b, c] {
                assert!((x.length() - 1.0).abs() < 1e-6);
            }
            assert!(seen.insert([t[0], t[1], t[2]]), "{t:?} twice");
            area += 0.5 * (b - a).cross(c - a).length();
        }
        let sphere = 4.0 * std::f64::consts::PI;
        assert!(
            (area / sphere - 1.0).abs() < 0.03,
            "{area} against {sphere}"
        );
        // A small mesh is drawn whole.
        let small = crate::generate::cube_sphere(20);
        assert!(coarse_triangles(&in_f32(&small.mesh), &small.mesh.faces).is_empty());
    }
}
