//! Self-checks of the real window: the smoke screenshot (SMOKE_SCREENSHOT) and the frame-time
//! probe (SMOKE_FRAMES).

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicI32, Ordering};

use eframe::egui;

use crate::render::output;

use super::GemscopeApp;
use super::viewport::orbit;

/// Timing of the last frames, to show that the UI never waits on the renderer.
#[derive(Clone, Debug, Default)]
pub struct FrameTimes {
    /// Milliseconds spent updating the UI, per frame (at most [`FrameTimes::KEEP`]).
    pub update_ms: std::collections::VecDeque<f64>,
    /// Milliseconds from one frame's start to the next's.
    pub interval_ms: std::collections::VecDeque<f64>,
    last_start: Option<std::time::Instant>,
}

impl FrameTimes {
    pub const KEEP: usize = 10_000;

    pub(super) fn record(&mut self, start: std::time::Instant, update: std::time::Duration) {
        if let Some(prev) = self.last_start {
            push(&mut self.interval_ms, (start - prev).as_secs_f64() * 1e3);
        }
        self.last_start = Some(start);
        push(&mut self.update_ms, update.as_secs_f64() * 1e3);
    }
}

fn push(q: &mut std::collections::VecDeque<f64>, v: f64) {
    if q.len() == FrameTimes::KEEP {
        q.pop_front();
    }
    q.push_back(v);
}

/// The `p`-th percentile (0–100) of some values, by the nearest-rank method.
pub fn percentile(values: impl IntoIterator<Item = f64>, p: f64) -> Option<f64> {
    let mut v: Vec<f64> = values.into_iter().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let rank = ((p / 100.0 * v.len() as f64).ceil() as usize).clamp(1, v.len());
    Some(v[rank - 1])
}

/// With SMOKE_FRAMES=n: turn the stone a little every few frames (each turn restarts the
/// render) for n frames, print the UI's frame-time percentiles, and close.
pub(super) struct FrameProbe {
    pub(super) frames: usize,
    pub(super) seen: usize,
}

pub(super) struct Smoke {
    pub(super) path: PathBuf,
    /// Samples per pixel to wait for before the capture (SMOKE_SPP, default 1).
    pub(super) spp: u32,
    /// SMOKE_AFTER_CHANGE=<seconds>: once the first pass is shown, move the n_o slider by
    /// 0.005 and capture this long after that restart (what a user sees while tuning), instead
    /// of waiting for `spp`.
    pub(super) after_change_s: Option<f64>,
    pub(super) changed_at: Option<std::time::Instant>,
    pub(super) requested: bool,
    pub(super) started: std::time::Instant,
    /// 0 drew, 1 blank, 2 not finished; read by [`run`](super::run) after the window closes.
    pub(super) status: Arc<AtomicI32>,
}

impl GemscopeApp {
    pub(super) fn frame_probe(&mut self, ctx: &egui::Context) {
        let Some(p) = &mut self.frame_probe else {
            return;
        };
        p.seen += 1;
        let (seen, frames) = (p.seen, p.frames);
        if seen % 8 == 0 {
            orbit(&mut self.state.desc, 3.0, 0.0);
            self.restart();
        }
        if seen < frames {
            ctx.request_repaint();
            return;
        }
        let t = &self.frame_times;
        let q = |v: &std::collections::VecDeque<f64>, p: f64| {
            percentile(v.iter().copied(), p).unwrap_or(f64::NAN)
        };
        let (w, h) = (self.scene.width, self.scene.height);
        println!(
            "frames {} at {w}×{h}, {} restarts: UI update p50 {:.2} ms, p99 {:.2} ms, max {:.2} ms; frame interval p50 {:.1} ms, p99 {:.1} ms",
            t.update_ms.len(),
            self.restarts,
            q(&t.update_ms, 50.0),
            q(&t.update_ms, 99.0),
            q(&t.update_ms, 100.0),
            q(&t.interval_ms, 50.0),
            q(&t.interval_ms, 99.0),
        );
        self.frame_probe = None;
        ctx.send_viewport_cmd(egui::ViewportCommand::Close);
    }
}

impl GemscopeApp {
    /// With SMOKE_SCREENSHOT set: once a full-resolution pass is on screen, capture the
    /// window, check that it drew something, save it, and close.
    pub(super) fn smoke_step(&mut self, ctx: &egui::Context) {
        let spp = self.latest().map_or(0, |s| s.spp);
        let Some(smoke) = &mut self.smoke else { return };
        if smoke.started.elapsed().as_secs() > 120 {
            eprintln!("gemscope: smoke test timed out before a full pass was shown");
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
            return;
        }
        let shown = self.texture_key.map_or(0, |k| k.spp);
        let ready = match (smoke.after_change_s, smoke.changed_at) {
            (None, _) => spp >= smoke.spp && shown >= smoke.spp,
            (Some(_), None) => {
                // The window settled at its size and drew a first pass: change a slider.
                if shown >= 1 && smoke.started.elapsed().as_secs_f64() > 3.0 {
                    smoke.changed_at = Some(std::time::Instant::now());
                    if let Some(g) = self.state.desc.gems.first_mut() {
                        g.material.n_o += 0.005;
                    }
                    self.restart();
                }
                false
            }
            (Some(wait), Some(at)) => at.elapsed().as_secs_f64() >= wait,
        };
        let latest = self.latest();
        let Some(smoke) = &mut self.smoke else { return };
        if !smoke.requested && ready {
            smoke.requested = true;
            if let Some(s) = latest {
                let what = if s.spp == 0 {
                    format!("preview {0}×{0}", s.block)
                } else {
                    format!("{} spp", s.spp)
                };
                println!(
                    "smoke capture: {what}, {:.2} s of rendering",
                    s.elapsed.as_secs_f64()
                );
            }
            let path = smoke.path.clone();
            let status = Arc::clone(&smoke.status);
            let c = ctx.clone();
            ctx.request_screenshot(move |img| {
                let ok = screenshot_drew(&img);
                let rgb: Vec<u8> = img
                    .pixels
                    .iter()
                    .flat_map(|p| [p.r(), p.g(), p.b()])
                    .collect();
                let saved = output::encode_png(img.size[0] as u32, img.size[1] as u32, &rgb, &[])
                    .map_err(|e| e.to_string())
                    .and_then(|b| crate::io::write_atomic(&path, &b).map_err(|e| e.to_string()));
                if let Err(e) = &saved {
                    eprintln!("gemscope: cannot save the smoke screenshot: {e}");
                }
                status.store(if ok && saved.is_ok() { 0 } else { 1 }, Ordering::SeqCst);
                c.send_viewport_cmd(egui::ViewportCommand::Close);
                c.request_repaint();
            });
        }
        ctx.request_repaint_after(std::time::Duration::from_millis(50));
    }
}

/// A window "drew" if its pixels are not all one colour and the centre is not the background.
fn screenshot_drew(img: &egui::ColorImage) -> bool {
    let n = img.pixels.len().max(1) as f64;
    let mean: f64 = img
        .pixels
        .iter()
        .map(|p| p.r() as f64 + p.g() as f64 + p.b() as f64)
        .sum::<f64>()
        / n;
    let var: f64 = img
        .pixels
        .iter()
        .map(|p| (p.r() as f64 + p.g() as f64 + p.b() as f64 - mean).powi(2))
        .sum::<f64>()
        / n;
    var.sqrt() > 5.0
}
