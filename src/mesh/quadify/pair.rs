//! Triangles paired back into quads: a maximum matching of the candidate pairs that prefers
//! planar, near-rectangular quads and valence 4.

use glam::DVec3;

use super::blossom::Graph;
use super::greedy::greedy;
use super::improve::{Improver, PATCH_BITS};
use super::join_corners;
use super::order::{mostly_near, Order};
use crate::geometry::SortedEdges;
use crate::mesh::PolygonSoup;
use crate::progress::{checkpoint, uncancelled, Cancelled, Chunks, Progress, Silent, Stage, CHUNK};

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
    // Each side's direction, once: side i runs from corner i to corner i + 1.
    let side: [DVec3; 4] = std::array::from_fn(|i| (p[(i + 1) % 4] - p[i]).normalize_or_zero());
    for i in 0..4 {
        let (e_in, e_out) = (side[(i + 3) % 4], side[i]);
        // A convex corner turns left about the normal.
        if !(e_in.cross(e_out).dot(normal) > 0.0) {
            return None;
        }
        let c = e_in.dot(e_out);
        score += c * c;
    }
    score.is_finite().then_some(score)
}

/// The pairs of triangles that may become a quad (lower face index first, sorted): the
/// two triangles on a manifold edge whose quad is convex and folds by less than 60°. The
/// pairing is a matching of this graph.
pub fn candidate_pairs(soup: &PolygonSoup) -> Vec<(u32, u32)> {
    let mut pairs: Vec<(u32, u32)> = uncancelled(candidates(soup, &soup.sorted_edges(), &Silent))
        .0
        .iter()
        .map(|c| (c.a.min(c.b), c.a.max(c.b)))
        .collect();
    pairs.sort_unstable();
    pairs
}

/// The candidate pairs in the order of their shared edges, and each vertex's edge count
/// (`None` on the boundary or a non-manifold edge). Listed and scored in parallel, by
/// pieces of whole edges ([`edge_pieces`]) kept in order.
pub(super) fn candidates(
    soup: &PolygonSoup,
    edges: &SortedEdges,
    progress: &dyn Progress,
) -> Result<(Vec<Candidate>, Vec<Option<i32>>), Cancelled> {
    use rayon::prelude::*;
    use std::sync::atomic::{AtomicU32, Ordering::Relaxed};
    // Candidate pairs: edges shared by exactly two triangles (non-manifold edges are not
    // split edges). Each vertex's edge count, and a flag once it is on an edge that is not
    // shared by two faces (the boundary, a non-manifold edge).
    const OFF: u32 = 1 << 31;
    let count: Vec<AtomicU32> = (0..soup.positions.len())
        .map(|_| AtomicU32::new(0))
        .collect();
    let sides = edges.sides();
    let cuts = edge_pieces(sides, CHUNK);
    let chunks = Chunks::pieces(cuts.len() - 1, Stage::Preparing, progress);
    let candidates: Vec<Candidate> = cuts
        .par_windows(2)
        .flat_map_iter(|w| {
            let mut found = Vec::new();
            chunks.run(|| {
                for run in sides[w[0]..w[1]].chunk_by(|a, b| (a.low, a.high) == (b.low, b.high)) {
                    let (va, vb) = (run[0].low, run[0].high);
                    for v in [va, vb] {
                        if run.len() == 2 {
                            count[v as usize].fetch_add(1, Relaxed);
                        } else {
                            count[v as usize].fetch_or(OFF, Relaxed);
                        }
                    }
                    let (t1, t2) = (run[0].face, run[run.len().min(2) - 1].face);
                    let triangles =
                        soup.face(t1 as usize).len() == 3 && soup.face(t2 as usize).len() == 3;
                    if run.len() == 2 && t1 != t2 && triangles {
                        if let Some(score) = pair_score(soup, t1, t2) {
                            found.push(Candidate {
                                score,
                                a: t1,
                                b: t2,
                                edge: [va, vb],
                            });
                        }
                    }
                }
            });
            found
        })
        .collect();
    chunks.finished()?;
    let valence = count
        .into_par_iter()
        .map(|c| {
            let c = c.into_inner();
            (c & OFF == 0).then_some(c as i32)
        })
        .collect();
    Ok((candidates, valence))
}

/// Where to cut `sides` into pieces of about `size` sides for parallel work, each of whole
/// edges (runs of one edge's sides): the first piece starts at 0, the last ends at the
/// end; empty sides give one empty piece.
fn edge_pieces(sides: &[crate::geometry::EdgeSide], size: usize) -> Vec<usize> {
    let mut cuts = vec![0];
    let mut at = size;
    while at < sides.len() {
        let edge = (sides[at - 1].low, sides[at - 1].high);
        while at < sides.len() && (sides[at].low, sides[at].high) == edge {
            at += 1;
        }
        if at < sides.len() {
            cuts.push(at);
        }
        at += size;
    }
    cuts.push(sides.len());
    cuts
}

