//! Exports read back through real readers: glTF/GLB with the gltf crate, PLY with a small
//! independent reader, CSV as text.

mod common;

use std::collections::HashMap;
use std::path::Path;
use std::process::Command;

use zweibein::colour::{srgb_to_linear, Colormap, ColourScale};

fn zweibein(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_zweibein"))
        .args(args)
        .output()
        .unwrap()
}

/// Float attributes of the first primitive, by semantic name ("POSITION", "_CURVATURE", …).
fn attributes(path: &Path) -> (gltf::Document, HashMap<String, Vec<Vec<f32>>>) {
    let (doc, buffers, _) = gltf::import(path).unwrap();
    let mut out = HashMap::new();
    let prim = doc.meshes().next().unwrap().primitives().next().unwrap();
    for (semantic, acc) in prim.attributes() {
        let view = acc.view().unwrap();
        let data = &buffers[view.buffer().index()].0;
        let n = acc.dimensions().multiplicity();
        let start = view.offset() + acc.offset();
        let values: Vec<Vec<f32>> = (0..acc.count())
            .map(|i| {
                (0..n)
                    .map(|k| {
                        let o = start + 4 * (i * n + k);
                        f32::from_le_bytes(data[o..o + 4].try_into().unwrap())
                    })
                    .collect()
            })
            .collect();
        out.insert(semantic.to_string(), values);
    }
    (doc, out)
}

/// The first mesh's `extras`, parsed.
fn mesh_extras(doc: &gltf::Document) -> serde_json::Value {
    let raw = doc.meshes().next().unwrap().extras().clone().unwrap();
    serde_json::from_str(raw.get()).unwrap()
}

fn read_csv(path: &Path) -> Vec<Vec<String>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

