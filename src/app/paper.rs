//! Help ▸ Reproduce the paper: the experiments of `zweibein paper` on a background thread,
//! with progress and cancel, their convergence plots (egui_plot, log–log), the peaks
//! comparison and every run's Gauss–Bonnet total. Clicking a point opens that mesh with
//! that method.

use std::sync::{mpsc, Arc};

use eframe::egui::{self, Color32, RichText};
use egui_plot::{Corner, Legend, Line, Plot, PlotPoints, Points};

use super::background::{self, Reporter};
use super::{App, Command};
use crate::gravity::Method;
use crate::reproduce::{self, Limits, Results, Run, METHODS};

/// The window's state.
pub struct PaperWindow {
    /// The window is open.
    pub open: bool,
    /// Meshes with more faces are skipped.
    pub max_faces: usize,
    /// The last experiments' results.
    pub results: Option<Arc<Results>>,
    /// Why the last experiments failed.
    pub error: Option<String>,
    /// The experiments' progress (a step per mesh, each run's stages) and Cancel, which
    /// stops them inside a stage.
    reporter: Option<Arc<Reporter>>,
    replies: Option<mpsc::Receiver<Result<Results, String>>>,
}

impl Default for PaperWindow {
    fn default() -> Self {
        PaperWindow {
            open: false,
            max_faces: 400_000,
            results: None,
            error: None,
            reporter: None,
            replies: None,
        }
    }
}

impl PaperWindow {
    /// True while the experiments run.
    pub fn running(&self) -> bool {
        self.replies.is_some()
    }

    /// Starts the experiments on a background thread of their own (the UI thread never
    /// waits, and the worker stays free for the surface on screen).
    pub fn start(&mut self, ctx: &egui::Context) {
        if self.running() {
            return;
        }
        self.error = None;
        let ctx = ctx.clone();
        let reporter = Reporter::new(move || ctx.request_repaint());
        let limits = Limits {
            max_faces: self.max_faces,
        };
        self.replies = Some(background::spawn(
            "zweibein experiments",
            reporter.clone(),
            move |r, tx| {
                let _ = tx.send(reproduce::run(limits, r).map_err(|e| e.to_string()));
            },
        ));
        self.reporter = Some(reporter);
    }

    /// Stops the experiments (inside the current stage).
    pub fn cancel(&self) {
        if let Some(r) = &self.reporter {
            r.cancel();
        }
    }

    /// Meshes done, their number, and the one under way.
    fn step(&self) -> (usize, usize, String) {
        self.reporter
            .as_ref()
            .and_then(|r| r.status().step)
            .unwrap_or_default()
    }

    /// Takes the thread's answer when it has come.
    pub fn poll(&mut self) {
        let Some(rx) = &self.replies else {
            return;
        };
        match rx.try_recv() {
            Ok(Ok(results)) => {
                self.results = Some(Arc::new(results));
                self.replies = None;
            }
            Ok(Err(e)) => {
                self.error = Some(e);
                self.replies = None;
            }
            Err(mpsc::TryRecvError::Empty) => {}
            Err(mpsc::TryRecvError::Disconnected) => {
                self.error = Some("the experiments stopped unexpectedly".into());
                self.replies = None;
            }
        }
    }
}

fn colour(m: Method) -> Color32 {
    match m {
        Method::Paper => Color32::from_rgb(214, 39, 40),
        Method::Holonomy => Color32::from_rgb(60, 140, 220),
        Method::Holonomy2 => Color32::from_rgb(255, 140, 30),
        _ => Color32::from_rgb(44, 170, 44),
    }
}

/// A log–log convergence plot; returns the index (into `results.runs`) of a clicked point.
fn convergence(ui: &mut egui::Ui, results: &Results, experiment: &'static str) -> Option<usize> {
    let by_faces = experiment != "torus";
    let x_of = |r: &Run| {
        if by_faces {
            (r.accuracy.faces as f64).log10()
        } else {
            r.spacing.log10()
        }
    };
    let point = |i: usize| {
        let r = &results.runs[i];
        [x_of(r), r.error().log10()]
    };
    let indices: Vec<usize> = (0..results.runs.len())
        .filter(|&i| results.runs[i].experiment == experiment && results.runs[i].error() > 0.0)
        .collect();
    let response = Plot::new(format!("paper {experiment}"))
        .height(230.0)
        .legend(Legend::default().position(if by_faces {
            Corner::LeftBottom
        } else {
            Corner::LeftTop
        }))
        .x_axis_label(if by_faces {
            "log10 faces"
        } else {
            "log10 mean edge length h"
        })
        .y_axis_label(if by_faces {
            "log10 RMS(R − 2)"
        } else {
            "log10 RMS(K − K̄)"
        })
        .show(ui, |p| {
            // The angle defect first and wider: on the torus grid it equals the holonomy
            // method, drawn over it.
            for method in METHODS.into_iter().rev() {
                let (width, radius) = if method == Method::QuadAngleDefect {
                    (5.0, 6.0)
                } else {
                    (1.5, 4.0)
                };
                let order = results
                    .slopes
                    .iter()
                    .find(|s| s.experiment == experiment && s.method == method)
                    .map_or(f64::NAN, |s| s.order);
                let pts: Vec<[f64; 2]> = indices
                    .iter()
                    .filter(|&&i| results.runs[i].accuracy.method == method)
                    .map(|&i| point(i))
                    .collect();
                let name = format!("{} (order {order:.2})", method.name());
                p.line(
                    Line::new(name.clone(), PlotPoints::from(pts.clone()))
                        .color(colour(method))
                        .width(width),
                );
                p.points(Points::new(name, pts).radius(radius).color(colour(method)));
            }
            if by_faces {
                let x = ((reproduce::PAPER_SPHERE_VERTICES - 2) as f64).log10();
                p.line(
                    Line::new("N = 24 578 vertices (paper)", vec![[x, -3.0], [x, 0.0]])
                        .color(Color32::GRAY),
                );
            }
            p.pointer_coordinate()
        });
    let coord = response.inner?;
    if !response.response.clicked() {
        return None;
    }
    let nearest = indices.iter().copied().min_by(|&a, &b| {
        let d = |i: usize| {
            let q = point(i);
            (q[0] - coord.x).powi(2) + (q[1] - coord.y).powi(2)
        };
        d(a).total_cmp(&d(b))
    })?;
    let q = point(nearest);
    ((q[0] - coord.x).powi(2) + (q[1] - coord.y).powi(2) < 0.15f64.powi(2)).then_some(nearest)
}

