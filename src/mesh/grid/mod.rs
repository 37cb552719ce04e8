//! Height fields and point grids, the paper's starting point: points on a surface linked to
//! their four nearest neighbours.
//!
//! - A matrix of heights (`.csv`, `.tsv`): row `j`, column `i` is the point
//!   (i·dx, j·dy, z); empty or `nan` cells are holes (the cells around them are left out).
//! - A grayscale PNG heightmap (8 or 16 bit, optionally with alpha; transparent pixels are
//!   holes): pixel (i, j) from the top left is (i·dx, (H − 1 − j)·dy, z_scale · value / max),
//!   so the image reads upright seen from +z.
//! - A point list (`.xyz`): one `x y z` per line (spaces, tabs or commas), in any order. Each
//!   point is linked to the points one grid step away along the two grid directions (a
//!   point's nearest neighbour and its nearest point off that line, found with a k-d tree,
//!   so one cell, 2 × N and unequal spacings work), which recovers the grid; points that
//!   are not grid-like are named in the error.
//!
//! Every reader produces quads in grid order: vertices row by row (y, then x), faces
//! `[(i, j), (i+1, j), (i+1, j+1), (i, j+1)]`, anticlockwise seen from +z.

use std::collections::HashMap;
use std::path::Path;

use glam::{DVec2, DVec3};

use super::{MeshError, PolygonSoup, MAX_ELEMENTS};

mod heightmap;
pub use heightmap::{read_png, BYTES_PER_PIXEL, MAX_IMAGE_SIDE, MAX_PIXELS};

/// Grid spacing and height scale for matrices and heightmaps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridOptions {
    /// Spacing along x (columns); default 1 for matrices, 1/(max(W, H) − 1) for images.
    pub dx: Option<f64>,
    /// Spacing along y (rows); default dx.
    pub dy: Option<f64>,
    /// Height of the brightest pixel of a heightmap.
    pub z_scale: f64,
    /// The most pixels a heightmap may have (each becomes a vertex and a face: about
    /// [`BYTES_PER_PIXEL`] bytes of memory in all), checked from the header before decoding.
    pub max_pixels: usize,
}

impl Default for GridOptions {
    fn default() -> Self {
        GridOptions {
            dx: None,
            dy: None,
            z_scale: 0.25,
            max_pixels: MAX_PIXELS,
        }
    }
}

pub(super) fn not_grid(path: &Path, message: String) -> MeshError {
    MeshError::NotAGrid {
        path: path.to_path_buf(),
        message,
    }
}

/// Quads of a `width × height` grid of heights (NaN = hole) at spacing (dx, dy); row `j` of
/// `z` is at y = j·dy.
pub fn grid_soup(width: usize, height: usize, z: &[f64], dx: f64, dy: f64) -> PolygonSoup {
    let mut soup = PolygonSoup::new();
    let mut index = vec![u32::MAX; z.len()];
    for j in 0..height {
        for i in 0..width {
            let v = z[j * width + i];
            if v.is_finite() {
                index[j * width + i] = soup.positions.len() as u32;
                soup.positions
                    .push(DVec3::new(i as f64 * dx, j as f64 * dy, v));
            }
        }
    }
    let id = |i: usize, j: usize| index[j * width + i];
    for j in 0..height.saturating_sub(1) {
        for i in 0..width.saturating_sub(1) {
            let q = [id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)];
            if q.iter().all(|&v| v != u32::MAX) {
                soup.push_face(&q);
            }
        }
    }
    let holes = z.iter().filter(|v| !v.is_finite()).count();
    if holes > 0 {
        soup.notes.push(format!(
            "{holes} grid points are holes (empty, NaN or transparent); the cells around them are left out"
        ));
    }
    // Points of holes' neighbourhoods that no cell uses.
    drop_unused(&mut soup);
    soup
}

/// Removes vertices that no face uses, with a note.
fn drop_unused(soup: &mut PolygonSoup) {
    let unused = soup.drop_unused_vertices();
    if unused > 0 {
        soup.notes.push(format!(
            "{unused} points belong to no grid cell and were dropped"
        ));
    }
}

