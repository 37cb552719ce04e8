//! Non-manifold edges and vertices: detach what does not belong to the sheet kept across an
//! edge, split vertices into one per fan, and list the small components.

use std::collections::HashMap;

use glam::DVec3;
use rayon::prelude::*;

use super::{Repairs, SmallComponent, Work, SMALL_COMPONENT};
use crate::mesh::disjoint::DisjointSets;
use crate::mesh::PolygonSoup;
use crate::progress::{checkpoint, Cancelled, Progress, Stage, Ticks};

/// For every vertex, its corners' two edges as (other end, corner), sorted: a counting
/// sort by vertex, then a small sort per vertex (linear in the corners, unlike one sort of
/// them all).
struct Around {
    offsets: Vec<usize>,
    entries: Vec<(u32, u32)>,
}

impl Around {
    fn new(soup: &PolygonSoup) -> Around {
        let n = soup.positions.len();
        let mut offsets = vec![0usize; n + 1];
        for &v in &soup.face_indices {
            offsets[v as usize + 1] += 2;
        }
        for v in 0..n {
            offsets[v + 1] += offsets[v];
        }
        let mut fill = offsets.clone();
        let mut entries = vec![(0u32, 0u32); offsets[n]];
        for f in 0..soup.num_faces() {
            let start = soup.face_offsets[f] as usize;
            let c = soup.face(f);
            for i in 0..c.len() {
                let corner = (start + i) as u32;
                let (prev, next) = (c[(i + c.len() - 1) % c.len()], c[(i + 1) % c.len()]);
                let at = &mut fill[c[i] as usize];
                entries[*at] = (next, corner);
                entries[*at + 1] = (prev, corner);
                *at += 2;
            }
        }
        let mut rest: &mut [(u32, u32)] = &mut entries;
        let mut buckets = Vec::with_capacity(n);
        for v in 0..n {
            let (bucket, tail) = rest.split_at_mut(offsets[v + 1] - offsets[v]);
            if bucket.len() > 2 {
                buckets.push(bucket);
            }
            rest = tail;
        }
        buckets.into_par_iter().for_each(|b| b.sort_unstable());
        Around { offsets, entries }
    }

    fn vertices(&self) -> usize {
        self.offsets.len() - 1
    }

    fn of(&self, v: usize) -> &[(u32, u32)] {
        &self.entries[self.offsets[v]..self.offsets[v + 1]]
    }

    /// The runs of vertex `v`'s entries with the same other end: the faces on one edge.
    fn runs(&self, v: usize) -> impl Iterator<Item = &[(u32, u32)]> {
        self.of(v).chunk_by(|a, b| a.0 == b.0)
    }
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

/// A non-manifold edge (low end, high end), all the faces on it, and the pair kept.
struct Decision {
    /// Each face on the edge with its corners at the two ends (corner indices, which a
    /// split does not change).
    faces: Vec<(u32, [u32; 2])>,
    pair: (u32, u32),
}

/// The corner of face `f` next to `corner` (in either direction) whose vertex is `b`.
fn corner_towards(soup: &PolygonSoup, f: usize, corner: u32, b: u32) -> u32 {
    let start = soup.face_offsets[f];
    let c = soup.face(f);
    let i = (corner - start) as usize;
    let (next, prev) = ((i + 1) % c.len(), (i + c.len() - 1) % c.len());
    start + if c[next] == b { next } else { prev } as u32
}

/// Detaches faces from non-manifold edges, splits non-manifold vertices, lists small
/// components.
///
/// A cancel is seen between the steps of each pass and within a chunk of vertices of its
/// serial loops; the soup is then left part-mended.
pub(super) fn mend(
    work: &mut Work,
    report: &mut Repairs,
    progress: &dyn Progress,
) -> Result<(), Cancelled> {
    let mut first = true;
    loop {
        // The first pass reports its progress; the rare later ones (each after dropping a
        // face) stay at its end.
        let from = if first { 0.0 } else { 1.0 };
        let decisions = split(
            work,
            report,
            first,
            &progress.part(Stage::Preparing, from, 1.0),
        )?;
        first = false;
        // A face that still shares the edge with the kept pair after the split (its corners
        // at both ends have the same vertices as the pair's) was tied to the sheet around
        // both ends: detaching cannot separate it, so it is dropped, and the split runs
        // again (each round drops a face; no split adds an edge's face).
        let v = &work.soup.face_indices;
        let mut drop = vec![false; work.soup.num_faces()];
        let mut any = false;
        for d in &decisions {
            let ends = |f: u32| {
                let c = d.faces.iter().find(|x| x.0 == f).map_or([0, 0], |x| x.1);
                [v[c[0] as usize], v[c[1] as usize]]
            };
            let sheet = ends(d.pair.0);
            for &(f, c) in &d.faces {
                if f != d.pair.0 && f != d.pair.1 && [v[c[0] as usize], v[c[1] as usize]] == sheet {
                    drop[f as usize] = true;
                    any = true;
                }
            }
        }
        if !any {
            return Ok(());
        }
        for (f, _) in drop.iter().enumerate().filter(|d| *d.1) {
            report
                .dropped_non_manifold_faces
                .add(work.origin[f] as usize);
            work.touched_vertices.extend_from_slice(work.soup.face(f));
        }
        work.retain_faces(|f| !drop[f]);
    }
}

/// Buffers [`fans_at`] reuses from vertex to vertex.
#[derive(Default)]
struct Scratch {
    corners: Vec<u32>,
    parent: Vec<u32>,
}

fn root(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        let up = parent[parent[x as usize] as usize];
        parent[x as usize] = up;
        x = up;
    }
    x
}

