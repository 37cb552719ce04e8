//! Mesh readers: OBJ and glTF/GLB, their round trips, and every reader error.

mod common;

use std::path::Path;

use zweibein::generate::BuiltIn;
use zweibein::mesh::{self, MeshError, PolygonSoup};

fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Faces as loops of positions, so meshes can be compared whatever the vertex order.
fn face_positions(soup: &PolygonSoup) -> Vec<Vec<[f64; 3]>> {
    (0..soup.num_faces())
        .map(|f| {
            soup.face(f)
                .iter()
                .map(|&i| soup.positions[i as usize].to_array())
                .collect()
        })
        .collect()
}

#[test]
fn obj_reads_corner_forms_negative_indices_groups_comments() {
    let dir = common::scratch("obj_forms");
    let text = "# a comment\n\nmtllib none.mtl\no first\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n\
                vt 0 0\nvn 0 0 1\nf 1/1/1 2/1/1 3/1/1 4/1/1\n\
                g second # trailing comment\nv 2 0 0\nv 2 1 0\nf 2//1 5//1 6//1 3//1\n\
                o third\nf -4/1 -3/1 -2/1\n";
    let p = write(&dir, "forms.obj", text);
    let soup = mesh::read(&p).unwrap();
    assert_eq!(soup.faces_by_arity(), vec![(3, 1), (4, 2)]);
    // Three objects share vertices 2 and 3; merged, the mesh has the file's 6 vertices.
    assert_eq!(soup.positions.len(), 6);
    let faces = face_positions(&soup);
    assert_eq!(
        faces[0],
        vec![[0., 0., 0.], [1., 0., 0.], [1., 1., 0.], [0., 1., 0.]]
    );
    assert_eq!(
        faces[1],
        vec![[1., 0., 0.], [2., 0., 0.], [2., 1., 0.], [1., 1., 0.]]
    );
    // -4 -3 -2 with 6 vertices defined: vertices 3, 4, 5.
    assert_eq!(faces[2], vec![[1., 1., 0.], [0., 1., 0.], [2., 0., 0.]]);
    // The merged faces share an edge: one surface, not two.
    let stats = mesh::stats::stats(&soup);
    assert_eq!(stats.components, 1);
}

#[test]
fn obj_round_trip_of_every_builtin_is_exact() {
    let dir = common::scratch("obj_round_trip");
    for kind in BuiltIn::ALL {
        let surface = kind.generate(kind.min_resolution() + 5);
        let soup = surface.mesh.to_soup();
        let p = dir.join(format!("{kind:?}.obj"));
        mesh::obj::write(&soup, &p).unwrap();
        let back = mesh::read(&p).unwrap();
        // Shortest round-trip float formatting: the same f64 values, bit for bit.
        assert_eq!(face_positions(&back), face_positions(&soup), "{kind:?}");
        assert_eq!(back.positions.len(), soup.positions.len(), "{kind:?}");
        let quads = back.to_quad_mesh().unwrap();
        assert_eq!(quads.faces.len(), surface.mesh.faces.len());
    }
}

#[test]
fn glb_round_trip_applies_the_node_transform() {
    let dir = common::scratch("glb_round_trip");
    for kind in [BuiltIn::Sphere, BuiltIn::Torus, BuiltIn::Peaks] {
        let surface = kind.generate(6);
        let positions: Vec<[f32; 3]> = surface
            .mesh
            .positions
            .iter()
            .map(|p| p.as_vec3().to_array())
            .collect();
        let triangles: Vec<[u32; 3]> = surface
            .mesh
            .faces
            .iter()
            .flat_map(|&[a, b, c, d]| [[a, b, c], [a, c, d]])
            .collect();
        // Scale by 2 and translate by (1, 2, 3), column-major.
        let m = [
            2., 0., 0., 0., 0., 2., 0., 0., 0., 0., 2., 0., 1., 2., 3., 1.,
        ];
        let p = dir.join(format!("{kind:?}.glb"));
        common::write_glb(&p, &positions, &triangles, Some(m));
        let soup = mesh::read(&p).unwrap();
        assert_eq!(soup.num_faces(), triangles.len());
        assert_eq!(soup.positions.len(), positions.len());
        for (f, t) in triangles.iter().enumerate() {
            for (corner, &i) in soup.face(f).iter().zip(t) {
                let want = glam::DVec3::from(positions[i as usize].map(f64::from)) * 2.0
                    + glam::DVec3::new(1.0, 2.0, 3.0);
                let got = soup.positions[*corner as usize];
                // Exact: f32 inputs, and ×2 + small integers is exact in f64.
                assert_eq!(got, want, "{kind:?} face {f}");
            }
        }
        let stats = mesh::stats::stats(&soup);
        assert_eq!(
            stats.euler_characteristic,
            match kind {
                BuiltIn::Sphere => 2,
                BuiltIn::Torus => 0,
                _ => 1,
            }
        );
    }
}

#[test]
fn glb_mirroring_transform_keeps_outward_winding() {
    let dir = common::scratch("glb_mirror");
    let positions = [[0.0f32, 0., 0.], [1., 0., 0.], [0., 1., 0.]];
    let p = dir.join("mirror.glb");
    let m = [
        -1., 0., 0., 0., 0., 1., 0., 0., 0., 0., 1., 0., 0., 0., 0., 1.,
    ];
    common::write_glb(&p, &positions, &[[0, 1, 2]], Some(m));
    let soup = mesh::read(&p).unwrap();
    let f = soup.face(0);
    let q = |i: usize| soup.positions[f[i] as usize];
    let normal = (q(1) - q(0)).cross(q(2) - q(0));
    assert!(
        normal.z > 0.0,
        "winding flipped by the mirror: normal {normal}"
    );
}

