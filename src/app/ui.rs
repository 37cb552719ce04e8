//! The viewer's panels. Functions here read the app and push [`Command`]s; the only state
//! they change directly is view state (settings, camera, selection of what to show).

use std::path::Path;

use eframe::egui::{self, Color32, RichText};
use eframe::egui_wgpu;
use egui_plot::{Bar, BarChart, Line, Plot, PlotImage, PlotPoint, PlotPoints, Points};
use glam::DVec3;

use super::overlay;
use super::worker::Loaded;
use super::{App, Command, Extreme, Quantity, RangeChoice};
use crate::colour::Colormap;
use crate::generate::BuiltIn;
use crate::gravity::labelling::{Direction, Labelling, Orientation};
use crate::gravity::torsion::Solver;
use crate::gravity::zweibein::{Cell, Frame, Zweibein};
use crate::gravity::Method;
use crate::levelplot::{self, Plane, Raster};
use crate::progress::Stage;
use crate::topology::Topology;

/// The faces of the stencil of `f`: n+1, n+2, n+1+2, n−1, n−2 (walking through shared
/// edges with the propagated labelling).
pub fn stencil(topo: &Topology, l: &Labelling, f: usize) -> [Option<usize>; 5] {
    let right = l.neighbour(topo, f, Direction::Right);
    let top = l.neighbour(topo, f, Direction::Top);
    let diagonal = right.and_then(|(g, label)| {
        let k = l
            .orientation
            .edge(label.start_edge as usize, Direction::Top);
        topo.across(g, k).map(|(h, _)| h)
    });
    [
        right.map(|x| x.0),
        top.map(|x| x.0),
        diagonal,
        l.neighbour(topo, f, Direction::Left).map(|x| x.0),
        l.neighbour(topo, f, Direction::Bottom).map(|x| x.0),
    ]
}

/// Saves (a crop of) an image as PNG, atomically.
pub fn save_png(
    image: &egui::ColorImage,
    crop: Option<[usize; 4]>,
    path: &Path,
) -> Result<(), String> {
    let [w, h] = image.size;
    let [x0, y0, cw, ch] = crop.unwrap_or([0, 0, w, h]);
    let (x0, y0) = (x0.min(w), y0.min(h));
    let (cw, ch) = (cw.min(w - x0).max(1), ch.min(h - y0).max(1));
    let mut rgba = Vec::with_capacity(cw * ch * 4);
    for y in y0..y0 + ch {
        for x in x0..x0 + cw {
            rgba.extend_from_slice(&image.pixels[y * w + x].to_array());
        }
    }
    let img = image::RgbaImage::from_raw(cw as u32, ch as u32, rgba).ok_or("bad image size")?;
    let mut bytes = Vec::new();
    img.write_to(
        &mut std::io::Cursor::new(&mut bytes),
        image::ImageFormat::Png,
    )
    .map_err(|e| e.to_string())?;
    crate::mesh::write_atomic(path, &bytes).map_err(|e| e.to_string())
}

/// The level plot's texture, rebuilt only when what it shows changes.
#[derive(Default)]
pub struct LevelPlotCache {
    key: Option<(u64, u64, Plane, usize, u64, Colormap)>,
    texture: Option<egui::TextureHandle>,
    raster: Option<Raster>,
    /// The bounds the plot was last fitted to (a new raster extent refits it).
    fitted: Option<[f64; 4]>,
    /// Fit the plot to the data on the next frame (F, R, a new mesh).
    pub refit: bool,
}

pub fn show(app: &mut App, ui: &mut egui::Ui) {
    menu_bar(app, ui);
    super::paper::window(app, &ui.ctx().clone());
    super::repairs::window(app, &ui.ctx().clone());
    super::files::window(app, &ui.ctx().clone());
    super::help::windows(app, &ui.ctx().clone());
    status_bar(app, ui);
    // Side panels are resizable and can be hidden (View menu); together they leave the 3D
    // view at least half the window's width, the level plot at least half its height.
    let screen = ui.ctx().content_rect();
    let (w, h) = (screen.width(), screen.height());
    let side = |default: f32| {
        let most = (0.2 * w).max(120.0);
        (default.min(most), most)
    };
    if app.settings.show_controls {
        let (default, most) = side(300.0);
        egui::Panel::left("controls")
            .resizable(true)
            .default_size(default)
            .max_size(most)
            .show(ui, |ui| {
                egui::ScrollArea::both().show(ui, |ui| controls(app, ui));
            });
    }
    if app.learn.open {
        let (default, most) = side(420.0);
        egui::Panel::right("walkthrough")
            .resizable(true)
            .default_size(default)
            .max_size(most)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| super::learn::panel(app, ui));
            });
    } else if app.settings.show_inspector {
        let (default, most) = side(330.0);
        egui::Panel::right("inspector")
            .resizable(true)
            .default_size(default)
            .max_size(most)
            .show(ui, |ui| {
                egui::ScrollArea::both().show(ui, |ui| inspector(app, ui));
            });
    }
    if app.settings.show_level_plot {
        let most = (0.45 * h).max(120.0);
        egui::Panel::bottom("level plot")
            .resizable(true)
            .default_size(320.0f32.min(most))
            .min_size(100.0f32.min(most))
            .max_size(most)
            .show(ui, |ui| {
                level_plot(app, ui);
                // A panel is as tall as its contents: fill it, or a frame without a plot
                // (no mesh yet) would shrink it for good.
                ui.allocate_space(ui.available_size());
            });
    }
    egui::CentralPanel::default().show(ui, |ui| viewport(app, ui));
}

