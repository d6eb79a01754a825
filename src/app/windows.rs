//! gemscope's own windows for files: Open and Save scene (used where no desktop dialog
//! answers, see [`super::dialogs`]) and Export (the image on screen, offline renders and
//! sequences). A path field has the keyboard as its window opens, Enter confirms and Esc
//! closes; single-key shortcuts never fire while a field has the keyboard
//! ([`GemscopeApp::shortcuts`]).

use std::path::PathBuf;

use eframe::egui;

use crate::scene::instruments::Motion;

use super::controls::combo;
use super::dialogs::Purpose;
use super::{Command, GemscopeApp};

/// What a window's path field did this frame.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Field {
    Editing,
    /// Enter was pressed in it.
    Confirmed,
}

/// A labelled one-line path field that takes the keyboard when nothing else has it.
fn path_field(ui: &mut egui::Ui, label: &str, path: &mut String, width: f32) -> Field {
    ui.horizontal(|ui| {
        let l = ui.label(label);
        let r = ui
            .add(egui::TextEdit::singleline(path).desired_width(width))
            .labelled_by(l.id);
        if r.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter)) {
            return Field::Confirmed;
        }
        if ui.memory(|m| m.focused().is_none()) {
            r.request_focus();
        }
        Field::Editing
    })
    .inner
}

/// Esc was pressed this frame (it closes the window on top).
fn escape(ctx: &egui::Context) -> bool {
    ctx.input(|i| i.key_pressed(egui::Key::Escape))
}

fn window<'open>(title: &str) -> egui::Window<'open> {
    egui::Window::new(title)
        .collapsible(false)
        .anchor(egui::Align2::CENTER_CENTER, egui::Vec2::ZERO)
}

/// A window asking for one path: whether it stays on screen, and the path once confirmed
/// (Enter in the field or the button; an empty field confirms nothing).
fn path_window(
    ctx: &egui::Context,
    title: &str,
    text: &str,
    path: &mut String,
    button: &str,
) -> (bool, Option<PathBuf>) {
    let mut open = true;
    let mut go = false;
    window(title).open(&mut open).show(ctx, |ui| {
        ui.label(text);
        go = path_field(ui, "File", path, 260.0) == Field::Confirmed;
        go |= ui.button(button).clicked();
    });
    if go && !path.trim().is_empty() {
        return (false, Some(PathBuf::from(path.trim())));
    }
    (open && !escape(ctx), None)
}

impl GemscopeApp {
    pub(super) fn open_window(&mut self, ctx: &egui::Context) {
        let (shown, chosen) = path_window(
            ctx,
            "Open",
            "A scene (.toml), a GemCad design (.asc), a mesh (.obj) or an image gemscope saved (.png, .exr: its scene); files can also be dropped on the window.",
            &mut self.state.open_path,
            "Open",
        );
        self.state.open_dialog_shown = shown;
        if let Some(path) = chosen {
            self.commands.push(Command::Open(path));
        }
    }

    pub(super) fn save_scene_window(&mut self, ctx: &egui::Context) {
        let (shown, chosen) = path_window(
            ctx,
            "Save scene",
            "The scene as edited, as TOML (meshes from a file by path and hash).",
            &mut self.state.save_scene_path,
            "Save",
        );
        self.state.save_scene_dialog_shown = shown;
        if let Some(path) = chosen {
            self.commands.push(Command::SaveScene(path));
        }
    }

    pub(super) fn export_window(&mut self, ctx: &egui::Context) {
        let mut open = true;
        let mut save = false;
        let mut start: Option<bool> = None;
        let mut cancel = false;
        let mut choose = false;
        let native = self.state.native_dialogs;
        window("Export").open(&mut open).show(ctx, |ui| {
            ui.label(".png: sRGB with the scene in a text chunk; .exr: linear float with S0–S3");
            ui.checkbox(&mut self.state.export_16bit, "16 bits per channel (PNG)");
            ui.horizontal(|ui| {
                save =
                    path_field(ui, "File", &mut self.state.export_path, 220.0) == Field::Confirmed;
                choose = native && ui.button("Choose…").clicked();
            });
            save |= ui
                .button("Save")
                .on_hover_text("The image on screen")
                .clicked();
            ui.separator();
            start = self.offline_controls(ui, &mut cancel);
        });
        if choose {
            self.commands.push(Command::AskDialog(Purpose::ExportPath));
        }
        if cancel {
            self.commands.push(Command::CancelJob);
        }
        if let Some(sequence) = start {
            self.commands.push(Command::StartJob { sequence });
        }
        if save {
            self.commands.push(Command::SaveImage);
            self.state.export_dialog_shown = false;
        } else if !open || (escape(ctx) && self.dialog.is_none()) {
            self.state.export_dialog_shown = false;
        }
    }

    /// The Export window's offline render and sequence settings; which job to start, if one.
    fn offline_controls(&mut self, ui: &mut egui::Ui, cancel: &mut bool) -> Option<bool> {
        let mut start = None;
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
                *cancel = true;
            }
        }
        start
    }
}
