//! Wavefront OBJ: reading with `tobj` (faces kept as polygons, never triangulated) after a
//! validating scan that gives every error a line number, and writing. A plain file — `v x y
//! z` and `f i j k …` records, comments, blank, `o` and `g` lines, nothing else — is read
//! on a fast path instead: its lines parsed in parallel chunks with the same rules, giving
//! the same soup (a test holds the two paths to that on the corpus and on generated files);
//! anything else, or anything wrong, goes the way of record, which names the error.

use std::fmt::Write as _;
use std::path::Path;

use glam::DVec3;

use super::{MeshError, PolygonSoup, MAX_ELEMENTS};
use crate::progress::{Cancelled, Chunks, Progress, Silent, Stage};

/// Reads an OBJ file: `v` and `f` records (`v`, `v/vt`, `v//vn`, `v/vt/vn` corner forms,
/// negative relative indices), any number of objects and groups merged into one soup,
/// comments and blank lines ignored. Vertices keep the file's numbering: `o` and `g` lines
/// change nothing (coincident vertices are not welded, vertices no face uses stay, for
/// `prepare` to drop).
pub fn read(path: &Path) -> Result<PolygonSoup, MeshError> {
    read_bytes(path, &super::read::whole_file(path)?)
}

/// As [`read`], from the file's contents; `path` is used in messages only.
pub fn read_bytes(path: &Path, bytes: &[u8]) -> Result<PolygonSoup, MeshError> {
    read_bytes_reporting(path, bytes, &Silent)
}

/// As [`read_bytes`], the fast path reporting its progress as [`Stage::Reading`] chunk by
/// chunk and stopping when cancelled ([`MeshError::Cancelled`]); the way of record reports
/// nothing until it is done.
pub fn read_bytes_reporting(
    path: &Path,
    bytes: &[u8],
    progress: &dyn Progress,
) -> Result<PolygonSoup, MeshError> {
    let text = super::utf8_text(path, bytes)?;
    let plain = read_plain(text, progress).map_err(|Cancelled| MeshError::Cancelled {
        path: path.to_path_buf(),
    })?;
    match plain {
        Some(soup) => Ok(soup),
        None => read_text(path, text),
    }
}

/// The way of record: the validating scan, then tobj.
fn read_text(path: &Path, text: &str) -> Result<PolygonSoup, MeshError> {
    let records = scan(path, text)?;

    let options = tobj::LoadOptions {
        single_index: false,
        triangulate: false,
        ignore_points: true,
        ignore_lines: true,
    };
    // tobj reads what the scan validated, line for line: `v x y z`, `f` with vertex indices
    // only, `o`/`g`; every other line (comments, `w` and vertex colours, `vt`/`vn`,
    // materials, `l`/`p`) left blank, so it cannot trip over what valid OBJ allows and it
    // does not. Its line numbers are the file's.
    let mut reader = std::io::Cursor::new(records.plain.as_bytes());
    let (models, _materials) = tobj::load_obj_buf(&mut reader, &options, |_| {
        Err(tobj::LoadError::GenericFailure)
    })
    .map_err(|e| MeshError::Parse {
        path: path.to_path_buf(),
        line: 1,
        message: format!("internal error: the OBJ reader refused validated records: {e}"),
    })?;

    // tobj numbers each object's vertices anew; the scan knows the file's number of every
    // corner (the models' faces are the file's `f` records in order), so the soup gets the
    // file's numbering back, with tobj's positions.
    let mut soup = PolygonSoup::new();
    soup.positions = records.positions;
    soup.first_number = 1;
    if records.ignored.count > 0 {
        soup.notes.push(format!(
            "{}: {} line and point records (l, p) ignored, the first at line {}: only faces \
             make the surface",
            path.display(),
            records.ignored.count,
            records.ignored.first
        ));
    }
    let mut corner = 0usize;
    let disagree = || MeshError::Parse {
        path: path.to_path_buf(),
        line: records.corners.len().min(1),
        message: "internal error: the OBJ reader and the record scan disagree on the faces \
                  (please report this file)"
            .into(),
    };
    let mut loop_: Vec<u32> = Vec::new();
    for model in &models {
        let mesh = &model.mesh;
        let arities: Vec<usize> = if mesh.face_arities.is_empty() {
            vec![3; mesh.indices.len() / 3]
        } else {
            mesh.face_arities.iter().map(|&a| a as usize).collect()
        };
        let mut start = 0usize;
        for arity in arities {
            loop_.clear();
            for &local in mesh
                .indices
                .get(start..start + arity)
                .ok_or_else(disagree)?
            {
                let global = *records.corners.get(corner).ok_or_else(disagree)?;
                let p = mesh
                    .positions
                    .get(3 * local as usize..3 * local as usize + 3)
                    .ok_or_else(disagree)?;
                soup.positions[global as usize] = DVec3::new(p[0], p[1], p[2]);
                loop_.push(global);
                corner += 1;
            }
            soup.push_face(&loop_);
            start += arity;
        }
    }
    if corner != records.corners.len() {
        return Err(disagree());
    }
    Ok(soup)
}