fn menu_bar(app: &mut App, ui: &mut egui::Ui) {
    egui::Panel::top("menu").show(ui, |ui| {
        egui::MenuBar::new().ui(ui, |ui| {
            ui.menu_button("File", |ui| {
                if ui
                    .add(egui::Button::new("Open…").shortcut_text("Ctrl+O"))
                    .on_hover_text("Open a mesh, height field or point grid")
                    .clicked()
                {
                    app.commands.push(Command::OpenDialog);
                }
                ui.menu_button("Examples", |ui| {
                    for kind in BuiltIn::ALL {
                        ui.menu_button(format!("{kind:?}"), |ui| {
                            let d = kind.default_resolution();
                            for res in [d / 2, d, d * 2, d * 4] {
                                let res = res.max(kind.min_resolution());
                                let faces = kind.faces(res);
                                if ui
                                    .button(format!("resolution {res} ({faces} faces)"))
                                    .clicked()
                                {
                                    app.commands.push(Command::OpenExample(kind, res));
                                }
                            }
                        });
                    }
                });
                ui.menu_button("Height-field import", |ui| {
                    ui.label("CSV/TSV matrices and PNG heightmaps (0 = default spacing)");
                    for (i, axis) in ["dx", "dy"].into_iter().enumerate() {
                        ui.horizontal(|ui| {
                            let label = ui.label(axis);
                            ui.add(
                                egui::DragValue::new(&mut app.settings.grid_spacing[i])
                                    .range(0.0..=f64::MAX)
                                    .speed(0.001),
                            )
                            .labelled_by(label.id)
                            .on_hover_text("Sample spacing of the next height field opened");
                        });
                    }
                    ui.horizontal(|ui| {
                        let label = ui.label("height of white (PNG)");
                        ui.add(egui::DragValue::new(&mut app.settings.z_scale).speed(0.01))
                            .labelled_by(label.id)
                            .on_hover_text("The height a PNG's brightest pixel stands for");
                    });
                });
                if ui
                    .add(egui::Button::new("Export…").shortcut_text("Ctrl+E"))
                    .on_hover_text("Write the surface coloured by R: .glb, .gltf, .ply or .csv")
                    .clicked()
                {
                    app.commands.push(Command::Export(None));
                }
                ui.menu_button("Recent", |ui| {
                    if app.settings.recent.is_empty() {
                        ui.label("(none)");
                    }
                    for p in app.settings.recent.clone() {
                        if ui
                            .button(p.display().to_string())
                            .on_hover_text("Open this file again")
                            .clicked()
                        {
                            app.commands.push(Command::Open(p));
                        }
                    }
                });
                ui.separator();
                if ui
                    .add(egui::Button::new("Quit").shortcut_text("Ctrl+Q"))
                    .on_hover_text("Close the viewer (settings are saved)")
                    .clicked()
                {
                    app.commands.push(Command::Quit);
                }
            });
            ui.menu_button("Learn", |ui| {
                if ui
                    .button("Walkthrough")
                    .on_hover_text("The method step by step on the picked face")
                    .clicked()
                {
                    app.commands
                        .push(Command::Walkthrough(Some(app.learn.step)));
                }
                ui.menu_button("Lessons", |ui| {
                    for lesson in super::learn::Lesson::ALL {
                        if ui
                            .button(lesson.title())
                            .on_hover_text("Set up the view for this lesson; closing restores it")
                            .clicked()
                        {
                            app.commands.push(Command::Lesson(lesson));
                        }
                    }
                });
            });
            ui.menu_button("View", |ui| {
                ui.checkbox(&mut app.settings.show_edges, "Edges")
                    .on_hover_text("Draw the mesh's edges");
                ui.checkbox(
                    &mut app.settings.smooth_colours,
                    "Smooth colours (vertex values, interpolated)",
                )
                .on_hover_text("Colour by the method's vertex values, interpolated across faces");
                ui.checkbox(
                    &mut app.settings.show_reliability,
                    "Reliability (hatch where the method is not consistent)",
                )
                .on_hover_text("Hatch the faces where the method's estimate is not consistent");
                ui.checkbox(
                    &mut app.settings.show_clashes,
                    "Clashes and irregular vertices",
                )
                .on_hover_text(
                    "Orange: edges where the labelling clashes; yellow crosses: valence ≠ 4",
                );
                ui.checkbox(
                    &mut app.settings.show_label_text,
                    "Labels on faces when zoomed in",
                )
                .on_hover_text("(n1, n2) on every face big enough on screen");
                ui.checkbox(&mut app.settings.show_controls, "Controls panel")
                    .on_hover_text("The left panel (hide it to give the view the room)");
                ui.checkbox(&mut app.settings.show_level_plot, "Level plot")
                    .on_hover_text("The level plot below the view");
                ui.checkbox(&mut app.repairs_open, "Repairs")
                    .on_hover_text("What was repaired on opening, and the repair options");
                ui.checkbox(&mut app.settings.show_inspector, "Inspector")
                    .on_hover_text("The right panel: the picked face's values");
                ui.checkbox(&mut app.settings.show_histogram, "Histogram")
                    .on_hover_text("The histogram of the values under the colour controls");
                ui.checkbox(&mut app.camera.orthographic, "Orthographic")
                    .on_hover_text("Orthographic instead of perspective projection");
                ui.separator();
                if ui
                    .button("Fit to view (F)")
                    .on_hover_text("Frame the surface in the view (F)")
                    .clicked()
                {
                    app.commands.push(Command::FitView);
                }
                if ui
                    .button("Reset view (R)")
                    .on_hover_text("Back to the initial direction, framed (R)")
                    .clicked()
                {
                    app.commands.push(Command::ResetView);
                }
                if ui
                    .button("Save screenshot…")
                    .on_hover_text("Save the 3D view with its colour bar as PNG")
                    .clicked()
                {
                    app.commands.push(Command::SaveScreenshot(None));
                }
                if ui
                    .button("Save screenshot of the whole window…")
                    .on_hover_text("Save the whole window as PNG")
                    .clicked()
                {
                    app.commands.push(Command::SaveWindowScreenshot(None));
                }
            });
            ui.menu_button("Help", |ui| {
                if ui
                    .button("Controls")
                    .on_hover_text("Every mouse and key binding")
                    .clicked()
                {
                    app.help.controls = true;
                }
                if ui
                    .button("Reproduce the paper")
                    .on_hover_text("Run the paper's experiments and compare with its figures")
                    .clicked()
                {
                    app.paper.open = true;
                }
                if ui
                    .button("About")
                    .on_hover_text("Version, licence, method")
                    .clicked()
                {
                    app.help.about = true;
                }
            });
        });
    });
}

