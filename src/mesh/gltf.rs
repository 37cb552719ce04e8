//! glTF 2.0 (`.gltf` with embedded or side buffers, and binary `.glb`) reading with the
//! `gltf` crate. glTF holds triangles only; every triangle primitive of the default scene is
//! read with its node's world transform applied (in f64).

use std::path::Path;

use glam::{DMat4, DVec3};

use super::{weld_identical, MeshError, PolygonSoup, MAX_ELEMENTS};

/// Reads every triangle primitive (modes triangles, strip and fan) of the default scene
/// (or of the first scene; or every mesh, untransformed, when there is no scene). Vertices
/// with bitwise-identical positions are welded, since glTF splits vertices wherever a
/// normal or texture coordinate changes and the surface would otherwise fall apart.
pub fn read(path: &Path) -> Result<PolygonSoup, MeshError> {
    let bytes = std::fs::read(path).map_err(|cause| MeshError::Unreadable {
        path: path.to_path_buf(),
        cause,
    })?;
    read_bytes(path, &bytes)
}

/// As [`read`], from the file's contents; side buffers are looked up beside `path`.
pub fn read_bytes(path: &Path, bytes: &[u8]) -> Result<PolygonSoup, MeshError> {
    let invalid = |message: String| MeshError::Gltf {
        path: path.to_path_buf(),
        message,
    };
    // The glTF crate's validation indexes `accessors` with each POSITION attribute's index
    // unchecked: those indices are checked here first, then the file is validated. (The
    // catch stays as a last line of defence.)
    let parsed = std::panic::catch_unwind(|| {
        let raw = gltf::Gltf::from_slice_without_validation(bytes)?;
        let json = raw.document.into_json();
        Ok::<_, gltf::Error>((check_position_indices(&json), json, raw.blob))
    })
    .map_err(|_| invalid("an index points past the end of its array".to_string()))?;
    let strip = |e: gltf::Error| {
        let m = e.to_string();
        invalid(m.strip_prefix("invalid glTF: ").unwrap_or(&m).to_string())
    };
    let (positions_ok, json, blob) = parsed.map_err(strip)?;
    positions_ok.map_err(invalid)?;
    let document = std::panic::catch_unwind(|| gltf::Document::from_json(json))
        .map_err(|_| invalid("an index points past the end of its array".to_string()))?
        .map_err(strip)?;
    let gltf = gltf::Gltf { document, blob };
    let gltf::Gltf { document, blob } = gltf;
    let buffers = load_buffers(path, &document, blob)?;

    // The reader indexes into the buffers with the accessors' offsets; a hostile file must
    // give an error, never a panic.
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        collect(path, &document, &buffers)
    }));
    let mut soup = match result {
        Ok(r) => r?,
        Err(_) => return Err(invalid("an accessor points outside its buffer".to_string())),
    };
    let welded = weld_identical(&mut soup);
    if welded > 0 {
        soup.notes.push(format!(
            "welded {welded} vertices with identical positions (glTF splits vertices at normal/UV seams)"
        ));
    }
    Ok(soup)
}

/// The side files a `.gltf` at `path` refers to (buffers and images by relative URI), for
/// exports to stay off them; empty for anything else or a file that does not parse.
pub fn side_files(path: &Path) -> Vec<std::path::PathBuf> {
    let is_gltf = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("gltf"));
    let Some(json) = is_gltf
        .then(|| std::fs::read(path).ok())
        .flatten()
        .and_then(|b| serde_json::from_slice::<serde_json::Value>(&b).ok())
    else {
        return Vec::new();
    };
    let folder = path.parent().unwrap_or(Path::new("."));
    ["buffers", "images"]
        .iter()
        .filter_map(|key| json.get(key).and_then(|v| v.as_array()))
        .flatten()
        .filter_map(|item| item.get("uri").and_then(|u| u.as_str()))
        .filter(|uri| !uri.starts_with("data:"))
        .filter_map(percent_decode)
        .map(|name| folder.join(name))
        .collect()
}

/// The largest buffer a glTF may declare (4 GiB): checked before anything is read.
pub const MAX_BUFFER_BYTES: usize = 1 << 32;

