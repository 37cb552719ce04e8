//! Any polygon mesh to a quad mesh: triangles paired back into the quads they were split
//! from (a maximum matching that prefers planar, near-rectangular pairs), and, when anything
//! other than quads remains, every face split into quads through its edge midpoints and its
//! centroid (an n-gon into n quads), which keeps the result conforming.
//!
//! Each output quad remembers which input faces it covers and by how much area
//! ([`Quadified::origin`]), so values computed on the quads can be carried back to the input
//! faces ([`Quadified::to_input_faces`]).

mod blossom;
mod greedy;
mod improve;
mod order;
mod pair;
pub use pair::candidate_pairs;
mod split;

use std::sync::Arc;

use glam::DVec3;

use super::{PolygonSoup, QuadMesh};
use crate::geometry::SortedEdges;
use crate::progress::{checkpoint, uncancelled, Cancelled, Progress, Silent, Stage};
use pair::pair_triangles;
use split::{place_on_fit, split};

/// What [`quadify`] did, in numbers (the `conversion` object of `zweibein compute --json`).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Conversion {
    /// Faces of the input.
    pub input_faces: usize,
    /// (arity, count) of the input faces, by arity.
    pub input_faces_by_arity: Vec<(usize, usize)>,
    /// Quads of the output.
    pub output_faces: usize,
    /// Input quads (not paired; before any split).
    pub kept_quads: usize,
    /// Input quads that are output quads unchanged (no split crossed them).
    pub unchanged_quads: usize,
    /// Pairs of triangles joined into one quad across their shared edge.
    pub paired: usize,
    /// Triangles that found no partner.
    pub unpaired_triangles: usize,
    /// Whether anything was split: faces that are not quads (unpaired triangles, n-gons),
    /// through their edge midpoints and centroid, and the strips of quads between them.
    pub split: bool,
    /// Faces of the paired mesh that were split: those through their centroid (an n-gon
    /// into n quads) and the `strip_quads`.
    pub split_faces: usize,
    /// Quads on the strips between non-quad faces, each split in two across the strip.
    pub strip_quads: usize,
    /// Quads where two strips cross, split in four through their centroid.
    pub crossed_quads: usize,
    /// Interior vertices of the result whose valence is not 4 and boundary vertices whose
    /// valence is not 2.
    pub irregular_vertices: usize,
    /// Irregular vertices that are new: centroids of split triangles and n-gons (n ≠ 4).
    pub irregular_introduced: usize,
    /// Where the split's new points (edge midpoints, centroids) were put; null when
    /// nothing was split.
    pub new_points: Option<NewPoints>,
}

/// How the split placed its new points: on a quadric fitted through the neighbouring
/// input vertices (the surface the input samples), not on the flat input faces.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct NewPoints {
    /// `"quadric-fit"`: each new point is the mean of its source vertices' fitted
    /// quadrics evaluated above its flat position (source vertices: an edge's two ends, a
    /// face's corners; each fit over the vertex's 2-ring, in the tangent plane of its
    /// area-weighted normal).
    pub placement: &'static str,
    /// New points moved onto the fit.
    pub on_fit: usize,
    /// New points left flat: at a feature (source normals more than 30° apart, e.g. a
    /// cube's edges and faces) or where no fit could be made.
    pub flat: usize,
    /// Largest move, relative to the length of the edge (or the face's longest edge) it
    /// came from.
    pub max_offset: f64,
}

impl Conversion {
    /// One line for a status bar or a note.
    pub fn summary(&self) -> String {
        let mut s = format!(
            "{} input faces → {} quads",
            self.input_faces, self.output_faces
        );
        if self.paired > 0 {
            s += &format!("; {} triangle pairs joined", self.paired);
        }
        if self.kept_quads > 0 {
            s += &format!(
                "; {} of {} input quads unchanged",
                self.unchanged_quads, self.kept_quads
            );
        }
        if self.split {
            s += &format!(
                "; {} faces that are not quads split through edge midpoints and centroids \
                 ({} irregular vertices introduced), {} quads on the strips between them \
                 split in two, {} where strips cross in four",
                self.split_faces - self.strip_quads - self.crossed_quads,
                self.irregular_introduced,
                self.strip_quads,
                self.crossed_quads
            );
        }
        if let Some(p) = &self.new_points {
            s += &format!(
                "; {} new points on a quadric fit of the input, {} left flat at features",
                p.on_fit, p.flat
            );
        }
        s
    }
}

