//! Orbit camera: yaw/pitch about a target, distance, perspective or orthographic, in f64;
//! matrices for wgpu's clip space (right-handed, depth 0..1).

use glam::{DMat4, DVec3, DVec4};

#[derive(Clone, Copy, Debug, PartialEq)]
/// An orbit camera.
pub struct Camera {
    /// The point it orbits and looks at.
    pub target: DVec3,
    /// Distance from the target to the eye.
    pub distance: f64,
    /// Rotation about +z, radians.
    pub yaw: f64,
    /// Elevation above the xy plane, radians.
    pub pitch: f64,
    /// Vertical field of view, radians.
    pub fov_y: f64,
    /// Orthographic instead of perspective projection.
    pub orthographic: bool,
    /// Radius of the scene, for the clip planes.
    pub scene_radius: f64,
}

impl Default for Camera {
    fn default() -> Self {
        Camera {
            target: DVec3::ZERO,
            distance: 4.0,
            yaw: -0.9,
            pitch: 0.55,
            fov_y: 0.7,
            orthographic: false,
            scene_radius: 1.0,
        }
    }
}

impl Camera {
    /// A camera looking at a bounding sphere from the default direction.
    pub fn fit(centre: DVec3, radius: f64, orthographic: bool) -> Camera {
        let mut c = Camera {
            orthographic,
            ..Camera::default()
        };
        c.frame(centre, radius);
        c
    }

    /// Keeps the direction, moves so that the sphere fills the view.
    pub fn frame(&mut self, centre: DVec3, radius: f64) {
        let radius = if radius > 0.0 { radius } else { 1.0 };
        self.target = centre;
        self.scene_radius = radius;
        self.distance = radius / (0.5 * self.fov_y).sin() * 1.1;
    }

    /// Keeps the direction and moves so that `points` fill the view of aspect `aspect`
    /// (width / height) with a 5 % margin, looking at the centre of their extent on screen:
    /// a flat or elongated surface fills the view instead of its bounding sphere.
    pub fn frame_points(&mut self, points: &[DVec3], aspect: f64) {
        if points.is_empty() {
            return;
        }
        let (s, u, f) = self.basis();
        // Centre the points' extent in the view's right/up plane (and in depth).
        let (mut lo, mut hi) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
        for p in points {
            let q = DVec3::new(p.dot(s), p.dot(u), p.dot(f));
            lo = lo.min(q);
            hi = hi.max(q);
        }
        let c = (lo + hi) * 0.5;
        let centre = s * c.x + u * c.y + f * c.z;
        let ty = (0.5 * self.fov_y).tan();
        let tx = ty * aspect.max(1e-3);
        let mut d: f64 = 0.0;
        for p in points {
            let q = *p - centre;
            let (x, y, z) = (q.dot(s).abs(), q.dot(u).abs(), q.dot(f));
            d = if self.orthographic {
                d.max(x / tx).max(y / ty)
            } else {
                // A point at depth z beyond the target is seen at distance d + z.
                d.max(x / tx - z).max(y / ty - z)
            };
        }
        self.target = centre;
        self.scene_radius = points
            .iter()
            .map(|p| p.distance(centre))
            .fold(0.0, f64::max)
            .max(1e-300);
        self.distance = (d * 1.05).max(self.scene_radius * 0.05);
    }

    /// The view's right, up and forward directions (+z up, or +y when looking along z).
    fn basis(&self) -> (DVec3, DVec3, DVec3) {
        let f = self.forward();
        let up = if f.cross(DVec3::Z).length() < 1e-9 {
            DVec3::Y
        } else {
            DVec3::Z
        };
        let s = f.cross(up).normalize();
        (s, s.cross(f), f)
    }

    /// The unit direction it looks in.
    pub fn forward(&self) -> DVec3 {
        -DVec3::new(
            self.pitch.cos() * self.yaw.cos(),
            self.pitch.cos() * self.yaw.sin(),
            self.pitch.sin(),
        )
    }

    /// Where the eye is.
    pub fn eye(&self) -> DVec3 {
        self.target - self.forward() * self.distance
    }

    /// World-to-view, looking from the eye at the target with +z up.
    pub fn view(&self) -> DMat4 {
        let (s, u, f) = self.basis();
        let e = self.eye();
        DMat4::from_cols(
            DVec4::new(s.x, u.x, -f.x, 0.0),
            DVec4::new(s.y, u.y, -f.y, 0.0),
            DVec4::new(s.z, u.z, -f.z, 0.0),
            DVec4::new(-s.dot(e), -u.dot(e), f.dot(e), 1.0),
        )
    }

    /// Near and far clip distances.
    pub fn clip_planes(&self) -> (f64, f64) {
        let far = self.distance + 2.0 * self.scene_radius;
        // Not closer than 5 % of the distance to the target: a near plane far smaller than
        // what is looked at wastes the depth buffer's precision (back faces bleed through).
        let near = (self.distance - 2.0 * self.scene_radius).max(self.distance * 0.05);
        (near, far)
    }

