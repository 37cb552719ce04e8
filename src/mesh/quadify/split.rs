//! The conforming split: faces through their edge midpoints and centroids, with the new
//! points placed on quadric fits of the input.

use glam::DVec3;

use super::order::mostly_near;
use super::{area, NewPoints, Poly};
use crate::geometry::SortedEdges;
use crate::mesh::fit::QuadricFit;
use crate::mesh::{PolygonSoup, QuadMesh};
use crate::progress::{checkpoint, par_fill, par_map, Cancelled, Progress, Stage, Ticks};

/// Which edges of the paired mesh are split, by poly edge (`offsets[p] + k`): every edge of
/// a face that is not a quad, then closed under two rules — an edge split on one side is
/// split on the other, and a quad with one edge split has its opposite edge split. The
/// split edges run in strips of quads from one non-quad face to another (or to the
/// boundary): the least a conforming split through edge midpoints must touch. With the
/// offsets and, for each poly edge, the number of its edge (the poly edges between the
/// same two vertices share one).
fn split_edges(polys: &[Poly]) -> SplitEdges {
    use rayon::prelude::*;
    let mut offsets = Vec::with_capacity(polys.len() + 1);
    offsets.push(0usize);
    for p in polys {
        offsets.push(offsets.last().unwrap() + p.corners.len());
    }
    let total = *offsets.last().unwrap();
    // Twins: poly edges sorted by their vertices.
    let mut keys: Vec<(u64, u32)> = Vec::with_capacity(total);
    for (p, poly) in polys.iter().enumerate() {
        let n = poly.corners.len();
        for k in 0..n {
            let (a, b) = (poly.corners[k], poly.corners[(k + 1) % n]);
            keys.push((
                ((a.min(b) as u64) << 32) | a.max(b) as u64,
                (offsets[p] + k) as u32,
            ));
        }
    }
    keys.par_sort_unstable();
    let mut twin = vec![u32::MAX; total];
    let mut edge = vec![0u32; total];
    let mut edges = 0u32;
    for run in keys.chunk_by(|x, y| x.0 == y.0) {
        if let [x, y] = run {
            twin[x.1 as usize] = y.1;
            twin[y.1 as usize] = x.1;
        }
        for x in run {
            edge[x.1 as usize] = edges;
        }
        edges += 1;
    }
    let mut owner = vec![0u32; total];
    for p in 0..polys.len() {
        owner[offsets[p]..offsets[p + 1]].fill(p as u32);
    }
    let mut split = vec![false; total];
    let mut stack: Vec<u32> = Vec::new();
    for (p, poly) in polys.iter().enumerate() {
        if poly.corners.len() != 4 {
            split[offsets[p]..offsets[p + 1]].fill(true);
            stack.extend(offsets[p] as u32..offsets[p + 1] as u32);
        }
    }
    while let Some(e) = stack.pop() {
        let p = owner[e as usize] as usize;
        let mut next = [twin[e as usize], u32::MAX];
        if polys[p].corners.len() == 4 {
            let k = e as usize - offsets[p];
            next[1] = (offsets[p] + (k + 2) % 4) as u32;
        }
        for n in next {
            if n != u32::MAX && !split[n as usize] {
                split[n as usize] = true;
                stack.push(n);
            }
        }
    }
    SplitEdges {
        offsets,
        split,
        edge,
        edges: edges as usize,
    }
}

/// [`split_edges`]'s answer.
struct SplitEdges {
    /// Where each poly's edges start (one entry more than polys).
    offsets: Vec<usize>,
    /// Whether each poly edge is split.
    split: Vec<bool>,
    /// Each poly edge's edge number, and how many edges there are.
    edge: Vec<u32>,
    edges: usize,
}

/// The split mesh and what it is made of.
pub(super) struct Split {
    pub mesh: QuadMesh,
    /// For each output quad, the input faces it covers and by how much area.
    pub origin: Vec<[(u32, f64); 2]>,
    /// For each new point (in order, from the soup's vertex count on), the input vertices
    /// it was made from.
    pub sources: Vec<Vec<u32>>,
    /// For each output quad, whether it comes from a face that was not a quad.
    pub from_non_quad: Vec<bool>,
    /// Per poly, whether it was left whole.
    pub whole_polys: Vec<bool>,
    /// Polys split through their centroid (non-quads, and quads where two strips cross),
    /// quads split in two, quads split in four.
    pub through_centre: usize,
    pub in_two: usize,
    pub in_four: usize,
}

