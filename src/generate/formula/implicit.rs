//! Implicit surfaces `φ(x, y, z) = 0` built as the paper builds its surfaces: sampled on a
//! cubic lattice, each lattice edge that crosses the surface giving one quad (surface nets,
//! the dual of marching cubes). Every cell the surface passes through holds one vertex,
//! started at the mean of its edges' crossings and projected onto φ = 0 by Newton's method
//! along ∇φ; its exact curvature is Goldman's `K = ∇φᵀ adj(H) ∇φ / |∇φ|⁴`.

use glam::DVec3;
use rayon::prelude::*;

use std::ops::RangeInclusive;

use super::{increasing_bounds, Formula, Jet, SurfaceError};
use crate::generate::Surface;
use crate::mesh::QuadMesh;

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
    // φ at every lattice point (values only), slab by slab in parallel.
    let mut value = vec![0.0; m * m * m];
    value
        .par_chunks_mut(m * m)
        .enumerate()
        .for_each(|(k, slab)| {
            for j in 0..m {
                for i in 0..m {
                    let p = point(i, j, k);
                    slab[j * m + i] = phi.eval([p.x, p.y, p.z]);
                }
            }
        });
    if let Some(bad) = value.iter().position(|v| !v.is_finite()) {
        let p = point(bad % m, (bad / m) % m, bad / (m * m));
        return Err(SurfaceError::NotFinite {
            text: text.into(),
            at: [p.x, p.y],
        });
    }
    let outside = |i: usize, j: usize, k: usize| value[at(i, j, k)] >= 0.0;
    // One vertex per cell the surface passes through, slab by slab in parallel; numbered
    // in cell order (k, then j, then i), as a serial sweep would number them.
    const NONE: u32 = u32::MAX;
    let cell = |i: usize, j: usize, k: usize| (k * n + j) * n + i;
    let slabs: Vec<Vec<(usize, DVec3, f64)>> = (0..n)
        .into_par_iter()
        .map(|k| {
            let mut found = Vec::new();
            for j in 0..n {
                for i in 0..n {
                    let corners: [(usize, usize, usize); 8] = std::array::from_fn(|c| {
                        (i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1))
                    });
                    let signs = corners.map(|(a, b, c)| outside(a, b, c));
                    if signs.iter().all(|&s| s) || signs.iter().all(|&s| !s) {
                        continue;
                    }
                    // The mean of the crossings on the cell's twelve edges.
                    let (mut sum, mut count) = (DVec3::ZERO, 0.0);
                    for a in 0..8 {
                        for bit in [1, 2, 4] {
                            let b = a | bit;
                            if b == a || signs[a] == signs[b] {
                                continue;
                            }
                            let (pa, pb) = (corners[a], corners[b]);
                            let (va, vb) =
                                (value[at(pa.0, pa.1, pa.2)], value[at(pb.0, pb.1, pb.2)]);
                            let t = va / (va - vb);
                            let (qa, qb) = (point(pa.0, pa.1, pa.2), point(pb.0, pb.1, pb.2));
                            sum += qa + (qb - qa) * t;
                            count += 1.0;
                        }
                    }
                    let (p, k_exact) = project(&phi, sum / count, step.length());
                    found.push((cell(i, j, k), p, k_exact));
                }
            }
            found
        })
        .collect();
    let mut vertex = vec![NONE; n * n * n];
    let total: usize = slabs.iter().map(Vec::len).sum();
    let mut positions = Vec::with_capacity(total);
    let mut exact = Vec::with_capacity(total);
    for (c, p, k_exact) in slabs.into_iter().flatten() {
        vertex[c] = positions.len() as u32;
        positions.push(p);
        exact.push(k_exact);
    }
    // One quad per lattice edge that crosses the surface, around it through the four cells
    // that share it, counter-clockwise about the direction from inside to outside; slab by
    // slab in parallel, concatenated in order.
    let faces: Vec<[u32; 4]> = (0..m)
        .into_par_iter()
        .flat_map_iter(|k| {
            let mut slab = Vec::new();
            for j in 0..m {
                for i in 0..m {
                    let here = [i, j, k];
                    for axis in 0..3 {
                        let mut there = here;
                        there[axis] += 1;
                        if there[axis] >= m {
                            continue;
                        }
                        let (a, b) = (outside(i, j, k), outside(there[0], there[1], there[2]));
                        if a == b {
                            continue;
                        }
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
            slab
        })
        .collect();
    if faces.is_empty() {
        return Err(SurfaceError::Domain(format!(
            "{text:?} = 0 does not cross the box {x0},{x1},{y0},{y1},{z0},{z1} at this \
             resolution"
        )));
    }
    Ok(Surface {
        name: format!("{text} = 0 in [{x0}, {x1}]×[{y0}, {y1}]×[{z0}, {z1}], {n}³ cells"),
        mesh: QuadMesh { positions, faces },
        exact_gaussian: exact,
    })
}

/// `p` moved onto φ = 0 by Newton's method along ∇φ (at most a cell's diagonal `reach`
/// away; where it does not converge, the start is kept), and Goldman's exact K there.
fn project(phi: &Formula, start: DVec3, reach: f64) -> (DVec3, f64) {
    let jet = |p: DVec3| phi.jet([p.x, p.y, p.z]);
    let mut p = start;
    let mut j: Jet<3> = jet(p);
    for _ in 0..12 {
        let g = DVec3::from_array(j.d);
        let g2 = g.length_squared();
        if !(g2 > 0.0) || !j.is_finite() {
            break;
        }
        let next = p - g * (j.v / g2);
        if next.distance(start) > reach {
            break;
        }
        let done = (next - p).length() <= 1e-15 * (1.0 + p.length());
        p = next;
        j = jet(p);
        if done {
            break;
        }
    }
    (p, goldman(&j))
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
