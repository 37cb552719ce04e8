//! Repairs of single faces: welding near-duplicate vertices, merging repeated corners,
//! collapsing needles, dropping caps and other degenerate faces, and dropping duplicates.

use std::collections::HashMap;

use glam::DVec3;
use rayon::prelude::*;

use super::{Repairs, Work};
use crate::mesh::disjoint::DisjointSets;

/// A face is a sliver when twice its area is below this fraction of its longest edge
/// squared (its height relative to its longest edge, for a triangle).
pub const SLIVER: f64 = 1e-6;

/// A sliver whose shortest edge is below this fraction of its longest is a needle (its
/// short edges are collapsed); otherwise it is a cap (dropped).
pub const NEEDLE: f64 = 0.01;

/// |Newell normal| (twice the area of a planar polygon), the longest and the shortest edge
/// squared.
pub(super) fn measure(p: &[DVec3]) -> (f64, f64, f64) {
    let centre = p.iter().copied().sum::<DVec3>() / p.len() as f64;
    let mut normal = DVec3::ZERO;
    let (mut longest, mut shortest) = (0.0f64, f64::INFINITY);
    for i in 0..p.len() {
        let (a, b) = (p[i], p[(i + 1) % p.len()]);
        normal += (a - centre).cross(b - centre);
        let l = (b - a).length_squared();
        longest = longest.max(l);
        shortest = shortest.min(l);
    }
    (normal.length(), longest, shortest)
}

/// What a face with distinct corners is, for the repairs.
#[derive(Clone, Copy, PartialEq, Debug)]
enum Shape {
    Fine,
    Needle,
    Cap,
}

fn shape(p: &[DVec3]) -> Shape {
    let (normal, longest, shortest) = measure(p);
    if normal > SLIVER * longest {
        Shape::Fine
    } else if shortest <= NEEDLE * NEEDLE * longest {
        Shape::Needle
    } else {
        Shape::Cap
    }
}

fn corners_of(work: &Work, f: usize) -> Vec<DVec3> {
    work.soup
        .face(f)
        .iter()
        .map(|&v| work.soup.positions[v as usize])
        .collect()
}

/// Whether any corner of `c` appears twice.
fn has_repeat(c: &[u32]) -> bool {
    (0..c.len()).any(|i| c[i + 1..].contains(&c[i]))
}

/// `c` without consecutive repeats (cyclically).
fn merge_consecutive(c: &[u32], out: &mut Vec<u32>) {
    out.clear();
    for (i, &v) in c.iter().enumerate() {
        if v != c[(i + 1) % c.len()] {
            out.push(v);
        }
    }
    if out.is_empty() && !c.is_empty() {
        out.push(c[0]);
    }
}

/// The smallest weld tolerance used, relative to the bounding-box diagonal.
pub const MIN_WELD: f64 = 1e-12;

