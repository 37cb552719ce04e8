//! Irregular test families with exact curvature (issue 12): the meshes users have, not
//! lattices. Each is seeded and deterministic.
//!
//! * **Delaunay families** — random points on a sphere, a spherical cap, an ellipsoid, a
//!   bumpy torus or the peaks square, Delaunay-triangulated, then every triangle split into
//!   three quads through its edge midpoints and centroid, the new points placed **on the
//!   exact surface** (so every vertex has an exact K). Vertices of valence 3 (centroids),
//!   4 (midpoints) and 3–12 (the random points, their Delaunay valence) and skewed,
//!   non-planar cells everywhere: what our quad conversion makes of any triangle mesh.
//! * **Jittered grids** — the cube-sphere and the torus grid with every vertex moved by up
//!   to ±25 % of the spacing along the surface: valence 4, irregular shapes.
//!
//! The quad-dominant remesh with valence 3 and 5 singularities is in [`super::remesh`].
//!
//! Delaunay on the sphere: stereographic projection maps circles to circles, so the planar
//! Delaunay triangulation of the projected points is the spherical one; the projection
//! pole is itself a sample point, joined to the planar hull afterwards. The torus is
//! triangulated periodically in its (u R, v r) parameter plane (nine tiled copies, keeping
//! the triangles whose centroid lies in the fundamental cell).

use std::collections::HashMap;
use std::f64::consts::{PI, TAU};

use glam::{DVec2, DVec3};

use super::{cube_sphere, parametric_gaussian, peaks_jet, Jet, Surface};
use crate::mesh::{PolygonSoup, QuadMesh};

/// A small deterministic random generator (SplitMix64): the families must be the same on
/// every machine and every run for a given seed.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    /// A generator started from `seed`.
    pub fn new(seed: u64) -> Rng {
        Rng(seed ^ 0x5eed_cafe_f00d_d00d)
    }
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
    /// Uniform on the unit sphere.
    pub fn on_sphere(&mut self) -> DVec3 {
        let z = 2.0 * self.uniform() - 1.0;
        let phi = TAU * self.uniform();
        let r = (1.0 - z * z).max(0.0).sqrt();
        DVec3::new(r * phi.cos(), r * phi.sin(), z)
    }
}

/// A triangle of the base domain; each corner is a point index and its base coordinate
/// (unwrapped across a periodic domain's seams).
type BaseTriangle = [(u32, DVec3); 3];

/// Triangles on a base domain (the unit sphere, or a plane with coordinates (x, y, 0)) and
/// how to place a new point there from the mean of base coordinates.
struct Base {
    points: Vec<DVec3>,
    triangles: Vec<BaseTriangle>,
    /// Maps a mean of base coordinates back onto the base (sphere: normalise; periodic
    /// plane: wrap into the fundamental cell).
    settle: fn(DVec3, DVec2) -> DVec3,
    period: DVec2,
}

fn settle_sphere(p: DVec3, _: DVec2) -> DVec3 {
    p.normalize()
}

fn settle_plane(p: DVec3, period: DVec2) -> DVec3 {
    if period.x > 0.0 {
        DVec3::new(p.x.rem_euclid(period.x), p.y.rem_euclid(period.y), 0.0)
    } else {
        p
    }
}

/// Planar Delaunay triangles, anticlockwise.
fn planar_delaunay(points: &[DVec2]) -> (Vec<[u32; 3]>, Vec<usize>) {
    let input: Vec<delaunator::Point> = points
        .iter()
        .map(|p| delaunator::Point { x: p.x, y: p.y })
        .collect();
    let t = delaunator::triangulate(&input);
    let tris = t
        .triangles
        .chunks_exact(3)
        .map(|c| {
            let [a, b, c] = [c[0], c[1], c[2]];
            let area = (points[b] - points[a]).perp_dot(points[c] - points[a]);
            if area > 0.0 {
                [a as u32, b as u32, c as u32]
            } else {
                [a as u32, c as u32, b as u32]
            }
        })
        .collect();
    (tris, t.hull)
}

