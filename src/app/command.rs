//! What the panels, windows and keys ask of the viewer, and how the viewer carries it out.
//!
//! The parts of a frame push [`Command`]s instead of setting flags or acting themselves; the
//! app applies them in [`GemscopeApp::apply`] between those parts (see [`GemscopeApp::frame`]).

use std::path::PathBuf;

use eframe::egui;

use super::GemscopeApp;
use super::dialogs::Purpose;
use super::viewport::reset_view;

/// One thing the user asked for that is more than an edit of a field of the scene.
#[derive(Clone, Debug, PartialEq)]
pub enum Command {
    /// Show the Export window (Ctrl+S, "Export…").
    ShowExportDialog,
    /// Ask for a file (Ctrl+O "Open…", Ctrl+Shift+S "Save scene…", the Export window's
    /// "Choose…"): the desktop's dialog, or gemscope's own window where none answers.
    AskDialog(Purpose),
    /// Write the scene as edited to a TOML file (the Save scene dialog's answer).
    SaveScene(PathBuf),
    /// Back one scene edit, or forward one undone (Ctrl+Z, Ctrl+Shift+Z).
    Undo,
    Redo,
    /// Hold the image on screen to compare the next ones with, or let it go.
    ToggleComparison,
    /// Load a scene, a GemCad design or a mesh (a dropped file, the scene picker, the Open
    /// window).
    Open(PathBuf),
    /// Stop opening the file being loaded (the status line's "Cancel").
    CancelLoad,
    /// Back to the built-in scene and display settings ("Defaults").
    ResetToDefaults,
    /// The camera and the stones' orientation back as loaded (R, "Reset view", double-click).
    ResetView,
    /// The polarizer in front of the lens, or out of the way (P).
    TogglePolarizer,
    /// Pause or resume rendering (space).
    TogglePause,
    /// Save the image on screen under the export path (the Export window's "Save").
    SaveImage,
    /// Start an offline export of the scene as edited: a still or a sequence ("Render and
    /// save", "Render sequence").
    StartJob {
        sequence: bool,
    },
    /// Cancel the offline export in progress ("Cancel export").
    CancelJob,
    /// Save the first stone's material in the user's library ("Save material").
    SaveMaterial {
        name: String,
    },
}

impl GemscopeApp {
    /// Queues a command; it is carried out early in the next frame, as a shortcut is.
    pub fn push(&mut self, command: Command) {
        self.commands.push(command);
    }

    /// The keyboard shortcuts and a dropped file, as commands.
    pub(super) fn shortcuts(&mut self, ctx: &egui::Context) {
        let shift = egui::Modifiers::COMMAND | egui::Modifiers::SHIFT;
        let keys = [
            (shift, egui::Key::S, Command::AskDialog(Purpose::SaveScene)),
            (
                egui::Modifiers::COMMAND,
                egui::Key::S,
                Command::ShowExportDialog,
            ),
            (
                egui::Modifiers::COMMAND,
                egui::Key::O,
                Command::AskDialog(Purpose::Open),
            ),
        ];
        for (mods, key, command) in keys {
            if ctx.input_mut(|i| i.consume_key(mods, key)) {
                self.commands.push(command);
            }
        }
        let dropped: Vec<PathBuf> = ctx.input(|i| {
            i.raw
                .dropped_files
                .iter()
                .map(|f| f.path().to_path_buf())
                .collect()
        });
        if let Some(path) = dropped.into_iter().next() {
            self.commands.push(Command::Open(path));
        }
        // While a text field has the keyboard, its keys are its own (letters, and its own
        // undo on Ctrl+Z).
        if ctx.egui_wants_keyboard_input() {
            return;
        }
        let keys = [
            (shift, egui::Key::Z, Command::Redo),
            (egui::Modifiers::COMMAND, egui::Key::Y, Command::Redo),
            (egui::Modifiers::COMMAND, egui::Key::Z, Command::Undo),
            (egui::Modifiers::NONE, egui::Key::R, Command::ResetView),
            (
                egui::Modifiers::NONE,
                egui::Key::P,
                Command::TogglePolarizer,
            ),
            (
                egui::Modifiers::NONE,
                egui::Key::Space,
                Command::TogglePause,
            ),
        ];
        for (mods, key, command) in keys {
            if ctx.input_mut(|i| i.consume_key(mods, key)) {
                self.commands.push(command);
            }
        }
    }

    /// Applies the queued commands in order; `changed` is set when the scene as edited needs a
    /// restart at the end of the frame.
    pub(super) fn run_commands(&mut self, ctx: &egui::Context, changed: &mut bool) {
        for command in std::mem::take(&mut self.commands) {
            self.apply(ctx, command, changed);
        }
    }

    /// Carries out one command.
    fn apply(&mut self, ctx: &egui::Context, command: Command, changed: &mut bool) {
        match command {
            Command::ShowExportDialog => self.state.export_dialog_shown = true,
            Command::AskDialog(purpose) => self.ask(purpose),
            Command::SaveScene(path) => {
                self.state.message = Some(match self.save_scene(&path) {
                    Ok(()) => format!("saved the scene to {}", path.display()),
                    Err(e) => format!("scene not saved: {e}"),
                });
            }
            Command::Undo | Command::Redo => {
                let h = &mut self.history;
                let moved = if command == Command::Undo {
                    h.undo(&mut self.state.desc)
                } else {
                    h.redo(&mut self.state.desc)
                };
                if moved {
                    self.state.cut_edit = super::CutEdit::default();
                    self.restart();
                }
                // The restored scene is rendered; it is not a new edit.
                *changed = false;
            }
            Command::ToggleComparison => self.toggle_comparison(ctx),
            Command::Open(path) => {
                self.open(&path);
                // The opened scene is rendered afresh (or the previous one stays as it was).
                *changed = false;
            }
            Command::CancelLoad => {
                if let Some(l) = &self.loading {
                    l.cancel();
                }
            }
            Command::ResetToDefaults => {
                self.reset_to_defaults();
                *changed = false;
            }
            Command::ResetView => {
                reset_view(&mut self.state);
                *changed = true;
            }
            Command::TogglePolarizer => {
                let cam = &mut self.state.desc.camera;
                cam.polarizer_deg = match cam.polarizer_deg {
                    Some(_) => None,
                    None => Some(self.state.polarizer_angle),
                };
                // The auto model may switch to polarized transport.
                *changed = true;
            }
            Command::TogglePause => self.state.paused = !self.state.paused,
            Command::SaveImage => {
                self.state.message = Some(match self.export() {
                    Ok(p) => format!("saved {}", p.display()),
                    Err(e) => format!("export failed: {e}"),
                });
            }
            Command::StartJob { sequence } => self.start_job(sequence),
            Command::CancelJob => {
                if let Some(job) = &self.job {
                    job.cancel();
                }
            }
            Command::SaveMaterial { name } => {
                if let (Some(lib), Some(gem)) =
                    (&mut self.state.library, self.state.desc.gems.first())
                {
                    self.state.message = Some(match lib.save(&name, &gem.material) {
                        Ok(()) => format!("saved material to {}", lib.path.display()),
                        Err(e) => format!("material not saved: {e}"),
                    });
                }
            }
        }
    }
}
