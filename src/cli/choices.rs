//! The command line's names for the library's choices (methods, solvers, orientations,
//! colormaps, built-in surfaces). Each maps onto the library's enum variant for variant,
//! both ways, so a variant added on either side does not compile until the other has it.
//! Methods and built-in surfaces take their names and help texts from the library
//! (`name()`, `describe()`, which the viewer's tooltips use too); the three small ones
//! carry theirs here.

use zweibein::colour::{Colormap, ScaleChoice};
use zweibein::generate::BuiltIn;
use zweibein::gravity::{Method, Orientation, Solver};

/// `From` both ways between the command line's `$arg` and the library's `$lib`.
macro_rules! conversions {
    ($arg:ident, $lib:ident, $($variant:ident),+) => {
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

        conversions!($arg, $lib, $($variant),+);
    };
}

/// As [`choice!`], for a library enum that names and describes its own variants
/// (`name()`, `describe()`): the help texts are the library's, written once.
macro_rules! described_choice {
    ($(#[$meta:meta])* $arg:ident => $lib:ident { $($variant:ident),+ $(,)? }) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub enum $arg {
            $($variant),+
        }

        conversions!($arg, $lib, $($variant),+);

        impl clap::ValueEnum for $arg {
            fn value_variants<'a>() -> &'a [Self] {
                &[$($arg::$variant),+]
            }

            fn to_possible_value(&self) -> Option<clap::builder::PossibleValue> {
                let l = $lib::from(*self);
                Some(clap::builder::PossibleValue::new(l.name()).help(l.describe()))
            }
        }
    };
}

described_choice! {
    /// How curvature is computed.
    MethodArg => Method {
        Paper,
        Holonomy,
        Holonomy2,
        AngleDefect,
        Quadric,
        QuadAngleDefect,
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
    /// `--scale`: how positions along the colour range are measured.
    ScaleArg => ScaleChoice {
        Linear,
        #[value(name = "symlog")]
        SymLog,
        /// Histogram-equalised.
        Equalised,
    }
}

described_choice! {
    /// A built-in surface.
    SurfaceArg => BuiltIn {
        Sphere,
        Torus,
        Peaks,
        Saddle,
        Paraboloid,
        Plane,
        Cylinder,
        DelaunaySphere,
        DelaunayCap,
        DelaunayEllipsoid,
        BumpyTorus,
        DelaunayPeaks,
        JitteredSphere,
        JitteredTorus,
        QuadRemesh,
    }
}

/// What `generate` writes: a built-in surface, or `formula` (from `--height` or
/// `--parametric`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GenerateArg {
    /// A built-in surface.
    Builtin(SurfaceArg),
    /// A surface from a formula.
    Formula,
}

impl clap::ValueEnum for GenerateArg {
    fn value_variants<'a>() -> &'a [Self] {
        static ALL: std::sync::OnceLock<Vec<GenerateArg>> = std::sync::OnceLock::new();
        ALL.get_or_init(|| {
            SurfaceArg::value_variants()
                .iter()
                .map(|&s| GenerateArg::Builtin(s))
                .chain([GenerateArg::Formula])
                .collect()
        })
    }

    fn to_possible_value(&self) -> Option<clap::builder::PossibleValue> {
        match self {
            GenerateArg::Builtin(s) => s.to_possible_value(),
            GenerateArg::Formula => Some(clap::builder::PossibleValue::new("formula").help(
                "A surface from --height EXPR or --parametric \"X; Y; Z\" on --domain, with \
                 --resolution samples per side (formula syntax: compute --help)",
            )),
        }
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
            // The name is the one JSON (serde) writes.
            let json = serde_json::to_value(BuiltIn::from(s)).unwrap();
            assert_eq!(json, name.as_str());
        }
        for &m in MethodArg::value_variants() {
            let json = serde_json::to_value(Method::from(m)).unwrap();
            assert_eq!(json, Method::from(m).name());
        }
        for &c in ColormapArg::value_variants() {
            let name = c.to_possible_value().unwrap().get_name().to_string();
            assert_eq!(name, Colormap::from(c).name().to_lowercase());
        }
        assert_eq!(BuiltIn::ALL.len(), SurfaceArg::value_variants().len());
    }
}
