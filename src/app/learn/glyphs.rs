//! What a step draws on the surface: frames, zweibein, stencil, the closure of the quad,
//! a vector carried around the plaquette, with their labels.

use eframe::egui::Color32;
use glam::DVec3;

use crate::app::overlay::face_normal as normal;
use crate::app::render::LineVertex;
use crate::app::worker::{Loaded, Results};
use crate::gravity::story::CellStory;
use crate::topology::FaceId;

use super::content::Step;

/// Builds line glyphs; positions are relative to the mesh centre (as the GPU has them).
pub(super) struct Glyphs<'a> {
    d: &'a Loaded,
    lift: f64,
    out: Vec<LineVertex>,
}

impl Glyphs<'_> {
    fn line(&mut self, a: DVec3, b: DVec3, n: DVec3, colour: [f32; 4]) {
        let rel = |p: DVec3| (p - self.d.centre).as_vec3().to_array();
        let up = n * self.lift;
        self.out.push(LineVertex {
            pos: rel(a + up),
            colour,
        });
        self.out.push(LineVertex {
            pos: rel(b + up),
            colour,
        });
    }

    fn arrow(&mut self, from: DVec3, vector: DVec3, n: DVec3, colour: [f32; 4]) {
        let tip = from + vector;
        self.line(from, tip, n, colour);
        let back = -vector * 0.22;
        let side = vector.cross(n).normalize_or_zero() * vector.length() * 0.11;
        self.line(tip, tip + back + side, n, colour);
        self.line(tip, tip + back - side, n, colour);
    }

    /// The midpoint of the edge faces `f` and `h` share (the middle of their centres when
    /// they share none).
    fn crossing(&self, f: FaceId, h: FaceId) -> DVec3 {
        let t = &self.d.topology;
        (0..4)
            .find(|&k| t.across(f, k).is_some_and(|(g, _)| g == h))
            .map(|k| {
                let q = t.faces[f];
                let p = |i: usize| self.d.mesh.positions[q[i % 4] as usize];
                (p(k) + p(k + 1)) * 0.5
            })
            .unwrap_or((self.d.face_centre(f) + self.d.face_centre(h)) * 0.5)
    }

    /// From `f`'s centre to `h`'s through the middle of their shared edge, so the path
    /// lies on the surface (a straight chord would dip under a curved one).
    fn link(&mut self, f: FaceId, h: FaceId, colour: [f32; 4]) {
        let m = self.crossing(f, h);
        let (cf, ch) = (self.d.face_centre(f), self.d.face_centre(h));
        self.line(cf, m, normal(self.d, f), colour);
        self.line(m, ch, normal(self.d, h), colour);
    }

    fn outline(&mut self, f: FaceId, colour: [f32; 4]) {
        let q = self.d.topology.faces[f];
        let n = normal(self.d, f);
        // Slightly inside, so that neighbours' outlines do not overlap.
        let c = self.d.face_centre(f);
        let p = q.map(|v| c + (self.d.mesh.positions[v as usize] - c) * 0.94);
        for k in 0..4 {
            self.line(p[k], p[(k + 1) % 4], n, colour);
        }
    }
}

pub(super) const WHITE: [f32; 4] = [1.0, 1.0, 1.0, 1.0];
pub(super) const RED: [f32; 4] = [1.0, 0.2, 0.15, 1.0];
pub(super) const GREEN: [f32; 4] = [0.15, 0.9, 0.25, 1.0];
pub(super) const YELLOW: [f32; 4] = [1.0, 0.85, 0.1, 1.0];
pub(super) const ORANGE: [f32; 4] = [1.0, 0.55, 0.0, 1.0];
pub(super) const CYAN: [f32; 4] = [0.1, 0.85, 1.0, 1.0];
pub(super) const VIOLET: [f32; 4] = [0.75, 0.45, 1.0, 1.0];
pub(super) const MAGENTA: [f32; 4] = [1.0, 0.2, 0.9, 1.0];
pub(super) const DIM_RED: [f32; 4] = [0.55, 0.15, 0.12, 1.0];
pub(super) const DIM_GREEN: [f32; 4] = [0.1, 0.45, 0.15, 1.0];

/// Colours of the labels painted in the 3D view.
pub(super) fn colour32(c: [f32; 4]) -> Color32 {
    Color32::from_rgb(
        (c[0] * 255.0) as u8,
        (c[1] * 255.0) as u8,
        (c[2] * 255.0) as u8,
    )
}

