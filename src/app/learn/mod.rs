//! Learn ▸ Walkthrough and Learn ▸ Lessons: the discrete-gravity construction one step at a
//! time for one picked cell, with its quantities drawn on the surface (frames, zweibein,
//! the stencil, the closure of the quad, a vector carried around the plaquette) and their
//! values on screen. The numbers come from [`CellStory`], which computes them with the
//! engine's own functions.
//!
//! Rooms: `content` (the steps and lessons, their words), `numbers` (a step's values for
//! the cell), `glyphs` (what is drawn on the surface), `panel` (the walkthrough panel);
//! here the walkthrough's state and moving between steps and lessons.

mod content;
mod glyphs;
mod numbers;
mod panel;

pub use content::{Lesson, Step};
pub use glyphs::glyphs;
pub use numbers::numbers;
pub use panel::panel;

use std::time::Instant;

use crate::app::overlay::face_normal as normal;
use crate::app::worker::{Loaded, Results};
use crate::app::{App, Quantity};
use crate::gravity::story::CellStory;
use crate::gravity::Method;
use crate::levelplot::Plane;
use crate::topology::FaceId;

/// The walkthrough's state (not persisted).
pub struct Walkthrough {
    /// The walkthrough panel is open.
    pub open: bool,
    /// The step shown.
    pub step: Step,
    /// The cell n the numbers are for; `None` chooses one facing the camera.
    pub cell: Option<usize>,
    story: Option<((u64, usize), CellStory)>,
    /// Clock of the plaquette animation.
    pub clock: Instant,
    /// Angles of the carried vector drawn this many times larger (1 = true angle).
    pub magnify: f64,
    /// A lesson waiting for its surface to load.
    pub pending: Option<Lesson>,
    /// The view settings from before the walkthrough changed them, restored when it
    /// closes.
    pub saved: Option<super::Settings>,
}

impl Default for Walkthrough {
    fn default() -> Self {
        Walkthrough {
            open: false,
            step: Step::Cells,
            cell: None,
            story: None,
            clock: Instant::now(),
            magnify: 1.0,
            pending: None,
            saved: None,
        }
    }
}

impl Walkthrough {
    /// Puts back what the walkthrough changed in the view (quantity, method, colours, range,
    /// panels, labels), keeping everything else as it is now.
    pub fn restore(&mut self, settings: &mut super::Settings) {
        if let Some(saved) = self.saved.take() {
            settings.quantity = saved.quantity;
            settings.method = saved.method;
            settings.colormap = saved.colormap;
            settings.scale = saved.scale;
            settings.range = saved.range;
            settings.manual = saved.manual;
            settings.percentile = saved.percentile;
            settings.show_edges = saved.show_edges;
            settings.show_clashes = saved.show_clashes;
            settings.show_label_text = saved.show_label_text;
            settings.show_level_plot = saved.show_level_plot;
            settings.plane = saved.plane;
        }
    }

    /// The story of the current cell, rebuilt when the results or the cell change.
    pub fn story(
        &mut self,
        loaded: &Loaded,
        results: &Results,
        generation: u64,
    ) -> Option<&CellStory> {
        let f = self.cell?;
        if f >= loaded.mesh.faces.len() {
            return None;
        }
        let key = (generation, f);
        if self.story.as_ref().map(|s| s.0) != Some(key) {
            let story = CellStory::new(
                &loaded.topology,
                &loaded.mesh.positions,
                &results.labelling,
                results.options.solver,
                FaceId::new(f),
            );
            self.story = Some((key, story));
        }
        self.story.as_ref().map(|s| &s.1)
    }
}

/// A cell for the walkthrough: of the faces where the paper curvature is defined, the one
/// nearest the eye (so it faces the camera).
pub fn auto_cell(app: &App) -> Option<usize> {
    let doc = app.doc.as_ref()?;
    let r = doc.results.as_ref()?;
    let paper = r.curvature.get(&Method::Paper)?;
    let eye = app.camera.eye();
    let d = &doc.loaded;
    d.topology
        .face_ids()
        .filter(|&f| paper.faces.r[f].is_finite())
        .min_by(|&a, &b| {
            let da = (d.face_centre(a) - eye).length_squared();
            let db = (d.face_centre(b) - eye).length_squared();
            da.total_cmp(&db).then(a.cmp(&b))
        })
        .map(FaceId::index)
}

