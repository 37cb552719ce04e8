//! The stages composed: topology → labelling → frames → torsion → curvature, with
//! progress reports, cancellation and caching (a new seed re-runs the labelling onward;
//! the holonomy method's solves do not depend on the labelling and are kept).

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

use thiserror::Error;

use crate::gravity::holonomy::{self, Links};
use crate::gravity::labelling::{Labelling, LabellingError, Orientation};
use crate::gravity::torsion::Solver;
use crate::gravity::zweibein::{paper_frames, quad_frames};
use crate::gravity::{baseline, holonomy2, paper, reference, Curvature, Method};
use crate::mesh::prepare::Prepared;
use crate::mesh::{MeshError, QuadMesh};
use crate::progress::{Cancelled, Progress, Silent, Stage};
use crate::topology::{Topology, TopologyError};

/// What to compute.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
pub struct Options {
    /// The curvature method.
    pub method: Method,
    /// The torsion solver.
    pub solver: Solver,
    /// The seed face `f1`.
    pub seed: usize,
    /// The labelling's orientation.
    pub orientation: Orientation,
    /// The seed's local edge on its bottom (`-n2`) side, 0–3.
    pub start_edge: usize,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            method: Method::Holonomy,
            solver: Solver::Closed,
            seed: 0,
            orientation: Orientation::Anticlockwise,
            start_edge: 0,
        }
    }
}

#[derive(Debug, Error)]
/// Why a run produced no result.
pub enum PipelineError {
    #[error(transparent)]
    /// The mesh has no valid topology.
    Topology(#[from] TopologyError),
    #[error(transparent)]
    /// The seed or start edge is not valid.
    Labelling(#[from] LabellingError),
    #[error("the exact curvature is known only for built-in surfaces")]
    /// Exact curvature was asked of a surface that has none.
    NoExact,
    /// A fault of the input, named as its file numbers its elements.
    #[error(transparent)]
    Input(#[from] MeshError),
    #[error("cancelled")]
    /// The run was cancelled.
    Cancelled,
}

impl From<Cancelled> for PipelineError {
    fn from(_: Cancelled) -> Self {
        PipelineError::Cancelled
    }
}

/// One run's results.
#[derive(Clone, Debug)]
pub struct Output {
    /// The options of the run.
    pub options: Options,
    /// The connectivity.
    pub topology: Arc<Topology>,
    /// The labelling.
    pub labelling: Arc<Labelling>,
    /// The curvature.
    pub curvature: Arc<Curvature>,
    /// Wall-clock seconds of each stage run this time (cached stages are absent).
    pub seconds: BTreeMap<Stage, f64>,
}

/// A topology fault of a file's prepared mesh, named as the file at `path` numbers its
/// vertices and faces.
fn in_file<'a>(
    prepared: &'a Prepared,
    path: &'a Path,
) -> impl FnOnce(TopologyError) -> PipelineError + 'a {
    move |e| {
        MeshError::Unsupported {
            path: path.to_path_buf(),
            message: e.in_file_numbers(&prepared.numbering()),
        }
        .into()
    }
}

/// A mesh and the cached results of its stages.
pub struct Pipeline {
    mesh: Arc<QuadMesh>,
    /// Where the coordinates are of extreme magnitude: the power of two s they are computed
    /// at, and the positions × s ([`crate::mesh::unit_scale`]); results are given back in the
    /// mesh's units.
    unit: Option<(f64, Arc<Vec<glam::DVec3>>)>,
    exact_gaussian: Option<Arc<Vec<f64>>>,
    topology: Option<Arc<Topology>>,
    /// Stages run before the first [`Pipeline::run`] (the topology of a prepared file),
    /// reported with it.
    pending_seconds: BTreeMap<Stage, f64>,
    labelling: Option<(Options, Arc<Labelling>)>,
    holonomy: Option<(Solver, Arc<Links>)>,
}

impl Pipeline {
    /// The pipeline of `mesh` (given as an `Arc`, it is shared, not copied); nothing is
    /// computed until [`Pipeline::run`].
    pub fn new(mesh: impl Into<Arc<QuadMesh>>) -> Pipeline {
        let mesh: Arc<QuadMesh> = mesh.into();
        let s = crate::mesh::unit_scale(&mesh.positions);
        let unit =
            (s != 1.0).then(|| (s, Arc::new(mesh.positions.iter().map(|p| *p * s).collect())));
        Pipeline {
            unit,
            mesh,
            exact_gaussian: None,
            topology: None,
            pending_seconds: BTreeMap::new(),
            labelling: None,
            holonomy: None,
        }
    }

