//! The inspector: the picked face's labelling, stencil, frames and every method's values.

use crate::topology::FaceId;
use eframe::egui::{self, RichText};
use glam::DVec3;

use crate::app::{App, Command, Extreme};
use crate::gravity::labelling::stencil;
use crate::gravity::zweibein::{Cell, Frame, Zweibein};
use crate::gravity::Method;

pub(super) fn vec3(v: DVec3) -> String {
    format!("({:.5}, {:.5}, {:.5})", v.x, v.y, v.z)
}

pub(super) fn inspector(app: &mut App, ui: &mut egui::Ui) {
    // Values never wrap mid-number: a long line scrolls sideways instead.
    ui.style_mut().wrap_mode = Some(egui::TextWrapMode::Extend);
    ui.heading("Inspector");
    ui.horizontal(|ui| {
        if ui
            .button("jump to min")
            .on_hover_text("Pick the face with the smallest value and look at it")
            .clicked()
        {
            app.commands.push(Command::JumpTo(Extreme::Min));
        }
        if ui
            .button("jump to max")
            .on_hover_text("Pick the face with the largest value and look at it")
            .clicked()
        {
            app.commands.push(Command::JumpTo(Extreme::Max));
        }
    });
    let (Some(doc), Some(f)) = (&app.doc, app.picked) else {
        ui.label("Click a face to inspect it.");
        return;
    };
    let d = &doc.loaded;
    ui.label(RichText::new(format!("face {f}")).strong())
        .on_hover_text("The quad's number in the mesh the method runs on (from 0)");
    if let Some(origins) = &d.input_faces {
        ui.label(format!("{} of the file", origins.describe(f)))
            .on_hover_text(
                "The face (or the two triangles joined into this quad) as the file numbers \
                 them: from 1 in an OBJ, from 0 in PLY, OFF and the rest",
            );
    }
    let Some(r) = &doc.results else {
        return;
    };
    let l = &r.labelling;
    let label = l.cells[f];
    ui.label(format!(
        "(n1, n2) = ({}, {}),  start edge {}",
        label.n1, label.n2, label.start_edge
    ));
    let st = stencil(&d.topology, l, FaceId::new(f));
    let name = |x: Option<FaceId>| x.map_or("–".to_string(), |g| g.to_string());
    ui.label(format!(
        "n+1: {}   n+2: {}   n+1+2: {}\nn−1: {}   n−2: {}",
        name(st[0]),
        name(st[1]),
        name(st[2]),
        name(st[3]),
        name(st[4])
    ));
    let cell = Cell::new(
        &d.mesh.positions,
        &d.topology.faces[f],
        l.orientation,
        label.start_edge as usize,
    );
    ui.separator();
    ui.label(format!("E1 = {}", vec3(cell.e1())));
    ui.label(format!("E2 = {}", vec3(cell.e2())));
    ui.label(format!("area |E1 × E2| = {:.6e}", cell.area()));
    if let Some(frame) = Frame::triangular_gauge(cell.e1(), cell.e2()) {
        let z = Zweibein::new(&frame, cell.e1(), cell.e2());
        let g = z.metric();
        ui.label(format!(
            "zweibein e_μ^a = [[{:.5}, {:.5}], [{:.5}, {:.5}]]",
            z.e[0][0], z.e[0][1], z.e[1][0], z.e[1][1]
        ));
        ui.label(format!(
            "metric g_μν = [[{:.5}, {:.5}], [{:.5}, {:.5}]]",
            g[0][0], g[0][1], g[1][0], g[1][1]
        ));
        if let Some(c) = Zweibein::in_xy_chart(cell.a, cell.b, cell.c) {
            let h = cell.e1().length();
            ui.label(format!(
                "(x, y)-chart form × |E1|: [[{:.5}, {:.5}], [{:.5}, {:.5}]]",
                c.e[0][0] * h,
                c.e[0][1] * h,
                c.e[1][0] * h,
                c.e[1][1] * h
            ));
        }
    }
    ui.separator();
    for (m, c) in &r.curvature {
        let fv = &c.faces;
        let why = fv.undefined[f]
            .map(|u| format!(" — undefined: {}", u.name()))
            .unwrap_or_default();
        let mut line = format!(
            "{}: R = {:.6}, K = {:.6}{}",
            m.name(),
            fv.r[f],
            fv.k[f],
            why
        );
        if *m == Method::Paper || *m == Method::Holonomy {
            line.push_str(&format!(
                "\n   θ1 = {:.6}, θ2 = {:.6}, residual {:.2e}",
                fv.theta1[f], fv.theta2[f], fv.residual[f]
            ));
            if fv.phi[f].is_finite() {
                line.push_str(&format!(", Φ = {:.6e}", fv.phi[f]));
            }
        }
        let text = if *m == app.settings.method {
            RichText::new(line).strong()
        } else {
            RichText::new(line)
        };
        ui.label(text);
    }
    if let Some(e) = &d.exact {
        let q = d.topology.faces[f];
        let k: f64 = q.iter().map(|&v| e[v as usize]).sum::<f64>() * 0.25;
        ui.label(format!("exact K̄ = {k:.6} (mean of the corners)"));
    }
}
