//! The one way the viewer runs long work off the UI thread: a named thread, a [`Reporter`]
//! that the library's stages report into (stage fractions, steps of multi-run work) and ask
//! whether to stop, a repaint whenever there is something new, and the results over a
//! channel. The worker (loading and computing) and Help ▸ Reproduce (the paper's
//! experiments, which run beside it so the surface stays explorable) both start theirs here.

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{channel, Receiver, Sender};
use std::sync::{Arc, Mutex};

use crate::progress::{Progress, Stage};

/// Progress as the UI shows it.
#[derive(Clone, Debug, Default)]
pub struct Status {
    /// True while a task runs.
    pub busy: bool,
    /// What is running ("loading", "computing", …).
    pub task: String,
    /// Fraction done per stage.
    pub stages: BTreeMap<Stage, f64>,
    /// The stage that reported last.
    pub current: Option<Stage>,
    /// In work made of several runs: done, total, and what is next.
    pub step: Option<(usize, usize, String)>,
}

/// Where a background task reports its progress and reads its cancel flag.
pub struct Reporter {
    status: Mutex<Status>,
    cancel: AtomicBool,
    repaint: Box<dyn Fn() + Send + Sync>,
}

impl Reporter {
    /// A reporter that calls `repaint` whenever there is something new to show.
    pub fn new(repaint: impl Fn() + Send + Sync + 'static) -> Arc<Reporter> {
        Arc::new(Reporter {
            status: Mutex::new(Status::default()),
            cancel: AtomicBool::new(false),
            repaint: Box::new(repaint),
        })
    }

    /// The progress so far.
    pub fn status(&self) -> Status {
        self.status.lock().map(|s| s.clone()).unwrap_or_default()
    }

    /// Asks the running task to stop (it checks per chunk, inside its loops).
    pub fn cancel(&self) {
        self.cancel.store(true, Ordering::Relaxed);
    }

    /// Clears a cancel, before new work starts.
    pub fn clear_cancel(&self) {
        self.cancel.store(false, Ordering::Relaxed);
    }

    /// Marks the task busy with `task` (clearing the stages' progress) or idle.
    pub fn set_busy(&self, busy: bool, task: &str) {
        if let Ok(mut s) = self.status.lock() {
            s.busy = busy;
            s.task = task.to_string();
            if busy {
                s.stages.clear();
                s.current = None;
                s.step = None;
            }
        }
        self.repaint();
    }

    /// Asks the UI for a new frame.
    pub fn repaint(&self) {
        (self.repaint)();
    }
}

impl Progress for Reporter {
    fn report(&self, stage: Stage, fraction: f64) {
        if let Ok(mut s) = self.status.lock() {
            s.stages.insert(stage, fraction);
            s.current = Some(stage);
        }
        self.repaint();
    }

    fn step(&self, done: usize, total: usize, what: &str) {
        if let Ok(mut s) = self.status.lock() {
            s.step = Some((done, total, what.to_string()));
        }
        self.repaint();
    }

    fn cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }
}

/// Runs `task` on a thread named `name`, reporting into `reporter`; what it sends arrives
/// on the returned receiver (the UI polls it, never waits). A repaint follows the task's
/// end so that its last message is seen.
pub fn spawn<T: Send + 'static>(
    name: &str,
    reporter: Arc<Reporter>,
    task: impl FnOnce(&Reporter, Sender<T>) + Send + 'static,
) -> Receiver<T> {
    let (tx, rx) = channel();
    std::thread::Builder::new()
        .name(name.into())
        .spawn(move || {
            task(&reporter, tx);
            reporter.repaint();
        })
        .expect("spawn a background thread");
    rx
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::AtomicUsize;

    #[test]
    fn a_task_reports_is_cancelled_and_answers() {
        let repaints = Arc::new(AtomicUsize::new(0));
        let r = repaints.clone();
        let reporter = Reporter::new(move || {
            r.fetch_add(1, Ordering::Relaxed);
        });
        reporter.cancel();
        let rx = spawn("test", reporter.clone(), |p, tx| {
            p.report(Stage::Torsion, 0.5);
            p.step(1, 3, "next");
            tx.send(p.cancelled()).unwrap();
        });
        assert_eq!(rx.recv(), Ok(true));
        let s = reporter.status();
        assert_eq!(s.stages.get(&Stage::Torsion), Some(&0.5));
        assert_eq!(s.step, Some((1, 3, "next".to_string())));
        reporter.clear_cancel();
        assert!(!reporter.cancelled());
        assert!(repaints.load(Ordering::Relaxed) >= 2);
    }
}
