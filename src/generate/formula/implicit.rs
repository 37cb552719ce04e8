//! Implicit surfaces `φ(x, y, z) = 0` built as the paper builds its surfaces: sampled on a
//! cubic lattice, each lattice edge that crosses the surface giving one quad (surface nets,
//! the dual of marching cubes). Every cell the surface passes through holds one vertex,
//! started at the mean of its edges' crossings and projected onto φ = 0 by Newton's method
//! along ∇φ; its exact curvature is Goldman's `K = ∇φᵀ adj(H) ∇φ / |∇φ|⁴`.

use glam::DVec3;
use rayon::prelude::*;

use std::ops::RangeInclusive;

use super::lanes::{LaneScratch, Lanes};
use super::{increasing_bounds, Formula, Jet, Portion, SurfaceError};
use crate::generate::Surface;
use crate::mesh::QuadMesh;
use crate::progress::{Progress, Silent};

/// The most lattice cells per side of the box.
pub const MAX_CELLS: usize = 512;

/// The lattice cells per side of the box an implicit surface may take.
pub const CELLS: RangeInclusive<usize> = 2..=MAX_CELLS;

/// The surface `φ = 0` of the formula `text` in x, y, z, in `bbox` = `[x0, x1, y0, y1, z0,
/// z1]` divided into `cells` lattice cells per side. A lattice point exactly on the surface
/// counts as outside (φ ≥ 0), so no crossing is lost or doubled. Quads are wound so that
/// their normals point towards φ > 0. Where the surface leaves the box the mesh has a
/// boundary; the lattice's non-manifold configurations are left to the repairs every mesh
/// goes through.
pub fn implicit(text: &str, bbox: [f64; 6], cells: usize) -> Result<Surface, SurfaceError> {
    implicit_with(text, bbox, cells, &Silent)
}

/// [`implicit`], reporting [`Stage::Sampling`](crate::progress::Stage::Sampling) slab by
/// slab of the lattice and stopping when cancelled.
pub fn implicit_with(
    text: &str,
    bbox: [f64; 6],
    cells: usize,
    progress: &dyn Progress,
) -> Result<Surface, SurfaceError> {
    implicit_timed(text, bbox, cells, progress).map(|(surface, _)| surface)
}

/// Where the time of [`implicit`] goes, in seconds.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LatticeSeconds {
    /// φ at every lattice point, and each point's side.
    pub values: f64,
    /// The cells the surface passes through, their vertices projected onto it with their
    /// exact K.
    pub vertices: f64,
    /// The quads around the crossing lattice edges.
    pub quads: f64,
}

