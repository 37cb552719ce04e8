//! What the 3D view draws over the surface: GPU overlay lines (clashes, irregular
//! vertices), and in screen space the face labels, the selected face's outline, the seed's
//! arrows and the walkthrough's glyph names.

use eframe::egui::{self, Color32};
use glam::DVec3;

use super::render::LineVertex;
use super::worker::Loaded;
use super::App;
use crate::gravity::labelling::{Direction, Labelling};
use crate::topology::{FaceId, Topology};

/// The unit normal of face `f` (cross product of its diagonals).
pub fn face_normal(d: &Loaded, f: FaceId) -> DVec3 {
    unit_normal(&d.topology, &d.mesh.positions, f)
}

/// [`face_normal`] from the topology and positions.
fn unit_normal(topo: &Topology, positions: &[DVec3], f: FaceId) -> DVec3 {
    let at = |k: usize| positions[topo.faces[f][k] as usize];
    crate::geometry::quad_normal(&[at(0), at(1), at(2), at(3)]).normalize_or_zero()
}

/// The most clashes, and the most irregular vertices, the overlay marks (each kind is left
/// out beyond it; the panel's numbers still count them).
pub const MARKS_AT_MOST: usize = 20_000;

/// Overlay lines drawn by the GPU (depth-tested): when asked, the labelling clashes (orange,
/// along the shared edges) and the irregular vertices (yellow crosses). The seed's arrows
/// are drawn in screen space ([`selection_marks`]) so that they keep a legible size.
pub fn overlay_lines(d: &Loaded, l: &Labelling, clashes: bool) -> Vec<LineVertex> {
    if !clashes {
        return Vec::new();
    }
    marks(&d.topology, &d.mesh.positions, d.centre, d.radius, l)
}

/// The clash and irregular-vertex lines of a surface of bounding sphere (`centre`,
/// `radius`), relative to the centre.
fn marks(
    topo: &Topology,
    positions: &[DVec3],
    centre: DVec3,
    radius: f64,
    l: &Labelling,
) -> Vec<LineVertex> {
    let mut out = Vec::new();
    let lift = radius * 3e-3;
    let normal = |f: FaceId| unit_normal(topo, positions, f);
    let rel = |p: DVec3| (p - centre).as_vec3().to_array();
    let mut push = |a: DVec3, b: DVec3, colour: [f32; 4]| {
        out.push(LineVertex {
            pos: rel(a),
            colour,
        });
        out.push(LineVertex {
            pos: rel(b),
            colour,
        });
    };
    // Each kind of mark only while there are few enough to read: on a fine irregular mesh
    // (a converted scan, half its vertices irregular) every face is under a pixel and the
    // marks covered the whole surface.
    if l.clashes.len() <= MARKS_AT_MOST {
        for &h in &l.clashes {
            let a = positions[topo.tail(h).index()];
            let b = positions[topo.head(h).index()];
            let n = normal(h.face()) * lift;
            push(a + n, b + n, CLASH);
        }
    }
    let irregular = topo.irregular_interior_vertices();
    if irregular.len() <= MARKS_AT_MOST {
        // A cross at most 2 % of the surface's radius, and at most a third of the vertex's
        // first edge, so that the crosses of neighbouring vertices stay apart.
        let largest = radius * 0.02;
        for v in irregular {
            let p = positions[v.index()];
            let Some(h) = topo.vertex_ring(v).next() else {
                continue;
            };
            let n = normal(h.face());
            let edge = positions[topo.head(h).index()] - p;
            let size = largest.min(edge.length() / 3.0);
            let t = edge.normalize_or_zero();
            let b = n.cross(t);
            let p = p + n * lift;
            for axis in [t, b, n] {
                push(p - axis * size, p + axis * size, IRREGULAR);
            }
        }
    }
    out
}

/// The clash lines' colour (orange).
const CLASH: [f32; 4] = [1.0, 0.55, 0.0, 1.0];
/// The irregular vertices' colour (yellow).
const IRREGULAR: [f32; 4] = [1.0, 1.0, 0.0, 1.0];

/// Points of the 3D view in screen coordinates.
struct Screen<'a> {
    app: &'a App,
    rect: egui::Rect,
    aspect: f64,
}

