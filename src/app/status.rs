//! The status line under the image and the pixel probe.

use eframe::egui;

use crate::render::output;
use crate::render::views::{dop_aop, stokes_luminance};

use super::GemscopeApp;

impl GemscopeApp {
    pub(super) fn status_line(&mut self, ui: &mut egui::Ui) {
        let text = match self.latest() {
            Some(s) => {
                let secs = s.elapsed.as_secs_f64();
                let rate = if secs > 0.0 {
                    s.paths as f64 / secs / 1e6
                } else {
                    0.0
                };
                let what = if s.spp == 0 {
                    format!("preview {}×{}", s.block, s.block)
                } else if s.has_denoised() && self.state.denoised_view {
                    format!("{} spp, denoised", s.spp)
                } else if self.state.denoised_view
                    && matches!(
                        self.state.desc.instrument,
                        crate::scene::description::Instrument::Conoscope { .. }
                    )
                {
                    format!("{} spp, raw (the conoscope is never denoised)", s.spp)
                } else {
                    format!("{} spp, raw", s.spp)
                };
                let bad = if s.bad_samples > 0 {
                    format!(" · {} NaN samples zeroed", s.bad_samples)
                } else {
                    String::new()
                };
                format!(
                    "{what} · {secs:.2} s · {rate:.2} Mpaths/s · {}×{}{bad}",
                    s.width, s.height
                )
            }
            None => "starting…".into(),
        };
        ui.horizontal(|ui| {
            if let Some(l) = &self.loading {
                // First on the line: the render's figures and the seconds change width every
                // frame, and a button that moves under the pointer cannot be clicked.
                ui.spinner();
                if ui.button("Cancel").clicked() {
                    self.commands.push(super::Command::CancelLoad);
                }
                ui.label(format!(
                    "opening {}: {}… {:.1} s",
                    l.path.display(),
                    l.stage(),
                    l.started.elapsed().as_secs_f64()
                ));
                ui.separator();
            }
            ui.label(text);
            if self.state.paused {
                ui.separator();
                ui.label("paused (space)");
            }
            if let Some(job) = &self.job {
                ui.separator();
                ui.add(
                    egui::ProgressBar::new(job.progress())
                        .desired_width(160.0)
                        .show_percentage(),
                );
            }
            if let Some(m) = &self.state.message {
                ui.separator();
                ui.colored_label(ui.visuals().warn_fg_color, m);
            }
        });
        if let Some(text) = self.probe_text() {
            ui.monospace(text);
        }
    }

    /// The pixel probe: colour, Stokes vector, DoP/AoP and sample count of one pixel.
    pub fn probe_text(&self) -> Option<String> {
        let (x, y) = self.state.probe?;
        let snap = self.latest()?;
        let p = snap.stokes.get((y * snap.width + x) as usize)?;
        let rgb = output::colour(
            std::slice::from_ref(p),
            self.state.desc.camera.polarizer_deg,
        )[0];
        let s = stokes_luminance(p);
        let (dop, aop) = dop_aop(p);
        let paths = match snap.path_stats.get((y * snap.width + x) as usize) {
            Some(&[seg, inner, e]) if inner > 0.0 => format!(
                " · {seg:.1} segments/sample, {inner:.1} in the stone, {:.0} % e",
                100.0 * e / inner
            ),
            Some(&[seg, ..]) => format!(" · {seg:.1} segments/sample"),
            None => String::new(),
        };
        Some(format!(
            "{} ({x}, {y}): linear RGB ({:.4}, {:.4}, {:.4}) · Stokes Y ({:.4}, {:+.4}, {:+.4}, {:+.4}) · DoP {:.3} · AoP {:+.1}° · {} spp{paths}",
            if self.state.probe_pinned {
                "pinned"
            } else {
                "probe"
            },
            rgb[0],
            rgb[1],
            rgb[2],
            s[0],
            s[1],
            s[2],
            s[3],
            dop,
            aop.to_degrees(),
            snap.spp
        ))
    }
}
