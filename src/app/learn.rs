//! Learn ▸ Walkthrough and Learn ▸ Lessons: the discrete-gravity construction one step at a
//! time for one picked cell, with its quantities drawn on the surface (frames, zweibein,
//! the stencil, the closure of the quad, a vector carried around the plaquette) and their
//! values on screen. The numbers come from [`CellStory`], which computes them with the
//! engine's own functions.

use std::time::Instant;

use eframe::egui::{self, Color32, RichText};
use glam::DVec3;

use super::overlay::face_normal as normal;
use super::render::LineVertex;
use super::worker::{Loaded, Results, Source};
use super::{App, Command, Quantity};
use crate::generate::BuiltIn;
use crate::gravity::story::CellStory;
use crate::gravity::Method;
use crate::levelplot::Plane;

/// The walkthrough's steps, in teaching order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Step {
    Cells,
    Seed,
    Wave,
    Frame,
    Zweibein,
    Torsion,
    Links,
    Plaquette,
    Curvature,
    GaussBonnet,
}

impl Step {
    pub const ALL: [Step; 10] = [
        Step::Cells,
        Step::Seed,
        Step::Wave,
        Step::Frame,
        Step::Zweibein,
        Step::Torsion,
        Step::Links,
        Step::Plaquette,
        Step::Curvature,
        Step::GaussBonnet,
    ];

    pub fn index(self) -> usize {
        Step::ALL.iter().position(|&s| s == self).unwrap_or(0)
    }

    pub fn next(self) -> Option<Step> {
        Step::ALL.get(self.index() + 1).copied()
    }

    pub fn previous(self) -> Option<Step> {
        self.index().checked_sub(1).map(|i| Step::ALL[i])
    }

