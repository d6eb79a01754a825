//! Saving and opening files: the Export and Open windows, and offline exports in the
//! background.

use std::path::PathBuf;

use eframe::egui;

use crate::render::offline::{Export, ExportJob, Outcome};
use crate::render::output;
use crate::scene::instruments::Motion;

use super::controls::combo;
use super::loading::Loading;
use super::{Command, CutEdit, GemscopeApp};

impl GemscopeApp {
    /// Saves the image on screen (PNG with the display exposure, or linear EXR).
    pub fn export(&mut self) -> Result<PathBuf, String> {
        let snap = self.latest().ok_or("nothing rendered yet")?;
        let path = PathBuf::from(self.state.export_path.trim());
        output::save_image(
            &path,
            snap.width,
            snap.height,
            &snap.colour(self.state.desc.camera.polarizer_deg),
            Some(&snap.stokes),
            self.state.desc.render.exposure_ev,
            if self.state.export_16bit {
                output::PngDepth::Sixteen
            } else {
                output::PngDepth::Eight
            },
            &crate::render::output::png_metadata(&snap.scene.desc, snap.spp),
        )
        .map_err(|e| e.to_string())?;
        Ok(path)
    }

    /// Starts loading a scene (`.toml`), a GemCad design (`.asc`) or a mesh (`.obj`) in the
    /// background (see [`super::loading`]); a load already under way is cancelled.
    pub fn open(&mut self, path: &std::path::Path) {
        if let Some(old) = &self.loading {
            old.cancel();
        }
        self.loading = Some(Loading::start(path, self.repaint.clone()));
    }

    /// Takes a finished load: the new scene replaces the current one, or, on failure, the
    /// current one stays and the error is shown.
    pub(super) fn poll_loading(&mut self, ctx: &egui::Context) {
        let Some(loading) = &self.loading else {
            return;
        };
        let Some(result) = loading.take() else {
            // The status line counts the seconds.
            ctx.request_repaint_after(std::time::Duration::from_millis(100));
            return;
        };
        let path = loading.path.clone();
        self.loading = None;
        match result {
            Ok((desc, scene)) => {
                if let Some(a) = desc.camera.polarizer_deg {
                    self.state.polarizer_angle = a;
                }
                self.state.original = desc.clone();
                self.state.desc = desc;
                self.state.source = Some(path.clone());
                self.state.cut_edit = CutEdit::default();
                self.adopt(scene);
                self.state.message = Some(format!("opened {}", path.display()));
            }
            Err(e) if e == super::loading::CANCELLED => {
                self.state.message = Some(format!("{} not opened (cancelled)", path.display()));
            }
            Err(e) => self.state.message = Some(format!("cannot open {}: {e:#}", path.display())),
        }
    }

    /// Waits for the file being opened and takes it (tests; the real viewer polls each frame).
    pub fn finish_loading(&mut self, ctx: &egui::Context) {
        if let Some(l) = &mut self.loading {
            l.wait();
        }
        self.poll_loading(ctx);
    }

    pub(super) fn open_window(&mut self, ctx: &egui::Context) {
        let mut open = true;
        let mut go = false;
        egui::Window::new("Open")
            .open(&mut open)
            .collapsible(false)
            .anchor(egui::Align2::CENTER_CENTER, egui::Vec2::ZERO)
            .show(ctx, |ui| {
                ui.label("A scene (.toml), a GemCad design (.asc), a mesh (.obj) or an image gemscope saved (.png, .exr: its scene); files can also be dropped on the window.");
                ui.horizontal(|ui| {
                    let label = ui.label("File");
                    ui.add(egui::TextEdit::singleline(&mut self.state.open_path).desired_width(260.0))
                        .labelled_by(label.id);
                });
                go = ui.button("Open").clicked();
            });
        if go {
            let path = PathBuf::from(self.state.open_path.trim());
            self.commands.push(Command::Open(path));
            self.state.open_dialog_shown = false;
        } else if !open {
            self.state.open_dialog_shown = false;
        }
    }

    /// Starts an offline export of the scene as edited (at most one at a time).
    pub fn start_job(&mut self, sequence: bool) {
        if self.job.is_some() {
            return;
        }
        let o = &self.state.offline;
        let png_depth = if self.state.export_16bit {
            output::PngDepth::Sixteen
        } else {
            output::PngDepth::Eight
        };
        let job = if sequence {
            ExportJob::Sequence {
                desc: self.state.desc.clone(),
                motion: o.motion,
                frames: o.frames,
                spp: o.spp,
                dir: PathBuf::from(o.dir.trim()),
                png_depth,
                shard: None,
            }
        } else {
            ExportJob::Still {
                desc: self.state.desc.clone(),
                width: o.width,
                height: o.height,
                spp: o.spp,
                path: PathBuf::from(self.state.export_path.trim()),
                png_depth,
            }
        };
        let threads = std::thread::available_parallelism().map_or(2, |n| n.get());
        match Export::start(job, threads) {
            Ok(j) => {
                self.job = Some(j);
                self.state.message = Some("exporting… (the view pauses meanwhile)".into());
            }
            Err(e) => self.state.message = Some(format!("export refused: {e}")),
        }
    }

