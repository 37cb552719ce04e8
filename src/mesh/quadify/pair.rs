//! Triangles paired back into quads: a maximum matching of the candidate pairs that prefers
//! planar, near-rectangular quads and valence 4.

use super::join_corners;
use crate::geometry::SortedEdges;
use crate::mesh::PolygonSoup;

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

/// The pairs of triangles that may become a quad (lower face index first, sorted): the
/// two triangles on a manifold edge whose quad is convex and folds by less than 60°. The
/// pairing is a matching of this graph.
pub fn candidate_pairs(soup: &PolygonSoup) -> Vec<(u32, u32)> {
    let mut pairs: Vec<(u32, u32)> = candidates(soup, &soup.sorted_edges())
        .0
        .iter()
        .map(|c| (c.a.min(c.b), c.a.max(c.b)))
        .collect();
    pairs.sort_unstable();
    pairs
}

/// The candidate pairs in the order of their shared edges, and each vertex's edge count
/// (`None` on the boundary or a non-manifold edge).
fn candidates(soup: &PolygonSoup, edges: &SortedEdges) -> (Vec<Candidate>, Vec<Option<i32>>) {
    // Candidate pairs: edges shared by exactly two triangles (non-manifold edges are not
    // split edges). Each vertex's edge count and whether it is on the boundary.
    let mut candidates: Vec<Candidate> = Vec::new();
    let mut valence: Vec<Option<i32>> = vec![Some(0); soup.positions.len()];
    for run in edges.runs() {
        let (va, vb) = (run[0].low, run[0].high);
        for v in [va, vb] {
            let n = &mut valence[v as usize];
            *n = if run.len() == 2 {
                n.map(|n| n + 1)
            } else {
                None
            };
        }
        let (t1, t2) = (run[0].face, run[run.len().min(2) - 1].face);
        let triangles = soup.face(t1 as usize).len() == 3 && soup.face(t2 as usize).len() == 3;
        if run.len() == 2 && t1 != t2 && triangles {
            candidates.push(Candidate {
                score: 0.0,
                a: t1,
                b: t2,
                edge: [va, vb],
            });
        }
    }
    {
        use rayon::prelude::*;
        candidates.par_iter_mut().for_each(|c| {
            c.score = pair_score(soup, c.a, c.b).unwrap_or(f64::NAN);
        });
    }
    candidates.retain(|c| !c.score.is_nan());
    (candidates, valence)
}

/// Each face's candidate pairs, best first: by score, then by the pair's triangles (as
/// the candidate names them), an order in which no two candidates tie.
fn options_of(nf: usize, candidates: &[Candidate]) -> Vec<Options> {
    let mut options = vec![Options::EMPTY; nf];
    for c in candidates {
        for (t, other, first) in [(c.a, c.b, true), (c.b, c.a, false)] {
            let o = &mut options[t as usize];
            let i = o.len as usize;
            // A triangle has three sides and each is one candidate at most.
            debug_assert!(i < 3);
            o.score[i] = c.score;
            o.other[i] = other;
            o.edge[i] = c.edge;
            o.first |= u8::from(first) << i;
            o.len += 1;
        }
    }
    use rayon::prelude::*;
    options.par_iter_mut().enumerate().for_each(|(t, o)| {
        if o.len > 1 {
            o.sort(t as u32);
        }
    });
    options
}

