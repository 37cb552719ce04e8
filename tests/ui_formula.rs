//! File ▸ New surface from formula, driven as a user drives it: the menu, a formula typed
//! into the field (a broken one first, checked as it is typed), Create, and the surface
//! with its exact curvature and invariants; the gallery's genus-2 surface on the lattice
//! for the README.
#![cfg(feature = "gui")]

mod common;
mod viewer;

use eframe::egui::{Key, Modifiers};
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use viewer::*;
use zweibein::app::worker::Source;
use zweibein::app::{App, Command, Quantity};
use zweibein::generate::formula::{Spec, DEFAULT_BOX};
use zweibein::generate::BuiltIn;
use zweibein::gravity::Method;
use zweibein::progress::Stage;

/// Clicks the menu or combo box `menu`, then its entry `entry` (a popup opens over a few
/// frames).
fn choose(h: &mut Harness<'_, App>, menu: &str, entry: &str) {
    h.get_by_label(menu).click();
    for _ in 0..3 {
        h.step();
    }
    h.get_by_label(entry).click();
    h.step();
    h.step();
}

/// Opens File ▸ New surface from formula.
fn open_window(h: &mut Harness<'_, App>) {
    choose(h, "File", "New surface from formula…");
    assert!(h.state().formula.open);
}

/// Replaces the text of the field labelled `label` with `text`, as typed.
fn retype(h: &mut Harness<'_, App>, label: &str, text: &str) {
    h.get_by_label(label).click();
    h.step();
    h.key_press_modifiers(Modifiers::COMMAND, Key::A);
    h.step();
    h.get_by_label(label).type_text(text);
    h.step();
    h.step();
}

#[test]
fn a_typed_height_field_is_checked_as_typed_then_made_with_its_exact_curvature() {
    let mut h = harness(Source::Builtin(BuiltIn::Plane, 8), false).unwrap();
    settle(&mut h, computed);
    open_window(&mut h);
    h.get_by_label("Height field z = f(x, y)").click();
    h.step();
    h.step();

    // A formula with a dangling operator: the place is named and Create is refused.
    retype(&mut h, "z =", "x*y - x^2/2 +");
    h.get_by_label_contains("at character");
    assert!(h.state().formula.spec.problems(64).len() == 1);
    h.get_by_label("Create").click();
    h.step();
    h.step();
    assert!(h.state().commands.is_empty() && !h.state().busy());
    assert!(h
        .state()
        .doc
        .as_ref()
        .unwrap()
        .loaded
        .name
        .contains("plane"));

    // Mended, at 40 samples per side: Create makes it.
    retype(&mut h, "z =", "x*y - x^2/2");
    assert!(h.query_by_label_contains("at character").is_none());
    h.state_mut().formula.resolution = 40;
    h.step();
    h.get_by_label_contains("samples per side (1521 quads)");
    h.get_by_label("Create").click();
    settle_on(&mut h, "z = x*y - x^2/2");

    let app = h.state();
    let doc = app.doc.as_ref().unwrap();
    assert_eq!(doc.loaded.mesh.faces.len(), 39 * 39);
    // z = xy − x²/2: f_xx = −1, f_yy = 0, f_xy = 1, so K = −1 / (1 + (y − x)² + x²)².
    let exact = doc
        .loaded
        .exact
        .as_ref()
        .expect("a formula has its exact K");
    for (p, k) in doc.loaded.mesh.positions.iter().zip(exact.iter()) {
        let w = 1.0 + (p.y - p.x).powi(2) + p.x * p.x;
        assert!((k + 1.0 / (w * w)).abs() < 1e-12, "K = {k} at {p}");
        assert!((p.z - (p.x * p.y - p.x * p.x / 2.0)).abs() < 1e-15);
    }
    // Every method's result beside the exact one, and the invariants of this open sheet.
    let results = app.results().unwrap();
    assert!(results.curvature.contains_key(&Method::Exact));
    assert!(results.curvature.contains_key(&Method::Holonomy));
    h.get_by_label_contains("χ = V − E + F = 1");
    h.get_by_label_contains("With a boundary");
}

