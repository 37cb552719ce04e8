//! Property-based fuzzing of every reader and of the quad conversion: random bytes and
//! random mutations of valid files never panic, and whatever a reader accepts goes through
//! preparation and topology without a panic either. `PROPTEST_CASES=N` runs longer.

mod common;

use std::path::Path;

use proptest::prelude::*;
use zweibein::generate::{cube_sphere, peaks};
use zweibein::mesh::grid::{self, GridOptions};
use zweibein::mesh::prepare::prepare;
use zweibein::mesh::{gltf, obj, off, ply, stl, PolygonSoup};
use zweibein::pipeline::{Options, Pipeline};
use zweibein::progress::Silent;
use zweibein::topology::Topology;

/// After a reader accepted the bytes: validation, preparation, topology and (for small
/// meshes) the whole pipeline must give a result or an error, never a panic.
fn downstream(path: &Path, soup: PolygonSoup) {
    if soup.validate(path).is_err() {
        return;
    }
    let Ok(prepared) = prepare(soup, path) else {
        return;
    };
    if Topology::build(&prepared.mesh).is_ok() && prepared.mesh.faces.len() < 5_000 {
        let _ = Pipeline::new(prepared.mesh).run(Options::default(), &Silent);
    }
}

fn read_any(ext: &str, bytes: &[u8]) {
    let path = Path::new("fuzz").with_extension(ext);
    let result = match ext {
        "obj" => obj::read_bytes(&path, bytes),
        "ply" => ply::read_bytes(&path, bytes),
        "stl" => stl::read_bytes(&path, bytes),
        "off" => off::read_bytes(&path, bytes),
        "glb" | "gltf" => gltf::read_bytes(&path, bytes),
        "csv" => grid::read_matrix(&path, bytes, &GridOptions::default()),
        "png" => grid::read_png(&path, bytes, &GridOptions::default()),
        _ => grid::read_xyz(&path, bytes),
    };
    if let Ok(soup) = result {
        downstream(&path, soup);
    }
}

/// Valid files of every kind, the seeds of the mutations.
fn seeds() -> Vec<(&'static str, Vec<u8>)> {
    let sphere = cube_sphere(3).mesh;
    let mut tri = String::new();
    for p in &sphere.positions {
        tri += &format!("v {} {} {}\n", p.x, p.y, p.z);
    }
    for (i, q) in sphere.faces.iter().enumerate() {
        let [a, b, c, d] = q.map(|v| v + 1);
        if i % 3 == 0 {
            tri += &format!("f {a} {b} {c} {d}\n");
        } else {
            tri += &format!("f {a}/1 {b}/1 {c}/1\nf {a}//2 {c}//2 {d}//2\n");
        }
    }
    let mut csv = String::new();
    for j in 0..6 {
        let row: Vec<String> = (0..5)
            .map(|i| format!("{}", (i * j) as f64 * 0.1))
            .collect();
        csv += &row.join(",");
        csv += "\n";
    }
    let mut xyz = String::new();
    for p in &peaks(8).mesh.positions {
        xyz += &format!("{} {} {}\n", p.x, p.y, p.z);
    }
    let mut png = Vec::new();
    let img =
        image::ImageBuffer::from_fn(6, 5, |i, j| image::Luma([(i * 40 + j * 7) as u16 * 100]));
    img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .unwrap();
    let gltf = format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0,"children":[1]}},{{"mesh":0,"translation":[1,0,0]}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}},"indices":1}}]}}],