/// The greedy matching by score (best pair first, each pair taken when both its triangles
/// are free), found without sorting all the pairs: a pair is taken when neither triangle
/// has a better free partner left (a locally dominant pair), which, in an order without
/// ties, picks the pairs going down the sorted list picks.
fn greedy(options: &[Options]) -> Vec<u32> {
    let n = options.len();
    let mut mate = vec![NONE; n];
    // Each triangle's first partner not yet matched: partners only ever get matched, so
    // this only moves on.
    let mut next = vec![0u8; n];
    let best = |t: u32, mate: &[u32], next: &mut [u8]| {
        let o = &options[t as usize];
        let mut i = next[t as usize] as usize;
        while i < o.len as usize && mate[o.other[i] as usize] != NONE {
            i += 1;
        }
        next[t as usize] = i as u8;
        o.others().get(i).copied().unwrap_or(NONE)
    };
    let mut stack = Vec::new();
    for t0 in 0..n as u32 {
        stack.push(t0);
        while let Some(t) = stack.pop() {
            if mate[t as usize] != NONE {
                continue;
            }
            let u = best(t, &mate, &mut next);
            if u == NONE || best(u, &mate, &mut next) != t {
                continue;
            }
            mate[t as usize] = u;
            mate[u as usize] = t;
            // Their other partners' best may be free now, and dominant.
            for w in [t, u] {
                for &x in options[w as usize].others() {
                    if mate[x as usize] == NONE {
                        stack.push(x);
                    }
                }
            }
        }
    }
    mate
}

