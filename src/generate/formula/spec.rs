//! A formula surface as one value — what the viewer's File ▸ New surface from formula edits,
//! what the presets hold and what the command line's flags describe — with the checks the
//! dialog shows as the user types, and the gallery of presets for lessons.

use std::f64::consts::PI;
use std::ops::RangeInclusive;

use super::{height_field_with, implicit_with, increasing_bounds, parametric_with};
use super::{Formula, Periodic, SurfaceError, CELLS, SAMPLES};
use crate::generate::Surface;
use crate::progress::{Progress, Silent};

/// A surface given by formulas.
#[derive(Clone, Debug, PartialEq)]
pub enum Spec {
    /// The height field `z = f(x, y)` on `domain` = `[x0, x1, y0, y1]`.
    Height {
        /// `f` in x and y.
        f: String,
        /// The rectangle sampled.
        domain: [f64; 4],
    },
    /// The parametric patch `r(u, v) = (X, Y, Z)` on `domain` = `[u0, u1, v0, v1]`.
    Parametric {
        /// X, Y and Z in u and v.
        r: [String; 3],
        /// The rectangle sampled.
        domain: [f64; 4],
        /// Which parameters wrap around.
        periodic: Periodic,
    },
    /// The implicit surface `φ(x, y, z) = 0` in `bbox` = `[x0, x1, y0, y1, z0, z1]`.
    Implicit {
        /// φ in x, y and z.
        phi: String,
        /// The box its lattice fills.
        bbox: [f64; 6],
    },
}

/// A part of a [`Spec`] that a problem is about (the dialog shows it beside that field).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Field {
    /// The formula with this index (0 for f or φ; 0, 1, 2 for X, Y, Z).
    Text(usize),
    /// The domain or box.
    Domain,
    /// The resolution.
    Resolution,
}

/// The default domain of height fields and patches.
pub const DEFAULT_DOMAIN: [f64; 4] = [-1.0, 1.0, -1.0, 1.0];
/// The default box of implicit surfaces.
pub const DEFAULT_BOX: [f64; 6] = [-1.5, 1.5, -1.5, 1.5, -1.5, 1.5];

impl Spec {
    /// The formulas' variables.
    pub fn variables(&self) -> &'static [&'static str] {
        match self {
            Spec::Height { .. } => &["x", "y"],
            Spec::Parametric { .. } => &["u", "v"],
            Spec::Implicit { .. } => &["x", "y", "z"],
        }
    }

    /// The formulas, in order.
    pub fn texts(&self) -> Vec<&str> {
        match self {
            Spec::Height { f, .. } => vec![f],
            Spec::Parametric { r, .. } => r.iter().map(String::as_str).collect(),
            Spec::Implicit { phi, .. } => vec![phi],
        }
    }

    /// The resolutions allowed: samples per side of the domain, or lattice cells per side
    /// of the box.
    pub fn resolutions(&self) -> RangeInclusive<usize> {
        match self {
            Spec::Implicit { .. } => CELLS,
            _ => SAMPLES,
        }
    }

    /// How many quads `resolution` gives, where that is known before sampling (not for an
    /// implicit surface: it depends on where φ vanishes).
    pub fn faces(&self, resolution: usize) -> Option<usize> {
        let m = resolution;
        match self {
            Spec::Height { .. } => Some((m - 1) * (m - 1)),
            Spec::Parametric { periodic, .. } => {
                let side = |wrap: bool| if wrap { m } else { m - 1 };
                Some(side(periodic.u) * side(periodic.v))
            }
            Spec::Implicit { .. } => None,
        }
    }

    /// Everything wrong with the spec at `resolution`, by field, without sampling anything
    /// (cheap enough to run on every keystroke): formulas that do not parse (naming the
    /// character), bounds that are not finite or not increasing, a resolution out of range.
    /// A formula that fails only at some sample (a division by zero) is found by
    /// [`Spec::generate`].
    pub fn problems(&self, resolution: usize) -> Vec<(Field, String)> {
        let mut out = Vec::new();
        for (i, text) in self.texts().into_iter().enumerate() {
            if let Err(e) = Formula::parse(text, self.variables()) {
                out.push((Field::Text(i), e.to_string()));
            }
        }
        let bounds: &[f64] = match self {
            Spec::Height { domain, .. } | Spec::Parametric { domain, .. } => domain,
            Spec::Implicit { bbox, .. } => bbox,
        };
        if !increasing_bounds(bounds) {
            out.push((
                Field::Domain,
                "expected finite bounds with each low below its high".into(),
            ));
        }
        let allowed = self.resolutions();
        if !allowed.contains(&resolution) {
            let what = match self {
                Spec::Implicit { .. } => "lattice cells",
                _ => "samples",
            };
            out.push((
                Field::Resolution,
                format!(
                    "expected {} to {} {what} per side",
                    allowed.start(),
                    allowed.end()
                ),
            ));
        }
        out
    }

    /// The surface at `resolution`, with its exact curvature.
    pub fn generate(&self, resolution: usize) -> Result<Surface, SurfaceError> {
        self.generate_with(resolution, &Silent)
    }

    /// [`Spec::generate`], reporting [`Stage::Sampling`](crate::progress::Stage::Sampling)
    /// and stopping when cancelled ([`SurfaceError::Cancelled`]).
    pub fn generate_with(
        &self,
        resolution: usize,
        progress: &dyn Progress,
    ) -> Result<Surface, SurfaceError> {
        match self {
            Spec::Height { f, domain } => height_field_with(f, *domain, resolution, progress),
            Spec::Parametric {
                r,
                domain,
                periodic,
            } => parametric_with(
                [&r[0], &r[1], &r[2]],
                *domain,
                resolution,
                *periodic,
                progress,
            ),
            Spec::Implicit { phi, bbox } => implicit_with(phi, *bbox, resolution, progress),
        }
    }
}

