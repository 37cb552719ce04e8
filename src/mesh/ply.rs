//! PLY (the Stanford polygon format) in: ASCII, binary little- and big-endian; `vertex`
//! elements with x, y, z of any scalar type (other properties skipped), `face` elements
//! with a `vertex_indices` (or `vertex_index`) list of any arity; other elements skipped.
//! Our own reader rather than a crate's: the format is small, and every count in the
//! header is checked against the bytes that follow before anything is allocated, with
//! errors naming the element as the file numbers it (0-based).

use std::path::Path;

use glam::DVec3;

use super::{MeshError, PolygonSoup, MAX_ELEMENTS};

/// The longest header read (a header is a few hundred bytes; a file without `end_header`
/// in its first 64 KiB is not PLY).
const MAX_HEADER: usize = 64 * 1024;
/// Corners of one face at most.
const MAX_CORNERS: usize = 1 << 20;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(name: &str) -> Option<Scalar> {
        Some(match name {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }
    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }
    fn is_integer(self) -> bool {
        !matches!(self, Scalar::F32 | Scalar::F64)
    }
}

#[derive(Clone, Debug)]
enum Property {
    Scalar {
        name: String,
        ty: Scalar,
    },
    List {
        name: String,
        count: Scalar,
        item: Scalar,
    },
}

impl Property {
    fn name(&self) -> &str {
        match self {
            Property::Scalar { name, .. } | Property::List { name, .. } => name,
        }
    }
    /// The fewest bytes one value takes in a binary body (a list of length 0).
    fn min_bytes(&self) -> usize {
        match self {
            Property::Scalar { ty, .. } => ty.size(),
            Property::List { count, .. } => count.size(),
        }
    }
}

