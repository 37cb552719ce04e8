//! Built-in surfaces, each a quad mesh with its exact Gaussian curvature per vertex.
//!
//! These are the viewer's examples and the tests' fixtures: the unit cube-sphere
//! (equal-angle, tan-warped cube faces), the torus, MATLAB's `peaks` height field, a saddle,
//! a paraboloid, a flat plane and an open cylinder. All faces are wound anticlockwise seen
//! from outside (height fields: from +z), so face normals point outward.

use std::collections::HashMap;
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

use glam::DVec3;

use crate::mesh::QuadMesh;

pub mod formula;
pub mod irregular;
pub mod remesh;

/// A generated quad mesh and the exact Gaussian curvature at each of its vertices.
#[derive(Clone, Debug)]
pub struct Surface {
    /// Short name with its parameters, e.g. `"cube-sphere k=64"`.
    pub name: String,
    /// The quad mesh.
    pub mesh: QuadMesh,
    /// Exact Gaussian curvature K at each vertex.
    pub exact_gaussian: Vec<f64>,
}

/// The built-in surfaces by name, for the command line and the viewer's examples; each
/// described by [`BuiltIn::describe`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, PartialOrd, Ord)]
#[serde(rename_all = "kebab-case")]
pub enum BuiltIn {
    /// The unit cube-sphere.
    Sphere,
    /// A torus grid, R = 2, r = 1.
    Torus,
    /// MATLAB's peaks height field.
    Peaks,
    /// The saddle z = (x² − y²)/2.
    Saddle,
    /// The paraboloid z = (x² + y²)/2.
    Paraboloid,
    /// The flat square (K = 0).
    Plane,
    /// An open cylinder (K = 0).
    Cylinder,
    /// The unit sphere from random points, Delaunay, split into quads (irregular).
    DelaunaySphere,
    /// A cap of the radius-2 sphere, same construction.
    DelaunayCap,
    /// An ellipsoid from random points, same construction.
    DelaunayEllipsoid,
    /// A bumpy torus from random points, same construction.
    BumpyTorus,
    /// Peaks from random points and a boundary ring, same construction.
    DelaunayPeaks,
    /// The cube-sphere with jittered vertices.
    JitteredSphere,
    /// The torus grid with jittered vertices.
    JitteredTorus,
    /// A quad-dominant remesh of an ellipsoid with valence 3 and 5 singularities.
    QuadRemesh,
}

/// The seed of the irregular built-ins (other seeds: [`irregular`]'s functions).
pub const IRREGULAR_SEED: u64 = 1;

/// Semi-axes of [`BuiltIn::DelaunayEllipsoid`].
pub const ELLIPSOID_AXES: DVec3 = DVec3::new(1.0, 0.75, 0.5);

/// The most faces a built-in surface may be generated with (2 × 10⁷: about 2 GB with the
/// pipeline's buffers).
pub const MAX_BUILTIN_FACES: usize = 20_000_000;

impl BuiltIn {
    /// Every built-in surface, in the order the viewer and the CLI list them.
    pub const ALL: [BuiltIn; 15] = [
        BuiltIn::Sphere,
        BuiltIn::Torus,
        BuiltIn::Peaks,
        BuiltIn::Saddle,
        BuiltIn::Paraboloid,
        BuiltIn::Plane,
        BuiltIn::Cylinder,
        BuiltIn::DelaunaySphere,
        BuiltIn::DelaunayCap,
        BuiltIn::DelaunayEllipsoid,
        BuiltIn::BumpyTorus,
        BuiltIn::DelaunayPeaks,
        BuiltIn::JitteredSphere,
        BuiltIn::JitteredTorus,
        BuiltIn::QuadRemesh,
    ];

