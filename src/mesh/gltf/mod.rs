//! glTF 2.0 (`.gltf` with embedded or side buffers, and binary `.glb`) reading with the
//! `gltf` crate. glTF holds triangles only; every triangle primitive of the default scene is
//! read with its node's world transform applied (in f64).

use std::borrow::Cow;
use std::path::Path;

use glam::{DMat4, DVec3};
use rayon::prelude::*;

mod accessor;
mod buffers;
mod glb;

use super::{weld_identical, MeshError, PolygonSoup, MAX_ELEMENTS};
use accessor::{check_accessor, check_position_indices, Column, Role};
use buffers::load_buffers;
pub use buffers::{side_files, MAX_BUFFER_BYTES};
pub(crate) use glb::read_in_part;

/// Reads every triangle primitive (modes triangles, strip and fan) of the default scene
/// (or of the first scene; or every mesh, untransformed, when there is no scene). Vertices
/// with bitwise-identical positions are welded, since glTF splits vertices wherever a
/// normal or texture coordinate changes and the surface would otherwise fall apart.
pub fn read(path: &Path) -> Result<PolygonSoup, MeshError> {
    read_bytes(path, &crate::mesh::read::whole_file(path)?)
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
        // A GLB's binary chunk is borrowed from `bytes`, not copied (the glTF crate's own
        // GLB reading copies it).
        let (json, blob) = if bytes.starts_with(b"glTF") {
            let glb = gltf::Glb::from_slice(bytes)?;
            (glb.json, glb.bin)
        } else {
            (Cow::Borrowed(bytes), None)
        };
        let json: gltf::json::Root =
            gltf::json::deserialize::from_slice(&json).map_err(gltf::Error::Deserialize)?;
        Ok::<_, gltf::Error>((check_position_indices(&json), json, blob))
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
    buffers: &[Cow<[u8]>],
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

fn add_mesh(
    path: &Path,
    soup: &mut PolygonSoup,
    mesh: &gltf::Mesh,
    world: &DMat4,
    buffers: &[Cow<[u8]>],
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
        let positions = primitive
            .get(&gltf::Semantic::Positions)
            .and_then(|a| Column::of(&a, buffers));
        let Some(positions) = positions else {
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
        let count = positions.count;
        if base + count > MAX_ELEMENTS {
            return Err(MeshError::TooLarge {
                path: path.to_path_buf(),
                what: "vertex",
                count: base + count,
                limit: MAX_ELEMENTS,
            });
        }
        soup.positions
            .par_extend((0..count).into_par_iter().map(|i| {
                let p = positions.at(i);
                let x =
                    |k: usize| f64::from(f32::from_le_bytes([p[k], p[k + 1], p[k + 2], p[k + 3]]));
                world.transform_point3(DVec3::new(x(0), x(4), x(8)))
            }));
        // The corners, as the file lists them (an unindexed primitive lists its vertices).
        let indices = match primitive.indices() {
            Some(a) => Column::of(&a, buffers).unwrap_or(Column::EMPTY),
            None => Column {
                size: 0,
                ..positions
            },
        };
        let corner = |k: usize| (base as u32).saturating_add(indices.index(k));
        let triangles = match mode {
            Mode::Triangles => indices.count / 3,
            _ => indices.count.saturating_sub(2),
        };
        let faces = soup.num_faces() + triangles;
        if faces > MAX_ELEMENTS {
            return Err(MeshError::TooLarge {
                path: path.to_path_buf(),
                what: "face",
                count: faces,
                limit: MAX_ELEMENTS,
            });
        }
        if mode == Mode::Triangles {
            // Each triangle's corners, in parallel: (a, b, c), or (a, c, b) when mirrored.
            let order = if mirrored { [0, 2, 1] } else { [0, 1, 2] };
            let start = soup.face_indices.len() as u32;
            soup.face_indices.par_extend(
                (0..3 * triangles)
                    .into_par_iter()
                    .map(|k| corner(k - k % 3 + order[k % 3])),
            );
            soup.face_offsets.par_extend(
                (1..=triangles as u32)
                    .into_par_iter()
                    .map(|t| start + 3 * t),
            );
            continue;
        }
        let mut push = |a: u32, b: u32, c: u32| {
            if mirrored {
                soup.push_face(&[a, c, b]);
            } else {
                soup.push_face(&[a, b, c]);
            }
        };
        for i in 2..indices.count {
            let (a, b, c) = (corner(i - 2), corner(i - 1), corner(i));
            if mode == Mode::TriangleFan {
                push(corner(0), b, c);
            } else if i.is_multiple_of(2) {
                push(a, b, c);
            } else {
                push(b, a, c);
            }
        }
    }
    Ok(())
}

/// The byte ranges (from, to) of the buffer views that some primitive's POSITION or
/// indices accessor lies in, in buffers without a URI (a GLB's binary chunk); `None` when
/// the JSON does not parse. Indices that point nowhere are passed over: the reading that
/// follows reports them.
fn position_and_index_views(json: &[u8]) -> Option<Vec<(u64, u64)>> {
    let root: gltf::json::Root = gltf::json::deserialize::from_slice(json).ok()?;
    let positions = gltf::json::validation::Checked::Valid(gltf::json::mesh::Semantic::Positions);
    let mut views = Vec::new();
    for primitive in root.meshes.iter().flat_map(|m| &m.primitives) {
        let accessors = [
            primitive.attributes.get(&positions),
            primitive.indices.as_ref(),
        ];
        for a in accessors.into_iter().flatten() {
            let Some(view) = root
                .accessors
                .get(a.value())
                .and_then(|a| a.buffer_view)
                .and_then(|v| root.buffer_views.get(v.value()))
            else {
                continue;
            };
            if root
                .buffers
                .get(view.buffer.value())
                .is_some_and(|b| b.uri.is_none())
            {
                let from = view.byte_offset.map_or(0, |o| o.0);
                views.push((from, from.saturating_add(view.byte_length.0)));
            }
        }
    }
    Some(views)
}