/// Welds every vertex within `tolerance` × the bounding-box diagonal of an earlier kept
/// vertex into it (the earlier vertex keeps its position). A grid of cells of that size
/// holds only kept vertices, so clusters do not chain and no cell grows large.
pub(super) fn weld_within(work: &mut Work, tolerance: f64, report: &mut Repairs) {
    let Some((lo, hi)) = work.soup.bounding_box() else {
        return;
    };
    if !(tolerance > 0.0) || !tolerance.is_finite() {
        return;
    }
    // Below 1e-12 of the diagonal the grid would need more cells than coordinates can
    // count (and all points would share the last one): such tolerances weld at 1e-12.
    let diagonal = lo.distance(hi);
    let distance = tolerance.max(MIN_WELD) * diagonal;
    report.weld_distance = Some(distance);
    if !(distance > 0.0) || !distance.is_finite() {
        return;
    }
    let cell = |p: DVec3| {
        let c = ((p - lo) / distance).floor();
        [c.x as i64, c.y as i64, c.z as i64]
    };
    let positions = &work.soup.positions;
    let mut grid: HashMap<[i64; 3], Vec<u32>> = HashMap::new();
    let mut target: Vec<u32> = (0..positions.len() as u32).collect();
    let d2 = distance * distance;
    for (v, &p) in positions.iter().enumerate() {
        let c = cell(p);
        let mut found: Option<u32> = None;
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    for &w in grid
                        .get(&[c[0] + dx, c[1] + dy, c[2] + dz])
                        .into_iter()
                        .flatten()
                    {
                        if positions[w as usize].distance_squared(p) <= d2
                            && found.is_none_or(|f| w < f)
                        {
                            found = Some(w);
                        }
                    }
                }
            }
        }
        match found {
            Some(w) => target[v] = w,
            None => grid.entry(c).or_default().push(v as u32),
        }
    }
    let used = {
        let mut u = vec![false; positions.len()];
        for &v in &work.soup.face_indices {
            u[v as usize] = true;
        }
        u
    };
    for (v, &t) in target.iter().enumerate() {
        if t != v as u32 && used[v] {
            report.welded_vertices.add(v);
            work.touched_vertices.push(t);
        }
    }
    for i in &mut work.soup.face_indices {
        *i = target[*i as usize];
    }
}

/// Merges repeated corners, collapses needles, drops caps and faces left degenerate (see
/// the module docs of [`super`]).
pub(super) fn mend_degenerate(work: &mut Work, report: &mut Repairs) {
    // Which faces need anything: a repeated corner, or a sliver.
    let flags: Vec<(bool, Shape)> = (0..work.soup.num_faces())
        .into_par_iter()
        .map_init(
            || (Vec::new(), Vec::new()),
            |(merged, p): &mut (Vec<u32>, Vec<DVec3>), f| {
                let c = work.soup.face(f);
                merge_consecutive(c, merged);
                let consecutive = merged.len() != c.len();
                let s = if merged.len() < 3 || has_repeat(merged) {
                    Shape::Cap
                } else {
                    p.clear();
                    p.extend(merged.iter().map(|&v| work.soup.positions[v as usize]));
                    shape(p)
                };
                (consecutive, s)
            },
        )
        .collect();
    if flags.iter().all(|&(c, s)| !c && s == Shape::Fine) {
        return;
    }
    // Collapse the short edges of needles: their ends merge at their mean.
    let n = work.soup.positions.len();
    let mut sets = DisjointSets::new(n);
    let mut collapsed_any = false;
    let mut moved = vec![false; n];
    for (f, &(_, s)) in flags.iter().enumerate() {
        if s != Shape::Needle {
            continue;
        }
        let c = work.soup.face(f);
        let p = corners_of(work, f);
        let (_, longest, _) = measure(&p);
        for i in 0..c.len() {
            let j = (i + 1) % c.len();
            if c[i] != c[j] && p[i].distance_squared(p[j]) <= NEEDLE * NEEDLE * longest {
                sets.union(c[i], c[j]);
                collapsed_any = true;
            }
        }
        report.collapsed_needles.add(work.origin[f] as usize);
    }
    if collapsed_any {
        let diagonal = work
            .soup
            .bounding_box()
            .map_or(1.0, |(lo, hi)| lo.distance(hi));
        let positions = &work.soup.positions;
        let mut clusters: HashMap<u32, (DVec3, u32)> = HashMap::new();
        let roots: Vec<u32> = (0..n as u32).map(|v| sets.find(v)).collect();
        for (v, &r) in roots.iter().enumerate() {
            if r != v as u32 {
                let e = clusters.entry(r).or_insert((positions[r as usize], 1));
                e.0 += positions[v];
                e.1 += 1;
            }
        }
        let mean = |r: u32| clusters.get(&r).map(|(s, k)| *s / *k as f64);
        for (v, &r) in roots.iter().enumerate() {
            moved[v] = clusters.contains_key(&r);
        }
        for (v, &r) in roots.iter().enumerate() {
            if let Some(m) = mean(r) {
                let moved = positions[v].distance(m) / diagonal;
                report.collapse_max_move = report.collapse_max_move.max(moved);
            }
        }
        let means: Vec<(u32, DVec3)> = clusters.keys().map(|&r| (r, mean(r).unwrap())).collect();
        for (r, m) in means {
            work.soup.positions[r as usize] = m;
            work.touched_vertices.push(r);
        }
        for i in &mut work.soup.face_indices {
            *i = sets.find(*i);
        }
    }
    // Rebuild: merge repeated corners, drop what is left degenerate.
    let mut kept = crate::mesh::PolygonSoup::new();
    let mut origin = Vec::with_capacity(work.origin.len());
    let mut corners = Vec::new();
    let mut touched_faces = Vec::new();
    for (f, &(consecutive, s)) in flags.iter().enumerate() {
        let input = work.origin[f] as usize;
        let face = work.soup.face(f);
        if !consecutive && s == Shape::Fine && !face.iter().any(|&v| moved[v as usize]) {
            // Untouched (the common case): kept as it is.
            kept.push_face(face);
            origin.push(work.origin[f]);
            continue;
        }
        if consecutive {
            report.merged_corners.add(input);
        }
        merge_consecutive(work.soup.face(f), &mut corners);
        let p: Vec<DVec3> = corners
            .iter()
            .map(|&v| work.soup.positions[v as usize])
            .collect();
        let degenerate = corners.len() < 3 || has_repeat(&corners) || super::zero_area(&p);
        if s == Shape::Cap {
            report.dropped_degenerate_faces.add(input);
            work.touched_vertices.extend_from_slice(&corners);
        } else if degenerate {
            // A needle, or a face a needle's collapse took an edge from.
            report.collapse_removed_faces += 1;
        } else {
            if consecutive || corners.len() != work.soup.face(f).len() {
                touched_faces.push(origin.len() as u32);
            }
            kept.push_face(&corners);
            origin.push(work.origin[f]);
        }
    }
    kept.positions = std::mem::take(&mut work.soup.positions);
    kept.notes = std::mem::take(&mut work.soup.notes);
    *work.soup = kept;
    work.origin = origin;
    work.touched_faces = touched_faces;
}

