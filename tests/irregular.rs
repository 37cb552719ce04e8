//! Issue 12: the irregular families, the classical baselines and `holonomy-2`, against
//! hand-computed values, exact curvature and invariants.

mod common;

use std::f64::consts::{PI, TAU};

use glam::{DMat3, DVec3};
use zweibein::generate::irregular::{
    delaunay_cap, delaunay_ellipsoid, delaunay_peaks, delaunay_sphere, delaunay_torus,
};
use zweibein::generate::{BuiltIn, Surface, ELLIPSOID_AXES};
use zweibein::gravity::baseline::{mixed_voronoi, quadric_fit};
use zweibein::gravity::{Curvature, Method, Orientation};
use zweibein::mesh::QuadMesh;
use zweibein::pipeline::{Options, Pipeline};
use zweibein::progress::Silent;
use zweibein::topology::{Topology, VertexId};
use zweibein::validate::{accuracy, fitted_order};

fn run(mesh: &QuadMesh, options: Options) -> Curvature {
    let mut p = Pipeline::new(mesh.clone());
    (*p.run(options, &Silent).unwrap().curvature).clone()
}

fn method(m: Method) -> Options {
    Options {
        method: m,
        ..Options::default()
    }
}

#[test]
fn irregular_builtins_are_valid_meshes_with_the_advertised_face_counts() {
    for kind in BuiltIn::ALL.into_iter().filter(|k| k.is_irregular()) {
        for res in [kind.min_resolution(), 10, 37] {
            let s = kind.generate(res);
            assert_eq!(s.mesh.faces.len(), kind.faces(res), "{}", s.name);
            let topo = Topology::build(&s.mesh).unwrap_or_else(|e| panic!("{}: {e}", s.name));
            assert_eq!(topo.reoriented_faces, 0, "{}: consistently wound", s.name);
            assert!(s.exact_gaussian.iter().all(|k| k.is_finite()), "{}", s.name);
            let (chi, closed) = match kind {
                BuiltIn::DelaunaySphere
                | BuiltIn::DelaunayEllipsoid
                | BuiltIn::JitteredSphere
                | BuiltIn::QuadRemesh => (2, true),
                BuiltIn::BumpyTorus | BuiltIn::JitteredTorus => (0, true),
                _ => (1, false),
            };
            assert_eq!(topo.euler_characteristic(), chi, "{}", s.name);
            assert_eq!(topo.is_closed(), closed, "{}", s.name);
        }
    }
}

#[test]
fn delaunay_families_are_irregular_and_on_the_surface() {
    let s = delaunay_sphere(1.5, 500, 4);
    for p in &s.mesh.positions {
        assert!(
            (p.length() - 1.5).abs() < 1e-12,
            "a vertex off the sphere: {p}"
        );
    }
    let topo = Topology::build(&s.mesh).unwrap();
    let (irregular, _) = topo.irregular_vertices();
    let valences: Vec<usize> = irregular.iter().map(|(v, _)| *v).collect();
    // Centroids have valence 3, midpoints 4, the random points their Delaunay valence.
    assert!(
        [3, 5, 6, 7, 8].iter().all(|v| valences.contains(v)),
        "{valences:?}"
    );
    // The same seed gives the same mesh; another seed another.
    assert_eq!(delaunay_sphere(1.5, 500, 4).mesh, s.mesh);
    assert_ne!(delaunay_sphere(1.5, 500, 5).mesh, s.mesh);
}

#[test]
fn mixed_voronoi_areas_by_hand() {
    // Right isosceles triangle with legs 2: the right corner gets 1, the others 1/2 each
    // (the circumcentre is the hypotenuse's midpoint).
    let a = mixed_voronoi(
        DVec3::ZERO,
        DVec3::new(2.0, 0.0, 0.0),
        DVec3::new(0.0, 2.0, 0.0),
    );
    for (got, want) in a.iter().zip([1.0, 0.5, 0.5]) {
        assert!((got - want).abs() < 1e-15, "{a:?}");
    }
    // Obtuse at the first corner (area 1): half there, a quarter at the others.
    let b = mixed_voronoi(
        DVec3::ZERO,
        DVec3::new(2.0, 0.2, 0.0),
        DVec3::new(-2.0, 0.8, 0.0),
    );
    let area = 0.5 * (2.0f64 * 0.8 + 2.0 * 0.2);
    for (got, want) in b.iter().zip([area / 2.0, area / 4.0, area / 4.0]) {
        assert!((got - want).abs() < 1e-14, "{b:?}");
    }
}

