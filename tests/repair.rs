//! Issue 13's repairs: meshes with defects built here, repaired by `prepare` (and refused by
//! `prepare_with(.., &STRICT)`), with the repaired topology and the report checked.

mod common;

use std::path::Path;

use glam::DVec3;
use zweibein::gravity::Method;
use zweibein::mesh::prepare::{prepare, prepare_with};
use zweibein::mesh::repair::Options;
use zweibein::mesh::PolygonSoup;
use zweibein::topology::Topology;

const STRICT: Options = Options {
    strict: true,
    weld_tolerance: None,
};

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
    let strict = prepare_with(soup(&positions, &faces), path, &STRICT).unwrap();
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
    assert_eq!(topo.num_components(), 2);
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
    assert!(prepare_with(soup(&positions, &faces), path, &STRICT).is_err());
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
    // As the OBJ numbers its vertices: from 1.
    assert_eq!(v["repairs"]["split_vertices"]["first"][0], 3);
    let o = run(&["--strict"]);
    assert_eq!(o.status.code(), Some(1));
    // The third `v` line, as the repair report above names it.
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("input vertex 3 is non-manifold"),
        "{stderr}"
    );
}

/// The numbers following each `word` in `text` ("input vertex 3" → 3).
fn numbers_after(text: &str, word: &str) -> Vec<usize> {
    text.match_indices(word)
        .filter_map(|(i, _)| {
            let rest = &text[i + word.len()..];
            let digits: String = rest.chars().take_while(char::is_ascii_digit).collect();
            digits.parse().ok()
        })
        .collect()
}

