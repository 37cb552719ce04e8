//! The 3D renderer behind a small interface: GPU objects live in egui-wgpu's callback
//! resources; each frame's data rides in the paint callback. The mesh is drawn into the
//! viewport's own colour + depth textures in `prepare`, and `paint` blits that texture into
//! egui's pass (which has no depth attachment). The same offscreen path renders
//! screenshots.

use std::sync::Arc;

use eframe::egui_wgpu::{self, wgpu};

pub mod coarse;
mod gpu;
pub use gpu::Gpu;

/// The bits of a face's `flags` entry, what the shader draws for each (`shader.wgsl`
/// declares the same constants as `FLAG_*`; a test checks they agree).
pub mod face_flag {
    /// The seed face: magenta.
    pub const SEED: u32 = 1;
    /// The picked face: yellow.
    pub const PICKED: u32 = 2;
    /// A face of the picked cell's stencil: green.
    pub const STENCIL: u32 = 4;
    /// The method's estimate is not to be trusted here: dark hatching.
    pub const UNRELIABLE: u32 = 16;
    /// A repair touched the face: cyan.
    pub const REPAIRED: u32 = 32;
    /// Made from an unpaired triangle or an n-gon: dark dots.
    pub const FROM_NON_QUAD: u32 = 64;
    /// Every flag with its shader name (bit 8 is free: clashes are drawn as lines).
    pub const ALL: [(&str, u32); 6] = [
        ("FLAG_SEED", SEED),
        ("FLAG_PICKED", PICKED),
        ("FLAG_STENCIL", STENCIL),
        ("FLAG_UNRELIABLE", UNRELIABLE),
        ("FLAG_REPAIRED", REPAIRED),
        ("FLAG_FROM_NON_QUAD", FROM_NON_QUAD),
    ];
}

const COLOUR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
/// The frame's uniforms, as the shader reads them.
pub struct Uniforms {
    /// World to clip space.
    pub view_proj: [[f32; 4]; 4],
    /// Light direction (xyz) and ambient share (w).
    pub light: [f32; 4],
    /// The colour range (x, y), the BFS animation step (z) and the pull of lines towards the
    /// eye in depth units (w).
    pub range: [f32; 4],
    /// The colour below the range (rgb) and whether it is used (w).
    pub below: [f32; 4],
    /// The colour above the range, likewise.
    pub above: [f32; 4],
    /// The NaN colour.
    pub nan: [f32; 4],
    /// The edges' colour and opacity.
    pub edge_colour: [f32; 4],
    /// Flags: y smooth colours, z the scale mode, w its threshold.
    pub misc: [f32; 4],
    /// The equalised scale's quantiles, four to a vector.
    pub knots: [[f32; 4]; crate::colour::EQUALISE_KNOTS / 4],
}

#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
/// A mesh vertex on the GPU.
pub struct MeshVertex {
    /// Position relative to the mesh centre.
    pub pos: [f32; 3],
    /// The face it belongs to.
    pub face: u32,
}

#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
/// A vertex of an overlay line.
pub struct LineVertex {
    /// Position relative to the mesh centre.
    pub pos: [f32; 3],
    /// Linear RGBA.
    pub colour: [f32; 4],
}

/// Geometry of a mesh ready for the GPU: 4 unwelded vertices per quad, so faces never share
/// colours, with triangle and edge indices.
pub struct MeshUpload {
    /// Four vertices per quad.
    pub vertices: Vec<MeshVertex>,
    /// Two triangles per quad.
    pub triangles: Vec<u32>,
    /// Four edges per quad, as line-list indices.
    pub edges: Vec<u32>,
    /// The coarse stand-in drawn while the camera moves ([`coarse`]): triangles over the
    /// same vertices; empty for a small mesh.
    pub coarse: Vec<u32>,
}

