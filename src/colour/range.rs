//! The range a colour scale spans, chosen from the data: percentiles, min–max, manual, and
//! when to make it symmetric about zero.

/// How the range of a colour scale is chosen from the data.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum RangeMode {
    /// Between two percentiles of the finite values (e.g. 1 and 99).
    Percentile {
        /// The lower percentile, 0–100.
        low: f64,
        /// The upper percentile, 0–100.
        high: f64,
    },
    /// The full extent of the finite values.
    MinMax,
    /// Fixed by the user.
    Manual {
        /// The value at the low end.
        min: f64,
        /// The value at the high end.
        max: f64,
    },
}

/// The `p`-th percentile (0–100) of the finite values, by linear interpolation between
/// order statistics; NaN when there are none.
pub fn percentile(values: &[f64], p: f64) -> f64 {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(|a, b| a.total_cmp(b));
    quantile_sorted(&v, (p / 100.0).clamp(0.0, 1.0))
}

/// The `q`-quantile (0–1) of sorted, non-empty values, interpolating linearly between
/// order statistics.
pub(crate) fn quantile_sorted(v: &[f64], q: f64) -> f64 {
    let x = q * (v.len() - 1) as f64;
    let i = x.floor() as usize;
    let j = (i + 1).min(v.len() - 1);
    v[i] + (v[j] - v[i]) * (x - i as f64)
}

/// The share of the finite values each side of zero at or above which a range is made
/// symmetric about zero.
pub const BOTH_SIGNS_SHARE: f64 = 0.05;

/// Whether at least [`BOTH_SIGNS_SHARE`] of the finite values are negative and as many
/// positive: only then does a diverging range about zero show the data (the unit sphere's
/// R, all near 2, is otherwise one colour).
pub fn both_signs(values: &[f64]) -> bool {
    let (mut neg, mut pos, mut n) = (0usize, 0usize, 0usize);
    for &x in values.iter().filter(|x| x.is_finite()) {
        n += 1;
        neg += (x < 0.0) as usize;
        pos += (x > 0.0) as usize;
    }
    let need = BOTH_SIGNS_SHARE * n as f64;
    n > 0 && neg as f64 >= need && pos as f64 >= need
}

/// The range for `values` under `mode`; `symmetric` widens it to [−m, m] around zero
/// (m the larger magnitude), as diverging maps want, when the values take [`both_signs`].
/// Never empty: a constant field gets a small range around its value. The viewer, the
/// command line and the exports all choose their default range with this rule.
pub fn range(values: &[f64], mode: RangeMode, symmetric: bool) -> (f64, f64) {
    let (mut lo, mut hi) = match mode {
        RangeMode::Percentile { low, high } => (percentile(values, low), percentile(values, high)),
        RangeMode::MinMax => values
            .iter()
            .filter(|x| x.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            }),
        RangeMode::Manual { min, max } => return (min, max),
    };
    if !(lo.is_finite() && hi.is_finite()) {
        return (-1.0, 1.0);
    }
    if symmetric && both_signs(values) {
        let m = lo.abs().max(hi.abs());
        (lo, hi) = (-m, m);
    }
    if hi - lo <= 1e-12 * lo.abs().max(hi.abs()).max(1e-300) {
        let pad = lo.abs().max(1.0) * 1e-6;
        (lo, hi) = (lo - pad, hi + pad);
    }
    (lo, hi)
}