/// A quad mesh made from a polygon soup, with where each quad came from.
#[derive(Clone, Debug)]
pub struct Quadified {
    /// The quads (shared: [`crate::mesh::prepare`]'s mesh is this one).
    pub mesh: Arc<QuadMesh>,
    /// For each output quad, the input faces it covers and the area it covers of each
    /// (the second entry has weight 0 when the quad lies in one input face).
    pub origin: Vec<[(u32, f64); 2]>,
    /// What was done, in numbers.
    pub conversion: Conversion,
    /// For each output quad, whether it comes from an input face that is not a quad and
    /// found no partner (an unpaired triangle, an n-gon): where the split started.
    pub from_non_quad: Vec<bool>,
}

impl Quadified {
    /// Values on the output quads carried back to the input faces: for each input face the
    /// area-weighted mean of the quads that cover it (NaN values are skipped; NaN where
    /// none is defined).
    pub fn to_input_faces(&self, values: &[f64]) -> Vec<f64> {
        let n = self.conversion.input_faces;
        let mut sum = vec![0.0; n];
        let mut weight = vec![0.0; n];
        for (o, parts) in self.origin.iter().enumerate() {
            let v = values.get(o).copied().unwrap_or(f64::NAN);
            if !v.is_finite() {
                continue;
            }
            for &(f, w) in parts {
                if w > 0.0 {
                    sum[f as usize] += w * v;
                    weight[f as usize] += w;
                }
            }
        }
        sum.iter()
            .zip(&weight)
            .map(|(&s, &w)| if w > 0.0 { s / w } else { f64::NAN })
            .collect()
    }
}

/// Converts a validated soup (indices in range, faces of at least three vertices) into a
/// quad mesh. Deterministic: the same soup gives the same quads in the same order.
pub fn quadify(soup: &PolygonSoup) -> Quadified {
    quadify_with(soup, &soup.sorted_edges())
}

/// As [`quadify`], with the soup's sides sorted by edge already at hand (`edges` must be
/// `soup.sorted_edges()`, as [`crate::mesh::prepare`] has it from its strict check).
pub fn quadify_with(soup: &PolygonSoup, edges: &SortedEdges) -> Quadified {
    uncancelled(quadify_reporting(soup, edges, &Silent))
}

/// Where the conversion's steps end, as fractions of its progress (about their shares of
/// its time on an irregular mesh of a million triangles).
const PAIRING_END: f64 = 0.75;
const SPLIT_END: f64 = 0.85;
/// The fits end here: the count of irregular vertices takes the rest.
const FITS_END: f64 = 0.97;