/// [`implicit_with`], with the time of each of its stages.
pub fn implicit_timed(
    text: &str,
    bbox: [f64; 6],
    cells: usize,
    progress: &dyn Progress,
) -> Result<(Surface, LatticeSeconds), SurfaceError> {
    let mut seconds = LatticeSeconds::default();
    let mut clock = std::time::Instant::now();
    let mut lap = |into: &mut f64| {
        *into = clock.elapsed().as_secs_f64();
        clock = std::time::Instant::now();
    };
    let [x0, x1, y0, y1, z0, z1] = bbox;
    if !increasing_bounds(&bbox) {
        return Err(SurfaceError::Domain(format!(
            "box {x0},{x1},{y0},{y1},{z0},{z1}: expected finite bounds, each low below its high"
        )));
    }
    if !CELLS.contains(&cells) {
        return Err(SurfaceError::Domain(format!(
            "resolution {cells}: expected 2 to {MAX_CELLS} lattice cells per side"
        )));
    }
    let phi = Formula::parse(text, &["x", "y", "z"])?;
    let n = cells;
    let m = n + 1; // lattice points per side
    let lo = DVec3::new(x0, y0, z0);
    let step = DVec3::new(x1 - x0, y1 - y0, z1 - z0) / n as f64;
    let point = |i: usize, j: usize, k: usize| lo + step * DVec3::new(i as f64, j as f64, k as f64);
    let at = |i: usize, j: usize, k: usize| (k * m + j) * m + i;
    // φ at every lattice point (values only), slab by slab in parallel and row by row
    // along x (what does not involve x once per row, what involves x alone once).
    let xs: Vec<f64> = (0..m).map(|i| point(i, 0, 0).x).collect();
    let rows = phi.rows(&xs);
    let mut value = vec![0.0; m * m * m];
    let portion = Portion::new(progress, m, 0.0, 0.25);
    value.par_chunks_mut(m * m).enumerate().for_each_init(
        || rows.scratch(),
        |scratch, (k, slab)| {
            if portion.stop() {
                return;
            }
            for (j, row) in slab.chunks_mut(m).enumerate() {
                let p = point(0, j, k);
                rows.run(m, &[p.x, p.y, p.z], &[], scratch, row);
            }
            portion.piece_done();
        },
    );
    portion.finish()?;
    if let Some(bad) = value.iter().position(|v| !v.is_finite()) {
        let p = point(bad % m, (bad / m) % m, bad / (m * m));
        return Err(SurfaceError::NotFinite {
            text: text.into(),
            at: [p.x, p.y],
        });
    }
    // Which side each lattice point is on (1: outside, φ ≥ 0), a byte each.
    let mut outside = vec![0u8; m * m * m];
    outside
        .par_chunks_mut(m * m)
        .zip(value.par_chunks(m * m))
        .for_each(|(o, v)| {
            o.iter_mut()
                .zip(v)
                .for_each(|(o, &v)| *o = u8::from(v >= 0.0))
        });
    lap(&mut seconds.values);
    // The sides of the points of the row (j, k).
    let row = |j: usize, k: usize| &outside[at(0, j, k)..][..m];
    // One vertex per cell the surface passes through, slab by slab in parallel; numbered
    // in cell order (k, then j, then i), as a serial sweep would number them.
    const NONE: u32 = u32::MAX;
    let cell = |i: usize, j: usize, k: usize| (k * n + j) * n + i;
    // Corner c of a cell is (i + c & 1, j + (c >> 1) & 1, k + c >> 2); its offset from the
    // cell's first corner.
    let corner: [usize; 8] = std::array::from_fn(|c| at(c & 1, (c >> 1) & 1, c >> 2));
    let newton = Newton::new(&phi, step.length());
    let portion = Portion::new(progress, n, 0.25, 0.9);
    let slabs: Vec<Vec<(usize, DVec3, f64)>> = (0..n)
        .into_par_iter()
        .map_init(
            || newton.scratch(),
            |scratch, k| {
                let (mut cells, mut starts) = (Vec::new(), Vec::new());
                if portion.stop() {
                    return Vec::new();
                }
                // Per point of a row, the sides of its four corners at (j, k), (j + 1, k),
                // (j, k + 1), (j + 1, k + 1) as the bits 0, 2, 4, 6 of a cell's corner code.
                let mut column = vec![0u8; m];
                for j in 0..n {
                    let rows = [row(j, k), row(j + 1, k), row(j, k + 1), row(j + 1, k + 1)];
                    for (i, c) in column.iter_mut().enumerate() {
                        *c = rows[0][i] | rows[1][i] << 2 | rows[2][i] << 4 | rows[3][i] << 6;
                    }
                    for i in 0..n {
                        let code = column[i] | column[i + 1] << 1;
                        if code == 0 || code == 0xff {
                            continue;
                        }
                        let base = at(i, j, k);
                        let sign = |c: usize| code >> c & 1;
                        // The mean of the crossings on the cell's twelve edges.
                        let (mut sum, mut count) = (DVec3::ZERO, 0.0);
                        for a in 0..8 {
                            for bit in [1, 2, 4] {
                                let b = a | bit;
                                if b == a || sign(a) == sign(b) {
                                    continue;
                                }
                                let (va, vb) = (value[base + corner[a]], value[base + corner[b]]);
                                let t = va / (va - vb);
                                let q =
                                    |c: usize| point(i + (c & 1), j + (c >> 1 & 1), k + (c >> 2));
                                let (qa, qb) = (q(a), q(b));
                                sum += qa + (qb - qa) * t;
                                count += 1.0;
                            }
                        }
                        cells.push(cell(i, j, k));
                        starts.push(sum / count);
                    }
                }
                let projected = newton.project(&starts, scratch);
                portion.piece_done();
                cells
                    .into_iter()
                    .zip(projected)
                    .map(|(c, (p, k))| (c, p, k))
                    .collect()
            },
        )
        .collect();
    portion.finish()?;
    drop(value); // the quads need only the sides
    let mut vertex = vec![NONE; n * n * n];
    let total: usize = slabs.iter().map(Vec::len).sum();
    let mut positions = Vec::with_capacity(total);
    let mut exact = Vec::with_capacity(total);
    for (c, p, k_exact) in slabs.into_iter().flatten() {
        vertex[c] = positions.len() as u32;
        positions.push(p);
        exact.push(k_exact);
    }
    lap(&mut seconds.vertices);
    // One quad per lattice edge that crosses the surface, around it through the four cells
    // that share it, counter-clockwise about the direction from inside to outside; slab by
    // slab in parallel, concatenated in order.
    let portion = Portion::new(progress, m, 0.9, 1.0);
    let faces: Vec<[u32; 4]> = (0..m)
        .into_par_iter()
        .flat_map_iter(|k| {
            let mut slab = Vec::new();
            if portion.stop() {
                return slab;
            }
            // Per point of a row, bit a: the lattice edge from it along axis a crosses.
            let mut crossing = vec![0u8; m];
            for j in 0..m {
                let here = row(j, k);
                crossing.fill(0);
                for (c, w) in crossing.iter_mut().zip(here.windows(2)) {
                    *c = u8::from(w[0] != w[1]);
                }
                for (axis, there) in [
                    (1, (j + 1 < m).then(|| row(j + 1, k))),
                    (2, (k + 1 < m).then(|| row(j, k + 1))),
                ] {
                    let Some(there) = there else { continue };
                    for ((c, a), b) in crossing.iter_mut().zip(here).zip(there) {
                        *c |= u8::from(a != b) << axis;
                    }
                }
                for (i, &edges) in crossing.iter().enumerate() {
                    if edges == 0 {
                        continue;
                    }
                    let here = [i, j, k];
                    for axis in 0..3 {
                        if edges >> axis & 1 == 0 {
                            continue;
                        }
                        let a = outside[at(i, j, k)] == 1;
                        let b = !a;
                        // The two other axes, in the cyclic order that makes (b, c, axis)
                        // right-handed.
                        let (ab, ac) = ((axis + 1) % 3, (axis + 2) % 3);
                        let around = [(-1i64, -1i64), (0, -1), (0, 0), (-1, 0)];
                        let mut q = [NONE; 4];
                        let all = around.iter().zip(&mut q).all(|(&(db, dc), slot)| {
                            let mut c = here.map(|x| x as i64);
                            c[ab] += db;
                            c[ac] += dc;
                            if c.iter().any(|&x| x < 0 || x >= n as i64) {
                                return false;
                            }
                            *slot = vertex[cell(c[0] as usize, c[1] as usize, c[2] as usize)];
                            *slot != NONE
                        });
                        if !all {
                            continue; // the surface leaves the box here
                        }
                        // Inside → outside along +axis: counter-clockwise about +axis.
                        slab.push(if !a && b { q } else { [q[0], q[3], q[2], q[1]] });
                    }
                }
            }
            portion.piece_done();
            slab
        })
        .collect();
    portion.finish()?;
    if faces.is_empty() {
        return Err(SurfaceError::Domain(format!(
            "{text:?} = 0 does not cross the box {x0},{x1},{y0},{y1},{z0},{z1} at this \
             resolution"
        )));
    }
    lap(&mut seconds.quads);
    let surface = Surface {
        name: format!("{text} = 0 in [{x0}, {x1}]×[{y0}, {y1}]×[{z0}, {z1}], {n}³ cells"),
        mesh: QuadMesh { positions, faces },
        exact_gaussian: exact,
    };
    Ok((surface, seconds))
}