/// Reads a matrix of heights: rows of numbers separated by commas, semicolons, tabs or
/// spaces; lines starting with `#` are comments.
pub fn read_matrix(
    path: &Path,
    bytes: &[u8],
    options: &GridOptions,
) -> Result<PolygonSoup, MeshError> {
    let text = super::utf8_text(path, bytes)?;
    let mut z = Vec::new();
    let mut width = 0usize;
    let mut first_line = 0usize;
    let mut height = 0usize;
    for (l, line) in text.lines().enumerate() {
        let line_no = l + 1;
        let t = line.trim();
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        let cells: Vec<&str> = if t.contains(',') {
            t.split(',').collect()
        } else if t.contains(';') {
            t.split(';').collect()
        } else if t.contains('\t') {
            t.split('\t').collect()
        } else {
            t.split_whitespace().collect()
        };
        if height == 0 {
            width = cells.len();
            first_line = line_no;
        } else if cells.len() != width {
            return Err(MeshError::Parse {
                path: path.to_path_buf(),
                line: line_no,
                message: format!(
                    "row has {} values, expected {width} (as on line {first_line})",
                    cells.len()
                ),
            });
        }
        for (c, cell) in cells.iter().enumerate() {
            let cell = cell.trim();
            let v = if cell.is_empty() || cell.eq_ignore_ascii_case("nan") {
                f64::NAN
            } else {
                match cell.parse::<f64>() {
                    Ok(v) if v.is_finite() => v,
                    _ => {
                        return Err(MeshError::Parse {
                            path: path.to_path_buf(),
                            line: line_no,
                            message: format!(
                                "column {}: {cell:?} is not a finite number (expected a height, or empty/nan for a hole)",
                                c + 1
                            ),
                        })
                    }
                }
            };
            z.push(v);
        }
        height += 1;
        if z.len() > MAX_ELEMENTS {
            return Err(MeshError::TooLarge {
                path: path.to_path_buf(),
                what: "grid point",
                count: z.len(),
                limit: MAX_ELEMENTS,
            });
        }
    }
    if width < 2 || height < 2 {
        return Err(not_grid(
            path,
            format!("the matrix is {width} × {height}, expected at least 2 × 2 heights"),
        ));
    }
    let dx = spacing(path, options.dx, 1.0)?;
    let dy = spacing(path, options.dy, dx)?;
    check_extent(path, width, height, dx, dy)?;
    let soup = grid_soup(width, height, &z, dx, dy);
    finish(path, soup, width, height)
}

/// The grid's extent, (width − 1)·dx by (height − 1)·dy, must be a finite number.
pub(super) fn check_extent(
    path: &Path,
    width: usize,
    height: usize,
    dx: f64,
    dy: f64,
) -> Result<(), MeshError> {
    for (axis, n, d) in [("x", width, dx), ("y", height, dy)] {
        let extent = (n.saturating_sub(1)) as f64 * d;
        if !extent.is_finite() {
            return Err(not_grid(
                path,
                format!(
                    "the grid's {axis} extent ({} steps × spacing {d:e}) overflows the largest \
                     number ({:e}): expected a spacing up to {:e}",
                    n - 1,
                    f64::MAX,
                    f64::MAX / (n - 1).max(1) as f64
                ),
            ));
        }
    }
    Ok(())
}

pub(super) fn spacing(path: &Path, given: Option<f64>, default: f64) -> Result<f64, MeshError> {
    match given {
        None => Ok(default),
        Some(s) if s.is_finite() && s > 0.0 => Ok(s),
        Some(s) => Err(not_grid(
            path,
            format!("grid spacing {s} is not a positive finite number"),
        )),
    }
}