/// A cube of side 2 as six quads, wound outward.
fn cube() -> QuadMesh {
    QuadMesh {
        positions: (0..8)
            .map(|i| DVec3::from_array(common::cube_corner(i, -1.0, 1.0)))
            .collect(),
        faces: common::CUBE_FACES.to_vec(),
    }
}

#[test]
fn angle_defect_on_a_cube_by_hand() {
    // Every corner: defect 2π − 3·π/2 = π/2; mixed-Voronoi area 1 per incident square
    // (whichever diagonal splits it), so 3; K = π/6 exactly, and Σ defects = 4π.
    let c = run(&cube(), method(Method::AngleDefect));
    let v = c.vertices.unwrap();
    for i in 0..8 {
        assert!((v.phi[i] - PI / 2.0).abs() < 1e-14, "defect {}", v.phi[i]);
        assert!((v.area[i] - 3.0).abs() < 1e-14, "area {}", v.area[i]);
        assert!((v.k[i] - PI / 6.0).abs() < 1e-14, "K {}", v.k[i]);
    }
    let total: f64 = v.phi.iter().sum();
    assert!((total - 2.0 * TAU).abs() < 1e-12);
}

#[test]
fn quadric_fit_is_exact_on_a_quadratic_surface() {
    // Paraboloid z = (x² + y²)/2 sampled 21 × 21: the centre vertex is the apex (normal
    // exact by symmetry) and its 2-ring lies exactly on the quadric, so K = 1 to rounding.
    let s = BuiltIn::Paraboloid.generate(21);
    let topo = Topology::build(&s.mesh).unwrap();
    let apex = 10 * 21 + 10;
    assert!(s.mesh.positions[apex].length() < 1e-15);
    let fit = quadric_fit(&topo, &s.mesh.positions, VertexId::new(apex)).unwrap();
    assert!((fit.gaussian() - 1.0).abs() < 1e-9, "K {}", fit.gaussian());
}

#[test]
fn every_method_gives_zero_on_flat_meshes_of_any_valence() {
    // The irregular peaks mesh flattened, and tilted in space: valences 3–12, skewed cells.
    let flat = delaunay_peaks(300, 2)
        .mesh
        .map_positions(|p| DVec3::new(p.x, p.y, 0.0));
    let rot = DMat3::from_axis_angle(DVec3::new(1.0, 2.0, 3.0).normalize(), 0.7);
    let tilted = flat.map_positions(|p| rot * p + DVec3::new(5.0, -2.0, 1.0));
    for mesh in [&flat, &tilted] {
        for m in [
            Method::Holonomy,
            Method::Holonomy2,
            Method::AngleDefect,
            Method::Quadric,
            Method::QuadAngleDefect,
            Method::Paper,
        ] {
            let c = run(mesh, method(m));
            let worst = c
                .faces
                .k
                .iter()
                .filter(|k| k.is_finite())
                .fold(0.0f64, |a, k| a.max(k.abs()));
            let defined = c.faces.k.iter().filter(|k| k.is_finite()).count();
            // The paper method is undefined on every split cell (valence-3 centroids); its
            // flat case is the plane test in tests/gravity.rs.
            assert!(
                defined > 0 || m == Method::Paper,
                "{}: nothing defined",
                m.name()
            );
            assert!(worst <= 1e-9, "{}: |K| up to {worst:e}", m.name());
        }
    }
}

#[test]
fn holonomy_2_gauss_bonnet_is_exact_on_closed_irregular_meshes() {
    for (s, chi) in [
        (delaunay_sphere(1.0, 700, 3), 2.0),
        (delaunay_ellipsoid(ELLIPSOID_AXES, 700, 3), 2.0),
        (delaunay_torus(2.0, 0.8, 0.2, 700, 3), 0.0),
        (BuiltIn::JitteredSphere.generate(12), 2.0),
    ] {
        let c = run(&s.mesh, method(Method::Holonomy2));
        let total = c.summary().total_over_2pi.unwrap();
        println!("{}: Σ Φ_v / 2π = {total:.15}", s.name);
        // Each Φ_v is a wrapped sum of link angles, each link once in each direction:
        // the total is an integer multiple of 2π up to rounding in ~1e4 additions.
        assert!((total - chi).abs() < 1e-9, "{}: {total}", s.name);
    }
}

