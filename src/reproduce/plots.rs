//! The experiments' plots: each method's convergence on log-log axes with its fitted order,
//! and the peaks panels (exact K, the paper method's K, their difference) as level plots,
//! drawn into a pixel buffer with the bundled font (no system fonts) and saved as PNG.

use crate::colour::{self, Colormap, ColourScale, RangeMode};
use crate::generate::peaks;
use crate::gravity::{Curvature, Method};
use crate::levelplot::{level_plot, Plane};
use crate::pipeline::{Options, Pipeline};
use crate::progress::Silent;

use super::{Results, Run, METHODS, PAPER_SPHERE_VERTICES};

const FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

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
