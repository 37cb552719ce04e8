//! The triangle pairing's local improvement: alternating cycles flipped while they lower the
//! matching's cost, pass after pass until a pass finds none. A search is a function of the
//! mates and valences it reads, so a search that failed fails again while none of that has
//! changed: [`Memo`] remembers what each failed search read, by patches of faces, and the
//! later passes search again only where a flip has changed something — the same flips in
//! the same order as searching everywhere, a fraction of the searches.

use super::order::Order;
use super::pair::{Options, NONE};
use crate::buckets::Buckets;
use crate::mesh::PolygonSoup;
use crate::progress::{Cancelled, Progress, Stage, Ticks};

/// The most matched pairs an improving cycle may pass through, and the most steps one
/// search for such a cycle may take.
const CYCLE_PAIRS: usize = 64;
const CYCLE_STEPS: usize = 512;
/// Weight of a vertex's valence error (valence − 4)² against the pairs' shape scores.
const VALENCE_WEIGHT: f64 = 10.0;
/// The most passes over all triangles.
const PASSES: usize = 50;

/// Lowers the matching's cost — the shape scores of its pairs plus the valence errors of
/// the quad mesh it makes — by flipping alternating cycles (matched and unmatched candidate
/// pairs in turn), until none is left: a local step towards the best matching, which keeps
/// every matched triangle matched.
pub(super) struct Improver<'a> {
    soup: &'a PolygonSoup,
    options: &'a [Options],
    /// The faces' numbers in `options` and `mate` (inside) and in `soup` (outside).
    order: &'a Order,
    mate: &'a mut [u32],
    /// Quad-mesh valence of each vertex (its edges minus its shared edges of matched pairs);
    /// `None` on the boundary, where no valence is preferred.
    valence: Vec<Option<i32>>,
    on_path: Vec<bool>,
    path: Vec<u32>,
    steps: usize,
    memo: Memo,
}

