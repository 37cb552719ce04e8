//! The numbers the triangle pairing's searches give the faces: the file's own when faces
//! near each other on the surface are already numbered near each other, else the order of
//! their centroids along a Morton curve (and the vertices in the order those faces first
//! use them). A search then reads few cache lines, and the patches of consecutive faces
//! its reads are kept by ([`super::improve`]) are small pieces of surface. Nothing of the
//! result depends on it: every order a result depends on (the candidates' tie-break,
//! which triangles the searches start from first) is the file's.

use rayon::prelude::*;

use crate::mesh::PolygonSoup;

/// Face numbers, the file's ("outside") and the searches' ("inside"), and vertex numbers
/// likewise (inside: in the order the inside faces first use them).
pub(super) struct Order {
    /// Inside number of each outside face; empty when they are the same.
    inside: Vec<u32>,
    /// Outside number of each inside face; empty when they are the same.
    outside: Vec<u32>,
    /// Inside number of each outside vertex; empty when they are the same.
    vertices: Vec<u32>,
}

impl Order {
    /// The file's order, unchanged.
    pub fn identity() -> Order {
        Order {
            inside: Vec::new(),
            outside: Vec::new(),
            vertices: Vec::new(),
        }
    }

    /// The faces of `soup` by the Morton code of their centroids in the centroids' bounding
    /// box, ten bits an axis (ties by face number).
    pub fn morton(soup: &PolygonSoup) -> Order {
        let mut outside: Vec<u32> = (0..soup.num_faces() as u32).collect();
        morton_sort(&mut outside, |f| {
            let corners = soup.face(f as usize);
            let sum = corners
                .iter()
                .map(|&v| soup.positions[v as usize])
                .sum::<glam::DVec3>();
            sum / corners.len() as f64
        });
        let mut inside = vec![0u32; outside.len()];
        for (i, &f) in outside.iter().enumerate() {
            inside[f as usize] = i as u32;
        }
        // Vertices in the order the faces first use them, then those no face uses.
        let mut vertices = vec![u32::MAX; soup.positions.len()];
        let mut next = 0u32;
        for &f in &outside {
            for &v in soup.face(f as usize) {
                if vertices[v as usize] == u32::MAX {
                    vertices[v as usize] = next;
                    next += 1;
                }
            }
        }
        for v in vertices.iter_mut().filter(|v| **v == u32::MAX) {
            *v = next;
            next += 1;
        }
        Order {
            inside,
            outside,
            vertices,
        }
    }

    /// The searches' number of face `f`.
    #[inline(always)]
    pub fn inside(&self, f: u32) -> u32 {
        if self.inside.is_empty() {
            f
        } else {
            self.inside[f as usize]
        }
    }

    /// The searches' number of vertex `v`.
    #[inline(always)]
    pub fn vertex(&self, v: u32) -> u32 {
        if self.vertices.is_empty() {
            v
        } else {
            self.vertices[v as usize]
        }
    }

    /// Per-vertex `data` (by the file's numbers) by the searches' numbers.
    pub fn vertex_data<T: Copy>(&self, data: Vec<T>) -> Vec<T> {
        if self.vertices.is_empty() {
            return data;
        }
        let mut inside = data.clone();
        for (v, &x) in data.iter().enumerate() {
            inside[self.vertices[v] as usize] = x;
        }
        inside
    }

    /// The file's number of the searches' face `i`.
    #[inline(always)]
    pub fn outside(&self, i: u32) -> u32 {
        if self.outside.is_empty() {
            i
        } else {
            self.outside[i as usize]
        }
    }
}

/// Whether most of `pairs` — the numbers of neighbours on the surface — are within
/// `within` of each other: a file that numbers faces or vertices near their neighbours,
/// whose order is kept.
pub(super) fn mostly_near(pairs: impl Iterator<Item = (u32, u32)>, within: u32) -> bool {
    let (near, all) = pairs.fold((0usize, 0usize), |(near, all), (a, b)| {
        (near + usize::from(a.abs_diff(b) < within), all + 1)
    });
    2 * near >= all
}

/// Sorts `items` by the Morton code of their points `at(item)` in the points' bounding box,
/// ten bits an axis (ties by item).
pub(super) fn morton_sort(items: &mut [u32], at: impl Fn(u32) -> glam::DVec3 + Sync) {
    let (lo, hi) = items.iter().fold(
        (glam::DVec3::INFINITY, glam::DVec3::NEG_INFINITY),
        |(lo, hi), &i| (lo.min(at(i)), hi.max(at(i))),
    );
    let size = (hi - lo).max_element();
    let scale = if size > 0.0 && size.is_finite() {
        1023.0 / size
    } else {
        0.0
    };
    let mut keys: Vec<u64> = items
        .par_iter()
        .map(|&i| {
            let c = (at(i) - lo) * scale;
            let cell = |x: f64| (x.clamp(0.0, 1023.0) as u64) & 1023;
            let code = spread(cell(c.x)) | spread(cell(c.y)) << 1 | spread(cell(c.z)) << 2;
            code << 32 | i as u64
        })
        .collect();
    keys.par_sort_unstable();
    for (item, key) in items.iter_mut().zip(keys) {
        *item = key as u32;
    }
}

/// The ten low bits of `x` spread to every third bit.
fn spread(x: u64) -> u64 {
    let mut x = x & 0x3ff;
    x = (x | x << 16) & 0x0300_00ff;
    x = (x | x << 8) & 0x0300_f00f;
    x = (x | x << 4) & 0x030c_30c3;
    (x | x << 2) & 0x0924_9249
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spread_puts_each_bit_three_apart() {
        for x in [0u64, 1, 2, 3, 0x155, 0x2aa, 0x3ff, 777] {
            let slow: u64 = (0..10).map(|i| (x >> i & 1) << (3 * i)).sum();
            assert_eq!(spread(x), slow, "{x:#x}");
        }
    }

    #[test]
    fn inside_and_outside_are_inverse_permutations() {
        let soup = crate::generate::irregular::delaunay_sphere_soup(1.0, 300, 5);
        let order = Order::morton(&soup);
        let n = soup.num_faces() as u32;
        let mut seen = vec![false; n as usize];
        for f in 0..n {
            assert_eq!(order.outside(order.inside(f)), f);
            seen[order.inside(f) as usize] = true;
        }
        assert!(seen.iter().all(|&s| s));
        let nv = soup.positions.len() as u32;
        let mut seen = vec![false; nv as usize];
        for v in 0..nv {
            seen[order.vertex(v) as usize] = true;
        }
        assert!(seen.iter().all(|&s| s));
        let data: Vec<u32> = (0..nv).collect();
        let inside = order.vertex_data(data);
        assert!((0..nv).all(|v| inside[order.vertex(v) as usize] == v));
        let identity = Order::identity();
        assert!((0..n).all(|f| identity.inside(f) == f && identity.outside(f) == f));
        assert!((0..nv).all(|v| identity.vertex(v) == v));
    }
}
