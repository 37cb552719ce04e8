//! The headless command line: `generate`, `info`, `compute`, `validate`, `bench`.

use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};
use clap::{Args, Parser, Subcommand};

use crate::colour::{self, Colormap};
use crate::export;
use crate::generate::{BuiltIn, Surface};
use crate::gravity::{Method, Orientation, Solver};
use crate::mesh::prepare::Prepared;
use crate::mesh::{self, PolygonSoup, QuadMesh};
use crate::pipeline::{Options, Output, Pipeline};
use crate::progress::{Progress, Silent, Stage};
use crate::validate;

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
    View {
        /// A mesh file (.obj, .gltf, .glb, .ply, .stl, .off) or a height field (.csv, .tsv,
        /// .png, .xyz).
        #[arg(conflicts_with = "builtin")]
        file: Option<PathBuf>,
        /// Open a built-in surface instead (default: peaks).
        #[arg(long, value_enum)]
        builtin: Option<BuiltIn>,
        /// Resolution of the built-in surface.
        #[arg(long, requires = "builtin")]
        resolution: Option<usize>,
        /// Once the curvature is computed, save the window's 3D view (with its colour bar)
        /// to this PNG and quit.
        #[arg(long, value_name = "OUT.png")]
        screenshot: Option<PathBuf>,
        /// Show this method (instead of the one last used).
        #[arg(long, value_enum)]
        method: Option<Method>,
        /// Start with smooth (vertex-interpolated) colours.
        #[arg(long)]
        smooth: bool,
        /// Start with this colour scale (instead of the one last used).
        #[arg(long, value_enum)]
        scale: Option<ScaleArg>,
        /// The window's inner size in points, e.g. 1000x700 (default 1600x1000).
        #[arg(long, value_name = "WxH", value_parser = parse_window_size)]
        window_size: Option<[f32; 2]>,
    },
    /// Write a built-in surface as an OBJ quad mesh.
    Generate {
        /// Which surface.
        #[arg(value_enum)]
        surface: BuiltIn,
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
    /// Time the pipeline (topology, labelling, torsion, curvature) on a large cube-sphere:
    /// medians of several runs, and peak memory per face.
    Bench {
        /// Cube-sphere resolution k (6k² faces); 408 gives about 1M faces.
        #[arg(long, default_value_t = 408)]
        resolution: usize,
        /// Number of runs.
        #[arg(long, default_value_t = 5)]
        runs: usize,
        /// Methods to time.
        #[arg(long, value_enum, value_delimiter = ',', default_values_t = [Method::Paper, Method::Holonomy])]
        method: Vec<Method>,
        /// Time the 3D view's frames instead (offscreen, this machine's GPU or lavapipe),
        /// at these cube-sphere resolutions.
        #[arg(long, value_delimiter = ',')]
        view: Vec<usize>,
        /// Also time the quad conversion: the cube-sphere split into triangles, paired
        /// back; and with one triangle removed, split through midpoints.
        #[arg(long)]
        convert: bool,
    },
}

/// A mesh file or a built-in surface.
#[derive(Args, Debug)]
pub struct Input {
    /// A mesh (.obj, .gltf, .glb, .ply, .stl, .off; triangles and polygons are converted to
    /// quads), a height matrix (.csv, .tsv), a grayscale PNG heightmap (.png) or an x y z
    /// point grid (.xyz).
    #[arg(required_unless_present = "builtin", conflicts_with = "builtin")]
    pub file: Option<PathBuf>,
    /// Use a built-in surface instead of a file.
    #[arg(long, value_enum)]
    pub builtin: Option<BuiltIn>,
    /// Resolution of the built-in surface.
    #[arg(long, requires = "builtin")]
    pub resolution: Option<usize>,
    /// Grid spacing DX[,DY] of a height matrix or heightmap (default 1 for matrices,
    /// 1/(largest side − 1) for images; DY defaults to DX).
    #[arg(long, value_name = "DX[,DY]", value_parser = parse_spacing)]
    pub spacing: Option<(f64, Option<f64>)>,
    /// Height of the brightest pixel of a PNG heightmap (finite, not zero).
    #[arg(long, default_value_t = 0.25, allow_hyphen_values = true, value_parser = parse_z_scale)]
    pub z_scale: f64,
    /// The most pixels a PNG heightmap may have (checked before decoding).
    #[arg(long, value_name = "N", default_value_t = mesh::grid::MAX_PIXELS)]
    pub max_pixels: usize,
    /// Refuse what would be repaired (degenerate faces, non-manifold vertices), naming it,
    /// instead of repairing it.
    #[arg(long)]
    pub strict: bool,
    /// Weld vertices closer than EPS × the bounding-box diagonal (scans split at UV seams);
    /// OBJ, PLY and OFF vertices otherwise stay as the file indexes them.
    #[arg(long, value_name = "EPS", value_parser = parse_tolerance)]
    pub weld_tolerance: Option<f64>,
}

/// A height scale: finite and not zero.
fn parse_z_scale(s: &str) -> std::result::Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v != 0.0 => Ok(v),
        _ => Err(format!("{s:?} is not a finite number other than 0")),
    }
}

