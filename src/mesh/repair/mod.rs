//! Repair instead of refusal (issue 13): what `prepare` mends by default, each kind counted
//! with the first few elements as the file numbers them, and the places it touched, so the
//! viewer can show them. `--strict` mends nothing and refuses, naming the element.
//!
//! In order:
//! 1. **Welding on request** ([`Options::weld_tolerance`], also with `--strict`): a vertex
//!    within the tolerance (relative to the bounding-box diagonal) of an earlier one is
//!    merged into it — the seams of scans split for their UV maps. Readers of triangle soups
//!    (STL, glTF) weld exact duplicates themselves; OBJ, PLY and OFF keep their indexing.
//! 2. **Degenerate faces** (`faces.rs`): a corner repeated consecutively is merged; a
//!    *needle* (a sliver whose shortest edge is under 1 % of its longest) has its short
//!    edges collapsed, their ends merged at their mean — the surface stays closed and no
//!    point moves by more than half a short edge; a *cap* (a sliver with three comparable
//!    edges: a corner on the opposite edge) is dropped: collapsing it would move a vertex by
//!    a sizeable part of the face, while dropping it removes no area and leaves a slit of
//!    boundary. Faces left with fewer than 3 distinct corners, a corner repeated apart or
//!    zero area are dropped.
//! 3. **Duplicate faces** (same corners in any order) are dropped, also with `--strict`.
//! 4. **Non-manifold edges and vertices** (`manifold.rs`): of the faces on an edge used by
//!    three or more, the two that form the most consistent sheet are kept joined and the
//!    others detached (their copy of the edge becomes boundary); then every vertex whose
//!    faces form several fans is split into one vertex per fan.
//! 5. **Small components** are kept and listed.

mod faces;
pub mod inject;
mod manifold;

use glam::DVec3;
use rayon::prelude::*;

use super::PolygonSoup;
use crate::progress::{checkpoint, uncancelled, Cancelled, Progress, Silent, Stage};

pub use faces::{NEEDLE, SLIVER};

/// How `prepare` treats what the method cannot take as it is.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Options {
    /// Refuse instead of repairing (duplicates are still dropped, and welding on request
    /// still done).
    pub strict: bool,
    /// Weld vertices closer than this fraction of the bounding-box diagonal.
    pub weld_tolerance: Option<f64>,
}

/// How many elements of one kind were repaired, and the first few (input numbering).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Kind<T = usize> {
    /// How many.
    pub count: usize,
    /// The first few, in the file's numbering.
    pub first: Vec<T>,
}

impl<T> Default for Kind<T> {
    fn default() -> Self {
        Kind {
            count: 0,
            first: Vec::new(),
        }
    }
}

/// The first elements listed per kind.
const LISTED: usize = 5;

impl<T> Kind<T> {
    fn add(&mut self, element: T) {
        self.count += 1;
        if self.first.len() < LISTED {
            self.first.push(element);
        }
    }
}

/// A connected component much smaller than the mesh, kept.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, serde::Serialize)]
pub struct SmallComponent {
    /// Its lowest input face.
    pub first_face: usize,
    /// Its number of faces.
    pub faces: usize,
}

/// A component with fewer than this fraction of the faces is listed as small.
pub const SMALL_COMPONENT: f64 = 0.01;

