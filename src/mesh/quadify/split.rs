//! The conforming split: faces through their edge midpoints and centroids, with the new
//! points placed on quadric fits of the input.

use std::collections::HashMap;

use glam::DVec3;

use super::{area, NewPoints, Poly};
use crate::mesh::fit::QuadricFit;
use crate::mesh::{PolygonSoup, QuadMesh};

/// Every face split into quads through its edge midpoints and its centroid.
/// The split mesh, the quads' origins, and for each new point (in order, from the soup's
/// vertex count on) the input vertices it was made from.
#[allow(clippy::type_complexity)]
pub(super) fn split(
    soup: &PolygonSoup,
    polys: &[Poly],
) -> (QuadMesh, Vec<[(u32, f64); 2]>, Vec<Vec<u32>>) {
    let mut positions = soup.positions.clone();
    let mut sources: Vec<Vec<u32>> = Vec::new();
    let mut midpoint: HashMap<(u32, u32), u32> = HashMap::new();
    let mut faces = Vec::new();
    let mut origin = Vec::new();
    for poly in polys {
        let n = poly.corners.len();
        let pts: Vec<DVec3> = poly
            .corners
            .iter()
            .map(|&v| soup.positions[v as usize])
            .collect();
        let centre = pts.iter().copied().sum::<DVec3>() / n as f64;
        let c = positions.len() as u32;
        positions.push(centre);
        sources.push(poly.corners.clone());
        let mids: Vec<u32> = (0..n)
            .map(|i| {
                let (a, b) = (poly.corners[i], poly.corners[(i + 1) % n]);
                let key = (a.min(b), a.max(b));
                *midpoint.entry(key).or_insert_with(|| {
                    positions.push((soup.positions[a as usize] + soup.positions[b as usize]) * 0.5);
                    sources.push(vec![a, b]);
                    (positions.len() - 1) as u32
                })
            })
            .collect();
        for i in 0..n {
            let prev = (i + n - 1) % n;
            faces.push([poly.corners[i], mids[i], c, mids[prev]]);
            let mi = positions[mids[i] as usize];
            let mp = positions[mids[prev] as usize];
            // The half towards edge i lies in that edge's face, the other half in the
            // previous edge's face.
            let w_next = area(pts[i], mi, centre);
            let w_prev = area(pts[i], centre, mp);
            let (on, op) = (poly.edge_owner[i], poly.edge_owner[prev]);
            origin.push(if on == op {
                [(on, w_next + w_prev), (on, 0.0)]
            } else {
                [(on, w_next), (op, w_prev)]
            });
        }
    }
    (QuadMesh { positions, faces }, origin, sources)
}

/// Largest angle between source normals at which a new point still goes onto the fit.
const FEATURE_ANGLE_COS: f64 = 0.866_025_403_784_438_6; // cos 30°

/// Moves each new point (index `soup.positions.len() + i`, made from `sources[i]`) onto the
/// mean of its sources' quadric fits, except at features; see [`NewPoints`].
pub(super) fn place_on_fit(
    soup: &PolygonSoup,
    positions: &mut [DVec3],
    sources: &[Vec<u32>],
) -> NewPoints {
    use rayon::prelude::*;
    let n = soup.positions.len();
    // Vertex → neighbours across edges, and area-weighted (Newell) normals.
    let mut pairs: Vec<(u32, u32)> = Vec::with_capacity(2 * soup.face_indices.len());
    let mut normals = vec![DVec3::ZERO; n];
    for f in 0..soup.num_faces() {
        let c = soup.face(f);
        let mut newell = DVec3::ZERO;
        for i in 0..c.len() {
            let (a, b) = (c[i], c[(i + 1) % c.len()]);
            pairs.push((a, b));
            pairs.push((b, a));
            newell += soup.positions[a as usize].cross(soup.positions[b as usize]);
        }
        for &v in c {
            normals[v as usize] += newell;
        }
    }
    pairs.par_sort_unstable();
    pairs.dedup();
    let mut start = vec![0usize; n + 1];
    for &(a, _) in &pairs {
        start[a as usize + 1] += 1;
    }
    for v in 0..n {
        start[v + 1] += start[v];
    }
    let neighbours = |v: u32| {
        pairs[start[v as usize]..start[v as usize + 1]]
            .iter()
            .map(|p| p.1)
    };
    let used: Vec<bool> = {
        let mut u = vec![false; n];
        for s in sources {
            for &v in s {
                u[v as usize] = true;
            }
        }
        u
    };
    let fits: Vec<Option<QuadricFit>> = (0..n as u32)
        .into_par_iter()
        .map_init(
            || Vec::with_capacity(64),
            |ring: &mut Vec<u32>, v| {
                if !used[v as usize] {
                    return None;
                }
                // The 2-ring, without v; rings are short, so a linear membership test beats
                // sorting.
                ring.clear();
                ring.extend(neighbours(v));
                let first = ring.len();
                for i in 0..first {
                    for w in neighbours(ring[i]) {
                        if w != v && !ring.contains(&w) {
                            ring.push(w);
                        }
                    }
                }
                QuadricFit::new(
                    soup.positions[v as usize],
                    normals[v as usize].normalize_or(DVec3::NAN),
                    ring.iter().map(|&w| soup.positions[w as usize]),
                )
            },
        )
        .collect();
    let moved: Vec<Option<(DVec3, f64)>> = sources
        .par_iter()
        .enumerate()
        .map(|(i, src)| {
            let flat = positions[n + i];
            let unit: Vec<DVec3> = src
                .iter()
                .map(|&v| normals[v as usize].normalize_or(DVec3::NAN))
                .collect();
            let smooth = unit
                .iter()
                .all(|a| a.is_finite() && unit.iter().all(|b| a.dot(*b) >= FEATURE_ANGLE_COS));
            if !smooth {
                return None;
            }
            let mut sum = DVec3::ZERO;
            for &v in src {
                sum += fits[v as usize]?.lift(flat);
            }
            let p = sum / src.len() as f64;
            let size = (0..src.len())
                .map(|k| {
                    let (a, b) = (src[k], src[(k + 1) % src.len()]);
                    soup.positions[a as usize].distance(soup.positions[b as usize])
                })
                .fold(0.0f64, f64::max);
            p.is_finite().then(|| (p, flat.distance(p) / size))
        })
        .collect();
    let mut report = NewPoints {
        placement: "quadric-fit",
        ..Default::default()
    };
    for (i, m) in moved.into_iter().enumerate() {
        match m {
            Some((p, offset)) => {
                positions[n + i] = p;
                report.on_fit += 1;
                report.max_offset = report.max_offset.max(offset);
            }
            None => report.flat += 1,
        }
    }
    report
}
