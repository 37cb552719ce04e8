//! The desktop viewer (feature `gui`): eframe/egui with a custom wgpu 3D view.
//!
//! Shape, as in egui's own apps: [`Settings`] is what persists between runs; [`App`] holds
//! the runtime state and resources; the UI never changes the world directly but returns
//! [`Command`]s, applied after the frame; long work runs on the [`worker`] thread, which
//! asks for a repaint when it reports progress; GPU objects live in the paint callback's
//! resources ([`render::Gpu`]) and each frame's data rides in the callback.
//!
//! Rooms: `settings` (what persists), `commands` (what the UI asks, applied), `viewport`
//! (the values, range and GPU inputs derived from them; zoom and picking), `screenshot`,
//! `ui` (the panels), `overlay` (glyphs and marks drawn over the 3D view), `learn` (the
//! walkthrough and lessons), `repairs`, `files`, `paper`, `help`, `render` (wgpu), `camera`,
//! `worker` (the thread), `launch` (the window opened from the command line, the fonts).

pub mod background;
pub mod bench;
pub mod camera;
mod commands;
pub mod files;
pub mod formula;
pub mod help;
mod launch;
pub mod learn;
mod overlay;
pub mod paper;
pub mod render;
mod repairs;
mod screenshot;
mod settings;
mod ui;
mod viewport;
pub mod worker;

use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Instant;

use eframe::egui;
use glam::DVec3;

use crate::colour::{self, Colormap};
use crate::generate::BuiltIn;
use crate::gravity::Method;
use crate::pipeline::Options;

use camera::Camera;
use render::LineVertex;
use worker::{Loaded, Reply, Results, Source, Worker};

pub use commands::{Command, Extreme};
pub use launch::{run, Launch};
pub use settings::{Quantity, RangeChoice, ScaleChoice, Settings};

/// A loaded surface's name for the title: a file's name without its folder; a generated
/// surface's name as it is (a formula's may hold a '/').
fn title_name(loaded: &Loaded) -> String {
    match &loaded.source {
        Source::File(path) => path
            .file_name()
            .map_or_else(|| loaded.name.clone(), |n| n.to_string_lossy().into_owned()),
        _ => loaded.name.clone(),
    }
}

/// `path` made absolute (against the working folder), for messages that say where a file
/// went.
fn absolute(path: &std::path::Path) -> PathBuf {
    std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf())
}

/// The messages a cancelled computation or load leaves (once).
const CANCELLED: &str = "computation cancelled";
const LOAD_CANCELLED: &str = "loading cancelled; the previous mesh stays";

/// What the face flags were computed from: document, pick, seed, results, method, and the
/// reliability, repaired and from-non-quad toggles.
type FlagsKey = (u64, Option<usize>, usize, u64, Method, bool, bool, bool);

/// The mesh on screen and its results.
pub struct Doc {
    /// The mesh and what the stages need of it.
    pub loaded: Loaded,
    /// The results shown (None until computed).
    pub results: Option<Results>,
    /// The seed face.
    pub seed: usize,
    /// The seed's start edge.
    pub start_edge: usize,
    /// Bumped whenever the mesh changes (GPU geometry).
    pub generation: u64,
}

impl Doc {
    /// The run options of this document under `settings`.
    pub fn options(&self, settings: &Settings) -> Options {
        Options {
            method: settings.method,
            solver: settings.solver,
            seed: self.seed,
            orientation: settings.orientation,
            start_edge: self.start_edge,
        }
    }
}

/// Data derived from the document and settings, rebuilt only when its key changes.
#[derive(Default)]
struct Derived {
    key: Option<(u64, u64, Quantity, Method, Method, bool)>,
    values: Arc<Vec<f64>>,
    values_f32: Arc<Vec<f32>>,
    /// With smooth colours: the value at each face's four corners (4 per face, in the
    /// face's corner order), from the method's vertex values.
    corners_f32: Option<Arc<Vec<f32>>>,
    /// The symmetric-log scale for these values (its threshold their median magnitude).
    symlog: colour::ScaleMode,
    /// The histogram-equalised scale for these values.
    equalised: colour::ScaleMode,
    generation: u64,
}