/// Vertex `v`'s fans: its corners, each with the index of its fan (0 for the fan of the
/// lowest corner), when there are several; `None` when there is one. Corners are in one
/// fan when their faces share an edge at `v` (on a non-manifold edge, only the kept pair's
/// do).
fn fans_at(
    entries: &[(u32, u32)],
    v: u32,
    corner_face: &[u32],
    kept: &HashMap<(u32, u32), (u32, u32)>,
    scratch: &mut Scratch,
) -> Option<Vec<(u32, usize)>> {
    // Local disjoint sets over the distinct corners at v (each corner has two entries).
    let corners = &mut scratch.corners;
    corners.clear();
    corners.extend(entries.iter().map(|e| e.1));
    corners.sort_unstable();
    corners.dedup();
    if corners.len() < 2 {
        return None;
    }
    let parent = &mut scratch.parent;
    parent.clear();
    parent.extend(0..corners.len() as u32);
    let index = |c: u32| corners.binary_search(&c).unwrap_or(0) as u32;
    let join = |parent: &mut Vec<u32>, x: u32, y: u32| {
        let (a, b) = (root(parent, index(x)), root(parent, index(y)));
        parent[a.max(b) as usize] = a.min(b);
    };
    for run in entries.chunk_by(|a, b| a.0 == b.0) {
        if run.len() > 2 {
            let b = run[0].0;
            let (p, q) = kept[&(v.min(b), v.max(b))];
            let mut on_pair = run
                .iter()
                .filter(|r| corner_face[r.1 as usize] == p || corner_face[r.1 as usize] == q);
            if let (Some(x), Some(y)) = (on_pair.next(), on_pair.next()) {
                join(parent, x.1, y.1);
            }
        } else if let [x, y] = run {
            join(parent, x.1, y.1);
        }
    }
    if (0..corners.len() as u32).all(|i| root(parent, i) == 0) {
        return None;
    }
    // Fans numbered by their lowest corner (a root is the lowest index of its set).
    let roots: Vec<u32> = (0..corners.len() as u32).map(|i| root(parent, i)).collect();
    let mut order = roots.clone();
    order.sort_unstable();
    order.dedup();
    Some(
        corners
            .iter()
            .zip(&roots)
            .map(|(&c, r)| (c, order.binary_search(r).unwrap_or(0)))
            .collect(),
    )
}