#[derive(Clone, Debug)]
struct Element {
    name: String,
    count: usize,
    properties: Vec<Property>,
    /// The header line that declares it.
    line: usize,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Format {
    Ascii,
    Little,
    Big,
}

fn header_error(path: &Path, line: usize, message: impl Into<String>) -> MeshError {
    MeshError::Parse {
        path: path.to_path_buf(),
        line,
        message: message.into(),
    }
}

/// Reads the file's contents; `path` is used in messages only.
pub fn read_bytes(path: &Path, bytes: &[u8]) -> Result<PolygonSoup, MeshError> {
    let (format, elements, body_start, header_lines) = header(path, bytes)?;
    let body = &bytes[body_start..];
    // Every count against the bytes that follow, before anything is allocated.
    let mut need = 0usize;
    for e in &elements {
        if e.count > MAX_ELEMENTS {
            return Err(MeshError::TooLarge {
                path: path.to_path_buf(),
                what: if e.name == "face" { "face" } else { "vertex" },
                count: e.count,
                limit: MAX_ELEMENTS,
            });
        }
        // Binary: the bytes of the smallest record; ASCII: one digit and one separator
        // per value.
        let per = match format {
            Format::Ascii => 2 * e.properties.len().max(1),
            _ => e.properties.iter().map(Property::min_bytes).sum::<usize>(),
        };
        need = need.saturating_add(e.count.saturating_mul(per));
        if need > body.len() {
            return Err(MeshError::Parse {
                path: path.to_path_buf(),
                line: e.line,
                message: format!(
                    "element {} claims {} records, at least {} bytes, but the body holds {} bytes",
                    e.name,
                    e.count,
                    e.count.saturating_mul(per),
                    body.len()
                ),
            });
        }
    }
    let vertex = elements.iter().find(|e| e.name == "vertex");
    let Some(vertex) = vertex else {
        return Err(header_error(
            path,
            header_lines,
            "no vertex element, expected one",
        ));
    };
    let axis = |name: &str| vertex.properties.iter().position(|p| p.name() == name);
    let (Some(ix), Some(iy), Some(iz)) = (axis("x"), axis("y"), axis("z")) else {
        return Err(header_error(
            path,
            header_lines,
            "the vertex element lacks one of the properties x, y, z",
        ));
    };
    for i in [ix, iy, iz] {
        if matches!(vertex.properties[i], Property::List { .. }) {
            return Err(header_error(
                path,
                header_lines,
                format!(
                    "vertex property {} is a list, expected a number",
                    vertex.properties[i].name()
                ),
            ));
        }
    }
    let face_list = elements.iter().find(|e| e.name == "face").and_then(|e| {
        e.properties.iter().position(|p| {
            matches!(p, Property::List { .. })
                && (p.name() == "vertex_indices" || p.name() == "vertex_index")
        })
    });
    if elements.iter().any(|e| e.name == "face") && face_list.is_none() {
        return Err(header_error(
            path,
            header_lines,
            "the face element has no vertex_indices list",
        ));
    }
    let mut reader = match format {
        Format::Ascii => Reader::Ascii(Ascii::new(path, body, header_lines)?),
        Format::Little => Reader::Binary {
            body,
            at: 0,
            big: false,
        },
        Format::Big => Reader::Binary {
            body,
            at: 0,
            big: true,
        },
    };
    let mut soup = PolygonSoup::new();
    let mut corners: Vec<u32> = Vec::new();
    for e in &elements {
        let is_vertex = e.name == "vertex";
        let is_face = e.name == "face";
        if is_vertex {
            soup.positions.reserve(e.count);
        }
        for index in 0..e.count {
            let line = reader.line();
            let fail = |message: String| MeshError::Element {
                path: path.to_path_buf(),
                element: if is_face {
                    "face"
                } else if is_vertex {
                    "vertex"
                } else {
                    "element"
                },
                index,
                line,
                message,
            };
            let mut xyz = [0.0f64; 3];
            for (k, p) in e.properties.iter().enumerate() {
                match p {
                    Property::Scalar { ty, .. } => {
                        let v = reader.scalar(*ty).map_err(fail)?;
                        if is_vertex {
                            if k == ix {
                                xyz[0] = v;
                            } else if k == iy {
                                xyz[1] = v;
                            } else if k == iz {
                                xyz[2] = v;
                            }
                        }
                    }
                    Property::List { count, item, .. } => {
                        let n = reader.scalar(*count).map_err(fail)?;
                        if !(n >= 0.0 && n.fract() == 0.0 && n <= MAX_CORNERS as f64) {
                            return Err(fail(format!(
                                "list length {n} is not a count of at most {MAX_CORNERS}"
                            )));
                        }
                        let n = n as usize;
                        reader.check_room(n, *item).map_err(fail)?;
                        let take = is_face && Some(k) == face_list;
                        if take {
                            corners.clear();
                        }
                        for _ in 0..n {
                            let v = reader.scalar(*item).map_err(fail)?;
                            if take {
                                if !item.is_integer() && v.fract() != 0.0 {
                                    return Err(fail(format!(
                                        "vertex index {v} is not an integer"
                                    )));
                                }
                                if !(v >= 0.0) {
                                    return Err(fail(format!(
                                        "vertex index {v} is negative, expected 0..{}",
                                        soup.positions.len().max(1) - 1
                                    )));
                                }
                                corners.push(v.min(u32::MAX as f64) as u32);
                            }
                        }
                        if take {
                            if corners.len() < 3 {
                                return Err(MeshError::FaceTooSmall {
                                    path: path.to_path_buf(),
                                    face: index,
                                    line,
                                    arity: corners.len(),
                                });
                            }
                            soup.push_face(&corners);
                        }
                    }
                }
            }
            if is_vertex {
                if !xyz.iter().all(|c| c.is_finite()) {
                    return Err(MeshError::NonFinite {
                        path: path.to_path_buf(),
                        vertex: index,
                        line,
                    });
                }
                soup.positions.push(DVec3::from_array(xyz));
            }
        }
    }
    // Indices against the vertex count (faces may precede vertices in a file).
    let n = soup.positions.len();
    for f in 0..soup.num_faces() {
        if let Some(&bad) = soup.face(f).iter().find(|&&v| v as usize >= n) {
            return Err(MeshError::Element {
                path: path.to_path_buf(),
                element: "face",
                index: f,
                line: None,
                message: format!(
                    "vertex index {bad} is out of range, expected 0..{} (the file has {n} vertices)",
                    n.max(1) - 1
                ),
            });
        }
    }
    if soup.num_faces() == 0 {
        return Err(MeshError::Empty {
            path: path.to_path_buf(),
        });
    }
    Ok(soup)
}

/// The header: format, elements, where the body starts, and the number of header lines.
fn header(path: &Path, bytes: &[u8]) -> Result<(Format, Vec<Element>, usize, usize), MeshError> {
    let window = &bytes[..bytes.len().min(MAX_HEADER)];
    let end = window
        .windows(10)
        .position(|w| w == b"end_header")
        .ok_or_else(|| {
            header_error(
                path,
                1,
                "no end_header in the first 64 KiB, expected a PLY header",
            )
        })?;
    // The body starts after the end_header line's terminator (\n or \r\n).
    let mut body = end + 10;
    if bytes.get(body) == Some(&b'\r') {
        body += 1;
    }
    if bytes.get(body) == Some(&b'\n') {
        body += 1;
    }
    let text = std::str::from_utf8(&bytes[..end])
        .map_err(|_| header_error(path, 1, "the header is not ASCII text"))?;
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l.trim()));
    match lines.next() {
        Some((_, "ply")) => {}
        _ => return Err(header_error(path, 1, "the first line is not \"ply\"")),
    }
    let mut format = None;
    let mut elements: Vec<Element> = Vec::new();
    let mut count_lines = 1;
    for (n, line) in lines {
        count_lines = n;
        let mut t = line.split_whitespace();
        match t.next() {
            None | Some("comment") | Some("obj_info") => {}
            Some("format") => {
                format = Some(match (t.next(), t.next()) {
                    (Some("ascii"), Some("1.0")) => Format::Ascii,
                    (Some("binary_little_endian"), Some("1.0")) => Format::Little,
                    (Some("binary_big_endian"), Some("1.0")) => Format::Big,
                    _ => {
                        return Err(header_error(
                            path,
                            n,
                            format!("format \"{line}\", expected ascii, binary_little_endian or binary_big_endian 1.0"),
                        ))
                    }
                });
            }
            Some("element") => {
                let (Some(name), Some(count)) = (t.next(), t.next()) else {
                    return Err(header_error(
                        path,
                        n,
                        "element line needs a name and a count",
                    ));
                };
                let count: usize = count.parse().map_err(|_| {
                    header_error(
                        path,
                        n,
                        format!("element {name}: count {count:?} is not a number"),
                    )
                })?;
                elements.push(Element {
                    name: name.to_string(),
                    count,
                    properties: Vec::new(),
                    line: n,
                });
            }
            Some("property") => {
                let Some(e) = elements.last_mut() else {
                    return Err(header_error(path, n, "property before any element"));
                };
                let bad =
                    |what: &str| header_error(path, n, format!("property: unknown type {what:?}"));
                let p = match t.next() {
                    Some("list") => {
                        let (Some(c), Some(i), Some(name)) = (t.next(), t.next(), t.next()) else {
                            return Err(header_error(
                                path,
                                n,
                                "property list needs two types and a name",
                            ));
                        };
                        let count = Scalar::parse(c).ok_or_else(|| bad(c))?;
                        if !count.is_integer() {
                            return Err(header_error(
                                path,
                                n,
                                format!("list count type {c}, expected an integer type"),
                            ));
                        }
                        Property::List {
                            name: name.to_string(),
                            count,
                            item: Scalar::parse(i).ok_or_else(|| bad(i))?,
                        }
                    }
                    Some(ty) => {
                        let Some(name) = t.next() else {
                            return Err(header_error(path, n, "property needs a type and a name"));
                        };
                        Property::Scalar {
                            name: name.to_string(),
                            ty: Scalar::parse(ty).ok_or_else(|| bad(ty))?,
                        }
                    }
                    None => return Err(header_error(path, n, "empty property line")),
                };
                e.properties.push(p);
            }
            Some(other) => {
                return Err(header_error(
                    path,
                    n,
                    format!("unknown header keyword {other:?}"),
                ));
            }
        }
    }
    let format = format.ok_or_else(|| header_error(path, 2, "no format line"))?;
    Ok((format, elements, body, count_lines + 1))
}

