//! The renderer's GPU objects: pipelines, buffers, the colormap texture and the offscreen
//! target, brought up to date with each [`Frame`] (only what changed) and drawn.

use std::sync::Arc;

use eframe::egui_wgpu::wgpu;
use wgpu::util::DeviceExt;

use super::{Frame, COLOUR_FORMAT, DEPTH_FORMAT};
use crate::colour::TABLE_SIZE;

mod setup;

struct MeshBuffers {
    vertex: wgpu::Buffer,
    triangles: wgpu::Buffer,
    edges: wgpu::Buffer,
    coarse: Option<(wgpu::Buffer, u32)>,
    n_triangles: u32,
    n_edges: u32,
    faces: usize,
}

struct Target {
    size: [u32; 2],
    colour: wgpu::Texture,
    colour_view: wgpu::TextureView,
    depth_view: wgpu::TextureView,
    blit: wgpu::BindGroup,
}

/// The renderer's GPU objects.
pub struct Gpu {
    mesh_pipeline: wgpu::RenderPipeline,
    edge_pipeline: wgpu::RenderPipeline,
    line_pipeline: wgpu::RenderPipeline,
    blit_pipeline: Option<wgpu::RenderPipeline>,
    layout: wgpu::BindGroupLayout,
    blit_layout: wgpu::BindGroupLayout,
    uniforms: wgpu::Buffer,
    blit_uniforms: wgpu::Buffer,
    cmap: wgpu::Texture,
    mesh: Option<MeshBuffers>,
    values: wgpu::Buffer,
    flags: wgpu::Buffer,
    rank: wgpu::Buffer,
    lines: Option<(wgpu::Buffer, u32)>,
    bind_group: Option<wgpu::BindGroup>,
    generations: [u64; 6],
    target: Option<Target>,
}