/// What [`repair`] did (the `repairs` object of `compute --json` and `info --json`).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Repairs {
    /// Vertices welded into an earlier vertex within the tolerance (input vertex numbers
    /// of those merged away).
    pub welded_vertices: Kind,
    /// The weld distance, absolute (null when no welding was asked for).
    pub weld_distance: Option<f64>,
    /// Faces with a corner repeated consecutively, merged (input face numbers).
    pub merged_corners: Kind,
    /// Needles whose short edges were collapsed (input face numbers).
    pub collapsed_needles: Kind,
    /// Faces that vanished with the collapses (left with fewer than 3 distinct corners).
    pub collapse_removed_faces: usize,
    /// The largest distance a collapse moved a vertex, relative to the bounding-box
    /// diagonal.
    pub collapse_max_move: f64,
    /// Faces dropped as degenerate: caps, zero area, fewer than 3 distinct corners or a
    /// corner repeated apart.
    pub dropped_degenerate_faces: Kind,
    /// Faces dropped because an earlier face has the same corners.
    pub dropped_duplicate_faces: Kind,
    /// Edges used by three or more faces (input vertex numbers of their ends).
    pub non_manifold_edges: Kind<[usize; 2]>,
    /// Faces detached from a non-manifold edge (input face numbers).
    pub detached_faces: Kind,
    /// Faces dropped where detaching could not separate them (their edge's ends shared
    /// one fan): the last resort.
    pub dropped_non_manifold_faces: Kind,
    /// Non-manifold vertices split into one vertex per fan (input vertex numbers); `count`
    /// is the number of vertices split, not of copies made.
    pub split_vertices: Kind,
    /// Vertices added by the splits.
    pub vertices_added: usize,
    /// Components with fewer than 1 % of the faces, kept.
    pub small_components: Kind<SmallComponent>,
    /// Per face of the repaired soup: whether a repair touched it or one of its corners.
    #[serde(skip)]
    pub touched: Vec<bool>,
    /// Per face of the repaired soup: the input face it is (0-based).
    #[serde(skip)]
    pub face_origin: Vec<u32>,
    /// Per vertex added by the splits (they follow the input's vertices): the input vertex
    /// it copies (0-based).
    #[serde(skip)]
    pub copied_from: Vec<u32>,
}

/// "1, 2, 3, …" for a kind's first elements.
fn list<T: std::fmt::Debug>(k: &Kind<T>) -> String {
    let more = if k.count > k.first.len() { ", …" } else { "" };
    let items: Vec<String> = k
        .first
        .iter()
        .map(|x| format!("{x:?}").replace('[', "(").replace(']', ")"))
        .collect();
    format!("{}{more}", items.join(", "))
}

impl Repairs {
    /// Shifts every listed element to the file's numbering (its first element `base`).
    fn number_from(&mut self, base: usize) {
        if base == 0 {
            return;
        }
        for k in [
            &mut self.welded_vertices,
            &mut self.merged_corners,
            &mut self.collapsed_needles,
            &mut self.dropped_degenerate_faces,
            &mut self.dropped_duplicate_faces,
            &mut self.detached_faces,
            &mut self.dropped_non_manifold_faces,
            &mut self.split_vertices,
        ] {
            k.first.iter_mut().for_each(|x| *x += base);
        }
        for e in &mut self.non_manifold_edges.first {
            e.iter_mut().for_each(|x| *x += base);
        }
        for c in &mut self.small_components.first {
            c.first_face += base;
        }
    }

    /// Whether anything was changed (small components are only listed).
    pub fn is_empty(&self) -> bool {
        self.welded_vertices.count == 0
            && self.merged_corners.count == 0
            && self.collapsed_needles.count == 0
            && self.dropped_degenerate_faces.count == 0
            && self.dropped_duplicate_faces.count == 0
            && self.non_manifold_edges.count == 0
            && self.split_vertices.count == 0
    }

    /// Each kind as (what, how many, the first elements): a table's rows.
    pub fn kinds(&self) -> Vec<(&'static str, usize, String)> {
        vec![
            (
                "vertices welded within the tolerance",
                self.welded_vertices.count,
                list(&self.welded_vertices),
            ),
            (
                "faces with repeated corners merged",
                self.merged_corners.count,
                list(&self.merged_corners),
            ),
            (
                "needles collapsed",
                self.collapsed_needles.count,
                list(&self.collapsed_needles),
            ),
            (
                "degenerate faces dropped",
                self.dropped_degenerate_faces.count,
                list(&self.dropped_degenerate_faces),
            ),
            (
                "duplicate faces dropped",
                self.dropped_duplicate_faces.count,
                list(&self.dropped_duplicate_faces),
            ),
            (
                "non-manifold edges (vertex pairs)",
                self.non_manifold_edges.count,
                list(&self.non_manifold_edges),
            ),
            (
                "faces detached from them",
                self.detached_faces.count,
                list(&self.detached_faces),
            ),
            (
                "faces dropped that could not be detached",
                self.dropped_non_manifold_faces.count,
                list(&self.dropped_non_manifold_faces),
            ),
            (
                "non-manifold vertices split",
                self.split_vertices.count,
                list(&self.split_vertices),
            ),
        ]
    }

