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

/// The candidate pairs sorted by score (best first), and each vertex's edge count (`None`
/// on the boundary or a non-manifold edge).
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
                edge: (va, vb),
            });
        }
    }
    {
        use rayon::prelude::*;
        candidates.par_iter_mut().for_each(|c| {
            c.score = pair_score(soup, c.a, c.b).unwrap_or(f64::NAN);
        });
        candidates.retain(|c| !c.score.is_nan());
        candidates.par_sort_unstable_by(|x, y| {
            x.score
                .total_cmp(&y.score)
                .then((x.a, x.b).cmp(&(y.a, y.b)))
        });
    }
    (candidates, valence)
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
