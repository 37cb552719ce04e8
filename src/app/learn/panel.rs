//! The walkthrough panel: the step chooser, its text, formula and numbers.

use eframe::egui::{self, RichText};

use crate::app::{App, Command};

use super::content::Step;
use super::numbers::numbers;

/// The walkthrough panel.
pub fn panel(app: &mut App, ui: &mut egui::Ui) {
    let step = app.learn.step;
    ui.horizontal(|ui| {
        ui.heading("Walkthrough");
        if ui
            .small_button("close")
            .on_hover_text("Close the walkthrough and restore the view")
            .clicked()
        {
            app.commands.push(Command::Walkthrough(None));
        }
    });
    ui.horizontal(|ui| {
        if ui
            .add_enabled(step.previous().is_some(), egui::Button::new("◀ Previous"))
            .on_hover_text("The previous step")
            .clicked()
        {
            if let Some(s) = step.previous() {
                app.commands.push(Command::Walkthrough(Some(s)));
            }
        }
        ui.label(format!("step {} of {}", step.index() + 1, Step::ALL.len()));
        if ui
            .add_enabled(step.next().is_some(), egui::Button::new("Next ▶"))
            .on_hover_text("The next step")
            .clicked()
        {
            if let Some(s) = step.next() {
                app.commands.push(Command::Walkthrough(Some(s)));
            }
        }
    });
    egui::ComboBox::from_id_salt("walkthrough step")
        .selected_text(step.title())
        .width((ui.available_width() - 12.0).max(120.0))
        .show_ui(ui, |ui| {
            for s in Step::ALL {
                if ui
                    .selectable_label(s == step, format!("{}. {}", s.index() + 1, s.title()))
                    .clicked()
                {
                    app.commands.push(Command::Walkthrough(Some(s)));
                }
            }
        })
        .response
        .on_hover_text("Jump to any step");
    ui.separator();
    ui.label(RichText::new(step.title()).strong().size(17.0));
    ui.label(step.explanation());
    ui.add_space(4.0);
    egui::Frame::group(ui.style()).show(ui, |ui| {
        ui.add(egui::Label::new(RichText::new(step.formula()).size(15.0).monospace()).wrap());
    });
    ui.add_space(4.0);
    ui.horizontal(|ui| {
        match app.learn.cell {
            Some(f) => ui.label(format!("cell n = face {f}")),
            None => ui.label("no cell"),
        };
        if let Some(p) = app.picked.filter(|p| Some(*p) != app.learn.cell) {
            if ui
                .button(format!("use picked face {p}"))
                .on_hover_text("Walk through the method on the picked face")
                .clicked()
            {
                app.commands.push(Command::WalkthroughCell(Some(p)));
            }
        }
        if ui
            .small_button("auto")
            .on_hover_text("Let the walkthrough choose a regular interior cell")
            .clicked()
        {
            app.commands.push(Command::WalkthroughCell(None));
        }
    });
    if step == Step::Plaquette {
        ui.add(
            egui::Slider::new(&mut app.learn.magnify, 1.0..=50.0)
                .logarithmic(true)
                .text("draw angles ×"),
        )
        .on_hover_text("Magnify the frame rotations so that the small angles show");
    }
    ui.separator();
    // Wrapped, so that long lines never widen the panel (and move its buttons).
    for l in numbers(app, step) {
        ui.add(egui::Label::new(RichText::new(l).monospace()).wrap());
    }
    ui.separator();
    if ui
        .button("Save slide (whole window)…")
        .on_hover_text("Save the whole window as PNG, for a lecture")
        .clicked()
    {
        app.commands.push(Command::SaveWindowScreenshot(None));
    }
}
