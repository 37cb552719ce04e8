//! Colour mapping: colormaps, value ranges and the colours of values outside them.
//!
//! This is computation, not display: the viewer uploads [`Colormap::table`] as a texture and
//! its shader mirrors [`ColourScale::colour`]; exports call the same function, so a face has
//! the same colour everywhere. Colours are sRGB-encoded 8-bit unless a name says linear.

mod quantity;
mod range;
mod scale;
mod tables;
mod ticks;

pub use quantity::{Colouring, Quantity, ScaleChoice, Sources};
pub use range::{both_signs, percentile, range, RangeMode, BOTH_SIGNS_SHARE};
pub use scale::{ScaleMode, EQUALISE_KNOTS};
pub use ticks::{format_ticks, ticks};

/// The colormaps on offer.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, Hash, Default, serde::Serialize, serde::Deserialize,
)]
pub enum Colormap {
    /// Diverging blue–white–red (Moreland), for signed values centred on zero.
    #[default]
    CoolWarm,
    /// Diverging red–blue (ColorBrewer RdBu, reversed so that positive is red).
    RdBu,
    /// Perceptually uniform, for unsigned values.
    Viridis,
    /// Google's Turbo rainbow.
    Turbo,
    /// Black to white.
    Grey,
}

impl Colormap {
    /// Every colormap, in the order the viewer lists them.
    pub const ALL: [Colormap; 5] = [
        Colormap::CoolWarm,
        Colormap::RdBu,
        Colormap::Viridis,
        Colormap::Turbo,
        Colormap::Grey,
    ];

    /// Its name on the command line and in exports.
    pub fn name(self) -> &'static str {
        match self {
            Colormap::CoolWarm => "coolwarm",
            Colormap::RdBu => "RdBu",
            Colormap::Viridis => "viridis",
            Colormap::Turbo => "turbo",
            Colormap::Grey => "grey",
        }
    }

    /// Whether the map is meant for signed data (centred on zero).
    pub fn diverging(self) -> bool {
        matches!(self, Colormap::CoolWarm | Colormap::RdBu)
    }

    /// The maps no maintained crate has as published: coolwarm (Moreland's, at 9 stops of
    /// matplotlib's table) and grey, interpolated linearly in sRGB.
    fn stops(self) -> &'static [[u8; 3]] {
        match self {
            Colormap::CoolWarm => &[
                [59, 76, 192],
                [98, 130, 234],
                [141, 176, 254],
                [184, 208, 249],
                [221, 221, 221],
                [245, 196, 173],
                [244, 154, 123],
                [222, 96, 77],
                [180, 4, 38],
            ],
            _ => &[[0, 0, 0], [255, 255, 255]],
        }
    }

    /// The colour at `t` ∈ [0, 1] (clamped; NaN as 0). Viridis and RdBu come from the
    /// `colorous` crate (the published viridis table and ColorBrewer's 11-class RdBu, as
    /// d3 interpolates them; RdBu reversed so that positive is red); turbo is the published
    /// 256-entry table (the nearest entry, so that [`Colormap::table`]'s 256 bins are the
    /// table itself; the crate has only a polynomial fit, see `colour/tables.rs`); coolwarm and
    /// grey interpolate their stops.
    pub fn sample(self, t: f64) -> [u8; 3] {
        let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
        let rgb = |c: colorous::Color| [c.r, c.g, c.b];
        match self {
            Colormap::Viridis => return rgb(colorous::VIRIDIS.eval_continuous(t)),
            Colormap::RdBu => return rgb(colorous::RED_BLUE.eval_continuous(1.0 - t)),
            Colormap::Turbo => return tables::TURBO[(t * 255.0).round() as usize],
            Colormap::CoolWarm | Colormap::Grey => {}
        }
        let stops = self.stops();
        let x = t * (stops.len() - 1) as f64;
        let i = (x.floor() as usize).min(stops.len() - 2);
        let f = x - i as f64;
        let (a, b) = (stops[i], stops[i + 1]);
        std::array::from_fn(|c| (a[c] as f64 + (b[c] as f64 - a[c] as f64) * f).round() as u8)
    }

    /// `n` samples at the centres of `n` equal bins: what the GPU's colormap texture holds.
    pub fn table(self, n: usize) -> Vec<[u8; 3]> {
        (0..n)
            .map(|i| self.sample((i as f64 + 0.5) / n as f64))
            .collect()
    }
}

