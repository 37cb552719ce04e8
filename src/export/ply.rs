//! Binary little-endian PLY: the welded quad mesh with per-face curvature, labels and colour.

use super::Export;

/// The PLY file: `vertex` (x, y, z as float) and `face` (vertex_indices as a uchar-counted
/// int list, then `curvature` R and `gaussian` K as float — NaN where undefined — n1, n2 as
/// int, and red, green, blue as uchar).
pub fn ply(e: &Export) -> Vec<u8> {
    let faces = &e.topology.faces;
    let colours = e.face_colours();
    let mut out = Vec::with_capacity(64 * faces.len() + 512);
    let header = format!(
        "ply\nformat binary_little_endian 1.0\ncomment written by {} (method {}, colormap {}, range [{}, {}])\n\
         element vertex {}\nproperty float x\nproperty float y\nproperty float z\n\
         element face {}\nproperty list uchar int vertex_indices\nproperty float curvature\n\
         property float gaussian\nproperty int n1\nproperty int n2\n\
         property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n",
        e.metadata.program,
        e.metadata.method.name(),
        e.metadata.colormap,
        e.metadata.range[0],
        e.metadata.range[1],
        e.positions.len(),
        faces.len()
    );
    out.extend_from_slice(header.as_bytes());
    for p in e.positions {
        for c in [p.x, p.y, p.z] {
            out.extend_from_slice(&(c as f32).to_le_bytes());
        }
    }
    for (f, q) in faces.iter().enumerate() {
        out.push(4);
        for &v in q {
            out.extend_from_slice(&(v as i32).to_le_bytes());
        }
        out.extend_from_slice(&(e.curvature.faces.r[f] as f32).to_le_bytes());
        out.extend_from_slice(&(e.curvature.faces.k[f] as f32).to_le_bytes());
        let l = e.labelling.cells[f];
        out.extend_from_slice(&l.n1.to_le_bytes());
        out.extend_from_slice(&l.n2.to_le_bytes());
        out.extend_from_slice(&colours[f]);
    }
    out
}
