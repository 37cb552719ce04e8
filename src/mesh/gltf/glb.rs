//! A GLB read in part: its header, its JSON chunk and, of its binary chunk, only the
//! buffer views that triangle primitives' positions and indices lie in. Normals, colours,
//! texture coordinates, embedded images — what a mesh reader never looks at, often most of
//! the file — are not read: they stay zero in a buffer the size of the file, whose pages
//! are never touched. Whatever is not a plain GLB (another magic or version, chunks that
//! do not fit the file, JSON that does not parse) is read whole by the caller, and
//! [`super::read_bytes`] says what is wrong with it as it always has.

use std::io::{Read, Seek, SeekFrom};
use std::path::Path;

use crate::mesh::read::{block_check, too_large_for_memory, READ_BLOCK};
use crate::mesh::MeshError;
use crate::progress::Progress;

/// The file's bytes with only what the reader needs read (see the module's notes);
/// `Ok(None)` when the file should be read whole: not a plain GLB, or its positions and
/// indices are most of its binary chunk.
pub(crate) fn read_in_part(
    path: &Path,
    progress: &dyn Progress,
) -> Result<Option<Vec<u8>>, MeshError> {
    let unreadable = |cause| MeshError::Unreadable {
        path: path.to_path_buf(),
        cause,
    };
    let mut file = std::fs::File::open(path).map_err(unreadable)?;
    let size = file.metadata().map_err(unreadable)?.len();
    let word = |b: &[u8], at: usize| u32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]]);
    let mut head = [0u8; 20];
    if size < 28 || file.read_exact(&mut head).is_err() {
        return Ok(None);
    }
    if &head[..4] != b"glTF" || word(&head, 4) != 2 || &head[16..20] != b"JSON" {
        return Ok(None);
    }
    let json_end = 20 + u64::from(word(&head, 12));
    if json_end + 8 > size {
        return Ok(None);
    }
    let mut json = Vec::new();
    usize::try_from(json_end - 20 + 8)
        .ok()
        .and_then(|n| json.try_reserve_exact(n).ok())
        .ok_or_else(|| too_large_for_memory(path, json_end - 20 + 8))?;
    (&mut file)
        .take(json_end - 20 + 8)
        .read_to_end(&mut json)
        .map_err(unreadable)?;
    if json.len() as u64 != json_end - 20 + 8 {
        return Ok(None);
    }
    let (json, bin_head) = json.split_at(json.len() - 8);
    let bin_length = u64::from(word(bin_head, 0));
    let bin_start = json_end + 8;
    if &bin_head[4..] != b"BIN\0" || bin_start + bin_length > size {
        return Ok(None);
    }
    let Some(mut views) = super::position_and_index_views(json) else {
        return Ok(None);
    };
    // The views' ranges, merged, inside the chunk.
    views.retain_mut(|(from, to)| {
        *to = (*to).min(bin_length);
        from < to
    });
    views.sort_unstable();
    let mut ranges: Vec<(u64, u64)> = Vec::new();
    for (from, to) in views {
        match ranges.last_mut() {
            Some(last) if from <= last.1 => last.1 = last.1.max(to),
            _ => ranges.push((from, to)),
        }
    }
    let wanted: u64 = ranges.iter().map(|r| r.1 - r.0).sum();
    if 2 * wanted > bin_length {
        return Ok(None);
    }
    let mut bytes = zeroed(size).ok_or_else(|| too_large_for_memory(path, size))?;
    bytes[..20].copy_from_slice(&head);
    bytes[20..bin_start as usize].copy_from_slice(&[json, bin_head].concat());
    let mut done = 0u64;
    for (from, to) in ranges {
        let mut at = bin_start + from;
        let end = bin_start + to;
        file.seek(SeekFrom::Start(at)).map_err(unreadable)?;
        while at < end {
            block_check(path, progress, done as f64 / wanted.max(1) as f64)?;
            let n = (end - at).min(READ_BLOCK as u64);
            file.read_exact(&mut bytes[at as usize..(at + n) as usize])
                .map_err(unreadable)?;
            at += n;
            done += n;
        }
    }
    Ok(Some(bytes))
}

