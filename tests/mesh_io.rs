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

/// What valid OBJ allows is read, and what is not a face is ignored with a note: a BOM,
/// `v x y z w`, vertex colours, inline comments, a bare `usemtl`, `l` and `p` records.
#[test]
fn obj_reads_boms_vertex_colours_and_ignores_lines_and_points() {
    let dir = common::scratch("obj_valid_extras");
    let plain = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 2 1 0\n\
                 f 1 2 3 4\nf 2 5 6 3\n";
    let want = face_positions(&mesh::read(&write(&dir, "plain.obj", plain)).unwrap());
    let variants = [
        ("bom.obj", format!("\u{feff}{plain}")),
        (
            "extras.obj",
            "v 0 0 0 1.0 # w\nv 1 0 0 0.5 0.5 0.5\nv 1 1 0 0.1 0.2 0.3 1.0\n\
             v 0 1 0\nv 2 0 0\nv 2 1 0\nusemtl\nf 1 2 3 4 # the first face\n\
             l 1 2 5\np 6\nf 2 5 6 3\n"
                .to_string(),
        ),
    ];
    for (name, text) in variants {
        let soup = mesh::read(&write(&dir, name, &text)).unwrap();
        assert_eq!(face_positions(&soup), want, "{name}");
    }
    let soup = mesh::read(&dir.join("extras.obj")).unwrap();
    assert!(
        soup.notes
            .iter()
            .any(|n| n.contains("2 line and point records (l, p) ignored, the first at line 9")),
        "{:?}",
        soup.notes
    );
    // A CSV height matrix with a BOM reads as without.
    let csv = "0,1\n2,3\n";
    let a = mesh::read(&write(&dir, "h.csv", csv)).unwrap();
    let b = mesh::read(&write(&dir, "h_bom.csv", &format!("\u{feff}{csv}"))).unwrap();
    assert_eq!(face_positions(&a), face_positions(&b));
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
    let spot = common::spot_or_stand_in("mesh_io_spot");
    let soup = mesh::read(&spot.path).unwrap();
    let s = mesh::stats::stats(&soup);
    assert_eq!(s.vertices, spot.vertices);
    assert_eq!(s.faces_by_arity, vec![(3, 2 * spot.quads)]);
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
    match read_err(&dir, "mesh.fbx", "solid x\n") {
        MeshError::UnknownExtension { ext, .. } => assert_eq!(ext, "fbx"),
        other => panic!("{other:?}"),
    }
    match read_err(&dir, "empty.stl", "solid x\nendsolid x\n") {
        e @ MeshError::Empty { .. } => assert!(e.to_string().contains("empty.stl")),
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
    // Faces and vertices as the OBJ numbers them: from 1.
    match read_err(&dir, "range.obj", &format!("{quad}f 1 2 3 4\nf 1 2 9\n")) {
        e @ MeshError::IndexOutOfRange {
            face: 2,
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
            face: 2,
            line: Some(6),
            arity: 2,
            ..
        } => assert!(e.to_string().contains("at least 3"), "{e}"),
        other => panic!("{other:?}"),
    }
    match read_err(&dir, "nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n") {
        e @ MeshError::NonFinite {
            vertex: 2,
            line: Some(2),
            ..
        } => assert!(e.to_string().contains("finite"), "{e}"),
        other => panic!("{other:?}"),
    }
    match read_err(&dir, "inf.obj", "v 0 0 inf\nv 1 0 0\nv 0 1 0\nf 1 2 3\n") {
        MeshError::NonFinite { vertex: 1, .. } => {}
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
        // glTF numbers its vertices and triangles from 0.
        Err(
            e @ MeshError::IndexOutOfRange {
                index: 7, face: 0, ..
            },
        ) => {
            assert!(e.to_string().contains("range.glb"), "{e}");
            assert!(
                e.to_string()
                    .ends_with("expected 0..=2 (the file has 3 vertices)"),
                "{e}"
            );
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

/// A polygon mesh with triangles, quads and a pentagon: a closed "house" (a cube with a
/// roof ridge), for the format round trips.
fn house() -> PolygonSoup {
    let mut soup = PolygonSoup::new();
    soup.positions = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
        [1.0, 0.0, 1.0],
        [1.0, 1.0, 1.0],
        [0.0, 1.0, 1.0],
        [0.5, 0.0, 1.5],
        [0.5, 1.0, 1.5],
    ]
    .map(glam::DVec3::from_array)
    .to_vec();
    for f in [
        &[0u32, 3, 2, 1][..],
        &[0, 1, 5, 8, 4],
        &[3, 7, 9, 6, 2],
        &[1, 2, 6, 5],
        &[0, 4, 7, 3],
        &[4, 8, 9, 7],
        &[5, 6, 9, 8],
    ] {
        soup.push_face(f);
    }
    soup
}

/// A binary PLY writer written here from the format's description (independent of the
/// library's reader and exporter), with extra vertex properties and an extra element the
/// reader must skip.
fn write_binary_ply(soup: &PolygonSoup, big: bool) -> Vec<u8> {
    let mut out = format!(
        "ply\nformat {} 1.0\ncomment test\nelement vertex {}\nproperty double x\nproperty float nx\n\
         property double y\nproperty double z\nproperty uchar red\nelement face {}\n\
         property uchar flags\nproperty list ushort uint vertex_indices\n\
         element edge 1\nproperty int vertex1\nproperty int vertex2\nend_header\n",
        if big { "binary_big_endian" } else { "binary_little_endian" },
        soup.positions.len(),
        soup.num_faces()
    )
    .into_bytes();
    let put = |b: &[u8], out: &mut Vec<u8>| {
        if big {
            out.extend(b.iter().rev());
        } else {
            out.extend_from_slice(b);
        }
    };
    for p in &soup.positions {
        put(&p.x.to_le_bytes(), &mut out);
        put(&0.5f32.to_le_bytes(), &mut out);
        put(&p.y.to_le_bytes(), &mut out);
        put(&p.z.to_le_bytes(), &mut out);
        out.push(200);
    }
    for f in 0..soup.num_faces() {
        out.push(7);
        let c = soup.face(f);
        put(&(c.len() as u16).to_le_bytes(), &mut out);
        for &v in c {
            put(&v.to_le_bytes(), &mut out);
        }
    }
    put(&0i32.to_le_bytes(), &mut out);
    put(&1i32.to_le_bytes(), &mut out);
    out
}

#[test]
fn binary_ply_round_trips_in_both_byte_orders() {
    let dir = common::scratch("ply_round_trip");
    let house = house();
    for big in [false, true] {
        let p = dir.join(if big { "be.ply" } else { "le.ply" });
        std::fs::write(&p, write_binary_ply(&house, big)).unwrap();
        let soup = mesh::read(&p).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(soup.positions, house.positions, "big endian: {big}");
        assert_eq!(face_positions(&soup), face_positions(&house));
        assert_eq!(soup.faces_by_arity(), vec![(4, 5), (5, 2)]);
    }
    // ASCII, with comments and a property order of our own.
    let text = "ply\nformat ascii 1.0\ncomment a house\nelement vertex 10\nproperty float z\n\
                property float y\nproperty float x\nelement face 7\n\
                property list uchar int vertex_index\nend_header\n"
        .to_string()
        + &house
            .positions
            .iter()
            .map(|p| format!("{} {} {}\n", p.z, p.y, p.x))
            .collect::<String>()
        + &(0..house.num_faces())
            .map(|f| {
                let c = house.face(f);
                format!(
                    "{} {}\n",
                    c.len(),
                    c.iter()
                        .map(|v| v.to_string())
                        .collect::<Vec<_>>()
                        .join(" ")
                )
            })
            .collect::<String>();
    let p = write(&dir, "ascii.ply", &text);
    let soup = mesh::read(&p).unwrap();
    assert_eq!(soup.positions, house.positions);
    assert_eq!(face_positions(&soup), face_positions(&house));
}

#[test]
fn our_ply_export_reads_back() {
    // `compute --ply` writes float positions and per-face values; the reader keeps the
    // positions (as f32) and the quads.
    let dir = common::scratch("ply_export_back");
    let out = dir.join("torus.ply");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_zweibein"))
        .args([
            "compute",
            "--builtin",
            "torus",
            "--resolution",
            "6",
            "--ply",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let soup = mesh::read(&out).unwrap();
    let torus = zweibein::generate::torus(2.0, 1.0, 12, 6);
    assert_eq!(soup.num_faces(), torus.mesh.faces.len());
    for (a, b) in soup.positions.iter().zip(&torus.mesh.positions) {
        assert_eq!(a.as_vec3(), b.as_vec3());
    }
}

/// A binary STL writer written here: 80-byte header, count, 50 bytes per triangle.
fn write_binary_stl(positions: &[[f32; 3]], triangles: &[[usize; 3]]) -> Vec<u8> {
    let mut out = vec![b' '; 80];
    out[..5].copy_from_slice(b"solid"); // a binary file may start like an ASCII one
    out.extend_from_slice(&(triangles.len() as u32).to_le_bytes());
    for t in triangles {
        for _ in 0..3 {
            out.extend_from_slice(&0f32.to_le_bytes());
        }
        for &v in t {
            for c in positions[v] {
                out.extend_from_slice(&c.to_le_bytes());
            }
        }
        out.extend_from_slice(&[0, 0]);
    }
    out
}

#[test]
fn stl_soups_are_welded_in_both_encodings() {
    let dir = common::scratch("stl_round_trip");
    // The cube-sphere k = 3 as triangles: 54 quads, 108 triangles, 56 vertices.
    let s = zweibein::generate::cube_sphere(3).mesh;
    let positions: Vec<[f32; 3]> = s.positions.iter().map(|p| p.as_vec3().to_array()).collect();
    let triangles: Vec<[usize; 3]> = s
        .faces
        .iter()
        .flat_map(|q| {
            let q = q.map(|v| v as usize);
            [[q[0], q[1], q[2]], [q[0], q[2], q[3]]]
        })
        .collect();
    let p = dir.join("sphere.stl");
    std::fs::write(&p, write_binary_stl(&positions, &triangles)).unwrap();
    let soup = mesh::read(&p).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(soup.num_faces(), 108);
    assert_eq!(
        soup.positions.len(),
        56,
        "welded back to the sphere's vertices"
    );
    assert!(
        soup.notes.iter().any(|n| n.contains("welded 268 vertices")),
        "{:?}",
        soup.notes
    );
    for (f, t) in triangles.iter().enumerate() {
        let got: Vec<[f32; 3]> = soup
            .face(f)
            .iter()
            .map(|&v| soup.positions[v as usize].as_vec3().to_array())
            .collect();
        let want: Vec<[f32; 3]> = t.iter().map(|&v| positions[v]).collect();
        assert_eq!(got, want, "triangle {f}");
    }
    // The same as ASCII.
    let mut text = String::from("solid sphere\n");
    for t in &triangles {
        text += "  facet normal 0 0 0\n    outer loop\n";
        for &v in t {
            let [x, y, z] = positions[v];
            text += &format!("      vertex {x:e} {y:e} {z:e}\n");
        }
        text += "    endloop\n  endfacet\n";
    }
    text += "endsolid sphere\n";
    let p = write(&dir, "ascii.stl", &text);
    let ascii = mesh::read(&p).unwrap();
    // The decimal text reads back as the nearest f64, which rounds to the same f32.
    let f32s = |s: &PolygonSoup| -> Vec<[f32; 3]> {
        s.positions.iter().map(|p| p.as_vec3().to_array()).collect()
    };
    assert_eq!(f32s(&ascii), f32s(&soup));
    assert_eq!(ascii.num_faces(), soup.num_faces());
    for f in 0..soup.num_faces() {
        assert_eq!(ascii.face(f), soup.face(f));
    }
    // And it computes: a closed sphere, χ = 2, through pairing.
    let prepared = mesh::prepare::prepare(soup, &p).unwrap();
    let topo = zweibein::topology::Topology::build(&prepared.mesh).unwrap();
    assert_eq!(topo.euler_characteristic(), 2);
}

#[test]
fn off_reads_polygons_with_comments_and_colours() {
    let dir = common::scratch("off_read");
    let house = house();
    let mut text = String::from("# a house\nCOFF\n10 7 15\n");
    for p in &house.positions {
        text += &format!("{} {} {} 255 0 0 255\n", p.x, p.y, p.z);
    }
    for f in 0..house.num_faces() {
        let c = house.face(f);
        text += &format!(
            "{} {}   # face {f}\n",
            c.len(),
            c.iter()
                .map(|v| v.to_string())
                .collect::<Vec<_>>()
                .join(" ")
        );
    }
    let p = write(&dir, "house.off", &text);
    let soup = mesh::read(&p).unwrap();
    assert_eq!(soup.positions, house.positions);
    assert_eq!(face_positions(&soup), face_positions(&house));
}

/// A one-triangle glTF whose buffer is `uri` (36 bytes of positions), and the bytes.
fn triangle_gltf(uri: &str, byte_length: usize) -> (String, Vec<u8>) {
    let positions: [f32; 9] = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0];
    let bin: Vec<u8> = positions.iter().flat_map(|v| v.to_le_bytes()).collect();
    let json = format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}}}}]}}],