/// The viewer.
pub struct App {
    /// What persists between sessions.
    pub settings: Settings,
    /// The surface open (None before the first load).
    pub doc: Option<Doc>,
    /// The background worker.
    pub worker: Worker,
    /// The 3D view's camera.
    pub camera: Camera,
    /// The face picked in the 3D view.
    pub picked: Option<usize>,
    /// The last error, shown until dismissed.
    pub error: Option<String>,
    /// True when eframe gave us a wgpu device (false in GPU-less UI tests).
    pub has_gpu: bool,
    /// Draw a large mesh's coarse stand-in while the camera moves: the adapter is a
    /// software renderer (lavapipe, llvmpipe, WARP), where a million faces take a quarter
    /// of a second a frame.
    pub coarse_while_moving: bool,
    /// The camera moved this frame (drag or zoom); the next still frame is drawn whole.
    pub moving: bool,
    /// BFS animation: faces past this step are drawn blank; `None` shows all.
    pub bfs_step: Option<usize>,
    /// The BFS animation is running.
    pub playing: bool,
    /// The colour range in use.
    pub range: (f64, f64),
    /// What the UI asked for this frame, applied after it.
    pub commands: Vec<Command>,
    /// Learn ▸ Walkthrough and lessons.
    pub learn: learn::Walkthrough,
    /// Help ▸ Reproduce the paper.
    pub paper: paper::PaperWindow,
    /// File ▸ New surface from formula.
    pub formula: formula::FormulaWindow,
    /// The Repairs window is open.
    pub repairs_open: bool,
    /// The help windows that are open.
    pub help: help::HelpWindows,
    /// Quit at the end of this frame.
    pub quit: bool,
    /// The window title last set.
    title: String,
    /// Which file dialog is used, and the in-app one's state.
    pub dialogs: files::Dialogs,
    /// The in-app file browser.
    pub browser: files::Browser,
    /// The options of a computation that was cancelled (the panel went back to the shown
    /// results' options; "Recompute" runs these).
    pub cancelled: Option<Options>,
    /// When the viewer started.
    pub started: Instant,
    /// Seconds to the first frame.
    pub first_frame_seconds: Option<f64>,
    /// The last frame's time, in milliseconds.
    pub frame_ms: f64,
    derived: Derived,
    results_generation: u64,
    next_generation: u64,
    flags_key: Option<FlagsKey>,
    /// Where the shown method is unreliable (hatched when the setting is on).
    pub reliability: Option<crate::gravity::reliability::Reliability>,
    flags: (u64, Arc<Vec<u32>>),
    lines_key: Option<(u64, u64, bool, Option<GlyphKey>)>,
    /// Text labels of the walkthrough's glyphs: world position, text, colour.
    glyph_labels: Vec<(DVec3, String, egui::Color32)>,
    lines: (u64, Arc<Vec<LineVertex>>),
    rank: (u64, Arc<Vec<u32>>),
    colormap_table: (Colormap, u64, Arc<Vec<[u8; 3]>>),
    level: ui::LevelPlotCache,
    histogram: ui::HistogramCache,
    /// Where the 3D view was drawn last frame (points).
    pub viewport_rect: Option<egui::Rect>,
    /// The 3D view with its colour bar: what a screenshot of the view holds.
    pub capture_rect: Option<egui::Rect>,
    /// Whether the colour bar's labels fitted its strip last frame.
    pub colour_bar_fits: bool,
    /// χ and the Gauss–Bonnet totals of the surface shown, with what they were computed
    /// from (document and results generations): sums over the mesh, so made once per
    /// result, not per frame ([`App::refresh_invariants`]).
    invariants: Option<((u64, u64), crate::gravity::invariants::Invariants)>,
    screenshot: ScreenshotSlot,
    /// The file, and whether to save the whole window rather than the 3D view.
    pending_screenshot: Option<(PathBuf, bool)>,
    /// The status bar's messages, newest last.
    pub messages: Vec<String>,
    /// `zweibein view --screenshot`: the file, and whether it has been requested.
    pub screenshot_and_quit: Option<(PathBuf, bool)>,
    /// `--window-size`, to ask of the window on the first frame: eframe restores the last
    /// session's size over the one the window was created with.
    window_size: Option<[f32; 2]>,
}

/// Where the screenshot callback leaves the captured window for the next frame to save.
type ScreenshotSlot = Arc<Mutex<Option<(PathBuf, bool, Arc<egui::ColorImage>)>>>;

/// What the walkthrough's glyphs depend on: step, cell, animation tick, magnification.
type GlyphKey = (learn::Step, usize, u64, u64);

const SETTINGS_KEY: &str = "zweibein-settings";

impl App {
    /// The viewer with the settings restored from the last session, opening `source` (the
    /// default surface, peaks, when `None`).
    pub fn new(cc: &eframe::CreationContext<'_>, source: Option<Source>) -> App {
        let settings: Settings = cc
            .storage
            .and_then(|s| eframe::get_value(s, SETTINGS_KEY))
            .unwrap_or_default();
        App::with_settings(cc, source, settings)
    }

