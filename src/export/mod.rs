//! Exports of a computed surface: coloured glTF 2.0 / GLB, binary PLY and CSV.
//!
//! Every export is written atomically ([`crate::mesh::write_atomic`]: an exclusively
//! created temporary file beside the target, then renamed; only a regular file is
//! replaced) and refuses to overwrite any file the mesh was read from, a glTF's side
//! buffers included ([`input_files`]).

pub mod gltf;
pub mod ply;

use std::path::{Path, PathBuf};

use glam::DVec3;
use thiserror::Error;

use crate::colour::ColourScale;
use crate::gravity::labelling::Labelling;
use crate::gravity::{Curvature, Method, Orientation, Solver};
use crate::topology::Topology;

#[derive(Debug, Error)]
/// Why an export could not be written.
pub enum ExportError {
    #[error("{}: refusing to overwrite the input file", path.display())]
    /// The output is the input file.
    SameAsInput {
        /// The file.
        path: PathBuf,
    },
    #[error("{}: unknown export format {ext:?}, expected .glb, .gltf, .ply or .csv", path.display())]
    /// The output's extension names no format we write.
    UnknownExtension {
        /// The file.
        path: PathBuf,
        /// The extension found.
        ext: String,
    },
    #[error("{}: cannot write: {cause}", path.display())]
    /// The file could not be written.
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        cause: std::io::Error,
    },
}

/// What an export describes about how its values were made (glTF `extras`).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Metadata {
    /// The program and its version that wrote the file.
    pub program: String,
    /// The input's file name (never its folder), or the built-in surface's name.
    pub source: String,
    /// The curvature method.
    pub method: Method,
    /// The torsion solver.
    pub solver: Solver,
    /// The seed face.
    pub seed: usize,
    /// The labelling's orientation.
    pub orientation: Orientation,
    /// The seed's start edge.
    pub start_edge: usize,
    /// The colormap's name.
    pub colormap: String,
    /// What the colours show, and the range the colormap spans.
    pub colour_quantity: &'static str,
    /// The values at the colormap's two ends.
    pub colour_range: [f64; 2],
    /// "linear", or "symmetric log, threshold …".
    pub colour_scale: String,
    /// χ of the surface computed on.
    pub euler_characteristic: i64,
    /// Σ Φ_v / 2π over interior vertices (vertex-based methods).
    pub total_holonomy_over_2pi: Option<f64>,
    /// The quads computed on, and the triangles a glTF file holds (two per quad).
    pub quads: usize,
    /// The triangles a glTF file holds (two per quad).
    pub triangles: usize,
    /// The source's up axis: "Z" for built-in surfaces and height fields (z = f(x, y)),
    /// "as input" for meshes read from files.
    pub source_up: &'static str,
}

impl Metadata {
    /// The description of `curvature` computed with `options` (its method is taken from
    /// `curvature`) on `topology`, coloured by `scale`.
    ///
    /// `source` is the input's path or the built-in surface's name; `z_up` whether it is
    /// Z-up (see [`z_up_source`]).
    pub fn new(
        source: &str,
        z_up: bool,
        options: &crate::pipeline::Options,
        topology: &Topology,
        curvature: &Curvature,
        scale: &ColourScale,
    ) -> Metadata {
        let name = Path::new(source)
            .file_name()
            .map_or_else(|| source.to_string(), |n| n.to_string_lossy().into_owned());
        Metadata {
            program: format!("zweibein {}", env!("CARGO_PKG_VERSION")),
            source: name,
            method: curvature.method,
            solver: options.solver,
            seed: options.seed,
            orientation: options.orientation,
            start_edge: options.start_edge,
            colormap: scale.colormap.name().to_string(),
            colour_quantity: "R = 2K (1/length²)",
            colour_range: [scale.min, scale.max],
            colour_scale: scale.mode.describe(),
            euler_characteristic: topology.euler_characteristic(),
            total_holonomy_over_2pi: curvature.summary().total_over_2pi,
            quads: topology.num_faces(),
            triangles: 2 * topology.num_faces(),
            source_up: if z_up { "Z" } else { "as input" },
        }
    }