/// Each face's candidate pairs, best first: by score, then by the pair's triangles (as
/// the candidate names them), an order in which no two candidates tie. Indexed and naming
/// the faces (and the edges' vertices) by `order`'s inside numbers.
pub(super) fn options_of(nf: usize, candidates: &[Candidate], order: &Order) -> Vec<Options> {
    use rayon::prelude::*;
    // Made in parallel: its pages are faulted in by both threads.
    let mut options: Vec<Options> = (0..nf).into_par_iter().map(|_| Options::EMPTY).collect();
    for c in candidates {
        for (t, other, first) in [(c.a, c.b, true), (c.b, c.a, false)] {
            let o = &mut options[order.inside(t) as usize];
            let i = o.len as usize;
            // A triangle has three sides and each is one candidate at most.
            debug_assert!(i < 3);
            o.score[i] = c.score;
            o.other[i] = other;
            o.edge[i] = c.edge.map(|v| order.vertex(v));
            o.first |= u8::from(first) << i;
            o.len += 1;
        }
    }
    options.par_iter_mut().enumerate().for_each(|(i, o)| {
        if o.len > 1 {
            o.sort(order.outside(i as u32));
        }
        for k in 0..o.len as usize {
            o.other[k] = order.inside(o.other[k]);
        }
    });
    options
}

/// Pairs of triangles (lower face index first), a maximum matching of the candidate
/// pairs ([`candidate_pairs`]) as far as the search budget allows, starting from the
/// greedy matching by score. Reports its progress as [`Stage::Preparing`] and stops,
/// within a chunk of faces, when cancelled.
pub(super) fn pair_triangles(
    soup: &PolygonSoup,
    edges: &SortedEdges,
    progress: &dyn Progress,
) -> Result<Vec<(u32, u32)>, Cancelled> {
    pair_with(soup, edges, None, Some(PATCH_BITS), progress)
}

/// Where the pairing's steps end, as fractions of its progress (about their shares of its
/// time on an irregular mesh of a million triangles, where the improvement takes most).
const CANDIDATES_END: f64 = 0.08;
const GREEDY_END: f64 = 0.14;
const AUGMENT_END: f64 = 0.2;

/// [`pair_triangles`], its searches numbering the faces by `order` (by default: the
/// file's numbers when most candidates are near in them, else a Morton order) and keeping
/// failed searches by patches of `2^bits` faces when `remember` is `Some(bits)` — neither
/// of which changes the pairs.
fn pair_with(
    soup: &PolygonSoup,
    edges: &SortedEdges,
    order: Option<Order>,
    remember: Option<u32>,
    progress: &dyn Progress,
) -> Result<Vec<(u32, u32)>, Cancelled> {
    let nf = soup.num_faces();
    let (candidates, valence) = candidates(
        soup,
        edges,
        &progress.part(Stage::Preparing, 0.0, CANDIDATES_END),
    )?;
    if candidates.is_empty() {
        return Ok(Vec::new());
    }
    // Faces numbered near their neighbours (most files) keep their numbers.
    let order = order.unwrap_or_else(|| {
        if mostly_near(candidates.iter().map(|c| (c.a, c.b)), NEAR) {
            Order::identity()
        } else {
            Order::morton(soup)
        }
    });
    checkpoint(progress)?;
    let options = options_of(nf, &candidates, &order);
    drop(candidates);
    let mut valence = order.vertex_data(valence);
    checkpoint(progress)?;
    let mut mate = greedy(
        &options,
        &progress.part(Stage::Preparing, CANDIDATES_END, GREEDY_END),
    )?;
    let unmatched = (0..nf as u32)
        .any(|f| soup.face(f as usize).len() == 3 && mate[order.inside(f) as usize] == NONE);
    if unmatched {
        let mut graph = Graph::new(&options);
        graph.mate = mate;
        graph.augment_all(
            soup,
            &order,
            &progress.part(Stage::Preparing, GREEDY_END, AUGMENT_END),
        )?;
        mate = graph.mate;
    }

    // Valences of the quad mesh the matching makes, then local improvement.
    for (t, o) in options.iter().enumerate() {
        let m = mate[t];
        if m != NONE && (t as u32) < m {
            if let Some((_, edge)) = o.with(m) {
                for v in edge {
                    if let Some(n) = &mut valence[v as usize] {
                        *n -= 1;
                    }
                }
            }
        }
    }
    Improver::new(soup, &options, &order, &mut mate, valence, remember).run(&progress.part(
        Stage::Preparing,
        AUGMENT_END,
        1.0,
    ))?;
    progress.report(Stage::Preparing, 1.0);

    Ok((0..nf as u32)
        .filter_map(|f| {
            let m = mate[order.inside(f) as usize];
            (m != NONE).then(|| (f, order.outside(m)))
        })
        .filter(|&(f, m)| f < m)
        .collect())
}