/// The body of an ASCII file: whitespace-separated tokens with their line numbers.
struct Ascii<'a> {
    text: &'a str,
    at: usize,
    line: usize,
}

impl<'a> Ascii<'a> {
    fn new(path: &Path, body: &'a [u8], header_lines: usize) -> Result<Ascii<'a>, MeshError> {
        let text = super::utf8_text(path, body)?;
        Ok(Ascii {
            text,
            at: 0,
            line: header_lines + 1,
        })
    }
    /// Past the whitespace before the next token (counting lines), so that `line` is the
    /// next token's.
    fn skip_whitespace(&mut self) {
        let bytes = self.text.as_bytes();
        while self.at < bytes.len() && bytes[self.at].is_ascii_whitespace() {
            if bytes[self.at] == b'\n' {
                self.line += 1;
            }
            self.at += 1;
        }
    }
    fn token(&mut self) -> Option<&'a str> {
        self.skip_whitespace();
        let bytes = self.text.as_bytes();
        let start = self.at;
        while self.at < bytes.len() && !bytes[self.at].is_ascii_whitespace() {
            self.at += 1;
        }
        (self.at > start).then(|| &self.text[start..self.at])
    }
}

enum Reader<'a> {
    Ascii(Ascii<'a>),
    Binary {
        body: &'a [u8],
        at: usize,
        big: bool,
    },
}