/// Drops faces with the same corners as an earlier face (in any rotation or direction).
pub(super) fn drop_duplicates(work: &mut Work, report: &mut Repairs) {
    let nf = work.soup.num_faces();
    // A coarse key (a mix of the arity, the smallest corner and the sum of the corners)
    // sorts candidates together; equal keys are then compared exactly.
    let key = |f: usize| {
        let c = work.soup.face(f);
        let min = c.iter().copied().min().unwrap_or(0) as u64;
        let sum: u64 = c.iter().map(|&v| v as u64).sum();
        let mix = (min << 32 | (c.len() as u64) << 24) ^ sum.wrapping_mul(0x9E37_79B9_7F4A_7C15);
        (mix, f as u32)
    };
    let mut keys: Vec<(u64, u32)> = (0..nf).into_par_iter().map(key).collect();
    keys.par_sort_unstable();
    let sorted = |f: u32| {
        let mut k = work.soup.face(f as usize).to_vec();
        k.sort_unstable();
        k
    };
    let mut duplicate = vec![false; nf];
    let mut any = false;
    for run in keys.chunk_by(|x, y| x.0 == y.0) {
        if run.len() > 1 {
            let faces: Vec<(Vec<u32>, u32)> = run.iter().map(|k| (sorted(k.1), k.1)).collect();
            for (a, (ka, fa)) in faces.iter().enumerate() {
                if faces[..a].iter().any(|(kb, fb)| kb == ka && fb < fa) {
                    duplicate[*fa as usize] = true;
                    any = true;
                }
            }
        }
    }
    if !any {
        return;
    }
    for (f, _) in duplicate.iter().enumerate().filter(|d| *d.1) {
        report.dropped_duplicate_faces.add(work.origin[f] as usize);
    }
    work.retain_faces(|f| !duplicate[f]);
}
