//! The command line: `view`, `generate`, `info`, `compute`, `validate`, `paper`, `bench`
//! — one file per subcommand, the arguments in [`args`], loading in [`input`]. The library
//! knows nothing of it: the argument enums here map onto the library's.

mod args;
mod bench;
mod choices;
mod compute;
mod cpu;
mod info;
mod input;
#[cfg(target_os = "linux")]
mod paper;
mod validate;
mod view;

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};

use zweibein::generate::BuiltIn;
use zweibein::gravity::Method;
use zweibein::mesh;

use args::{ComputeOptions, Exports, Input};
use choices::{GenerateArg, MethodArg};

#[derive(Parser, Debug)]
#[command(
    name = "zweibein",
    version,
    about = "Curvature of any surface with the discrete-gravity method (Chamseddine, Malaeb, Najem)",
    long_about = "Curvature of any surface with the discrete-gravity method of Chamseddine, \
                  Malaeb and Najem: spin connections from a torsion condition on a quad mesh \
                  labelled (n1, n2) from a seed face.\n\nWith no command, opens the viewer on a \
                  built-in surface."
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Open the viewer, on FILE or on a built-in surface.
    View(#[command(flatten)] view::ViewArgs),
    /// Write a built-in surface, or one from a formula, as an OBJ quad mesh.
    Generate {
        /// Which surface.
        #[arg(value_enum)]
        surface: GenerateArg,
        /// The formula of `generate formula`.
        #[command(flatten)]
        formula: args::FormulaArgs,
        /// Resolution (sphere: k with 6k² faces; torus and cylinder: 2n × n grid; height
        /// fields: M × M samples). Default depends on the surface.
        #[arg(short, long)]
        resolution: Option<usize>,
        /// Output file (.obj).
        #[arg(short, long)]
        output: PathBuf,
    },
    /// Describe a mesh file: counts, faces by arity, boundary, components, χ, valences.
    Info {
        #[command(flatten)]
        input: Input,
        /// Print a JSON object instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Compute curvature and print a summary (text or JSON); optionally export it (CSV,
    /// vertex CSV, GLB, glTF, PLY).
    Compute {
        #[command(flatten)]
        input: Input,
        #[command(flatten)]
        options: ComputeOptions,
        #[command(flatten)]
        exports: Exports,
        /// Print a JSON object instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Accuracy of every method against exact curvature on the built-in surfaces at two
    /// resolutions, with convergence orders.
    Validate {
        /// Print JSON instead of the table.
        #[arg(long)]
        json: bool,
        /// The accuracy table of issue 12 instead: regular and irregular families (random
        /// Delaunay points split into quads, jittered grids), relative RMS of every method
        /// with fitted orders.
        #[arg(long)]
        families: bool,
        /// Random seed of the irregular families (with --families).
        #[arg(long, default_value_t = 1, requires = "families")]
        mesh_seed: u64,
        /// Skip meshes with more faces than this (with --families).
        #[arg(long, default_value_t = 500_000, requires = "families")]
        max_faces: usize,
    },
    /// Reproduce the paper's experiments: sphere convergence, peaks at N = 40 000 and
    /// 250 000, the torus against resolution, Gauss–Bonnet totals; writes CSV, a Markdown
    /// table and PNG plots.
    Paper {
        /// Where to write results.csv, results.md and the plots.
        #[arg(long, default_value = "zweibein-paper")]
        out: PathBuf,
        /// Skip meshes with more faces than this (the full set goes to about 400 000).
        #[arg(long)]
        max_faces: Option<usize>,
        /// Also replace the section between `<!-- paper:begin -->` and
        /// `<!-- paper:end -->` in this Markdown file (the README's Results).
        #[arg(long, value_name = "README.md")]
        readme: Option<PathBuf>,
        /// Print the results as JSON instead of the table.
        #[arg(long)]
        json: bool,
    },
    /// Time the pipeline on a large cube-sphere — read from an OBJ and prepared, then
    /// topology, labelling, frames, torsion, curvature: medians of several runs, and peak
    /// memory per face.
    Bench {
        /// Cube-sphere resolution k (6k² faces); 408 gives about 1M faces.
        #[arg(long, default_value_t = 408)]
        resolution: usize,
        /// Number of runs.
        #[arg(long, default_value_t = 5)]
        runs: usize,
        /// Methods to time.
        #[arg(long, value_enum, value_delimiter = ',', default_values_t = [MethodArg::Paper, MethodArg::Holonomy])]
        method: Vec<MethodArg>,
        /// Time the 3D view's frames instead (offscreen, this machine's GPU or lavapipe),
        /// at these cube-sphere resolutions.
        #[arg(long, value_delimiter = ',')]
        view: Vec<usize>,
        /// Also time the quad conversion: the cube-sphere split into triangles, paired
        /// back; and with one triangle removed, split through midpoints.
        #[arg(long)]
        convert: bool,
        /// A peer's median seconds on the same mesh, `NAME=SECONDS`, to print each method's
        /// ratio to (`.ci/compare-libigl.py` measures libigl's angle defect + Voronoi mass
        /// matrix and passes it here).
        #[arg(long, value_name = "NAME=SECONDS", value_parser = parse_peer)]
        peer: Vec<(String, f64)>,
        /// A peer's median seconds reading the same OBJ file, `NAME=SECONDS`, to print the
        /// load's ratio to.
        #[arg(long, value_name = "NAME=SECONDS", value_parser = parse_peer)]
        peer_load: Vec<(String, f64)>,
        /// Time the generation of the implicit surface EXPR = 0 on a cubic lattice instead
        /// (values, vertices with their Newton projections and exact K, quads), e.g. a
        /// gyroid: "sin(8*x)*cos(8*y) + sin(8*y)*cos(8*z) + sin(8*z)*cos(8*x)".
        #[arg(long, value_name = "EXPR")]
        implicit: Option<String>,
        /// The implicit surface's box X0,X1,Y0,Y1,Z0,Z1; default ±1.5 each way.
        #[arg(long = "box", value_name = "X0,X1,Y0,Y1,Z0,Z1", allow_hyphen_values = true, value_parser = args::parse_box)]
        bbox: Option<[f64; 6]>,
        /// The implicit surface's lattice cells per side of the box.
        #[arg(long, default_value_t = 256)]
        cells: usize,
    },
}

/// `NAME=SECONDS` with SECONDS finite and positive.
fn parse_peer(s: &str) -> std::result::Result<(String, f64), String> {
    let (name, seconds) = s
        .rsplit_once('=')
        .ok_or_else(|| format!("{s:?}: expected NAME=SECONDS"))?;
    let t: f64 = seconds
        .trim()
        .parse()
        .map_err(|_| format!("{seconds:?}: expected a number of seconds"))?;
    if !(t > 0.0 && t.is_finite()) || name.trim().is_empty() {
        return Err(format!(
            "{s:?}: expected a name and a positive, finite number of seconds"
        ));
    }
    Ok((name.trim().to_string(), t))
}

/// Bad usage found after parsing (exit 2, like clap's own).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct Usage(String);

/// The built-in surface at `resolution`, refused (bad usage) when it would have more than
/// [`zweibein::generate::MAX_BUILTIN_FACES`] faces.
pub(crate) fn builtin_resolution(kind: BuiltIn, resolution: Option<usize>) -> Result<usize> {
    let n = resolution.unwrap_or(kind.default_resolution());
    if kind.checked_faces(n).is_none() {
        return Err(Usage(format!(
            "--resolution {n}: the {kind:?} surface would have more than {} faces (the limit \
             for built-in surfaces)",
            zweibein::generate::MAX_BUILTIN_FACES
        ))
        .into());
    }
    Ok(n)
}

/// Runs the command line; returns the process exit code (0 success, 1 bad input, 2 bad
/// usage — from clap, or found after parsing).
pub fn run(cli: Cli) -> std::process::ExitCode {
    match dispatch(cli) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            let usage = e.downcast_ref::<Usage>().is_some();
            std::process::ExitCode::from(if usage { 2 } else { 1 })
        }
    }
}