/// Pairs of triangles (lower face index first), a maximum matching of the candidate
/// pairs ([`candidate_pairs`]) as far as the search budget allows, starting from the
/// greedy matching by score.
pub(super) fn pair_triangles(soup: &PolygonSoup, edges: &SortedEdges) -> Vec<(u32, u32)> {
    let nf = soup.num_faces();
    let (candidates, mut valence) = candidates(soup, edges);
    if candidates.is_empty() {
        return Vec::new();
    }
    let options = options_of(nf, &candidates);
    drop(candidates);
    let mut mate = greedy(&options);
    let unmatched = (0..nf).any(|f| soup.face(f).len() == 3 && mate[f] == NONE);
    if unmatched {
        let mut graph = Graph::new(&options);
        graph.mate = mate;
        graph.augment_all(soup);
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
    let mut improver = Improver {
        options: &options,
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
    edge: [u32; 2],
}

/// A face's candidate pairs (three at most: one a side), best first, in one cache line:
/// the searches below read a line a triangle.
#[derive(Clone, Copy)]
#[repr(C, align(64))]
struct Options {
    score: [f64; 3],
    other: [u32; 3],
    /// The shared edge's endpoints.
    edge: [[u32; 2]; 3],
    len: u8,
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

    fn others(&self) -> &[u32] {
        &self.other[..self.len as usize]
    }

    /// The score and shared edge of the candidate with `other`.
    fn with(&self, other: u32) -> Option<(f64, [u32; 2])> {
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

/// Lowers the matching's cost — the shape scores of its pairs plus the valence errors of
/// the quad mesh it makes — by flipping alternating cycles (matched and unmatched candidate
/// pairs in turn), until none is left: a local step towards the best matching, which keeps
/// every matched triangle matched.
struct Improver<'a> {
    options: &'a [Options],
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
    fn shift(&mut self, edge: [u32; 2], delta: i32) -> f64 {
        let mut change = 0.0;
        for v in edge {
            let before = self.valence[v as usize];
            let after = before.map(|n| n + delta);
            change += Self::valence_cost(after) - Self::valence_cost(before);
            self.valence[v as usize] = after;
        }
        change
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
        let Some((score, edge)) = self.options[at as usize].with(m) else {
            return false;
        };
        self.path.extend([at, m]);
        self.on_path[at as usize] = true;
        self.on_path[m as usize] = true;
        let gain = gain + score - self.shift(edge, 1);
        let options = &self.options[m as usize];
        for i in 0..options.len as usize {
            let (next, score, c_edge) = (options.other[i], options.score[i], options.edge[i]);
            if next == at {
                continue;
            }
            let g = gain - score - self.shift(c_edge, -1);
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
            self.shift(c_edge, 1);
        }
        self.shift(edge, -1);
        self.path.truncate(self.path.len() - 2);
        self.on_path[at as usize] = false;
        self.on_path[m as usize] = false;
        false
    }
}

/// The candidate-pair graph and Edmonds' blossom search for augmenting paths.
struct Graph<'a> {
    /// Each triangle's neighbours, best-scored first.
    options: &'a [Options],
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

impl Graph<'_> {
    fn new(options: &[Options]) -> Graph<'_> {
        let n = options.len();
        Graph {
            options,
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
        self.options[v as usize].others()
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
            for &to in self.options[v as usize].others() {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generate::irregular::delaunay_sphere_soup;

    /// The greedy matching as its definition says: down the candidates sorted by (score,
    /// first triangle, second triangle), each taken when both its triangles are free.
    fn greedy_by_the_sorted_list(nf: usize, candidates: &[Candidate]) -> Vec<u32> {
        let mut sorted = candidates.to_vec();
        sorted.sort_by(|x, y| {
            x.score
                .total_cmp(&y.score)
                .then((x.a, x.b).cmp(&(y.a, y.b)))
        });
        let mut mate = vec![NONE; nf];
        for c in &sorted {
            if mate[c.a as usize] == NONE && mate[c.b as usize] == NONE {
                mate[c.a as usize] = c.b;
                mate[c.b as usize] = c.a;
            }
        }
        mate
    }

    /// The locally dominant pairs are the sorted list's greedy matching, pair for pair: on
    /// random Delaunay spheres with holes (every score distinct) and on split grids, where
    /// the scores tie and the triangles' numbers decide.
    #[test]
    fn greedy_by_dominant_pairs_is_greedy_by_the_sorted_list() {
        let mut soups = Vec::new();
        for seed in 1..=12u64 {
            let sphere = delaunay_sphere_soup(1.0, 50 + 97 * seed as usize, seed);
            let mut soup = PolygonSoup::new();
            soup.positions = sphere.positions.clone();
            for f in 0..sphere.num_faces() {
                if (f as u64 ^ seed).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 60 != 0 {
                    soup.push_face(sphere.face(f));
                }
            }
            soups.push(soup);
        }
        // Lattices of triangles: unit squares split along a diagonal chosen by hash, and the
        // lattice of (2, 0) and (1, 2), where each triangle's best two pairs tie.
        for (k, u, v, hashed) in [
            (8, [1.0, 0.0], [0.0, 1.0], true),
            (20, [1.0, 0.0], [0.0, 1.0], true),
        ]
        .into_iter()
        .chain([
            (5, [2.0, 0.0], [1.0, 2.0], false),
            (16, [2.0, 0.0], [1.0, 2.0], false),
        ]) {
            let mut soup = PolygonSoup::new();
            let at = |i: u32, j: u32| i * (k + 1) + j;
            for i in 0..=k {
                for j in 0..=k {
                    let (i, j) = (i as f64, j as f64);
                    soup.positions.push(glam::DVec3::new(
                        i * u[0] + j * v[0],
                        i * u[1] + j * v[1],
                        0.0,
                    ));
                }
            }
            for i in 0..k {
                for j in 0..k {
                    let q = [at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)];
                    if !hashed || (i * 31 + j * 17) % 3 == 0 {
                        // Without the first triangle of a row, the row's chain of tied
                        // pairs has odd length: the tie-break decides which end is left.
                        if hashed || i > 0 {
                            soup.push_face(&[q[0], q[1], q[3]]);
                        }
                        soup.push_face(&[q[1], q[2], q[3]]);
                    } else {
                        soup.push_face(&[q[1], q[2], q[0]]);
                        soup.push_face(&[q[2], q[3], q[0]]);
                    }
                }
            }
            soups.push(soup);
        }
        let mut ties = 0;
        for soup in &soups {
            let (candidates, _) = candidates(soup, &soup.sorted_edges());
            assert!(!candidates.is_empty());
            let options = options_of(soup.num_faces(), &candidates);
            let mate = greedy(&options);
            assert_eq!(
                mate,
                greedy_by_the_sorted_list(soup.num_faces(), &candidates)
            );
            let mut scores: Vec<u64> = candidates.iter().map(|c| c.score.to_bits()).collect();
            scores.sort_unstable();
            scores.dedup();
            ties += options
                .iter()
                .filter(|o| o.len > 1 && o.score[0] == o.score[1])
                .count();
        }
        // Triangles whose best two pairs tie: where the order of the triangles' numbers
        // decides.
        assert!(ties > 100, "only {ties} triangles with tied best pairs");
    }
}
