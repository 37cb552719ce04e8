//! Saving the window or the 3D view to a PNG once the frame that shows it is drawn.

use std::path::Path;

use eframe::egui;

use super::{absolute, App};

impl App {
    pub(super) fn save_pending_screenshot(&mut self, ctx: &egui::Context) {
        if let Some((path, whole)) = self.pending_screenshot.take() {
            let slot = self.screenshot.clone();
            let repaint = ctx.clone();
            ctx.request_screenshot(move |image| {
                if let Ok(mut s) = slot.lock() {
                    *s = Some((path, whole, image));
                }
                repaint.request_repaint();
            });
        }
        let done = self.screenshot.lock().ok().and_then(|mut s| s.take());
        if let Some((path, whole, image)) = done {
            let ppp = ctx.pixels_per_point();
            let crop = self.capture_rect.filter(|_| !whole).map(|r| {
                [
                    (r.min.x * ppp) as usize,
                    (r.min.y * ppp) as usize,
                    (r.width() * ppp) as usize,
                    (r.height() * ppp) as usize,
                ]
            });
            match save_png(&image, crop, &path) {
                Ok(()) => {
                    self.messages
                        .push(format!("saved {}", absolute(&path).display()));
                    if self
                        .screenshot_and_quit
                        .as_ref()
                        .is_some_and(|(p, _)| p == &path)
                    {
                        // `view --screenshot` says where it wrote.
                        println!("{}", absolute(&path).display());
                        ctx.send_viewport_cmd(egui::ViewportCommand::Close);
                    }
                }
                Err(e) => {
                    self.error = Some(format!(
                        "{}: cannot save the screenshot: {e}",
                        path.display()
                    ))
                }
            }
        }
    }
}

/// Saves (a crop of) an image as PNG, atomically.
pub fn save_png(
    image: &egui::ColorImage,
    crop: Option<[usize; 4]>,
    path: &Path,
) -> Result<(), String> {
    let [w, h] = image.size;
    let [x0, y0, cw, ch] = crop.unwrap_or([0, 0, w, h]);
    let (x0, y0) = (x0.min(w), y0.min(h));
    let (cw, ch) = (cw.min(w - x0).max(1), ch.min(h - y0).max(1));
    let mut rgba = Vec::with_capacity(cw * ch * 4);
    for y in y0..y0 + ch {
        for x in x0..x0 + cw {
            rgba.extend_from_slice(&image.pixels[y * w + x].to_array());
        }
    }
    let img = image::RgbaImage::from_raw(cw as u32, ch as u32, rgba).ok_or("bad image size")?;
    let mut bytes = Vec::new();
    img.write_to(
        &mut std::io::Cursor::new(&mut bytes),
        image::ImageFormat::Png,
    )
    .map_err(|e| e.to_string())?;
    crate::mesh::write_atomic(path, &bytes).map_err(|e| e.to_string())
}
