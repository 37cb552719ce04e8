//! Progress reports and cancellation for long stages, shared by the library's stages, the
//! command line (a progress bar) and the viewer's worker thread.

use std::sync::atomic::{AtomicBool, Ordering};

use thiserror::Error;

mod par;
pub use par::{
    par_fill, par_map, par_map3, par_map_ids, par_scatter3, par_update, Columns3, Scatter3,
};

/// The stages of the work on a surface, in order: a file read (or a formula's surface
/// sampled), its faces prepared, then the pipeline's stages.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Stage {
    /// A file read and parsed.
    Reading,
    /// A surface typed as a formula, sampled (and, on a lattice, projected).
    Sampling,
    /// A file's faces (or a formula's lattice) repaired and converted to quads.
    Preparing,
    /// Connectivity.
    Topology,
    /// The (n1, n2) labelling.
    Labelling,
    /// Frames and link references.
    Frames,
    /// Torsion solves.
    Torsion,
    /// Curvature from the links.
    Curvature,
}

impl Stage {
    /// Every stage, in order.
    pub const ALL: [Stage; 8] = [
        Stage::Reading,
        Stage::Sampling,
        Stage::Preparing,
        Stage::Topology,
        Stage::Labelling,
        Stage::Frames,
        Stage::Torsion,
        Stage::Curvature,
    ];
    /// Its name on screen.
    pub fn name(self) -> &'static str {
        match self {
            Stage::Reading => "reading",
            Stage::Sampling => "sampling",
            Stage::Preparing => "preparing",
            Stage::Topology => "topology",
            Stage::Labelling => "labelling",
            Stage::Frames => "frames",
            Stage::Torsion => "torsion",
            Stage::Curvature => "curvature",
        }
    }
}

/// Receives progress from a running stage and may ask it to stop. Called from worker
/// threads, so it must be `Sync`.
pub trait Progress: Sync {
    /// `fraction` of `stage` is done (0 to 1).
    fn report(&self, _stage: Stage, _fraction: f64) {}
    /// In work made of several runs (the paper's experiments): `done` of `total` are
    /// done, `what` is next.
    fn step(&self, _done: usize, _total: usize, _what: &str) {}
    /// True when the caller wants the work abandoned.
    fn cancelled(&self) -> bool {
        false
    }
}

/// Reports nowhere and never cancels.
pub struct Silent;
impl Progress for Silent {}

/// A part of a stage: the reports of the work inside it, whatever stage they name, become
/// `from + fraction × (to − from)` of `stage`; a cancel passes through. Work made of
/// several steps gives each its part, and the steps report as if each were all there is.
pub struct Part<'a> {
    /// Where the reports go.
    pub progress: &'a dyn Progress,
    /// The stage they are reported as.
    pub stage: Stage,
    /// The stage's fraction done when this part starts.
    pub from: f64,
    /// The stage's fraction done when this part ends.
    pub to: f64,
}

impl<'a> dyn Progress + 'a {
    /// The part of this progress from `from` to `to` of `stage` (see [`Part`]).
    pub fn part(&'a self, stage: Stage, from: f64, to: f64) -> Part<'a> {
        Part {
            progress: self,
            stage,
            from,
            to,
        }
    }
}

impl Progress for Part<'_> {
    fn report(&self, _stage: Stage, fraction: f64) {
        let f = fraction.clamp(0.0, 1.0);
        self.progress
            .report(self.stage, self.from + f * (self.to - self.from));
    }
    fn step(&self, done: usize, total: usize, what: &str) {
        self.progress.step(done, total, what);
    }
    fn cancelled(&self) -> bool {
        self.progress.cancelled()
    }
}

/// A serial loop's checks: at every [`CHUNK`]-th element it reports the fraction done and
/// asks whether to stop, so that a cancel is seen within a chunk of elements.
pub(crate) struct Ticks<'a> {
    progress: &'a dyn Progress,
    stage: Stage,
    total: f64,
    next: usize,
}

impl<'a> Ticks<'a> {
    /// The checks of a loop over `n` elements of `stage`.
    pub(crate) fn new(n: usize, stage: Stage, progress: &'a dyn Progress) -> Ticks<'a> {
        Ticks {
            progress,
            stage,
            total: n.max(1) as f64,
            next: 0,
        }
    }

    /// Element `i` is next: a report and a check when a chunk has passed since the last.
    #[inline]
    pub(crate) fn at(&mut self, i: usize) -> Result<(), Cancelled> {
        if i < self.next {
            return Ok(());
        }
        self.next = i + CHUNK;
        self.progress.report(self.stage, i as f64 / self.total);
        if self.progress.cancelled() {
            Err(Cancelled)
        } else {
            Ok(())
        }
    }
}

/// `Err(Cancelled)` when the caller has asked to stop: the check between the steps of work.
pub(crate) fn checkpoint(progress: &dyn Progress) -> Result<(), Cancelled> {
    if progress.cancelled() {
        Err(Cancelled)
    } else {
        Ok(())
    }
}

/// What work run with [`Silent`] gave: it cannot have been cancelled.
pub(crate) fn uncancelled<T>(result: Result<T, Cancelled>) -> T {
    match result {
        Ok(t) => t,
        Err(Cancelled) => unreachable!("work run with Silent was cancelled"),
    }
}

/// The work was abandoned at the caller's request.
#[derive(Clone, Copy, Debug, Error, PartialEq, Eq)]
#[error("cancelled")]
pub struct Cancelled;

/// Chunk size of the parallel loops: large enough that reporting costs nothing, small
/// enough for smooth progress and quick cancellation on a million faces.
pub(crate) const CHUNK: usize = 8192;

/// The chunked loops' protocol: each chunk checks for cancellation before it starts (and is
/// skipped when asked to stop), reports the fraction done when it ends; the loop fails when
/// any chunk was skipped or the caller cancelled.
pub(crate) struct Chunks<'a> {
    stage: Stage,
    progress: &'a dyn Progress,
    total: f64,
    /// Chunks done; counted and reported under one lock, so that the reports of two
    /// threads finishing at once arrive in order and the fraction only grows.
    done: std::sync::Mutex<usize>,
    skipped: AtomicBool,
}

impl<'a> Chunks<'a> {
    /// The protocol of a loop over `n` elements in chunks of [`CHUNK`].
    pub(crate) fn new(n: usize, stage: Stage, progress: &'a dyn Progress) -> Chunks<'a> {
        Chunks {
            stage,
            progress,
            total: n.div_ceil(CHUNK).max(1) as f64,
            done: std::sync::Mutex::new(0),
            skipped: AtomicBool::new(false),
        }
    }

    /// The protocol of a loop over `n` pieces of work of its own size (a file's chunks of
    /// lines), each reported as one.
    pub(crate) fn pieces(n: usize, stage: Stage, progress: &'a dyn Progress) -> Chunks<'a> {
        Chunks {
            total: n.max(1) as f64,
            ..Chunks::new(0, stage, progress)
        }
    }

    /// Runs `work` for one chunk unless the caller has cancelled.
    pub(crate) fn run(&self, work: impl FnOnce()) {
        if self.progress.cancelled() {
            self.skipped.store(true, Ordering::Relaxed);
            return;
        }
        work();
        let mut done = self.done.lock().unwrap_or_else(|e| e.into_inner());
        *done += 1;
        self.progress.report(self.stage, *done as f64 / self.total);
    }

    /// Whether every chunk ran and the caller did not cancel.
    pub(crate) fn finished(self) -> Result<(), Cancelled> {
        if self.skipped.into_inner() || self.progress.cancelled() {
            Err(Cancelled)
        } else {
            Ok(())
        }
    }
}