/// As [`quadify_with`], reporting its progress as [`Stage::Preparing`] and stopping,
/// within a chunk of faces, when `progress` is cancelled.
pub fn quadify_reporting(
    soup: &PolygonSoup,
    edges: &SortedEdges,
    progress: &dyn Progress,
) -> Result<Quadified, Cancelled> {
    let nf = soup.num_faces();
    let pairs = pair_triangles(
        soup,
        edges,
        &progress.part(Stage::Preparing, 0.0, PAIRING_END),
    )?;
    let mut conversion = Conversion {
        input_faces: nf,
        input_faces_by_arity: soup.faces_by_arity(),
        ..Default::default()
    };

    use rayon::prelude::*;
    let partner = {
        use std::sync::atomic::{AtomicU32, Ordering::Relaxed};
        let partner: Vec<AtomicU32> = (0..nf)
            .into_par_iter()
            .map(|_| AtomicU32::new(u32::MAX))
            .collect();
        pairs.par_iter().for_each(|&(a, b)| {
            partner[a as usize].store(b, Relaxed);
            partner[b as usize].store(a, Relaxed);
        });
        partner
            .into_par_iter()
            .map(AtomicU32::into_inner)
            .collect::<Vec<u32>>()
    };
    let mut from_non_quad = Vec::new();
    // Counted from the soup when every face pairs or is a quad.
    let mut irregular = None;
    let (mesh, origin) = if partner
        .par_iter()
        .enumerate()
        .all(|(f, &p)| p != u32::MAX || soup.face(f).len() == 4)
    {
        // Every face pairs or is a quad (a triangle mesh split from quads): the quads
        // straight away, in parallel and in the order the polygons below would give them,
        // without a polygon record (two small vectors) per quad: each from the face that
        // leads it (a quad, or the lower of a pair).
        let leads: Vec<u32> = (0..nf as u32)
            .into_par_iter()
            .filter(|&f| partner[f as usize] > f)
            .collect();
        let (faces, origin): (Vec<[u32; 4]>, Origins) = leads
            .par_iter()
            .map(|&f| match partner[f as usize] {
                u32::MAX => {
                    let c = soup.face(f as usize);
                    ([c[0], c[1], c[2], c[3]], whole_origin_of(soup, &[f; 4]))
                }
                p => (
                    join_corners(soup, f, p),
                    whole_origin_of(soup, &[f, f, p, p]),
                ),
            })
            .unzip();
        conversion.paired = pairs.len();
        conversion.kept_quads = faces.len() - pairs.len();
        irregular = Some(irregular_when_paired(soup, edges, &pairs));
        (
            QuadMesh {
                positions: soup.positions.clone(),
                faces,
            },
            origin,
        )
    } else {
        converted_polygons(
            soup,
            edges,
            &partner,
            &mut conversion,
            &mut from_non_quad,
            &progress.part(Stage::Preparing, PAIRING_END, FITS_END),
        )?
    };
    if !conversion.split {
        conversion.unchanged_quads = conversion.kept_quads;
        from_non_quad = vec![false; mesh.faces.len()];
    }
    debug_assert_eq!(from_non_quad.len(), mesh.faces.len());
    conversion.output_faces = mesh.faces.len();
    checkpoint(progress)?;
    conversion.irregular_vertices = match irregular {
        Some(count) => {
            debug_assert_eq!(count, irregular_vertices(&mesh));
            count
        }
        None => irregular_vertices(&mesh),
    };
    progress.report(Stage::Preparing, 1.0);
    Ok(Quadified {
        mesh: Arc::new(mesh),
        origin,
        conversion,
        from_non_quad,
    })
}

/// Where each quad came from ([`Quadified::origin`]).
type Origins = Vec<[(u32, f64); 2]>;

/// The quads of a conversion and where each came from.
type Converted = (QuadMesh, Origins);

/// [`quadify_with`]'s polygons after pairing (each with the owners of its edges) when some
/// are not quads (an unpaired triangle, an n-gon): split into quads ([`split`]).
fn converted_polygons(
    soup: &PolygonSoup,
    edges: &SortedEdges,
    partner: &[u32],
    conversion: &mut Conversion,
    from_non_quad: &mut Vec<bool>,
    progress: &dyn Progress,
) -> Result<Converted, Cancelled> {
    // This part's own progress: the split to `SPLIT`, the fits after.
    const SPLIT: f64 = (SPLIT_END - PAIRING_END) / (FITS_END - PAIRING_END);
    let mut polys: Vec<Poly> = Vec::with_capacity(partner.len());
    for (f, &p) in partner.iter().enumerate() {
        let corners = soup.face(f);
        if p != u32::MAX {
            if (p as usize) < f {
                continue; // emitted with its partner
            }
            polys.push(join(soup, f as u32, p));
            conversion.paired += 1;
        } else {
            if corners.len() == 3 {
                conversion.unpaired_triangles += 1;
            }
            if corners.len() == 4 {
                conversion.kept_quads += 1;
            }
            polys.push(Poly {
                corners: corners.to_vec(),
                edge_owner: vec![f as u32; corners.len()],
            });
        }
    }

    checkpoint(progress)?;
    conversion.split = true;
    conversion.irregular_introduced = polys.iter().filter(|p| p.corners.len() != 4).count();
    let mut cut = split(soup, &polys, &progress.part(Stage::Preparing, 0.0, SPLIT))?;
    conversion.split_faces = cut.through_centre + cut.in_two;
    conversion.strip_quads = cut.in_two;
    conversion.crossed_quads = cut.in_four;
    conversion.unchanged_quads = polys
        .iter()
        .zip(&cut.whole_polys)
        .filter(|(p, &w)| w && p.edge_owner.iter().all(|&o| o == p.edge_owner[0]))
        .count();
    conversion.new_points = Some(place_on_fit(
        soup,
        edges,
        &mut cut.mesh.positions,
        &cut.sources,
        &progress.part(Stage::Preparing, SPLIT, 1.0),
    )?);
    *from_non_quad = cut.from_non_quad;
    Ok((cut.mesh, cut.origin))
}