    pub fn title(self) -> &'static str {
        match self {
            Step::Cells => "Quads and cells",
            Step::Seed => "Seed and orientation",
            Step::Wave => "The labelling wave",
            Step::Frame => "Lower triangle, E₁, E₂ and the frame",
            Step::Zweibein => "Zweibein and metric",
            Step::Torsion => "The torsion condition",
            Step::Links => "The two link angles",
            Step::Plaquette => "The plaquette and its holonomy Φ",
            Step::Curvature => "Curvature R = 4 sin(Φ/2)/A",
            Step::GaussBonnet => "Gauss–Bonnet over the whole surface",
        }
    }

    pub fn explanation(self) -> &'static str {
        match self {
            Step::Cells => "Every quad of the mesh is a cell n of the discrete manifold. Two cells that share an edge form a link (a dual edge, drawn between their centres); the loop of cells around a vertex is a plaquette. Curvature will be read off how a frame turns around a plaquette.",
            Step::Seed => "The labelling starts at a seed face, which gets (n1, n2) = (1, 1), with an orientation (anticlockwise or clockwise) and a start edge: the seed's bottom (−n2) side. The arrows show +n1 (red) and +n2 (green) on the seed.",
            Step::Wave => "A breadth-first wave carries the labels outward: crossing a cell's right edge gives (n1 + 1, n2), its top edge (n1, n2 + 1), and the shared edge becomes the neighbour's left (or bottom) edge. Around a vertex of valence ≠ 4 the wave meets itself with other labels: the first label stays and the clash is counted — it is the holonomy of the labelling itself.",
            Step::Frame => "In its own labelling, cell n has corners A (bottom-left), B (bottom-right), C (top-left) and D (top-right). The lower triangle ABC spans the lattice vectors E₁ = B − A (along n1) and E₂ = C − A (along n2). The frame is the paper's simplest choice, the triangular gauge: N normal to the triangle, t₂ along E₂, t₁ = t₂ × N.",
            Step::Zweibein => "The zweibein is the lattice vectors in the cell's frame, e_μ^a = E_μ · t_a; the triangular gauge makes e₂¹ = 0. The metric follows without the frame: g_μν = e_μ^a e_ν^a = E_μ · E_ν. On a height field sampled on an axis-aligned grid the paper's (x, y)-chart form equals E_μ/h.",
            Step::Torsion => "No torsion: the quad must close when its right edge is carried from n+1's frame and its top edge from n+2's frame into n's frame. That is two equations for the two link angles of the cell. Dim arrows: the neighbours' edges read in n's frame as they are; bright: after the rotations Rot(θ₁), Rot(θ₂) — they meet at D.",
            Step::Links => "The two roots are the spin connection on the links n ← n+1 and n ← n+2: θ₁ turns n+1's frame into n's, θ₂ turns n+2's. Of the closed form's two roots, the one nearest the Levi-Civita reference (unfolding the neighbour about the shared edge) is the continuum branch.",
            Step::Plaquette => "Carry a vector around the plaquette n → n+1 → n+1+2 → n+2 → n, turning it by each link's angle. It comes back rotated by the holonomy Φ(n): the curvature enclosed. White: where it started; magenta: where it comes back.",
            Step::Curvature => "The paper's curvature of the cell: R(n) ℓ₁ℓ₂ = 4 sin(Φ/2) with the cell's area A = |E₁ × E₂| for ℓ₁ℓ₂, calibrated so that the unit sphere gives R = 2. K = R/2. It is first order: the error halves with the spacing.",
            Step::GaussBonnet => "Summing the holonomy around every vertex (the holonomy method: four solves per face, any valence) gives exactly 2π χ, the discrete Gauss–Bonnet theorem: the total curvature is topological. Orange: labelling clashes; yellow crosses: irregular vertices.",
        }
    }

    pub fn formula(self) -> &'static str {
        match self {
            Step::Cells => "cell n = quad    link = (n, n′) sharing an edge    plaquette = cells around a vertex",
            Step::Seed => "(n1, n2)(seed) = (1, 1)    −2: s    +1: s ± 1    +2: s ± 2    −1: s ± 3   (mod 4)",
            Step::Wave => "right: (n1 + 1, n2)    top: (n1, n2 + 1)    left: (n1 − 1, n2)    bottom: (n1, n2 − 1)",
            Step::Frame => "E₁ = B − A    E₂ = C − A    N = E₁×E₂ / |E₁×E₂|    t₂ = E₂/|E₂|    t₁ = t₂ × N",
            Step::Zweibein => "e_μ^a = E_μ · t_a    g_μν = e_μ^a e_ν^a = E_μ · E_ν    e₂¹ = 0",
            Step::Torsion => "Rot(θ₁) e₂(n+1) − e₂(n) = Rot(θ₂) e₁(n+2) − e₁(n)   ⇔   Rot(θ₁) u = w + Rot(θ₂) v",
            Step::Links => "Rot(θ) = [[cos θ, sin θ], [−sin θ, cos θ]]    θ_μ(n) = ℓ^μ ω_μ(n)",
            Step::Plaquette => "Φ(n) = θ₁(n) + θ₂(n+1) − θ₁(n+2) − θ₂(n)",
            Step::Curvature => "R(n) = 4 sin(Φ(n)/2) / A(n)    A = |E₁ × E₂|    K = R/2",
            Step::GaussBonnet => "Σ_v Φ_v = 2π χ",
        }
    }
}

/// A preset: a surface, a step and what the view shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Lesson {
    Sphere,
    Torus,
    Saddle,
    Peaks,
}

impl Lesson {
    pub const ALL: [Lesson; 4] = [Lesson::Sphere, Lesson::Torus, Lesson::Saddle, Lesson::Peaks];

    pub fn title(self) -> &'static str {
        match self {
            Lesson::Sphere => "Sphere: positive curvature, 8 irregular vertices and their clashes",
            Lesson::Torus => "Torus: negative inside, positive outside, total zero",
            Lesson::Saddle => "Saddle: negative curvature",
            Lesson::Peaks => "Peaks: the paper's example, with its XY level plot",
        }
    }

    pub fn source(self) -> Source {
        match self {
            Lesson::Sphere => Source::Builtin(BuiltIn::Sphere, 6),
            Lesson::Torus => Source::Builtin(BuiltIn::Torus, 16),
            Lesson::Saddle => Source::Builtin(BuiltIn::Saddle, 24),
            Lesson::Peaks => Source::Builtin(BuiltIn::Peaks, 100),
        }
    }

    pub fn step(self) -> Step {
        match self {
            Lesson::Sphere => Step::Wave,
            Lesson::Torus => Step::GaussBonnet,
            Lesson::Saddle => Step::Curvature,
            Lesson::Peaks => Step::Curvature,
        }
    }
}

