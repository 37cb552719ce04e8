//! Surfaces from formulas typed as text (issue 18), with their exact Gaussian curvature:
//! height fields `z = f(x, y)` and parametric patches `r(u, v)` on a rectangle.
//!
//! The text is parsed by `evalexpr` (operator precedence as in mathematics: `-x^2` is
//! `-(x^2)`), its operator tree compiled into a small expression of our own, and that is
//! evaluated over second-order jets — a value with its gradient and Hessian, carried through
//! every operation by the chain rule — so the curvature comes from exact derivatives, not
//! differences. Names: the variables (`x`, `y` or `u`, `v`), `pi` and `e`; functions `sin`,
//! `cos`, `tan`, `asin`, `acos`, `atan`, `sinh`, `cosh`, `tanh`, `exp`, `ln` (also `log`),
//! `sqrt`, `abs`; `^` for powers (grouping to the left, as evalexpr reads it: write
//! `2^(3^2)` for a tower).

use std::fmt;
use std::ops::RangeInclusive;
use std::sync::atomic::{AtomicUsize, Ordering};

use glam::DVec3;
use rayon::prelude::*;

use super::{grid_faces, Surface};
use crate::mesh::QuadMesh;
use crate::progress::{Progress, Silent, Stage};

mod expr;
mod implicit;
mod jet;
mod lanes;
mod spec;
mod tape;
pub use expr::{Formula, FormulaError};
pub use implicit::{implicit, implicit_timed, implicit_with, LatticeSeconds, CELLS, MAX_CELLS};
pub use jet::Jet;
pub use spec::{presets, Field, Preset, Spec, DEFAULT_BOX, DEFAULT_DOMAIN};

/// Why a surface could not be made from its formulas.
#[derive(Clone, Debug, PartialEq)]
pub enum SurfaceError {
    /// A formula could not be read.
    Formula(FormulaError),
    /// A formula is not finite (or has no finite derivatives) at a sample.
    NotFinite {
        /// The formula.
        text: String,
        /// The sample's parameters.
        at: [f64; 2],
    },
    /// The domain or resolution is not usable.
    Domain(String),
    /// The caller cancelled the sampling.
    Cancelled,
}

impl fmt::Display for SurfaceError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SurfaceError::Formula(e) => e.fmt(f),
            SurfaceError::NotFinite { text, at } => write!(
                f,
                "{text:?} is not finite (or has no finite derivatives) at ({}, {}): choose a \
                 domain where it is defined and smooth",
                at[0], at[1]
            ),
            SurfaceError::Domain(m) => f.write_str(m),
            SurfaceError::Cancelled => f.write_str("cancelled"),
        }
    }
}

impl std::error::Error for SurfaceError {}

impl From<FormulaError> for SurfaceError {
    fn from(e: FormulaError) -> Self {
        SurfaceError::Formula(e)
    }
}

/// The most samples per side of a formula's domain.
pub const MAX_SAMPLES: usize = 4096;

/// The samples per side of the domain a height field or patch may take.
pub const SAMPLES: RangeInclusive<usize> = 3..=MAX_SAMPLES;

/// Bounds in pairs (low, high), each finite and each low below its high: what a domain and
/// a box must be.
fn increasing_bounds(bounds: &[f64]) -> bool {
    bounds.iter().all(|x| x.is_finite()) && bounds.chunks(2).all(|b| b[0] < b[1])
}

/// A part of the sampling, from `from` to `to` of the whole, made of `total` pieces: each
/// piece done reports its share of [`Stage::Sampling`], and every piece asks first
/// whether to stop.
struct Portion<'p> {
    progress: &'p dyn Progress,
    done: AtomicUsize,
    total: usize,
    from: f64,
    to: f64,
}

impl<'p> Portion<'p> {
    fn new(progress: &'p dyn Progress, total: usize, from: f64, to: f64) -> Self {
        Portion {
            progress,
            done: AtomicUsize::new(0),
            total: total.max(1),
            from,
            to,
        }
    }

    /// True when the caller wants the sampling abandoned.
    fn stop(&self) -> bool {
        self.progress.cancelled()
    }

