//! The paper's experiments, as `zweibein paper` and the viewer's Help ▸ Reproduce window run
//! them: sphere convergence (its Fig. 5), peaks at N = 40 000 and 250 000 samples (Figs.
//! 6–8, 10), the torus error against resolution (first against second order), the sphere
//! again from random points (the paper's "arbitrary surface": irregular vertices and skewed
//! cells), and the Gauss–Bonnet total of every run. Every number comes from [`validate::accuracy`], the
//! function behind `zweibein validate`, so the two always agree.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::generate::{BuiltIn, Surface};
use crate::gravity::Method;
use crate::pipeline::{Options, PipelineError};
use crate::progress::Progress;
use crate::validate::{self, Accuracy};

mod plots;
pub use plots::{convergence_plot, peaks_plot};

/// The methods compared in every experiment.
pub const METHODS: [Method; 4] = [
    Method::Paper,
    Method::Holonomy,
    Method::Holonomy2,
    Method::QuadAngleDefect,
];

/// The experiments, in order.
pub const EXPERIMENTS: [&str; 4] = ["sphere", "irregular sphere", "torus", "peaks"];

/// Random points of the irregular sphere (Delaunay, split into 3 quads per triangle):
/// 1 188 to 153 588 faces.
pub const IRREGULAR_SPHERE_N: [usize; 6] = [200, 400, 1600, 3200, 6400, 25600];

/// Cube-sphere resolutions k (6k² faces): 96 faces to about 400 000.
pub const SPHERE_K: [usize; 12] = [4, 6, 8, 12, 16, 24, 32, 48, 64, 96, 128, 258];
/// Torus grids 2n × n (R = 2, r = 1).
pub const TORUS_N: [usize; 5] = [12, 24, 48, 96, 192];
/// Peaks samples per side: the paper's N = 40 000 and 250 000.
pub const PEAKS_M: [usize; 2] = [200, 500];
/// What the paper reports for peaks (RMS against MATLAB's Surfature) at those N.
pub const PAPER_PEAKS_RMS: [f64; 2] = [0.085, 0.037];
/// Where the paper reports the sphere converged: N = 24 578 vertices (k = 64).
pub const PAPER_SPHERE_VERTICES: usize = 24_578;

/// One run: a surface at one resolution, one method.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Run {
    /// Which experiment ("sphere", "irregular sphere", "torus", "peaks").
    pub experiment: &'static str,
    /// The built-in surface and resolution that reproduce the mesh (the viewer opens it).
    #[serde(skip)]
    pub surface: (BuiltIn, usize),
    /// The surface's resolution.
    pub resolution: usize,
    /// Vertices of the mesh.
    pub vertices: usize,
    /// Mean grid spacing (edge length) of the mesh.
    pub spacing: f64,
    /// RMS over all faces of the exact face K (the mean of its corners'): the size the
    /// error is relative to.
    pub exact_rms_k: f64,
    /// The method's accuracy on it.
    pub accuracy: Accuracy,
}

impl Run {
    /// The error the experiment plots: RMS(R − 2) on the sphere, RMS(K − K̄) elsewhere.
    pub fn error(&self) -> f64 {
        match self.experiment {
            "sphere" | "irregular sphere" => 2.0 * self.accuracy.rms_k_error,
            _ => self.accuracy.rms_k_error,
        }
    }
}

/// A least-squares slope of log(error) against log(spacing): the convergence order.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Slope {
    /// The experiment.
    pub experiment: &'static str,
    /// The method.
    pub method: Method,
    /// d log(error) / d log(h), fitted over the runs with at least `from_faces` faces.
    pub order: f64,
    /// The smallest mesh the fit uses, in faces.
    pub from_faces: usize,
}

/// Everything the experiments produce.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct Results {
    /// Every run.
    pub runs: Vec<Run>,
    /// Every convergence order.
    pub slopes: Vec<Slope>,
    /// Wall-clock seconds of the experiments.
    pub seconds: f64,
}