    /// The name the command line and JSON use (kebab-case).
    pub fn name(self) -> &'static str {
        match self {
            BuiltIn::Sphere => "sphere",
            BuiltIn::Torus => "torus",
            BuiltIn::Peaks => "peaks",
            BuiltIn::Saddle => "saddle",
            BuiltIn::Paraboloid => "paraboloid",
            BuiltIn::Plane => "plane",
            BuiltIn::Cylinder => "cylinder",
            BuiltIn::DelaunaySphere => "delaunay-sphere",
            BuiltIn::DelaunayCap => "delaunay-cap",
            BuiltIn::DelaunayEllipsoid => "delaunay-ellipsoid",
            BuiltIn::BumpyTorus => "bumpy-torus",
            BuiltIn::DelaunayPeaks => "delaunay-peaks",
            BuiltIn::JitteredSphere => "jittered-sphere",
            BuiltIn::JitteredTorus => "jittered-torus",
            BuiltIn::QuadRemesh => "quad-remesh",
        }
    }

    /// What the surface is and what its resolution counts: the command line's help, the
    /// viewer's tooltips.
    pub fn describe(self) -> &'static str {
        match self {
            BuiltIn::Sphere => "Unit cube-sphere; resolution k gives 6 k² faces",
            BuiltIn::Torus => "Torus R = 2, r = 1; resolution n gives a 2n × n grid",
            BuiltIn::Peaks => "MATLAB's peaks on [-3, 3]²; resolution M gives M × M samples",
            BuiltIn::Saddle => "Saddle z = (x² − y²)/2 on [-1, 1]²; M × M samples",
            BuiltIn::Paraboloid => "Paraboloid z = (x² + y²)/2 on [-1, 1]²; M × M samples",
            BuiltIn::Plane => "Flat square [-1, 1]² (K = 0); M × M samples",
            BuiltIn::Cylinder => "Open cylinder of radius 1 and height 2 (K = 0); 2n × n grid",
            BuiltIn::DelaunaySphere => "Unit sphere from N random points, Delaunay, each triangle split into 3 quads with the new points on the sphere (irregular: valences 3–12); resolution N",
            BuiltIn::DelaunayCap => "Cap of the sphere of radius 2 (polar angle ≤ 60°), same construction; N interior points",
            BuiltIn::DelaunayEllipsoid => "Ellipsoid 1 × 0.75 × 0.5 from N random points (stretched Delaunay), split",
            BuiltIn::BumpyTorus => "Bumpy torus (R = 2, r = 0.8 (1 + 0.2 sin 3u cos 2v)) from N random points, split",
            BuiltIn::DelaunayPeaks => "Peaks on [-3, 3]² from N random points and a boundary ring, split",
            BuiltIn::JitteredSphere => "The cube-sphere with its vertices jittered by ±25 % of the spacing; resolution k",
            BuiltIn::JitteredTorus => "The torus grid 2n × n jittered by ±25 % of the spacing; resolution n",
            BuiltIn::QuadRemesh => "A quad-dominant remesh of the ellipsoid 1 × 0.75 × 0.5 with valence 3 and 5 singularities (the split icosahedron, each quad divided m × m); 60 m² faces",
        }
    }

    /// Whether the surface's mesh is irregular (random points or jitter), not a lattice.
    pub fn is_irregular(self) -> bool {
        self >= BuiltIn::DelaunaySphere
    }

    /// The resolution used when none is given.
    pub fn default_resolution(self) -> usize {
        match self {
            BuiltIn::Sphere => 32,
            BuiltIn::Torus => 48,
            BuiltIn::Peaks => 100,
            BuiltIn::Saddle | BuiltIn::Paraboloid => 40,
            BuiltIn::Plane => 20,
            BuiltIn::Cylinder => 24,
            BuiltIn::DelaunaySphere
            | BuiltIn::DelaunayCap
            | BuiltIn::DelaunayEllipsoid
            | BuiltIn::BumpyTorus
            | BuiltIn::DelaunayPeaks => 2000,
            BuiltIn::JitteredSphere => 32,
            BuiltIn::JitteredTorus => 48,
            BuiltIn::QuadRemesh => 8,
        }
    }

    /// The smallest resolution that gives a valid mesh.
    pub fn min_resolution(self) -> usize {
        match self {
            BuiltIn::Sphere => 1,
            BuiltIn::Torus | BuiltIn::Cylinder | BuiltIn::JitteredTorus => 3,
            BuiltIn::DelaunaySphere | BuiltIn::DelaunayEllipsoid => 8,
            BuiltIn::BumpyTorus => 50,
            BuiltIn::DelaunayCap
            | BuiltIn::DelaunayPeaks
            | BuiltIn::JitteredSphere
            | BuiltIn::QuadRemesh => 1,
            _ => 2,
        }
    }

    /// The number of faces [`BuiltIn::generate`] makes at `resolution`.
    /// The faces at `resolution`, or `None` when that is more than [`MAX_BUILTIN_FACES`]
    /// (computed without overflow for any `usize`).
    pub fn checked_faces(self, resolution: usize) -> Option<usize> {
        let n = resolution.max(self.min_resolution()) as u128;
        let rough = match self {
            BuiltIn::Sphere | BuiltIn::JitteredSphere => 6 * n * n,
            BuiltIn::Torus | BuiltIn::Cylinder | BuiltIn::JitteredTorus => 2 * n * n,
            BuiltIn::QuadRemesh => 60 * n * n,
            // The random families: about 6 n (a few times that for the cap and peaks).
            BuiltIn::DelaunaySphere
            | BuiltIn::DelaunayEllipsoid
            | BuiltIn::DelaunayCap
            | BuiltIn::BumpyTorus
            | BuiltIn::DelaunayPeaks => 16 * n,
            _ => n * n,
        };
        (rough <= MAX_BUILTIN_FACES as u128).then(|| self.faces(resolution))
    }

    /// How many faces the surface has at `resolution` (raised to its minimum).
    pub fn faces(self, resolution: usize) -> usize {
        let n = resolution.max(self.min_resolution());
        match self {
            BuiltIn::Sphere | BuiltIn::JitteredSphere => 6 * n * n,
            BuiltIn::Torus | BuiltIn::Cylinder | BuiltIn::JitteredTorus => 2 * n * n,
            BuiltIn::DelaunaySphere | BuiltIn::DelaunayEllipsoid => 3 * (2 * n - 4),
            BuiltIn::DelaunayCap => irregular::cap_faces(n),
            BuiltIn::BumpyTorus => 6 * n,
            BuiltIn::DelaunayPeaks => irregular::peaks_faces(n),
            BuiltIn::QuadRemesh => 60 * n * n,
            _ => (n - 1) * (n - 1),
        }
    }

    /// Generates the surface at `resolution` (see each variant; clamped to the minimum).
    pub fn generate(self, resolution: usize) -> Surface {
        let n = resolution.max(self.min_resolution());
        match self {
            BuiltIn::Sphere => cube_sphere(n),
            BuiltIn::Torus => torus(2.0, 1.0, 2 * n, n),
            BuiltIn::Peaks => peaks(n),
            BuiltIn::Saddle => height_field("saddle", |x, y| (x * x - y * y) * 0.5, 1.0, n),
            BuiltIn::Paraboloid => height_field("paraboloid", |x, y| (x * x + y * y) * 0.5, 1.0, n),
            BuiltIn::Plane => height_field("plane", |x, _| x * 0.0, 1.0, n),
            BuiltIn::Cylinder => cylinder(1.0, 2.0, 2 * n, n),
            BuiltIn::DelaunaySphere => irregular::delaunay_sphere(1.0, n, IRREGULAR_SEED),
            BuiltIn::DelaunayCap => irregular::delaunay_cap(2.0, n, IRREGULAR_SEED),
            BuiltIn::DelaunayEllipsoid => {
                irregular::delaunay_ellipsoid(ELLIPSOID_AXES, n, IRREGULAR_SEED)
            }
            BuiltIn::BumpyTorus => irregular::delaunay_torus(2.0, 0.8, 0.2, n, IRREGULAR_SEED),
            BuiltIn::DelaunayPeaks => irregular::delaunay_peaks(n, IRREGULAR_SEED),
            BuiltIn::JitteredSphere => irregular::jittered_sphere(n, 0.25, IRREGULAR_SEED),
            BuiltIn::JitteredTorus => irregular::jittered_torus(n, 0.25, IRREGULAR_SEED),
            BuiltIn::QuadRemesh => remesh::quad_remesh(ELLIPSOID_AXES, n),
        }
    }
}

