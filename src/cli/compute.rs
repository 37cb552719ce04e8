//! `zweibein compute`: the pipeline on one input, its report (text or JSON) and exports.

use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};

use zweibein::colour;
use zweibein::export;
use zweibein::gravity::{Method, Orientation, Solver};
use zweibein::mesh::prepare::Prepared;
use zweibein::mesh::{self, QuadMesh};
use zweibein::pipeline::{Options, Output, Pipeline};
use zweibein::progress::{Progress, Silent, Stage};
use zweibein::validate;

use super::args::{Exports, Input};
use super::input::Loaded;

/// A progress bar on stderr for big meshes, when stderr is a terminal.
pub(crate) struct Bar(pub(crate) indicatif::ProgressBar);

impl Bar {
    fn for_faces(faces: usize) -> Option<Bar> {
        Bar::when(faces > 100_000)
    }

    /// For reading a file of `bytes` (above 32 MiB: about half a million faces).
    pub(crate) fn for_bytes(bytes: u64) -> Option<Bar> {
        Bar::when(bytes > 32 << 20)
    }

    /// A bar when the work is `big` and stderr is a terminal.
    fn when(big: bool) -> Option<Bar> {
        if !big || !std::io::stderr().is_terminal() {
            return None;
        }
        let bar = indicatif::ProgressBar::new(1000);
        bar.set_style(
            indicatif::ProgressStyle::with_template("{msg:>10} [{bar:40}] {percent:>3}%")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        Some(Bar(bar))
    }
}

impl Progress for Bar {
    fn report(&self, stage: Stage, fraction: f64) {
        self.0.set_message(stage.name());
        self.0
            .set_position((fraction.clamp(0.0, 1.0) * 1000.0) as u64);
    }
}

pub(crate) fn compute(
    input: &Input,
    options: Options,
    exports: &Exports,
    json: bool,
) -> Result<()> {
    let t0 = Instant::now();
    let mut loaded = input.load()?;
    let load = t0.elapsed().as_secs_f64();
    let input_faces = loaded.soup.num_faces();
    let t0 = Instant::now();
    let bar = Bar::for_faces(input_faces);
    let prepared = loaded.prepare(bar.as_ref().map_or(&Silent, |b| b))?;
    if let Some(b) = &bar {
        b.0.finish_and_clear();
    }
    let prepare = t0.elapsed().as_secs_f64();
    let inputs = export::input_files(loaded.path.as_deref());
    for out in exports.paths().chain(&exports.vertex_csv) {
        export::refuse_input(out, &inputs)?;
        if out
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("gltf"))
            && !exports.embed
        {
            export::refuse_input(&out.with_extension("bin"), &inputs)?;
        }
    }
    // The topology (with the labelling beside it) is built here, so that a fault is named
    // as the file numbers its elements; `total` counts it.
    let t0 = Instant::now();
    let mut pipeline = Pipeline::for_prepared_labelled(&prepared, &loaded.path_or_name(), options)?;
    let topology = t0.elapsed().as_secs_f64();
    // The exact K at the generated vertices, carried through the repairs (a formula's
    // lattice may have non-manifold places, which are split).
    let exact = loaded
        .surface
        .as_ref()
        .map(|s| std::sync::Arc::new(prepared.to_mesh_vertices(&s.exact_gaussian)));
    if let Some(k) = &exact {
        pipeline = pipeline.with_exact(k.clone());
    }
    let bar = Bar::for_faces(pipeline.mesh().faces.len());
    let progress: &dyn Progress = bar.as_ref().map_or(&Silent, |b| b);
    let t0 = Instant::now();
    let out = pipeline
        .run(options, progress)
        .with_context(|| loaded.name.clone())?;
    let total = topology + t0.elapsed().as_secs_f64();
    if let Some(b) = &bar {
        b.0.finish_and_clear();
    }
    let written: Vec<&PathBuf> = exports.paths().collect();
    if !written.is_empty() {
        let e = export_of(&loaded, &prepared, &out, pipeline.mesh(), exports);
        for path in &written {
            e.write(path, &inputs)?;
        }
    }
    if let Some(path) = &exports.vertex_csv {
        let text = export::vertex_csv(&out.curvature).with_context(|| {
            format!(
                "--vertex-csv {}: the {} method has no per-vertex values (use holonomy, \
                 holonomy-2, angle-defect, quadric or quad-angle-defect)",
                path.display(),
                out.curvature.method.name()
            )
        })?;
        mesh::write_atomic(path, text.as_bytes())
            .with_context(|| format!("writing {}", path.display()))?;
    }
    let report = Report::new(
        &loaded,
        &prepared,
        &out,
        exact.as_deref().map(|k| &k[..]),
        [load, prepare, total],
        input_faces,
    );
    if json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        report.print();
        for note in prepared.notes.iter().chain(&out.topology.notes) {
            println!("note: {note}");
        }
        for path in written.iter().copied().chain(&exports.vertex_csv) {
            println!("wrote {}", path.display());
        }
    }
    Ok(())
}

