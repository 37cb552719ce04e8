//! The desktop viewer (feature `gui`): eframe/egui with a custom wgpu 3D view.
//!
//! Shape, as in egui's own apps: [`Settings`] is what persists between runs; [`App`] holds
//! the runtime state and resources; the UI never changes the world directly but returns
//! [`Command`]s, applied after the frame; long work runs on the [`worker`] thread, which
//! asks for a repaint when it reports progress; GPU objects live in the paint callback's
//! resources ([`render::Gpu`]) and each frame's data rides in the callback.

pub mod bench;
pub mod camera;
pub mod files;
pub mod help;
pub mod learn;
mod overlay;
pub mod paper;
pub mod render;
mod repairs;
mod ui;
pub mod worker;

use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Instant;

use eframe::egui;
use glam::DVec3;

use crate::colour::{self, Colormap, ColourScale, RangeMode};
use crate::generate::BuiltIn;
use crate::gravity::labelling::Orientation;
use crate::gravity::torsion::Solver;
use crate::gravity::Method;
use crate::levelplot::Plane;
use crate::pipeline::Options;

use camera::Camera;
use render::{LineVertex, Uniforms};
use worker::{Loaded, Reply, Results, Source, Worker};

/// What the faces are coloured by.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Quantity {
    /// Scalar curvature R = 2K of the chosen method.
    R,
    /// Gaussian curvature K of the chosen method.
    K,
    /// K of the chosen method minus K of the comparison method.
    Difference,
    N1,
    N2,
    /// (n1 + n2) mod 2.
    Checker,
    /// Position in the labelling's breadth-first order.
    BfsOrder,
    /// log10 of the torsion residual.
    LogResidual,
}

impl Quantity {
    pub const ALL: [Quantity; 8] = [
        Quantity::R,
        Quantity::K,
        Quantity::Difference,
        Quantity::N1,
        Quantity::N2,
        Quantity::Checker,
        Quantity::BfsOrder,
        Quantity::LogResidual,
    ];
    pub fn name(self) -> &'static str {
        match self {
            Quantity::R => "R (scalar curvature)",
            Quantity::K => "K (Gaussian curvature)",
            Quantity::Difference => "K difference",
            Quantity::N1 => "label n1",
            Quantity::N2 => "label n2",
            Quantity::Checker => "labels (checkerboard)",
            Quantity::BfsOrder => "BFS order",
            Quantity::LogResidual => "log10 torsion residual",
        }
    }
    /// Integer-valued quantities (labels, the checkerboard, BFS order): a discrete legend
    /// and their whole extent as the range.
    pub fn discrete(self) -> bool {
        matches!(
            self,
            Quantity::N1 | Quantity::N2 | Quantity::Checker | Quantity::BfsOrder
        )
    }

    /// Signed quantities get a diverging map centred on zero.
    pub fn signed(self) -> bool {
        matches!(self, Quantity::R | Quantity::K | Quantity::Difference)
    }
    pub fn unit(self) -> &'static str {
        if self.signed() {
            "1/L²"
        } else {
            ""
        }
    }
}

/// How the colour range is chosen.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum RangeChoice {
    Percentile,
    MinMax,
    Manual,
}

/// How positions in the colour range are measured.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum ScaleChoice {
    Linear,
    /// Symmetric log with the median magnitude as threshold ([`colour::ScaleMode`]).
    SymLog,
    /// Histogram-equalised: each colour covers about as many faces.
    Equalised,
}

/// What persists between runs (eframe storage).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct Settings {
    pub colormap: Colormap,
    /// Linear or symmetric-log colour scale for R, K and differences (labels and orders
    /// are always linear).
    pub scale: ScaleChoice,
    pub quantity: Quantity,
    pub method: Method,
    pub compare_with: Method,
    pub range: RangeChoice,
    pub percentile: [f64; 2],
    pub symmetric: bool,
    pub manual: [f64; 2],
    pub lock_range: bool,
    pub out_of_range_colours: bool,
    pub show_edges: bool,
    pub show_clashes: bool,
    pub show_label_text: bool,
    pub show_level_plot: bool,
    /// The left panel (labelling, solver, colour controls).
    pub show_controls: bool,
    pub show_inspector: bool,
    pub show_histogram: bool,
    /// Colour R and K by the vertex values, interpolated across faces (vertex-based
    /// methods), instead of one colour per face.
    pub smooth_colours: bool,
    /// Hatch the faces where the method's value is not to be trusted
    /// ([`crate::gravity::reliability`]).
    pub show_reliability: bool,
    pub area_weighted: bool,
    pub plane: Plane,
    pub levels: usize,
    pub orthographic: bool,
    pub solver: Solver,
    pub orientation: Orientation,
    pub click_sets_seed: bool,
    /// Height fields: grid spacing along x and y (0 = the reader's default) and the height
    /// of a heightmap's brightest pixel.
    pub grid_spacing: [f64; 2],
    pub z_scale: f64,
    /// Files: refuse what would be repaired (`--strict`).
    pub strict_input: bool,
    /// Files: weld vertices closer than this fraction of the bounding-box diagonal (0 =
    /// off; `--weld-tolerance`).
    pub weld_tolerance: f64,
    /// Tint the faces a repair touched.
    pub show_repaired: bool,
    /// Dot the quads made from unpaired triangles and n-gons.
    pub show_from_non_quad: bool,
    pub recent: Vec<PathBuf>,
    pub last_dir: Option<PathBuf>,
}

