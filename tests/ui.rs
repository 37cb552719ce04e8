//! The viewer driven through egui_kittest: real app state, clicks, the worker thread.
//! Tests that render need a wgpu adapter (lavapipe in CI); where none exists they print a
//! notice and return. `UPDATE_SCREENSHOTS=1` writes the README's pictures to screenshots/.
#![cfg(feature = "gui")]

mod common;
mod viewer;

use std::time::{Duration, Instant};

use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use viewer::*;
use zweibein::app::worker::Source;
use zweibein::app::{App, Command, Quantity, RangeChoice};
use zweibein::colour::Colormap;
use zweibein::generate::BuiltIn;
use zweibein::gravity::{Method, Orientation, Solver};

#[test]
fn load_pick_seed_orientation_colormap_range() {
    let mut h = harness(Source::Builtin(BuiltIn::Sphere, 12), false).unwrap();
    settle(&mut h, computed);
    {
        let app = h.state();
        let doc = app.doc.as_ref().unwrap();
        assert_eq!(doc.loaded.mesh.faces.len(), 6 * 144);
        let r = app.results().unwrap();
        let total = r.curvature[&Method::Holonomy]
            .summary()
            .total_over_2pi
            .unwrap();
        assert!((total - 2.0).abs() < 1e-9, "{total}");
        assert_eq!(r.labelling.seeds[0].index(), 0);
        assert!(app.values().iter().all(|v| v.is_finite()));
    }

    // Pick the face under the centre of the view through the picking API; make it the seed.
    let face = h
        .state()
        .pick_at([0.0, 0.0], 1.5)
        .expect("the sphere fills the centre");
    h.state_mut().commands.push(Command::Pick(Some(face)));
    h.step();
    assert_eq!(h.state().picked, Some(face));
    h.step();
    h.get_by_label("use picked").click();
    h.step();
    settle(&mut h, |a| {
        a.results()
            .is_some_and(|r| r.labelling.seeds[0].index() == face)
    });
    let cells = h.state().results().unwrap().labelling.cells.clone();
    assert_eq!((cells[face].n1, cells[face].n2), (1, 1));

    // Switch the orientation with the radio button.
    h.get_by_label("clockwise").click();
    h.step();
    settle(&mut h, |a| {
        a.results()
            .is_some_and(|r| r.labelling.orientation == Orientation::Clockwise)
    });
    assert_eq!(h.state().settings.orientation, Orientation::Clockwise);

    // The labelling view: colour by n1.
    h.state_mut().settings.quantity = Quantity::N1;
    h.step();
    h.step();
    let v = h.state().values().to_vec();
    let labels = &h.state().results().unwrap().labelling.cells;
    assert!(v.iter().zip(labels.iter()).all(|(x, l)| *x == l.n1 as f64));

    // Colormap through its combo box.
    h.get_by_label("colormap").click();
    h.step();
    h.step();
    h.get_by_label("viridis").click();
    h.step();
    h.step();
    assert_eq!(h.state().settings.colormap, Colormap::Viridis);

    // Range: min–max for labels, then a manual one, then a locked one survives a change.
    h.state_mut().settings.range = RangeChoice::MinMax;
    h.state_mut().settings.quantity = Quantity::R;
    h.step();
    h.step();
    let (lo, hi) = h.state().range;
    let vals: Vec<f64> = h
        .state()
        .values()
        .iter()
        .copied()
        .filter(|x| x.is_finite())
        .collect();
    // The sphere's R is positive everywhere: "symmetric" does not apply (issue 14: it
    // would make the sphere one colour), the range is the values' own extent.
    assert!(!zweibein::colour::both_signs(&vals));
    let min = vals.iter().copied().fold(f64::INFINITY, f64::min);
    let max = vals.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    assert_eq!((lo, hi), (min, max), "min-max, not made symmetric");
    h.get_by_label("manual").click();
    h.step();
    h.state_mut().settings.manual = [-3.0, 5.0];
    h.state_mut().settings.symmetric = false;
    h.step();
    h.step();
    let r = h.state().auto_range();
    assert_eq!(r, (-3.0, 5.0));
    h.state_mut().range = r;
    h.state_mut().settings.lock_range = true;
    h.state_mut().settings.method = Method::Paper;
    h.step();
    h.step();
    assert_eq!(h.state().range, (-3.0, 5.0));
    let scale = h.state().scale();
    assert_eq!((scale.min, scale.max), (-3.0, 5.0));
}

#[test]
fn file_export_writes_a_glb_of_the_view() {
    let mut h = harness(Source::Builtin(BuiltIn::Torus, 8), false).unwrap();
    settle(&mut h, computed);
    let path = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("ui_export.glb");
    let _ = std::fs::remove_file(&path);
    h.state_mut()
        .commands
        .push(Command::Export(Some(path.clone())));
    h.step();
    assert!(h.state().error.is_none(), "{:?}", h.state().error);
    let (doc, _, _) = gltf::import(&path).unwrap();
    let prim = doc.meshes().next().unwrap().primitives().next().unwrap();
    let count = prim.get(&gltf::Semantic::Positions).unwrap().count();
    assert_eq!(count, 16 * 8 * 4, "four vertices per quad");
}

#[test]
fn a_bad_file_shows_an_error_and_keeps_the_mesh() {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("ui_bad");
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("broken.obj");
    std::fs::write(&bad, "v 0 0 0\nv 1 0 0\nf 1 2 3\n").unwrap();
    let mut h = harness(Source::Builtin(BuiltIn::Torus, 6), false).unwrap();
    settle(&mut h, computed);
    h.state_mut().commands.push(Command::Open(bad.clone()));
    h.step();
    settle(&mut h, |a| a.error.is_some());
    let app = h.state();
    assert!(app.error.as_ref().unwrap().contains("broken.obj"));
    assert_eq!(app.doc.as_ref().unwrap().loaded.mesh.faces.len(), 12 * 6);
    assert_eq!(app.settings.recent.first(), Some(&bad));
    // The message is in the window, not only in the state.
    h.get_by_label_contains("broken.obj");
}

#[test]
fn a_triangle_mesh_is_converted_and_the_status_bar_says_how() {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("ui_triangles");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("triangles.obj");
    // A cube-sphere (k = 4) with every quad split along its first diagonal.
    let text = common::triangulated_sphere_obj(4);
    std::fs::write(&path, &text).unwrap();
    let mut h = harness(Source::Builtin(BuiltIn::Torus, 6), false).unwrap();
    settle(&mut h, computed);
    h.state_mut().commands.push(Command::Open(path));
    h.step();
    settle(&mut h, |a| {
        a.doc
            .as_ref()
            .is_some_and(|d| d.loaded.conversion.is_some())
            && computed(a)
    });
    let app = h.state();
    let doc = app.doc.as_ref().unwrap();
    assert_eq!(doc.loaded.mesh.faces.len(), 96);
    assert_eq!(doc.loaded.conversion.as_ref().unwrap().paired, 96);
    h.get_by_label_contains("from 192 input faces: 96 triangle pairs joined");
    // A picked quad is named as the file numbers its faces: the two triangles (OBJ lines,
    // from 1) whose corners are the quad's.
    let triangles: Vec<Vec<u32>> = text
        .lines()
        .filter_map(|l| l.strip_prefix("f "))
        .map(|l| l.split(' ').map(|c| c.parse().unwrap()).collect())
        .collect();
    let face = 37;
    let corners = doc.loaded.mesh.faces[face];
    let numbers = doc.loaded.input_faces.as_ref().unwrap().of(face);
    assert_eq!(numbers.len(), 2, "{numbers:?}");
    for v in corners {
        assert!(
            numbers
                .iter()
                .any(|&t| triangles[t as usize - 1].contains(&(v + 1))),
            "{numbers:?}: corner {v} in neither triangle"
        );
    }
    h.state_mut().commands.push(Command::Pick(Some(face)));
    h.step();
    h.step();
    h.get_by_label(&format!(
        "input faces {} and {} of the file",
        numbers[0], numbers[1]
    ));
}