    /// How many faces a repair touched.
    pub fn touched_faces(&self) -> usize {
        self.touched.iter().filter(|t| **t).count()
    }

    /// "kept N small components (…): from input face F (K faces), …".
    pub fn small_components_note(&self) -> String {
        let items: Vec<String> = self
            .small_components
            .first
            .iter()
            .map(|c| format!("from input face {} ({} faces)", c.first_face, c.faces))
            .collect();
        let more = if self.small_components.count > items.len() {
            ", …"
        } else {
            ""
        };
        format!(
            "kept {} small components (under 1 % of the faces): {}{more}",
            self.small_components.count,
            items.join(", ")
        )
    }

    /// One note per kind repaired.
    pub fn notes(&self) -> Vec<String> {
        let mut out = Vec::new();
        if self.welded_vertices.count > 0 {
            out.push(format!(
                "repaired: welded {} vertices within {:.3e} of an earlier vertex (input \
                 vertices {})",
                self.welded_vertices.count,
                self.weld_distance.unwrap_or(0.0),
                list(&self.welded_vertices)
            ));
        }
        if self.merged_corners.count > 0 {
            out.push(format!(
                "repaired: merged repeated corners in {} faces (input faces {})",
                self.merged_corners.count,
                list(&self.merged_corners)
            ));
        }
        if self.collapsed_needles.count > 0 {
            out.push(format!(
                "repaired: collapsed the short edges of {} needle faces (input faces {}); \
                 {} faces vanished with them, no vertex moved by more than {:.2e} of the \
                 bounding-box diagonal",
                self.collapsed_needles.count,
                list(&self.collapsed_needles),
                self.collapse_removed_faces,
                self.collapse_max_move
            ));
        }
        if self.dropped_degenerate_faces.count > 0 {
            out.push(format!(
                "repaired: dropped {} degenerate faces (caps, zero area or fewer than 3 \
                 distinct corners; input faces {}); their holes are boundary",
                self.dropped_degenerate_faces.count,
                list(&self.dropped_degenerate_faces)
            ));
        }
        if self.dropped_duplicate_faces.count > 0 {
            out.push(format!(
                "dropped {} duplicate faces (input faces {}, each repeating an earlier face)",
                self.dropped_duplicate_faces.count,
                list(&self.dropped_duplicate_faces)
            ));
        }
        if self.non_manifold_edges.count > 0 {
            out.push(format!(
                "repaired: {} non-manifold edges (input vertices {}): detached {} faces \
                 (input faces {}) from the sheet kept across each{}",
                self.non_manifold_edges.count,
                list(&self.non_manifold_edges),
                self.detached_faces.count,
                list(&self.detached_faces),
                if self.dropped_non_manifold_faces.count > 0 {
                    format!(
                        "; dropped {} faces that could not be detached (input faces {})",
                        self.dropped_non_manifold_faces.count,
                        list(&self.dropped_non_manifold_faces)
                    )
                } else {
                    String::new()
                }
            ));
        }
        if self.split_vertices.count > 0 {
            out.push(format!(
                "repaired: split {} non-manifold vertices into one per fan ({} vertices \
                 added; input vertices {})",
                self.split_vertices.count,
                self.vertices_added,
                list(&self.split_vertices)
            ));
        }
        if self.small_components.count > 0 {
            out.push(self.small_components_note());
        }
        out
    }
}

