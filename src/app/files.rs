//! Choosing files: the desktop's dialog where a file-dialog service runs, and otherwise an
//! in-app browser (a path field and a folder listing), so File ▸ Open, Export and the
//! screenshots always have a way. The status bar says which one is in use.
//!
//! rfd's Linux dialog talks to xdg-desktop-portal over D-Bus; without a session bus (SSH,
//! WSL, a bare X session) it returns nothing at once, with no window and no error. So the
//! native dialog is tried only where a session bus is announced, and a "nothing" that comes
//! back faster than a person could press Cancel marks it as unavailable for the session.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use eframe::egui;

use super::{App, Command};

/// What a chosen path is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Purpose {
    /// A mesh to open.
    Open,
    /// Where to export.
    Export,
    /// Where to save the 3D view.
    Screenshot,
    /// Where to save the whole window.
    WindowScreenshot,
}

impl Purpose {
    fn title(self) -> &'static str {
        match self {
            Purpose::Open => "Open a surface",
            Purpose::Export => "Export the surface (.glb, .gltf, .ply, .csv)",
            Purpose::Screenshot => "Save a screenshot of the 3D view (.png)",
            Purpose::WindowScreenshot => "Save a screenshot of the whole window (.png)",
        }
    }

    fn saves(self) -> bool {
        self != Purpose::Open
    }

    fn default_name(self) -> &'static str {
        match self {
            Purpose::Open => "",
            Purpose::Export => "zweibein.glb",
            Purpose::Screenshot => "zweibein.png",
            Purpose::WindowScreenshot => "zweibein-window.png",
        }
    }

    /// The extensions listed (all files are listed for saving).
    fn extensions(self) -> &'static [&'static str] {
        match self {
            Purpose::Open => &crate::mesh::EXTENSIONS,
            Purpose::Export => &["glb", "gltf", "ply", "csv"],
            _ => &["png"],
        }
    }

    /// The command that takes the chosen path.
    fn command(self, path: PathBuf) -> Command {
        match self {
            Purpose::Open => Command::Open(path),
            Purpose::Export => Command::Export(Some(path)),
            Purpose::Screenshot => Command::SaveScreenshot(Some(path)),
            Purpose::WindowScreenshot => Command::SaveWindowScreenshot(Some(path)),
        }
    }
}

/// Which dialog is used.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dialogs {
    /// The desktop's (xdg-desktop-portal, or the platform's own).
    Native,
    /// The in-app browser.
    InApp,
}

impl Dialogs {
    /// What this session can use: the native dialog off Linux, or where a D-Bus session is
    /// announced; the in-app browser otherwise.
    pub fn detect() -> Dialogs {
        if cfg!(target_os = "linux") && std::env::var_os("DBUS_SESSION_BUS_ADDRESS").is_none() {
            Dialogs::InApp
        } else {
            Dialogs::Native
        }
    }

    /// What the chosen path is for, in the dialog's title.
    pub fn describe(self) -> &'static str {
        match self {
            Dialogs::Native => "file dialog: the desktop's",
            Dialogs::InApp => "file dialog: in-app (no desktop file-dialog service)",
        }
    }
}

/// A "nothing" from the native dialog faster than this was no person's answer.
const TOO_FAST: Duration = Duration::from_millis(150);

/// The in-app browser's state.
#[derive(Debug)]
pub struct Browser {
    /// What the browser is choosing for (None: closed).
    pub purpose: Option<Purpose>,
    /// The folder shown.
    pub dir: PathBuf,
    /// The file name typed.
    pub name: String,
    /// (name, is a folder), folders first, each sorted.
    pub entries: Vec<(String, bool)>,
    /// Why the last choice failed.
    pub error: Option<String>,
}

impl Default for Browser {
    fn default() -> Self {
        Browser {
            purpose: None,
            dir: std::env::current_dir().unwrap_or_else(|_| PathBuf::from("/")),
            name: String::new(),
            entries: Vec::new(),
            error: None,
        }
    }
}

impl Browser {
    /// Opens the browser for `purpose` in `dir`.
    pub fn open(&mut self, purpose: Purpose, dir: Option<&Path>) {
        self.purpose = Some(purpose);
        if let Some(d) = dir.filter(|d| d.is_dir()) {
            self.dir = d.to_path_buf();
        }
        self.dir = std::fs::canonicalize(&self.dir).unwrap_or_else(|_| self.dir.clone());
        self.name = purpose.default_name().to_string();
        self.list();
    }

    /// Lists the folder: sub-folders, and files with the purpose's extensions.
    fn list(&mut self) {
        self.entries.clear();
        self.error = None;
        let exts = self.purpose.map_or(&[][..], Purpose::extensions);
        match std::fs::read_dir(&self.dir) {
            Err(e) => self.error = Some(format!("{}: {e}", self.dir.display())),
            Ok(rd) => {
                for entry in rd.flatten() {
                    let name = entry.file_name().to_string_lossy().into_owned();
                    if name.starts_with('.') {
                        continue;
                    }
                    let is_dir = entry.path().is_dir();
                    let ext = Path::new(&name)
                        .extension()
                        .and_then(|e| e.to_str())
                        .map(|e| e.to_ascii_lowercase())
                        .unwrap_or_default();
                    if is_dir || exts.contains(&ext.as_str()) {
                        self.entries.push((name, is_dir));
                    }
                }
                self.entries
                    .sort_by(|a, b| b.1.cmp(&a.1).then_with(|| a.0.cmp(&b.0)));
            }
        }
    }