"buffers":[{{"uri":"{uri}","byteLength":{byte_length}}}],
"bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":36}}],
"accessors":[{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}}]}}"#
    );
    (json, bin)
}

/// glTF buffers are read only from inside the glTF's own folder, as regular files, checked
/// against byteLength first; URIs are percent-decoded; nothing hangs or panics.
#[test]
fn gltf_buffers_stay_inside_their_folder() {
    let dir = common::scratch("gltf_uris");
    let inside = dir.join("model");
    std::fs::create_dir_all(&inside).unwrap();
    let run = |uri: &str, byte_length: usize| {
        let (json, bin) = triangle_gltf(uri, byte_length);
        let file = inside.join("t.gltf");
        std::fs::write(&file, json).unwrap();
        std::fs::write(inside.join("ok.bin"), &bin).unwrap();
        std::fs::write(inside.join("my buffer.bin"), &bin).unwrap();
        std::fs::write(dir.join("outside.bin"), &bin).unwrap();
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_zweibein"))
            .args(["info", "--json"])
            .arg(&file)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
        assert!(!stderr.contains("panicked"), "{uri}: {stderr}");
        (o.status.code(), stderr)
    };
    // Read: a plain relative name, and a percent-encoded one.
    assert_eq!(run("ok.bin", 36).0, Some(0));
    assert_eq!(
        run("my%20buffer.bin", 36).0,
        Some(0),
        "{}",
        run("my%20buffer.bin", 36).1
    );
    // Refused, each with its reason and the buffer named.
    for (uri, want) in [
        (
            "/etc/passwd",
            "not a relative path inside the glTF's folder",
        ),
        ("/dev/zero", "not a relative path inside the glTF's folder"),
        (
            "file:///etc/passwd",
            "not a relative path inside the glTF's folder",
        ),
        ("../outside.bin", "points outside the glTF's folder"),
        ("%FF.bin", "is not valid"),
        ("%2e%2e/outside.bin", "points outside the glTF's folder"),
    ] {
        let (code, stderr) = run(uri, 36);
        assert_eq!(code, Some(1), "{uri}: {stderr}");
        assert!(
            stderr.contains("buffer 0") && stderr.contains(want),
            "{uri}: {stderr}"
        );
    }
    // A byteLength the file cannot hold, checked before reading.
    let (code, stderr) = run("ok.bin", 1000);
    assert_eq!(code, Some(1));
    assert!(
        stderr.contains("holds 36 bytes, expected byteLength 1000"),
        "{stderr}"
    );
    // Over the limit: refused before anything is read.
    let (code, stderr) = run("ok.bin", 1 << 40);
    assert_eq!(code, Some(1));
    assert!(stderr.contains("over the limit"), "{stderr}");
    // A symbolic link out of the folder, and one to a device: refused.
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink(dir.join("outside.bin"), inside.join("link.bin")).unwrap();
        let (code, stderr) = run("link.bin", 36);
        assert_eq!(code, Some(1));
        assert!(stderr.contains("points outside"), "{stderr}");
        std::os::unix::fs::symlink("/dev/zero", inside.join("zero.bin")).unwrap();
        let (code, stderr) = run("zero.bin", 36);
        assert_eq!(code, Some(1));
        assert!(stderr.contains("points outside"), "{stderr}");
        // A named pipe inside the folder: not a regular file, refused without waiting.
        let fifo = inside.join("pipe.bin");
        let made = std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap();
        assert!(made.success());
        let (code, stderr) = run("pipe.bin", 36);
        assert_eq!(code, Some(1));
        assert!(stderr.contains("is not a regular file"), "{stderr}");
    }
}

