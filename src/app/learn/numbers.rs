//! A step's numbers for the current cell, one line each, from the engine's own functions.

use glam::DVec3;

use crate::app::App;
use crate::gravity::Method;
use crate::topology::FaceId;

use super::content::Step;

pub(super) fn fmt(x: f64) -> String {
    format!("{x:.6}")
}

pub(super) fn fmt2(v: glam::DVec2) -> String {
    format!("({}, {})", fmt(v.x), fmt(v.y))
}

pub(super) fn fmt3(v: DVec3) -> String {
    format!("({}, {}, {})", fmt(v.x), fmt(v.y), fmt(v.z))
}

pub(super) fn fmt_matrix(m: [[f64; 2]; 2]) -> String {
    format!(
        "[[{}, {}], [{}, {}]]",
        fmt(m[0][0]),
        fmt(m[0][1]),
        fmt(m[1][0]),
        fmt(m[1][1])
    )
}

/// The numbers of a step for the current cell, one line each.
pub fn numbers(app: &mut App, step: Step) -> Vec<String> {
    let generation = app.results_generation;
    let Some(doc) = app.doc.as_ref() else {
        return vec!["no surface".into()];
    };
    let Some(results) = doc.results.as_ref() else {
        return vec!["computing…".into()];
    };
    let d = &doc.loaded;
    let t = &d.topology;
    let l = &results.labelling;
    let mut out = Vec::new();
    let chi = t.euler_characteristic();
    if step == Step::GaussBonnet {
        if let Some(h) = results.curvature.get(&Method::Holonomy) {
            let s = h.summary();
            if let Some(total) = s.total_over_2pi {
                out.push(format!("Σ_v Φ_v / 2π = {total:.12}"));
            }
            out.push(format!("χ = V − E + F = {chi}"));
            out.push(format!(
                "interior vertices summed: {}",
                h.vertices
                    .as_ref()
                    .map_or(0, |v| v.phi.iter().filter(|p| p.is_finite()).count())
            ));
        }
        let (interior, _) = t.irregular_vertices();
        let irregular: usize = interior.iter().map(|(_, n)| n).sum();
        out.push(format!("irregular interior vertices: {irregular}"));
        out.push(format!("labelling clashes: {}", l.clashes.len()));
        return out;
    }
    let faces = t.num_faces();
    // `doc` borrows app.doc, the story app.learn: disjoint fields.
    let Some(story) = app.learn.story(d, results, generation) else {
        out.push("pick a cell (click a face), or press auto".into());
        return out;
    };
    let f = story.face;
    let name = |x: Option<FaceId>| x.map_or("–".to_string(), |g| g.to_string());
    match step {
        Step::Cells => {
            let edges = t.num_halfedges() / 2;
            out.push(format!("cells (faces): {faces}"));
            out.push(format!("vertices: {}", t.num_used_vertices()));
            out.push(format!("χ = {chi}; about {edges} links"));
            out.push(format!(
                "cell n = {f}: corners A B D C = {:?}",
                story.corners
            ));
            out.push(format!(
                "n+1 = {}   n+2 = {}   n+1+2 = {}",
                name(story.right.map(|n| n.face)),
                name(story.top.map(|n| n.face)),
                name(story.diagonal)
            ));
        }
        Step::Seed => {
            let seed = l.seeds.first().copied().unwrap_or_default();
            out.push(format!("seed face {seed}: (n1, n2) = (1, 1)"));
            out.push(format!(
                "orientation {:?}, start edge {}",
                l.orientation, l.cells[seed].start_edge
            ));
            out.push(format!(
                "cell n = {f}: (n1, n2) = ({}, {}), start edge {}",
                story.label.n1, story.label.n2, story.label.start_edge
            ));
        }
        Step::Wave => {
            let rank = l.bfs_order.iter().position(|&g| g == f).unwrap_or(0);
            out.push(format!("cell n = {f} reached {} of {faces}", rank + 1));
            out.push(format!(
                "(n1, n2) = ({}, {})",
                story.label.n1, story.label.n2
            ));
            out.push(format!(
                "clashes: {} ({} of the frame)",
                l.clashes.len(),
                l.frame_clashes
            ));
            out.push(format!("components (seeds): {}", l.seeds.len()));
        }
        Step::Frame => {
            let c = story.cell;
            out.push(format!("A = {}", fmt3(c.a)));
            out.push(format!("B = {}", fmt3(c.b)));
            out.push(format!("C = {}", fmt3(c.c)));
            out.push(format!("E₁ = {}", fmt3(c.e1())));
            out.push(format!("E₂ = {}", fmt3(c.e2())));
            if let Some(fr) = story.frame {
                out.push(format!("N = {}", fmt3(fr.normal())));
                out.push(format!("t₁ = {}", fmt3(fr.t1)));
                out.push(format!("t₂ = {}", fmt3(fr.t2)));
            }
        }
        Step::Zweibein => {
            if let Some(z) = story.zweibein {
                out.push(format!("e_μ^a = {}", fmt_matrix(z.e)));
                out.push(format!("g_μν = {}", fmt_matrix(z.metric())));
                let (e1, e2) = (story.cell.e1(), story.cell.e2());
                out.push(format!(
                    "E₁·E₁ = {}   E₁·E₂ = {}   E₂·E₂ = {}",
                    fmt(e1.dot(e1)),
                    fmt(e1.dot(e2)),
                    fmt(e2.dot(e2))
                ));
                out.push(format!(
                    "det e = {} = A = |E₁ × E₂| = {}",
                    fmt(z.e[0][0] * z.e[1][1] - z.e[0][1] * z.e[1][0]),
                    fmt(story.cell.area())
                ));
            }
            match story.chart {
                Some(c) => {
                    let h = story.cell.e1().length();
                    out.push(format!("(x, y) chart: e = {}", fmt_matrix(c.e)));
                    out.push(format!(
                        "(x, y) chart × |E₁|: {}",
                        fmt_matrix(c.e.map(|r| r.map(|x| x * h)))
                    ));
                }
                None => {
                    out.push("(x, y) chart: undefined here (the surface turns vertical)".into())
                }
            }
        }
        Step::Torsion => {
            if let (Some(p), Some(s)) = (story.problem, story.solution) {
                out.push(format!("u = e₂(n+1) = {}", fmt2(p.u)));
                out.push(format!("v = e₁(n+2) = {}", fmt2(p.v)));
                out.push(format!("w = e₂(n) − e₁(n) = {}", fmt2(p.w)));
                out.push(format!(
                    "reference (θ₁, θ₂) = ({}, {})",
                    fmt(p.reference[0]),
                    fmt(p.reference[1])
                ));
                out.push(format!("θ₁ = {}", fmt(s.theta[0])));
                out.push(format!("θ₂ = {}", fmt(s.theta[1])));
                out.push(format!(
                    "residual |Rot(θ₁)u − Rot(θ₂)v − w| = {:.3e}",
                    s.residual
                ));
            } else {
                out.push("n+1 or n+2 is missing: the cell is on the boundary".into());
            }
        }
        Step::Links => {
            let th = |s: Option<crate::gravity::torsion::TorsionSolution>, i: usize| {
                s.map_or("–".to_string(), |s| fmt(s.theta[i]))
            };
            out.push(format!(
                "θ₁(n) = {}   (n ← n+1 = {})",
                th(story.solution, 0),
                name(story.right.map(|n| n.face))
            ));
            out.push(format!(
                "θ₂(n) = {}   (n ← n+2 = {})",
                th(story.solution, 1),
                name(story.top.map(|n| n.face))
            ));
            out.push(format!(
                "θ₂(n+1) = {}",
                th(story.right.and_then(|n| n.solution), 1)
            ));
            out.push(format!(
                "θ₁(n+2) = {}",
                th(story.top.and_then(|n| n.solution), 0)
            ));
        }
        Step::Plaquette => {
            let th = |s: Option<crate::gravity::torsion::TorsionSolution>, i: usize| {
                s.map_or(f64::NAN, |s| s.theta[i])
            };
            let (a, b, c, e) = (
                th(story.solution, 0),
                th(story.right.and_then(|n| n.solution), 1),
                th(story.top.and_then(|n| n.solution), 0),
                th(story.solution, 1),
            );
            out.push(format!(
                "plaquette n = {f} → {} → {} → {} → {f}",
                name(story.right.map(|n| n.face)),
                name(story.diagonal),
                name(story.top.map(|n| n.face))
            ));
            out.push(format!(
                "Φ = ({}) + ({}) − ({}) − ({})",
                fmt(a),
                fmt(b),
                fmt(c),
                fmt(e)
            ));
            match story.phi {
                Some(phi) => {
                    out.push(format!("Φ = {phi:.9} rad"));
                    out.push(format!("  = {:.6}°", phi.to_degrees()));
                }
                None if !story.lattice_stencil => out.push(
                    "undefined: the stencil touches an irregular vertex (valence ≠ 4), where \
                     the lattice the paper assumes does not exist"
                        .into(),
                ),
                None => out.push(
                    "the plaquette does not close here (irregular vertex or boundary)".into(),
                ),
            }
        }
        Step::Curvature => {
            let area = story.cell.area();
            out.push(format!("A = |E₁ × E₂| = {}", fmt(area)));
            if let (Some(phi), Some(r)) = (story.phi, story.r) {
                out.push(format!("Φ = {phi:.9}"));
                out.push(format!("R = 4 sin(Φ/2)/A = {}", fmt(r)));
                out.push(format!("K = R/2 = {}", fmt(0.5 * r)));
            } else {
                out.push("R is undefined at this cell".into());
            }
            if let Some(e) = &d.exact {
                let q = d.topology.faces[f];
                let k = q.iter().map(|&v| e[v as usize]).sum::<f64>() * 0.25;
                out.push(format!("exact R = 2K̄ = {}", fmt(2.0 * k)));
                if let Some(r) = story.r {
                    out.push(format!("error R − exact = {:.3e}", r - 2.0 * k));
                }
            }
            if let Some(h) = results.curvature.get(&Method::Holonomy) {
                out.push(format!(
                    "holonomy method at this face: R = {}",
                    fmt(h.faces.r[f])
                ));
            }
        }
        Step::GaussBonnet => {}
    }
    out
}