#[test]
fn glb_and_gltf_round_trip_through_the_gltf_crate() {
    let dir = common::scratch("export_gltf");
    let (glb, gltf_file, csv) = (dir.join("s.glb"), dir.join("s.gltf"), dir.join("s.csv"));
    let o = zweibein(&[
        "compute",
        "--builtin",
        "peaks",
        "--resolution",
        "21",
        "--method",
        "paper",
        "--glb",
        glb.to_str().unwrap(),
        "--gltf",
        gltf_file.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
        "--colormap",
        "viridis",
        "--range",
        "-4,6",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(dir.join("s.bin").exists(), "the .gltf has a side buffer");
    let embedded = dir.join("e.gltf");
    let o = zweibein(&[
        "compute",
        "--builtin",
        "peaks",
        "--resolution",
        "21",
        "--method",
        "paper",
        "--gltf",
        embedded.to_str().unwrap(),
        "--embed",
        "--colormap",
        "viridis",
        "--range",
        "-4,6",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        !dir.join("e.bin").exists(),
        "an embedded buffer needs no side file"
    );
    let rows = read_csv(&csv);
    let faces = 20 * 20;
    assert_eq!(rows.len(), faces);
    let r_of: Vec<f64> = rows.iter().map(|r| r[6].parse().unwrap()).collect();
    let n1_of: Vec<f64> = rows.iter().map(|r| r[1].parse().unwrap()).collect();
    let scale = ColourScale::new(Colormap::Viridis, -4.0, 6.0);
    for file in [&glb, &gltf_file, &embedded] {
        let (doc, a) = attributes(file);
        // Four vertices of its own per quad, two indexed triangles over them.
        assert_eq!(a["POSITION"].len(), faces * 4, "{}", file.display());
        let prim = doc.meshes().next().unwrap().primitives().next().unwrap();
        assert_eq!(prim.indices().unwrap().count(), faces * 6);
        for key in [
            "NORMAL",
            "COLOR_0",
            "_CURVATURE",
            "_GAUSSIAN",
            "_N1",
            "_N2",
            "_FACE",
            "_DEFINED",
        ] {
            assert_eq!(a[key].len(), faces * 4, "{key}");
        }
        let mut defined = 0;
        #[allow(clippy::needless_range_loop)] // v indexes eight attribute arrays at once
        for v in 0..faces * 4 {
            let f = a["_FACE"][v][0] as usize;
            assert_eq!(f, v / 4);
            let r = r_of[f];
            // The colour is the colormap of the face's value, in linear light.
            let want = if r.is_nan() {
                scale.nan
            } else {
                scale.colour(r)
            }
            .map(srgb_to_linear);
            for k in 0..3 {
                assert!((a["COLOR_0"][v][k] - want[k]).abs() < 1e-6, "face {f}");
            }
            assert_eq!(a["_N1"][v][0] as f64, n1_of[f]);
            if r.is_finite() {
                defined += 1;
                assert_eq!(a["_DEFINED"][v][0], 1.0);
                assert_eq!(a["_CURVATURE"][v][0], r as f32, "face {f}");
            } else {
                assert_eq!(a["_DEFINED"][v][0], 0.0);
            }
            let n = &a["NORMAL"][v];
            let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            assert!((len - 1.0).abs() < 1e-5);
        }
        assert!(defined > 0 && defined < faces * 4);
        let e = mesh_extras(&doc);
        assert_eq!(e["method"], "paper");
        assert_eq!(e["solver"], "closed");
        assert_eq!(e["seed"], 0);
        assert_eq!(e["orientation"], "ccw");
        assert_eq!(e["start_edge"], 0);
        assert_eq!(e["colormap"], "viridis");
        assert_eq!(e["colour_range"], serde_json::json!([-4.0, 6.0]));
        assert_eq!(e["colour_quantity"], "R = 2K (1/length²)");
        assert_eq!(
            (e["quads"].as_u64(), e["triangles"].as_u64()),
            (Some(400), Some(800))
        );
        // A built-in surface is Z-up: written Y-up, and the extras say so.
        assert_eq!(e["source_up"], "Z");
        assert!(!e["source"].as_str().unwrap().contains('/'));
        assert_eq!(e["euler_characteristic"], 1);
        assert!(e["program"].as_str().unwrap().starts_with("zweibein "));
        assert!(
            e["total_holonomy_over_2pi"].is_null(),
            "the paper method has no vertex holonomy"
        );
    }
}

/// One PLY face: corners, R, K, n1, n2, colour.
type PlyFace = ([i32; 4], f32, f32, i32, i32, [u8; 3]);

/// One PLY vertex: x, y, z and then its other float properties (R_v, K_v).
type PlyVertex = ([f32; 3], Vec<f32>);

/// A PLY reader written here from the format's description: header, then the binary body.
fn read_ply(path: &Path) -> (Vec<PlyVertex>, Vec<PlyFace>) {
    let bytes = std::fs::read(path).unwrap();
    let end = bytes
        .windows(11)
        .position(|w| w == b"end_header\n")
        .unwrap()
        + 11;
    let header = std::str::from_utf8(&bytes[..end]).unwrap();
    assert!(header.starts_with("ply\nformat binary_little_endian 1.0\n"));
    let count = |name: &str| -> usize {
        header
            .lines()
            .find(|l| l.starts_with(&format!("element {name} ")))
            .unwrap()
            .split_whitespace()
            .nth(2)
            .unwrap()
            .parse()
            .unwrap()
    };
    let (nv, nf) = (count("vertex"), count("face"));
    // Float properties of the vertex element (x, y, z first).
    let vertex_floats = header
        .split("element vertex")
        .nth(1)
        .unwrap()
        .split("element face")
        .next()
        .unwrap()
        .lines()
        .filter(|l| l.starts_with("property float "))
        .count();
    assert!(vertex_floats >= 3);
    let mut at = end;
    let mut take = |n: usize| {
        let s = &bytes[at..at + n];
        at += n;
        s.to_vec()
    };
    let f32_ = |b: Vec<u8>| f32::from_le_bytes(b.try_into().unwrap());
    let i32_ = |b: Vec<u8>| i32::from_le_bytes(b.try_into().unwrap());
    let vertices = (0..nv)
        .map(|_| {
            let p = [f32_(take(4)), f32_(take(4)), f32_(take(4))];
            (p, (3..vertex_floats).map(|_| f32_(take(4))).collect())
        })
        .collect();
    let faces = (0..nf)
        .map(|_| {
            assert_eq!(take(1)[0], 4);
            let q = [i32_(take(4)), i32_(take(4)), i32_(take(4)), i32_(take(4))];
            let (r, k) = (f32_(take(4)), f32_(take(4)));
            let (n1, n2) = (i32_(take(4)), i32_(take(4)));
            let c = take(3);
            (q, r, k, n1, n2, [c[0], c[1], c[2]])
        })
        .collect();
    assert_eq!(at, bytes.len(), "no trailing bytes");
    (vertices, faces)
}

#[test]
fn ply_reads_back_with_curvature_and_colour() {
    let dir = common::scratch("export_ply");
    let (ply, csv) = (dir.join("t.ply"), dir.join("t.csv"));
    let o = zweibein(&[
        "compute",
        "--builtin",
        "torus",
        "--resolution",
        "8",
        "--ply",
        ply.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
        "--range",
        "-2,2",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (vertices, faces) = read_ply(&ply);
    let surface = zweibein::generate::torus(2.0, 1.0, 16, 8);
    assert_eq!(vertices.len(), surface.mesh.positions.len());
    assert_eq!(faces.len(), surface.mesh.faces.len());
    let rows = read_csv(&csv);
    let scale = ColourScale::new(Colormap::CoolWarm, -2.0, 2.0);
    for (f, (q, r, k, n1, n2, c)) in faces.iter().enumerate() {
        assert_eq!(q.map(|v| v as u32), surface.mesh.faces[f]);
        let want: f64 = rows[f][6].parse().unwrap();
        assert_eq!(*r, want as f32);
        assert_eq!(*k, rows[f][7].parse::<f64>().unwrap() as f32);
        assert_eq!(n1.to_string(), rows[f][1]);
        assert_eq!(n2.to_string(), rows[f][2]);
        assert_eq!(*c, scale.colour(want));
    }
    // Per-vertex R_v and K_v of the command line's default method (holonomy-2), from the
    // library.
    let c = common::curvature(&surface.mesh, zweibein::gravity::Method::Holonomy2);
    let kv = &c.vertices.as_ref().unwrap().k;
    for (v, (p, extra)) in vertices.iter().enumerate() {
        let want = surface.mesh.positions[v].as_vec3().to_array();
        assert_eq!(*p, want);
        assert_eq!(extra.len(), 2);
        assert_eq!(
            extra[0].to_bits(),
            ((2.0 * kv[v]) as f32).to_bits(),
            "R at {v}"
        );
        assert_eq!(extra[1].to_bits(), (kv[v] as f32).to_bits(), "K at {v}");
    }
}

#[test]
fn exports_never_overwrite_the_input_and_report_unwritable_paths() {
    let dir = common::scratch("export_safety");
    let obj = dir.join("plane.obj");
    assert!(
        zweibein(&["generate", "plane", "-o", obj.to_str().unwrap()])
            .status
            .success()
    );
    // Inputs of every format an export writes (each flag takes only its own extension):
    // the plane exported once, and a height matrix for CSV.
    let input = |ext: &str| dir.join(format!("input.{ext}"));
    for ext in ["glb", "ply", "gltf"] {
        let flag = format!("--{ext}");
        let out = input(ext);
        let o = zweibein(&[
            "compute",
            obj.to_str().unwrap(),
            &flag,
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    std::fs::write(input("csv"), "0,1,0\n1,2,1\n0,1,0\n").unwrap();
    // An export named like its input, through another spelling of the same path.
    for ext in ["glb", "ply", "csv", "gltf"] {
        let file = input(ext);
        let before = std::fs::read(&file).unwrap();
        let alias = dir.join(".").join(format!("input.{ext}"));
        let flag = format!("--{ext}");
        let o = zweibein(&[
            "compute",
            file.to_str().unwrap(),
            &flag,
            alias.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(1), "{flag}");
        assert!(
            String::from_utf8_lossy(&o.stderr).contains("refusing"),
            "{flag}"
        );
        assert_eq!(std::fs::read(&file).unwrap(), before, "{flag}");
    }
    // Naming the OBJ input as an export is bad usage before anything runs.
    let before = std::fs::read(&obj).unwrap();
    let o = zweibein(&[
        "compute",
        obj.to_str().unwrap(),
        "--glb",
        obj.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(std::fs::read(&obj).unwrap(), before);
    let o = zweibein(&[
        "compute",
        obj.to_str().unwrap(),
        "--glb",
        dir.join("missing/dir/x.glb").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("x.glb") && e.contains("cannot write"), "{e}");
    let names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    // The inputs made above and the OBJ: no temporary files left.
    assert_eq!(names.len(), 6, "no temporary files left: {names:?}");
}

/// Issue 14's export checks: Y-up for Z-up sources, a default range that shows the data,
/// extras without folders.
#[test]
fn glb_is_y_up_shows_the_sphere_s_variation_and_names_no_folder() {
    let dir = common::scratch("export_conventions");
    let peaks = dir.join("peaks.glb");
    let o = zweibein(&[
        "compute",
        "--builtin",
        "peaks",
        "--resolution",
        "30",
        "--glb",
        peaks.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // Peaks spans [-3, 3]² in x, y with heights of about ±8 in z: in the file the heights
    // run along +Y, and the old y along −Z.
    let (_, a) = attributes(&peaks);
    let extent = |k: usize| {
        let v: Vec<f32> = a["POSITION"].iter().map(|p| p[k]).collect();
        let lo = v.iter().copied().fold(f32::INFINITY, f32::min);
        let hi = v.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        (lo, hi)
    };
    let surface = zweibein::generate::BuiltIn::Peaks.generate(30);
    let zmax = surface
        .mesh
        .positions
        .iter()
        .map(|p| p.z)
        .fold(f64::MIN, f64::max) as f32;
    let ymin = surface
        .mesh
        .positions
        .iter()
        .map(|p| p.y)
        .fold(f64::MAX, f64::min) as f32;
    assert!(
        (extent(1).1 - zmax).abs() < 1e-5,
        "height along +Y: {:?}",
        extent(1)
    );
    assert!(
        (extent(2).1 + ymin).abs() < 1e-5,
        "y along −Z: {:?}",
        extent(2)
    );
    // Normals turned too: a height field's faces all face up, now +Y.
    assert!(a["NORMAL"].iter().all(|n| n[1] > 0.0));

    // The unit sphere's R lies within [1.99, 2.24]: all positive, so the default range is
    // the percentile range itself, and the colours vary.
    let sphere = dir.join("sphere.glb");
    let o = zweibein(&[
        "compute",
        "--builtin",
        "sphere",
        "--resolution",
        "16",
        "--glb",
        sphere.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    let (doc, a) = attributes(&sphere);
    let mut colours: Vec<[u32; 3]> = a["COLOR_0"]
        .iter()
        .map(|c| [c[0].to_bits(), c[1].to_bits(), c[2].to_bits()])
        .collect();
    colours.sort_unstable();
    colours.dedup();
    assert!(colours.len() >= 20, "{} distinct colours", colours.len());
    let e = mesh_extras(&doc);
    let range = e["colour_range"].as_array().unwrap();
    assert!(range[0].as_f64().unwrap() > 1.9, "{range:?}");

    // A file in a folder: the extras name the file only, and its axes are kept.
    let obj = dir.join("cube-sphere.obj");
    zweibein::mesh::obj::write(&zweibein::generate::cube_sphere(4).mesh.to_soup(), &obj).unwrap();
    let out = dir.join("from-file.glb");
    let o = zweibein(&[
        "compute",
        obj.to_str().unwrap(),
        "--glb",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    let (doc, a) = attributes(&out);
    let e = mesh_extras(&doc);
    assert_eq!(e["source"], "cube-sphere.obj");
    assert_eq!(e["source_up"], "as input");
    let text = std::fs::read(&out).unwrap();
    let dir_name = dir.to_str().unwrap().as_bytes();
    assert!(
        !text.windows(dir_name.len()).any(|w| w == dir_name),
        "the folder appears in the file"
    );
    let s = zweibein::generate::cube_sphere(4).mesh;
    let first = s.faces[0][0] as usize;
    let p = a["POSITION"][0].clone();
    assert_eq!(
        p,
        vec![
            s.positions[first].x as f32,
            s.positions[first].y as f32,
            s.positions[first].z as f32
        ]
    );
}

/// Peaks at `resolution` exported as GLB with `colour` options, and its faces' R (from the
/// CSV written beside it).
fn peaks_glb(name: &str, resolution: &str, colour: &[&str]) -> (std::path::PathBuf, Vec<f64>) {
    let dir = common::scratch(name);
    let (glb, csv) = (dir.join("p.glb"), dir.join("p.csv"));
    let mut args = vec!["compute", "--builtin", "peaks", "--resolution", resolution];
    args.extend(colour);
    args.extend([
        "--glb",
        glb.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
    ]);
    let o = zweibein(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r = read_csv(&csv)
        .iter()
        .map(|row| row[6].parse().unwrap())
        .collect();
    (glb, r)
}

#[test]
fn symlog_exports_colour_by_the_symmetric_log_scale_and_say_so() {
    let (glb, r) = peaks_glb(
        "export_symlog",
        "30",
        &["--scale", "symlog", "--range", "-20,20"],
    );
    let mode = zweibein::colour::ScaleMode::symlog_for(&r);
    let scale = ColourScale::new(Colormap::CoolWarm, -20.0, 20.0).with_mode(mode);
    let (doc, a) = attributes(&glb);
    for (v, c) in a["COLOR_0"].iter().enumerate() {
        let f = a["_FACE"][v][0] as usize;
        let want = scale.colour(r[f]).map(srgb_to_linear);
        for k in 0..3 {
            assert!((c[k] - want[k]).abs() < 1e-6, "face {f}");
        }
    }
    let e = mesh_extras(&doc);
    assert!(e["colour_scale"]
        .as_str()
        .unwrap()
        .starts_with("symmetric log, threshold"));
    // Near zero the symmetric log spreads colours the linear scale packs together.
    let linear = ColourScale::new(Colormap::CoolWarm, -20.0, 20.0);
    let distinct = |s: &ColourScale| {
        let mut c: Vec<[u8; 3]> = r
            .iter()
            .filter(|x| x.abs() < 2.0)
            .map(|&x| s.colour(x))
            .collect();
        c.sort_unstable();
        c.dedup();
        c.len()
    };
    assert!(
        distinct(&scale) > 2 * distinct(&linear),
        "{} vs {}",
        distinct(&scale),
        distinct(&linear)
    );
}

#[test]
fn equalised_exports_spread_the_faces_evenly_over_the_map() {
    let (glb, r) = peaks_glb(
        "export_equalised",
        "40",
        &["--scale", "equalised", "--colormap", "viridis"],
    );
    let (doc, a) = attributes(&glb);
    let e = mesh_extras(&doc);
    assert!(e["colour_scale"]
        .as_str()
        .unwrap()
        .starts_with("histogram-equalised"));
    // Independent truth: a face's colour is viridis at its rank among the faces (within the
    // exported range), to a few table bins. Each face's 4 vertices carry its colour.
    let range = e["colour_range"].as_array().unwrap();
    let (lo, hi) = (range[0].as_f64().unwrap(), range[1].as_f64().unwrap());
    // Boundary faces have no value (and the undefined colour).
    let mut sorted: Vec<f64> = r.iter().copied().filter(|x| x.is_finite()).collect();
    sorted.sort_by(|a, b| a.total_cmp(b));
    let rank = |x: f64| sorted.partition_point(|y| *y < x) as f64 / (sorted.len() - 1) as f64;
    let (t_lo, t_hi) = (rank(lo), rank(hi));
    let table = Colormap::Viridis.table(zweibein::colour::TABLE_SIZE);
    let mut off = 0usize;
    let mut quarters = [0usize; 4];
    for (v, c) in a["COLOR_0"].iter().enumerate().step_by(4) {
        let f = a["_FACE"][v][0] as usize;
        if !r[f].is_finite() {
            continue;
        }
        let t = ((rank(r[f]) - t_lo) / (t_hi - t_lo)).clamp(0.0, 1.0);
        // The table entry nearest the exported colour.
        let bin = (0..table.len())
            .min_by(|&i, &j| {
                let d = |k: usize| -> f32 {
                    (0..3)
                        .map(|q| (srgb_to_linear(table[k][q]) - c[q]).powi(2))
                        .sum()
                };
                d(i).total_cmp(&d(j))
            })
            .unwrap();
        let got = (bin as f64 + 0.5) / table.len() as f64;
        off = off.max(((got - t) * table.len() as f64).abs() as usize);
        quarters[((got * 4.0) as usize).min(3)] += 1;
    }
    assert!(off <= 8, "{off} bins from the rank");
    // So each quarter of the map holds about a quarter of the faces with a value.
    let quarter = sorted.len() / 4;
    for q in quarters {
        assert!(
            q.abs_diff(quarter) * 10 <= quarter,
            "{quarters:?} of {}",
            sorted.len()
        );
    }
}

/// Exports never overwrite an input (the glTF's side buffer included), never replace what is
/// not a regular file, and work with names up to the file system's limit.
#[test]
fn exports_spare_every_input_file_and_replace_only_regular_files() {
    let dir = common::scratch("export_inputs");
    // scene.gltf reads its positions from plane.bin; exporting --gltf plane.gltf would write
    // plane.bin.
    let positions: [f32; 12] = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 0.0];
    let bin: Vec<u8> = positions.iter().flat_map(|v| v.to_le_bytes()).collect();
    let indices: [u16; 6] = [0, 1, 2, 0, 2, 3];
    let mut all = bin.clone();
    all.extend(indices.iter().flat_map(|i| i.to_le_bytes()));
    std::fs::write(dir.join("plane.bin"), &all).unwrap();
    let json = r#"{"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],
"meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1}]}],
"buffers":[{"uri":"plane.bin","byteLength":60}],
"bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":48},{"buffer":0,"byteOffset":48,"byteLength":12}],
"accessors":[{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},
{"bufferView":1,"componentType":5123,"count":6,"type":"SCALAR"}]}"#;
    let scene = dir.join("scene.gltf");
    std::fs::write(&scene, json).unwrap();
    let before = std::fs::read(dir.join("plane.bin")).unwrap();
    let o = zweibein(&[
        "compute",
        scene.to_str().unwrap(),
        "--gltf",
        dir.join("plane.gltf").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("plane.bin: refusing to overwrite the input file"),
        "{stderr}"
    );
    assert_eq!(std::fs::read(dir.join("plane.bin")).unwrap(), before);
    assert!(!dir.join("plane.gltf").exists(), "nothing written");

    // A symbolic link planted at the target, pointing at the input: refused.
    #[cfg(unix)]
    {
        let link = dir.join("out.glb");
        std::os::unix::fs::symlink(&scene, &link).unwrap();
        let o = zweibein(&[
            "compute",
            scene.to_str().unwrap(),
            "--glb",
            link.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(1));
        assert!(String::from_utf8_lossy(&o.stderr).contains("refusing to overwrite"));
        // A link elsewhere: not a regular file, not replaced.
        let other = dir.join("other.txt");
        std::fs::write(&other, "keep").unwrap();
        let link2 = dir.join("elsewhere.glb");
        std::os::unix::fs::symlink(&other, &link2).unwrap();
        let o = zweibein(&[
            "compute",
            "--builtin",
            "plane",
            "--glb",
            link2.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(1));
        assert!(String::from_utf8_lossy(&o.stderr).contains("not a regular file"));
        assert_eq!(std::fs::read_to_string(&other).unwrap(), "keep");
        assert!(std::fs::symlink_metadata(&link2)
            .unwrap()
            .file_type()
            .is_symlink());
    }
    // A character device is not replaced by a file (every export goes through this write).
    let e = zweibein::mesh::write_atomic(Path::new("/dev/null"), b"x").unwrap_err();
    assert!(e.to_string().contains("not a regular file"), "{e}");
    assert!(std::fs::metadata("/dev/null")
        .unwrap()
        .file_type()
        .is_char_device_like());

    // A 250-byte file name (the temporary file's name does not grow with it).
    let long = dir.join(format!("{}.csv", "n".repeat(246)));
    let o = zweibein(&[
        "compute",
        "--builtin",
        "plane",
        "--csv",
        long.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(long.exists());
    // And nothing temporary is left behind.
    let stray: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(stray.is_empty());
}

/// `is_char_device` is unix-only; elsewhere there is no /dev/null to check.
trait CharDevice {
    fn is_char_device_like(&self) -> bool;
}
impl CharDevice for std::fs::FileType {
    fn is_char_device_like(&self) -> bool {
        #[cfg(unix)]
        {
            use std::os::unix::fs::FileTypeExt;
            self.is_char_device()
        }
        #[cfg(not(unix))]
        {
            true
        }
    }
}