/// `size` zero bytes, or `None` when they cannot be had. Zeroed by the allocator, so that
/// pages never written are never touched (fresh memory is zero already).
fn zeroed(size: u64) -> Option<Vec<u8>> {
    let size = usize::try_from(size).ok()?;
    if size == 0 {
        return Some(Vec::new());
    }
    let layout = std::alloc::Layout::array::<u8>(size).ok()?;
    // SAFETY: the layout's size is not zero; a null result is handled. The block holds
    // `size` initialised (zero) bytes, was allocated by the global allocator with the
    // layout of a `Vec<u8>` of capacity `size`, and is owned by the Vec alone.
    unsafe {
        let p = std::alloc::alloc_zeroed(layout);
        (!p.is_null()).then(|| Vec::from_raw_parts(p, size, size))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::progress::Silent;

    /// A GLB of one triangle: positions, indices, and an `extra` view of 0xAB bytes after
    /// them (an embedded image, say) that no accessor reads as positions or indices.
    fn glb(extra: usize) -> Vec<u8> {
        let mut bin: Vec<u8> = [0f32, 0., 0., 1., 0., 0., 0., 1., 0.]
            .iter()
            .flat_map(|c| c.to_le_bytes())
            .collect();
        bin.extend([0u32, 1, 2].iter().flat_map(|i| i.to_le_bytes()));
        bin.extend(std::iter::repeat_n(0xAB, extra));
        let json = serde_json::json!({
            "asset": {"version": "2.0"},
            "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
            "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
            "buffers": [{"byteLength": bin.len()}],
            "bufferViews": [
                {"buffer": 0, "byteOffset": 0, "byteLength": 36},
                {"buffer": 0, "byteOffset": 36, "byteLength": 12},
                {"buffer": 0, "byteOffset": 48, "byteLength": extra}
            ],
            "accessors": [
                {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                 "min": [0, 0, 0], "max": [1, 1, 0]},
                {"bufferView": 1, "componentType": 5125, "count": 3, "type": "SCALAR"}
            ]
        });
        let mut json = serde_json::to_vec(&json).unwrap();
        while !json.len().is_multiple_of(4) {
            json.push(b' ');
        }
        while !bin.len().is_multiple_of(4) {
            bin.push(0);
        }
        let total = 12 + 8 + json.len() + 8 + bin.len();
        let mut out = Vec::new();
        out.extend(b"glTF");
        out.extend(2u32.to_le_bytes());
        out.extend((total as u32).to_le_bytes());
        out.extend((json.len() as u32).to_le_bytes());
        out.extend(b"JSON");
        out.extend(&json);
        out.extend((bin.len() as u32).to_le_bytes());
        out.extend(b"BIN\0");
        out.extend(&bin);
        out
    }

    fn written(name: &str, bytes: &[u8]) -> std::path::PathBuf {
        let path = std::env::temp_dir().join(format!("zweibein-{}-{name}", std::process::id()));
        std::fs::write(&path, bytes).unwrap();
        path
    }

    /// With an unread view most of the file, only the header, the JSON and the positions
    /// and indices are read — the rest is zero — and the soup is the whole file's.
    #[test]
    fn a_glb_is_read_without_the_views_no_mesh_reader_needs() {
        let whole = glb(1 << 16);
        let path = written("part.glb", &whole);
        let part = read_in_part(&path, &Silent).unwrap().expect("read in part");
        assert_eq!(part.len(), whole.len());
        let extra = whole.len() - (1 << 16);
        assert!(part[extra..].iter().all(|&b| b == 0));
        assert_eq!(part[..extra], whole[..extra]);
        let (a, b) = (
            super::super::read_bytes(&path, &part).unwrap(),
            super::super::read_bytes(&path, &whole).unwrap(),
        );
        assert_eq!((a.positions, a.face_indices), (b.positions, b.face_indices));
        // Cancelled before the views are read.
        struct Cancel;
        impl Progress for Cancel {
            fn cancelled(&self) -> bool {
                true
            }
        }
        assert!(matches!(
            read_in_part(&path, &Cancel),
            Err(MeshError::Cancelled { .. })
        ));
        std::fs::remove_file(&path).unwrap();
    }

    /// Read whole by the caller: a GLB that is mostly positions and indices, one whose
    /// binary chunk runs past the end of the file, and a glTF's JSON.
    #[test]
    fn what_is_not_worth_reading_in_part_is_left_to_the_whole_read() {
        let small = glb(4);
        let mut cut = glb(1 << 16);
        cut.truncate(cut.len() - 100);
        let json = br#"{"asset": {"version": "2.0"}}"#.to_vec();
        for (name, bytes) in [("small.glb", small), ("cut.glb", cut), ("json.glb", json)] {
            let path = written(name, &bytes);
            assert!(read_in_part(&path, &Silent).unwrap().is_none(), "{name}");
            std::fs::remove_file(&path).unwrap();
        }
    }
}