    /// Reports a finished export; keeps the window repainting while one runs.
    pub(super) fn poll_job(&mut self, ctx: &egui::Context) {
        let Some(job) = &self.job else { return };
        if !job.is_finished() {
            ctx.request_repaint_after(std::time::Duration::from_millis(100));
            return;
        }
        if let Some(job) = self.job.take() {
            self.state.message = Some(match job.wait() {
                Outcome::Saved(paths) => match paths.as_slice() {
                    [one] => format!("saved {}", one.display()),
                    many => format!(
                        "saved {} frames in {}",
                        many.len(),
                        self.state.offline.dir.trim()
                    ),
                },
                Outcome::Cancelled(kept) if kept.is_empty() => {
                    "export cancelled; nothing was written".into()
                }
                Outcome::Cancelled(kept) => {
                    format!(
                        "export cancelled; the {} finished frames are kept",
                        kept.len()
                    )
                }
                Outcome::Failed(e, _) => format!("export failed: {e}"),
            });
        }
    }

    pub(super) fn export_window(&mut self, ctx: &egui::Context) {
        let mut open = true;
        let mut save = false;
        let mut start: Option<bool> = None;
        let mut cancel = false;
        egui::Window::new("Export")
            .open(&mut open)
            .collapsible(false)
            .anchor(egui::Align2::CENTER_CENTER, egui::Vec2::ZERO)
            .show(ctx, |ui| {
                ui.label(
                    ".png: sRGB with the scene in a text chunk; .exr: linear float with S0–S3",
                );
                ui.checkbox(&mut self.state.export_16bit, "16 bits per channel (PNG)");
                ui.horizontal(|ui| {
                    let label = ui.label("File");
                    ui.add(
                        egui::TextEdit::singleline(&mut self.state.export_path)
                            .desired_width(260.0),
                    )
                    .labelled_by(label.id);
                });
                save = ui
                    .button("Save")
                    .on_hover_text("The image on screen")
                    .clicked();
                ui.separator();
                let o = &mut self.state.offline;
                ui.label("Render offline at a chosen size (to the file above)");
                ui.horizontal(|ui| {
                    for (label, v, max) in [
                        ("Width (px)", &mut o.width, 16384),
                        ("Height (px)", &mut o.height, 16384),
                    ] {
                        let l = ui.label(label);
                        ui.add(egui::DragValue::new(v).range(1..=max))
                            .labelled_by(l.id);
                    }
                });
                ui.horizontal(|ui| {
                    let l = ui.label("Samples per pixel");
                    ui.add(egui::DragValue::new(&mut o.spp).range(1..=1_000_000))
                        .labelled_by(l.id);
                });
                let running = self.job.is_some();
                if ui
                    .add_enabled(!running, egui::Button::new("Render and save"))
                    .clicked()
                {
                    start = Some(false);
                }
                ui.separator();
                ui.label("Sequence: numbered PNGs (frame_0000.png…) at the size above");
                combo(
                    ui,
                    "Motion",
                    &mut o.motion,
                    &[
                        (Motion::Turntable, "turntable (one turn)"),
                        (Motion::Rock, "rock (±30°)"),
                    ],
                );
                ui.horizontal(|ui| {
                    let l = ui.label("Frames");
                    ui.add(egui::DragValue::new(&mut o.frames).range(1..=10_000))
                        .labelled_by(l.id);
                    let l = ui.label("Folder");
                    ui.add(egui::TextEdit::singleline(&mut o.dir).desired_width(160.0))
                        .labelled_by(l.id);
                });
                if ui
                    .add_enabled(!running, egui::Button::new("Render sequence"))
                    .clicked()
                {
                    start = Some(true);
                }
                if let Some(job) = &self.job {
                    ui.add(egui::ProgressBar::new(job.progress()).show_percentage());
                    if ui.button("Cancel export").clicked() {
                        cancel = true;
                    }
                }
            });
        if cancel {
            self.commands.push(Command::CancelJob);
        }
        if let Some(sequence) = start {
            self.commands.push(Command::StartJob { sequence });
        }
        if save {
            self.commands.push(Command::SaveImage);
            self.state.export_dialog_shown = false;
        } else if !open {
            self.state.export_dialog_shown = false;
        }
    }
}