    /// One more piece is done.
    fn piece_done(&self) {
        let done = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        let part = done.min(self.total) as f64 / self.total as f64;
        self.progress
            .report(Stage::Sampling, self.from + (self.to - self.from) * part);
    }

    /// `Err(Cancelled)` when the caller cancelled while it ran.
    fn finish(&self) -> Result<(), SurfaceError> {
        if self.stop() {
            Err(SurfaceError::Cancelled)
        } else {
            Ok(())
        }
    }
}

/// Samples a grid of `m × m` parameters row by row in parallel: `sample(i, j, scratch)`
/// gives the point, its exact K, or `Err` with the formula at fault and the parameters.
/// The first failing sample in row order is the one reported, as a serial sweep would.
fn sample_grid<S: Default>(
    m: usize,
    progress: &dyn Progress,
    sample: impl Fn(usize, usize, &mut S) -> Result<(DVec3, f64), SurfaceError> + Sync,
) -> Result<(Vec<DVec3>, Vec<f64>), SurfaceError> {
    let portion = Portion::new(progress, m, 0.0, 1.0);
    let mut positions = vec![DVec3::ZERO; m * m];
    let mut exact = vec![0.0; m * m];
    let failures: Vec<SurfaceError> = positions
        .par_chunks_mut(m)
        .zip(exact.par_chunks_mut(m))
        .enumerate()
        .map_init(S::default, |scratch, (j, (row, k))| {
            if portion.stop() {
                return None;
            }
            for (i, (p, k)) in row.iter_mut().zip(k).enumerate() {
                match sample(i, j, scratch) {
                    Ok((q, kk)) => (*p, *k) = (q, kk),
                    Err(e) => return Some(e),
                }
            }
            portion.piece_done();
            None
        })
        .flatten()
        .collect();
    portion.finish()?;
    match failures.into_iter().next() {
        Some(e) => Err(e),
        None => Ok((positions, exact)),
    }
}

fn check_grid(domain: [f64; 4], samples: usize) -> Result<(), SurfaceError> {
    let [a0, a1, b0, b1] = domain;
    if !increasing_bounds(&domain) {
        return Err(SurfaceError::Domain(format!(
            "domain {a0},{a1},{b0},{b1}: expected finite bounds with each low below its high"
        )));
    }
    if !SAMPLES.contains(&samples) {
        return Err(SurfaceError::Domain(format!(
            "resolution {samples}: expected 3 to {MAX_SAMPLES} samples per side"
        )));
    }
    Ok(())
}

/// The height field `z = f(x, y)` sampled `samples × samples` times on `domain` =
/// `[x0, x1, y0, y1]`, with the exact `K = (f_xx f_yy − f_xy²) / (1 + f_x² + f_y²)²`.
pub fn height_field(text: &str, domain: [f64; 4], samples: usize) -> Result<Surface, SurfaceError> {
    height_field_with(text, domain, samples, &Silent)
}

/// [`height_field`], reporting [`Stage::Sampling`] row by row and stopping when cancelled.
pub fn height_field_with(
    text: &str,
    domain: [f64; 4],
    samples: usize,
    progress: &dyn Progress,
) -> Result<Surface, SurfaceError> {
    check_grid(domain, samples)?;
    let f = Formula::parse(text, &["x", "y"])?;
    let [x0, x1, y0, y1] = domain;
    let m = samples;
    let at = |i: usize, lo: f64, hi: f64| lo + (hi - lo) * i as f64 / (m - 1) as f64;
    let (positions, exact) = sample_grid(m, progress, |i, j, scratch: &mut Vec<Jet<2>>| {
        let (x, y) = (at(i, x0, x1), at(j, y0, y1));
        let z = f.jet_in([x, y], scratch);
        if !z.is_finite() {
            return Err(SurfaceError::NotFinite {
                text: text.into(),
                at: [x, y],
            });
        }
        let (fx, fy) = (z.d[0], z.d[1]);
        let w = 1.0 + fx * fx + fy * fy;
        let k = (z.h[0][0] * z.h[1][1] - z.h[0][1] * z.h[0][1]) / (w * w);
        Ok((DVec3::new(x, y, z.v), k))
    })?;
    Ok(Surface {
        name: format!("z = {text} on [{x0}, {x1}]×[{y0}, {y1}], {m}×{m}"),
        mesh: QuadMesh {
            positions,
            faces: grid_faces(m, m, false, false),
        },
        exact_gaussian: exact,
    })
}