/// Delaunay triangles of points on the unit sphere; `points[0]` is the projection pole
/// and must not coincide with another point. Wound anticlockwise seen from outside.
fn sphere_delaunay(points: &[DVec3]) -> Vec<[u32; 3]> {
    let pole = points[0];
    // A frame with the pole as +z: stereographic projection from it.
    let (e1, e2) = pole.any_orthonormal_pair();
    let projected: Vec<DVec2> = points[1..]
        .iter()
        .map(|p| {
            let d = 1.0 - p.dot(pole);
            DVec2::new(p.dot(e1), p.dot(e2)) / d
        })
        .collect();
    let (tris, hull) = planar_delaunay(&projected);
    let mut out: Vec<[u32; 3]> = tris.iter().map(|t| t.map(|i| i + 1)).collect();
    // Stereographic projection keeps orientation (up to one global flip): the planar
    // triangles are anticlockwise, and the fan to the pole crosses each hull edge the
    // other way from the triangle inside it (b → a for an anticlockwise hull a → b).
    let hull_area: f64 = (0..hull.len())
        .map(|i| projected[hull[i]].perp_dot(projected[hull[(i + 1) % hull.len()]]))
        .sum();
    for i in 0..hull.len() {
        let (a, b) = (hull[i] as u32 + 1, hull[(i + 1) % hull.len()] as u32 + 1);
        out.push(if hull_area > 0.0 {
            [0, b, a]
        } else {
            [0, a, b]
        });
    }
    // One global orientation, outward: the sign of Σ (b − a) × (c − a) · (a + b + c).
    let outward: f64 = out
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| points[i as usize]);
            (b - a).cross(c - a).dot(a + b + c)
        })
        .sum();
    if outward < 0.0 {
        for t in &mut out {
            t.swap(1, 2);
        }
    }
    out
}

/// Splits every base triangle into three quads through its edge midpoints and centroid
/// and maps all points onto the surface with `map` (position and exact K).
fn split_onto(name: String, base: &Base, map: &dyn Fn(DVec3) -> (DVec3, f64)) -> Surface {
    let mut points = base.points.clone();
    // An edge is its two points and, on a periodic domain, which image of the second it
    // reaches (with few points two edges can join the same pair across the seam).
    let mut midpoint: HashMap<(u32, u32, i64, i64), u32> = HashMap::new();
    let mut faces = Vec::with_capacity(3 * base.triangles.len());
    for tri in &base.triangles {
        let mut mid = |i: usize, j: usize, points: &mut Vec<DVec3>| -> u32 {
            let (a, b) = if tri[i].0 < tri[j].0 {
                (tri[i], tri[j])
            } else {
                (tri[j], tri[i])
            };
            let image = (b.1 - a.1) - (base.points[b.0 as usize] - base.points[a.0 as usize]);
            let cell = |d: f64, p: f64| if p > 0.0 { (d / p).round() as i64 } else { 0 };
            let key = (
                a.0,
                b.0,
                cell(image.x, base.period.x),
                cell(image.y, base.period.y),
            );
            *midpoint.entry(key).or_insert_with(|| {
                points.push((base.settle)((a.1 + b.1) * 0.5, base.period));
                (points.len() - 1) as u32
            })
        };
        let m01 = mid(0, 1, &mut points);
        let m12 = mid(1, 2, &mut points);
        let m20 = mid(2, 0, &mut points);
        points.push((base.settle)(
            (tri[0].1 + tri[1].1 + tri[2].1) / 3.0,
            base.period,
        ));
        let g = (points.len() - 1) as u32;
        let [a, b, c] = tri.map(|c| c.0);
        faces.push([a, m01, g, m20]);
        faces.push([b, m12, g, m01]);
        faces.push([c, m20, g, m12]);
    }
    let (positions, exact_gaussian) = points.iter().map(|&p| map(p)).unzip();
    Surface {
        name,
        mesh: QuadMesh { positions, faces },
        exact_gaussian,
    }
}

