//! The loupe: a magnified inset that follows the cursor, with its own renderer.

use std::sync::Arc;

use eframe::egui;

use crate::render::{RenderSession, SessionOptions, Snapshot};
use crate::scene::Scene;

use super::viewport::{TextureKey, display_image, texture_key, upload};
use super::{GemscopeApp, Renderer, inline_snapshot};

/// Side of the loupe's image in pixels.
pub const LOUPE_SIZE: u32 = 160;

/// The loupe's own renderer: a crop window of the current scene around the cursor. While it
/// is shown the main render pauses, so the loupe refines at the machine's full rate.
pub(super) struct Loupe {
    pub(super) renderer: Renderer,
    pub(super) scene: Arc<Scene>,
    /// Main-image pixel it is centred on, and the main restart count it was made for.
    pub(super) centre: (u32, u32),
    pub(super) restarts: u64,
    pub(super) zoom: f64,
    pub(super) texture: Option<egui::TextureHandle>,
    pub(super) texture_key: Option<TextureKey>,
}

impl GemscopeApp {
    /// The loupe's snapshot, if it has one.
    pub fn loupe_latest(&self) -> Option<Arc<Snapshot>> {
        match &self.loupe.as_ref()?.renderer {
            Renderer::Live(s) => s.latest(),
            Renderer::Inline { latest } => latest.clone(),
        }
    }

    /// Centres the loupe on `pixel` (restarting it if the pixel or the scene changed) and
    /// draws it beside the cursor.
    pub(super) fn show_loupe(
        &mut self,
        ui: &egui::Ui,
        rect: egui::Rect,
        pos: egui::Pos2,
        pixel: (u32, u32),
    ) {
        if !self.aim_loupe(pixel) {
            return;
        }
        let Some(l) = &mut self.loupe else { return };
        if let Renderer::Live(s) = &l.renderer {
            s.set_paused(self.state.paused);
        }
        let snap = match &l.renderer {
            Renderer::Live(s) => s.latest(),
            Renderer::Inline { latest } => latest.clone(),
        };
        let Some(snap) = snap.filter(|s| Arc::ptr_eq(&s.scene, &l.scene)) else {
            return;
        };
        let key = TextureKey {
            dichroscope: false,
            ..texture_key(&self.state, &snap)
        };
        if l.texture_key != Some(key) || l.texture.is_none() {
            upload(ui.ctx(), &mut l.texture, "loupe", display_image(&snap, key));
            l.texture_key = Some(key);
        }
        let Some(texture) = &l.texture else { return };
        draw_loupe(ui, texture, rect, pos, self.state.loupe_zoom, snap.spp);
    }

    /// Points the loupe at `pixel`, restarting its render if the pixel, the main render or the
    /// zoom changed; false if its crop of the scene does not build.
    fn aim_loupe(&mut self, pixel: (u32, u32)) -> bool {
        let stale = self.loupe.as_ref().is_none_or(|l| {
            l.centre != pixel || l.restarts != self.restarts || l.zoom != self.state.loupe_zoom
        });
        if stale {
            let desc = crate::scene::instruments::loupe(
                &self.state.shown_desc(),
                pixel.0 as f64 + 0.5,
                pixel.1 as f64 + 0.5,
                self.state.loupe_zoom,
                LOUPE_SIZE,
            );
            let Ok(scene) = Scene::build(&desc).map(Arc::new) else {
                return false;
            };
            let reuse = self.loupe.take();
            let renderer = match (reuse, &self.repaint) {
                (Some(l), _) if matches!(l.renderer, Renderer::Live(_)) => {
                    if let Renderer::Live(s) = &l.renderer {
                        s.restart(Arc::clone(&scene));
                    }
                    l.renderer
                }
                (_, Some(repaint)) => {
                    let r = Arc::clone(repaint);
                    let options = SessionOptions {
                        ladder: vec![4],
                        ..SessionOptions::default()
                    };
                    Renderer::Live(RenderSession::new(
                        Arc::clone(&scene),
                        options,
                        Box::new(move || r()),
                    ))
                }
                (_, None) => Renderer::Inline {
                    latest: Some(inline_snapshot(&scene, self.restarts + 1)),
                },
            };
            self.loupe = Some(Loupe {
                renderer,
                scene,
                centre: pixel,
                restarts: self.restarts,
                zoom: self.state.loupe_zoom,
                texture: None,
                texture_key: None,
            });
        }
        true
    }
}

/// The loupe's image beside the cursor at `pos`, inside `rect`, framed and captioned.
fn draw_loupe(
    ui: &egui::Ui,
    texture: &egui::TextureHandle,
    rect: egui::Rect,
    pos: egui::Pos2,
    zoom: f64,
    spp: u32,
) {
    let side = LOUPE_SIZE as f32;
    // Beside the cursor, flipped to stay inside the image.
    let mut min = pos + egui::vec2(24.0, 24.0);
    if min.x + side > rect.max.x {
        min.x = pos.x - 24.0 - side;
    }
    if min.y + side > rect.max.y {
        min.y = pos.y - 24.0 - side;
    }
    let frame = egui::Rect::from_min_size(min, egui::vec2(side, side));
    let painter = ui.painter_at(ui.clip_rect());
    painter.image(
        texture.id(),
        frame,
        egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0)),
        egui::Color32::WHITE,
    );
    painter.rect_stroke(
        frame,
        2.0,
        egui::Stroke::new(1.5, egui::Color32::from_rgb(255, 210, 80)),
        egui::StrokeKind::Outside,
    );
    painter.text(
        frame.left_bottom() + egui::vec2(4.0, -4.0),
        egui::Align2::LEFT_BOTTOM,
        format!("×{zoom:.0} · {spp} spp"),
        egui::FontId::proportional(10.0),
        egui::Color32::WHITE,
    );
}
