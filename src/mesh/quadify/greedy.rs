//! The greedy matching of the candidate pairs by score, as locally dominant pairs: first
//! in parallel rounds, then a serial search from where they stopped.

use super::pair::{Options, NONE};
use crate::progress::{checkpoint, Cancelled, Progress, Stage, Ticks};

/// The greedy matching by score (best pair first, each pair taken when both its triangles
/// are free), found without sorting all the pairs: a pair is taken when neither triangle
/// has a better free partner left (a locally dominant pair), which, in an order without
/// ties, picks the pairs going down the sorted list picks.
pub(super) fn greedy(options: &[Options], progress: &dyn Progress) -> Result<Vec<u32>, Cancelled> {
    greedy_with(options, 1 << 14, progress)
}

/// [`greedy`], its parallel rounds running while more than `few` triangles are looking.
fn greedy_with(
    options: &[Options],
    few: usize,
    progress: &dyn Progress,
) -> Result<Vec<u32>, Cancelled> {
    let n = options.len();
    let mut mate = dominant_rounds(options, few, progress)?;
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
    let mut ticks = Ticks::new(n, Stage::Preparing, progress);
    for t0 in 0..n as u32 {
        ticks.at(t0 as usize)?;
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
    Ok(mate)
}

/// The first of [`greedy`]'s pairs, found in parallel rounds: in each, every free triangle
/// names its best free partner, and two that name each other are matched — a locally
/// dominant pair, so one the greedy matching takes. The rounds stop when one leaves more
/// than seven eighths of the triangles still looking, or `few` are left, and the serial
/// search finishes from the pairs they found. Each triangle's mate (or [`NONE`]).
fn dominant_rounds(
    options: &[Options],
    few: usize,
    progress: &dyn Progress,
) -> Result<Vec<u32>, Cancelled> {
    use rayon::prelude::*;
    use std::sync::atomic::{AtomicU32, Ordering::Relaxed};
    let n = options.len();
    let mate: Vec<AtomicU32> = (0..n)
        .into_par_iter()
        .map(|_| AtomicU32::new(NONE))
        .collect();
    let best: Vec<AtomicU32> = (0..n)
        .into_par_iter()
        .map(|_| AtomicU32::new(NONE))
        .collect();
    // The free triangles that had a free partner at the last round.
    let mut looking: Vec<u32> = (0..n as u32)
        .into_par_iter()
        .filter(|&t| options[t as usize].len > 0)
        .collect();
    while looking.len() > few {
        checkpoint(progress)?;
        // Mates are only written after every best is read, bests only read after all are
        // written: each step is a parallel loop of its own.
        looking.par_iter().for_each(|&t| {
            let free = options[t as usize]
                .others()
                .iter()
                .find(|&&u| mate[u as usize].load(Relaxed) == NONE);
            best[t as usize].store(free.copied().unwrap_or(NONE), Relaxed);
        });
        looking.par_iter().for_each(|&t| {
            let u = best[t as usize].load(Relaxed);
            if u != NONE && best[u as usize].load(Relaxed) == t {
                mate[t as usize].store(u, Relaxed);
            }
        });
        let before = looking.len();
        // A triangle with no free partner never has one again: partners only get matched.
        looking = looking
            .into_par_iter()
            .filter(|&t| {
                mate[t as usize].load(Relaxed) == NONE && best[t as usize].load(Relaxed) != NONE
            })
            .collect();
        if looking.len() > before - before / 8 {
            break;
        }
    }
    Ok(mate.into_par_iter().map(AtomicU32::into_inner).collect())
}

#[cfg(test)]
mod tests {
    use super::super::pair::{candidates, options_of, Candidate};
    use super::*;
    use crate::generate::irregular::delaunay_sphere_soup;
    use crate::mesh::PolygonSoup;
    use crate::progress::Silent;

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

    /// The locally dominant pairs are the sorted list's greedy matching, pair for pair,
    /// found serially, in parallel rounds, or both: on random Delaunay spheres with holes
    /// (every score distinct) and on split grids, where the scores tie and the triangles'
    /// numbers decide.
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
            let (candidates, _) = candidates(soup, &soup.sorted_edges(), &Silent).unwrap();
            assert!(!candidates.is_empty());
            let options = options_of(
                soup.num_faces(),
                &candidates,
                &super::super::order::Order::identity(),
            );
            let by_list = greedy_by_the_sorted_list(soup.num_faces(), &candidates);
            assert_eq!(greedy(&options, &Silent).unwrap(), by_list);
            // With the parallel rounds for as long as they match many (and with none).
            assert_eq!(greedy_with(&options, 0, &Silent).unwrap(), by_list);
            assert_eq!(greedy_with(&options, usize::MAX, &Silent).unwrap(), by_list);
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
