//! Accuracy against exact curvature: what `zweibein validate` prints and the tests assert.

use glam::DVec3;

use crate::generate::Surface;
use crate::gravity::Method;
use crate::pipeline::{Options, Pipeline, PipelineError};
use crate::progress::{Progress, Silent};

/// How one method does on one built-in surface.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Accuracy {
    /// The surface's name.
    pub surface: String,
    /// The method.
    pub method: Method,
    /// Faces of the mesh.
    pub faces: usize,
    /// Faces where the method is defined.
    pub defined_faces: usize,
    /// Mean R over the defined faces.
    pub mean_r: f64,
    /// RMS over the defined faces of K_f − K̄_f, K̄_f = mean of the exact K at the corners.
    pub rms_k_error: f64,
    /// Largest |K_f − K̄_f|.
    pub max_k_error: f64,
    /// RMS(K_f − K̄_f) / RMS(K̄_f) over the same faces: comparable across surfaces.
    pub relative_rms: f64,
    /// Σ Φ_v / 2π (vertex-based methods).
    pub total_over_2pi: Option<f64>,
    /// Largest torsion residual.
    pub max_residual: f64,
}

/// Runs `method` on `surface` with `options` (its method field is replaced) and compares
/// with the exact curvature.
pub fn accuracy(
    surface: &Surface,
    method: Method,
    options: Options,
) -> Result<Accuracy, PipelineError> {
    accuracy_with(surface, method, options, &Silent)
}

/// As [`accuracy`], reporting to `progress` (which may cancel it inside a stage).
pub fn accuracy_with(
    surface: &Surface,
    method: Method,
    options: Options,
    progress: &dyn Progress,
) -> Result<Accuracy, PipelineError> {
    let mut pipeline =
        Pipeline::new(surface.mesh.clone()).with_exact(surface.exact_gaussian.clone());
    let out = pipeline.run(Options { method, ..options }, progress)?;
    let exact = pipeline.run(
        Options {
            method: Method::Exact,
            ..options
        },
        progress,
    )?;
    Ok(compare(&surface.name, &out.curvature, &exact.curvature))
}

/// Compares a computed curvature with the exact one, face by face.
pub fn compare(
    name: &str,
    computed: &crate::gravity::Curvature,
    exact: &crate::gravity::Curvature,
) -> Accuracy {
    let (mut n, mut sum_r, mut sum_sq, mut max_err) = (0usize, 0.0, 0.0, 0.0f64);
    let mut sum_exact_sq = 0.0;
    for f in 0..computed.faces.k.len() {
        if computed.faces.undefined[f].is_some() {
            continue;
        }
        let err = computed.faces.k[f] - exact.faces.k[f];
        n += 1;
        sum_r += computed.faces.r[f];
        sum_sq += err * err;
        sum_exact_sq += exact.faces.k[f] * exact.faces.k[f];
        max_err = max_err.max(err.abs());
    }
    let summary = computed.summary();
    Accuracy {
        surface: name.to_string(),
        method: computed.method,
        faces: computed.faces.k.len(),
        defined_faces: n,
        mean_r: sum_r / n as f64,
        rms_k_error: (sum_sq / n as f64).sqrt(),
        max_k_error: max_err,
        relative_rms: (sum_sq / sum_exact_sq).sqrt(),
        total_over_2pi: summary.total_over_2pi,
        max_residual: summary.max_residual,
    }
}

/// The slope of log(error) against log(h) between two resolutions whose spacings differ
/// by `ratio` (the convergence order).
pub fn order(coarse_error: f64, fine_error: f64, ratio: f64) -> f64 {
    (coarse_error / fine_error).ln() / ratio.ln()
}