/// Unit sphere as a cube whose six faces are k × k grids, equal-angle warped
/// (`(tan a, tan b, 1)` for a, b ∈ [-π/4, π/4], normalised). 6 k² faces, 6 k² + 2
/// vertices, 8 of valence 3 (the cube's corners).
pub fn cube_sphere(k: usize) -> Surface {
    let k = k.max(1);
    // Each cube face: outward normal axis and two tangent axes with ta × tb = normal, all
    // as (axis index, sign).
    const FACES: [((usize, bool), usize, usize); 6] = [
        ((0, true), 1, 2),
        ((0, false), 2, 1),
        ((1, true), 2, 0),
        ((1, false), 0, 2),
        ((2, true), 0, 1),
        ((2, false), 1, 0),
    ];
    // tan of the equal-angle grid; the ends are exactly ±1 so that cube edges are shared.
    let coord: Vec<f64> = (0..=k)
        .map(|i| match i {
            0 => -1.0,
            i if i == k => 1.0,
            i => (-FRAC_PI_4 + FRAC_PI_2 * i as f64 / k as f64).tan(),
        })
        .collect();
    let mut ids: HashMap<[u32; 3], u32> = HashMap::with_capacity(6 * k * k + 2);
    let mut positions = Vec::with_capacity(6 * k * k + 2);
    let mut faces = Vec::with_capacity(6 * k * k);
    let mut vertex = |key: [u32; 3], positions: &mut Vec<DVec3>| -> u32 {
        *ids.entry(key).or_insert_with(|| {
            let p = DVec3::new(
                coord[key[0] as usize],
                coord[key[1] as usize],
                coord[key[2] as usize],
            );
            positions.push(p.normalize());
            (positions.len() - 1) as u32
        })
    };
    for &((axis, positive), ta, tb) in &FACES {
        let key = |i: usize, j: usize| {
            let mut key = [0u32; 3];
            key[axis] = if positive { k as u32 } else { 0 };
            key[ta] = i as u32;
            key[tb] = j as u32;
            key
        };
        for j in 0..k {
            for i in 0..k {
                let q = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)]
                    .map(|(a, b)| vertex(key(a, b), &mut positions));
                faces.push(q);
            }
        }
    }
    let exact_gaussian = vec![1.0; positions.len()];
    Surface {
        name: format!("cube-sphere k={k}"),
        mesh: QuadMesh { positions, faces },
        exact_gaussian,
    }
}

