//! The paper's experiments, as `zweibein paper` and the viewer's Help ▸ Reproduce window run
//! them: sphere convergence (its Fig. 5), peaks at N = 40 000 and 250 000 samples (Figs.
//! 6–8, 10), the torus error against resolution (first against second order), the sphere
//! again from random points (the paper's "arbitrary surface": irregular vertices and skewed
//! cells), and the Gauss–Bonnet total of every run. Every number comes from [`validate::accuracy`], the
//! function behind `zweibein validate`, so the two always agree.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::colour::{self, Colormap, ColourScale, RangeMode};
use crate::generate::{peaks, BuiltIn, Surface};
use crate::gravity::{Curvature, Method};
use crate::levelplot::{level_plot, Plane};
use crate::pipeline::{Options, Pipeline, PipelineError};
use crate::progress::{Progress, Silent};
use crate::validate::{self, Accuracy};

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
    pub experiment: &'static str,
    /// The built-in surface and resolution that reproduce the mesh (the viewer opens it).
    #[serde(skip)]
    pub surface: (BuiltIn, usize),
    pub resolution: usize,
    pub vertices: usize,
    /// Mean grid spacing (edge length) of the mesh.
    pub spacing: f64,
    /// RMS over all faces of the exact face K (the mean of its corners'): the size the
    /// error is relative to.
    pub exact_rms_k: f64,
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
    pub experiment: &'static str,
    pub method: Method,
    /// d log(error) / d log(h), fitted over the runs with at least `from_faces` faces.
    pub order: f64,
    pub from_faces: usize,
}

/// Everything the experiments produce.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct Results {
    pub runs: Vec<Run>,
    pub slopes: Vec<Slope>,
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

const FONT: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");

fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let _ =
            plotters::style::register_font("sans-serif", plotters::style::FontStyle::Normal, FONT);
    });
}

fn png(width: u32, height: u32, rgb: Vec<u8>) -> Result<Vec<u8>, String> {
    let img = image::RgbImage::from_raw(width, height, rgb).ok_or("bad image size")?;
    let mut bytes = Vec::new();
    img.write_to(
        &mut std::io::Cursor::new(&mut bytes),
        image::ImageFormat::Png,
    )
    .map_err(|e| e.to_string())?;
    Ok(bytes)
}

fn method_colour(m: Method) -> plotters::style::RGBColor {
    match m {
        Method::Paper => plotters::style::RGBColor(214, 39, 40),
        Method::Holonomy => plotters::style::RGBColor(31, 119, 180),
        Method::Holonomy2 => plotters::style::RGBColor(255, 127, 14),
        _ => plotters::style::RGBColor(44, 160, 44),
    }
}

/// A log-log plot of an experiment's error against `x` (faces for the sphere, mean edge
/// length for the torus), one series per method with its fitted order in the legend.
pub fn convergence_plot(results: &Results, experiment: &'static str) -> Result<Vec<u8>, String> {
    use plotters::prelude::*;
    register_font();
    let (w, h) = (1000u32, 640u32);
    let mut buf = vec![0u8; (w * h * 3) as usize];
    let by_faces = experiment != "torus";
    let x_of = |r: &Run| {
        if by_faces {
            r.accuracy.faces as f64
        } else {
            r.spacing
        }
    };
    let runs: Vec<&Run> = results
        .runs
        .iter()
        .filter(|r| r.experiment == experiment && r.error() > 0.0)
        .collect();
    if runs.is_empty() {
        return Err(format!("no {experiment} runs to plot"));
    }
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, 0.0f64, f64::MAX, 0.0f64);
    for r in &runs {
        x0 = x0.min(x_of(r));
        x1 = x1.max(x_of(r));
        y0 = y0.min(r.error());
        y1 = y1.max(r.error());
    }
    let e = |msg: &dyn std::fmt::Display| msg.to_string();
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|x| e(&x))?;
        let caption = match experiment {
            "sphere" => "Unit sphere (cube-sphere): RMS(R − 2) against the number of faces",
            "irregular sphere" => {
                "Unit sphere from random points (Delaunay, split): RMS(R − 2) against faces"
            }
            _ => "Torus R = 2, r = 1: RMS(K − K̄) against the mean edge length h",
        };
        let mut chart = ChartBuilder::on(&root)
            .caption(caption, ("sans-serif", 22))
            .margin(18)
            .x_label_area_size(50)
            .y_label_area_size(70)
            .build_cartesian_2d(
                (x0 / 1.5..x1 * 1.5).log_scale(),
                (y0 / 2.0..y1 * 2.0).log_scale(),
            )
            .map_err(|x| e(&x))?;
        chart
            .configure_mesh()
            .x_label_formatter(&|x| tick(*x))
            .y_label_formatter(&|y| tick(*y))
            .x_desc(if by_faces {
                "faces"
            } else {
                "mean edge length h"
            })
            .y_desc(if by_faces {
                "RMS(R − 2)"
            } else {
                "RMS(K − K̄)"
            })
            .label_style(("sans-serif", 15))
            .axis_desc_style(("sans-serif", 17))
            .draw()
            .map_err(|x| e(&x))?;
        // The angle defect first and wider: on the torus grid it equals the holonomy
        // method, which is drawn over it.
        for method in METHODS.into_iter().rev() {
            let (width, size) = if method == Method::QuadAngleDefect {
                (6, 7)
            } else {
                (2, 4)
            };
            let pts: Vec<(f64, f64)> = runs
                .iter()
                .filter(|r| r.accuracy.method == method)
                .map(|r| (x_of(r), r.error()))
                .collect();
            if pts.is_empty() {
                continue;
            }
            let colour = method_colour(method);
            let order = results
                .slopes
                .iter()
                .find(|s| s.experiment == experiment && s.method == method)
                .map_or(f64::NAN, |s| s.order);
            chart
                .draw_series(LineSeries::new(pts.clone(), colour.stroke_width(width)))
                .map_err(|x| e(&x))?
                .label(format!("{} (order {order:.2})", method.name()))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], colour.stroke_width(3))
                });
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, size, colour.filled())))
                .map_err(|x| e(&x))?;
        }
        if by_faces {
            // The paper's convergence point: N = 24 578 vertices (6·64² faces).
            let n = (PAPER_SPHERE_VERTICES - 2) as f64;
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(n, y0 / 2.0), (n, y1 * 2.0)],
                    BLACK.mix(0.5).stroke_width(1),
                )))
                .map_err(|x| e(&x))?
                .label("N = 24 578 vertices (the paper's convergence)")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], BLACK.mix(0.5)));
        }
        chart
            .configure_series_labels()
            .label_font(("sans-serif", 15))
            .border_style(BLACK)
            .background_style(WHITE.mix(0.9))
            .position(if by_faces {
                SeriesLabelPosition::LowerLeft
            } else {
                SeriesLabelPosition::UpperLeft
            })
            .draw()
            .map_err(|x| e(&x))?;
        root.present().map_err(|x| e(&x))?;
    }
    png(w, h, buf)
}

