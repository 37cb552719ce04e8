//! `holonomy-2` (issue 12): the holonomy method made consistent at any valence and on
//! skewed, non-planar cells. README "Accuracy on irregular meshes" has the measurements.
//!
//! The holonomy `Φ_v` around a vertex is the integral of K over *some* region D_v: the
//! region of the surface whose normals sweep the loop of face normals around v (Gauss's
//! theorem, `∫_D K dA` = area of the Gauss image of D). On a lattice of parallelograms D_v
//! is the centroid dual cell; on any other mesh it is not, and dividing by the centroid
//! cell's area is wrong by O(1) (what the angle defect does too, and why neither
//! converges on irregular meshes). So:
//!
//! 1. **Connection.** The discrete Levi-Civita connection: the minimal rotation between
//!    the two faces' planes ([`levi_civita_links`]), whose holonomy around v is exactly the
//!    solid angle of the loop of face normals. The torsion-solved link angles of
//!    [`super::holonomy`] (with edges *projected* into each face's plane) differ from it by
//!    O(h²) per link on non-planar quads — the size of Φ_v itself — and make the method
//!    diverge on split meshes (measured; README). `Φ_v = wrap(Σ θ)` around v, so
//!    `Σ_v Φ_v = 2πχ` exactly on a closed mesh.
//! 2. **Region.** Each face's *normal point* `p_f`: where the surface is parallel to the
//!    face's plane. For a quad whose corners lie on a surface with second fundamental form
//!    H, the plane through both diagonals is parallel to the surface at the point p with
//!    `Δ_dᵀ H (p − m_d) = 0` for both diagonals d (Δ_d the diagonal, m_d its midpoint):
//!    the centroid for a parallelogram, whatever H, and otherwise a point that needs H only
//!    to leading order ([`normal_points`]). D_v is the polygon of its faces' normal points.
//! 3. `K_v = Φ_v / |D_v|` where D_v is well conditioned: `|D_v|` within a factor
//!    [`CONDITION`] of the centroid dual cell's area. Elsewhere (slivers whose normal
//!    points lie far outside, non-convex regions whose signed area nearly cancels) the
//!    ratio of two small numbers is noise, and K_v is the quadric fit's value at v instead;
//!    [`VertexValues::fitted`](super::VertexValues::fitted) marks those vertices. Faces
//!    take the mean of their corners.

use glam::{DMat2, DVec2, DVec3};

use super::baseline::{quadric_fit, vertex_normal, QuadricFit};
use super::holonomy::{dual_area, from_vertex_columns, per_interior_vertex, per_link, DualPieces};
use super::torsion::{polar, wrap};
use super::zweibein::Frame;
use super::{Curvature, FaceRow, Method, VertexValues};
use crate::mesh::fit::hessian_3d;

use crate::progress::{par_map_ids, Cancelled, Progress, Stage};
use crate::topology::{FaceData, FaceId, Topology, VertexData, VertexId};

/// How far (as a factor either way) a vertex's normal-point region may differ in area
/// from its centroid dual cell before its holonomy ratio is called ill-conditioned.
pub const CONDITION: f64 = 2.0;

/// The smallest ratio of the fitted second fundamental form's eigenvalues kept when
/// placing normal points (see `condition`, private).
pub const ANISOTROPY_FLOOR: f64 = 0.1;

/// The discrete Levi-Civita connection: `θ_{f←g}` per half-edge `4 f + k` (g across edge
/// k) is the angle that the minimal rotation taking g's plane onto f's carries g's frame
/// by, measured on the planes' common line `N_f × N_g` (which that rotation fixes);
/// across nearly coplanar faces, on the shared edge. NaN on the boundary.
pub fn levi_civita_links(
    topo: &Topology,
    positions: &[DVec3],
    frames: &FaceData<Frame>,
    progress: &dyn Progress,
) -> Result<FaceData<[f64; 4]>, Cancelled> {
    per_link(topo, Stage::Torsion, progress, |f, k, g| {
        let face = &topo.faces[f];
        let (own, other) = (&frames[f], &frames[g]);
        let axis = own.normal().cross(other.normal());
        let u = if axis.length_squared() > 1e-24 {
            axis
        } else {
            positions[face[(k + 1) & 3] as usize] - positions[face[k] as usize]
        };
        wrap(polar(other.project(u)) - polar(own.project(u)))
    })
}