/// Area of the part of `poly` (a convex polygon) on the side of the line `a`–`b` (in the
/// polygon's plane) where `side` lies.
fn area_beside(poly: &[DVec3], a: DVec3, b: DVec3, side: DVec3) -> f64 {
    let centre = poly.iter().copied().sum::<DVec3>() / poly.len() as f64;
    let normal: DVec3 = (0..poly.len())
        .map(|i| (poly[i] - centre).cross(poly[(i + 1) % poly.len()] - centre))
        .sum();
    let sign = (b - a).cross(side - a).dot(normal).signum();
    let d = |p: DVec3| sign * (b - a).cross(p - a).dot(normal);
    let mut kept: Vec<DVec3> = Vec::with_capacity(poly.len() + 2);
    for i in 0..poly.len() {
        let (p, q) = (poly[i], poly[(i + 1) % poly.len()]);
        let (dp, dq) = (d(p), d(q));
        if dp >= 0.0 {
            kept.push(p);
        }
        if (dp >= 0.0) != (dq >= 0.0) {
            kept.push(p + (q - p) * (dp / (dp - dq)));
        }
    }
    if kept.len() < 3 {
        return 0.0;
    }
    super::polygon_area(&kept)
}

/// Faces that are not quads split into quads through their edge midpoints and centroid, the
/// quads on the strips between them ([`split_edges`]) split in two (or in four where two
/// strips cross), every other quad left whole. A cancel is seen within a chunk of polys.
pub(super) fn split(
    soup: &PolygonSoup,
    polys: &[Poly],
    progress: &dyn Progress,
) -> Result<Split, Cancelled> {
    let SplitEdges {
        offsets,
        split,
        edge,
        edges,
    } = split_edges(polys);
    checkpoint(progress)?;
    let mut out = Split {
        mesh: QuadMesh {
            positions: soup.positions.clone(),
            faces: Vec::new(),
        },
        origin: Vec::new(),
        sources: Vec::new(),
        from_non_quad: Vec::new(),
        whole_polys: vec![false; polys.len()],
        through_centre: 0,
        in_two: 0,
        in_four: 0,
    };
    // Each edge's midpoint (a new point), made when a poly first asks for it.
    let mut midpoint = vec![u32::MAX; edges];
    let mut corner_points = Vec::new();
    // The polys' loop after the edges' sort (about as long).
    let polys_part = progress.part(Stage::Preparing, 0.4, 1.0);
    let mut ticks = Ticks::new(polys.len(), Stage::Preparing, &polys_part);
    for (p, poly) in polys.iter().enumerate() {
        ticks.at(p)?;
        let n = poly.corners.len();
        let cut = &split[offsets[p]..offsets[p + 1]];
        corner_points.clear();
        corner_points.extend(poly.corners.iter().map(|&v| soup.positions[v as usize]));
        let pts = &corner_points[..];
        if n == 4 && !cut.iter().any(|c| *c) {
            out.mesh.faces.push([
                poly.corners[0],
                poly.corners[1],
                poly.corners[2],
                poly.corners[3],
            ]);
            out.origin.push(super::whole_origin(soup, poly));
            out.from_non_quad.push(false);
            out.whole_polys[p] = true;
            continue;
        }
        let positions = &mut out.mesh.positions;
        let sources = &mut out.sources;
        let mut mid = |i: usize| {
            let (a, b) = (poly.corners[i], poly.corners[(i + 1) % n]);
            let m = &mut midpoint[edge[offsets[p] + i] as usize];
            if *m == u32::MAX {
                positions.push((soup.positions[a as usize] + soup.positions[b as usize]) * 0.5);
                sources.push(vec![a, b]);
                *m = (positions.len() - 1) as u32;
            }
            *m
        };
        if n == 4 && !(cut[0] && cut[1]) {
            // In two, across the pair of opposite edges that is cut.
            let k = if cut[0] { 0 } else { 1 };
            let (m0, m2) = (mid(k), mid(k + 2));
            let c = |i: usize| poly.corners[(k + i) % 4];
            let halves = [[c(0), m0, m2, c(3)], [m0, c(1), c(2), m2]];
            for q in halves {
                let corners: Vec<DVec3> = q.iter().map(|&v| positions[v as usize]).collect();
                let whole = super::polygon_area(&corners);
                let (t1, t2) = (poly.edge_owner[0], poly.edge_owner[2]);
                out.origin.push(if t1 == t2 {
                    [(t1, whole), (t1, 0.0)]
                } else {
                    // A joined pair: t1 is the triangle (0, 1, 2), t2 is (2, 3, 0).
                    let w1 = area_beside(&corners, pts[0], pts[2], pts[1]);
                    [(t1, w1), (t2, (whole - w1).max(0.0))]
                });
                out.mesh.faces.push(q);
                out.from_non_quad.push(false);
            }
            out.in_two += 1;
            continue;
        }
        let mids: Vec<u32> = (0..n).map(&mut mid).collect();
        let centre = pts.iter().copied().sum::<DVec3>() / n as f64;
        let c = positions.len() as u32;
        positions.push(centre);
        sources.push(poly.corners.clone());
        for i in 0..n {
            let prev = (i + n - 1) % n;
            out.mesh
                .faces
                .push([poly.corners[i], mids[i], c, mids[prev]]);
            let mi = out.mesh.positions[mids[i] as usize];
            let mp = out.mesh.positions[mids[prev] as usize];
            // The half towards edge i lies in that edge's face, the other half in the
            // previous edge's face.
            let w_next = area(pts[i], mi, centre);
            let w_prev = area(pts[i], centre, mp);
            let (on, op) = (poly.edge_owner[i], poly.edge_owner[prev]);
            out.origin.push(if on == op {
                [(on, w_next + w_prev), (on, 0.0)]
            } else {
                [(on, w_next), (op, w_prev)]
            });
            out.from_non_quad.push(n != 4);
        }
        out.through_centre += 1;
        if n == 4 {
            out.in_four += 1;
        }
    }
    Ok(out)
}