/// A surface of the gallery: its formulas (editable in the viewer) and a resolution.
#[derive(Clone, Debug, PartialEq)]
pub struct Preset {
    /// Its name.
    pub name: &'static str,
    /// What it shows, in a line.
    pub describe: &'static str,
    /// The formulas.
    pub spec: Spec,
    /// A resolution that shows it well.
    pub resolution: usize,
}

/// The gallery: sphere, ellipsoid, torus, Enneper's surface, monkey saddle, catenoid,
/// helicoid, Gaussian bump, the paper's peaks and a genus-2 surface.
pub fn presets() -> Vec<Preset> {
    let height = |f: &str, domain| Spec::Height {
        f: f.into(),
        domain,
    };
    let patch = |r: [&str; 3], domain, u: bool, v: bool| Spec::Parametric {
        r: r.map(String::from),
        domain,
        periodic: Periodic { u, v },
    };
    let implicit = |phi: &str, bbox| Spec::Implicit {
        phi: phi.into(),
        bbox,
    };
    let tau = 2.0 * PI;
    vec![
        Preset {
            name: "Sphere",
            describe: "The unit sphere φ = 0 on the cubic lattice: closed, χ = 2, K = 1",
            spec: implicit("x^2 + y^2 + z^2 - 1", DEFAULT_BOX),
            resolution: 32,
        },
        Preset {
            name: "Ellipsoid",
            describe: "Semi-axes 1.2, 1, 0.6 on the lattice: K from 0.25 (ends of the short axis) to 4 (of the long one)",
            spec: implicit(
                "x^2 / 1.44 + y^2 + z^2 / 0.36 - 1",
                [-1.4, 1.4, -1.2, 1.2, -0.8, 0.8],
            ),
            resolution: 48,
        },
        Preset {
            name: "Torus",
            describe: "R = 2, r = 0.8, periodic in u and v: χ = 0, K > 0 outside, < 0 inside",
            spec: patch(
                [
                    "(2 + 0.8 * cos(v)) * cos(u)",
                    "(2 + 0.8 * cos(v)) * sin(u)",
                    "0.8 * sin(v)",
                ],
                [0.0, tau, 0.0, tau],
                true,
                true,
            ),
            resolution: 64,
        },
        Preset {
            name: "Enneper's surface",
            describe: "A minimal surface: K = −4 / (1 + u² + v²)⁴ < 0 everywhere",
            spec: patch(
                ["u - u^3 / 3 + u * v^2", "v - v^3 / 3 + v * u^2", "u^2 - v^2"],
                [-1.5, 1.5, -1.5, 1.5],
                false,
                false,
            ),
            resolution: 64,
        },
        Preset {
            name: "Monkey saddle",
            describe: "z = x³ − 3xy²: a flat point (K = 0) at the origin, K < 0 around it",
            spec: height("x^3 - 3 * x * y^2", DEFAULT_DOMAIN),
            resolution: 64,
        },
        Preset {
            name: "Catenoid",
            describe: "A minimal surface of revolution, periodic in u: K = −1 / cosh⁴ v",
            spec: patch(
                ["cosh(v) * cos(u)", "cosh(v) * sin(u)", "v"],
                [0.0, tau, -1.0, 1.0],
                true,
                false,
            ),
            resolution: 64,
        },
        Preset {
            name: "Helicoid",
            describe: "A ruled minimal surface: K = −c² / (c² + v²)² with pitch c = 0.5",
            spec: patch(
                ["v * cos(u)", "v * sin(u)", "0.5 * u"],
                [0.0, tau, -1.0, 1.0],
                false,
                false,
            ),
            resolution: 64,
        },
        Preset {
            name: "Gaussian bump",
            describe: "z = exp(−(x² + y²)/0.3): K > 0 on the cap, < 0 on the ring around it",
            spec: height("exp(-(x^2 + y^2) / 0.3)", DEFAULT_DOMAIN),
            resolution: 64,
        },
        Preset {
            name: "The paper's peaks",
            describe: "MATLAB's peaks on [-3, 3]², the surface of the paper's Fig. 6",
            spec: height(
                "3 * (1 - x)^2 * exp(-x^2 - (y + 1)^2) \
                 - 10 * (x / 5 - x^3 - y^5) * exp(-x^2 - y^2) \
                 - 1 / 3 * exp(-(x + 1)^2 - y^2)",
                [-3.0, 3.0, -3.0, 3.0],
            ),
            resolution: 100,
        },
        Preset {
            name: "Genus 2",
            describe: "A thickened figure eight on the lattice: closed, χ = −2",
            spec: implicit(
                "(x * (x - 1)^2 * (x - 2) + y^2)^2 + z^2 - 0.01",
                [-0.3, 2.3, -1.0, 1.0, -0.3, 0.3],
            ),
            resolution: 96,
        },
    ]
}
