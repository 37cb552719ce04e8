//! `zweibein view`: the viewer, on a file or a built-in surface.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

use super::builtin_resolution;
use super::choices::{MethodArg, ScaleArg, SurfaceArg};

/// `view`'s arguments.
#[derive(Args, Debug)]
pub struct ViewArgs {
    /// A mesh file (.obj, .gltf, .glb, .ply, .stl, .off) or a height field (.csv, .tsv,
    /// .png, .xyz).
    #[arg(conflicts_with = "builtin")]
    pub file: Option<PathBuf>,
    /// Open a built-in surface instead (default: peaks).
    #[arg(long, value_enum)]
    pub builtin: Option<SurfaceArg>,
    /// Resolution of the built-in surface.
    #[arg(long, requires = "builtin")]
    pub resolution: Option<usize>,
    /// Once the curvature is computed, save the window's 3D view (with its colour bar)
    /// to this PNG and quit.
    #[arg(long, value_name = "OUT.png")]
    pub screenshot: Option<PathBuf>,
    /// Show this method (instead of the one last used).
    #[arg(long, value_enum)]
    pub method: Option<MethodArg>,
    /// Start with smooth (vertex-interpolated) colours.
    #[arg(long)]
    pub smooth: bool,
    /// Start with this colour scale (instead of the one last used).
    #[arg(long, value_enum)]
    pub scale: Option<ScaleArg>,
    /// The window's inner size in points, e.g. 1000x700 (default 1600x1000).
    #[arg(long, value_name = "WxH", value_parser = parse_window_size)]
    pub window_size: Option<[f32; 2]>,
}

/// `WxH` in points, each between 200 and 16384.
pub(crate) fn parse_window_size(s: &str) -> std::result::Result<[f32; 2], String> {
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

/// The viewer on `args`' file or built-in surface (the default surface with none).
#[cfg(feature = "gui")]
pub(crate) fn view(args: Option<ViewArgs>) -> Result<()> {
    use zweibein::app::{worker::Source, Launch};
    let Some(args) = args else {
        return zweibein::app::run(None, Launch::default());
    };
    let source = match (
        args.file,
        args.builtin.map(zweibein::generate::BuiltIn::from),
    ) {
        (Some(f), _) => Some(Source::File(f)),
        (None, Some(kind)) => Some(Source::Builtin(
            kind,
            builtin_resolution(kind, args.resolution)?,
        )),
        (None, None) => None,
    };
    let launch = Launch {
        screenshot: args.screenshot,
        method: args.method.map(Into::into),
        smooth: args.smooth,
        scale: args.scale.map(Into::into),
        window_size: args.window_size,
    };
    zweibein::app::run(source, launch)
}

/// Without the viewer: what it would open, and what to run instead.
#[cfg(not(feature = "gui"))]
pub(crate) fn view(args: Option<ViewArgs>) -> Result<()> {
    if let Some(ViewArgs {
        builtin: Some(kind),
        resolution,
        ..
    }) = &args
    {
        builtin_resolution((*kind).into(), *resolution)?;
    }
    match args.and_then(|a| a.file) {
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