/// How far to go.
#[derive(Clone, Copy, Debug)]
pub struct Limits {
    /// Meshes with more faces are skipped (the full set goes to 400 000).
    pub max_faces: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_faces: usize::MAX,
        }
    }
}

/// The meshes of every experiment, in order, within `limits`.
pub fn plan(limits: Limits) -> Vec<(&'static str, BuiltIn, usize)> {
    let mut out = Vec::new();
    for k in SPHERE_K {
        out.push(("sphere", BuiltIn::Sphere, k));
    }
    for n in IRREGULAR_SPHERE_N {
        out.push(("irregular sphere", BuiltIn::DelaunaySphere, n));
    }
    for n in TORUS_N {
        out.push(("torus", BuiltIn::Torus, n));
    }
    for m in PEAKS_M {
        out.push(("peaks", BuiltIn::Peaks, m));
    }
    out.retain(|&(_, kind, res)| kind.faces(res) <= limits.max_faces);
    out
}

fn mean_spacing(s: &Surface) -> f64 {
    let mut sum = 0.0;
    for q in &s.mesh.faces {
        for k in 0..4 {
            sum += (s.mesh.positions[q[k] as usize] - s.mesh.positions[q[(k + 1) % 4] as usize])
                .length();
        }
    }
    sum / (4 * s.mesh.faces.len()) as f64
}

/// Runs the experiments, reporting each mesh to `progress.step` and each stage of its runs
/// to `progress.report`; `progress.cancelled()` stops them, inside a stage too.
pub fn run(limits: Limits, progress: &dyn Progress) -> Result<Results, PipelineError> {
    let t0 = std::time::Instant::now();
    let plan = plan(limits);
    let mut results = Results::default();
    for (i, &(experiment, kind, res)) in plan.iter().enumerate() {
        if progress.cancelled() {
            return Err(PipelineError::Cancelled);
        }
        let s = kind.generate(res);
        progress.step(i, plan.len(), &s.name);
        let spacing = mean_spacing(&s);
        let exact_rms_k = rms_exact_k(&s);
        for method in METHODS {
            let accuracy = validate::accuracy_with(&s, method, Options::default(), progress)?;
            results.runs.push(Run {
                experiment,
                surface: (kind, res),
                resolution: res,
                vertices: s.mesh.positions.len(),
                spacing,
                exact_rms_k,
                accuracy,
            });
        }
    }
    progress.step(plan.len(), plan.len(), "done");
    results.slopes = slopes(&results.runs);
    results.seconds = t0.elapsed().as_secs_f64();
    Ok(results)
}

/// Orders fitted per experiment and method over the finer half of the resolutions (at
/// least two runs), where the error is asymptotic.
pub fn slopes(runs: &[Run]) -> Vec<Slope> {
    let mut out = Vec::new();
    for experiment in EXPERIMENTS {
        for method in METHODS {
            // Runs where the method defines no face (the paper method on split meshes)
            // have no error to fit.
            let series: Vec<&Run> = runs
                .iter()
                .filter(|r| {
                    r.experiment == experiment
                        && r.accuracy.method == method
                        && r.error().is_finite()
                })
                .collect();
            if series.len() < 2 {
                continue;
            }
            let fine = &series[series.len().saturating_sub((series.len() / 2).max(2))..];
            let points: Vec<(f64, f64)> = fine
                .iter()
                .map(|r| (r.spacing.ln(), r.error().ln()))
                .collect();
            out.push(Slope {
                experiment,
                method,
                order: fit(&points),
                from_faces: fine[0].accuracy.faces,
            });
        }
    }
    out
}

/// Least-squares slope of y against x.
fn fit(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    let (sx, sy) = points
        .iter()
        .fold((0.0, 0.0), |(a, b), &(x, y)| (a + x, b + y));
    let (mx, my) = (sx / n, sy / n);
    let (mut num, mut den) = (0.0, 0.0);
    for &(x, y) in points {
        num += (x - mx) * (y - my);
        den += (x - mx) * (x - mx);
    }
    num / den
}

