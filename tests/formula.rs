//! The formula gallery (issue 18): every preset's exact curvature against its closed form,
//! the lattice surfaces' topology and Gauss–Bonnet, and the checks the viewer's dialog
//! shows while the user types.

use glam::DVec3;
use zweibein::generate::formula::{presets, Field, Preset, Spec};
use zweibein::gravity::invariants::{exact_integral, Invariants};
use zweibein::gravity::Method;
use zweibein::pipeline::{Options, Pipeline};
use zweibein::progress::Silent;
use zweibein::topology::Topology;

fn preset(name: &str) -> Preset {
    presets()
        .into_iter()
        .find(|p| p.name == name)
        .unwrap_or_else(|| panic!("no preset {name}"))
}

/// The preset's surface at `resolution`, checked against `k(position, vertex index)` at
/// every vertex: `|K − k| ≤ 1e-12 max(1, |k|)`.
fn exact_matches(name: &str, resolution: usize, k: impl Fn(DVec3, usize) -> f64) {
    let p = preset(name);
    assert!(p.spec.problems(resolution).is_empty(), "{name}");
    let s = p.spec.generate(resolution).unwrap();
    assert!(!s.mesh.faces.is_empty(), "{name}");
    if let Some(n) = p.spec.faces(resolution) {
        assert_eq!(s.mesh.faces.len(), n, "{name}: the face count announced");
    }
    for (i, (&pos, &got)) in s.mesh.positions.iter().zip(&s.exact_gaussian).enumerate() {
        let want = k(pos, i);
        assert!(
            (got - want).abs() <= 1e-12 * want.abs().max(1.0),
            "{name}: vertex {i} at {pos}: K = {got}, closed form {want}"
        );
    }
}

#[test]
fn every_presets_exact_curvature_is_its_closed_form() {
    exact_matches("Sphere", 24, |_, _| 1.0);
    exact_matches("Ellipsoid", 32, |p, _| {
        let (a2, b2, c2) = (1.44, 1.0, 0.36);
        let s = p.x * p.x / (a2 * a2) + p.y * p.y / (b2 * b2) + p.z * p.z / (c2 * c2);
        1.0 / (a2 * b2 * c2 * s * s)
    });
    // Torus R = 2, r = 0.8: K = cos v / (r (R + r cos v)) = (ρ − R) / (r² ρ).
    exact_matches("Torus", 32, |p, _| {
        let rho = p.x.hypot(p.y);
        (rho - 2.0) / (0.64 * rho)
    });
    // Enneper: the samples' (u, v) from the grid, vertex j·m + i.
    let m = 33;
    exact_matches("Enneper's surface", m, |_, i| {
        let at = |k: usize| -1.5 + 3.0 * k as f64 / (m - 1) as f64;
        let (u, v) = (at(i % m), at(i / m));
        -4.0 / (1.0 + u * u + v * v).powi(4)
    });
    exact_matches("Monkey saddle", 33, |p, _| {
        let r2 = p.x * p.x + p.y * p.y;
        -36.0 * r2 / (1.0 + 9.0 * r2 * r2).powi(2)
    });
    exact_matches("Catenoid", 33, |p, _| -1.0 / p.z.cosh().powi(4));
    // Helicoid of pitch c = 0.5: v is the distance from the axis.
    exact_matches("Helicoid", 33, |p, _| {
        let v2 = p.x * p.x + p.y * p.y;
        -0.25 / (0.25 + v2).powi(2)
    });
    // z = exp(−r²/s): the derivatives by hand.
    exact_matches("Gaussian bump", 33, |p, _| {
        let s = 0.3;
        let f = (-(p.x * p.x + p.y * p.y) / s).exp();
        let (fx, fy) = (-2.0 * p.x / s * f, -2.0 * p.y / s * f);
        let fxx = (4.0 * p.x * p.x / (s * s) - 2.0 / s) * f;
        let fyy = (4.0 * p.y * p.y / (s * s) - 2.0 / s) * f;
        let fxy = 4.0 * p.x * p.y / (s * s) * f;
        (fxx * fyy - fxy * fxy) / (1.0 + fx * fx + fy * fy).powi(2)
    });
}

#[test]
fn the_papers_peaks_preset_is_the_built_in_peaks() {
    let from_formula = preset("The paper's peaks").spec.generate(41).unwrap();
    let built_in = zweibein::generate::peaks(41);
    assert_eq!(from_formula.mesh.faces, built_in.mesh.faces);
    for (a, b) in from_formula
        .mesh
        .positions
        .iter()
        .zip(&built_in.mesh.positions)
    {
        assert!((*a - *b).length() < 1e-12, "{a} vs {b}");
    }
    for (a, b) in from_formula
        .exact_gaussian
        .iter()
        .zip(&built_in.exact_gaussian)
    {
        assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0), "{a} vs {b}");
    }
}

/// χ, the holonomy total and the exact integral of a closed preset.
fn closed_invariants(name: &str, resolution: usize) -> Invariants {
    let s = preset(name).spec.generate(resolution).unwrap();
    let topo = Topology::build(&s.mesh).unwrap();
    let integral = exact_integral(&topo, &s.mesh.positions, &s.exact_gaussian, &Silent).unwrap();
    let mut pipeline = Pipeline::new(s.mesh.clone());
    let options = Options {
        method: Method::Holonomy,
        ..Options::default()
    };
    let out = pipeline.run(options, &Silent).unwrap();
    Invariants::of(&topo, Some(&out.curvature), Some(integral))
}

