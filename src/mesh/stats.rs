//! Counts that describe any polygon soup (not only quads): what `zweibein info` prints.

use super::disjoint::DisjointSets;
use super::PolygonSoup;

/// Edge, boundary, component and valence counts of a polygon soup.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SoupStats {
    /// Number of vertices.
    pub vertices: usize,
    /// Vertices that no face uses.
    pub isolated_vertices: usize,
    /// Number of faces.
    pub faces: usize,
    /// (arity, count), by arity.
    pub faces_by_arity: Vec<(usize, usize)>,
    /// Number of edges.
    pub edges: usize,
    /// Edges with one face.
    pub boundary_edges: usize,
    /// Edges used by more than two faces.
    pub non_manifold_edges: usize,
    /// Edges two faces use in the same direction (inconsistent winding).
    pub inconsistent_edges: usize,
    /// Closed loops of boundary edges.
    pub boundary_loops: usize,
    /// Connected components of the faces.
    pub components: usize,
    /// V − E + F over the vertices faces use.
    pub euler_characteristic: i64,
    /// (valence, count) of interior vertices, valence = number of faces around the vertex.
    pub interior_valence: Vec<(usize, usize)>,
    /// (valence, count) of boundary vertices.
    pub boundary_valence: Vec<(usize, usize)>,
    /// Smallest and largest corner of the positions (None when empty).
    pub bounding_box: Option<([f64; 3], [f64; 3])>,
}

impl SoupStats {
    /// True when no edge is on the boundary.
    pub fn closed(&self) -> bool {
        self.boundary_edges == 0
    }
}

/// Computes [`SoupStats`] by sorting the faces' edges; indices must be in range (as after
/// [`PolygonSoup::validate`]).
pub fn stats(soup: &PolygonSoup) -> SoupStats {
    let nv = soup.positions.len();
    let mut faces_at = vec![0usize; nv];
    for &a in &soup.face_indices {
        faces_at[a as usize] += 1;
    }
    let edges = soup.sorted_edges();
    let mut parent_v = DisjointSets::new(nv);
    let mut boundary_parent = DisjointSets::new(nv);
    let mut on_boundary = vec![false; nv];
    let (mut n_edges, mut n_boundary, mut n_nm, mut n_incons) = (0, 0, 0, 0);
    let mut boundary_vertex_edges = vec![0u32; nv];
    for run in edges.runs() {
        let (a, b) = (run[0].low, run[0].high);
        n_edges += 1;
        parent_v.union(a, b);
        match run.len() {
            1 => {
                n_boundary += 1;
                on_boundary[a as usize] = true;
                on_boundary[b as usize] = true;
                boundary_vertex_edges[a as usize] += 1;
                boundary_vertex_edges[b as usize] += 1;
                boundary_parent.union(a, b);
            }
            2 => {
                if run[0].forward == run[1].forward {
                    n_incons += 1;
                }
            }
            _ => n_nm += 1,
        }
    }
    let used: Vec<bool> = faces_at.iter().map(|&n| n > 0).collect();
    let n_used = used.iter().filter(|&&u| u).count();
    let components = (0..nv as u32)
        .filter(|&v| used[v as usize] && parent_v.find(v) == v)
        .count();
    let boundary_loops = (0..nv as u32)
        .filter(|&v| on_boundary[v as usize] && boundary_parent.find(v) == v)
        .count();
    let mut interior = std::collections::BTreeMap::new();
    let mut boundary = std::collections::BTreeMap::new();
    for v in 0..nv {
        if !used[v] {
            continue;
        }
        let map = if on_boundary[v] {
            &mut boundary
        } else {
            &mut interior
        };
        *map.entry(faces_at[v]).or_insert(0usize) += 1;
    }
    SoupStats {
        vertices: nv,
        isolated_vertices: nv - n_used,
        faces: soup.num_faces(),
        faces_by_arity: soup.faces_by_arity(),
        edges: n_edges,
        boundary_edges: n_boundary,
        non_manifold_edges: n_nm,
        inconsistent_edges: n_incons,
        boundary_loops,
        components,
        euler_characteristic: n_used as i64 - n_edges as i64 + soup.num_faces() as i64,
        interior_valence: interior.into_iter().collect(),
        boundary_valence: boundary.into_iter().collect(),
        bounding_box: soup
            .bounding_box()
            .map(|(lo, hi)| (lo.to_array(), hi.to_array())),
    }
}
