//! The worker thread: loading, topology, the pipeline and the curvature methods run here,
//! never on the UI thread. The UI sends jobs, polls replies, reads progress, and may cancel.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::mpsc::{channel, Receiver, Sender};
use std::sync::{Arc, Mutex};
use std::time::Instant;

use glam::DVec3;

use crate::generate::formula::{Spec, SurfaceError};
use crate::generate::BuiltIn;
use crate::gravity::labelling::Labelling;
use crate::gravity::torsion::{cell_system, Solver};
use crate::gravity::zweibein::paper_frames;
use crate::gravity::{Curvature, Method};
use crate::mesh::numbering::QuadOrigins;
use crate::mesh::{self, QuadMesh};
use crate::pick::Bvh;
use crate::pipeline::{Options, Pipeline};
use crate::progress::{Progress, Stage};
use crate::topology::FaceId;
use crate::topology::Topology;

use super::render::MeshUpload;

/// Where a mesh comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum Source {
    /// A mesh file.
    File(PathBuf),
    /// A built-in surface at a resolution.
    Builtin(BuiltIn, usize),
    /// A surface typed as formulas, at a resolution (File ▸ New surface from formula).
    Formula(Box<Spec>, usize),
}

/// A loaded mesh and what every later stage needs of it.
pub struct Loaded {
    /// Its name on screen.
    pub name: String,
    /// Where it came from.
    pub source: Source,
    /// The quad mesh.
    pub mesh: Arc<QuadMesh>,
    /// Exact K per vertex (built-in and formula surfaces).
    pub exact: Option<Arc<Vec<f64>>>,
    /// The exact K integrated over the vertices' dual cells, `Σ_v K(v) A_v` (where `exact`
    /// is known): what Gauss–Bonnet compares with 2πχ.
    pub exact_integral: Option<f64>,
    /// Its connectivity.
    pub topology: Arc<Topology>,
    /// The picking hierarchy.
    pub bvh: Arc<Bvh>,
    /// Centre of its bounding box.
    pub centre: DVec3,
    /// Radius of its bounding sphere about the centre.
    pub radius: f64,
    /// Its GPU geometry.
    pub upload: Arc<MeshUpload>,
    /// What loading did that a user should know.
    pub notes: Vec<String>,
    /// How the file's faces became quads, when they were not quads already.
    pub conversion: Option<crate::mesh::quadify::Conversion>,
    /// What was repaired on the way in (files only).
    pub repairs: Option<crate::mesh::repair::Repairs>,
    /// Per quad: [`MARK_REPAIRED`] where a repair touched its input face,
    /// [`MARK_FROM_NON_QUAD`] where it comes from an unpaired triangle or an n-gon.
    pub marks: Arc<Vec<u8>>,
    /// Per quad, the file's faces it comes from (files only).
    pub input_faces: Option<Arc<QuadOrigins>>,
    /// Seconds the load took.
    pub seconds: f64,
}

/// [`Loaded::marks`] bits.
pub const MARK_REPAIRED: u8 = 1;
/// A quad that comes from an unpaired triangle or an n-gon.
pub const MARK_FROM_NON_QUAD: u8 = 2;

/// How the next loads read files.
#[derive(Clone, Copy, Debug, Default)]
pub struct InputOptions {
    /// Spacing and height scale for height fields.
    pub grid: crate::mesh::grid::GridOptions,
    /// Which repairs are made.
    pub repair: crate::mesh::repair::Options,
}

/// Per quad of a prepared file, its [`Loaded::marks`].
fn marks(prepared: &mesh::prepare::Prepared) -> Vec<u8> {
    let touched = |f: u32| prepared.repairs.touched.get(f as usize) == Some(&true);
    match &prepared.quadified {
        None => (0..prepared.mesh.faces.len() as u32)
            .map(|f| if touched(f) { MARK_REPAIRED } else { 0 })
            .collect(),
        Some(q) => q
            .origin
            .iter()
            .zip(&q.from_non_quad)
            .map(|(o, &n)| {
                let repaired = o
                    .iter()
                    .any(|&(f, w)| (w > 0.0 || f == o[0].0) && touched(f));
                (if repaired { MARK_REPAIRED } else { 0 }) | if n { MARK_FROM_NON_QUAD } else { 0 }
            })
            .collect(),
    }
}

impl Loaded {
    /// The mean of face `f`'s corners.
    pub fn face_centre(&self, f: FaceId) -> DVec3 {
        self.topology.faces[f]
            .iter()
            .map(|&v| self.mesh.positions[v as usize])
            .sum::<DVec3>()
            * 0.25
    }
}