/// One pass: decides the pair kept on each non-manifold edge (when `first`, reporting it),
/// gives every fan after a vertex's first a new vertex, and lists the small components.
/// Returns the decisions.
fn split(
    work: &mut Work,
    report: &mut Repairs,
    first: bool,
    progress: &dyn Progress,
) -> Result<Vec<Decision>, Cancelled> {
    let soup = &*work.soup;
    let around = Around::new(soup);
    checkpoint(progress)?;
    let corner_face = corner_faces(soup);
    // Non-manifold edges, found in parallel, decided in order.
    #[allow(clippy::type_complexity)]
    let found: Vec<(u32, u32, Vec<(u32, [u32; 2])>)> = (0..around.vertices())
        .into_par_iter()
        .flat_map_iter(|a| {
            around
                .runs(a)
                .filter(move |run| run.len() > 2 && (a as u32) < run[0].0)
                .map(|run| {
                    let faces = run
                        .iter()
                        .map(|r| {
                            let f = corner_face[r.1 as usize];
                            let at_b = corner_towards(soup, f as usize, r.1, run[0].0);
                            (f, [r.1, at_b])
                        })
                        .collect();
                    (a as u32, run[0].0, faces)
                })
                .collect::<Vec<_>>()
        })
        .collect();
    let mut kept: HashMap<(u32, u32), (u32, u32)> = HashMap::new();
    let mut decisions = Vec::with_capacity(found.len());
    for (a, b, on_edge) in found {
        let faces: Vec<u32> = on_edge.iter().map(|x| x.0).collect();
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
        decisions.push(Decision {
            faces: on_edge,
            pair,
        });
    }
    checkpoint(progress)?;
    // Components: faces joined across every edge (on a non-manifold one, the kept pair).
    let mut components = DisjointSets::new(soup.num_faces());
    let joining = progress.part(Stage::Preparing, 0.25, 0.75);
    let mut ticks = Ticks::new(around.vertices(), Stage::Preparing, &joining);
    for a in 0..around.vertices() {
        ticks.at(a)?;
        for run in around.runs(a) {
            let b = run[0].0;
            if (a as u32) > b {
                continue;
            }
            match run {
                [x, y] => {
                    components.union(corner_face[x.1 as usize], corner_face[y.1 as usize]);
                }
                r if r.len() > 2 => {
                    let (p, q) = kept[&(a as u32, b)];
                    components.union(p, q);
                }
                _ => {}
            }
        }
    }
    // Fans, per vertex in parallel; every fan after a vertex's first gets a new vertex.
    let split_at: Vec<(u32, Vec<(u32, usize)>)> = (0..around.vertices())
        .into_par_iter()
        .map_init(Scratch::default, |scratch, v| {
            let entries = around.of(v);
            if entries.len() <= 2 {
                return None;
            }
            fans_at(entries, v as u32, &corner_face, &kept, scratch).map(|f| (v as u32, f))
        })
        .flatten()
        .collect();
    checkpoint(progress)?;
    for (v, fans) in split_at {
        let first_copy = work.soup.positions.len() as u32;
        // A copy of a copy (a later pass) copies the same input vertex.
        let input_vertices = first_copy as usize - report.copied_from.len();
        let source = match (v as usize).checked_sub(input_vertices) {
            Some(i) => report.copied_from[i],
            None => v,
        };
        report.split_vertices.add(source as usize);
        work.touched_vertices.push(v);
        let count = fans.iter().map(|f| f.1).max().unwrap_or(0);
        for _ in 0..count {
            work.soup.positions.push(work.soup.positions[v as usize]);
            report.copied_from.push(source);
            report.vertices_added += 1;
        }
        work.touched_vertices
            .extend(first_copy..first_copy + count as u32);
        for (corner, fan) in fans {
            if fan > 0 {
                work.soup.face_indices[corner as usize] = first_copy + fan as u32 - 1;
            }
        }
    }
    // Small components.
    let nf = work.soup.num_faces();
    report.small_components = Default::default();
    let mut size = vec![0usize; nf];
    let counting = progress.part(Stage::Preparing, 0.75, 1.0);
    let mut ticks = Ticks::new(nf, Stage::Preparing, &counting);
    for f in 0..nf as u32 {
        ticks.at(f as usize)?;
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
    Ok(decisions)
}