/// An output path whose name ends in `.ext` (any case): each export flag writes its own
/// format, so `--glb out.csv` is refused rather than written as CSV.
fn output_with(ext: &str, s: &str) -> std::result::Result<PathBuf, String> {
    let p = PathBuf::from(s);
    match p.extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case(ext) => Ok(p),
        _ => Err(format!("{s:?}: expected a file name ending in .{ext}")),
    }
}

fn output_csv(s: &str) -> std::result::Result<PathBuf, String> {
    output_with("csv", s)
}
fn output_glb(s: &str) -> std::result::Result<PathBuf, String> {
    output_with("glb", s)
}
fn output_gltf(s: &str) -> std::result::Result<PathBuf, String> {
    output_with("gltf", s)
}
fn output_ply(s: &str) -> std::result::Result<PathBuf, String> {
    output_with("ply", s)
}

/// A local edge of a quad: 0, 1, 2 or 3.
fn parse_start_edge(s: &str) -> std::result::Result<usize, String> {
    match s.trim().parse::<usize>() {
        Ok(v) if v < 4 => Ok(v),
        _ => Err(format!(
            "{s:?} is not a local edge of a quad, expected 0, 1, 2 or 3"
        )),
    }
}

/// A tolerance: finite and not negative.
fn parse_tolerance(s: &str) -> std::result::Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
        _ => Err(format!("{s:?} is not a number ≥ 0")),
    }
}

/// `DX` or `DX,DY`, positive and finite.
fn parse_spacing(s: &str) -> std::result::Result<(f64, Option<f64>), String> {
    let parse = |x: &str| match x.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("{x:?} is not a positive number")),
    };
    match s.split_once(',') {
        Some((a, b)) => Ok((parse(a)?, Some(parse(b)?))),
        None => Ok((parse(s)?, None)),
    }
}

/// Files `compute` writes.
#[derive(Args, Debug, Clone)]
pub struct Exports {
    /// Write one row per face: face,n1,n2,theta1,theta2,residual,R,K.
    #[arg(long, value_name = "OUT.csv", value_parser = output_csv)]
    pub csv: Option<PathBuf>,
    /// Write one row per vertex: vertex,K,R,A_v,Phi_v,fitted (vertex-based methods: K_v,
    /// R = 2K_v, the area and integrated value Φ_v; fitted = 1 where holonomy-2 used the
    /// quadric fit).
    #[arg(long, value_name = "OUT.csv", value_parser = output_csv)]
    pub vertex_csv: Option<PathBuf>,
    /// Write the surface coloured by R as binary glTF.
    #[arg(long, value_name = "OUT.glb", value_parser = output_glb)]
    pub glb: Option<PathBuf>,
    /// Write the surface coloured by R as glTF with a side buffer (OUT.bin).
    #[arg(long, value_name = "OUT.gltf", value_parser = output_gltf)]
    pub gltf: Option<PathBuf>,
    /// Embed the .gltf's buffer as a data URI instead of writing OUT.bin.
    #[arg(long, requires = "gltf")]
    pub embed: bool,
    /// Write the quad mesh with per-face curvature and colour as binary PLY.
    #[arg(long, value_name = "OUT.ply", value_parser = output_ply)]
    pub ply: Option<PathBuf>,
    /// Write the CSV and PLY on the input faces (triangles, polygons), with R and K carried
    /// back from the quads as area-weighted means (glTF stays on the quads).
    #[arg(long)]
    pub input_faces: bool,
    /// Colormap of the exported colours.
    #[arg(long, value_enum, default_value_t = Colormap::CoolWarm)]
    pub colormap: Colormap,
    /// Colour scale of the exported colours: linear; symmetric log (linear within ± the
    /// median |R|, logarithmic beyond; the viewer's default); or histogram-equalised (each
    /// colour on about as many faces, between 32 quantiles of R).
    #[arg(long, value_enum, default_value_t = ScaleArg::Linear)]
    pub scale: ScaleArg,
    /// Colour range MIN,MAX of R (default: the 1st–99th percentile, made symmetric about 0
    /// when at least 5 % of the faces lie each side of it).
    #[arg(long, value_name = "MIN,MAX", allow_hyphen_values = true, value_parser = parse_range)]
    pub range: Option<(f64, f64)>,
}

/// `--scale`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum ScaleArg {
    Linear,
    Symlog,
    /// Histogram-equalised.
    Equalised,
}

/// `MIN,MAX` with MIN < MAX, both finite.
fn parse_range(s: &str) -> std::result::Result<(f64, f64), String> {
    let (a, b) = s
        .split_once(',')
        .ok_or_else(|| format!("{s:?}: expected MIN,MAX"))?;
    let parse = |x: &str| {
        x.trim()
            .parse::<f64>()
            .map_err(|_| format!("{x:?} is not a number"))
    };
    let (lo, hi) = (parse(a)?, parse(b)?);
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return Err(format!("{s:?}: expected finite MIN < MAX"));
    }
    Ok((lo, hi))
}

impl Exports {
    fn paths(&self) -> impl Iterator<Item = &PathBuf> {
        [&self.csv, &self.glb, &self.gltf, &self.ply]
            .into_iter()
            .flatten()
    }
}

