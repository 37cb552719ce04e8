//! A glTF's accessors: checked against what their role needs and against their buffers
//! before anything is read, then read in place.

use std::borrow::Cow;
use std::path::Path;

use crate::mesh::MeshError;

/// Every primitive's POSITION accessor exists (the glTF crate's validation assumes so).
pub(super) fn check_position_indices(json: &gltf::json::Root) -> Result<(), String> {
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
pub(super) enum Role {
    Positions,
    Indices,
}

/// An accessor must have the type its role needs (POSITION: VEC3 of float; indices: SCALAR
/// of unsigned byte, short or int, in a view without a byte stride), a stride no shorter
/// than its element, and its elements must lie inside its buffer view, and the view inside
/// its buffer: a file claiming 10⁹ vertices in a 36-byte buffer fails here, before anything
/// is read.
pub(super) fn check_accessor(
    path: &Path,
    accessor: &gltf::Accessor,
    buffers: &[Cow<[u8]>],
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
    let buffer_len = buffers.get(view.buffer().index()).map_or(0, |b| b.len()) as u64;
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

/// An accessor's elements in its buffer, after [`check_accessor`]: element `i` is
/// `bytes[start + i stride ..][..size]`.
#[derive(Clone, Copy)]
pub(super) struct Column<'a> {
    pub bytes: &'a [u8],
    pub start: usize,
    pub stride: usize,
    pub count: usize,
    /// Bytes an element (1, 2 or 4 for indices); 0 for the unindexed primitive's corners,
    /// whose index is their number.
    pub size: usize,
}

impl<'a> Column<'a> {
    pub const EMPTY: Column<'static> = Column {
        bytes: &[],
        start: 0,
        stride: 0,
        count: 0,
        size: 4,
    };

    /// The column of a checked accessor; `None` when its buffer view or buffer is missing.
    pub fn of(accessor: &gltf::Accessor, buffers: &'a [Cow<[u8]>]) -> Option<Column<'a>> {
        let view = accessor.view()?;
        let size = accessor.size();
        Some(Column {
            bytes: buffers.get(view.buffer().index())?,
            start: view.offset() + accessor.offset(),
            stride: view.stride().unwrap_or(size),
            count: accessor.count(),
            size,
        })
    }

    /// Element `i`'s bytes.
    pub fn at(&self, i: usize) -> &'a [u8] {
        let s = self.start + i * self.stride;
        &self.bytes[s..s + self.size]
    }

    /// Element `i` read as an unsigned index.
    pub fn index(&self, i: usize) -> u32 {
        let b = self.at(i);
        match self.size {
            0 => i as u32,
            1 => u32::from(b[0]),
            2 => u32::from(u16::from_le_bytes([b[0], b[1]])),
            _ => u32::from_le_bytes([b[0], b[1], b[2], b[3]]),
        }
    }
}