/// The least-squares slope of log(error) against log(h), h ∝ 1/√faces (the fitted
/// convergence order over several resolutions); NaN with fewer than two finite points.
pub fn fitted_order(faces_and_errors: &[(usize, f64)]) -> f64 {
    let pts: Vec<(f64, f64)> = faces_and_errors
        .iter()
        .filter(|(f, e)| *f > 0 && e.is_finite() && *e > 0.0)
        .map(|&(f, e)| (-0.5 * (f as f64).ln(), e.ln()))
        .collect();
    if pts.len() < 2 {
        return f64::NAN;
    }
    let n = pts.len() as f64;
    let (mx, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum();
    sxy / sxx
}

/// The methods compared in the irregular-mesh table, recommended first.
pub const COMPARED: [Method; 5] = [
    Method::Holonomy2,
    Method::Holonomy,
    Method::Paper,
    Method::AngleDefect,
    Method::Quadric,
];

/// A family of surfaces at increasing resolution (issue 12's accuracy table).
pub struct Family {
    /// The family's name.
    pub name: &'static str,
    /// True for the irregular families (random points, remeshes).
    pub irregular: bool,
    /// Its surfaces, coarse to fine.
    pub surfaces: Vec<Surface>,
}

/// The accuracy families: the regular benchmark surfaces and the irregular ones (random
/// Delaunay points split into quads with the new points on the surface, jittered grids),
/// the random ones from `seed`. `max_faces` drops the finer meshes.
pub fn families(seed: u64, max_faces: usize) -> Vec<Family> {
    use crate::generate::{cube_sphere, irregular as irr, peaks, torus, ELLIPSOID_AXES};
    let keep = |v: Vec<Surface>| -> Vec<Surface> {
        v.into_iter()
            .filter(|s| s.mesh.faces.len() <= max_faces)
            .collect()
    };
    let ns = [400, 1600, 6400];
    vec![
        Family {
            name: "cube-sphere",
            irregular: false,
            surfaces: keep([16, 64, 256].map(cube_sphere).to_vec()),
        },
        Family {
            name: "torus R=2 r=1",
            irregular: false,
            surfaces: keep(vec![torus(2.0, 1.0, 96, 48), torus(2.0, 1.0, 192, 96)]),
        },
        Family {
            name: "peaks",
            irregular: false,
            surfaces: keep(vec![peaks(200), peaks(500)]),
        },
        Family {
            name: "delaunay-sphere",
            irregular: true,
            surfaces: keep(ns.map(|n| irr::delaunay_sphere(1.0, n, seed)).to_vec()),
        },
        Family {
            name: "delaunay-cap r=2",
            irregular: true,
            surfaces: keep(ns.map(|n| irr::delaunay_cap(2.0, n, seed)).to_vec()),
        },
        Family {
            name: "delaunay-ellipsoid",
            irregular: true,
            surfaces: keep(
                ns.map(|n| irr::delaunay_ellipsoid(ELLIPSOID_AXES, n, seed))
                    .to_vec(),
            ),
        },
        Family {
            name: "bumpy-torus",
            irregular: true,
            surfaces: keep(
                ns.map(|n| irr::delaunay_torus(2.0, 0.8, 0.2, n, seed))
                    .to_vec(),
            ),
        },
        Family {
            name: "delaunay-peaks",
            irregular: true,
            surfaces: keep(ns.map(|n| irr::delaunay_peaks(4 * n, seed)).to_vec()),
        },
        Family {
            name: "converted delaunay-sphere",
            irregular: true,
            surfaces: keep(ns.map(|n| converted_sphere(n, seed)).to_vec()),
        },
        Family {
            name: "quad-remesh sphere",
            irregular: true,
            surfaces: keep(
                [4, 8, 16]
                    .map(|m| crate::generate::remesh::quad_remesh(DVec3::ONE, m))
                    .to_vec(),
            ),
        },
        Family {
            name: "quad-remesh ellipsoid",
            irregular: true,
            surfaces: keep(
                [4, 8, 16]
                    .map(|m| crate::generate::remesh::quad_remesh(ELLIPSOID_AXES, m))
                    .to_vec(),
            ),
        },
        Family {
            name: "jittered-sphere",
            irregular: true,
            surfaces: keep(
                [16, 32, 64]
                    .map(|k| irr::jittered_sphere(k, 0.25, seed))
                    .to_vec(),
            ),
        },
        Family {
            name: "jittered-torus",
            irregular: true,
            surfaces: keep(
                [24, 48, 96]
                    .map(|n| irr::jittered_torus(n, 0.25, seed))
                    .to_vec(),
            ),
        },
    ]
}

/// The Delaunay triangles of `n` random points on the unit sphere through the quad
/// conversion (`quadify`: pairing, then every face split, new points on a quadric fit of
/// the input) — what `zweibein compute` does with a triangle mesh. K = 1 (the new points
/// are near, not on, the sphere; the exact value is taken as 1 there too).
pub fn converted_sphere(n: usize, seed: u64) -> Surface {
    let soup = crate::generate::irregular::delaunay_sphere_soup(1.0, n, seed);
    let q = crate::mesh::quadify::quadify(&soup);
    let exact_gaussian = vec![1.0; q.mesh.positions.len()];
    Surface {
        name: format!("converted delaunay-sphere N={n} seed={seed}"),
        mesh: std::sync::Arc::unwrap_or_clone(q.mesh),
        exact_gaussian,
    }
}

/// One family's results: per surface and method the accuracy, and per method the
/// fitted order.
pub struct FamilyResult {
    /// The family's name.
    pub name: &'static str,
    /// True for an irregular family.
    pub irregular: bool,
    /// Per surface, each method's accuracy.
    pub rows: Vec<Vec<Accuracy>>,
    /// Per method, the fitted order.
    pub orders: Vec<f64>,
}

/// Runs `methods` on every surface of `family`.
pub fn run_family(family: &Family, methods: &[Method]) -> Result<FamilyResult, PipelineError> {
    let mut rows = Vec::new();
    for s in &family.surfaces {
        let mut row = Vec::new();
        for &m in methods {
            row.push(accuracy(s, m, Options::default())?);
        }
        rows.push(row);
    }
    let orders = (0..methods.len())
        .map(|i| {
            let pts: Vec<(usize, f64)> = rows
                .iter()
                .map(|r| (r[i].faces, r[i].relative_rms))
                .collect();
            fitted_order(&pts)
        })
        .collect();
    Ok(FamilyResult {
        name: family.name,
        irregular: family.irregular,
        rows,
        orders,
    })
}

/// The Markdown table of [`run_family`] results: relative RMS per method, the fitted
/// order, and the recommended method's Σ Φ_v / 2π.
pub fn markdown(results: &[FamilyResult], methods: &[Method]) -> String {
    let mut s = String::from("| mesh | faces |");
    for m in methods {
        s += &format!(" {} |", m.name());
    }
    s += " Σ Φ_v/2π (first) |\n|---|---:|";
    for _ in methods {
        s += "---:|";
    }
    s += "---:|\n";
    for r in results {
        for row in &r.rows {
            s += &format!("| {} | {} |", row[0].surface, row[0].faces);
            let best = row
                .iter()
                .map(|a| a.relative_rms)
                .fold(f64::INFINITY, f64::min);
            for a in row {
                if a.defined_faces == 0 {
                    s += " undefined |";
                    continue;
                }
                let cell = format!("{:.3e}", a.relative_rms);
                if a.relative_rms == best {
                    s += &format!(" **{cell}** |");
                } else {
                    s += &format!(" {cell} |");
                }
            }
            s += &format!(
                " {} |\n",
                row[0]
                    .total_over_2pi
                    .map_or("–".to_string(), |t| format!("{t:.10}"))
            );
        }
        s += &format!("| *{} order* | |", r.name);
        for o in &r.orders {
            if o.is_finite() {
                s += &format!(" *{o:.2}* |");
            } else {
                s += " – |";
            }
        }
        s += " |\n";
    }
    s
}
