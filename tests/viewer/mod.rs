//! The viewer's test harness, shared by the kittest suites: building the app (with or
//! without a GPU), stepping until the worker is done, saving rendered windows.
#![allow(dead_code)]

use std::time::{Duration, Instant};

use egui_kittest::Harness;
use zweibein::app::worker::Source;
use zweibein::app::{App, Command};

pub fn harness(source: Source, gpu: bool) -> Option<Harness<'static, App>> {
    let build = move || {
        let b = Harness::builder().with_size([1600.0, 1000.0]);
        let b = if gpu { b.wgpu() } else { b };
        b.build_eframe(move |cc| App::new(cc, Some(source.clone())))
    };
    if !gpu {
        return Some(build());
    }
    // Skip only where there is truly no adapter (asked of wgpu itself): a panic while
    // building the app — a shader or pipeline the device rejects — must fail the test, not
    // pass for a missing GPU. CI installs lavapipe, so there a missing adapter fails too.
    if !adapter_available() {
        assert!(
            std::env::var_os("CI").is_none(),
            "no wgpu adapter in CI: install mesa-vulkan-drivers (lavapipe)"
        );
        eprintln!("notice: no wgpu adapter here; skipping the rendering test");
        return None;
    }
    Some(build())
}

pub fn adapter_available() -> bool {
    use eframe::egui_wgpu::wgpu;
    let instance =
        wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions::default())).is_ok()
}

/// Steps the harness until the worker is idle and `done` holds (60 s at most).
pub fn settle(h: &mut Harness<'_, App>, done: impl Fn(&App) -> bool) {
    let start = Instant::now();
    loop {
        h.step();
        if !h.state().busy() && done(h.state()) {
            h.step();
            return;
        }
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "the worker did not finish"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
}

pub fn computed(app: &App) -> bool {
    app.results().is_some()
}

/// Runs `command` (a load) and steps until the mesh whose name contains `name` is loaded
/// and computed.
pub fn open_and_settle(h: &mut Harness<'_, App>, command: Command, name: &str) {
    h.state_mut().commands.push(command);
    settle_on(h, name);
}

/// Steps until the mesh whose name contains `name` is loaded and computed.
pub fn settle_on(h: &mut Harness<'_, App>, name: &str) {
    h.step();
    settle(h, |a| {
        a.doc.as_ref().is_some_and(|d| d.loaded.name.contains(name)) && computed(a)
    });
}

/// Renders the window, saves it (to `screenshots/` with `UPDATE_SCREENSHOTS`) and checks
/// that it shows something: a blank or broken frame has a handful of colours.
pub fn save(h: &mut Harness<'_, App>, name: &str) -> image::RgbaImage {
    let img = h.render().expect("render");
    let (w, ht) = img.dimensions();
    let n = colours_in(&img, 0..w, 0..ht);
    assert!(n > 50, "{name}: only {n} colours in the whole window");
    if std::env::var_os("UPDATE_SCREENSHOTS").is_some() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("screenshots");
        std::fs::create_dir_all(&dir).unwrap();
        img.save(dir.join(format!("{name}.png"))).unwrap();
    } else {
        let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
        img.save(dir.join(format!("{name}.png"))).unwrap();
    }
    img
}

/// The number of distinct colours in a region: a blank or broken 3D view has very few.
pub fn colours_in(
    img: &image::RgbaImage,
    x: std::ops::Range<u32>,
    y: std::ops::Range<u32>,
) -> usize {
    let mut set = std::collections::HashSet::new();
    for j in y.step_by(3) {
        for i in x.clone().step_by(3) {
            set.insert(img.get_pixel(i, j).0);
        }
    }
    set.len()
}
