//! Defects added on purpose to a sound mesh, as real files have them: for the repair
//! benchmark, the tests and the README's picture. Deterministic: the same soup and count
//! give the same defects.

use glam::DVec3;

use crate::mesh::PolygonSoup;

/// How many of each defect [`add_defects`] added.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Injected {
    /// Holes: the faces around a point removed (each hole one boundary loop).
    pub holes: usize,
    /// Faces removed to make the holes.
    pub faces_removed: usize,
    /// Triangles standing on an existing edge (non-manifold edges).
    pub fins: usize,
    /// Triangles touching the surface at one vertex only (non-manifold vertices).
    pub bowties: usize,
    /// Vertices given a twin 1e-9 away, the gap closed by two needles (near-zero-area
    /// triangles).
    pub needle_pairs: usize,
    /// Faces repeated.
    pub duplicates: usize,
}

/// A kind of defect.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Defect {
    /// A hole: the faces around a point removed.
    Hole,
    /// A fin: a triangle on an existing edge.
    Fin,
    /// A bowtie: a triangle touching the surface at one vertex.
    Bowtie,
    /// A near-duplicate vertex with two needle triangles.
    Needle,
    /// A repeated face.
    Duplicate,
}

impl Defect {
    /// Every kind of defect.
    pub const ALL: [Defect; 5] = [
        Defect::Hole,
        Defect::Fin,
        Defect::Bowtie,
        Defect::Needle,
        Defect::Duplicate,
    ];
}

fn centroid(soup: &PolygonSoup, f: usize) -> DVec3 {
    let c = soup.face(f);
    c.iter().map(|&v| soup.positions[v as usize]).sum::<DVec3>() / c.len() as f64
}

fn newell(soup: &PolygonSoup, f: usize) -> DVec3 {
    let c = soup.face(f);
    let mut n = DVec3::ZERO;
    for i in 0..c.len() {
        n += soup.positions[c[i] as usize].cross(soup.positions[c[(i + 1) % c.len()] as usize]);
    }
    n.normalize_or_zero()
}

/// Adds `count` of each of the `kinds` of defect at faces spread evenly over `soup` (faces
/// of any arity; the soup should be a closed or bordered manifold). A hole removes the
/// faces whose centroid lies within 2 mean edge lengths of one face's; the other defects go
/// on faces far from the holes and from each other.
pub fn add_defects(soup: &PolygonSoup, count: usize, kinds: &[Defect]) -> (PolygonSoup, Injected) {
    let nf = soup.num_faces();
    let mut injected = Injected::default();
    if nf < 8 * count.max(1) {
        return (soup.clone(), injected);
    }
    let mean_edge = {
        let (mut sum, mut n) = (0.0, 0usize);
        for f in 0..nf.min(10_000) {
            let c = soup.face(f);
            for i in 0..c.len() {
                sum += soup.positions[c[i] as usize]
                    .distance(soup.positions[c[(i + 1) % c.len()] as usize]);
                n += 1;
            }
        }
        sum / n.max(1) as f64
    };
    // Sites: 5 kinds × count faces, evenly spaced through the face list.
    let stride = nf / (5 * count);
    let site = |k: usize| k * stride + stride / 2;
    let hole_radius = 2.0 * mean_edge;
    let holes = if kinds.contains(&Defect::Hole) {
        count
    } else {
        0
    };
    let hole_centres: Vec<DVec3> = (0..holes).map(|i| centroid(soup, site(5 * i))).collect();
    let in_hole = |f: usize| {
        let c = centroid(soup, f);
        hole_centres.iter().any(|h| h.distance(c) < hole_radius)
    };
    let busy = |f: usize| {
        let c = centroid(soup, f);
        hole_centres
            .iter()
            .any(|h| h.distance(c) < 2.0 * hole_radius)
    };
    let mut out = PolygonSoup::new();
    out.positions = soup.positions.clone();
    let mut needle_at = vec![false; nf];
    let mut sites = Vec::new();
    let wanted = [
        Defect::Fin,
        Defect::Bowtie,
        Defect::Needle,
        Defect::Duplicate,
    ];
    for i in 0..count {
        for kind in 1..5 {
            let f = site(5 * i + kind);
            if kinds.contains(&wanted[kind - 1]) && !busy(f) {
                sites.push((kind, f));
                if kind == 3 {
                    needle_at[f] = true;
                }
            }
        }
    }
    injected.holes = holes;
    for (f, &needle) in needle_at.iter().enumerate() {
        if in_hole(f) {
            injected.faces_removed += 1;
            continue;
        }
        let c = soup.face(f);
        if needle {
            // Corner 0 (a) gets a twin m; the face keeps m; (a, b, m) and (a, m, prev)
            // close the gap.
            let (a, b, prev) = (c[0], c[1], c[c.len() - 1]);
            let pa = soup.positions[a as usize];
            let m = out.positions.len() as u32;
            out.positions
                .push(pa + 1e-9 * (soup.positions[b as usize] - pa));
            let mut moved = c.to_vec();
            moved[0] = m;
            out.push_face(&moved);
            out.push_face(&[a, b, m]);
            out.push_face(&[a, m, prev]);
            injected.needle_pairs += 1;
        } else {
            out.push_face(c);
        }
    }
    for (kind, f) in sites {
        let c = soup.face(f);
        let n = newell(soup, f);
        match kind {
            1 => {
                // A fin on the face's first edge.
                let (a, b) = (c[0], c[1]);
                let mid = (soup.positions[a as usize] + soup.positions[b as usize]) * 0.5;
                let apex = out.positions.len() as u32;
                out.positions.push(mid + n * mean_edge);
                out.push_face(&[a, b, apex]);
                injected.fins += 1;
            }
            2 => {
                // A triangle hanging from corner 0 alone.
                let v = c[0];
                let p = soup.positions[v as usize];
                let side = (soup.positions[c[1] as usize] - p).normalize_or_zero();
                let k = out.positions.len() as u32;
                out.positions.push(p + n * mean_edge);
                out.positions.push(p + (n + side) * mean_edge);
                out.push_face(&[v, k, k + 1]);
                injected.bowties += 1;
            }
            4 => {
                out.push_face(c);
                injected.duplicates += 1;
            }
            _ => {}
        }
    }
    (out, injected)
}
