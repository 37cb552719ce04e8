//! Saving the window or the 3D view to a PNG once the frame that shows it is drawn.

use eframe::egui;

use super::{absolute, ui, App};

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
            match ui::save_png(&image, crop, &path) {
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