/// Every buffer's bytes, read under rules a hostile file cannot get around: the GLB's own
/// binary chunk; `data:` URIs (base64); or a relative URI, percent-decoded (RFC 3986), that
/// names a regular file inside the glTF's own folder once `..` and symbolic links are
/// resolved — never an absolute path, another scheme, a device or a pipe. Each is checked
/// against its `byteLength` before it is read, and only that many bytes are read.
fn load_buffers(
    path: &Path,
    document: &gltf::Document,
    mut blob: Option<Vec<u8>>,
) -> Result<Vec<gltf::buffer::Data>, MeshError> {
    let invalid = |message: String| MeshError::Gltf {
        path: path.to_path_buf(),
        message,
    };
    let folder = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let mut out = Vec::new();
    for buffer in document.buffers() {
        let i = buffer.index();
        let length = buffer.length();
        if length > MAX_BUFFER_BYTES {
            return Err(invalid(format!(
                "buffer {i}: byteLength {length} is over the limit of {MAX_BUFFER_BYTES} bytes"
            )));
        }
        let mut data = match buffer.source() {
            gltf::buffer::Source::Bin => blob
                .take()
                .ok_or_else(|| invalid(format!("buffer {i}: no binary chunk to read")))?,
            gltf::buffer::Source::Uri(uri) if uri.starts_with("data:") => {
                let (_, payload) = uri
                    .split_once(";base64,")
                    .ok_or_else(|| invalid(format!("buffer {i}: a data URI that is not base64")))?;
                if payload.len() > 4 * (MAX_BUFFER_BYTES / 3) + 8 {
                    return Err(invalid(format!("buffer {i}: the data URI is too long")));
                }
                decode_base64(payload).ok_or_else(|| {
                    invalid(format!("buffer {i}: the data URI is not valid base64"))
                })?
            }
            gltf::buffer::Source::Uri(uri) => read_side_buffer(folder, uri, length)
                .map_err(|m| invalid(format!("buffer {i}: {m}")))?,
        };
        if data.len() < length {
            return Err(invalid(format!(
                "buffer {i}: holds {} bytes, expected byteLength {length}",
                data.len()
            )));
        }
        while data.len() % 4 != 0 {
            data.push(0);
        }
        out.push(gltf::buffer::Data(data));
    }
    Ok(out)
}

