//! Accuracy against exact curvature: what `zweibein validate` prints and the tests assert.

use crate::generate::Surface;
use crate::gravity::Method;
use crate::pipeline::{Options, Pipeline, PipelineError};
use crate::progress::Silent;

/// How one method does on one built-in surface.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Accuracy {
    pub surface: String,
    pub method: Method,
    pub faces: usize,
    pub defined_faces: usize,
    /// Mean R over the defined faces.
    pub mean_r: f64,
    /// RMS over the defined faces of K_f − K̄_f, K̄_f = mean of the exact K at the corners.
    pub rms_k_error: f64,
    /// Largest |K_f − K̄_f|.
    pub max_k_error: f64,
    /// Σ Φ_v / 2π (vertex-based methods).
    pub total_over_2pi: Option<f64>,
    pub max_residual: f64,
}

/// Runs `method` on `surface` with `options` (its method field is replaced) and compares
/// with the exact curvature.
pub fn accuracy(
    surface: &Surface,
    method: Method,
    options: Options,
) -> Result<Accuracy, PipelineError> {
    let mut pipeline =
        Pipeline::new(surface.mesh.clone()).with_exact(surface.exact_gaussian.clone());
    let out = pipeline.run(Options { method, ..options }, &Silent)?;
    let exact = pipeline.run(
        Options {
            method: Method::Exact,
            ..options
        },
        &Silent,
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
    for f in 0..computed.faces.k.len() {
        if computed.faces.undefined[f].is_some() {
            continue;
        }
        let err = computed.faces.k[f] - exact.faces.k[f];
        n += 1;
        sum_r += computed.faces.r[f];
        sum_sq += err * err;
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
        total_over_2pi: summary.total_over_2pi,
        max_residual: summary.max_residual,
    }
}

/// The slope of log(error) against log(h) between two resolutions whose spacings differ
/// by `ratio` (the convergence order).
pub fn order(coarse_error: f64, fine_error: f64, ratio: f64) -> f64 {
    (coarse_error / fine_error).ln() / ratio.ln()
}