"accessors":[{{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}},{{"bufferView":1,"componentType":5123,"count":6,"type":"SCALAR"}}],
"bufferViews":[{{"buffer":0,"byteLength":48}},{{"buffer":0,"byteOffset":48,"byteLength":12}}],
"buffers":[{{"byteLength":60,"uri":"data:application/octet-stream;base64,{}"}}]}}"#,
        common::base64(&{
            let mut b = Vec::new();
            for c in [0f32, 0., 0., 1., 0., 0., 1., 1., 0., 0., 1., 0.] {
                b.extend_from_slice(&c.to_le_bytes());
            }
            for i in [0u16, 1, 2, 0, 2, 3] {
                b.extend_from_slice(&i.to_le_bytes());
            }
            b
        })
    );
    // PLY (ASCII and binary big-endian), STL (ASCII and binary), OFF of a small sphere.
    let small = cube_sphere(2).mesh;
    let header = |format: &str| {
        format!(
            "ply\nformat {format} 1.0\nelement vertex {}\nproperty float x\nproperty float y\n\
             property float z\nelement face {}\nproperty list uchar int vertex_indices\nend_header\n",
            small.positions.len(),
            small.faces.len()
        )
    };
    let mut ply_ascii = header("ascii");
    let mut ply_binary = header("binary_big_endian").into_bytes();
    let mut off = format!("OFF\n{} {} 0\n", small.positions.len(), small.faces.len());
    for p in &small.positions {
        ply_ascii += &format!("{} {} {}\n", p.x, p.y, p.z);
        off += &format!("{} {} {}\n", p.x, p.y, p.z);
        for c in [p.x, p.y, p.z] {
            ply_binary.extend_from_slice(&(c as f32).to_be_bytes());
        }
    }
    let mut stl_ascii = String::from("solid s\n");
    let mut stl_binary = vec![0u8; 80];
    stl_binary.extend_from_slice(&(2 * small.faces.len() as u32).to_le_bytes());
    for q in &small.faces {
        ply_ascii += &format!("4 {} {} {} {}\n", q[0], q[1], q[2], q[3]);
        off += &format!("4 {} {} {} {}\n", q[0], q[1], q[2], q[3]);
        ply_binary.push(4);
        for v in q {
            ply_binary.extend_from_slice(&(*v as i32).to_be_bytes());
        }
        for t in [[q[0], q[1], q[2]], [q[0], q[2], q[3]]] {
            stl_ascii += "facet normal 0 0 1\nouter loop\n";
            stl_binary.extend_from_slice(&[0u8; 12]);
            for v in t {
                let p = small.positions[v as usize];
                stl_ascii += &format!("vertex {} {} {}\n", p.x, p.y, p.z);
                for c in [p.x, p.y, p.z] {
                    stl_binary.extend_from_slice(&(c as f32).to_le_bytes());
                }
            }
            stl_ascii += "endloop\nendfacet\n";
            stl_binary.extend_from_slice(&[0, 0]);
        }
    }
    stl_ascii += "endsolid s\n";
    vec![
        ("ply", ply_ascii.into_bytes()),
        ("ply", ply_binary),
        ("stl", stl_ascii.into_bytes()),
        ("stl", stl_binary),
        ("off", off.into_bytes()),
        ("obj", tri.into_bytes()),
        ("csv", csv.into_bytes()),
        ("xyz", xyz.into_bytes()),
        ("png", png),
        ("gltf", gltf.into_bytes()),
    ]
}

/// One edit of a file: overwrite, insert or delete a byte run, or truncate.
#[derive(Clone, Debug)]
enum Edit {
    Set(usize, u8),
    Insert(usize, Vec<u8>),
    Delete(usize, usize),
    Truncate(usize),
    /// Replace a byte by one of the characters that matter to the text formats.
    Token(usize, u8),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (any::<usize>(), any::<u8>()).prop_map(|(i, b)| Edit::Set(i, b)),
        (
            any::<usize>(),
            proptest::collection::vec(any::<u8>(), 1..16)
        )
            .prop_map(|(i, b)| Edit::Insert(i, b)),
        (any::<usize>(), 1usize..64).prop_map(|(i, n)| Edit::Delete(i, n)),
        any::<usize>().prop_map(Edit::Truncate),
        (
            any::<usize>(),
            prop::sample::select(b"-0123456789 /\n,.e{}[]:\"fv#nan".to_vec())
        )
            .prop_map(|(i, b)| Edit::Token(i, b)),
    ]
}

fn apply(bytes: &mut Vec<u8>, e: &Edit) {
    if bytes.is_empty() {
        return;
    }
    let at = |i: usize| i % bytes.len();
    match e {
        Edit::Set(i, b) | Edit::Token(i, b) => {
            let i = at(*i);
            bytes[i] = *b;
        }
        Edit::Insert(i, b) => {
            let i = at(*i);
            bytes.splice(i..i, b.iter().copied());
        }
        Edit::Delete(i, n) => {
            let i = at(*i);
            let end = (i + n).min(bytes.len());
            bytes.drain(i..end);
        }
        Edit::Truncate(i) => {
            let i = at(*i);
            bytes.truncate(i);
        }
    }
}

