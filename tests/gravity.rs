//! The discrete-gravity engine against exact curvature and invariants (METHOD §2–7).

use std::f64::consts::TAU;

use glam::{DMat3, DVec2, DVec3};
use zweibein::generate::{self, cube_sphere, peaks, torus, BuiltIn, Jet, Surface};
use zweibein::gravity::labelling::{Direction, Labelling, LabellingError};
use zweibein::gravity::torsion::{rot, wrap, Solver, TorsionProblem};
use zweibein::gravity::zweibein::{Cell, Frame, Zweibein};
use zweibein::gravity::{Curvature, Method, Orientation, Undefined};
use zweibein::mesh::QuadMesh;
use zweibein::pipeline::{Options, Pipeline};
use zweibein::progress::Silent;
use zweibein::topology::{FaceId, Topology};
use zweibein::validate::accuracy;

fn run(mesh: &QuadMesh, options: Options) -> Curvature {
    let mut p = Pipeline::new(mesh.clone());
    (*p.run(options, &Silent).unwrap().curvature).clone()
}

/// Every estimator (not the exact reference).
const ALL_METHODS: [Method; 6] = [
    Method::Paper,
    Method::Holonomy,
    Method::Holonomy2,
    Method::AngleDefect,
    Method::Quadric,
    Method::QuadAngleDefect,
];

fn method(m: Method) -> Options {
    Options {
        method: m,
        ..Options::default()
    }
}

/// RMS of R − 2 over defined faces, and their mean R.
fn sphere_stats(c: &Curvature) -> (f64, f64) {
    let defined: Vec<f64> = c
        .faces
        .r
        .iter()
        .zip(&c.faces.undefined)
        .filter(|(_, u)| u.is_none())
        .map(|(r, _)| *r)
        .collect();
    let n = defined.len() as f64;
    let mean = defined.iter().sum::<f64>() / n;
    let rms = (defined.iter().map(|r| (r - 2.0).powi(2)).sum::<f64>() / n).sqrt();
    (mean, rms)
}

#[test]
fn unit_cube_sphere_k64_matches_the_reference_values() {
    let s = cube_sphere(64);
    let paper = run(&s.mesh, method(Method::Paper));
    let (mean, rms) = sphere_stats(&paper);
    println!("paper: mean R {mean:.6}, RMS(R−2) {rms:.5}");
    // METHOD §7: mean R = 2.00028, RMS 0.034; the bounds.
    assert!((mean - 2.0).abs() <= 1e-3, "mean R {mean}");
    assert!(rms <= 0.04, "RMS(R − 2) {rms}");
    // Only cells whose stencil reaches one of the 8 valence-3 vertices are undefined:
    // every such face is within two faces of one (so at most 8 · 5² of them).
    let irregular = paper
        .faces
        .undefined
        .iter()
        .filter(|u| **u == Some(Undefined::IrregularPlaquette))
        .count();
    assert!((24..=200).contains(&irregular), "{irregular}");
    assert_eq!(
        paper.summary().defined_faces,
        s.mesh.faces.len() - irregular
    );

    let hol = run(&s.mesh, method(Method::Holonomy));
    let (mean, rms) = sphere_stats(&hol);
    println!("holonomy: mean R {mean:.6}, RMS(R−2) {rms:.5}");
    assert!(rms <= 0.01, "RMS(R − 2) {rms}");
    assert!((mean - 2.0).abs() <= 1e-3);
    let total = hol.summary().total_over_2pi.unwrap();
    // Discrete Gauss–Bonnet holds exactly: only rounding of ~25k angle sums remains.
    assert!((total - 2.0).abs() <= 1e-9, "Σ Φ_v / 2π = {total}");
    assert_eq!(hol.summary().defined_faces, s.mesh.faces.len());
}

#[test]
fn torus_192x96_matches_the_reference_values() {
    let s = torus(2.0, 1.0, 192, 96);
    let paper = accuracy(&s, Method::Paper, Options::default()).unwrap();
    let hol = accuracy(&s, Method::Holonomy, Options::default()).unwrap();
    println!(
        "paper {:.5}, holonomy {:.6}",
        paper.rms_k_error, hol.rms_k_error
    );
    assert!(paper.rms_k_error <= 0.012, "{}", paper.rms_k_error);
    assert!(hol.rms_k_error <= 0.001, "{}", hol.rms_k_error);
    let total = hol.total_over_2pi.unwrap();
    assert!(total.abs() * TAU <= 1e-9, "Σ Φ_v = {}", total * TAU);
    assert!(paper.max_residual <= 1e-12 && hol.max_residual <= 1e-12);
}

