//! How a value's position along a colour range is measured: linearly, on a symmetric
//! logarithm, or histogram-equalised between quantiles of the data.

use super::range::{percentile, quantile_sorted};

/// How a value's position in the range is measured.
// The equalised scale's 32 knots make it 264 bytes: a `Copy` value a few of which exist at a
// time, cheaper than boxing it and giving up `Copy` on every `ColourScale`.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum ScaleMode {
    /// Proportional to the value.
    #[default]
    Linear,
    /// Symmetric logarithm, as ParaView and matplotlib offer it: s(v) = sign(v) ·
    /// ln(1 + |v| / threshold) — linear within about ±threshold, logarithmic beyond, so a
    /// heavy-tailed field shows its structure near zero and its extremes at once.
    SymLog {
        /// The magnitude below which the scale is linear.
        threshold: f64,
    },
    /// Histogram equalisation: the value's share of the data below it (its empirical
    /// distribution function, piecewise linear between [`EQUALISE_KNOTS`] quantiles), so
    /// every colour of the map covers about as many faces as every other.
    Equalised {
        /// The quantiles the equalisation interpolates between.
        knots: [f64; EQUALISE_KNOTS],
    },
}

/// Quantiles (at i / (N − 1), i = 0 … N − 1) an equalised scale interpolates between; the
/// shader holds as many.
pub const EQUALISE_KNOTS: usize = 32;

impl ScaleMode {
    /// The symmetric-log scale with the median magnitude of the finite values as its
    /// threshold (the range's width / 100 when that is zero).
    pub fn symlog_for(values: &[f64]) -> ScaleMode {
        let mags: Vec<f64> = values
            .iter()
            .filter(|x| x.is_finite())
            .map(|x| x.abs())
            .collect();
        let mut threshold = percentile(&mags, 50.0);
        if !(threshold > 0.0) {
            threshold = (percentile(&mags, 100.0) / 100.0).max(1e-300);
        }
        ScaleMode::SymLog { threshold }
    }

    /// The equalised scale of the finite values (linear when there are none).
    pub fn equalised_for(values: &[f64]) -> ScaleMode {
        let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
        if v.is_empty() {
            return ScaleMode::Linear;
        }
        v.sort_by(|a, b| a.total_cmp(b));
        let knots =
            std::array::from_fn(|i| quantile_sorted(&v, i as f64 / (EQUALISE_KNOTS - 1) as f64));
        ScaleMode::Equalised { knots }
    }

    /// The scale's measure of `v` (monotone; the shader's `measure` mirrors it).
    pub(super) fn apply(self, v: f64) -> f64 {
        match self {
            ScaleMode::Linear => v,
            ScaleMode::SymLog { threshold } => v.signum() * (v.abs() / threshold).ln_1p(),
            ScaleMode::Equalised { knots } => equalise(&knots, v),
        }
    }

    /// Words for a legend or an export's extras.
    pub fn describe(self) -> String {
        match self {
            ScaleMode::Linear => "linear".into(),
            ScaleMode::SymLog { threshold } => format!("symmetric log, threshold {threshold:.4e}"),
            ScaleMode::Equalised { knots } => format!(
                "histogram-equalised between {} quantiles of the data ({:.4e} … {:.4e})",
                knots.len(),
                knots[0],
                knots[knots.len() - 1]
            ),
        }
    }
}

/// The position of `v` among increasing `knots`, in [0, 1]: (i + f) / (N − 1) where v lies
/// the fraction f of the way from knot i to knot i + 1; 0 below the first knot and 1 above
/// the last (the knots span the data, so a range wider than the data adds no empty stretch
/// of colours); repeated knots (a value many faces share) take the middle of their run.
fn equalise(knots: &[f64; EQUALISE_KNOTS], v: f64) -> f64 {
    if v.is_nan() {
        return v;
    }
    let n = (EQUALISE_KNOTS - 1) as f64;
    let (first, last) = (knots[0], knots[EQUALISE_KNOTS - 1]);
    if !(last > first) {
        return 0.5 + (v - first).signum() * 0.5 * (v != first) as u8 as f64;
    }
    // The knots each side of v: the last at or below it, the first at or above it.
    let below = knots.partition_point(|k| *k <= v);
    let above = knots.partition_point(|k| *k < v);
    if below == 0 {
        return 0.0;
    }
    if above == EQUALISE_KNOTS {
        return 1.0;
    }
    if below > above {
        // v equals knots above..below − 1.
        return (above + below - 1) as f64 / 2.0 / n;
    }
    let (i, j) = (below - 1, above);
    (i as f64 + (v - knots[i]) / (knots[j] - knots[i])) / n
}
