//! The image: its texture, overlays (legend, optic axis, dichroscope labels) and the view's
//! orbit, zoom and reset.

use std::sync::Arc;

use eframe::egui;
use glam::{DQuat, DVec3, EulerRot};

use crate::render::Snapshot;
use crate::render::tone::Display;
use crate::render::views::{ViewMode, dichroscope_pixels, view_pixels};
use crate::scene::SceneDesc;
use crate::scene::description::{Instrument, Tone};

use super::loupe::Loupe;
use super::screen::fitted;
use super::{Command, GemscopeApp, Renderer, ViewerState, lock_ignoring_poison};

/// What the texture currently shows; any change re-derives it from the snapshot.
#[derive(Clone, Copy, PartialEq)]
pub(super) struct TextureKey {
    pub(super) generation: u64,
    pub(super) spp: u32,
    pub(super) block: u32,
    pub(super) exposure_ev: f64,
    pub(super) tone: Tone,
    pub(super) polarizer_deg: Option<f64>,
    pub(super) view: ViewMode,
    pub(super) dichroscope: bool,
    pub(super) denoised: bool,
}

impl GemscopeApp {
    /// The image, with orbit (drag), zoom (wheel) and reset (double-click, queued as a
    /// command). True if the view changed.
    pub(super) fn viewport(&mut self, ui: &mut egui::Ui) -> bool {
        let Some(snap) = self.latest() else {
            ui.centered_and_justified(|ui| ui.spinner());
            return false;
        };
        let key = texture_key(&self.state, &snap);
        self.refresh_texture(ui.ctx(), &snap, key);
        let Some(texture) = self.texture.as_ref().map(egui::TextureHandle::id) else {
            return false;
        };
        // The dichroscope shows the image twice, side by side.
        let copies = if key.dichroscope { 2 } else { 1 };
        let (rect, mut changed) = self.image_rect(ui, &snap, copies);
        let response = ui.allocate_rect(rect, egui::Sense::click_and_drag());
        let painter = ui.painter_at(rect);
        let full = egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0));
        painter.image(texture, rect, full, egui::Color32::WHITE);
        let on_handle = self.split_view(ui, rect);
        self.axis_gizmo(ui, response.rect);
        if key.dichroscope {
            dichroscope_labels(ui, response.rect);
        } else if self.state.view != ViewMode::Colour {
            legend(ui, response.rect, self.state.view, snap.scene.max_depth);
        }
        let to_pixel = |pos: egui::Pos2| {
            let r = response.rect;
            let fx = (pos.x - r.min.x) / r.width();
            let fy = (pos.y - r.min.y) / r.height();
            ((0.0..1.0).contains(&fx) && (0.0..1.0).contains(&fy)).then(|| {
                (
                    ((fx * (copies * snap.width) as f32) as u32) % snap.width,
                    (fy * snap.height as f32) as u32,
                )
            })
        };
        let hover = response
            .hover_pos()
            .and_then(|p| to_pixel(p).map(|px| (p, px)));
        self.loupe_active = false;
        if self.state.loupe
            && !key.dichroscope
            && let Some((pos, pixel)) = hover
        {
            self.show_loupe(ui, response.rect, pos, pixel);
            self.loupe_active = true;
        }
        if !self.loupe_active
            && let Some(Loupe {
                renderer: Renderer::Live(s),
                ..
            }) = &self.loupe
        {
            s.set_paused(true);
        }
        if response.clicked() {
            self.state.probe = response.interact_pointer_pos().and_then(to_pixel);
            self.state.probe_pinned = self.state.probe.is_some();
        } else if !self.state.probe_pinned {
            self.state.probe = response.hover_pos().and_then(to_pixel);
        }
        if response.double_clicked() {
            self.commands.push(Command::ResetView);
            return changed;
        }
        if response.dragged() && !on_handle {
            let d = response.drag_delta();
            if d != egui::Vec2::ZERO {
                orbit(&mut self.state.desc, d.x as f64, d.y as f64);
                changed = true;
            }
        }
        if response.hovered() {
            let scroll = ui.ctx().input(|i| i.smooth_scroll_delta.y);
            if scroll != 0.0 {
                zoom(&mut self.state.desc, (-scroll as f64 * 0.002).exp());
                changed = true;
            }
        }
        changed
    }

    /// Brings the texture up to `key`. With background rendering the conversion to display
    /// pixels (tens of milliseconds at 800×800) runs on its own thread and the texture shows
    /// the previous image until it is done, so no UI frame waits for it; inline, it is done
    /// at once (deterministic tests).
    fn refresh_texture(&mut self, ctx: &egui::Context, snap: &Arc<Snapshot>, key: TextureKey) {
        let ready = lock_ignoring_poison(&self.converted).take();
        if let Some((k, image)) = ready {
            upload(ctx, &mut self.texture, "render", image);
            self.texture_key = Some(k);
            self.converting = false;
        }
        if self.texture_key == Some(key) && self.texture.is_some() {
            return;
        }
        if self.repaint.is_none() {
            upload(ctx, &mut self.texture, "render", display_image(snap, key));
            self.texture_key = Some(key);
            return;
        }
        if self.converting {
            return;
        }
        let (s, out, c) = (Arc::clone(snap), Arc::clone(&self.converted), ctx.clone());
        let spawned = std::thread::Builder::new()
            .name("gemscope-display".into())
            .spawn(move || {
                let image = display_image(&s, key);
                *lock_ignoring_poison(&out) = Some((key, image));
                c.request_repaint();
            });
        match spawned {
            Ok(_) => self.converting = true,
            // No thread to spare: convert here rather than show nothing.
            Err(_) => {
                upload(ctx, &mut self.texture, "render", display_image(snap, key));
                self.texture_key = Some(key);
            }
        }
    }

    /// Where the image goes: at the shown size one texel per pixel (per 1/scale pixels),
    /// else (mid-resize, or at the scene's own size) scaled to fit, on whole pixels. True if
    /// the space for it settled at a new size (the render restarts at it).
    fn image_rect(&mut self, ui: &egui::Ui, snap: &Snapshot, copies: u32) -> (egui::Rect, bool) {
        let avail = ui.available_size();
        let ppp = ui.ctx().pixels_per_point();
        let mut changed = false;
        if self.state.fit_window {
            let now = ui.ctx().input(|i| i.time);
            changed |=
                self.state
                    .screen
                    .observe(&self.state.desc, [avail.x * ppp, avail.y * ppp], now);
            if self.state.screen.settling() {
                ui.ctx()
                    .request_repaint_after(std::time::Duration::from_millis(50));
            }
        }
        let aspect = (copies * snap.width) as f32 / snap.height as f32;
        let scale = self.state.render_scale;
        let at_screen_size = self.state.desc.camera.crop.is_none()
            && self.state.shown_box().map(|b| fitted(&self.state.desc, b))
                == Some([snap.width, snap.height]);
        let size = if at_screen_size {
            egui::vec2((copies * snap.width) as f32, snap.height as f32) / (ppp * scale)
        } else if avail.x / avail.y > aspect {
            egui::vec2(avail.y * aspect, avail.y)
        } else {
            egui::vec2(avail.x, avail.x / aspect)
        };
        (pixel_aligned(ui.max_rect().center(), size, ppp), changed)
    }

    /// The held image on the left of the divider, the current one on the right, with a handle
    /// to move the divider (see [`Command::ToggleComparison`]); true while the handle is
    /// dragged (the image then does not orbit).
    fn split_view(&mut self, ui: &egui::Ui, rect: egui::Rect) -> bool {
        let Some(before) = &self.before else {
            return false;
        };
        let t = self.state.split.clamp(0.0, 1.0);
        let x = rect.min.x + t * rect.width();
        let painter = ui.painter_at(rect);
        painter.image(
            before.id(),
            egui::Rect::from_min_max(rect.min, egui::pos2(x, rect.max.y)),
            egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(t, 1.0)),
            egui::Color32::WHITE,
        );
        painter.line_segment(
            [egui::pos2(x, rect.min.y), egui::pos2(x, rect.max.y)],
            egui::Stroke::new(2.0, egui::Color32::WHITE),
        );
        for (at, align, text) in [
            (x - 8.0, egui::Align2::RIGHT_TOP, "held"),
            (x + 8.0, egui::Align2::LEFT_TOP, "now"),
        ] {
            painter.text(
                egui::pos2(at, rect.min.y + 8.0),
                align,
                text,
                egui::FontId::proportional(13.0),
                egui::Color32::WHITE,
            );
        }
        let handle = egui::Rect::from_center_size(
            egui::pos2(x, rect.center().y),
            egui::vec2(14.0, rect.height()),
        );
        let r = ui.interact(handle, ui.scope_id().with("split"), egui::Sense::drag());
        if r.hovered() || r.dragged() {
            ui.ctx().set_cursor_icon(egui::CursorIcon::ResizeHorizontal);
        }
        if r.dragged()
            && let Some(p) = r.interact_pointer_pos()
        {
            self.state.split = ((p.x - rect.min.x) / rect.width()).clamp(0.0, 1.0);
        }
        r.dragged()
    }

    /// Holds the image on screen for a before/after comparison, or lets the held one go.
    pub(super) fn toggle_comparison(&mut self, ctx: &egui::Context) {
        if self.before.take().is_none()
            && let Some(snap) = self.latest()
        {
            let image = display_image(&snap, texture_key(&self.state, &snap));
            self.before = Some(ctx.load_texture("held", image, egui::TextureOptions::LINEAR));
        }
        self.state.comparing = self.before.is_some();
    }

    /// Size in pixels of the image on screen (twice the render's width in the dichroscope).
    pub fn displayed_size(&self) -> Option<[usize; 2]> {
        self.texture.as_ref().map(|t| t.size())
    }

    /// The optic axis of the first stone, projected on the image, in the top-left corner.
    fn axis_gizmo(&self, ui: &egui::Ui, rect: egui::Rect) {
        let Some(gem) = self.scene.gems.first() else {
            return;
        };
        if !gem.material.birefringent() && !gem.material.pleochroic() {
            return;
        }
        let (x, y) = self.scene.camera.project(gem.material.axis);
        let centre = rect.left_top() + egui::vec2(36.0, 36.0);
        let tip = egui::vec2(x as f32, -y as f32) * 26.0;
        let painter = ui.painter_at(rect);
        painter.circle_filled(centre, 30.0, egui::Color32::from_black_alpha(120));
        let stroke = egui::Stroke::new(2.5, egui::Color32::from_rgb(255, 210, 80));
        painter.line_segment([centre - tip, centre + tip], stroke);
        painter.circle_filled(centre + tip, 3.0, stroke.color);
        painter.text(
            centre + egui::vec2(0.0, 22.0),
            egui::Align2::CENTER_CENTER,
            "optic axis c",
            egui::FontId::proportional(10.0),
            egui::Color32::WHITE,
        );
    }
}