/// Least-squares slope of log(error) against log(h).
fn fitted_order(hs: &[f64], errors: &[f64]) -> f64 {
    let xs: Vec<f64> = hs.iter().map(|h| h.ln()).collect();
    let ys: Vec<f64> = errors.iter().map(|e| e.ln()).collect();
    let n = xs.len() as f64;
    let (mx, my) = (xs.iter().sum::<f64>() / n, ys.iter().sum::<f64>() / n);
    let sxy: f64 = xs.iter().zip(&ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = xs.iter().map(|x| (x - mx).powi(2)).sum();
    sxy / sxx
}

#[test]
fn convergence_orders_on_the_torus_are_one_and_two() {
    let ns = [24usize, 48, 96];
    let hs: Vec<f64> = ns.iter().map(|&n| 1.0 / n as f64).collect();
    for (m, bound) in [(Method::Paper, 0.8), (Method::Holonomy, 1.7)] {
        let errors: Vec<f64> = ns
            .iter()
            .map(|&n| {
                accuracy(&torus(2.0, 1.0, 2 * n, n), m, Options::default())
                    .unwrap()
                    .rms_k_error
            })
            .collect();
        let p = fitted_order(&hs, &errors);
        println!("torus {m:?}: errors {errors:?}, fitted order {p:.3}");
        assert!(p > bound, "{m:?} order {p}");
        assert!(p < bound + 1.0, "{m:?} order {p} is suspiciously high");
    }
}

#[test]
fn convergence_orders_on_peaks() {
    // On [-3, 3]² K reaches ±500 in spikes a few samples wide: the asymptotic regime
    // starts only at a few hundred samples per side (the paper's N = 40 000, 250 000).
    let ms = [200usize, 350, 500];
    let hs: Vec<f64> = ms.iter().map(|&m| 6.0 / (m - 1) as f64).collect();
    for (m, bound) in [(Method::Paper, 0.75), (Method::Holonomy, 1.5)] {
        let errors: Vec<f64> = ms
            .iter()
            .map(|&n| {
                accuracy(&peaks(n), m, Options::default())
                    .unwrap()
                    .rms_k_error
            })
            .collect();
        let p = fitted_order(&hs, &errors);
        println!("peaks {m:?}: errors {errors:?}, fitted order {p:.3}");
        assert!(p > bound, "{m:?} order {p}");
    }
}

#[test]
fn holonomy_is_independent_of_seed_orientation_and_start_edge() {
    for s in [cube_sphere(12), torus(2.0, 1.0, 30, 15), peaks(30)] {
        let base = run(&s.mesh, method(Method::Holonomy));
        let n = s.mesh.faces.len();
        for (seed, orientation, start_edge) in [
            (n / 3, Orientation::Anticlockwise, 1),
            (n - 1, Orientation::Clockwise, 2),
            (n / 2, Orientation::Clockwise, 3),
        ] {
            let other = run(
                &s.mesh,
                Options {
                    seed,
                    orientation,
                    start_edge,
                    ..method(Method::Holonomy)
                },
            );
            for f in 0..n {
                let (a, b) = (base.faces.k[f], other.faces.k[f]);
                assert!(
                    (a.is_nan() && b.is_nan()) || (a - b).abs() <= 1e-12 * a.abs().max(1.0),
                    "{}: face {f}: {a} vs {b}",
                    s.name
                );
            }
        }
    }
}

fn rms_difference(a: &Curvature, b: &Curvature) -> f64 {
    let (mut sum, mut n) = (0.0, 0);
    for f in 0..a.faces.r.len() {
        if a.faces.undefined[f].is_none() && b.faces.undefined[f].is_none() {
            sum += (a.faces.k[f] - b.faces.k[f]).powi(2);
            n += 1;
        }
    }
    (sum / n as f64).sqrt()
}

#[test]
fn paper_method_depends_on_the_labelling_only_at_first_order() {
    let mut diffs = Vec::new();
    for n in [48usize, 96] {
        let s = torus(2.0, 1.0, 2 * n, n);
        let a = run(&s.mesh, method(Method::Paper));
        let b = run(
            &s.mesh,
            Options {
                orientation: Orientation::Clockwise,
                start_edge: 1,
                seed: n / 2,
                ..method(Method::Paper)
            },
        );
        diffs.push(rms_difference(&a, &b));
    }
    println!("RMS difference between labellings: {diffs:?}");
    assert!(
        diffs[1] > 1e-4,
        "the labelling should matter at first order"
    );
    let ratio = diffs[0] / diffs[1];
    assert!(
        (1.6..2.5).contains(&ratio),
        "halving h divides the difference by {ratio}"
    );
}

/// A rotation about a skew axis, and a translation.
fn rigid(p: DVec3) -> DVec3 {
    DMat3::from_axis_angle(DVec3::new(1.0, 2.0, -0.5).normalize(), 0.77) * p
        + DVec3::new(3.0, -1.5, 12.0)
}

#[test]
fn rigid_motions_and_scaling_change_curvature_as_geometry_says() {
    for s in [cube_sphere(10), torus(2.0, 1.0, 40, 20), peaks(41)] {
        for m in ALL_METHODS {
            let base = run(&s.mesh, method(m));
            let cases: [(f64, &dyn Fn(DVec3) -> DVec3); 3] = [
                (1.0, &rigid),
                (1e6, &|p| p * 1e6),
                (1e-6, &|p| rigid(p) * 1e-6),
            ];
            for (scale, map) in cases {
                let moved = run(&s.mesh.map_positions(map), method(m));
                for f in 0..s.mesh.faces.len() {
                    let want = base.faces.k[f] / (scale * scale);
                    let got = moved.faces.k[f];
                    assert_eq!(want.is_nan(), got.is_nan(), "{} {m:?} face {f}", s.name);
                    if want.is_nan() {
                        continue;
                    }
                    // Relative to the surface's curvature scale: a rotation changes the
                    // rounding of every coordinate, and near-zero K have no relative size.
                    let tol = 1e-7 * base.faces.k.iter().fold(1.0f64, |a, k| a.max(k.abs()))
                        / (scale * scale);
                    assert!(
                        (got - want).abs() <= tol,
                        "{} {m:?} ×{scale} face {f}: {got} vs {want} (miss {:e})",
                        s.name,
                        (got - want).abs()
                    );
                }
            }
        }
    }
}

#[test]
fn closed_form_and_newton_agree_and_residuals_vanish_on_builtins() {
    // The lattice built-ins: on the irregular ones (slivers, valence 3 centroids) Newton
    // from the reference angles can reach the other root of a skewed cell (seen on
    // delaunay-sphere N=40), which is a known limit of the torsion methods there.
    for kind in BuiltIn::ALL.into_iter().filter(|k| !k.is_irregular()) {
        let s = kind.generate(kind.default_resolution().min(40));
        for m in [Method::Paper, Method::Holonomy] {
            let closed = run(&s.mesh, method(m));
            let newton = run(
                &s.mesh,
                Options {
                    solver: Solver::Newton,
                    ..method(m)
                },
            );
            let scale = s
                .mesh
                .positions
                .iter()
                .fold(0.0f64, |a, p| a.max(p.length()))
                .max(1.0);
            for f in 0..s.mesh.faces.len() {
                for (a, b) in [
                    (closed.faces.theta1[f], newton.faces.theta1[f]),
                    (closed.faces.theta2[f], newton.faces.theta2[f]),
                ] {
                    if a.is_nan() {
                        assert!(b.is_nan());
                        continue;
                    }
                    assert!(
                        wrap(a - b).abs() <= 1e-12,
                        "{} {m:?} face {f}: closed {a} vs newton {b}",
                        s.name
                    );
                }
                let r = closed.faces.residual[f];
                assert!(r.is_nan() || r <= 1e-12 * scale, "{} residual {r}", s.name);
                let r = newton.faces.residual[f];
                assert!(r.is_nan() || r <= 1e-12 * scale, "{} residual {r}", s.name);
            }
            let kc = closed.summary();
            let kn = newton.summary();
            assert_eq!(kc.defined_faces, kn.defined_faces);
            // Where quads are not planar the reference is not the root: Newton must
            // iterate. (Where they are planar — plane, cylinder, torus grid, and the
            // separable height fields z = f(x) + g(y) — the Levi-Civita unfolding closes
            // every quad exactly.)
            if matches!(kind, BuiltIn::Sphere | BuiltIn::Peaks) {
                assert!(
                    newton.faces.iterations.iter().any(|&i| i > 0),
                    "{}: Newton must actually iterate",
                    s.name
                );
            }
        }
    }
}

#[test]
fn flat_plane_and_cylinder_have_zero_curvature() {
    for s in [
        BuiltIn::Plane.generate(20),
        generate::cylinder(1.0, 2.0, 40, 10),
        generate::cylinder(0.3, 5.0, 17, 9),
    ] {
        // Not the quadric fit: a cylinder is no quadric graph over its tangent plane, so
        // the fit's K is O(h²), not zero.
        for m in ALL_METHODS.into_iter().filter(|&m| m != Method::Quadric) {
            let c = run(&s.mesh, method(m));
            let defined = c.summary().defined_faces;
            assert!(defined > 0, "{} {m:?}", s.name);
            for (f, k) in c.faces.k.iter().enumerate() {
                assert!(
                    k.is_nan() || k.abs() <= 1e-10,
                    "{} {m:?} face {f}: K = {k}",
                    s.name
                );
            }
        }
    }
}

#[test]
fn xy_chart_zweibein_equals_the_edge_vector_form_on_a_height_field_grid() {
    let m = 61;
    let s = peaks(m);
    let h = 6.0 / (m - 1) as f64;
    let topo = Topology::build(&s.mesh).unwrap();
    let mut checked = 0;
    for face in &topo.faces {
        let cell = Cell::new(&s.mesh.positions, face, Orientation::Anticlockwise, 0);
        // n1 ∥ x and n2 ∥ y on the generator's grid.
        assert!((cell.e1().x - h).abs() < 1e-12 && cell.e1().y.abs() < 1e-12);
        let frame = Frame::triangular_gauge(cell.e1(), cell.e2()).unwrap();
        let edge = Zweibein::new(&frame, cell.e1() / h, cell.e2() / h);
        let chart = Zweibein::in_xy_chart(cell.a, cell.b, cell.c).unwrap();
        for mu in 0..2 {
            for a in 0..2 {
                let miss = (edge.e[mu][a] - chart.e[mu][a]).abs();
                assert!(miss <= 1e-12, "e_{mu}^{a}: miss {miss:e}");
            }
        }
        let g = Zweibein::xy_chart_metric(cell.a, cell.b, cell.c).unwrap();
        let ge = edge.metric();
        for i in 0..2 {
            for j in 0..2 {
                assert!((g[i][j] - ge[i][j]).abs() <= 1e-12 * g[i][j].abs().max(1.0));
                // g_μν = E_μ · E_ν / h².
            }
        }
        let e = [cell.e1() / h, cell.e2() / h];
        for i in 0..2 {
            for j in 0..2 {
                assert!((ge[i][j] - e[i].dot(e[j])).abs() <= 1e-12 * ge[i][j].abs().max(1.0));
            }
        }
        // The triangular gauge e_2^1 = 0 (up to rounding of a dot product of unit vectors).
        assert!(edge.e[1][0].abs() <= 1e-15, "e_2^1 = {}", edge.e[1][0]);
        checked += 1;
    }
    assert_eq!(checked, (m - 1) * (m - 1));
    // Where the surface turns vertical the chart form does not exist.
    assert!(Zweibein::in_xy_chart(DVec3::ZERO, DVec3::X, DVec3::Z).is_none());
}

#[test]
fn torsion_closed_form_recovers_known_rotations_and_picks_the_reference_branch() {
    let mut checked = 0;
    for i in 0..200 {
        let x = i as f64;
        let theta = [
            wrap(0.9 * (1.3 * x).sin()),
            wrap(1.1 * (0.7 * x + 1.0).cos()),
        ];
        let v = DVec2::new(1.0 + 0.3 * (x * 0.37).sin(), 0.2 * (x * 0.11).cos());
        let w = DVec2::new(-0.9 + 0.1 * (x * 0.5).cos(), 1.0 + 0.4 * (x * 0.23).sin());
        // Build u from the chosen angles: Rot(θ1) u = w + Rot(θ2) v.
        let u = rot(-theta[0], w + rot(theta[1], v));
        let p = TorsionProblem {
            u,
            v,
            w,
            // Near the true branch (the other root can be as close as ~0.1 here).
            reference: [theta[0] + 1e-3, theta[1] - 1e-3],
        };
        for s in [p.solve_closed(), p.solve_newton(None)] {
            assert!(s.converged);
            assert!(s.residual <= 1e-14, "{}", s.residual);
            for k in 0..2 {
                assert!(
                    wrap(s.theta[k] - theta[k]).abs() <= 1e-12,
                    "{:?} vs {theta:?}",
                    s.theta
                );
            }
        }
        checked += 1;
    }
    assert_eq!(checked, 200);
    // A system with no exact root: least squares with its residual reported.
    let p = TorsionProblem {
        u: DVec2::new(10.0, 0.0),
        v: DVec2::X,
        w: DVec2::Y,
        reference: [0.0, 0.0],
    };
    let s = p.solve_closed();
    assert!(!s.converged);
    // |w + Rot(θ2) v| is at most |w| + |v| = 2, so the best residual is 10 − 2.
    assert!((s.residual - 8.0).abs() < 1e-9, "{}", s.residual);
    // Newton's residual history falls.
    let mut history = Vec::new();
    let p = TorsionProblem {
        reference: [0.3, -0.2],
        ..TorsionProblem {
            u: rot(-0.1, DVec2::new(0.2, 1.4)),
            v: DVec2::new(1.0, 0.1),
            w: DVec2::new(-0.8, 1.1),
            reference: [0.0; 2],
        }
    };
    let s = p.solve_newton(Some(&mut history));
    assert!(history.len() >= 3, "{history:?}");
    assert!(
        history.last().unwrap() < &1e-14 && history[0] > 1e-3,
        "{history:?}"
    );
    assert_eq!(s.iterations as usize + 1, history.len());
}

#[test]
fn root_choice_keeps_steep_peaks_free_of_spikes() {
    let s = peaks(200);
    let exact_max = s.exact_gaussian.iter().fold(0.0f64, |a, k| a.max(k.abs()));
    let c = run(&s.mesh, method(Method::Paper));
    let max = c
        .faces
        .k
        .iter()
        .filter(|k| k.is_finite())
        .fold(0.0f64, |a, k| a.max(k.abs()));
    println!("max |K| computed {max:.1}, exact {exact_max:.1}");
    // The wrong branch gives |R| in the thousands; the continuum branch stays near K.
    assert!(max <= 1.5 * exact_max, "{max} vs {exact_max}");
}

#[test]
fn gauss_bonnet_is_exact_on_any_closed_mesh() {
    // A jittered sphere (irregular, non-planar quads) and two components.
    let s = cube_sphere(9);
    let jittered = s.mesh.map_positions(|p| {
        p * (1.0 + 0.05 * (13.0 * p.x).sin() * (7.0 * p.y).cos() + 0.03 * (11.0 * p.z).sin())
    });
    let c = run(&jittered, method(Method::Holonomy));
    let t = c.summary().total_over_2pi.unwrap();
    assert!((t - 2.0).abs() <= 1e-9, "{t}");

    let b = torus(3.0, 0.5, 20, 9).mesh;
    let mut both = s.mesh.clone();
    let off = both.positions.len() as u32;
    both.positions
        .extend(b.positions.iter().map(|p| *p + DVec3::X * 10.0));
    both.faces
        .extend(b.faces.iter().map(|f| f.map(|v| v + off)));
    let c = run(&both, method(Method::Holonomy));
    let t = c.summary().total_over_2pi.unwrap();
    assert!((t - 2.0).abs() <= 1e-9, "sphere + torus: {t}");
}

#[test]
fn labelling_on_a_grid_counts_n1_along_x_and_n2_along_y() {
    let m = 7; // 6 × 6 faces
    let s = BuiltIn::Plane.generate(m);
    let topo = Topology::build(&s.mesh).unwrap();
    let q = m - 1;
    let seed = 2 * q + 3; // face (i, j) = (3, 2)
    for (orientation, sign) in [
        (Orientation::Anticlockwise, 1),
        (Orientation::Clockwise, -1),
    ] {
        let l = Labelling::build(&topo, seed, orientation, 0).unwrap();
        assert_eq!(l.bfs_order[0], FaceId::new(seed));
        let mut seen = l.bfs_order.clone();
        seen.sort();
        assert_eq!(seen, FaceId::all(q * q).collect::<Vec<_>>());
        for j in 0..q {
            for i in 0..q {
                let c = l.cells[j * q + i];
                assert_eq!(
                    (c.n1, c.n2),
                    (1 + sign * (i as i32 - 3), 1 + (j as i32 - 2)),
                    "{orientation:?} face ({i}, {j})"
                );
            }
        }
        assert!(l.clashes.is_empty());
        // Walking right from the seed reaches the face with n1 + 1.
        let (g, label) = l
            .neighbour(&topo, FaceId::new(seed), Direction::Right)
            .unwrap();
        assert_eq!(l.cells[g], label);
        assert_eq!(label.n1, 2);
    }
    assert_eq!(
        Labelling::build(&topo, 999, Orientation::Anticlockwise, 0).unwrap_err(),
        LabellingError::InvalidSeed {
            seed: 999,
            num_faces: 36
        }
    );
    assert_eq!(
        Labelling::build(&topo, 0, Orientation::Anticlockwise, 4).unwrap_err(),
        LabellingError::InvalidStartEdge { start_edge: 4 }
    );
}

#[test]
fn labelling_clashes_on_closed_surfaces() {
    // Torus: the frames always agree; only the integer labels wrap, along two seams.
    let s = torus(2.0, 1.0, 24, 12);
    let topo = Topology::build(&s.mesh).unwrap();
    let l = Labelling::build(&topo, 0, Orientation::Anticlockwise, 0).unwrap();
    assert_eq!(l.frame_clashes, 0);
    assert_eq!(l.clashes.len(), 24 + 12);
    // Cube-sphere: the valence-3 vertices turn the labelling's frame.
    let s = cube_sphere(8);
    let topo = Topology::build(&s.mesh).unwrap();
    let l = Labelling::build(&topo, 0, Orientation::Anticlockwise, 0).unwrap();
    assert!(l.frame_clashes > 0);
    assert_eq!(l.bfs_order.len(), s.mesh.faces.len());
    // Every clash is a link whose propagated label differs from the far face's.
    for &h in &l.clashes {
        let (f, k) = (h.face(), h.local());
        let (g, kg) = topo.across(f, k).unwrap();
        let d = [
            Direction::Bottom,
            Direction::Right,
            Direction::Top,
            Direction::Left,
        ]
        .into_iter()
        .find(|&d| l.orientation.edge(l.cells[f].start_edge as usize, d) == k)
        .unwrap();
        let predicted = zweibein::gravity::labelling::propagate(l.orientation, l.cells[f], d, kg);
        assert_ne!(predicted, l.cells[g]);
    }
}

/// The clashes the search records as it goes are exactly the links (each from its lower
/// half-edge) whose propagated label differs from the far face's, found by looking at every
/// link after the search — on irregular meshes, several seeds and both orientations.
#[test]
fn labelling_clashes_are_every_disagreeing_link() {
    let meshes = [
        BuiltIn::JitteredTorus.generate(12).mesh,
        BuiltIn::DelaunaySphere.generate(400).mesh,
        BuiltIn::QuadRemesh.generate(8).mesh,
        cube_sphere(6).mesh,
    ];
    let mut total = 0;
    for mesh in &meshes {
        let topo = Topology::build(mesh).unwrap();
        for (seed, orientation, start) in [
            (0, Orientation::Anticlockwise, 0),
            (topo.num_faces() / 2, Orientation::Clockwise, 3),
        ] {
            let l = Labelling::build(&topo, seed, orientation, start).unwrap();
            let mut clashes = Vec::new();
            let mut frame_clashes = 0;
            for f in topo.face_ids() {
                for d in Direction::PAPER_ORDER {
                    let Some((g, kg)) = l.neighbour(&topo, f, d) else {
                        continue;
                    };
                    let k = orientation.edge(l.cells[f].start_edge as usize, d);
                    let h = zweibein::topology::HalfedgeId::of(f, k);
                    let t = topo.twin(h).unwrap();
                    if t > h && kg != l.cells[g] {
                        clashes.push(h);
                        frame_clashes += (kg.start_edge != l.cells[g].start_edge) as usize;
                    }
                }
            }
            clashes.sort_unstable();
            assert_eq!(l.clashes, clashes);
            assert_eq!(l.frame_clashes, frame_clashes);
            total += clashes.len();
        }
    }
    assert!(total > 50, "{total}");
}

#[test]
fn every_component_gets_its_own_seed() {
    let a = cube_sphere(3).mesh;
    let b = torus(2.0, 1.0, 8, 4).mesh;
    let mut mesh = b.clone();
    let off = mesh.positions.len() as u32;
    mesh.positions.extend(a.positions.iter().map(|p| *p * 0.5));
    mesh.faces
        .extend(a.faces.iter().map(|f| f.map(|v| v + off)));
    let topo = Topology::build(&mesh).unwrap();
    let seed = b.faces.len() + 5;
    let l = Labelling::build(&topo, seed, Orientation::Anticlockwise, 2).unwrap();
    assert_eq!(l.seeds, vec![FaceId::new(seed), FaceId(0)]);
    assert_eq!(l.bfs_order.len(), mesh.faces.len());
    assert_eq!(
        (l.cells[0].n1, l.cells[0].n2, l.cells[0].start_edge),
        (1, 1, 0)
    );
    assert_eq!(l.cells[seed].start_edge, 2);
}

#[test]
fn undefined_faces_are_counted_by_reason() {
    let m = 12;
    let q = m - 1;
    let s = BuiltIn::Saddle.generate(m);
    for meth in [Method::Paper, Method::Holonomy] {
        let c = run(&s.mesh, method(meth));
        let sum = c.summary();
        // Paper: n+1, n+2 and their right/top neighbours must exist; holonomy: no corner on
        // the boundary. Both leave the (q − 2)² inner faces.
        assert_eq!(sum.defined_faces, (q - 2) * (q - 2), "{meth:?}");
        assert_eq!(sum.undefined_faces["boundary"], q * q - (q - 2) * (q - 2));
        for (f, u) in c.faces.undefined.iter().enumerate() {
            assert_eq!(u.is_some(), c.faces.r[f].is_nan());
        }
    }
}

#[test]
fn exact_curvature_of_generators_matches_finite_differences() {
    // The jets' second derivatives against central differences of the value.
    let f = |x: f64, y: f64| generate::peaks_jet(Jet::var_x(x), Jet::var_y(y));
    let e = 1e-4;
    for &(x, y) in &[(0.3, -0.7), (-1.2, 0.4), (1.9, 2.1), (0.0, 1.5)] {
        let j = f(x, y);
        let v = |dx: f64, dy: f64| f(x + dx, y + dy).v;
        let fxx = (v(e, 0.0) - 2.0 * j.v + v(-e, 0.0)) / (e * e);
        let fyy = (v(0.0, e) - 2.0 * j.v + v(0.0, -e)) / (e * e);
        let fxy = (v(e, e) - v(e, -e) - v(-e, e) + v(-e, -e)) / (4.0 * e * e);
        let fx = (v(e, 0.0) - v(-e, 0.0)) / (2.0 * e);
        for (a, b) in [(j.dxx, fxx), (j.dyy, fyy), (j.dxy, fxy), (j.dx, fx)] {
            assert!((a - b).abs() <= 1e-5 * a.abs().max(1.0), "{a} vs {b}");
        }
    }
    // Torus: K = cos v / (r (R + r cos v)): +1/3 outside, −1 inside for R = 2, r = 1.
    let t = torus(2.0, 1.0, 8, 4);
    assert!((t.exact_gaussian[0] - 1.0 / 3.0).abs() < 1e-15);
    assert!((t.exact_gaussian[2 * 8] + 1.0).abs() < 1e-15);
    let total: Surface = cube_sphere(2);
    assert!(total.exact_gaussian.iter().all(|&k| k == 1.0));
}

#[test]
fn pipeline_caches_stages_and_can_be_cancelled() {
    use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
    struct Watch {
        reports: AtomicUsize,
        cancel: AtomicBool,
    }
    impl zweibein::progress::Progress for Watch {
        fn report(&self, _: zweibein::progress::Stage, fraction: f64) {
            assert!((0.0..=1.0).contains(&fraction));
            self.reports.fetch_add(1, Ordering::Relaxed);
        }
        fn cancelled(&self) -> bool {
            self.cancel.load(Ordering::Relaxed)
        }
    }
    let s = cube_sphere(40);
    let mut p = Pipeline::new(s.mesh.clone());
    let w = Watch {
        reports: AtomicUsize::new(0),
        cancel: AtomicBool::new(false),
    };
    let first = p.run(method(Method::Holonomy), &w).unwrap();
    assert!(w.reports.load(Ordering::Relaxed) > 4);
    use zweibein::progress::Stage;
    for stage in [
        Stage::Topology,
        Stage::Labelling,
        Stage::Torsion,
        Stage::Curvature,
    ] {
        assert!(first.seconds.contains_key(&stage), "{stage:?}");
    }
    // A new seed re-runs the labelling onward; topology and (for holonomy) torsion stay.
    let second = p
        .run(
            Options {
                seed: 17,
                ..method(Method::Holonomy)
            },
            &w,
        )
        .unwrap();
    assert!(!second.seconds.contains_key(&Stage::Topology));
    assert!(!second.seconds.contains_key(&Stage::Torsion));
    assert!(second.seconds.contains_key(&Stage::Labelling));
    assert!(std::sync::Arc::ptr_eq(&first.topology, &second.topology));
    w.cancel.store(true, Ordering::Relaxed);
    assert!(matches!(
        p.run(method(Method::Paper), &w),
        Err(zweibein::pipeline::PipelineError::Cancelled)
    ));
    // Exact needs a known surface.
    assert!(p
        .run(method(Method::Exact), &zweibein::progress::Silent)
        .is_err());
}

#[test]
fn the_walkthrough_story_reproduces_the_engine_cell_by_cell() {
    use zweibein::gravity::story::CellStory;
    let sphere = cube_sphere(8);
    let mut p = Pipeline::new(sphere.mesh.clone());
    let out = p
        .run(method(Method::Paper), &zweibein::progress::Silent)
        .unwrap();
    let c = &out.curvature.faces;
    let mut checked = 0;
    for f in 0..c.r.len() {
        let s = CellStory::new(
            &out.topology,
            &sphere.mesh.positions,
            &out.labelling,
            Solver::Closed,
            FaceId::new(f),
        );
        let sol = s.solution.unwrap();
        assert_eq!(sol.theta, [c.theta1[f], c.theta2[f]]);
        assert_eq!(sol.residual, c.residual[f]);
        match s.r {
            Some(r) => {
                assert_eq!(r, c.r[f], "face {f}");
                assert_eq!(s.phi.unwrap(), c.phi[f]);
                let a = s.transport_angles().unwrap();
                assert!((wrap(a[4] - a[0]) - c.phi[f]).abs() < 1e-15);
                // With the rotations the quad closes, B + Rot(θ1)u = C + Rot(θ2)v, to the
                // residual (w = C − B lies in n's plane).
                let [(_, u), (_, v)] = s.closure().unwrap();
                let gap = (s.cell.b + u) - (s.cell.c + v);
                assert!((gap.length() - sol.residual).abs() < 1e-12, "face {f}");
                checked += 1;
            }
            None => assert!(c.r[f].is_nan(), "face {f}"),
        }
    }
    assert!(checked > 300, "{checked}");
}

/// Coordinates of extreme magnitude are a valid mesh: scaled by 2^±500 (beyond 2^±100, where
/// squares would overflow or underflow), every method gives the unit mesh's curvature
/// × 2^∓1000 exactly — curvature scales as 1/s² — and the same holonomy total; the way in
/// (prepare: repairs, conversion) keeps every face.
#[test]
fn extreme_coordinates_are_computed_at_a_unit_scale_and_given_back_exactly() {
    let unit = BuiltIn::DelaunayCap.generate(200).mesh;
    for k in [500, -500] {
        let s = 2f64.powi(k);
        let mut scaled = unit.clone();
        scaled.positions.iter_mut().for_each(|p| *p *= s);
        // Through prepare, as a file would come: nothing dropped, positions as given.
        let prepared =
            zweibein::mesh::prepare::prepare(scaled.to_soup(), std::path::Path::new("x.obj"))
                .unwrap();
        assert_eq!(prepared.mesh.faces, scaled.faces, "2^{k}");
        assert_eq!(prepared.mesh.positions, scaled.positions, "2^{k}");
        for m in ALL_METHODS {
            let a = run(&unit, method(m));
            let b = run(&scaled, method(m));
            for (f, (&x, &y)) in a.faces.r.iter().zip(&b.faces.r).enumerate() {
                assert!(
                    (x.is_nan() && y.is_nan()) || y == x / (s * s),
                    "{m:?} 2^{k} face {f}: {x} vs {y}"
                );
            }
            assert_eq!(
                a.summary().total_over_2pi,
                b.summary().total_over_2pi,
                "{m:?}"
            );
        }
    }
}

/// The paper's experiments speak the pipeline's one progress protocol: each mesh is a
/// `step`, its stages are `report`ed, and a cancel asked for inside the first run's torsion
/// stops them there — not after the mesh, nor after the experiments.
#[test]
fn the_experiments_report_steps_and_stop_inside_a_stage_when_cancelled() {
    use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
    use std::sync::Mutex;
    use zweibein::progress::{Progress, Stage};
    use zweibein::reproduce::{self, Limits};
    #[derive(Default)]
    struct Watch {
        steps: Mutex<Vec<(usize, usize)>>,
        reports: AtomicUsize,
        cancel: AtomicBool,
    }
    impl Progress for Watch {
        fn report(&self, stage: Stage, _fraction: f64) {
            self.reports.fetch_add(1, Ordering::Relaxed);
            if stage == Stage::Torsion {
                self.cancel.store(true, Ordering::Relaxed);
            }
        }
        fn step(&self, done: usize, total: usize, _what: &str) {
            self.steps.lock().unwrap().push((done, total));
        }
        fn cancelled(&self) -> bool {
            self.cancel.load(Ordering::Relaxed)
        }
    }
    let watch = Watch::default();
    let limits = Limits { max_faces: 60_000 };
    let planned = reproduce::plan(limits).len();
    let result = reproduce::run(limits, &watch);
    assert!(
        matches!(result, Err(zweibein::pipeline::PipelineError::Cancelled)),
        "{:?}",
        result.map(|r| r.runs.len())
    );
    assert_eq!(*watch.steps.lock().unwrap(), vec![(0, planned)]);
    assert!(watch.reports.load(Ordering::Relaxed) > 0);
}
