//! File ▸ New surface from formula: a height field, a parametric patch or an implicit
//! surface typed as text, checked as it is typed (each formula, the domain or box, the
//! resolution), with the gallery of presets and the invariants of the surface shown (χ,
//! the holonomy's total, the exact curvature's integral).

use eframe::egui;

use super::{App, Command};
use crate::generate::formula::{presets, Field, Periodic, Spec, DEFAULT_BOX, DEFAULT_DOMAIN};

/// The window's state: the surface being edited and the last one of each kind.
#[derive(Clone, Debug)]
pub struct FormulaWindow {
    /// The window is open.
    pub open: bool,
    /// The formulas being edited.
    pub spec: Spec,
    /// Samples per side (height fields, patches) or lattice cells per side (implicit).
    pub resolution: usize,
    /// The preset the formulas came from, while they are unchanged.
    pub preset: Option<&'static str>,
    /// What each other kind held when the user switched away from it.
    stash: [Option<(Spec, usize)>; 3],
}

impl Default for FormulaWindow {
    fn default() -> Self {
        let first = presets().remove(0);
        FormulaWindow {
            open: false,
            spec: first.spec,
            resolution: first.resolution,
            preset: Some(first.name),
            stash: Default::default(),
        }
    }
}

/// The kinds, with their names on screen.
const KINDS: [&str; 3] = [
    "Height field z = f(x, y)",
    "Parametric r(u, v)",
    "Implicit φ(x, y, z) = 0",
];

fn kind(spec: &Spec) -> usize {
    match spec {
        Spec::Height { .. } => 0,
        Spec::Parametric { .. } => 1,
        Spec::Implicit { .. } => 2,
    }
}

/// A first surface of each kind, for a kind chosen afresh.
fn fresh(kind: usize) -> (Spec, usize) {
    match kind {
        0 => (
            Spec::Height {
                f: "x^2 - y^2".into(),
                domain: DEFAULT_DOMAIN,
            },
            64,
        ),
        1 => (
            Spec::Parametric {
                r: ["u".into(), "v".into(), "u * v".into()],
                domain: DEFAULT_DOMAIN,
                periodic: Periodic::default(),
            },
            64,
        ),
        _ => (
            Spec::Implicit {
                phi: "x^2 + y^2 + z^2 - 1".into(),
                bbox: DEFAULT_BOX,
            },
            32,
        ),
    }
}

impl FormulaWindow {
    /// Switches to kind `k`, bringing back what it held before.
    fn choose_kind(&mut self, k: usize) {
        let now = kind(&self.spec);
        if k == now {
            return;
        }
        self.stash[now] = Some((self.spec.clone(), self.resolution));
        (self.spec, self.resolution) = self.stash[k].take().unwrap_or_else(|| fresh(k));
        self.preset = None;
    }
}

/// Shows the window when it is open.
pub fn window(app: &mut App, ctx: &egui::Context) {
    if !app.formula.open {
        return;
    }
    let mut open = true;
    egui::Window::new("New surface from formula")
        .open(&mut open)
        .default_width(460.0)
        .show(ctx, |ui| contents(app, ui));
    app.formula.open &= open;
}

