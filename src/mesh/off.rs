//! OFF (Object File Format) in: an `OFF` line (also `COFF`, `NOFF`, `CNOFF`: per-vertex
//! colours and normals after x y z are skipped), the counts `V F E`, V lines of x y z, and F
//! lines `k i₁ … i_k` (0-based; a colour after the indices is skipped). `#` starts a
//! comment. The counts are checked against the lines that follow before allocating.

use std::path::Path;

use glam::DVec3;

use super::{MeshError, PolygonSoup, MAX_ELEMENTS};

/// Corners of one face at most.
const MAX_CORNERS: usize = 1 << 20;

/// Reads the file's contents; `path` is used in messages only.
pub fn read_bytes(path: &Path, bytes: &[u8]) -> Result<PolygonSoup, MeshError> {
    let text = super::utf8_text(path, bytes)?;
    let fail = |line: usize, message: String| MeshError::Parse {
        path: path.to_path_buf(),
        line,
        message,
    };
    // Non-empty lines without comments, with their numbers.
    let mut lines = text.lines().enumerate().filter_map(|(i, l)| {
        let l = l.split('#').next().unwrap_or("").trim();
        (!l.is_empty()).then_some((i + 1, l))
    });
    let (first_line, first) = lines
        .next()
        .ok_or_else(|| fail(1, "empty file, expected \"OFF\"".into()))?;
    let mut head = first.split_whitespace();
    let keyword = head.next().unwrap_or("");
    if !matches!(keyword, "OFF" | "COFF" | "NOFF" | "CNOFF") {
        return Err(fail(first_line, format!("{keyword:?}, expected \"OFF\"")));
    }
    // The counts may follow on the same line.
    let rest: Vec<&str> = head.collect();
    let (count_line, counts): (usize, Vec<&str>) = if rest.is_empty() {
        let (n, l) = lines
            .next()
            .ok_or_else(|| fail(first_line, "no counts line, expected \"V F E\"".into()))?;
        (n, l.split_whitespace().collect())
    } else {
        (first_line, rest)
    };
    let count = |k: usize, what: &str| -> Result<usize, MeshError> {
        let s = counts
            .get(k)
            .ok_or_else(|| fail(count_line, format!("no {what} count, expected \"V F E\"")))?;
        s.parse()
            .map_err(|_| fail(count_line, format!("{what} count {s:?} is not a number")))
    };
    let (nv, nf) = (count(0, "vertex")?, count(1, "face")?);
    for (n, what) in [(nv, "vertex"), (nf, "face")] {
        if n > MAX_ELEMENTS {
            return Err(MeshError::TooLarge {
                path: path.to_path_buf(),
                what: if what == "vertex" { "vertex" } else { "face" },
                count: n,
                limit: MAX_ELEMENTS,
            });
        }
    }
    // One line per vertex and per face must follow; a line is at least 2 bytes.
    let remaining = text
        .len()
        .saturating_sub(text.lines().take(count_line).map(|l| l.len() + 1).sum());
    if (nv + nf).saturating_mul(2) > remaining + 1 {
        return Err(fail(
            count_line,
            format!(
                "the counts claim {nv} vertices and {nf} faces, but only {remaining} bytes follow"
            ),
        ));
    }
    let mut soup = PolygonSoup::new();
    soup.positions.reserve(nv);
    for v in 0..nv {
        let (line, l) = lines.next().ok_or_else(|| {
            fail(
                text.lines().count(),
                format!("the file ends at vertex {v} of {nv}"),
            )
        })?;
        let mut c = [0.0f64; 3];
        let mut t = l.split_whitespace();
        for (k, x) in c.iter_mut().enumerate() {
            let s = t
                .next()
                .ok_or_else(|| fail(line, format!("vertex {v} has {k} coordinates, expected 3")))?;
            *x = s.parse().map_err(|_| {
                fail(
                    line,
                    format!("vertex {v}: coordinate {s:?} is not a number"),
                )
            })?;
        }
        let p = DVec3::from_array(c);
        if !p.is_finite() {
            return Err(MeshError::NonFinite {
                path: path.to_path_buf(),
                vertex: v,
                line: Some(line),
            });
        }
        soup.positions.push(p);
    }
    let mut corners = Vec::new();
    for f in 0..nf {
        let (line, l) = lines.next().ok_or_else(|| {
            fail(
                text.lines().count(),
                format!("the file ends at face {f} of {nf}"),
            )
        })?;
        let mut t = l.split_whitespace();
        let k: usize = t
            .next()
            .and_then(|s| s.parse().ok())
            .filter(|&k| k <= MAX_CORNERS)
            .ok_or_else(|| {
                fail(
                    line,
                    format!("face {f}: the corner count is not a number up to {MAX_CORNERS}"),
                )
            })?;
        if k < 3 {
            return Err(MeshError::FaceTooSmall {
                path: path.to_path_buf(),
                face: f,
                line: Some(line),
                arity: k,
            });
        }
        corners.clear();
        for _ in 0..k {
            let s = t
                .next()
                .ok_or_else(|| fail(line, format!("face {f} lists fewer than its {k} corners")))?;
            let i: usize = s.parse().map_err(|_| {
                fail(
                    line,
                    format!("face {f}: vertex index {s:?} is not a number"),
                )
            })?;
            if i >= nv {
                return Err(MeshError::Element {
                    path: path.to_path_buf(),
                    element: "face",
                    index: f,
                    line: Some(line),
                    message: format!(
                        "vertex index {i} is out of range, expected 0..{} (the file has {nv} vertices)",
                        nv.max(1) - 1
                    ),
                });
            }
            corners.push(i as u32);
        }
        soup.push_face(&corners);
    }
    if soup.num_faces() == 0 {
        return Err(MeshError::Empty {
            path: path.to_path_buf(),
        });
    }
    Ok(soup)
}