    fn enter(&mut self, dir: PathBuf) {
        self.dir = dir;
        self.list();
    }

    /// The path the field names, absolute.
    fn chosen(&self) -> Option<PathBuf> {
        let name = self.name.trim();
        if name.is_empty() {
            return None;
        }
        let p = Path::new(name);
        Some(if p.is_absolute() {
            p.to_path_buf()
        } else {
            self.dir.join(p)
        })
    }
}

/// Asks for a path for `purpose`: the native dialog when available, else the in-app
/// browser (which answers later, through a command).
pub fn ask(app: &mut App, purpose: Purpose) {
    let start_dir = app.settings.last_dir.clone();
    if app.dialogs == Dialogs::Native {
        let mut d = rfd::FileDialog::new();
        if let Some(dir) = &start_dir {
            d = d.set_directory(dir);
        }
        d = match purpose {
            Purpose::Open => d
                .add_filter("surfaces", &crate::mesh::EXTENSIONS)
                .add_filter("all files", &["*"]),
            Purpose::Export => d
                .add_filter("glTF binary", &["glb"])
                .add_filter("glTF", &["gltf"])
                .add_filter("PLY", &["ply"])
                .add_filter("CSV", &["csv"])
                .set_file_name(purpose.default_name()),
            _ => d
                .add_filter("PNG", &["png"])
                .set_file_name(purpose.default_name()),
        };
        let t = Instant::now();
        let answer = if purpose.saves() {
            d.save_file()
        } else {
            d.pick_file()
        };
        match answer {
            Some(path) => {
                app.commands.push(purpose.command(path));
                return;
            }
            None if t.elapsed() >= TOO_FAST => return, // the user cancelled
            None => {
                app.dialogs = Dialogs::InApp;
                app.messages.push(
                    "the desktop's file dialog did not open: using the in-app one".to_string(),
                );
            }
        }
    }
    app.browser.open(purpose, start_dir.as_deref());
}

/// The in-app browser's window, while it is open.
pub fn window(app: &mut App, ctx: &egui::Context) {
    let Some(purpose) = app.browser.purpose else {
        return;
    };
    let mut open = true;
    let mut chosen = None;
    egui::Window::new(purpose.title())
        .open(&mut open)
        .default_width(520.0)
        .collapsible(false)
        .show(ctx, |ui| {
            let b = &mut app.browser;
            ui.horizontal(|ui| {
                if ui
                    .button("⬆ Up")
                    .on_hover_text("The parent folder")
                    .clicked()
                {
                    if let Some(parent) = b.dir.parent().map(Path::to_path_buf) {
                        b.enter(parent);
                    }
                }
                ui.label(b.dir.display().to_string());
            });
            if let Some(e) = &b.error {
                ui.colored_label(egui::Color32::from_rgb(230, 90, 80), e);
            }
            let mut go = None;
            egui::ScrollArea::vertical()
                .max_height(320.0)
                .show(ui, |ui| {
                    for (name, is_dir) in &b.entries {
                        let label = if *is_dir {
                            format!("{name}/")
                        } else {
                            name.clone()
                        };
                        let r = ui
                            .selectable_label(!*is_dir && *name == b.name, label)
                            .on_hover_text(if *is_dir {
                                "Click to enter the folder"
                            } else {
                                "Click to choose, double-click to open"
                            });
                        if r.clicked() {
                            go = Some((name.clone(), *is_dir, false));
                        }
                        if r.double_clicked() {
                            go = Some((name.clone(), *is_dir, true));
                        }
                    }
                });
            match go {
                Some((name, true, _)) => {
                    let d = b.dir.join(name);
                    b.enter(d);
                }
                Some((name, false, twice)) => {
                    b.name = name;
                    if twice {
                        chosen = b.chosen();
                    }
                }
                None => {}
            }
            ui.horizontal(|ui| {
                let label = ui.label(if purpose.saves() { "save as" } else { "file" });
                let field = ui
                    .add(egui::TextEdit::singleline(&mut b.name).desired_width(320.0))
                    .labelled_by(label.id)
                    .on_hover_text("A name in this folder, or a path (Enter to confirm)");
                let enter = field.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
                let verb = if purpose.saves() { "Save" } else { "Open" };
                if ui
                    .button(verb)
                    .on_hover_text("Confirm the name in the field")
                    .clicked()
                    || enter
                {
                    match b.chosen() {
                        Some(p) if p.is_dir() => b.enter(p),
                        Some(p) if !purpose.saves() && !p.is_file() => {
                            b.error = Some(format!("{}: no such file", p.display()));
                        }
                        Some(p) => chosen = Some(p),
                        None => b.error = Some("type a file name".into()),
                    }
                }
            });
        });
    if let Some(path) = chosen {
        app.browser.purpose = None;
        app.commands.push(purpose.command(path));
    } else if !open {
        app.browser.purpose = None;
    }
}
