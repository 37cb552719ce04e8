//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::PathBuf;

/// A fresh directory for one test's files, under cargo's target tmpdir.
pub fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `../shared/meshes/NAME` when the shared folder is present; `None` (with a notice) when
/// it is not.
pub fn shared_mesh(name: &str) -> Option<PathBuf> {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/meshes")
        .join(name);
    if p.exists() {
        Some(p)
    } else {
        eprintln!("notice: {} is absent; skipping", p.display());
        None
    }
}

/// A minimal GLB writer, independent of the library: one mesh of `triangles` under one
/// node with the given column-major `matrix` (or none).
pub fn write_glb(
    path: &std::path::Path,
    positions: &[[f32; 3]],
    triangles: &[[u32; 3]],
    matrix: Option<[f32; 16]>,
) {
    let mut bin = Vec::new();
    for p in positions {
        for c in p {
            bin.extend_from_slice(&c.to_le_bytes());
        }
    }
    let pos_len = bin.len();
    for t in triangles {
        for i in t {
            bin.extend_from_slice(&i.to_le_bytes());
        }
    }
    let idx_len = bin.len() - pos_len;
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let mut lo = [f32::MAX; 3];
    let mut hi = [f32::MIN; 3];
    for p in positions {
        for i in 0..3 {
            lo[i] = lo[i].min(p[i]);
            hi[i] = hi[i].max(p[i]);
        }
    }
    let node = match matrix {
        Some(m) => serde_json::json!({"mesh": 0, "matrix": m}),
        None => serde_json::json!({"mesh": 0}),
    };
    let json = serde_json::json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [node],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "buffers": [{"byteLength": bin.len()}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": pos_len, "target": 34962},
            {"buffer": 0, "byteOffset": pos_len, "byteLength": idx_len, "target": 34963}
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": positions.len(), "type": "VEC3", "min": lo, "max": hi},
            {"bufferView": 1, "componentType": 5125, "count": triangles.len() * 3, "type": "SCALAR"}
        ]
    });
    let mut js = serde_json::to_vec(&json).unwrap();
    while !js.len().is_multiple_of(4) {
        js.push(b' ');
    }
    let total = 12 + 8 + js.len() + 8 + bin.len();
    let mut out = Vec::new();
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(js.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&js);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    std::fs::write(path, out).unwrap();
}

/// The triangulated quad mesh the tests read as users' files: Spot from `../shared` when
/// present, else (with a notice, never a silent skip) a stand-in of the same kind — a
/// closed genus-0 surface whose file lists each quad's two triangles one after the other.
pub struct TriangulatedQuads {
    pub path: PathBuf,
    pub vertices: usize,
    /// Its quads (half its triangles).
    pub quads: usize,
}

pub fn spot_or_stand_in(test: &str) -> TriangulatedQuads {
    if let Some(path) = shared_mesh("spot_triangulated_quads.obj") {
        return TriangulatedQuads {
            path,
            vertices: 2930,
            quads: 2928,
        };
    }
    let k = 22;
    let path = scratch(test).join("stand_in_triangulated_quads.obj");
    std::fs::write(&path, triangulated_sphere_obj(k)).unwrap();
    eprintln!("notice: using a triangulated cube-sphere (k = {k}) instead of Spot");
    TriangulatedQuads {
        path,
        vertices: 6 * k * k + 2,
        quads: 6 * k * k,
    }
}

/// A cube-sphere with `k` × `k` quads per cube face, every quad split along its first
/// diagonal, as OBJ text (what a triangles-only exporter writes).
pub fn triangulated_sphere_obj(k: usize) -> String {
    let sphere = zweibein::generate::cube_sphere(k);
    let mut text = String::new();
    for p in &sphere.mesh.positions {
        text += &format!("v {} {} {}\n", p.x, p.y, p.z);
    }
    for q in &sphere.mesh.faces {
        let [a, b, c, d] = q.map(|v| v + 1);
        text += &format!("f {a} {b} {c}\nf {a} {c} {d}\n");
    }
    text
}

/// `method`'s curvature of `mesh` from the library (default seed and solver).
pub fn curvature(
    mesh: &zweibein::mesh::QuadMesh,
    method: zweibein::gravity::Method,
) -> zweibein::gravity::Curvature {
    let mut p = zweibein::pipeline::Pipeline::new(mesh.clone());
    let options = zweibein::pipeline::Options {
        method,
        ..Default::default()
    };
    (*p.run(options, &zweibein::progress::Silent)
        .unwrap()
        .curvature)
        .clone()
}

