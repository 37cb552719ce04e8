//! From what a file holds to the quad mesh the method runs on: repairs (by default; see
//! [`super::repair`]), checks that name the face or edge at fault, clean-ups that are safe
//! (duplicate faces, unused vertices) with a note, and [`quadify`](super::quadify) when the faces are not
//! all quads.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::DVec3;

use super::numbering::Numbering;
use super::quadify::{quadify_reporting, Quadified};
use super::repair::{repair_reporting, Options, Repairs};
use super::{MeshError, PolygonSoup, QuadMesh};
use crate::geometry::SortedEdges;
use crate::progress::{checkpoint, Cancelled, Progress, Silent, Stage};

/// A surface ready for the engine.
#[derive(Clone, Debug)]
pub struct Prepared {
    /// The input faces (after the clean-ups), which values can be carried back to.
    pub soup: PolygonSoup,
    /// The quads the method runs on (shared: a [`crate::pipeline::Pipeline`] made from
    /// this holds the same copy).
    pub mesh: Arc<QuadMesh>,
    /// How the quads were made, when the input was not all quads.
    pub quadified: Option<Quadified>,
    /// What was done on the way: the reader's notes, then these.
    pub notes: Vec<String>,
    /// What was repaired (empty with `strict`).
    pub repairs: Repairs,
    /// The input face (0-based) of each of `soup`'s faces; `None` when they are the
    /// file's, in order.
    pub input_face: Option<Vec<u32>>,
    /// The input vertex (0-based) of each of `soup`'s vertices; `None` when they are the
    /// file's.
    pub input_vertex: Option<Vec<u32>>,
}

impl Prepared {
    /// How to name the quad mesh's elements as the file numbers them.
    pub fn numbering(&self) -> Numbering<'_> {
        Numbering {
            soup: &self.soup,
            input_face: self.input_face.as_deref(),
            input_vertex: self.input_vertex.as_deref(),
            quadified: self.quadified.as_ref(),
        }
    }

    /// Values given at the input's vertices (an exact curvature) carried to the quad mesh's:
    /// through the repairs' renumbering (a vertex split into one per fan takes its input
    /// vertex's value); NaN at vertices the conversion to quads added (edge midpoints,
    /// centroids), which no input vertex stands for.
    pub fn to_mesh_vertices(&self, values: &[f64]) -> Vec<f64> {
        let soup_vertices = self.soup.positions.len();
        (0..self.mesh.positions.len())
            .map(|v| {
                if v >= soup_vertices {
                    return f64::NAN;
                }
                let input = self.input_vertex.as_ref().map_or(v, |m| m[v] as usize);
                values.get(input).copied().unwrap_or(f64::NAN)
            })
            .collect()
    }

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
    prepare_with(soup, path, &Options::default())
}

/// As [`prepare`], with the repair options: with `strict`, nothing is repaired and a
/// degenerate face or non-manifold edge is refused, naming it (a non-manifold vertex is
/// refused by the topology).
pub fn prepare_with(
    soup: PolygonSoup,
    path: &Path,
    options: &Options,
) -> Result<Prepared, MeshError> {
    prepare_reporting(soup, path, options, &Silent)
}

/// Where the repairs end, as a fraction of the preparation's progress (the conversion to
/// quads, when needed, takes most of the rest).
const REPAIRS_END: f64 = 0.1;

