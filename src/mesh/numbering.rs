//! The file's numbers for the quad mesh's elements, so that a topology error names the
//! vertices and faces as the user can find them in the file (from 1 in an OBJ), through the
//! repairs (faces dropped, vertices split), the unused vertices dropped and the
//! conversion to quads (triangles paired, polygons split, points added).

use super::quadify::Quadified;
use super::PolygonSoup;

/// Where the quad mesh's elements come from.
pub struct Numbering<'a> {
    /// The input faces, after the repairs (the soup the quads were made from).
    pub soup: &'a PolygonSoup,
    /// The input face of each of the soup's faces; `None` when they are the file's, in order.
    pub input_face: Option<&'a [u32]>,
    /// The input vertex of each of the soup's vertices; `None` when they are the file's.
    pub input_vertex: Option<&'a [u32]>,
    /// How the quads were made; `None` when the soup's faces are the quads.
    pub quadified: Option<&'a Quadified>,
}

/// "triangle", "quad", "pentagon", … for a face of `n` corners.
fn polygon_name(n: usize) -> String {
    match n {
        3 => "triangle".into(),
        4 => "quad".into(),
        5 => "pentagon".into(),
        6 => "hexagon".into(),
        n => format!("{n}-gon"),
    }
}

impl Numbering<'_> {
    fn base(&self) -> usize {
        self.soup.first_number as usize
    }

    /// The file's number of the soup's face `f`.
    fn input_face_number(&self, f: u32) -> usize {
        let input = self.input_face.map_or(f, |m| m[f as usize]);
        input as usize + self.base()
    }

    /// "input triangle 13" for the soup's face `f`.
    fn soup_face(&self, f: u32) -> String {
        format!(
            "input {} {}",
            polygon_name(self.soup.face(f as usize).len()),
            self.input_face_number(f)
        )
    }

    /// The soup's faces quad `q` comes from: one, or the second of a pair joined into it.
    fn sources(&self, q: usize) -> Option<(u32, Option<u32>)> {
        match self.quadified {
            None => Some((q as u32, None)),
            Some(quadified) => quadified
                .origin
                .get(q)
                .map(|&[(a, _), (b, wb)]| (a, (wb > 0.0 && a != b).then_some(b))),
        }
    }

    /// The quad mesh's face `q` as the file knows it: "input face 7" (a quad of the file),
    /// "the quad made of input triangles 13 and 14", "a quad cut from input pentagon 5".
    pub fn face(&self, q: usize) -> String {
        let Some(quadified) = self.quadified else {
            return self.soup_face(q as u32);
        };
        let Some((a, second)) = self.sources(q) else {
            return format!("quad {q}");
        };
        let b = second.unwrap_or(a);
        let pair = second.is_some();
        // Whole: the quad's corners are its input faces' (a pair's shared edge counted once).
        let whole = {
            let mut corners = self.soup.face(a as usize).to_vec();
            if pair {
                corners.extend_from_slice(self.soup.face(b as usize));
            }
            corners.sort_unstable();
            corners.dedup();
            let mut quad = quadified.mesh.faces[q].to_vec();
            quad.sort_unstable();
            corners == quad
        };
        if pair {
            let (sa, sb) = (self.soup.face(a as usize), self.soup.face(b as usize));
            let kind = if sa.len() == sb.len() {
                format!("{}s", polygon_name(sa.len()))
            } else {
                "faces".into()
            };
            let (na, nb) = (self.input_face_number(a), self.input_face_number(b));
            return if whole {
                format!("the quad made of input {kind} {na} and {nb}")
            } else {
                format!("a quad cut from the pair of input {kind} {na} and {nb}")
            };
        }
        if whole {
            self.soup_face(a)
        } else {
            format!("a quad cut from {}", self.soup_face(a))
        }
    }

    /// The quad mesh's vertex `v` as the file knows it: "input vertex 3", or for a point
    /// the conversion added "a point added in input triangle 13 by the conversion to quads".
    pub fn vertex(&self, v: u32) -> String {
        let soup_vertices = self.soup.positions.len();
        if (v as usize) < soup_vertices {
            let input = self.input_vertex.map_or(v, |m| m[v as usize]);
            return format!("input vertex {}", input as usize + self.base());
        }
        let Some(quadified) = self.quadified else {
            return format!("vertex {v}");
        };
        match quadified.mesh.faces.iter().position(|f| f.contains(&v)) {
            Some(q) => {
                let [(a, _), _] = quadified.origin[q];
                format!(
                    "a point added in {} by the conversion to quads",
                    self.soup_face(a)
                )
            }
            None => format!("a point added by the conversion to quads (vertex {v})"),
        }
    }
}

/// For each quad, the input faces it comes from as the file numbers them: one, or two for
/// a pair of triangles joined into one quad. Kept with a loaded file so that what the user
/// picks is named as the file knows it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct QuadOrigins {
    /// The file's numbers; the second is `u32::MAX` when the quad lies in one input face.
    faces: Vec<[u32; 2]>,
}

impl QuadOrigins {
    /// The origins of the quads of `numbering`'s mesh (`quads` of them).
    pub fn new(numbering: &Numbering, quads: usize) -> QuadOrigins {
        let number = |f: u32| numbering.input_face_number(f) as u32;
        let faces = (0..quads)
            .map(|q| match numbering.sources(q) {
                Some((a, b)) => [number(a), b.map_or(u32::MAX, number)],
                None => [u32::MAX; 2],
            })
            .collect();
        QuadOrigins { faces }
    }

    /// The file's numbers of quad `q`'s input faces.
    pub fn of(&self, q: usize) -> Vec<u32> {
        self.faces.get(q).map_or(Vec::new(), |f| {
            f.iter().copied().filter(|&x| x != u32::MAX).collect()
        })
    }

    /// "input face 13" or "input faces 13 and 14" for quad `q`.
    pub fn describe(&self, q: usize) -> String {
        match self.of(q)[..] {
            [a] => format!("input face {a}"),
            [a, b] => format!("input faces {a} and {b}"),
            _ => String::new(),
        }
    }
}