#[derive(Args, Debug, Clone, Copy)]
pub struct ComputeOptions {
    /// Curvature method.
    #[arg(long, value_enum, default_value_t = Method::Holonomy2)]
    pub method: Method,
    /// Seed face index.
    #[arg(long, default_value_t = 0)]
    pub seed: usize,
    /// Orientation of the labelling.
    #[arg(long, value_enum, default_value_t = Orientation::Anticlockwise)]
    pub orientation: Orientation,
    /// The seed face's local edge (0–3) on its bottom (−n2) side.
    #[arg(long, default_value_t = 0, value_parser = parse_start_edge)]
    pub start_edge: usize,
    /// Torsion solver.
    #[arg(long, value_enum, default_value_t = Solver::Closed)]
    pub solver: Solver,
}

impl ComputeOptions {
    fn options(&self) -> Options {
        Options {
            method: self.method,
            solver: self.solver,
            seed: self.seed,
            orientation: self.orientation,
            start_edge: self.start_edge,
        }
    }
}

/// What an [`Input`] resolved to.
pub struct Loaded {
    pub name: String,
    pub path: Option<PathBuf>,
    pub soup: PolygonSoup,
    pub surface: Option<Surface>,
    /// `--strict` and `--weld-tolerance`.
    pub repair: mesh::repair::Options,
}

impl Input {
    pub fn grid_options(&self) -> mesh::grid::GridOptions {
        mesh::grid::GridOptions {
            dx: self.spacing.map(|s| s.0),
            dy: self.spacing.and_then(|s| s.1),
            z_scale: self.z_scale,
            max_pixels: self.max_pixels,
        }
    }

    pub fn repair_options(&self) -> mesh::repair::Options {
        mesh::repair::Options {
            strict: self.strict,
            weld_tolerance: self.weld_tolerance,
        }
    }

    pub fn load(&self) -> Result<Loaded> {
        if let Some(kind) = self.builtin {
            let surface = kind.generate(builtin_resolution(kind, self.resolution)?);
            return Ok(Loaded {
                name: surface.name.clone(),
                path: None,
                soup: surface.mesh.to_soup(),
                surface: Some(surface),
                repair: self.repair_options(),
            });
        }
        let path = self.file.clone().context("no input file")?;
        if let Some(r) = self.resolution {
            return Err(Usage(format!(
                "--resolution {r} is for built-in surfaces (--builtin), not for a file"
            ))
            .into());
        }
        let soup = mesh::read_with(&path, &self.grid_options())?;
        Ok(Loaded {
            name: path.display().to_string(),
            path: Some(path),
            soup,
            surface: None,
            repair: self.repair_options(),
        })
    }
}

impl Loaded {
    /// What preparing would repair — its first step, run alone on a copy, without the
    /// conversion behind it — and the counts of the repaired surface.
    pub fn repaired(&self) -> (mesh::repair::Repairs, mesh::stats::SoupStats) {
        let mut soup = self.soup.clone();
        let repairs = mesh::repair::repair(&mut soup, &self.repair);
        (repairs, mesh::stats::stats(&soup))
    }

    /// The file's path, or the built-in's name, for messages.
    fn path_or_name(&self) -> PathBuf {
        self.path
            .clone()
            .unwrap_or_else(|| PathBuf::from(&self.name))
    }

    /// The quad mesh the method runs on (converted when the input is not all quads).
    pub fn prepare(&self) -> Result<Prepared> {
        Ok(mesh::prepare::prepare_with(
            self.soup.clone(),
            &self.path_or_name(),
            &self.repair,
        )?)
    }
}

/// Bad usage found after parsing (exit 2, like clap's own).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct Usage(String);