#[test]
fn newton_solver_reports_its_residual_history() {
    let mut h = harness(Source::Builtin(BuiltIn::Peaks, 40), false).unwrap();
    settle(&mut h, computed);
    h.state_mut()
        .commands
        .push(Command::SetSolver(Solver::Newton));
    h.step();
    settle(&mut h, |a| a.results().is_some_and(|r| r.newton.is_some()));
    let trace = h.state().results().unwrap().newton.clone().unwrap();
    assert!(trace.cells > 100);
    assert!(trace.max.len() >= 2);
    assert!(trace.max.last().unwrap() < &1e-12, "{:?}", trace.max);
    assert!(trace.max[0] > *trace.max.last().unwrap());
}

#[test]
fn rendered_views_and_screenshots() {
    let Some(mut h) = harness(Source::Builtin(BuiltIn::Peaks, 120), true) else {
        return;
    };
    settle(&mut h, computed);
    let img = save(&mut h, "peaks-curvature-level-plot");
    // The 3D view (centre of the window) shows a coloured, shaded surface.
    let n = colours_in(&img, 500..1100, 200..600);
    assert!(n > 50, "only {n} colours in the 3D view");

    // Cube-sphere labelling with its clashes.
    h.state_mut()
        .commands
        .push(Command::OpenExample(BuiltIn::Sphere, 16));
    h.step();
    settle(&mut h, |a| {
        a.results().is_some() && a.doc.as_ref().unwrap().loaded.mesh.faces.len() == 6 * 256
    });
    h.state_mut().settings.quantity = Quantity::Checker;
    h.state_mut().settings.colormap = Colormap::Turbo;
    h.state_mut().settings.show_level_plot = false;
    h.state_mut().settings.show_edges = true;
    h.state_mut().camera.yaw = 0.8;
    h.state_mut().camera.pitch = 0.6;
    h.step();
    h.step();
    save(&mut h, "sphere-labelling-clashes");

    // Inspector with a stencil.
    h.state_mut().settings.quantity = Quantity::R;
    h.state_mut().settings.colormap = Colormap::CoolWarm;
    h.state_mut().settings.method = Method::Paper;
    let face = h.state().pick_at([0.05, 0.1], 1.2).unwrap();
    h.state_mut().commands.push(Command::Pick(Some(face)));
    h.state_mut().camera.distance *= 0.45;
    h.step();
    h.step();
    h.get_by_label_contains("face ");
    save(&mut h, "inspector-stencil");

    // Solver progress on a bigger mesh with the Newton solver.
    h.state_mut().settings.show_level_plot = true;
    h.state_mut().settings.show_edges = false;
    h.state_mut()
        .commands
        .push(Command::OpenExample(BuiltIn::Sphere, 300));
    h.step();
    settle(&mut h, |a| {
        a.results().is_some() && a.doc.as_ref().unwrap().loaded.mesh.faces.len() == 6 * 300 * 300
    });
    h.state_mut()
        .commands
        .push(Command::SetSolver(Solver::Newton));
    h.step();
    let start = Instant::now();
    let mut caught = false;
    while start.elapsed() < Duration::from_secs(60) {
        h.step();
        let s = h.state().worker.status();
        if s.busy && s.stages.values().any(|&f| f > 0.2) {
            // One more frame, so the panel shows what the worker reported.
            h.step();
            save(&mut h, "solver-progress");
            caught = true;
            break;
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    settle(&mut h, |a| a.results().is_some_and(|r| r.newton.is_some()));
    if !caught {
        eprintln!("notice: the computation finished before a progress frame was caught");
    }
    save(&mut h, "newton-residuals");
}

/// Asserts that the 3D view draws a glyph with each of `names`.
fn glyphs_named(h: &Harness<'_, App>, names: &[&str]) {
    let drawn: Vec<String> = h
        .state()
        .glyph_labels()
        .iter()
        .map(|l| l.1.clone())
        .collect();
    for n in names {
        assert!(drawn.iter().any(|x| x == n), "{n} missing from {drawn:?}");
    }
}

fn fmt6(x: f64) -> String {
    format!("{x:.6}")
}

#[test]
fn walkthrough_on_the_sphere_shows_the_engines_numbers_for_the_picked_cell() {
    use zweibein::app::learn::Step;
    use zweibein::gravity::zweibein::{Cell, Frame};
    let mut h = harness(Source::Builtin(BuiltIn::Sphere, 6), false).unwrap();
    settle(&mut h, computed);
    // Pick a face through the picking API, one where the paper curvature is defined (the
    // centre of the view looks at a cube corner, whose plaquettes do not close).
    let face = [
        [0.0, 0.0],
        [0.2, 0.1],
        [-0.2, 0.15],
        [0.1, -0.25],
        [-0.3, -0.1],
        [0.5, 0.4],
        [-0.5, 0.3],
        [0.4, -0.5],
    ]
    .iter()
    .filter_map(|&ndc| h.state().pick_at(ndc, 1.5))
    .find(|&f| {
        // A face away from the cube-sphere's valence-3 corners (where the paper method is
        // not consistent), with a defined value.
        let topo = &h.state().doc.as_ref().unwrap().loaded.topology;
        topo.corners(zweibein::topology::FaceId::new(f))
            .iter()
            .all(|&v| topo.valence(v) == 4)
            && h.state().results().unwrap().curvature[&Method::Paper]
                .faces
                .r[f]
                .is_finite()
    })
    .unwrap();
    h.state_mut().commands.push(Command::Pick(Some(face)));
    h.state_mut()
        .commands
        .push(Command::Walkthrough(Some(Step::Cells)));
    h.step();
    h.step();
    // The walkthrough chose a cell facing the camera; take the picked one instead.
    if h.state().learn.cell != Some(face) {
        h.state_mut().commands.push(Command::Pick(Some(face)));
        h.step();
        h.step();
        h.get_by_label(&format!("use picked face {face}")).click();
        h.step();
        h.step();
    }
    assert_eq!(h.state().learn.cell, Some(face));
    h.get_by_label_contains(&format!("cell n = face {face}"));

    // The engine's values for this face, from the pipeline's results.
    let (cell, frame, paper, holonomy_total, exact_r) = {
        let app = h.state();
        let doc = app.doc.as_ref().unwrap();
        let r = app.results().unwrap();
        let l = &r.labelling;
        let cell = Cell::new(
            &doc.loaded.mesh.positions,
            &doc.loaded.topology.faces[face],
            l.orientation,
            l.cells[face].start_edge as usize,
        );
        let frame = Frame::triangular_gauge(cell.e1(), cell.e2()).unwrap();
        let p = r.curvature[&Method::Paper].faces.clone();
        let total = r.curvature[&Method::Holonomy]
            .summary()
            .total_over_2pi
            .unwrap();
        let e = doc.loaded.exact.as_ref().unwrap();
        let q = doc.loaded.topology.faces[face];
        let k = q.iter().map(|&v| e[v as usize]).sum::<f64>() * 0.25;
        (cell, frame, p, total, 2.0 * k)
    };
    assert!(paper.r[face].is_finite(), "pick a face with a defined R");
    let v3 = |v: glam::DVec3| format!("({}, {}, {})", fmt6(v.x), fmt6(v.y), fmt6(v.z));

    // Step by step with the Next button; each step shows its numbers.
    let mut seen = vec![Step::Cells];
    for expected in &Step::ALL[1..] {
        h.get_by_label("Next ▶").click();
        h.step();
        h.step();
        assert_eq!(h.state().learn.step, *expected);
        seen.push(*expected);
        match expected {
            Step::Frame => {
                h.get_by_label_contains(&format!("E₁ = {}", v3(cell.e1())));
                h.get_by_label_contains(&format!("E₂ = {}", v3(cell.e2())));
                h.get_by_label_contains(&format!("t₁ = {}", v3(frame.t1)));
                // E1, E2 and the frame are drawn on the surface, with their names.
                glyphs_named(&h, &["E₁", "E₂", "t₁", "t₂", "N", "A", "B", "C"]);
            }
            Step::Zweibein => {
                let e = [
                    cell.e1().dot(frame.t1),
                    cell.e1().dot(frame.t2),
                    cell.e2().dot(frame.t1),
                    cell.e2().dot(frame.t2),
                ];
                h.get_by_label_contains(&format!(
                    "e_μ^a = [[{}, {}], [{}, {}]]",
                    fmt6(e[0]),
                    fmt6(e[1]),
                    fmt6(e[2]),
                    fmt6(e[3])
                ));
                h.get_by_label_contains(&format!("= A = |E₁ × E₂| = {}", fmt6(cell.area())));
            }
            Step::Torsion => {
                h.get_by_label_contains(&format!("θ₁ = {}", fmt6(paper.theta1[face])));
                h.get_by_label_contains(&format!("θ₂ = {}", fmt6(paper.theta2[face])));
                glyphs_named(
                    &h,
                    &["n", "n+1", "n+2", "n+1+2", "u", "v", "Rot(θ₁)u", "Rot(θ₂)v"],
                );
            }
            Step::Plaquette => {
                h.get_by_label_contains(&format!("Φ = {:.9} rad", paper.phi[face]));
                assert!(h.state().overlay_vertex_count() > 20);
            }
            Step::Curvature => {
                h.get_by_label_contains(&format!("R = 4 sin(Φ/2)/A = {}", fmt6(paper.r[face])));
                h.get_by_label_contains(&format!("exact R = 2K̄ = {}", fmt6(exact_r)));
                // And the value is the sphere's: R ≈ 2 on the unit sphere, within the first-order
                // method's error on this coarse (k = 6) mesh near the cube's edges.
                assert!(
                    (paper.r[face] - 2.0).abs() < 0.4,
                    "face {face}: R {}",
                    paper.r[face]
                );
            }
            Step::GaussBonnet => {
                h.get_by_label_contains(&format!("Σ_v Φ_v / 2π = {holonomy_total:.12}"));
                h.get_by_label_contains("χ = V − E + F = 2");
                h.get_by_label_contains("irregular interior vertices: 8");
            }
            _ => {}
        }
    }
    assert_eq!(seen, Step::ALL);
    // Previous goes back; close closes.
    h.get_by_label("◀ Previous").click();
    h.step();
    assert_eq!(h.state().learn.step, Step::Curvature);
    h.get_by_label("close").click();
    h.step();
    assert!(!h.state().learn.open);
}

#[test]
fn the_torus_lesson_opens_at_gauss_bonnet_with_total_zero() {
    use zweibein::app::learn::{Lesson, Step};
    let mut h = harness(Source::Builtin(BuiltIn::Sphere, 4), false).unwrap();
    settle(&mut h, computed);
    h.state_mut().commands.push(Command::Lesson(Lesson::Torus));
    h.step();
    settle(&mut h, |a| {
        a.learn.open && a.learn.step == Step::GaussBonnet
    });
    h.step();
    let app = h.state();
    assert_eq!(app.settings.method, Method::Holonomy);
    let total = app.results().unwrap().curvature[&Method::Holonomy]
        .summary()
        .total_over_2pi
        .unwrap();
    assert!(total.abs() < 1e-9, "{total}");
    h.get_by_label_contains(&format!("Σ_v Φ_v / 2π = {total:.12}"));
    h.get_by_label_contains("χ = V − E + F = 0");
    // Negative inside, positive outside.
    let r = &app.results().unwrap().curvature[&Method::Holonomy].faces.r;
    assert!(r.iter().any(|&x| x < -0.1) && r.iter().any(|&x| x > 0.1));
}

#[test]
fn teaching_screenshots() {
    use zweibein::app::learn::{Lesson, Step};
    let Some(mut h) = harness(Source::Builtin(BuiltIn::Sphere, 6), true) else {
        return;
    };
    settle(&mut h, computed);
    h.state_mut().settings.show_level_plot = false;
    h.state_mut().commands.push(Command::Lesson(Lesson::Sphere));
    h.step();
    settle(&mut h, |a| a.learn.open && a.learn.step == Step::Wave);
    for (step, name) in [
        (Step::Frame, "teaching-frame"),
        (Step::Torsion, "teaching-torsion"),
        (Step::Plaquette, "teaching-plaquette"),
    ] {
        h.state_mut()
            .commands
            .push(Command::Walkthrough(Some(step)));
        h.step();
        if step == Step::Plaquette {
            // The end of the animation, angles drawn ×8 so the rotation shows.
            h.state_mut().learn.magnify = 8.0;
            h.state_mut().learn.clock = Instant::now() - Duration::from_secs_f64(4.5);
        }
        h.step();
        h.step();
        let img = save(&mut h, name);
        let n = colours_in(&img, 400..1000, 150..700);
        assert!(n > 20, "{name}: only {n} colours in the 3D view");
    }
    h.state_mut().commands.push(Command::Lesson(Lesson::Torus));
    h.step();
    settle(&mut h, |a| {
        a.learn.open && a.learn.step == Step::GaussBonnet
    });
    h.step();
    h.step();
    // The torus's lesson is at its Gauss–Bonnet step.
    assert!(h.query_all_by_label_contains("Gauss–Bonnet").count() > 0);
    let img = save(&mut h, "teaching-gauss-bonnet");
    let n = colours_in(&img, 400..1000, 150..700);
    assert!(
        n > 20,
        "teaching-gauss-bonnet: only {n} colours in the 3D view"
    );
}

#[test]
fn every_lesson_loads_its_surface_and_step() {
    use zweibein::app::learn::Lesson;
    let mut h = harness(Source::Builtin(BuiltIn::Plane, 4), false).unwrap();
    settle(&mut h, computed);
    for lesson in Lesson::ALL {
        h.state_mut().commands.push(Command::Lesson(lesson));
        h.step();
        settle(&mut h, |a| {
            a.learn.pending.is_none()
                && a.learn.open
                && a.doc
                    .as_ref()
                    .is_some_and(|d| d.loaded.source == lesson.source())
        });
        let app = h.state();
        assert_eq!(app.learn.step, lesson.step(), "{lesson:?}");
        assert!(app.learn.cell.is_some(), "{lesson:?}: no cell");
        assert_eq!(app.settings.show_level_plot, lesson == Lesson::Peaks);
    }
}

#[test]
fn reproduce_window_runs_on_a_thread_and_opens_a_clicked_run() {
    let mut h = harness(Source::Builtin(BuiltIn::Plane, 4), false).unwrap();
    settle(&mut h, computed);
    h.state_mut().paper.open = true;
    h.state_mut().paper.max_faces = 5000;
    h.step();
    h.step();
    h.get_by_label("Run the experiments").click();
    h.step();
    assert!(h.state().paper.running());
    let start = Instant::now();
    while h.state().paper.running() {
        h.step();
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "the experiments did not finish"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    h.step();
    let results = h.state().paper.results.clone().expect("results");
    // Meshes up to 5 000 faces: sphere k ≤ 24, torus n ≤ 48; every method on each.
    assert!(results.runs.iter().all(|r| r.accuracy.faces <= 5000));
    assert!(results.runs.iter().any(|r| r.experiment == "torus"));
    // The same numbers as validate's function.
    let torus = zweibein::generate::torus(2.0, 1.0, 96, 48);
    let direct = zweibein::validate::accuracy(
        &torus,
        Method::Holonomy,
        zweibein::pipeline::Options::default(),
    )
    .unwrap();
    let shown = results
        .runs
        .iter()
        .find(|r| r.accuracy.surface == direct.surface && r.accuracy.method == Method::Holonomy)
        .unwrap();
    assert_eq!(shown.accuracy, direct);
    // The window lists every run; clicking one opens that mesh with that method.
    let torus_order = results
        .slopes
        .iter()
        .find(|s| s.experiment == "torus" && s.method == Method::Holonomy)
        .unwrap()
        .order;
    assert!((torus_order - 2.0).abs() < 0.15, "{torus_order}");
    assert!(
        h.get_all_by_label(&format!("order {torus_order:.2}"))
            .count()
            >= 1
    );
    // One link per method for the run; the paper method's opens the mesh with it (the
    // command the link pushes; the table may be scrolled out of the harness's view).
    assert_eq!(
        h.get_all_by_label("torus R=2 r=1 96x48").count(),
        zweibein::reproduce::METHODS.len()
    );
    let k = results
        .runs
        .iter()
        .position(|r| {
            r.accuracy.surface == "torus R=2 r=1 96x48" && r.accuracy.method == Method::Paper
        })
        .unwrap();
    h.state_mut().commands.push(Command::OpenPaperRun(k));
    h.step();
    settle(&mut h, |a| {
        a.doc
            .as_ref()
            .is_some_and(|d| d.loaded.name == "torus R=2 r=1 96x48")
            && computed(a)
    });
    assert_eq!(h.state().settings.method, Method::Paper);
}

#[test]
fn reproduce_window_screenshot() {
    let Some(mut h) = harness(Source::Builtin(BuiltIn::Torus, 48), true) else {
        return;
    };
    settle(&mut h, computed);
    h.state_mut().settings.show_level_plot = false;
    h.state_mut().paper.open = true;
    h.state_mut().paper.max_faces = 60_000;
    h.step();
    h.step();
    h.get_by_label("Run the experiments").click();
    h.step();
    let start = Instant::now();
    while h.state().paper.running() {
        h.step();
        assert!(start.elapsed() < Duration::from_secs(300));
        std::thread::sleep(Duration::from_millis(5));
    }
    h.step();
    h.step();
    // Every run of the plan within the limit came back and is listed.
    let results = h.state().paper.results.clone().expect("the runs' results");
    let planned = zweibein::reproduce::plan(zweibein::reproduce::Limits { max_faces: 60_000 });
    let mut meshes: Vec<(&str, BuiltIn, usize)> = results
        .runs
        .iter()
        .map(|r| (r.experiment, r.surface.0, r.surface.1))
        .collect();
    meshes.dedup();
    assert_eq!(meshes, planned);
    h.get_by_label(&format!(
        "{} runs in {:.1} s",
        results.runs.len(),
        results.seconds
    ));
    save(&mut h, "reproduce-window");
}

#[test]
fn a_height_matrix_opens_with_the_import_spacing() {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("ui_csv");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("z.csv");
    let mut text = String::new();
    for j in 0..6 {
        let row: Vec<String> = (0..5)
            .map(|i| format!("{}", 0.1 * (i * i + j) as f64))
            .collect();
        text += &row.join(",");
        text += "\n";
    }
    std::fs::write(&path, text).unwrap();
    let mut h = harness(Source::Builtin(BuiltIn::Plane, 4), false).unwrap();
    settle(&mut h, computed);
    h.state_mut().settings.grid_spacing = [0.5, 0.25];
    h.state_mut().commands.push(Command::Open(path));
    h.step();
    settle(&mut h, |a| {
        a.doc
            .as_ref()
            .is_some_and(|d| d.loaded.name.ends_with("z.csv"))
            && computed(a)
    });
    let d = &h.state().doc.as_ref().unwrap().loaded;
    assert_eq!(d.mesh.faces.len(), 4 * 5);
    // Vertex (i, j) = j * 5 + i at (0.5 i, 0.25 j).
    assert_eq!(d.mesh.positions[5 * 2 + 3].x, 1.5);
    assert_eq!(d.mesh.positions[5 * 2 + 3].y, 0.5);
    assert!((d.mesh.positions[5 * 2 + 3].z - 1.1).abs() < 1e-12);
}

#[test]
fn spot_from_triangles_screenshot() {
    let spot = common::spot_or_stand_in("ui_spot");
    let Some(mut h) = harness(Source::File(spot.path), true) else {
        return;
    };
    settle(&mut h, computed);
    let c = h
        .state()
        .doc
        .as_ref()
        .unwrap()
        .loaded
        .conversion
        .clone()
        .unwrap();
    assert_eq!((c.paired, c.output_faces), (spot.quads, spot.quads));
    let s = &mut h.state_mut().settings;
    s.show_level_plot = false;
    s.show_edges = true;
    s.show_clashes = false;
    s.percentile = [5.0, 95.0];
    h.state_mut().camera.yaw = -1.9;
    h.step();
    let r = h.state().auto_range();
    h.state_mut().range = r;
    h.step();
    save(&mut h, "spot-from-triangles");
}

#[test]
fn unreliable_faces_are_hatched_and_named_and_smooth_colours_use_vertex_values() {
    let mut h = harness(Source::Builtin(BuiltIn::DelaunaySphere, 300), false).unwrap();
    settle(&mut h, computed);
    let faces = h.state().doc.as_ref().unwrap().loaded.mesh.faces.len();
    let hatched = |app: &App| {
        let frame = app.frame_data([800, 600]).unwrap();
        frame
            .flags
            .unwrap()
            .1
            .iter()
            .filter(|&&f| f & zweibein::app::render::face_flag::UNRELIABLE != 0)
            .count()
    };
    // holonomy-2 is the default; the holonomy method on split triangles is not consistent:
    // every quad has a valence-3 centroid corner.
    assert_eq!(h.state().settings.method, Method::Holonomy2);
    h.state_mut().settings.method = Method::Holonomy;
    h.step();
    h.step();
    {
        let app = h.state();
        let rel = app.reliability.as_ref().unwrap();
        assert_eq!(rel.method, Method::Holonomy);
        assert_eq!(rel.unreliable_faces(), faces);
        assert_eq!(hatched(app), faces);
    }
    h.get_by_label_contains(&format!(
        "holonomy: not consistent on {faces} of {faces} faces"
    ));

    // holonomy-2 is consistent everywhere: nothing hatched; it says where it used the fit.
    h.state_mut().settings.method = Method::Holonomy2;
    h.step();
    h.step();
    {
        let app = h.state();
        let rel = app.reliability.as_ref().unwrap();
        assert_eq!(rel.method, Method::Holonomy2);
        let fitted = app.results().unwrap().curvature[&Method::Holonomy2]
            .vertices
            .as_ref()
            .unwrap()
            .fitted
            .iter()
            .filter(|&&f| f)
            .count();
        assert_eq!(rel.fitted_vertices, fitted);
        assert!(fitted > 0);
        assert_eq!(rel.unreliable_faces(), 0);
        assert_eq!(hatched(app), 0);
    }
    h.get_by_label_contains(&format!("holonomy-2: quadric fit at {} vertices", {
        h.state().reliability.as_ref().unwrap().fitted_vertices
    }));

    // Hatching off for the holonomy method: no flag, and the status bar says it is off.
    h.state_mut().settings.method = Method::Holonomy;
    h.state_mut().settings.show_reliability = false;
    h.step();
    h.step();
    assert_eq!(hatched(h.state()), 0);
    h.get_by_label_contains("(hatching off)");
    h.state_mut().settings.method = Method::Holonomy2;

    // Smooth colours: four values per face, each the vertex's R = 2 K_v.
    h.state_mut().settings.smooth_colours = true;
    h.step();
    h.step();
    let app = h.state();
    let frame = app.frame_data([800, 600]).unwrap();
    assert_eq!(frame.uniforms.misc[1], 1.0);
    let values = frame.values.unwrap().1;
    assert_eq!(values.len(), 4 * faces);
    let doc = app.doc.as_ref().unwrap();
    let kv = &app.results().unwrap().curvature[&Method::Holonomy2]
        .vertices
        .as_ref()
        .unwrap()
        .k;
    for (f, q) in doc.loaded.mesh.faces.iter().enumerate() {
        for (c, &v) in q.iter().enumerate() {
            assert_eq!(values[4 * f + c], (2.0 * kv[v as usize]) as f32);
        }
    }
    // Back to flat: one value per face.
    h.state_mut().settings.smooth_colours = false;
    h.step();
    let frame = h.state().frame_data([800, 600]).unwrap();
    assert_eq!(frame.values.unwrap().1.len(), faces);
    assert_eq!(frame.uniforms.misc[1], 0.0);
}

/// The README's irregular-mesh pictures: the same random Delaunay ellipsoid by the holonomy
/// method (hatched: not consistent there) and by holonomy-2 with smooth colours, on one
/// colour range.
#[test]
fn irregular_mesh_screenshots() {
    let Some(mut h) = harness(Source::Builtin(BuiltIn::DelaunayEllipsoid, 1500), true) else {
        return;
    };
    settle(&mut h, computed);
    for (method, smooth, name) in [
        (Method::Holonomy, false, "irregular-holonomy"),
        (Method::Holonomy2, true, "irregular-holonomy-2"),
    ] {
        let s = &mut h.state_mut().settings;
        s.method = method;
        s.smooth_colours = smooth;
        s.show_level_plot = false;
        s.show_clashes = false;
        s.show_label_text = false;
        s.colormap = Colormap::Viridis;
        s.scale = zweibein::app::ScaleChoice::Linear;
        s.range = RangeChoice::Manual;
        s.manual = [0.0, 15.0];
        s.symmetric = false;
        h.state_mut().camera.yaw = -0.6;
        h.step();
        h.step();
        let r = h.state().auto_range();
        assert_eq!(r, (0.0, 15.0));
        h.state_mut().range = r;
        h.step();
        let img = save(&mut h, name);
        assert!(
            colours_in(&img, 300..1200, 200..800) > 50,
            "{name}: a blank view"
        );
    }
}

#[test]
fn ply_stl_and_off_files_open_in_the_viewer() {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("ui_formats");
    std::fs::create_dir_all(&dir).unwrap();
    let s = zweibein::generate::cube_sphere(3).mesh;
    let mut off = format!("OFF\n{} {} 0\n", s.positions.len(), s.faces.len());
    let mut ply = format!(
        "ply\nformat ascii 1.0\nelement vertex {}\nproperty double x\nproperty double y\n\
         property double z\nelement face {}\nproperty list uchar int vertex_indices\nend_header\n",
        s.positions.len(),
        s.faces.len()
    );
    let mut stl = String::from("solid s\n");
    for p in &s.positions {
        off += &format!("{} {} {}\n", p.x, p.y, p.z);
        ply += &format!("{} {} {}\n", p.x, p.y, p.z);
    }
    for q in &s.faces {
        off += &format!("4 {} {} {} {}\n", q[0], q[1], q[2], q[3]);
        ply += &format!("4 {} {} {} {}\n", q[0], q[1], q[2], q[3]);
        for t in [[q[0], q[1], q[2]], [q[0], q[2], q[3]]] {
            stl += "facet normal 0 0 0\nouter loop\n";
            for v in t {
                let p = s.positions[v as usize];
                stl += &format!("vertex {} {} {}\n", p.x, p.y, p.z);
            }
            stl += "endloop\nendfacet\n";
        }
    }
    stl += "endsolid s\n";
    let mut h = harness(Source::Builtin(BuiltIn::Torus, 6), false).unwrap();
    settle(&mut h, computed);
    for (name, text) in [("s.off", off), ("s.ply", ply), ("s.stl", stl)] {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        open_and_settle(&mut h, Command::Open(path), name);
        let doc = h.state().doc.as_ref().unwrap();
        // Quads as they are; the STL's 108 triangles paired back into the 54 quads.
        assert_eq!(doc.loaded.mesh.faces.len(), 54, "{name}");
        assert_eq!(doc.loaded.topology.euler_characteristic(), 2, "{name}");
    }
}

#[test]
fn repairs_are_listed_highlighted_and_the_options_reload_the_file() {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("ui_repairs");
    std::fs::create_dir_all(&dir).unwrap();
    // The corpus's three triangles on one edge: one is detached.
    let path = dir.join("book.obj");
    std::fs::copy(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/corpus/obj_non_manifold_edge.obj"),
        &path,
    )
    .unwrap();
    let mut h = harness(Source::Builtin(BuiltIn::Torus, 6), false).unwrap();
    settle(&mut h, computed);
    open_and_settle(&mut h, Command::Open(path.clone()), "book");
    {
        let doc = h.state().doc.as_ref().unwrap();
        let r = doc.loaded.repairs.as_ref().unwrap();
        assert_eq!(r.non_manifold_edges.count, 1);
        assert_eq!(doc.loaded.topology.num_components(), 2);
        // The three triangles pair with none (the flat pair would make a quad with a
        // straight corner), so all are split; every quad comes from a repaired face.
        let marks = &doc.loaded.marks;
        assert_eq!(marks.len(), doc.loaded.mesh.faces.len());
        assert!(marks.iter().all(|m| m & 1 != 0), "{marks:?}");
    }
    // The status bar says how much; a click opens the window, which lists the kinds; the
    // toggle marks the faces (flag bit 32).
    h.get_by_label("repaired: 3 faces touched (Repairs…)")
        .click();
    for _ in 0..4 {
        h.step();
    }
    assert!(h.state().repairs_open);
    h.get_by_label("non-manifold edges (vertex pairs)");
    h.get_by_label("(1, 2)"); // the OBJ's own vertex numbers
    let flagged = |app: &App, bit: u32| {
        let frame = app.frame_data([800, 600]).unwrap();
        frame
            .flags
            .unwrap()
            .1
            .iter()
            .filter(|&&f| f & bit != 0)
            .count()
    };
    assert_eq!(flagged(h.state(), 32), 0, "off by default");
    h.get_by_label("Highlight the repaired places (cyan)")
        .click();
    h.step();
    h.step();
    let n = h.state().doc.as_ref().unwrap().loaded.mesh.faces.len();
    assert_eq!(flagged(h.state(), 32), n);
    // Strict, then reload: refused, naming the edge; the mesh stays.
    h.get_by_label("Strict: refuse what would be repaired, naming it")
        .click();
    h.step();
    h.get_by_label("Reload the file with these options").click();
    h.step();
    settle(&mut h, |a| a.error.is_some());
    let e = h.state().error.clone().unwrap();
    assert!(
        e.contains("book.obj") && e.contains("edge (1, 2) is used by 3 faces"),
        "{e}"
    );
    assert!(h.state().doc.as_ref().unwrap().loaded.name.contains("book"));
}

/// The README's repair picture: a real-world model (Keenan Crane's spot, as triangles, from
/// the shared meshes; the random Delaunay sphere where they are absent) with holes, fins,
/// bow-ties, needles and duplicate faces added, opened as a file, repaired, coloured by
/// curvature with the repaired places highlighted and the Repairs window open.
#[test]
fn a_defective_scan_opens_repaired_with_its_report() {
    use zweibein::mesh::repair::inject::{add_defects, Defect};
    let spot = common::shared_mesh("spot_triangulated_quads.obj");
    let sound = match &spot {
        Some(p) => zweibein::mesh::read(p).unwrap(),
        None => zweibein::generate::irregular::delaunay_sphere_soup(1.0, 2000, 1),
    };
    let (defective, injected) = add_defects(&sound, 5, &Defect::ALL);
    let dir = common::scratch("ui_defective");
    let path = dir.join("defective.obj");
    zweibein::mesh::obj::write(&defective, &path).unwrap();
    let Some(mut h) = harness(Source::File(path), true) else {
        return;
    };
    settle(&mut h, computed);
    {
        let doc = h.state().doc.as_ref().unwrap();
        let r = doc.loaded.repairs.as_ref().unwrap();
        assert_eq!(r.non_manifold_edges.count, injected.fins);
        assert_eq!(r.collapsed_needles.count, 2 * injected.needle_pairs);
        assert_eq!(r.dropped_duplicate_faces.count, injected.duplicates);
        assert_eq!(r.small_components.count, injected.fins + injected.bowties);
        let t = &doc.loaded.topology;
        assert_eq!(t.num_components(), 1 + injected.fins + injected.bowties);
        assert_eq!(
            t.num_boundary_loops,
            injected.holes + injected.fins + injected.bowties
        );
    }
    let s = &mut h.state_mut().settings;
    s.show_level_plot = false;
    s.show_repaired = true;
    s.show_clashes = false;
    s.show_label_text = false;
    s.show_edges = true;
    s.percentile = [5.0, 95.0];
    s.show_inspector = false;
    h.state_mut().repairs_open = true;
    h.state_mut().camera.yaw = if spot.is_some() { -2.4 } else { 0.5 };
    h.state_mut().camera.distance *= 0.8;
    for _ in 0..4 {
        h.step();
    }
    let r = h.state().auto_range();
    h.state_mut().range = r;
    h.step();
    h.get_by_label("non-manifold edges (vertex pairs)");
    let img = if spot.is_some() {
        save(&mut h, "repaired-spot")
    } else {
        h.render().expect("render")
    };
    assert!(colours_in(&img, 500..1100, 200..700) > 50, "a blank view");
}

/// Every run uses the options the panel shows: restored settings for the first mesh, for a
/// mesh from Examples, and after switching only the solver.
#[test]
fn restored_orientation_solver_and_method_are_what_the_engine_runs() {
    use zweibein::app::Settings;
    for (orientation, solver, method) in [
        (Orientation::Clockwise, Solver::Newton, Method::Paper),
        (
            Orientation::Anticlockwise,
            Solver::Closed,
            Method::Holonomy2,
        ),
        (Orientation::Clockwise, Solver::Closed, Method::Holonomy),
    ] {
        let settings = Settings {
            orientation,
            solver,
            method,
            ..Settings::default()
        };
        let mut h = Harness::builder()
            .with_size([1600.0, 1000.0])
            .build_eframe(move |cc| {
                App::with_settings(
                    cc,
                    Some(Source::Builtin(BuiltIn::Sphere, 8)),
                    settings.clone(),
                )
            });
        settle(&mut h, computed);
        let check = |app: &App, what: &str| {
            let r = app.results().unwrap();
            assert_eq!(r.options.orientation, orientation, "{what}");
            assert_eq!(r.options.solver, solver, "{what}");
            assert_eq!(r.options.method, method, "{what}");
            assert_eq!(
                r.labelling.orientation, orientation,
                "{what}: the labelling itself"
            );
        };
        check(h.state(), "first mesh");
        open_and_settle(&mut h, Command::OpenExample(BuiltIn::Torus, 8), "torus");
        check(h.state(), "a mesh from Examples");
        let clashes = h.state().results().unwrap().labelling.clashes.len();
        // Switching the solver only changes the solver: same labelling, same clashes.
        let other = if solver == Solver::Closed {
            Solver::Newton
        } else {
            Solver::Closed
        };
        h.state_mut().commands.push(Command::SetSolver(other));
        h.step();
        settle(&mut h, |a| {
            a.results().is_some_and(|r| r.options.solver == other)
        });
        let r = h.state().results().unwrap();
        assert_eq!(r.labelling.orientation, orientation);
        assert_eq!(r.labelling.clashes.len(), clashes);
    }
}

/// A file that fails to open, with no mesh before it, says so instead of "loading…".
#[test]
fn a_bad_first_file_says_no_mesh_instead_of_loading_forever() {
    let dir = common::scratch("ui_bad_first");
    let bad = dir.join("broken.obj");
    std::fs::write(&bad, "v 0 0 0\nv 1 0 0\nf 1 2 3\n").unwrap();
    let mut h = harness(Source::File(bad), false).unwrap();
    settle(&mut h, |a| a.error.is_some());
    assert!(h.state().doc.is_none());
    h.get_by_label_contains("no mesh loaded — ");
    assert!(h.query_by_label("loading…").is_none());
}

/// Cancel stops a running computation promptly (inside the torsion stage), keeps the
/// previous results, and puts the panel back to the options those results were computed
/// with, offering to run the cancelled ones again.
#[test]
fn cancel_inside_torsion_keeps_the_previous_result_and_consistent_options() {
    let mut h = harness(Source::Builtin(BuiltIn::Sphere, 300), false).unwrap();
    settle(&mut h, computed);
    assert_eq!(h.state().results().unwrap().options.solver, Solver::Closed);
    h.state_mut()
        .commands
        .push(Command::SetSolver(Solver::Newton));
    h.step();
    // Wait until the torsion stage is under way, then cancel.
    let start = Instant::now();
    loop {
        h.step();
        let s = h.state().worker.status();
        if s.busy
            && s.stages
                .get(&zweibein::progress::Stage::Torsion)
                .is_some_and(|&f| f > 0.05)
        {
            break;
        }
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "torsion never started"
        );
        std::thread::sleep(Duration::from_millis(1));
    }
    let at = h.state().worker.status().stages[&zweibein::progress::Stage::Torsion];
    assert!(at < 1.0);
    h.state_mut().commands.push(Command::Cancel);
    let cancelled = Instant::now();
    settle(&mut h, |a| !a.busy());
    let took = cancelled.elapsed();
    // Stopped inside the stage: it did not run on to the end.
    let last = h
        .state()
        .worker
        .status()
        .stages
        .get(&zweibein::progress::Stage::Torsion)
        .copied();
    assert!(took < Duration::from_secs(5), "cancel took {took:?}");
    let app = h.state();
    let r = app.results().unwrap();
    assert_eq!(
        r.options.solver,
        Solver::Closed,
        "the previous results stay"
    );
    assert_eq!(
        app.settings.solver,
        Solver::Closed,
        "the panel shows what is computed"
    );
    assert_eq!(app.cancelled.map(|o| o.solver), Some(Solver::Newton));
    assert_eq!(
        app.messages
            .iter()
            .filter(|m| m.contains("cancelled"))
            .count(),
        1
    );
    assert!(last.is_none_or(|f| f < 1.0), "torsion ran to {last:?}");
    h.get_by_label_contains("Recompute").click();
    h.step();
    settle(&mut h, |a| {
        a.results()
            .is_some_and(|r| r.options.solver == Solver::Newton)
    });
    assert_eq!(h.state().settings.solver, Solver::Newton);
    assert!(h.state().cancelled.is_none());
    assert!(!h.state().messages.iter().any(|m| m.contains("cancelled")));
}

/// Cancel during a load stops it at its next step; the mesh before it stays.
#[test]
fn cancel_during_loading_keeps_the_previous_mesh() {
    let mut h = harness(Source::Builtin(BuiltIn::Torus, 6), false).unwrap();
    settle(&mut h, computed);
    h.state_mut()
        .commands
        .push(Command::OpenExample(BuiltIn::Sphere, 400));
    h.step();
    let start = Instant::now();
    while !h.state().worker.status().busy {
        assert!(start.elapsed() < Duration::from_secs(30));
        h.step();
    }
    h.state_mut().commands.push(Command::Cancel);
    settle(&mut h, |a| !a.busy());
    let app = h.state();
    assert!(app.doc.as_ref().unwrap().loaded.name.contains("torus"));
    assert_eq!(app.doc.as_ref().unwrap().loaded.mesh.faces.len(), 12 * 6);
    assert!(app.messages.iter().any(|m| m.contains("loading cancelled")));
    assert!(app.results().is_some());
}

/// Cancel while a triangle mesh is being prepared (its triangles paired into quads: seconds
/// on a big scan) stops the preparation inside it, where it is, with its progress shown on
/// the way; the mesh before it stays and no later stage starts.
#[test]
fn cancel_while_preparing_a_file_keeps_the_previous_mesh() {
    use zweibein::progress::Stage;
    let dir = common::scratch("ui_cancel_prepare");
    let path = dir.join("scan.obj");
    let scan = zweibein::generate::irregular::delaunay_sphere_soup(1.0, 100_000, 3);
    zweibein::mesh::obj::write(&scan, &path).unwrap();
    let mut h = harness(Source::Builtin(BuiltIn::Torus, 6), false).unwrap();
    settle(&mut h, computed);
    h.state_mut().commands.push(Command::Open(path));
    h.step();
    // Wait until the preparation is under way (past its repairs), then cancel.
    let start = Instant::now();
    let preparing = |h: &Harness<'_, App>| {
        let s = h.state().worker.status();
        s.stages.get(&Stage::Preparing).copied().filter(|_| s.busy)
    };
    while !preparing(&h).is_some_and(|f| f > 0.15) {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "the preparation never got under way"
        );
        h.step();
        std::thread::sleep(Duration::from_millis(1));
    }
    h.get_by_label_contains("preparing");
    let at = preparing(&h).unwrap();
    assert!(at < 1.0);
    h.state_mut().commands.push(Command::Cancel);
    let cancelled = Instant::now();
    settle(&mut h, |a| !a.busy());
    let took = cancelled.elapsed();
    let status = h.state().worker.status();
    let last = status.stages.get(&Stage::Preparing).copied();
    assert!(
        last.is_none_or(|f| f < 1.0),
        "the preparation ran to {last:?}"
    );
    assert!(
        !status.stages.contains_key(&Stage::Topology),
        "the topology started"
    );
    assert!(took < Duration::from_secs(5), "cancel took {took:?}");
    let app = h.state();
    assert!(app.doc.as_ref().unwrap().loaded.name.contains("torus"));
    assert!(app.messages.iter().any(|m| m.contains("loading cancelled")));
    assert!(app.results().is_some());
}

