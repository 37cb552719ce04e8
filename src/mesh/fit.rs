//! Local quadric fits: `z = a x² + b xy + c y² + d x + e y` through a vertex's neighbours in
//! the tangent plane of a normal. Used by the quad conversion (placing new points on the
//! surface rather than on flat faces) and by the curvature baselines downstream.

use glam::DVec3;

/// A quadric fitted at a vertex, in the frame (t1, t2, n) of its normal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuadricFit {
    /// The vertex fitted at.
    pub origin: DVec3,
    /// The first tangent direction.
    pub t1: DVec3,
    /// The second tangent direction.
    pub t2: DVec3,
    /// The normal the quadric is a height over.
    pub n: DVec3,
    /// (a, b, c, d, e).
    pub coefficients: [f64; 5],
}

impl QuadricFit {
    /// Least squares through `neighbours` (positions) around `origin`, in the tangent plane
    /// of the unit `normal`. Coordinates are scaled by the mean distance first, so the
    /// 5 × 5 system is well conditioned at any size. `None` with fewer than 5 neighbours,
    /// a non-finite normal or a singular system.
    pub fn new(
        origin: DVec3,
        normal: DVec3,
        neighbours: impl Iterator<Item = DVec3> + Clone,
    ) -> Option<QuadricFit> {
        if !normal.is_finite() {
            return None;
        }
        let n = normal;
        let (t1, t2) = n.any_orthonormal_pair();
        let (count, total) = neighbours
            .clone()
            .fold((0usize, 0.0), |(c, s), p| (c + 1, s + p.distance(origin)));
        if count < 5 {
            return None;
        }
        let scale = total / count as f64;
        if !(scale > 0.0) {
            return None;
        }
        let mut ata = [[0.0; 5]; 5];
        let mut atb = [0.0; 5];
        for p in neighbours {
            let d = (p - origin) / scale;
            let (x, y, z) = (d.dot(t1), d.dot(t2), d.dot(n));
            let row = [x * x, x * y, y * y, x, y];
            for i in 0..5 {
                atb[i] += row[i] * z;
                for j in i..5 {
                    ata[i][j] += row[i] * row[j];
                }
            }
        }
        // The lower triangle mirrors the upper one (the normal matrix is symmetric).
        for (i, j) in (0..5).flat_map(|i| (0..i).map(move |j| (i, j))) {
            ata[i][j] = ata[j][i];
        }
        let s = solve5(ata, atb)?;
        // z/s = q(x/s, y/s): second-order terms scale by 1/s, first-order ones not at all.
        Some(QuadricFit {
            origin,
            t1,
            t2,
            n,
            coefficients: [s[0] / scale, s[1] / scale, s[2] / scale, s[3], s[4]],
        })
    }

    /// `K = (4ac − b²) / (1 + d² + e²)²` at the origin.
    pub fn gaussian(&self) -> f64 {
        let [a, b, c, d, e] = self.coefficients;
        let w = 1.0 + d * d + e * e;
        (4.0 * a * c - b * b) / (w * w)
    }

    /// The fitted second fundamental form applied to t1 and to t2, as 3D tangent vectors:
    /// `H = [[2a, b], [b, 2c]]` in (t1, t2) (the slope's metric factor left out: only its
    /// shape is used).
    pub fn hessian_3d(&self) -> [DVec3; 2] {
        let [a, b, c, ..] = self.coefficients;
        hessian_3d(self.t1, self.t2, [a, b, c])
    }

    /// The point of the fitted surface above (or below) `x`: `x` moved along n onto it.
    pub fn lift(&self, x: DVec3) -> DVec3 {
        let d = x - self.origin;
        let (u, w) = (d.dot(self.t1), d.dot(self.t2));
        let [a, b, c, e1, e2] = self.coefficients;
        let z = a * u * u + b * u * w + c * w * w + e1 * u + e2 * w;
        self.origin + self.t1 * u + self.t2 * w + self.n * z
    }
}

/// [`QuadricFit::hessian_3d`] from the tangent directions and the coefficients (a, b, c).
pub fn hessian_3d(t1: DVec3, t2: DVec3, [a, b, c]: [f64; 3]) -> [DVec3; 2] {
    [t1 * (2.0 * a) + t2 * b, t1 * b + t2 * (2.0 * c)]
}

/// Gaussian elimination with partial pivoting; `None` when (nearly) singular.
fn solve5(mut a: [[f64; 5]; 5], mut b: [f64; 5]) -> Option<[f64; 5]> {
    let norm = a.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    for col in 0..5 {
        let pivot = (col..5).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if !(a[pivot][col].abs() > 1e-12 * norm) {
            return None;
        }
        a.swap(col, pivot);
        b.swap(col, pivot);
        for row in col + 1..5 {
            let factor = a[row][col] / a[col][col];
            let pivot_row = a[col];
            for (x, p) in a[row].iter_mut().zip(pivot_row).skip(col) {
                *x -= factor * p;
            }
            b[row] -= factor * b[col];
        }
    }
    let mut x = [0.0; 5];
    for row in (0..5).rev() {
        let rest: f64 = (row + 1..5).map(|k| a[row][k] * x[k]).sum();
        x[row] = (b[row] - rest) / a[row][row];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}