/// [`irregular_vertices`] of the quads that `pairs` of triangles and the other faces (all
/// quads) of `soup` make, from the soup's sorted sides (`edges`) without sorting the quads'
/// edges: a quad edge is a side of the soup's other than a pair's shared edge (whose run is
/// the pair's two sides), on as many faces; a vertex has the soup's corners less one for
/// each pair whose shared edge ends there.
fn irregular_when_paired(soup: &PolygonSoup, edges: &SortedEdges, pairs: &[(u32, u32)]) -> usize {
    let n = soup.positions.len();
    let mut boundary = vec![false; n];
    for run in edges.runs() {
        if run.len() == 1 {
            boundary[run[0].low as usize] = true;
            boundary[run[0].high as usize] = true;
        }
    }
    let mut valence = vec![0u32; n];
    for &v in &soup.face_indices {
        valence[v as usize] += 1;
    }
    for &(a, b) in pairs {
        let other = soup.face(b as usize);
        for &v in soup.face(a as usize) {
            if other.contains(&v) {
                valence[v as usize] -= 1;
            }
        }
    }
    count_irregular(&valence, &boundary)
}

/// Of the vertices with `valence` (their quads) and on the `boundary` or not, those used
/// whose valence is not 4 inside or 2 on the boundary.
fn count_irregular(valence: &[u32], boundary: &[bool]) -> usize {
    valence
        .iter()
        .zip(boundary)
        .filter(|&(&n, &b)| n > 0 && n != if b { 2 } else { 4 })
        .count()
}

/// Interior vertices of valence ≠ 4 and boundary vertices of valence ≠ 2.
fn irregular_vertices(mesh: &QuadMesh) -> usize {
    use rayon::prelude::*;
    let mut keys: Vec<u64> = mesh
        .faces
        .par_iter()
        .flat_map_iter(|q| {
            (0..4).map(move |k| {
                let (a, b) = (q[k], q[(k + 1) % 4]);
                (a.min(b) as u64) << 32 | a.max(b) as u64
            })
        })
        .collect();
    keys.par_sort_unstable();
    let n = mesh.positions.len();
    let mut boundary = vec![false; n];
    let mut i = 0;
    while i < keys.len() {
        let mut j = i + 1;
        while j < keys.len() && keys[j] == keys[i] {
            j += 1;
        }
        if j - i == 1 {
            boundary[(keys[i] >> 32) as usize] = true;
            boundary[(keys[i] & 0xFFFF_FFFF) as usize] = true;
        }
        i = j;
    }
    let mut valence = vec![0u32; n];
    for q in &mesh.faces {
        for &v in q {
            valence[v as usize] += 1;
        }
    }
    count_irregular(&valence, &boundary)
}

/// A face of the paired mesh: its corners and, for each edge `k` (corner k → k+1), the
/// input face that edge came from.
struct Poly {
    corners: Vec<u32>,
    edge_owner: Vec<u32>,
}