impl Screen<'_> {
    /// Where `p` (world) appears, if in front of the camera.
    fn pos(&self, p: DVec3) -> Option<egui::Pos2> {
        self.app.camera.project(p, self.aspect).map(|n| {
            egui::pos2(
                self.rect.min.x + ((n[0] + 1.0) * 0.5) as f32 * self.rect.width(),
                self.rect.min.y + ((1.0 - n[1]) * 0.5) as f32 * self.rect.height(),
            )
        })
    }

    /// Whether face `f`, seen at `at`, is behind another face there.
    fn hidden(&self, f: usize, at: egui::Pos2) -> bool {
        let ndc = [
            ((at.x - self.rect.min.x) / self.rect.width() * 2.0 - 1.0) as f64,
            (1.0 - (at.y - self.rect.min.y) / self.rect.height() * 2.0) as f64,
        ];
        self.app.pick_at(ndc, self.aspect).is_some_and(|g| g != f)
    }

    /// Whether face `f` of `d` is in view: facing the camera and not behind another face.
    fn visible(&self, d: &Loaded, f: usize, at: egui::Pos2) -> bool {
        let c = d.face_centre(FaceId::new(f));
        face_normal(d, FaceId::new(f)).dot(self.app.camera.eye() - c) > 0.0 && !self.hidden(f, at)
    }
}

/// Smallest on-screen size of the selection marks, in points: a face smaller than this gets
/// a ring around it, arrows shorter than this are lengthened to it.
const MARK_MIN: f32 = 36.0;

/// The selected face's outline (with a ring when the face is small on screen) and the
/// seed's +n1 (red) and +n2 (green) arrows, drawn at a size that stays legible however far
/// the camera is; dimmed where the face is behind the surface.
pub fn selection_marks(app: &App, ui: &egui::Ui, rect: egui::Rect, aspect: f64) {
    let Some(doc) = &app.doc else {
        return;
    };
    let d = &doc.loaded;
    let screen = Screen { app, rect, aspect };
    let painter = ui.painter().with_clip_rect(rect);
    let halo = |w: f32| egui::Stroke::new(w + 2.5, Color32::from_black_alpha(200));
    if let Some(f) = app.picked.filter(|&f| f < d.topology.faces.len()) {
        let corners: Option<Vec<egui::Pos2>> = d.topology.faces[f]
            .iter()
            .map(|&v| screen.pos(d.mesh.positions[v as usize]))
            .collect();
        let centre = screen.pos(d.face_centre(FaceId::new(f)));
        if let (Some(corners), Some(centre)) = (corners, centre) {
            let alpha = if screen.visible(d, f, centre) {
                1.0
            } else {
                0.45
            };
            let yellow = Color32::from_rgb(255, 235, 0).gamma_multiply(alpha);
            let mut closed = corners.clone();
            closed.push(corners[0]);
            painter.add(egui::Shape::line(closed.clone(), halo(2.0)));
            painter.add(egui::Shape::line(closed, egui::Stroke::new(2.0, yellow)));
            let extent = egui::Rect::from_points(&corners).size().max_elem();
            if extent < MARK_MIN * 0.5 {
                let r = MARK_MIN * 0.4;
                painter.circle_stroke(centre, r, halo(2.0));
                painter.circle_stroke(centre, r, egui::Stroke::new(2.0, yellow));
            }
        }
    }
    let Some(l) = app.results().map(|r| r.labelling.as_ref()) else {
        return;
    };
    let Some(f) = l.seeds.first().map(|&s| s.index()) else {
        return;
    };
    let Some(centre) = screen.pos(d.face_centre(FaceId::new(f))) else {
        return;
    };
    let alpha = if screen.visible(d, f, centre) {
        1.0
    } else {
        0.45
    };
    let q = d.topology.faces[f];
    let start = l.cells[f].start_edge as usize;
    for (dir, colour, name) in [
        (Direction::Right, Color32::from_rgb(255, 60, 40), "n₁"),
        (Direction::Top, Color32::from_rgb(40, 235, 70), "n₂"),
    ] {
        let k = l.orientation.edge(start, dir);
        let m = (d.mesh.positions[q[k] as usize] + d.mesh.positions[q[(k + 1) & 3] as usize]) * 0.5;
        let Some(tip) = screen.pos(m) else {
            continue;
        };
        let v = tip - centre;
        if v.length() < 1e-3 {
            continue;
        }
        // The face's own length on screen, at least MARK_MIN, at most a quarter of the view.
        let len = (v.length() * 0.9)
            .min(rect.size().min_elem() * 0.25)
            .max(MARK_MIN);
        let u = v.normalized();
        let tip = centre + u * len;
        let side = egui::vec2(-u.y, u.x) * 5.0;
        let colour = colour.gamma_multiply(alpha);
        let head = vec![tip, tip - u * 11.0 + side, tip - u * 11.0 - side];
        painter.line_segment([centre, tip - u * 6.0], halo(3.0));
        painter.add(egui::Shape::convex_polygon(
            head.clone(),
            Color32::TRANSPARENT,
            halo(0.0),
        ));
        painter.line_segment([centre, tip - u * 6.0], egui::Stroke::new(3.0, colour));
        painter.add(egui::Shape::convex_polygon(
            head,
            colour,
            egui::Stroke::NONE,
        ));
        halo_text(
            ui,
            tip + u * 10.0,
            name,
            &egui::FontId::proportional(14.0),
            colour,
        );
    }
}