/// The walkthrough's state (not persisted).
pub struct Walkthrough {
    pub open: bool,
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
                f,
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
    (0..d.mesh.faces.len())
        .filter(|&f| paper.faces.r[f].is_finite())
        .min_by(|&a, &b| {
            let da = (d.face_centre(a) - eye).length_squared();
            let db = (d.face_centre(b) - eye).length_squared();
            da.total_cmp(&db).then(a.cmp(&b))
        })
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

fn fmt(x: f64) -> String {
    format!("{x:.6}")
}

fn fmt2(v: glam::DVec2) -> String {
    format!("({}, {})", fmt(v.x), fmt(v.y))
}

fn fmt3(v: DVec3) -> String {
    format!("({}, {}, {})", fmt(v.x), fmt(v.y), fmt(v.z))
}

fn fmt_matrix(m: [[f64; 2]; 2]) -> String {
    format!(
        "[[{}, {}], [{}, {}]]",
        fmt(m[0][0]),
        fmt(m[0][1]),
        fmt(m[1][0]),
        fmt(m[1][1])
    )
}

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

/// The numbers of a step for the current cell, one line each.
pub fn numbers(app: &mut App, step: Step) -> Vec<String> {
    let generation = app.results_generation;
    let Some(doc) = app.doc.as_ref() else {
        return vec!["no surface".into()];
    };
    let Some(results) = doc.results.as_ref() else {
        return vec!["computing…".into()];
    };
    let d = &doc.loaded;
    let t = &d.topology;
    let l = &results.labelling;
    let mut out = Vec::new();
    let chi = t.euler_characteristic();
    if step == Step::GaussBonnet {
        if let Some(h) = results.curvature.get(&Method::Holonomy) {
            let s = h.summary();
            if let Some(total) = s.total_over_2pi {
                out.push(format!("Σ_v Φ_v / 2π = {total:.12}"));
            }
            out.push(format!("χ = V − E + F = {chi}"));
            out.push(format!(
                "interior vertices summed: {}",
                h.vertices
                    .as_ref()
                    .map_or(0, |v| v.phi.iter().filter(|p| p.is_finite()).count())
            ));
        }
        let (interior, _) = t.irregular_vertices();
        let irregular: usize = interior.iter().map(|(_, n)| n).sum();
        out.push(format!("irregular interior vertices: {irregular}"));
        out.push(format!("labelling clashes: {}", l.clashes.len()));
        return out;
    }
    let faces = t.num_faces();
    // `doc` borrows app.doc, the story app.learn: disjoint fields.
    let Some(story) = app.learn.story(d, results, generation) else {
        out.push("pick a cell (click a face), or press auto".into());
        return out;
    };
    let f = story.face;
    let name = |x: Option<usize>| x.map_or("–".to_string(), |g| g.to_string());
    match step {
        Step::Cells => {
            let edges = t.num_halfedges() / 2;
            out.push(format!("cells (faces): {faces}"));
            out.push(format!("vertices: {}", t.num_used_vertices()));
            out.push(format!("χ = {chi}; about {edges} links"));
            out.push(format!(
                "cell n = {f}: corners A B D C = {:?}",
                story.corners
            ));
            out.push(format!(
                "n+1 = {}   n+2 = {}   n+1+2 = {}",
                name(story.right.map(|n| n.face)),
                name(story.top.map(|n| n.face)),
                name(story.diagonal)
            ));
        }
        Step::Seed => {
            let seed = l.seeds.first().copied().unwrap_or(0);
            out.push(format!("seed face {seed}: (n1, n2) = (1, 1)"));
            out.push(format!(
                "orientation {:?}, start edge {}",
                l.orientation, l.cells[seed as usize].start_edge
            ));
            out.push(format!(
                "cell n = {f}: (n1, n2) = ({}, {}), start edge {}",
                story.label.n1, story.label.n2, story.label.start_edge
            ));
        }
        Step::Wave => {
            let rank = l
                .bfs_order
                .iter()
                .position(|&g| g as usize == f)
                .unwrap_or(0);
            out.push(format!("cell n = {f} reached {} of {faces}", rank + 1));
            out.push(format!(
                "(n1, n2) = ({}, {})",
                story.label.n1, story.label.n2
            ));
            out.push(format!(
                "clashes: {} ({} of the frame)",
                l.clashes.len(),
                l.frame_clashes
            ));
            out.push(format!("components (seeds): {}", l.seeds.len()));
        }
        Step::Frame => {
            let c = story.cell;
            out.push(format!("A = {}", fmt3(c.a)));
            out.push(format!("B = {}", fmt3(c.b)));
            out.push(format!("C = {}", fmt3(c.c)));
            out.push(format!("E₁ = {}", fmt3(c.e1())));
            out.push(format!("E₂ = {}", fmt3(c.e2())));
            if let Some(fr) = story.frame {
                out.push(format!("N = {}", fmt3(fr.normal())));
                out.push(format!("t₁ = {}", fmt3(fr.t1)));
                out.push(format!("t₂ = {}", fmt3(fr.t2)));
            }
        }
        Step::Zweibein => {
            if let Some(z) = story.zweibein {
                out.push(format!("e_μ^a = {}", fmt_matrix(z.e)));
                out.push(format!("g_μν = {}", fmt_matrix(z.metric())));
                let (e1, e2) = (story.cell.e1(), story.cell.e2());
                out.push(format!(
                    "E₁·E₁ = {}   E₁·E₂ = {}   E₂·E₂ = {}",
                    fmt(e1.dot(e1)),
                    fmt(e1.dot(e2)),
                    fmt(e2.dot(e2))
                ));
                out.push(format!(
                    "det e = {} = A = |E₁ × E₂| = {}",
                    fmt(z.e[0][0] * z.e[1][1] - z.e[0][1] * z.e[1][0]),
                    fmt(story.cell.area())
                ));
            }
            match story.chart {
                Some(c) => {
                    let h = story.cell.e1().length();
                    out.push(format!("(x, y) chart: e = {}", fmt_matrix(c.e)));
                    out.push(format!(
                        "(x, y) chart × |E₁|: {}",
                        fmt_matrix(c.e.map(|r| r.map(|x| x * h)))
                    ));
                }
                None => {
                    out.push("(x, y) chart: undefined here (the surface turns vertical)".into())
                }
            }
        }
        Step::Torsion => {
            if let (Some(p), Some(s)) = (story.problem, story.solution) {
                out.push(format!("u = e₂(n+1) = {}", fmt2(p.u)));
                out.push(format!("v = e₁(n+2) = {}", fmt2(p.v)));
                out.push(format!("w = e₂(n) − e₁(n) = {}", fmt2(p.w)));
                out.push(format!(
                    "reference (θ₁, θ₂) = ({}, {})",
                    fmt(p.reference[0]),
                    fmt(p.reference[1])
                ));
                out.push(format!("θ₁ = {}", fmt(s.theta[0])));
                out.push(format!("θ₂ = {}", fmt(s.theta[1])));
                out.push(format!(
                    "residual |Rot(θ₁)u − Rot(θ₂)v − w| = {:.3e}",
                    s.residual
                ));
            } else {
                out.push("n+1 or n+2 is missing: the cell is on the boundary".into());
            }
        }
        Step::Links => {
            let th = |s: Option<crate::gravity::torsion::TorsionSolution>, i: usize| {
                s.map_or("–".to_string(), |s| fmt(s.theta[i]))
            };
            out.push(format!(
                "θ₁(n) = {}   (n ← n+1 = {})",
                th(story.solution, 0),
                name(story.right.map(|n| n.face))
            ));
            out.push(format!(
                "θ₂(n) = {}   (n ← n+2 = {})",
                th(story.solution, 1),
                name(story.top.map(|n| n.face))
            ));
            out.push(format!(
                "θ₂(n+1) = {}",
                th(story.right.and_then(|n| n.solution), 1)
            ));
            out.push(format!(
                "θ₁(n+2) = {}",
                th(story.top.and_then(|n| n.solution), 0)
            ));
        }
        Step::Plaquette => {
            let th = |s: Option<crate::gravity::torsion::TorsionSolution>, i: usize| {
                s.map_or(f64::NAN, |s| s.theta[i])
            };
            let (a, b, c, e) = (
                th(story.solution, 0),
                th(story.right.and_then(|n| n.solution), 1),
                th(story.top.and_then(|n| n.solution), 0),
                th(story.solution, 1),
            );
            out.push(format!(
                "plaquette n = {f} → {} → {} → {} → {f}",
                name(story.right.map(|n| n.face)),
                name(story.diagonal),
                name(story.top.map(|n| n.face))
            ));
            out.push(format!(
                "Φ = ({}) + ({}) − ({}) − ({})",
                fmt(a),
                fmt(b),
                fmt(c),
                fmt(e)
            ));
            match story.phi {
                Some(phi) => {
                    out.push(format!("Φ = {phi:.9} rad"));
                    out.push(format!("  = {:.6}°", phi.to_degrees()));
                }
                None if !story.lattice_stencil => out.push(
                    "undefined: the stencil touches an irregular vertex (valence ≠ 4), where \
                     the lattice the paper assumes does not exist"
                        .into(),
                ),
                None => out.push(
                    "the plaquette does not close here (irregular vertex or boundary)".into(),
                ),
            }
        }
        Step::Curvature => {
            let area = story.cell.area();
            out.push(format!("A = |E₁ × E₂| = {}", fmt(area)));
            if let (Some(phi), Some(r)) = (story.phi, story.r) {
                out.push(format!("Φ = {phi:.9}"));
                out.push(format!("R = 4 sin(Φ/2)/A = {}", fmt(r)));
                out.push(format!("K = R/2 = {}", fmt(0.5 * r)));
            } else {
                out.push("R is undefined at this cell".into());
            }
            if let Some(e) = &d.exact {
                let q = d.topology.faces[f];
                let k = q.iter().map(|&v| e[v as usize]).sum::<f64>() * 0.25;
                out.push(format!("exact R = 2K̄ = {}", fmt(2.0 * k)));
                if let Some(r) = story.r {
                    out.push(format!("error R − exact = {:.3e}", r - 2.0 * k));
                }
            }
            if let Some(h) = results.curvature.get(&Method::Holonomy) {
                out.push(format!(
                    "holonomy method at this face: R = {}",
                    fmt(h.faces.r[f])
                ));
            }
        }
        Step::GaussBonnet => {}
    }
    out
}

/// Builds line glyphs; positions are relative to the mesh centre (as the GPU has them).
struct Glyphs<'a> {
    d: &'a Loaded,
    lift: f64,
    out: Vec<LineVertex>,
}

