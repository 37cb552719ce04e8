//! `zweibein bench`: stage timings (medians), memory per face, the view's frames, the
//! quad conversion.

use std::collections::BTreeMap;
use std::time::Instant;

use anyhow::Result;

use zweibein::gravity::Method;
use zweibein::mesh::{PolygonSoup, QuadMesh};
use zweibein::pipeline::{Options, Pipeline};
use zweibein::progress::{Silent, Stage};

/// Peak resident memory of this process (VmHWM), in bytes; 0 where unknown.
pub(crate) fn peak_rss() -> u64 {
    read_status_kb("VmHWM:") * 1024
}

pub(crate) fn current_rss() -> u64 {
    read_status_kb("VmRSS:") * 1024
}

pub(crate) fn read_status_kb(key: &str) -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with(key))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|n| n.parse().ok())
        })
        .unwrap_or(0)
}

/// Resets the peak-RSS counter (Linux), so the next peak is the pipeline's own.
pub(crate) fn reset_peak_rss() -> bool {
    std::fs::write("/proc/self/clear_refs", "5").is_ok()
}

pub(crate) fn median(xs: &mut [f64]) -> f64 {
    xs.sort_by(|a, b| a.total_cmp(b));
    let n = xs.len();
    if n == 0 {
        f64::NAN
    } else if n % 2 == 1 {
        xs[n / 2]
    } else {
        0.5 * (xs[n / 2 - 1] + xs[n / 2])
    }
}

#[cfg(feature = "gui")]
pub(crate) fn bench_view(resolutions: &[usize], runs: usize) -> Result<()> {
    for &k in resolutions {
        let frames = 20 * runs.max(1);
        let mut b = zweibein::app::bench::frame_times(k, frames, [1280, 800])?;
        let n = b.frame_ms.len();
        println!(
            "cube-sphere k={k}: {} faces, {} frames at 1280×800 on {}: median {:.1} ms/frame (min {:.1}, max {:.1}); CPU before the submit (sync + encode, nothing changed) median {:.3} ms; GPU buffers {:.0} bytes/face",
            b.faces,
            n,
            b.adapter,
            median(&mut b.frame_ms),
            b.frame_ms[0],
            b.frame_ms[n - 1],
            median(&mut b.encode_ms),
            b.gpu_bytes_per_face
        );
        if !b.coarse_ms.is_empty() {
            let n = b.coarse_ms.len();
            println!(
                "  while moving (the coarse stand-in, {} triangles): median {:.1} ms/frame (min {:.1}, max {:.1}); the upload with it built in {:.2} s",
                b.coarse_triangles,
                median(&mut b.coarse_ms),
                b.coarse_ms[0],
                b.coarse_ms[n - 1],
                b.upload_seconds
            );
        }
    }
    Ok(())
}

#[cfg(not(feature = "gui"))]
pub(crate) fn bench_view(_: &[usize], _: usize) -> Result<()> {
    anyhow::bail!("this build has no viewer (built without the `gui` feature)")
}

/// Peers measured on the same mesh (by `.ci/compare-libigl.py`), each a name and its
/// median seconds: the pipeline's and the load's ratios to them are printed.
#[derive(Default)]
pub(crate) struct Peers {
    pub pipeline: Vec<(String, f64)>,
    pub load: Vec<(String, f64)>,
}

/// How many times faster `ours` is than `theirs`, in words.
fn ratio_line(ours: f64, name: &str, theirs: f64) -> String {
    let r = theirs / ours;
    if r >= 1.0 {
        format!("{r:.2}× faster than {name} ({theirs:.3} s)")
    } else {
        format!("{:.2}× slower than {name} ({theirs:.3} s)", 1.0 / r)
    }
}