/// The walkthrough's glyph names, each with a dark halo, moved off one another: a label
/// that would overlap one already placed tries the places above, below, left and right of
/// its point, then further out, and is drawn at the first free one.
pub fn glyph_labels(app: &App, ui: &egui::Ui, rect: egui::Rect, aspect: f64) {
    if !app.learn.open {
        return;
    }
    let screen = Screen { app, rect, aspect };
    let font = egui::FontId::proportional(15.0);
    let mut placed: Vec<egui::Rect> = Vec::new();
    for (p, text, colour) in &app.glyph_labels {
        let Some(pos) = screen.pos(*p) else {
            continue;
        };
        if !rect.contains(pos) {
            continue;
        }
        let galley = ui
            .painter()
            .layout_no_wrap(text.clone(), font.clone(), *colour);
        let size = galley.size() + egui::vec2(4.0, 2.0);
        let place = |o: egui::Vec2| egui::Rect::from_center_size(pos + o, size);
        let (dx, dy) = (size.x * 0.5 + 4.0, size.y);
        let offsets = (1..=3).flat_map(|k| {
            let k = k as f32;
            [
                egui::vec2(0.0, -dy * k),
                egui::vec2(0.0, dy * k),
                egui::vec2(-dx * k, 0.0),
                egui::vec2(dx * k, 0.0),
            ]
        });
        let area = std::iter::once(egui::Vec2::ZERO)
            .chain(offsets)
            .map(place)
            .find(|r| placed.iter().all(|q| !q.intersects(*r)))
            .unwrap_or_else(|| place(egui::Vec2::ZERO));
        if area.center() != pos {
            // A leader from the point to its moved label.
            ui.painter().line_segment(
                [pos, area.center()],
                egui::Stroke::new(1.0, colour.gamma_multiply(0.6)),
            );
        }
        halo_text(ui, area.center(), text, &font, *colour);
        placed.push(area);
    }
}

/// Text centred at `pos` with a one-point dark halo all round, legible on any colour.
fn halo_text(ui: &egui::Ui, pos: egui::Pos2, text: &str, font: &egui::FontId, colour: Color32) {
    for k in 0..8 {
        let a = k as f32 * std::f32::consts::FRAC_PI_4;
        ui.painter().text(
            pos + egui::vec2(a.cos(), a.sin()) * 1.3,
            egui::Align2::CENTER_CENTER,
            text,
            font.clone(),
            Color32::from_black_alpha(220),
        );
    }
    ui.painter()
        .text(pos, egui::Align2::CENTER_CENTER, text, font.clone(), colour);
}