/// Vertices this close in number are near each other on the surface, as in a file that
/// numbers vertices near their neighbours.
const NEAR_VERTICES: u32 = 64;

/// Largest angle between source normals at which a new point still goes onto the fit.
const FEATURE_ANGLE_COS: f64 = 0.866_025_403_784_438_6; // cos 30°

/// Moves each new point (index `soup.positions.len() + i`, made from `sources[i]`) onto the
/// mean of its sources' quadric fits, except at features; see [`NewPoints`]. `edges` are
/// `soup.sorted_edges()`. The fits report the first half of the progress, the new points
/// the second; a cancel is seen within a chunk of either (`positions` are then as they
/// were).
pub(super) fn place_on_fit(
    soup: &PolygonSoup,
    edges: &SortedEdges,
    positions: &mut [DVec3],
    sources: &[Vec<u32>],
    progress: &dyn Progress,
) -> Result<NewPoints, Cancelled> {
    let n = soup.positions.len();
    let used: Vec<bool> = {
        let mut u = vec![false; n];
        for s in sources {
            for &v in s {
                u[v as usize] = true;
            }
        }
        u
    };
    // Vertex → neighbours across edges, each list ascending: the edges in their sorted
    // order give each vertex its lower neighbours (as the higher end) before its higher
    // ones (as the lower end), each in ascending order.
    let mut start = vec![0usize; n + 1];
    for run in edges.runs() {
        let (a, b) = (run[0].low, run[0].high);
        start[a as usize + 1] += 1;
        if a != b {
            start[b as usize + 1] += 1;
        }
    }
    for v in 0..n {
        start[v + 1] += start[v];
    }
    let mut adjacent = vec![0u32; start[n]];
    {
        let mut fill = start.clone();
        for run in edges.runs() {
            let (a, b) = (run[0].low, run[0].high);
            adjacent[fill[a as usize]] = b;
            fill[a as usize] += 1;
            if a != b {
                adjacent[fill[b as usize]] = a;
                fill[b as usize] += 1;
            }
        }
    }
    let neighbours = |v: u32| {
        adjacent[start[v as usize]..start[v as usize + 1]]
            .iter()
            .copied()
    };
    // Area-weighted (Newell) normals of the vertices new points come from (the only ones
    // read), each a sum over its faces in face order.
    let mut normals = vec![DVec3::ZERO; n];
    for f in 0..soup.num_faces() {
        let c = soup.face(f);
        if !c.iter().any(|&v| used[v as usize]) {
            continue;
        }
        let mut newell = DVec3::ZERO;
        for i in 0..c.len() {
            let (a, b) = (c[i], c[(i + 1) % c.len()]);
            newell += soup.positions[a as usize].cross(soup.positions[b as usize]);
        }
        for &v in c {
            normals[v as usize] += newell;
        }
    }
    // The fits, of the vertices new points come from only, in the order of their Morton
    // codes when the vertex numbers are not near their neighbours' (a file numbering them
    // at random): a ring's positions are then mostly read from cache. Which order the fits
    // are made in changes none of them.
    checkpoint(progress)?;
    let mut fitted: Vec<u32> = (0..n as u32).filter(|&v| used[v as usize]).collect();
    let pairs = (0..n as u32).flat_map(|v| neighbours(v).map(move |w| (v, w)));
    if !mostly_near(pairs, NEAR_VERTICES) {
        super::order::morton_sort(&mut fitted, |v| soup.positions[v as usize]);
    }
    checkpoint(progress)?;
    let mut slot = vec![u32::MAX; n];
    for (i, &v) in fitted.iter().enumerate() {
        slot[v as usize] = i as u32;
    }
    let fits: Vec<Option<QuadricFit>> = par_fill(
        fitted.len(),
        None,
        Stage::Preparing,
        &progress.part(Stage::Preparing, 0.0, 0.5),
        |start, chunk| {
            let mut ring: Vec<u32> = Vec::with_capacity(64);
            for (slot, &v) in chunk.iter_mut().zip(&fitted[start..]) {
                // The 2-ring, without v; rings are short, so a linear membership test
                // beats sorting.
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
                *slot = QuadricFit::new(
                    soup.positions[v as usize],
                    normals[v as usize].normalize_or(DVec3::NAN),
                    ring.iter().map(|&w| soup.positions[w as usize]),
                );
            }
        },
    )?;
    let fit = |v: u32| fits[slot[v as usize] as usize];
    let moved: Vec<Option<(DVec3, f64)>> = par_map(
        sources.len(),
        None,
        Stage::Preparing,
        &progress.part(Stage::Preparing, 0.5, 1.0),
        |i| {
            let src = &sources[i];
            let flat = positions[n + i];
            // The sources' unit normals, on the stack for an edge or a small face.
            let unit_of = |v: &u32| normals[*v as usize].normalize_or(DVec3::NAN);
            let mut few = [DVec3::ZERO; 8];
            let many: Vec<DVec3>;
            let unit: &[DVec3] = if src.len() <= few.len() {
                for (u, v) in few.iter_mut().zip(src) {
                    *u = unit_of(v);
                }
                &few[..src.len()]
            } else {
                many = src.iter().map(unit_of).collect();
                &many
            };
            let smooth = unit
                .iter()
                .all(|a| a.is_finite() && unit.iter().all(|b| a.dot(*b) >= FEATURE_ANGLE_COS));
            if !smooth {
                return None;
            }
            let mut sum = DVec3::ZERO;
            for &v in src {
                sum += fit(v)?.lift(flat);
            }
            let p = sum / src.len() as f64;
            let size = (0..src.len())
                .map(|k| {
                    let (a, b) = (src[k], src[(k + 1) % src.len()]);
                    soup.positions[a as usize].distance(soup.positions[b as usize])
                })
                .fold(0.0f64, f64::max);
            p.is_finite().then(|| (p, flat.distance(p) / size))
        },
    )?;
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
    Ok(report)
}
