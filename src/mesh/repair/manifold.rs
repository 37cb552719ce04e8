//! Non-manifold edges and vertices: detach what does not belong to the sheet kept across an
//! edge, split vertices into one per fan, and list the small components.

use std::collections::HashMap;

use glam::DVec3;
use rayon::prelude::*;

use super::{Repairs, SmallComponent, Work, SMALL_COMPONENT};
use crate::mesh::disjoint::DisjointSets;
use crate::mesh::PolygonSoup;

/// (vertex, other end, corner) for both edges of every corner, sorted.
fn incidences(soup: &PolygonSoup) -> Vec<(u32, u32, u32)> {
    let mut out: Vec<(u32, u32, u32)> = Vec::with_capacity(2 * soup.face_indices.len());
    for f in 0..soup.num_faces() {
        let start = soup.face_offsets[f] as usize;
        let c = soup.face(f);
        for i in 0..c.len() {
            let corner = (start + i) as u32;
            let (prev, next) = (c[(i + c.len() - 1) % c.len()], c[(i + 1) % c.len()]);
            out.push((c[i], next, corner));
            out.push((c[i], prev, corner));
        }
    }
    out.par_sort_unstable();
    out
}

/// Runs of `incidences` with the same (vertex, other end): the faces on one edge, seen from
/// one of its ends.
fn runs(inc: &[(u32, u32, u32)]) -> impl Iterator<Item = &[(u32, u32, u32)]> {
    inc.chunk_by(|a, b| a.0 == b.0 && a.1 == b.1)
}

/// Unit Newell normal of face `f`.
fn normal(soup: &PolygonSoup, f: usize) -> DVec3 {
    let c = soup.face(f);
    let mut n = DVec3::ZERO;
    for i in 0..c.len() {
        let (a, b) = (
            soup.positions[c[i] as usize],
            soup.positions[c[(i + 1) % c.len()] as usize],
        );
        n += a.cross(b);
    }
    n.normalize_or_zero()
}

/// Whether face `f` runs from `a` to `b` (rather than `b` to `a`).
fn runs_forward(soup: &PolygonSoup, f: usize, a: u32, b: u32) -> bool {
    let c = soup.face(f);
    (0..c.len()).any(|i| c[i] == a && c[(i + 1) % c.len()] == b)
}

/// Of the faces on edge (a, b), the two kept joined: those that run the edge in opposite
/// directions (a consistent orientation) before those that do not, then the flattest
/// continuation (normals, oriented alike, most nearly parallel), then the lowest numbers.
fn kept_pair(soup: &PolygonSoup, a: u32, b: u32, faces: &[u32]) -> (u32, u32) {
    let info: Vec<(u32, bool, DVec3)> = faces
        .iter()
        .map(|&f| {
            (
                f,
                runs_forward(soup, f as usize, a, b),
                normal(soup, f as usize),
            )
        })
        .collect();
    let mut best: Option<((bool, f64), (u32, u32))> = None;
    for i in 0..info.len() {
        for j in i + 1..info.len() {
            let (fi, di, ni) = info[i];
            let (fj, dj, nj) = info[j];
            let consistent = di != dj;
            let alignment = if consistent { ni.dot(nj) } else { -ni.dot(nj) };
            let score = (consistent, alignment);
            let better = match best {
                None => true,
                Some((s, _)) => (score.0 && !s.0) || (score.0 == s.0 && score.1 > s.1 + 1e-12),
            };
            if better {
                best = Some((score, (fi.min(fj), fi.max(fj))));
            }
        }
    }
    best.map_or((faces[0], faces[1]), |b| b.1)
}

/// Face of each corner.
fn corner_faces(soup: &PolygonSoup) -> Vec<u32> {
    let mut out = vec![0u32; soup.face_indices.len()];
    for f in 0..soup.num_faces() {
        let (s, e) = (
            soup.face_offsets[f] as usize,
            soup.face_offsets[f + 1] as usize,
        );
        out[s..e].fill(f as u32);
    }
    out
}

/// Detaches faces from non-manifold edges, splits non-manifold vertices, lists small
/// components.
pub(super) fn mend(work: &mut Work, report: &mut Repairs) {
    let kept = split(work, report, true);
    // Where a detached face still shares a fan with the kept sheet at both ends of the edge,
    // nothing separated it: drop it (then split again; no edge has three faces any more).
    let inc = incidences(work.soup);
    let corner_face = corner_faces(work.soup);
    let mut drop = vec![false; work.soup.num_faces()];
    let mut any = false;
    for run in runs(&inc) {
        if run.len() > 2 && run[0].0 < run[0].1 {
            let key = (run[0].0, run[0].1);
            let pair = kept.get(&key).copied();
            for &(_, _, corner) in run {
                let f = corner_face[corner as usize];
                if pair.is_none_or(|(p, q)| f != p && f != q) {
                    drop[f as usize] = true;
                    any = true;
                }
            }
        }
    }
    if any {
        for (f, _) in drop.iter().enumerate().filter(|d| *d.1) {
            report
                .dropped_non_manifold_faces
                .add(work.origin[f] as usize);
            work.touched_vertices.extend_from_slice(work.soup.face(f));
        }
        work.retain_faces(|f| !drop[f]);
        split(work, report, false);
    }
}