/// What entering a step does to the view.
pub fn enter(app: &mut App, step: Step) {
    if app.learn.saved.is_none() {
        app.learn.saved = Some(app.settings.clone());
    }
    let s = &mut app.settings;
    app.playing = false;
    app.bfs_step = None;
    match step {
        Step::Cells => {
            s.quantity = Quantity::Checker;
            s.show_edges = true;
        }
        Step::Seed => {
            s.quantity = Quantity::Checker;
            s.show_clashes = false;
        }
        Step::Wave => {
            s.quantity = Quantity::BfsOrder;
            s.show_clashes = true;
            app.bfs_step = Some(0);
            app.playing = true;
        }
        Step::Frame | Step::Zweibein | Step::Torsion | Step::Links => {
            s.quantity = Quantity::Checker;
            s.show_edges = true;
            s.show_clashes = false;
        }
        Step::Plaquette => {
            s.quantity = Quantity::Checker;
            s.show_clashes = false;
            app.learn.clock = Instant::now();
        }
        Step::Curvature => {
            s.quantity = Quantity::R;
            s.method = Method::Paper;
            s.show_clashes = false;
        }
        Step::GaussBonnet => {
            s.quantity = Quantity::R;
            s.method = Method::Holonomy;
            s.show_clashes = true;
            s.show_edges = false;
        }
    }
    app.learn.step = step;
    if app.learn.cell.is_none() {
        app.learn.cell = auto_cell(app);
    }
    app.picked = app.learn.cell;
    let close_up = matches!(
        step,
        Step::Frame | Step::Zweibein | Step::Torsion | Step::Links | Step::Plaquette
    );
    // The (n1, n2) text is the subject of the first steps; later it would cover the
    // glyphs' names and the colours.
    app.settings.show_label_text = matches!(step, Step::Cells | Step::Seed | Step::Wave);
    match (close_up, app.learn.cell) {
        (true, Some(f)) => {
            let cells = match step {
                Step::Frame | Step::Zweibein => 2.2,
                Step::Plaquette => 3.2,
                _ => 4.5,
            };
            focus(app, f, cells);
        }
        _ => {
            if let Some(doc) = &app.doc {
                app.camera.frame(doc.loaded.centre, doc.loaded.radius);
            }
        }
    }
}

/// Looks straight at face `f` (along its normal), so that `cells` cell sizes fill the
/// view's height.
fn focus(app: &mut App, f: usize, cells: f64) {
    let Some(doc) = &app.doc else {
        return;
    };
    let d = &doc.loaded;
    let f = FaceId::new(f);
    let n = normal(d, f);
    let q = d.topology.faces[f].map(|v| d.mesh.positions[v as usize]);
    let size = (q[2] - q[0]).length().max((q[3] - q[1]).length());
    let c = &mut app.camera;
    c.target = d.face_centre(f);
    c.distance = 0.5 * size * cells / (0.5 * c.fov_y).tan();
    // Slightly off the normal, so the surface's shape still shows.
    c.pitch = n.z.clamp(-1.0, 1.0).asin() * 0.9 + 0.05;
    c.yaw = n.y.atan2(n.x) + 0.08;
}

/// Applies a lesson once its surface is loaded and computed.
pub fn finish_lesson(app: &mut App) {
    let Some(lesson) = app.learn.pending else {
        return;
    };
    let ready = app
        .doc
        .as_ref()
        .is_some_and(|d| d.loaded.source == lesson.source() && d.results.is_some());
    if !ready {
        return;
    }
    app.learn.pending = None;
    if app.learn.saved.is_none() {
        app.learn.saved = Some(app.settings.clone());
    }
    app.learn.open = true;
    app.learn.cell = None;
    app.settings.show_level_plot = lesson == Lesson::Peaks;
    if lesson == Lesson::Peaks {
        app.settings.plane = Plane::XY;
    }
    enter(app, lesson.step());
}
