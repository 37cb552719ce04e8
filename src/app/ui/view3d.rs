//! The 3D view (paint callback, camera input, picking, hover) and its colour bar.

use eframe::egui::{self, Color32};
use eframe::egui_wgpu;

use crate::app::overlay;
use crate::app::{App, Command, Quantity};

pub(super) fn viewport(app: &mut App, ui: &mut egui::Ui) {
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
    let was_moving = app.moving;
    app.moving = response.dragged() && delta != egui::Vec2::ZERO;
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
            app.moving = true;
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

    if app.moving || was_moving {
        // One more frame after the camera stops, drawn whole.
        ui.ctx().request_repaint();
    }
    if app.has_gpu {
        if let Some(frame) = app.frame_data(size) {
            ui.painter().add(egui_wgpu::Callback::new_paint_callback(
                rect,
                crate::app::render::Callback(frame),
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
    app.colour_bar_fits = colour_bar(app, ui, bar_strip);
}

/// Width of the strip beside the 3D view that holds the colour bar.
pub(super) const COLOUR_BAR_STRIP: f32 = 110.0;

/// The colour bar in its strip (`rect`) beside the 3D view. In a narrow strip (a small
/// window) the bar moves to the strip's edge and its labels take a smaller font, down to
/// [`SMALLEST_LABEL`], so that they fit; returns whether every label fits in the strip.
pub(super) fn colour_bar(app: &App, ui: &egui::Ui, rect: egui::Rect) -> bool {
    let scale = app.scale();
    let legend = app.legend();
    let p = ui.painter();
    let narrow = rect.width() < COLOUR_BAR_STRIP;
    let bar = egui::Rect::from_min_size(
        egui::pos2(
            rect.min.x + if narrow { 4.0 } else { 14.0 },
            rect.min.y + 40.0,
        ),
        // Room below for the swatch of undefined faces, in a short window too.
        egui::vec2(
            if narrow { 12.0 } else { 18.0 },
            (rect.height() * 0.55)
                .max(60.0)
                .min(rect.height() - 66.0)
                .max(20.0),
        ),
    );
    // The labels' font: 11 points where they fit, smaller where the strip is narrow.
    let label_x = bar.max.x + 8.0;
    let room = rect.max.x - label_x - 2.0;
    let width_at = |text: &str, size: f32| {
        p.layout_no_wrap(
            text.to_string(),
            egui::FontId::proportional(size),
            Color32::WHITE,
        )
        .size()
        .x
    };
    let widest = legend
        .iter()
        .map(|(_, label)| width_at(label, 11.0))
        .fold(width_at(UNDEFINED, 11.0), f32::max);
    let size = if widest <= room {
        11.0
    } else {
        (11.0 * room / widest).floor().max(SMALLEST_LABEL)
    };
    let font = egui::FontId::proportional(size);
    p.rect_filled(
        egui::Rect::from_min_max(
            egui::pos2(bar.min.x - 4.0, bar.min.y - 30.0),
            egui::pos2(rect.max.x - 2.0, bar.max.y + 30.0),
        ),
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
    for (t, label) in &legend {
        let y = bar.max.y - scale.normalise(*t) as f32 * bar.height();
        p.line_segment(
            [egui::pos2(bar.max.x, y), egui::pos2(bar.max.x + 5.0, y)],
            egui::Stroke::new(1.0, Color32::WHITE),
        );
        p.text(
            egui::pos2(label_x, y),
            egui::Align2::LEFT_CENTER,
            label,
            font.clone(),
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
    // The title over the strip's middle, in the labels' size (one point larger).
    let title_width = width_at(&title, size + 1.0);
    p.text(
        egui::pos2(rect.center().x, bar.min.y - 6.0),
        egui::Align2::CENTER_BOTTOM,
        title,
        egui::FontId::proportional(size + 1.0),
        Color32::WHITE,
    );
    let [r, g, b] = scale.nan;
    let nan = egui::Rect::from_min_size(
        egui::pos2(bar.min.x, bar.max.y + 10.0),
        egui::vec2(bar.width(), 10.0),
    );
    p.rect_filled(nan, 0.0, Color32::from_rgb(r, g, b));
    p.text(
        egui::pos2(label_x, nan.center().y),
        egui::Align2::LEFT_CENTER,
        UNDEFINED,
        font,
        Color32::WHITE,
    );
    let widest_now = legend
        .iter()
        .map(|(_, label)| width_at(label, size))
        .fold(width_at(UNDEFINED, size), f32::max);
    widest_now <= room && title_width <= rect.width() && nan.max.y <= rect.max.y
}

/// The label of the colour bar's swatch for faces without a value.
const UNDEFINED: &str = "undefined";

/// The smallest font the colour bar's labels shrink to in a narrow strip.
pub(super) const SMALLEST_LABEL: f32 = 7.0;

pub(super) fn short_quantity(q: Quantity) -> &'static str {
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