/// Torus with tube centre radius `big_r` and tube radius `r`, an `m` (around the axis) ×
/// `n` (around the tube) grid. K = cos v / (r (R + r cos v)).
pub fn torus(big_r: f64, r: f64, m: usize, n: usize) -> Surface {
    let (m, n) = (m.max(3), n.max(3));
    let mut positions = Vec::with_capacity(m * n);
    let mut exact = Vec::with_capacity(m * n);
    for j in 0..n {
        let v = 2.0 * PI * j as f64 / n as f64;
        for i in 0..m {
            let u = 2.0 * PI * i as f64 / m as f64;
            let rho = big_r + r * v.cos();
            positions.push(DVec3::new(rho * u.cos(), rho * u.sin(), r * v.sin()));
            exact.push(v.cos() / (r * rho));
        }
    }
    Surface {
        name: format!("torus R={big_r} r={r} {m}x{n}"),
        mesh: QuadMesh {
            positions,
            faces: grid_faces(m, n, true, true),
        },
        exact_gaussian: exact,
    }
}

/// Open cylinder (radius `radius`, height `height`), `m` around × `n` along: K = 0.
pub fn cylinder(radius: f64, height: f64, m: usize, n: usize) -> Surface {
    let (m, n) = (m.max(3), n.max(1));
    let mut positions = Vec::with_capacity(m * (n + 1));
    for j in 0..=n {
        let z = height * (j as f64 / n as f64 - 0.5);
        for i in 0..m {
            let u = 2.0 * PI * i as f64 / m as f64;
            positions.push(DVec3::new(radius * u.cos(), radius * u.sin(), z));
        }
    }
    let exact_gaussian = vec![0.0; positions.len()];
    Surface {
        name: format!("cylinder {m}x{n}"),
        mesh: QuadMesh {
            positions,
            faces: grid_faces(m, n + 1, true, false),
        },
        exact_gaussian,
    }
}

