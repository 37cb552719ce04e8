//! Frame time of the 3D view, measured offscreen with the window's own pipelines: a
//! cube-sphere orbited frame by frame, each frame drawn and waited for.

use std::sync::Arc;
use std::time::Instant;

use eframe::egui_wgpu::wgpu;
use glam::DVec3;

use super::camera::Camera;
use super::render::{Frame, Gpu, MeshUpload, Uniforms};
use crate::colour::{Colormap, TABLE_SIZE};

/// What [`frame_times`] measured.
pub struct RenderBench {
    /// The adapter the frames were drawn on.
    pub adapter: String,
    /// Faces of the mesh drawn.
    pub faces: usize,
    /// GPU memory the mesh takes, per face.
    pub gpu_bytes_per_face: f64,
    /// Milliseconds per frame, in order.
    pub frame_ms: Vec<f64>,
    /// Milliseconds of CPU per frame before the submit (bringing the GPU copies up to date
    /// and encoding): what an unchanged frame costs the app, in order.
    pub encode_ms: Vec<f64>,
    /// Milliseconds per frame of the same orbit drawing the coarse stand-in (what the
    /// viewer draws while the camera moves on a software renderer), in order; empty when
    /// the mesh is too small to have one.
    pub coarse_ms: Vec<f64>,
    /// Triangles of the coarse stand-in.
    pub coarse_triangles: usize,
    /// Seconds to build the GPU upload (the coarse stand-in included), in the worker.
    pub upload_seconds: f64,
}

/// Renders `frames` frames of a `resolution` cube-sphere at `size` pixels, the camera
/// turning a little each frame, and times each one (draw + submit + wait).
pub fn frame_times(
    resolution: usize,
    frames: usize,
    size: [u32; 2],
) -> anyhow::Result<RenderBench> {
    let instance =
        wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
        power_preference: wgpu::PowerPreference::HighPerformance,
        force_fallback_adapter: false,
        compatible_surface: None,
        apply_limit_buckets: false,
    }))
    .map_err(|e| anyhow::anyhow!("no GPU adapter: {e}"))?;
    let info = adapter.get_info();
    let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("bench"),
        required_limits: adapter.limits(),
        ..Default::default()
    }))?;
    let surface = crate::generate::cube_sphere(resolution);
    let rel: Vec<[f32; 3]> = surface
        .mesh
        .positions
        .iter()
        .map(|p| p.as_vec3().to_array())
        .collect();
    let t = Instant::now();
    let upload = Arc::new(MeshUpload::new(&rel, &surface.mesh.faces));
    let upload_seconds = t.elapsed().as_secs_f64();
    let faces = surface.mesh.faces.len();
    let values: Vec<f32> = (0..faces).map(|f| ((f % 97) as f32 / 48.0) - 1.0).collect();
    let mut gpu = Gpu::new(&device, None);
    let mut camera = Camera::fit(DVec3::ZERO, 1.0, false);
    let mut frame = Frame {
        uniforms: Uniforms {
            view_proj: [[0.0; 4]; 4],
            light: [0.0, 0.0, 1.0, 0.25],
            range: [-1.0, 1.0, f32::INFINITY, 2e-4],
            below: [0.0; 4],
            above: [0.0; 4],
            nan: [0.05, 0.05, 0.05, 1.0],
            edge_colour: [0.0, 0.0, 0.0, 0.6],
            misc: [0.0; 4],
            knots: [[0.0; 4]; crate::colour::EQUALISE_KNOTS / 4],
        },
        mesh: Some((1, upload.clone())),
        values: Some((2, Arc::new(values))),
        flags: None,
        rank: None,
        lines: None,
        colormap: (3, Arc::new(Colormap::CoolWarm.table(TABLE_SIZE))),
        show_edges: false,
        coarse: false,
        background: [0.02, 0.02, 0.02],
        size,
    };
    let aspect = size[0] as f64 / size[1] as f64;
    let mut frame_ms = Vec::with_capacity(frames);
    let mut encode_ms = Vec::with_capacity(frames);
    let mut coarse_ms = Vec::new();
    let passes = if upload.coarse.is_empty() { 1 } else { 2 };
    for i in 0..passes * (frames + 2) {
        let coarse = i >= frames + 2;
        frame.coarse = coarse;
        camera.orbit(7.0, 0.0);
        frame.uniforms.view_proj = camera.view_projection(aspect).as_mat4().to_cols_array_2d();
        let t = Instant::now();
        let mut encoder = device.create_command_encoder(&Default::default());
        gpu.draw(&device, &queue, &mut encoder, &frame);
        let encoded = t.elapsed().as_secs_f64() * 1e3;
        queue.submit([encoder.finish()]);
        device.poll(wgpu::PollType::Wait {
            submission_index: None,
            timeout: None,
        })?;
        // The first two frames upload the mesh; they are not orbiting frames (nor the
        // first two coarse ones).
        let ms = t.elapsed().as_secs_f64() * 1e3;
        if coarse && i >= frames + 4 {
            coarse_ms.push(ms);
        } else if !coarse && i >= 2 {
            frame_ms.push(ms);
            encode_ms.push(encoded);
        }
    }
    Ok(RenderBench {
        adapter: format!("{} ({:?})", info.name, info.backend),
        faces,
        gpu_bytes_per_face: upload.gpu_bytes() as f64 / faces as f64,
        frame_ms,
        encode_ms,
        coarse_ms,
        coarse_triangles: upload.coarse.len() / 3,
        upload_seconds,
    })
}
