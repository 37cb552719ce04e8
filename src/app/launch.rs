//! Opening the viewer's window from the command line ([`Launch`], [`run`]) and the fonts
//! every window and test harness installs.

use std::path::PathBuf;
use std::time::Instant;

use eframe::egui;

use super::worker::Source;
use super::{App, ScaleChoice};
use crate::gravity::Method;

/// What the command line asks of the viewer at start.
#[derive(Default)]
pub struct Launch {
    /// Save the 3D view with its colour bar here once computed, then quit.
    pub screenshot: Option<PathBuf>,
    /// Show this method.
    pub method: Option<Method>,
    /// Colour by vertex values, interpolated.
    pub smooth: bool,
    /// The colour scale.
    pub scale: Option<ScaleChoice>,
    /// Inner size in points (default 1600 × 1000).
    pub window_size: Option<[f32; 2]>,
}

/// Opens the viewer's window on `source` (or the default surface) and runs until it
/// closes; with `launch.screenshot`, saves the 3D view once the curvature is computed and
/// quits.
pub fn run(source: Option<Source>, launch: Launch) -> anyhow::Result<()> {
    let started = Instant::now();
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_inner_size(launch.window_size.unwrap_or([1600.0, 1000.0]))
            .with_title("zweibein")
            .with_drag_and_drop(true),
        renderer: eframe::Renderer::Wgpu,
        // A size asked for on the command line is for this run: it is not saved as the
        // window's size for the next session.
        persist_window: launch.window_size.is_none(),
        ..Default::default()
    };
    eframe::run_native(
        "zweibein",
        options,
        Box::new(move |cc| {
            let mut app = App::new(cc, source);
            app.started = started;
            app.screenshot_and_quit = launch.screenshot.map(|p| (p, false));
            app.window_size = launch.window_size;
            if let Some(m) = launch.method {
                app.settings.method = m;
            }
            if let Some(s) = launch.scale {
                app.settings.scale = s;
            }
            app.settings.smooth_colours |= launch.smooth;
            Ok(Box::new(app))
        }),
    )
    .map_err(|e| anyhow::anyhow!("the viewer failed: {e}"))
}

/// egui's default fonts, with DejaVu Sans (assets/fonts, Bitstream Vera licence) as the
/// fallback for the mathematics they lack: arrows, operators, sub- and superscripts; and its
/// Greek block (a subset, `DejaVuSans-Greek.ttf`) ahead of the default font, whose χ is
/// drawn like an x.
pub(super) fn install_fonts(ctx: &egui::Context) {
    let mut fonts = egui::FontDefinitions::default();
    fonts.font_data.insert(
        "DejaVuSans".to_owned(),
        std::sync::Arc::new(egui::FontData::from_static(include_bytes!(
            "../../assets/fonts/DejaVuSans.ttf"
        ))),
    );
    fonts.font_data.insert(
        "DejaVuSansGreek".to_owned(),
        std::sync::Arc::new(egui::FontData::from_static(include_bytes!(
            "../../assets/fonts/DejaVuSans-Greek.ttf"
        ))),
    );
    for family in [egui::FontFamily::Proportional, egui::FontFamily::Monospace] {
        let list = fonts.families.entry(family).or_default();
        list.insert(0, "DejaVuSansGreek".to_owned());
        list.push("DejaVuSans".to_owned());
    }
    ctx.set_fonts(fonts);
}
