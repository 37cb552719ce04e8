//! The arguments shared by subcommands and their value parsers (bad values are bad usage,
//! exit 2, before any work).

use std::path::PathBuf;

use clap::Args;

use zweibein::mesh;
use zweibein::pipeline::Options;

use super::choices::{ColormapArg, MethodArg, OrientationArg, ScaleArg, SolverArg, SurfaceArg};

/// A mesh file or a built-in surface.
#[derive(Args, Debug)]
pub struct Input {
    /// A mesh (.obj, .gltf, .glb, .ply, .stl, .off; triangles and polygons are converted to
    /// quads), a height matrix (.csv, .tsv), a grayscale PNG heightmap (.png) or an x y z
    /// point grid (.xyz).
    #[arg(required_unless_present_any = ["builtin", "height", "parametric", "implicit"], conflicts_with_all = ["builtin", "height", "parametric", "implicit"])]
    pub file: Option<PathBuf>,
    /// Use a built-in surface instead of a file.
    #[arg(long, value_enum, conflicts_with_all = ["height", "parametric", "implicit"])]
    pub builtin: Option<SurfaceArg>,
    /// A surface from a formula instead of a file (with its exact curvature).
    #[command(flatten)]
    pub formula: FormulaArgs,
    /// Resolution of the built-in surface, or samples per side of a formula's domain.
    #[arg(long)]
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

/// A surface from a formula: `--height` or `--parametric` on `--domain`, or `--implicit` in
/// `--box`.
///
/// Formulas use + - * / ^ (`^` groups to the left: write 2^(3^2)), parentheses, the numbers
/// pi and e, and sin cos tan asin acos atan sinh cosh tanh exp ln (log) sqrt abs; products
/// need their `*` (2*x, not 2x). The curvature is exact, from the formula's derivatives.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct FormulaArgs {
    /// The height field z = EXPR in x and y, e.g. "exp(-x^2-y^2)".
    #[arg(long, value_name = "EXPR", conflicts_with_all = ["parametric", "implicit"])]
    pub height: Option<String>,
    /// The parametric patch r(u, v) = (X, Y, Z), e.g. "cos(u)*sin(v); sin(u)*sin(v); cos(v)".
    #[arg(long, value_name = "X; Y; Z", conflicts_with = "implicit")]
    pub parametric: Option<String>,
    /// The implicit surface EXPR = 0 in x, y, z, e.g. "x^2 + y^2 + z^2 - 1", built on a cubic
    /// lattice of --resolution cells per side of --box (one quad per lattice edge crossing it).
    #[arg(long, value_name = "EXPR")]
    pub implicit: Option<String>,
    /// The box X0,X1,Y0,Y1,Z0,Z1 of an implicit surface; default ±1.5 each way.
    #[arg(long = "box", value_name = "X0,X1,Y0,Y1,Z0,Z1", allow_hyphen_values = true, value_parser = parse_box)]
    pub bbox: Option<[f64; 6]>,
    /// The domain X0,X1,Y0,Y1 (height) or U0,U1,V0,V1 (parametric); default -1,1,-1,1.
    #[arg(long, value_name = "A0,A1,B0,B1", allow_hyphen_values = true, value_parser = parse_domain)]
    pub domain: Option<[f64; 4]>,
    /// Which parameters of a parametric patch wrap around (the patch closes up).
    #[arg(long, value_enum)]
    pub periodic: Option<PeriodicArg>,
}

/// `--periodic`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum PeriodicArg {
    /// u wraps.
    U,
    /// v wraps.
    V,
    /// Both wrap (torus-like).
    Uv,
}

/// Exactly `N` finite numbers separated by commas; otherwise "expected {`expected`}".
fn finite_numbers<const N: usize>(
    s: &str,
    expected: &str,
) -> std::result::Result<[f64; N], String> {
    let numbers: Option<Vec<f64>> = s
        .split(',')
        .map(|p| p.trim().parse().ok().filter(|x: &f64| x.is_finite()))
        .collect();
    numbers
        .and_then(|v| <[f64; N]>::try_from(v).ok())
        .ok_or_else(|| format!("{s:?}: expected {expected}"))
}

/// `A0,A1,B0,B1`, four finite numbers.
pub(crate) fn parse_domain(s: &str) -> std::result::Result<[f64; 4], String> {
    finite_numbers(s, "four finite numbers A0,A1,B0,B1")
}

/// `X0,X1,Y0,Y1,Z0,Z1`, six finite numbers.
pub(crate) fn parse_box(s: &str) -> std::result::Result<[f64; 6], String> {
    finite_numbers(s, "six finite numbers X0,X1,Y0,Y1,Z0,Z1")
}

/// The default resolution of a formula's domain (samples per side).
pub const FORMULA_RESOLUTION: usize = 64;

impl FormulaArgs {
    /// True when any of these flags is given (a formula, or what goes with one).
    pub fn given(&self) -> bool {
        self.height.is_some()
            || self.parametric.is_some()
            || self.implicit.is_some()
            || self.domain.is_some()
            || self.bbox.is_some()
            || self.periodic.is_some()
    }