/// How many points [`Newton`] takes at a time.
const BATCH: usize = 128;

/// Points moved onto φ = 0 by Newton's method along ∇φ, a batch at a time, with Goldman's
/// exact K where they end. A point stops where a step would take it further than a cell's
/// diagonal `reach` from its start, where the gradient vanishes or is not finite, after a
/// step below 1e-15 of its distance from the origin (plus one), or after 12 steps. The steps take first derivatives only; the second
/// are taken once, where the steps end. Every point takes the steps it would take alone.
struct Newton<'f> {
    first: Lanes<'f, Jet<3, 0>>,
    full: Lanes<'f, Jet<3>>,
    reach: f64,
}

/// One thread's scratch space for [`Newton`].
struct NewtonScratch {
    first: LaneScratch<Jet<3, 0>>,
    full: LaneScratch<Jet<3>>,
}

impl<'f> Newton<'f> {
    fn new(phi: &'f Formula, reach: f64) -> Self {
        Newton {
            first: phi.lanes(BATCH),
            full: phi.lanes(BATCH),
            reach,
        }
    }

    fn scratch(&self) -> NewtonScratch {
        NewtonScratch {
            first: self.first.scratch(),
            full: self.full.scratch(),
        }
    }

    /// Each start projected, with the exact K where it ends.
    fn project(&self, starts: &[DVec3], scratch: &mut NewtonScratch) -> Vec<(DVec3, f64)> {
        let mut out = Vec::with_capacity(starts.len());
        for chunk in starts.chunks(BATCH) {
            let mut p = chunk.to_vec();
            let mut active: Vec<usize> = (0..chunk.len()).collect();
            let mut j = vec![Jet::constant(0.0); BATCH];
            // At most 12 steps, each from the jet where the point is.
            for _ in 0..12 {
                // The jets where the points still moving are, in the order of `active`.
                jets_at(&self.first, &active, &p, &mut scratch.first, &mut j);
                let mut n = 0;
                active.retain(|&i| {
                    let j = j[n];
                    n += 1;
                    let g = DVec3::from_array(j.d);
                    let g2 = g.length_squared();
                    if !(g2 > 0.0) || !j.is_finite() {
                        return false;
                    }
                    let next = p[i] - g * (j.v / g2);
                    if next.distance(chunk[i]) > self.reach {
                        return false;
                    }
                    let done = (next - p[i]).length() <= 1e-15 * (1.0 + p[i].length());
                    p[i] = next;
                    !done
                });
                if active.is_empty() {
                    break;
                }
            }
            let all: Vec<usize> = (0..chunk.len()).collect();
            let mut full = vec![Jet::constant(0.0); BATCH];
            jets_at(&self.full, &all, &p, &mut scratch.full, &mut full);
            out.extend(p.iter().zip(&full).map(|(&q, jet)| (q, goldman(jet))));
        }
        out
    }
}

