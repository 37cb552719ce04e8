//! STL in: binary (80-byte header, a u32 triangle count, 50 bytes per triangle) and ASCII
//! (`solid … facet … outer loop … vertex x y z … endloop … endfacet … endsolid`). STL is a
//! triangle soup — every triangle stores its own corners — so identical positions are
//! welded (with a note). Normals and attribute bytes are ignored.

use std::path::Path;

use glam::DVec3;

use super::{weld_identical, MeshError, PolygonSoup, MAX_ELEMENTS};

/// Reads the file's contents; `path` is used in messages only.
pub fn read_bytes(path: &Path, bytes: &[u8]) -> Result<PolygonSoup, MeshError> {
    // Binary when the size matches the count (an ASCII file may begin with "solid" and a
    // binary one too: the size decides).
    let binary_count = (bytes.len() >= 84)
        .then(|| u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize);
    let mut soup = match binary_count {
        Some(n) if 84 + 50 * n as u64 as usize == bytes.len() => binary(path, bytes, n)?,
        _ if bytes.trim_ascii_start().starts_with(b"solid") => ascii(path, bytes)?,
        Some(n) => {
            return Err(MeshError::Invalid {
                path: path.to_path_buf(),
                message: format!(
                    "binary STL claims {n} triangles ({} bytes) but the file has {} bytes",
                    84u64 + 50 * n as u64,
                    bytes.len()
                ),
            })
        }
        None => {
            return Err(MeshError::Parse {
                path: path.to_path_buf(),
                line: 1,
                message: "neither binary STL (84-byte header) nor ASCII STL (\"solid\")".into(),
            })
        }
    };
    if soup.num_faces() == 0 {
        return Err(MeshError::Empty {
            path: path.to_path_buf(),
        });
    }
    let welded = weld_identical(&mut soup);
    if welded > 0 {
        soup.notes.push(format!(
            "welded {welded} vertices at identical positions (STL stores every triangle's \
             corners separately)"
        ));
    }
    Ok(soup)
}

fn binary(path: &Path, bytes: &[u8], n: usize) -> Result<PolygonSoup, MeshError> {
    if n > MAX_ELEMENTS / 3 {
        return Err(MeshError::TooLarge {
            path: path.to_path_buf(),
            what: "face",
            count: n,
            limit: MAX_ELEMENTS / 3,
        });
    }
    let mut soup = PolygonSoup::new();
    soup.positions.reserve(3 * n);
    for t in 0..n {
        let rec = &bytes[84 + 50 * t..84 + 50 * (t + 1)];
        let f = |k: usize| {
            f32::from_le_bytes([rec[4 * k], rec[4 * k + 1], rec[4 * k + 2], rec[4 * k + 3]]) as f64
        };
        let base = soup.positions.len() as u32;
        for c in 0..3 {
            let p = DVec3::new(f(3 + 3 * c), f(4 + 3 * c), f(5 + 3 * c));
            if !p.is_finite() {
                return Err(MeshError::NonFinite {
                    path: path.to_path_buf(),
                    vertex: 3 * t + c,
                    line: None,
                });
            }
            soup.positions.push(p);
        }
        soup.push_face(&[base, base + 1, base + 2]);
    }
    Ok(soup)
}

fn ascii(path: &Path, bytes: &[u8]) -> Result<PolygonSoup, MeshError> {
    let text = super::utf8_text(path, bytes)?;
    let mut soup = PolygonSoup::new();
    let mut corners: Vec<u32> = Vec::new();
    let fail = |line: usize, message: String| MeshError::Parse {
        path: path.to_path_buf(),
        line,
        message,
    };
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let mut t = raw.split_whitespace();
        match t.next() {
            Some("vertex") => {
                let mut c = [0.0f64; 3];
                for (k, v) in c.iter_mut().enumerate() {
                    let s = t.next().ok_or_else(|| {
                        fail(line, format!("vertex has {k} coordinates, expected 3"))
                    })?;
                    *v = s.parse().map_err(|_| {
                        fail(line, format!("vertex coordinate {s:?} is not a number"))
                    })?;
                }
                let p = DVec3::from_array(c);
                if !p.is_finite() {
                    return Err(MeshError::NonFinite {
                        path: path.to_path_buf(),
                        vertex: soup.positions.len(),
                        line: Some(line),
                    });
                }
                if soup.positions.len() >= MAX_ELEMENTS {
                    return Err(MeshError::TooLarge {
                        path: path.to_path_buf(),
                        what: "vertex",
                        count: soup.positions.len() + 1,
                        limit: MAX_ELEMENTS,
                    });
                }
                corners.push(soup.positions.len() as u32);
                soup.positions.push(p);
            }
            Some("endloop") => {
                if corners.len() != 3 {
                    return Err(MeshError::Element {
                        path: path.to_path_buf(),
                        element: "facet",
                        index: soup.num_faces(),
                        line: Some(line),
                        message: format!("has {} vertices, expected 3", corners.len()),
                    });
                }
                soup.push_face(&corners);
                corners.clear();
            }
            Some("solid" | "facet" | "outer" | "endfacet" | "endsolid") | None => {}
            Some(other) => {
                return Err(fail(
                    line,
                    format!("unexpected {other:?}, expected an STL keyword"),
                ));
            }
        }
    }
    if !corners.is_empty() {
        return Err(fail(
            text.lines().count(),
            "the file ends inside a facet, expected endloop".into(),
        ));
    }
    Ok(soup)
}