impl Gpu {
    /// Copies the offscreen frame into egui's pass (the paint callback's half).
    pub(super) fn blit(&self, pass: &mut wgpu::RenderPass<'static>) {
        if let (Some(pipeline), Some(target)) = (&self.blit_pipeline, &self.target) {
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, &target.blit, &[]);
            pass.draw(0..3, 0..1);
        }
    }

    fn storage_buffer(device: &wgpu::Device, label: &str, bytes: &[u8]) -> wgpu::Buffer {
        // At least 16 bytes (a binding may not be empty); copied only when shorter.
        let padded;
        let contents = if bytes.len() >= 16 {
            bytes
        } else {
            padded = [bytes, &[0u8; 16][bytes.len()..]].concat();
            &padded
        };
        device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
        })
    }

    /// Brings the GPU copies up to date with `frame` (only what changed).
    fn sync(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, frame: &Frame) {
        queue.write_buffer(&self.uniforms, 0, bytemuck::bytes_of(&frame.uniforms));
        let mut rebind = self.bind_group.is_none();
        if let Some((g, mesh)) = &frame.mesh {
            if self.generations[0] != *g {
                self.generations[0] = *g;
                let init = |label, contents: &[u8], usage| {
                    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                        label: Some(label),
                        contents,
                        usage,
                    })
                };
                self.mesh = Some(MeshBuffers {
                    vertex: init(
                        "vertices",
                        bytemuck::cast_slice(&mesh.vertices),
                        wgpu::BufferUsages::VERTEX,
                    ),
                    triangles: init(
                        "triangles",
                        bytemuck::cast_slice(&mesh.triangles),
                        wgpu::BufferUsages::INDEX,
                    ),
                    edges: init(
                        "edges",
                        bytemuck::cast_slice(&mesh.edges),
                        wgpu::BufferUsages::INDEX,
                    ),
                    coarse: (!mesh.coarse.is_empty()).then(|| {
                        let indices = bytemuck::cast_slice(&mesh.coarse);
                        let buffer = init("coarse", indices, wgpu::BufferUsages::INDEX);
                        (buffer, mesh.coarse.len() as u32)
                    }),
                    n_triangles: mesh.triangles.len() as u32,
                    n_edges: mesh.edges.len() as u32,
                    faces: mesh.vertices.len() / 4,
                });
            }
        }
        let faces = self.mesh.as_ref().map_or(0, |m| m.faces);
        // Per-face data: (generation, its bytes, its number of 4-byte entries). Nothing is
        // read or copied unless the generation changed, so an idle frame costs O(1).
        let mut per_face = |slot: usize, data: Option<(u64, &[u8], usize)>, fill: u32| {
            // Values may also come four per face (smooth colours: one per corner).
            let fits = |n: usize| n == faces || (slot == 1 && n == 4 * faces);
            let g = match data {
                Some((g, _, n)) if fits(n) => g,
                // The fill for this face count (a new mesh gets a new one).
                _ => u64::MAX - 1 - faces as u64,
            };
            if self.generations[slot] == g {
                return None;
            }
            self.generations[slot] = g;
            rebind = true;
            Some(match data {
                Some((_, bytes, n)) if fits(n) => Gpu::storage_buffer(device, "per-face", bytes),
                _ => Gpu::storage_buffer(
                    device,
                    "per-face",
                    bytemuck::cast_slice(&vec![fill; faces]),
                ),
            })
        };
        fn entries(d: &Option<(u64, Arc<Vec<u32>>)>) -> Option<(u64, &[u8], usize)> {
            d.as_ref()
                .map(|(g, v)| (*g, bytemuck::cast_slice::<u32, u8>(&v[..]), v.len()))
        }
        let values = frame
            .values
            .as_ref()
            .map(|(g, v)| (*g, bytemuck::cast_slice::<f32, u8>(&v[..]), v.len()));
        if let Some(b) = per_face(1, values, f32::NAN.to_bits()) {
            self.values = b;
        }
        if let Some(b) = per_face(2, entries(&frame.flags), 0) {
            self.flags = b;
        }
        if let Some(b) = per_face(3, entries(&frame.rank), 0) {
            self.rank = b;
        }
        if let Some((g, lines)) = &frame.lines {
            if self.generations[4] != *g {
                self.generations[4] = *g;
                self.lines = (!lines.is_empty()).then(|| {
                    (
                        device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                            label: Some("lines"),
                            contents: bytemuck::cast_slice(lines),
                            usage: wgpu::BufferUsages::VERTEX,
                        }),
                        lines.len() as u32,
                    )
                });
            }
        } else {
            self.lines = None;
        }
        let (g, table) = &frame.colormap;
        if self.generations[5] != *g {
            self.generations[5] = *g;
            let rgba: Vec<u8> = table.iter().flat_map(|c| [c[0], c[1], c[2], 255]).collect();
            queue.write_texture(
                wgpu::TexelCopyTextureInfo {
                    texture: &self.cmap,
                    mip_level: 0,
                    origin: wgpu::Origin3d::ZERO,
                    aspect: wgpu::TextureAspect::All,
                },
                &rgba,
                wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(4 * TABLE_SIZE as u32),
                    rows_per_image: Some(1),
                },
                wgpu::Extent3d {
                    width: TABLE_SIZE as u32,
                    height: 1,
                    depth_or_array_layers: 1,
                },
            );
        }
        if rebind {
            let cmap_view = self.cmap.create_view(&Default::default());
            self.bind_group = Some(device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("scene"),
                layout: &self.layout,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: self.uniforms.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: self.values.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 2,
                        resource: self.flags.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 3,
                        resource: wgpu::BindingResource::TextureView(&cmap_view),
                    },
                    wgpu::BindGroupEntry {
                        binding: 4,
                        resource: self.rank.as_entire_binding(),
                    },
                ],
            }));
        }
        if self.target.as_ref().map(|t| t.size) != Some(frame.size) {
            self.target = Some(self.make_target(device, frame.size));
        }
    }

    fn make_target(&self, device: &wgpu::Device, size: [u32; 2]) -> Target {
        let extent = wgpu::Extent3d {
            width: size[0].max(1),
            height: size[1].max(1),
            depth_or_array_layers: 1,
        };
        let texture = |label, format, usage| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: extent,
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let colour = texture(
            "viewport colour",
            COLOUR_FORMAT,
            wgpu::TextureUsages::RENDER_ATTACHMENT
                | wgpu::TextureUsages::TEXTURE_BINDING
                | wgpu::TextureUsages::COPY_SRC,
        );
        let depth = texture(
            "viewport depth",
            DEPTH_FORMAT,
            wgpu::TextureUsages::RENDER_ATTACHMENT,
        );
        let colour_view = colour.create_view(&Default::default());
        let blit = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("blit"),
            layout: &self.blit_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&colour_view),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: self.blit_uniforms.as_entire_binding(),
                },
            ],
        });
        Target {
            size,
            colour,
            colour_view,
            depth_view: depth.create_view(&Default::default()),
            blit,
        }
    }

    /// Draws `frame` into the offscreen target.
    pub fn draw(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        frame: &Frame,
    ) {
        self.sync(device, queue, frame);
        let (Some(target), Some(bind_group)) = (&self.target, &self.bind_group) else {
            return;
        };
        let [r, g, b] = frame.background;
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("viewport"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &target.colour_view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color { r, g, b, a: 1.0 }),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &target.depth_view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_bind_group(0, bind_group, &[]);
        if let Some(mesh) = &self.mesh {
            pass.set_pipeline(&self.mesh_pipeline);
            pass.set_vertex_buffer(0, mesh.vertex.slice(..));
            let coarse = mesh.coarse.as_ref().filter(|_| frame.coarse);
            let (indices, n) = match coarse {
                Some((buffer, n)) => (buffer, *n),
                None => (&mesh.triangles, mesh.n_triangles),
            };
            pass.set_index_buffer(indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..n, 0, 0..1);
            if frame.show_edges && coarse.is_none() {
                pass.set_pipeline(&self.edge_pipeline);
                pass.set_index_buffer(mesh.edges.slice(..), wgpu::IndexFormat::Uint32);
                pass.draw_indexed(0..mesh.n_edges, 0, 0..1);
            }
        }
        if let Some((lines, n)) = &self.lines {
            pass.set_pipeline(&self.line_pipeline);
            pass.set_vertex_buffer(0, lines.slice(..));
            pass.draw(0..*n, 0..1);
        }
    }

    /// Draws `frame` and reads the result back as RGBA8 (sRGB) pixels, row by row.
    pub fn read_back(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        frame: &Frame,
    ) -> Result<Vec<u8>, String> {
        let mut encoder = device.create_command_encoder(&Default::default());
        self.draw(device, queue, &mut encoder, frame);
        let target = self.target.as_ref().ok_or("no target")?;
        let [w, h] = [target.size[0].max(1), target.size[1].max(1)];
        let row = (4 * w).div_ceil(256) * 256;
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("read back"),
            size: (row * h) as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &target.colour,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(row),
                    rows_per_image: Some(h),
                },
            },
            wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
        );
        queue.submit([encoder.finish()]);
        let slice = buffer.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        device
            .poll(wgpu::PollType::Wait {
                submission_index: None,
                timeout: Some(std::time::Duration::from_secs(30)),
            })
            .map_err(|e| e.to_string())?;
        rx.recv()
            .map_err(|e| e.to_string())?
            .map_err(|e| e.to_string())?;
        let data = slice.get_mapped_range().map_err(|e| e.to_string())?;
        let mut out = Vec::with_capacity((4 * w * h) as usize);
        for y in 0..h as usize {
            out.extend_from_slice(&data[y * row as usize..y * row as usize + 4 * w as usize]);
        }
        Ok(out)
    }
}
