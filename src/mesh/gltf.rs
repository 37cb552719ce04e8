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
    // The glTF crate's validation can index out of bounds on hostile files (an accessor
    // index past the end of `accessors`): a panic there is an invalid file, not a crash.
    let parsed = std::panic::catch_unwind(|| gltf::Gltf::from_slice(bytes))
        .map_err(|_| invalid("an index points past the end of its array".to_string()))?;
    let gltf = parsed.map_err(|e| invalid(e.to_string()))?;
    let base = path.parent();
    let gltf::Gltf { document, blob } = gltf;
    // Name a side buffer that is missing (the glTF crate's error does not).
    for buffer in document.buffers() {
        if let gltf::buffer::Source::Uri(uri) = buffer.source() {
            if !uri.starts_with("data:") {
                let file = base.unwrap_or(Path::new(".")).join(uri);
                if let Err(e) = std::fs::metadata(&file) {
                    return Err(invalid(format!(
                        "buffer {}: cannot read {}: {e}",
                        buffer.index(),
                        file.display()
                    )));
                }
            }
        }
    }
    let buffers =
        gltf::import_buffers(&document, base, blob).map_err(|e| invalid(e.to_string()))?;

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

/// An accessor's elements must lie inside its buffer view, and the view inside its buffer:
/// a file claiming 10⁹ vertices in a 36-byte buffer fails here, before anything is read.
fn check_accessor(
    path: &Path,
    accessor: &gltf::Accessor,
    buffers: &[gltf::buffer::Data],
) -> Result<(), MeshError> {
    let invalid = |message: String| MeshError::Gltf {
        path: path.to_path_buf(),
        message: format!("accessor {}: {message}", accessor.index()),
    };
    let Some(view) = accessor.view() else {
        return Err(invalid(
            "has no buffer view (sparse-only accessors are not read)".into(),
        ));
    };
    let element = accessor.size() as u64;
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
        let accessors = primitive
            .get(&gltf::Semantic::Positions)
            .into_iter()
            .chain(primitive.indices());
        for accessor in accessors {
            check_accessor(path, &accessor, buffers)?;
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