impl<'a> Improver<'a> {
    /// The improvement of the matching `mate` of `soup`'s triangles, whose candidates are
    /// `options` (both numbering the faces by `order`'s inside numbers); `valence` is each
    /// vertex's valence in the quad mesh `mate` makes (by inside numbers too, as the
    /// options' edges name the vertices). Failed searches are kept, by patches
    /// of `2^bits` faces, and not run again while what they read is unchanged, when
    /// `remember` is `Some(bits)`.
    pub fn new(
        soup: &'a PolygonSoup,
        options: &'a [Options],
        order: &'a Order,
        mate: &'a mut [u32],
        valence: Vec<Option<i32>>,
        remember: Option<u32>,
    ) -> Improver<'a> {
        let n = mate.len();
        Improver {
            soup,
            options,
            order,
            mate,
            valence,
            on_path: vec![false; n],
            path: Vec::new(),
            steps: 0,
            memo: Memo::new(n, remember),
        }
    }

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

    /// Searches from every matched triangle in turn (in the file's order) and flips each
    /// improving cycle found, until a pass flips none (or `PASSES` passes). Pass `p`
    /// reports from 1 − 2⁻ᵖ to 1 − 2⁻⁽ᵖ⁺¹⁾ (each pass searches fewer starts than the last),
    /// and a cancel is seen within a chunk of starts (the matching is then left as it is:
    /// valid, less improved).
    pub fn run(&mut self, progress: &dyn Progress) -> Result<(), Cancelled> {
        let n = self.mate.len();
        for pass in 0..PASSES {
            let share = 0.5f64.powi(pass as i32);
            let part = progress.part(Stage::Preparing, 1.0 - share, 1.0 - share / 2.0);
            let mut ticks = Ticks::new(n, Stage::Preparing, &part);
            let mut changed = false;
            for (f, start) in (0..n as u32).map(|f| (f, self.order.inside(f))) {
                ticks.at(f as usize)?;
                if self.mate[start as usize] == NONE || self.memo.fails_again(start) {
                    continue;
                }
                self.memo.begin();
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
                    self.memo.flipped(self.soup, self.order, &self.path);
                    self.path.clear();
                    changed = true;
                } else {
                    self.memo.failed(start);
                }
            }
            if !changed {
                break;
            }
        }
        Ok(())
    }

    /// Depth-first search for an improving alternating cycle through `start`; `gain` is the
    /// cost removed so far. On success `path` holds the cycle and the valences are those
    /// after the flip.
    fn search(&mut self, start: u32, at: u32, gain: f64) -> bool {
        let m = self.mate[at as usize];
        // What this call reads: at's mate and, below, the valences at m's corners.
        self.memo.read(at);
        if m != NONE {
            self.memo.read(m);
        }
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

/// `2^PATCH_BITS` consecutive faces make a patch, the unit in which a search's reads and a
/// flip's changes are kept.
pub(super) const PATCH_BITS: u32 = 5;
/// The most patch entries kept for all failed searches together, per face.
const ENTRIES_PER_FACE: usize = 16;

/// What each failed search read, so that it is run again only when some of that changed.
///
/// A search reads the mate of each triangle it reaches and the valences at the corners of
/// their mates (nothing else changes between searches: the candidates are fixed), and a
/// flip changes the mates of the triangles on its cycle and the valences at their corners.
/// So a failed search is kept as the set of patches of the triangles it reached, and a flip
/// stamps the patches of every triangle at a corner of its cycle: a search whose patches
/// are all stamped before it ran reads what it read then and fails again.
struct Memo {
    /// Faces `2^bits` make a patch.
    bits: u32,
    /// Flips so far, plus one (0 stands for never).
    epoch: u32,
    /// For each patch, the epoch of the last flip that changed a mate or valence there.
    stamp: Vec<u32>,
    /// For each start, the epoch its last failed search ran in (0: none kept).
    failed_at: Vec<u32>,
    /// For each start, where its failed search's patches are in `entries`, and how many.
    span: Vec<[u32; 2]>,
    entries: Vec<u32>,
    /// The patches of the search under way, each once (`seen[p] == search`).
    current: Vec<u32>,
    seen: Vec<u32>,
    search: u32,
    /// The triangles at each vertex, made at the first flip.
    incident: Option<Buckets>,
    /// Whether failed searches are kept: when asked, and not once the epochs have run out
    /// or where the triangles at the vertices cannot be listed (past `u32::MAX` corners).
    on: bool,
}

impl Memo {
    fn new(n: usize, remember: Option<u32>) -> Memo {
        let bits = remember.unwrap_or(PATCH_BITS);
        let patches = (n >> bits) + 1;
        Memo {
            bits,
            epoch: 1,
            stamp: vec![0; patches],
            failed_at: vec![0; n],
            span: vec![[0; 2]; n],
            entries: Vec::new(),
            current: Vec::new(),
            seen: vec![0; patches],
            search: 0,
            incident: None,
            on: remember.is_some(),
        }
    }

    /// Whether the last search from `start` failed and nothing it read has changed since.
    fn fails_again(&self, start: u32) -> bool {
        let at = self.failed_at[start as usize];
        if at == 0 {
            return false;
        }
        let [from, len] = self.span[start as usize];
        self.entries[from as usize..(from + len) as usize]
            .iter()
            .all(|&p| self.stamp[p as usize] <= at)
    }

    /// A search begins.
    fn begin(&mut self) {
        self.current.clear();
        if self.search == u32::MAX {
            self.seen.fill(0);
            self.search = 0;
        }
        self.search += 1;
    }

    /// The search under way reads triangle `t`'s mate or the valences at its corners.
    #[inline(always)]
    fn read(&mut self, t: u32) {
        let p = t >> self.bits;
        if self.seen[p as usize] != self.search {
            self.seen[p as usize] = self.search;
            self.current.push(p);
        }
    }

    /// The search from `start` found nothing: keep what it read.
    fn failed(&mut self, start: u32) {
        let limit = ENTRIES_PER_FACE.saturating_mul(self.failed_at.len());
        let room = self.entries.len() + self.current.len() <= limit.min(u32::MAX as usize);
        if !(self.on && room) {
            self.failed_at[start as usize] = 0;
            return;
        }
        self.span[start as usize] = [self.entries.len() as u32, self.current.len() as u32];
        self.entries.extend_from_slice(&self.current);
        self.failed_at[start as usize] = self.epoch;
    }

    /// A cycle through the triangles `path` was flipped: their mates and the valences at
    /// their corners changed, which every triangle at those corners reads.
    fn flipped(&mut self, soup: &PolygonSoup, order: &Order, path: &[u32]) {
        if !self.on {
            return;
        }
        if self.incident.is_none() {
            self.incident = incident(soup, order);
        }
        // No epoch left to tell later changes apart, or no room to list the triangles at
        // each vertex: search everywhere from now on.
        let Some(incident) = self.incident.as_ref().filter(|_| self.epoch < u32::MAX) else {
            self.on = false;
            self.failed_at.fill(0);
            return;
        };
        self.epoch += 1;
        for &t in path {
            self.stamp[(t >> self.bits) as usize] = self.epoch;
            for &v in soup.face(order.outside(t) as usize) {
                for &f in incident.bucket(v as usize) {
                    self.stamp[(f >> self.bits) as usize] = self.epoch;
                }
            }
        }
    }
}

/// The triangles at each vertex of `soup`, by `order`'s inside numbers, in the project's
/// counting sort by vertex (faces that are not triangles put their corners in a bucket
/// past the last vertex, which no lookup reads); `None` past `u32::MAX` corners.
fn incident(soup: &PolygonSoup, order: &Order) -> Option<Buckets> {
    let n = soup.positions.len() as u32;
    crate::buckets::bucket_sort::<3>(soup.num_faces(), n as usize + 1, |f| {
        let inside = order.inside(f as u32) as u64;
        match *soup.face(f) {
            [a, b, c] => [a, b, c].map(|v| (v, inside)),
            _ => [(n, inside); 3],
        }
    })
}