impl Settings {
    /// The run options these settings give for a mesh just loaded (seed face 0, start
    /// edge 0, as the new document starts).
    pub fn new_mesh_options(&self) -> Options {
        Options {
            method: self.method,
            solver: self.solver,
            seed: 0,
            orientation: self.orientation,
            start_edge: 0,
        }
    }

    /// How files are read, from these settings.
    pub fn input_options(&self) -> worker::InputOptions {
        let [dx, dy] = self.grid_spacing;
        worker::InputOptions {
            grid: crate::mesh::grid::GridOptions {
                dx: (dx > 0.0).then_some(dx),
                dy: (dy > 0.0).then_some(dy),
                z_scale: self.z_scale,
                max_pixels: crate::mesh::grid::MAX_PIXELS,
            },
            repair: crate::mesh::repair::Options {
                strict: self.strict_input,
                weld_tolerance: (self.weld_tolerance > 0.0).then_some(self.weld_tolerance),
            },
        }
    }
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            colormap: Colormap::CoolWarm,
            scale: ScaleChoice::Equalised,
            quantity: Quantity::R,
            method: Method::Holonomy2,
            compare_with: Method::Exact,
            range: RangeChoice::Percentile,
            percentile: [1.0, 99.0],
            symmetric: true,
            manual: [-1.0, 1.0],
            lock_range: false,
            out_of_range_colours: false,
            show_edges: false,
            show_clashes: true,
            show_label_text: true,
            show_level_plot: true,
            show_controls: true,
            show_inspector: true,
            show_histogram: true,
            smooth_colours: false,
            show_reliability: true,
            area_weighted: false,
            plane: Plane::XY,
            levels: 12,
            orthographic: false,
            solver: Solver::Closed,
            orientation: Orientation::Anticlockwise,
            click_sets_seed: false,
            grid_spacing: [0.0, 0.0],
            z_scale: 0.25,
            strict_input: false,
            weld_tolerance: 0.0,
            show_repaired: false,
            show_from_non_quad: false,
            recent: Vec::new(),
            last_dir: None,
        }
    }
}

/// Which extreme to jump to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Extreme {
    Min,
    Max,
}

/// What the UI asks for; applied after the frame by [`App::apply`].
#[derive(Clone, Debug, PartialEq)]
pub enum Command {
    Open(PathBuf),
    OpenDialog,
    OpenExample(BuiltIn, usize),
    /// Select a face (inspector, stencil), or clear the selection.
    Pick(Option<usize>),
    /// Make a face the seed and re-run the labelling onward.
    SetSeed(usize),
    SetOrientation(Orientation),
    SetStartEdge(usize),
    SetSolver(Solver),
    Cancel,
    FitView,
    ResetView,
    JumpTo(Extreme),
    SaveScreenshot(Option<PathBuf>),
    /// Save the whole window (panels included), for slides.
    SaveWindowScreenshot(Option<PathBuf>),
    /// Open the walkthrough at a step, or close it.
    Walkthrough(Option<learn::Step>),
    /// The walkthrough's cell: a face, or `None` to choose one facing the camera.
    WalkthroughCell(Option<usize>),
    /// Load a lesson's surface and open the walkthrough at its step.
    Lesson(learn::Lesson),
    /// Open the mesh of run `k` of the paper's experiments, coloured by its method's R.
    OpenPaperRun(usize),
    /// Export the surface coloured by R (.glb, .gltf, .ply or .csv, by extension); `None`
    /// asks with a dialog.
    Export(Option<PathBuf>),
    /// Load the current file again (with the repair options now set).
    Reload,
    /// Run the computation that was cancelled.
    Recompute,
    /// Close the window (File ▸ Quit, Ctrl+Q).
    Quit,
}

/// A loaded surface's name for the title: a file's name without its folder.
fn title_name(name: &str) -> String {
    std::path::Path::new(name)
        .file_name()
        .map_or_else(|| name.to_string(), |n| n.to_string_lossy().into_owned())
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
    pub loaded: Loaded,
    pub results: Option<Results>,
    pub seed: usize,
    pub start_edge: usize,
    /// Bumped whenever the mesh changes (GPU geometry).
    pub generation: u64,
}

