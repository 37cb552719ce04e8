//! Polygon soups: what a mesh file holds before any topology is built.
//!
//! Readers for OBJ ([`obj`]) and glTF/GLB ([`gltf`]) produce a [`PolygonSoup`]: f64 positions
//! and faces as vertex loops of any length. Every reader error is a [`MeshError`] that names
//! the file, the element (line, face or vertex) and what was expected.

mod disjoint;
pub mod fit;
pub mod gltf;
pub mod grid;
pub mod numbering;
pub mod obj;
pub mod off;
pub mod ply;
pub mod prepare;
pub mod quadify;
mod read;
pub mod repair;
pub mod stats;
pub mod stl;
pub(crate) use read::utf8_text;
pub use read::{read, read_reporting, read_with, EXTENSIONS};
mod weld;
pub use weld::weld_identical;

use std::path::{Path, PathBuf};

use glam::DVec3;
use thiserror::Error;

use crate::geometry::{EdgeSide, SortedEdges};

/// The most vertices or faces a file may declare. Counts are checked against it before
/// anything of that size is allocated, so a hostile file fails fast instead of exhausting
/// memory.
pub const MAX_ELEMENTS: usize = 200_000_000;

/// Faces as vertex loops of any length, with f64 positions.
///
/// `face_offsets` has one entry more than there are faces: face `f` is
/// `face_indices[face_offsets[f]..face_offsets[f + 1]]`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PolygonSoup {
    /// Vertex positions.
    pub positions: Vec<DVec3>,
    /// Where each face starts in `face_indices` (one entry more than faces).
    pub face_offsets: Vec<u32>,
    /// The faces' corners, face after face.
    pub face_indices: Vec<u32>,
    /// What the reader did to the data on the way in (welded vertices, flipped windings…).
    pub notes: Vec<String>,
    /// The number the file gives its first vertex and face (1 for OBJ, 0 for PLY, OFF and
    /// the rest): messages and reports name elements as the file numbers them.
    pub first_number: u32,
}

impl PolygonSoup {
    /// An empty soup.
    pub fn new() -> Self {
        PolygonSoup {
            face_offsets: vec![0],
            ..Default::default()
        }
    }

    /// Number of faces.
    pub fn num_faces(&self) -> usize {
        self.face_offsets.len().saturating_sub(1)
    }

    /// Face `f`'s corners.
    pub fn face(&self, f: usize) -> &[u32] {
        &self.face_indices[self.face_offsets[f] as usize..self.face_offsets[f + 1] as usize]
    }

    /// Appends a face with corners `loop_`.
    pub fn push_face(&mut self, loop_: &[u32]) {
        self.face_indices.extend_from_slice(loop_);
        self.face_offsets.push(self.face_indices.len() as u32);
    }

    /// Removes the vertices that no face uses (re-indexing the faces); returns how many.
    pub fn drop_unused_vertices(&mut self) -> usize {
        let before = self.positions.len();
        self.drop_unused_vertices_kept()
            .map_or(0, |kept| before - kept.len())
    }

    /// As [`Self::drop_unused_vertices`], returning the former number of each vertex kept
    /// (`None` when every vertex is used and nothing changed).
    pub fn drop_unused_vertices_kept(&mut self) -> Option<Vec<u32>> {
        let mut used = vec![false; self.positions.len()];
        for &i in &self.face_indices {
            used[i as usize] = true;
        }
        let unused = used.iter().filter(|u| !**u).count();
        if unused == 0 {
            return None;
        }
        let mut remap = vec![u32::MAX; used.len()];
        let mut kept = Vec::with_capacity(used.len() - unused);
        let mut former = Vec::with_capacity(used.len() - unused);
        for (v, &u) in used.iter().enumerate() {
            if u {
                remap[v] = kept.len() as u32;
                kept.push(self.positions[v]);
                former.push(v as u32);
            }
        }
        for i in &mut self.face_indices {
            *i = remap[*i as usize];
        }
        self.positions = kept;
        Some(former)
    }