/// Without a desktop file-dialog service, File ▸ Open, Export and Save screenshot use the
/// in-app browser; the status bar says so; saving names the absolute path it wrote.
#[test]
fn the_in_app_file_browser_opens_where_no_portal_runs() {
    use zweibein::app::files::{Dialogs, Purpose};
    let dir = common::scratch("ui_browser");
    std::fs::create_dir_all(dir.join("sub")).unwrap();
    let obj = dir.join("cube-sphere.obj");
    zweibein::mesh::obj::write(&zweibein::generate::cube_sphere(3).mesh.to_soup(), &obj).unwrap();
    std::fs::write(dir.join("notes.txt"), "not a mesh").unwrap();
    let mut h = harness(Source::Builtin(BuiltIn::Torus, 6), false).unwrap();
    settle(&mut h, computed);
    if std::env::var_os("DBUS_SESSION_BUS_ADDRESS").is_none() {
        assert_eq!(
            h.state().dialogs,
            Dialogs::InApp,
            "no session bus: no portal"
        );
    }
    h.state_mut().dialogs = Dialogs::InApp;
    h.state_mut().settings.last_dir = Some(dir.clone());
    h.step();
    h.get_by_label("file dialog: in-app (no desktop file-dialog service)");
    // File ▸ Open: the browser lists the folder (folders first, meshes, not the .txt).
    h.state_mut().commands.push(Command::OpenDialog);
    for _ in 0..4 {
        h.step();
    }
    assert_eq!(h.state().browser.purpose, Some(Purpose::Open));
    let names: Vec<&str> = h
        .state()
        .browser
        .entries
        .iter()
        .map(|e| e.0.as_str())
        .collect();
    assert_eq!(names, vec!["sub", "cube-sphere.obj"]);
    h.get_by_label("cube-sphere.obj").click();
    h.step();
    h.get_by_label("Open").click();
    settle_on(&mut h, "cube-sphere");
    assert!(h.state().browser.purpose.is_none(), "closed once chosen");
    // Export through the browser: the message names the absolute path.
    h.state_mut().commands.push(Command::Export(None));
    for _ in 0..4 {
        h.step();
    }
    assert_eq!(h.state().browser.purpose, Some(Purpose::Export));
    h.state_mut().browser.name = "out.glb".into();
    h.step();
    h.get_by_label("Save").click();
    h.step();
    h.step();
    let want = format!(
        "exported {}",
        dir.canonicalize().unwrap().join("out.glb").display()
    );
    assert!(
        h.state().messages.iter().any(|m| m == &want),
        "{:?}",
        h.state().messages
    );
    assert!(dir.join("out.glb").exists());
    // Save screenshot with no path asks (never writes into the working folder).
    h.state_mut().commands.push(Command::SaveScreenshot(None));
    h.step();
    assert_eq!(h.state().browser.purpose, Some(Purpose::Screenshot));
}

