//! The Repairs window: what was repaired on the way in, the shape of the repaired surface,
//! the toggles that show where, and the repair options with a reload.

use eframe::egui::{self, RichText};

use super::{App, Command};

/// The status bar's part: how much was repaired, a click away from the window.
pub fn status(app: &mut App, ui: &mut egui::Ui) {
    let Some(doc) = &app.doc else {
        return;
    };
    let Some(r) = &doc.loaded.repairs else {
        return;
    };
    let strict = app.settings.strict_input;
    let text = if !r.is_empty() {
        format!("repaired: {} faces touched (Repairs…)", r.touched_faces())
    } else if strict {
        "strict: nothing repaired".to_string()
    } else {
        "no repairs".to_string()
    };
    ui.separator();
    let colour = if r.is_empty() {
        ui.visuals().text_color()
    } else {
        egui::Color32::from_rgb(60, 200, 220)
    };
    if ui
        .add(egui::Button::new(RichText::new(text).color(colour)).frame(false))
        .on_hover_text("Open the Repairs window")
        .clicked()
    {
        app.repairs_open = true;
    }
}

pub fn window(app: &mut App, ctx: &egui::Context) {
    let mut open = app.repairs_open;
    egui::Window::new("Repairs")
        .open(&mut open)
        .default_width(440.0)
        .show(ctx, |ui| body(app, ui));
    app.repairs_open = open;
}

fn body(app: &mut App, ui: &mut egui::Ui) {
    let Some(doc) = &app.doc else {
        ui.label("No mesh is loaded.");
        return;
    };
    match &doc.loaded.repairs {
        None => {
            ui.label("Built-in surfaces are generated whole: nothing to repair.");
        }
        Some(r) => {
            if r.is_empty() {
                ui.label("Nothing was repaired: the file was a valid surface as it is.");
            } else {
                egui::Grid::new("repair kinds")
                    .striped(true)
                    .num_columns(3)
                    .show(ui, |ui| {
                        ui.strong("repair");
                        ui.strong("count");
                        ui.strong("first (as the file numbers them)");
                        ui.end_row();
                        for (what, count, first) in r.kinds() {
                            if count > 0 {
                                ui.label(what);
                                ui.label(count.to_string());
                                ui.label(first);
                                ui.end_row();
                            }
                        }
                    });
                ui.label(format!(
                    "{} of the repaired surface's faces were touched by a repair.",
                    r.touched_faces()
                ));
            }
            if r.small_components.count > 0 {
                ui.label(r.small_components_note());
            }
        }
    }
    let t = &doc.loaded.topology;
    ui.separator();
    ui.label(format!(
        "Surface computed on: {} faces, χ = {}, {} boundary loops, {} components",
        t.num_faces(),
        t.euler_characteristic(),
        t.num_boundary_loops,
        t.num_components()
    ));
    if let Some(c) = &doc.loaded.conversion {
        ui.label(format!("Conversion: {}", c.summary()));
    }
    let from_non_quad = doc
        .loaded
        .marks
        .iter()
        .filter(|&&m| m & super::worker::MARK_FROM_NON_QUAD != 0)
        .count();
    ui.separator();
    ui.checkbox(
        &mut app.settings.show_repaired,
        "Highlight the repaired places (cyan)",
    )
    .on_hover_text("Tint every face a repair touched");
    ui.checkbox(
        &mut app.settings.show_from_non_quad,
        format!("Dot the {from_non_quad} quads made from unpaired triangles and n-gons"),
    )
    .on_hover_text("Where the quad conversion had to split faces through their centroid");
    ui.separator();
    ui.label("When opening files:");
    ui.checkbox(
        &mut app.settings.strict_input,
        "Strict: refuse what would be repaired, naming it",
    )
    .on_hover_text("The CLI's --strict: a defective file is an error, not repaired");
    ui.horizontal(|ui| {
        let label = ui.label("Weld vertices closer than");
        ui.add(
            egui::DragValue::new(&mut app.settings.weld_tolerance)
                .range(0.0..=0.1)
                .speed(1e-6)
                .max_decimals(8),
        )
        .labelled_by(label.id)
        .on_hover_text("The CLI's --weld-tolerance: merge near-duplicate vertices");
        ui.label("× the bounding-box diagonal (0 = off)");
    });
    let is_file = matches!(doc.loaded.source, super::worker::Source::File(_));
    if ui
        .add_enabled(
            is_file,
            egui::Button::new("Reload the file with these options"),
        )
        .on_hover_text("Open the file again with the options above")
        .clicked()
    {
        app.commands.push(Command::Reload);
    }
}