    /// Every side of every face, sorted by edge ([`SortedEdges`]): what the strict check,
    /// the pairing and the statistics scan, built once.
    pub fn sorted_edges(&self) -> SortedEdges {
        let mut sides = Vec::with_capacity(self.face_indices.len());
        for f in 0..self.num_faces() {
            let c = self.face(f);
            for k in 0..c.len() {
                let (a, b) = (c[k], c[(k + 1) % c.len()]);
                sides.push(EdgeSide {
                    low: a.min(b),
                    high: a.max(b),
                    face: f as u32,
                    forward: a < b,
                });
            }
        }
        SortedEdges::new(sides)
    }

    /// Number of faces of each arity, as (arity, count) pairs sorted by arity.
    pub fn faces_by_arity(&self) -> Vec<(usize, usize)> {
        let mut counts = std::collections::BTreeMap::new();
        for f in 0..self.num_faces() {
            *counts.entry(self.face(f).len()).or_insert(0usize) += 1;
        }
        counts.into_iter().collect()
    }

    /// Axis-aligned bounding box (min, max) of the positions; `None` when there are none.
    pub fn bounding_box(&self) -> Option<(DVec3, DVec3)> {
        let first = *self.positions.first()?;
        Some(
            self.positions
                .iter()
                .fold((first, first), |(lo, hi), p| (lo.min(*p), hi.max(*p))),
        )
    }

    /// The soup as a quad mesh, when every face has four vertices.
    pub fn to_quad_mesh(&self) -> Result<QuadMesh, NotQuads> {
        let mut faces = Vec::with_capacity(self.num_faces());
        for f in 0..self.num_faces() {
            match self.face(f) {
                &[a, b, c, d] => faces.push([a, b, c, d]),
                other => {
                    return Err(NotQuads {
                        face: f,
                        arity: other.len(),
                    })
                }
            }
        }
        Ok(QuadMesh {
            positions: self.positions.clone(),
            faces,
        })
    }

    /// Checks what every reader guarantees: at least one face, every face with at least
    /// three vertices, every index in range, every coordinate finite.
    pub fn validate(&self, path: &Path) -> Result<(), MeshError> {
        let path = path.to_path_buf();
        if self.num_faces() == 0 || self.positions.is_empty() {
            return Err(MeshError::Empty { path });
        }
        // Elements named as the file numbers them.
        let first = self.first_number as usize;
        if let Some(v) = self.positions.iter().position(|p| !p.is_finite()) {
            return Err(MeshError::NonFinite {
                path,
                vertex: v + first,
                line: None,
            });
        }
        let n = self.positions.len();
        for f in 0..self.num_faces() {
            let loop_ = self.face(f);
            if loop_.len() < 3 {
                return Err(MeshError::FaceTooSmall {
                    path,
                    face: f + first,
                    line: None,
                    arity: loop_.len(),
                });
            }
            if let Some(&i) = loop_.iter().find(|&&i| i as usize >= n) {
                return Err(MeshError::IndexOutOfRange {
                    path,
                    face: f + first,
                    line: None,
                    index: i as i64 + first as i64,
                    count: n,
                    first,
                });
            }
        }
        Ok(())
    }
}

/// A mesh whose faces are all quads, each a loop of four vertex indices; face-local edge `k`
/// runs from corner `k` to corner `k + 1 (mod 4)`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct QuadMesh {
    /// Vertex positions.
    pub positions: Vec<DVec3>,
    /// The quads' corners, in the file's winding (the topology may reorient them).
    pub faces: Vec<[u32; 4]>,
}

impl QuadMesh {
    /// The same faces as a polygon soup.
    pub fn to_soup(&self) -> PolygonSoup {
        let mut soup = PolygonSoup::new();
        soup.positions = self.positions.clone();
        soup.face_indices.reserve(self.faces.len() * 4);
        for f in &self.faces {
            soup.push_face(f);
        }
        soup
    }

    /// The mesh with every position mapped through `map` (rigid motions, scaling in tests).
    pub fn map_positions(&self, map: impl Fn(DVec3) -> DVec3) -> QuadMesh {
        QuadMesh {
            positions: self.positions.iter().map(|&p| map(p)).collect(),
            faces: self.faces.clone(),
        }
    }
}