/// Colour of undefined (NaN) values: olive, which no colormap comes near (the nearest entry
/// of any map is more than 100 away in RGB; grey, which the grey map holds and turbo's dark
/// end nearly, is not used; green is the viewer's stencil highlight). Below- and
/// above-range colours are black and magenta.
pub const NAN_COLOUR: [u8; 3] = [128, 128, 0];

/// How values map to colours: a colormap on [min, max] (linearly or on a symmetric-log
/// scale), with their own colours for values below and above the range (by default the
/// map's ends) and for NaN.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ColourScale {
    /// The colormap.
    pub colormap: Colormap,
    /// The value at the low end of the map.
    pub min: f64,
    /// The value at the high end of the map.
    pub max: f64,
    /// The colour of values below `min` (None: the low end's colour).
    pub below: Option<[u8; 3]>,
    /// The colour of values above `max` (None: the high end's colour).
    pub above: Option<[u8; 3]>,
    /// The colour of values that are not finite.
    pub nan: [u8; 3],
    #[serde(default)]
    /// How positions between `min` and `max` are measured.
    pub mode: ScaleMode,
}

/// Size of the colormap lookup table (and texture).
pub const TABLE_SIZE: usize = 256;

impl ColourScale {
    /// A linear scale of `colormap` from `min` to `max`: out-of-range values take the end
    /// colours, values that are not finite the NaN colour.
    pub fn new(colormap: Colormap, min: f64, max: f64) -> ColourScale {
        ColourScale {
            colormap,
            min,
            max,
            below: None,
            above: None,
            nan: NAN_COLOUR,
            mode: ScaleMode::Linear,
        }
    }

    /// The same scale measured by `mode`.
    pub fn with_mode(mut self, mode: ScaleMode) -> ColourScale {
        self.mode = mode;
        self
    }

    /// The colour at position `t` ∈ [0, 1] of the map, as the table's bins give it (for a
    /// colour bar drawn evenly in position).
    pub fn colour_at(&self, t: f64) -> [u8; 3] {
        let i = ((t.clamp(0.0, 1.0) * TABLE_SIZE as f64) as usize).min(TABLE_SIZE - 1);
        self.colormap.sample((i as f64 + 0.5) / TABLE_SIZE as f64)
    }

    /// About `count` tick values across the range, at nice values of the scale: 1, 2, 5 ×
    /// 10^k steps when linear; on the symmetric-log scale, 0 and ±1, 2, 5 × 10^k, kept where
    /// they lie at least 1/(count + 1) of the bar apart.
    pub fn ticks(&self, count: usize) -> Vec<f64> {
        match self.mode {
            ScaleMode::Linear => ticks(self.min, self.max, count),
            ScaleMode::SymLog { threshold } => {
                let (lo, hi) = (self.min, self.max);
                let top = lo.abs().max(hi.abs()).max(threshold);
                let mut candidates = vec![0.0];
                let mut k = (threshold.log10().floor() as i32) - 1;
                while 10f64.powi(k) <= top * 1.0001 && k < 400 {
                    for m in [1.0, 2.0, 5.0] {
                        let v = m * 10f64.powi(k);
                        candidates.push(v);
                        candidates.push(-v);
                    }
                    k += 1;
                }
                candidates.retain(|v| *v >= lo && *v <= hi);
                // Larger magnitudes first after zero, so the ends of the bar get ticks.
                candidates.sort_by(|a, b| {
                    (a.abs() > 0.0)
                        .cmp(&(b.abs() > 0.0))
                        .then(b.abs().total_cmp(&a.abs()))
                });
                let gap = 1.0 / (count as f64 + 1.0);
                let mut kept: Vec<f64> = Vec::new();
                for v in candidates {
                    let t = self.normalise(v);
                    if kept.iter().all(|k| (self.normalise(*k) - t).abs() >= gap) {
                        kept.push(v);
                    }
                }
                kept.sort_by(|a, b| a.total_cmp(b));
                if kept.len() < 3 {
                    // A narrow range away from zero: linear nice values, placed on the scale.
                    return ticks(lo, hi, count);
                }
                kept
            }
            ScaleMode::Equalised { .. } => self.equalised_ticks(count),
        }
    }