/// The export of a run, coloured by R with the requested colormap and range.
pub(crate) fn export_of<'a>(
    loaded: &Loaded,
    prepared: &'a Prepared,
    out: &'a Output,
    mesh: &'a QuadMesh,
    exports: &Exports,
) -> export::Export<'a> {
    let defaults = colour::Colouring::default();
    let colouring = colour::Colouring {
        colormap: exports.colormap.into(),
        range: exports
            .range
            .map_or(defaults.range, |(min, max)| colour::RangeMode::Manual {
                min,
                max,
            }),
        scale: exports.scale.into(),
        ..defaults
    };
    let scale = colouring.scale(colour::Quantity::R, &out.curvature.faces.r);
    // Topology may have re-wound faces, never re-ordered them: face f is face f.
    let input_faces = exports.input_faces.then(|| export::InputFaces {
        soup: &prepared.soup,
        r: prepared.to_input_faces(&out.curvature.faces.r),
        k: prepared.to_input_faces(&out.curvature.faces.k),
    });
    let run = export::Computed {
        options: &out.options,
        topology: &out.topology,
        positions: &mesh.positions,
        labelling: &out.labelling,
        curvature: &out.curvature,
    };
    export::Export {
        embed_buffer: exports.embed,
        input_faces,
        ..export::Export::new(run, &loaded.name, loaded.path.as_deref(), scale)
    }
}

/// The summary `compute` prints; its JSON keys are part of the command line's interface.
#[derive(serde::Serialize)]
pub(crate) struct Report {
    file: String,
    vertices: usize,
    /// The quads computed on.
    faces: usize,
    /// The faces the file holds.
    input_faces: usize,
    /// How the input faces became quads; null when they were quads already.
    conversion: Option<mesh::quadify::Conversion>,
    /// χ, boundary loops and components of the surface computed on (after the repairs).
    euler_characteristic: i64,
    boundary_loops: usize,
    components: usize,
    method: Method,
    solver: Solver,
    seed: usize,
    orientation: Orientation,
    start_edge: usize,
    defined_faces: usize,
    undefined_faces: BTreeMap<&'static str, usize>,
    #[serde(rename = "mean_R")]
    mean_r: f64,
    #[serde(rename = "min_R")]
    min_r: f64,
    #[serde(rename = "max_R")]
    max_r: f64,
    holonomy_total_over_2pi: Option<f64>,
    labelling_clashes: usize,
    max_residual: f64,
    seconds: BTreeMap<&'static str, f64>,
    /// RMS of K − exact K over defined faces, for built-in surfaces.
    rms_error_vs_exact: Option<f64>,
    /// Where the method is not consistent on this mesh ([`zweibein::gravity::reliability`]).
    reliability: ReliabilityReport,
    /// What was repaired on the way in (all counts 0 with `--strict`).
    repairs: mesh::repair::Repairs,
}

#[derive(serde::Serialize)]
pub(crate) struct ReliabilityReport {
    /// Faces whose value is not to be trusted (lattice methods at irregular vertices and on
    /// skewed cells).
    unreliable_faces: usize,
    irregular_vertices: usize,
    skewed_cells: usize,
    /// holonomy-2: vertices that took the quadric fit.
    fitted_vertices: usize,
    /// The status bar's line, if any.
    message: Option<String>,
}

