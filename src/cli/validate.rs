//! `zweibein validate`: accuracy against exact curvature, regular and irregular families.

use anyhow::Result;

use zweibein::generate::Surface;
use zweibein::gravity::Method;
use zweibein::pipeline::Options;
use zweibein::validate;

/// The surfaces and resolutions of the accuracy table.
pub fn validation_cases() -> Vec<(Surface, Surface, f64)> {
    use zweibein::generate::{cube_sphere, peaks, torus};
    vec![
        (cube_sphere(32), cube_sphere(64), 2.0),
        (torus(2.0, 1.0, 96, 48), torus(2.0, 1.0, 192, 96), 2.0),
        // The paper's N = 40 000 and 250 000 samples; spacing ratio 499/199.
        (peaks(200), peaks(500), 499.0 / 199.0),
    ]
}

pub(crate) fn validate_families(seed: u64, max_faces: usize, json: bool) -> Result<()> {
    let methods = validate::COMPARED;
    let mut results = Vec::new();
    for family in validate::families(seed, max_faces) {
        results.push(validate::run_family(&family, &methods)?);
    }
    if json {
        let v: Vec<_> = results
            .iter()
            .map(|r| {
                serde_json::json!({
                    "family": r.name,
                    "irregular": r.irregular,
                    "rows": r.rows,
                    "orders": methods.iter().zip(&r.orders)
                        .map(|(m, o)| (m.name(), *o))
                        .collect::<std::collections::BTreeMap<_, _>>(),
                })
            })
            .collect();
        println!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(());
    }
    println!("Relative RMS of K_f − K̄_f over the defined faces (RMS error / RMS exact K); bold: best in the row. Order: least-squares slope of log(error) against log(h), h ∝ 1/√faces.\n");
    print!("{}", validate::markdown(&results, &methods));
    Ok(())
}

pub(crate) fn validate_all(json: bool) -> Result<()> {
    let methods = [Method::Paper, Method::Holonomy, Method::QuadAngleDefect];
    let mut rows = Vec::new();
    for (coarse, fine, ratio) in validation_cases() {
        for method in methods {
            let a = validate::accuracy(&coarse, method, Options::default())?;
            let b = validate::accuracy(&fine, method, Options::default())?;
            let order = validate::order(a.rms_k_error, b.rms_k_error, ratio);
            rows.push((a, b, order));
        }
    }
    if json {
        let v: Vec<_> = rows
            .iter()
            .map(|(a, b, o)| serde_json::json!({"coarse": a, "fine": b, "order": o}))
            .collect();
        println!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(());
    }
    println!("Accuracy against exact Gaussian curvature (K̄_f = mean of the exact K at a face's corners).");
    println!("RMS and max of K_f − K̄_f over the faces where the method is defined; order = log of the RMS ratio / log of the spacing ratio.\n");
    println!(
        "| surface | faces | method | defined | mean R | RMS(K−K̄) | max abs error | Σ Φ_v / 2π | order |"
    );
    println!("|---|---:|---|---:|---:|---:|---:|---:|---:|");
    for (a, b, order) in &rows {
        for (i, x) in [a, b].into_iter().enumerate() {
            let total = x
                .total_over_2pi
                .map_or("–".to_string(), |t| format!("{t:.9}"));
            let ord = if i == 1 {
                format!("{order:.2}")
            } else {
                String::new()
            };
            println!(
                "| {} | {} | {} | {} | {:.6} | {:.3e} | {:.3e} | {} | {} |",
                x.surface,
                x.faces,
                x.method.name(),
                x.defined_faces,
                x.mean_r,
                x.rms_k_error,
                x.max_k_error,
                total,
                ord
            );
        }
    }
    Ok(())
}
