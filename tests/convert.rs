//! Any surface in: triangle pairing, quad conversion, height fields and point grids.

mod common;

use std::f64::consts::TAU;
use std::path::Path;

use glam::DVec3;
use zweibein::generate::irregular::delaunay_sphere_soup;
use zweibein::generate::{cube_sphere, peaks};
use zweibein::gravity::{Curvature, Method};
use zweibein::mesh::grid::{points_to_grid, GridOptions};
use zweibein::mesh::prepare::prepare;
use zweibein::mesh::quadify::quadify;
use zweibein::mesh::{self, PolygonSoup, QuadMesh};
use zweibein::pipeline::{Options, Pipeline};
use zweibein::progress::Silent;

fn run(mesh: &QuadMesh, method: Method) -> Curvature {
    let mut p = Pipeline::new(mesh.clone());
    let options = Options {
        method,
        ..Options::default()
    };
    (*p.run(options, &Silent).unwrap().curvature).clone()
}

fn total_over_2pi(c: &Curvature) -> f64 {
    c.vertices
        .as_ref()
        .unwrap()
        .phi
        .iter()
        .filter(|p| p.is_finite())
        .sum::<f64>()
        / TAU
}

#[test]
fn spot_pairs_back_into_its_quads() {
    let spot = common::spot_or_stand_in("convert_spot");
    let path = spot.path;
    let soup = mesh::read(&path).unwrap();
    let prepared = prepare(soup.clone(), &path).unwrap();
    let q = prepared.quadified.as_ref().unwrap();
    let quads = spot.quads;
    assert_eq!(q.conversion.paired, quads);
    assert!(!q.conversion.split);
    assert_eq!(prepared.mesh.faces.len(), quads);
    assert_eq!(prepared.mesh.positions.len(), spot.vertices);

    // The file lists each quad's two triangles one after the other (faces 2k, 2k + 1): an
    // independent record of the original quads, which the pairing never looks at.
    let original = q
        .origin
        .iter()
        .filter(|o| o[0].0 / 2 == o[1].0 / 2 && o[0].0 != o[1].0)
        .count();
    assert!(
        original as f64 >= 0.99 * quads as f64,
        "{original} of {quads} quads are the original ones"
    );

    let mut p = Pipeline::new(prepared.mesh.clone());
    let out = p.run(Options::default(), &Silent).unwrap();
    assert_eq!(out.topology.euler_characteristic(), 2);
    let total = total_over_2pi(&out.curvature);
    assert!((total - 2.0).abs() < 1e-9, "Σ Φ / 2π = {total}");
}

