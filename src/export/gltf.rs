//! Coloured glTF 2.0 / GLB. Per-face colours need vertices of their own: each quad has its
//! four vertices (shared by its two indexed triangles, by no other quad), so nothing bleeds
//! across faces. 264 bytes per quad (was 360 with six vertices per quad): 4 × 60 bytes of
//! attributes and 6 indices. Positions stay f32 (KHR_mesh_quantization's 16-bit positions
//! would cost the precision the values are computed at).
//!
//! glTF is Y-up: a Z-up source (built-in surfaces, height fields) is turned by
//! (x, y, z) → (x, z, −y) — a rotation, so windings and handedness are kept — and the
//! extras say so (`source_up`).
//!
//! Attributes: `POSITION`, `NORMAL` (flat, the quad's), `COLOR_0` (linear RGB floats — the
//! viewer's sRGB colours converted, so a renderer that encodes to sRGB shows the same
//! colours), and application attributes `_CURVATURE` (R), `_GAUSSIAN` (K), `_N1`, `_N2`,
//! `_FACE` (face index) and `_DEFINED` (1, or 0 where R and K are undefined — glTF floats
//! may not be NaN, so undefined values are written as 0 and flagged here). All are FLOAT;
//! `_FACE` is exact up to 2^24 faces.

use glam::DVec3;
use serde_json::{json, Value};

use super::Export;
use crate::colour::srgb_to_linear;

const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;
const FLOAT: u32 = 5126;
const UNSIGNED_SHORT: u32 = 5123;
const UNSIGNED_INT: u32 = 5125;