#[test]
fn the_genus_two_preset_on_the_lattice_with_its_invariants() {
    let Some(mut h) = harness(Source::Builtin(BuiltIn::Plane, 8), true) else {
        return;
    };
    settle(&mut h, computed);
    open_window(&mut h);
    choose(&mut h, "Preset", "Genus 2");
    assert!(h.state().formula.spec.texts()[0].contains("(x - 1)^2"));
    h.get_by_label("Create").click();
    settle_on(&mut h, "0.01 = 0 in");
    {
        let app = h.state();
        let doc = app.doc.as_ref().unwrap();
        assert!(doc.loaded.topology.is_closed());
        assert_eq!(doc.loaded.topology.euler_characteristic(), -2);
        let integral = doc.loaded.exact_integral.unwrap() / std::f64::consts::TAU;
        assert!((integral + 2.0).abs() < 0.05, "{integral}");
    }
    // The consistent method's K on the lattice's irregular quads.
    h.state_mut().settings.method = Method::Holonomy2;
    h.state_mut().settings.quantity = Quantity::K;
    h.state_mut().settings.show_level_plot = false;
    // Thousands of irregular lattice vertices: their marks would hide the colours.
    h.state_mut().settings.show_clashes = false;
    h.state_mut().commands.push(Command::ResetView);
    h.step();
    h.state_mut().camera.yaw = 0.35;
    h.state_mut().camera.pitch = 0.75;
    h.state_mut().camera.distance *= 1.1;
    h.step();
    h.step();
    h.get_by_label_contains("χ = V − E + F = -2");
    h.get_by_label_contains("Σ_v Φ_v / 2π = -2.000000000");
    h.get_by_label_contains("Closed: Gauss–Bonnet");
    save(&mut h, "formula-genus2-lattice");
}

#[test]
fn a_non_manifold_lattice_surface_opens_repaired_with_its_exact_curvature() {
    // Two overlapping spheres meet in a circle the lattice makes non-manifold.
    let spec = Spec::Implicit {
        phi: "(x^2+y^2+z^2-1)*((x-1.1)^2+y^2+z^2-0.2)".into(),
        bbox: DEFAULT_BOX,
    };
    let mut h = harness(Source::Formula(Box::new(spec), 24), false).unwrap();
    settle(&mut h, computed);
    let app = h.state();
    let doc = app.doc.as_ref().expect("it opens");
    let repairs = doc.loaded.repairs.as_ref().unwrap();
    assert!(
        !repairs.is_empty(),
        "the lattice's non-manifold places are repaired"
    );
    let exact = doc.loaded.exact.as_ref().unwrap();
    assert_eq!(exact.len(), doc.loaded.mesh.positions.len());
    // On the two spheres, away from their crossing, K is 1 and 1 / 0.2.
    let near = |k: f64, want: f64| (k - want).abs() < 1e-9 * want;
    let on_spheres = exact
        .iter()
        .filter(|&&k| near(k, 1.0) || near(k, 5.0))
        .count();
    assert!(
        on_spheres * 10 > 9 * exact.len(),
        "{on_spheres} of {}",
        exact.len()
    );
}

#[test]
fn a_big_lattice_shows_its_sampling_and_cancel_stops_it() {
    let mut h = harness(Source::Builtin(BuiltIn::Plane, 8), false).unwrap();
    settle(&mut h, computed);
    // The largest lattice of a gyroid: millions of quads, far longer than this test waits
    // for unless the cancel stops it.
    let gyroid = Spec::Implicit {
        phi: "sin(10*x)*cos(10*y) + sin(10*y)*cos(10*z) + sin(10*z)*cos(10*x)".into(),
        bbox: DEFAULT_BOX,
    };
    h.state_mut()
        .commands
        .push(Command::OpenFormula(Box::new(gyroid), 512));
    // The sampling reports its progress (the panel's bar), then the panel's Cancel.
    let start = std::time::Instant::now();
    let sampled = |h: &Harness<'_, App>| {
        let status = h.state().worker.status();
        status.stages.get(&Stage::Sampling).copied().unwrap_or(0.0)
    };
    while sampled(&h) == 0.0 {
        h.step();
        assert!(
            start.elapsed().as_secs() < 60,
            "no sampling progress reported"
        );
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    h.step();
    let at_cancel = sampled(&h);
    assert!(at_cancel < 1.0, "{at_cancel}");
    h.get_by_label("Cancel").click();
    settle(&mut h, |a| {
        a.messages.iter().any(|m| m.contains("loading cancelled"))
    });
    // Stopped inside the sampling, not after it: its last report is short of the end.
    let last = sampled(&h);
    assert!(last < 1.0, "the sampling ran to {last}");
    let doc = h.state().doc.as_ref().unwrap();
    assert!(doc.loaded.name.contains("plane"), "{}", doc.loaded.name);
}