    /// The pipeline of a file's prepared mesh, its topology built now: a fault (a
    /// non-manifold vertex, a non-orientable surface) is named as the file at `path`
    /// numbers its vertices and faces, through the repairs and the conversion to quads.
    pub fn for_prepared(prepared: &Prepared, path: &Path) -> Result<Pipeline, PipelineError> {
        let mut pipeline = Pipeline::new(prepared.mesh.clone());
        let t0 = Instant::now();
        let topology = Topology::build(&prepared.mesh).map_err(in_file(prepared, path))?;
        pipeline
            .pending_seconds
            .insert(Stage::Topology, t0.elapsed().as_secs_f64());
        pipeline.topology = Some(Arc::new(topology));
        Ok(pipeline)
    }

    /// [`Pipeline::for_prepared`] with the labelling of `options` built beside the topology's
    /// vertex rings (`Topology::build_beside`): what a run with those options needs first.
    pub fn for_prepared_labelled(
        prepared: &Prepared,
        path: &Path,
        options: Options,
    ) -> Result<Pipeline, PipelineError> {
        let mut pipeline = Pipeline::new(prepared.mesh.clone());
        let mut seconds = BTreeMap::new();
        pipeline.topology_with_labelling(
            options,
            &Silent,
            &mut seconds,
            in_file(prepared, path),
        )?;
        pipeline.pending_seconds = seconds;
        Ok(pipeline)
    }

    /// Attaches the exact Gaussian curvature per vertex (built-in surfaces), which enables
    /// [`Method::Exact`]. Given as an `Arc`, it is shared, not copied.
    pub fn with_exact(mut self, exact_gaussian: impl Into<Arc<Vec<f64>>>) -> Pipeline {
        self.exact_gaussian = Some(exact_gaussian.into());
        self
    }

    /// The mesh computed on.
    pub fn mesh(&self) -> &QuadMesh {
        &self.mesh
    }

    /// The mesh, shared.
    pub fn shared_mesh(&self) -> Arc<QuadMesh> {
        self.mesh.clone()
    }

    /// The exact Gaussian curvature per vertex, when attached.
    pub fn exact_gaussian(&self) -> Option<&[f64]> {
        self.exact_gaussian.as_deref().map(|v| &v[..])
    }

    /// The mesh's topology, built on first use.
    pub fn topology(
        &mut self,
        progress: &dyn Progress,
        seconds: &mut BTreeMap<Stage, f64>,
    ) -> Result<Arc<Topology>, PipelineError> {
        if let Some(t) = &self.topology {
            return Ok(t.clone());
        }
        let t0 = Instant::now();
        progress.report(Stage::Topology, 0.0);
        let topo = Arc::new(Topology::build(&self.mesh)?);
        progress.report(Stage::Topology, 1.0);
        seconds.insert(Stage::Topology, t0.elapsed().as_secs_f64());
        self.topology = Some(topo.clone());
        Ok(topo)
    }

    /// The topology and the labelling of `options` together: the labelling's search (serial)
    /// runs beside the topology's vertex rings and their check, once the twins are known
    /// ([`Topology::build_beside`]). Each stage's seconds are its own, so they overlap. A
    /// topology fault is given as `fault` makes it; a labelling that fails (a seed out of
    /// range) is left to the run, which reports it.
    fn topology_with_labelling(
        &mut self,
        options: Options,
        progress: &dyn Progress,
        seconds: &mut BTreeMap<Stage, f64>,
        fault: impl FnOnce(TopologyError) -> PipelineError,
    ) -> Result<(), PipelineError> {
        let t0 = Instant::now();
        progress.report(Stage::Topology, 0.0);
        let (topo, (labelling, labelling_seconds)) = Topology::build_beside(&self.mesh, |t| {
            let t1 = Instant::now();
            let l = Labelling::build(t, options.seed, options.orientation, options.start_edge);
            (l, t1.elapsed().as_secs_f64())
        })
        .map_err(fault)?;
        progress.report(Stage::Topology, 1.0);
        seconds.insert(Stage::Topology, t0.elapsed().as_secs_f64());
        self.topology = Some(Arc::new(topo));
        if let Ok(labelling) = labelling {
            progress.report(Stage::Labelling, 1.0);
            seconds.insert(Stage::Labelling, labelling_seconds);
            self.labelling = Some((options, Arc::new(labelling)));
        }
        Ok(())
    }

