//! What a surface is coloured by ([`Quantity`]: curvature, a difference of methods, the
//! labelling, the residual) and how its values become a colour scale ([`Colouring`]): one
//! path for the viewer, the command line's exports and the viewer's exports.
//!
//! A quantity knows whether it is signed (a diverging map centred on zero, a symmetric
//! range) or discrete (integer labels: their whole extent as the range). Values that are
//! not finite stay NaN and get the scale's own colour.

use super::{range, Colormap, ColourScale, RangeMode, ScaleMode};
use crate::gravity::labelling::Labelling;
use crate::gravity::Curvature;
use crate::topology::{FaceData, Topology, VertexData};

/// What the faces are coloured by.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Quantity {
    /// Scalar curvature R = 2K of the chosen method.
    R,
    /// Gaussian curvature K of the chosen method.
    K,
    /// K of the chosen method minus K of the comparison method.
    Difference,
    /// The labelling's n1.
    N1,
    /// The labelling's n2.
    N2,
    /// (n1 + n2) mod 2.
    Checker,
    /// Position in the labelling's breadth-first order.
    BfsOrder,
    /// log10 of the torsion residual (−20 where it is exactly zero).
    LogResidual,
}

/// What a quantity's values are computed from: the chosen method's result, the method it
/// is compared with, and the labelling (each absent until computed).
#[derive(Clone, Copy, Debug, Default)]
pub struct Sources<'a> {
    /// The chosen method's result.
    pub curvature: Option<&'a Curvature>,
    /// The comparison method's result ([`Quantity::Difference`]).
    pub compare: Option<&'a Curvature>,
    /// The labelling ([`Quantity::N1`], [`Quantity::N2`], [`Quantity::Checker`],
    /// [`Quantity::BfsOrder`]).
    pub labelling: Option<&'a Labelling>,
}

impl Quantity {
    /// Every quantity, in the order the viewer lists them.
    pub const ALL: [Quantity; 8] = [
        Quantity::R,
        Quantity::K,
        Quantity::Difference,
        Quantity::N1,
        Quantity::N2,
        Quantity::Checker,
        Quantity::BfsOrder,
        Quantity::LogResidual,
    ];