    /// As [`App::new`], with `settings` as if restored.
    pub fn with_settings(
        cc: &eframe::CreationContext<'_>,
        source: Option<Source>,
        settings: Settings,
    ) -> App {
        let has_gpu = match cc.wgpu_render_state.as_ref() {
            Some(rs) => {
                let gpu = render::Gpu::new(&rs.device, Some(rs.target_format));
                rs.renderer.write().callback_resources.insert(gpu);
                true
            }
            None => false,
        };
        let coarse_while_moving = cc.wgpu_render_state.as_ref().is_some_and(|rs| {
            rs.adapter.get_info().device_type == eframe::egui_wgpu::wgpu::DeviceType::Cpu
        });
        launch::install_fonts(&cc.egui_ctx);
        let ctx = cc.egui_ctx.clone();
        let worker = Worker::spawn(move || ctx.request_repaint());
        worker.set_input_options(settings.input_options());
        worker.load(
            source.unwrap_or(Source::Builtin(BuiltIn::Peaks, 100)),
            settings.new_mesh_options(),
        );
        App {
            camera: Camera {
                orthographic: settings.orthographic,
                ..Camera::default()
            },
            settings,
            doc: None,
            worker,
            picked: None,
            error: None,
            has_gpu,
            coarse_while_moving,
            moving: false,
            bfs_step: None,
            playing: false,
            range: (-1.0, 1.0),
            commands: Vec::new(),
            started: Instant::now(),
            first_frame_seconds: None,
            frame_ms: 0.0,
            derived: Derived::default(),
            results_generation: 0,
            next_generation: 1,
            flags_key: None,
            reliability: None,
            flags: (0, Arc::new(Vec::new())),
            lines_key: None,
            glyph_labels: Vec::new(),
            learn: learn::Walkthrough::default(),
            paper: paper::PaperWindow::default(),
            formula: formula::FormulaWindow::default(),
            repairs_open: false,
            cancelled: None,
            help: help::HelpWindows::default(),
            quit: false,
            title: String::new(),
            dialogs: files::Dialogs::detect(),
            browser: files::Browser::default(),
            lines: (0, Arc::new(Vec::new())),
            rank: (0, Arc::new(Vec::new())),
            colormap_table: (Colormap::CoolWarm, 0, Arc::new(Vec::new())),
            level: ui::LevelPlotCache::default(),
            histogram: ui::HistogramCache::default(),
            viewport_rect: None,
            capture_rect: None,
            colour_bar_fits: true,
            invariants: None,
            screenshot: Arc::new(Mutex::new(None)),
            pending_screenshot: None,
            messages: Vec::new(),
            screenshot_and_quit: None,
            window_size: None,
        }
    }

    pub(super) fn generation(&mut self) -> u64 {
        self.next_generation += 1;
        self.next_generation
    }

    /// True while the worker is loading or computing.
    pub fn busy(&self) -> bool {
        self.worker.status().busy
    }

    /// The results shown, when computed.
    pub fn results(&self) -> Option<&Results> {
        self.doc.as_ref().and_then(|d| d.results.as_ref())
    }

    /// Brings [`App::invariants`] up to date with the document and its results (once per
    /// new result; nothing on a frame where neither changed).
    fn refresh_invariants(&mut self) {
        let Some(doc) = &self.doc else {
            self.invariants = None;
            return;
        };
        let key = (doc.generation, self.results_generation);
        if self.invariants.as_ref().is_some_and(|(k, _)| *k == key) {
            return;
        }
        let holonomy = doc
            .results
            .as_ref()
            .and_then(|r| r.curvature.get(&Method::Holonomy));
        let invariants = crate::gravity::invariants::Invariants::of(
            &doc.loaded.topology,
            holonomy.map(|c| &**c),
            doc.loaded.exact_integral,
        );
        self.invariants = Some((key, invariants));
    }

    /// χ and the Gauss–Bonnet totals of the surface shown (the holonomy's, once computed).
    pub fn invariants(&self) -> Option<&crate::gravity::invariants::Invariants> {
        self.invariants.as_ref().map(|(_, i)| i)
    }