    /// View-to-clip for an aspect ratio width / height.
    pub fn projection(&self, aspect: f64) -> DMat4 {
        let (near, far) = self.clip_planes();
        let aspect = if aspect > 0.0 { aspect } else { 1.0 };
        if self.orthographic {
            let h = self.distance * (0.5 * self.fov_y).tan();
            let w = h * aspect;
            DMat4::from_cols(
                DVec4::new(1.0 / w, 0.0, 0.0, 0.0),
                DVec4::new(0.0, 1.0 / h, 0.0, 0.0),
                DVec4::new(0.0, 0.0, 1.0 / (near - far), 0.0),
                DVec4::new(0.0, 0.0, near / (near - far), 1.0),
            )
        } else {
            let f = 1.0 / (0.5 * self.fov_y).tan();
            DMat4::from_cols(
                DVec4::new(f / aspect, 0.0, 0.0, 0.0),
                DVec4::new(0.0, f, 0.0, 0.0),
                DVec4::new(0.0, 0.0, far / (near - far), -1.0),
                DVec4::new(0.0, 0.0, near * far / (near - far), 0.0),
            )
        }
    }

    /// World to clip space for a view of width / height `aspect`.
    pub fn view_projection(&self, aspect: f64) -> DMat4 {
        self.projection(aspect) * self.view()
    }

    /// The world ray through normalised device coordinates (x, y ∈ [-1, 1], y up).
    pub fn ray(&self, ndc: [f64; 2], aspect: f64) -> (DVec3, DVec3) {
        let inv = self.view_projection(aspect).inverse();
        let near = inv.project_point3(DVec3::new(ndc[0], ndc[1], 0.0));
        let far = inv.project_point3(DVec3::new(ndc[0], ndc[1], 1.0));
        (near, (far - near).normalize())
    }

    /// Screen position (NDC) of a world point; `None` behind the eye.
    pub fn project(&self, p: DVec3, aspect: f64) -> Option<[f64; 2]> {
        let c = self.view_projection(aspect) * p.extend(1.0);
        (c.w > 0.0).then(|| [c.x / c.w, c.y / c.w])
    }

    /// Rotates by a mouse drag (in points).
    pub fn orbit(&mut self, dx: f64, dy: f64) {
        self.yaw -= dx * 0.008;
        self.pitch = (self.pitch + dy * 0.008).clamp(-1.55, 1.55);
    }

    /// Moves the target by a drag of (dx, dy) points in a viewport `height` points tall.
    pub fn pan(&mut self, dx: f64, dy: f64, height: f64) {
        let f = self.forward();
        let s = f.cross(DVec3::Z).try_normalize().unwrap_or(DVec3::X);
        let u = s.cross(f);
        let scale = 2.0 * self.distance * (0.5 * self.fov_y).tan() / height.max(1.0);
        self.target += (-s * dx + u * dy) * scale;
    }

    /// Zooms by `factor` (> 1 moves closer).
    pub fn zoom(&mut self, factor: f64) {
        if factor > 0.0 {
            self.distance =
                (self.distance / factor).clamp(self.scene_radius * 1e-4, self.scene_radius * 1e3);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_target_projects_to_the_centre_and_rays_go_back_through_it() {
        for ortho in [false, true] {
            let mut c = Camera::fit(DVec3::new(1.0, 2.0, 3.0), 2.0, ortho);
            c.orbit(40.0, -25.0);
            let p = c.project(c.target, 1.5).unwrap();
            assert!(p[0].abs() < 1e-12 && p[1].abs() < 1e-12, "{p:?}");
            let q = DVec3::new(1.5, 1.7, 3.2);
            let ndc = c.project(q, 1.5).unwrap();
            let (o, d) = c.ray(ndc, 1.5);
            let miss = (q - o).cross(d).length();
            assert!(miss < 1e-9, "ray misses by {miss}");
        }
    }

    #[test]
    fn framing_points_fills_the_view_without_cutting_them() {
        // A flat, wide patch (the peaks' shape): 6 × 6 with heights of ±1.
        let pts: Vec<DVec3> = (0..=20)
            .flat_map(|i| {
                (0..=20).map(move |j| {
                    let (x, y) = (i as f64 * 0.3 - 3.0, j as f64 * 0.3 - 3.0);
                    DVec3::new(x, y, (x * y).sin())
                })
            })
            .collect();
        for ortho in [false, true] {
            let mut c = Camera::fit(DVec3::ZERO, 4.3, ortho);
            let aspect = 1.6;
            c.frame_points(&pts, aspect);
            let ndc: Vec<[f64; 2]> = pts.iter().map(|p| c.project(*p, aspect).unwrap()).collect();
            let max = |k: usize| ndc.iter().map(|q| q[k].abs()).fold(0.0, f64::max);
            assert!(max(0) <= 1.0 && max(1) <= 1.0, "cut: {} {}", max(0), max(1));
            // It fills one direction to within the 5 % margin (and a little perspective).
            assert!(max(0).max(max(1)) > 0.85, "fills {} × {}", max(0), max(1));
        }
    }
}