pub(super) fn finish(
    path: &Path,
    mut soup: PolygonSoup,
    width: usize,
    height: usize,
) -> Result<PolygonSoup, MeshError> {
    if soup.num_faces() == 0 {
        return Err(not_grid(
            path,
            format!("the {width} × {height} grid has no cell whose four corners are all present"),
        ));
    }
    soup.notes
        .insert(0, format!("height field: {width} × {height} grid points"));
    Ok(soup)
}

/// Reads an `x y z` point list.
pub fn read_xyz(path: &Path, bytes: &[u8]) -> Result<PolygonSoup, MeshError> {
    let text = super::utf8_text(path, bytes)?;
    let mut points = Vec::new();
    for (l, line) in text.lines().enumerate() {
        let t = line.trim();
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        let parse_error = |message: String| MeshError::Parse {
            path: path.to_path_buf(),
            line: l + 1,
            message,
        };
        let fields: Vec<&str> = t
            .split(|c: char| c == ',' || c == ';' || c.is_whitespace())
            .filter(|s| !s.is_empty())
            .collect();
        if fields.len() != 3 {
            return Err(parse_error(format!(
                "{} values, expected three (x y z)",
                fields.len()
            )));
        }
        let mut p = [0.0; 3];
        for (k, f) in fields.iter().enumerate() {
            p[k] = f
                .parse::<f64>()
                .map_err(|_| parse_error(format!("{f:?} is not a number")))?;
        }
        if !p.iter().all(|c| c.is_finite()) {
            return Err(MeshError::NonFinite {
                path: path.to_path_buf(),
                vertex: points.len(),
                line: Some(l + 1),
            });
        }
        points.push(DVec3::from_array(p));
        if points.len() > MAX_ELEMENTS {
            return Err(MeshError::TooLarge {
                path: path.to_path_buf(),
                what: "point",
                count: points.len(),
                limit: MAX_ELEMENTS,
            });
        }
    }
    points_to_grid(&points).map_err(|message| not_grid(path, message))
}

/// A 2-d k-d tree over points' (x, y), stored as a permutation in median-split order.
pub struct KdTree<'a> {
    points: &'a [DVec2],
    order: Vec<u32>,
}

