//! Any polygon mesh to a quad mesh: triangles paired back into the quads they were split
//! from (a maximum matching that prefers planar, near-rectangular pairs), and, when anything
//! other than quads remains, every face split into quads through its edge midpoints and its
//! centroid (an n-gon into n quads), which keeps the result conforming.
//!
//! Each output quad remembers which input faces it covers and by how much area
//! ([`Quadified::origin`]), so values computed on the quads can be carried back to the input
//! faces ([`Quadified::to_input_faces`]).

use std::collections::HashMap;

use glam::DVec3;

use super::fit::QuadricFit;
use super::{PolygonSoup, QuadMesh};

/// What [`quadify`] did, in numbers (the `conversion` object of `zweibein compute --json`).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Conversion {
    pub input_faces: usize,
    /// (arity, count) of the input faces, by arity.
    pub input_faces_by_arity: Vec<(usize, usize)>,
    pub output_faces: usize,
    /// Input quads kept as they were (before any split).
    pub kept_quads: usize,
    /// Pairs of triangles joined into one quad across their shared edge.
    pub paired: usize,
    /// Triangles that found no partner.
    pub unpaired_triangles: usize,
    /// Whether every face was split through edge midpoints and its centroid.
    pub split: bool,
    /// Faces that were split (all of them when `split`), each n-gon into n quads.
    pub split_faces: usize,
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
        if self.split {
            s += &format!(
                "; {} faces split through edge midpoints and centroids ({} irregular vertices introduced)",
                self.split_faces, self.irregular_introduced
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
    pub mesh: QuadMesh,
    /// For each output quad, the input faces it covers and the area it covers of each
    /// (the second entry has weight 0 when the quad lies in one input face).
    pub origin: Vec<[(u32, f64); 2]>,
    pub conversion: Conversion,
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
    let nf = soup.num_faces();
    let pairs = pair_triangles(soup);
    let mut conversion = Conversion {
        input_faces: nf,
        input_faces_by_arity: soup.faces_by_arity(),
        ..Default::default()
    };

    // The polygon mesh after pairing: (loop, owners of its edges, origin faces).
    let mut polys: Vec<Poly> = Vec::with_capacity(nf);
    let mut partner = vec![u32::MAX; nf];
    for &(a, b) in &pairs {
        partner[a as usize] = b;
        partner[b as usize] = a;
    }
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

    let all_quads = polys.iter().all(|p| p.corners.len() == 4);
    let (mesh, origin) = if all_quads {
        let origin = polys.iter().map(|p| whole_origin(soup, p)).collect();
        let faces = polys
            .iter()
            .map(|p| [p.corners[0], p.corners[1], p.corners[2], p.corners[3]])
            .collect();
        (
            QuadMesh {
                positions: soup.positions.clone(),
                faces,
            },
            origin,
        )
    } else {
        conversion.split = true;
        conversion.split_faces = polys.len();
        conversion.irregular_introduced = polys.iter().filter(|p| p.corners.len() != 4).count();
        let (mut mesh, origin, sources) = split(soup, &polys);
        conversion.new_points = Some(place_on_fit(soup, &mut mesh.positions, &sources));
        (mesh, origin)
    };
    conversion.output_faces = mesh.faces.len();
    conversion.irregular_vertices = irregular_vertices(&mesh);
    Quadified {
        mesh,
        origin,
        conversion,
    }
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
    (0..n)
        .filter(|&v| valence[v] > 0 && valence[v] != if boundary[v] { 2 } else { 4 })
        .count()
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
    let first = p.edge_owner[0];
    match p.edge_owner.iter().find(|&&o| o != first) {
        None => [(first, 1.0), (first, 0.0)],
        Some(&second) => {
            let a = |f: u32| {
                let pts: Vec<DVec3> = soup
                    .face(f as usize)
                    .iter()
                    .map(|&v| soup.positions[v as usize])
                    .collect();
                polygon_area(&pts)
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

/// Every face split into quads through its edge midpoints and its centroid.
/// The split mesh, the quads' origins, and for each new point (in order, from the soup's
/// vertex count on) the input vertices it was made from.
#[allow(clippy::type_complexity)]
fn split(soup: &PolygonSoup, polys: &[Poly]) -> (QuadMesh, Vec<[(u32, f64); 2]>, Vec<Vec<u32>>) {
    let mut positions = soup.positions.clone();
    let mut sources: Vec<Vec<u32>> = Vec::new();
    let mut midpoint: HashMap<(u32, u32), u32> = HashMap::new();
    let mut faces = Vec::new();
    let mut origin = Vec::new();
    for poly in polys {
        let n = poly.corners.len();
        let pts: Vec<DVec3> = poly
            .corners
            .iter()
            .map(|&v| soup.positions[v as usize])
            .collect();
        let centre = pts.iter().copied().sum::<DVec3>() / n as f64;
        let c = positions.len() as u32;
        positions.push(centre);
        sources.push(poly.corners.clone());
        let mids: Vec<u32> = (0..n)
            .map(|i| {
                let (a, b) = (poly.corners[i], poly.corners[(i + 1) % n]);
                let key = (a.min(b), a.max(b));
                *midpoint.entry(key).or_insert_with(|| {
                    positions.push((soup.positions[a as usize] + soup.positions[b as usize]) * 0.5);
                    sources.push(vec![a, b]);
                    (positions.len() - 1) as u32
                })
            })
            .collect();
        for i in 0..n {
            let prev = (i + n - 1) % n;
            faces.push([poly.corners[i], mids[i], c, mids[prev]]);
            let mi = positions[mids[i] as usize];
            let mp = positions[mids[prev] as usize];
            // The half towards edge i lies in that edge's face, the other half in the
            // previous edge's face.
            let w_next = area(pts[i], mi, centre);
            let w_prev = area(pts[i], centre, mp);
            let (on, op) = (poly.edge_owner[i], poly.edge_owner[prev]);
            origin.push(if on == op {
                [(on, w_next + w_prev), (on, 0.0)]
            } else {
                [(on, w_next), (op, w_prev)]
            });
        }
    }
    (QuadMesh { positions, faces }, origin, sources)
}

/// Largest angle between source normals at which a new point still goes onto the fit.
const FEATURE_ANGLE_COS: f64 = 0.866_025_403_784_438_6; // cos 30°

/// Moves each new point (index `soup.positions.len() + i`, made from `sources[i]`) onto the
/// mean of its sources' quadric fits, except at features; see [`NewPoints`].
fn place_on_fit(soup: &PolygonSoup, positions: &mut [DVec3], sources: &[Vec<u32>]) -> NewPoints {
    use rayon::prelude::*;
    let n = soup.positions.len();
    // Vertex → neighbours across edges, and area-weighted (Newell) normals.
    let mut pairs: Vec<(u32, u32)> = Vec::with_capacity(2 * soup.face_indices.len());
    let mut normals = vec![DVec3::ZERO; n];
    for f in 0..soup.num_faces() {
        let c = soup.face(f);
        let mut newell = DVec3::ZERO;
        for i in 0..c.len() {
            let (a, b) = (c[i], c[(i + 1) % c.len()]);
            pairs.push((a, b));
            pairs.push((b, a));
            newell += soup.positions[a as usize].cross(soup.positions[b as usize]);
        }
        for &v in c {
            normals[v as usize] += newell;
        }
    }
    pairs.par_sort_unstable();
    pairs.dedup();
    let mut start = vec![0usize; n + 1];
    for &(a, _) in &pairs {
        start[a as usize + 1] += 1;
    }
    for v in 0..n {
        start[v + 1] += start[v];
    }
    let neighbours = |v: u32| {
        pairs[start[v as usize]..start[v as usize + 1]]
            .iter()
            .map(|p| p.1)
    };
    let used: Vec<bool> = {
        let mut u = vec![false; n];
        for s in sources {
            for &v in s {
                u[v as usize] = true;
            }
        }
        u
    };
    let fits: Vec<Option<QuadricFit>> = (0..n as u32)
        .into_par_iter()
        .map_init(
            || Vec::with_capacity(64),
            |ring: &mut Vec<u32>, v| {
                if !used[v as usize] {
                    return None;
                }
                // The 2-ring, without v; rings are short, so a linear membership test beats
                // sorting.
                ring.clear();
                ring.extend(neighbours(v));
                let first = ring.len();
                for i in 0..first {
                    for w in neighbours(ring[i]) {
                        if w != v && !ring.contains(&w) {
                            ring.push(w);
                        }
                    }
                }
                QuadricFit::new(
                    soup.positions[v as usize],
                    normals[v as usize].normalize_or(DVec3::NAN),
                    ring.iter().map(|&w| soup.positions[w as usize]),
                )
            },
        )
        .collect();
    let moved: Vec<Option<(DVec3, f64)>> = sources
        .par_iter()
        .enumerate()
        .map(|(i, src)| {
            let flat = positions[n + i];
            let unit: Vec<DVec3> = src
                .iter()
                .map(|&v| normals[v as usize].normalize_or(DVec3::NAN))
                .collect();
            let smooth = unit
                .iter()
                .all(|a| a.is_finite() && unit.iter().all(|b| a.dot(*b) >= FEATURE_ANGLE_COS));
            if !smooth {
                return None;
            }
            let mut sum = DVec3::ZERO;
            for &v in src {
                sum += fits[v as usize]?.lift(flat);
            }
            let p = sum / src.len() as f64;
            let size = (0..src.len())
                .map(|k| {
                    let (a, b) = (src[k], src[(k + 1) % src.len()]);
                    soup.positions[a as usize].distance(soup.positions[b as usize])
                })
                .fold(0.0f64, f64::max);
            p.is_finite().then(|| (p, flat.distance(p) / size))
        })
        .collect();
    let mut report = NewPoints {
        placement: "quadric-fit",
        ..Default::default()
    };
    for (i, m) in moved.into_iter().enumerate() {
        match m {
            Some((p, offset)) => {
                positions[n + i] = p;
                report.on_fit += 1;
                report.max_offset = report.max_offset.max(offset);
            }
            None => report.flat += 1,
        }
    }
    report
}

/// How badly two triangles make a quad: 0 for a planar rectangle; `None` when they make no
/// convex quad or fold by more than 60°.
fn pair_score(soup: &PolygonSoup, t1: u32, t2: u32) -> Option<f64> {
    let quad = join_corners(soup, t1, t2);
    if quad[1] == quad[3] {
        return None;
    }
    let p = quad.map(|v| soup.positions[v as usize]);
    let n1 = (p[1] - p[0]).cross(p[2] - p[1]).normalize_or_zero();
    let n2 = (p[3] - p[2]).cross(p[0] - p[3]).normalize_or_zero();
    let fold = n1.dot(n2);
    if !(fold > 0.5) {
        return None;
    }
    let normal = (n1 + n2).normalize_or_zero();
    let mut score = 2.0 * (1.0 - fold);
    for i in 0..4 {
        let e_in = (p[i] - p[(i + 3) % 4]).normalize_or_zero();
        let e_out = (p[(i + 1) % 4] - p[i]).normalize_or_zero();
        // A convex corner turns left about the normal.
        if !(e_in.cross(e_out).dot(normal) > 0.0) {
            return None;
        }
        let c = e_in.dot(e_out);
        score += c * c;
    }
    score.is_finite().then_some(score)
}

/// Pairs of triangles (lower face index first), a maximum matching of the candidate
/// pairs as far as the search budget allows, starting from the greedy matching by score.
fn pair_triangles(soup: &PolygonSoup) -> Vec<(u32, u32)> {
    let nf = soup.num_faces();
    // Edges of all faces, keyed by their vertices, sorted so that shared edges are adjacent.
    let mut edges: Vec<(u32, u32, u32)> = Vec::with_capacity(soup.face_indices.len());
    for f in 0..nf {
        let c = soup.face(f);
        for k in 0..c.len() {
            let (a, b) = (c[k], c[(k + 1) % c.len()]);
            edges.push((a.min(b), a.max(b), f as u32));
        }
    }
    {
        use rayon::slice::ParallelSliceMut;
        edges.par_sort_unstable();
    }
    // Candidate pairs: edges shared by exactly two triangles (non-manifold edges are not
    // split edges). Each vertex's edge count and whether it is on the boundary.
    let mut candidates: Vec<Candidate> = Vec::new();
    let mut valence: Vec<Option<i32>> = vec![Some(0); soup.positions.len()];
    let mut i = 0;
    while i < edges.len() {
        let mut j = i + 1;
        while j < edges.len() && edges[j].0 == edges[i].0 && edges[j].1 == edges[i].1 {
            j += 1;
        }
        let (va, vb) = (edges[i].0, edges[i].1);
        for v in [va, vb] {
            let n = &mut valence[v as usize];
            *n = if j - i == 2 { n.map(|n| n + 1) } else { None };
        }
        let (t1, t2) = (edges[i].2, edges[(i + 1).min(j - 1)].2);
        let triangles = soup.face(t1 as usize).len() == 3 && soup.face(t2 as usize).len() == 3;
        if j - i == 2 && t1 != t2 && triangles {
            candidates.push(Candidate {
                score: 0.0,
                a: t1,
                b: t2,
                edge: (va, vb),
            });
        }
        i = j;
    }
    {
        use rayon::prelude::*;
        candidates.par_iter_mut().for_each(|c| {
            c.score = pair_score(soup, c.a, c.b).unwrap_or(f64::NAN);
        });
        candidates.retain(|c| !c.score.is_nan());
        if candidates.is_empty() {
            return Vec::new();
        }
        candidates.par_sort_unstable_by(|x, y| {
            x.score
                .total_cmp(&y.score)
                .then((x.a, x.b).cmp(&(y.a, y.b)))
        });
    }

    let mut mate = vec![NONE; nf];
    for c in &candidates {
        if mate[c.a as usize] == NONE && mate[c.b as usize] == NONE {
            mate[c.a as usize] = c.b;
            mate[c.b as usize] = c.a;
        }
    }
    let unmatched = (0..nf).any(|f| soup.face(f).len() == 3 && mate[f] == NONE);
    if unmatched {
        let mut graph = Graph::new(nf, &candidates);
        graph.mate = mate;
        graph.augment_all(soup);
        mate = graph.mate;
    }

    // Valences of the quad mesh the matching makes, then local improvement.
    for c in &candidates {
        if mate[c.a as usize] == c.b {
            for v in [c.edge.0, c.edge.1] {
                if let Some(n) = &mut valence[v as usize] {
                    *n -= 1;
                }
            }
        }
    }
    let mut offsets = vec![0u32; nf + 1];
    for c in &candidates {
        offsets[c.a as usize + 1] += 1;
        offsets[c.b as usize + 1] += 1;
    }
    for f in 0..nf {
        offsets[f + 1] += offsets[f];
    }
    let mut fill = offsets.clone();
    let mut by_triangle = vec![0u32; 2 * candidates.len()];
    for (k, c) in candidates.iter().enumerate() {
        for t in [c.a, c.b] {
            by_triangle[fill[t as usize] as usize] = k as u32;
            fill[t as usize] += 1;
        }
    }
    let mut improver = Improver {
        candidates: &candidates,
        offsets,
        by_triangle,
        mate: &mut mate,
        valence,
        on_path: vec![false; nf],
        path: Vec::new(),
        steps: 0,
    };
    improver.run();

    (0..nf as u32)
        .filter(|&f| mate[f as usize] != NONE && f < mate[f as usize])
        .map(|f| (f, mate[f as usize]))
        .collect()
}

const NONE: u32 = u32::MAX;

/// The most matched pairs an improving cycle may pass through, and the most steps one
/// search for such a cycle may take.
const CYCLE_PAIRS: usize = 64;
const CYCLE_STEPS: usize = 512;
/// Weight of a vertex's valence error (valence − 4)² against the pairs' shape scores.
const VALENCE_WEIGHT: f64 = 10.0;

/// A candidate pair: its score, its triangles, and the endpoints of their shared edge.
#[derive(Clone, Copy)]
struct Candidate {
    score: f64,
    a: u32,
    b: u32,
    edge: (u32, u32),
}

/// Lowers the matching's cost — the shape scores of its pairs plus the valence errors of
/// the quad mesh it makes — by flipping alternating cycles (matched and unmatched candidate
/// pairs in turn), until none is left: a local step towards the best matching, which keeps
/// every matched triangle matched.
struct Improver<'a> {
    candidates: &'a [Candidate],
    /// For each triangle, the indices of its candidates.
    offsets: Vec<u32>,
    by_triangle: Vec<u32>,
    mate: &'a mut [u32],
    /// Quad-mesh valence of each vertex (its edges minus its shared edges of matched pairs);
    /// `None` on the boundary, where no valence is preferred.
    valence: Vec<Option<i32>>,
    on_path: Vec<bool>,
    path: Vec<u32>,
    steps: usize,
}

impl Improver<'_> {
    fn valence_cost(v: Option<i32>) -> f64 {
        v.map_or(0.0, |n| VALENCE_WEIGHT * ((n - 4) * (n - 4)) as f64)
    }

    /// Adds `delta` to the valence of the shared edge's endpoints; returns the cost change.
    fn shift(&mut self, edge: (u32, u32), delta: i32) -> f64 {
        let mut change = 0.0;
        for v in [edge.0, edge.1] {
            let before = self.valence[v as usize];
            let after = before.map(|n| n + delta);
            change += Self::valence_cost(after) - Self::valence_cost(before);
            self.valence[v as usize] = after;
        }
        change
    }

    fn candidate(&self, a: u32, b: u32) -> Option<Candidate> {
        let r = self.offsets[a as usize] as usize..self.offsets[a as usize + 1] as usize;
        self.by_triangle[r]
            .iter()
            .map(|&c| self.candidates[c as usize])
            .find(|c| c.a == b || c.b == b)
    }

    fn run(&mut self) {
        let n = self.mate.len();
        for _pass in 0..50 {
            let mut changed = false;
            for start in 0..n as u32 {
                if self.mate[start as usize] == NONE {
                    continue;
                }
                self.steps = 0;
                if self.search(start, start, 0.0) {
                    // path = [t0, m0, t1, m1, …]: re-pair each m_i with t_{i+1}. The
                    // valences were updated on the way.
                    let k = self.path.len();
                    for i in (1..k).step_by(2) {
                        let (a, b) = (self.path[i], self.path[(i + 1) % k]);
                        self.mate[a as usize] = b;
                        self.mate[b as usize] = a;
                    }
                    for &t in &self.path {
                        self.on_path[t as usize] = false;
                    }
                    self.path.clear();
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
    }

    /// Depth-first search for an improving alternating cycle through `start`; `gain` is the
    /// cost removed so far. On success `path` holds the cycle and the valences are those
    /// after the flip.
    fn search(&mut self, start: u32, at: u32, gain: f64) -> bool {
        let m = self.mate[at as usize];
        self.steps += 1;
        if m == NONE || self.on_path[at as usize] || self.on_path[m as usize] {
            return false;
        }
        if self.steps > CYCLE_STEPS {
            return false;
        }
        let Some(matched) = self.candidate(at, m) else {
            return false;
        };
        self.path.extend([at, m]);
        self.on_path[at as usize] = true;
        self.on_path[m as usize] = true;
        let gain = gain + matched.score - self.shift(matched.edge, 1);
        let r = self.offsets[m as usize] as usize..self.offsets[m as usize + 1] as usize;
        for idx in r {
            let c = self.candidates[self.by_triangle[idx] as usize];
            let next = if c.a == m { c.b } else { c.a };
            if next == at {
                continue;
            }
            let g = gain - c.score - self.shift(c.edge, -1);
            // Every improving cycle has a starting point from which all partial gains are
            // positive (the Lin–Kernighan gain criterion), so paths that lose are cut.
            let found = if next == start {
                g > 1e-12 && self.path.len() > 2
            } else {
                g > 0.0 && self.path.len() < 2 * CYCLE_PAIRS && self.search(start, next, g)
            };
            if found {
                return true;
            }
            self.shift(c.edge, 1);
        }
        self.shift(matched.edge, -1);
        self.path.truncate(self.path.len() - 2);
        self.on_path[at as usize] = false;
        self.on_path[m as usize] = false;
        false
    }
}

/// The candidate-pair graph and Edmonds' blossom search for augmenting paths.
struct Graph {
    offsets: Vec<u32>,
    adjacent: Vec<u32>,
    mate: Vec<u32>,
    parent: Vec<u32>,
    base: Vec<u32>,
    in_tree: Vec<bool>,
    in_blossom: Vec<bool>,
    mark: Vec<u32>,
    stamp: u32,
    touched: Vec<u32>,
}

/// Nodes one augmenting-path search may visit, and all searches together per triangle:
/// enough to repair a greedy matching locally, bounded on meshes that have no perfect one.
const SEARCH_NODES: usize = 1_000;
const NODES_PER_TRIANGLE: usize = 200;

impl Graph {
    fn new(n: usize, pairs: &[Candidate]) -> Graph {
        let mut degree = vec![0u32; n + 1];
        for &Candidate { a, b, .. } in pairs {
            degree[a as usize + 1] += 1;
            degree[b as usize + 1] += 1;
        }
        for i in 0..n {
            degree[i + 1] += degree[i];
        }
        let offsets = degree;
        let mut fill = offsets.clone();
        let mut adjacent = vec![0u32; pairs.len() * 2];
        // Best-scored neighbours first: pairs are sorted by score.
        for &Candidate { a, b, .. } in pairs {
            adjacent[fill[a as usize] as usize] = b;
            fill[a as usize] += 1;
            adjacent[fill[b as usize] as usize] = a;
            fill[b as usize] += 1;
        }
        Graph {
            offsets,
            adjacent,
            mate: vec![NONE; n],
            parent: vec![NONE; n],
            base: (0..n as u32).collect(),
            in_tree: vec![false; n],
            in_blossom: vec![false; n],
            mark: vec![0; n],
            stamp: 0,
            touched: Vec::new(),
        }
    }

    fn neighbours(&self, v: u32) -> &[u32] {
        &self.adjacent[self.offsets[v as usize] as usize..self.offsets[v as usize + 1] as usize]
    }

    fn augment_all(&mut self, soup: &PolygonSoup) {
        let n = self.mate.len();
        let triangles = (0..n).filter(|&f| soup.face(f).len() == 3).count();
        let mut budget = triangles.saturating_mul(NODES_PER_TRIANGLE);
        for root in 0..n as u32 {
            if self.mate[root as usize] != NONE || self.neighbours(root).is_empty() || budget == 0 {
                continue;
            }
            let limit = SEARCH_NODES.min(budget);
            let found = self.search(root, limit);
            budget = budget.saturating_sub(self.touched.len());
            // Flip the path's edges (before the tree is cleared).
            if let Some(mut v) = found {
                while v != NONE {
                    let pv = self.parent[v as usize];
                    let next = self.mate[pv as usize];
                    self.mate[v as usize] = pv;
                    self.mate[pv as usize] = v;
                    v = next;
                }
            }
            self.reset();
        }
    }

    fn touch(&mut self, v: u32) {
        if !self.in_tree[v as usize] && self.parent[v as usize] == NONE {
            self.touched.push(v);
        }
    }

    fn reset(&mut self) {
        for &v in &self.touched {
            let v = v as usize;
            self.parent[v] = NONE;
            self.base[v] = v as u32;
            self.in_tree[v] = false;
        }
        self.touched.clear();
    }

    fn lca(&mut self, mut a: u32, mut b: u32) -> u32 {
        self.stamp += 1;
        loop {
            a = self.base[a as usize];
            self.mark[a as usize] = self.stamp;
            if self.mate[a as usize] == NONE {
                break;
            }
            a = self.parent[self.mate[a as usize] as usize];
        }
        loop {
            b = self.base[b as usize];
            if self.mark[b as usize] == self.stamp {
                return b;
            }
            b = self.parent[self.mate[b as usize] as usize];
        }
    }

    fn mark_path(&mut self, mut v: u32, b: u32, mut child: u32) {
        while self.base[v as usize] != b {
            let m = self.mate[v as usize];
            self.in_blossom[self.base[v as usize] as usize] = true;
            self.in_blossom[self.base[m as usize] as usize] = true;
            self.parent[v as usize] = child;
            child = m;
            v = self.parent[m as usize];
        }
    }

    /// Breadth-first search for an augmenting path from the unmatched `root`; returns the
    /// free vertex it ends at.
    fn search(&mut self, root: u32, limit: usize) -> Option<u32> {
        let mut queue = std::collections::VecDeque::new();
        self.touch(root);
        self.in_tree[root as usize] = true;
        queue.push_back(root);
        while let Some(v) = queue.pop_front() {
            if self.touched.len() > limit {
                return None;
            }
            let range = self.offsets[v as usize] as usize..self.offsets[v as usize + 1] as usize;
            for idx in range {
                let to = self.adjacent[idx];
                if self.base[v as usize] == self.base[to as usize] || self.mate[v as usize] == to {
                    continue;
                }
                let to_mate = self.mate[to as usize];
                if to == root || (to_mate != NONE && self.parent[to_mate as usize] != NONE) {
                    let current = self.lca(v, to);
                    for &t in &self.touched {
                        self.in_blossom[t as usize] = false;
                    }
                    self.mark_path(v, current, to);
                    self.mark_path(to, current, v);
                    for i in 0..self.touched.len() {
                        let t = self.touched[i] as usize;
                        if self.in_blossom[self.base[t] as usize] {
                            self.base[t] = current;
                            if !self.in_tree[t] {
                                self.in_tree[t] = true;
                                queue.push_back(t as u32);
                            }
                        }
                    }
                } else if self.parent[to as usize] == NONE {
                    self.touch(to);
                    self.parent[to as usize] = v;
                    if to_mate == NONE {
                        return Some(to);
                    }
                    self.touch(to_mate);
                    self.in_tree[to_mate as usize] = true;
                    queue.push_back(to_mate);
                }
            }
        }
        None
    }
}