/// Help ▸ Controls lists every binding, the README lists the same, Ctrl+Q quits, and the
/// title names the file.
#[test]
fn controls_are_listed_in_the_viewer_and_the_readme_and_ctrl_q_quits() {
    use zweibein::app::help::CONTROLS;
    let readme =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    for (what, does) in CONTROLS {
        assert!(
            readme.contains(&format!("| {what} | {does} |")),
            "README lacks the binding {what} → {does}"
        );
    }
    let mut h = harness(Source::Builtin(BuiltIn::Torus, 6), false).unwrap();
    settle(&mut h, computed);
    h.state_mut().help.controls = true;
    for _ in 0..3 {
        h.step();
    }
    for (what, _) in CONTROLS {
        h.get_by_label(what);
    }
    assert!(!h.state().quit);
    h.key_press_modifiers(eframe::egui::Modifiers::COMMAND, eframe::egui::Key::Q);
    h.step();
    assert!(h.state().quit, "Ctrl+Q quits");
}

/// Settings do not leak: a manual range is for its mesh and its quantity, label colourings
/// get their own extent and a discrete legend, a lesson restores what it changed.
#[test]
fn ranges_belong_to_their_quantity_and_lessons_restore_the_view() {
    let mut h = harness(Source::Builtin(BuiltIn::Sphere, 8), false).unwrap();
    settle(&mut h, computed);
    {
        let s = &mut h.state_mut().settings;
        s.range = RangeChoice::Manual;
        s.manual = [-3.0, 5.0];
        s.symmetric = false;
    }
    h.step();
    h.step();
    assert_eq!(h.state().auto_range(), (-3.0, 5.0));
    // The checkerboard ignores the curvature's manual range: 0 and 1, named.
    h.state_mut().settings.quantity = Quantity::Checker;
    h.step();
    h.step();
    assert_eq!(h.state().range, (0.0, 1.0));
    assert_eq!(
        h.state().legend(),
        vec![(0.0, "even".to_string()), (1.0, "odd".to_string())]
    );
    h.state_mut().settings.quantity = Quantity::N1;
    h.step();
    h.step();
    assert!(h.state().legend().iter().all(|(t, _)| t.fract() == 0.0));
    h.state_mut().settings.quantity = Quantity::R;
    h.step();
    // A new mesh: the manual range was for the sphere.
    open_and_settle(&mut h, Command::OpenExample(BuiltIn::Torus, 8), "torus");
    assert_eq!(h.state().settings.range, RangeChoice::Percentile);
    assert_ne!(h.state().range, (-3.0, 5.0));
    // A lesson changes the view; closing the walkthrough puts it back.
    h.state_mut().settings.show_level_plot = true;
    h.state_mut().settings.show_label_text = true;
    h.state_mut().settings.quantity = Quantity::K;
    let lesson = zweibein::app::learn::Lesson::ALL[0];
    h.state_mut().commands.push(Command::Lesson(lesson));
    h.step();
    settle(&mut h, |a| a.learn.open && a.learn.pending.is_none());
    h.state_mut().commands.push(Command::Walkthrough(None));
    h.step();
    let s = &h.state().settings;
    assert!(s.show_level_plot && s.show_label_text);
    assert_eq!(s.quantity, Quantity::K);
}