proptest! {
    #[test]
    fn random_bytes_never_panic(ext in prop::sample::select(vec!["obj", "glb", "gltf", "ply", "stl", "off", "csv", "png", "xyz"]),
                                bytes in proptest::collection::vec(any::<u8>(), 0..512)) {
        read_any(ext, &bytes);
    }

    #[test]
    fn mutated_files_never_panic(seed in 0usize..10, edits in proptest::collection::vec(edit(), 1..8)) {
        let (ext, mut bytes) = seeds().swap_remove(seed);
        for e in &edits {
            apply(&mut bytes, e);
        }
        read_any(ext, &bytes);
    }

    /// Random polygon soups (valid indices, any arity, any geometry) through preparation,
    /// quad conversion and topology: an answer or an error, and when it is an answer, quads
    /// that cover every input face and no non-manifold element left.
    #[test]
    fn random_soups_quadify_without_panic(
        positions in proptest::collection::vec(prop::array::uniform3(-4i8..4), 3..24),
        faces in proptest::collection::vec(proptest::collection::vec(any::<u16>(), 3..7), 1..24),
    ) {
        let mut soup = PolygonSoup::new();
        soup.positions = positions.iter().map(|p| glam::DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64 * 0.5)).collect();
        let n = soup.positions.len();
        for f in &faces {
            let corners: Vec<u32> = f.iter().map(|&i| (i as usize % n) as u32).collect();
            soup.push_face(&corners);
        }
        let path = Path::new("soup.obj");
        if let Ok(prepared) = prepare(soup, path) {
            if let Some(q) = &prepared.quadified {
                let mut covered = vec![false; prepared.soup.num_faces()];
                for o in &q.origin {
                    for &(f, w) in o {
                        if w > 0.0 {
                            covered[f as usize] = true;
                        }
                    }
                }
                prop_assert!(covered.iter().all(|c| *c));
            }
            // The repairs leave no non-manifold edge or vertex behind (a Möbius band may
            // still be refused as non-orientable).
            let stats = zweibein::mesh::stats::stats(&prepared.soup);
            prop_assert_eq!(stats.non_manifold_edges, 0);
            if let Err(e) = Topology::build(&prepared.mesh) {
                prop_assert!(!e.to_string().contains("non-manifold"), "{}", e);
            }
            if Topology::build(&prepared.mesh).is_ok() {
                let _ = Pipeline::new(prepared.mesh).run(Options::default(), &Silent);
            }
        }
    }
}

/// One of a few values, the edge cases first: what a structure-aware fuzzer should try.
fn pick<T: Clone + std::fmt::Debug + 'static>(values: Vec<T>) -> impl Strategy<Value = T> + Clone {
    prop::sample::select(values)
}

/// A glTF document built from random parts: accessors, buffer views, buffers (data URIs,
/// relative, absolute and percent-encoded names), nodes whose children may repeat, cycle
/// or point past the end, meshes whose primitives name any accessor. The reader must give
/// a mesh or an error, and never read outside the folder (the URIs that try are refused).
fn gltf_document() -> impl Strategy<Value = String> {
    let index = pick(vec![0i64, 1, 2, 3, 7, -1, 4_000_000_000]);
    let accessor = (
        index.clone(),
        pick(vec![5120i64, 5121, 5122, 5123, 5125, 5126, 0, 9999]),
        pick(vec!["SCALAR", "VEC2", "VEC3", "VEC4", "MAT4", "BOGUS"]),
        pick(vec![0i64, 1, 3, 4, 6, 1_000_000_000, -5]),
        pick(vec![0i64, 4, 12, 1 << 40]),
        any::<bool>(),
    )
        .prop_map(|(view, component, kind, count, offset, normalized)| {
            serde_json::json!({
                "bufferView": view, "componentType": component, "type": kind,
                "count": count, "byteOffset": offset, "normalized": normalized,
                "min": [0, 0, 0], "max": [1, 1, 0]
            })
        });
    let view = (
        index.clone(),
        pick(vec![0i64, 12, 48, 1 << 40]),
        pick(vec![0i64, 4, 12, 48, 200]),
        pick(vec![
            None,
            Some(0i64),
            Some(4),
            Some(12),
            Some(13),
            Some(256),
        ]),
    )
        .prop_map(|(buffer, offset, length, stride)| {
            let mut v =
                serde_json::json!({"buffer": buffer, "byteOffset": offset, "byteLength": length});
            if let Some(s) = stride {
                v["byteStride"] = s.into();
            }
            v
        });
    let data: Vec<u8> = (0..60u8).collect();
    let embedded = format!(
        "data:application/octet-stream;base64,{}",
        common::base64(&data)
    );
    let buffer = (
        pick(vec![
            embedded,
            "data:application/octet-stream;base64,@@@".to_string(),
            "%FF.bin".to_string(),
            "my%20buffer.bin".to_string(),
            "../outside.bin".to_string(),
            "/etc/passwd".to_string(),
            "/dev/zero".to_string(),
            "missing.bin".to_string(),
        ]),
        pick(vec![0i64, 60, 61, 1 << 33]),
    )
        .prop_map(|(uri, length)| serde_json::json!({"uri": uri, "byteLength": length}));
    let node = (
        proptest::collection::vec(index.clone(), 0..4),
        pick(vec![None, Some(0i64), Some(1), Some(9)]),
        pick(vec![
            None,
            Some(vec![
                1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
            ]),
            Some(vec![0.0; 16]),
        ]),
    )
        .prop_map(|(children, mesh, matrix)| {
            let mut n = serde_json::json!({"children": children});
            if let Some(m) = mesh {
                n["mesh"] = m.into();
            }
            if let Some(m) = matrix {
                n["matrix"] = m.into();
            }
            n
        });
    let primitive = (
        index.clone(),
        pick(vec![None, Some(0i64), Some(1), Some(5)]),
        pick(vec![4i64, 5, 6, 0, 1, 9]),
    )
        .prop_map(|(position, indices, mode)| {
            let mut p = serde_json::json!({"attributes": {"POSITION": position}, "mode": mode});
            if let Some(i) = indices {
                p["indices"] = i.into();
            }
            p
        });
    (
        proptest::collection::vec(accessor, 0..4),
        proptest::collection::vec(view, 0..3),
        proptest::collection::vec(buffer, 0..3),
        proptest::collection::vec(node, 0..5),
        proptest::collection::vec(proptest::collection::vec(primitive, 1..3), 0..3),
        proptest::collection::vec(index, 0..3),
    )
        .prop_map(|(accessors, views, buffers, nodes, meshes, roots)| {
            let meshes: Vec<serde_json::Value> = meshes
                .into_iter()
                .map(|p| serde_json::json!({ "primitives": p }))
                .collect();
            serde_json::json!({
                "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": roots}],
                "nodes": nodes, "meshes": meshes, "accessors": accessors,
                "bufferViews": views, "buffers": buffers
            })
            .to_string()
        })
}