/// The jets of the formula at the points `p[i]` for the `i` in `which`, into `out`.
fn jets_at<const M: usize>(
    lanes: &Lanes<'_, Jet<3, M>>,
    which: &[usize],
    p: &[DVec3],
    scratch: &mut LaneScratch<Jet<3, M>>,
    out: &mut [Jet<3, M>],
) {
    let mut xyz = [[0.0; BATCH]; 3];
    for (n, &i) in which.iter().enumerate() {
        for (axis, lane) in xyz.iter_mut().enumerate() {
            lane[n] = p[i][axis];
        }
    }
    let [x, y, z] = &xyz;
    lanes.run(which.len(), &[0.0; 3], &[x, y, z], scratch, out);
}

/// Goldman's Gaussian curvature of a level set: `∇φᵀ adj(H) ∇φ / |∇φ|⁴`.
fn goldman(j: &Jet<3>) -> f64 {
    let g = j.d;
    let h = j.h;
    // The adjugate of the symmetric Hessian.
    let adj = [
        [
            h[1][1] * h[2][2] - h[1][2] * h[2][1],
            h[0][2] * h[2][1] - h[0][1] * h[2][2],
            h[0][1] * h[1][2] - h[0][2] * h[1][1],
        ],
        [
            h[1][2] * h[2][0] - h[1][0] * h[2][2],
            h[0][0] * h[2][2] - h[0][2] * h[2][0],
            h[0][2] * h[1][0] - h[0][0] * h[1][2],
        ],
        [
            h[1][0] * h[2][1] - h[1][1] * h[2][0],
            h[0][1] * h[2][0] - h[0][0] * h[2][1],
            h[0][0] * h[1][1] - h[0][1] * h[1][0],
        ],
    ];
    let mut num = 0.0;
    for a in 0..3 {
        for b in 0..3 {
            num += g[a] * adj[a][b] * g[b];
        }
    }
    let g2 = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
    num / (g2 * g2)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gravity::Method;
    use crate::pipeline::{Options, Pipeline};
    use crate::progress::Silent;
    use crate::topology::Topology;

    /// χ, and the holonomy method's Σ Φ_v / 2π, of a lattice surface.
    fn chi_and_total(s: &Surface) -> (i64, f64) {
        let topo = Topology::build(&s.mesh).unwrap();
        assert!(topo.is_closed(), "{}", s.name);
        let mut p = Pipeline::new(s.mesh.clone());
        let out = p
            .run(
                Options {
                    method: Method::Holonomy,
                    ..Options::default()
                },
                &Silent,
            )
            .unwrap();
        let total = out.curvature.summary().total_over_2pi.unwrap();
        (topo.euler_characteristic(), total)
    }

    #[test]
    fn the_lattice_sphere_and_torus_are_closed_with_their_euler_characteristic() {
        let b = [-1.5, 1.5, -1.5, 1.5, -1.5, 1.5];
        let sphere = implicit("x^2 + y^2 + z^2 - 1", b, 20).unwrap();
        let (chi, total) = chi_and_total(&sphere);
        assert_eq!(chi, 2);
        assert!((total - 2.0).abs() < 1e-12, "Σ Φ_v / 2π = {total}");
        // Every vertex on the unit sphere, where Goldman gives K = 1 exactly.
        for (p, k) in sphere.mesh.positions.iter().zip(&sphere.exact_gaussian) {
            assert!((p.length() - 1.0).abs() < 1e-13, "{p}");
            assert!((k - 1.0).abs() < 1e-12, "{k}");
        }
        let torus = implicit("(sqrt(x^2 + y^2) - 1)^2 + z^2 - 0.25", b, 32).unwrap();
        let (chi, total) = chi_and_total(&torus);
        assert_eq!(chi, 0);
        assert!(total.abs() < 1e-12, "Σ Φ_v / 2π = {total}");
        // Goldman's K against the torus's own: cos v / (r (R + r cos v)), R = 1, r = 1/2.
        for (p, k) in torus.mesh.positions.iter().zip(&torus.exact_gaussian) {
            let rho = (p.x * p.x + p.y * p.y).sqrt();
            let cos_v = (rho - 1.0) / 0.5;
            let want = cos_v / (0.5 * (1.0 + 0.5 * cos_v));
            assert!((k - want).abs() < 1e-9, "{k} vs {want} at {p}");
        }
    }

    #[test]
    fn a_surface_missing_the_box_or_a_bad_box_is_refused() {
        let b = [-1.0, 1.0, -1.0, 1.0, -1.0, 1.0];
        assert!(implicit("x^2 + y^2 + z^2 + 1", b, 8).is_err());
        assert!(implicit("x", [1.0, -1.0, 0.0, 1.0, 0.0, 1.0], 8).is_err());
        assert!(implicit("x", b, 1).is_err());
        // A plane through lattice points (φ = 0 exactly on them) is still one sheet.
        let plane = implicit("z", b, 4).unwrap();
        assert_eq!(plane.mesh.faces.len(), 3 * 3);
    }
}