    /// Runs every stage whose inputs changed since the last run.
    pub fn run(
        &mut self,
        options: Options,
        progress: &dyn Progress,
    ) -> Result<Output, PipelineError> {
        let mut seconds = std::mem::take(&mut self.pending_seconds);
        let same_labelling = |o: &Options| {
            o.seed == options.seed
                && o.orientation == options.orientation
                && o.start_edge == options.start_edge
        };
        if self.topology.is_none() && !matches!(&self.labelling, Some((o, _)) if same_labelling(o))
        {
            self.topology_with_labelling(options, progress, &mut seconds, PipelineError::from)?;
        }
        let topo = self.topology(progress, &mut seconds)?;
        if progress.cancelled() {
            return Err(PipelineError::Cancelled);
        }

        let labelling = match &self.labelling {
            Some((o, l)) if same_labelling(o) => l.clone(),
            _ => {
                let t0 = Instant::now();
                progress.report(Stage::Labelling, 0.0);
                let l = Arc::new(Labelling::build(
                    &topo,
                    options.seed,
                    options.orientation,
                    options.start_edge,
                )?);
                progress.report(Stage::Labelling, 1.0);
                seconds.insert(Stage::Labelling, t0.elapsed().as_secs_f64());
                self.labelling = Some((options, l.clone()));
                l
            }
        };
        if progress.cancelled() {
            return Err(PipelineError::Cancelled);
        }

        let unit = self.unit.clone();
        let positions = match &unit {
            Some((_, p)) => &p[..],
            None => &self.mesh.positions[..],
        };
        let timed = |stage: Stage, seconds: &mut BTreeMap<Stage, f64>, t0: Instant| {
            seconds.insert(stage, t0.elapsed().as_secs_f64());
        };
        let curvature = match options.method {
            Method::Paper => {
                let t0 = Instant::now();
                let frames = paper_frames(&topo, positions, &labelling);
                timed(Stage::Frames, &mut seconds, t0);
                let t0 = Instant::now();
                let solves = paper::torsion(
                    &topo,
                    positions,
                    &labelling,
                    &frames,
                    options.solver,
                    progress,
                )?;
                timed(Stage::Torsion, &mut seconds, t0);
                drop(frames);
                let t0 = Instant::now();
                let c = paper::curvature(
                    &topo,
                    positions,
                    &labelling,
                    &solves,
                    options.solver,
                    progress,
                )?;
                timed(Stage::Curvature, &mut seconds, t0);
                c
            }
            Method::Holonomy => {
                let links = match &self.holonomy {
                    Some((solver, links)) if *solver == options.solver => links.clone(),
                    _ => {
                        let t0 = Instant::now();
                        let frames = quad_frames(&topo, positions);
                        timed(Stage::Frames, &mut seconds, t0);
                        let t0 = Instant::now();
                        let links = Arc::new(holonomy::links(
                            &topo,
                            positions,
                            frames,
                            options.solver,
                            progress,
                        )?);
                        timed(Stage::Torsion, &mut seconds, t0);
                        self.holonomy = Some((options.solver, links.clone()));
                        links
                    }
                };
                let t0 = Instant::now();
                let c = holonomy::curvature(&topo, positions, &links, &labelling, progress)?;
                timed(Stage::Curvature, &mut seconds, t0);
                c
            }
            Method::Holonomy2 => {
                let t0 = Instant::now();
                let frames = quad_frames(&topo, positions);
                timed(Stage::Frames, &mut seconds, t0);
                let t0 = Instant::now();
                let c = holonomy2::curvature(&topo, positions, frames, progress)?;
                timed(Stage::Curvature, &mut seconds, t0);
                c
            }
            Method::AngleDefect => {
                let t0 = Instant::now();
                let c = baseline::angle_defect(&topo, positions, progress)?;
                timed(Stage::Curvature, &mut seconds, t0);
                c
            }
            Method::Quadric => {
                let t0 = Instant::now();
                let c = baseline::quadric(&topo, positions, progress)?;
                timed(Stage::Curvature, &mut seconds, t0);
                c
            }
            Method::QuadAngleDefect => {
                let t0 = Instant::now();
                let c = reference::quad_angle_defect(&topo, positions, progress)?;
                timed(Stage::Curvature, &mut seconds, t0);
                c
            }
            Method::Exact => {
                let exact = self.exact_gaussian.as_ref().ok_or(PipelineError::NoExact)?;
                reference::exact(&topo, exact)
            }
        };
        let mut curvature = curvature;
        if let (Some((s, _)), false) = (&unit, options.method == Method::Exact) {
            curvature.to_units(*s);
        }
        Ok(Output {
            options,
            topology: topo,
            labelling,
            curvature: Arc::new(curvature),
            seconds,
        })
    }
}