/// A face that is not a quad where only quads are accepted.
#[derive(Clone, Copy, Debug, Error, PartialEq, Eq)]
#[error("face {face} has {arity} vertices, expected 4 (a quad mesh)")]
pub struct NotQuads {
    /// The first face that is not a quad.
    pub face: usize,
    /// Its number of corners.
    pub arity: usize,
}

/// The vertex indices a file may give when it has `count` vertices numbered from `first`.
fn index_range(first: usize, count: usize) -> String {
    match (first, count) {
        (_, 0) => "none: the file has no vertices".to_string(),
        (1, n) => format!("1..={n} (or -{n}..=-1)"),
        (f, n) => format!("{f}..={} (the file has {n} vertices)", f + n - 1),
    }
}

fn line_suffix(line: &Option<usize>) -> String {
    match line {
        Some(l) => format!(" (line {l})"),
        None => String::new(),
    }
}

/// Everything that can go wrong reading a mesh file. Each variant names the file and the
/// element, and says what was expected.
#[derive(Debug, Error)]
pub enum MeshError {
    #[error("{}: cannot read the file: {cause}", path.display())]
    /// The file could not be read.
    Unreadable {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        cause: std::io::Error,
    },
    #[error("{}: unknown extension {ext:?}, expected one of {}", path.display(), EXTENSIONS.join(", "))]
    /// The extension names no format we read.
    UnknownExtension {
        /// The file.
        path: PathBuf,
        /// The extension found.
        ext: String,
    },
    #[error("{}: line {line}: {message}", path.display())]
    /// A line is not what the format allows.
    Parse {
        /// The file.
        path: PathBuf,
        /// The line in the file (1-based).
        line: usize,
        /// What is wrong, in words.
        message: String,
    },
    #[error("{}: face {face}{}: vertex index {index} is out of range, expected {}", path.display(), line_suffix(line), index_range(*first, *count))]
    /// A face refers to a vertex that does not exist.
    IndexOutOfRange {
        /// The file.
        path: PathBuf,
        /// The face, as numbered where the error is reported.
        face: usize,
        /// The line in the file, where the format has lines.
        line: Option<usize>,
        /// The vertex index the face gives (negative: OBJ's relative indices).
        index: i64,
        /// How many vertices there are.
        count: usize,
        /// The number the file gives its first vertex (1 for OBJ, whose negative indices
        /// count back from the last vertex; 0 for the rest).
        first: usize,
    },
    #[error("{}: face {face}{}: has {arity} vertices, expected at least 3", path.display(), line_suffix(line))]
    /// A face has fewer than three corners.
    FaceTooSmall {
        /// The file.
        path: PathBuf,
        /// The face, as numbered where the error is reported.
        face: usize,
        /// The line in the file, where the format has lines.
        line: Option<usize>,
        /// Its number of corners.
        arity: usize,
    },
    #[error("{}: vertex {vertex}{}: coordinate is NaN or infinite, expected a finite number", path.display(), line_suffix(line))]
    /// A coordinate is NaN or infinite.
    NonFinite {
        /// The file.
        path: PathBuf,
        /// The vertex, as numbered where the error is reported.
        vertex: usize,
        /// The line in the file, where the format has lines.
        line: Option<usize>,
    },
    #[error("{}: the file holds no faces, expected a surface", path.display())]
    /// The file holds no faces.
    Empty {
        /// The file.
        path: PathBuf,
    },
    #[error("{}: {what} count {count} exceeds the limit of {limit}", path.display())]
    /// A count is beyond what is accepted (checked before allocating).
    TooLarge {
        /// The file.
        path: PathBuf,
        /// What is counted ("vertices", "faces", …).
        what: &'static str,
        /// How many the file asks for.
        count: usize,
        /// The most that is accepted.
        limit: usize,
    },
    #[error("{}: invalid glTF: {message}", path.display())]
    /// A glTF file is not valid.
    Gltf {
        /// The file.
        path: PathBuf,
        /// What is wrong, in words.
        message: String,
    },
    #[error("{}: {message}", path.display())]
    /// An image could not be decoded.
    Image {
        /// The file.
        path: PathBuf,
        /// What is wrong, in words.
        message: String,
    },
    #[error("{}: {message}", path.display())]
    /// The file uses something we do not read.
    Unsupported {
        /// The file.
        path: PathBuf,
        /// What is wrong, in words.
        message: String,
    },
    #[error("{}: not a grid: {message}", path.display())]
    /// A height matrix or point grid is not a grid.
    NotAGrid {
        /// The file.
        path: PathBuf,
        /// What is wrong, in words.
        message: String,
    },
    #[error("{}: cancelled", path.display())]
    /// The work on the file was abandoned at the caller's request (see [`read_reporting`]
    /// and [`prepare::prepare_reporting`]).
    Cancelled {
        /// The file.
        path: PathBuf,
    },
    /// A file whose layout contradicts itself (a binary header's counts against its size).
    #[error("{}: {message}", path.display())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// What is wrong, in words.
        message: String,
    },
    /// An element as the file numbers it (0-based: PLY, STL, OFF), with what was wrong.
    #[error("{}: {element} {index}{}: {message}", path.display(), line_suffix(line))]
    Element {
        /// The file.
        path: PathBuf,
        /// What kind of element ("vertex", "face", "triangle", …).
        element: &'static str,
        /// The element's number in the file.
        index: usize,
        /// The line in the file, where the format has lines.
        line: Option<usize>,
        /// What is wrong, in words.
        message: String,
    },
}