/// The Markdown table of every run and the fitted orders.
pub fn markdown(results: &Results) -> String {
    let mut s = String::from(
        "RMS error: RMS(R − 2) on the unit sphere, RMS(K_f − K̄_f) on the torus and peaks, over \
         the faces where the method is defined. Σ Φ_v / 2π: the vertex methods' Gauss–Bonnet \
         total (χ = 2 for the sphere, 0 for the torus; peaks has a boundary, so no identity \
         holds there; the angle defect of non-planar quads is not exactly 2πχ).\n\n",
    );
    let _ = writeln!(
        s,
        "| experiment | mesh | faces | method | mean R | RMS error | max error | Σ Φ_v / 2π |"
    );
    let _ = writeln!(s, "|---|---|---:|---|---:|---:|---:|---:|");
    for r in &results.runs {
        let a = &r.accuracy;
        let max = if r.experiment == "sphere" || r.experiment == "irregular sphere" {
            2.0 * a.max_k_error
        } else {
            a.max_k_error
        };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {:.6} | {:.3e} | {:.3e} | {} |",
            r.experiment,
            a.surface,
            a.faces,
            a.method.name(),
            a.mean_r,
            r.error(),
            max,
            a.total_over_2pi
                .map_or("–".to_string(), |t| format!("{t:.12}"))
        );
    }
    s += "\nFitted orders (slope of log error against log mean edge length, least squares over the finer half of each series):\n\n";
    s += "| experiment | method | order | from (faces) |\n|---|---|---:|---:|\n";
    for sl in &results.slopes {
        let _ = writeln!(
            s,
            "| {} | {} | {:.2} | {} |",
            sl.experiment,
            sl.method.name(),
            sl.order,
            sl.from_faces
        );
    }
    s
}

/// One CSV row per run.
pub fn csv(results: &Results) -> String {
    let mut s = String::from(
        "experiment,mesh,resolution,faces,vertices,spacing,method,defined_faces,mean_R,rms_error,rms_K_error,max_K_error,total_over_2pi\n",
    );
    for r in &results.runs {
        let a = &r.accuracy;
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.experiment,
            a.surface,
            r.resolution,
            a.faces,
            r.vertices,
            r.spacing,
            a.method.name(),
            a.defined_faces,
            a.mean_r,
            r.error(),
            a.rms_k_error,
            a.max_k_error,
            a.total_over_2pi.map_or(String::new(), |t| t.to_string())
        );
    }
    s
}

/// The peaks protocol and the comparison with the paper's reported errors.
pub fn peaks_note(results: &Results) -> String {
    let mut s = String::from(
        "Peaks protocol: MATLAB's `peaks` on [-3, 3]², an M × M grid of samples (N = M²), \
         quads between them; the error is RMS(K_f − K̄_f) over the faces where the method is \
         defined (the paper method: every face whose plaquette closes, i.e. all but the last \
         row and column), K̄_f the mean of the exact K at the face's corners (K, not R = 2K).\n\n",
    );
    s += "| N | paper reports | paper method | holonomy | angle defect | paper method / RMS of exact K |\n|---:|---:|---:|---:|---:|---:|\n";
    let find = |m: usize, method: Method| {
        results
            .runs
            .iter()
            .find(|r| r.experiment == "peaks" && r.resolution == m && r.accuracy.method == method)
    };
    let error = |m: usize, method: Method| find(m, method).map(Run::error);
    for (i, &m) in PEAKS_M.iter().enumerate() {
        let Some(p) = find(m, Method::Paper) else {
            continue;
        };
        let f = |method| error(m, method).map_or("–".into(), |e| format!("{e:.4}"));
        let _ = writeln!(
            s,
            "| {} | {} | {:.4} | {} | {} | {:.4} |",
            m * m,
            PAPER_PEAKS_RMS[i],
            p.error(),
            f(Method::Holonomy),
            f(Method::QuadAngleDefect),
            p.error() / p.exact_rms_k
        );
    }
    if let (Some(a), Some(b)) = (
        error(PEAKS_M[0], Method::Paper),
        error(PEAKS_M[1], Method::Paper),
    ) {
        let _ = write!(
            s,
            "\nFrom N = {} to {} the paper's reported error falls {:.2}×; the paper method's here {:.2}×",
            PEAKS_M[0] * PEAKS_M[0],
            PEAKS_M[1] * PEAKS_M[1],
            PAPER_PEAKS_RMS[0] / PAPER_PEAKS_RMS[1],
            a / b
        );
        if let (Some(c), Some(d)) = (
            error(PEAKS_M[0], Method::Holonomy),
            error(PEAKS_M[1], Method::Holonomy),
        ) {
            let _ = write!(s, ", the holonomy method's {:.2}×", c / d);
        }
        s += ". The paper does not state the units or the normalisation of its errors (it compares with MATLAB's Surfature, itself a finite-difference estimate), so only the rate compares; the last column, the error relative to the RMS of the exact K, is the unit-free size.\n";
    }
    s
}