fn sphere_base(points: Vec<DVec3>) -> Base {
    let triangles = sphere_delaunay(&points)
        .into_iter()
        .map(|t| t.map(|i| (i, points[i as usize])))
        .collect();
    Base {
        points,
        triangles,
        settle: settle_sphere,
        period: DVec2::ZERO,
    }
}

/// `n` random points on the unit sphere (at least 4).
fn random_sphere_points(n: usize, seed: u64) -> Vec<DVec3> {
    let mut rng = Rng::new(seed);
    (0..n.max(4)).map(|_| rng.on_sphere()).collect()
}

/// The Delaunay triangles of `n` random points on the sphere of radius `r`, wound outward,
/// as a polygon soup — the input a triangle-mesh user has; K = 1/r² everywhere.
pub fn delaunay_sphere_soup(r: f64, n: usize, seed: u64) -> PolygonSoup {
    let points = random_sphere_points(n, seed);
    let mut soup = PolygonSoup::new();
    for t in sphere_delaunay(&points) {
        soup.push_face(&t);
    }
    soup.positions = points.iter().map(|p| *p * r).collect();
    soup
}

/// Sphere of radius `r` from `n` random points: 3 (2n − 4) quads. K = 1/r².
pub fn delaunay_sphere(r: f64, n: usize, seed: u64) -> Surface {
    let base = sphere_base(random_sphere_points(n, seed));
    split_onto(
        format!("delaunay-sphere r={r} N={} seed={seed}", n.max(4)),
        &base,
        &|p| (p * r, 1.0 / (r * r)),
    )
}

/// Ellipsoid with semi-axes `axes` from `n` random points on the sphere, stretched (so its
/// triangles are stretched too): `K = 1 / (a²b²c² (x²/a⁴ + y²/b⁴ + z²/c⁴)²)`.
pub fn delaunay_ellipsoid(axes: DVec3, n: usize, seed: u64) -> Surface {
    let base = sphere_base(random_sphere_points(n, seed));
    let (a, b, c) = (axes.x, axes.y, axes.z);
    split_onto(
        format!("delaunay-ellipsoid {a}x{b}x{c} N={} seed={seed}", n.max(4)),
        &base,
        &|p| {
            let x = p * axes;
            let s = x.x * x.x / a.powi(4) + x.y * x.y / b.powi(4) + x.z * x.z / c.powi(4);
            (x, 1.0 / (a * a * b * b * c * c * s * s))
        },
    )
}

/// The number of boundary points of a cap or square with `n` interior points.
fn ring_points(n: usize, perimeter_over_sqrt_area: f64) -> usize {
    ((n.max(1) as f64).sqrt() * perimeter_over_sqrt_area)
        .ceil()
        .max(8.0) as usize
}

/// Largest polar angle of [`delaunay_cap`].
pub const CAP_ANGLE: f64 = PI / 3.0;

fn cap_ring(n: usize) -> usize {
    let area = TAU * (1.0 - CAP_ANGLE.cos());
    ring_points(n, TAU * CAP_ANGLE.sin() / area.sqrt())
}

/// Cap of a sphere of radius `r` (polar angle ≤ 60°) from `n` random interior points and an
/// evenly spaced boundary ring: 3 (2n + m − 2) quads for m ring points. K = 1/r².
pub fn delaunay_cap(r: f64, n: usize, seed: u64) -> Surface {
    let n = n.max(1);
    let m = cap_ring(n);
    // Stereographic projection from the south pole maps the cap onto the disk of radius
    // ρ = tan(angle / 2); interior points stay inside the ring polygon's inscribed circle.
    let rho = (CAP_ANGLE / 2.0).tan();
    let inner = rho * (PI / m as f64).cos() * 0.995;
    let mut rng = Rng::new(seed);
    let mut points = Vec::with_capacity(n + m);
    for i in 0..m {
        let phi = TAU * i as f64 / m as f64;
        let (s, c) = CAP_ANGLE.sin_cos();
        points.push(DVec3::new(s * phi.cos(), s * phi.sin(), c));
    }
    let min_z = CAP_ANGLE.cos();
    while points.len() < n + m {
        let mut p = rng.on_sphere();
        p.z = p.z.abs();
        if p.z >= min_z && (p.x * p.x + p.y * p.y).sqrt() / (1.0 + p.z) < inner {
            points.push(p);
        }
    }
    let projected: Vec<DVec2> = points
        .iter()
        .map(|p| DVec2::new(p.x, p.y) / (1.0 + p.z))
        .collect();
    let (tris, _) = planar_delaunay(&projected);
    let base = Base {
        triangles: tris
            .into_iter()
            .map(|t| t.map(|i| (i, points[i as usize])))
            .collect(),
        points,
        settle: settle_sphere,
        period: DVec2::ZERO,
    };
    split_onto(
        format!("delaunay-cap r={r} N={n} seed={seed}"),
        &base,
        &|p| (p * r, 1.0 / (r * r)),
    )
}