#[test]
fn holonomy_2_does_not_depend_on_the_labelling() {
    let s = delaunay_cap(2.0, 500, 6);
    let base = run(&s.mesh, method(Method::Holonomy2));
    let other = run(
        &s.mesh,
        Options {
            method: Method::Holonomy2,
            seed: 123,
            orientation: Orientation::Clockwise,
            start_edge: 3,
            ..Options::default()
        },
    );
    for (a, b) in base.faces.k.iter().zip(&other.faces.k) {
        assert!(a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()));
    }
}

#[test]
fn holonomy_2_is_invariant_under_rigid_motion_and_scales_as_one_over_length_squared() {
    let s = delaunay_ellipsoid(ELLIPSOID_AXES, 600, 8);
    let base = run(&s.mesh, method(Method::Holonomy2));
    let rot = DMat3::from_axis_angle(DVec3::new(-1.0, 0.5, 2.0).normalize(), 2.1);
    for scale in [1.0, 1e6, 1e-6] {
        let moved = s
            .mesh
            .map_positions(|p| rot * p * scale + DVec3::new(3.0, 1.0, -7.0) * scale);
        let c = run(&moved, method(Method::Holonomy2));
        let mut worst = 0.0f64;
        for (a, b) in base.faces.k.iter().zip(&c.faces.k) {
            if a.is_finite() {
                worst = worst.max((b * scale * scale - a).abs() / a.abs().max(1e-3));
            }
        }
        // Rounding in the fits and areas only (relative 1e-8: the quadric fits solve
        // 5 × 5 normal equations).
        assert!(worst < 1e-8, "scale {scale}: relative change {worst:e}");
    }
}

/// Relative RMS of `m` on each surface.
fn errors(surfaces: &[Surface], m: Method) -> Vec<(usize, f64)> {
    surfaces
        .iter()
        .map(|s| {
            let a = accuracy(s, m, Options::default()).unwrap();
            (a.faces, a.relative_rms)
        })
        .collect()
}

#[test]
fn holonomy_2_converges_on_irregular_meshes_and_beats_the_angle_defect() {
    // Seeds other than the README's (1), so the numbers there are not what is tuned here.
    let families: Vec<(&str, Vec<Surface>)> = vec![
        (
            "sphere",
            [300, 1200, 4800]
                .map(|n| delaunay_sphere(1.0, n, 11))
                .to_vec(),
        ),
        (
            "ellipsoid",
            [300, 1200, 4800]
                .map(|n| delaunay_ellipsoid(DVec3::new(1.0, 0.6, 0.8), n, 12))
                .to_vec(),
        ),
        (
            "cap",
            [300, 1200, 4800].map(|n| delaunay_cap(2.0, n, 13)).to_vec(),
        ),
    ];
    for (name, surfaces) in &families {
        let ours = errors(surfaces, Method::Holonomy2);
        let defect = errors(surfaces, Method::AngleDefect);
        let order = fitted_order(&ours);
        println!("{name}: holonomy-2 {ours:?} (order {order:.2}), angle defect {defect:?}");
        for w in ours.windows(2) {
            assert!(w[1].1 < w[0].1, "{name}: error grew {ours:?}");
        }
        assert!(order > 0.5, "{name}: order {order}");
        for (o, d) in ours.iter().zip(&defect) {
            assert!(
                o.1 <= d.1,
                "{name}: {o:?} worse than the angle defect {d:?}"
            );
        }
    }
}

#[test]
fn the_classical_baselines_converge_where_they_should() {
    // Quadric fit: on the irregular sphere; angle defect: on the regular cube-sphere.
    let q = errors(
        &[400, 1600, 6400].map(|n| delaunay_sphere(1.0, n, 21)),
        Method::Quadric,
    );
    assert!(fitted_order(&q) > 1.5, "quadric {q:?}");
    let ad = errors(
        &[8, 16, 32].map(zweibein::generate::cube_sphere),
        Method::AngleDefect,
    );
    assert!(fitted_order(&ad) > 1.5, "angle defect {ad:?}");
}

#[test]
fn the_paper_method_is_undefined_where_its_stencil_touches_an_irregular_vertex() {
    let s = delaunay_cap(2.0, 400, 9);
    let topo = Topology::build(&s.mesh).unwrap();
    let c = run(&s.mesh, method(Method::Paper));
    let irregular = |v: VertexId| !topo.is_boundary_vertex(v) && topo.valence(v) != 4;
    let mut defined = 0;
    for (f, u) in c.faces.undefined.iter().enumerate() {
        if u.is_none() {
            defined += 1;
            // The cell's own corners are all lattice vertices at least.
            assert!(
                topo.faces[f].iter().all(|&v| !irregular(VertexId(v))),
                "face {f} defined next to an irregular vertex"
            );
        }
    }
    // Split triangles: every quad has a centroid corner (valence 3), so nothing is defined;
    // the method reports that instead of values 168× off.
    assert_eq!(defined, 0, "{defined} faces defined");
    assert!(c.summary().undefined_faces["irregular-plaquette"] > 0);
    // On a jittered grid (valence 4 everywhere) the rule leaves the interior defined.
    let j = BuiltIn::JitteredTorus.generate(12);
    let c = run(&j.mesh, method(Method::Paper));
    assert_eq!(c.summary().defined_faces, j.mesh.faces.len());
}

