//! A glTF's buffers, read under rules a hostile file cannot get around: the GLB's own
//! binary chunk (borrowed, not copied), base64 `data:` URIs, and side files inside the
//! glTF's folder only.

use std::borrow::Cow;
use std::path::Path;

use crate::mesh::MeshError;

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
pub(super) fn load_buffers<'a>(
    path: &Path,
    document: &gltf::Document,
    mut blob: Option<Cow<'a, [u8]>>,
) -> Result<Vec<Cow<'a, [u8]>>, MeshError> {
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
        let data = match buffer.source() {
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
                Cow::Owned(decode_base64(payload).ok_or_else(|| {
                    invalid(format!("buffer {i}: the data URI is not valid base64"))
                })?)
            }
            gltf::buffer::Source::Uri(uri) => Cow::Owned(
                read_side_buffer(folder, uri, length)
                    .map_err(|m| invalid(format!("buffer {i}: {m}")))?,
            ),
        };
        if data.len() < length {
            return Err(invalid(format!(
                "buffer {i}: holds {} bytes, expected byteLength {length}",
                data.len()
            )));
        }
        out.push(data);
    }
    Ok(out)
}

/// `uri` percent-decoded (RFC 3986): `%XX` to its byte; `None` for a malformed escape or
/// bytes that are not UTF-8.
pub(super) fn percent_decode(uri: &str) -> Option<String> {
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
pub(super) fn read_side_buffer(folder: &Path, uri: &str, length: usize) -> Result<Vec<u8>, String> {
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
pub(super) fn decode_base64(s: &str) -> Option<Vec<u8>> {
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