/// The built-in surface at `resolution`, refused (bad usage) when it would have more than
/// [`crate::generate::MAX_BUILTIN_FACES`] faces.
fn builtin_resolution(kind: BuiltIn, resolution: Option<usize>) -> Result<usize> {
    let n = resolution.unwrap_or(kind.default_resolution());
    if kind.checked_faces(n).is_none() {
        return Err(Usage(format!(
            "--resolution {n}: the {kind:?} surface would have more than {} faces (the limit \
             for built-in surfaces)",
            crate::generate::MAX_BUILTIN_FACES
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

fn dispatch(cli: Cli) -> Result<()> {
    match cli.command {
        None => view(None, ViewOptions::default()),
        Some(Command::View {
            file,
            builtin,
            resolution,
            screenshot,
            method,
            smooth,
            scale,
            window_size,
        }) => {
            let source = match (file, builtin) {
                (Some(f), _) => Some(ViewSource::File(f)),
                (None, Some(kind)) => Some(ViewSource::Builtin(
                    kind,
                    builtin_resolution(kind, resolution)?,
                )),
                (None, None) => None,
            };
            let options = ViewOptions {
                screenshot,
                method,
                smooth,
                scale,
                window_size,
            };
            view(source, options)
        }
        Some(Command::Generate {
            surface,
            resolution,
            output,
        }) => {
            let s = surface.generate(builtin_resolution(surface, resolution)?);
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
        Some(Command::Info { input, json }) => info(&input, json),
        Some(Command::Compute {
            input,
            options,
            exports,
            json,
        }) => compute(&input, options.options(), &exports, json),
        Some(Command::Validate {
            json,
            families: true,
            mesh_seed,
            max_faces,
        }) => validate_families(mesh_seed, max_faces, json),
        Some(Command::Validate { json, .. }) => validate_all(json),
        Some(Command::Paper {
            out,
            max_faces,
            readme,
            json,
        }) => paper(&out, max_faces, readme.as_deref(), json),
        Some(Command::Bench {
            resolution,
            runs,
            method,
            view,
            convert,
        }) => {
            for &k in view.iter().chain([&resolution]) {
                builtin_resolution(BuiltIn::Sphere, Some(k))?;
            }
            if view.is_empty() {
                bench(resolution, runs, &method, convert)
            } else {
                bench_view(&view, runs)
            }
        }
    }
}

/// What the viewer opens.
pub enum ViewSource {
    File(PathBuf),
    Builtin(BuiltIn, usize),
}

/// How `view` starts the viewer.
#[derive(Default)]
pub struct ViewOptions {
    pub screenshot: Option<PathBuf>,
    pub method: Option<Method>,
    pub smooth: bool,
    pub scale: Option<ScaleArg>,
    pub window_size: Option<[f32; 2]>,
}

/// `WxH` in points, each between 200 and 16384.
fn parse_window_size(s: &str) -> std::result::Result<[f32; 2], String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("{s:?}: expected WIDTHxHEIGHT, e.g. 1000x700"))?;
    let side = |x: &str| match x.trim().parse::<u32>() {
        Ok(v) if (200..=16384).contains(&v) => Ok(v as f32),
        _ => Err(format!(
            "{s:?}: each side must be a whole number of points from 200 to 16384"
        )),
    };
    Ok([side(w)?, side(h)?])
}

#[cfg(feature = "gui")]
fn view(source: Option<ViewSource>, options: ViewOptions) -> Result<()> {
    use crate::app::{worker::Source, Launch, ScaleChoice};
    let source = source.map(|s| match s {
        ViewSource::File(f) => Source::File(f),
        ViewSource::Builtin(k, r) => Source::Builtin(k, r),
    });
    let launch = Launch {
        screenshot: options.screenshot,
        method: options.method,
        smooth: options.smooth,
        scale: options.scale.map(|s| match s {
            ScaleArg::Linear => ScaleChoice::Linear,
            ScaleArg::Symlog => ScaleChoice::SymLog,
            ScaleArg::Equalised => ScaleChoice::Equalised,
        }),
        window_size: options.window_size,
    };
    crate::app::run(source, launch)
}

#[cfg(not(feature = "gui"))]
fn view(source: Option<ViewSource>, _options: ViewOptions) -> Result<()> {
    let file = match source {
        Some(ViewSource::File(f)) => Some(f),
        _ => None,
    };
    match file {
        Some(f) => println!(
            "This build has no viewer (built without the `gui` feature). It will open {} and show its \
             curvature; meanwhile try `zweibein compute {}`.",
            f.display(),
            f.display()
        ),
        None => println!(
            "This build has no viewer (built without the `gui` feature). It will open on the built-in peaks \
             surface coloured by curvature; meanwhile try `zweibein compute --builtin peaks` \
             or `zweibein --help`."
        ),
    }
    Ok(())
}

fn info(input: &Input, json: bool) -> Result<()> {
    let loaded = input.load()?;
    let s = mesh::stats::stats(&loaded.soup);
    let (repairs, repaired) = loaded.repaired();
    if json {
        let mut v = serde_json::to_value(&s)?;
        v["file"] = serde_json::Value::String(loaded.name.clone());
        v["closed"] = serde_json::Value::Bool(s.closed());
        v["notes"] = serde_json::to_value(&loaded.soup.notes)?;
        v["repairs"] = serde_json::to_value(&repairs)?;
        v["repaired"] = serde_json::json!({
            "vertices": repaired.vertices - repaired.isolated_vertices,
            "faces": repaired.faces,
            "boundary_loops": repaired.boundary_loops,
            "components": repaired.components,
            "euler_characteristic": repaired.euler_characteristic,
            "non_manifold_edges": repaired.non_manifold_edges,
        });
        println!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(());
    }
    let arity_name = |a: usize| match a {
        3 => "triangles".to_string(),
        4 => "quads".to_string(),
        n => format!("{n}-gons"),
    };
    println!("file: {}", loaded.name);
    println!("vertices: {}", s.vertices);
    if s.isolated_vertices > 0 {
        println!(
            "  of which isolated (used by no face): {}",
            s.isolated_vertices
        );
    }
    let by_arity: Vec<String> = s
        .faces_by_arity
        .iter()
        .map(|&(a, n)| format!("{n} {}", arity_name(a)))
        .collect();
    println!("faces: {} ({})", s.faces, by_arity.join(", "));
    println!("edges: {}", s.edges);
    if s.closed() {
        println!("boundary: none (closed)");
    } else {
        println!(
            "boundary: {} edges in {} loops",
            s.boundary_edges, s.boundary_loops
        );
    }
    if s.non_manifold_edges > 0 {
        println!("non-manifold edges: {}", s.non_manifold_edges);
    }
    if s.inconsistent_edges > 0 {
        println!("edges with inconsistent winding: {}", s.inconsistent_edges);
    }
    println!("components: {}", s.components);
    println!("Euler characteristic: {}", s.euler_characteristic);
    let regular = if s.faces_by_arity == [(3, s.faces)] {
        Some(6)
    } else if s.faces_by_arity == [(4, s.faces)] {
        Some(4)
    } else {
        None
    };
    let fmt_hist = |h: &[(usize, usize)], skip: Option<usize>| -> String {
        let parts: Vec<String> = h
            .iter()
            .filter(|(v, _)| Some(*v) != skip)
            .map(|(v, n)| format!("{n} of valence {v}"))
            .collect();
        if parts.is_empty() {
            "none".into()
        } else {
            parts.join(", ")
        }
    };
    match regular {
        Some(r) => println!(
            "irregular interior vertices (valence ≠ {r}): {}",
            fmt_hist(&s.interior_valence, Some(r))
        ),
        None => println!(
            "interior vertex valences: {}",
            fmt_hist(&s.interior_valence, None)
        ),
    }
    if !s.closed() {
        let skip = regular.map(|r| r / 2);
        println!(
            "irregular boundary vertices (valence ≠ {}): {}",
            skip.map_or("-".into(), |s| s.to_string()),
            fmt_hist(&s.boundary_valence, skip)
        );
    }
    if let Some((lo, hi)) = s.bounding_box {
        println!(
            "bounding box: [{:.6}, {:.6}, {:.6}] – [{:.6}, {:.6}, {:.6}]",
            lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]
        );
    }
    for note in &loaded.soup.notes {
        println!("note: {note}");
    }
    for note in repairs.notes() {
        println!("note: {note}");
    }
    if !repairs.is_empty() {
        println!(
            "repaired: {} faces, {} boundary loops, {} components, Euler characteristic {}",
            repaired.faces,
            repaired.boundary_loops,
            repaired.components,
            repaired.euler_characteristic
        );
    }
    Ok(())
}

/// A progress bar on stderr for big meshes, when stderr is a terminal.
struct Bar(indicatif::ProgressBar);

impl Bar {
    fn for_faces(faces: usize) -> Option<Bar> {
        if faces <= 100_000 || !std::io::stderr().is_terminal() {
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

fn compute(input: &Input, options: Options, exports: &Exports, json: bool) -> Result<()> {
    let t0 = Instant::now();
    let loaded = input.load()?;
    let load = t0.elapsed().as_secs_f64();
    let t0 = Instant::now();
    let prepared = loaded.prepare()?;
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
    let mut pipeline = Pipeline::for_prepared(&prepared, &loaded.path_or_name())?;
    if let Some(s) = &loaded.surface {
        pipeline = pipeline.with_exact(s.exact_gaussian.clone());
    }
    let bar = Bar::for_faces(pipeline.mesh().faces.len());
    let progress: &dyn Progress = match &bar {
        Some(b) => b,
        None => &Silent,
    };
    let t0 = Instant::now();
    let out = pipeline
        .run(options, progress)
        .with_context(|| loaded.name.clone())?;
    let total = t0.elapsed().as_secs_f64();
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
    let report = Report::new(&loaded, &prepared, &out, [load, prepare, total]);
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
fn export_of<'a>(
    loaded: &Loaded,
    prepared: &'a Prepared,
    out: &'a Output,
    mesh: &'a QuadMesh,
    exports: &Exports,
) -> export::Export<'a> {
    let (lo, hi) = match exports.range {
        Some(r) => r,
        None => colour::range(
            &out.curvature.faces.r,
            colour::RangeMode::Percentile {
                low: 1.0,
                high: 99.0,
            },
            true,
        ),
    };
    let mode = match exports.scale {
        ScaleArg::Linear => colour::ScaleMode::Linear,
        ScaleArg::Symlog => colour::ScaleMode::symlog_for(&out.curvature.faces.r),
        ScaleArg::Equalised => colour::ScaleMode::equalised_for(&out.curvature.faces.r),
    };
    let scale = colour::ColourScale::new(exports.colormap, lo, hi).with_mode(mode);
    // Topology may have re-wound faces, never re-ordered them: face f is face f.
    let input_faces = exports.input_faces.then(|| export::InputFaces {
        soup: &prepared.soup,
        r: prepared.to_input_faces(&out.curvature.faces.r),
        k: prepared.to_input_faces(&out.curvature.faces.k),
    });
    export::Export {
        embed_buffer: exports.embed,
        topology: &out.topology,
        positions: &mesh.positions,
        labelling: &out.labelling,
        curvature: &out.curvature,
        scale,
        metadata: export::Metadata::new(
            &loaded.name,
            export::z_up_source(loaded.path.as_deref()),
            &out.options,
            &out.topology,
            &out.curvature,
            &scale,
        ),
        input_faces,
    }
}

/// The summary `compute` prints; its JSON keys are part of the command line's interface.
#[derive(serde::Serialize)]
struct Report {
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
    /// Where the method is not consistent on this mesh ([`crate::gravity::reliability`]).
    reliability: ReliabilityReport,
    /// What was repaired on the way in (all counts 0 with `--strict`).
    repairs: mesh::repair::Repairs,
}

#[derive(serde::Serialize)]
struct ReliabilityReport {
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
    fn new(loaded: &Loaded, prepared: &Prepared, out: &Output, times: [f64; 3]) -> Report {
        let vertices = prepared.mesh.positions.len();
        let s = out.curvature.summary();
        let mut seconds: BTreeMap<&'static str, f64> =
            out.seconds.iter().map(|(k, v)| (k.name(), *v)).collect();
        let [load, prepare, total] = times;
        seconds.insert("load", load);
        seconds.insert("prepare", prepare);
        seconds.insert("total", total);
        let rms_error_vs_exact = loaded.surface.as_ref().map(|surface| {
            let exact = crate::gravity::reference::exact(&out.topology, &surface.exact_gaussian);
            validate::compare(&surface.name, &out.curvature, &exact).rms_k_error
        });
        Report {
            file: loaded.name.clone(),
            vertices,
            faces: out.topology.num_faces(),
            input_faces: loaded.soup.num_faces(),
            conversion: prepared.quadified.as_ref().map(|q| q.conversion.clone()),
            euler_characteristic: out.topology.euler_characteristic(),
            boundary_loops: out.topology.num_boundary_loops,
            components: out.topology.num_components,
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
                let r = crate::gravity::reliability::reliability(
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

fn paper(
    out: &std::path::Path,
    max_faces: Option<usize>,
    readme: Option<&std::path::Path>,
    json: bool,
) -> Result<()> {
    use crate::reproduce;
    let limits = reproduce::Limits {
        max_faces: max_faces.unwrap_or(usize::MAX),
    };
    let total = reproduce::plan(limits).len();
    let bar = std::io::stderr().is_terminal().then(|| {
        let b = indicatif::ProgressBar::new(total as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template("{msg:>24} [{bar:40}] {pos}/{len} meshes")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b
    });
    let progress = |done: usize, _total: usize, what: &str| {
        if let Some(b) = &bar {
            b.set_position(done as u64);
            b.set_message(what.to_string());
        }
    };
    let cancel = std::sync::atomic::AtomicBool::new(false);
    let results = reproduce::run(limits, &progress, &cancel)?;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let t = Instant::now();
    let written = reproduce::write(&results, out).map_err(|e| anyhow::anyhow!(e))?;
    let plots = t.elapsed().as_secs_f64();
    if let Some(readme) = readme {
        reproduce::update_readme(readme, &results_section(&results, out, readme))
            .map_err(|e| anyhow::anyhow!(e))?;
    }
    if json {
        println!("{}", serde_json::to_string_pretty(&results)?);
        return Ok(());
    }
    println!("{}", reproduce::markdown(&results));
    println!("{}", reproduce::peaks_note(&results));
    for s in &results.slopes {
        println!(
            "order {:>6}: {:<12} {:.2}",
            s.experiment,
            s.method.name(),
            s.order
        );
    }
    println!(
        "{} runs on {} meshes in {:.1} s, plots in {:.1} s ({} threads)",
        results.runs.len(),
        total,
        results.seconds,
        plots,
        rayon::current_num_threads()
    );
    for p in &written {
        println!("wrote {}", p.display());
    }
    Ok(())
}

/// The README's Results section: the plots (linked relative to the README) and the tables.
fn results_section(
    results: &crate::reproduce::Results,
    out: &std::path::Path,
    readme: &std::path::Path,
) -> String {
    let base = readme.parent().unwrap_or(std::path::Path::new("."));
    let rel = out.strip_prefix(base).unwrap_or(out);
    let link = |name: &str| rel.join(name).display().to_string();
    let mut s = String::new();
    s += &format!(
        "Regenerated by `zweibein paper --out {} --readme {}` ({:.0} s of computing on {} threads).\n\n",
        rel.display(),
        readme.file_name().map_or("README.md".into(), |n| n.to_string_lossy().into_owned()),
        results.seconds,
        rayon::current_num_threads()
    );
    for (file, alt) in [
        ("sphere-convergence.png", "sphere convergence"),
        (
            "irregular-sphere-convergence.png",
            "irregular sphere convergence",
        ),
        ("torus-convergence.png", "torus convergence"),
        ("peaks-N40000.png", "peaks at N = 40 000"),
        ("peaks-N250000.png", "peaks at N = 250 000"),
    ] {
        s += &format!("![{alt}]({})\n\n", link(file));
    }
    s += &crate::reproduce::peaks_note(results);
    s += "\n";
    s += &crate::reproduce::markdown(results);
    s
}

/// The surfaces and resolutions of the accuracy table.
pub fn validation_cases() -> Vec<(Surface, Surface, f64)> {
    use crate::generate::{cube_sphere, peaks, torus};
    vec![
        (cube_sphere(32), cube_sphere(64), 2.0),
        (torus(2.0, 1.0, 96, 48), torus(2.0, 1.0, 192, 96), 2.0),
        // The paper's N = 40 000 and 250 000 samples; spacing ratio 499/199.
        (peaks(200), peaks(500), 499.0 / 199.0),
    ]
}

fn validate_families(seed: u64, max_faces: usize, json: bool) -> Result<()> {
    let methods = validate::COMPARED;
    let mut results = Vec::new();
    for family in validate::families(seed, max_faces) {
        results.push(validate::run_family(&family, &methods)?);
    }
    if json {
        let v: Vec<_> = results
            .iter()
            .map(|r| {
                serde_json::json!({
                    "family": r.name,
                    "irregular": r.irregular,
                    "rows": r.rows,
                    "orders": methods.iter().zip(&r.orders)
                        .map(|(m, o)| (m.name(), *o))
                        .collect::<std::collections::BTreeMap<_, _>>(),
                })
            })
            .collect();
        println!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(());
    }
    println!("Relative RMS of K_f − K̄_f over the defined faces (RMS error / RMS exact K); bold: best in the row. Order: least-squares slope of log(error) against log(h), h ∝ 1/√faces.\n");
    print!("{}", validate::markdown(&results, &methods));
    Ok(())
}

fn validate_all(json: bool) -> Result<()> {
    let methods = [Method::Paper, Method::Holonomy, Method::QuadAngleDefect];
    let mut rows = Vec::new();
    for (coarse, fine, ratio) in validation_cases() {
        for method in methods {
            let a = validate::accuracy(&coarse, method, Options::default())?;
            let b = validate::accuracy(&fine, method, Options::default())?;
            let order = validate::order(a.rms_k_error, b.rms_k_error, ratio);
            rows.push((a, b, order));
        }
    }
    if json {
        let v: Vec<_> = rows
            .iter()
            .map(|(a, b, o)| serde_json::json!({"coarse": a, "fine": b, "order": o}))
            .collect();
        println!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(());
    }
    println!("Accuracy against exact Gaussian curvature (K̄_f = mean of the exact K at a face's corners).");
    println!("RMS and max of K_f − K̄_f over the faces where the method is defined; order = log of the RMS ratio / log of the spacing ratio.\n");
    println!(
        "| surface | faces | method | defined | mean R | RMS(K−K̄) | max abs error | Σ Φ_v / 2π | order |"
    );
    println!("|---|---:|---|---:|---:|---:|---:|---:|---:|");
    for (a, b, order) in &rows {
        for (i, x) in [a, b].into_iter().enumerate() {
            let total = x
                .total_over_2pi
                .map_or("–".to_string(), |t| format!("{t:.9}"));
            let ord = if i == 1 {
                format!("{order:.2}")
            } else {
                String::new()
            };
            println!(
                "| {} | {} | {} | {} | {:.6} | {:.3e} | {:.3e} | {} | {} |",
                x.surface,
                x.faces,
                x.method.name(),
                x.defined_faces,
                x.mean_r,
                x.rms_k_error,
                x.max_k_error,
                total,
                ord
            );
        }
    }
    Ok(())
}

/// Peak resident memory of this process (VmHWM), in bytes; 0 where unknown.
fn peak_rss() -> u64 {
    read_status_kb("VmHWM:") * 1024
}

fn current_rss() -> u64 {
    read_status_kb("VmRSS:") * 1024
}

fn read_status_kb(key: &str) -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with(key))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|n| n.parse().ok())
        })
        .unwrap_or(0)
}

/// Resets the peak-RSS counter (Linux), so the next peak is the pipeline's own.
fn reset_peak_rss() -> bool {
    std::fs::write("/proc/self/clear_refs", "5").is_ok()
}

fn median(xs: &mut [f64]) -> f64 {
    xs.sort_by(|a, b| a.total_cmp(b));
    let n = xs.len();
    if n == 0 {
        f64::NAN
    } else if n % 2 == 1 {
        xs[n / 2]
    } else {
        0.5 * (xs[n / 2 - 1] + xs[n / 2])
    }
}

#[cfg(feature = "gui")]
fn bench_view(resolutions: &[usize], runs: usize) -> Result<()> {
    for &k in resolutions {
        let frames = 20 * runs.max(1);
        let mut b = crate::app::bench::frame_times(k, frames, [1280, 800])?;
        let n = b.frame_ms.len();
        println!(
            "cube-sphere k={k}: {} faces, {} frames at 1280×800 on {}: median {:.1} ms/frame (min {:.1}, max {:.1}); GPU buffers {:.0} bytes/face",
            b.faces,
            n,
            b.adapter,
            median(&mut b.frame_ms),
            b.frame_ms[0],
            b.frame_ms[n - 1],
            b.gpu_bytes_per_face
        );
    }
    Ok(())
}

#[cfg(not(feature = "gui"))]
fn bench_view(_: &[usize], _: usize) -> Result<()> {
    anyhow::bail!("this build has no viewer (built without the `gui` feature)")
}

fn bench(resolution: usize, runs: usize, methods: &[Method], convert: bool) -> Result<()> {
    let runs = runs.max(1);
    let t0 = Instant::now();
    let surface = crate::generate::cube_sphere(resolution);
    let faces = surface.mesh.faces.len();
    println!(
        "{}: {} faces, {} vertices (generated in {:.2} s); {} threads; {} runs each",
        surface.name,
        faces,
        surface.mesh.positions.len(),
        t0.elapsed().as_secs_f64(),
        rayon::current_num_threads(),
        runs
    );
    for &method in methods {
        let mut per_stage: BTreeMap<Stage, Vec<f64>> = BTreeMap::new();
        let mut totals = Vec::new();
        let mut peak_extra = 0u64;
        let mut peak_total = 0u64;
        for _ in 0..runs {
            let before = current_rss();
            let resettable = reset_peak_rss();
            let mut pipeline = Pipeline::new(surface.mesh.clone());
            let t = Instant::now();
            let out = pipeline.run(
                Options {
                    method,
                    ..Options::default()
                },
                &Silent,
            )?;
            totals.push(t.elapsed().as_secs_f64());
            for (stage, s) in &out.seconds {
                per_stage.entry(*stage).or_default().push(*s);
            }
            if resettable {
                let peak = peak_rss();
                peak_total = peak_total.max(peak);
                peak_extra = peak_extra.max(peak.saturating_sub(before));
            }
            drop(out);
        }
        let stages: Vec<String> = per_stage
            .iter_mut()
            .map(|(stage, v)| format!("{} {:.3}", stage.name(), median(v)))
            .collect();
        println!(
            "{:>12}: median {:.3} s  ({})",
            method.name(),
            median(&mut totals),
            stages.join(", ")
        );
        if peak_total > 0 {
            println!(
                "{:>12}  peak RSS {:.0} MB = {:.0} bytes/face (mesh included); the pipeline's own {:.0} bytes/face",
                "",
                peak_total as f64 / 1e6,
                peak_total as f64 / faces as f64,
                peak_extra as f64 / faces as f64
            );
        }
    }
    if convert {
        bench_convert(&surface.mesh, runs)?;
    }
    Ok(())
}

/// Times the quad conversion on the cube-sphere with every quad split along a diagonal
/// chosen by a hash (pairing recovers every quad), and with one triangle removed (an odd
/// count: its partner stays unpaired, and the strips from it are split); then the whole
/// preparation, strict on that mesh and repairing it with defects added.
fn bench_convert(mesh: &QuadMesh, runs: usize) -> Result<()> {
    let mut soup = PolygonSoup::new();
    soup.positions = mesh.positions.clone();
    for (f, q) in mesh.faces.iter().enumerate() {
        if (f as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 63 == 0 {
            soup.push_face(&[q[0], q[1], q[2]]);
            soup.push_face(&[q[0], q[2], q[3]]);
        } else {
            soup.push_face(&[q[1], q[2], q[3]]);
            soup.push_face(&[q[1], q[3], q[0]]);
        }
    }
    let mut holed = PolygonSoup::new();
    holed.positions = soup.positions.clone();
    for f in 1..soup.num_faces() {
        holed.push_face(soup.face(f));
    }
    for (name, soup) in [("pairing", &soup), ("pairing + split", &holed)] {
        let mut times = Vec::new();
        let mut summary = String::new();
        for _ in 0..runs {
            let t = Instant::now();
            let q = crate::mesh::quadify::quadify(soup);
            times.push(t.elapsed().as_secs_f64());
            summary = q.conversion.summary();
        }
        println!(
            "{name:>15}: median {:.3} s for {} triangles ({summary})",
            median(&mut times),
            soup.num_faces()
        );
    }
    // The whole way in (repairs, checks, conversion) on the holed soup with 20 of each
    // defect added (holes, fins on edges, bow-ties, needle pairs, duplicate faces).
    let (defective, _) = crate::mesh::repair::inject::add_defects(
        &holed,
        20,
        &crate::mesh::repair::inject::Defect::ALL,
    );
    let options = |strict| crate::mesh::repair::Options {
        strict,
        weld_tolerance: None,
    };
    for (name, soup, strict) in [
        ("prepare, strict", &holed, true),
        ("prepare, repairing", &holed, false),
        ("prepare, repairing defects", &defective, false),
    ] {
        let mut times = Vec::new();
        let mut repair_times = Vec::new();
        let mut repairs = String::new();
        for _ in 0..runs {
            let t = Instant::now();
            let prepared = crate::mesh::prepare::prepare_with(
                soup.clone(),
                std::path::Path::new("bench"),
                &options(strict),
            )?;
            times.push(t.elapsed().as_secs_f64());
            repairs = prepared.repairs.notes().join("; ");
            // The repair step alone, on a copy.
            let mut copy = soup.clone();
            let t = Instant::now();
            crate::mesh::repair::repair(&mut copy, &options(strict));
            repair_times.push(t.elapsed().as_secs_f64());
        }
        println!(
            "{name:>26}: median {:.3} s for {} faces (clone included; the repair step alone \
             {:.3} s){}",
            median(&mut times),
            soup.num_faces(),
            median(&mut repair_times),
            if repairs.is_empty() {
                String::new()
            } else {
                format!(" — {repairs}")
            }
        );
    }
    Ok(())
}