/// Small windows: the panels give way, the 3D view keeps at least half the width and a
/// usable height, and the colour bar sits beside it.
#[test]
fn small_windows_keep_a_usable_3d_view() {
    for (size, name) in [
        ([1000.0, 700.0], Some("small-window-1000x700")),
        ([800.0, 520.0], None),
        ([640.0, 420.0], None),
    ] {
        let build = move || {
            Harness::builder()
                .with_size(size)
                .build_eframe(|cc| App::new(cc, Some(Source::Builtin(BuiltIn::Peaks, 60))))
        };
        let mut h = build();
        settle(&mut h, computed);
        for _ in 0..3 {
            h.step();
        }
        let view = h.state().viewport_rect.unwrap();
        assert!(view.width() >= 0.45 * size[0], "{size:?}: 3D view {view:?}");
        assert!(
            view.height() >= 0.25 * size[1],
            "{size:?}: 3D view {view:?}"
        );
        // The colour bar's labels ("undefined", the ticks, the title) fit its strip.
        assert!(
            h.state().colour_bar_fits,
            "{size:?}: colour bar labels clipped"
        );
        if let Some(name) = name {
            if adapter_available() {
                drop(h);
                let mut h = Harness::builder()
                    .with_size(size)
                    .wgpu()
                    .build_eframe(|cc| App::new(cc, Some(Source::Builtin(BuiltIn::Peaks, 60))));
                settle(&mut h, computed);
                for _ in 0..3 {
                    h.step();
                }
                save(&mut h, name);
            }
        }
    }
}