/// `uri` percent-decoded (RFC 3986): `%XX` to its byte; `None` for a malformed escape or
/// bytes that are not UTF-8.
fn percent_decode(uri: &str) -> Option<String> {
    let b = uri.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = std::str::from_utf8(b.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

/// The side buffer `uri` names, read from `folder` (see [`load_buffers`] for the rules).
fn read_side_buffer(folder: &Path, uri: &str, length: usize) -> Result<Vec<u8>, String> {
    use std::io::Read;
    let name = percent_decode(uri).ok_or_else(|| format!("the URI {uri:?} is not valid"))?;
    let scheme = name
        .split_once(':')
        .is_some_and(|(s, _)| !s.is_empty() && !s.contains('/'));
    let relative = Path::new(&name);
    if scheme || relative.is_absolute() || name.starts_with('\\') {
        return Err(format!(
            "the URI {uri:?} is not a relative path inside the glTF's folder"
        ));
    }
    let joined = folder.join(relative);
    let outside = || format!("the URI {uri:?} points outside the glTF's folder");
    let real_folder = std::fs::canonicalize(folder)
        .map_err(|e| format!("cannot read {}: {e}", folder.display()))?;
    let real = std::fs::canonicalize(&joined)
        .map_err(|e| format!("cannot read {}: {e}", joined.display()))?;
    if !real.starts_with(&real_folder) {
        return Err(outside());
    }
    let meta =
        std::fs::metadata(&real).map_err(|e| format!("cannot read {}: {e}", joined.display()))?;
    if !meta.is_file() {
        return Err(format!("{} is not a regular file", joined.display()));
    }
    if (meta.len() as u128) < length as u128 {
        return Err(format!(
            "{} holds {} bytes, expected byteLength {length}",
            joined.display(),
            meta.len()
        ));
    }
    let file =
        std::fs::File::open(&real).map_err(|e| format!("cannot read {}: {e}", joined.display()))?;
    let mut data = Vec::with_capacity(length);
    file.take(length as u64)
        .read_to_end(&mut data)
        .map_err(|e| format!("cannot read {}: {e}", joined.display()))?;
    Ok(data)
}

/// Standard base64 (with or without padding); `None` on a character outside the alphabet.
fn decode_base64(s: &str) -> Option<Vec<u8>> {
    let value = |c: u8| -> Option<u32> {
        Some(match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' | b'-' => 62,
            b'/' | b'_' => 63,
            _ => return None,
        } as u32)
    };
    let bytes: Vec<u8> = s
        .bytes()
        .filter(|&c| c != b'=' && !c.is_ascii_whitespace())
        .collect();
    let mut out = Vec::with_capacity(bytes.len() / 4 * 3 + 3);
    for chunk in bytes.chunks(4) {
        let mut acc = 0u32;
        for (k, &c) in chunk.iter().enumerate() {
            acc |= value(c)? << (18 - 6 * k);
        }
        let n = match chunk.len() {
            4 => 3,
            3 => 2,
            2 => 1,
            _ => return None,
        };
        for k in 0..n {
            out.push((acc >> (16 - 8 * k)) as u8);
        }
    }
    Some(out)
}

/// The most node instances a scene may expand to.
pub const MAX_INSTANCES: u128 = 1_000_000;

/// What expanding `roots` would instance — (node visits, vertices), each node counted once
/// per path from a root, in saturating u128 — computed once per node (memoised), so a node
/// graph that lists its children many times (a DAG: 2⁴⁰ paths from 40 nodes) is measured
/// before anything is expanded. `Err(node)` names a node that is its own ancestor.
fn instances(
    document: &gltf::Document,
    roots: impl Iterator<Item = usize>,
) -> Result<(u128, u128), usize> {
    let nodes: Vec<gltf::Node> = document.nodes().collect();
    let own_vertices = |n: &gltf::Node| -> u128 {
        n.mesh().map_or(0, |m| {
            m.primitives()
                .filter_map(|p| p.get(&gltf::Semantic::Positions).map(|a| a.count() as u128))
                .sum()
        })
    };
    // 0 unvisited, 1 on the path, 2 done.
    let mut state = vec![0u8; nodes.len()];
    let mut memo = vec![(0u128, 0u128); nodes.len()];
    let mut total = (0u128, 0u128);
    for root in roots {
        let mut stack: Vec<(usize, bool)> = vec![(root, false)];
        while let Some((n, children_done)) = stack.pop() {
            if n >= nodes.len() {
                continue;
            }
            if children_done {
                let mut m = (1u128, own_vertices(&nodes[n]));
                for c in nodes[n].children() {
                    let (v, w) = memo[c.index()];
                    m = (m.0.saturating_add(v), m.1.saturating_add(w));
                }
                memo[n] = m;
                state[n] = 2;
                continue;
            }
            match state[n] {
                2 => continue,
                1 => return Err(n),
                _ => {}
            }
            state[n] = 1;
            stack.push((n, true));
            for c in nodes[n].children() {
                match state[c.index()] {
                    1 => return Err(c.index()),
                    0 => stack.push((c.index(), false)),
                    _ => {}
                }
            }
        }
        let (v, w) = memo[root.min(nodes.len().saturating_sub(1))];
        total = (total.0.saturating_add(v), total.1.saturating_add(w));
    }
    Ok(total)
}

fn collect(
    path: &Path,
    document: &gltf::Document,
    buffers: &[gltf::buffer::Data],
) -> Result<PolygonSoup, MeshError> {
    let mut soup = PolygonSoup::new();
    let mut skipped = 0usize;
    let scene = document
        .default_scene()
        .or_else(|| document.scenes().next());
    match scene {
        Some(scene) => {
            let invalid = |message: String| MeshError::Gltf {
                path: path.to_path_buf(),
                message,
            };
            match instances(document, scene.nodes().map(|n| n.index())) {
                Err(n) => {
                    return Err(invalid(format!(
                    "node {n} is its own ancestor: the node hierarchy has a cycle, expected a tree"
                )))
                }
                Ok((visits, vertices)) => {
                    // (Within one instance per node, each accessor's own check says more.)
                    let repeated = visits > document.nodes().count() as u128;
                    if visits > MAX_INSTANCES || (repeated && vertices > MAX_ELEMENTS as u128) {
                        return Err(invalid(format!(
                            "the scene instances its nodes {visits} times with {vertices} \
                             vertices in all, over the limits of {MAX_INSTANCES} instances and \
                             {MAX_ELEMENTS} vertices"
                        )));
                    }
                }
            }
            let mut stack: Vec<(gltf::Node, DMat4, usize)> =
                scene.nodes().map(|n| (n, DMat4::IDENTITY, 0)).collect();
            let nodes = document.nodes().count();
            while let Some((node, parent, depth)) = stack.pop() {
                // Deeper than there are nodes: some node is its own ancestor.
                if depth > nodes {
                    return Err(MeshError::Gltf {
                        path: path.to_path_buf(),
                        message: format!(
                            "node {} is its own ancestor: the node hierarchy has a cycle, expected a tree",
                            node.index()
                        ),
                    });
                }
                let local = node.transform().matrix();
                let local = DMat4::from_cols_array_2d(&local.map(|c| c.map(f64::from)));
                let world = parent * local;
                if let Some(mesh) = node.mesh() {
                    add_mesh(path, &mut soup, &mesh, &world, buffers, &mut skipped)?;
                }
                stack.extend(node.children().map(|c| (c, world, depth + 1)));
            }
        }
        None => {
            for mesh in document.meshes() {
                add_mesh(
                    path,
                    &mut soup,
                    &mesh,
                    &DMat4::IDENTITY,
                    buffers,
                    &mut skipped,
                )?;
            }
        }
    }
    if skipped > 0 {
        soup.notes.push(format!(
            "skipped {skipped} primitives that are points or lines, not triangles"
        ));
    }
    Ok(soup)
}

/// Every primitive's POSITION accessor exists (the glTF crate's validation assumes so).
fn check_position_indices(json: &gltf::json::Root) -> Result<(), String> {
    let count = json.accessors.len();
    for (m, mesh) in json.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            let position = primitive
                .attributes
                .get(&gltf::json::validation::Checked::Valid(
                    gltf::json::mesh::Semantic::Positions,
                ));
            if let Some(i) = position.map(|i| i.value()).filter(|&i| i >= count) {
                return Err(format!(
                    "mesh {m} primitive {p}: POSITION is accessor {i}, but the file has \
                     {count} accessors (expected 0..{count})"
                ));
            }
        }
    }
    Ok(())
}