pub(crate) fn bench(
    resolution: usize,
    runs: usize,
    methods: &[Method],
    convert: bool,
    peers: &Peers,
) -> Result<()> {
    let runs = runs.max(1);
    let t0 = Instant::now();
    let surface = zweibein::generate::cube_sphere(resolution);
    let faces = surface.mesh.faces.len();
    println!(
        "{}: {} faces, {} vertices (generated in {:.2} s); {} threads; {} runs each",
        surface.name,
        faces,
        surface.mesh.positions.len(),
        t0.elapsed().as_secs_f64(),
        rayon::current_num_threads(),
        runs
    );
    bench_load(&surface.mesh, runs, &peers.load)?;
    for &method in methods {
        let mut per_stage: BTreeMap<Stage, Vec<f64>> = BTreeMap::new();
        let mut totals = Vec::new();
        let mut peak_extra = 0u64;
        let mut peak_total = 0u64;
        let (mut cpu, mut steal) = (Vec::new(), Vec::new());
        // The memory the last method freed and the binary kept goes back first, so that
        // this method's peak is its own (its later runs reuse what its first freed).
        zweibein::memory::release_freed();
        for _ in 0..runs {
            let before = current_rss();
            let resettable = reset_peak_rss();
            let mut pipeline = Pipeline::new(surface.mesh.clone());
            let (t, clocks) = (Instant::now(), super::cpu::sample());
            let out = pipeline.run(
                Options {
                    method,
                    ..Options::default()
                },
                &Silent,
            )?;
            totals.push(t.elapsed().as_secs_f64());
            let used = clocks.until(&super::cpu::sample());
            cpu.push(used.cpu);
            steal.push(used.steal);
            for (stage, s) in &out.seconds {
                per_stage.entry(*stage).or_default().push(*s);
            }
            if resettable {
                let peak = peak_rss();
                peak_total = peak_total.max(peak);
                peak_extra = peak_extra.max(peak.saturating_sub(before));
            }
            drop(out);
        }
        let stages: Vec<String> = per_stage
            .iter_mut()
            .map(|(stage, v)| format!("{} {:.3}", stage.name(), median(v)))
            .collect();
        let total = median(&mut totals);
        println!(
            "{:>12}: median {:.3} s  ({})",
            method.name(),
            total,
            stages.join(", ")
        );
        println!(
            "{:>12}  CPU {:.3} s a run (median, all threads); the host took {:.0} % of this \
             machine's time (steal, median)",
            "",
            median(&mut cpu),
            100.0 * median(&mut steal)
        );
        for (name, seconds) in &peers.pipeline {
            println!("{:>12}  {}", "", ratio_line(total, name, *seconds));
        }
        if peak_total > 0 {
            println!(
                "{:>12}  peak RSS {:.0} MB = {:.0} bytes/face (mesh included); the pipeline's own {:.0} bytes/face",
                "",
                peak_total as f64 / 1e6,
                peak_total as f64 / faces as f64,
                peak_extra as f64 / faces as f64
            );
        }
    }
    if convert {
        bench_convert(&surface.mesh, runs)?;
    }
    Ok(())
}

/// Times the generation of the implicit surface `text = 0` on a lattice of `cells` per side
/// of `bbox`, stage by stage.
pub(crate) fn bench_implicit(text: &str, bbox: [f64; 6], cells: usize, runs: usize) -> Result<()> {
    use zweibein::generate::formula::implicit_timed;
    let (mut total, mut values, mut vertices, mut quads) = (vec![], vec![], vec![], vec![]);
    let mut faces = 0;
    for _ in 0..runs.max(1) {
        let t = Instant::now();
        let (surface, s) = implicit_timed(text, bbox, cells, &zweibein::progress::Silent)?;
        total.push(t.elapsed().as_secs_f64());
        values.push(s.values);
        vertices.push(s.vertices);
        quads.push(s.quads);
        faces = surface.mesh.faces.len();
        if total.len() == 1 {
            println!(
                "{}: {} quads, {} vertices; {} threads; {} runs",
                surface.name,
                faces,
                surface.mesh.positions.len(),
                rayon::current_num_threads(),
                runs.max(1)
            );
        }
    }
    let total = median(&mut total);
    println!(
        "generation: median {total:.3} s = {:.0} ns/quad (values {:.3}, vertices {:.3}, quads {:.3})",
        total * 1e9 / faces.max(1) as f64,
        median(&mut values),
        median(&mut vertices),
        median(&mut quads)
    );
    Ok(())
}

