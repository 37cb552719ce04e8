//! The XY level plot: its cached texture, axes and picking.

use crate::topology::FaceId;
use eframe::egui::{self, Color32};
use egui_plot::{Plot, PlotImage, PlotPoint, Points};

use crate::app::{App, Command};
use crate::colour::Colormap;
use crate::levelplot::{self, Plane, Raster};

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

/// Room the level plot's axes take (tick labels and axis names), in points: below the
/// plot and left of it.
pub(super) const LEVEL_PLOT_X_AXIS: f32 = 38.0;
pub(super) const LEVEL_PLOT_Y_AXIS: f32 = 56.0;

pub(super) fn level_plot(app: &mut App, ui: &mut egui::Ui) {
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
                            let c = d.face_centre(FaceId::new(f));
                            [c.x, c.y]
                        }
                        Plane::YZ => {
                            let c = d.face_centre(FaceId::new(f));
                            [c.y, c.z]
                        }
                        Plane::XZ => {
                            let c = d.face_centre(FaceId::new(f));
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