/// `compute FILE` (with `extra`) on an OBJ written from `text`: its exit code and stderr.
fn compute_obj(name: &str, text: &str, extra: &[&str]) -> (Option<i32>, String) {
    let path = common::scratch("numbering").join(name);
    std::fs::write(&path, text).unwrap();
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_zweibein"))
        .arg("compute")
        .arg(&path)
        .args(extra)
        .output()
        .unwrap();
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// A Möbius band of `n` × 1 quads (each split into two triangles when `triangles`) as
/// OBJ text, after `prefix` (lines that shift the numbering: unused vertices, a face
/// repeated). Returns the text and its faces as the file numbers them (from 1).
fn moebius_obj(n: usize, triangles: bool, prefix: &str) -> (String, Vec<Vec<usize>>) {
    let shift = prefix.lines().filter(|l| l.starts_with("v ")).count();
    let mut text = prefix.to_string();
    for i in 0..n {
        let t = std::f64::consts::TAU * i as f64 / n as f64;
        for s in [-0.3, 0.3] {
            let r = 1.0 + s * (t / 2.0).cos();
            text += &format!(
                "v {} {} {}\n",
                r * t.cos(),
                r * t.sin(),
                s * (t / 2.0).sin()
            );
        }
    }
    let mut faces = prefix
        .lines()
        .filter(|l| l.starts_with("f "))
        .map(|l| l[2..].split(' ').map(|x| x.parse().unwrap()).collect())
        .collect::<Vec<Vec<usize>>>();
    for i in 0..n {
        let v = |k: usize| shift + k + 1;
        let (a, b) = (v(2 * i), v(2 * i + 1));
        // The last quad closes the band with a half twist: its far side is reversed.
        let (c, d) = if i + 1 < n {
            (v(2 * i + 2), v(2 * i + 3))
        } else {
            (v(1), v(0))
        };
        if triangles {
            faces.push(vec![a, c, b]);
            faces.push(vec![b, c, d]);
        } else {
            faces.push(vec![a, c, d, b]);
        }
    }
    let listed = prefix.lines().filter(|l| l.starts_with("f ")).count();
    for f in &faces[listed..] {
        let corners: Vec<String> = f.iter().map(|c| c.to_string()).collect();
        text += &format!("f {}\n", corners.join(" "));
    }
    (text, faces)
}

/// Issue 15, item 11: a fault the topology finds after the unused vertices are dropped,
/// faces repaired away and triangles paired into quads is named as the file numbers its
/// elements — checked against the file itself: the faces named hold the edge named.
#[test]
fn topology_faults_name_the_files_vertices_and_faces() {
    // Two unused vertices and a face repeated (dropped by the repairs) come first.
    let prefix = "v 9 9 9\nv 8 8 8\n";
    for (triangles, name) in [(false, "band_quads.obj"), (true, "band_triangles.obj")] {
        let (mut text, mut faces) = moebius_obj(12, triangles, prefix);
        // Repeat the first band face at the end: the repair drops it, not renumbering.
        let first = faces[0].clone();
        text += &format!(
            "f {}\n",
            first
                .iter()
                .map(|c| c.to_string())
                .collect::<Vec<_>>()
                .join(" ")
        );
        faces.push(first);
        let (code, stderr) = compute_obj(name, &text, &[]);
        assert_eq!(code, Some(1), "{stderr}");
        assert!(stderr.contains("not orientable"), "{stderr}");
        let ends = numbers_after(&stderr, "input vertex ");
        assert_eq!(ends.len(), 2, "{stderr}");
        assert!(
            ends.iter().all(|&v| v > 2),
            "unused vertices named: {stderr}"
        );
        // Each face named (a quad of the file, or the pair of triangles joined into one)
        // has both ends of the edge among its corners.
        let named: Vec<Vec<usize>> = if triangles {
            let pairs = numbers_after(&stderr, "input triangles ");
            let seconds = numbers_after(&stderr, " and ");
            assert_eq!(pairs.len(), 2, "{stderr}");
            pairs
                .iter()
                .map(|&a| {
                    let b = *seconds.iter().find(|&&b| b == a + 1 || b + 1 == a).unwrap();
                    [a, b].iter().flat_map(|&f| faces[f - 1].clone()).collect()
                })
                .collect()
        } else {
            let quads = numbers_after(&stderr, "input quad ");
            assert_eq!(quads.len(), 2, "{stderr}");
            quads.iter().map(|&f| faces[f - 1].clone()).collect()
        };
        for corners in &named {
            assert!(
                ends.iter().all(|v| corners.contains(v)),
                "{corners:?} does not hold the edge {ends:?}: {stderr}"
            );
        }
    }
    // Strict: two triangles of the file touching at one vertex, after an unused vertex.
    let text = "v 9 9 9\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv -1 0 0\nv 0 -1 0\nf 2 3 4\nf 2 5 6\n";
    let (code, stderr) = compute_obj("touching.obj", text, &["--strict"]);
    assert_eq!(code, Some(1), "{stderr}");
    assert!(
        stderr.contains("input vertex 2 is non-manifold"),
        "{stderr}"
    );
    // Strict refuses the fourth face (7 and 6 coincide), after a repeated face that is
    // dropped even then.
    let text = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 2 1 0\nv 2 1 0\n\
                f 1 2 3 4\nf 1 2 3 4\nf 2 5 6 3\nf 5 6 7\n";
    let (code, stderr) = compute_obj("sliver.obj", text, &["--strict"]);
    assert_eq!(code, Some(1), "{stderr}");
    assert!(stderr.contains("face 4: zero area"), "{stderr}");
}

/// The repaired soup's χ, boundary loops and components (by the soup statistics, an
/// independent count from the topology's).
fn shape_of(p: &zweibein::mesh::prepare::Prepared) -> (i64, usize, usize) {
    let s = zweibein::mesh::stats::stats(&p.soup);
    (s.euler_characteristic, s.boundary_loops, s.components)
}

#[test]
fn three_quads_on_one_edge_keep_the_flat_sheet_and_detach_the_fin() {
    // Pages A (y > 0) and B (y < 0) lie flat in z = 0 and wind consistently across the
    // edge 0–1; page C stands up in y = 0 and runs the edge as A does.
    let positions = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
        [1.0, -1.0, 0.0],
        [0.0, -1.0, 0.0],
        [1.0, 0.0, 1.0],
        [0.0, 0.0, 1.0],
    ];
    let faces: [&[u32]; 3] = [&[0, 1, 2, 3], &[1, 0, 5, 4], &[0, 1, 6, 7]];
    let path = Path::new("book.obj");
    let e = prepare_with(soup(&positions, &faces), path, &STRICT).unwrap_err();
    assert!(
        e.to_string().contains("edge (0, 1) is used by 3 faces"),
        "{e}"
    );
    let p = prepare(soup(&positions, &faces), path).unwrap();
    assert_eq!(p.repairs.non_manifold_edges.count, 1);
    assert_eq!(p.repairs.non_manifold_edges.first, vec![[0, 1]]);
    assert_eq!(p.repairs.detached_faces.first, vec![2]);
    assert_eq!(p.repairs.dropped_non_manifold_faces.count, 0);
    // C got its own copies of 0 and 1.
    assert_eq!(p.repairs.vertices_added, 2);
    assert_eq!(p.soup.num_faces(), 3);
    assert_eq!(p.soup.positions.len(), 10);
    // A + B is one disc, C another: χ = 2, two boundary loops, two components.
    assert_eq!(shape_of(&p), (2, 2, 2));
    let topo = Topology::build(&p.mesh).unwrap();
    assert_eq!(
        (topo.euler_characteristic(), topo.num_boundary_loops),
        (2, 2)
    );
    // A and B still share their edge: the sheet's vertex 0 is in both.
    let a = p.soup.face(0);
    let b = p.soup.face(1);
    assert!(a.contains(&0) && a.contains(&1) && b.contains(&0) && b.contains(&1));
    assert!(!p.soup.face(2).contains(&0) && !p.soup.face(2).contains(&1));
    // Every face touched a repaired place (0 and 1 are on all three).
    assert_eq!(p.repairs.touched, vec![true, true, true]);
    assert!(p.notes.iter().any(|n| n.contains("1 non-manifold edges")));
}

