//! Level plots: face values projected onto a plane (XY, YZ, XZ, or the (n1, n2) label
//! plane) as a filled level plot with isolines, rasterised into an RGBA image with the face
//! under every pixel (for picking from the plot).

use crate::colour::ColourScale;
use crate::gravity::labelling::Labelling;
use crate::mesh::QuadMesh;

/// The plane the surface is projected onto.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, Hash, Default, serde::Serialize, serde::Deserialize,
)]
pub enum Plane {
    #[default]
    /// Projected onto the xy plane.
    XY,
    /// Projected onto the yz plane.
    YZ,
    /// Projected onto the xz plane.
    XZ,
    /// The integer labels (n1, n2).
    Labels,
}

impl Plane {
    /// Every plane, in the order the viewer lists them.
    pub const ALL: [Plane; 4] = [Plane::XY, Plane::YZ, Plane::XZ, Plane::Labels];
    /// Its name on screen.
    pub fn name(self) -> &'static str {
        match self {
            Plane::XY => "XY",
            Plane::YZ => "YZ",
            Plane::XZ => "XZ",
            Plane::Labels => "(n1, n2)",
        }
    }
    /// The names of its horizontal and vertical axes.
    pub fn axes(self) -> (&'static str, &'static str) {
        match self {
            Plane::XY => ("x", "y"),
            Plane::YZ => ("y", "z"),
            Plane::XZ => ("x", "z"),
            Plane::Labels => ("n1", "n2"),
        }
    }
}

/// A rasterised level plot. Pixel (i, j) is row j from the top.
#[derive(Clone, Debug)]
pub struct Raster {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// RGBA8, sRGB; alpha 0 where no face projects.
    pub rgba: Vec<u8>,
    /// The face seen at each pixel, `u32::MAX` for none.
    pub face: Vec<u32>,
    /// Plot coordinates of the image: (u_min, v_min, u_max, v_max).
    pub bounds: [f64; 4],
}

impl Raster {
    /// The face at plot coordinates (u, v), if any.
    pub fn face_at(&self, u: f64, v: f64) -> Option<usize> {
        let [u0, v0, u1, v1] = self.bounds;
        let i = ((u - u0) / (u1 - u0) * self.width as f64).floor();
        let j = ((v1 - v) / (v1 - v0) * self.height as f64).floor();
        if i < 0.0 || j < 0.0 || i >= self.width as f64 || j >= self.height as f64 {
            return None;
        }
        let f = self.face[j as usize * self.width + i as usize];
        (f != u32::MAX).then_some(f as usize)
    }
}

/// Per-vertex values: the mean of the finite values of the faces around each vertex.
pub fn vertex_values(mesh: &QuadMesh, faces: &[[u32; 4]], face_values: &[f64]) -> Vec<f64> {
    let mut sum = vec![0.0; mesh.positions.len()];
    let mut n = vec![0u32; mesh.positions.len()];
    for (f, q) in faces.iter().enumerate() {
        let v = face_values[f];
        if v.is_finite() {
            for &i in q {
                sum[i as usize] += v;
                n[i as usize] += 1;
            }
        }
    }
    sum.iter()
        .zip(&n)
        .map(|(s, &k)| if k > 0 { s / k as f64 } else { f64::NAN })
        .collect()
}