/// The glyphs of `step` for `story`, and the text labels that go with them (world
/// position, text, colour). `time` is the animation clock in seconds.
pub fn glyphs(
    d: &Loaded,
    results: &Results,
    story: Option<&CellStory>,
    step: Step,
    time: f64,
    magnify: f64,
) -> (Vec<LineVertex>, Vec<(DVec3, String, Color32)>) {
    let mut g = Glyphs {
        d,
        lift: d.radius * 2e-3,
        out: Vec::new(),
    };
    let mut labels = Vec::new();
    let Some(s) = story else {
        return (g.out, labels);
    };
    let f = s.face;
    let n = normal(d, f);
    let centre = |h: FaceId| d.face_centre(h);
    let scale = s.cell.e1().length().min(s.cell.e2().length());
    match step {
        Step::Cells => {
            g.outline(f, WHITE);
            for k in 0..4 {
                if let Some((h, _)) = d.topology.across(f, k) {
                    g.link(f, h, YELLOW);
                }
            }
            plaquette_loop(&mut g, s, CYAN);
            labels.push((centre(f), "n".to_string(), colour32(WHITE)));
        }
        Step::Seed | Step::Wave => {
            if let Some(&seed) = results.labelling.seeds.first() {
                g.outline(seed, WHITE);
                labels.push((centre(seed), "seed".to_string(), colour32(WHITE)));
            }
            g.outline(f, YELLOW);
            labels.push((centre(f), "n".to_string(), colour32(YELLOW)));
        }
        Step::Frame | Step::Zweibein => {
            let c = s.cell;
            g.line(c.a, c.b, n, WHITE);
            g.line(c.b, c.c, n, WHITE);
            g.line(c.c, c.a, n, WHITE);
            g.arrow(c.a, c.e1(), n, RED);
            g.arrow(c.a, c.e2(), n, GREEN);
            for (p, name) in [(c.a, "A"), (c.b, "B"), (c.c, "C"), (c.d, "D")] {
                labels.push((p, name.to_string(), colour32(WHITE)));
            }
            labels.push((c.a + c.e1() * 0.55, "E₁".into(), colour32(RED)));
            labels.push((c.a + c.e2() * 0.55, "E₂".into(), colour32(GREEN)));
            if let Some(fr) = s.frame {
                let o = (c.a + c.b + c.c) / 3.0;
                let len = 0.45 * scale;
                g.arrow(o, fr.t1 * len, n, ORANGE);
                g.arrow(o, fr.t2 * len, n, CYAN);
                g.arrow(o, fr.normal() * len, fr.t1, VIOLET);
                labels.push((o + fr.t1 * len * 1.15, "t₁".into(), colour32(ORANGE)));
                labels.push((o + fr.t2 * len * 1.15, "t₂".into(), colour32(CYAN)));
                labels.push((o + fr.normal() * len * 1.15, "N".into(), colour32(VIOLET)));
            }
            // The same glyph on a subsample of every face: frames (step 4) or the lattice
            // vectors (step 5), at most about 600.
            let faces = d.topology.num_faces();
            let every = (faces / 600).max(1);
            for h in d.topology.face_ids().step_by(every) {
                if h == f {
                    continue;
                }
                let label = results.labelling.cells[h];
                let cell = crate::gravity::zweibein::Cell::new(
                    &d.mesh.positions,
                    &d.topology.faces[h],
                    results.labelling.orientation,
                    label.start_edge as usize,
                );
                let nh = normal(d, h);
                if step == Step::Zweibein {
                    g.arrow(cell.a, cell.e1() * 0.9, nh, DIM_RED);
                    g.arrow(cell.a, cell.e2() * 0.9, nh, DIM_GREEN);
                } else if let Some(fr) =
                    crate::gravity::zweibein::Frame::triangular_gauge(cell.e1(), cell.e2())
                {
                    let len = 0.35 * cell.e1().length().min(cell.e2().length());
                    let o = d.face_centre(h);
                    g.arrow(o, fr.t1 * len, nh, ORANGE);
                    g.arrow(o, fr.t2 * len, nh, CYAN);
                }
            }
        }
        Step::Torsion | Step::Links => {
            g.outline(f, WHITE);
            labels.push((centre(f), "n".into(), colour32(WHITE)));
            if let Some(r) = s.right {
                g.outline(r.face, RED);
                labels.push((centre(r.face), "n+1".into(), colour32(RED)));
                if step == Step::Links {
                    link_arrow(&mut g, r.face, f, RED);
                }
            }
            if let Some(t) = s.top {
                g.outline(t.face, GREEN);
                labels.push((centre(t.face), "n+2".into(), colour32(GREEN)));
                if step == Step::Links {
                    link_arrow(&mut g, t.face, f, GREEN);
                }
            }
            if let Some(dg) = s.diagonal {
                g.outline(dg, YELLOW);
                labels.push((centre(dg), "n+1+2".into(), colour32(YELLOW)));
            }
            let c = s.cell;
            // The quad's own edges: w = C − B and the lower edges.
            g.line(c.a, c.b, n, WHITE);
            g.line(c.a, c.c, n, WHITE);
            g.arrow(c.b, c.c - c.b, n, WHITE);
            labels.push(((c.b + c.c) * 0.5, "w".into(), colour32(WHITE)));
            if let Some([(u0, u1), (v0, v1)]) = s.closure() {
                if step == Step::Torsion {
                    g.arrow(c.b, u0, n, DIM_RED);
                    g.arrow(c.c, v0, n, DIM_GREEN);
                    labels.push((c.b + u0 * 1.1, "u".into(), colour32(DIM_RED)));
                    labels.push((c.c + v0 * 1.1, "v".into(), colour32(DIM_GREEN)));
                }
                g.arrow(c.b, u1, n, RED);
                g.arrow(c.c, v1, n, GREEN);
                labels.push((c.b + u1 * 0.6, "Rot(θ₁)u".into(), colour32(RED)));
                labels.push((c.c + v1 * 0.6, "Rot(θ₂)v".into(), colour32(GREEN)));
                labels.push((c.d, "D".into(), colour32(WHITE)));
            }
        }
        Step::Plaquette | Step::Curvature => {
            g.outline(f, WHITE);
            plaquette_loop(&mut g, s, CYAN);
            if step == Step::Plaquette {
                transport(&mut g, &mut labels, s, time, magnify);
            }
        }
        Step::GaussBonnet => {}
    }
    (g.out, labels)
}