/// CRC-32 (PNG's, polynomial 0xEDB88320) and Adler-32 (zlib's), for well-formed chunks
/// around random contents.
fn crc32(bytes: &[u8]) -> u32 {
    let mut c = !0u32;
    for &b in bytes {
        c ^= b as u32;
        for _ in 0..8 {
            c = if c & 1 != 0 {
                0xEDB8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
        }
    }
    !c
}

fn adler32(bytes: &[u8]) -> u32 {
    let (mut a, mut b) = (1u32, 0u32);
    for &x in bytes {
        a = (a + x as u32) % 65521;
        b = (b + a) % 65521;
    }
    (b << 16) | a
}

fn chunk(out: &mut Vec<u8>, kind: &[u8; 4], data: &[u8]) {
    out.extend((data.len() as u32).to_be_bytes());
    let start = out.len();
    out.extend(kind);
    out.extend(data);
    let crc = crc32(&out[start..]);
    out.extend(crc.to_be_bytes());
}

/// A PNG with a random header (sizes at the limits and beyond, every bit depth and colour
/// type, valid or not, interlacing) and random pixel data in a valid zlib stream (stored
/// blocks), optionally truncated.
fn png_file() -> impl Strategy<Value = Vec<u8>> {
    // Widths and heights: degenerate, small, at the pixel limit, just past it, absurd.
    let sizes = vec![0u32, 1, 2, 3, 17, 4096, 16384, 16385, 1 << 31, u32::MAX];
    (
        pick(sizes.clone()),
        pick(sizes),
        pick(vec![1u8, 2, 4, 8, 16, 3, 32]),
        pick(vec![0u8, 2, 3, 4, 6, 5]),
        pick(vec![0u8, 1, 2]),
        proptest::collection::vec(any::<u8>(), 0..600),
        any::<bool>(),
        any::<u16>(),
    )
        .prop_map(|(w, h, depth, colour, interlace, pixels, truncate, cut)| {
            let mut out = b"\x89PNG\r\n\x1a\n".to_vec();
            let mut ihdr = Vec::new();
            ihdr.extend(w.to_be_bytes());
            ihdr.extend(h.to_be_bytes());
            ihdr.extend([depth, colour, 0, 0, interlace]);
            chunk(&mut out, b"IHDR", &ihdr);
            if colour == 3 {
                chunk(&mut out, b"PLTE", &[0, 0, 0, 255, 255, 255]);
            }
            let mut z = vec![0x78, 0x01, 0x01];
            z.extend((pixels.len() as u16).to_le_bytes());
            z.extend((!(pixels.len() as u16)).to_le_bytes());
            z.extend(&pixels);
            z.extend(adler32(&pixels).to_be_bytes());
            chunk(&mut out, b"IDAT", &z);
            chunk(&mut out, b"IEND", &[]);
            if truncate {
                out.truncate(cut as usize % out.len());
            }
            out
        })
}

proptest! {
    #[test]
    fn gltf_structures_never_panic(text in gltf_document()) {
        read_any("gltf", text.as_bytes());
    }

    #[test]
    fn png_headers_never_panic(bytes in png_file()) {
        read_any("png", &bytes);
    }
}