/// A rectangle of `size` points centred on `centre`, its corner on a physical pixel, so that an
/// image rendered at the shown size maps one texel to one pixel.
fn pixel_aligned(centre: egui::Pos2, size: egui::Vec2, ppp: f32) -> egui::Rect {
    let px = |v: f32| (v * ppp).round() / ppp;
    let min = egui::pos2(px(centre.x - 0.5 * size.x), px(centre.y - 0.5 * size.y));
    egui::Rect::from_min_size(min, egui::vec2(px(size.x), px(size.y)))
}

/// What the display of `snap` depends on under the current settings.
pub(super) fn texture_key(state: &ViewerState, snap: &Snapshot) -> TextureKey {
    TextureKey {
        generation: snap.generation,
        spp: snap.spp,
        block: snap.block,
        exposure_ev: state.desc.render.exposure_ev,
        tone: state.desc.render.tone,
        polarizer_deg: state.desc.camera.polarizer_deg,
        view: state.view,
        dichroscope: state.desc.instrument == Instrument::Dichroscope,
        denoised: state.denoised_view,
    }
}

/// The display pixels of a snapshot for a view (the dichroscope's two windows, or one view).
pub(super) fn display_image(snap: &Snapshot, key: TextureKey) -> egui::ColorImage {
    let (w, h) = (snap.width as usize, snap.height as usize);
    let stokes = snap.shown_stokes(key.denoised);
    let display = Display {
        exposure_ev: key.exposure_ev,
        tone: key.tone,
    };
    if key.dichroscope {
        let rgb = dichroscope_pixels(stokes, snap.width, snap.height, display);
        return egui::ColorImage::from_rgb([2 * w, h], &rgb);
    }
    let rgb = view_pixels(
        stokes,
        &snap.path_stats,
        key.view,
        key.polarizer_deg,
        display,
        snap.scene.max_depth,
    );
    egui::ColorImage::from_rgb([w, h], &rgb)
}