/// One pass: decides the pair kept on each non-manifold edge (when `first`, reporting it),
/// joins corners across the kept edges, gives every fan after a vertex's first a new vertex,
/// and lists the small components. Returns the kept pairs, by (low, high) end.
fn split(work: &mut Work, report: &mut Repairs, first: bool) -> HashMap<(u32, u32), (u32, u32)> {
    let soup = &*work.soup;
    let inc = incidences(soup);
    let corner_face = corner_faces(soup);
    let mut kept: HashMap<(u32, u32), (u32, u32)> = HashMap::new();
    for run in runs(&inc) {
        let (a, b) = (run[0].0, run[0].1);
        if run.len() > 2 && a < b {
            let faces: Vec<u32> = run.iter().map(|r| corner_face[r.2 as usize]).collect();
            let pair = kept_pair(soup, a, b, &faces);
            kept.insert((a, b), pair);
            if first {
                report.non_manifold_edges.add([a as usize, b as usize]);
                for &f in &faces {
                    if f != pair.0 && f != pair.1 {
                        report.detached_faces.add(work.origin[f as usize] as usize);
                        work.touched_faces.push(f);
                    }
                }
                work.touched_vertices.extend([a, b]);
            }
        }
    }
    // Corners around a vertex are in one fan when their faces share an edge at it.
    let n_corners = soup.face_indices.len();
    let mut fans = DisjointSets::new(n_corners);
    let mut components = DisjointSets::new(soup.num_faces());
    for run in runs(&inc) {
        let joined: Vec<u32> = if run.len() > 2 {
            let (a, b) = (run[0].0, run[0].1);
            let (p, q) = kept[&(a.min(b), a.max(b))];
            run.iter()
                .map(|r| r.2)
                .filter(|&c| corner_face[c as usize] == p || corner_face[c as usize] == q)
                .collect()
        } else {
            run.iter().map(|r| r.2).collect()
        };
        for w in joined.windows(2) {
            fans.union(w[0], w[1]);
            components.union(corner_face[w[0] as usize], corner_face[w[1] as usize]);
        }
    }
    // Per vertex, its fans (roots); every fan after the first gets a new vertex.
    let mut by_vertex: Vec<(u32, u32, u32)> = (0..n_corners as u32)
        .map(|corner| {
            (
                soup.face_indices[corner as usize],
                fans.find(corner),
                corner,
            )
        })
        .collect();
    by_vertex.par_sort_unstable();
    let mut renumber: Vec<(usize, u32)> = Vec::new();
    for group in by_vertex.chunk_by(|a, b| a.0 == b.0) {
        let v = group[0].0;
        let mut copy = v;
        let mut fan = 0;
        for k in 0..group.len() {
            if k > 0 && group[k].1 != group[k - 1].1 {
                fan += 1;
                copy = work.soup.positions.len() as u32;
                work.soup.positions.push(work.soup.positions[v as usize]);
                report.vertices_added += 1;
                work.touched_vertices.extend([v, copy]);
                if fan == 1 {
                    report.split_vertices.add(v as usize);
                }
            }
            if fan > 0 {
                renumber.push((group[k].2 as usize, copy));
            }
        }
    }
    for (corner, copy) in renumber {
        work.soup.face_indices[corner] = copy;
    }
    // Small components.
    let nf = work.soup.num_faces();
    report.small_components = Default::default();
    let mut size = vec![0usize; nf];
    for f in 0..nf as u32 {
        size[components.find(f) as usize] += 1;
    }
    let roots: Vec<usize> = (0..nf).filter(|&f| size[f] > 0).collect();
    if roots.len() > 1 {
        let mut small: Vec<SmallComponent> = roots
            .iter()
            .filter(|&&r| (size[r] as f64) < SMALL_COMPONENT * nf as f64)
            .map(|&r| SmallComponent {
                first_face: work.origin[r] as usize,
                faces: size[r],
            })
            .collect();
        small.sort_unstable();
        for c in small {
            report.small_components.add(c);
        }
    }
    kept
}
