//! Saving and opening files: images, scenes, offline exports in the background, the dialogs'
//! answers and the opened file's reloads.

use std::path::PathBuf;

use eframe::egui;

use super::dialogs::{self, Answer, Purpose};
use super::history::History;
use super::loading::Loading;
use super::watch::Watch;
use super::{Command, CutEdit, GemscopeApp};
use crate::render::offline::{Export, ExportJob, Outcome};
use crate::render::output;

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
            output::Display::of(&self.state.desc.render),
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
        self.loading = Some(Loading::start(
            path,
            self.repaint.clone(),
            self.state.shown_box(),
        ));
        self.reloading = false;
    }

    /// Writes the scene as edited to `path` as TOML; the viewer then calls it its file.
    pub fn save_scene(&mut self, path: &std::path::Path) -> Result<(), String> {
        match path.extension() {
            Some(e) if e.eq_ignore_ascii_case("toml") => {}
            _ => {
                return Err(format!(
                    "{}: a scene is saved as a .toml file",
                    path.display()
                ));
            }
        }
        let text = toml::to_string(&self.state.desc).map_err(|e| e.to_string())?;
        let text = format!(
            "# A gemscope scene (`gemscope {}` opens it).\n{text}",
            path.display()
        );
        crate::io::write_atomic(path, text.as_bytes()).map_err(|e| e.to_string())?;
        self.state.source = Some(path.to_path_buf());
        self.watch = Watch::scene(path);
        Ok(())
    }

    /// Asks for a file for `purpose`: the desktop's dialog, or gemscope's own window where
    /// there is none (or one is already on screen).
    pub(super) fn ask(&mut self, purpose: Purpose) {
        if !self.state.native_dialogs || self.dialog.is_some() {
            self.show_own_window(purpose);
            return;
        }
        let start = match purpose {
            // Beside the opened file, else in the folder gemscope was started in.
            Purpose::Open => self
                .state
                .source
                .clone()
                .or_else(|| std::env::current_dir().ok()),
            Purpose::SaveScene => Some(self.scene_file_suggestion()),
            Purpose::ExportPath => Some(PathBuf::from(self.state.export_path.trim())),
        };
        let start = start.map(|p| std::path::absolute(&p).unwrap_or(p));
        self.dialog = Some(dialogs::ask(purpose, start, self.repaint.clone()));
    }

    fn show_own_window(&mut self, purpose: Purpose) {
        match purpose {
            Purpose::Open => self.state.open_dialog_shown = true,
            Purpose::SaveScene => {
                if self.state.save_scene_path.is_empty() {
                    self.state.save_scene_path = self.scene_file_suggestion().display().to_string();
                }
                self.state.save_scene_dialog_shown = true;
            }
            // The Export window's own field is the fallback.
            Purpose::ExportPath => self.state.export_dialog_shown = true,
        }
    }

    /// The opened scene file, or `scene.toml` beside what was opened.
    fn scene_file_suggestion(&self) -> PathBuf {
        match &self.state.source {
            Some(p) if p.extension().is_some_and(|e| e == "toml") => p.clone(),
            Some(p) => p.with_extension("toml"),
            None => PathBuf::from("scene.toml"),
        }
    }

    /// Takes a dialog's answer.
    pub(super) fn poll_dialog(&mut self) {
        let Some(answer) = self.dialog.as_ref().and_then(dialogs::poll) else {
            return;
        };
        let Some(asked) = self.dialog.take() else {
            return;
        };
        match (answer, asked.purpose) {
            (Answer::Chosen(p), Purpose::Open) => self.commands.push(Command::Open(p)),
            (Answer::Chosen(p), Purpose::SaveScene) => {
                self.commands.push(Command::SaveScene(p));
            }
            (Answer::Chosen(p), Purpose::ExportPath) => {
                self.state.export_path = p.display().to_string();
            }
            (Answer::Cancelled, _) => {}
            (Answer::Unavailable, purpose) => {
                self.state.native_dialogs = false;
                self.state.message = Some(
                    "no file dialog answered (no XDG desktop portal or zenity): using gemscope's own"
                        .into(),
                );
                self.show_own_window(purpose);
            }
        }
    }

    /// Reloads the opened file when it has changed on disk (see [`super::watch`]).
    pub(super) fn poll_watch(&mut self) {
        if self.loading.is_some() {
            return;
        }
        let Some(w) = &mut self.watch else { return };
        if w.changed() {
            let path = w.path.clone();
            self.open(&path);
            self.reloading = true;
        }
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
        let reload = std::mem::take(&mut self.reloading);
        match result {
            Ok((desc, scene)) => {
                if let Some(a) = desc.camera.polarizer_deg {
                    self.state.polarizer_angle = a;
                }
                self.state.original = desc.clone();
                [self.state.offline.width, self.state.offline.height] =
                    [desc.render.width, desc.render.height];
                self.state.desc = desc;
                self.state.source = Some(path.clone());
                self.state.cut_edit = CutEdit::default();
                self.adopt(scene);
                if reload {
                    // One undo step back to the scene before the file changed.
                    self.history.touched(f64::NEG_INFINITY);
                    self.state.message =
                        Some(format!("reloaded {} (changed on disk)", path.display()));
                } else {
                    self.history = History::new(&self.state.desc);
                    self.watch = Watch::scene(&path);
                    self.state.message = Some(format!("opened {}", path.display()));
                }
            }
            Err(e) if e == super::loading::CANCELLED => {
                self.state.message = Some(format!("{} not opened (cancelled)", path.display()));
            }
            Err(e) if reload => {
                self.state.message = Some(format!(
                    "{} changed but does not load (the scene stays as it was): {e:#}",
                    path.display()
                ));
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
}