/// RMS over all faces of the exact face K (the mean of the exact K at its corners).
fn rms_exact_k(s: &Surface) -> f64 {
    let sum: f64 = s
        .mesh
        .faces
        .iter()
        .map(|q| {
            let k = q.iter().map(|&v| s.exact_gaussian[v as usize]).sum::<f64>() * 0.25;
            k * k
        })
        .sum();
    (sum / s.mesh.faces.len().max(1) as f64).sqrt()
}

/// Writes the CSV, the Markdown and the plots into `dir`; returns the files written.
pub fn write(results: &Results, dir: &Path) -> Result<Vec<PathBuf>, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut written = Vec::new();
    let mut put = |name: &str, bytes: &[u8]| -> Result<(), String> {
        let path = dir.join(name);
        crate::mesh::write_atomic(&path, bytes).map_err(|e| format!("{}: {e}", path.display()))?;
        written.push(path);
        Ok(())
    };
    put("results.csv", csv(results).as_bytes())?;
    let md = format!("{}\n{}", markdown(results), peaks_note(results));
    put("results.md", md.as_bytes())?;
    for experiment in ["sphere", "irregular sphere", "torus"] {
        if results.runs.iter().any(|r| r.experiment == experiment) {
            put(
                &format!("{}-convergence.png", experiment.replace(' ', "-")),
                &convergence_plot(results, experiment)?,
            )?;
        }
    }
    for m in PEAKS_M {
        if results
            .runs
            .iter()
            .any(|r| r.experiment == "peaks" && r.resolution == m)
        {
            put(&format!("peaks-N{}.png", m * m), &peaks_plot(m)?)?;
        }
    }
    Ok(written)
}

/// Replaces the text between `<!-- paper:begin -->` and `<!-- paper:end -->` in `readme`
/// with `section` (atomically); an error when the markers are missing.
pub fn update_readme(readme: &Path, section: &str) -> Result<(), String> {
    let text = std::fs::read_to_string(readme).map_err(|e| format!("{}: {e}", readme.display()))?;
    let (begin, end) = ("<!-- paper:begin -->", "<!-- paper:end -->");
    let (Some(a), Some(b)) = (text.find(begin), text.find(end)) else {
        return Err(format!(
            "{}: no {begin} … {end} markers to replace",
            readme.display()
        ));
    };
    if b < a {
        return Err(format!("{}: {end} comes before {begin}", readme.display()));
    }
    let new = format!("{}{begin}\n{section}\n{}", &text[..a], &text[b..]);
    crate::mesh::write_atomic(readme, new.as_bytes())
        .map_err(|e| format!("{}: {e}", readme.display()))
}
