//! What the UI asks for ([`Command`]) and how the app applies it after the frame, with
//! the export of the view and the recomputations.

use crate::topology::FaceId;
use std::path::PathBuf;

use crate::colour;
use crate::generate::formula::Spec;
use crate::generate::BuiltIn;
use crate::gravity::labelling::Orientation;
use crate::gravity::torsion::Solver;

use super::camera::Camera;
use super::settings::Quantity;
use super::worker::Source;
use super::{absolute, files, learn, App, CANCELLED};

/// Which extreme to jump to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Extreme {
    /// The smallest value.
    Min,
    /// The largest value.
    Max,
}

/// What the UI asks for; applied after the frame by [`App::apply`].
#[derive(Clone, Debug, PartialEq)]
pub enum Command {
    /// Open a file.
    Open(PathBuf),
    /// Choose a file to open.
    OpenDialog,
    /// Open a built-in surface at a resolution.
    OpenExample(BuiltIn, usize),
    /// Make a surface from formulas at a resolution.
    OpenFormula(Box<Spec>, usize),
    /// Select a face (inspector, stencil), or clear the selection.
    Pick(Option<usize>),
    /// Make a face the seed and re-run the labelling onward.
    SetSeed(usize),
    /// Set the labelling's orientation.
    SetOrientation(Orientation),
    /// Set the seed's start edge.
    SetStartEdge(usize),
    /// Set the torsion solver.
    SetSolver(Solver),
    /// Cancel the running load or computation.
    Cancel,
    /// Frame the surface.
    FitView,
    /// Frame it from the default direction.
    ResetView,
    /// Pick the face with the extreme value and centre on it.
    JumpTo(Extreme),
    /// Save the 3D view as PNG (here, or chosen).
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

impl App {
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
            Command::OpenFormula(spec, res) => self
                .worker
                .load(Source::Formula(spec, res), self.settings.new_mesh_options()),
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
            colour::Colouring {
                colormap: self.settings.colormap,
                ..colour::Colouring::default()
            }
            .scale(Quantity::R, &c.faces.r)
        };
        let input = match &doc.loaded.source {
            Source::File(p) => Some(p.as_path()),
            Source::Builtin(..) | Source::Formula(..) => None,
        };
        let run = crate::export::Computed {
            options: &r.options,
            topology: &doc.loaded.topology,
            positions: &doc.loaded.mesh.positions,
            labelling: &r.labelling,
            curvature: c,
        };
        let e = crate::export::Export {
            embed_buffer: true,
            ..crate::export::Export::new(run, &doc.loaded.name, input, scale)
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
    pub(super) fn on_cancelled(&mut self) {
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

    pub(super) fn look_at_face(&mut self, f: usize) {
        if let Some(doc) = &self.doc {
            self.camera.target = doc.loaded.face_centre(FaceId::new(f));
        }
    }
}
