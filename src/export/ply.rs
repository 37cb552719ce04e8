//! Binary little-endian PLY: the welded quad mesh (or the input polygons) with per-face
//! curvature, labels and colour.

use glam::DVec3;

use super::{Export, Metadata};

/// The PLY file: `vertex` (x, y, z as float, then — for the vertex-based methods —
/// `curvature` R_v = 2K_v and `gaussian` K_v as float, NaN on the boundary) and `face`
/// (vertex_indices as a uchar-counted int list, then `curvature` R and `gaussian` K as
/// float — NaN where undefined — n1, n2 as int, and red, green, blue as uchar).
pub fn ply(e: &Export) -> Vec<u8> {
    let faces = &e.topology.faces;
    let labels: Vec<(i32, i32)> = e.labelling.cells.iter().map(|l| (l.n1, l.n2)).collect();
    write(
        &e.metadata,
        e.positions,
        vertex_k(e, e.positions.len()),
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
        vertex_k(e, soup.positions.len()),
        (0..soup.num_faces()).map(|f| soup.face(f)),
        soup.num_faces(),
        r,
        k,
        None,
        &colours,
    )
}

/// The method's K_v for the first `n` vertices (the input's own vertices come first in the
/// quad mesh), when it has per-vertex values.
fn vertex_k<'a>(e: &'a Export, n: usize) -> Option<&'a [f64]> {
    let k = &e.curvature.vertices.as_ref()?.k;
    (k.len() >= n).then(|| &k[..n])
}

#[allow(clippy::too_many_arguments)]
fn write<'a>(
    metadata: &Metadata,
    positions: &[DVec3],
    vertex_k: Option<&[f64]>,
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
    let vertex_properties = if vertex_k.is_some() {
        "property float curvature\nproperty float gaussian\n"
    } else {
        ""
    };
    let header = format!(
        "ply\nformat binary_little_endian 1.0\ncomment written by {} (method {}, colormap {}, range of R [{}, {}])\n\
         element vertex {}\nproperty float x\nproperty float y\nproperty float z\n{vertex_properties}\
         element face {}\nproperty list {count_type} int vertex_indices\nproperty float curvature\n\
         property float gaussian\n{label_properties}\
         property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n",
        metadata.program,
        metadata.method.name(),
        metadata.colormap,
        metadata.colour_range[0],
        metadata.colour_range[1],
        positions.len(),
        num_faces
    );
    out.extend_from_slice(header.as_bytes());
    for (v, p) in positions.iter().enumerate() {
        for c in [p.x, p.y, p.z] {
            out.extend_from_slice(&(c as f32).to_le_bytes());
        }
        if let Some(k) = vertex_k {
            out.extend_from_slice(&((2.0 * k[v]) as f32).to_le_bytes());
            out.extend_from_slice(&(k[v] as f32).to_le_bytes());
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
