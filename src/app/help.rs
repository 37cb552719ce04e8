//! Help ▸ Controls (every mouse and key binding) and Help ▸ About, and the shortcuts.

use eframe::egui;

use super::{App, Command};

/// Every binding of the viewer, as (what you do, what it does). The README's viewer section
/// lists the same (a test checks).
pub const CONTROLS: &[(&str, &str)] = &[
    ("left drag", "orbit the camera"),
    ("right or middle drag, shift + drag", "pan"),
    ("scroll, pinch", "zoom towards the point under the cursor"),
    ("click a face", "select it (inspector, stencil)"),
    ("double-click a face", "make it the seed face"),
    ("F", "fit the surface to the view"),
    ("R", "reset the view"),
    ("Ctrl+O", "open a file"),
    ("Ctrl+E", "export the surface"),
    ("Ctrl+Q", "quit"),
    ("drop a file on the window", "open it"),
];

/// Which help window is open.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct HelpWindows {
    /// Help ▸ Controls is open.
    pub controls: bool,
    /// Help ▸ About is open.
    pub about: bool,
}

/// The application-wide shortcuts (Ctrl on Linux and Windows, Cmd on macOS).
pub fn shortcuts(app: &mut App, ctx: &egui::Context) {
    use egui::{Key, KeyboardShortcut, Modifiers};
    let pressed = |key| {
        ctx.input_mut(|i| i.consume_shortcut(&KeyboardShortcut::new(Modifiers::COMMAND, key)))
    };
    if pressed(Key::O) {
        app.commands.push(Command::OpenDialog);
    }
    if pressed(Key::E) {
        app.commands.push(Command::Export(None));
    }
    if pressed(Key::Q) {
        app.commands.push(Command::Quit);
    }
}

/// Shows the help windows that are open.
pub fn windows(app: &mut App, ctx: &egui::Context) {
    let mut open = app.help.controls;
    egui::Window::new("Controls")
        .open(&mut open)
        .show(ctx, |ui| {
            egui::Grid::new("controls").striped(true).show(ui, |ui| {
                for (what, does) in CONTROLS {
                    ui.strong(*what);
                    ui.label(*does);
                    ui.end_row();
                }
            });
        });
    app.help.controls = open;
    let mut open = app.help.about;
    egui::Window::new("About zweibein")
        .open(&mut open)
        .show(ctx, |ui| {
            ui.label(format!("zweibein {}", env!("CARGO_PKG_VERSION")));
            ui.label(
                "The curvature of any surface by the discrete-gravity method of \
                 Chamseddine, Malaeb and Najem: spin connections from a torsion condition \
                 on a quad mesh labelled (n1, n2) from a seed face, with the classical \
                 estimators beside it.",
            );
            ui.label(format!("Licence: {}", env!("CARGO_PKG_LICENSE")));
            ui.label("Fonts: DejaVu Sans (Bitstream Vera licence).");
        });
    app.help.about = open;
}