/// A line without its comment: what both paths read of it.
fn content(line: &str) -> &str {
    // '#' is one byte, so the cut is at a character boundary.
    match line.bytes().position(|b| b == b'#') {
        Some(i) => &line[..i],
        None => line,
    }
}

/// The bytes of text each parallel chunk of the fast path holds at least.
const PLAIN_CHUNK: usize = 1 << 18;

/// The fast path: a plain file's soup, or `None` when the file holds any other record (or
/// form of one: `v` with other than three numbers, `f` corners with `/`) or anything the
/// scan would refuse — the way of record then reads it, and names the error. The same rules
/// as [`scan`]: the same number parsing, relative indices counting back from the vertices
/// before their line, the same limits. The counting pass reports the first fifth of the
/// progress, the parse the rest, chunk by chunk, each chunk skipped once cancelled.
fn read_plain(text: &str, progress: &dyn Progress) -> Result<Option<PolygonSoup>, Cancelled> {
    use rayon::prelude::*;
    // Chunks of whole lines (cut after a newline, so always at a character boundary).
    let bytes = text.as_bytes();
    let mut chunks = Vec::new();
    let mut start = 0;
    while start < bytes.len() {
        let from = (start + PLAIN_CHUNK).min(bytes.len());
        let end = bytes[from..]
            .iter()
            .position(|&b| b == b'\n')
            .map_or(bytes.len(), |i| from + i + 1);
        chunks.push(&text[start..end]);
        start = end;
    }
    // Split at ASCII whitespace only: a line with any other whitespace then holds a token
    // that is neither a keyword nor a number, and the way of record reads the file.
    fn record(line: &str) -> (Option<&str>, std::str::SplitAsciiWhitespace<'_>) {
        let mut tokens = content(line).split_ascii_whitespace();
        (tokens.next(), tokens)
    }
    // First pass: each chunk's vertices, faces and corners, so that every size is known
    // (and checked) before anything is allocated, and each chunk then writes its own part
    // of the soup in place.
    #[derive(Clone, Copy, Default)]
    struct Counts {
        vertices: usize,
        faces: usize,
        corners: usize,
    }
    let counting_part = progress.part(Stage::Reading, 0.0, 0.2);
    let counting = Chunks::pieces(chunks.len(), Stage::Reading, &counting_part);
    let counts: Vec<Counts> = chunks
        .par_iter()
        .map(|c| {
            let mut n = Counts::default();
            counting.run(|| {
                for line in c.lines() {
                    match record(line) {
                        (Some("v"), _) => n.vertices += 1,
                        (Some("f"), t) => {
                            n.faces += 1;
                            n.corners += t.count();
                        }
                        _ => {}
                    }
                }
            });
            n
        })
        .collect();
    counting.finished()?;
    let total = counts.iter().fold(Counts::default(), |a, b| Counts {
        vertices: a.vertices + b.vertices,
        faces: a.faces + b.faces,
        corners: a.corners + b.corners,
    });
    if total.vertices > MAX_ELEMENTS
        || total.faces > MAX_ELEMENTS
        || total.faces == 0
        || total.corners >= u32::MAX as usize
    {
        return Ok(None);
    }
    let mut soup = PolygonSoup::new();
    soup.first_number = 1;
    soup.positions = vec![DVec3::ZERO; total.vertices];
    soup.face_indices = vec![0; total.corners];
    soup.face_offsets = vec![0; total.faces + 1];
    // Each chunk's share of the three arrays, and the elements before it.
    let mut jobs = Vec::with_capacity(chunks.len());
    let (mut positions, mut indices, mut offsets) = (
        &mut soup.positions[..],
        &mut soup.face_indices[..],
        &mut soup.face_offsets[1..],
    );
    let mut first = Counts::default();
    for (chunk, n) in chunks.iter().zip(&counts) {
        let (p, rest_p) = std::mem::take(&mut positions).split_at_mut(n.vertices);
        let (i, rest_i) = std::mem::take(&mut indices).split_at_mut(n.corners);
        let (o, rest_o) = std::mem::take(&mut offsets).split_at_mut(n.faces);
        (positions, indices, offsets) = (rest_p, rest_i, rest_o);
        jobs.push((*chunk, first, p, i, o));
        first.vertices += n.vertices;
        first.corners += n.corners;
    }
    // Second pass: parse. A chunk that meets anything the fast path does not read says so.
    let vertices = total.vertices;
    let parsing_part = progress.part(Stage::Reading, 0.2, 1.0);
    let parsing = Chunks::pieces(jobs.len(), Stage::Reading, &parsing_part);
    let parse = |(chunk, first, p, i, o): (&str, Counts, &mut [DVec3], &mut [u32], &mut [u32])| {
        let (mut nv, mut nc, mut nf) = (0usize, 0usize, 0usize);
        for line in chunk.lines() {
            match record(line) {
                (None | Some("o" | "g"), _) => {}
                (Some("v"), mut t) => {
                    let mut xyz = [0.0; 3];
                    for slot in &mut xyz {
                        match t.next().map(str::parse::<f64>) {
                            Some(Ok(x)) if x.is_finite() => *slot = x,
                            _ => return false,
                        }
                    }
                    if t.next().is_some() {
                        return false;
                    }
                    p[nv] = DVec3::from_array(xyz);
                    nv += 1;
                }
                (Some("f"), t) => {
                    let before = nc;
                    // Relative indices count back from the vertices before this line.
                    let v = first.vertices + nv;
                    for corner in t {
                        let Ok(index) = corner.parse::<i64>() else {
                            return false;
                        };
                        let back = index.unsigned_abs() as usize;
                        i[nc] = if index > 0 && back <= vertices {
                            (back - 1) as u32
                        } else if index < 0 && back <= v {
                            (v - back) as u32
                        } else {
                            return false;
                        };
                        nc += 1;
                    }
                    if nc - before < 3 {
                        return false;
                    }
                    o[nf] = (first.corners + nc) as u32;
                    nf += 1;
                }
                _ => return false,
            }
        }
        true
    };
    let read = jobs.into_par_iter().all(|job| {
        // A chunk skipped for a cancel reads as fine: `finished` says it was skipped.
        let mut fine = true;
        parsing.run(|| fine = parse(job));
        fine
    });
    parsing.finished()?;
    Ok(read.then_some(soup))
}