/// The dichroscope's window titles and the line between the windows.
fn dichroscope_labels(ui: &egui::Ui, rect: egui::Rect) {
    let painter = ui.painter_at(rect);
    let mid = rect.center().x;
    painter.line_segment(
        [egui::pos2(mid, rect.min.y), egui::pos2(mid, rect.max.y)],
        egui::Stroke::new(2.0, egui::Color32::from_gray(20)),
    );
    for (x, text) in [
        (rect.min.x + 8.0, "analyzer 0° (image right)"),
        (mid + 8.0, "analyzer 90°"),
    ] {
        painter.text(
            egui::pos2(x, rect.max.y - 8.0),
            egui::Align2::LEFT_BOTTOM,
            text,
            egui::FontId::proportional(12.0),
            egui::Color32::WHITE,
        );
    }
}

/// Puts `image` into `texture`, creating it on first use.
pub(super) fn upload(
    ctx: &egui::Context,
    texture: &mut Option<egui::TextureHandle>,
    name: &str,
    image: egui::ColorImage,
) {
    match texture {
        Some(t) => t.set(image, egui::TextureOptions::LINEAR),
        None => *texture = Some(ctx.load_texture(name, image, egui::TextureOptions::LINEAR)),
    }
}

/// The colour key of a false-colour view, in the top-right corner of the image.
fn legend(ui: &egui::Ui, rect: egui::Rect, view: ViewMode, max_depth: u32) {
    let painter = ui.painter_at(rect);
    let (w, h) = (140.0, 12.0);
    let origin = rect.right_top() + egui::vec2(-w - 12.0, 12.0);
    // Only the number: the view's name, centred, says what is counted.
    let depth_top = crate::render::views::depth_scale(max_depth).to_string();
    let (lo, hi) = match view {
        ViewMode::S1 | ViewMode::S2 | ViewMode::S3 => ("−1", "+1"),
        ViewMode::Dop => ("0", "1"),
        ViewMode::Aop => ("−90°", "+90°"),
        ViewMode::Depth => ("0", depth_top.as_str()),
        ViewMode::ERays => ("all o", "all e"),
        _ => ("0", "max"),
    };
    painter.rect_filled(
        egui::Rect::from_min_size(
            origin - egui::vec2(6.0, 4.0),
            egui::vec2(w + 12.0, h + 26.0),
        ),
        3.0,
        egui::Color32::from_black_alpha(150),
    );
    for k in 0..w as usize {
        let t = k as f64 / (w as f64 - 1.0);
        let c = match view {
            ViewMode::S1 | ViewMode::S2 | ViewMode::S3 => {
                crate::render::views::diverging(2.0 * t - 1.0)
            }
            ViewMode::Aop => crate::render::views::hue((t - 0.5) * std::f64::consts::PI, 1.0),
            _ => crate::render::views::ramp(t),
        };
        let x = origin.x + k as f32;
        painter.line_segment(
            [egui::pos2(x, origin.y), egui::pos2(x, origin.y + h)],
            egui::Stroke::new(1.0, egui::Color32::from_rgb(c[0], c[1], c[2])),
        );
    }
    let font = egui::FontId::proportional(10.0);
    let y = origin.y + h + 8.0;
    painter.text(
        egui::pos2(origin.x, y),
        egui::Align2::LEFT_CENTER,
        lo,
        font.clone(),
        egui::Color32::WHITE,
    );
    painter.text(
        egui::pos2(origin.x + w, y),
        egui::Align2::RIGHT_CENTER,
        hi,
        font.clone(),
        egui::Color32::WHITE,
    );
    painter.text(
        egui::pos2(origin.x + w / 2.0, y),
        egui::Align2::CENTER_CENTER,
        view.label(),
        font,
        egui::Color32::WHITE,
    );
}