#[test]
fn spot_reads_as_its_triangles() {
    let Some(p) = common::shared_mesh("spot_triangulated_quads.obj") else {
        return;
    };
    let soup = mesh::read(&p).unwrap();
    let s = mesh::stats::stats(&soup);
    assert_eq!(s.vertices, 2930);
    assert_eq!(s.faces_by_arity, vec![(3, 5856)]);
    assert!(s.closed());
    assert_eq!(s.euler_characteristic, 2);
    assert_eq!(s.components, 1);
}

fn read_err(dir: &Path, name: &str, text: &str) -> MeshError {
    let p = write(dir, name, text);
    match mesh::read(&p) {
        Ok(s) => panic!("{name}: expected an error, read {} faces", s.num_faces()),
        Err(e) => {
            // Every message names the file.
            assert!(e.to_string().contains(name), "{e}");
            e
        }
    }
}

#[test]
fn every_reader_error_names_file_element_and_expectation() {
    let dir = common::scratch("obj_errors");
    let quad = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";

    match mesh::read(&dir.join("missing.obj")) {
        Err(e @ MeshError::Unreadable { .. }) => assert!(e.to_string().contains("missing.obj")),
        other => panic!("{other:?}"),
    }
    match read_err(&dir, "mesh.stl", "solid x\n") {
        MeshError::UnknownExtension { ext, .. } => assert_eq!(ext, "stl"),
        other => panic!("{other:?}"),
    }
    match read_err(&dir, "badnum.obj", &format!("{quad}v 1 zero 2\nf 1 2 3\n")) {
        e @ MeshError::Parse { line: 5, .. } => assert!(e.to_string().contains("line 5"), "{e}"),
        other => panic!("{other:?}"),
    }
    match read_err(&dir, "badface.obj", &format!("{quad}\nf 1 x 3\n")) {
        MeshError::Parse { line: 6, .. } => {}
        other => panic!("{other:?}"),
    }
    match read_err(&dir, "range.obj", &format!("{quad}f 1 2 3 4\nf 1 2 9\n")) {
        e @ MeshError::IndexOutOfRange {
            face: 1,
            line: Some(6),
            index: 9,
            count: 4,
            ..
        } => assert!(e.to_string().contains("expected 1..=4"), "{e}"),
        other => panic!("{other:?}"),
    }
    match read_err(&dir, "negrange.obj", &format!("{quad}f -1 -2 -5\n")) {
        MeshError::IndexOutOfRange { index: -5, .. } => {}
        other => panic!("{other:?}"),
    }
    match read_err(&dir, "zero.obj", &format!("{quad}f 0 1 2\n")) {
        MeshError::IndexOutOfRange { index: 0, .. } => {}
        other => panic!("{other:?}"),
    }
    match read_err(&dir, "small.obj", &format!("{quad}f 1 2 3\nf 1 2\n")) {
        e @ MeshError::FaceTooSmall {
            face: 1,
            line: Some(6),
            arity: 2,
            ..
        } => assert!(e.to_string().contains("at least 3"), "{e}"),
        other => panic!("{other:?}"),
    }
    match read_err(&dir, "nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n") {
        e @ MeshError::NonFinite {
            vertex: 1,
            line: Some(2),
            ..
        } => assert!(e.to_string().contains("finite"), "{e}"),
        other => panic!("{other:?}"),
    }
    match read_err(&dir, "inf.obj", "v 0 0 inf\nv 1 0 0\nv 0 1 0\nf 1 2 3\n") {
        MeshError::NonFinite { vertex: 0, .. } => {}
        other => panic!("{other:?}"),
    }
    match read_err(&dir, "empty.obj", "# nothing here\n\n") {
        MeshError::Empty { .. } => {}
        other => panic!("{other:?}"),
    }
    match read_err(&dir, "verts_only.obj", quad) {
        MeshError::Empty { .. } => {}
        other => panic!("{other:?}"),
    }
    match read_err(&dir, "bad.glb", "this is not a glb") {
        MeshError::Gltf { .. } => {}
        other => panic!("{other:?}"),
    }
    match read_err(
        &dir,
        "bad.gltf",
        "{\"asset\": {\"version\": \"2.0\"}, \"meshes\": 7}",
    ) {
        MeshError::Gltf { .. } => {}
        other => panic!("{other:?}"),
    }
    match read_err(&dir, "noscene.gltf", "{\"asset\": {\"version\": \"2.0\"}}") {
        MeshError::Empty { .. } => {}
        other => panic!("{other:?}"),
    }
}

#[test]
fn gltf_index_beyond_positions_is_an_error() {
    let dir = common::scratch("gltf_range");
    let p = dir.join("range.glb");
    common::write_glb(
        &p,
        &[[0., 0., 0.], [1., 0., 0.], [0., 1., 0.]],
        &[[0, 1, 7]],
        None,
    );
    match mesh::read(&p) {
        Err(e @ MeshError::IndexOutOfRange { index: 7, .. }) => {
            assert!(e.to_string().contains("range.glb"))
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn writes_are_atomic_and_leave_no_temporary_files() {
    let dir = common::scratch("atomic");
    let p = dir.join("out.obj");
    let s = BuiltIn::Plane.generate(3).mesh.to_soup();
    mesh::obj::write(&s, &p).unwrap();
    mesh::obj::write(&s, &p).unwrap();
    let names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert_eq!(names, vec!["out.obj".to_string()]);
    // An unwritable place fails with an error, not a panic.
    assert!(mesh::obj::write(&s, &dir.join("no/such/dir/out.obj")).is_err());
}