impl Report {
    /// `[load, prepare, total]`: seconds reading the file, preparing it (repairs and the
    /// conversion to quads) and running the pipeline (topology onward).
    /// `exact`: the exact K at the quad mesh's vertices, for generated surfaces;
    /// `input_faces`: how many faces the file has.
    fn new(
        loaded: &Loaded,
        prepared: &Prepared,
        out: &Output,
        exact: Option<&[f64]>,
        times: [f64; 3],
        input_faces: usize,
    ) -> Report {
        let vertices = prepared.mesh.positions.len();
        let s = out.curvature.summary();
        let mut seconds: BTreeMap<&'static str, f64> =
            out.seconds.iter().map(|(k, v)| (k.name(), *v)).collect();
        let [load, prepare, total] = times;
        seconds.insert("load", load);
        seconds.insert("prepare", prepare);
        seconds.insert("total", total);
        let rms_error_vs_exact = loaded.surface.as_ref().zip(exact).map(|(surface, k)| {
            let exact = zweibein::gravity::reference::exact(&out.topology, k);
            validate::compare(&surface.name, &out.curvature, &exact).rms_k_error
        });
        Report {
            file: loaded.name.clone(),
            vertices,
            faces: out.topology.num_faces(),
            input_faces,
            conversion: prepared.quadified.as_ref().map(|q| q.conversion.clone()),
            euler_characteristic: out.topology.euler_characteristic(),
            boundary_loops: out.topology.num_boundary_loops,
            components: out.topology.num_components(),
            method: out.options.method,
            solver: out.options.solver,
            seed: out.options.seed,
            orientation: out.options.orientation,
            start_edge: out.options.start_edge,
            defined_faces: s.defined_faces,
            undefined_faces: s.undefined_faces,
            mean_r: s.mean_r,
            min_r: s.min_r,
            max_r: s.max_r,
            holonomy_total_over_2pi: s.total_over_2pi,
            labelling_clashes: out.labelling.clashes.len(),
            max_residual: s.max_residual,
            seconds,
            rms_error_vs_exact,
            repairs: prepared.repairs.clone(),
            reliability: {
                let r = zweibein::gravity::reliability::reliability(
                    &out.topology,
                    &prepared.mesh.positions,
                    &out.curvature,
                );
                ReliabilityReport {
                    unreliable_faces: r.unreliable_faces(),
                    irregular_vertices: r.irregular_vertices,
                    skewed_cells: r.skewed_cells,
                    fitted_vertices: r.fitted_vertices,
                    message: r.message(),
                }
            },
        }
    }

    fn print(&self) {
        println!("file: {}", self.file);
        println!(
            "vertices: {}   faces: {}   χ: {}",
            self.vertices, self.faces, self.euler_characteristic
        );
        if let Some(c) = &self.conversion {
            println!("conversion: {}", c.summary());
        }
        println!(
            "method: {}   solver: {:?}   seed: {}   orientation: {:?}   start edge: {}",
            self.method.name(),
            self.solver,
            self.seed,
            self.orientation,
            self.start_edge
        );
        let undefined: Vec<String> = self
            .undefined_faces
            .iter()
            .map(|(k, v)| format!("{k} {v}"))
            .collect();
        println!(
            "defined faces: {}   undefined: {}",
            self.defined_faces,
            undefined.join(", ")
        );
        println!(
            "R: mean {:.6}   min {:.6}   max {:.6}",
            self.mean_r, self.min_r, self.max_r
        );
        match self.holonomy_total_over_2pi {
            Some(t) => println!("Σ Φ_v / 2π: {t:.12}   (χ = {})", self.euler_characteristic),
            None => println!("Σ Φ_v / 2π: – (the paper method has no vertex holonomy)"),
        }
        if let Some(e) = self.rms_error_vs_exact {
            println!("RMS(K − exact K): {e:.6}");
        }
        println!(
            "labelling clashes: {}   max torsion residual: {:.3e}",
            self.labelling_clashes, self.max_residual
        );
        if let Some(m) = &self.reliability.message {
            println!("reliability: {m}");
        }
        let secs: Vec<String> = self
            .seconds
            .iter()
            .map(|(k, v)| format!("{k} {:.3}", v))
            .collect();
        println!("seconds: {}", secs.join(", "));
    }
}