/// Rasterises `face_values` on `plane` into an image at most `max_size` pixels on its
/// longer side, in `levels` filled levels of `scale` with isolines between them. On the
/// geometric planes values are interpolated from vertex means and the face nearest the
/// viewer (largest third coordinate) wins; on the label plane each (n1, n2) cell shows its
/// face's value.
// Each argument is one independent choice of the plot; a struct would only rename them.
#[allow(clippy::too_many_arguments)]
pub fn level_plot(
    mesh: &QuadMesh,
    faces: &[[u32; 4]],
    labelling: Option<&Labelling>,
    face_values: &[f64],
    scale: &ColourScale,
    plane: Plane,
    levels: usize,
    max_size: usize,
) -> Raster {
    let levels = levels.max(1);
    let project = |p: glam::DVec3| -> [f64; 3] {
        match plane {
            Plane::XY | Plane::Labels => [p.x, p.y, p.z],
            Plane::YZ => [p.y, p.z, p.x],
            Plane::XZ => [p.x, p.z, -p.y],
        }
    };
    let (bounds, width, height) = match (plane, labelling) {
        (Plane::Labels, Some(l)) => {
            let (mut a, mut b) = ((i32::MAX, i32::MAX), (i32::MIN, i32::MIN));
            for c in &l.cells {
                a = (a.0.min(c.n1), a.1.min(c.n2));
                b = (b.0.max(c.n1), b.1.max(c.n2));
            }
            let w = (b.0 - a.0 + 1).max(1) as usize;
            let h = (b.1 - a.1 + 1).max(1) as usize;
            (
                [
                    a.0 as f64 - 0.5,
                    a.1 as f64 - 0.5,
                    b.0 as f64 + 0.5,
                    b.1 as f64 + 0.5,
                ],
                w,
                h,
            )
        }
        _ => {
            let mut lo = [f64::INFINITY; 2];
            let mut hi = [f64::NEG_INFINITY; 2];
            for p in &mesh.positions {
                let q = project(*p);
                for k in 0..2 {
                    lo[k] = lo[k].min(q[k]);
                    hi[k] = hi[k].max(q[k]);
                }
            }
            let (du, dv) = ((hi[0] - lo[0]).max(1e-300), (hi[1] - lo[1]).max(1e-300));
            let max_size = max_size.max(8) as f64;
            let (w, h) = if du >= dv {
                (max_size, (max_size * dv / du).max(8.0))
            } else {
                ((max_size * du / dv).max(8.0), max_size)
            };
            ([lo[0], lo[1], hi[0], hi[1]], w as usize, h as usize)
        }
    };
    let n = width * height;
    let mut value = vec![f64::NAN; n];
    let mut face = vec![u32::MAX; n];
    let mut depth = vec![f64::NEG_INFINITY; n];
    let [u0, v0, u1, v1] = bounds;
    let to_px = |u: f64, v: f64| {
        (
            (u - u0) / (u1 - u0) * width as f64,
            (v1 - v) / (v1 - v0) * height as f64,
        )
    };
    if let (Plane::Labels, Some(l)) = (plane, labelling) {
        for &f in l.bfs_order.iter() {
            let c = l.cells[f];
            let i = (c.n1 as f64 - u0 - 0.5) as usize;
            let j = height - 1 - (c.n2 as f64 - v0 - 0.5) as usize;
            let k = j * width + i;
            if face[k] == u32::MAX {
                face[k] = f.0;
                value[k] = face_values[f.index()];
            }
        }
    } else {
        let vv = vertex_values(mesh, faces, face_values);
        for (f, q) in faces.iter().enumerate() {
            let p = q.map(|i| {
                let r = project(mesh.positions[i as usize]);
                let (x, y) = to_px(r[0], r[1]);
                (x, y, r[2], vv[i as usize])
            });
            for t in [[p[0], p[1], p[2]], [p[0], p[2], p[3]]] {
                raster_triangle(t, width, height, |k, val, d| {
                    if d >= depth[k] {
                        depth[k] = d;
                        face[k] = f as u32;
                        value[k] = if face_values[f].is_nan() {
                            f64::NAN
                        } else {
                            val
                        };
                    }
                });
            }
        }
    }
    // Level index per pixel; NaN gets its own class.
    let level = |v: f64| -> i64 {
        if v.is_nan() {
            return i64::MIN;
        }
        (scale.normalise(v) * levels as f64).floor() as i64
    };
    let idx: Vec<i64> = value.iter().map(|&v| level(v)).collect();
    let mut rgba = vec![0u8; n * 4];
    for k in 0..n {
        if face[k] == u32::MAX {
            continue;
        }
        let c = if value[k].is_nan() {
            scale.nan
        } else {
            let l = idx[k];
            let t = (l.clamp(0, levels as i64 - 1) as f64 + 0.5) / levels as f64;
            if (l < 0 && scale.below.is_some()) || (l >= levels as i64 && scale.above.is_some()) {
                scale.colour(value[k])
            } else {
                // The level's middle position on the scale (not its middle value: on a
                // symmetric-log or equalised scale those differ).
                scale.colour_at(t)
            }
        };
        let (i, j) = (k % width, k / width);
        let edge = (i + 1 < width && face[k + 1] != u32::MAX && idx[k + 1] != idx[k])
            || (j + 1 < height && face[k + width] != u32::MAX && idx[k + width] != idx[k]);
        let c = if edge && plane != Plane::Labels {
            c.map(|x| x / 4)
        } else {
            c
        };
        rgba[4 * k..4 * k + 4].copy_from_slice(&[c[0], c[1], c[2], 255]);
    }
    Raster {
        width,
        height,
        rgba,
        face,
        bounds,
    }
}