/// A tick label: integers as integers, other values to three significant digits.
fn tick(x: f64) -> String {
    if x >= 1.0 && (x - x.round()).abs() < 1e-9 * x {
        format!("{}", x.round() as i64)
    } else {
        let digits = (2 - x.abs().log10().floor() as i32).max(0) as usize;
        let s = format!("{x:.digits$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    }
}

/// The exact K, the paper method's K and their difference on peaks with `m` samples a
/// side, as XY level plots on one colour range, side by side.
pub fn peaks_plot(m: usize) -> Result<Vec<u8>, String> {
    use plotters::prelude::*;
    register_font();
    let s = peaks(m);
    let mut pipeline = Pipeline::new(s.mesh.clone()).with_exact(s.exact_gaussian.clone());
    let run = |p: &mut Pipeline, method| -> Result<std::sync::Arc<Curvature>, String> {
        p.run(
            Options {
                method,
                ..Options::default()
            },
            &Silent,
        )
        .map(|o| o.curvature)
        .map_err(|e| e.to_string())
    };
    let paper = run(&mut pipeline, Method::Paper)?;
    let exact = run(&mut pipeline, Method::Exact)?;
    let diff: Vec<f64> = paper
        .faces
        .k
        .iter()
        .zip(&exact.faces.k)
        .map(|(a, b)| a - b)
        .collect();
    let (lo, hi) = colour::range(
        &exact.faces.k,
        RangeMode::Percentile {
            low: 1.0,
            high: 99.0,
        },
        true,
    );
    let scale = ColourScale::new(Colormap::CoolWarm, lo, hi);
    let faces = &s.mesh.faces;
    let panels = [
        ("exact K", exact.faces.k.as_slice()),
        ("paper method K", paper.faces.k.as_slice()),
        ("difference", diff.as_slice()),
    ];
    let side = 420usize;
    let (w, h) = ((side * 3 + 40 * 4 + 90) as u32, (side + 110) as u32);
    let mut buf = vec![255u8; (w * h * 3) as usize];
    let top = 60usize;
    for (i, (_, values)) in panels.iter().enumerate() {
        let r = level_plot(&s.mesh, faces, None, values, &scale, Plane::XY, 16, side);
        let x0 = 40 + i * (side + 40);
        for y in 0..r.height {
            for x in 0..r.width {
                let p = &r.rgba[(y * r.width + x) * 4..][..4];
                if p[3] == 0 {
                    continue;
                }
                let o = (((top + y) * w as usize) + x0 + x) * 3;
                buf[o..o + 3].copy_from_slice(&p[..3]);
            }
        }
    }
    let e = |msg: &dyn std::fmt::Display| msg.to_string();
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        let title = format!(
            "Peaks, N = {} samples on [-3, 3]²: K on one colour range [{lo:.1}, {hi:.1}] (1–99 % of the exact K); dark: undefined",
            m * m
        );
        root.draw(&Text::new(title, (40, 14), ("sans-serif", 20)))
            .map_err(|x| e(&x))?;
        for (i, (name, _)) in panels.iter().enumerate() {
            let x0 = (40 + i * (side + 40)) as i32;
            root.draw(&Text::new(name.to_string(), (x0, 40), ("sans-serif", 17)))
                .map_err(|x| e(&x))?;
        }
        // The colour bar.
        let bx = (w as usize - 70) as i32;
        for j in 0..side {
            let t = 1.0 - j as f64 / (side - 1) as f64;
            let c = scale.colour(lo + (hi - lo) * t);
            root.draw(&Rectangle::new(
                [
                    (bx, top as i32 + j as i32),
                    (bx + 18, top as i32 + j as i32 + 1),
                ],
                RGBColor(c[0], c[1], c[2]).filled(),
            ))
            .map_err(|x| e(&x))?;
        }
        for (t, v) in [(0.0, hi), (0.5, 0.5 * (lo + hi)), (1.0, lo)] {
            let y = top as i32 + (t * (side - 1) as f64) as i32;
            root.draw(&Text::new(
                format!("{v:.0}"),
                (bx + 22, y - 7),
                ("sans-serif", 14),
            ))
            .map_err(|x| e(&x))?;
        }
        root.present().map_err(|x| e(&x))?;
    }
    png(w, h, buf)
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