/// What a primitive reads an accessor as.
#[derive(Clone, Copy, PartialEq)]
enum Role {
    Positions,
    Indices,
}

/// An accessor must have the type its role needs (POSITION: VEC3 of float; indices: SCALAR
/// of unsigned byte, short or int, in a view without a byte stride), a stride no shorter
/// than its element, and its elements must lie inside its buffer view, and the view inside
/// its buffer: a file claiming 10⁹ vertices in a 36-byte buffer fails here, before anything
/// is read.
fn check_accessor(
    path: &Path,
    accessor: &gltf::Accessor,
    buffers: &[gltf::buffer::Data],
    role: Role,
) -> Result<(), MeshError> {
    use gltf::accessor::{DataType, Dimensions};
    let invalid = |message: String| MeshError::Gltf {
        path: path.to_path_buf(),
        message: format!("accessor {}: {message}", accessor.index()),
    };
    let (dims, kind) = (accessor.dimensions(), accessor.data_type());
    match role {
        Role::Positions if dims != Dimensions::Vec3 || kind != DataType::F32 => {
            return Err(invalid(format!(
                "POSITION is {dims:?} of {kind:?}, expected VEC3 of FLOAT"
            )));
        }
        Role::Indices
            if dims != Dimensions::Scalar
                || !matches!(kind, DataType::U8 | DataType::U16 | DataType::U32) =>
        {
            return Err(invalid(format!(
                "indices are {dims:?} of {kind:?}, expected SCALAR of UNSIGNED_BYTE, \
                 UNSIGNED_SHORT or UNSIGNED_INT"
            )));
        }
        _ => {}
    }
    if accessor.normalized() {
        return Err(invalid(format!(
            "is normalized, expected plain {} values",
            if role == Role::Positions {
                "float"
            } else {
                "index"
            }
        )));
    }
    let Some(view) = accessor.view() else {
        return Err(invalid(
            "has no buffer view (sparse-only accessors are not read)".into(),
        ));
    };
    if accessor.sparse().is_some() {
        return Err(invalid("is sparse, which is not read".into()));
    }
    let element = accessor.size() as u64;
    if let Some(s) = view.stride() {
        if role == Role::Indices {
            return Err(invalid(format!(
                "buffer view {} has a byte stride ({s}), which index data must not have",
                view.index()
            )));
        }
        if (s as u64) < element {
            return Err(invalid(format!(
                "buffer view {} has a byte stride of {s}, shorter than the {element}-byte \
                 element, expected at least {element}",
                view.index()
            )));
        }
    }
    let stride = view.stride().map_or(element, |s| s as u64);
    let count = accessor.count() as u64;
    let needed = accessor.offset() as u64
        + count.saturating_sub(1).saturating_mul(stride)
        + if count > 0 { element } else { 0 };
    if needed > view.length() as u64 {
        return Err(invalid(format!(
            "claims {count} elements ({needed} bytes) but buffer view {} holds {} bytes",
            view.index(),
            view.length()
        )));
    }
    let buffer_len = buffers.get(view.buffer().index()).map_or(0, |b| b.0.len()) as u64;
    if view.offset() as u64 + view.length() as u64 > buffer_len {
        return Err(invalid(format!(
            "buffer view {} ends at byte {}, past the end of buffer {} ({buffer_len} bytes)",
            view.index(),
            view.offset() + view.length(),
            view.buffer().index()
        )));
    }
    Ok(())
}