/// Times the way in from a file: the mesh written as OBJ (a temporary file), read
/// (`load`), repaired and checked (`prepare`), and its topology built — as `compute` does.
pub(crate) fn bench_load(mesh: &QuadMesh, runs: usize, peers: &[(String, f64)]) -> Result<()> {
    let dir = tempfile::tempdir()?;
    let path = dir.path().join("bench.obj");
    zweibein::mesh::obj::write(&mesh.to_soup(), &path)?;
    let bytes = std::fs::metadata(&path)?.len();
    let (mut load, mut prepare, mut topology) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..runs {
        let t = Instant::now();
        let soup = zweibein::mesh::read(&path)?;
        load.push(t.elapsed().as_secs_f64());
        let t = Instant::now();
        let prepared = zweibein::mesh::prepare::prepare(soup, &path)?;
        prepare.push(t.elapsed().as_secs_f64());
        let t = Instant::now();
        let pipeline = Pipeline::for_prepared(&prepared, &path)?;
        topology.push(t.elapsed().as_secs_f64());
        drop(pipeline);
    }
    let load = median(&mut load);
    println!(
        "{:>12}: load median {:.3} s ({:.0} MB OBJ), prepare {:.3} s, topology {:.3} s",
        "from a file",
        load,
        bytes as f64 / 1e6,
        median(&mut prepare),
        median(&mut topology)
    );
    for (name, seconds) in peers {
        println!("{:>12}  load {}", "", ratio_line(load, name, *seconds));
    }
    Ok(())
}

/// Times the quad conversion on the cube-sphere with every quad split along a diagonal
/// chosen by a hash (pairing recovers every quad), with one triangle removed (an odd
/// count: its partner stays unpaired, and the strips from it are split), and on the
/// Delaunay triangles of as many random points on the sphere as the cube-sphere has faces
/// (a triangle mesh as scans and remeshers make them: irregular valences, no perfect
/// pairing, hundreds of improving flips); then the whole preparation, strict on the holed
/// mesh and repairing it with defects added.
pub(crate) fn bench_convert(mesh: &QuadMesh, runs: usize) -> Result<()> {
    let mut soup = PolygonSoup::new();
    soup.positions = mesh.positions.clone();
    for (f, q) in mesh.faces.iter().enumerate() {
        if (f as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 63 == 0 {
            soup.push_face(&[q[0], q[1], q[2]]);
            soup.push_face(&[q[0], q[2], q[3]]);
        } else {
            soup.push_face(&[q[1], q[2], q[3]]);
            soup.push_face(&[q[1], q[3], q[0]]);
        }
    }
    let mut holed = PolygonSoup::new();
    holed.positions = soup.positions.clone();
    for f in 1..soup.num_faces() {
        holed.push_face(soup.face(f));
    }
    let delaunay = zweibein::generate::irregular::delaunay_sphere_soup(1.0, mesh.faces.len(), 7);
    for (name, soup) in [
        ("pairing", &soup),
        ("pairing + split", &holed),
        ("Delaunay", &delaunay),
    ] {
        let mut times = Vec::new();
        let mut summary = String::new();
        for _ in 0..runs {
            let t = Instant::now();
            let q = zweibein::mesh::quadify::quadify(soup);
            times.push(t.elapsed().as_secs_f64());
            summary = q.conversion.summary();
        }
        println!(
            "{name:>15}: median {:.3} s for {} triangles ({summary})",
            median(&mut times),
            soup.num_faces()
        );
    }
    // The whole way in (repairs, checks, conversion) on the holed soup with 20 of each
    // defect added (holes, fins on edges, bow-ties, needle pairs, duplicate faces).
    let (defective, _) = zweibein::mesh::repair::inject::add_defects(
        &holed,
        20,
        &zweibein::mesh::repair::inject::Defect::ALL,
    );
    let options = |strict| zweibein::mesh::repair::Options {
        strict,
        weld_tolerance: None,
    };
    for (name, soup, strict) in [
        ("prepare, strict", &holed, true),
        ("prepare, repairing", &holed, false),
        ("prepare, repairing defects", &defective, false),
    ] {
        let mut times = Vec::new();
        let mut repair_times = Vec::new();
        let mut repairs = String::new();
        for _ in 0..runs {
            let t = Instant::now();
            let prepared = zweibein::mesh::prepare::prepare_with(
                soup.clone(),
                std::path::Path::new("bench"),
                &options(strict),
            )?;
            times.push(t.elapsed().as_secs_f64());
            repairs = prepared.repairs.notes().join("; ");
            // The repair step alone, on a copy.
            let mut copy = soup.clone();
            let t = Instant::now();
            zweibein::mesh::repair::repair(&mut copy, &options(strict));
            repair_times.push(t.elapsed().as_secs_f64());
        }
        println!(
            "{name:>26}: median {:.3} s for {} faces (clone included; the repair step alone \
             {:.3} s){}",
            median(&mut times),
            soup.num_faces(),
            median(&mut repair_times),
            if repairs.is_empty() {
                String::new()
            } else {
                format!(" — {repairs}")
            }
        );
    }
    Ok(())
}
