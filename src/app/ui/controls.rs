//! The side panel's controls, the progress of the running stages and the histogram.

use eframe::egui::{self, Color32};
use egui_plot::{Bar, BarChart, Line, Plot, PlotPoints};

use crate::app::worker::Loaded;
use crate::app::{App, Command, Quantity, RangeChoice};
use crate::colour::Colormap;
use crate::gravity::labelling::Orientation;
use crate::gravity::torsion::Solver;
use crate::gravity::Method;
use crate::progress::Stage;

pub(super) fn controls(app: &mut App, ui: &mut egui::Ui) {
    ui.heading("Labelling");
    if let Some(doc) = &app.doc {
        let n = doc.loaded.mesh.faces.len();
        let mut seed = doc.seed;
        ui.horizontal(|ui| {
            let label = ui.label("seed face");
            if ui
                .add(egui::DragValue::new(&mut seed).range(0..=n.saturating_sub(1)))
                .labelled_by(label.id)
                .on_hover_text("The face labelled (0, 0), where the labelling's BFS starts")
                .changed()
            {
                app.commands.push(Command::SetSeed(seed));
            }
            if let Some(p) = app.picked {
                if ui
                    .button("use picked")
                    .on_hover_text("Make the picked face the seed")
                    .clicked()
                {
                    app.commands.push(Command::SetSeed(p));
                }
            }
        });
        let mut start = doc.start_edge;
        ui.horizontal(|ui| {
            ui.label("start edge");
            for k in 0..4 {
                if ui
                    .selectable_value(&mut start, k, k.to_string())
                    .on_hover_text(format!(
                        "The seed's edge {k} (in the file's corner order) is its +n1 side"
                    ))
                    .clicked()
                {
                    app.commands.push(Command::SetStartEdge(k));
                }
            }
        });
    }
    let mut o = app.settings.orientation;
    ui.horizontal(|ui| {
        if ui
            .radio_value(&mut o, Orientation::Anticlockwise, "anticlockwise")
            .on_hover_text("+n2 is +n1 turned anticlockwise about the outward normal")
            .clicked()
            || ui
                .radio_value(&mut o, Orientation::Clockwise, "clockwise")
                .on_hover_text("+n2 is +n1 turned clockwise about the outward normal")
                .clicked()
        {
            app.commands.push(Command::SetOrientation(o));
        }
    });
    ui.checkbox(&mut app.settings.click_sets_seed, "a click sets the seed")
        .on_hover_text("Clicking a face in the 3D view makes it the seed (else it only picks it)");
    ui.horizontal(|ui| {
        let n = app.doc.as_ref().map_or(0, |d| d.loaded.mesh.faces.len());
        let mut step = app.bfs_step.unwrap_or(n);
        if ui
            .add(egui::Slider::new(&mut step, 0..=n).text("BFS wave"))
            .on_hover_text("Show only the first faces the labelling's BFS reached")
            .changed()
        {
            app.bfs_step = (step < n).then_some(step);
        }
        let label = if app.playing { "pause" } else { "play" };
        if ui
            .button(label)
            .on_hover_text("Animate the BFS wave from the seed")
            .clicked()
        {
            app.playing = !app.playing;
            if app.playing && app.bfs_step.is_none() {
                app.bfs_step = Some(0);
            }
        }
    });

    ui.separator();
    ui.heading("Solver");
    let mut s = app.settings.solver;
    ui.horizontal(|ui| {
        if ui
            .radio_value(&mut s, Solver::Closed, "closed form")
            .on_hover_text("Solve each cell's torsion condition in closed form (METHOD §3)")
            .clicked()
            || ui
                .radio_value(&mut s, Solver::Newton, "Newton")
                .on_hover_text(
                    "Solve it by Newton's method, as the paper does, and plot the residuals",
                )
                .clicked()
        {
            app.commands.push(Command::SetSolver(s));
        }
    });
    progress(app, ui);

    ui.separator();
    ui.heading("Colour");
    egui::ComboBox::from_label("quantity")
        .selected_text(app.settings.quantity.name())
        .show_ui(ui, |ui| {
            for q in Quantity::ALL {
                ui.selectable_value(&mut app.settings.quantity, q, q.name());
            }
        })
        .response
        .on_hover_text("What colours the faces");
    let methods: Vec<Method> = app
        .results()
        .map(|r| r.curvature.keys().copied().collect())
        .unwrap_or_else(|| {
            vec![
                Method::Paper,
                Method::Holonomy,
                Method::Holonomy2,
                Method::AngleDefect,
                Method::Quadric,
            ]
        });
    egui::ComboBox::from_label("method")
        .selected_text(app.settings.method.name())
        .show_ui(ui, |ui| {
            for m in &methods {
                ui.selectable_value(&mut app.settings.method, *m, m.name())
                    .on_hover_text(m.describe());
            }
        })
        .response
        .on_hover_text("The curvature estimator shown (the CLI's --method)");
    if app.settings.quantity == Quantity::Difference {
        egui::ComboBox::from_label("minus")
            .selected_text(app.settings.compare_with.name())
            .show_ui(ui, |ui| {
                for m in &methods {
                    ui.selectable_value(&mut app.settings.compare_with, *m, m.name())
                        .on_hover_text(m.describe());
                }
            })
            .response
            .on_hover_text("The estimator subtracted in the difference view");
    }
    egui::ComboBox::from_label("colormap")
        .selected_text(app.settings.colormap.name())
        .show_ui(ui, |ui| {
            for c in Colormap::ALL {
                ui.selectable_value(&mut app.settings.colormap, c, c.name());
            }
        })
        .response
        .on_hover_text("The colour table (published turbo, viridis, RdBu tables)");
    let before = (
        app.settings.range,
        app.settings.percentile,
        app.settings.symmetric,
        app.settings.manual,
    );
    ui.horizontal(|ui| {
        ui.selectable_value(
            &mut app.settings.range,
            RangeChoice::Percentile,
            "percentile",
        )
        .on_hover_text("The range between two percentiles of the values (outliers clipped)");
        ui.selectable_value(&mut app.settings.range, RangeChoice::MinMax, "min–max")
            .on_hover_text("The range of all finite values");
        ui.selectable_value(&mut app.settings.range, RangeChoice::Manual, "manual")
            .on_hover_text("A range you type (kept for this mesh and quantity)");
    });
    ui.horizontal(|ui| {
        ui.selectable_value(
            &mut app.settings.scale,
            crate::app::ScaleChoice::Linear,
            "linear",
        )
        .on_hover_text("Colour proportional to the value");
        ui.selectable_value(
            &mut app.settings.scale,
            crate::app::ScaleChoice::SymLog,
            "symlog",
        )
        .on_hover_text(
            "Symmetric log: linear within ± the median |value|, logarithmic beyond — \
                 heavy-tailed curvature shows its structure near zero and its extremes",
        );
        ui.selectable_value(
            &mut app.settings.scale,
            crate::app::ScaleChoice::Equalised,
            "equalised",
        )
        .on_hover_text(
            "Histogram-equalised: each colour covers about as many faces (the colour bar's \
                 ticks are the values at even steps of the data's distribution)",
        );
        ui.label("scale");
    });
    match app.settings.range {
        RangeChoice::Percentile => {
            ui.add(egui::Slider::new(&mut app.settings.percentile[0], 0.0..=50.0).text("low %"))
                .on_hover_text("The percentile at the bottom of the colour bar");
            ui.add(egui::Slider::new(&mut app.settings.percentile[1], 50.0..=100.0).text("high %"))
                .on_hover_text("The percentile at the top of the colour bar");
        }
        RangeChoice::Manual => {
            ui.horizontal(|ui| {
                ui.add(
                    egui::DragValue::new(&mut app.settings.manual[0])
                        .speed(0.01)
                        .prefix("min "),
                )
                .on_hover_text("Bottom of the colour bar (drag or type)");
                ui.add(
                    egui::DragValue::new(&mut app.settings.manual[1])
                        .speed(0.01)
                        .prefix("max "),
                )
                .on_hover_text("Top of the colour bar (drag or type)");
            });
        }
        RangeChoice::MinMax => {}
    }
    ui.checkbox(
        &mut app.settings.symmetric,
        "symmetric about zero (when ≥ 5 % of faces lie each side)",
    )
    .on_hover_text("Widen the range to ±max so that zero is the diverging map's centre");
    ui.checkbox(&mut app.settings.lock_range, "lock range")
        .on_hover_text("Keep this range for other methods, quantities and meshes (to compare)");
    ui.checkbox(
        &mut app.settings.out_of_range_colours,
        "own colours below (black) and above (magenta) the range",
    )
    .on_hover_text("Show values outside the range in their own colours instead of the ends");
    let after = (
        app.settings.range,
        app.settings.percentile,
        app.settings.symmetric,
        app.settings.manual,
    );
    if before != after && !app.settings.lock_range {
        app.range = app.auto_range();
    }
    ui.label(format!(
        "range [{:.4}, {:.4}] {}",
        app.range.0,
        app.range.1,
        app.settings.quantity.unit()
    ));
    if app.settings.show_histogram {
        histogram(app, ui);
    }
}