/// A triangulated cube whose vertex 0 has a twin `m` (at `offset` from it) taking its place
/// in one triangle, the gap closed by two needles (0, b, m) and (0, m, c): a closed surface
/// with two near-zero-area faces.
fn cube_with_needles(offset: f64) -> (Vec<[f64; 3]>, Vec<Vec<u32>>) {
    let mut positions: Vec<[f64; 3]> = (0..8).map(|i| common::cube_corner(i, 0.0, 1.0)).collect();
    let mut faces: Vec<Vec<u32>> = Vec::new();
    for q in common::CUBE_FACES {
        faces.push(vec![q[0], q[1], q[2]]);
        faces.push(vec![q[0], q[2], q[3]]);
    }
    let m = positions.len() as u32;
    positions.push([offset, 0.0, 0.0]);
    // The first triangle with vertex 0 first: (0, b, c) becomes (m, b, c).
    let t = faces.iter().position(|f| f[0] == 0).unwrap();
    let (b, c) = (faces[t][1], faces[t][2]);
    faces[t][0] = m;
    faces.push(vec![0, b, m]);
    faces.push(vec![0, m, c]);
    (positions, faces)
}

#[test]
fn needles_are_collapsed_and_the_surface_stays_closed() {
    let path = Path::new("needles.obj");
    for offset in [0.0, 1e-9] {
        let (positions, faces) = cube_with_needles(offset);
        let faces: Vec<&[u32]> = faces.iter().map(|f| &f[..]).collect();
        let strict = prepare_with(soup(&positions, &faces), path, &STRICT);
        if offset == 0.0 {
            let e = strict.unwrap_err().to_string();
            assert!(e.contains("face 12: zero area"), "{e}");
        }
        let p = prepare(soup(&positions, &faces), path).unwrap();
        assert_eq!(p.repairs.collapsed_needles.first, vec![12, 13], "{offset}");
        assert_eq!(p.repairs.collapse_removed_faces, 2);
        assert_eq!(p.repairs.dropped_degenerate_faces.count, 0);
        assert!(
            p.repairs.collapse_max_move <= offset,
            "{}",
            p.repairs.collapse_max_move
        );
        assert_eq!(p.soup.num_faces(), 12);
        assert_eq!(shape_of(&p), (2, 0, 1));
        let topo = Topology::build(&p.mesh).unwrap();
        assert!(topo.is_closed());
        let total = gauss_bonnet(&p.mesh);
        assert!((total - 2.0).abs() < 1e-9, "{total}");
    }
}

