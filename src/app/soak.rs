//! The soak test (SMOKE_SOAK=seconds): the real window held under load, the stone turned
//! continuously and a slider changed every second, while the resident memory, the UI's
//! update times and the arrival of new images are watched. At the end it prints the figures
//! and exits with status 1 if, after the first minute (the first half of a shorter run), the
//! resident memory's peak in the second half of the run exceeds the first half's by more than
//! 10 %, a UI update took more than 50 ms, or no new image came for more than 5 s
//! (docs/reliability.md).

use std::time::Instant;

use eframe::egui;

use super::GemscopeApp;
use super::viewport::orbit;

/// Frames between two small turns of the stone.
const TURN_EVERY: u64 = 4;
const MAX_GROWTH: f64 = 0.10;
const MAX_UPDATE_MS: f64 = 50.0;
const MAX_WAIT_S: f64 = 5.0;

pub(super) struct Soak {
    seconds: f64,
    started: Instant,
    frames: u64,
    ticks: u64,
    /// The most resident memory in the first and the second half of the time after the
    /// warm-up: it swings by a film's worth as restarts recycle buffers, so a leak shows as
    /// the second half's peak above the first's.
    rss_first: u64,
    rss_second: u64,
    max_update_ms: f64,
    last_image: Option<(u64, u32)>,
    last_new_image: Instant,
    longest_wait_s: f64,
}

impl Soak {
    pub(super) fn new(seconds: f64) -> Self {
        let now = Instant::now();
        Self {
            seconds,
            started: now,
            frames: 0,
            ticks: 0,
            rss_first: 0,
            rss_second: 0,
            max_update_ms: 0.0,
            last_image: None,
            last_new_image: now,
            longest_wait_s: 0.0,
        }
    }

    /// The warm-up after which memory must hold: a minute, or half of a shorter run.
    fn warm_up_s(&self) -> f64 {
        (0.5 * self.seconds).min(60.0)
    }
}

/// Resident set size in bytes (Linux: the second field of /proc/self/statm, in pages).
fn resident_bytes() -> u64 {
    std::fs::read_to_string("/proc/self/statm")
        .ok()
        .and_then(|s| {
            s.split_whitespace()
                .nth(1)
                .and_then(|v| v.parse::<u64>().ok())
        })
        .map_or(0, |pages| pages * 4096)
}

impl GemscopeApp {
    /// One frame of the soak; `update_ms`: what this frame's UI update took.
    pub(super) fn soak_step(&mut self, ctx: &egui::Context, update_ms: f64) {
        if self.soak.is_none() {
            return;
        }
        let image = self.latest().map(|l| (l.generation, l.spp));
        let Some(s) = &mut self.soak else { return };
        s.frames += 1;
        let t = s.started.elapsed().as_secs_f64();
        // The first second opens the window and builds the first scene.
        if t > 1.0 {
            s.max_update_ms = s.max_update_ms.max(update_ms);
        }
        if image != s.last_image {
            s.last_image = image;
            s.last_new_image = Instant::now();
        }
        s.longest_wait_s = s
            .longest_wait_s
            .max(s.last_new_image.elapsed().as_secs_f64());
        let rss = resident_bytes();
        let warm = s.warm_up_s();
        if t >= warm {
            let half = if t < 0.5 * (warm + s.seconds) {
                &mut s.rss_first
            } else {
                &mut s.rss_second
            };
            *half = (*half).max(rss);
        }
        let turn = s.frames % TURN_EVERY == 0;
        let tick = t as u64 > s.ticks;
        if tick {
            s.ticks = t as u64;
        }
        let (done, ticks) = (t >= s.seconds, s.ticks);
        if turn {
            orbit(&mut self.state.desc, 1.0, 0.0);
        }
        if tick && let Some(g) = self.state.desc.gems.first_mut() {
            // The ordinary index, up and down by 0.005: a slider move every second.
            let m = &mut g.material;
            m.n_o = if ticks % 2 == 0 {
                m.n_o + 0.005
            } else {
                m.n_o - 0.005
            };
        }
        if turn || tick {
            self.restart();
        }
        if done {
            self.soak_report();
        }
        ctx.request_repaint();
    }

    fn soak_report(&mut self) {
        let Some(s) = self.soak.take() else { return };
        let base = s.rss_first.max(1);
        let growth = s.rss_second as f64 / base as f64 - 1.0;
        let ok = growth <= MAX_GROWTH
            && s.max_update_ms <= MAX_UPDATE_MS
            && s.longest_wait_s <= MAX_WAIT_S;
        println!(
            "soak {}: {:.0} s, {} frames, {} slider changes, {} restarts; resident memory at most {:.1} MB in the first half after {:.0} s, {:.1} MB in the second ({:+.1} %, limit {:.0} %); UI update at most {:.1} ms (limit {MAX_UPDATE_MS:.0}); longest wait for a new image {:.2} s (limit {MAX_WAIT_S:.0})",
            if ok { "pass" } else { "FAIL" },
            s.seconds,
            s.frames,
            s.ticks,
            self.restarts,
            base as f64 / 1e6,
            s.warm_up_s(),
            s.rss_second as f64 / 1e6,
            100.0 * growth,
            100.0 * MAX_GROWTH,
            s.max_update_ms,
            s.longest_wait_s,
        );
        if !ok {
            std::process::exit(1);
        }
        std::process::exit(0);
    }
}