/// Integer labels drawn on faces that are big enough on screen.
pub fn face_labels(app: &App, ui: &egui::Ui, rect: egui::Rect, aspect: f64) {
    if !app.settings.show_label_text {
        return;
    }
    let (Some(doc), Some(r)) = (&app.doc, app.results()) else {
        return;
    };
    let d = &doc.loaded;
    if d.mesh.faces.len() > 300_000 {
        return;
    }
    let eye = app.camera.eye();
    let screen = Screen { app, rect, aspect };
    let to_screen = |p: DVec3| screen.pos(p);
    let mut drawn: Vec<egui::Rect> = Vec::new();
    for f in d.topology.face_ids() {
        let c = d.face_centre(f);
        if face_normal(d, f).dot(eye - c) <= 0.0 {
            continue;
        }
        let Some(sc) = to_screen(c) else {
            continue;
        };
        if !rect.contains(sc) {
            continue;
        }
        // Only where the face is big enough on screen in both directions (steep, thin faces
        // get none), and where no label is already.
        let corners: Vec<egui::Pos2> = d.topology.faces[f]
            .iter()
            .filter_map(|&v| to_screen(d.mesh.positions[v as usize]))
            .collect();
        if corners.len() < 4 {
            continue;
        }
        let short = corners[0]
            .distance(corners[2])
            .min(corners[1].distance(corners[3]));
        let l = r.labelling.cells[f];
        let text = format!("{},{}", l.n1, l.n2);
        let size = egui::vec2(6.5 * text.len() as f32 + 4.0, 13.0);
        if short < size.x.max(30.0) {
            continue;
        }
        let area = egui::Rect::from_center_size(sc, size);
        if drawn.iter().any(|r| r.intersects(area)) {
            continue;
        }
        // Hidden behind a nearer face: no label.
        if screen.hidden(f.index(), sc) {
            continue;
        }
        ui.painter().text(
            sc,
            egui::Align2::CENTER_CENTER,
            text,
            egui::FontId::monospace(10.0),
            Color32::BLACK,
        );
        drawn.push(area);
        if drawn.len() >= 400 {
            break;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generate::BuiltIn;
    use crate::gravity::labelling::Orientation;

    /// Every clash and irregular vertex is marked on a coarse irregular mesh, its crosses
    /// within a third of an edge; on a fine one, whose irregular vertices are past the
    /// budget, none of them is.
    #[test]
    fn marks_stay_readable_on_fine_irregular_meshes() {
        let count = |lines: &[LineVertex], colour: [f32; 4]| {
            lines.iter().filter(|x| x.colour == colour).count()
        };
        for (n, crosses_drawn) in [(300, true), (20_000, false)] {
            let mesh = BuiltIn::DelaunayCap.generate(n).mesh;
            let topo = Topology::build(&mesh).unwrap();
            let l = Labelling::build(&topo, 0, Orientation::Anticlockwise, 0).unwrap();
            let irregular = topo.irregular_interior_vertices().len();
            assert_eq!(
                irregular <= MARKS_AT_MOST,
                crosses_drawn,
                "{n}: {irregular}"
            );
            let lines = marks(&topo, &mesh.positions, DVec3::ZERO, 2.0, &l);
            let clashes = if l.clashes.len() <= MARKS_AT_MOST {
                l.clashes.len()
            } else {
                0
            };
            assert_eq!(count(&lines, CLASH), 2 * clashes, "{n}");
            let expected = if crosses_drawn { 6 * irregular } else { 0 };
            assert_eq!(count(&lines, IRREGULAR), expected, "{n}");
            // Each cross's three arms are at most two thirds of its vertex's first edge
            // long (and 4 % of the radius), to the f32 coordinates' rounding.
            let crosses: Vec<&LineVertex> =
                lines.iter().filter(|x| x.colour == IRREGULAR).collect();
            for (v, cross) in topo
                .irregular_interior_vertices()
                .into_iter()
                .zip(crosses.chunks(6))
            {
                let h = topo.vertex_ring(v).next().unwrap();
                let edge =
                    (mesh.positions[topo.head(h).index()] - mesh.positions[v.index()]).length();
                for arm in cross.chunks(2) {
                    let [a, b] = [arm[0].pos, arm[1].pos].map(glam::Vec3::from_array);
                    let length = f64::from((a - b).length());
                    assert!(length <= edge * (2.0 / 3.0) + 1e-5, "{n}: vertex {v:?}");
                    assert!(length <= 2.0 * 0.02 * 2.0 + 1e-5);
                }
            }
        }
    }
}
