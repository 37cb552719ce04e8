//! The viewer's panels. Functions here read the app and push [`Command`]s; the only state
//! they change directly is view state (settings, camera, selection of what to show).
//! `controls` (the side panel, progress, histogram), `view3d` (the 3D view and its colour
//! bar), `plot` (the level plot), `inspector` (the picked face); here the frame's layout,
//! the menus and the status bar.

mod controls;
mod inspector;
mod plot;
mod view3d;

pub use controls::HistogramCache;
pub use plot::LevelPlotCache;

use controls::controls;
use eframe::egui::{self, RichText};
use inspector::inspector;
use plot::level_plot;
use view3d::viewport;

use crate::app::{App, Command};
use crate::generate::BuiltIn;

pub fn show(app: &mut App, ui: &mut egui::Ui) {
    app.refresh_invariants();
    menu_bar(app, ui);
    super::paper::window(app, &ui.ctx().clone());
    super::repairs::window(app, &ui.ctx().clone());
    super::files::window(app, &ui.ctx().clone());
    super::formula::window(app, &ui.ctx().clone());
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
                            ui.label(kind.describe());
                            ui.separator();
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
                if ui
                    .button("New surface from formula…")
                    .on_hover_text(
                        "A height field, parametric patch or implicit surface typed as text, \
                         with its exact curvature; a gallery of presets",
                    )
                    .clicked()
                {
                    app.formula.open = true;
                }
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
                .on_hover_text(format!(
                    "Orange: edges where the labelling clashes; yellow crosses: valence ≠ 4 \
                     (each kind only while there are at most {} of it)",
                    crate::app::overlay::MARKS_AT_MOST
                ));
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
                if let Some(total) = app.invariants().and_then(|i| i.holonomy_over_2pi) {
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
