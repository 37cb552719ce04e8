//! Welding the vertices a file repeats (glTF and STL split them at every seam or triangle).

use rayon::prelude::*;

use super::PolygonSoup;

/// Merges vertices whose positions are bitwise identical, keeping the first of each; faces
/// are re-indexed. Returns the number of vertices removed.
///
/// By a parallel sort of (fingerprint of the position's bits, index), not a hash map: as
/// fast on millions of vertices (glTF and STL files repeat every vertex at each seam or
/// triangle), and no file can make it slow by choosing positions that collide — positions
/// that share a fingerprint are told apart by a sort of their full bits, so the worst case
/// stays O(n log n).
pub fn weld_identical(soup: &mut PolygonSoup) -> usize {
    weld_by(soup, fingerprint)
}

fn weld_by(soup: &mut PolygonSoup, fingerprint: fn([u64; 3]) -> u64) -> usize {
    let positions = &soup.positions;
    // +0.0 and -0.0 are the same point.
    let key = |i: u32| {
        let p = positions[i as usize];
        [p.x + 0.0, p.y + 0.0, p.z + 0.0].map(f64::to_bits)
    };
    let mut sorted: Vec<(u64, u32)> = (0..positions.len() as u32)
        .into_par_iter()
        .map(|i| (fingerprint(key(i)), i))
        .collect();
    sorted.par_sort_unstable();
    // The first vertex at each vertex's position.
    let mut first = vec![0u32; positions.len()];
    let mut group: Vec<([u64; 3], u32)> = Vec::new();
    for run in sorted.chunk_by(|a, b| a.0 == b.0) {
        if run.iter().all(|&(_, i)| key(i) == key(run[0].1)) {
            // One position (the usual case): its lowest index comes first.
            for &(_, i) in run {
                first[i as usize] = run[0].1;
            }
            continue;
        }
        group.clear();
        group.extend(run.iter().map(|&(_, i)| (key(i), i)));
        group.sort_unstable();
        for same in group.chunk_by(|a, b| a.0 == b.0) {
            for &(_, i) in same {
                first[i as usize] = same[0].1;
            }
        }
    }
    drop(sorted);
    let mut remap = vec![0u32; positions.len()];
    let mut kept = Vec::new();
    for (i, &f) in first.iter().enumerate() {
        remap[i] = if f as usize == i {
            kept.push(positions[i]);
            kept.len() as u32 - 1
        } else {
            // f < i, so its new index is known.
            remap[f as usize]
        };
    }
    let removed = positions.len() - kept.len();
    if removed > 0 {
        // Out-of-range indices are left for validation to report.
        soup.face_indices.par_iter_mut().for_each(|i| {
            if let Some(&r) = remap.get(*i as usize) {
                *i = r;
            }
        });
        soup.positions = kept;
    }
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