/// Which parameters of a patch wrap around (the far edge joins the near one).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Periodic {
    /// u wraps: the patch closes like a cylinder around u.
    pub u: bool,
    /// v wraps.
    pub v: bool,
}

/// The parametric patch `r(u, v) = (X, Y, Z)` sampled on `domain` = `[u0, u1, v0, v1]`
/// (`samples` per side; a periodic side's last sample is its first, not repeated), with the
/// exact `K = (LN − M²) / (EG − F²)` from the fundamental forms.
pub fn parametric(
    texts: [&str; 3],
    domain: [f64; 4],
    samples: usize,
    periodic: Periodic,
) -> Result<Surface, SurfaceError> {
    parametric_with(texts, domain, samples, periodic, &Silent)
}

/// [`parametric`], reporting [`Stage::Sampling`] row by row and stopping when cancelled.
pub fn parametric_with(
    texts: [&str; 3],
    domain: [f64; 4],
    samples: usize,
    periodic: Periodic,
    progress: &dyn Progress,
) -> Result<Surface, SurfaceError> {
    check_grid(domain, samples)?;
    let r: Vec<Formula> = texts
        .iter()
        .map(|t| Formula::parse(t, &["u", "v"]))
        .collect::<Result<_, _>>()?;
    let [u0, u1, v0, v1] = domain;
    let m = samples;
    let step = |lo: f64, hi: f64, wrap: bool| (hi - lo) / if wrap { m } else { m - 1 } as f64;
    let (du, dv) = (step(u0, u1, periodic.u), step(v0, v1, periodic.v));
    let (positions, exact) = sample_grid(m, progress, |i, j, scratch: &mut Vec<Jet<2>>| {
        let (u, v) = (u0 + du * i as f64, v0 + dv * j as f64);
        let c: [Jet<2>; 3] = std::array::from_fn(|k| r[k].jet_in([u, v], scratch));
        if let Some(k) = (0..3).find(|&k| !c[k].is_finite()) {
            return Err(SurfaceError::NotFinite {
                text: texts[k].into(),
                at: [u, v],
            });
        }
        let p = DVec3::new(c[0].v, c[1].v, c[2].v);
        let d = |a: usize| DVec3::new(c[0].d[a], c[1].d[a], c[2].d[a]);
        let dd = |a: usize, b: usize| DVec3::new(c[0].h[a][b], c[1].h[a][b], c[2].h[a][b]);
        let (ru, rv) = (d(0), d(1));
        let n = ru.cross(rv);
        let (e, f, g) = (ru.dot(ru), ru.dot(rv), rv.dot(rv));
        // With the unnormalised normal n, L N − M² carries |n|², and EG − F² = |n|².
        let (l, mm, nn) = (dd(0, 0).dot(n), dd(0, 1).dot(n), dd(1, 1).dot(n));
        let det = e * g - f * f;
        Ok((p, (l * nn - mm * mm) / (det * det)))
    })?;
    Ok(Surface {
        name: format!(
            "r(u, v) = ({}; {}; {}) on [{u0}, {u1}]×[{v0}, {v1}], {m}×{m}",
            texts[0], texts[1], texts[2]
        ),
        mesh: QuadMesh {
            positions,
            faces: grid_faces(m, m, periodic.u, periodic.v),
        },
        exact_gaussian: exact,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn max_error(s: &Surface, exact: impl Fn(DVec3, usize) -> f64) -> f64 {
        s.exact_gaussian
            .iter()
            .enumerate()
            .map(|(i, &k)| (k - exact(s.mesh.positions[i], i)).abs())
            .fold(0.0, f64::max)
    }

    #[test]
    fn parametric_curvature_is_exact_on_the_classical_surfaces() {
        use std::f64::consts::{PI, TAU};
        let n = 24;
        // Sphere of radius 2: K = 1/4 (away from the poles, where the chart degenerates).
        let s = parametric(
            ["2*cos(u)*sin(v)", "2*sin(u)*sin(v)", "2*cos(v)"],
            [0.0, TAU, 0.3, PI - 0.3],
            n,
            Periodic { u: true, v: false },
        )
        .unwrap();
        assert!(max_error(&s, |_, _| 0.25) < 1e-12);
        assert_eq!(s.mesh.faces.len(), n * (n - 1));
        // Torus R = 2, r = 1: K = cos v / (r (R + r cos v)); closed both ways, χ = 0.
        let t = parametric(
            ["(2 + cos(v))*cos(u)", "(2 + cos(v))*sin(u)", "sin(v)"],
            [0.0, TAU, 0.0, TAU],
            n,
            Periodic { u: true, v: true },
        )
        .unwrap();
        let v_of = |i: usize| TAU * (i / n) as f64 / n as f64;
        assert!(max_error(&t, |_, i| v_of(i).cos() / (2.0 + v_of(i).cos())) < 1e-12);
        let topo = crate::topology::Topology::build(&t.mesh).unwrap();
        assert_eq!((topo.euler_characteristic(), topo.is_closed()), (0, true));
        // Catenoid: K = −1 / cosh⁴ v.
        let c = parametric(
            ["cosh(v)*cos(u)", "cosh(v)*sin(u)", "v"],
            [0.0, TAU, -1.0, 1.0],
            n,
            Periodic { u: true, v: false },
        )
        .unwrap();
        assert!(max_error(&c, |p, _| -1.0 / p.z.cosh().powi(4)) < 1e-12);
        // Enneper: K = −4 / (1 + u² + v²)⁴.
        let m = 21;
        let e = parametric(
            ["u - u^3/3 + u*v^2", "v - v^3/3 + v*u^2", "u^2 - v^2"],
            [-1.0, 1.0, -1.0, 1.0],
            m,
            Periodic::default(),
        )
        .unwrap();
        let uv = |i: usize| {
            let at = |k: usize| -1.0 + 2.0 * k as f64 / (m - 1) as f64;
            (at(i % m), at(i / m))
        };
        assert!(
            max_error(&e, |_, i| {
                let (u, v) = uv(i);
                -4.0 / (1.0 + u * u + v * v).powi(4)
            }) < 1e-12
        );
    }

    #[test]
    fn height_field_curvature_is_exact_and_undefined_places_are_refused() {
        // Paraboloid z = (x² + y²)/2: K = 1 / (1 + x² + y²)².
        let s = height_field("(x^2 + y^2)/2", [-1.0, 1.0, -0.5, 2.0], 17).unwrap();
        assert!(max_error(&s, |p, _| 1.0 / (1.0 + p.x * p.x + p.y * p.y).powi(2)) < 1e-12);
        // Monkey saddle z = x³ − 3 x y²: K = −36 (x² + y²) / (1 + 9 (x² + y²)²)².
        let s = height_field("x^3 - 3*x*y^2", [-1.0, 1.0, -1.0, 1.0], 15).unwrap();
        assert!(
            max_error(&s, |p, _| {
                let r2 = p.x * p.x + p.y * p.y;
                -36.0 * r2 / (1.0 + 9.0 * r2 * r2).powi(2)
            }) < 1e-12
        );
        // sqrt of a negative number somewhere: a clear error naming the place.
        let e = height_field("sqrt(x)", [-1.0, 1.0, -1.0, 1.0], 5).unwrap_err();
        assert!(
            matches!(e, SurfaceError::NotFinite { at, .. } if at[0] < 0.0),
            "{e}"
        );
        assert!(height_field("x", [1.0, -1.0, 0.0, 1.0], 5).is_err());
        assert!(height_field("x", [-1.0, 1.0, 0.0, 1.0], 2).is_err());
    }
}