/// The six faces of a cube over its corners 0..8, corner i at bit 0 → x, 1 → y, 2 → z,
/// wound outward.
pub const CUBE_FACES: [[u32; 4]; 6] = [
    [0, 2, 3, 1],
    [4, 5, 7, 6],
    [0, 1, 5, 4],
    [2, 6, 7, 3],
    [0, 4, 6, 2],
    [1, 3, 7, 5],
];

/// Corner i of the cube [lo, hi]³ in the numbering of [`CUBE_FACES`].
pub fn cube_corner(i: u32, lo: f64, hi: f64) -> [f64; 3] {
    let pick = |bit: u32| if i >> bit & 1 == 0 { lo } else { hi };
    [pick(0), pick(1), pick(2)]
}

/// Standard base64 with padding, written here from RFC 4648 (independent of the library's
/// encoder), for data URIs in test files.
pub fn base64(bytes: &[u8]) -> String {
    const T: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::new();
    for c in bytes.chunks(3) {
        let n = (c[0] as u32) << 16
            | (*c.get(1).unwrap_or(&0) as u32) << 8
            | *c.get(2).unwrap_or(&0) as u32;
        for k in 0..4 {
            if k <= c.len() {
                s.push(T[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}

/// Records a long task's reports and cancellation checks; cancels from the `cancel_at`-th
/// check on.
pub struct Recorder {
    pub reports: std::sync::Mutex<Vec<(zweibein::progress::Stage, f64)>>,
    pub checks: std::sync::atomic::AtomicUsize,
    pub cancel_at: Option<usize>,
    pub reports_after_cancel: std::sync::atomic::AtomicUsize,
    /// The fraction last reported when each check came.
    pub at_checks: std::sync::Mutex<Vec<f64>>,
}

impl Recorder {
    pub fn new(cancel_at: Option<usize>) -> Recorder {
        Recorder {
            reports: Default::default(),
            checks: Default::default(),
            cancel_at,
            reports_after_cancel: Default::default(),
            at_checks: Default::default(),
        }
    }
    fn stopping(&self) -> bool {
        use std::sync::atomic::Ordering::Relaxed;
        self.cancel_at
            .is_some_and(|k| self.checks.load(Relaxed) > k)
    }
}

impl zweibein::progress::Progress for Recorder {
    fn report(&self, stage: zweibein::progress::Stage, fraction: f64) {
        use std::sync::atomic::Ordering::Relaxed;
        if self.stopping() {
            self.reports_after_cancel.fetch_add(1, Relaxed);
        }
        self.reports.lock().unwrap().push((stage, fraction));
    }
    fn cancelled(&self) -> bool {
        use std::sync::atomic::Ordering::Relaxed;
        self.checks.fetch_add(1, Relaxed);
        let last = self.reports.lock().unwrap().last().map_or(0.0, |r| r.1);
        self.at_checks.lock().unwrap().push(last);
        self.stopping()
    }
}

impl Recorder {
    /// Asserts what a finished task reported: every report of `stage`, its fraction only
    /// growing and ending at 1, and no tenth of it passing without a check. Returns the
    /// number of checks and of reports strictly between 0 and 1.
    pub fn assert_grew_to_one(self, stage: zweibein::progress::Stage) -> (usize, usize) {
        let reports = self.reports.into_inner().unwrap();
        assert!(reports.iter().all(|r| r.0 == stage));
        assert!(
            reports.windows(2).all(|w| w[0].1 <= w[1].1),
            "the fraction went back"
        );
        assert_eq!(reports.last().map(|r| r.1), Some(1.0));
        let at_checks = self.at_checks.into_inner().unwrap();
        // The most of the progress that passed between two checks (or after the last).
        let widest = at_checks
            .windows(2)
            .map(|w| w[1] - w[0])
            .chain([1.0 - at_checks.last().copied().unwrap_or(0.0)])
            .fold(0.0f64, f64::max);
        assert!(
            widest <= 0.1,
            "{widest} of the progress passed without a check"
        );
        let between = reports.iter().filter(|r| r.1 > 0.0 && r.1 < 1.0).count();
        (self.checks.into_inner(), between)
    }
}
