//! The colour bar's ticks: nice values over a range and their shortest distinct labels.

/// "Nice" tick values covering [lo, hi], about `count` of them (1, 2 or 5 × 10^k steps).
pub fn ticks(lo: f64, hi: f64, count: usize) -> Vec<f64> {
    if !(hi > lo) || count == 0 {
        return vec![lo];
    }
    let raw = (hi - lo) / count as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|i| i as f64 * step).collect()
}

/// Labels for the colour bar's ticks: as few digits as keep every label distinct and within
/// a thousandth of the ticks' spacing of its tick (a narrow range such as the sphere's
/// 2.0008 … 2.0010 needs five decimals, a wide one none); exponent notation for magnitudes
/// from 10⁴ or under 10⁻³.
pub fn format_ticks(ticks: &[f64]) -> Vec<String> {
    let one = |t: f64, digits: usize| -> String {
        if t == 0.0 {
            "0".into()
        } else if t.abs() >= 1e4 || t.abs() < 1e-3 {
            format!("{t:.digits$e}", digits = digits.min(6))
        } else {
            let s = format!("{t:.digits$}");
            if s.contains('.') {
                s.trim_end_matches('0').trim_end_matches('.').to_string()
            } else {
                s
            }
        }
    };
    let gap = ticks
        .windows(2)
        .map(|w| (w[1] - w[0]).abs())
        .fold(f64::INFINITY, f64::min);
    let tolerance = if gap.is_finite() {
        1e-3 * gap
    } else {
        1e-6 * ticks.first().map_or(1.0, |t| t.abs())
    };
    let mut labels = Vec::new();
    for digits in 0..=12 {
        labels = ticks.iter().map(|&t| one(t, digits)).collect();
        let mut sorted = labels.clone();
        sorted.sort();
        sorted.dedup();
        let close = labels
            .iter()
            .zip(ticks)
            .all(|(l, t)| l.parse::<f64>().is_ok_and(|x| (x - t).abs() <= tolerance));
        if sorted.len() == labels.len() && close {
            break;
        }
    }
    labels
}

#[cfg(test)]
mod tests {
    use super::format_ticks;

    #[test]
    fn tick_labels_are_distinct_and_short() {
        assert_eq!(
            format_ticks(&[2.0008, 2.00085, 2.0009, 2.001]),
            ["2.0008", "2.00085", "2.0009", "2.001"]
        );
        assert_eq!(
            format_ticks(&[-20.0, 0.0, 0.5, 20.0]),
            ["-20", "0", "0.5", "20"]
        );
        assert_eq!(format_ticks(&[1e-4, 2e-4]), ["1e-4", "2e-4"]);
        assert_eq!(format_ticks(&[1.5e5, 1.55e5]), ["1.50e5", "1.55e5"]);
        assert_eq!(format_ticks(&[-100.0, 0.0, 100.0]), ["-100", "0", "100"]);
    }
}
