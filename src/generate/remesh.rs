//! A quad-dominant remesh with valence 3 and 5 singularities (issue 12's remesher-like
//! family): the split icosahedron, subdivided, on the sphere or an ellipsoid.

use std::collections::HashMap;

use glam::DVec3;

use super::Surface;
use crate::mesh::QuadMesh;

/// A quad-dominant remesh with valence 3 and 5 singularities, like a field-aligned
/// remesher's output: the icosahedron's 20 triangles split into 3 quads each (valence 5 at
/// its 12 corners, 3 at the 20 face centres), each quad then divided into `m × m` cells,
/// every point projected onto the sphere and stretched by `axes` (1, 1, 1: the unit sphere).
/// 60 m² quads. K of the ellipsoid with these semi-axes.
pub fn quad_remesh(axes: DVec3, m: usize) -> Surface {
    let m = m.max(1);
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let ico: Vec<DVec3> = [
        (-1.0, t, 0.0),
        (1.0, t, 0.0),
        (-1.0, -t, 0.0),
        (1.0, -t, 0.0),
        (0.0, -1.0, t),
        (0.0, 1.0, t),
        (0.0, -1.0, -t),
        (0.0, 1.0, -t),
        (t, 0.0, -1.0),
        (t, 0.0, 1.0),
        (-t, 0.0, -1.0),
        (-t, 0.0, 1.0),
    ]
    .iter()
    .map(|&(x, y, z)| DVec3::new(x, y, z).normalize())
    .collect();
    const FACES: [[usize; 3]; 20] = [
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    // Points are welded by their exact base position: every shared edge point is computed
    // from the same two endpoints in the same order (the smaller index first).
    let mut ids: HashMap<[u64; 3], u32> = HashMap::new();
    let mut base: Vec<DVec3> = Vec::new();
    let mut point = |p: DVec3, base: &mut Vec<DVec3>| -> u32 {
        let key = p.to_array().map(|c| (c + 0.0).to_bits());
        *ids.entry(key).or_insert_with(|| {
            base.push(p);
            (base.len() - 1) as u32
        })
    };
    let lerp = |a: DVec3, b: DVec3, s: f64| a + (b - a) * s;
    let mut faces = Vec::with_capacity(60 * m * m);
    for tri in FACES {
        let [a, b, c] = tri.map(|i| ico[i]);
        let outward = (b - a).cross(c - a).dot(a + b + c) > 0.0;
        let g = (a + b + c) / 3.0;
        let mid = |i: usize, j: usize| {
            let (p, q) = if tri[i] < tri[j] { (i, j) } else { (j, i) };
            let pts = [a, b, c];
            (pts[p] + pts[q]) * 0.5
        };
        for (k, corner) in [a, b, c].into_iter().enumerate() {
            // The quad at corner k: corner, midpoint to the next, centre, midpoint to the
            // previous (anticlockwise when the triangle is).
            let (next, prev) = ((k + 1) % 3, (k + 2) % 3);
            let mut q = [corner, mid(k, next), g, mid(k, prev)];
            if !outward {
                q.swap(1, 3);
            }
            // Cell (i, j) of the m × m bilinear grid; edge points are built along each
            // edge from its lower-keyed end so that both faces get the same bits.
            let at = |i: usize, j: usize| -> DVec3 {
                let (u, v) = (i as f64 / m as f64, j as f64 / m as f64);
                let edge = |p: DVec3, r: DVec3, s: f64| {
                    if p.to_array() < r.to_array() {
                        lerp(p, r, s)
                    } else {
                        lerp(r, p, 1.0 - s)
                    }
                };
                match (i, j) {
                    (_, 0) => edge(q[0], q[1], u),
                    (_, j) if j == m => edge(q[3], q[2], u),
                    (0, _) => edge(q[0], q[3], v),
                    (i, _) if i == m => edge(q[1], q[2], v),
                    _ => lerp(edge(q[0], q[3], v), edge(q[1], q[2], v), u),
                }
            };
            for j in 0..m {
                for i in 0..m {
                    let cell = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)]
                        .map(|(x, y)| point(at(x, y), &mut base));
                    faces.push(cell);
                }
            }
        }
    }
    let (a, b, c) = (axes.x, axes.y, axes.z);
    let (positions, exact_gaussian) = base
        .iter()
        .map(|p| {
            let x = p.normalize() * axes;
            let s = x.x * x.x / a.powi(4) + x.y * x.y / b.powi(4) + x.z * x.z / c.powi(4);
            (x, 1.0 / (a * a * b * b * c * c * s * s))
        })
        .unzip();
    Surface {
        name: format!("quad-remesh {a}x{b}x{c} m={m}"),
        mesh: QuadMesh { positions, faces },
        exact_gaussian,
    }
}