/// A torus as a u × v grid whose seam u = 0 ≡ 2π is stored twice, the copies `gap` apart (a
/// scan split for its texture).
fn seamed_torus(nu: usize, nv: usize, gap: f64) -> PolygonSoup {
    let mut s = PolygonSoup::new();
    for i in 0..=nu {
        for j in 0..nv {
            let u = std::f64::consts::TAU * i as f64 / nu as f64;
            let v = std::f64::consts::TAU * j as f64 / nv as f64;
            let r = 2.0 + v.cos();
            let shift = if i == nu { gap } else { 0.0 };
            s.positions
                .push(DVec3::new(r * u.cos() + shift, r * u.sin(), v.sin()));
        }
    }
    let id = |i: usize, j: usize| (i * nv + j % nv) as u32;
    for i in 0..nu {
        for j in 0..nv {
            s.push_face(&[id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    s
}

#[test]
fn a_seam_opens_the_surface_until_welded_within_a_tolerance() {
    let path = Path::new("seam.obj");
    let open = prepare(seamed_torus(24, 12, 1e-9), path).unwrap();
    // Cut along the seam: a cylinder, two boundary loops.
    assert_eq!(shape_of(&open), (0, 2, 1));
    assert!(open.repairs.is_empty());
    let weld = Options {
        strict: false,
        weld_tolerance: Some(1e-6),
    };
    let p = prepare_with(seamed_torus(24, 12, 1e-9), path, &weld).unwrap();
    assert_eq!(p.repairs.welded_vertices.count, 12);
    assert_eq!(
        p.repairs.welded_vertices.first,
        vec![288, 289, 290, 291, 292]
    );
    assert_eq!(shape_of(&p), (0, 0, 1));
    assert!(Topology::build(&p.mesh).unwrap().is_closed());
    assert!(p.notes.iter().any(|n| n.contains("welded 12 vertices")));
    // Only the seam's faces are marked as repaired.
    assert_eq!(p.repairs.touched_faces(), 2 * 12);
    let total = gauss_bonnet(&p.mesh);
    assert!(total.abs() < 1e-9, "{total}");
    // A tolerance below the gap welds nothing.
    let tight = Options {
        strict: false,
        weld_tolerance: Some(1e-12),
    };
    let p = prepare_with(seamed_torus(24, 12, 1e-9), path, &tight).unwrap();
    assert_eq!(p.repairs.welded_vertices.count, 0);
    assert_eq!(shape_of(&p), (0, 2, 1));
}

#[test]
fn small_components_are_kept_and_listed() {
    // A 12 × 12 grid (144 quads) and, far away, a single quad.
    let mut s = PolygonSoup::new();
    for i in 0..13 {
        for j in 0..13 {
            s.positions.push(DVec3::new(i as f64, j as f64, 0.0));
        }
    }
    for i in 0..12u32 {
        for j in 0..12u32 {
            let id = |a: u32, b: u32| a * 13 + b;
            s.push_face(&[id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    let n = s.positions.len() as u32;
    for p in [
        [50.0, 0.0, 0.0],
        [51.0, 0.0, 0.0],
        [51.0, 1.0, 0.0],
        [50.0, 1.0, 0.0],
    ] {
        s.positions.push(DVec3::from_array(p));
    }
    s.push_face(&[n, n + 1, n + 2, n + 3]);
    let p = prepare(s, Path::new("islands.obj")).unwrap();
    assert_eq!(p.repairs.small_components.count, 1);
    let c = p.repairs.small_components.first[0];
    assert_eq!((c.first_face, c.faces), (144, 1));
    assert_eq!(p.soup.num_faces(), 145, "kept");
    assert!(p
        .notes
        .iter()
        .any(|n| n.contains("kept 1 small components")
            && n.contains("from input face 144 (1 faces)")));
    // Listing is not repairing.
    assert!(p.repairs.is_empty());
}

#[test]
fn obj_groups_keep_the_files_vertex_numbering() {
    // Two objects share the edge 2–3 by index; vertices 5 and 6 coincide but are distinct
    // records, and vertex 1 (the second record) is used by nobody. Nothing is welded: faces
    // 1 and 2 stay apart along 5 | 6.
    let text = "v 0 0 0\nv 9 9 9\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 2 0 0\nv 2 1 0\n\
                o first\nf 1 3 4 5\ng second\nf 3 6 8 4\nf 3 7 8\n";
    let soup = zweibein::mesh::obj::read_bytes(Path::new("groups.obj"), text.as_bytes()).unwrap();
    assert_eq!(
        soup.positions.len(),
        8,
        "the file's vertices, unused ones included"
    );
    assert_eq!(soup.face(0), &[0, 2, 3, 4]);
    assert_eq!(soup.face(1), &[2, 5, 7, 3]);
    assert_eq!(soup.face(2), &[2, 6, 7]);
    assert_eq!(soup.positions[5], soup.positions[6]);
    assert_eq!(soup.positions[7], DVec3::new(2.0, 1.0, 0.0));
    // Edges 4 + 4 + 3, one shared (2–3); welding 6 into 5 would share two more.
    let s = zweibein::mesh::stats::stats(&soup);
    assert_eq!((s.edges, s.boundary_edges, s.isolated_vertices), (10, 9, 1));
    let p = prepare(soup, Path::new("groups.obj")).unwrap();
    assert!(p
        .notes
        .iter()
        .any(|n| n.contains("dropped 1 vertices that no face uses")));
    assert!(!p.notes.iter().any(|n| n.contains("weld")), "{:?}", p.notes);
}

#[test]
fn a_fin_joined_to_the_sheet_at_both_ends_is_dropped_as_a_last_resort() {
    // A and B form the sheet across edge a–b; the fin C on the same edge is tied to A at a
    // (through E) and to B at b (through F), so splitting vertices cannot detach it.
    let positions = [
        [0.0, 0.0, 0.0],  // a
        [1.0, 0.0, 0.0],  // b
        [0.5, 1.0, 0.0],  // p
        [0.5, -1.0, 0.0], // q
        [0.5, 0.0, 1.0],  // r
    ];
    let faces: [&[u32]; 5] = [&[0, 1, 2], &[1, 0, 3], &[0, 1, 4], &[0, 4, 2], &[1, 4, 3]];
    let p = prepare(soup(&positions, &faces), Path::new("fin.obj")).unwrap();
    assert_eq!(p.repairs.non_manifold_edges.first, vec![[0, 1]]);
    assert_eq!(p.repairs.dropped_non_manifold_faces.first, vec![2]);
    assert_eq!(p.soup.num_faces(), 4);
    let s = zweibein::mesh::stats::stats(&p.soup);
    assert_eq!(s.non_manifold_edges, 0);
    assert!(Topology::build(&p.mesh).is_ok());
}

#[test]
fn info_and_compute_report_the_repaired_surface_and_weld_on_request() {
    let dir = common::scratch("repair_info");
    let bin = env!("CARGO_BIN_EXE_zweibein");
    let corpus = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/corpus");
    let json = |args: &[&std::ffi::OsStr]| {
        let o = std::process::Command::new(bin).args(args).output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()
    };
    let edge = corpus.join("obj_non_manifold_edge.obj");
    let v = json(&["info".as_ref(), edge.as_os_str(), "--json".as_ref()]);
    assert_eq!(v["non_manifold_edges"], 1, "the file as it is");
    assert_eq!(v["repairs"]["non_manifold_edges"]["first"][0][0], 1);
    assert_eq!(v["repaired"]["non_manifold_edges"], 0);
    assert_eq!(v["repaired"]["components"], 2);
    assert_eq!(v["repaired"]["euler_characteristic"], 2);
    let v = json(&["compute".as_ref(), edge.as_os_str(), "--json".as_ref()]);
    assert_eq!(v["repairs"]["detached_faces"]["first"][0], 3);
    assert_eq!(v["components"], 2);
    assert_eq!(v["boundary_loops"], 2);
    // The seamed torus through the binary: open, then closed with --weld-tolerance.
    let torus = dir.join("seam.obj");
    zweibein::mesh::obj::write(&seamed_torus(24, 12, 1e-9), &torus).unwrap();
    let v = json(&["compute".as_ref(), torus.as_os_str(), "--json".as_ref()]);
    assert_eq!(v["boundary_loops"], 2);
    let v = json(&[
        "compute".as_ref(),
        torus.as_os_str(),
        "--json".as_ref(),
        "--weld-tolerance".as_ref(),
        "1e-6".as_ref(),
    ]);
    assert_eq!(v["boundary_loops"], 0);
    assert_eq!(v["repairs"]["welded_vertices"]["count"], 12);
    assert!(v["holonomy_total_over_2pi"].as_f64().unwrap().abs() < 1e-9);
    let o = std::process::Command::new(bin)
        .args(["info", "--weld-tolerance", "-1"])
        .arg(&torus)
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(2),
        "a negative tolerance is bad usage"
    );
}

#[test]
fn a_scan_like_mesh_with_every_defect_is_repaired_to_the_expected_surface() {
    use zweibein::mesh::repair::inject::{add_defects, Defect};
    // 2 000 random points on the unit sphere, Delaunay triangles (the shape of a scan).
    let sphere = zweibein::generate::irregular::delaunay_sphere_soup(1.0, 2000, 1);
    let (soup, injected) = add_defects(&sphere, 3, &Defect::ALL);
    assert_eq!(
        (
            injected.holes,
            injected.fins,
            injected.bowties,
            injected.needle_pairs,
            injected.duplicates
        ),
        (3, 3, 3, 3, 3)
    );
    let path = Path::new("scan.obj");
    assert!(prepare_with(soup.clone(), path, &STRICT).is_err());
    let p = prepare(soup, path).unwrap();
    let r = &p.repairs;
    assert_eq!(r.non_manifold_edges.count, 3);
    assert_eq!(r.detached_faces.count, 3);
    assert_eq!(r.collapsed_needles.count, 6, "two needles per twin");
    assert_eq!(r.dropped_duplicate_faces.count, 3);
    // The bow-ties' apexes, and both ends of each fin's edge, split.
    assert_eq!(r.split_vertices.count, 3 + 2 * 3);
    // Fins and bow-ties become triangles of their own, kept and listed as small.
    assert_eq!(r.small_components.count, 6);
    // The sphere with 3 holes (χ = −1) and 6 separate triangles (χ = 1 each).
    assert_eq!(shape_of(&p), (-1 + 6, 3 + 6, 7));
    let topo = Topology::build(&p.mesh).unwrap();
    assert_eq!(topo.euler_characteristic(), 5);
    assert_eq!(topo.num_boundary_loops, 9);
    assert_eq!(topo.num_components(), 7);

    // Without holes, fins and bow-ties the repaired sphere is closed again, and holonomy-2's
    // Gauss–Bonnet holds on it to 1e-9.
    let (soup, _) = add_defects(&sphere, 3, &[Defect::Needle, Defect::Duplicate]);
    let p = prepare(soup, path).unwrap();
    assert_eq!(p.repairs.collapsed_needles.count, 6);
    assert_eq!(shape_of(&p), (2, 0, 1));
    let total = gauss_bonnet(&p.mesh);
    assert!((total - 2.0).abs() < 1e-9, "{total}");
}

#[test]
fn a_vanishing_weld_tolerance_neither_hangs_nor_welds_the_distinct() {
    // 80 400 vertices: with a cell per 1e-300 of the diagonal every point would fall in the
    // same saturated grid cell and the weld would compare all pairs.
    let s = seamed_torus(400, 200, 1e-6);
    let tiny = Options {
        strict: false,
        weld_tolerance: Some(1e-300),
    };
    let p = prepare_with(s, Path::new("tiny.obj"), &tiny).unwrap();
    assert_eq!(p.repairs.welded_vertices.count, 0);
    let d = p.repairs.weld_distance.unwrap();
    assert!(d > 0.0 && d < 1e-10, "{d}");
    assert_eq!(shape_of(&p), (0, 2, 1));
}

/// One stray vertex far out — at 1e300, where squares of coordinates overflow, as a broken
/// export may write — costs its own faces, not the mesh: the bulk of the coordinates sets
/// the unit scale (scaling by the stray one had pushed every other face's area to zero and
/// refused the file as all degenerate), the stray vertex's faces go as the needles they
/// are, and the rest is prepared and computed: nearly every face has a K, their median that
/// of the sphere without the stray vertex.
#[test]
fn a_stray_vertex_far_out_costs_its_faces_not_the_mesh() {
    let sphere = zweibein::generate::irregular::delaunay_sphere_soup(1.0, 2000, 1);
    // The median K over the faces that have one, and their share of the faces.
    let median_k = |p: &zweibein::mesh::prepare::Prepared| {
        let mut pipeline =
            zweibein::pipeline::Pipeline::for_prepared(p, Path::new("stray.obj")).unwrap();
        let options = zweibein::pipeline::Options {
            method: Method::Holonomy,
            ..Default::default()
        };
        let out = pipeline.run(options, &zweibein::progress::Silent).unwrap();
        let all = &out.curvature.faces.k;
        let mut k: Vec<f64> = all.iter().copied().filter(|k| k.is_finite()).collect();
        k.sort_by(f64::total_cmp);
        (k[k.len() / 2], k.len() as f64 / all.len() as f64)
    };
    let (clean, _) = median_k(&prepare(sphere.clone(), Path::new("stray.obj")).unwrap());
    for far in [1e60, 1e300] {
        let mut soup = sphere.clone();
        soup.positions[5] = DVec3::new(far, 0.0, 0.0);
        let p = prepare(soup, Path::new("stray.obj")).unwrap();
        assert!(p.repairs.collapsed_needles.count > 0, "{far:e}");
        assert!(
            p.mesh.positions.iter().all(|q| q.length() < 1.5),
            "{far:e}: the stray vertex stays"
        );
        assert!(
            !p.notes
                .iter()
                .any(|n| n.contains("coordinates of magnitude")),
            "{far:e}: computed at a scale: {:?}",
            p.notes
        );
        let (median, defined) = median_k(&p);
        println!("{far:e}: median K {median}, {clean} without the stray vertex");
        assert!(defined > 0.9, "{far:e}: {defined} of the faces have a K");
        assert!(
            (median / clean - 1.0).abs() < 0.005,
            "{far:e}: median K {median}, {clean} without the stray vertex"
        );
    }
}
