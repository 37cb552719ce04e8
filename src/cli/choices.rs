//! The command line's names for the library's choices (methods, solvers, orientations,
//! colormaps, built-in surfaces), with their help texts. Each maps onto the library's enum
//! variant for variant, both ways, so a variant added on either side does not compile
//! until the other has it.

use zweibein::colour::Colormap;
use zweibein::generate::BuiltIn;
use zweibein::gravity::{Method, Orientation, Solver};

/// `$arg`, a clap value enum with the variants of the library's `$lib`, and the two
/// conversions.
macro_rules! choice {
    ($(#[$meta:meta])* $arg:ident => $lib:ident {
        $($(#[$vmeta:meta])* $variant:ident),+ $(,)?
    }) => {
        $(#[$meta])*
        #[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
        pub enum $arg {
            $($(#[$vmeta])* $variant),+
        }

        impl From<$arg> for $lib {
            fn from(a: $arg) -> $lib {
                match a {
                    $($arg::$variant => $lib::$variant),+
                }
            }
        }

        impl From<$lib> for $arg {
            fn from(l: $lib) -> $arg {
                match l {
                    $($lib::$variant => $arg::$variant),+
                }
            }
        }
    };
}

choice! {
    /// How curvature is computed.
    MethodArg => Method {
        /// The paper's method: one torsion solve per cell, R = 4 sin(Φ/2)/A (first order).
        Paper,
        /// Vertex holonomy from four symmetric torsion solves per face (second order).
        Holonomy,
        /// Holonomy divided by the region it measures (the polygon of the faces' normal
        /// points): consistent at any valence and on skewed cells.
        #[value(name = "holonomy-2")]
        Holonomy2,
        /// The classical angle defect on the quads split along their shorter diagonal, with
        /// Meyer's mixed-Voronoi areas (as libigl computes it).
        AngleDefect,
        /// Least-squares quadric over the 2-ring in the tangent plane (as libigl's
        /// `principal_curvature`).
        Quadric,
        /// The angle defect from the quads' own (non-planar) corner angles over the centroid
        /// dual cells; does not converge on curved quad meshes, kept for comparison.
        QuadAngleDefect,
        /// The exact curvature of a built-in surface (mean of its corners).
        Exact,
    }
}

choice! {
    /// Whether `+n1 → +n2` turns anticlockwise or clockwise relative to the faces' winding.
    OrientationArg => Orientation {
        #[value(name = "ccw", alias = "anticlockwise")]
        Anticlockwise,
        #[value(name = "cw", alias = "clockwise")]
        Clockwise,
    }
}

choice! {
    /// How the torsion condition is solved.
    SolverArg => Solver {
        /// The closed form with the Levi-Civita root choice (least squares when no exact
        /// root).
        Closed,
        /// Newton's method from the Levi-Civita reference angles (as the paper's nleqslv).
        Newton,
    }
}

choice! {
    /// A colormap.
    ColormapArg => Colormap {
        /// Diverging blue–white–red (Moreland), for signed values centred on zero.
        #[value(name = "coolwarm")]
        CoolWarm,
        /// Diverging red–blue (ColorBrewer RdBu, reversed so that positive is red).
        #[value(name = "rdbu")]
        RdBu,
        /// Perceptually uniform, for unsigned values.
        Viridis,
        /// Google's Turbo rainbow.
        Turbo,
        /// Black to white.
        Grey,
    }
}

choice! {
    /// A built-in surface.
    SurfaceArg => BuiltIn {
        /// Unit cube-sphere; resolution k gives 6 k² faces.
        Sphere,
        /// Torus R = 2, r = 1; resolution n gives a 2n × n grid.
        Torus,
        /// MATLAB's peaks on [-3, 3]²; resolution M gives M × M samples.
        Peaks,
        /// Saddle z = (x² − y²)/2 on [-1, 1]²; M × M samples.
        Saddle,
        /// Paraboloid z = (x² + y²)/2 on [-1, 1]²; M × M samples.
        Paraboloid,
        /// Flat square [-1, 1]² (K = 0); M × M samples.
        Plane,
        /// Open cylinder of radius 1 and height 2 (K = 0); 2n × n grid.
        Cylinder,
        /// Unit sphere from N random points, Delaunay, each triangle split into 3 quads with
        /// the new points on the sphere (irregular: valences 3–12); resolution N.
        DelaunaySphere,
        /// Cap of the sphere of radius 2 (polar angle ≤ 60°), same construction; N interior
        /// points.
        DelaunayCap,
        /// Ellipsoid 1 × 0.75 × 0.5 from N random points (stretched Delaunay), split.
        DelaunayEllipsoid,
        /// Bumpy torus (R = 2, r = 0.8 (1 + 0.2 sin 3u cos 2v)) from N random points, split.
        BumpyTorus,
        /// Peaks on [-3, 3]² from N random points and a boundary ring, split.
        DelaunayPeaks,
        /// The cube-sphere with its vertices jittered by ±25 % of the spacing; resolution k.
        JitteredSphere,
        /// The torus grid 2n × n jittered by ±25 % of the spacing; resolution n.
        JitteredTorus,
        /// A quad-dominant remesh of the ellipsoid 1 × 0.75 × 0.5 with valence 3 and 5
        /// singularities (the split icosahedron, each quad divided m × m); 60 m² faces.
        QuadRemesh,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::ValueEnum;

    /// The names users type are the library's own (as in files and JSON).
    #[test]
    fn the_command_lines_names_are_the_librarys() {
        for &m in MethodArg::value_variants() {
            let name = m.to_possible_value().unwrap().get_name().to_string();
            assert_eq!(name, Method::from(m).name());
        }
        for &s in SurfaceArg::value_variants() {
            let name = s.to_possible_value().unwrap().get_name().to_string();
            let json = serde_json::to_value(BuiltIn::from(s)).unwrap();
            assert_eq!(json, name.as_str());
        }
        for &c in ColormapArg::value_variants() {
            let name = c.to_possible_value().unwrap().get_name().to_string();
            assert_eq!(name, Colormap::from(c).name().to_lowercase());
        }
        assert_eq!(BuiltIn::ALL.len(), SurfaceArg::value_variants().len());
    }
}