    /// Ticks of an equalised scale: the values at `count` + 1 even steps of the bar (its
    /// ends included), each rounded to the coarsest multiple of 1, 2, 5 × 10^k that stays in
    /// the range within a fifth of a step of its place, and kept where at least half a step
    /// from the ticks already kept.
    fn equalised_ticks(&self, count: usize) -> Vec<f64> {
        let count = count.max(1);
        let step = 1.0 / count as f64;
        let mut kept: Vec<f64> = Vec::new();
        for i in 0..=count {
            let t = i as f64 * step;
            let exact = self.value_at(t);
            if !exact.is_finite() {
                continue;
            }
            let rounded = (-300..300)
                .rev()
                .flat_map(|k| [5.0, 2.0, 1.0].map(|m| m * 10f64.powi(k)))
                .map(|q| (exact / q).round() * q)
                .find(|r| {
                    (self.min..=self.max).contains(r)
                        && (self.normalise(*r) - t).abs() <= step / 5.0
                })
                .unwrap_or(exact);
            let r = if rounded == 0.0 { 0.0 } else { rounded };
            let tr = self.normalise(r);
            if (-1e-9..=1.0 + 1e-9).contains(&tr)
                && kept
                    .iter()
                    .all(|k| (self.normalise(*k) - tr).abs() >= step / 2.0)
            {
                kept.push(r);
            }
        }
        kept
    }

    /// The value at position `t` of the range (the inverse of [`normalise`](Self::normalise),
    /// by bisection down to adjacent floating-point values).
    pub fn value_at(&self, t: f64) -> f64 {
        let (mut a, mut b) = (self.min, self.max);
        if !(b > a) {
            return a;
        }
        for _ in 0..200 {
            let m = 0.5 * (a + b);
            if m <= a || m >= b {
                break;
            }
            if self.normalise(m) < t {
                a = m;
            } else {
                b = m;
            }
        }
        0.5 * (a + b)
    }

    /// Position of `v` in the range, 0 at min and 1 at max (unclamped; NaN stays NaN), on
    /// the scale's measure.
    pub fn normalise(&self, v: f64) -> f64 {
        let (lo, hi) = (self.mode.apply(self.min), self.mode.apply(self.max));
        let span = hi - lo;
        if span > 0.0 {
            (self.mode.apply(v) - lo) / span
        } else {
            0.5
        }
    }

    /// The colour of `v`. Quantised to the [`TABLE_SIZE`]-entry table, exactly as the
    /// viewer's shader looks it up.
    pub fn colour(&self, v: f64) -> [u8; 3] {
        if v.is_nan() {
            return self.nan;
        }
        let t = self.normalise(v);
        if t < 0.0 {
            if let Some(c) = self.below {
                return c;
            }
        }
        if t > 1.0 {
            if let Some(c) = self.above {
                return c;
            }
        }
        let i = ((t.clamp(0.0, 1.0) * TABLE_SIZE as f64) as usize).min(TABLE_SIZE - 1);
        self.colormap.sample((i as f64 + 0.5) / TABLE_SIZE as f64)
    }
}