/// The power of two that brings coordinates of extreme magnitude (beyond 2^±100) to about
/// 1, so that their squares and cross products stay finite and normal; 1 for every other
/// mesh. Multiplying by a power of two is exact, and every quantity the method computes
/// scales with it exactly (lengths by s, areas by s², curvature by 1/s²).
///
/// The largest magnitude sets it, unless that would shrink the bulk of the coordinates (their
/// median magnitude, from a sample) below 2^-100 — one stray vertex far out, as a broken
/// export writes — where the bulk sets it instead: the stray vertex's faces then overflow,
/// and the repairs take them for the needles they are.
pub fn unit_scale(positions: &[DVec3]) -> f64 {
    let finite = || {
        positions
            .iter()
            .flat_map(|p| p.to_array())
            .filter(|x| x.is_finite() && *x != 0.0)
            .map(f64::abs)
    };
    let to_unit = |m: f64| {
        if m == 0.0 || (m > 2f64.powi(-100) && m < 2f64.powi(100)) {
            1.0
        } else {
            2f64.powi(-(m.log2().ceil() as i32))
        }
    };
    let largest = finite().fold(0.0f64, f64::max);
    let scale = to_unit(largest);
    if scale >= 1.0 {
        return scale;
    }
    // Beyond 2^100: is the largest magnitude the bulk's, or a stray one's?
    let stride = (3 * positions.len()).div_ceil(1 << 16).max(1);
    let mut sample: Vec<f64> = finite().step_by(stride).collect();
    let middle = sample.len() / 2;
    let median = match sample.is_empty() {
        true => largest,
        false => *sample.select_nth_unstable_by(middle, f64::total_cmp).1,
    };
    if median * scale < 2f64.powi(-100) {
        to_unit(median)
    } else {
        scale
    }
}

/// Writes `contents` to `path` atomically: into a temporary file created exclusively
/// (`O_EXCL`, a random short name, so neither a planted symbolic link nor a long target name
/// gets in the way) in the target's folder, then renamed over the target, so a reader never
/// sees half a file, a failed or killed write leaves the old target whole (at worst a
/// stray `.zw*.tmp` beside it), and only a regular file is ever replaced.
pub fn write_atomic(path: &Path, contents: &[u8]) -> std::io::Result<()> {
    use std::io::Write;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if path.file_name().is_none() {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "no file name",
        ));
    }
    if let Ok(meta) = std::fs::symlink_metadata(path) {
        if !meta.file_type().is_file() {
            return Err(std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                "refusing to replace something that is not a regular file (a link, a device, \
                 a folder)",
            ));
        }
    }
    let mut tmp = tempfile::Builder::new()
        .prefix(".zw")
        .suffix(".tmp")
        .rand_bytes(8)
        .tempfile_in(&dir)?;
    tmp.write_all(contents)?;
    tmp.as_file().sync_all()?;
    tmp.persist(path).map_err(|e| e.error)?;
    Ok(())
}