impl Reader<'_> {
    /// The line the next record starts on (ASCII).
    fn line(&mut self) -> Option<usize> {
        match self {
            Reader::Ascii(a) => {
                a.skip_whitespace();
                Some(a.line)
            }
            Reader::Binary { .. } => None,
        }
    }
    /// Whether `n` values of `ty` can still follow (binary; ASCII runs out by itself).
    fn check_room(&self, n: usize, ty: Scalar) -> Result<(), String> {
        match self {
            Reader::Binary { body, at, .. } if n.saturating_mul(ty.size()) > body.len() - at => {
                Err(format!(
                    "a list of {n} values needs {} bytes, but {} remain",
                    n.saturating_mul(ty.size()),
                    body.len() - at
                ))
            }
            _ => Ok(()),
        }
    }
    fn scalar(&mut self, ty: Scalar) -> Result<f64, String> {
        match self {
            Reader::Ascii(a) => {
                let t = a
                    .token()
                    .ok_or("the file ends early, expected more values")?;
                let v: f64 = t
                    .parse()
                    .map_err(|_| format!("value {t:?} is not a number"))?;
                if ty.is_integer() && v.fract() != 0.0 {
                    return Err(format!("value {t:?} is not an integer, expected {ty:?}"));
                }
                Ok(v)
            }
            Reader::Binary { body, at, big } => {
                let n = ty.size();
                let Some(b) = body.get(*at..*at + n) else {
                    return Err("the file ends early, expected more values".into());
                };
                *at += n;
                let mut a = [0u8; 8];
                a[..n].copy_from_slice(b);
                if *big {
                    a[..n].reverse();
                }
                Ok(match ty {
                    Scalar::I8 => a[0] as i8 as f64,
                    Scalar::U8 => a[0] as f64,
                    Scalar::I16 => i16::from_le_bytes([a[0], a[1]]) as f64,
                    Scalar::U16 => u16::from_le_bytes([a[0], a[1]]) as f64,
                    Scalar::I32 => i32::from_le_bytes([a[0], a[1], a[2], a[3]]) as f64,
                    Scalar::U32 => u32::from_le_bytes([a[0], a[1], a[2], a[3]]) as f64,
                    Scalar::F32 => f32::from_le_bytes([a[0], a[1], a[2], a[3]]) as f64,
                    Scalar::F64 => f64::from_le_bytes(a),
                })
            }
        }
    }
}