struct Attributes {
    position: Vec<[f32; 3]>,
    normal: Vec<[f32; 3]>,
    colour: Vec<[f32; 3]>,
    scalars: Vec<(&'static str, Vec<f32>)>,
}

/// Z-up to Y-up: (x, y, z) → (x, z, −y).
fn y_up(p: DVec3) -> DVec3 {
    DVec3::new(p.x, p.z, -p.y)
}

fn attributes(e: &Export) -> Attributes {
    let faces = &e.topology.faces;
    let n = faces.len() * 4;
    let turn = |p: DVec3| if e.metadata.z_up() { y_up(p) } else { p };
    let colours = e.face_colours();
    let mut a = Attributes {
        position: Vec::with_capacity(n),
        normal: Vec::with_capacity(n),
        colour: Vec::with_capacity(n),
        scalars: ["_CURVATURE", "_GAUSSIAN", "_N1", "_N2", "_FACE", "_DEFINED"]
            .into_iter()
            .map(|name| (name, Vec::with_capacity(n)))
            .collect(),
    };
    let c = &e.curvature.faces;
    for (f, q) in faces.iter().enumerate() {
        let p = q.map(|v| turn(e.positions[v as usize]));
        let normal = crate::geometry::quad_normal(&p)
            .try_normalize()
            .unwrap_or(DVec3::Y);
        let colour = colours[f].map(srgb_to_linear);
        let defined = c.undefined[f].is_none() && c.r[f].is_finite();
        let l = e.labelling.cells[f];
        let values = [
            if defined { c.r[f] as f32 } else { 0.0 },
            if defined { c.k[f] as f32 } else { 0.0 },
            l.n1 as f32,
            l.n2 as f32,
            f as f32,
            if defined { 1.0 } else { 0.0 },
        ];
        for corner in p {
            a.position.push(corner.as_vec3().to_array());
            a.normal.push(normal.as_vec3().to_array());
            a.colour.push(colour);
            for (k, (_, v)) in a.scalars.iter_mut().enumerate() {
                v.push(values[k]);
            }
        }
    }
    a
}

/// The glTF JSON and its binary buffer; `uri` names a side buffer file (None for GLB).
fn build(e: &Export, uri: Option<&str>) -> (Value, Vec<u8>) {
    // (An embedded buffer is set by `gltf_embedded` after the fact.)
    let a = attributes(e);
    let count = a.position.len();
    let mut bin: Vec<u8> = Vec::new();
    let mut views = Vec::new();
    let mut accessors = Vec::new();
    let mut add = |bytes: &[u8], kind: &str, extra: Option<(Value, Value)>| -> usize {
        let offset = bin.len();
        bin.extend_from_slice(bytes);
        while !bin.len().is_multiple_of(4) {
            bin.push(0);
        }
        views.push(json!({
            "buffer": 0, "byteOffset": offset, "byteLength": bytes.len(), "target": ARRAY_BUFFER
        }));
        let mut acc = json!({
            "bufferView": views.len() - 1, "componentType": FLOAT, "count": count, "type": kind
        });
        if let Some((min, max)) = extra {
            acc["min"] = min;
            acc["max"] = max;
        }
        accessors.push(acc);
        accessors.len() - 1
    };
    let vec3_bytes = |v: &[[f32; 3]]| -> Vec<u8> {
        v.iter()
            .flat_map(|p| p.iter().flat_map(|c| c.to_le_bytes()))
            .collect()
    };
    let (mut lo, mut hi) = ([f32::MAX; 3], [f32::MIN; 3]);
    for p in &a.position {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    // Two triangles per quad over its four vertices: (0, 1, 2), (0, 2, 3).
    let quads = e.topology.faces.len();
    let index = |f: usize| [0, 1, 2, 0, 2, 3].map(|k| (4 * f + k) as u32);
    let (index_bytes, index_type): (Vec<u8>, u32) = if 4 * quads <= 1 << 16 {
        (
            (0..quads)
                .flat_map(|f| index(f).into_iter().flat_map(|i| (i as u16).to_le_bytes()))
                .collect(),
            UNSIGNED_SHORT,
        )
    } else {
        (
            (0..quads)
                .flat_map(|f| index(f).into_iter().flat_map(|i| i.to_le_bytes()))
                .collect(),
            UNSIGNED_INT,
        )
    };
    let mut attrs = serde_json::Map::new();
    let pos = add(
        &vec3_bytes(&a.position),
        "VEC3",
        Some((json!(lo), json!(hi))),
    );
    attrs.insert("POSITION".into(), json!(pos));
    let nor = add(&vec3_bytes(&a.normal), "VEC3", None);
    attrs.insert("NORMAL".into(), json!(nor));
    let col = add(&vec3_bytes(&a.colour), "VEC3", None);
    attrs.insert("COLOR_0".into(), json!(col));
    for (name, values) in &a.scalars {
        let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        let i = add(&bytes, "SCALAR", None);
        attrs.insert((*name).into(), json!(i));
    }
    let offset = bin.len();
    bin.extend_from_slice(&index_bytes);
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    views.push(json!({
        "buffer": 0, "byteOffset": offset, "byteLength": index_bytes.len(),
        "target": ELEMENT_ARRAY_BUFFER
    }));
    accessors.push(json!({
        "bufferView": views.len() - 1, "componentType": index_type, "count": 6 * quads,
        "type": "SCALAR"
    }));
    let indices = accessors.len() - 1;
    let extras = serde_json::to_value(&e.metadata).unwrap_or(Value::Null);
    let mut mesh_extras = extras.clone();
    mesh_extras["undefined_faces"] =
        json!("_DEFINED = 0 and _CURVATURE = _GAUSSIAN = 0 where the method gives no value");
    mesh_extras["units"] =
        json!("_CURVATURE (R = 2K) and _GAUSSIAN (K) in 1/length², lengths in the file's units");
    let mut buffer = json!({ "byteLength": bin.len() });
    if let Some(uri) = uri {
        buffer["uri"] = json!(uri);
    }
    let doc = json!({
        "asset": {
            "version": "2.0",
            "generator": e.metadata.program,
            "extras": extras,
        },
        "scene": 0,
        "scenes": [{ "nodes": [0] }],
        "nodes": [{ "mesh": 0, "name": "surface" }],
        "meshes": [{
            "name": "surface",
            "primitives": [{ "attributes": attrs, "indices": indices, "mode": 4, "material": 0 }],
            "extras": mesh_extras,
        }],
        "materials": [{
            "name": "vertex colours",
            "pbrMetallicRoughness": { "baseColorFactor": [1.0, 1.0, 1.0, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.9 },
            "doubleSided": true,
        }],
        "buffers": [buffer],
        "bufferViews": views,
        "accessors": accessors,
    });
    (doc, bin)
}

/// Binary glTF (GLB): the JSON chunk and the BIN chunk in one file.
pub fn glb(e: &Export) -> Vec<u8> {
    let (doc, mut bin) = build(e, None);
    let mut json = serde_json::to_vec(&doc).unwrap_or_default();
    while !json.len().is_multiple_of(4) {
        json.push(b' ');
    }
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    out
}

/// `.gltf` JSON with the buffer embedded as a base64 data URI (one self-contained file).
pub fn gltf_embedded(e: &Export) -> String {
    let (mut doc, bin) = build(e, None);
    doc["buffers"][0]["uri"] = json!(format!(
        "data:application/octet-stream;base64,{}",
        base64(&bin)
    ));
    serde_json::to_string(&doc).unwrap_or_default()
}

/// Standard base64 (RFC 4648) with padding.
fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (b[0] as u32) << 16 | (b[1] as u32) << 8 | b[2] as u32;
        for i in 0..4 {
            if i <= chunk.len() {
                out.push(ALPHABET[(n >> (18 - 6 * i) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// `.gltf` JSON referring to a side buffer file named `bin_uri`, and that buffer.
pub fn gltf_with_side_buffer(e: &Export, bin_uri: &str) -> (String, Vec<u8>) {
    let (doc, bin) = build(e, Some(bin_uri));
    (serde_json::to_string_pretty(&doc).unwrap_or_default(), bin)
}