/// As [`prepare_with`], reporting its progress as [`Stage::Preparing`] and stopping, within
/// a chunk of faces of the conversion (between the passes of the repairs), when `progress`
/// is cancelled: [`MeshError::Cancelled`].
pub fn prepare_reporting(
    mut soup: PolygonSoup,
    path: &Path,
    options: &Options,
    progress: &dyn Progress,
) -> Result<Prepared, MeshError> {
    let cancelled = |_: Cancelled| MeshError::Cancelled {
        path: path.to_path_buf(),
    };
    let mut notes = std::mem::take(&mut soup.notes);
    // Extreme magnitudes are brought to about 1 for the repairs and the conversion (whose
    // areas would overflow or underflow), and back afterwards: exactly, powers of two.
    let scale = super::unit_scale(&soup.positions);
    if scale != 1.0 {
        soup.positions.iter_mut().for_each(|p| *p *= scale);
        notes.push(format!(
            "coordinates of magnitude {:.3e}: computed on them × 2^{} (exact), results in the \
             file's units",
            1.0 / scale,
            scale.log2()
        ));
    }
    let input_faces = soup.num_faces();
    let input_vertices = soup.positions.len();
    let mut repairs = repair_reporting(
        &mut soup,
        options,
        &progress.part(Stage::Preparing, 0.0, REPAIRS_END),
    )
    .map_err(cancelled)?;
    notes.extend(repairs.notes());
    if soup.num_faces() == 0 {
        if input_faces > 0 {
            // The repairs removed everything: say why rather than "no faces".
            return Err(bad(
                path,
                format!(
                    "all {input_faces} faces are degenerate (zero area for their size: \
                     needles, caps) or repeat one another, nothing is left to compute on: {}",
                    repairs.notes().join("; ")
                ),
            ));
        }
        return Err(MeshError::Empty {
            path: path.to_path_buf(),
        });
    }
    // The soup's sides sorted by edge, built once: for the strict check, then the pairing.
    let mut edges = None;
    if options.strict {
        check_faces(&soup, &repairs.face_origin, path)?;
        let sorted = soup.sorted_edges();
        check_edges(&sorted, &repairs.face_origin, soup.first_number, path)?;
        edges = Some(sorted);
    }
    // Where each element comes from, kept only where it is not the file's own order.
    let face_origin = std::mem::take(&mut repairs.face_origin);
    let input_face = (!face_origin
        .iter()
        .enumerate()
        .all(|(f, &o)| o as usize == f))
    .then_some(face_origin);
    let copied_from = std::mem::take(&mut repairs.copied_from);
    let repaired_vertices = soup.positions.len();
    let input_vertex = match soup.drop_unused_vertices_kept() {
        Some(kept) => {
            // The kept vertices keep their order: the sorted sides are renumbered, not
            // sorted again.
            edges = edges
                .map(|e| e.renumbered(|v| kept.binary_search(&v).map_or(u32::MAX, |i| i as u32)));
            notes.push(format!(
                "dropped {} vertices that no face uses",
                repaired_vertices - kept.len()
            ));
            let of = |v: u32| match (v as usize).checked_sub(input_vertices) {
                Some(i) => copied_from[i],
                None => v,
            };
            Some(kept.into_iter().map(of).collect())
        }
        None if copied_from.is_empty() => None,
        None => Some((0..input_vertices as u32).chain(copied_from).collect()),
    };
    // The quads as they are, or as the conversion made them.
    let mut converted: Result<QuadMesh, Quadified> = match soup.to_quad_mesh() {
        Ok(mesh) => Ok(mesh),
        Err(_) => {
            checkpoint(progress).map_err(cancelled)?;
            let edges = edges.unwrap_or_else(|| soup.sorted_edges());
            let q = quadify_reporting(
                &soup,
                &edges,
                &progress.part(Stage::Preparing, REPAIRS_END, 1.0),
            )
            .map_err(cancelled)?;
            notes.push(format!("converted to quads: {}", q.conversion.summary()));
            Err(q)
        }
    };
    if scale != 1.0 {
        let back = 1.0 / scale;
        soup.positions.iter_mut().for_each(|p| *p *= back);
        let positions = match &mut converted {
            Ok(mesh) => &mut mesh.positions,
            // Not shared yet: no copy.
            Err(q) => &mut Arc::make_mut(&mut q.mesh).positions,
        };
        positions.iter_mut().for_each(|p| *p *= back);
    }
    // A converted mesh is held once, by the conversion's record and the result alike.
    let (mesh, quadified) = match converted {
        Ok(mesh) => (Arc::new(mesh), None),
        Err(q) => (q.mesh.clone(), Some(q)),
    };
    progress.report(Stage::Preparing, 1.0);
    Ok(Prepared {
        soup,
        mesh,
        quadified,
        notes,
        repairs,
        input_face,
        input_vertex,
    })
}

/// Every face: distinct corners and a non-zero area. `origin`: the input face of each of
/// the soup's faces (duplicates are dropped even in strict mode), for the messages.
fn check_faces(soup: &PolygonSoup, origin: &[u32], path: &Path) -> Result<(), MeshError> {
    let base = soup.first_number as usize;
    let number = |f: usize| origin.get(f).map_or(f, |&o| o as usize) + base;
    for f in 0..soup.num_faces() {
        let c = soup.face(f);
        for i in 0..c.len() {
            if c[i + 1..].contains(&c[i]) {
                return Err(bad(
                    path,
                    format!(
                        "face {}: vertex {} appears twice, expected {} distinct corners",
                        number(f),
                        c[i] as usize + base,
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
                format!(
                    "face {}: zero area, expected a non-degenerate polygon",
                    number(f)
                ),
            ));
        }
    }
    Ok(())
}

/// Every edge used by at most two faces (`origin` as for [`check_faces`]).
fn check_edges(
    edges: &SortedEdges,
    origin: &[u32],
    base: u32,
    path: &Path,
) -> Result<(), MeshError> {
    for run in edges.runs() {
        if run.len() > 2 {
            let faces: Vec<u32> = run
                .iter()
                .map(|e| origin.get(e.face as usize).map_or(e.face, |&o| o) + base)
                .collect();
            return Err(bad(
                path,
                format!(
                    "edge ({}, {}) is used by {} faces ({faces:?}), expected at most 2 (non-manifold edge)",
                    run[0].low + base,
                    run[0].high + base,
                    run.len()
                ),
            ));
        }
    }
    Ok(())
}
