//! The command line, run as a user would: exit codes, output, files.

mod common;

use std::process::{Command, Output};

fn zweibein(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_zweibein"))
        .args(args)
        .output()
        .expect("run zweibein")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn info_on_spot_reports_its_triangles() {
    let spot = common::spot_or_stand_in("cli_spot");
    let p = &spot.path;
    let o = zweibein(&["info", p.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    let triangles = 2 * spot.quads;
    assert!(
        out.contains(&format!("vertices: {}", spot.vertices)),
        "{out}"
    );
    assert!(
        out.contains(&format!("faces: {triangles} ({triangles} triangles)")),
        "{out}"
    );
    assert!(out.contains("closed"), "{out}");
    assert!(out.contains("Euler characteristic: 2"), "{out}");

    let o = zweibein(&["info", "--json", p.to_str().unwrap()]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["vertices"], spot.vertices);
    assert_eq!(v["euler_characteristic"], 2);
    assert_eq!(v["closed"], true);
}

#[test]
fn generate_then_info_and_compute() {
    let dir = common::scratch("cli_generate");
    let file = dir.join("torus.obj");
    let o = zweibein(&[
        "generate",
        "torus",
        "--resolution",
        "12",
        "-o",
        file.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = zweibein(&["info", file.to_str().unwrap()]);
    let out = stdout(&o);
    assert!(out.contains("faces: 288 (288 quads)"), "{out}");
    assert!(out.contains("Euler characteristic: 0"), "{out}");
    assert!(out.contains("valence ≠ 4): none"), "{out}");

    let csv = dir.join("torus.csv");
    let o = zweibein(&[
        "compute",
        file.to_str().unwrap(),
        "--method",
        "paper",
        "--csv",
        csv.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for key in [
        "vertices",
        "faces",
        "euler_characteristic",
        "method",
        "seed",
        "orientation",
        "start_edge",
        "defined_faces",
        "undefined_faces",
        "mean_R",
        "min_R",
        "max_R",
        "holonomy_total_over_2pi",
        "labelling_clashes",
        "max_residual",
        "seconds",
    ] {
        assert!(v.get(key).is_some(), "missing key {key} in {v}");
    }
    assert_eq!(v["faces"], 288);
    assert_eq!(v["method"], "paper");
    assert!(v["holonomy_total_over_2pi"].is_null());
    assert!(v["undefined_faces"]["boundary"].is_number());
    assert!(v["seconds"]["torsion"].as_f64().unwrap() >= 0.0);

    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("face,n1,n2,theta1,theta2,residual,R,K"));
    let rows: Vec<Vec<String>> = lines
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    assert_eq!(rows.len(), 288);
    assert_eq!(rows[0][1..3], ["1".to_string(), "1".to_string()]);
    for r in &rows {
        assert_eq!(r.len(), 8);
        let big_r: f64 = r[6].parse().unwrap();
        let k: f64 = r[7].parse().unwrap();
        assert!((big_r - 2.0 * k).abs() <= 1e-12 * k.abs().max(1.0));
    }
}

#[test]
fn compute_holonomy_on_a_builtin_reports_gauss_bonnet() {
    let o = zweibein(&[
        "compute",
        "--builtin",
        "sphere",
        "--resolution",
        "10",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["euler_characteristic"], 2);
    let t = v["holonomy_total_over_2pi"].as_f64().unwrap();
    assert!((t - 2.0).abs() < 1e-9, "{t}");
    let o = zweibein(&["compute", "--builtin", "peaks", "--resolution", "30"]);
    let out = stdout(&o);
    assert!(out.contains("Σ Φ_v / 2π"), "{out}");
    assert!(out.contains("RMS(K − exact K)"), "{out}");
}

#[test]
fn exit_codes_bad_usage_two_bad_input_one() {
    for args in [
        &["frobnicate"][..],
        &["compute"],
        &["compute", "--method", "wrong", "x.obj"],
        &["generate", "sphere"],
    ] {
        let o = zweibein(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
    }
    let dir = common::scratch("cli_errors");
    let missing = dir.join("missing.obj");
    let o = zweibein(&["info", missing.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("missing.obj"), "{}", stderr(&o));

    let tri = dir.join("tri.obj");
    std::fs::write(&tri, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    // A lone triangle is no longer refused: it is split into three quads, and the JSON
    // says so.
    let o = zweibein(&["compute", tri.to_str().unwrap(), "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["input_faces"], 1);
    assert_eq!(v["faces"], 3);
    assert_eq!(v["conversion"]["split"], true);
    assert_eq!(v["conversion"]["irregular_introduced"], 1);
    // A triangle with a repeated corner: repaired away (nothing is left, an error naming the
    // file), and with --strict refused, naming the face.
    let degenerate = dir.join("degenerate.obj");
    std::fs::write(&degenerate, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 2\n").unwrap();
    let o = zweibein(&["compute", degenerate.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("all 1 faces are degenerate"),
        "{}",
        stderr(&o)
    );
    let o = zweibein(&["compute", degenerate.to_str().unwrap(), "--strict"]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    // The file's own numbers: its first face, its second vertex.
    assert!(
        e.contains("degenerate.obj") && e.contains("face 1: vertex 2 appears twice"),
        "{e}"
    );

    let bad = dir.join("bad.obj");
    std::fs::write(&bad, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3 4\n").unwrap();
    let o = zweibein(&["info", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("line 4"), "{}", stderr(&o));

    let o = zweibein(&["compute", "--builtin", "plane", "--seed", "100000"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("seed face 100000"), "{}", stderr(&o));
}

#[test]
fn csv_never_overwrites_the_input() {
    let dir = common::scratch("cli_overwrite");
    // A height matrix, so that the input's own name is a valid --csv output name.
    let file = dir.join("heights.csv");
    std::fs::write(&file, "0,1,0\n1,2,1\n0,1,0\n").unwrap();
    let before = std::fs::read(&file).unwrap();
    let o = zweibein(&[
        "compute",
        file.to_str().unwrap(),
        "--csv",
        file.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("refusing"), "{}", stderr(&o));
    assert_eq!(std::fs::read(&file).unwrap(), before);
    let o = zweibein(&[
        "compute",
        file.to_str().unwrap(),
        "--csv",
        dir.join("no/such/dir/x.csv").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("cannot write"), "{}", stderr(&o));
}

#[test]
fn every_subcommand_has_help() {
    for sub in ["view", "generate", "info", "compute", "validate", "bench"] {
        let o = zweibein(&[sub, "--help"]);
        assert!(o.status.success(), "{sub}");
        assert!(stdout(&o).contains("Usage"), "{sub}");
    }
}

#[test]
fn input_faces_exports_carry_values_back_to_the_triangles() {
    let dir = common::scratch("cli_input_faces");
    let obj = dir.join("tris.obj");
    // A cube-sphere (k = 6), every quad split along one diagonal, written as triangles.
    let text = common::triangulated_sphere_obj(6);
    std::fs::write(&obj, text).unwrap();
    let quads_csv = dir.join("quads.csv");
    let tris_csv = dir.join("tris.csv");
    let tris_ply = dir.join("tris.ply");
    let o = zweibein(&[
        "compute",
        obj.to_str().unwrap(),
        "--csv",
        quads_csv.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = zweibein(&[
        "compute",
        obj.to_str().unwrap(),
        "--input-faces",
        "--csv",
        tris_csv.to_str().unwrap(),
        "--ply",
        tris_ply.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let quads = std::fs::read_to_string(&quads_csv).unwrap();
    let tris = std::fs::read_to_string(&tris_csv).unwrap();
    assert_eq!(quads.lines().count(), 1 + 216);
    assert_eq!(tris.lines().count(), 1 + 432);
    assert!(tris.starts_with("input_face,corners,R,K\n"));
    // Each triangle lies in one quad, so it carries exactly that quad's R: the multiset of
    // triangle values is the quad values, each twice.
    let column = |text: &str, name: &str| -> Vec<f64> {
        let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
        let i = header.iter().position(|h| *h == name).unwrap();
        let mut v: Vec<f64> = text
            .lines()
            .skip(1)
            .map(|l| l.split(',').nth(i).unwrap().parse().unwrap())
            .collect();
        v.sort_by(f64::total_cmp);
        v
    };
    let q = column(&quads, "R");
    let t = column(&tris, "R");
    for (i, r) in q.iter().enumerate() {
        // (area · R) / area: equal to rounding.
        assert!((t[2 * i] - r).abs() < 1e-12 && (t[2 * i + 1] - r).abs() < 1e-12);
    }
    let ply = std::fs::read(&tris_ply).unwrap();
    let header = String::from_utf8_lossy(&ply[..400]);
    assert!(header.contains("element face 432"), "{header}");
    assert!(!header.contains("property int n1"));
}

#[test]
fn paper_reproduction_agrees_with_validate_and_fits_the_orders() {
    let dir = common::scratch("cli_paper");
    let out = dir.join("results");
    let readme = dir.join("README.md");
    std::fs::write(
        &readme,
        "# x\n\n<!-- paper:begin -->\nSTALE-SECTION\n<!-- paper:end -->\nafter\n",
    )
    .unwrap();
    let o = zweibein(&[
        "paper",
        "--max-faces",
        "45000",
        "--out",
        out.to_str().unwrap(),
        "--readme",
        readme.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let runs = v["runs"].as_array().unwrap();
    let find = |surface: &str, method: &str| {
        runs.iter()
            .find(|r| r["accuracy"]["surface"] == surface && r["accuracy"]["method"] == method)
            .unwrap_or_else(|| panic!("{surface} {method} missing"))["accuracy"]
            .clone()
    };
    // The same numbers as `zweibein validate`.
    let o = zweibein(&["validate", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let val: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let mut compared = 0;
    for row in val.as_array().unwrap() {
        for side in ["coarse", "fine"] {
            let a = &row[side];
            if a["faces"].as_u64().unwrap() > 45000 {
                continue;
            }
            let b = find(
                a["surface"].as_str().unwrap(),
                a["method"].as_str().unwrap(),
            );
            assert_eq!(a["rms_k_error"], b["rms_k_error"], "{a}");
            assert_eq!(a["mean_r"], b["mean_r"], "{a}");
            compared += 1;
        }
    }
    assert!(compared >= 15, "{compared}");
    // The engine's reference numbers (METHOD §7) are in it.
    let sphere = find("cube-sphere k=64", "holonomy");
    assert!((sphere["total_over_2pi"].as_f64().unwrap() - 2.0).abs() < 1e-9);
    // First order for the paper method on the torus, second for the holonomy method.
    let order = |experiment: &str, method: &str| {
        v["slopes"]
            .as_array()
            .unwrap()
            .iter()
            .find(|s| s["experiment"] == experiment && s["method"] == method)
            .unwrap()["order"]
            .as_f64()
            .unwrap()
    };
    let (p, h) = (order("torus", "paper"), order("torus", "holonomy"));
    assert!((p - 1.0).abs() < 0.1, "paper order {p}");
    assert!((h - 2.0).abs() < 0.1, "holonomy order {h}");
    // The files, the plots real PNGs, and the README section replaced.
    for name in ["results.csv", "results.md"] {
        assert!(out.join(name).exists(), "{name}");
    }
    for name in [
        "sphere-convergence.png",
        "torus-convergence.png",
        "peaks-N40000.png",
    ] {
        let img = image::open(out.join(name)).unwrap();
        assert!(img.width() > 500 && img.height() > 300, "{name}");
    }
    let text = std::fs::read_to_string(&readme).unwrap();
    assert!(
        !text.contains("STALE-SECTION") && text.contains("after"),
        "{text}"
    );
    assert!(text.contains("results/torus-convergence.png"), "{text}");
    assert!(
        text.contains("| torus | torus R=2 r=1 192x96 | 18432 | holonomy |"),
        "{text}"
    );
}

#[test]
fn vertex_csv_round_trips_the_per_vertex_values() {
    let dir = common::scratch("vertex_csv");
    let out = dir.join("v.csv");
    let o = zweibein(&[
        "compute",
        "--builtin",
        "delaunay-sphere",
        "--resolution",
        "300",
        "--method",
        "holonomy-2",
        "--vertex-csv",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    // The same values from the library, read back exactly (shortest round-trip floats).
    let s = zweibein::generate::BuiltIn::DelaunaySphere.generate(300);
    let c = common::curvature(&s.mesh, zweibein::gravity::Method::Holonomy2);
    let v = c.vertices.as_ref().unwrap();
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("vertex,K,R,A_v,Phi_v,fitted"));
    let mut rows = 0;
    let mut phi_total = 0.0;
    for (i, line) in lines.enumerate() {
        let f: Vec<&str> = line.split(',').collect();
        assert_eq!(f[0].parse::<usize>().unwrap(), i);
        let x: Vec<f64> = f[1..5].iter().map(|t| t.parse().unwrap()).collect();
        assert_eq!(x[0].to_bits(), v.k[i].to_bits(), "row {i}");
        assert_eq!(x[2].to_bits(), v.area[i].to_bits(), "row {i}");
        assert_eq!(x[3].to_bits(), v.phi[i].to_bits(), "row {i}");
        assert_eq!(f[5] == "1", v.fitted[i], "row {i}");
        phi_total += x[3];
        rows += 1;
    }
    assert_eq!(rows, s.mesh.positions.len());
    // Gauss–Bonnet from the file alone: the sphere's Σ Φ_v = 4π.
    assert!(
        (phi_total - 4.0 * std::f64::consts::PI).abs() < 1e-9,
        "{phi_total}"
    );

    // The paper method has no per-vertex values: a clear error, no file.
    let bad = dir.join("paper.csv");
    let o = zweibein(&[
        "compute",
        "--builtin",
        "sphere",
        "--method",
        "paper",
        "--vertex-csv",
        bad.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("no per-vertex values"),
        "{}",
        stderr(&o)
    );
    assert!(!bad.exists());
}

#[test]
fn compute_reports_where_the_method_is_not_consistent() {
    let o = zweibein(&[
        "compute",
        "--builtin",
        "delaunay-cap",
        "--resolution",
        "200",
        "--method",
        "holonomy",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let faces = v["faces"].as_u64().unwrap();
    // Every split quad has a valence-3 centroid corner.
    assert_eq!(v["reliability"]["unreliable_faces"], faces);
    assert!(v["reliability"]["message"]
        .as_str()
        .unwrap()
        .starts_with("holonomy: not consistent on"));
    // On a lattice there is nothing to report.
    let o = zweibein(&[
        "compute",
        "--builtin",
        "torus",
        "--method",
        "holonomy",
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["reliability"]["unreliable_faces"], 0);
    assert!(v["reliability"]["message"].is_null());
}

/// Built-in surfaces too large to generate are bad usage (exit 2), named, before any
/// allocation — also for resolutions near the integer limits.
#[test]
fn huge_builtin_resolutions_are_refused_as_bad_usage() {
    let bin = env!("CARGO_BIN_EXE_zweibein");
    for args in [
        vec!["info", "--builtin", "sphere", "--resolution", "100000"],
        vec![
            "compute",
            "--builtin",
            "torus",
            "--resolution",
            "4294967296",
        ],
        vec![
            "compute",
            "--builtin",
            "delaunay-sphere",
            "--resolution",
            "18446744073709551615",
        ],
        vec![
            "generate",
            "quad-remesh",
            "-r",
            "100000",
            "-o",
            "/nonexistent/x.obj",
        ],
        vec!["bench", "--resolution", "100000"],
    ] {
        let o = std::process::Command::new(bin)
            .args(&args)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(
            stderr.contains("faces (the limit for built-in surfaces)"),
            "{stderr}"
        );
        assert!(!stderr.contains("panicked"));
    }
}

/// A heightmap's declared size is checked against `--max-pixels` before it is decoded.
#[test]
fn heightmaps_over_the_pixel_limit_fail_before_decoding() {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli_pixels");
    std::fs::create_dir_all(&dir).unwrap();
    let big = dir.join("big.png");
    image::GrayImage::new(8000, 8000).save(&big).unwrap();
    let small = dir.join("small.png");
    image::GrayImage::from_fn(8, 6, |i, j| image::Luma([(i * j) as u8]))
        .save(&small)
        .unwrap();
    let bin = env!("CARGO_BIN_EXE_zweibein");
    let run =
        |args: &[&std::ffi::OsStr]| std::process::Command::new(bin).args(args).output().unwrap();
    let o = run(&["info".as_ref(), big.as_os_str()]);
    assert_eq!(o.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("declares 8000 × 8000 = 64000000 pixels, over the limit of 16777216"),
        "{stderr}"
    );
    assert!(stderr.contains("--max-pixels"));
    let o = run(&[
        "info".as_ref(),
        small.as_os_str(),
        "--max-pixels".as_ref(),
        "40".as_ref(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("8 × 6 = 48 pixels, over the limit of 40"));
    let o = run(&["info".as_ref(), small.as_os_str()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// Bad usage is exit 2 and found before any work: nothing is written, not even the outputs
/// named before the bad one.
#[test]
fn bad_usage_is_refused_before_anything_is_written() {
    let dir = common::scratch("cli_bad_usage");
    let obj = dir.join("p.obj");
    let o = zweibein(&[
        "generate",
        "peaks",
        "--resolution",
        "10",
        "-o",
        obj.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    let csv = dir.join("first.csv");
    let csv_arg = csv.to_str().unwrap().to_string();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["--start-edge", "7"], "expected 0, 1, 2 or 3"),
        (
            vec!["--glb", "out.csv"],
            "expected a file name ending in .glb",
        ),
        (
            vec!["--gltf", "out.glb"],
            "expected a file name ending in .gltf",
        ),
        (vec!["--ply", "out"], "expected a file name ending in .ply"),
        (
            vec!["--vertex-csv", "out.xyz"],
            "expected a file name ending in .csv",
        ),
        (
            vec!["--z-scale", "nan"],
            "is not a finite number other than 0",
        ),
        (vec!["--resolution", "10"], "is for built-in surfaces"),
    ];
    for (extra, message) in cases {
        let mut args = vec!["compute", obj.to_str().unwrap(), "--csv", &csv_arg];
        args.extend(extra.iter().copied());
        let o = zweibein(&args);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {stderr}");
        assert!(stderr.contains(message), "{extra:?}: {stderr}");
        assert!(!csv.exists(), "{extra:?} wrote {}", csv.display());
    }
}

/// Magnitudes at the edge of f64: a spacing whose grid extent overflows says so; a height
/// scale of 1e308 overflows nothing (heights are value/max × scale) and the needle faces it
/// makes are named as such; a mesh at 1e160 computes (curvature ~1e-320, in its units).
#[test]
fn extreme_magnitudes_say_what_they_do() {
    let dir = common::scratch("cli_magnitudes");
    let csv = dir.join("h.csv");
    std::fs::write(&csv, "0,1,0\n1,2,1\n0,1,0\n").unwrap();
    let o = zweibein(&["info", csv.to_str().unwrap(), "--spacing", "1e308"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("x extent (2 steps × spacing 1e308) overflows"),
        "{}",
        stderr(&o)
    );
    let o = zweibein(&["compute", csv.to_str().unwrap(), "--z-scale", "1e308"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let obj = dir.join("big.obj");
    let mut text = String::new();
    for j in 0..9 {
        for i in 0..9 {
            let (x, y) = (i as f64 / 4.0 - 1.0, j as f64 / 4.0 - 1.0);
            text += &format!(
                "v {:e} {:e} {:e}\n",
                x * 1e160,
                y * 1e160,
                (x * x + y * y) * 5e159
            );
        }
    }
    for j in 0..8 {
        for i in 0..8 {
            let a = j * 9 + i + 1;
            text += &format!("f {} {} {} {}\n", a, a + 1, a + 10, a + 9);
        }
    }
    std::fs::write(&obj, text).unwrap();
    let o = zweibein(&["compute", obj.to_str().unwrap(), "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let mean = json["mean_R"].as_f64().unwrap();
    // The paraboloid z = (x² + y²)/2 in units of 1e160: R about 2 × 1e-320 at its middle.
    assert!(mean > 0.0 && mean < 1e-319, "{mean}");
    let o = zweibein(&["compute", obj.to_str().unwrap()]);
    let text = format!("{}{}", stdout(&o), stderr(&o));
    assert!(text.contains("computed on them × 2^-532"), "{text}");
}

#[test]
fn bench_prints_its_ratio_to_a_peer_and_refuses_a_bad_one() {
    // A tiny sphere, one run: the ratio line follows the method's median, in the peer's name.
    let o = zweibein(&[
        "bench",
        "--resolution",
        "4",
        "--runs",
        "1",
        "--method",
        "paper",
        "--peer",
        "a peer=1000",
        "--peer-load",
        "its reader=1000",
    ]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{out}");
    assert!(out.contains("faster than a peer (1000.000 s)"), "{out}");
    assert!(
        out.contains("load ") && out.contains("faster than its reader"),
        "{out}"
    );
    for bad in ["a peer", "x=0", "x=-1", "x=inf", "=3", "x=fast"] {
        let o = zweibein(&["bench", "--resolution", "4", "--runs", "1", "--peer", bad]);
        assert_eq!(o.status.code(), Some(2), "{bad}: {:?}", o);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains("--peer"), "{bad}: {err}");
    }
}

#[test]
fn bench_times_an_implicit_surface_and_refuses_a_bad_one() {
    let sphere = "x^2 + y^2 + z^2 - 1";
    let want = zweibein::generate::formula::implicit(sphere, [-1.5, 1.5, -1.5, 1.5, -1.5, 1.5], 16)
        .unwrap()
        .mesh
        .faces
        .len();
    let o = zweibein(&[
        "bench",
        "--implicit",
        sphere,
        "--cells",
        "16",
        "--runs",
        "2",
    ]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{out}");
    assert!(out.contains(&format!("16³ cells: {want} quads")), "{out}");
    assert!(
        out.contains("generation: median") && out.contains("vertices "),
        "{out}"
    );
    for (bad, says) in [
        (
            vec!["--implicit", "x^2 +* y", "--cells", "8"],
            "at character 6",
        ),
        (vec!["--implicit", sphere, "--cells", "1"], "resolution 1"),
        (
            vec!["--implicit", sphere, "--box", "1,-1,0,1,0,1"],
            "box 1,-1",
        ),
    ] {
        let o = zweibein(&[&["bench"][..], &bad].concat());
        assert!(!o.status.success(), "{bad:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(says), "{bad:?}: {err}");
    }
}

#[test]
fn formulas_make_surfaces_with_their_exact_curvature() {
    // compute on a torus typed as a formula: closed, χ = 0, Gauss–Bonnet exact, and the
    // error against the formula's exact K small and shrinking with resolution.
    let torus = |n: &str| {
        let o = zweibein(&[
            "compute",
            "--parametric",
            "(2 + cos(v))*cos(u); (2 + cos(v))*sin(u); sin(v)",
            "--domain",
            "0,6.283185307179586,0,6.283185307179586",
            "--periodic",
            "uv",
            "--resolution",
            n,
            "--method",
            "holonomy",
            "--json",
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(j["euler_characteristic"], 0);
        assert!(
            j["holonomy_total_over_2pi"].as_f64().unwrap().abs() < 1e-12,
            "{j}"
        );
        j["rms_error_vs_exact"].as_f64().unwrap()
    };
    let (coarse, fine) = (torus("32"), torus("64"));
    assert!(
        fine < coarse / 3.0,
        "{coarse} → {fine}: second order expected"
    );
    // generate formula writes the height field; the file reads back with the same counts.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("bump.obj");
    let o = zweibein(&[
        "generate",
        "formula",
        "--height",
        "exp(-x^2 - y^2)",
        "--domain",
        "-2,2,-2,2",
        "--resolution",
        "21",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let info = zweibein(&["info", out.to_str().unwrap(), "--json"]);
    let j: serde_json::Value = serde_json::from_slice(&info.stdout).unwrap();
    assert_eq!(
        (j["vertices"].as_u64(), j["faces"].as_u64()),
        (Some(441), Some(400))
    );
    // Bad formulas are bad usage, the message says where.
    for (args, says) in [
        (vec!["compute", "--height", "sin(x"], "at character 4"),
        (vec!["compute", "--height", "x + z"], "unknown name \"z\""),
        (vec!["compute", "--height", "sqrt(x)"], "is not finite"),
        (vec!["compute", "--parametric", "u; v"], "three formulas"),
        (vec!["generate", "formula", "-o", "x.obj"], "needs --height"),
    ] {
        let o = zweibein(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(says), "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn implicit_surfaces_come_from_the_cubic_lattice() {
    // The unit sphere and a torus on the lattice: closed, χ = 2 and 0; the holonomy
    // method's Gauss–Bonnet total exact; holonomy-2 converges against Goldman's exact K.
    let run = |expr: &str, n: &str, method: &str| {
        let o = zweibein(&[
            "compute",
            "--implicit",
            expr,
            "--resolution",
            n,
            "--method",
            method,
            "--json",
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()
    };
    let sphere = run("x^2 + y^2 + z^2 - 1", "24", "holonomy");
    assert_eq!(sphere["euler_characteristic"], 2);
    assert!((sphere["holonomy_total_over_2pi"].as_f64().unwrap() - 2.0).abs() < 1e-12);
    let torus = run("(sqrt(x^2 + y^2) - 1)^2 + z^2 - 0.25", "32", "holonomy");
    assert_eq!(torus["euler_characteristic"], 0);
    assert!(torus["holonomy_total_over_2pi"].as_f64().unwrap().abs() < 1e-12);
    let e = |n: &str| {
        run("x^2 + y^2 + z^2 - 1", n, "holonomy-2")["rms_error_vs_exact"]
            .as_f64()
            .unwrap()
    };
    let (coarse, fine) = (e("20"), e("40"));
    assert!(fine < coarse / 3.0, "{coarse} → {fine}");
    // Two spheres that overlap meet in a circle the lattice makes non-manifold: the
    // surface goes through the repairs like any file, and the exact K follows its vertices
    // there (it used to index past the end of the generated vertices).
    let pinched = "(x^2+y^2+z^2-1)*((x-1.1)^2+y^2+z^2-0.2)";
    let exact = run(pinched, "24", "exact");
    assert_eq!(exact["rms_error_vs_exact"].as_f64(), Some(0.0));
    let o = zweibein(&["info", "--implicit", pinched, "--resolution", "24"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("non-manifold edges (input vertices"),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    let fitted = run(pinched, "24", "holonomy-2");
    assert!(fitted["rms_error_vs_exact"].as_f64().unwrap().is_finite());
    // --box belongs to --implicit; a surface outside the box is a clear error.
    let o = zweibein(&["compute", "--height", "x", "--box", "0,1,0,1,0,1"]);
    assert_eq!(o.status.code(), Some(2));
    let o = zweibein(&["compute", "--implicit", "x^2 + 5", "--resolution", "8"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("does not cross the box"),
        "{}",
        stderr(&o)
    );
}
