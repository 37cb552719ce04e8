//! What the viewer remembers between sessions (the persisted [`Settings`]) and the
//! choices they hold: the quantity shown, its range and scale.

use std::path::PathBuf;

use crate::colour::Colormap;
pub use crate::colour::{Quantity, ScaleChoice};
use crate::gravity::labelling::Orientation;
use crate::gravity::torsion::Solver;
use crate::gravity::Method;
use crate::levelplot::Plane;
use crate::pipeline::Options;

use super::worker;

/// How the colour range is chosen.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum RangeChoice {
    /// Between two percentiles.
    Percentile,
    /// The full extent.
    MinMax,
    /// Fixed by the user.
    Manual,
}

/// What persists between runs (eframe storage).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct Settings {
    /// The colormap.
    pub colormap: Colormap,
    /// Linear or symmetric-log colour scale for R, K and differences (labels and orders
    /// are always linear).
    pub scale: ScaleChoice,
    /// What the faces are coloured by.
    pub quantity: Quantity,
    /// The method shown.
    pub method: Method,
    /// The method differences are taken against.
    pub compare_with: Method,
    /// How the colour range is chosen.
    pub range: RangeChoice,
    /// The percentiles of the range (0–100).
    pub percentile: [f64; 2],
    /// Make the range symmetric about zero.
    pub symmetric: bool,
    /// The fixed range.
    pub manual: [f64; 2],
    /// Keep the range when the values change.
    pub lock_range: bool,
    /// Colour values out of range black and magenta.
    pub out_of_range_colours: bool,
    /// Draw the quads' edges.
    pub show_edges: bool,
    /// Draw the labelling clashes and irregular vertices.
    pub show_clashes: bool,
    /// Write each face's (n1, n2).
    pub show_label_text: bool,
    /// Show the level plot.
    pub show_level_plot: bool,
    /// The left panel (labelling, solver, colour controls).
    pub show_controls: bool,
    /// Show the inspector.
    pub show_inspector: bool,
    /// Show the histogram.
    pub show_histogram: bool,
    /// Colour R and K by the vertex values, interpolated across faces (vertex-based
    /// methods), instead of one colour per face.
    pub smooth_colours: bool,
    /// Hatch the faces where the method's value is not to be trusted
    /// ([`crate::gravity::reliability`]).
    pub show_reliability: bool,
    /// Weight the histogram by face area.
    pub area_weighted: bool,
    /// The level plot's plane.
    pub plane: Plane,
    /// Number of contour levels.
    pub levels: usize,
    /// Orthographic 3D view.
    pub orthographic: bool,
    /// The torsion solver.
    pub solver: Solver,
    /// The labelling's orientation.
    pub orientation: Orientation,
    /// A click sets the seed (else it picks).
    pub click_sets_seed: bool,
    /// Height fields: grid spacing along x and y (0 = the reader's default) and the height
    /// of a heightmap's brightest pixel.
    pub grid_spacing: [f64; 2],
    /// Height of a heightmap's brightest pixel.
    pub z_scale: f64,
    /// Files: refuse what would be repaired (`--strict`).
    pub strict_input: bool,
    /// Files: weld vertices closer than this fraction of the bounding-box diagonal (0 =
    /// off; `--weld-tolerance`).
    pub weld_tolerance: f64,
    /// Tint the faces a repair touched.
    pub show_repaired: bool,
    /// Dot the quads made from unpaired triangles and n-gons.
    pub show_from_non_quad: bool,
    /// Files opened lately, newest first.
    pub recent: Vec<PathBuf>,
    /// The folder a dialog opens in.
    pub last_dir: Option<PathBuf>,
}

impl Settings {
    /// The run options these settings give for a mesh just loaded (seed face 0, start
    /// edge 0, as the new document starts).
    pub fn new_mesh_options(&self) -> Options {
        Options {
            method: self.method,
            solver: self.solver,
            seed: 0,
            orientation: self.orientation,
            start_edge: 0,
        }
    }

    /// How files are read, from these settings.
    pub fn input_options(&self) -> worker::InputOptions {
        let [dx, dy] = self.grid_spacing;
        worker::InputOptions {
            grid: crate::mesh::grid::GridOptions {
                dx: (dx > 0.0).then_some(dx),
                dy: (dy > 0.0).then_some(dy),
                z_scale: self.z_scale,
                max_pixels: crate::mesh::grid::MAX_PIXELS,
            },
            repair: crate::mesh::repair::Options {
                strict: self.strict_input,
                weld_tolerance: (self.weld_tolerance > 0.0).then_some(self.weld_tolerance),
            },
        }
    }
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            colormap: Colormap::CoolWarm,
            scale: ScaleChoice::Equalised,
            quantity: Quantity::R,
            method: Method::Holonomy2,
            compare_with: Method::Exact,
            range: RangeChoice::Percentile,
            percentile: [1.0, 99.0],
            symmetric: true,
            manual: [-1.0, 1.0],
            lock_range: false,
            out_of_range_colours: false,
            show_edges: false,
            show_clashes: true,
            show_label_text: true,
            show_level_plot: true,
            show_controls: true,
            show_inspector: true,
            show_histogram: true,
            smooth_colours: false,
            show_reliability: true,
            area_weighted: false,
            plane: Plane::XY,
            levels: 12,
            orthographic: false,
            solver: Solver::Closed,
            orientation: Orientation::Anticlockwise,
            click_sets_seed: false,
            grid_spacing: [0.0, 0.0],
            z_scale: 0.25,
            strict_input: false,
            weld_tolerance: 0.0,
            show_repaired: false,
            show_from_non_quad: false,
            recent: Vec::new(),
            last_dir: None,
        }
    }
}