/// What the validating scan found: every vertex position and the file's (0-based) vertex
/// number of every face corner, in order; the records as plain `v`/`f`/`o`/`g` lines for
/// tobj (the same line count); the `l` and `p` records ignored.
struct Records {
    positions: Vec<DVec3>,
    corners: Vec<u32>,
    plain: String,
    ignored: Ignored,
}

/// How many `l`/`p` records were ignored, and the line of the first.
#[derive(Default)]
struct Ignored {
    count: usize,
    first: usize,
}

/// Validates the records the soup is made of, so every error can name its line.
fn scan(path: &Path, text: &str) -> Result<Records, MeshError> {
    let err = |line: usize, message: String| MeshError::Parse {
        path: path.to_path_buf(),
        line,
        message,
    };
    let mut vertices = 0usize;
    let mut faces = 0usize;
    let mut positions: Vec<DVec3> = Vec::new();
    let mut corners: Vec<u32> = Vec::new();
    let mut plain = String::with_capacity(text.len());
    let mut ignored = Ignored::default();
    // Positive indices may in principle refer forward; check them once all `v` are known.
    let mut max_positive: Option<(usize, usize, i64)> = None; // (line, face, index)
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let content = content(raw);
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
                let mut xyz = [0.0; 3];
                for (c, slot) in coords[..3].iter().zip(&mut xyz) {
                    let value: f64 = c.parse().map_err(|_| {
                        err(line, format!("vertex coordinate {c:?} is not a number"))
                    })?;
                    if !value.is_finite() {
                        return Err(MeshError::NonFinite {
                            path: path.to_path_buf(),
                            vertex: vertices + 1,
                            line: Some(line),
                        });
                    }
                    *slot = value;
                }
                let _ = write!(plain, "v {} {} {}", coords[0], coords[1], coords[2]);
                positions.push(DVec3::from_array(xyz));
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
                plain.push('f');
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
                        face: faces + 1,
                        line: Some(line),
                        index,
                        count: vertices,
                        first: 1,
                    };
                    if index == 0 || (index < 0 && -index > vertices as i64) {
                        return Err(out_of_range());
                    }
                    if index > 0 && max_positive.is_none_or(|(_, _, m)| index > m) {
                        max_positive = Some((line, faces + 1, index));
                    }
                    // Relative indices count back from the vertices read so far; a positive
                    // one beyond them is caught after the scan.
                    let _ = write!(plain, " {index}");
                    corners.push(if index > 0 {
                        (index - 1).min(u32::MAX as i64) as u32
                    } else {
                        (vertices as i64 + index) as u32
                    });
                }
                if arity < 3 {
                    return Err(MeshError::FaceTooSmall {
                        path: path.to_path_buf(),
                        face: faces + 1,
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
            Some("l" | "p") => {
                ignored.count += 1;
                if ignored.first == 0 {
                    ignored.first = line;
                }
            }
            Some("o" | "g") => plain.push_str(content.trim()),
            _ => {}
        }
        plain.push('\n');
    }
    if let Some((line, face, index)) = max_positive {
        if index as usize > vertices {
            return Err(MeshError::IndexOutOfRange {
                path: path.to_path_buf(),
                face,
                line: Some(line),
                index,
                count: vertices,
                first: 1,
            });
        }
    }
    if faces == 0 {
        return Err(MeshError::Empty {
            path: path.to_path_buf(),
        });
    }
    Ok(Records {
        positions,
        corners,
        plain,
        ignored,
    })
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The fast path gives the way of record's soup, or steps aside (and the way of record
    /// then gives its result or error, exactly as without the fast path).
    fn same_as_record(name: &str, text: &str) -> bool {
        let path = Path::new(name);
        let record = read_text(path, text);
        match read_plain(text, &Silent).unwrap() {
            Some(fast) => {
                let record = record.unwrap_or_else(|e| {
                    panic!("{name}: fast path read what the record refuses: {e}")
                });
                assert_eq!(fast, record, "{name}: the two paths disagree");
                true
            }
            None => false,
        }
    }

    #[test]
    fn the_fast_path_reads_plain_files_as_the_way_of_record_does() {
        // Every OBJ of the hostile corpus: the fast path either agrees or steps aside.
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/corpus");
        let mut fast = 0;
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "obj") {
                let bytes = std::fs::read(&path).unwrap();
                if let Ok(text) = crate::mesh::utf8_text(&path, &bytes) {
                    fast += same_as_record(&path.display().to_string(), text) as usize;
                }
            }
        }
        assert!(fast >= 5, "only {fast} corpus files took the fast path");
        // Generated files across chunk boundaries, with what plain files may hold: comments,
        // blank and CRLF lines, objects and groups, relative indices, polygons, unused vertices.
        for k in [3usize, 40, 160] {
            let soup = crate::generate::cube_sphere(k).mesh.to_soup();
            let mut text = to_string(&soup);
            assert!(same_as_record("generated", &text), "k={k}");
            text.push_str("\r\n# a comment\r\no second\ng part\nv 1 2 3 # trailing\n\n");
            text.push_str("v 1.5e-3 -2 +4\nv 0 0 0\nv 1 1 1\nf -1 -2 -3 -4\nf 1 2 3 4 5\n");
            assert!(same_as_record("with extras", &text), "k={k}");
            // What it leaves to the way of record: it steps aside, the record decides.
            for odd in [
                "vt 0 1\n",
                "vn 0 0 1\n",
                "f 1/1 2/2 3/3\n",
                "v 1 2 3 1\n",
                "l 1 2\n",
                "f 1 2\n",
                "f 0 1 2\n",
                "f -99999999 1 2\n",
                "f 1 2 99999999\n",
                "v nan 0 0\n",
                "v 1 2 x\n",
                "usemtl red\n",
                // Whitespace other than ASCII: the fast path splits at ASCII only.
                "v 1\u{a0}2 3\n",
                "\u{2003}\n",
                "f\u{3000}1 2 3\n",
            ] {
                let t = format!("{text}{odd}");
                assert!(
                    !same_as_record(odd, &t),
                    "{odd:?} should leave the fast path"
                );
            }
        }
        // Multi-byte text where a chunk would be cut: the cut moves to the next newline.
        let soup = crate::generate::cube_sphere(120).mesh.to_soup();
        let mut text = String::from("# ünïcödé — ∑ ∂ ✓\n");
        text.push_str(&to_string(&soup).replace("# written by zweibein", "# ∮ written"));
        assert!(text.len() > 2 * PLAIN_CHUNK);
        assert!(same_as_record("unicode", &text));
    }
}