/// Faces this close in number are near each other on the surface, as a file that numbers
/// faces near their neighbours has most of its candidate pairs.
const NEAR: u32 = 32;

/// No face: an unmatched triangle's mate, an empty option.
pub(super) const NONE: u32 = u32::MAX;

/// A candidate pair: its score, its triangles, and the endpoints of their shared edge.
#[derive(Clone, Copy)]
pub(super) struct Candidate {
    pub score: f64,
    pub a: u32,
    pub b: u32,
    pub edge: [u32; 2],
}

/// A face's candidate pairs (three at most: one a side), best first, in one cache line:
/// the searches below read a line a triangle.
#[derive(Clone, Copy)]
#[repr(C, align(64))]
pub(super) struct Options {
    pub score: [f64; 3],
    pub other: [u32; 3],
    /// The shared edge's endpoints.
    pub edge: [[u32; 2]; 3],
    pub len: u8,
    /// Bit i: this face is the candidate's first triangle (`Candidate::a`).
    first: u8,
}

impl Options {
    const EMPTY: Options = Options {
        score: [0.0; 3],
        other: [NONE; 3],
        edge: [[NONE; 2]; 3],
        len: 0,
        first: 0,
    };

    pub fn others(&self) -> &[u32] {
        &self.other[..self.len as usize]
    }

    /// The score and shared edge of the candidate with `other`.
    pub fn with(&self, other: u32) -> Option<(f64, [u32; 2])> {
        let i = self.others().iter().position(|&o| o == other)?;
        Some((self.score[i], self.edge[i]))
    }

    /// Face `t`'s candidates in order of (score, first triangle, second triangle).
    fn sort(&mut self, t: u32) {
        let key = |i: usize| {
            let pair = if self.first >> i & 1 == 1 {
                (t, self.other[i])
            } else {
                (self.other[i], t)
            };
            (self.score[i], pair)
        };
        let mut order = [0, 1, 2];
        let order = &mut order[..self.len as usize];
        order.sort_unstable_by(|&i, &j| {
            let (ki, kj) = (key(i), key(j));
            ki.0.total_cmp(&kj.0).then(ki.1.cmp(&kj.1))
        });
        let was = *self;
        for (k, &i) in order.iter().enumerate() {
            self.score[k] = was.score[i];
            self.other[k] = was.other[i];
            self.edge[k] = was.edge[i];
        }
        self.first = order
            .iter()
            .enumerate()
            .map(|(k, &i)| (was.first >> i & 1) << k)
            .sum();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generate::irregular::delaunay_sphere_soup;

    /// The searches' numbering of the faces and the skipping of searches that would fail
    /// again change nothing: the same pairs as searching everywhere in the file's numbers,
    /// on meshes where the local improvement flips hundreds of cycles.
    #[test]
    fn pairs_do_not_depend_on_the_search_order_or_the_memo() {
        for (n, seed, cut) in [(6000, 3, 0), (9000, 8, 13)] {
            let sphere = delaunay_sphere_soup(1.0, n, seed);
            let mut soup = PolygonSoup::new();
            soup.positions = sphere.positions.clone();
            for f in 0..sphere.num_faces() {
                if cut == 0 || f % cut != 5 {
                    soup.push_face(sphere.face(f));
                }
            }
            let edges = soup.sorted_edges();
            let plain = pair_with(&soup, &edges, Some(Order::identity()), None, &Silent).unwrap();
            // The greedy matching's pairs, for counting what the improvement changed.
            let (candidates, _) = candidates(&soup, &edges, &Silent).unwrap();
            let options = options_of(soup.num_faces(), &candidates, &Order::identity());
            let greedy = greedy(&options, &Silent).unwrap();
            let changed = plain
                .iter()
                .filter(|&&(a, b)| greedy[a as usize] != b)
                .count();
            assert!(changed > 100, "seed {seed}: only {changed} pairs changed");
            // Patches of one face: a search kept by exactly the faces it read.
            for (order, remember) in [
                (Order::identity(), Some(0)),
                (Order::identity(), Some(PATCH_BITS)),
                (Order::morton(&soup), None),
                (Order::morton(&soup), Some(0)),
                (Order::morton(&soup), Some(PATCH_BITS)),
            ] {
                assert_eq!(
                    pair_with(&soup, &edges, Some(order), remember, &Silent).unwrap(),
                    plain
                );
            }
            assert_eq!(pair_triangles(&soup, &edges, &Silent).unwrap(), plain);
        }
    }
}