/// Each face's normal point (see the module docs) as a 3D point in the face's plane
/// through its centroid (the plane of its frame, [`Frame::of_quad`]); `fits` gives H at
/// the vertices (the mean of a face's corners, carried into its frame). Where H is unknown
/// or the two conditions are degenerate (parabolic or flat surface, K ≈ 0) the point falls
/// back towards the centroid.
pub fn normal_points(
    topo: &Topology,
    positions: &[DVec3],
    fits: &VertexData<Fitted>,
    progress: &dyn Progress,
) -> Result<FaceData<DVec3>, Cancelled> {
    par_map_ids(
        topo.num_faces(),
        DVec3::NAN,
        Stage::Curvature,
        progress,
        |f: FaceId| {
            let face = &topo.faces[f];
            let p = face.map(|v| positions[v as usize]);
            let centroid = (p[0] + p[1] + p[2] + p[3]) * 0.25;
            // The face's frame, as `quad_frames` makes it.
            let frame = &Frame::of_quad(p).unwrap_or(Frame::NAN);
            let x = p.map(|q| frame.project(q - centroid));
            // H in the face's frame: the corners' fitted tensors, averaged.
            let mut h = DMat2::ZERO;
            let mut count = 0;
            for v in topo.corners(f) {
                if let Some(fit) = fits[v].get() {
                    let (t1, t2) = fit.tangents();
                    let [h1, h2] = hessian_3d(t1, t2, fit.second);
                    let apply = |t: DVec3| h1 * t1.dot(t) + h2 * t2.dot(t);
                    let (a1, a2) = (apply(frame.t1), apply(frame.t2));
                    h += DMat2::from_cols(
                        DVec2::new(frame.t1.dot(a1), frame.t2.dot(a1)),
                        DVec2::new(frame.t1.dot(a2), frame.t2.dot(a2)),
                    );
                    count += 1;
                }
            }
            if count == 0 {
                return centroid;
            }
            let h = h * (1.0 / count as f64);
            let h = condition((h + h.transpose()) * 0.5);
            let (d1, m1) = (x[2] - x[0], (x[0] + x[2]) * 0.5);
            let (d2, m2) = (x[3] - x[1], (x[1] + x[3]) * 0.5);
            let (r1, r2) = (h * d1, h * d2);
            // Least squares with a tiny pull to the centroid (the origin): exact for a
            // parallelogram (m1 = m2 = 0), defined when the diagonals' conditions coincide.
            let mu = 1e-9 * (r1.length_squared() + r2.length_squared());
            let ata = DMat2::from_cols(
                DVec2::new(r1.x * r1.x + r2.x * r2.x + mu, r1.x * r1.y + r2.x * r2.y),
                DVec2::new(r1.x * r1.y + r2.x * r2.y, r1.y * r1.y + r2.y * r2.y + mu),
            );
            let atb = r1 * r1.dot(m1) + r2 * r2.dot(m2);
            // Both sides are dimensionless (H Δ is), so the test does not depend on scale.
            let det = ata.determinant();
            let size = r1.length_squared() + r2.length_squared();
            if !(det.abs() > 1e-24 * size * size) || !mu.is_finite() {
                return centroid;
            }
            let q = ata.inverse() * atb;
            centroid + frame.t1 * q.x + frame.t2 * q.y
        },
    )
}

/// `H` with its smaller eigenvalue raised to at least `ALPHA` times the larger (keeping
/// its sign): near a parabolic line (K → 0) the normal point runs off along the ruling,
/// where the holonomy hardly changes; the bound keeps the region local there.
fn condition(h: DMat2) -> DMat2 {
    let alpha = ANISOTROPY_FLOOR;
    let (a, b, d) = (h.x_axis.x, h.y_axis.x, h.y_axis.y);
    let mean = 0.5 * (a + d);
    let radius = (0.25 * (a - d) * (a - d) + b * b).sqrt();
    let (l1, l2) = (mean + radius, mean - radius);
    let (big, small) = if l1.abs() >= l2.abs() {
        (l1, l2)
    } else {
        (l2, l1)
    };
    let floor = alpha * big.abs();
    if small.abs() >= floor {
        return h;
    }
    let new_small = if small < 0.0 { -floor } else { floor };
    // Eigenvector of `small`: (b, small − a) or (small − d, b).
    let e = if (small - a).abs() + b.abs() > (small - d).abs() + b.abs() {
        DVec2::new(b, small - a)
    } else {
        DVec2::new(small - d, b)
    };
    let Some(e) = e.try_normalize() else {
        return h;
    };
    let delta = new_small - small;
    h + DMat2::from_cols(e * (e.x * delta), e * (e.y * delta))
}

/// Signed area of vertex v's normal-point polygon, seen along its normal;
/// `n` is v's area-weighted normal (its quadric fit already holds it).
fn region_area(
    topo: &Topology,
    positions: &[DVec3],
    points: &FaceData<DVec3>,
    v: VertexId,
    n: DVec3,
) -> f64 {
    let o = positions[v.index()];
    let ring: Vec<DVec3> = topo.vertex_ring(v).map(|h| points[h.face()] - o).collect();
    let m = ring.len();
    (0..m)
        .map(|i| ring[i].cross(ring[(i + 1) % m]).dot(n))
        .sum::<f64>()
        * 0.5
}