fn status_bar(app: &mut App, ui: &mut egui::Ui) {
    egui::Panel::bottom("status").show(ui, |ui| {
        ui.horizontal_wrapped(|ui| {
            let Some(doc) = &app.doc else {
                // Loading, or nothing to show: a file that failed leaves no mesh.
                let text = if app.busy() {
                    "loading…".to_string()
                } else if let Some(e) = &app.error {
                    format!("no mesh loaded — {e}")
                } else {
                    "no mesh loaded: File ▸ Open… or drop a file".to_string()
                };
                ui.label(text);
                return;
            };
            let t = &doc.loaded.topology;
            ui.label(format!(
                "{}   {} faces   {} vertices   χ = {}",
                doc.loaded.name,
                t.num_faces(),
                t.num_used_vertices(),
                t.euler_characteristic()
            ));
            if let Some(c) = &doc.loaded.conversion {
                ui.separator();
                let how = if c.split {
                    let kept = if c.kept_quads > 0 {
                        format!("{} of {} quads kept, ", c.unchanged_quads, c.kept_quads)
                    } else {
                        String::new()
                    };
                    format!(
                        "{kept}{} unpaired faces split ({} irregular vertices introduced)",
                        c.split_faces - c.strip_quads - c.crossed_quads,
                        c.irregular_introduced
                    )
                } else {
                    format!("{} triangle pairs joined", c.paired)
                };
                ui.label(format!("from {} input faces: {how}", c.input_faces))
                    .on_hover_text(c.summary());
            }
            if let Some(r) = &doc.results {
                if let Some(total) = r
                    .curvature
                    .get(&Method::Holonomy)
                    .and_then(|c| c.summary().total_over_2pi)
                {
                    ui.separator();
                    // −0 prints as 0.
                    let total = total + 0.0;
                    let open = if t.is_closed() {
                        String::new()
                    } else {
                        " — open surface: the boundary term is not included".to_string()
                    };
                    ui.label(format!(
                        "Σ Φ_v / 2π = {total:.9} (χ = {}){open}",
                        t.euler_characteristic()
                    ));
                }
                if let Some(rel) = &app.reliability {
                    if let Some(msg) = rel.message() {
                        ui.separator();
                        if rel.unreliable_faces() == 0 {
                            ui.label(msg);
                        } else {
                            let text = if app.settings.show_reliability {
                                msg
                            } else {
                                format!("{msg} (hatching off)")
                            };
                            ui.label(
                                RichText::new(text).color(egui::Color32::from_rgb(230, 170, 60)),
                            );
                        }
                    }
                }
                ui.separator();
                ui.label(format!(
                    "labelling clashes {} ({} of them frame clashes)",
                    r.labelling.clashes.len(),
                    r.labelling.frame_clashes
                ))
                .on_hover_text(
                    "Links where the labelling propagated from the seed disagrees with the \
                     neighbour's labels (a closed surface always has some); frame clashes \
                     are those where the start edge (the labelling's frame) disagrees too, \
                     not only the integer labels, as on a torus's wrap-around seam",
                );
                ui.separator();
                let total: f64 = r.seconds.values().sum();
                ui.label(format!(
                    "computed in {:.3} s, loaded in {:.3} s",
                    total, doc.loaded.seconds
                ));
            }
            super::repairs::status(app, ui);
            ui.separator();
            ui.label(app.dialogs.describe());
            ui.separator();
            ui.label(format!("frame {:.1} ms", app.frame_ms));
            for m in &app.messages {
                ui.separator();
                ui.label(RichText::new(m).italics());
            }
        });
    });
}

