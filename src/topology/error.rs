//! Why a quad mesh has no valid topology, in the mesh's numbering or the file's.

use thiserror::Error;

use crate::mesh::numbering::Numbering;

/// Why a quad mesh has no valid topology. Every variant names the faces, edges or vertices
/// involved.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum TopologyError {
    #[error("the mesh has no faces")]
    /// No faces.
    Empty,
    #[error(
        "face {face}: vertex index {vertex} is out of range (the mesh has {num_vertices} vertices)"
    )]
    /// A face refers to a vertex that does not exist.
    VertexOutOfRange {
        /// The face, as numbered where the error is reported.
        face: usize,
        /// The vertex, as numbered where the error is reported.
        vertex: u32,
        /// The number of vertices the mesh has.
        num_vertices: usize,
    },
    #[error("face {face}: vertex {vertex} appears twice, expected four distinct corners")]
    /// A face uses a vertex twice.
    RepeatedVertex {
        /// The face, as numbered where the error is reported.
        face: usize,
        /// The vertex, as numbered where the error is reported.
        vertex: u32,
    },
    #[error("face {face}: zero area, expected a non-degenerate quad")]
    /// A face has zero area.
    ZeroArea {
        /// The face, as numbered where the error is reported.
        face: usize,
    },
    #[error("edge ({a}, {b}) is used by {} faces ({faces:?}), expected at most 2 (non-manifold edge)", faces.len())]
    /// More than two faces share an edge.
    NonManifoldEdge {
        /// One end of the edge.
        a: u32,
        /// The other end of the edge.
        b: u32,
        /// The faces that use the edge.
        faces: Vec<usize>,
    },
    #[error("the surface is not orientable: faces {face} and {other} cannot agree on the direction of edge ({a}, {b})")]
    /// Faces cannot be wound consistently (a Möbius band).
    NonOrientable {
        /// The face, as numbered where the error is reported.
        face: usize,
        /// The neighbouring face that disagrees.
        other: usize,
        /// One end of the edge.
        a: u32,
        /// The other end of the edge.
        b: u32,
    },
    #[error("vertex {vertex} is non-manifold: its faces form {fans} separate fans, expected one")]
    /// Faces meet at a vertex without sharing an edge there.
    NonManifoldVertex {
        /// The vertex, as numbered where the error is reported.
        vertex: u32,
        /// How many separate fans of faces meet there.
        fans: usize,
    },
    #[error("the mesh has {count} faces, more than the {limit} half-edge indices can address")]
    /// Too many faces to number their half-edges in 32 bits.
    TooLarge {
        /// How many faces the mesh has.
        count: usize,
        /// The most that is accepted.
        limit: usize,
    },
}

impl TopologyError {
    /// The error with its faces and vertices named as the file numbers them (`names`: where
    /// the quads came from), e.g. "input vertex 3 is non-manifold" for an OBJ's third `v`.
    pub fn in_file_numbers(&self, names: &Numbering) -> String {
        let faces = |faces: &[usize]| {
            let named: Vec<String> = faces.iter().map(|&f| names.face(f)).collect();
            named.join(", ")
        };
        match self {
            TopologyError::Empty | TopologyError::TooLarge { .. } => self.to_string(),
            TopologyError::VertexOutOfRange {
                face,
                vertex,
                num_vertices,
            } => format!(
                "{}: vertex index {vertex} is out of range (the mesh has {num_vertices} vertices)",
                names.face(*face)
            ),
            TopologyError::RepeatedVertex { face, vertex } => format!(
                "{}: {} appears twice, expected four distinct corners",
                names.face(*face),
                names.vertex(*vertex)
            ),
            TopologyError::ZeroArea { face } => format!(
                "{}: zero area, expected a non-degenerate quad",
                names.face(*face)
            ),
            TopologyError::NonManifoldEdge { a, b, faces: f } => format!(
                "the edge from {} to {} is used by {} faces ({}), expected at most 2 \
                 (non-manifold edge)",
                names.vertex(*a),
                names.vertex(*b),
                f.len(),
                faces(f)
            ),
            TopologyError::NonOrientable { face, other, a, b } => format!(
                "the surface is not orientable: {} and {} cannot agree on the direction of \
                 the edge from {} to {}",
                names.face(*face),
                names.face(*other),
                names.vertex(*a),
                names.vertex(*b)
            ),
            TopologyError::NonManifoldVertex { vertex, fans } => format!(
                "{} is non-manifold: its faces form {fans} separate fans, expected one",
                names.vertex(*vertex)
            ),
        }
    }
}