/// Planar Delaunay of `n` random interior points of [-half, half]² and an evenly spaced
/// boundary (bowed outward by 1 % of the spacing so that no three boundary points are
/// collinear); m = 4 · side points.
fn square_base(half: f64, n: usize, seed: u64) -> Base {
    let n = n.max(1);
    let m = ring_points(n, 4.0).div_ceil(4) * 4;
    let per_side = m / 4;
    let h = 2.0 * half / per_side as f64;
    let corners = [
        DVec2::new(-half, -half),
        DVec2::new(half, -half),
        DVec2::new(half, half),
        DVec2::new(-half, half),
    ];
    let mut points2 = Vec::with_capacity(n + m);
    for s in 0..4 {
        let (a, b) = (corners[s], corners[(s + 1) % 4]);
        let outward = (b - a).perp().normalize() * -1.0;
        for i in 0..per_side {
            let t = i as f64 / per_side as f64;
            points2.push(a.lerp(b, t) + outward * (0.04 * h * t * (1.0 - t)));
        }
    }
    let mut rng = Rng::new(seed);
    let inner = half - 0.25 * h;
    while points2.len() < n + m {
        points2.push(DVec2::new(
            (2.0 * rng.uniform() - 1.0) * inner,
            (2.0 * rng.uniform() - 1.0) * inner,
        ));
    }
    let (tris, _) = planar_delaunay(&points2);
    let points: Vec<DVec3> = points2.iter().map(|p| p.extend(0.0)).collect();
    Base {
        triangles: tris
            .into_iter()
            .map(|t| t.map(|i| (i, points[i as usize])))
            .collect(),
        points,
        settle: settle_plane,
        period: DVec2::ZERO,
    }
}

/// MATLAB's peaks on [-3, 3]² from `n` random interior points (and a boundary ring).
pub fn delaunay_peaks(n: usize, seed: u64) -> Surface {
    let base = square_base(3.0, n, seed);
    split_onto(
        format!("delaunay-peaks N={} seed={seed}", n.max(1)),
        &base,
        &|p| {
            let z = peaks_jet(Jet::var_x(p.x), Jet::var_y(p.y));
            (DVec3::new(p.x, p.y, z.v), z.gaussian_curvature())
        },
    )
}

/// Periodic Delaunay of `n` random points in [0, period.x) × [0, period.y).
fn periodic_base(period: DVec2, n: usize, seed: u64) -> Base {
    let n = n.max(9);
    let mut rng = Rng::new(seed);
    let points: Vec<DVec3> = (0..n)
        .map(|_| DVec3::new(rng.uniform() * period.x, rng.uniform() * period.y, 0.0))
        .collect();
    let mut tiled = Vec::with_capacity(9 * n);
    for dy in -1..=1 {
        for dx in -1..=1 {
            let shift = DVec2::new(dx as f64 * period.x, dy as f64 * period.y);
            tiled.extend(points.iter().map(|p| p.truncate() + shift));
        }
    }
    let (tris, _) = planar_delaunay(&tiled);
    let triangles = tris
        .into_iter()
        .filter_map(|t| {
            let c = (tiled[t[0] as usize] + tiled[t[1] as usize] + tiled[t[2] as usize]) / 3.0;
            let inside = c.x >= 0.0 && c.x < period.x && c.y >= 0.0 && c.y < period.y;
            inside.then(|| t.map(|i| ((i as usize % n) as u32, tiled[i as usize].extend(0.0))))
        })
        .collect();
    Base {
        points,
        triangles,
        settle: settle_plane,
        period,
    }
}