/// Residual per Newton iteration over a sample of cells.
#[derive(Clone, Debug, Default)]
pub struct NewtonTrace {
    /// Cells sampled.
    pub cells: usize,
    /// Largest residual per iteration.
    pub max: Vec<f64>,
    /// Median residual per iteration.
    pub median: Vec<f64>,
}

/// One computation's results: every method for one labelling.
pub struct Results {
    /// The options computed with.
    pub options: Options,
    /// The labelling.
    pub labelling: Arc<Labelling>,
    /// Every method's result.
    pub curvature: BTreeMap<Method, Arc<Curvature>>,
    /// Seconds per stage.
    pub seconds: BTreeMap<Stage, f64>,
    /// Newton's residual history (Newton solver).
    pub newton: Option<NewtonTrace>,
}

/// What the worker sends back.
pub enum Reply {
    /// A mesh was loaded.
    Loaded(Box<Loaded>),
    /// A computation finished.
    Computed(Box<Results>),
    /// Something failed, in words.
    Failed(String),
    /// The computation was cancelled.
    Cancelled,
    /// A load was cancelled: the mesh before it stays.
    LoadCancelled,
}

enum Job {
    /// Load, then compute with these options (the panel's, for the new mesh).
    Load(Source, Options),
    Compute(Options),
}

pub use super::background::Status;
use super::background::{self, Reporter};

/// The background worker and its channels.
pub struct Worker {
    jobs: Sender<Job>,
    replies: Receiver<Reply>,
    reporter: Arc<Reporter>,
    /// How the next loads read files.
    input: Arc<Mutex<InputOptions>>,
}

impl Worker {
    /// Starts the thread; `repaint` is called whenever there is something new to show.
    pub fn spawn(repaint: impl Fn() + Send + Sync + 'static) -> Worker {
        let (jobs, job_rx) = channel::<Job>();
        let reporter = Reporter::new(repaint);
        let input = Arc::new(Mutex::new(InputOptions::default()));
        let inputs = input.clone();
        let replies = background::spawn("zweibein worker", reporter.clone(), move |r, tx| {
            worker_loop(job_rx, tx, r, &inputs)
        });
        Worker {
            jobs,
            replies,
            reporter,
            input,
        }
    }

    /// How the following loads read files (height fields, repairs).
    pub fn set_input_options(&self, options: InputOptions) {
        if let Ok(mut g) = self.input.lock() {
            *g = options;
        }
    }

    /// Loads `source`, then computes with `then` (unless a later compute replaces it).
    pub fn load(&self, source: Source, then: Options) {
        self.reporter.clear_cancel();
        let _ = self.jobs.send(Job::Load(source, then));
    }

    /// Computes with `options` on the mesh loaded last.
    pub fn compute(&self, options: Options) {
        self.reporter.clear_cancel();
        let _ = self.jobs.send(Job::Compute(options));
    }

    /// Stops the running load or computation (inside its stage).
    pub fn cancel(&self) {
        self.reporter.cancel();
    }

    /// The progress of the running job.
    pub fn status(&self) -> Status {
        self.reporter.status()
    }

    /// The replies that have come since the last poll.
    pub fn poll(&self) -> Vec<Reply> {
        self.replies.try_iter().collect()
    }
}

fn worker_loop(
    jobs: Receiver<Job>,
    replies: Sender<Reply>,
    shared: &Reporter,
    input: &Mutex<InputOptions>,
) {
    let mut pipeline: Option<Pipeline> = None;
    let mut pending: Vec<Job> = Vec::new();
    loop {
        let job = match pending.pop() {
            Some(j) => j,
            None => match jobs.recv() {
                Ok(j) => j,
                Err(_) => return,
            },
        };
        // Only the latest compute request matters; a load supersedes everything before it.
        let mut job = job;
        for next in jobs.try_iter() {
            job = match (&job, next) {
                (_, Job::Load(s, o)) => Job::Load(s, o),
                (Job::Load(s, then), Job::Compute(o)) => {
                    pending.push(Job::Compute(o));
                    Job::Load(s.clone(), *then)
                }
                (_, c) => c,
            };
        }
        let reply = match job {
            Job::Load(source, then) => {
                shared.set_busy(true, "loading");
                let input = input.lock().map(|g| *g).unwrap_or_default();
                match load(&source, shared, &input) {
                    Ok((loaded, p)) => {
                        pipeline = Some(p);
                        pending.retain(|j| !matches!(j, Job::Load(..)));
                        if pending.is_empty() {
                            pending.push(Job::Compute(then));
                        }
                        Reply::Loaded(Box::new(loaded))
                    }
                    Err(Some(e)) => Reply::Failed(e),
                    Err(None) => Reply::LoadCancelled,
                }
            }
            Job::Compute(options) => match pipeline.as_mut() {
                Some(p) => {
                    shared.set_busy(true, "computing");
                    match compute(p, options, shared) {
                        Ok(r) => Reply::Computed(Box::new(r)),
                        Err(None) => Reply::Cancelled,
                        Err(Some(e)) => Reply::Failed(e),
                    }
                }
                None => Reply::Failed("no mesh is loaded".into()),
            },
        };
        // The reply goes out before the status says idle, so whoever sees the worker idle
        // finds its reply waiting.
        if replies.send(reply).is_err() {
            return;
        }
        shared.set_busy(false, "");
        if pending.is_empty() {
            // Idle until the next job: the pages its temporaries freed go back.
            crate::memory::release_freed();
        }
    }
}