/// What the method keeps of a vertex's quadric fit ([`QuadricFit`], 144 bytes): its normal
/// (the tangents follow from it, as the fit chose them), its second-order coefficients and
/// its Gaussian curvature — 56 bytes; [`Fitted::NONE`] (a NaN normal) where there is no fit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fitted {
    /// The normal the quadric is a height over.
    pub n: DVec3,
    /// The coefficients (a, b, c) of x², xy, y².
    pub second: [f64; 3],
    /// The fit's Gaussian curvature at the vertex.
    pub gaussian: f64,
}

impl Fitted {
    /// No fit (at the boundary, or where it failed).
    pub const NONE: Fitted = Fitted {
        n: DVec3::NAN,
        second: [f64::NAN; 3],
        gaussian: f64::NAN,
    };

    /// The fit, unless [`Fitted::NONE`].
    pub fn get(&self) -> Option<&Fitted> {
        (!self.n.is_nan()).then_some(self)
    }

    /// The summary of `fit` (a fit's normal is finite).
    pub fn of(fit: &QuadricFit) -> Fitted {
        let [a, b, c, ..] = fit.coefficients;
        Fitted {
            n: fit.n,
            second: [a, b, c],
            gaussian: fit.gaussian(),
        }
    }

    /// The fit's tangent directions (t1, t2), from its normal as [`QuadricFit::new`] makes
    /// them.
    pub fn tangents(&self) -> (DVec3, DVec3) {
        self.n.any_orthonormal_pair()
    }
}

/// The quadric fit at every vertex ([`Fitted::NONE`] at the boundary and where it fails),
/// summarised.
pub fn vertex_fits(
    topo: &Topology,
    positions: &[DVec3],
    progress: &dyn Progress,
) -> Result<VertexData<Fitted>, Cancelled> {
    // Face by face where the vertices are numbered at random (`par_vertex_map`): each
    // 2-ring read near the last.
    topo.par_vertex_map(Fitted::NONE, Stage::Curvature, progress, |v| {
        quadric_fit(topo, positions, v).map_or(Fitted::NONE, |fit| Fitted::of(&fit))
    })
}

/// `holonomy-2` from the face frames: Levi-Civita link angles, normal points from the
/// quadric fits, `K_v = Φ_v / |D_v|` or the fit where that is ill-conditioned. The frames
/// are taken and let go once the links are summed, and every intermediate is let go as
/// soon as the next no longer needs it (the peak of memory is the fits beside the normal
/// points).
pub fn curvature(
    topo: &Topology,
    positions: &[DVec3],
    frames: FaceData<Frame>,
    progress: &dyn Progress,
) -> Result<Curvature, Cancelled> {
    let phi = {
        let links = levi_civita_links(topo, positions, &frames, progress)?;
        drop(frames);
        let at = |h: crate::topology::HalfedgeId| links[h.face()][h.local()];
        per_interior_vertex(topo, progress, f64::NAN, |v| {
            wrap(topo.vertex_ring(v).map(|h| at(h.prev())).sum::<f64>())
        })?
    };
    // The centroid dual areas next, so that the per-face pieces are gone before the fits.
    let duals = {
        let pieces = DualPieces::of(topo, positions, progress)?;
        per_interior_vertex(topo, progress, f64::NAN, |v| dual_area(topo, &pieces, v))?
    };
    let fits = vertex_fits(topo, positions, progress)?;
    let points = normal_points(topo, positions, &fits, progress)?;
    // Per vertex: K_v, the area it divides by, and whether K_v is the fit's.
    let per_vertex = per_interior_vertex(topo, progress, (f64::NAN, f64::NAN, false), |v| {
        let fit = fits[v].get();
        let normal = fit.map_or_else(|| vertex_normal(topo, positions, v), |f| f.n);
        let area = region_area(topo, positions, &points, v, normal);
        let dual = duals[v];
        let conditioned = area * CONDITION >= dual && area <= dual * CONDITION;
        if conditioned {
            (phi[v] / area, area, false)
        } else {
            (fit.map_or(f64::NAN, |f| f.gaussian), area, true)
        }
    })?;
    drop((duals, fits, points));
    let vertices = VertexValues {
        phi,
        k: per_vertex.par_column(|x| x.0),
        area: per_vertex.par_column(|x| x.1),
        fitted: per_vertex.par_column(|x| x.2),
    };
    drop(per_vertex);
    from_vertex_columns(Method::Holonomy2, topo, vertices, progress, |_| {
        FaceRow::UNDEFINED
    })
}
