//! A stable counting sort in parallel: items grouped by a small integer key in O(items),
//! with no hashing and no comparison sort. The topology pairs half-edges with it (by their
//! smaller vertex), the weld groups positions (by the top bits of their fingerprint), and
//! [`crate::geometry::SortedEdges`] a polygon mesh's face sides (by their lower vertex).

use std::sync::atomic::{AtomicU64, Ordering::Relaxed};

use rayon::prelude::*;

/// Items grouped by key: bucket `k` is `values[start[k]..start[k + 1]]`, its items in
/// increasing item order.
pub(crate) struct Buckets {
    pub start: Vec<u32>,
    pub values: Vec<u64>,
}

impl Buckets {
    /// The values of the items with key `k`.
    pub fn bucket(&self, k: usize) -> &[u64] {
        &self.values[self.start[k] as usize..self.start[k + 1] as usize]
    }

    /// Every bucket, mutable, in key order.
    pub fn buckets_mut(&mut self) -> Vec<&mut [u64]> {
        split_like(&self.start, &mut self.values)
    }
}

/// `items` (as many as the values) cut where the buckets starting at `start` cut their
/// values, in key order: a column kept beside the values, bucket by bucket.
pub(crate) fn split_like<'a, T>(start: &[u32], items: &'a mut [T]) -> Vec<&'a mut [T]> {
    let mut rest = items;
    let mut out = Vec::with_capacity(start.len().saturating_sub(1));
    for w in start.windows(2) {
        let (bucket, tail) = std::mem::take(&mut rest).split_at_mut((w[1] - w[0]) as usize);
        out.push(bucket);
        rest = tail;
    }
    out
}

/// The items `0..G n` in buckets by their key (below `keys`), each stored as its value:
/// the items come `G` at a time, `item(g)` giving items `G g .. G g + G` as `(key, value)`
/// pairs — one function, so that what keys and values are computed from is read once
/// for the group (a face's four half-edges from its four corners) and once where both are
/// needed (the counting pass uses only the keys). In parallel: each of a few contiguous
/// runs of groups counts into its own histogram and scatters to its own offsets, so that
/// every bucket holds its items in increasing order, as a serial counting sort would.
/// `None` when there are more than `u32::MAX` items.
pub(crate) fn bucket_sort<const G: usize>(
    n: usize,
    keys: usize,
    item: impl Fn(usize) -> [(u32, u64); G] + Sync,
) -> Option<Buckets> {
    let items = n.checked_mul(G)?;
    if items > u32::MAX as usize {
        return None;
    }
    // A histogram per run: few runs, so that they cost little memory beside the mesh.
    let runs = rayon::current_num_threads()
        .clamp(1, 4)
        .min(items.div_ceil(1 << 16))
        .max(1);
    let run_range = |r: usize| (r * n / runs)..((r + 1) * n / runs);
    let mut offsets: Vec<Vec<u32>> = (0..runs)
        .into_par_iter()
        .map(|r| {
            let mut count = vec![0u32; keys];
            for g in run_range(r) {
                for (key, _) in item(g) {
                    count[key as usize] += 1;
                }
            }
            count
        })
        .collect();
    // Exclusive prefix over (key, run): run r's first slot in key k's bucket.
    let mut start = vec![0u32; keys + 1];
    let mut total = 0u32;
    for k in 0..keys {
        start[k] = total;
        for run in offsets.iter_mut() {
            let c = run[k];
            run[k] = total;
            total += c;
        }
    }
    start[keys] = total;
    // Initialised in parallel: a serial pass would fault in every page on one thread.
    let sorted: Vec<AtomicU64> = (0..items)
        .into_par_iter()
        .map(|_| AtomicU64::new(0))
        .collect();
    offsets.par_iter_mut().enumerate().for_each(|(r, fill)| {
        for g in run_range(r) {
            for (key, value) in item(g) {
                let slot = &mut fill[key as usize];
                sorted[*slot as usize].store(value, Relaxed);
                *slot += 1;
            }
        }
    });
    drop(offsets);
    Some(Buckets {
        start,
        values: sorted.into_iter().map(AtomicU64::into_inner).collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn buckets_hold_their_items_in_order_as_a_serial_sort_would() {
        // Enough items for several runs; keys repeat in a scrambled pattern.
        let n = 300_000;
        let keys = 1000;
        let key = |i: usize| ((i * 7919) % keys) as u32;
        let mut b = bucket_sort(n, keys, |i| [(key(i), i as u64 * 3)]).unwrap();
        let mut serial: Vec<Vec<u64>> = vec![Vec::new(); keys];
        for i in 0..n {
            serial[key(i) as usize].push(i as u64 * 3);
        }
        assert_eq!(b.start.len(), keys + 1);
        for (k, want) in serial.iter().enumerate() {
            assert_eq!(b.bucket(k), &want[..], "key {k}");
        }
        let lengths: Vec<usize> = b.buckets_mut().iter().map(|s| s.len()).collect();
        assert_eq!(lengths, serial.iter().map(Vec::len).collect::<Vec<_>>());
        // Groups of items: the same buckets as the items one by one.
        let grouped = bucket_sort(n / 3, keys, |g| {
            [0, 1, 2].map(|j| (key(3 * g + j), (3 * g + j) as u64 * 3))
        })
        .unwrap();
        assert_eq!(grouped.start, b.start);
        assert_eq!(grouped.values, b.values);
        assert!(bucket_sort(0, 3, |i| [(key(i), i as u64)])
            .unwrap()
            .bucket(2)
            .is_empty());
    }
}