impl Doc {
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
    pub settings: Settings,
    pub doc: Option<Doc>,
    pub worker: Worker,
    pub camera: Camera,
    pub picked: Option<usize>,
    pub error: Option<String>,
    /// True when eframe gave us a wgpu device (false in GPU-less UI tests).
    pub has_gpu: bool,
    /// BFS animation: faces past this step are drawn blank; `None` shows all.
    pub bfs_step: Option<usize>,
    pub playing: bool,
    /// The colour range in use.
    pub range: (f64, f64),
    pub commands: Vec<Command>,
    /// Learn ▸ Walkthrough and lessons.
    pub learn: learn::Walkthrough,
    /// Help ▸ Reproduce the paper.
    pub paper: paper::PaperWindow,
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
    pub browser: files::Browser,
    /// The options of a computation that was cancelled (the panel went back to the shown
    /// results' options; "Recompute" runs these).
    pub cancelled: Option<Options>,
    pub started: Instant,
    pub first_frame_seconds: Option<f64>,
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
    /// Where the 3D view was drawn last frame (points).
    pub viewport_rect: Option<egui::Rect>,
    /// The 3D view with its colour bar: what a screenshot of the view holds.
    pub capture_rect: Option<egui::Rect>,
    screenshot: ScreenshotSlot,
    /// The file, and whether to save the whole window rather than the 3D view.
    pending_screenshot: Option<(PathBuf, bool)>,
    pub messages: Vec<String>,
    /// `zweibein view --screenshot`: the file, and whether it has been requested.
    pub screenshot_and_quit: Option<(PathBuf, bool)>,
}

/// Where the screenshot callback leaves the captured window for the next frame to save.
type ScreenshotSlot = Arc<Mutex<Option<(PathBuf, bool, Arc<egui::ColorImage>)>>>;

/// What the walkthrough's glyphs depend on: step, cell, animation tick, magnification.
type GlyphKey = (learn::Step, usize, u64, u64);

const SETTINGS_KEY: &str = "zweibein-settings";