/// The quads of an `nu × nv` grid of samples (vertex `j * nu + i`), joining the last column
/// to the first where u wraps and the last row to the first where v wraps; row by row.
pub(crate) fn grid_faces(nu: usize, nv: usize, wrap_u: bool, wrap_v: bool) -> Vec<[u32; 4]> {
    let id = |i: usize, j: usize| ((j % nv) * nu + (i % nu)) as u32;
    let (cu, cv) = (
        if wrap_u { nu } else { nu - 1 },
        if wrap_v { nv } else { nv - 1 },
    );
    let mut faces = Vec::with_capacity(cu * cv);
    for j in 0..cv {
        for i in 0..cu {
            faces.push([id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    faces
}

/// MATLAB's `peaks` on [-3, 3]² at `samples` × `samples` points:
/// `z = 3(1−x)² e^(−x²−(y+1)²) − 10(x/5 − x³ − y⁵) e^(−x²−y²) − (1/3) e^(−(x+1)²−y²)`.
pub fn peaks(samples: usize) -> Surface {
    height_field("peaks", peaks_jet, 3.0, samples)
}

/// MATLAB's `peaks` function, with derivatives.
pub fn peaks_jet(x: Jet, y: Jet) -> Jet {
    let one_minus_x = 1.0 - x;
    let yp1 = y + 1.0;
    let xp1 = x + 1.0;
    let t1 = 3.0 * one_minus_x * one_minus_x * (-(x * x) - yp1 * yp1).exp();
    let t2 = -10.0 * (x * 0.2 - x * x * x - y * y * y * y * y) * (-(x * x) - y * y).exp();
    let t3 = -(1.0 / 3.0) * (-(xp1 * xp1) - y * y).exp();
    t1 + t2 + t3
}

/// A height field `z = f(x, y)` on [-half, half]², `samples` × `samples` points on an
/// axis-aligned grid (vertex `j * samples + i` at x_i, y_j), with
/// K = (f_xx f_yy − f_xy²) / (1 + f_x² + f_y²)².
pub fn height_field(name: &str, f: impl Fn(Jet, Jet) -> Jet, half: f64, samples: usize) -> Surface {
    let m = samples.max(2);
    let mut positions = Vec::with_capacity(m * m);
    let mut exact = Vec::with_capacity(m * m);
    let at = |i: usize| -half + 2.0 * half * i as f64 / (m - 1) as f64;
    for j in 0..m {
        for i in 0..m {
            let (x, y) = (at(i), at(j));
            let z = f(Jet::var_x(x), Jet::var_y(y));
            positions.push(DVec3::new(x, y, z.v));
            exact.push(z.gaussian_curvature());
        }
    }
    Surface {
        name: format!("{name} {m}x{m}"),
        mesh: QuadMesh {
            positions,
            faces: grid_faces(m, m, false, false),
        },
        exact_gaussian: exact,
    }
}

/// A value of a function of (x, y) with its first and second derivatives (forward-mode
/// automatic differentiation to second order), so height fields get exact curvature.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Jet {
    /// The value f.
    pub v: f64,
    /// ∂f/∂x.
    pub dx: f64,
    /// ∂f/∂y.
    pub dy: f64,
    /// ∂²f/∂x².
    pub dxx: f64,
    /// ∂²f/∂x∂y.
    pub dxy: f64,
    /// ∂²f/∂y².
    pub dyy: f64,
}

impl Jet {
    /// A constant (every derivative zero).
    pub fn constant(v: f64) -> Jet {
        Jet {
            v,
            dx: 0.0,
            dy: 0.0,
            dxx: 0.0,
            dxy: 0.0,
            dyy: 0.0,
        }
    }
    /// The variable x at `x`.
    pub fn var_x(x: f64) -> Jet {
        Jet {
            dx: 1.0,
            ..Jet::constant(x)
        }
    }
    /// The variable y at `y`.
    pub fn var_y(y: f64) -> Jet {
        Jet {
            dy: 1.0,
            ..Jet::constant(y)
        }
    }
    /// exp, with the chain rule to second order.
    pub fn exp(self) -> Jet {
        let e = self.v.exp();
        Jet {
            v: e,
            dx: e * self.dx,
            dy: e * self.dy,
            dxx: e * (self.dxx + self.dx * self.dx),
            dxy: e * (self.dxy + self.dx * self.dy),
            dyy: e * (self.dyy + self.dy * self.dy),
        }
    }
    /// Gaussian curvature of the graph z = f(x, y) at this point.
    pub fn gaussian_curvature(self) -> f64 {
        let w = 1.0 + self.dx * self.dx + self.dy * self.dy;
        (self.dxx * self.dyy - self.dxy * self.dxy) / (w * w)
    }
}

impl std::ops::Add for Jet {
    type Output = Jet;
    fn add(self, o: Jet) -> Jet {
        Jet {
            v: self.v + o.v,
            dx: self.dx + o.dx,
            dy: self.dy + o.dy,
            dxx: self.dxx + o.dxx,
            dxy: self.dxy + o.dxy,
            dyy: self.dyy + o.dyy,
        }
    }
}
impl std::ops::Neg for Jet {
    type Output = Jet;
    fn neg(self) -> Jet {
        self * -1.0
    }
}
impl std::ops::Sub for Jet {
    type Output = Jet;
    fn sub(self, o: Jet) -> Jet {
        self + (-o)
    }
}
impl std::ops::Mul for Jet {
    type Output = Jet;
    fn mul(self, o: Jet) -> Jet {
        Jet {
            v: self.v * o.v,
            dx: self.dx * o.v + self.v * o.dx,
            dy: self.dy * o.v + self.v * o.dy,
            dxx: self.dxx * o.v + 2.0 * self.dx * o.dx + self.v * o.dxx,
            dxy: self.dxy * o.v + self.dx * o.dy + self.dy * o.dx + self.v * o.dxy,
            dyy: self.dyy * o.v + 2.0 * self.dy * o.dy + self.v * o.dyy,
        }
    }
}
impl std::ops::Mul<f64> for Jet {
    type Output = Jet;
    fn mul(self, s: f64) -> Jet {
        Jet {
            v: self.v * s,
            dx: self.dx * s,
            dy: self.dy * s,
            dxx: self.dxx * s,
            dxy: self.dxy * s,
            dyy: self.dyy * s,
        }
    }
}
impl std::ops::Mul<Jet> for f64 {
    type Output = Jet;
    fn mul(self, j: Jet) -> Jet {
        j * self
    }
}
impl std::ops::Add<f64> for Jet {
    type Output = Jet;
    fn add(self, s: f64) -> Jet {
        Jet {
            v: self.v + s,
            ..self
        }
    }
}
impl std::ops::Sub<Jet> for f64 {
    type Output = Jet;
    fn sub(self, j: Jet) -> Jet {
        -j + self
    }
}

impl Jet {
    /// sin, with the chain rule to second order.
    pub fn sin(self) -> Jet {
        let (s, c) = self.v.sin_cos();
        self.chain(s, c, -s)
    }
    /// cos, with the chain rule to second order.
    pub fn cos(self) -> Jet {
        let (s, c) = self.v.sin_cos();
        self.chain(c, -s, -c)
    }
    /// `g(self)` from `g`, `g'` and `g''` at `self.v` (the chain rule to second order).
    fn chain(self, g: f64, g1: f64, g2: f64) -> Jet {
        Jet {
            v: g,
            dx: g1 * self.dx,
            dy: g1 * self.dy,
            dxx: g1 * self.dxx + g2 * self.dx * self.dx,
            dxy: g1 * self.dxy + g2 * self.dx * self.dy,
            dyy: g1 * self.dyy + g2 * self.dy * self.dy,
        }
    }
}

/// Gaussian curvature of a parametric surface `X(u, v) = (x, y, z)` given as jets in
/// (u, v) (u as the jet's x, v as its y): `K = (LN − M²) / (EG − F²)`.
pub fn parametric_gaussian(x: Jet, y: Jet, z: Jet) -> f64 {
    let xu = DVec3::new(x.dx, y.dx, z.dx);
    let xv = DVec3::new(x.dy, y.dy, z.dy);
    let xuu = DVec3::new(x.dxx, y.dxx, z.dxx);
    let xuv = DVec3::new(x.dxy, y.dxy, z.dxy);
    let xvv = DVec3::new(x.dyy, y.dyy, z.dyy);
    let cross = xu.cross(xv);
    let w2 = cross.length_squared();
    // With the unnormalised normal, (LN − M²) carries |Xu × Xv|² and EG − F² = |Xu × Xv|².
    let (l, m, n) = (xuu.dot(cross), xuv.dot(cross), xvv.dot(cross));
    (l * n - m * m) / (w2 * w2)
}