    /// Its name on screen.
    pub fn name(self) -> &'static str {
        match self {
            Quantity::R => "R (scalar curvature)",
            Quantity::K => "K (Gaussian curvature)",
            Quantity::Difference => "K difference",
            Quantity::N1 => "label n1",
            Quantity::N2 => "label n2",
            Quantity::Checker => "labels (checkerboard)",
            Quantity::BfsOrder => "BFS order",
            Quantity::LogResidual => "log10 torsion residual",
        }
    }

    /// Integer-valued quantities (labels, the checkerboard, BFS order): a discrete legend
    /// and their whole extent as the range.
    pub fn discrete(self) -> bool {
        matches!(
            self,
            Quantity::N1 | Quantity::N2 | Quantity::Checker | Quantity::BfsOrder
        )
    }

    /// Signed quantities get a diverging map centred on zero.
    pub fn signed(self) -> bool {
        matches!(self, Quantity::R | Quantity::K | Quantity::Difference)
    }

    /// The unit of its values (curvature: one over length squared).
    pub fn unit(self) -> &'static str {
        if self.signed() {
            "1/L²"
        } else {
            ""
        }
    }

    /// Its value on every face of `topo`; NaN where the sources do not define it (nothing
    /// computed yet, an undefined face, a face the labelling did not reach).
    pub fn face_values(self, topo: &Topology, s: &Sources) -> FaceData<f64> {
        let n = topo.num_faces();
        let nan = || FaceData::filled(n, f64::NAN);
        let labels = |f: &dyn Fn(i32, i32) -> f64| -> FaceData<f64> {
            s.labelling
                .map_or_else(nan, |l| l.cells.iter().map(|c| f(c.n1, c.n2)).collect())
        };
        match self {
            Quantity::R => s.curvature.map_or_else(nan, |c| c.faces.r.clone()),
            Quantity::K => s.curvature.map_or_else(nan, |c| c.faces.k.clone()),
            Quantity::Difference => match (s.curvature, s.compare) {
                (Some(a), Some(b)) => a
                    .faces
                    .k
                    .iter()
                    .zip(&b.faces.k)
                    .map(|(x, y)| x - y)
                    .collect(),
                _ => nan(),
            },
            Quantity::N1 => labels(&|n1, _| n1 as f64),
            Quantity::N2 => labels(&|_, n2| n2 as f64),
            Quantity::Checker => labels(&|n1, n2| (n1 + n2).rem_euclid(2) as f64),
            Quantity::BfsOrder => {
                let mut v = nan();
                if let Some(l) = s.labelling {
                    for (i, &f) in l.bfs_order.iter().enumerate() {
                        v[f] = i as f64;
                    }
                }
                v
            }
            Quantity::LogResidual => s.curvature.map_or_else(nan, |c| {
                c.faces
                    .residual
                    .iter()
                    .map(|r| if *r > 0.0 { r.log10() } else { -20.0 })
                    .collect()
            }),
        }
    }

    /// Its value at every vertex, for colours interpolated across faces: R, K and the
    /// difference of vertex-based methods; `exact` is the exact K per vertex where the
    /// comparison is with [`crate::gravity::Method::Exact`] (which has no vertex values of
    /// its own). `None` where the quantity or a method has no vertex values.
    pub fn vertex_values(self, s: &Sources, exact: Option<&[f64]>) -> Option<VertexData<f64>> {
        fn k(c: Option<&Curvature>) -> Option<&VertexData<f64>> {
            c.and_then(|c| c.vertices.as_ref()).map(|v| &v.k)
        }
        match self {
            Quantity::R => k(s.curvature).map(|k| k.iter().map(|k| 2.0 * k).collect()),
            Quantity::K => k(s.curvature).cloned(),
            Quantity::Difference => {
                let b: &[f64] = match s.compare {
                    Some(c) if c.method == crate::gravity::Method::Exact => exact?,
                    c => k(c)?,
                };
                let a = k(s.curvature)?;
                Some(a.iter().zip(b).map(|(x, y)| x - y).collect())
            }
            _ => None,
        }
    }
}

/// How positions along the colour range are measured.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize,
)]
pub enum ScaleChoice {
    /// Proportional to the value.
    #[default]
    Linear,
    /// Symmetric log with the median magnitude as threshold ([`ScaleMode::symlog_for`]).
    SymLog,
    /// Histogram-equalised: each colour covers about as many faces
    /// ([`ScaleMode::equalised_for`]).
    Equalised,
}

impl ScaleChoice {
    /// The scale mode this choice gives for `values` of `quantity`: linear for quantities
    /// that are not signed (labels, residuals), whatever the choice.
    pub fn mode(self, quantity: Quantity, values: &[f64]) -> ScaleMode {
        match self {
            _ if !quantity.signed() => ScaleMode::Linear,
            ScaleChoice::Linear => ScaleMode::Linear,
            ScaleChoice::SymLog => ScaleMode::symlog_for(values),
            ScaleChoice::Equalised => ScaleMode::equalised_for(values),
        }
    }
}

/// How a quantity's values are coloured: the map, how the range is chosen, and the scale.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Colouring {
    /// The colormap.
    pub colormap: Colormap,
    /// How the range is chosen from the values.
    pub range: RangeMode,
    /// Make the range symmetric about zero (signed quantities only; see [`range`]).
    pub symmetric: bool,
    /// Linear, symmetric log or histogram-equalised.
    pub scale: ScaleChoice,
}

impl Default for Colouring {
    /// Coolwarm over the 1st–99th percentile, made symmetric about zero, linear: the
    /// command line's default for exports.
    fn default() -> Self {
        Colouring {
            colormap: Colormap::CoolWarm,
            range: RangeMode::Percentile {
                low: 1.0,
                high: 99.0,
            },
            symmetric: true,
            scale: ScaleChoice::Linear,
        }
    }
}

