//! Issue 13's repairs: meshes with defects built here, repaired by `prepare` (and refused by
//! `prepare_with(.., strict)`), with the repaired topology and the report checked.

mod common;

use std::path::Path;

use glam::DVec3;
use zweibein::gravity::Method;
use zweibein::mesh::prepare::{prepare, prepare_with};
use zweibein::mesh::PolygonSoup;
use zweibein::topology::Topology;

fn soup(positions: &[[f64; 3]], faces: &[&[u32]]) -> PolygonSoup {
    let mut s = PolygonSoup::new();
    s.positions = positions.iter().map(|&p| DVec3::from_array(p)).collect();
    for f in faces {
        s.push_face(f);
    }
    s
}

/// Σ Φ_v / 2π of holonomy-2 on a prepared mesh.
fn gauss_bonnet(mesh: &zweibein::mesh::QuadMesh) -> f64 {
    common::curvature(mesh, Method::Holonomy2)
        .summary()
        .total_over_2pi
        .unwrap()
}

#[test]
fn two_cubes_touching_at_a_corner_are_split_into_two_closed_surfaces() {
    // Cube A = [0, 1]³ and cube B = [-1, 0]³ share the vertex 0 = (0, 0, 0), as two cones
    // touch at their apex: its faces form two fans.
    let mut positions: Vec<[f64; 3]> = (0..8).map(|i| common::cube_corner(i, 0.0, 1.0)).collect();
    // B's corner i (at corner(i) − 1) is vertex 8 + i for i < 7; its corner 7 is the
    // origin, vertex 0.
    for i in 0..7u32 {
        positions.push(common::cube_corner(i, -1.0, 0.0));
    }
    let b = |i: u32| if i == 7 { 0 } else { 8 + i };
    let mut faces: Vec<Vec<u32>> = common::CUBE_FACES.iter().map(|f| f.to_vec()).collect();
    for f in common::CUBE_FACES {
        faces.push(f.iter().map(|&i| b(i)).collect());
    }
    let faces: Vec<&[u32]> = faces.iter().map(|f| &f[..]).collect();
    let path = Path::new("cubes.obj");
    // Strict: nothing is split, and the topology refuses the vertex, naming it.
    let strict = prepare_with(soup(&positions, &faces), path, true).unwrap();
    let e = Topology::build(&strict.mesh).unwrap_err();
    assert!(e.to_string().contains("vertex 0 is non-manifold"), "{e}");

    let p = prepare(soup(&positions, &faces), path).unwrap();
    assert_eq!(p.repairs.split_vertices.count, 1);
    assert_eq!(p.repairs.split_vertices.first, vec![0]);
    assert_eq!(p.repairs.vertices_added, 1);
    assert!(
        p.notes
            .iter()
            .any(|n| n.contains("split 1 non-manifold vertices")),
        "{:?}",
        p.notes
    );
    assert_eq!(p.soup.positions.len(), 16);
    assert_eq!(p.soup.num_faces(), 12);
    let topo = Topology::build(&p.mesh).unwrap();
    assert_eq!(topo.num_components, 2);
    assert_eq!(topo.num_boundary_loops, 0);
    assert_eq!(topo.euler_characteristic(), 4);
    // Gauss–Bonnet of the repaired surface: two spheres.
    let total = gauss_bonnet(&p.mesh);
    assert!((total - 4.0).abs() < 1e-9, "{total}");
}

#[test]
fn a_cube_with_a_sliver_a_duplicate_and_a_repeated_corner_is_mended() {
    let mut positions: Vec<[f64; 3]> = (0..8)
        .map(|i| [(i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64])
        .collect();
    positions.push([0.5, 0.0, 0.0]); // 8: the midpoint of edge 0–1, used only by the sliver
    let faces: [&[u32]; 9] = [
        &[0, 2, 3, 1],
        &[4, 5, 7, 6],
        &[0, 1, 5, 4],
        &[2, 6, 7, 3],
        &[0, 4, 6, 2],
        &[1, 3, 7, 7, 5], // repeated corner: merged into a quad
        &[0, 1, 8],       // zero-area sliver along an edge: dropped
        &[4, 5, 7, 6],    // duplicate of face 1: dropped
        &[2, 2, 6],       // two distinct corners: dropped
    ];
    let path = Path::new("cube.obj");
    assert!(prepare_with(soup(&positions, &faces), path, true).is_err());
    let p = prepare(soup(&positions, &faces), path).unwrap();
    assert_eq!(p.repairs.merged_corners.first, vec![5, 8]);
    assert_eq!(p.repairs.dropped_degenerate_faces.first, vec![6, 8]);
    assert!(
        p.notes.iter().any(|n| n.contains("duplicate faces")),
        "{:?}",
        p.notes
    );
    assert!(p
        .notes
        .iter()
        .any(|n| n.contains("dropped 1 vertices that no face uses")));
    assert_eq!(p.soup.num_faces(), 6);
    assert!(p.quadified.is_none(), "all quads again: nothing to convert");
    let topo = Topology::build(&p.mesh).unwrap();
    assert!(topo.is_closed());
    assert_eq!(topo.euler_characteristic(), 2);
    let total = gauss_bonnet(&p.mesh);
    assert!((total - 2.0).abs() < 1e-9, "{total}");
}

#[test]
fn compute_reports_repairs_and_strict_refuses() {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("repair_cli");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bowtie.obj");
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/corpus/obj_bowtie_vertex.obj"),
        &path,
    )
    .unwrap();
    let run = |extra: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_zweibein"))
            .arg("compute")
            .arg(&path)
            .args(extra)
            .output()
            .unwrap()
    };
    let o = run(&["--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["repairs"]["split_vertices"]["count"], 1);
    assert_eq!(v["repairs"]["split_vertices"]["first"][0], 2);
    let o = run(&["--strict"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("vertex 2 is non-manifold"));
}
