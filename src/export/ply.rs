//! Binary little-endian PLY: the welded quad mesh (or the input polygons) with per-face
//! curvature, labels and colour.

use glam::DVec3;

use super::{Export, Metadata};

/// The PLY file: `vertex` (x, y, z as float) and `face` (vertex_indices as a uchar-counted
/// int list, then `curvature` R and `gaussian` K as float — NaN where undefined — n1, n2 as
/// int, and red, green, blue as uchar).
pub fn ply(e: &Export) -> Vec<u8> {
    let faces = &e.topology.faces;
    let labels: Vec<(i32, i32)> = e.labelling.cells.iter().map(|l| (l.n1, l.n2)).collect();
    write(
        &e.metadata,
        e.positions,
        faces.iter().map(|q| &q[..]),
        faces.len(),
        &e.curvature.faces.r,
        &e.curvature.faces.k,
        Some(&labels),
        &e.face_colours(),
    )
}

/// As [`ply`], on the input polygons, with R and K carried back to them (no labels: the
/// labelling lives on the quads).
pub fn ply_input_faces(
    e: &Export,
    soup: &crate::mesh::PolygonSoup,
    r: &[f64],
    k: &[f64],
) -> Vec<u8> {
    let colours: Vec<[u8; 3]> = r.iter().map(|&v| e.scale.colour(v)).collect();
    write(
        &e.metadata,
        &soup.positions,
        (0..soup.num_faces()).map(|f| soup.face(f)),
        soup.num_faces(),
        r,
        k,
        None,
        &colours,
    )
}

#[allow(clippy::too_many_arguments)]
fn write<'a>(
    metadata: &Metadata,
    positions: &[DVec3],
    faces: impl Iterator<Item = &'a [u32]> + Clone,
    num_faces: usize,
    r: &[f64],
    k: &[f64],
    labels: Option<&[(i32, i32)]>,
    colours: &[[u8; 3]],
) -> Vec<u8> {
    let mut out = Vec::with_capacity(64 * num_faces + 512);
    // A uchar counts the corners unless some face has more than 255.
    let wide = faces.clone().any(|c| c.len() > 255);
    let count_type = if wide { "int" } else { "uchar" };
    let label_properties = if labels.is_some() {
        "property int n1\nproperty int n2\n"
    } else {
        ""
    };
    let header = format!(
        "ply\nformat binary_little_endian 1.0\ncomment written by {} (method {}, colormap {}, range [{}, {}])\n\
         element vertex {}\nproperty float x\nproperty float y\nproperty float z\n\
         element face {}\nproperty list {count_type} int vertex_indices\nproperty float curvature\n\
         property float gaussian\n{label_properties}\
         property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n",
        metadata.program,
        metadata.method.name(),
        metadata.colormap,
        metadata.range[0],
        metadata.range[1],
        positions.len(),
        num_faces
    );
    out.extend_from_slice(header.as_bytes());
    for p in positions {
        for c in [p.x, p.y, p.z] {
            out.extend_from_slice(&(c as f32).to_le_bytes());
        }
    }
    for (f, corners) in faces.enumerate() {
        if wide {
            out.extend_from_slice(&(corners.len() as i32).to_le_bytes());
        } else {
            out.push(corners.len() as u8);
        }
        for &v in corners {
            out.extend_from_slice(&(v as i32).to_le_bytes());
        }
        out.extend_from_slice(&(r[f] as f32).to_le_bytes());
        out.extend_from_slice(&(k[f] as f32).to_le_bytes());
        if let Some(labels) = labels {
            out.extend_from_slice(&labels[f].0.to_le_bytes());
            out.extend_from_slice(&labels[f].1.to_le_bytes());
        }
        out.extend_from_slice(&colours[f]);
    }
    out
}