/// A node graph that lists each child twice (a DAG of 40 nodes: 2⁴⁰ paths) is measured
/// before it is expanded, and refused at once.
#[test]
fn gltf_node_dags_are_bounded_before_expanding() {
    let (_, bin) = triangle_gltf("x", 36);
    let b64 = common::base64(&bin);
    let nodes: Vec<String> = (0..40)
        .map(|i| {
            if i < 39 {
                format!(r#"{{"children":[{},{}]}}"#, i + 1, i + 1)
            } else {
                r#"{"mesh":0}"#.to_string()
            }
        })
        .collect();
    let json = format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],"nodes":[{}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}}}}]}}],
"buffers":[{{"uri":"data:application/octet-stream;base64,{b64}","byteLength":36}}],
"bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":36}}],
"accessors":[{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}}]}}"#,
        nodes.join(",")
    );
    let t = std::time::Instant::now();
    let e = zweibein::mesh::gltf::read_bytes(Path::new("dag.gltf"), json.as_bytes()).unwrap_err();
    assert!(t.elapsed().as_secs_f64() < 5.0);
    let m = e.to_string();
    assert!(
        m.contains("instances its nodes") && m.contains("over the limits"),
        "{m}"
    );
    // The same chain with each child listed once reads its one triangle.
    let mut chain = json.clone();
    for i in 1..40 {
        chain = chain.replace(&format!("[{i},{i}]"), &format!("[{i}]"));
    }
    let soup = zweibein::mesh::gltf::read_bytes(Path::new("chain.gltf"), chain.as_bytes()).unwrap();
    assert_eq!(soup.num_faces(), 1);
}