impl MeshUpload {
    /// `positions` are f32 relative to the mesh's centre (f32 keeps ~7 digits; relative
    /// coordinates keep them where the mesh is).
    pub fn new(positions: &[[f32; 3]], faces: &[[u32; 4]]) -> MeshUpload {
        let mut vertices = Vec::with_capacity(faces.len() * 4);
        let mut triangles = Vec::with_capacity(faces.len() * 6);
        let mut edges = Vec::with_capacity(faces.len() * 8);
        for (f, q) in faces.iter().enumerate() {
            let base = (f * 4) as u32;
            for &v in q {
                vertices.push(MeshVertex {
                    pos: positions[v as usize],
                    face: f as u32,
                });
            }
            triangles.extend_from_slice(&[base, base + 1, base + 2, base, base + 2, base + 3]);
            edges.extend_from_slice(&[
                base,
                base + 1,
                base + 1,
                base + 2,
                base + 2,
                base + 3,
                base + 3,
                base,
            ]);
        }
        MeshUpload {
            vertices,
            triangles,
            edges,
            coarse: coarse::coarse_triangles(positions, faces),
        }
    }

    /// Bytes of GPU memory the mesh takes (vertices, indices — the coarse ones too — and the
    /// per-face value, flag and rank buffers).
    pub fn gpu_bytes(&self) -> usize {
        let faces = self.vertices.len() / 4;
        self.vertices.len() * std::mem::size_of::<MeshVertex>()
            + (self.triangles.len() + self.edges.len() + self.coarse.len()) * 4
            + faces * 12
    }
}

/// Everything one frame draws. Large parts are shared (`Arc`) and carry a generation
/// number; the GPU copy is refreshed only when the generation changes.
#[derive(Clone)]
pub struct Frame {
    /// Camera, light and colour scale.
    pub uniforms: Uniforms,
    /// The mesh, with its generation.
    pub mesh: Option<(u64, Arc<MeshUpload>)>,
    /// One value per face (or per corner).
    pub values: Option<(u64, Arc<Vec<f32>>)>,
    /// Flag bits per face ([`face_flag`]).
    pub flags: Option<(u64, Arc<Vec<u32>>)>,
    /// BFS rank per face, for the animation.
    pub rank: Option<(u64, Arc<Vec<u32>>)>,
    /// Overlay lines.
    pub lines: Option<(u64, Arc<Vec<LineVertex>>)>,
    /// The colormap table.
    pub colormap: (u64, Arc<Vec<[u8; 3]>>),
    /// Draw the edges.
    pub show_edges: bool,
    /// Draw the coarse stand-in instead (when the mesh has one), without edges: the camera
    /// is moving and the renderer is slow.
    pub coarse: bool,
    /// Background colour (linear RGB).
    pub background: [f64; 3],
    /// Size of the target in physical pixels.
    pub size: [u32; 2],
}

/// The paint callback: per-frame data; the GPU objects are in the callback resources.
pub struct Callback(pub Frame);

impl egui_wgpu::CallbackTrait for Callback {
    fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        _screen: &egui_wgpu::ScreenDescriptor,
        encoder: &mut wgpu::CommandEncoder,
        resources: &mut egui_wgpu::CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        if let Some(gpu) = resources.get_mut::<Gpu>() {
            gpu.draw(device, queue, encoder, &self.0);
        }
        Vec::new()
    }

    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        pass: &mut wgpu::RenderPass<'static>,
        resources: &egui_wgpu::CallbackResources,
    ) {
        let Some(gpu) = resources.get::<Gpu>() else {
            return;
        };
        gpu.blit(pass);
    }
}

use eframe::egui;

#[cfg(test)]
mod tests {
    use super::face_flag;

    /// The shader's `FLAG_*` constants are `face_flag`'s, each bit used once, and the
    /// shader tests each of them.
    #[test]
    fn the_shaders_flag_bits_are_the_rusts() {
        let shader = include_str!("../shader.wgsl");
        let mut bits = 0u32;
        for (name, value) in face_flag::ALL {
            let line = format!("const {name}: u32 = {value}u;");
            assert!(shader.contains(&line), "shader.wgsl lacks `{line}`");
            assert!(
                shader.contains(&format!("(f & {name})")),
                "shader.wgsl never tests {name}"
            );
            assert_eq!(bits & value, 0, "{name} reuses a bit");
            assert!(value.is_power_of_two(), "{name}");
            bits |= value;
        }
        assert_eq!(shader.matches("const FLAG_").count(), face_flag::ALL.len());
    }
}
