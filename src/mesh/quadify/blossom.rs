//! Edmonds' blossom search for augmenting paths in the candidate-pair graph: what makes the
//! greedy pairing of triangles a maximum matching, within a search budget.

use super::order::Order;
use super::pair::{Options, NONE};
use crate::mesh::PolygonSoup;
use crate::progress::{Cancelled, Progress, Stage, Ticks};

/// The candidate-pair graph and Edmonds' blossom search for augmenting paths.
pub(super) struct Graph<'a> {
    /// Each triangle's neighbours, best-scored first.
    options: &'a [Options],
    pub mate: Vec<u32>,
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
    pub fn new(options: &[Options]) -> Graph<'_> {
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

    /// Augments from each unmatched triangle in turn, in the file's order (a cancel is seen
    /// within a chunk of roots, the matching then left as it is: valid, less grown).
    pub fn augment_all(
        &mut self,
        soup: &PolygonSoup,
        order: &Order,
        progress: &dyn Progress,
    ) -> Result<(), Cancelled> {
        let n = self.mate.len();
        let triangles = (0..n).filter(|&f| soup.face(f).len() == 3).count();
        let mut budget = triangles.saturating_mul(NODES_PER_TRIANGLE);
        let mut ticks = Ticks::new(n, Stage::Preparing, progress);
        for (f, root) in (0..n as u32).map(|f| (f, order.inside(f))) {
            ticks.at(f as usize)?;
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
        Ok(())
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