pub(crate) fn dispatch(cli: Cli) -> Result<()> {
    match cli.command {
        None => view::view(None),
        Some(Command::View(args)) => view::view(Some(args)),
        Some(Command::Generate {
            surface,
            formula,
            resolution,
            output,
        }) => {
            let s = match surface {
                GenerateArg::Builtin(surface) => {
                    if formula.given() {
                        return Err(Usage(
                            "--height, --parametric, --implicit, --domain, --box and --periodic are for `generate formula`".into(),
                        )
                        .into());
                    }
                    let surface = BuiltIn::from(surface);
                    surface.generate(builtin_resolution(surface, resolution)?)
                }
                GenerateArg::Formula => {
                    formula.surface(resolution).map_err(Usage)?.ok_or_else(|| {
                        Usage(
                            "generate formula needs --height EXPR, --parametric \"X; Y; Z\" \
                             or --implicit EXPR"
                                .into(),
                        )
                    })?
                }
            };
            mesh::obj::write(&s.mesh.to_soup(), &output)
                .with_context(|| format!("{}: cannot write", output.display()))?;
            println!(
                "wrote {} ({} vertices, {} quads) to {}",
                s.name,
                s.mesh.positions.len(),
                s.mesh.faces.len(),
                output.display()
            );
            Ok(())
        }
        Some(Command::Info { input, json }) => info::info(&input, json),
        Some(Command::Compute {
            input,
            options,
            exports,
            json,
        }) => compute::compute(&input, options.options(), &exports, json),
        Some(Command::Validate {
            json,
            families: true,
            mesh_seed,
            max_faces,
        }) => validate::validate_families(mesh_seed, max_faces, json),
        Some(Command::Validate { json, .. }) => validate::validate_all(json),
        Some(Command::Paper {
            out,
            max_faces,
            readme,
            json,
        }) => paper::paper(&out, max_faces, readme.as_deref(), json),
        Some(Command::Bench {
            resolution,
            runs,
            method,
            view,
            convert,
            peer,
            peer_load,
            implicit,
            bbox,
            cells,
        }) => {
            if let Some(text) = implicit {
                let bbox = bbox.unwrap_or(zweibein::generate::formula::DEFAULT_BOX);
                return bench::bench_implicit(&text, bbox, cells, runs);
            }
            for &k in view.iter().chain([&resolution]) {
                builtin_resolution(BuiltIn::Sphere, Some(k))?;
            }
            if view.is_empty() {
                let methods: Vec<Method> = method.into_iter().map(Into::into).collect();
                let peers = bench::Peers {
                    pipeline: peer,
                    load: peer_load,
                };
                bench::bench(resolution, runs, &methods, convert, &peers)
            } else {
                bench::bench_view(&view, runs)
            }
        }
    }
}
