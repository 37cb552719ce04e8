//! Welding the vertices a file repeats (glTF and STL split them at every seam or triangle).

use rayon::prelude::*;

use super::PolygonSoup;

/// Merges vertices whose positions are bitwise identical, keeping the first of each; faces
/// are re-indexed. Returns the number of vertices removed.
///
/// By fingerprints of the positions' bits grouped in buckets, not a hash map: a parallel
/// counting sort by the fingerprint's top bits (`src/buckets.rs`), then a small sort per
/// bucket by its low 32 bits and the index, which groups the vertices without reading a
/// position; a check in vertex order that each has its group's position, and only when
/// two positions share a fingerprint a sort of their full bits, so no file can make it
/// slow by choosing positions that collide (the worst case stays O(n log n)). The new
/// numbers are a prefix count over the first vertex of each position, in parallel chunks.
pub fn weld_identical(soup: &mut PolygonSoup) -> usize {
    weld_by(soup, fingerprint)
}

fn weld_by(soup: &mut PolygonSoup, fingerprint: fn([u64; 3]) -> u64) -> usize {
    use std::sync::atomic::{AtomicU32, Ordering::Relaxed};
    let positions = &soup.positions;
    let n = positions.len();
    // +0.0 and -0.0 are the same point.
    let key = |i: u32| {
        let p = positions[i as usize];
        [p.x + 0.0, p.y + 0.0, p.z + 0.0].map(f64::to_bits)
    };
    // About 64 positions per bucket.
    let bits = (n / 64).max(2).ilog2().clamp(1, 20);
    let fingerprints: Vec<u64> = (0..n as u32)
        .into_par_iter()
        .map(|i| fingerprint(key(i)))
        .collect();
    let Some(mut buckets) = crate::buckets::bucket_sort(n, 1 << bits, |i| {
        let print = fingerprints[i];
        [(
            (print >> (64 - bits)) as u32,
            (print as u32 as u64) << 32 | i as u64,
        )]
    }) else {
        return 0; // over u32::MAX vertices: more than faces can number; left as they are
    };
    drop(fingerprints);
    // The first vertex at each vertex's position, bucket by bucket in parallel (each vertex
    // is in one bucket): first by fingerprint alone, which reads no position; then checked
    // in vertex order (a vertex's first is usually near it in the file), and only if some
    // vertex's position differs from its first's — two positions sharing a fingerprint —
    // grouped again by the positions themselves.
    let first: Vec<AtomicU32> = (0..n).into_par_iter().map(|_| AtomicU32::new(0)).collect();
    let index = |e: u64| e as u32;
    buckets.buckets_mut().into_par_iter().for_each(|bucket| {
        bucket.sort_unstable();
        for run in bucket.chunk_by(|a, b| a >> 32 == b >> 32) {
            // Sorted by index within a fingerprint: the lowest comes first.
            for &e in run.iter() {
                first[index(e) as usize].store(index(run[0]), Relaxed);
            }
        }
    });
    let collided = (0..n as u32)
        .into_par_iter()
        .any(|i| key(i) != key(first[i as usize].load(Relaxed)));
    if collided {
        buckets.buckets_mut().into_par_iter().for_each_init(
            Vec::new,
            |group: &mut Vec<([u64; 3], u32)>, bucket| {
                for run in bucket.chunk_by(|a, b| a >> 32 == b >> 32) {
                    group.clear();
                    group.extend(run.iter().map(|&e| (key(index(e)), index(e))));
                    group.sort_unstable();
                    for same in group.chunk_by(|a, b| a.0 == b.0) {
                        for &(_, i) in same {
                            first[i as usize].store(same[0].1, Relaxed);
                        }
                    }
                }
            },
        );
    }
    drop(buckets);
    let first: Vec<u32> = first.into_iter().map(AtomicU32::into_inner).collect();
    debug_assert!(first.iter().enumerate().all(|(i, &f)| f as usize <= i));
    // New numbers: the first vertices in order (a prefix count by chunks), then every other
    // vertex takes its first's.
    const CHUNK: usize = 1 << 16;
    let counts: Vec<u32> = first
        .par_chunks(CHUNK)
        .enumerate()
        .map(|(c, f)| {
            let base = (c * CHUNK) as u32;
            f.iter()
                .enumerate()
                .filter(|&(i, &g)| g == base + i as u32)
                .count() as u32
        })
        .collect();
    let mut base = Vec::with_capacity(counts.len());
    let mut kept_count = 0u32;
    for c in counts {
        base.push(kept_count);
        kept_count += c;
    }
    let mut remap = vec![0u32; n];
    remap
        .par_chunks_mut(CHUNK)
        .zip(first.par_chunks(CHUNK))
        .enumerate()
        .for_each(|(c, (r, f))| {
            let mut next = base[c];
            for (i, (r, &g)) in r.iter_mut().zip(f).enumerate() {
                if g as usize == c * CHUNK + i {
                    *r = next;
                    next += 1;
                }
            }
        });
    let removed = n - kept_count as usize;
    if removed == 0 {
        return 0;
    }
    let kept: Vec<_> = first
        .par_iter()
        .enumerate()
        .filter(|&(i, &f)| f as usize == i)
        .map(|(i, _)| positions[i])
        .collect();
    // Every vertex's new number: its first's (a first's own is set above).
    let mut first = first;
    first.par_iter_mut().for_each(|f| *f = remap[*f as usize]);
    let remap = first;
    // Out-of-range indices are left for validation to report.
    soup.face_indices.par_iter_mut().for_each(|i| {
        if let Some(&r) = remap.get(*i as usize) {
            *i = r;
        }
    });
    soup.positions = kept;
    removed
}