    /// Handles the worker's replies.
    pub(super) fn poll_worker(&mut self) {
        for reply in self.worker.poll() {
            match reply {
                Reply::Loaded(loaded) => {
                    let generation = self.generation();
                    self.camera =
                        Camera::fit(loaded.centre, loaded.radius, self.settings.orthographic);

                    // The repairs have their own entry and window; the other notes show.
                    let repairs = loaded
                        .repairs
                        .as_ref()
                        .map(|r| r.notes())
                        .unwrap_or_default();
                    self.messages = loaded
                        .notes
                        .iter()
                        .filter(|n| !repairs.contains(n))
                        .cloned()
                        .collect();
                    self.doc = Some(Doc {
                        loaded: *loaded,
                        results: None,
                        seed: 0,
                        start_edge: 0,
                        generation,
                    });
                    self.picked = None;
                    self.bfs_step = None;
                    self.error = None;
                    // A manual range was for the mesh before (unless locked).
                    if self.settings.range == RangeChoice::Manual && !self.settings.lock_range {
                        self.settings.range = RangeChoice::Percentile;
                    }
                    // The walkthrough's cell belonged to the old mesh.
                    self.learn.cell = None;
                    // Fill the view with the surface, not with its bounding sphere.
                    self.fit_view();
                }
                Reply::Computed(results) => {
                    self.results_generation = self.generation();
                    if let Some(doc) = &mut self.doc {
                        doc.results = Some(*results);
                    }
                    if self.learn.open && self.learn.cell.is_none() {
                        self.learn.cell = learn::auto_cell(self);
                        self.picked = self.learn.cell;
                    }
                }
                Reply::Failed(e) => self.error = Some(e),
                Reply::Cancelled => self.on_cancelled(),
                Reply::LoadCancelled => {
                    if !self.messages.iter().any(|m| m == LOAD_CANCELLED) {
                        self.messages.push(LOAD_CANCELLED.into());
                    }
                }
            }
        }
    }

    /// The walkthrough glyphs' text labels drawn in the 3D view this frame.
    pub fn glyph_labels(&self) -> &[(DVec3, String, egui::Color32)] {
        &self.glyph_labels
    }

    /// The number of overlay line vertices the 3D view draws (seed arrows, clashes,
    /// walkthrough glyphs).
    pub fn overlay_vertex_count(&self) -> usize {
        self.lines.1.len()
    }

    /// The generation of [`App::values`]: it changes whenever they do.
    pub fn values_generation(&self) -> u64 {
        self.derived.generation
    }

    /// The per-face values shown, for the current settings (NaN where undefined).
    pub fn values(&self) -> &[f64] {
        &self.derived.values
    }
}

impl eframe::App for App {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let t0 = Instant::now();
        if let Some([w, h]) = self.window_size.take() {
            ui.ctx()
                .send_viewport_cmd(egui::ViewportCommand::InnerSize(egui::vec2(w, h)));
        }
        self.poll_worker();
        learn::finish_lesson(self);
        self.update_derived();
        self.update_gpu_inputs();
        let dropped: Vec<PathBuf> = ui.ctx().input(|i| {
            i.raw
                .dropped_files
                .iter()
                .map(|f| f.path().to_path_buf())
                .filter(|p| !p.as_os_str().is_empty())
                .collect()
        });
        for p in dropped {
            self.commands.push(Command::Open(p));
        }
        help::shortcuts(self, &ui.ctx().clone());
        ui::show(self, ui);
        let commands = std::mem::take(&mut self.commands);
        for c in commands {
            self.apply(c);
        }
        // The file name in the window title.
        let title = match &self.doc {
            Some(d) => format!("zweibein — {}", title_name(&d.loaded)),
            None => "zweibein".to_string(),
        };
        if title != self.title {
            ui.ctx()
                .send_viewport_cmd(egui::ViewportCommand::Title(title.clone()));
            self.title = title;
        }
        if self.quit {
            ui.ctx().send_viewport_cmd(egui::ViewportCommand::Close);
        }
        if let Some((path, requested)) = &mut self.screenshot_and_quit {
            let ready = self.doc.as_ref().is_some_and(|d| d.results.is_some());
            if ready && !*requested && !self.worker.status().busy {
                *requested = true;
                self.pending_screenshot = Some((path.clone(), false));
            }
            ui.ctx().request_repaint();
        }
        self.save_pending_screenshot(ui.ctx());
        if self.playing {
            if let Some(n) = self.doc.as_ref().map(|d| d.loaded.mesh.faces.len()) {
                let s = self.bfs_step.unwrap_or(0) + (n / 240).max(1);
                if s >= n {
                    self.playing = false;
                    self.bfs_step = None;
                } else {
                    self.bfs_step = Some(s);
                }
                ui.ctx().request_repaint();
            }
        }
        if self.busy() {
            ui.ctx()
                .request_repaint_after(std::time::Duration::from_millis(50));
        }
        if self.learn.open && self.learn.step == learn::Step::Plaquette {
            ui.ctx().request_repaint();
        }
        if self.first_frame_seconds.is_none() {
            self.first_frame_seconds = Some(self.started.elapsed().as_secs_f64());
            if std::env::var_os("ZWEIBEIN_TIMING").is_some() {
                eprintln!(
                    "first frame after {:.3} s",
                    self.first_frame_seconds.unwrap_or(0.0)
                );
            }
        }
        self.frame_ms = t0.elapsed().as_secs_f64() * 1e3;
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        self.settings.orthographic = self.camera.orthographic;
        eframe::set_value(storage, SETTINGS_KEY, &self.settings);
    }
}