fn add_mesh(
    path: &Path,
    soup: &mut PolygonSoup,
    mesh: &gltf::Mesh,
    world: &DMat4,
    buffers: &[gltf::buffer::Data],
    skipped: &mut usize,
) -> Result<(), MeshError> {
    use gltf::mesh::Mode;
    // A mirroring transform turns the winding inside out; flip it back.
    let mirrored = world.determinant() < 0.0;
    for primitive in mesh.primitives() {
        let mode = primitive.mode();
        if !matches!(
            mode,
            Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
        ) {
            *skipped += 1;
            continue;
        }
        if let Some(accessor) = primitive.get(&gltf::Semantic::Positions) {
            check_accessor(path, &accessor, buffers, Role::Positions)?;
        }
        if let Some(accessor) = primitive.indices() {
            check_accessor(path, &accessor, buffers, Role::Indices)?;
        }
        let reader = primitive.reader(|b| buffers.get(b.index()).map(|d| &d.0[..]));
        let Some(positions) = reader.read_positions() else {
            return Err(MeshError::Gltf {
                path: path.to_path_buf(),
                message: format!(
                    "mesh {} primitive {}: no readable POSITION attribute, expected vertex positions",
                    mesh.index(),
                    primitive.index()
                ),
            });
        };
        let base = soup.positions.len();
        let count = positions.len();
        if base + count > MAX_ELEMENTS {
            return Err(MeshError::TooLarge {
                path: path.to_path_buf(),
                what: "vertex",
                count: base + count,
                limit: MAX_ELEMENTS,
            });
        }
        soup.positions
            .extend(positions.map(|p| {
                world.transform_point3(DVec3::new(p[0].into(), p[1].into(), p[2].into()))
            }));
        let indices: Vec<u32> = match reader.read_indices() {
            Some(ix) => ix.into_u32().collect(),
            None => (0..count as u32).collect(),
        };
        let mut push = |a: u32, b: u32, c: u32| {
            let [a, b, c] = [a, b, c].map(|i| (base as u32).saturating_add(i));
            if mirrored {
                soup.push_face(&[a, c, b]);
            } else {
                soup.push_face(&[a, b, c]);
            }
        };
        match mode {
            Mode::Triangles => {
                for t in indices.chunks_exact(3) {
                    push(t[0], t[1], t[2]);
                }
            }
            Mode::TriangleStrip => {
                for i in 2..indices.len() {
                    let (a, b, c) = (indices[i - 2], indices[i - 1], indices[i]);
                    if i.is_multiple_of(2) {
                        push(a, b, c);
                    } else {
                        push(b, a, c);
                    }
                }
            }
            _ => {
                for i in 2..indices.len() {
                    push(indices[0], indices[i - 1], indices[i]);
                }
            }
        }
    }
    Ok(())
}