/// Calls `visit(pixel, value, depth)` for each pixel centre inside the triangle, with the
/// value and depth interpolated linearly.
fn raster_triangle(
    t: [(f64, f64, f64, f64); 3],
    width: usize,
    height: usize,
    mut visit: impl FnMut(usize, f64, f64),
) {
    let (x0, x1) = (
        t.iter().map(|p| p.0).fold(f64::INFINITY, f64::min),
        t.iter().map(|p| p.0).fold(f64::NEG_INFINITY, f64::max),
    );
    let (y0, y1) = (
        t.iter().map(|p| p.1).fold(f64::INFINITY, f64::min),
        t.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max),
    );
    let area = (t[1].0 - t[0].0) * (t[2].1 - t[0].1) - (t[2].0 - t[0].0) * (t[1].1 - t[0].1);
    if !(area.abs() > 1e-12) {
        return;
    }
    let i0 = (x0 - 0.5).ceil().max(0.0) as usize;
    let i1 = ((x1 - 0.5).floor().min(width as f64 - 1.0)).max(-1.0);
    let j0 = (y0 - 0.5).ceil().max(0.0) as usize;
    let j1 = ((y1 - 0.5).floor().min(height as f64 - 1.0)).max(-1.0);
    if i1 < 0.0 || j1 < 0.0 {
        return;
    }
    for j in j0..=j1 as usize {
        for i in i0..=i1 as usize {
            let (px, py) = (i as f64 + 0.5, j as f64 + 0.5);
            let w0 = ((t[1].0 - px) * (t[2].1 - py) - (t[2].0 - px) * (t[1].1 - py)) / area;
            let w1 = ((t[2].0 - px) * (t[0].1 - py) - (t[0].0 - px) * (t[2].1 - py)) / area;
            let w2 = 1.0 - w0 - w1;
            if w0 < -1e-9 || w1 < -1e-9 || w2 < -1e-9 {
                continue;
            }
            let value = w0 * t[0].3 + w1 * t[1].3 + w2 * t[2].3;
            let depth = w0 * t[0].2 + w1 * t[1].2 + w2 * t[2].2;
            visit(j * width + i, value, depth);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::colour::Colormap;
    use crate::generate::BuiltIn;

    #[test]
    fn a_height_field_covers_its_square_and_pixels_know_their_face() {
        let s = BuiltIn::Plane.generate(11); // 10 × 10 faces on [-1, 1]²
        let values: Vec<f64> = (0..100).map(|f| (f % 10) as f64).collect();
        let scale = ColourScale::new(Colormap::Viridis, 0.0, 9.0);
        let r = level_plot(
            &s.mesh,
            &s.mesh.faces,
            None,
            &values,
            &scale,
            Plane::XY,
            10,
            100,
        );
        assert_eq!((r.width, r.height), (100, 100));
        assert!(r.face.iter().all(|&f| f != u32::MAX));
        // Face (i, j) = (3, 7) covers x ∈ [-0.4, -0.2], y ∈ [0.4, 0.6].
        assert_eq!(r.face_at(-0.3, 0.5), Some(7 * 10 + 3));
        assert_eq!(r.face_at(5.0, 0.0), None);
    }

    #[test]
    fn levels_are_even_steps_of_the_scale_not_of_the_value() {
        // A heavy tail: most faces near 0, a few up to 100. On the equalised scale each of
        // the 10 levels is a tenth of the faces, so every level's colour shows; on a linear
        // reading of the range nine tenths would share the lowest level.
        let s = BuiltIn::Plane.generate(21);
        let values: Vec<f64> = (0..400)
            .map(|f| 100.0 * (f as f64 / 399.0).powi(9))
            .collect();
        let scale = ColourScale::new(Colormap::Viridis, 0.0, 100.0)
            .with_mode(crate::colour::ScaleMode::equalised_for(&values));
        let r = level_plot(
            &s.mesh,
            &s.mesh.faces,
            None,
            &values,
            &scale,
            Plane::XY,
            10,
            200,
        );
        let levels: Vec<[u8; 3]> = (0..10)
            .map(|l| scale.colour_at((l as f64 + 0.5) / 10.0))
            .collect();
        let mut count = [0usize; 10];
        for px in r.rgba.chunks(4) {
            if let Some(l) = levels.iter().position(|c| c[..] == px[..3]) {
                count[l] += 1;
            }
        }
        // Each level covers a few per cent of the picture at least (isolines aside).
        let total: usize = count.iter().sum();
        for c in count {
            assert!(c * 40 > total, "{count:?}");
        }
    }
}