impl App {
    /// Creates the viewer, on `source` or the default surface (peaks).
    /// The viewer with the settings restored from the last session, opening `source` (a
    /// built-in surface when `None`).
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
        install_fonts(&cc.egui_ctx);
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
            viewport_rect: None,
            capture_rect: None,
            screenshot: Arc::new(Mutex::new(None)),
            pending_screenshot: None,
            messages: Vec::new(),
            screenshot_and_quit: None,
        }
    }

    fn generation(&mut self) -> u64 {
        self.next_generation += 1;
        self.next_generation
    }

    /// True while the worker is loading or computing.
    pub fn busy(&self) -> bool {
        self.worker.status().busy
    }

    pub fn results(&self) -> Option<&Results> {
        self.doc.as_ref().and_then(|d| d.results.as_ref())
    }

    /// Applies one command (the UI's, or a test's).
    pub fn apply(&mut self, command: Command) {
        match command {
            Command::Open(path) => {
                if let Some(dir) = path.parent() {
                    self.settings.last_dir = Some(dir.to_path_buf());
                }
                self.settings.recent.retain(|p| p != &path);
                self.settings.recent.insert(0, path.clone());
                self.settings.recent.truncate(10);
                self.worker.set_input_options(self.settings.input_options());
                self.worker
                    .load(Source::File(path), self.settings.new_mesh_options());
            }
            Command::OpenDialog => files::ask(self, files::Purpose::Open),
            Command::OpenExample(kind, res) => self
                .worker
                .load(Source::Builtin(kind, res), self.settings.new_mesh_options()),
            Command::Recompute => self.recompute_cancelled(),
            Command::Quit => self.quit = true,
            Command::Reload => {
                if let Some(Source::File(path)) = self.doc.as_ref().map(|d| d.loaded.source.clone())
                {
                    self.worker.set_input_options(self.settings.input_options());
                    self.worker
                        .load(Source::File(path), self.settings.new_mesh_options());
                }
            }
            Command::Pick(face) => {
                self.picked = face.filter(|&f| {
                    self.doc
                        .as_ref()
                        .is_some_and(|d| f < d.loaded.mesh.faces.len())
                });
            }
            Command::SetSeed(face) => {
                if let Some(doc) = &mut self.doc {
                    if face < doc.loaded.mesh.faces.len() {
                        doc.seed = face;
                        self.recompute();
                    }
                }
            }
            Command::SetOrientation(o) => {
                self.settings.orientation = o;
                self.recompute();
            }
            Command::SetStartEdge(k) => {
                if let Some(doc) = &mut self.doc {
                    doc.start_edge = k.min(3);
                    self.recompute();
                }
            }
            Command::SetSolver(s) => {
                self.settings.solver = s;
                self.recompute();
            }
            Command::Cancel => self.worker.cancel(),
            Command::FitView => self.fit_view(),
            Command::ResetView => {
                if let Some(doc) = &self.doc {
                    self.camera = Camera::fit(
                        doc.loaded.centre,
                        doc.loaded.radius,
                        self.settings.orthographic,
                    );
                }
                self.fit_view();
            }
            Command::JumpTo(extreme) => {
                let v = &self.derived.values;
                let best = v
                    .iter()
                    .enumerate()
                    .filter(|(_, x)| x.is_finite())
                    .reduce(|a, b| match extreme {
                        Extreme::Min if b.1 < a.1 => b,
                        Extreme::Max if b.1 > a.1 => b,
                        _ => a,
                    })
                    .map(|(f, _)| f);
                if let Some(f) = best {
                    self.picked = Some(f);
                    self.look_at_face(f);
                }
            }
            Command::Export(None) => files::ask(self, files::Purpose::Export),
            Command::Export(Some(path)) => match self.export(&path) {
                Ok(()) => self
                    .messages
                    .push(format!("exported {}", absolute(&path).display())),
                Err(e) => self.error = Some(e),
            },
            Command::SaveScreenshot(None) => files::ask(self, files::Purpose::Screenshot),
            Command::SaveScreenshot(Some(path)) => {
                self.pending_screenshot = Some((path, false));
            }
            Command::SaveWindowScreenshot(None) => {
                files::ask(self, files::Purpose::WindowScreenshot)
            }
            Command::SaveWindowScreenshot(Some(path)) => {
                self.pending_screenshot = Some((path, true));
            }
            Command::Walkthrough(step) => match step {
                Some(step) => {
                    self.learn.open = true;
                    learn::enter(self, step);
                }
                None => {
                    self.learn.open = false;
                    self.learn.restore(&mut self.settings);
                }
            },
            Command::WalkthroughCell(cell) => {
                let n = self.doc.as_ref().map_or(0, |d| d.loaded.mesh.faces.len());
                self.learn.cell = cell.filter(|&f| f < n).or_else(|| learn::auto_cell(self));
                self.picked = self.learn.cell;
            }
            Command::Lesson(lesson) => {
                self.learn.pending = Some(lesson);
                self.worker
                    .load(lesson.source(), self.settings.new_mesh_options());
            }
            Command::OpenPaperRun(k) => {
                let run = self
                    .paper
                    .results
                    .as_ref()
                    .and_then(|r| r.runs.get(k).cloned());
                if let Some(run) = run {
                    self.settings.method = run.accuracy.method;
                    self.settings.quantity = Quantity::R;
                    self.settings.lock_range = false;
                    let (kind, res) = run.surface;
                    self.worker
                        .load(Source::Builtin(kind, res), self.settings.new_mesh_options());
                }
            }
        }
    }

    /// Writes the current surface and method's R (colours: the view's scale when it shows R,
    /// else the 1–99 % symmetric range of R) to `path`.
    pub fn export(&self, path: &std::path::Path) -> Result<(), String> {
        let doc = self.doc.as_ref().ok_or("nothing is loaded")?;
        let r = doc.results.as_ref().ok_or("nothing is computed yet")?;
        let c = r
            .curvature
            .get(&self.settings.method)
            .ok_or("the method has no result")?;
        let scale = if self.settings.quantity == Quantity::R {
            self.scale()
        } else {
            let (lo, hi) = colour::range(
                &c.faces.r,
                RangeMode::Percentile {
                    low: 1.0,
                    high: 99.0,
                },
                true,
            );
            ColourScale::new(self.settings.colormap, lo, hi)
        };
        let input = match &doc.loaded.source {
            Source::File(p) => Some(p.as_path()),
            Source::Builtin(..) => None,
        };
        let e = crate::export::Export {
            embed_buffer: true,
            topology: &doc.loaded.topology,
            positions: &doc.loaded.mesh.positions,
            labelling: &r.labelling,
            curvature: c,
            scale,
            metadata: crate::export::Metadata::new(
                &doc.loaded.name,
                crate::export::z_up_source(match &doc.loaded.source {
                    Source::File(p) => Some(p.as_path()),
                    Source::Builtin(..) => None,
                }),
                &r.options,
                &doc.loaded.topology,
                c,
                &scale,
            ),
            input_faces: None,
        };
        e.write(path, &crate::export::input_files(input))
            .map_err(|e| e.to_string())
    }

    /// Re-runs the labelling onward with the current options, on the worker.
    pub fn recompute(&mut self) {
        if let Some(doc) = &self.doc {
            self.worker.compute(doc.options(&self.settings));
        }
        self.cancelled = None;
        self.messages.retain(|m| m != CANCELLED);
    }

    /// A computation was cancelled: the shown results stay, and the panel goes back to the
    /// options they were computed with, remembering the cancelled ones for "Recompute".
    fn on_cancelled(&mut self) {
        if let Some(doc) = &mut self.doc {
            let wanted = doc.options(&self.settings);
            if let Some(r) = &doc.results {
                let shown = r.options;
                self.settings.solver = shown.solver;
                self.settings.orientation = shown.orientation;
                doc.seed = shown.seed;
                doc.start_edge = shown.start_edge;
            }
            self.cancelled = Some(wanted);
        }
        if !self.messages.iter().any(|m| m == CANCELLED) {
            self.messages.push(CANCELLED.into());
        }
    }

    /// Runs the computation that was cancelled.
    pub fn recompute_cancelled(&mut self) {
        if let (Some(o), Some(doc)) = (self.cancelled, &mut self.doc) {
            self.settings.solver = o.solver;
            self.settings.orientation = o.orientation;
            doc.seed = o.seed;
            doc.start_edge = o.start_edge;
            self.recompute();
        }
    }

    fn look_at_face(&mut self, f: usize) {
        if let Some(doc) = &self.doc {
            self.camera.target = doc.loaded.face_centre(f);
        }
    }

    /// Handles the worker's replies.
    fn poll_worker(&mut self) {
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

    /// The per-face values shown, for the current settings (NaN where undefined).
    pub fn values(&self) -> &[f64] {
        &self.derived.values
    }

    fn update_derived(&mut self) {
        let Some(doc) = &self.doc else {
            return;
        };
        let key = (
            doc.generation,
            self.results_generation,
            self.settings.quantity,
            self.settings.method,
            self.settings.compare_with,
            self.settings.smooth_colours,
        );
        if self.derived.key == Some(key) {
            return;
        }
        let n = doc.loaded.mesh.faces.len();
        let values: Vec<f64> = match doc.results.as_ref() {
            None => vec![f64::NAN; n],
            Some(r) => {
                let c = r.curvature.get(&self.settings.method);
                let labels = &r.labelling.cells;
                match self.settings.quantity {
                    Quantity::R => c.map_or(vec![f64::NAN; n], |c| c.faces.r.clone()),
                    Quantity::K => c.map_or(vec![f64::NAN; n], |c| c.faces.k.clone()),
                    Quantity::Difference => match (c, r.curvature.get(&self.settings.compare_with))
                    {
                        (Some(a), Some(b)) => a
                            .faces
                            .k
                            .iter()
                            .zip(&b.faces.k)
                            .map(|(x, y)| x - y)
                            .collect(),
                        _ => vec![f64::NAN; n],
                    },
                    Quantity::N1 => labels.iter().map(|l| l.n1 as f64).collect(),
                    Quantity::N2 => labels.iter().map(|l| l.n2 as f64).collect(),
                    Quantity::Checker => labels
                        .iter()
                        .map(|l| (l.n1 + l.n2).rem_euclid(2) as f64)
                        .collect(),
                    Quantity::BfsOrder => {
                        let mut v = vec![f64::NAN; n];
                        for (i, &f) in r.labelling.bfs_order.iter().enumerate() {
                            v[f as usize] = i as f64;
                        }
                        v
                    }
                    Quantity::LogResidual => c.map_or(vec![f64::NAN; n], |c| {
                        c.faces
                            .residual
                            .iter()
                            .map(|r| if *r > 0.0 { r.log10() } else { -20.0 })
                            .collect()
                    }),
                }
            }
        };
        self.derived.corners_f32 = None;
        if let (true, Some(r)) = (self.settings.smooth_colours, doc.results.as_ref()) {
            let vertex_k = |m: &Method| {
                r.curvature
                    .get(m)
                    .and_then(|c| c.vertices.as_ref())
                    .map(|v| &v.k)
            };
            let per_vertex: Option<Vec<f64>> = match self.settings.quantity {
                Quantity::R => {
                    vertex_k(&self.settings.method).map(|k| k.iter().map(|k| 2.0 * k).collect())
                }
                Quantity::K => vertex_k(&self.settings.method).cloned(),
                Quantity::Difference => {
                    let exact = doc.loaded.exact.as_deref();
                    let b = match self.settings.compare_with {
                        Method::Exact => exact.map(|e| e.to_vec()),
                        m => vertex_k(&m).cloned(),
                    };
                    vertex_k(&self.settings.method)
                        .zip(b)
                        .map(|(a, b)| a.iter().zip(&b).map(|(x, y)| x - y).collect())
                }
                _ => None,
            };
            if let Some(pv) = per_vertex {
                let corners = doc
                    .loaded
                    .mesh
                    .faces
                    .iter()
                    .flat_map(|q| q.map(|v| pv[v as usize] as f32))
                    .collect();
                self.derived.corners_f32 = Some(Arc::new(corners));
            }
        }
        self.derived.values_f32 = Arc::new(values.iter().map(|&v| v as f32).collect());
        self.derived.symlog = colour::ScaleMode::symlog_for(&values);
        self.derived.equalised = colour::ScaleMode::equalised_for(&values);
        self.derived.values = Arc::new(values);
        self.derived.key = Some(key);
        self.derived.generation = self.generation();
        if !self.settings.lock_range {
            self.range = self.auto_range();
        }
    }

    /// The range the settings ask for, from the current values.
    pub fn auto_range(&self) -> (f64, f64) {
        let v = &self.derived.values;
        if self.settings.quantity.discrete() {
            // Labels, the checkerboard and BFS order: their whole extent (a range chosen
            // for curvature does not apply).
            return colour::range(v, RangeMode::MinMax, false);
        }
        let mode = match self.settings.range {
            RangeChoice::Percentile => RangeMode::Percentile {
                low: self.settings.percentile[0],
                high: self.settings.percentile[1],
            },
            RangeChoice::MinMax => RangeMode::MinMax,
            RangeChoice::Manual => RangeMode::Manual {
                min: self.settings.manual[0],
                max: self.settings.manual[1],
            },
        };
        colour::range(
            v,
            mode,
            self.settings.symmetric && self.settings.quantity.signed(),
        )
    }

    /// Moves the camera (keeping its direction) so that the surface fills the 3D view.
    pub fn fit_view(&mut self) {
        self.level.refit = true;
        let Some(doc) = &self.doc else {
            return;
        };
        let aspect = self
            .viewport_rect
            .map_or(1.6, |r| r.width() as f64 / r.height().max(1.0) as f64);
        // A sample of the vertices (at most 200 000) is plenty to frame.
        let p = &doc.loaded.mesh.positions;
        let step = (p.len() / 200_000).max(1);
        let sample: Vec<DVec3> = p.iter().step_by(step).copied().collect();
        self.camera.frame_points(&sample, aspect);
    }

    /// The colour bar's ticks and their labels: "even"/"odd" for the checkerboard, integers
    /// for labels and BFS order, the scale's ticks otherwise.
    pub fn legend(&self) -> Vec<(f64, String)> {
        let scale = self.scale();
        if self.settings.quantity == Quantity::Checker {
            return vec![(scale.min, "even".into()), (scale.max, "odd".into())];
        }
        let mut ticks = scale.ticks(6);
        if self.settings.quantity.discrete() {
            ticks.retain(|x| x.fract() == 0.0);
            if ticks.is_empty() {
                ticks = vec![scale.min.round(), scale.max.round()];
            }
        }
        let labels = ui::format_ticks(&ticks);
        ticks.into_iter().zip(labels).collect()
    }

    /// The colour scale in use (the shader mirrors it).
    pub fn scale(&self) -> ColourScale {
        let mut s = ColourScale::new(self.settings.colormap, self.range.0, self.range.1);
        if self.settings.quantity.signed() {
            s.mode = match self.settings.scale {
                ScaleChoice::Linear => colour::ScaleMode::Linear,
                ScaleChoice::SymLog => self.derived.symlog,
                ScaleChoice::Equalised => self.derived.equalised,
            };
        }
        if self.settings.out_of_range_colours {
            s.below = Some([0, 0, 0]);
            s.above = Some([255, 0, 255]);
        }
        s
    }

    fn update_gpu_inputs(&mut self) {
        let (map, g, _) = &self.colormap_table;
        if *map != self.settings.colormap || *g == 0 {
            let g = self.generation();
            self.colormap_table = (
                self.settings.colormap,
                g,
                Arc::new(self.settings.colormap.table(colour::TABLE_SIZE)),
            );
        }
        // Fresh generation numbers, taken before the document is borrowed.
        let (g_flags, g_lines) = (self.generation(), self.generation());
        let Some(doc) = &self.doc else {
            return;
        };
        let n = doc.loaded.mesh.faces.len();
        let labelling = doc.results.as_ref().map(|r| r.labelling.clone());
        let seed = labelling.as_ref().map_or(usize::MAX, |l| {
            l.seeds.first().copied().unwrap_or(0) as usize
        });
        let fkey = (
            doc.generation,
            self.picked,
            seed,
            self.results_generation,
            self.settings.method,
            self.settings.show_reliability,
            self.settings.show_repaired,
            self.settings.show_from_non_quad,
        );
        if self.flags_key != Some(fkey) {
            let mut flags = vec![0u32; n];
            self.reliability = doc.results.as_ref().and_then(|r| {
                let c = r.curvature.get(&self.settings.method)?;
                Some(crate::gravity::reliability::reliability(
                    &doc.loaded.topology,
                    &doc.loaded.mesh.positions,
                    c,
                ))
            });
            if let (true, Some(rel)) = (self.settings.show_reliability, &self.reliability) {
                for (flag, &u) in flags.iter_mut().zip(&rel.unreliable) {
                    if u {
                        *flag |= 16;
                    }
                }
            }
            for (flag, &m) in flags.iter_mut().zip(doc.loaded.marks.iter()) {
                if self.settings.show_repaired && m & worker::MARK_REPAIRED != 0 {
                    *flag |= 32;
                }
                if self.settings.show_from_non_quad && m & worker::MARK_FROM_NON_QUAD != 0 {
                    *flag |= 64;
                }
            }
            if seed < n {
                flags[seed] |= 1;
            }
            if let (Some(p), Some(l)) = (self.picked, &labelling) {
                flags[p] |= 2;
                for f in ui::stencil(&doc.loaded.topology, l, p)
                    .into_iter()
                    .flatten()
                {
                    if f != p {
                        flags[f] |= 4;
                    }
                }
            }
            let g = g_flags;
            self.flags = (g, Arc::new(flags));
            // The BFS rank of every face, for the animation.
            let mut rank = vec![0u32; n];
            if let Some(l) = &labelling {
                for (i, &f) in l.bfs_order.iter().enumerate() {
                    rank[f as usize] = i as u32;
                }
            }
            self.rank = (g, Arc::new(rank));
            self.flags_key = Some(fkey);
        }
        let seconds = self.learn.clock.elapsed().as_secs_f64();
        let glyph_key = match (&doc.results, self.learn.cell) {
            (Some(_), Some(cell)) if self.learn.open => Some((
                self.learn.step,
                cell,
                if self.learn.step == learn::Step::Plaquette {
                    (seconds * 30.0) as u64
                } else {
                    0
                },
                self.learn.magnify.to_bits(),
            )),
            _ => None,
        };
        let lkey = (
            doc.generation,
            self.results_generation,
            self.settings.show_clashes,
            glyph_key,
        );
        if self.lines_key != Some(lkey) {
            let mut lines = match &labelling {
                Some(l) => overlay::overlay_lines(&doc.loaded, l, self.settings.show_clashes),
                None => Vec::new(),
            };
            self.glyph_labels.clear();
            if let (Some(results), Some(_)) = (&doc.results, glyph_key) {
                let story = self
                    .learn
                    .story(&doc.loaded, results, self.results_generation)
                    .cloned();
                let (glyphs, labels) = learn::glyphs(
                    &doc.loaded,
                    results,
                    story.as_ref(),
                    self.learn.step,
                    seconds,
                    self.learn.magnify,
                );
                lines.extend(glyphs);
                self.glyph_labels = labels;
            }
            self.lines = (g_lines, Arc::new(lines));
            self.lines_key = Some(lkey);
        }
    }

    /// Everything the 3D view draws this frame, for a target of `size` pixels.
    pub fn frame_data(&self, size: [u32; 2]) -> Option<render::Frame> {
        let doc = self.doc.as_ref()?;
        let aspect = size[0] as f64 / size[1].max(1) as f64;
        let centre = doc.loaded.centre;
        let vp = self.camera.view_projection(aspect) * glam::DMat4::from_translation(centre);
        // A light above-left of the eye, fixed to the camera, so shape always shows.
        let light = self
            .camera
            .view()
            .inverse()
            .transform_vector3(DVec3::new(-0.45, 0.6, 1.0).normalize());
        let scale = self.scale();
        let lin = |c: [u8; 3], on: bool| {
            let [r, g, b] = c.map(colour::srgb_to_linear);
            [r, g, b, if on { 1.0 } else { 0.0 }]
        };
        let step = self.bfs_step.map_or(f32::INFINITY, |s| s as f32);
        // Edges and overlay lines are pulled towards the eye by 0.05 % of the viewing
        // distance; in depth-buffer units that is near/distance of it, so the pull stays
        // the same in space when the camera comes close (and back faces stay hidden).
        let (near, _) = self.camera.clip_planes();
        let pull = (5e-4 * near / self.camera.distance.max(1e-300)) as f32;
        let uniforms = Uniforms {
            view_proj: vp.as_mat4().to_cols_array_2d(),
            light: [light.x as f32, light.y as f32, light.z as f32, 0.25],
            range: [scale.min as f32, scale.max as f32, step, pull],
            below: lin(scale.below.unwrap_or([0; 3]), scale.below.is_some()),
            above: lin(scale.above.unwrap_or([0; 3]), scale.above.is_some()),
            nan: lin(scale.nan, true),
            edge_colour: [0.02, 0.02, 0.02, 0.6],
            // y: 1 when `values` holds four corner values per face (smooth colours).
            // z: the scale (0 linear, 1 symmetric log, 2 equalised), w: the threshold.
            misc: [
                0.0,
                self.derived.corners_f32.is_some() as u8 as f32,
                match scale.mode {
                    colour::ScaleMode::Linear => 0.0,
                    colour::ScaleMode::SymLog { .. } => 1.0,
                    colour::ScaleMode::Equalised { .. } => 2.0,
                },
                match scale.mode {
                    colour::ScaleMode::SymLog { threshold } => threshold as f32,
                    _ => 1.0,
                },
            ],
            knots: match scale.mode {
                colour::ScaleMode::Equalised { knots } => {
                    std::array::from_fn(|i| std::array::from_fn(|k| knots[4 * i + k] as f32))
                }
                _ => [[0.0; 4]; colour::EQUALISE_KNOTS / 4],
            },
        };
        let values = match &self.derived.corners_f32 {
            Some(c) => c.clone(),
            None => self.derived.values_f32.clone(),
        };
        Some(render::Frame {
            uniforms,
            mesh: Some((doc.generation, doc.loaded.upload.clone())),
            values: Some((self.derived.generation, values)),
            flags: Some(self.flags.clone()),
            rank: Some(self.rank.clone()),
            lines: Some(self.lines.clone()),
            colormap: (self.colormap_table.1, self.colormap_table.2.clone()),
            show_edges: self.settings.show_edges,
            // Linear light: about sRGB (42, 44, 48).
            background: [0.023, 0.025, 0.03],
            size,
        })
    }

    /// The face under normalised device coordinates in the 3D view.
    /// Zooms by `factor` towards the surface point under `ndc` (the camera's target moves
    /// with it, so that point stays under the cursor), or about the target when the cursor
    /// is off the surface.
    pub fn zoom_at(&mut self, ndc: [f64; 2], aspect: f64, factor: f64) {
        let hit = self.doc.as_ref().and_then(|doc| {
            let (origin, dir) = self.camera.ray(ndc, aspect);
            doc.loaded.bvh.ray_cast(&doc.loaded.mesh, origin, dir)
        });
        let before = self.camera.distance;
        self.camera.zoom(factor);
        if let Some(h) = hit {
            let k = 1.0 - self.camera.distance / before;
            self.camera.target += (h.point - self.camera.target) * k;
        }
    }

    pub fn pick_at(&self, ndc: [f64; 2], aspect: f64) -> Option<usize> {
        let doc = self.doc.as_ref()?;
        let (origin, dir) = self.camera.ray(ndc, aspect);
        doc.loaded
            .bvh
            .ray_cast(&doc.loaded.mesh, origin, dir)
            .map(|h| h.face)
    }

    fn save_pending_screenshot(&mut self, ctx: &egui::Context) {
        if let Some((path, whole)) = self.pending_screenshot.take() {
            let slot = self.screenshot.clone();
            let repaint = ctx.clone();
            ctx.request_screenshot(move |image| {
                if let Ok(mut s) = slot.lock() {
                    *s = Some((path, whole, image));
                }
                repaint.request_repaint();
            });
        }
        let done = self.screenshot.lock().ok().and_then(|mut s| s.take());
        if let Some((path, whole, image)) = done {
            let ppp = ctx.pixels_per_point();
            let crop = self.capture_rect.filter(|_| !whole).map(|r| {
                [
                    (r.min.x * ppp) as usize,
                    (r.min.y * ppp) as usize,
                    (r.width() * ppp) as usize,
                    (r.height() * ppp) as usize,
                ]
            });
            match ui::save_png(&image, crop, &path) {
                Ok(()) => {
                    self.messages
                        .push(format!("saved {}", absolute(&path).display()));
                    if self
                        .screenshot_and_quit
                        .as_ref()
                        .is_some_and(|(p, _)| p == &path)
                    {
                        // `view --screenshot` says where it wrote.
                        println!("{}", absolute(&path).display());
                        ctx.send_viewport_cmd(egui::ViewportCommand::Close);
                    }
                }
                Err(e) => {
                    self.error = Some(format!(
                        "{}: cannot save the screenshot: {e}",
                        path.display()
                    ))
                }
            }
        }
    }
}

impl eframe::App for App {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let t0 = Instant::now();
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
            Some(d) => format!("zweibein — {}", title_name(&d.loaded.name)),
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

/// What the command line asks of the viewer at start.
#[derive(Default)]
pub struct Launch {
    /// Save the 3D view with its colour bar here once computed, then quit.
    pub screenshot: Option<PathBuf>,
    pub method: Option<Method>,
    pub smooth: bool,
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
        ..Default::default()
    };
    eframe::run_native(
        "zweibein",
        options,
        Box::new(move |cc| {
            let mut app = App::new(cc, source);
            app.started = started;
            app.screenshot_and_quit = launch.screenshot.map(|p| (p, false));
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
fn install_fonts(ctx: &egui::Context) {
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
