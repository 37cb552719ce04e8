//! Repair instead of refusal (issue 13, first part): what `prepare` mends by default, each
//! kind counted with the first few elements as the file numbers them. `--strict` skips this
//! and refuses, naming the element, as before.
//!
//! * **Degenerate faces** — a corner repeated consecutively is merged (`a b b c` → `a b c`);
//!   a face left with fewer than 3 corners, with a corner repeated apart, or of zero area
//!   is dropped, and the hole it leaves is boundary.
//! * **Non-manifold vertices** — a vertex whose faces form several fans (two cones touching
//!   at their apex, a bow-tie) is split into one vertex per fan.
//!
//! Duplicate faces and unused vertices were already dropped with a note; non-manifold
//! edges are still refused.

use glam::DVec3;
use rayon::prelude::*;

use super::PolygonSoup;

/// How many elements of one kind were repaired, and the first few (input numbering).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Kind {
    pub count: usize,
    pub first: Vec<usize>,
}

/// The first elements listed per kind.
const LISTED: usize = 5;

impl Kind {
    fn add(&mut self, element: usize) {
        self.count += 1;
        if self.first.len() < LISTED {
            self.first.push(element);
        }
    }
}

/// What [`repair`] did (the `repairs` object of `compute --json` and `info --json`).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Repairs {
    /// Faces with a corner repeated consecutively, merged (input face numbers).
    pub merged_corners: Kind,
    /// Faces dropped as degenerate: fewer than 3 distinct corners or zero area.
    pub dropped_degenerate_faces: Kind,
    /// Non-manifold vertices split into one vertex per fan (input vertex numbers); `count`
    /// is the number of vertices split, not of copies made.
    pub split_vertices: Kind,
    /// Vertices added by the splits.
    pub vertices_added: usize,
}

impl Repairs {
    pub fn is_empty(&self) -> bool {
        self.merged_corners.count == 0
            && self.dropped_degenerate_faces.count == 0
            && self.split_vertices.count == 0
    }