impl<'a> KdTree<'a> {
    /// A tree over `points` (kept by reference).
    pub fn new(points: &'a [DVec2]) -> KdTree<'a> {
        let mut order: Vec<u32> = (0..points.len() as u32).collect();
        fn build(points: &[DVec2], idx: &mut [u32], axis: usize) {
            if idx.len() <= 1 {
                return;
            }
            let mid = idx.len() / 2;
            idx.select_nth_unstable_by(mid, |&a, &b| {
                let (pa, pb) = (points[a as usize], points[b as usize]);
                pa[axis].total_cmp(&pb[axis]).then(a.cmp(&b))
            });
            let (left, right) = idx.split_at_mut(mid);
            build(points, left, 1 - axis);
            build(points, &mut right[1..], 1 - axis);
        }
        build(points, &mut order, 0);
        KdTree { points, order }
    }

    /// The `k` points nearest `q` as (squared distance, index), nearest first; ties by
    /// index, so the answer does not depend on the input order.
    pub fn nearest(&self, q: DVec2, k: usize) -> Vec<(f64, u32)> {
        let mut best: Vec<(f64, u32)> = Vec::with_capacity(k + 1);
        self.search(&self.order, 0, q, k, &mut best);
        best
    }

    fn search(&self, idx: &[u32], axis: usize, q: DVec2, k: usize, best: &mut Vec<(f64, u32)>) {
        if idx.is_empty() {
            return;
        }
        let mid = idx.len() / 2;
        let i = idx[mid];
        let p = self.points[i as usize];
        let d = p.distance_squared(q);
        let entry = (d, i);
        if best.len() < k || entry < best[best.len() - 1] {
            let at = best.partition_point(|e| *e < entry);
            best.insert(at, entry);
            best.truncate(k);
        }
        let delta = q[axis] - p[axis];
        let (near, far) = if delta < 0.0 {
            (&idx[..mid], &idx[mid + 1..])
        } else {
            (&idx[mid + 1..], &idx[..mid])
        };
        self.search(near, 1 - axis, q, k, best);
        if best.len() < k || delta * delta <= best[best.len() - 1].0 {
            self.search(far, 1 - axis, q, k, best);
        }
    }
}

/// Links points to their grid neighbours and returns the grid's quads, in grid order
/// (independent of the points' order). The error says which points are not grid-like and
/// why.
pub fn points_to_grid(points: &[DVec3]) -> Result<PolygonSoup, String> {
    let n = points.len();
    if n < 4 {
        return Err(format!("{n} points, expected at least 4 (one grid cell)"));
    }
    let xy: Vec<DVec2> = points.iter().map(|p| p.truncate()).collect();
    let tree = KdTree::new(&xy);
    let at = |i: u32| {
        let p = points[i as usize];
        format!("point {} ({}, {}, {})", i + 1, p.x, p.y, p.z)
    };

    // Spacing: the median distance to the nearest other point; no point may sit much
    // closer to another than that.
    let nearest: Vec<(f64, u32)> = (0..n)
        .map(|i| {
            let r = tree.nearest(xy[i], 2);
            let other = r.iter().find(|e| e.1 != i as u32).copied().unwrap_or(r[0]);
            (other.0.sqrt(), other.1)
        })
        .collect();
    let mut d: Vec<f64> = nearest.iter().map(|e| e.0).collect();
    let h = *d.select_nth_unstable_by(n / 2, f64::total_cmp).1;
    if !(h > 0.0) {
        return Err("most points coincide in (x, y), expected distinct grid points".into());
    }
    if let Some(i) = (0..n).find(|&i| nearest[i].0 < 0.5 * h) {
        return Err(format!(
            "{} and {} are {:.3e} apart in (x, y), less than half the grid spacing {h:.3e}: expected one point per grid node",
            at(i as u32),
            at(nearest[i].1),
            nearest[i].0
        ));
    }

    // Grid directions from a point near the middle: its nearest neighbour is one step (along
    // the shorter spacing), and its nearest point off that line the other step (however
    // anisotropic the spacing; at a corner or on a 2 × N grid too). The search widens until
    // such a point is found.
    let (lo, hi) = xy
        .iter()
        .fold((xy[0], xy[0]), |(a, b), p| (a.min(*p), b.max(*p)));
    let centre = (lo + hi) * 0.5;
    let candidates = tree.nearest(centre, 16.min(n));
    let mut basis = None;
    'search: for &(_, c) in &candidates {
        let o = xy[c as usize];
        let mut k = 9usize;
        loop {
            let near = tree.nearest(o, k.min(n));
            let steps: Vec<DVec2> = near
                .iter()
                .filter(|e| e.1 != c)
                .map(|e| xy[e.1 as usize] - o)
                .collect();
            if let Some(&a) = steps.first() {
                let off_line = steps
                    .iter()
                    .find(|d| a.perp_dot(**d).abs() > 0.5 * a.length() * d.length());
                if let Some(&b) = off_line {
                    // u: the direction closer to +x; v anticlockwise from it.
                    let (mut u, mut v) = if a.x.abs() >= b.x.abs() {
                        (a, b)
                    } else {
                        (b, a)
                    };
                    if u.x < 0.0 {
                        u = -u;
                    }
                    if u.perp_dot(v) < 0.0 {
                        v = -v;
                    }
                    basis = Some((c, u, v));
                    break 'search;
                }
            }
            if k >= n {
                break;
            }
            k = (k * 4).min(n);
        }
    }
    let Some((start, u, v)) = basis else {
        return Err(format!(
            "all points lie on one line through {}, expected a grid of rows and columns",
            at(candidates[0].1)
        ));
    };
    let det = u.perp_dot(v);
    let to_grid = |d: DVec2| DVec2::new(d.perp_dot(v) / det, u.perp_dot(d) / det);