/// A 64-bit mix of three words (splitmix64's finaliser on each, combined): equal words give
/// equal fingerprints; different ones rarely collide.
fn fingerprint(words: [u64; 3]) -> u64 {
    let mix = |mut z: u64| {
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    };
    mix(mix(mix(words[0]) ^ words[1]) ^ words[2])
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    /// The weld against a hash map of the positions' bits (the way it was done before),
    /// with the real fingerprint and with one under which every position collides.
    #[test]
    fn welding_keeps_the_first_of_each_position_as_a_hash_map_would() {
        let mut seed = 12345u64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 33) as usize
        };
        let pool = [0.0, -0.0, 1.0, 0.5, -2.25, f64::NAN, 1e300, f64::INFINITY];
        let positions: Vec<DVec3> = (0..3000)
            .map(|_| DVec3::new(pool[next() % 8], pool[next() % 8], pool[next() % 3]))
            .collect();
        let face_indices: Vec<u32> = (0..3000).map(|_| (next() % 3010) as u32).collect();
        let soup = PolygonSoup {
            positions,
            face_indices,
            face_offsets: (0..=1000).map(|f| 3 * f).collect(),
            ..PolygonSoup::new()
        };
        // Independent truth: the first index of each bit pattern, in a hash map.
        let mut first = std::collections::HashMap::new();
        let (mut kept, mut remap) = (Vec::new(), Vec::new());
        for p in &soup.positions {
            let key = [p.x + 0.0, p.y + 0.0, p.z + 0.0].map(f64::to_bits);
            let id = *first.entry(key).or_insert_with(|| {
                kept.push(*p);
                kept.len() as u32 - 1
            });
            remap.push(id);
        }
        for fp in [fingerprint as fn([u64; 3]) -> u64, |_| 7] {
            let mut welded = soup.clone();
            let removed = weld_by(&mut welded, fp);
            assert_eq!(removed, soup.positions.len() - kept.len());
            let bits = |v: &[DVec3]| -> Vec<[u64; 3]> {
                v.iter().map(|p| p.to_array().map(f64::to_bits)).collect()
            };
            assert_eq!(bits(&welded.positions), bits(&kept));
            for (after, before) in welded.face_indices.iter().zip(&soup.face_indices) {
                // Out-of-range indices are left for validation to report.
                let want = remap.get(*before as usize).copied().unwrap_or(*before);
                assert_eq!(*after, want);
            }
        }
    }
}