/// Whether polygon `p` has zero area by the threshold `prepare` refuses (the Newell normal
/// against the longest edge squared).
pub(crate) fn zero_area(p: &[DVec3]) -> bool {
    let (normal, longest, _) = faces::measure(p);
    !(normal > 1e-12 * longest)
}

/// The faces being repaired, with where each came from and what was touched.
struct Work<'a> {
    soup: &'a mut PolygonSoup,
    /// Input face of each current face.
    origin: Vec<u32>,
    /// Vertices a repair moved, merged, split or exposed.
    touched_vertices: Vec<u32>,
    /// Current faces a repair changed or detached.
    touched_faces: Vec<u32>,
}

impl Work<'_> {
    /// Keeps the faces `keep` says, in order, carrying their origins and touched marks.
    fn retain_faces(&mut self, keep: impl Fn(usize) -> bool) {
        let mut kept = PolygonSoup::new();
        let mut origin = Vec::with_capacity(self.origin.len());
        let mut renumber = vec![u32::MAX; self.soup.num_faces()];
        for (f, slot) in renumber.iter_mut().enumerate() {
            if keep(f) {
                *slot = origin.len() as u32;
                kept.push_face(self.soup.face(f));
                origin.push(self.origin[f]);
            }
        }
        self.touched_faces = self
            .touched_faces
            .iter()
            .filter_map(|&f| Some(renumber[f as usize]).filter(|&g| g != u32::MAX))
            .collect();
        kept.positions = std::mem::take(&mut self.soup.positions);
        kept.notes = std::mem::take(&mut self.soup.notes);
        *self.soup = kept;
        self.origin = origin;
    }
}

/// Repairs `soup` in place (see the module docs). Face and vertex numbers in the report are
/// the soup's before the repair; vertices stay numbered as they were (unused ones are left
/// for `prepare` to drop), copies made by splits come after them.
pub fn repair(soup: &mut PolygonSoup, options: &Options) -> Repairs {
    uncancelled(repair_reporting(soup, options, &Silent))
}

/// As [`repair`], asking `progress` between its passes whether to stop (the soup is then
/// left part-repaired) and reporting each pass done as a share of [`Stage::Preparing`].
pub fn repair_reporting(
    soup: &mut PolygonSoup,
    options: &Options,
    progress: &dyn Progress,
) -> Result<Repairs, Cancelled> {
    let done = |fraction| {
        progress.report(Stage::Preparing, fraction);
        checkpoint(progress)
    };
    done(0.0)?;
    let mut report = Repairs::default();
    let base = soup.first_number;
    let mut work = Work {
        origin: (0..soup.num_faces() as u32).collect(),
        soup,
        touched_vertices: Vec::new(),
        touched_faces: Vec::new(),
    };
    if let Some(tolerance) = options.weld_tolerance {
        faces::weld_within(&mut work, tolerance, &mut report);
        done(0.25)?;
    }
    if !options.strict {
        faces::mend_degenerate(&mut work, &mut report);
        done(0.5)?;
    }
    faces::drop_duplicates(&mut work, &mut report);
    done(0.75)?;
    if !options.strict {
        manifold::mend(
            &mut work,
            &mut report,
            &progress.part(Stage::Preparing, 0.75, 1.0),
        )?;
    }
    // The passes rebuild the soup; it keeps the file's numbering.
    work.soup.first_number = base;
    let n = work.soup.positions.len();
    let mut vertex_touched = vec![false; n];
    for &v in &work.touched_vertices {
        if let Some(t) = vertex_touched.get_mut(v as usize) {
            *t = true;
        }
    }
    let soup = &*work.soup;
    let mut touched: Vec<bool> = (0..soup.num_faces())
        .into_par_iter()
        .map(|f| {
            soup.face(f)
                .iter()
                .any(|&v| vertex_touched.get(v as usize) == Some(&true))
        })
        .collect();
    for &f in &work.touched_faces {
        touched[f as usize] = true;
    }
    report.touched = touched;
    report.face_origin = work.origin;
    report.number_from(base as usize);
    progress.report(Stage::Preparing, 1.0);
    Ok(report)
}