/// What a load found, before the picking structure and the upload are built.
struct Parts {
    name: String,
    pipeline: Pipeline,
    exact: Option<Arc<Vec<f64>>>,
    notes: Vec<String>,
    conversion: Option<crate::mesh::quadify::Conversion>,
    repairs: Option<crate::mesh::repair::Repairs>,
    marks: Vec<u8>,
    input_faces: Option<Arc<QuadOrigins>>,
}

fn load(
    source: &Source,
    progress: &dyn Progress,
    input: &InputOptions,
) -> Result<(Loaded, Pipeline), Option<String>> {
    let t0 = Instant::now();
    // Between the steps of a load (reading, preparing, topology, picking structure), a
    // cancel stops it; `None` is the cancelled load.
    let check = || {
        if progress.cancelled() {
            Err(None)
        } else {
            Ok(())
        }
    };
    // A file that cannot be read or prepared, named; a cancel is the cancelled load.
    let failed = |e: mesh::MeshError| match e {
        mesh::MeshError::Cancelled { .. } => None,
        e => Some(e.to_string()),
    };
    // The pipeline owns the topology (built once, here); for a file a topology fault names
    // the file's own vertex and face numbers.
    // A generated surface: its quads as they are, and its exact curvature.
    let generated = |s: crate::generate::Surface| {
        let n = s.mesh.faces.len();
        let exact = Arc::new(s.exact_gaussian);
        Parts {
            name: s.name.clone(),
            pipeline: Pipeline::new(s.mesh).with_exact(exact.clone()),
            exact: Some(exact),
            notes: Vec::new(),
            conversion: None,
            repairs: None,
            marks: vec![0; n],
            input_faces: None,
        }
    };
    // A soup through the repairs and the conversion to quads, its topology built (a fault
    // named as the file numbers its elements); `exact` at the soup's vertices carried to
    // the quads'.
    let prepared_parts = |soup, path: &std::path::Path, exact: Option<&[f64]>| {
        let prepared = mesh::prepare::prepare_reporting(soup, path, &input.repair, progress)
            .map_err(failed)?;
        check()?;
        progress.report(Stage::Topology, 0.0);
        let mut pipeline =
            Pipeline::for_prepared(&prepared, path).map_err(|e| Some(e.to_string()))?;
        progress.report(Stage::Topology, 1.0);
        let exact = exact.map(|k| Arc::new(prepared.to_mesh_vertices(k)));
        if let Some(k) = &exact {
            pipeline = pipeline.with_exact(k.clone());
        }
        let input_faces = QuadOrigins::new(&prepared.numbering(), prepared.mesh.faces.len());
        Ok::<_, Option<String>>(Parts {
            name: path.display().to_string(),
            pipeline,
            exact,
            marks: marks(&prepared),
            conversion: prepared.quadified.map(|q| q.conversion),
            notes: prepared.notes,
            repairs: Some(prepared.repairs),
            input_faces: Some(Arc::new(input_faces)),
        })
    };
    let parts = match source {
        Source::Builtin(kind, res) => generated(kind.generate(*res)),
        Source::Formula(spec, res) => {
            // Through the repairs, as a file: the lattice may have non-manifold places.
            let s = spec.generate_with(*res, progress).map_err(|e| match e {
                SurfaceError::Cancelled => None,
                e => Some(e.to_string()),
            })?;
            let path = PathBuf::from(&s.name);
            prepared_parts(s.mesh.to_soup(), &path, Some(&s.exact_gaussian))?
        }
        Source::File(path) => {
            let soup = mesh::read_reporting(path, &input.grid, progress).map_err(failed)?;
            check()?;
            prepared_parts(soup, path, None)?
        }
    };
    let Parts {
        name,
        mut pipeline,
        exact,
        notes,
        conversion,
        repairs,
        marks,
        input_faces,
    } = parts;
    check()?;
    // Built above for a file; a built-in's is built here.
    let topology = pipeline
        .topology(progress, &mut BTreeMap::new())
        .map_err(|e| Some(format!("{name}: {e}")))?;
    // Found here, on the worker, for the panel that reports them (the build leaves them
    // to first use).
    topology.num_components();
    check()?;
    let mesh = pipeline.shared_mesh();
    let exact_integral = match &exact {
        Some(k) => Some(
            crate::gravity::invariants::exact_integral(&topology, &mesh.positions, k, progress)
                .map_err(|_| None)?,
        ),
        None => None,
    };
    let mut notes = notes;
    notes.extend(topology.notes.iter().cloned());
    let (lo, hi) = mesh
        .positions
        .iter()
        .fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(a, b), p| {
            (a.min(*p), b.max(*p))
        });
    let centre = (lo + hi) * 0.5;
    let radius = mesh
        .positions
        .iter()
        .fold(0.0f64, |r, p| r.max((*p - centre).length()));
    let rel: Vec<[f32; 3]> = mesh
        .positions
        .iter()
        .map(|p| (*p - centre).as_vec3().to_array())
        .collect();
    // Upload in the topology's (possibly reoriented) winding.
    let upload = Arc::new(MeshUpload::new(&rel, &topology.faces));
    let bvh = Arc::new(Bvh::build(&mesh));
    check()?;
    Ok((
        Loaded {
            name,
            source: source.clone(),
            mesh,
            exact,
            exact_integral,
            topology,
            bvh,
            centre,
            radius,
            upload,
            notes,
            conversion,
            repairs,
            marks: Arc::new(marks),
            input_faces,
            seconds: t0.elapsed().as_secs_f64(),
        },
        pipeline,
    ))
}

