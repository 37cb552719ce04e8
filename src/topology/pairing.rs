//! Half-edges paired into twins (by a counting sort of their vertices) and faces flipped
//! until every edge is used once in each direction.

use std::collections::VecDeque;

use rayon::prelude::*;

use super::{HalfedgeId, TopologyError, NONE};

/// Each half-edge's partner on its edge.
pub(super) struct Pairing {
    /// For each half-edge, the other half-edge on the same edge (or `NONE`).
    pub(super) partner: Vec<u32>,
    /// Number of pairs that use their edge in the same direction.
    pub(super) same_direction: usize,
}

/// Pairs half-edges that join the same two vertices: a stable counting sort by the smaller
/// vertex, then a match on the larger one within each (small) bucket. O(half-edges), no
/// hashing. In parallel ([`crate::buckets`]: the buckets hold the half-edges in increasing
/// order, as a serial sort would give them), and the buckets are matched in parallel
/// ranges of vertices; a fault is the one at the lowest vertex, as serially.
pub(super) fn pair_halfedges(
    faces: &[[u32; 4]],
    num_vertices: usize,
) -> Result<Pairing, TopologyError> {
    use std::sync::atomic::{AtomicU32, Ordering::Relaxed};
    let nh = faces.len() * 4;
    // The vertex half-edge h starts at (its face's corner h mod 4).
    let tail = |h: usize| faces[h / 4][h % 4];
    // Each item by the smaller vertex, stored as the larger vertex (high 32 bits) and the
    // half-edge (`build` refused more than u32::MAX / 4 faces, so the half-edges fit).
    // A face at a time: its four corners read once for its four half-edges.
    let Some(buckets) = crate::buckets::bucket_sort::<4>(faces.len(), num_vertices, |f| {
        let c = faces[f];
        std::array::from_fn(|k| {
            let (a, b) = (c[k], c[(k + 1) % 4]);
            (a.min(b), (a.max(b) as u64) << 32 | (4 * f + k) as u64)
        })
    }) else {
        return Err(TopologyError::TooLarge {
            count: faces.len(),
            limit: (u32::MAX / 4) as usize - 1,
        });
    };
    let partner: Vec<AtomicU32> = (0..nh)
        .into_par_iter()
        .map(|_| AtomicU32::new(NONE))
        .collect();
    let chunk = num_vertices
        .div_ceil(4 * rayon::current_num_threads())
        .max(4096);
    let matched: Vec<Result<usize, TopologyError>> = (0..num_vertices.div_ceil(chunk))
        .into_par_iter()
        .map(|c| {
            let mut same_direction = 0;
            let mut bucket: Vec<u64> = Vec::new();
            for v in c * chunk..((c + 1) * chunk).min(num_vertices) {
                let here = buckets.bucket(v);
                if here.len() < 2 {
                    continue;
                }
                bucket.clear();
                bucket.extend_from_slice(here);
                bucket.sort_unstable();
                // One run per edge from v to a higher vertex.
                for run in bucket.chunk_by(|x, y| x >> 32 == y >> 32) {
                    let half = |i: usize| run[i] as u32;
                    match run.len() {
                        1 => {}
                        2 => {
                            let (h1, h2) = (half(0), half(1));
                            partner[h1 as usize].store(h2, Relaxed);
                            partner[h2 as usize].store(h1, Relaxed);
                            if tail(h1 as usize) == tail(h2 as usize) {
                                same_direction += 1;
                            }
                        }
                        _ => {
                            return Err(TopologyError::NonManifoldEdge {
                                a: v as u32,
                                b: (run[0] >> 32) as u32,
                                faces: (0..run.len())
                                    .map(|i| HalfedgeId(half(i)).face().index())
                                    .collect(),
                            })
                        }
                    }
                }
            }
            Ok(same_direction)
        })
        .collect();
    let mut same_direction = 0;
    for m in matched {
        same_direction += m?;
    }
    Ok(Pairing {
        partner: partner.into_iter().map(AtomicU32::into_inner).collect(),
        same_direction,
    })
}

/// Flips faces so that every edge is used once in each direction; in each component the
/// winding most faces already have is kept. Returns the number of faces flipped.
pub(super) fn reorient(faces: &mut [[u32; 4]], pairing: &Pairing) -> Result<usize, TopologyError> {
    let n = faces.len();
    let mut flip: Vec<Option<bool>> = vec![None; n];
    let mut queue = VecDeque::new();
    let mut flipped_total = 0;
    for seed in 0..n {
        if flip[seed].is_some() {
            continue;
        }
        let mut members = vec![seed];
        flip[seed] = Some(false);
        queue.push_back(seed);
        while let Some(f) = queue.pop_front() {
            let ff = flip[f].unwrap_or(false);
            for k in 0..4 {
                let h = f * 4 + k;
                let p = pairing.partner[h];
                if p == NONE {
                    continue;
                }
                let g = HalfedgeId(p).face().index();
                let same = faces[f][k] == faces[g][HalfedgeId(p).local()];
                let want = ff ^ same;
                match flip[g] {
                    None => {
                        flip[g] = Some(want);
                        members.push(g);
                        queue.push_back(g);
                    }
                    Some(have) if have != want => {
                        return Err(TopologyError::NonOrientable {
                            face: f,
                            other: g,
                            a: faces[f][k],
                            b: faces[f][(k + 1) % 4],
                        })
                    }
                    Some(_) => {}
                }
            }
        }
        let flipped = members.iter().filter(|&&f| flip[f] == Some(true)).count();
        let invert = 2 * flipped > members.len();
        for &f in &members {
            if (flip[f] == Some(true)) != invert {
                let [a, b, c, d] = faces[f];
                faces[f] = [a, d, c, b];
                flipped_total += 1;
            }
        }
    }
    Ok(flipped_total)
}