/// Reading a big plain OBJ reports one stage, `reading`, whose fraction only grows and ends
/// at 1, with checks all the way (the file's blocks of bytes, then the parse's chunks of
/// lines), and gives what reading it silently gives. Cancelled at any of its checks, it
/// stops there: `MeshError::Cancelled` naming the file.
#[test]
fn reading_reports_its_progress_and_stops_where_it_is_cancelled() {
    use zweibein::progress::Stage;
    let dir = common::scratch("read_progress");
    let path = dir.join("scan.obj");
    let scan = zweibein::generate::irregular::delaunay_sphere_soup(1.0, 250_000, 2);
    mesh::obj::write(&scan, &path).unwrap();
    let size = std::fs::metadata(&path).unwrap().len();
    assert!(size > 24 << 20, "{size} bytes: several blocks");
    let grid = mesh::grid::GridOptions::default();
    let silent = mesh::read(&path).unwrap();

    let full = common::Recorder::new(None);
    assert_eq!(mesh::read_reporting(&path, &grid, &full).unwrap(), silent);
    let (checks, _) = full.assert_grew_to_one(Stage::Reading);
    for k in (0..checks).step_by(checks.div_ceil(20)) {
        let cut = common::Recorder::new(Some(k));
        match mesh::read_reporting(&path, &grid, &cut) {
            Err(MeshError::Cancelled { path: p }) => assert_eq!(p, path),
            other => panic!(
                "cancelled at check {k} of {checks}: {:?}",
                other.map(|_| ())
            ),
        }
    }
}
