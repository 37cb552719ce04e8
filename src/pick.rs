//! Picking faces with a ray: a bounding-volume hierarchy over the quads, so a click on a
//! million-face mesh costs microseconds.

use glam::DVec3;

use crate::mesh::QuadMesh;

#[derive(Clone, Copy, Debug)]
struct Node {
    lo: DVec3,
    hi: DVec3,
    /// Leaf: first face slot and count (count > 0). Inner: right child index, count 0
    /// (the left child follows the node).
    start: u32,
    count: u32,
}

/// A BVH over a quad mesh's faces (each quad tested as the triangles (0,1,2) and (0,2,3)).
#[derive(Clone, Debug)]
pub struct Bvh {
    nodes: Vec<Node>,
    faces: Vec<u32>,
}

/// The first face a ray hits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// The face hit.
    pub face: usize,
    /// Distance along the ray, in units of the direction's length.
    pub t: f64,
    /// Where the ray hits it.
    pub point: DVec3,
}

const LEAF: usize = 4;

impl Bvh {
    /// The hierarchy of `mesh`'s quads.
    pub fn build(mesh: &QuadMesh) -> Bvh {
        let p = &mesh.positions;
        let boxes: Vec<(DVec3, DVec3)> = mesh
            .faces
            .iter()
            .map(|f| {
                let q = f.map(|v| p[v as usize]);
                (
                    q[0].min(q[1]).min(q[2]).min(q[3]),
                    q[0].max(q[1]).max(q[2]).max(q[3]),
                )
            })
            .collect();
        let mut faces: Vec<u32> = (0..mesh.faces.len() as u32).collect();
        let mut nodes = Vec::with_capacity(2 * mesh.faces.len() / LEAF + 1);
        if !faces.is_empty() {
            build_node(&boxes, &mut faces, 0, &mut nodes);
        }
        Bvh { nodes, faces }
    }

    /// The nearest face hit by the ray `origin + t dir`, t > 0.
    pub fn ray_cast(&self, mesh: &QuadMesh, origin: DVec3, dir: DVec3) -> Option<Hit> {
        if self.nodes.is_empty() {
            return None;
        }
        let inv = dir.recip();
        let mut best: Option<Hit> = None;
        let mut stack = vec![0usize];
        while let Some(i) = stack.pop() {
            let n = &self.nodes[i];
            let limit = best.map_or(f64::INFINITY, |h| h.t);
            if !slab(n.lo, n.hi, origin, inv, limit) {
                continue;
            }
            if n.count > 0 {
                for &f in &self.faces[n.start as usize..(n.start + n.count) as usize] {
                    let q = mesh.faces[f as usize].map(|v| mesh.positions[v as usize]);
                    for (a, b, c) in [(q[0], q[1], q[2]), (q[0], q[2], q[3])] {
                        if let Some(t) = triangle(origin, dir, a, b, c) {
                            if t < best.map_or(f64::INFINITY, |h| h.t) {
                                best = Some(Hit {
                                    face: f as usize,
                                    t,
                                    point: origin + dir * t,
                                });
                            }
                        }
                    }
                }
            } else {
                stack.push(n.start as usize);
                stack.push(i + 1);
            }
        }
        best
    }
}

fn build_node(boxes: &[(DVec3, DVec3)], faces: &mut [u32], offset: usize, nodes: &mut Vec<Node>) {
    let (mut lo, mut hi) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
    let (mut clo, mut chi) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
    for &f in faces.iter() {
        let (a, b) = boxes[f as usize];
        lo = lo.min(a);
        hi = hi.max(b);
        let c = (a + b) * 0.5;
        clo = clo.min(c);
        chi = chi.max(c);
    }
    let me = nodes.len();
    nodes.push(Node {
        lo,
        hi,
        start: offset as u32,
        count: faces.len() as u32,
    });
    if faces.len() <= LEAF {
        return;
    }
    let extent = chi - clo;
    let axis = if extent.x >= extent.y && extent.x >= extent.z {
        0
    } else if extent.y >= extent.z {
        1
    } else {
        2
    };
    let mid = faces.len() / 2;
    let key = |f: &u32| {
        let (a, b) = boxes[*f as usize];
        (a[axis] + b[axis]) * 0.5
    };
    faces.select_nth_unstable_by(mid, |x, y| key(x).total_cmp(&key(y)));
    let (left, right) = faces.split_at_mut(mid);
    build_node(boxes, left, offset, nodes);
    let right_index = nodes.len();
    build_node(boxes, right, offset + mid, nodes);
    nodes[me].start = right_index as u32;
    nodes[me].count = 0;
}

fn slab(lo: DVec3, hi: DVec3, origin: DVec3, inv: DVec3, limit: f64) -> bool {
    let t0 = (lo - origin) * inv;
    let t1 = (hi - origin) * inv;
    let tmin = t0.min(t1).max_element().max(0.0);
    let tmax = t0.max(t1).min_element().min(limit);
    tmin <= tmax
}

/// Möller–Trumbore: the ray parameter of the hit, if any.
fn triangle(origin: DVec3, dir: DVec3, a: DVec3, b: DVec3, c: DVec3) -> Option<f64> {
    let e1 = b - a;
    let e2 = c - a;
    let p = dir.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-300 {
        return None;
    }
    let inv = 1.0 / det;
    let s = origin - a;
    let u = s.dot(p) * inv;
    if !(-1e-12..=1.0 + 1e-12).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = dir.dot(q) * inv;
    if v < -1e-12 || u + v > 1.0 + 1e-12 {
        return None;
    }
    let t = e2.dot(q) * inv;
    (t > 0.0).then_some(t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generate::cube_sphere;

    #[test]
    fn rays_through_face_centres_hit_those_faces() {
        let s = cube_sphere(12);
        let bvh = Bvh::build(&s.mesh);
        for (f, face) in s.mesh.faces.iter().enumerate() {
            let c = face
                .iter()
                .map(|&v| s.mesh.positions[v as usize])
                .sum::<DVec3>()
                * 0.25;
            // From outside, straight at the centre.
            let origin = c * 3.0;
            let hit = bvh.ray_cast(&s.mesh, origin, -c).unwrap();
            assert_eq!(hit.face, f);
            // The quad is not planar: the hit is on its two triangles, within its bulge
            // (~h²/8 for spacing h ≈ 0.13) of the corner average.
            assert!(
                (hit.point - c).length() < 5e-3,
                "{}",
                (hit.point - c).length()
            );
        }
        assert!(bvh
            .ray_cast(&s.mesh, DVec3::splat(5.0), DVec3::new(1.0, 0.0, 0.0))
            .is_none());
    }
}