fn area(a: DVec3, b: DVec3, c: DVec3) -> f64 {
    0.5 * (b - a).cross(c - a).length()
}

fn polygon_area(p: &[DVec3]) -> f64 {
    let c = p.iter().copied().sum::<DVec3>() / p.len() as f64;
    (0..p.len())
        .map(|i| area(c, p[i], p[(i + 1) % p.len()]))
        .sum()
}

fn whole_origin(soup: &PolygonSoup, p: &Poly) -> [(u32, f64); 2] {
    whole_origin_of(soup, &p.edge_owner)
}

/// The input faces a quad whose edges are owned by `owners` covers whole, with their areas.
fn whole_origin_of(soup: &PolygonSoup, owners: &[u32]) -> [(u32, f64); 2] {
    let first = owners[0];
    match owners.iter().find(|&&o| o != first) {
        None => [(first, 1.0), (first, 0.0)],
        Some(&second) => {
            // The face's corners on the stack (a triangle or a quad here).
            let a = |f: u32| {
                let c = soup.face(f as usize);
                let mut few = [DVec3::ZERO; 4];
                if c.len() > few.len() {
                    let pts: Vec<DVec3> = c.iter().map(|&v| soup.positions[v as usize]).collect();
                    return polygon_area(&pts);
                }
                for (p, &v) in few.iter_mut().zip(c) {
                    *p = soup.positions[v as usize];
                }
                polygon_area(&few[..c.len()])
            };
            [(first, a(first)), (second, a(second))]
        }
    }
}

/// The quad of triangles `t1` and `t2` across their shared edge, in `t1`'s winding.
fn join(soup: &PolygonSoup, t1: u32, t2: u32) -> Poly {
    Poly {
        corners: join_corners(soup, t1, t2).to_vec(),
        edge_owner: vec![t1, t1, t2, t2],
    }
}

/// The corners of [`join`]'s quad: edges 0 and 1 come from `t1`, edges 2 and 3 from `t2`.
fn join_corners(soup: &PolygonSoup, t1: u32, t2: u32) -> [u32; 4] {
    let a = soup.face(t1 as usize);
    let b = soup.face(t2 as usize);
    // Rotate t1 so that its corners not in t2 come last: t1 = [p, q, r1].
    let k = (0..3).find(|&k| !b.contains(&a[(k + 2) % 3])).unwrap_or(0);
    let (p, q, r1) = (a[k], a[(k + 1) % 3], a[(k + 2) % 3]);
    let r2 = *b.iter().find(|&&v| v != p && v != q).unwrap_or(&r1);
    // t1 runs p → q → r1; the quad keeps q → r1 → p from t1 and p → r2 → q from t2.
    [q, r1, p, r2]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The irregular vertices counted from the soup when every face pairs or is a quad are
    /// those counted on the quads' sorted edges: on a closed cube-sphere (its eight corners
    /// of valence 3) and on half of it (three of the cube's faces: a boundary),
    /// two thirds of its quads split into triangles, the rest kept.
    #[test]
    fn irregular_vertices_from_the_soup_are_those_of_the_quads() {
        let sphere = crate::generate::cube_sphere(6).mesh;
        for keep in [sphere.faces.len(), sphere.faces.len() / 2] {
            let mut soup = PolygonSoup::new();
            soup.positions = sphere.positions.clone();
            for (f, q) in sphere.faces[..keep].iter().enumerate() {
                if f % 3 == 0 {
                    soup.push_face(q);
                } else {
                    soup.push_face(&[q[0], q[1], q[2]]);
                    soup.push_face(&[q[0], q[2], q[3]]);
                }
            }
            let q = quadify(&soup);
            assert!(!q.conversion.split, "every triangle paired");
            assert_eq!(q.conversion.irregular_vertices, irregular_vertices(&q.mesh));
            // Half: the corner the three faces share (valence 3) and their three outer
            // corners on the boundary (valence 1).
            let expected = if keep == sphere.faces.len() { 8 } else { 4 };
            assert_eq!(q.conversion.irregular_vertices, expected);
        }
    }
}