pub(super) fn progress(app: &mut App, ui: &mut egui::Ui) {
    let status = app.worker.status();
    if status.busy {
        ui.horizontal(|ui| {
            ui.spinner();
            ui.label(format!("{}…", status.task));
            if ui
                .button("Cancel")
                .on_hover_text("Stop at the next chunk of faces; the previous results stay")
                .clicked()
            {
                app.commands.push(Command::Cancel);
            }
        });
        for stage in Stage::ALL {
            if let Some(&f) = status.stages.get(&stage) {
                ui.add(egui::ProgressBar::new(f as f32).text(format!(
                    "{} {:.0}%",
                    stage.name(),
                    f * 100.0
                )));
            }
        }
    } else if let Some(o) = app.cancelled {
        ui.horizontal(|ui| {
            ui.label("cancelled; showing the previous results");
            if ui
                .button("Recompute")
                .on_hover_text(format!(
                    "run what was cancelled: solver {:?}, {:?}, seed {}",
                    o.solver, o.orientation, o.seed
                ))
                .clicked()
            {
                app.commands.push(Command::Recompute);
            }
        });
    } else if let Some(r) = app.results() {
        let mut s: Vec<String> = r
            .seconds
            .iter()
            .map(|(k, v)| format!("{} {:.3} s", k.name(), v))
            .collect();
        if s.is_empty() {
            s.push("cached".into());
        }
        ui.label(format!("last run: {}", s.join(", ")));
    }
    if let Some(trace) = app.results().and_then(|r| r.newton.clone()) {
        ui.label(format!(
            "Newton residual per iteration ({} cells sampled)",
            trace.cells
        ));
        let to_points = |v: &[f64]| -> PlotPoints {
            v.iter()
                .enumerate()
                .map(|(i, r)| [i as f64, r.max(1e-20).log10()])
                .collect()
        };
        Plot::new("newton")
            .height(120.0)
            .y_axis_label("log10 residual")
            .x_axis_label("iteration")
            .show(ui, |p| {
                p.line(Line::new("max", to_points(&trace.max)));
                p.line(Line::new("median", to_points(&trace.median)));
            });
    }
}