impl Glyphs<'_> {
    fn line(&mut self, a: DVec3, b: DVec3, n: DVec3, colour: [f32; 4]) {
        let rel = |p: DVec3| (p - self.d.centre).as_vec3().to_array();
        let up = n * self.lift;
        self.out.push(LineVertex {
            pos: rel(a + up),
            colour,
        });
        self.out.push(LineVertex {
            pos: rel(b + up),
            colour,
        });
    }

    fn arrow(&mut self, from: DVec3, vector: DVec3, n: DVec3, colour: [f32; 4]) {
        let tip = from + vector;
        self.line(from, tip, n, colour);
        let back = -vector * 0.22;
        let side = vector.cross(n).normalize_or_zero() * vector.length() * 0.11;
        self.line(tip, tip + back + side, n, colour);
        self.line(tip, tip + back - side, n, colour);
    }

    /// The midpoint of the edge faces `f` and `h` share (the middle of their centres when
    /// they share none).
    fn crossing(&self, f: usize, h: usize) -> DVec3 {
        let t = &self.d.topology;
        (0..4)
            .find(|&k| t.across(f, k).is_some_and(|(g, _)| g == h))
            .map(|k| {
                let q = t.faces[f];
                let p = |i: usize| self.d.mesh.positions[q[i % 4] as usize];
                (p(k) + p(k + 1)) * 0.5
            })
            .unwrap_or((self.d.face_centre(f) + self.d.face_centre(h)) * 0.5)
    }

    /// From `f`'s centre to `h`'s through the middle of their shared edge, so the path
    /// lies on the surface (a straight chord would dip under a curved one).
    fn link(&mut self, f: usize, h: usize, colour: [f32; 4]) {
        let m = self.crossing(f, h);
        let (cf, ch) = (self.d.face_centre(f), self.d.face_centre(h));
        self.line(cf, m, normal(self.d, f), colour);
        self.line(m, ch, normal(self.d, h), colour);
    }

    fn outline(&mut self, f: usize, colour: [f32; 4]) {
        let q = self.d.topology.faces[f];
        let n = normal(self.d, f);
        // Slightly inside, so that neighbours' outlines do not overlap.
        let c = self.d.face_centre(f);
        let p = q.map(|v| c + (self.d.mesh.positions[v as usize] - c) * 0.94);
        for k in 0..4 {
            self.line(p[k], p[(k + 1) % 4], n, colour);
        }
    }
}