/// Trackball: horizontal drag turns the stones about the vertical axis, vertical drag tips them
/// about the camera's horizontal axis; each stone turns about its own centre.
pub fn orbit(desc: &mut SceneDesc, dx: f64, dy: f64) {
    let cam = &desc.camera;
    let fwd = (DVec3::from(cam.look_at_mm) - DVec3::from(cam.position_mm)).normalize_or_zero();
    let right = fwd.cross(DVec3::from(cam.up)).normalize_or(DVec3::X);
    let turn =
        DQuat::from_axis_angle(DVec3::Z, dx * 0.01) * DQuat::from_axis_angle(right, dy * 0.01);
    for g in &mut desc.gems {
        let [x, y, z] = g.rotation_deg.map(f64::to_radians);
        let q = (turn * DQuat::from_euler(EulerRot::XYZ, x, y, z)).normalize();
        let (a, b, c) = q.to_euler(EulerRot::XYZ);
        g.rotation_deg = [a.to_degrees(), b.to_degrees(), c.to_degrees()];
    }
}

/// Moves the camera along its view line, keeping what it looks at; `factor` < 1 comes closer.
pub fn zoom(desc: &mut SceneDesc, factor: f64) {
    let target = DVec3::from(desc.camera.look_at_mm);
    let offset = DVec3::from(desc.camera.position_mm) - target;
    let len = offset.length();
    let new_len = (len * factor).clamp(1.0, 1.0e5);
    if len > 0.0 {
        desc.camera.position_mm = (target + offset * (new_len / len)).to_array();
    }
}

/// Puts the camera and the stones' orientation back as loaded (parameters stay as edited).
pub fn reset_view(state: &mut ViewerState) {
    state.desc.camera = state.original.camera.clone();
    for (g, o) in state.desc.gems.iter_mut().zip(&state.original.gems) {
        g.rotation_deg = o.rotation_deg;
    }
}