    // Breadth-first over grid steps.
    let mut node: Vec<Option<(i64, i64)>> = vec![None; n];
    let mut cell: HashMap<(i64, i64), u32> = HashMap::with_capacity(n);
    node[start as usize] = Some((0, 0));
    cell.insert((0, 0), start);
    let mut queue = std::collections::VecDeque::from([start]);
    while let Some(p) = queue.pop_front() {
        let (a, b) = node[p as usize].unwrap_or((0, 0));
        // The point nearest each of the four grid steps from p (however unequal the two
        // spacings are).
        for step in [u, -u, v, -v] {
            let Some(&(_, q)) = tree.nearest(xy[p as usize] + step, 1).first() else {
                continue;
            };
            if q == p {
                continue;
            }
            let c = to_grid(xy[q as usize] - xy[p as usize]);
            let r = c.round();
            let step = (r.x.abs() + r.y.abs()) as i64;
            if step != 1 || (c - r).length() > 0.25 {
                continue;
            }
            let target = (a + r.x as i64, b + r.y as i64);
            match node[q as usize] {
                Some(t) if t != target => {
                    return Err(format!(
                        "{} is grid node {:?} seen from one neighbour but {:?} seen from {}: the grid is too distorted to link by nearest neighbours",
                        at(q), t, target, at(p)
                    ))
                }
                Some(_) => {}
                None => {
                    if let Some(&other) = cell.get(&target) {
                        return Err(format!(
                            "{} and {} both fall on grid node {:?}: expected one point per node",
                            at(q),
                            at(other),
                            target
                        ));
                    }
                    node[q as usize] = Some(target);
                    cell.insert(target, q);
                    queue.push_back(q);
                }
            }
        }
    }
    let unlinked: Vec<u32> = (0..n as u32)
        .filter(|&i| node[i as usize].is_none())
        .collect();
    if !unlinked.is_empty() {
        let names: Vec<String> = unlinked.iter().take(3).map(|&i| at(i)).collect();
        return Err(format!(
            "{} of {n} points are not linked to the grid ({}{}): none of their nearest points is one grid step ({:.3e}, {:.3e}) or ({:.3e}, {:.3e}) away",
            unlinked.len(),
            names.join("; "),
            if unlinked.len() > 3 { "; …" } else { "" },
            u.x, u.y, v.x, v.y
        ));
    }

    // Grid order: rows (j) then columns (i), from the smallest node.
    let (i0, j0) = node
        .iter()
        .flatten()
        .fold((i64::MAX, i64::MAX), |(a, b), &(i, j)| (a.min(i), b.min(j)));
    let mut order: Vec<u32> = (0..n as u32).collect();
    let key = |p: u32| {
        let (i, j) = node[p as usize].unwrap_or((0, 0));
        (j - j0, i - i0)
    };
    order.sort_unstable_by_key(|&p| key(p));
    let mut index = vec![0u32; n];
    let mut soup = PolygonSoup::new();
    for (k, &p) in order.iter().enumerate() {
        index[p as usize] = k as u32;
        soup.positions.push(points[p as usize]);
    }
    let id = |i: i64, j: i64| cell.get(&(i, j)).map(|&p| index[p as usize]);
    for &p in &order {
        let (i, j) = node[p as usize].unwrap_or((0, 0));
        if let (Some(a), Some(b), Some(c), Some(d)) =
            (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1))
        {
            soup.push_face(&[a, b, c, d]);
        }
    }
    if soup.num_faces() == 0 {
        return Err("no four linked points form a grid cell".into());
    }
    let (w, h) = node.iter().flatten().fold((0, 0), |(w, h), &(i, j)| {
        (w.max(i - i0 + 1), h.max(j - j0 + 1))
    });
    drop_unused(&mut soup);
    soup.notes.insert(
        0,
        format!(
            "point grid: {n} points linked to their grid neighbours ({w} × {h} nodes, steps ({:.4e}, {:.4e}) and ({:.4e}, {:.4e}))",
            u.x, u.y, v.x, v.y
        ),
    );
    Ok(soup)
}