const WHITE: [f32; 4] = [1.0, 1.0, 1.0, 1.0];
const RED: [f32; 4] = [1.0, 0.2, 0.15, 1.0];
const GREEN: [f32; 4] = [0.15, 0.9, 0.25, 1.0];
const YELLOW: [f32; 4] = [1.0, 0.85, 0.1, 1.0];
const ORANGE: [f32; 4] = [1.0, 0.55, 0.0, 1.0];
const CYAN: [f32; 4] = [0.1, 0.85, 1.0, 1.0];
const VIOLET: [f32; 4] = [0.75, 0.45, 1.0, 1.0];
const MAGENTA: [f32; 4] = [1.0, 0.2, 0.9, 1.0];
const DIM_RED: [f32; 4] = [0.55, 0.15, 0.12, 1.0];
const DIM_GREEN: [f32; 4] = [0.1, 0.45, 0.15, 1.0];

/// Colours of the labels painted in the 3D view.
fn colour32(c: [f32; 4]) -> Color32 {
    Color32::from_rgb(
        (c[0] * 255.0) as u8,
        (c[1] * 255.0) as u8,
        (c[2] * 255.0) as u8,
    )
}

/// The glyphs of `step` for `story`, and the text labels that go with them (world
/// position, text, colour). `time` is the animation clock in seconds.
pub fn glyphs(
    d: &Loaded,
    results: &Results,
    story: Option<&CellStory>,
    step: Step,
    time: f64,
    magnify: f64,
) -> (Vec<LineVertex>, Vec<(DVec3, String, Color32)>) {
    let mut g = Glyphs {
        d,
        lift: d.radius * 2e-3,
        out: Vec::new(),
    };
    let mut labels = Vec::new();
    let Some(s) = story else {
        return (g.out, labels);
    };
    let f = s.face;
    let n = normal(d, f);
    let centre = |h: usize| d.face_centre(h);
    let scale = s.cell.e1().length().min(s.cell.e2().length());
    match step {
        Step::Cells => {
            g.outline(f, WHITE);
            for k in 0..4 {
                if let Some((h, _)) = d.topology.across(f, k) {
                    g.link(f, h, YELLOW);
                }
            }
            plaquette_loop(&mut g, s, CYAN);
            labels.push((centre(f), "n".to_string(), colour32(WHITE)));
        }
        Step::Seed | Step::Wave => {
            if let Some(&seed) = results.labelling.seeds.first() {
                g.outline(seed as usize, WHITE);
                labels.push((centre(seed as usize), "seed".to_string(), colour32(WHITE)));
            }
            g.outline(f, YELLOW);
            labels.push((centre(f), "n".to_string(), colour32(YELLOW)));
        }
        Step::Frame | Step::Zweibein => {
            let c = s.cell;
            g.line(c.a, c.b, n, WHITE);
            g.line(c.b, c.c, n, WHITE);
            g.line(c.c, c.a, n, WHITE);
            g.arrow(c.a, c.e1(), n, RED);
            g.arrow(c.a, c.e2(), n, GREEN);
            for (p, name) in [(c.a, "A"), (c.b, "B"), (c.c, "C"), (c.d, "D")] {
                labels.push((p, name.to_string(), colour32(WHITE)));
            }
            labels.push((c.a + c.e1() * 0.55, "E₁".into(), colour32(RED)));
            labels.push((c.a + c.e2() * 0.55, "E₂".into(), colour32(GREEN)));
            if let Some(fr) = s.frame {
                let o = (c.a + c.b + c.c) / 3.0;
                let len = 0.45 * scale;
                g.arrow(o, fr.t1 * len, n, ORANGE);
                g.arrow(o, fr.t2 * len, n, CYAN);
                g.arrow(o, fr.normal() * len, fr.t1, VIOLET);
                labels.push((o + fr.t1 * len * 1.15, "t₁".into(), colour32(ORANGE)));
                labels.push((o + fr.t2 * len * 1.15, "t₂".into(), colour32(CYAN)));
                labels.push((o + fr.normal() * len * 1.15, "N".into(), colour32(VIOLET)));
            }
            // The same glyph on a subsample of every face: frames (step 4) or the lattice
            // vectors (step 5), at most about 600.
            let faces = d.mesh.faces.len();
            let every = (faces / 600).max(1);
            for h in (0..faces).step_by(every) {
                if h == f {
                    continue;
                }
                let label = results.labelling.cells[h];
                let cell = crate::gravity::zweibein::Cell::new(
                    &d.mesh.positions,
                    &d.topology.faces[h],
                    results.labelling.orientation,
                    label.start_edge as usize,
                );
                let nh = normal(d, h);
                if step == Step::Zweibein {
                    g.arrow(cell.a, cell.e1() * 0.9, nh, DIM_RED);
                    g.arrow(cell.a, cell.e2() * 0.9, nh, DIM_GREEN);
                } else if let Some(fr) =
                    crate::gravity::zweibein::Frame::triangular_gauge(cell.e1(), cell.e2())
                {
                    let len = 0.35 * cell.e1().length().min(cell.e2().length());
                    let o = d.face_centre(h);
                    g.arrow(o, fr.t1 * len, nh, ORANGE);
                    g.arrow(o, fr.t2 * len, nh, CYAN);
                }
            }
        }
        Step::Torsion | Step::Links => {
            g.outline(f, WHITE);
            labels.push((centre(f), "n".into(), colour32(WHITE)));
            if let Some(r) = s.right {
                g.outline(r.face, RED);
                labels.push((centre(r.face), "n+1".into(), colour32(RED)));
                if step == Step::Links {
                    link_arrow(&mut g, r.face, f, RED);
                }
            }
            if let Some(t) = s.top {
                g.outline(t.face, GREEN);
                labels.push((centre(t.face), "n+2".into(), colour32(GREEN)));
                if step == Step::Links {
                    link_arrow(&mut g, t.face, f, GREEN);
                }
            }
            if let Some(dg) = s.diagonal {
                g.outline(dg, YELLOW);
                labels.push((centre(dg), "n+1+2".into(), colour32(YELLOW)));
            }
            let c = s.cell;
            // The quad's own edges: w = C − B and the lower edges.
            g.line(c.a, c.b, n, WHITE);
            g.line(c.a, c.c, n, WHITE);
            g.arrow(c.b, c.c - c.b, n, WHITE);
            labels.push(((c.b + c.c) * 0.5, "w".into(), colour32(WHITE)));
            if let Some([(u0, u1), (v0, v1)]) = s.closure() {
                if step == Step::Torsion {
                    g.arrow(c.b, u0, n, DIM_RED);
                    g.arrow(c.c, v0, n, DIM_GREEN);
                    labels.push((c.b + u0 * 1.1, "u".into(), colour32(DIM_RED)));
                    labels.push((c.c + v0 * 1.1, "v".into(), colour32(DIM_GREEN)));
                }
                g.arrow(c.b, u1, n, RED);
                g.arrow(c.c, v1, n, GREEN);
                labels.push((c.b + u1 * 0.6, "Rot(θ₁)u".into(), colour32(RED)));
                labels.push((c.c + v1 * 0.6, "Rot(θ₂)v".into(), colour32(GREEN)));
                labels.push((c.d, "D".into(), colour32(WHITE)));
            }
        }
        Step::Plaquette | Step::Curvature => {
            g.outline(f, WHITE);
            plaquette_loop(&mut g, s, CYAN);
            if step == Step::Plaquette {
                transport(&mut g, &mut labels, s, time, magnify);
            }
        }
        Step::GaussBonnet => {}
    }
    (g.out, labels)
}