fn controls(app: &mut App, ui: &mut egui::Ui) {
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
            super::ScaleChoice::Linear,
            "linear",
        )
        .on_hover_text("Colour proportional to the value");
        ui.selectable_value(
            &mut app.settings.scale,
            super::ScaleChoice::SymLog,
            "symlog",
        )
        .on_hover_text(
            "Symmetric log: linear within ± the median |value|, logarithmic beyond — \
                 heavy-tailed curvature shows its structure near zero and its extremes",
        );
        ui.selectable_value(
            &mut app.settings.scale,
            super::ScaleChoice::Equalised,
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

fn progress(app: &mut App, ui: &mut egui::Ui) {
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

fn histogram(app: &App, ui: &mut egui::Ui) {
    let values = app.values();
    let (lo, hi) = app.range;
    if !(hi > lo) || values.is_empty() {
        return;
    }
    let bins = 40;
    let mut counts = vec![0.0; bins];
    let areas = app
        .settings
        .area_weighted
        .then(|| app.doc.as_ref().map(|d| face_areas(&d.loaded)))
        .flatten();
    for (f, &v) in values.iter().enumerate() {
        if !v.is_finite() {
            continue;
        }
        let t = ((v - lo) / (hi - lo) * bins as f64).floor();
        if t < 0.0 || t >= bins as f64 {
            continue;
        }
        counts[t as usize] += areas.as_ref().map_or(1.0, |a| a[f]);
    }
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

fn face_areas(d: &Loaded) -> Vec<f64> {
    d.topology
        .faces
        .iter()
        .map(|q| {
            0.5 * crate::geometry::quad_normal(&q.map(|v| d.mesh.positions[v as usize])).length()
        })
        .collect()
}

fn viewport(app: &mut App, ui: &mut egui::Ui) {
    if let Some(e) = app.error.clone() {
        ui.horizontal(|ui| {
            ui.colored_label(Color32::from_rgb(255, 110, 100), format!("Error: {e}"));
            if ui
                .small_button("dismiss")
                .on_hover_text("Hide this message")
                .clicked()
            {
                app.error = None;
            }
        });
    }
    // The colour bar has a strip of its own beside the 3D view, never over the surface.
    let whole = ui.available_rect_before_wrap();
    let strip = COLOUR_BAR_STRIP.min(ui.ctx().content_rect().width() * 0.1);
    let rect = egui::Rect::from_min_max(whole.min, egui::pos2(whole.max.x - strip, whole.max.y));
    let bar_strip = egui::Rect::from_min_max(egui::pos2(rect.max.x, whole.min.y), whole.max);
    ui.painter()
        .rect_filled(bar_strip, 0.0, Color32::from_rgb(30, 31, 35));
    let response = ui.allocate_rect(rect, egui::Sense::click_and_drag());
    app.viewport_rect = Some(rect);
    app.capture_rect = Some(rect.union(bar_strip));
    let ppp = ui.ctx().pixels_per_point();
    let size = [
        (rect.width() * ppp).round().max(1.0) as u32,
        (rect.height() * ppp).round().max(1.0) as u32,
    ];
    let aspect = rect.width() as f64 / rect.height().max(1.0) as f64;

    // Camera: drag orbits, right/middle drag or shift-drag pans, scroll/pinch zooms.
    let shift = ui.input(|i| i.modifiers.shift);
    let delta = response.drag_delta();
    if response.dragged_by(egui::PointerButton::Primary) && !shift {
        app.camera.orbit(delta.x as f64, delta.y as f64);
    } else if response.dragged_by(egui::PointerButton::Secondary)
        || response.dragged_by(egui::PointerButton::Middle)
        || (response.dragged() && shift)
    {
        app.camera
            .pan(delta.x as f64, delta.y as f64, rect.height() as f64);
    }
    if response.hovered() {
        let (scroll, zoom) = ui.input(|i| (i.smooth_scroll_delta.y, i.zoom_delta()));
        let cursor = response.hover_pos().map(|p| {
            [
                ((p.x - rect.min.x) / rect.width() * 2.0 - 1.0) as f64,
                (1.0 - (p.y - rect.min.y) / rect.height() * 2.0) as f64,
            ]
        });
        let factor = (scroll as f64 * 0.002).exp() * zoom as f64;
        if factor != 1.0 {
            match cursor {
                Some(ndc) => app.zoom_at(ndc, aspect, factor),
                None => app.camera.zoom(factor),
            }
        }
        if ui.input(|i| i.key_pressed(egui::Key::F)) {
            app.commands.push(Command::FitView);
        }
        if ui.input(|i| i.key_pressed(egui::Key::R)) {
            app.commands.push(Command::ResetView);
        }
    }
    let to_ndc = |p: egui::Pos2| {
        [
            ((p.x - rect.min.x) / rect.width() * 2.0 - 1.0) as f64,
            (1.0 - (p.y - rect.min.y) / rect.height() * 2.0) as f64,
        ]
    };
    if response.clicked() || response.double_clicked() {
        if let Some(pos) = response.interact_pointer_pos() {
            let face = app.pick_at(to_ndc(pos), aspect);
            app.commands.push(Command::Pick(face));
            if let Some(f) = face {
                if app.settings.click_sets_seed || response.double_clicked() {
                    app.commands.push(Command::SetSeed(f));
                }
            }
        }
    }

    if app.has_gpu {
        if let Some(frame) = app.frame_data(size) {
            ui.painter().add(egui_wgpu::Callback::new_paint_callback(
                rect,
                super::render::Callback(frame),
            ));
        }
    } else {
        ui.painter()
            .rect_filled(rect, 0.0, Color32::from_rgb(41, 43, 48));
        ui.painter().text(
            rect.center(),
            egui::Align2::CENTER_CENTER,
            "no GPU adapter: the 3D view is off",
            egui::FontId::proportional(16.0),
            Color32::GRAY,
        );
    }
    overlay::face_labels(app, ui, rect, aspect);
    overlay::selection_marks(app, ui, rect, aspect);
    overlay::glyph_labels(app, ui, rect, aspect);
    colour_bar(app, ui, bar_strip);
}

/// Width of the strip beside the 3D view that holds the colour bar.
const COLOUR_BAR_STRIP: f32 = 110.0;

/// The colour bar in its strip (`rect`) beside the 3D view.
fn colour_bar(app: &App, ui: &egui::Ui, rect: egui::Rect) {
    let scale = app.scale();
    let bar = egui::Rect::from_min_size(
        egui::pos2(rect.min.x + 14.0, rect.min.y + 40.0),
        egui::vec2(18.0, (rect.height() * 0.55).max(60.0)),
    );
    let p = ui.painter();
    p.rect_filled(
        bar.expand2(egui::vec2(8.0, 30.0))
            .translate(egui::vec2(18.0, 0.0)),
        4.0,
        Color32::from_black_alpha(120),
    );
    let n = 128;
    for i in 0..n {
        let t0 = i as f32 / n as f32;
        // Evenly in the map's position; the ticks sit where their values fall. The
        // checkerboard has two classes: two blocks.
        let t = 1.0 - (i as f64 + 0.5) / n as f64;
        let t = if app.settings.quantity == Quantity::Checker {
            t.round()
        } else {
            t
        };
        let [r, g, b] = scale.colour_at(t);
        let y0 = bar.min.y + t0 * bar.height();
        p.rect_filled(
            egui::Rect::from_min_max(
                egui::pos2(bar.min.x, y0),
                egui::pos2(bar.max.x, y0 + bar.height() / n as f32 + 0.5),
            ),
            0.0,
            Color32::from_rgb(r, g, b),
        );
    }
    for (t, label) in app.legend() {
        let y = bar.max.y - scale.normalise(t) as f32 * bar.height();
        p.line_segment(
            [egui::pos2(bar.max.x, y), egui::pos2(bar.max.x + 5.0, y)],
            egui::Stroke::new(1.0, Color32::WHITE),
        );
        p.text(
            egui::pos2(bar.max.x + 8.0, y),
            egui::Align2::LEFT_CENTER,
            label,
            egui::FontId::proportional(11.0),
            Color32::WHITE,
        );
    }
    let title = format!(
        "{} {}\n{}",
        short_quantity(app.settings.quantity),
        app.settings.quantity.unit(),
        if app.settings.quantity.signed() || app.settings.quantity == Quantity::LogResidual {
            app.settings.method.name()
        } else {
            "labelling"
        }
    );
    p.text(
        egui::pos2(bar.center().x + 10.0, bar.min.y - 6.0),
        egui::Align2::CENTER_BOTTOM,
        title,
        egui::FontId::proportional(12.0),
        Color32::WHITE,
    );
    let [r, g, b] = scale.nan;
    let nan = egui::Rect::from_min_size(
        egui::pos2(bar.min.x, bar.max.y + 10.0),
        egui::vec2(18.0, 10.0),
    );
    p.rect_filled(nan, 0.0, Color32::from_rgb(r, g, b));
    p.text(
        egui::pos2(nan.max.x + 8.0, nan.center().y),
        egui::Align2::LEFT_CENTER,
        "undefined",
        egui::FontId::proportional(11.0),
        Color32::WHITE,
    );
}

fn short_quantity(q: Quantity) -> &'static str {
    match q {
        Quantity::R => "R",
        Quantity::K => "K",
        Quantity::Difference => "ΔK",
        Quantity::N1 => "n1",
        Quantity::N2 => "n2",
        Quantity::Checker => "n1+n2 mod 2",
        Quantity::BfsOrder => "BFS order",
        Quantity::LogResidual => "log10 residual",
    }
}

/// Labels for the colour bar's ticks: as few digits as keep every label distinct and within
/// a thousandth of the ticks' spacing of its tick (a narrow range such as the sphere's
/// 2.0008 … 2.0010 needs five decimals, a wide one none); exponent notation for magnitudes
/// from 10⁴ or under 10⁻³.
pub(super) fn format_ticks(ticks: &[f64]) -> Vec<String> {
    let one = |t: f64, digits: usize| -> String {
        if t == 0.0 {
            "0".into()
        } else if t.abs() >= 1e4 || t.abs() < 1e-3 {
            format!("{t:.digits$e}", digits = digits.min(6))
        } else {
            let s = format!("{t:.digits$}");
            if s.contains('.') {
                s.trim_end_matches('0').trim_end_matches('.').to_string()
            } else {
                s
            }
        }
    };
    let gap = ticks
        .windows(2)
        .map(|w| (w[1] - w[0]).abs())
        .fold(f64::INFINITY, f64::min);
    let tolerance = if gap.is_finite() {
        1e-3 * gap
    } else {
        1e-6 * ticks.first().map_or(1.0, |t| t.abs())
    };
    let mut labels = Vec::new();
    for digits in 0..=12 {
        labels = ticks.iter().map(|&t| one(t, digits)).collect();
        let mut sorted = labels.clone();
        sorted.sort();
        sorted.dedup();
        let close = labels
            .iter()
            .zip(ticks)
            .all(|(l, t)| l.parse::<f64>().is_ok_and(|x| (x - t).abs() <= tolerance));
        if sorted.len() == labels.len() && close {
            break;
        }
    }
    labels
}

/// Room the level plot's axes take (tick labels and axis names), in points: below the
/// plot and left of it.
const LEVEL_PLOT_X_AXIS: f32 = 38.0;
const LEVEL_PLOT_Y_AXIS: f32 = 56.0;

fn level_plot(app: &mut App, ui: &mut egui::Ui) {
    ui.horizontal(|ui| {
        ui.label("Level plot:");
        for p in Plane::ALL {
            ui.selectable_value(&mut app.settings.plane, p, p.name())
                .on_hover_text(match p {
                    Plane::Labels => "Each face at its label (n1, n2)",
                    _ => "The surface seen along the third axis (the nearest face shows)",
                });
        }
        ui.add(egui::Slider::new(&mut app.settings.levels, 2..=40).text("levels"))
            .on_hover_text("Number of filled levels, even steps of the colour scale");
    });
    let Some(doc) = &app.doc else {
        return;
    };
    let scale = app.scale();
    let range_bits =
        scale.min.to_bits() ^ scale.max.to_bits().rotate_left(17) ^ (scale.below.is_some() as u64);
    let key = (
        doc.generation,
        app.derived.generation,
        app.settings.plane,
        app.settings.levels,
        range_bits,
        app.settings.colormap,
    );
    if app.level.key != Some(key) {
        let labelling = doc.results.as_ref().map(|r| r.labelling.as_ref());
        let raster = levelplot::level_plot(
            &doc.loaded.mesh,
            &doc.loaded.topology.faces,
            labelling,
            app.values(),
            &scale,
            app.settings.plane,
            app.settings.levels,
            480,
        );
        let image =
            egui::ColorImage::from_rgba_unmultiplied([raster.width, raster.height], &raster.rgba);
        let options = egui::TextureOptions::NEAREST;
        match &mut app.level.texture {
            Some(t) => t.set(image, options),
            None => app.level.texture = Some(ui.ctx().load_texture("level plot", image, options)),
        }
        app.level.raster = Some(raster);
        app.level.key = Some(key);
    }
    let (Some(texture), Some(raster)) = (&app.level.texture, &app.level.raster) else {
        return;
    };
    let [u0, v0, u1, v1] = raster.bounds;
    let (xa, ya) = app.settings.plane.axes();
    let picked = app.picked;
    let d = &doc.loaded;
    // Equal aspect, and a plot the shape of the data so that the data fills it: the width
    // follows from the height (less the axes' room) where the panel is wider than that.
    let height = ui.available_height().max(120.0);
    let aspect = ((u1 - u0) / (v1 - v0).max(1e-300)).clamp(0.05, 20.0) as f32;
    let (axis_x, axis_y) = (LEVEL_PLOT_X_AXIS, LEVEL_PLOT_Y_AXIS);
    let full = ui.available_width().max(1.0);
    let width = ((height - axis_x) * aspect + axis_y).max(160.0).min(full);
    let refit = app.level.refit || app.level.fitted != Some(raster.bounds);
    app.level.refit = false;
    app.level.fitted = Some(raster.bounds);
    let mut plot = Plot::new("level plot")
        .data_aspect(1.0)
        .width(width)
        .height(height)
        .x_axis_label(xa)
        .y_axis_label(ya)
        .include_x(u0)
        .include_x(u1)
        .include_y(v0)
        .include_y(v1);
    if refit {
        plot = plot.reset();
    }
    let response = ui
        .horizontal(|ui| {
            ui.add_space(((full - width) * 0.5).max(0.0));
            plot.show(ui, |p| {
                p.image(PlotImage::new(
                    "values",
                    texture.id(),
                    PlotPoint::new((u0 + u1) * 0.5, (v0 + v1) * 0.5),
                    egui::vec2((u1 - u0) as f32, (v1 - v0) as f32),
                ));
                if let Some(f) = picked {
                    let c = match app.settings.plane {
                        Plane::XY => {
                            let c = d.face_centre(f);
                            [c.x, c.y]
                        }
                        Plane::YZ => {
                            let c = d.face_centre(f);
                            [c.y, c.z]
                        }
                        Plane::XZ => {
                            let c = d.face_centre(f);
                            [c.x, c.z]
                        }
                        Plane::Labels => doc
                            .results
                            .as_ref()
                            .map(|r| {
                                let l = r.labelling.cells[f];
                                [l.n1 as f64, l.n2 as f64]
                            })
                            .unwrap_or([0.0, 0.0]),
                    };
                    p.points(
                        Points::new("picked", vec![c])
                            .radius(5.0)
                            .color(Color32::YELLOW),
                    );
                }
                p.pointer_coordinate()
            })
        })
        .inner;
    if let Some(coord) = response.inner {
        if let Some(f) = raster.face_at(coord.x, coord.y) {
            let value = app.values().get(f).copied().unwrap_or(f64::NAN);
            let origin = app
                .doc
                .as_ref()
                .and_then(|d| d.loaded.input_faces.as_ref())
                .map_or(String::new(), |o| {
                    format!(" ({} of the file)", o.describe(f))
                });
            response
                .response
                .clone()
                .on_hover_text(format!("face {f}{origin}: {value:.6}"));
            if response.response.clicked() {
                app.commands.push(Command::Pick(Some(f)));
            }
        }
    }
}

fn vec3(v: DVec3) -> String {
    format!("({:.5}, {:.5}, {:.5})", v.x, v.y, v.z)
}

fn inspector(app: &mut App, ui: &mut egui::Ui) {
    // Values never wrap mid-number: a long line scrolls sideways instead.
    ui.style_mut().wrap_mode = Some(egui::TextWrapMode::Extend);
    ui.heading("Inspector");
    ui.horizontal(|ui| {
        if ui
            .button("jump to min")
            .on_hover_text("Pick the face with the smallest value and look at it")
            .clicked()
        {
            app.commands.push(Command::JumpTo(Extreme::Min));
        }
        if ui
            .button("jump to max")
            .on_hover_text("Pick the face with the largest value and look at it")
            .clicked()
        {
            app.commands.push(Command::JumpTo(Extreme::Max));
        }
    });
    let (Some(doc), Some(f)) = (&app.doc, app.picked) else {
        ui.label("Click a face to inspect it.");
        return;
    };
    let d = &doc.loaded;
    ui.label(RichText::new(format!("face {f}")).strong())
        .on_hover_text("The quad's number in the mesh the method runs on (from 0)");
    if let Some(origins) = &d.input_faces {
        ui.label(format!("{} of the file", origins.describe(f)))
            .on_hover_text(
                "The face (or the two triangles joined into this quad) as the file numbers \
                 them: from 1 in an OBJ, from 0 in PLY, OFF and the rest",
            );
    }
    let Some(r) = &doc.results else {
        return;
    };
    let l = &r.labelling;
    let label = l.cells[f];
    ui.label(format!(
        "(n1, n2) = ({}, {}),  start edge {}",
        label.n1, label.n2, label.start_edge
    ));
    let st = stencil(&d.topology, l, f);
    let name = |x: Option<usize>| x.map_or("–".to_string(), |g| g.to_string());
    ui.label(format!(
        "n+1: {}   n+2: {}   n+1+2: {}\nn−1: {}   n−2: {}",
        name(st[0]),
        name(st[1]),
        name(st[2]),
        name(st[3]),
        name(st[4])
    ));
    let cell = Cell::new(
        &d.mesh.positions,
        &d.topology.faces[f],
        l.orientation,
        label.start_edge as usize,
    );
    ui.separator();
    ui.label(format!("E1 = {}", vec3(cell.e1())));
    ui.label(format!("E2 = {}", vec3(cell.e2())));
    ui.label(format!("area |E1 × E2| = {:.6e}", cell.area()));
    if let Some(frame) = Frame::triangular_gauge(cell.e1(), cell.e2()) {
        let z = Zweibein::new(&frame, cell.e1(), cell.e2());
        let g = z.metric();
        ui.label(format!(
            "zweibein e_μ^a = [[{:.5}, {:.5}], [{:.5}, {:.5}]]",
            z.e[0][0], z.e[0][1], z.e[1][0], z.e[1][1]
        ));
        ui.label(format!(
            "metric g_μν = [[{:.5}, {:.5}], [{:.5}, {:.5}]]",
            g[0][0], g[0][1], g[1][0], g[1][1]
        ));
        if let Some(c) = Zweibein::in_xy_chart(cell.a, cell.b, cell.c) {
            let h = cell.e1().length();
            ui.label(format!(
                "(x, y)-chart form × |E1|: [[{:.5}, {:.5}], [{:.5}, {:.5}]]",
                c.e[0][0] * h,
                c.e[0][1] * h,
                c.e[1][0] * h,
                c.e[1][1] * h
            ));
        }
    }
    ui.separator();
    for (m, c) in &r.curvature {
        let fv = &c.faces;
        let why = fv.undefined[f]
            .map(|u| format!(" — undefined: {}", u.name()))
            .unwrap_or_default();
        let mut line = format!(
            "{}: R = {:.6}, K = {:.6}{}",
            m.name(),
            fv.r[f],
            fv.k[f],
            why
        );
        if *m == Method::Paper || *m == Method::Holonomy {
            line.push_str(&format!(
                "\n   θ1 = {:.6}, θ2 = {:.6}, residual {:.2e}",
                fv.theta1[f], fv.theta2[f], fv.residual[f]
            ));
            if fv.phi[f].is_finite() {
                line.push_str(&format!(", Φ = {:.6e}", fv.phi[f]));
            }
        }
        let text = if *m == app.settings.method {
            RichText::new(line).strong()
        } else {
            RichText::new(line)
        };
        ui.label(text);
    }
    if let Some(e) = &d.exact {
        let q = d.topology.faces[f];
        let k: f64 = q.iter().map(|&v| e[v as usize]).sum::<f64>() * 0.25;
        ui.label(format!("exact K̄ = {k:.6} (mean of the corners)"));
    }
}

#[cfg(test)]
mod tests {
    use super::format_ticks;

    #[test]
    fn tick_labels_are_distinct_and_short() {
        assert_eq!(
            format_ticks(&[2.0008, 2.00085, 2.0009, 2.001]),
            ["2.0008", "2.00085", "2.0009", "2.001"]
        );
        assert_eq!(
            format_ticks(&[-20.0, 0.0, 0.5, 20.0]),
            ["-20", "0", "0.5", "20"]
        );
        assert_eq!(format_ticks(&[1e-4, 2e-4]), ["1e-4", "2e-4"]);
        assert_eq!(format_ticks(&[1.5e5, 1.55e5]), ["1.50e5", "1.55e5"]);
        assert_eq!(format_ticks(&[-100.0, 0.0, 100.0]), ["-100", "0", "100"]);
    }
}