fn contents(app: &mut App, ui: &mut egui::Ui) {
    let w = &mut app.formula;
    ui.horizontal(|ui| {
        let label = ui.label("Preset");
        egui::ComboBox::from_id_salt("formula preset")
            // Tall enough for the whole gallery without scrolling.
            .height(400.0)
            .selected_text(w.preset.unwrap_or("(edited)"))
            .show_ui(ui, |ui| {
                for p in presets() {
                    if ui
                        .selectable_label(w.preset == Some(p.name), p.name)
                        .on_hover_text(p.describe)
                        .clicked()
                    {
                        w.spec = p.spec;
                        w.resolution = p.resolution;
                        w.preset = Some(p.name);
                    }
                }
            })
            .response
            .labelled_by(label.id);
    });
    if let Some(p) = presets().into_iter().find(|p| Some(p.name) == w.preset) {
        ui.weak(p.describe);
    }
    ui.horizontal(|ui| {
        for (k, name) in KINDS.iter().enumerate() {
            if ui.radio(kind(&w.spec) == k, *name).clicked() {
                w.choose_kind(k);
            }
        }
    });
    ui.separator();
    let problems = w.spec.problems(w.resolution);
    let problem = |field: Field| {
        problems
            .iter()
            .filter(move |(f, _)| *f == field)
            .map(|(_, m)| m.as_str())
    };
    let error = |ui: &mut egui::Ui, field: Field| {
        for m in problem(field) {
            ui.colored_label(ui.visuals().error_fg_color, m);
        }
    };
    egui::Grid::new("formula texts")
        .num_columns(2)
        .show(ui, |ui| {
            let names: &[&str] = match &w.spec {
                Spec::Height { .. } => &["z ="],
                Spec::Parametric { .. } => &["X =", "Y =", "Z ="],
                Spec::Implicit { .. } => &["φ ="],
            };
            let texts: Vec<&mut String> = match &mut w.spec {
                Spec::Height { f, .. } => vec![f],
                Spec::Parametric { r, .. } => r.iter_mut().collect(),
                Spec::Implicit { phi, .. } => vec![phi],
            };
            for (i, (name, text)) in names.iter().zip(texts).enumerate() {
                let label = ui.label(*name);
                ui.vertical(|ui| {
                    ui.add(
                        egui::TextEdit::singleline(text)
                            .code_editor()
                            .desired_width(360.0),
                    )
                    .labelled_by(label.id);
                    error(ui, Field::Text(i));
                });
                ui.end_row();
            }
        });
    let vars = w.spec.variables().join(", ");
    ui.weak(format!(
        "In {vars}, pi and e: + − * / ^ (groups to the left: 2^3^2 = 64), sin cos tan asin \
         acos atan sinh cosh tanh exp ln sqrt abs"
    ));
    ui.separator();
    bounds(ui, &mut w.spec);
    if let Spec::Parametric { periodic, .. } = &mut w.spec {
        ui.horizontal(|ui| {
            ui.label("periodic");
            ui.checkbox(&mut periodic.u, "in u")
                .on_hover_text("The edge u = u1 joins u = u0 (a cylinder-like patch)");
            ui.checkbox(&mut periodic.v, "in v")
                .on_hover_text("The edge v = v1 joins v = v0");
        });
    }
    error(ui, Field::Domain);
    ui.horizontal(|ui| {
        let label = ui.label("resolution");
        let range = w.spec.resolutions();
        ui.add(egui::DragValue::new(&mut w.resolution).range(range))
            .labelled_by(label.id);
        ui.label(match &w.spec {
            Spec::Implicit { .. } => "lattice cells per side of the box".to_string(),
            _ => format!(
                "samples per side ({} quads)",
                w.spec.faces(w.resolution).unwrap_or(0)
            ),
        });
    });
    error(ui, Field::Resolution);
    // Edited: no longer the preset as given.
    if let Some(name) = w.preset {
        let same = |p: &crate::generate::formula::Preset| {
            p.name == name && p.spec == w.spec && p.resolution == w.resolution
        };
        if !presets().iter().any(same) {
            w.preset = None;
        }
    }
    ui.separator();
    let valid = problems.is_empty();
    let busy = app.busy();
    let create = ui
        .add_enabled(valid && !busy, egui::Button::new("Create"))
        .on_hover_text("Sample the surface and compute its curvature (replaces the one shown)")
        .on_disabled_hover_text(if valid {
            "Busy: wait for the current work, or cancel it"
        } else {
            "Mend the formulas marked in red first"
        });
    if create.clicked() {
        let (spec, res) = (app.formula.spec.clone(), app.formula.resolution);
        app.commands.push(Command::OpenFormula(Box::new(spec), res));
    }
    invariants(app, ui);
}

/// The domain's or box's bounds, two per variable.
fn bounds(ui: &mut egui::Ui, spec: &mut Spec) {
    let (names, values): (&[&str], &mut [f64]) = match spec {
        Spec::Height { domain, .. } => (&["x", "y"], domain),
        Spec::Parametric { domain, .. } => (&["u", "v"], domain),
        Spec::Implicit { bbox, .. } => (&["x", "y", "z"], bbox),
    };
    egui::Grid::new("formula bounds")
        .num_columns(4)
        .show(ui, |ui| {
            for (name, pair) in names.iter().zip(values.chunks_mut(2)) {
                let label = ui.label(format!("{name} from"));
                ui.add(egui::DragValue::new(&mut pair[0]).speed(0.01))
                    .labelled_by(label.id);
                let label = ui.label("to");
                ui.add(egui::DragValue::new(&mut pair[1]).speed(0.01))
                    .labelled_by(label.id);
                ui.end_row();
            }
        });
}

/// The invariants of the surface on screen (made once per result: [`App::invariants`]).
fn invariants(app: &App, ui: &mut egui::Ui) {
    let (Some(doc), Some(inv)) = (&app.doc, app.invariants()) else {
        return;
    };
    ui.separator();
    ui.strong(format!(
        "The surface shown: {}",
        super::title_name(&doc.loaded)
    ));
    ui.label(format!("χ = V − E + F = {}", inv.euler));
    match inv.holonomy_over_2pi {
        Some(t) => ui.label(format!("Σ_v Φ_v / 2π = {t:.9} (holonomy)")),
        None => ui.label("Σ_v Φ_v / 2π: computing"),
    };
    if let Some(t) = inv.exact_over_2pi {
        ui.label(format!(
            "∫ K dA / 2π = {t:.6} (exact K over the dual cells)"
        ));
    }
    ui.weak(if inv.closed {
        "Closed: Gauss–Bonnet says both totals are χ — the holonomy's exactly, the \
         integral in the limit of fine meshes."
    } else {
        "With a boundary, the totals leave out the boundary's geodesic curvature and need \
         not be χ."
    });
}