    /// The surface these flags ask for, or `None` when they ask for none.
    pub fn surface(
        &self,
        resolution: Option<usize>,
    ) -> std::result::Result<Option<zweibein::generate::Surface>, String> {
        use zweibein::generate::formula::{Periodic, Spec, DEFAULT_BOX, DEFAULT_DOMAIN};
        if self.height.is_none() && self.parametric.is_none() && self.implicit.is_none() {
            return match self.given() {
                true => Err(
                    "--domain, --box and --periodic are for a formula (--height, \
                             --parametric, --implicit)"
                        .into(),
                ),
                false => Ok(None),
            };
        }
        // Which flag goes with which kind (checked here: clap's `requires` does not hold
        // across this flattened group).
        if self.bbox.is_some() && self.implicit.is_none() {
            return Err("--box is for an implicit surface (--implicit)".into());
        }
        if self.periodic.is_some() && self.parametric.is_none() {
            return Err("--periodic is for a parametric patch (--parametric)".into());
        }
        if self.domain.is_some() && self.implicit.is_some() {
            return Err(
                "--domain is for --height and --parametric; an implicit surface takes --box".into(),
            );
        }
        let domain = self.domain.unwrap_or(DEFAULT_DOMAIN);
        let n = resolution.unwrap_or(FORMULA_RESOLUTION);
        let (flag, spec) = match (&self.implicit, &self.height, &self.parametric) {
            (Some(text), _, _) => (
                "--implicit",
                Spec::Implicit {
                    phi: text.clone(),
                    bbox: self.bbox.unwrap_or(DEFAULT_BOX),
                },
            ),
            (None, Some(h), _) => (
                "--height",
                Spec::Height {
                    f: h.clone(),
                    domain,
                },
            ),
            (None, None, Some(p)) => {
                let parts: Vec<&str> = p.split(';').map(str::trim).collect();
                let [x, y, z] = parts[..] else {
                    return Err(format!(
                        "--parametric {p:?}: expected three formulas X; Y; Z separated by ';', found {}",
                        parts.len()
                    ));
                };
                let periodic = Periodic {
                    u: matches!(self.periodic, Some(PeriodicArg::U | PeriodicArg::Uv)),
                    v: matches!(self.periodic, Some(PeriodicArg::V | PeriodicArg::Uv)),
                };
                (
                    "--parametric",
                    Spec::Parametric {
                        r: [x, y, z].map(String::from),
                        domain,
                        periodic,
                    },
                )
            }
            (None, None, None) => return Ok(None),
        };
        let surface = spec.generate(n);
        surface.map(Some).map_err(|e| format!("{flag} {e}"))
    }
}

/// A height scale: finite and not zero.
pub(crate) fn parse_z_scale(s: &str) -> std::result::Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v != 0.0 => Ok(v),
        _ => Err(format!("{s:?} is not a finite number other than 0")),
    }
}

/// An output path whose name ends in `.ext` (any case): each export flag writes its own
/// format, so `--glb out.csv` is refused rather than written as CSV.
pub(crate) fn output_with(ext: &str, s: &str) -> std::result::Result<PathBuf, String> {
    let p = PathBuf::from(s);
    match p.extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case(ext) => Ok(p),
        _ => Err(format!("{s:?}: expected a file name ending in .{ext}")),
    }
}

pub(crate) fn output_csv(s: &str) -> std::result::Result<PathBuf, String> {
    output_with("csv", s)
}
pub(crate) fn output_glb(s: &str) -> std::result::Result<PathBuf, String> {
    output_with("glb", s)
}
pub(crate) fn output_gltf(s: &str) -> std::result::Result<PathBuf, String> {
    output_with("gltf", s)
}
pub(crate) fn output_ply(s: &str) -> std::result::Result<PathBuf, String> {
    output_with("ply", s)
}

/// A local edge of a quad: 0, 1, 2 or 3.
pub(crate) fn parse_start_edge(s: &str) -> std::result::Result<usize, String> {
    match s.trim().parse::<usize>() {
        Ok(v) if v < 4 => Ok(v),
        _ => Err(format!(
            "{s:?} is not a local edge of a quad, expected 0, 1, 2 or 3"
        )),
    }
}

/// A tolerance: finite and not negative.
pub(crate) fn parse_tolerance(s: &str) -> std::result::Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
        _ => Err(format!("{s:?} is not a number ≥ 0")),
    }
}

/// `DX` or `DX,DY`, positive and finite.
pub(crate) fn parse_spacing(s: &str) -> std::result::Result<(f64, Option<f64>), String> {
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
    #[arg(long, value_enum, default_value_t = ColormapArg::CoolWarm)]
    pub colormap: ColormapArg,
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

/// `MIN,MAX` with MIN < MAX, both finite.
pub(crate) fn parse_range(s: &str) -> std::result::Result<(f64, f64), String> {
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
    pub(crate) fn paths(&self) -> impl Iterator<Item = &PathBuf> {
        [&self.csv, &self.glb, &self.gltf, &self.ply]
            .into_iter()
            .flatten()
    }
}

#[derive(Args, Debug, Clone, Copy)]
pub struct ComputeOptions {
    /// Curvature method.
    #[arg(long, value_enum, default_value_t = MethodArg::Holonomy2)]
    pub method: MethodArg,
    /// Seed face index.
    #[arg(long, default_value_t = 0)]
    pub seed: usize,
    /// Orientation of the labelling.
    #[arg(long, value_enum, default_value_t = OrientationArg::Anticlockwise)]
    pub orientation: OrientationArg,
    /// The seed face's local edge (0–3) on its bottom (−n2) side.
    #[arg(long, default_value_t = 0, value_parser = parse_start_edge)]
    pub start_edge: usize,
    /// Torsion solver.
    #[arg(long, value_enum, default_value_t = SolverArg::Closed)]
    pub solver: SolverArg,
}

impl ComputeOptions {
    pub(crate) fn options(&self) -> Options {
        Options {
            method: self.method.into(),
            solver: self.solver.into(),
            seed: self.seed,
            orientation: self.orientation.into(),
            start_edge: self.start_edge,
        }
    }
}