/// Bumpy torus: tube centre radius `big_r`, tube radius `r (1 + bump sin 3u cos 2v)`, from
/// `n` random points of its parameter plane: 6n quads. `bump = 0` is the plain torus.
pub fn delaunay_torus(big_r: f64, r: f64, bump: f64, n: usize, seed: u64) -> Surface {
    let period = DVec2::new(TAU * big_r, TAU * r);
    let base = periodic_base(period, n, seed);
    split_onto(
        format!(
            "delaunay-torus R={big_r} r={r} bump={bump} N={} seed={seed}",
            n.max(9)
        ),
        &base,
        &|p| torus_point(big_r, r, bump, p.x / big_r, p.y / r),
    )
}

/// A point of the bumpy torus at (u, v) and its exact K.
fn torus_point(big_r: f64, r: f64, bump: f64, u: f64, v: f64) -> (DVec3, f64) {
    let (u, v) = (Jet::var_x(u), Jet::var_y(v));
    let rho = r * (bump * (3.0 * u).sin() * (2.0 * v).cos() + 1.0);
    let w = rho * v.cos() + big_r;
    let (x, y, z) = (w * u.cos(), w * u.sin(), rho * v.sin());
    (DVec3::new(x.v, y.v, z.v), parametric_gaussian(x, y, z))
}

/// The cube-sphere with every vertex moved along the sphere by up to ±`jitter` of the
/// local spacing in each tangent direction (valence 4 except the 8 corners). K = 1.
pub fn jittered_sphere(k: usize, jitter: f64, seed: u64) -> Surface {
    let mut s = cube_sphere(k);
    let h = std::f64::consts::FRAC_PI_2 / k.max(1) as f64;
    let mut rng = Rng::new(seed);
    for p in &mut s.mesh.positions {
        let (e1, e2) = p.any_orthonormal_pair();
        let a = (2.0 * rng.uniform() - 1.0) * jitter * h;
        let b = (2.0 * rng.uniform() - 1.0) * jitter * h;
        *p = (*p + e1 * a + e2 * b).normalize();
    }
    s.name = format!("jittered-sphere k={} jitter={jitter} seed={seed}", k.max(1));
    s
}

/// The torus grid (R = 2, r = 1, 2n × n) with every (u, v) moved by up to ±`jitter` of the
/// spacing.
pub fn jittered_torus(n: usize, jitter: f64, seed: u64) -> Surface {
    let (m, n) = (2 * n.max(3), n.max(3));
    let mut rng = Rng::new(seed);
    let mut positions = Vec::with_capacity(m * n);
    let mut exact = Vec::with_capacity(m * n);
    for j in 0..n {
        for i in 0..m {
            let u = TAU * (i as f64 + (2.0 * rng.uniform() - 1.0) * jitter) / m as f64;
            let v = TAU * (j as f64 + (2.0 * rng.uniform() - 1.0) * jitter) / n as f64;
            let (p, k) = torus_point(2.0, 1.0, 0.0, u, v);
            positions.push(p);
            exact.push(k);
        }
    }
    Surface {
        name: format!("jittered-torus {m}x{n} jitter={jitter} seed={seed}"),
        mesh: QuadMesh {
            positions,
            faces: super::grid_faces(m, n, true, true),
        },
        exact_gaussian: exact,
    }
}

/// Face count of [`delaunay_cap`] with `n` interior points.
pub fn cap_faces(n: usize) -> usize {
    let n = n.max(1);
    3 * (2 * n + cap_ring(n) - 2)
}

/// Face count of [`delaunay_peaks`] with `n` interior points.
pub fn peaks_faces(n: usize) -> usize {
    let n = n.max(1);
    let m = ring_points(n, 4.0).div_ceil(4) * 4;
    3 * (2 * n + m - 2)
}