/// Zoom goes towards the point under the cursor: it stays under the cursor.
#[test]
fn zoom_keeps_the_point_under_the_cursor() {
    let mut h = harness(Source::Builtin(BuiltIn::Peaks, 40), false).unwrap();
    settle(&mut h, computed);
    let aspect = 1.5;
    let app = h.state_mut();
    let doc = app.doc.as_ref().unwrap();
    let (ndc, p) = [
        [0.25, 0.1],
        [0.0, 0.0],
        [-0.2, -0.1],
        [0.1, -0.3],
        [-0.3, 0.2],
    ]
    .into_iter()
    .find_map(|ndc| {
        let (o, d) = app.camera.ray(ndc, aspect);
        doc.loaded
            .bvh
            .ray_cast(&doc.loaded.mesh, o, d)
            .map(|hit| (ndc, hit.point))
    })
    .expect("the surface is under the cursor somewhere");
    let before = app.camera.distance;
    app.zoom_at(ndc, aspect, 2.0);
    assert!((app.camera.distance - before / 2.0).abs() < 1e-12);
    let q = app.camera.project(p, aspect).unwrap();
    assert!(
        (q[0] - ndc[0]).abs() < 1e-9 && (q[1] - ndc[1]).abs() < 1e-9,
        "{q:?}"
    );
}