/// The loop of cell centres n → n+1 → n+1+2 → n+2 → n.
fn plaquette_loop(g: &mut Glyphs, s: &CellStory, colour: [f32; 4]) {
    let (Some(r), Some(t), Some(dg)) = (s.right, s.top, s.diagonal) else {
        return;
    };
    if s.diagonal_from_top != Some(dg) {
        return;
    }
    let stops = [s.face, r.face, dg, t.face, s.face];
    for w in stops.windows(2) {
        g.link(w[0], w[1], colour);
    }
}

/// A link drawn as an arrow from `from` to `to` (the direction its angle carries a frame).
fn link_arrow(g: &mut Glyphs, from: usize, to: usize, colour: [f32; 4]) {
    let m = g.crossing(from, to);
    let (a, b) = (g.d.face_centre(from), g.d.face_centre(to));
    g.line(a, m, normal(g.d, from), colour);
    g.arrow(m, b - m, normal(g.d, to), colour);
}

/// A vector carried around the plaquette: it moves along the loop of centres over four
/// seconds (then rests for one), its angle in each cell's frame the accumulated link
/// angles; at n, where it started (white) and where it came back (magenta).
fn transport(
    g: &mut Glyphs,
    labels: &mut Vec<(DVec3, String, Color32)>,
    s: &CellStory,
    time: f64,
    magnify: f64,
) {
    let (Some(angles), Some(r), Some(t), Some(dg), Some(own), Some(diag_frame)) = (
        s.transport_angles(),
        s.right,
        s.top,
        s.diagonal,
        s.frame,
        s.diagonal_frame,
    ) else {
        return;
    };
    let d = g.d;
    let frames = [own, r.frame, diag_frame, t.frame, own];
    let stops = [s.face, r.face, dg, t.face, s.face];
    let len = 0.75 * s.cell.e1().length().min(s.cell.e2().length());
    let vector = |i: usize, angle: f64| {
        let fr = frames[i];
        (fr.t1 * angle.cos() + fr.t2 * angle.sin()) * len
    };
    let a = |i: usize| angles[i] * magnify;
    let phase = (time % 5.0).min(4.0);
    let leg = (phase.floor() as usize).min(3);
    let u = phase - leg as f64;
    let m = g.crossing(stops[leg], stops[leg + 1]);
    let p = if u < 0.5 {
        d.face_centre(stops[leg]) * (1.0 - 2.0 * u) + m * (2.0 * u)
    } else {
        m * (2.0 - 2.0 * u) + d.face_centre(stops[leg + 1]) * (2.0 * u - 1.0)
    };
    let v = (vector(leg, a(leg)) * (1.0 - u) + vector(leg + 1, a(leg + 1)) * u).normalize_or_zero()
        * len;
    let n = normal(d, stops[leg]);
    g.arrow(p, v, n, MAGENTA);
    let c = d.face_centre(s.face);
    let nn = normal(d, s.face);
    g.arrow(c, vector(0, a(0)), nn, WHITE);
    if phase >= 4.0 {
        let end = vector(4, a(4));
        g.arrow(c, end, nn, MAGENTA);
        // The arc from start to end.
        let steps = 24;
        let mut prev = c + vector(0, a(0)) * 0.6;
        for k in 1..=steps {
            let ang = a(0) + (a(4) - a(0)) * k as f64 / steps as f64;
            let q = c + vector(0, ang) * 0.6;
            g.line(prev, q, nn, MAGENTA);
            prev = q;
        }
        labels.push((
            c + end * 1.2,
            format!(
                "Φ{}",
                if magnify > 1.0 {
                    format!(" ×{magnify:.0}")
                } else {
                    String::new()
                }
            ),
            colour32(MAGENTA),
        ));
    }
}