impl Colouring {
    /// The range for `values` of `quantity`: a discrete quantity's whole extent (a range
    /// chosen for curvature does not apply to labels), otherwise the chosen mode, symmetric
    /// only for a signed quantity.
    pub fn range(&self, quantity: Quantity, values: &[f64]) -> (f64, f64) {
        if quantity.discrete() {
            return range(values, RangeMode::MinMax, false);
        }
        range(values, self.range, self.symmetric && quantity.signed())
    }

    /// The colour scale for `values` of `quantity`: its range and its scale mode.
    pub fn scale(&self, quantity: Quantity, values: &[f64]) -> ColourScale {
        let (lo, hi) = self.range(quantity, values);
        ColourScale::new(self.colormap, lo, hi).with_mode(self.scale.mode(quantity, values))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generate::BuiltIn;
    use crate::gravity::Method;
    use crate::pipeline::{Options, Pipeline};
    use crate::progress::Silent;

    #[test]
    fn each_quantity_reads_its_own_source() {
        let s = BuiltIn::Torus.generate(8);
        let mut p = Pipeline::new(s.mesh.clone()).with_exact(s.exact_gaussian.clone());
        let run = |p: &mut Pipeline, method| {
            p.run(
                Options {
                    method,
                    ..Options::default()
                },
                &Silent,
            )
            .unwrap()
        };
        let h = run(&mut p, Method::Holonomy);
        let e = run(&mut p, Method::Exact);
        let topo = &h.topology;
        let src = Sources {
            curvature: Some(&h.curvature),
            compare: Some(&e.curvature),
            labelling: Some(&h.labelling),
        };
        assert_eq!(Quantity::R.face_values(topo, &src), h.curvature.faces.r);
        let d = Quantity::Difference.face_values(topo, &src);
        let checker = Quantity::Checker.face_values(topo, &src);
        for f in topo.face_ids() {
            assert_eq!(d[f], h.curvature.faces.k[f] - e.curvature.faces.k[f]);
            // Labels run negative on the seed's far side: even and odd, not the sign of %.
            let c = h.labelling.cells[f];
            let odd = (c.n1 + c.n2) % 2 != 0;
            assert_eq!(checker[f], if odd { 1.0 } else { 0.0 });
        }
        // BFS order: a permutation of 0..n.
        let mut order = Quantity::BfsOrder.face_values(topo, &src).into_vec();
        order.sort_by(f64::total_cmp);
        assert!(order.iter().enumerate().all(|(i, &x)| x == i as f64));
        // Nothing computed: NaN everywhere, never a panic.
        let none = Sources::default();
        for q in Quantity::ALL {
            assert!(
                q.face_values(topo, &none).iter().all(|x| x.is_nan()),
                "{q:?}"
            );
        }
        // The vertex difference against exact uses the exact vertex values.
        let dv = Quantity::Difference
            .vertex_values(&src, Some(&s.exact_gaussian))
            .unwrap();
        let hk = &h.curvature.vertices.as_ref().unwrap().k;
        assert_eq!(dv[3], hk[3] - s.exact_gaussian[3]);
    }

    #[test]
    fn labels_span_their_extent_and_curvature_is_symmetric() {
        let c = Colouring::default();
        let labels = [1.0, 2.0, 7.0, f64::NAN];
        assert_eq!(c.range(Quantity::N1, &labels), (1.0, 7.0));
        // Signed values on both sides: symmetric about zero.
        let k: Vec<f64> = (0..100).map(|i| i as f64 - 30.0).collect();
        let (lo, hi) = c.range(Quantity::K, &k);
        assert_eq!(lo, -hi);
        // Unsigned quantities are never log-scaled.
        let log = Colouring {
            scale: ScaleChoice::SymLog,
            ..c
        };
        assert_eq!(log.scale(Quantity::LogResidual, &k).mode, ScaleMode::Linear);
        assert_ne!(log.scale(Quantity::K, &k).mode, ScaleMode::Linear);
    }
}