/// Runs every method for one labelling. `Err(None)` when cancelled.
fn compute(
    pipeline: &mut Pipeline,
    options: Options,
    progress: &dyn Progress,
) -> Result<Results, Option<String>> {
    let mut methods = vec![
        Method::Holonomy,
        Method::Holonomy2,
        Method::Paper,
        Method::AngleDefect,
        Method::Quadric,
    ];
    if pipeline.exact_gaussian().is_some() {
        methods.push(Method::Exact);
    }
    let mut curvature = BTreeMap::new();
    let mut seconds = BTreeMap::new();
    let mut labelling = None;
    for m in methods {
        let out = pipeline
            .run(
                Options {
                    method: m,
                    ..options
                },
                progress,
            )
            .map_err(|e| match e {
                crate::pipeline::PipelineError::Cancelled => None,
                other => Some(other.to_string()),
            })?;
        for (stage, s) in &out.seconds {
            *seconds.entry(*stage).or_insert(0.0) += s;
        }
        labelling = Some(out.labelling.clone());
        curvature.insert(m, out.curvature.clone());
    }
    let labelling = labelling.ok_or(Some("nothing computed".to_string()))?;
    let newton = (options.solver == Solver::Newton).then(|| {
        let mut seconds = BTreeMap::new();
        let topo = pipeline
            .topology(&crate::progress::Silent, &mut seconds)
            .ok();
        topo.map(|t| newton_trace(&t, &pipeline.mesh().positions, &labelling))
            .unwrap_or_default()
    });
    Ok(Results {
        options,
        labelling,
        curvature,
        seconds,
        newton,
    })
}

/// Re-runs Newton with its residual history on up to 2 000 evenly spread cells (paper
/// method's systems) and takes the max and median per iteration.
fn newton_trace(topo: &Topology, positions: &[DVec3], labelling: &Labelling) -> NewtonTrace {
    let frames = paper_frames(topo, positions, labelling);
    let n = topo.num_faces();
    let step = (n / 2000).max(1);
    let mut histories = Vec::new();
    for f in topo.face_ids().step_by(step) {
        let s = labelling.cells[f].start_edge as usize;
        let at = crate::gravity::torsion::CellAt {
            face: f,
            orientation: labelling.orientation,
            start_edge: s,
        };
        if let Some(system) = cell_system(topo, positions, &frames, at) {
            let mut h = Vec::new();
            system.problem.solve_newton(Some(&mut h));
            histories.push(h);
        }
    }
    let len = histories.iter().map(Vec::len).max().unwrap_or(0);
    let mut max = Vec::with_capacity(len);
    let mut median = Vec::with_capacity(len);
    for i in 0..len {
        let mut at: Vec<f64> = histories.iter().map(|h| h[i.min(h.len() - 1)]).collect();
        at.sort_by(|a, b| a.total_cmp(b));
        max.push(*at.last().unwrap_or(&0.0));
        median.push(at[at.len() / 2]);
    }
    NewtonTrace {
        cells: histories.len(),
        max,
        median,
    }
}