/// A cube-sphere's quads split along diagonals chosen by a hash, with some quads kept.
fn triangulated(mesh: &QuadMesh, keep_every: usize) -> PolygonSoup {
    let mut soup = PolygonSoup::new();
    soup.positions = mesh.positions.clone();
    for (f, q) in mesh.faces.iter().enumerate() {
        let h = (f as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 61;
        if keep_every > 0 && f % keep_every == 0 {
            soup.push_face(q);
        } else if h.is_multiple_of(2) {
            soup.push_face(&[q[0], q[1], q[2]]);
            soup.push_face(&[q[0], q[2], q[3]]);
        } else {
            soup.push_face(&[q[1], q[2], q[3]]);
            soup.push_face(&[q[1], q[3], q[0]]);
        }
    }
    soup
}

#[test]
fn mixed_triangles_and_quads_recover_the_quads_and_their_curvature() {
    let sphere = cube_sphere(12);
    let soup = triangulated(&sphere.mesh, 5);
    let prepared = prepare(soup, Path::new("mixed.obj")).unwrap();
    let c = &prepared.quadified.as_ref().unwrap().conversion;
    assert_eq!(c.output_faces, sphere.mesh.faces.len());
    assert_eq!(c.kept_quads + c.paired, sphere.mesh.faces.len());
    assert!(!c.split);
    // Same quads (as vertex sets), so the same vertex holonomy on the same vertices.
    let key = |q: &[u32; 4]| {
        let mut k = *q;
        k.sort_unstable();
        k
    };
    let mut a: Vec<_> = sphere.mesh.faces.iter().map(key).collect();
    let mut b: Vec<_> = prepared.mesh.faces.iter().map(key).collect();
    a.sort_unstable();
    b.sort_unstable();
    assert_eq!(a, b);
    let ours = run(&prepared.mesh, Method::Holonomy);
    let theirs = run(&sphere.mesh, Method::Holonomy);
    let (po, pt) = (
        &ours.vertices.as_ref().unwrap().phi,
        &theirs.vertices.as_ref().unwrap().phi,
    );
    for v in 0..po.len() {
        assert!(
            (po[v] - pt[v]).abs() < 1e-12,
            "vertex {v}: {} vs {}",
            po[v],
            pt[v]
        );
    }
}

/// A pentagonal prism: two pentagons and five quads, which forces the split.
fn prism() -> PolygonSoup {
    let mut soup = PolygonSoup::new();
    for z in [0.0, 1.0] {
        for i in 0..5 {
            let a = TAU * i as f64 / 5.0;
            soup.positions.push(DVec3::new(a.cos(), a.sin(), z));
        }
    }
    soup.push_face(&[4, 3, 2, 1, 0]);
    soup.push_face(&[5, 6, 7, 8, 9]);
    for i in 0..5u32 {
        let j = (i + 1) % 5;
        soup.push_face(&[i, j, j + 5, i + 5]);
    }
    soup
}

fn polygon_area(soup: &PolygonSoup, f: usize) -> f64 {
    let p: Vec<DVec3> = soup
        .face(f)
        .iter()
        .map(|&v| soup.positions[v as usize])
        .collect();
    let mut n = DVec3::ZERO;
    for i in 0..p.len() {
        n += p[i].cross(p[(i + 1) % p.len()]);
    }
    0.5 * n.length()
}

#[test]
fn polygons_are_split_into_conforming_quads_and_values_carry_back() {
    let soup = prism();
    let prepared = prepare(soup.clone(), Path::new("prism.obj")).unwrap();
    let q = prepared.quadified.as_ref().unwrap();
    let c = &q.conversion;
    assert!(c.split);
    // The pentagons through their centres, each side quad in two (a strip from one pentagon
    // to the other).
    assert_eq!(c.output_faces, 2 * 5 + 5 * 2);
    assert_eq!(c.split_faces, 7);
    assert_eq!(c.strip_quads, 5);
    assert_eq!(c.unchanged_quads, 0);
    // The two pentagon centres have valence 5.
    assert_eq!(c.irregular_introduced, 2);
    // Conforming and closed: the topology pairs every edge, χ = 2, and Gauss–Bonnet holds.
    let mut p = Pipeline::new(prepared.mesh.clone());
    let out = p.run(Options::default(), &Silent).unwrap();
    assert!(out.topology.is_closed());
    assert_eq!(out.topology.euler_characteristic(), 2);
    assert!((total_over_2pi(&out.curvature) - 2.0).abs() < 1e-12);

    // The origin weights of each input face add up to its area (the faces are planar).
    let mut covered = vec![0.0; soup.num_faces()];
    for o in &q.origin {
        for &(f, w) in o {
            covered[f as usize] += w;
        }
    }
    for (f, c) in covered.iter().enumerate() {
        assert!((c - polygon_area(&soup, f)).abs() < 1e-12, "face {f}");
    }
    // Carrying back: a constant stays constant; the area integral is kept.
    let ones = vec![3.5; c.output_faces];
    assert!(q
        .to_input_faces(&ones)
        .iter()
        .all(|v| (v - 3.5).abs() < 1e-12));
    let values: Vec<f64> = (0..c.output_faces).map(|i| (i as f64).sin()).collect();
    let back = q.to_input_faces(&values);
    let quad_integral: f64 = q
        .origin
        .iter()
        .zip(&values)
        .map(|(o, v)| (o[0].1 + o[1].1) * v)
        .sum();
    let face_integral: f64 = (0..soup.num_faces()).map(|f| covered[f] * back[f]).sum();
    assert!((quad_integral - face_integral).abs() < 1e-12);
}

#[test]
fn a_quad_mesh_with_two_triangles_splits_only_the_strips_between_them() {
    // The 16 × 16 cube-sphere with one edge welded shut: its two quads become triangles
    // that share only a vertex, so they cannot pair.
    let sphere = cube_sphere(16);
    let mut soup = sphere.mesh.to_soup();
    let [a, b, _, _] = sphere.mesh.faces[600];
    for i in &mut soup.face_indices {
        if *i == b {
            *i = a;
        }
    }
    let prepared = prepare(soup, Path::new("welded.obj")).unwrap();
    let q = prepared.quadified.as_ref().unwrap();
    let c = &q.conversion;
    assert_eq!(c.input_faces_by_arity, vec![(3, 2), (4, 1534)]);
    assert_eq!(c.unpaired_triangles, 2);
    assert!(c.split);
    // Splitting everything would give 4 · 1534 + 3 · 2 = 6142 quads; the strips touch a
    // few rings of the sphere (each about 4 · 16 quads long).
    assert_eq!(
        c.output_faces,
        1534 + c.strip_quads + 3 * c.crossed_quads + 2 * 3
    );
    assert!(
        c.strip_quads > 0 && c.strip_quads <= 6 * 4 * 16,
        "{}",
        c.strip_quads
    );
    assert_eq!(c.unchanged_quads, 1534 - c.strip_quads - c.crossed_quads);
    assert_eq!(c.split_faces, 2 + c.strip_quads + c.crossed_quads);
    assert!(c.output_faces < 1900, "{}", c.summary());
    // The quads from the triangles are marked (3 each).
    assert_eq!(q.from_non_quad.iter().filter(|x| **x).count(), 6);
    // Conforming and closed: χ = 2, Gauss–Bonnet of holonomy-2 to 1e-9.
    let mut p = Pipeline::new(prepared.mesh.clone());
    let out = p.run(Options::default(), &Silent).unwrap();
    assert!(out.topology.is_closed());
    assert_eq!(out.topology.euler_characteristic(), 2);
    let total = total_over_2pi(&run(&prepared.mesh, Method::Holonomy2));
    assert!((total - 2.0).abs() < 1e-9, "{total}");
    // Values carried back: a constant stays constant on every input face.
    let back = q.to_input_faces(&vec![1.25; c.output_faces]);
    assert!(back.iter().all(|v| (v - 1.25).abs() < 1e-12));
}

#[test]
fn an_unpairable_triangle_mesh_is_split_and_keeps_gauss_bonnet() {
    // A tetrahedron: four triangles, no perfect pairing into convex planar-ish quads.
    let mut soup = PolygonSoup::new();
    soup.positions = vec![
        DVec3::new(1.0, 1.0, 1.0),
        DVec3::new(1.0, -1.0, -1.0),
        DVec3::new(-1.0, 1.0, -1.0),
        DVec3::new(-1.0, -1.0, 1.0),
    ];
    for f in [[0u32, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]] {
        soup.push_face(&f);
    }
    let prepared = prepare(soup, Path::new("tetra.obj")).unwrap();
    let c = &prepared.quadified.as_ref().unwrap().conversion;
    assert!(c.split);
    assert_eq!(c.paired, 0);
    assert_eq!(c.output_faces, 12);
    assert_eq!(c.irregular_introduced, 4);
    let curvature = run(&prepared.mesh, Method::Holonomy);
    assert!((total_over_2pi(&curvature) - 2.0).abs() < 1e-12);
}

#[test]
fn quadify_is_deterministic() {
    let soup = triangulated(&cube_sphere(6).mesh, 0);
    let a = quadify(&soup);
    let b = quadify(&soup);
    assert_eq!(a.mesh, b.mesh);
}

#[test]
fn shuffled_xyz_peaks_rebuild_the_generator_grid() {
    let surface = peaks(60);
    let dir = common::scratch("xyz_peaks");
    let path = dir.join("peaks.xyz");
    // Shuffle by a fixed permutation (multiplicative hash order).
    let n = surface.mesh.positions.len();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by_key(|&i| (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
    let mut text = String::from("# peaks sampled at 60 x 60 points, shuffled\n");
    for &i in &order {
        let p = surface.mesh.positions[i];
        text += &format!("{} {} {}\n", p.x, p.y, p.z);
    }
    std::fs::write(&path, text).unwrap();
    let soup = mesh::read(&path).unwrap();
    let grid = soup.to_quad_mesh().unwrap();
    assert_eq!(grid.faces, surface.mesh.faces);
    for (a, b) in grid.positions.iter().zip(&surface.mesh.positions) {
        assert!((*a - *b).length() < 1e-12);
    }
    for method in [Method::Holonomy, Method::Paper] {
        let ours = run(&grid, method);
        let theirs = run(&surface.mesh, method);
        for f in 0..ours.faces.k.len() {
            let (a, b) = (ours.faces.k[f], theirs.faces.k[f]);
            assert!(
                (a.is_nan() && b.is_nan()) || (a - b).abs() < 1e-12,
                "{method:?} face {f}: {a} vs {b}"
            );
        }
    }
}

#[test]
fn grid_linking_names_the_points_that_are_not_grid_like() {
    let grid: Vec<DVec3> = (0..100)
        .map(|i| DVec3::new((i % 10) as f64, (i / 10) as f64, 0.0))
        .collect();
    assert_eq!(points_to_grid(&grid).unwrap().num_faces(), 81);
    // A duplicate point.
    let mut dup = grid.clone();
    dup.push(DVec3::new(3.0, 3.0, 1.0));
    let e = points_to_grid(&dup).unwrap_err();
    assert!(e.contains("point 34") && e.contains("point 101"), "{e}");
    // One point pushed far off its node: not one grid step from anything.
    let mut off = grid.clone();
    off[55] = DVec3::new(5.5, 5.45, 0.0);
    let e = points_to_grid(&off).unwrap_err();
    assert!(e.contains("point 56"), "{e}");
    // Random points.
    let random: Vec<DVec3> = (0..200u64)
        .map(|i| {
            let h = i.wrapping_mul(0x9E37_79B9_7F4A_7C15);
            DVec3::new(
                (h >> 40) as f64 / 16777216.0,
                ((h >> 16) & 0xFFFFFF) as f64 / 16777216.0,
                0.0,
            )
        })
        .collect();
    assert!(points_to_grid(&random).is_err());
    // A rotated, anisotropic grid still links.
    let (c, s) = (0.3f64.cos(), 0.3f64.sin());
    let rotated: Vec<DVec3> = grid
        .iter()
        .map(|p| DVec3::new(c * p.x - s * 1.5 * p.y, s * p.x + c * 1.5 * p.y, p.x * p.y))
        .collect();
    assert_eq!(points_to_grid(&rotated).unwrap().num_faces(), 81);
    // One cell, 2 × N, and spacings 30 : 1 (the nearest neighbours all along one axis) are
    // grids too, in any point order.
    let lattice = |w: usize, h: usize, dx: f64, dy: f64| -> Vec<DVec3> {
        let mut p: Vec<DVec3> = (0..w * h)
            .map(|i| DVec3::new((i % w) as f64 * dx, (i / w) as f64 * dy, (i % 3) as f64))
            .collect();
        p.reverse();
        p
    };
    for (w, h, dx, dy, faces) in [
        (2, 2, 1.0, 1.0, 1),
        (2, 7, 1.0, 1.0, 6),
        (9, 2, 0.5, 2.0, 8),
        (6, 5, 0.1, 3.0, 20),
        (5, 6, 3.0, 0.1, 20),
    ] {
        let g = lattice(w, h, dx, dy);
        let soup = points_to_grid(&g).unwrap_or_else(|e| panic!("{w}×{h}: {e}"));
        assert_eq!(soup.num_faces(), faces, "{w}×{h}");
    }
    // Points on one line are not.
    let line: Vec<DVec3> = (0..6).map(|i| DVec3::new(i as f64, 0.0, 0.0)).collect();
    let e = points_to_grid(&line).unwrap_err();
    assert!(e.contains("all points lie on one line"), "{e}");
}

#[test]
fn height_matrix_csv_matches_the_function_it_samples() {
    let dir = common::scratch("csv_grid");
    let path = dir.join("z.csv");
    let (w, h) = (7usize, 5usize);
    let f = |i: usize, j: usize| (i as f64 * 0.3).sin() + (j as f64 * 0.2).cos();
    let mut text = String::from("# heights\n");
    for j in 0..h {
        let row: Vec<String> = (0..w).map(|i| format!("{}", f(i, j))).collect();
        text += &row.join(",");
        text += "\n";
    }
    std::fs::write(&path, &text).unwrap();
    let options = GridOptions {
        dx: Some(0.5),
        dy: Some(0.25),
        ..GridOptions::default()
    };
    let soup = mesh::read_with(&path, &options).unwrap();
    assert_eq!(soup.num_faces(), (w - 1) * (h - 1));
    for j in 0..h {
        for i in 0..w {
            let p = soup.positions[j * w + i];
            assert_eq!(p, DVec3::new(0.5 * i as f64, 0.25 * j as f64, f(i, j)));
        }
    }
    // A hole (empty cell) removes the four cells around it.
    let holed = text.replacen(&format!("{}", f(3, 2)), "", 1);
    std::fs::write(&path, holed).unwrap();
    let soup = mesh::read(&path).unwrap();
    assert_eq!(soup.num_faces(), (w - 1) * (h - 1) - 4);
    assert!(soup.notes.iter().any(|n| n.contains("hole")));
}

#[test]
fn png_heightmaps_of_8_and_16_bits() {
    let dir = common::scratch("png_grid");
    let (w, h) = (9u32, 6u32);
    let value = |i: u32, j: u32| (i * 7 + j * 5) % 11;
    let path16 = dir.join("h16.png");
    let img16 = image::ImageBuffer::from_fn(w, h, |i, j| image::Luma([value(i, j) as u16 * 5000]));
    img16.save(&path16).unwrap();
    let path8 = dir.join("h8.png");
    let img8 = image::ImageBuffer::from_fn(w, h, |i, j| image::Luma([value(i, j) as u8 * 20]));
    img8.save(&path8).unwrap();
    let options = GridOptions {
        z_scale: 2.0,
        ..GridOptions::default()
    };
    for (path, max, step) in [(&path16, 65535.0, 5000.0), (&path8, 255.0, 20.0)] {
        let soup = mesh::read_with(path, &options).unwrap();
        assert_eq!(soup.num_faces(), ((w - 1) * (h - 1)) as usize);
        let d = 1.0 / 8.0;
        // Vertex (i, y) holds image row h − 1 − y.
        for y in 0..h {
            for i in 0..w {
                let p = soup.positions[(y * w + i) as usize];
                let expected = 2.0 * value(i, h - 1 - y) as f64 * step / max;
                assert!((p - DVec3::new(i as f64 * d, y as f64 * d, expected)).length() < 1e-12);
            }
        }
    }
    // A colour image is refused with the reason.
    let rgb = dir.join("rgb.png");
    image::RgbImage::new(4, 4).save(&rgb).unwrap();
    let e = mesh::read(&rgb).unwrap_err().to_string();
    assert!(e.contains("rgb.png") && e.contains("grayscale"), "{e}");
}

#[test]
fn split_points_go_onto_a_fit_of_the_surface_not_the_flat_faces() {
    let soup = delaunay_sphere_soup(1.0, 2000, 7);
    let q = quadify(&soup);
    assert!(q.conversion.split);
    let np = q.conversion.new_points.as_ref().unwrap();
    assert_eq!(np.placement, "quadric-fit");
    let new = q.mesh.positions.len() - soup.positions.len();
    assert_eq!(np.on_fit + np.flat, new);
    assert!(np.on_fit >= new * 99 / 100, "{np:?}");
    // A flat midpoint of a chord of length h lies h²/8 inside the unit sphere; the mean
    // edge here is about 0.08, so flat points would be ≥ 8e-4 off. On the fit they are
    // within the fit's O(h³) error.
    let h = {
        let (mut sum, mut count) = (0.0, 0);
        for f in 0..soup.num_faces() {
            let c = soup.face(f);
            for i in 0..3 {
                sum +=
                    soup.positions[c[i] as usize].distance(soup.positions[c[(i + 1) % 3] as usize]);
                count += 1;
            }
        }
        sum / count as f64
    };
    let worst = q.mesh.positions[soup.positions.len()..]
        .iter()
        .map(|p| (p.length() - 1.0).abs())
        .fold(0.0f64, f64::max);
    let mean: f64 = q.mesh.positions[soup.positions.len()..]
        .iter()
        .map(|p| (p.length() - 1.0).abs())
        .sum::<f64>()
        / new as f64;
    println!("h {h:.4}: new points off the sphere by {mean:.2e} on average, {worst:.2e} at most");
    assert!(mean < 0.05 * h * h / 8.0, "mean radial error {mean:e}");
    assert!(worst < 0.5 * h * h / 8.0, "worst radial error {worst:e}");
    // What the user gets: holonomy-2 on the converted mesh converges to K = 1 (the flat
    // placement stays at ≈ 100 % error at every N, README).
    let errors: Vec<f64> = [500, 2000, 8000]
        .iter()
        .map(|&n| {
            let q = quadify(&delaunay_sphere_soup(1.0, n, 8));
            let c = run(&q.mesh, Method::Holonomy2);
            let k: Vec<f64> = c
                .faces
                .k
                .iter()
                .copied()
                .filter(|k| k.is_finite())
                .collect();
            (k.iter().map(|k| (k - 1.0).powi(2)).sum::<f64>() / k.len() as f64).sqrt()
        })
        .collect();
    println!("holonomy-2 on converted spheres: {errors:?}");
    assert!(errors[1] < errors[0] && errors[2] < errors[1], "{errors:?}");
    assert!(errors[2] < 0.02, "{errors:?}");
}

#[test]
fn split_points_stay_flat_at_features() {
    // The prism's faces meet at 72° and 90°: no new point leaves its flat face.
    let soup = prism();
    let q = quadify(&soup);
    let np = q.conversion.new_points.as_ref().unwrap();
    assert_eq!(np.on_fit, 0, "{np:?}");
    for p in &q.mesh.positions[soup.positions.len()..] {
        let on_cap = p.z.abs() < 1e-12 || (p.z - 1.0).abs() < 1e-12;
        let r = (p.x * p.x + p.y * p.y).sqrt();
        // Side-face points lie on the flat sides (inside the circumscribed circle).
        assert!(on_cap || r <= 1.0 + 1e-12, "{p}");
    }
}

/// The pairing's size against an independent maximum matching of the same candidate graph
/// (Edmonds' blossom algorithm, petgraph), on random Delaunay spheres with triangles cut
/// out (boundaries, odd components, triangles with one candidate or none); and the pairs
/// are a matching of candidates.
#[test]
fn the_pairing_is_a_maximum_matching_of_its_candidates() {
    use petgraph::graph::UnGraph;
    use zweibein::mesh::quadify::candidate_pairs;
    let mut checked = 0;
    for seed in 1..=30u64 {
        let n = 12 + (seed as usize * 37) % 150;
        let sphere = delaunay_sphere_soup(1.0, n, seed);
        // Cut out about one triangle in `cut` (none for the first seeds: closed spheres).
        let cut = [0, 0, 0, 3, 5, 7, 11][seed as usize % 7];
        let mut soup = PolygonSoup::new();
        soup.positions = sphere.positions.clone();
        for f in 0..sphere.num_faces() {
            let h = (f as u64 ^ seed).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 58;
            if cut == 0 || !h.is_multiple_of(cut) {
                soup.push_face(sphere.face(f));
            }
        }
        let candidates = candidate_pairs(&soup);
        let graph = UnGraph::<(), ()>::from_edges(candidates.iter().copied());
        let maximum = petgraph::algo::maximum_matching(&graph).len();
        let q = quadify(&soup);
        assert_eq!(
            q.conversion.paired,
            maximum,
            "seed {seed}: {} triangles, {} candidates",
            soup.num_faces(),
            candidates.len()
        );
        // The pairs the quads were made of (a pair on a split strip makes two quads):
        // candidates, as many as counted, each triangle in one at most.
        let mut pairs: Vec<(u32, u32)> = q
            .origin
            .iter()
            .filter(|o| o[1].1 > 0.0 && o[0].0 != o[1].0)
            .map(|o| (o[0].0.min(o[1].0), o[0].0.max(o[1].0)))
            .collect();
        pairs.sort_unstable();
        pairs.dedup();
        assert_eq!(pairs.len(), q.conversion.paired, "seed {seed}");
        let mut used = vec![false; soup.num_faces()];
        for &(a, b) in &pairs {
            assert!(candidates.binary_search(&(a, b)).is_ok(), "({a}, {b})");
            assert!(!used[a as usize] && !used[b as usize], "({a}, {b}) reused");
            used[a as usize] = true;
            used[b as usize] = true;
        }
        checked += candidates.len();
    }
    assert!(checked > 2000, "only {checked} candidate pairs checked");
}

proptest::proptest! {
    /// The k-d tree's k nearest points against brute force: the same (distance², index)
    /// list, nearest first, ties by index — on random points with repeats and on lattices
    /// (many equal distances), any query and k.
    #[test]
    fn the_kd_tree_finds_what_brute_force_finds(
        raw in proptest::collection::vec((-4i32..4, -4i32..4, 0.0f64..1.0), 1..120),
        lattice in proptest::bool::ANY,
        query in (-5.0f64..5.0, -5.0f64..5.0),
        k in 1usize..12,
    ) {
        use glam::DVec2;
        use zweibein::mesh::grid::KdTree;
        let points: Vec<DVec2> = raw
            .iter()
            .map(|&(i, j, t)| {
                let p = DVec2::new(i as f64, j as f64);
                if lattice { p } else { p + DVec2::splat(t) }
            })
            .collect();
        // On the lattice, queries at half steps: many points at equal distances.
        let q = DVec2::new(query.0, query.1);
        let q = if lattice { (q * 2.0).round() / 2.0 } else { q };
        let tree = KdTree::new(&points);
        let mut all: Vec<(f64, u32)> = points
            .iter()
            .enumerate()
            .map(|(i, p)| (p.distance_squared(q), i as u32))
            .collect();
        all.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        all.truncate(k);
        proptest::prop_assert_eq!(tree.nearest(q, k), all);
    }
}

/// Preparing a defective triangle soup (repairs, pairing with its augmenting and improving
/// searches, the split and the fits all run) reports one stage, `preparing`, whose fraction
/// only grows and ends at 1, and gives the mesh preparing it silently gives. Cancelled at
/// any of its checks, it stops there: `MeshError::Cancelled` naming the file, and at most
/// one report per worker thread (a chunk already under way) after the cancel.
#[test]
fn preparing_reports_its_progress_and_stops_where_it_is_cancelled() {
    use zweibein::mesh::prepare::{prepare_reporting, prepare_with};
    use zweibein::mesh::repair::inject::{add_defects, Defect};
    use zweibein::progress::Stage;
    // Holes leave triangles unpaired (the split runs); fins and needles are repaired.
    let (soup, _) = add_defects(
        &delaunay_sphere_soup(1.0, 30_000, 5),
        6,
        &[Defect::Hole, Defect::Fin, Defect::Needle, Defect::Duplicate],
    );
    let path = Path::new("scan.obj");
    let options = zweibein::mesh::repair::Options::default();
    let silent = prepare_with(soup.clone(), path, &options).unwrap();
    assert!(silent.quadified.as_ref().unwrap().conversion.split);
    assert!(silent.repairs.non_manifold_edges.count > 0);

    let full = common::Recorder::new(None);
    let reported = prepare_reporting(soup.clone(), path, &options, &full).unwrap();
    assert_eq!(reported.mesh.positions, silent.mesh.positions);
    assert_eq!(reported.mesh.faces, silent.mesh.faces);
    let (checks, between) = full.assert_grew_to_one(Stage::Preparing);
    // Reports and checks on the way, not only at the start and end.
    assert!(between > 20, "{between} reports between 0 and 1");
    assert!(checks > 50, "{checks} checks");

    let threads = rayon::current_num_threads();
    for k in (0..checks).step_by(checks.div_ceil(25)) {
        let cut = common::Recorder::new(Some(k));
        match prepare_reporting(soup.clone(), path, &options, &cut) {
            Err(mesh::MeshError::Cancelled { path: p }) => assert_eq!(p, path),
            other => panic!(
                "cancelled at check {k} of {checks}: {:?}",
                other.map(|_| ())
            ),
        }
        let late = cut.reports_after_cancel.into_inner();
        assert!(
            late <= threads,
            "{late} reports after the cancel at check {k}"
        );
        // The fraction reached is about where the cancel came.
        let reached = cut
            .reports
            .into_inner()
            .unwrap()
            .last()
            .map_or(0.0, |r| r.1);
        assert!(
            reached < 1.0,
            "ran to the end after the cancel at check {k}"
        );
    }
}