    /// One note per kind repaired.
    pub fn notes(&self) -> Vec<String> {
        let mut out = Vec::new();
        let list = |k: &Kind| {
            let more = if k.count > k.first.len() { ", …" } else { "" };
            format!(
                "{}{more}",
                k.first
                    .iter()
                    .map(|x| x.to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        };
        if self.merged_corners.count > 0 {
            out.push(format!(
                "repaired: merged repeated corners in {} faces (input faces {})",
                self.merged_corners.count,
                list(&self.merged_corners)
            ));
        }
        if self.dropped_degenerate_faces.count > 0 {
            out.push(format!(
                "repaired: dropped {} degenerate faces (zero area or fewer than 3 distinct \
                 corners; input faces {}); their holes are boundary",
                self.dropped_degenerate_faces.count,
                list(&self.dropped_degenerate_faces)
            ));
        }
        if self.split_vertices.count > 0 {
            out.push(format!(
                "repaired: split {} non-manifold vertices into one per fan ({} vertices \
                 added; input vertices {})",
                self.split_vertices.count,
                self.vertices_added,
                list(&self.split_vertices)
            ));
        }
        out
    }
}

/// Whether polygon `p` has zero area by the threshold `prepare` refuses (the Newell normal
/// against the longest edge squared).
pub(crate) fn zero_area(p: &[DVec3]) -> bool {
    let centre = p.iter().copied().sum::<DVec3>() / p.len() as f64;
    let mut normal = DVec3::ZERO;
    let mut scale = 0.0f64;
    for i in 0..p.len() {
        let (a, b) = (p[i] - centre, p[(i + 1) % p.len()] - centre);
        normal += a.cross(b);
        scale = scale.max((p[(i + 1) % p.len()] - p[i]).length_squared());
    }
    !(normal.length() > 1e-12 * scale)
}

/// Repairs `soup` in place (see the module docs). Face numbers in the report are the
/// soup's before the repair.
pub fn repair(soup: &mut PolygonSoup) -> Repairs {
    let mut report = Repairs::default();
    // 1. Degenerate faces (the soup is rebuilt only when one is found).
    let degenerate = |f: usize| {
        let c = soup.face(f);
        (0..c.len()).any(|i| c[i + 1..].contains(&c[i]))
            || zero_area(
                &c.iter()
                    .map(|&v| soup.positions[v as usize])
                    .collect::<Vec<_>>(),
            )
    };
    if (0..soup.num_faces()).into_par_iter().any(degenerate) {
        repair_degenerate(soup, &mut report);
    }
    split_fans(soup, &mut report);
    report
}

/// Merges repeated corners and drops degenerate faces (see the module docs).
fn repair_degenerate(soup: &mut PolygonSoup, report: &mut Repairs) {
    let mut kept = PolygonSoup::new();
    let mut corners: Vec<u32> = Vec::new();
    for f in 0..soup.num_faces() {
        let c = soup.face(f);
        corners.clear();
        for (i, &v) in c.iter().enumerate() {
            if v != c[(i + 1) % c.len()] {
                corners.push(v);
            }
        }
        if corners.len() != c.len() {
            report.merged_corners.add(f);
        }
        let repeated = (0..corners.len()).any(|i| corners[i + 1..].contains(&corners[i]));
        let pts: Vec<DVec3> = corners
            .iter()
            .map(|&v| soup.positions[v as usize])
            .collect();
        if corners.len() < 3 || repeated || zero_area(&pts) {
            report.dropped_degenerate_faces.add(f);
            continue;
        }
        kept.push_face(&corners);
    }
    kept.positions = std::mem::take(&mut soup.positions);
    kept.notes = std::mem::take(&mut soup.notes);
    *soup = kept;
}

/// Splits every non-manifold vertex into one vertex per fan: corners around a vertex are in
/// one fan when their faces share an edge at it — a union–find over the corners, joined by
/// their sorted (vertex, other end) incidences.
fn split_fans(soup: &mut PolygonSoup, report: &mut Repairs) {
    let n_corners = soup.face_indices.len();
    let mut parent: Vec<u32> = (0..n_corners as u32).collect();
    fn find(parent: &mut [u32], mut x: u32) -> u32 {
        while parent[x as usize] != x {
            parent[x as usize] = parent[parent[x as usize] as usize];
            x = parent[x as usize];
        }
        x
    }
    let mut incidences: Vec<(u32, u32, u32)> = Vec::with_capacity(2 * n_corners);
    for f in 0..soup.num_faces() {
        let start = soup.face_offsets[f] as usize;
        let c = soup.face(f);
        for i in 0..c.len() {
            let corner = (start + i) as u32;
            let (prev, next) = (c[(i + c.len() - 1) % c.len()], c[(i + 1) % c.len()]);
            incidences.push((c[i], next, corner));
            incidences.push((c[i], prev, corner));
        }
    }
    incidences.par_sort_unstable();
    for w in incidences.windows(2) {
        if w[0].0 == w[1].0 && w[0].1 == w[1].1 {
            let (a, b) = (find(&mut parent, w[0].2), find(&mut parent, w[1].2));
            if a != b {
                parent[a.max(b) as usize] = a.min(b);
            }
        }
    }
    // Per vertex, its fans (roots); every fan after the first gets a new vertex.
    let mut fans: Vec<(u32, u32, u32)> = (0..n_corners as u32)
        .map(|corner| {
            let root = find(&mut parent, corner);
            (soup.face_indices[corner as usize], root, corner)
        })
        .collect();
    fans.par_sort_unstable();
    let mut i = 0;
    while i < fans.len() {
        let v = fans[i].0;
        let mut j = i;
        let mut fan_index = 0;
        let mut copy = v;
        while j < fans.len() && fans[j].0 == v {
            if j > i && fans[j].1 != fans[j - 1].1 {
                fan_index += 1;
                copy = soup.positions.len() as u32;
                soup.positions.push(soup.positions[v as usize]);
                report.vertices_added += 1;
                if fan_index == 1 {
                    report.split_vertices.add(v as usize);
                }
            }
            if fan_index > 0 {
                soup.face_indices[fans[j].2 as usize] = copy;
            }
            j += 1;
        }
        i = j;
    }
}
