//! A mesh file read by extension, its bytes a block at a time with progress and cancel,
//! and its text checked as UTF-8.

use std::path::Path;

use super::{gltf, grid, obj, off, ply, stl, MeshError, PolygonSoup};
use crate::progress::{Progress, Silent, Stage};

/// The file extensions [`read`] knows: meshes, height matrices, heightmaps, point lists.
pub const EXTENSIONS: [&str; 10] = [
    "obj", "gltf", "glb", "ply", "stl", "off", "csv", "tsv", "png", "xyz",
];

/// Reads a mesh file, choosing the reader by extension (`.obj`, `.gltf`, `.glb`, `.ply`,
/// `.stl`, `.off`; height
/// fields `.csv`, `.tsv`, `.png`; point grids `.xyz`), with default grid options.
pub fn read(path: &Path) -> Result<PolygonSoup, MeshError> {
    read_with(path, &grid::GridOptions::default())
}

/// As [`read`], with the spacing and height scale of height fields.
pub fn read_with(path: &Path, grid_options: &grid::GridOptions) -> Result<PolygonSoup, MeshError> {
    read_reporting(path, grid_options, &Silent)
}

/// Where reading the file's bytes ends, as a fraction of reading it: an OBJ's parse (in
/// parallel chunks) reports the rest; other formats report the rest when they are done.
const BYTES_END: f64 = 0.4;

/// As [`read_with`], reporting its progress as [`Stage::Reading`] and stopping, when
/// `progress` is cancelled, within a block of the file's bytes or a chunk of an OBJ's
/// lines: [`MeshError::Cancelled`].
pub fn read_reporting(
    path: &Path,
    grid_options: &grid::GridOptions,
    progress: &dyn Progress,
) -> Result<PolygonSoup, MeshError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase())
        .unwrap_or_default();
    if !EXTENSIONS.contains(&ext.as_str()) {
        return Err(MeshError::UnknownExtension {
            path: path.to_path_buf(),
            ext,
        });
    }
    let bytes = || read_file(path, &progress.part(Stage::Reading, 0.0, BYTES_END));
    let soup = match ext.as_str() {
        "obj" => obj::read_bytes_reporting(
            path,
            &bytes()?,
            &progress.part(Stage::Reading, BYTES_END, 1.0),
        )?,
        "gltf" | "glb" => {
            // A GLB's positions and indices only, where they are a small part of it.
            let part = gltf::read_in_part(path, &progress.part(Stage::Reading, 0.0, BYTES_END))?;
            gltf::read_bytes(path, &part.map_or_else(bytes, Ok)?)?
        }
        "ply" => ply::read_bytes(path, &bytes()?)?,
        "stl" => stl::read_bytes(path, &bytes()?)?,
        "off" => off::read_bytes(path, &bytes()?)?,
        "csv" | "tsv" => grid::read_matrix(path, &bytes()?, grid_options)?,
        "png" => grid::read_png(path, &bytes()?, grid_options)?,
        _ => grid::read_xyz(path, &bytes()?)?,
    };
    progress.report(Stage::Reading, 1.0);
    soup.validate(path)?;
    Ok(soup)
}

/// Bytes read at a time by [`read_file`] (and a GLB read in part), between reports and
/// checks.
pub(crate) const READ_BLOCK: usize = 1 << 22;

/// The whole file's bytes, read as [`read_reporting`] reads them (a block at a time into
/// one reservation), with no progress: for a format's own `read`.
pub(crate) fn whole_file(path: &Path) -> Result<Vec<u8>, MeshError> {
    read_file(path, &Silent)
}

/// Reports `fraction` of the file read, then asks whether to stop: the check between two
/// blocks of a file's bytes.
pub(crate) fn block_check(
    path: &Path,
    progress: &dyn Progress,
    fraction: f64,
) -> Result<(), MeshError> {
    progress.report(Stage::Reading, fraction);
    if progress.cancelled() {
        return Err(MeshError::Cancelled {
            path: path.to_path_buf(),
        });
    }
    Ok(())
}

/// The error for `size` bytes of a file that cannot be had in memory.
pub(crate) fn too_large_for_memory(path: &Path, size: u64) -> MeshError {
    MeshError::Unreadable {
        path: path.to_path_buf(),
        cause: std::io::Error::new(
            std::io::ErrorKind::OutOfMemory,
            format!("{size} bytes do not fit in memory"),
        ),
    }
}

/// The file's bytes, read a block at a time: each block reports the fraction of the file's
/// size read so far and asks whether to stop ([`MeshError::Cancelled`]). The buffer is
/// reserved for the size the file has when opened, and a reservation that cannot be met
/// is an error rather than an abort.
fn read_file(path: &Path, progress: &dyn Progress) -> Result<Vec<u8>, MeshError> {
    use std::io::Read;
    let unreadable = |cause| MeshError::Unreadable {
        path: path.to_path_buf(),
        cause,
    };
    let mut file = std::fs::File::open(path).map_err(unreadable)?;
    let size = file.metadata().map_err(unreadable)?.len();
    let mut bytes = Vec::new();
    usize::try_from(size)
        .ok()
        .and_then(|n| bytes.try_reserve_exact(n).ok())
        .ok_or_else(|| too_large_for_memory(path, size))?;
    loop {
        block_check(path, progress, bytes.len() as f64 / size.max(1) as f64)?;
        let got = (&mut file)
            .take(READ_BLOCK as u64)
            .read_to_end(&mut bytes)
            .map_err(unreadable)?;
        if got == 0 {
            return Ok(bytes);
        }
    }
}

/// `bytes` as UTF-8 text, or a parse error naming the line of the first bad byte.
pub(crate) fn utf8_text<'a>(path: &Path, bytes: &'a [u8]) -> Result<&'a str, MeshError> {
    // A UTF-8 byte-order mark (as Windows editors write) is not part of the first line.
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    std::str::from_utf8(bytes).map_err(|e| MeshError::Parse {
        path: path.to_path_buf(),
        line: 1 + bytes[..e.valid_up_to()]
            .iter()
            .filter(|&&b| b == b'\n')
            .count(),
        message: "the file is not UTF-8 text".into(),
    })
}
