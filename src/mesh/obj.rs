//! Wavefront OBJ: reading with `tobj` (faces kept as polygons, never triangulated) after a
//! validating scan that gives every error a line number, and writing.

use std::fmt::Write as _;
use std::path::Path;

use glam::DVec3;

use super::{weld_identical, MeshError, PolygonSoup, MAX_ELEMENTS};

/// Reads an OBJ file: `v` and `f` records (`v`, `v/vt`, `v//vn`, `v/vt/vn` corner forms,
/// negative relative indices), any number of objects and groups merged into one soup,
/// comments and blank lines ignored. Vertices no face uses are dropped (with a note).
pub fn read(path: &Path) -> Result<PolygonSoup, MeshError> {
    let bytes = std::fs::read(path).map_err(|cause| MeshError::Unreadable {
        path: path.to_path_buf(),
        cause,
    })?;
    read_bytes(path, &bytes)
}

/// As [`read`], from the file's contents; `path` is used in messages only.
pub fn read_bytes(path: &Path, bytes: &[u8]) -> Result<PolygonSoup, MeshError> {
    let text = super::utf8_text(path, bytes)?;
    let declared_vertices = scan(path, text)?;

    let options = tobj::LoadOptions {
        single_index: false,
        triangulate: false,
        ignore_points: true,
        ignore_lines: true,
    };
    let mut reader = std::io::Cursor::new(bytes);
    let (models, _materials) = tobj::load_obj_buf(&mut reader, &options, |_| {
        Err(tobj::LoadError::GenericFailure)
    })
    .map_err(|e| MeshError::Parse {
        path: path.to_path_buf(),
        line: 0,
        message: format!("OBJ reader: {e}"),
    })?;

    let mut soup = PolygonSoup::new();
    for model in &models {
        let mesh = &model.mesh;
        let base = soup.positions.len() as u32;
        soup.positions.extend(
            mesh.positions
                .chunks_exact(3)
                .map(|c| DVec3::new(c[0], c[1], c[2])),
        );
        let mut start = 0usize;
        let mut push = |arity: usize, soup: &mut PolygonSoup| {
            let loop_: Vec<u32> = mesh.indices[start..start + arity]
                .iter()
                .map(|&i| base + i)
                .collect();
            soup.push_face(&loop_);
            start += arity;
        };
        if mesh.face_arities.is_empty() {
            for _ in 0..mesh.indices.len() / 3 {
                push(3, &mut soup);
            }
        } else {
            for &arity in &mesh.face_arities {
                push(arity as usize, &mut soup);
            }
        }
    }
    if models.len() > 1 {
        let welded = weld_identical(&mut soup);
        if welded > 0 {
            soup.notes.push(format!(
                "merged {} objects/groups, welding {welded} vertices they share",
                models.len()
            ));
        }
    }
    let isolated = declared_vertices.saturating_sub(soup.positions.len());
    if isolated > 0 {
        soup.notes
            .push(format!("dropped {isolated} vertices that no face uses"));
    }
    Ok(soup)
}

/// Validates the records the soup is made of, so every error can name its line: returns
/// the number of `v` records.
fn scan(path: &Path, text: &str) -> Result<usize, MeshError> {
    let err = |line: usize, message: String| MeshError::Parse {
        path: path.to_path_buf(),
        line,
        message,
    };
    let mut vertices = 0usize;
    let mut faces = 0usize;
    // Positive indices may in principle refer forward; check them once all `v` are known.
    let mut max_positive: Option<(usize, usize, i64)> = None; // (line, face, index)
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let content = raw.split('#').next().unwrap_or("");
        let mut tokens = content.split_whitespace();
        match tokens.next() {
            Some("v") => {
                let coords: Vec<&str> = tokens.collect();
                if coords.len() < 3 || coords.len() > 7 {
                    return Err(err(
                        line,
                        format!(
                            "vertex record has {} numbers, expected x y z [w] (or x y z r g b)",
                            coords.len()
                        ),
                    ));
                }
                for c in &coords[..3] {
                    let value: f64 = c.parse().map_err(|_| {
                        err(line, format!("vertex coordinate {c:?} is not a number"))
                    })?;
                    if !value.is_finite() {
                        return Err(MeshError::NonFinite {
                            path: path.to_path_buf(),
                            vertex: vertices,
                            line: Some(line),
                        });
                    }
                }
                vertices += 1;
                if vertices > MAX_ELEMENTS {
                    return Err(MeshError::TooLarge {
                        path: path.to_path_buf(),
                        what: "vertex",
                        count: vertices,
                        limit: MAX_ELEMENTS,
                    });
                }
            }
            Some("f") => {
                let mut arity = 0usize;
                for corner in tokens {
                    arity += 1;
                    let v = corner.split('/').next().unwrap_or("");
                    let index: i64 = v.parse().map_err(|_| {
                        err(
                            line,
                            format!("face corner {corner:?} does not start with a vertex index"),
                        )
                    })?;
                    let out_of_range = || MeshError::IndexOutOfRange {
                        path: path.to_path_buf(),
                        face: faces,
                        line: Some(line),
                        index,
                        count: vertices,
                    };
                    if index == 0 || (index < 0 && -index > vertices as i64) {
                        return Err(out_of_range());
                    }
                    if index > 0 && max_positive.is_none_or(|(_, _, m)| index > m) {
                        max_positive = Some((line, faces, index));
                    }
                }
                if arity < 3 {
                    return Err(MeshError::FaceTooSmall {
                        path: path.to_path_buf(),
                        face: faces,
                        line: Some(line),
                        arity,
                    });
                }
                faces += 1;
                if faces > MAX_ELEMENTS {
                    return Err(MeshError::TooLarge {
                        path: path.to_path_buf(),
                        what: "face",
                        count: faces,
                        limit: MAX_ELEMENTS,
                    });
                }
            }
            _ => {}
        }
    }
    if let Some((line, face, index)) = max_positive {
        if index as usize > vertices {
            return Err(MeshError::IndexOutOfRange {
                path: path.to_path_buf(),
                face,
                line: Some(line),
                index,
                count: vertices,
            });
        }
    }
    if faces == 0 {
        return Err(MeshError::Empty {
            path: path.to_path_buf(),
        });
    }
    Ok(vertices)
}

/// The soup as OBJ text. Coordinates are written in Rust's shortest round-trip form, so
/// reading the text back gives the same f64 values.
pub fn to_string(soup: &PolygonSoup) -> String {
    let mut out = String::with_capacity(soup.positions.len() * 40 + soup.face_indices.len() * 8);
    out.push_str("# written by zweibein\n");
    for p in &soup.positions {
        let _ = writeln!(out, "v {} {} {}", p.x, p.y, p.z);
    }
    for f in 0..soup.num_faces() {
        out.push('f');
        for &i in soup.face(f) {
            let _ = write!(out, " {}", i + 1);
        }
        out.push('\n');
    }
    out
}

/// Writes the soup as OBJ, atomically (temporary file, then rename).
pub fn write(soup: &PolygonSoup, path: &Path) -> std::io::Result<()> {
    super::write_atomic(path, to_string(soup).as_bytes())
}