/// The loop of cell centres n → n+1 → n+1+2 → n+2 → n.
pub(super) fn plaquette_loop(g: &mut Glyphs, s: &CellStory, colour: [f32; 4]) {
    let (Some(r), Some(t), Some(dg)) = (s.right, s.top, s.diagonal) else {
        return;
    };
    if s.diagonal_from_top != Some(dg) {
        return;
    }
    let stops = [s.face, r.face, dg, t.face, s.face];
    for w in stops.windows(2) {
        g.link(w[0], w[1], colour);
    }
}

/// A link drawn as an arrow from `from` to `to` (the direction its angle carries a frame).
pub(super) fn link_arrow(g: &mut Glyphs, from: FaceId, to: FaceId, colour: [f32; 4]) {
    let m = g.crossing(from, to);
    let (a, b) = (g.d.face_centre(from), g.d.face_centre(to));
    g.line(a, m, normal(g.d, from), colour);
    g.arrow(m, b - m, normal(g.d, to), colour);
}

/// A vector carried around the plaquette: it moves along the loop of centres over four
/// seconds (then rests for one), its angle in each cell's frame the accumulated link
/// angles; at n, where it started (white) and where it came back (magenta).
pub(super) fn transport(
    g: &mut Glyphs,
    labels: &mut Vec<(DVec3, String, Color32)>,
    s: &CellStory,
    time: f64,
    magnify: f64,
) {
    let (Some(angles), Some(r), Some(t), Some(dg), Some(own), Some(diag_frame)) = (
        s.transport_angles(),
        s.right,
        s.top,
        s.diagonal,
        s.frame,
        s.diagonal_frame,
    ) else {
        return;
    };
    let d = g.d;
    let frames = [own, r.frame, diag_frame, t.frame, own];
    let stops = [s.face, r.face, dg, t.face, s.face];
    let len = 0.75 * s.cell.e1().length().min(s.cell.e2().length());
    let vector = |i: usize, angle: f64| {
        let fr = frames[i];
        (fr.t1 * angle.cos() + fr.t2 * angle.sin()) * len
    };
    let a = |i: usize| angles[i] * magnify;
    let phase = (time % 5.0).min(4.0);
    let leg = (phase.floor() as usize).min(3);
    let u = phase - leg as f64;
    let m = g.crossing(stops[leg], stops[leg + 1]);
    let p = if u < 0.5 {
        d.face_centre(stops[leg]) * (1.0 - 2.0 * u) + m * (2.0 * u)
    } else {
        m * (2.0 - 2.0 * u) + d.face_centre(stops[leg + 1]) * (2.0 * u - 1.0)
    };
    let v = (vector(leg, a(leg)) * (1.0 - u) + vector(leg + 1, a(leg + 1)) * u).normalize_or_zero()
        * len;
    let n = normal(d, stops[leg]);
    g.arrow(p, v, n, MAGENTA);
    let c = d.face_centre(s.face);
    let nn = normal(d, s.face);
    g.arrow(c, vector(0, a(0)), nn, WHITE);
    if phase >= 4.0 {
        let end = vector(4, a(4));
        g.arrow(c, end, nn, MAGENTA);
        // The arc from start to end.
        let steps = 24;
        let mut prev = c + vector(0, a(0)) * 0.6;
        for k in 1..=steps {
            let ang = a(0) + (a(4) - a(0)) * k as f64 / steps as f64;
            let q = c + vector(0, ang) * 0.6;
            g.line(prev, q, nn, MAGENTA);
            prev = q;
        }
        labels.push((
            c + end * 1.2,
            format!(
                "Φ{}",
                if magnify > 1.0 {
                    format!(" ×{magnify:.0}")
                } else {
                    String::new()
                }
            ),
            colour32(MAGENTA),
        ));
    }
}