/// sRGB-encoded component (0–255) to linear light (0–1), as glTF's `COLOR_0` and GPUs
/// want.
pub fn srgb_to_linear(c: u8) -> f32 {
    let c = c as f32 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn maps_hit_their_end_stops_and_diverging_maps_are_neutral_at_zero() {
        // The published end colours (RdBu: ColorBrewer's #053061 and #67001f).
        let ends = [
            (Colormap::CoolWarm, [59, 76, 192], [180, 4, 38]),
            (Colormap::RdBu, [5, 48, 97], [103, 0, 31]),
            (Colormap::Viridis, [68, 1, 84], [253, 231, 37]),
            (Colormap::Turbo, [48, 18, 59], [122, 4, 3]),
            (Colormap::Grey, [0, 0, 0], [255, 255, 255]),
        ];
        // Within 1/255: the crate evaluates in f32 and truncates.
        let miss = |a: [u8; 3], b: [u8; 3]| (0..3).map(|k| a[k].abs_diff(b[k])).max().unwrap();
        for (m, lo, hi) in ends {
            let (a, b) = (m.sample(0.0), m.sample(1.0));
            assert!(miss(a, lo) <= 1 && miss(b, hi) <= 1, "{m:?}: {a:?} … {b:?}");
        }
        // RdBu's middle is near ColorBrewer's #f7f7f7 (d3 smooths through its neighbours).
        let mid = Colormap::RdBu.sample(0.5);
        assert!(mid.iter().all(|&x| (235..=248).contains(&x)), "{mid:?}");
        let s = ColourScale::new(Colormap::CoolWarm, -2.0, 2.0);
        let c = s.colour(0.0);
        assert!(c.iter().all(|&x| (210..=235).contains(&x)), "{c:?}");
        assert_eq!(s.colour(f64::NAN), NAN_COLOUR);
    }

    #[test]
    fn the_tables_are_the_published_ones_and_nan_stands_apart() {
        // Entries 0, 64, 128, 192 and 255 of Google's Turbo and matplotlib's viridis.
        let t = Colormap::Turbo.table(TABLE_SIZE);
        assert_eq!(
            [t[0], t[64], t[128], t[192], t[255]],
            [
                [48, 18, 59],
                [40, 188, 235],
                [164, 252, 60],
                [251, 126, 33],
                [122, 4, 3]
            ]
        );
        // Matplotlib's viridis entries 0, 64, 128, 192, 255; the crate's spline through
        // the same table (sampled at the bins' centres) is within 2/255 of each.
        let v = Colormap::Viridis.table(TABLE_SIZE);
        let published = [
            (0, [68, 1, 84]),
            (64, [59, 82, 139]),
            (128, [33, 145, 140]),
            (192, [94, 201, 98]),
            (255, [253, 231, 37]),
        ];
        for (i, c) in published {
            let miss = (0..3).map(|k| (v[i][k] as i32 - c[k]).abs()).max().unwrap();
            assert!(miss <= 2, "viridis[{i}] = {:?}, published {c:?}", v[i]);
        }
        // The undefined colour is far from every map's every entry.
        for m in Colormap::ALL {
            for c in m.table(TABLE_SIZE) {
                let d: f64 = (0..3)
                    .map(|k| (c[k] as f64 - NAN_COLOUR[k] as f64).powi(2))
                    .sum::<f64>()
                    .sqrt();
                assert!(d > 100.0, "{m:?} {c:?}");
            }
        }
    }

    #[test]
    fn the_symmetric_log_scale_is_linear_near_zero_and_logarithmic_beyond() {
        let s = ColourScale::new(Colormap::CoolWarm, -100.0, 100.0)
            .with_mode(ScaleMode::SymLog { threshold: 1.0 });
        assert_eq!(s.normalise(0.0), 0.5);
        assert_eq!(s.normalise(-100.0), 0.0);
        assert_eq!(s.normalise(100.0), 1.0);
        // ln(1 + 1) / ln(1 + 100) of the half-range at the threshold: far more than the
        // linear 1 %.
        let t = s.normalise(1.0) - 0.5;
        assert!((t - 0.5 * 2f64.ln() / 101f64.ln()).abs() < 1e-12, "{t}");
        // Odd about zero, monotone.
        assert!((s.normalise(-7.0) - (1.0 - s.normalise(7.0))).abs() < 1e-12);
        let ticks = s.ticks(6);
        assert!(ticks.contains(&0.0) && ticks.contains(&100.0) && ticks.contains(&-100.0));
        for w in ticks.windows(2) {
            assert!(
                s.normalise(w[1]) - s.normalise(w[0]) >= 1.0 / 7.0 - 1e-12,
                "{ticks:?}"
            );
        }
        // The median magnitude as threshold.
        let v = [-3.0, -1.0, 0.5, 2.0, 40.0];
        assert_eq!(
            ScaleMode::symlog_for(&v),
            ScaleMode::SymLog { threshold: 2.0 }
        );
    }

    #[test]
    fn the_equalised_scale_gives_each_colour_as_many_values() {
        // A heavy tail: 1000 values, x³ for x evenly in [−1, 1], and two outliers.
        let mut v: Vec<f64> = (0..1000)
            .map(|i| (i as f64 / 999.0 * 2.0 - 1.0).powi(3))
            .collect();
        v.extend([-40.0, 90.0]);
        let mode = ScaleMode::equalised_for(&v);
        let s = ColourScale::new(Colormap::Viridis, -40.0, 90.0).with_mode(mode);
        assert_eq!(s.normalise(-40.0), 0.0);
        assert_eq!(s.normalise(90.0), 1.0);
        // Each tenth of the bar holds a tenth of the values (to one value per 32-quantile
        // interval of interpolation), where the linear scale puts nearly all in one tenth.
        let mut bins = [0usize; 10];
        for &x in &v {
            bins[((s.normalise(x) * 10.0) as usize).min(9)] += 1;
        }
        for b in bins {
            assert!((95..=106).contains(&b), "{bins:?}");
        }
        // Monotone, continuous between knots, mirrored by value_at.
        let mut last = f64::NEG_INFINITY;
        for i in 0..=2000 {
            let x = -45.0 + 140.0 * i as f64 / 2000.0;
            let t = s.normalise(x);
            assert!(t >= last, "{x}");
            last = t;
        }
        for t in [0.1, 0.37, 0.5, 0.93] {
            assert!((s.normalise(s.value_at(t)) - t).abs() < 1e-9);
        }
        // Ticks are increasing, inside the range, and at least half a step apart on the bar.
        let ticks = s.ticks(6);
        assert!(ticks.len() >= 5, "{ticks:?}");
        for w in ticks.windows(2) {
            assert!(
                s.normalise(w[1]) - s.normalise(w[0]) >= 1.0 / 12.0 - 1e-12,
                "{ticks:?}"
            );
        }
        assert!(ticks.contains(&0.0), "{ticks:?}");
        // A value many faces share sits in the middle of its run of knots; a constant field
        // is mid-bar.
        let flat: Vec<f64> = (0..100)
            .map(|i| if i < 50 { 0.0 } else { i as f64 })
            .collect();
        let f = ColourScale::new(Colormap::Viridis, -1.0, 99.0)
            .with_mode(ScaleMode::equalised_for(&flat));
        assert!(
            (f.normalise(0.0) - 0.25).abs() < 0.03,
            "{}",
            f.normalise(0.0)
        );
        let c = ScaleMode::equalised_for(&[2.0; 7]);
        assert_eq!(
            ColourScale::new(Colormap::Viridis, 1.0, 3.0)
                .with_mode(c)
                .normalise(2.0),
            0.5
        );
        assert_eq!(ScaleMode::equalised_for(&[f64::NAN]), ScaleMode::Linear);
    }

    #[test]
    fn percentiles_and_symmetric_ranges() {
        let v: Vec<f64> = (0..=100).map(|i| i as f64).chain([f64::NAN]).collect();
        assert_eq!(percentile(&v, 1.0), 1.0);
        assert_eq!(percentile(&v, 99.0), 99.0);
        // All of one sign: symmetric is not applied (it would waste half the map).
        assert_eq!(range(&v, RangeMode::MinMax, true), (0.0, 100.0));
        // Both signs, each at least 5 %: symmetric.
        let w: Vec<f64> = (-10..=100).map(|i| i as f64).collect();
        assert_eq!(range(&w, RangeMode::MinMax, true), (-100.0, 100.0));
        // 4 of 104 negative (under 5 %): not symmetric.
        let x: Vec<f64> = (-4..=100).map(|i| i as f64).collect();
        assert_eq!(range(&x, RangeMode::MinMax, true), (-4.0, 100.0));
        let (lo, hi) = range(&[3.0; 5], RangeMode::MinMax, false);
        assert!(lo < 3.0 && hi > 3.0);
        assert_eq!(ticks(-1.0, 1.0, 4), vec![-1.0, -0.5, 0.0, 0.5, 1.0]);
    }

    #[test]
    fn out_of_range_colours() {
        let mut s = ColourScale::new(Colormap::Viridis, 0.0, 1.0);
        assert_eq!(s.colour(-5.0), Colormap::Viridis.sample(0.5 / 256.0));
        s.below = Some([0, 0, 255]);
        s.above = Some([255, 0, 255]);
        assert_eq!(s.colour(-5.0), [0, 0, 255]);
        assert_eq!(s.colour(5.0), [255, 0, 255]);
        assert!((srgb_to_linear(255) - 1.0).abs() < 1e-6);
        assert!((srgb_to_linear(188) - 0.5029).abs() < 1e-3);
    }
}