/// Shows the window when it is open.
pub fn window(app: &mut App, ctx: &egui::Context) {
    app.paper.poll();
    if !app.paper.open {
        return;
    }
    let mut open = app.paper.open;
    let mut clicked = None;
    egui::Window::new("Reproduce the paper")
        .open(&mut open)
        .default_size([760.0, 820.0])
        .vscroll(true)
        .show(ctx, |ui| {
            ui.label("The experiments of `zweibein paper`: the sphere's convergence (Fig. 5), the same sphere from random points (irregular), peaks at N = 40 000 and 250 000 (Figs. 6–8, 10), the torus against resolution, and every run's Gauss–Bonnet total. Click a point to open that mesh with that method.");
            ui.horizontal(|ui| {
                let label = ui.label("largest mesh (faces)");
                ui.add(egui::DragValue::new(&mut app.paper.max_faces).range(100..=2_000_000).speed(1000))
                    .labelled_by(label.id)
                    .on_hover_text("Skip the runs on meshes larger than this");
                if app.paper.running() {
                    if ui.button("Cancel").on_hover_text("Stop after the current run").clicked() {
                        app.paper.cancel();
                    }
                } else if ui
                    .button("Run the experiments")
                    .on_hover_text("Compute every figure's runs in the background")
                    .clicked()
                {
                    app.paper.start(ctx);
                }
            });
            if app.paper.running() {
                let (done, total, what) = app.paper.step();
                let fraction = if total > 0 { done as f32 / total as f32 } else { 0.0 };
                ui.add(egui::ProgressBar::new(fraction).text(format!("{done}/{total} meshes: {what}")));
            }
            if let Some(e) = &app.paper.error {
                ui.colored_label(Color32::from_rgb(255, 110, 100), e);
            }
            let Some(results) = app.paper.results.clone() else {
                return;
            };
            ui.label(format!("{} runs in {:.1} s", results.runs.len(), results.seconds));
            ui.separator();
            ui.label(RichText::new("Sphere convergence").strong());
            clicked = clicked.or(convergence(ui, &results, "sphere"));
            ui.label(RichText::new("The sphere from random points (irregular)").strong());
            clicked = clicked.or(convergence(ui, &results, "irregular sphere"));
            ui.label(RichText::new("Torus: first against second order").strong());
            clicked = clicked.or(convergence(ui, &results, "torus"));
            ui.label(RichText::new("Fitted orders").strong());
            egui::Grid::new("paper orders").striped(true).show(ui, |ui| {
                for s in &results.slopes {
                    ui.label(s.experiment);
                    ui.label(s.method.name());
                    ui.label(format!("order {:.2}", s.order));
                    ui.end_row();
                }
            });
            ui.separator();
            ui.label(RichText::new("Peaks against the paper").strong());
            egui::Grid::new("paper peaks").striped(true).show(ui, |ui| {
                ui.label("N");
                ui.label("paper reports");
                for m in METHODS {
                    ui.label(m.name());
                }
                ui.end_row();
                for (i, m) in reproduce::PEAKS_M.iter().enumerate() {
                    ui.label(format!("{}", m * m));
                    ui.label(format!("{}", reproduce::PAPER_PEAKS_RMS[i]));
                    for method in METHODS {
                        let v = results.runs.iter().position(|r| {
                            r.experiment == "peaks" && r.resolution == *m && r.accuracy.method == method
                        });
                        match v {
                            Some(k) => {
                                if ui.link(format!("{:.4}", results.runs[k].error())).clicked() {
                                    clicked = Some(k);
                                }
                            }
                            None => {
                                ui.label("–");
                            }
                        }
                    }
                    ui.end_row();
                }
            });
            ui.label("RMS(K_f − K̄_f) over the faces where the method is defined, on [-3, 3]²; the paper's units are not stated, so compare the rates.");
            ui.separator();
            ui.label(RichText::new("Every run").strong());
            egui::Grid::new("paper runs").striped(true).show(ui, |ui| {
                for h in ["mesh", "faces", "method", "mean R", "RMS error", "Σ Φ_v / 2π"] {
                    ui.label(RichText::new(h).strong());
                }
                ui.end_row();
                for (k, r) in results.runs.iter().enumerate() {
                    if ui.link(&r.accuracy.surface).clicked() {
                        clicked = Some(k);
                    }
                    ui.label(r.accuracy.faces.to_string());
                    ui.label(r.accuracy.method.name());
                    ui.label(format!("{:.6}", r.accuracy.mean_r));
                    ui.label(format!("{:.3e}", r.error()));
                    ui.label(r.accuracy.total_over_2pi.map_or("–".into(), |t| format!("{t:.12}")));
                    ui.end_row();
                }
            });
        });
    app.paper.open = open;
    if let Some(k) = clicked {
        app.commands.push(Command::OpenPaperRun(k));
    }
}