    /// Whether positions are turned from Z-up to glTF's Y-up on export.
    pub fn z_up(&self) -> bool {
        self.source_up == "Z"
    }
}

/// Whether a source is Z-up: built-in surfaces (`None`) and height fields (matrices,
/// heightmaps, point grids: z = f(x, y)). Meshes from files keep their own axes.
pub fn z_up_source(path: Option<&Path>) -> bool {
    match path {
        None => true,
        Some(p) => {
            let ext = p
                .extension()
                .and_then(|e| e.to_str())
                .map(|e| e.to_ascii_lowercase())
                .unwrap_or_default();
            matches!(ext.as_str(), "csv" | "tsv" | "png" | "xyz")
        }
    }
}

/// A computed surface, ready to export.
pub struct Export<'a> {
    /// Embed the buffer of a `.gltf` as a data URI instead of writing a side `.bin`.
    pub embed_buffer: bool,
    /// The connectivity computed on.
    pub topology: &'a Topology,
    /// The vertex positions.
    pub positions: &'a [DVec3],
    /// The labelling of the run.
    pub labelling: &'a Labelling,
    /// The curvature of the run.
    pub curvature: &'a Curvature,
    /// How R becomes colours.
    pub scale: ColourScale,
    /// What the file records about how the values were made.
    pub metadata: Metadata,
    /// Write CSV and PLY on these input faces instead of the quads (glTF stays on quads).
    pub input_faces: Option<InputFaces<'a>>,
}

/// What a run computed, as an export needs it.
#[derive(Clone, Copy)]
pub struct Computed<'a> {
    /// The options the run used.
    pub options: &'a crate::pipeline::Options,
    /// The connectivity computed on.
    pub topology: &'a Topology,
    /// The vertex positions.
    pub positions: &'a [DVec3],
    /// The labelling of the run.
    pub labelling: &'a Labelling,
    /// The curvature of the run.
    pub curvature: &'a Curvature,
}

impl<'a> Export<'a> {
    /// The export of `run` on the surface called `name`, read from `input` (`None` for a
    /// built-in surface), coloured by `scale`; its metadata from the run. On the quads, the
    /// buffer of a `.gltf` beside it: set `input_faces` and `embed_buffer` to change that.
    pub fn new(run: Computed<'a>, name: &str, input: Option<&Path>, scale: ColourScale) -> Self {
        Export {
            embed_buffer: false,
            topology: run.topology,
            positions: run.positions,
            labelling: run.labelling,
            curvature: run.curvature,
            scale,
            metadata: Metadata::new(
                name,
                z_up_source(input),
                run.options,
                run.topology,
                run.curvature,
                &scale,
            ),
            input_faces: None,
        }
    }
}

/// The faces a surface was read with, and R and K carried back to them.
pub struct InputFaces<'a> {
    /// The input polygons.
    pub soup: &'a crate::mesh::PolygonSoup,
    /// R per input face (area-weighted mean of its quads).
    pub r: Vec<f64>,
    /// K per input face.
    pub k: Vec<f64>,
}

impl Export<'_> {
    /// The sRGB colour of each face, by the colour scale.
    pub fn face_colours(&self) -> Vec<[u8; 3]> {
        self.curvature
            .faces
            .r
            .iter()
            .map(|&r| self.scale.colour(r))
            .collect()
    }

    /// Writes the export chosen by `path`'s extension (.glb, .gltf with a side .bin,
    /// .ply, .csv), never over `input`.
    pub fn write(&self, path: &Path, inputs: &[PathBuf]) -> Result<(), ExportError> {
        refuse_input(path, inputs)?;
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase())
            .unwrap_or_default();
        let io = |cause| ExportError::Io {
            path: path.to_path_buf(),
            cause,
        };
        match ext.as_str() {
            "glb" => crate::mesh::write_atomic(path, &gltf::glb(self)).map_err(io),
            "gltf" if self.embed_buffer => {
                crate::mesh::write_atomic(path, gltf::gltf_embedded(self).as_bytes()).map_err(io)
            }
            "gltf" => {
                let bin = path.with_extension("bin");
                refuse_input(&bin, inputs)?;
                let name = bin
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_else(|| "buffer.bin".into());
                let (json, buffer) = gltf::gltf_with_side_buffer(self, &name);
                crate::mesh::write_atomic(&bin, &buffer).map_err(|cause| ExportError::Io {
                    path: bin.clone(),
                    cause,
                })?;
                crate::mesh::write_atomic(path, json.as_bytes()).map_err(io)
            }
            "ply" => {
                let bytes = match &self.input_faces {
                    Some(i) => ply::ply_input_faces(self, i.soup, &i.r, &i.k),
                    None => ply::ply(self),
                };
                crate::mesh::write_atomic(path, &bytes).map_err(io)
            }
            "csv" => {
                let text = match &self.input_faces {
                    Some(i) => csv_input_faces(i.soup, &i.r, &i.k),
                    None => csv(self.labelling, self.curvature),
                };
                crate::mesh::write_atomic(path, text.as_bytes()).map_err(io)
            }
            _ => Err(ExportError::UnknownExtension {
                path: path.to_path_buf(),
                ext,
            }),
        }
    }
}

