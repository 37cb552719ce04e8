//! From what a file holds to the quad mesh the method runs on: repairs (by default; see
//! [`super::repair`]), checks that name the face or edge at fault, clean-ups that are safe
//! (duplicate faces, unused vertices) with a note, and [`quadify`] when the faces are not
//! all quads.

use std::path::{Path, PathBuf};

use glam::DVec3;

use super::quadify::{quadify, Quadified};
use super::repair::{repair, Repairs};
use super::{MeshError, PolygonSoup, QuadMesh};

/// A surface ready for the engine.
#[derive(Clone, Debug)]
pub struct Prepared {
    /// The input faces (after the clean-ups), which values can be carried back to.
    pub soup: PolygonSoup,
    /// The quads the method runs on.
    pub mesh: QuadMesh,
    /// How the quads were made, when the input was not all quads.
    pub quadified: Option<Quadified>,
    /// What was done on the way: the reader's notes, then these.
    pub notes: Vec<String>,
    /// What was repaired (empty with `strict`).
    pub repairs: Repairs,
}

impl Prepared {
    /// Values on the quads carried back to the input faces (area-weighted means); the
    /// values themselves when no conversion was needed.
    pub fn to_input_faces(&self, values: &[f64]) -> Vec<f64> {
        match &self.quadified {
            Some(q) => q.to_input_faces(values),
            None => values.to_vec(),
        }
    }
}

/// A face or edge the method cannot take, named.
fn bad(path: &Path, message: String) -> MeshError {
    MeshError::Unsupported {
        path: PathBuf::from(path),
        message,
    }
}

/// Repairs, checks and converts a validated soup (see [`PolygonSoup::validate`]); `path`
/// is used in messages.
pub fn prepare(soup: PolygonSoup, path: &Path) -> Result<Prepared, MeshError> {
    prepare_with(soup, path, false)
}

/// As [`prepare`]; with `strict`, nothing is repaired: a degenerate face or non-manifold
/// vertex is refused, naming it.
pub fn prepare_with(
    mut soup: PolygonSoup,
    path: &Path,
    strict: bool,
) -> Result<Prepared, MeshError> {
    let mut notes = std::mem::take(&mut soup.notes);
    let repairs = if strict {
        Repairs::default()
    } else {
        repair(&mut soup)
    };
    notes.extend(repairs.notes());
    if soup.num_faces() == 0 {
        return Err(MeshError::Empty {
            path: path.to_path_buf(),
        });
    }
    check_faces(&soup, path)?;
    let duplicates = drop_duplicate_faces(&mut soup);
    if let Some((count, (f, g))) = duplicates {
        notes.push(format!(
            "dropped {count} duplicate faces (the first: input face {g} repeats face {f})"
        ));
    }
    check_edges(&soup, path)?;
    let unused = soup.drop_unused_vertices();
    if unused > 0 {
        notes.push(format!("dropped {unused} vertices that no face uses"));
    }
    let (mesh, quadified) = match soup.to_quad_mesh() {
        Ok(mesh) => (mesh, None),
        Err(_) => {
            let q = quadify(&soup);
            notes.push(format!("converted to quads: {}", q.conversion.summary()));
            (q.mesh.clone(), Some(q))
        }
    };
    Ok(Prepared {
        soup,
        mesh,
        quadified,
        notes,
        repairs,
    })
}

/// Every face: distinct corners and a non-zero area.
fn check_faces(soup: &PolygonSoup, path: &Path) -> Result<(), MeshError> {
    for f in 0..soup.num_faces() {
        let c = soup.face(f);
        for i in 0..c.len() {
            if c[i + 1..].contains(&c[i]) {
                return Err(bad(
                    path,
                    format!(
                        "face {f}: vertex {} appears twice, expected {} distinct corners",
                        c[i],
                        c.len()
                    ),
                ));
            }
        }
        let p: Vec<DVec3> = c.iter().map(|&v| soup.positions[v as usize]).collect();
        // The same relative threshold as the topology's check of quads.
        if super::repair::zero_area(&p) {
            return Err(bad(
                path,
                format!("face {f}: zero area, expected a non-degenerate polygon"),
            ));
        }
    }
    Ok(())
}

/// Drops faces with the same corners as an earlier face (in any rotation or direction);
/// returns how many, and the first (original, duplicate) pair.
fn drop_duplicate_faces(soup: &mut PolygonSoup) -> Option<(usize, (usize, usize))> {
    let nf = soup.num_faces();
    let mut keys: Vec<(Vec<u32>, usize)> = (0..nf)
        .map(|f| {
            let mut k = soup.face(f).to_vec();
            k.sort_unstable();
            (k, f)
        })
        .collect();
    keys.sort_unstable();
    let mut duplicate = vec![false; nf];
    let mut first = None;
    for w in keys.windows(2) {
        if w[0].0 == w[1].0 {
            duplicate[w[1].1] = true;
            let pair = (w[0].1.min(w[1].1), w[0].1.max(w[1].1));
            first = Some(first.map_or(pair, |p: (usize, usize)| p.min(pair)));
        }
    }
    let count = duplicate.iter().filter(|d| **d).count();
    if count == 0 {
        return None;
    }
    let mut kept = PolygonSoup::new();
    kept.positions = std::mem::take(&mut soup.positions);
    for (f, _) in duplicate.iter().enumerate().filter(|(_, d)| !**d) {
        kept.push_face(soup.face(f));
    }
    kept.notes = std::mem::take(&mut soup.notes);
    *soup = kept;
    first.map(|p| (count, p))
}

/// Every edge used by at most two faces.
fn check_edges(soup: &PolygonSoup, path: &Path) -> Result<(), MeshError> {
    let mut edges: Vec<(u32, u32, u32)> = Vec::with_capacity(soup.face_indices.len());
    for f in 0..soup.num_faces() {
        let c = soup.face(f);
        for k in 0..c.len() {
            let (a, b) = (c[k], c[(k + 1) % c.len()]);
            edges.push((a.min(b), a.max(b), f as u32));
        }
    }
    edges.sort_unstable();
    let mut i = 0;
    while i < edges.len() {
        let mut j = i + 1;
        while j < edges.len() && edges[j].0 == edges[i].0 && edges[j].1 == edges[i].1 {
            j += 1;
        }
        if j - i > 2 {
            let faces: Vec<u32> = edges[i..j].iter().map(|e| e.2).collect();
            return Err(bad(
                path,
                format!(
                    "edge ({}, {}) is used by {} faces ({faces:?}), expected at most 2 (non-manifold edge)",
                    edges[i].0,
                    edges[i].1,
                    j - i
                ),
            ));
        }
        i = j;
    }
    Ok(())
}