/// The histogram's bin counts, recounted only when the values, the range or the weighting
/// change (a frame where nothing changed does no work per face).
#[derive(Default)]
pub struct HistogramCache {
    key: Option<(u64, u64, u64, u64, bool)>,
    counts: Vec<f64>,
}

const HISTOGRAM_BINS: usize = 40;

/// Counts (or area-weighted sums) of `values` in `bins` equal bins of `[lo, hi)`.
fn bin_counts(values: &[f64], lo: f64, hi: f64, areas: Option<&[f64]>) -> Vec<f64> {
    let bins = HISTOGRAM_BINS;
    let mut counts = vec![0.0; bins];
    for (f, &v) in values.iter().enumerate() {
        if !v.is_finite() {
            continue;
        }
        let t = ((v - lo) / (hi - lo) * bins as f64).floor();
        if t < 0.0 || t >= bins as f64 {
            continue;
        }
        counts[t as usize] += areas.map_or(1.0, |a| a[f]);
    }
    counts
}

pub(super) fn histogram(app: &mut App, ui: &mut egui::Ui) {
    let (lo, hi) = app.range;
    if !(hi > lo) || app.values().is_empty() {
        return;
    }
    let key = (
        app.doc.as_ref().map_or(0, |d| d.generation),
        app.values_generation(),
        lo.to_bits(),
        hi.to_bits(),
        app.settings.area_weighted,
    );
    if app.histogram.key != Some(key) {
        let areas = app
            .settings
            .area_weighted
            .then(|| app.doc.as_ref().map(|d| face_areas(&d.loaded)))
            .flatten();
        app.histogram.counts = bin_counts(app.values(), lo, hi, areas.as_deref());
        app.histogram.key = Some(key);
    }
    let bins = HISTOGRAM_BINS;
    let counts = &app.histogram.counts;
    let scale = app.scale();
    let width = (hi - lo) / bins as f64;
    let bars: Vec<Bar> = counts
        .iter()
        .enumerate()
        .map(|(i, &c)| {
            let x = lo + (i as f64 + 0.5) * width;
            let [r, g, b] = scale.colour(x);
            Bar::new(x, c).width(width).fill(Color32::from_rgb(r, g, b))
        })
        .collect();
    Plot::new("histogram")
        .height(110.0)
        .show_axes([true, false])
        .allow_drag(false)
        .allow_zoom(false)
        .allow_scroll(false)
        .show(ui, |p| p.bar_chart(BarChart::new("faces", bars)));
}

pub(super) fn face_areas(d: &Loaded) -> Vec<f64> {
    d.topology
        .faces
        .iter()
        .map(|q| {
            0.5 * crate::geometry::quad_normal(&q.map(|v| d.mesh.positions[v as usize])).length()
        })
        .collect()
}