/// Refuses an output path that is the input file (or a link to it).
pub fn refuse_input(output: &Path, inputs: &[PathBuf]) -> Result<(), ExportError> {
    let Ok(out) = output.canonicalize() else {
        // Nothing there yet (and no link): it cannot be an input.
        return Ok(());
    };
    if inputs
        .iter()
        .filter_map(|i| i.canonicalize().ok())
        .any(|i| i == out)
    {
        return Err(ExportError::SameAsInput {
            path: output.to_path_buf(),
        });
    }
    Ok(())
}

/// Every file a surface was read from: the file itself and, for a `.gltf`, the side files
/// it names (an export must overwrite none of them).
pub fn input_files(path: Option<&Path>) -> Vec<PathBuf> {
    match path {
        None => Vec::new(),
        Some(p) => std::iter::once(p.to_path_buf())
            .chain(crate::mesh::gltf::side_files(p))
            .collect(),
    }
}

/// One row per input face: `input_face,corners,R,K`, the values carried back from the quads
/// (area-weighted means; NaN where no covering quad has a value).
pub fn csv_input_faces(soup: &crate::mesh::PolygonSoup, r: &[f64], k: &[f64]) -> String {
    use std::fmt::Write as _;
    let mut s = String::with_capacity(soup.num_faces() * 48);
    s.push_str("input_face,corners,R,K\n");
    for f in 0..soup.num_faces() {
        let _ = writeln!(s, "{f},{},{},{}", soup.face(f).len(), r[f], k[f]);
    }
    s
}

/// One row per vertex: `vertex,K,R,A_v,Phi_v,fitted` (NaN at the boundary; `fitted` is 1
/// where holonomy-2 took the quadric fit's value). `None` for a method without per-vertex
/// values (paper, exact). Values are written with Rust's shortest round-trip formatting.
pub fn vertex_csv(curvature: &Curvature) -> Option<String> {
    use std::fmt::Write as _;
    let v = curvature.vertices.as_ref()?;
    let mut s = String::with_capacity(v.k.len() * 64);
    s.push_str("vertex,K,R,A_v,Phi_v,fitted\n");
    for i in 0..v.k.len() {
        let fitted = v.fitted.get(i).copied().unwrap_or(false) as u8;
        let _ = writeln!(
            s,
            "{i},{},{},{},{},{fitted}",
            v.k[i],
            2.0 * v.k[i],
            v.area[i],
            v.phi[i]
        );
    }
    Some(s)
}

/// One row per face: `face,n1,n2,theta1,theta2,residual,R,K` (NaN written as `NaN`).
pub fn csv(labelling: &Labelling, curvature: &Curvature) -> String {
    use std::fmt::Write as _;
    let c = &curvature.faces;
    let mut s = String::with_capacity(c.r.len() * 80);
    s.push_str("face,n1,n2,theta1,theta2,residual,R,K\n");
    for f in 0..c.r.len() {
        let l = labelling.cells[f];
        let _ = writeln!(
            s,
            "{f},{},{},{},{},{},{},{}",
            l.n1, l.n2, c.theta1[f], c.theta2[f], c.residual[f], c.r[f], c.k[f]
        );
    }
    s
}