/// A closed triangle soup through the quad conversion (every face split: no pair of these
/// triangles makes a flat-enough quad), as a user's file would go.
fn converted(positions: Vec<DVec3>, triangles: &[[u32; 3]]) -> QuadMesh {
    let mut soup = zweibein::mesh::PolygonSoup::new();
    soup.positions = positions;
    for t in triangles {
        soup.push_face(t);
    }
    let q = zweibein::mesh::quadify::quadify(&soup);
    assert!(q.conversion.split);
    // Sharp features: the new points stay on the flat faces.
    assert_eq!(q.conversion.new_points.as_ref().unwrap().on_fit, 0);
    std::sync::Arc::unwrap_or_clone(q.mesh)
}

#[test]
fn angle_defect_on_the_tetrahedron_and_octahedron_by_hand() {
    // Each face is split into (corner, midpoint, centroid, midpoint) quads; the quads' shorter
    // diagonal joins the two midpoints, so each corner keeps an equilateral triangle of side
    // s/2, non-obtuse: its Voronoi share at the corner is a third of √3/4 (s/2)².
    let cases = [
        (
            vec![
                DVec3::new(1.0, 1.0, 1.0),
                DVec3::new(1.0, -1.0, -1.0),
                DVec3::new(-1.0, 1.0, -1.0),
                DVec3::new(-1.0, -1.0, 1.0),
            ],
            vec![[0u32, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]],
            3.0, // faces per vertex
            8.0, // s²
            PI,  // 2π − 3 · π/3
        ),
        (
            vec![
                DVec3::X,
                DVec3::NEG_X,
                DVec3::Y,
                DVec3::NEG_Y,
                DVec3::Z,
                DVec3::NEG_Z,
            ],
            vec![
                [0, 2, 4],
                [2, 1, 4],
                [1, 3, 4],
                [3, 0, 4],
                [2, 0, 5],
                [1, 2, 5],
                [3, 1, 5],
                [0, 3, 5],
            ],
            4.0,
            2.0,
            2.0 * PI / 3.0, // 2π − 4 · π/3
        ),
    ];
    for (positions, triangles, faces_per_vertex, s2, defect) in cases {
        let n = positions.len();
        let mesh = converted(positions, &triangles);
        let c = run(&mesh, method(Method::AngleDefect));
        let v = c.vertices.as_ref().unwrap();
        let area = faces_per_vertex * 3f64.sqrt() / 4.0 * (s2 / 4.0) / 3.0;
        for i in 0..n {
            assert!((v.phi[i] - defect).abs() < 1e-12, "defect {}", v.phi[i]);
            assert!(
                (v.area[i] - area).abs() < 1e-12,
                "area {} vs {area}",
                v.area[i]
            );
            assert!((v.k[i] - defect / area).abs() < 1e-9, "K {}", v.k[i]);
        }
        // The new points are flat: no defect; Gauss–Bonnet over all vertices.
        assert!(v.phi[n..].iter().all(|p| p.abs() < 1e-12));
        assert!((v.phi.iter().sum::<f64>() - 2.0 * TAU).abs() < 1e-12);
    }
}

#[test]
fn the_quad_remesh_has_valence_3_and_5_singularities_only() {
    for m in [1, 3, 8] {
        let s = zweibein::generate::remesh::quad_remesh(DVec3::ONE, m);
        let topo = Topology::build(&s.mesh).unwrap();
        assert_eq!(topo.reoriented_faces, 0);
        assert!(topo.is_closed());
        assert_eq!(topo.euler_characteristic(), 2);
        assert_eq!(s.mesh.faces.len(), 60 * m * m);
        let (irregular, _) = topo.irregular_vertices();
        // 12 icosahedron corners of valence 5, 20 face centres of valence 3.
        assert_eq!(irregular, vec![(3, 20), (5, 12)], "m = {m}");
        for p in &s.mesh.positions {
            assert!((p.length() - 1.0).abs() < 1e-12);
        }
    }
}