#[test]
fn the_lattice_presets_are_closed_with_their_euler_characteristic() {
    for (name, resolution, chi) in [("Sphere", 24, 2), ("Ellipsoid", 32, 2), ("Genus 2", 96, -2)] {
        let inv = closed_invariants(name, resolution);
        assert!(inv.closed, "{name}");
        assert_eq!(inv.euler, chi, "{name}");
        // The holonomy's total is χ exactly (to rounding) on a closed mesh.
        let total = inv.holonomy_over_2pi.unwrap();
        assert!((total - chi as f64).abs() < 1e-9, "{name}: {total}");
        // The exact K integrated over the dual cells approaches 2πχ (Gauss–Bonnet).
        let integral = inv.exact_over_2pi.unwrap();
        assert!(
            (integral - chi as f64).abs() < 0.05,
            "{name}: ∫K/2π = {integral}"
        );
    }
}

#[test]
fn the_exact_integral_converges_to_gauss_bonnet() {
    // Torus (χ = 0): second order in the spacing, 4× finer gives about 16× less.
    let torus = |n| closed_invariants("Torus", n).exact_over_2pi.unwrap();
    let (coarse, fine) = (torus(16), torus(64));
    assert!(fine.abs() < coarse.abs() / 8.0, "{coarse} {fine}");
    // Ellipsoid (χ = 2) on the lattice.
    let ellipsoid = |n| closed_invariants("Ellipsoid", n).exact_over_2pi.unwrap() - 2.0;
    let (coarse, fine) = (ellipsoid(16), ellipsoid(64));
    assert!(fine.abs() < 0.5 * coarse.abs(), "{coarse} {fine}");
}

#[test]
fn the_dialogs_checks_name_the_field_and_the_place() {
    let spec = Spec::Parametric {
        r: ["cos(u)".into(), "sin(u) +* v".into(), "v".into()],
        domain: [0.0, 1.0, 2.0, 1.0],
        periodic: Default::default(),
    };
    let problems = spec.problems(2);
    let fields: Vec<Field> = problems.iter().map(|p| p.0).collect();
    assert_eq!(
        fields,
        vec![Field::Text(1), Field::Domain, Field::Resolution],
        "{problems:?}"
    );
    assert!(
        problems[0].1.contains("at character 9"),
        "{}",
        problems[0].1
    );
    assert!(problems[2].1.contains("3 to 4096"), "{}", problems[2].1);
    // A name the kind does not know: z in a height field.
    let spec = Spec::Height {
        f: "x + z".into(),
        domain: [-1.0, 1.0, -1.0, 1.0],
    };
    let problems = spec.problems(10);
    assert_eq!(problems.len(), 1, "{problems:?}");
    assert!(problems[0].1.contains('z'), "{}", problems[0].1);
    // A division by zero shows only when sampled, and names the point.
    let spec = Spec::Height {
        f: "1 / x".into(),
        domain: [-1.0, 1.0, -1.0, 1.0],
    };
    assert!(spec.problems(11).is_empty());
    let e = spec.generate(11).unwrap_err().to_string();
    assert!(e.contains("not finite") && e.contains("(0, "), "{e}");
    // Every preset is valid as given.
    for p in presets() {
        assert!(p.spec.problems(p.resolution).is_empty(), "{}", p.name);
    }
}

/// Records the sampling's reports; cancels once it has been asked `cancel_after` times.
struct Watch {
    asked: std::sync::atomic::AtomicUsize,
    cancel_after: usize,
    reports: std::sync::Mutex<Vec<f64>>,
}

impl Watch {
    fn new(cancel_after: usize) -> Self {
        Watch {
            asked: Default::default(),
            cancel_after,
            reports: Default::default(),
        }
    }
}

impl zweibein::progress::Progress for Watch {
    fn report(&self, stage: zweibein::progress::Stage, fraction: f64) {
        assert_eq!(stage, zweibein::progress::Stage::Sampling);
        self.reports.lock().unwrap().push(fraction);
    }
    fn cancelled(&self) -> bool {
        let n = self
            .asked
            .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        n >= self.cancel_after
    }
}

#[test]
fn sampling_reports_its_progress_and_stops_when_cancelled() {
    use zweibein::generate::formula::SurfaceError;
    let specs = [
        (preset("Gaussian bump").spec, 400),
        (preset("Torus").spec, 400),
        (preset("Genus 2").spec, 160),
    ];
    for (spec, resolution) in specs {
        // Left to run: the reports stay in [0, 1] and end at 1; the surface is the one
        // generated without a watcher.
        let watch = Watch::new(usize::MAX);
        let s = spec.generate_with(resolution, &watch).unwrap();
        let alone = spec.generate(resolution).unwrap();
        assert_eq!(s.mesh.positions, alone.mesh.positions, "{spec:?}");
        assert_eq!(s.mesh.faces, alone.mesh.faces, "{spec:?}");
        assert_eq!(s.exact_gaussian, alone.exact_gaussian, "{spec:?}");
        let reports = watch.reports.lock().unwrap().clone();
        assert!(reports.len() >= 100, "{spec:?}: {} reports", reports.len());
        assert!(reports.iter().all(|f| (0.0..=1.0).contains(f)), "{spec:?}");
        assert_eq!(reports.iter().cloned().fold(0.0, f64::max), 1.0, "{spec:?}");
        // Cancelled once 20 pieces (rows or slabs, of 160 to 400) have started: it stops,
        // finishing at most the pieces already under way (one per thread).
        let watch = Watch::new(20);
        let e = spec.generate_with(resolution, &watch).unwrap_err();
        assert_eq!(e, SurfaceError::Cancelled, "{spec:?}");
        let done = watch.reports.lock().unwrap().len();
        let threads = rayon::current_num_threads();
        assert!(done <= 20 + threads, "{spec:?}: {done} pieces done");
    }
}