/// Controls explain themselves: hovering one shows its tooltip.
#[test]
fn hovering_a_control_shows_its_tooltip() {
    let Some(mut h) = harness(Source::Builtin(BuiltIn::Peaks, 20), false) else {
        return;
    };
    settle(&mut h, computed);
    for (control, tip) in [
        ("equalised", "Histogram-equalised: each colour covers"),
        ("clockwise", "+n2 is +n1 turned clockwise"),
        ("lock range", "Keep this range for other methods"),
        ("Newton", "Solve it by Newton's method"),
    ] {
        h.get_by_label(control).hover();
        // Tooltips appear after a short delay.
        for _ in 0..40 {
            h.step();
            if h.query_by_label_contains(tip).is_some() {
                break;
            }
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        h.get_by_label_contains(tip);
    }
}

/// On a software renderer (lavapipe, as in CI) a mesh of over 200 000 faces is drawn as its
/// coarse stand-in while the camera is dragged, and whole again once the drag ends; the
/// frame drawn while moving shows the surface.
#[test]
fn a_large_mesh_is_drawn_coarse_while_orbiting_on_a_software_renderer() {
    let Some(mut h) = harness(Source::Builtin(BuiltIn::Sphere, 190), true) else {
        return;
    };
    settle(&mut h, computed);
    h.step();
    let app = h.state();
    assert!(
        app.coarse_while_moving,
        "lavapipe is a software renderer: the coarse stand-in is drawn while moving"
    );
    let upload = &app.doc.as_ref().unwrap().loaded.upload;
    assert!(upload.vertices.len() / 4 >= 200_000);
    assert!(!upload.coarse.is_empty() && upload.coarse.len() * 4 < upload.triangles.len());
    assert!(
        !app.frame_data([640, 480]).unwrap().coarse,
        "still: drawn whole"
    );
    let centre = app.viewport_rect.unwrap().center();
    let yaw = app.camera.yaw;
    let input = |h: &mut Harness<'_, App>, e: eframe::egui::Event| h.input_mut().events.push(e);
    let button = |pos, pressed| eframe::egui::Event::PointerButton {
        pos,
        button: eframe::egui::PointerButton::Primary,
        pressed,
        modifiers: eframe::egui::Modifiers::NONE,
    };
    input(&mut h, eframe::egui::Event::PointerMoved(centre));
    h.step();
    input(&mut h, button(centre, true));
    h.step();
    for i in 1..=4 {
        input(
            &mut h,
            eframe::egui::Event::PointerMoved(centre + eframe::egui::vec2(12.0 * i as f32, 0.0)),
        );
        h.step();
    }
    assert!(h.state().camera.yaw != yaw, "the drag orbits");
    assert!(h.state().moving);
    assert!(h.state().frame_data([640, 480]).unwrap().coarse);
    let img = h.render().expect("render while moving");
    let colours: std::collections::HashSet<[u8; 4]> = img.pixels().map(|p| p.0).collect();
    assert!(colours.len() > 50, "{} colours while moving", colours.len());
    input(
        &mut h,
        button(centre + eframe::egui::vec2(48.0, 0.0), false),
    );
    h.step();
    h.step();
    assert!(!h.state().moving);
    assert!(
        !h.state().frame_data([640, 480]).unwrap().coarse,
        "still again: whole"
    );
}
