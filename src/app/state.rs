//! What the panels edit.

use std::path::PathBuf;

use crate::render::views::ViewMode;
use crate::scene::SceneDesc;
use crate::scene::instruments::Motion;
use crate::scene::library::Library;

use super::CutEdit;
use super::screen::{ScreenFit, screen_desc};

/// Everything the panels edit or show, apart from the renderer.
pub struct ViewerState {
    /// The scene as currently edited; what a restart renders and an export records.
    pub desc: SceneDesc,
    /// The scene as loaded, for "reset view".
    pub original: SceneDesc,
    pub source: Option<PathBuf>,
    /// The Export window is on screen.
    pub export_dialog_shown: bool,
    pub export_path: String,
    /// Export PNGs at 16 bits per channel.
    pub export_16bit: bool,
    /// The Open window is on screen.
    pub open_dialog_shown: bool,
    pub open_path: String,
    /// The polarizer's angle, kept while the filter is off.
    pub polarizer_angle: f64,
    /// Display-only view of the Stokes film.
    pub view: ViewMode,
    /// Show the denoised view while the image is young (display only; exports stay raw).
    pub denoised_view: bool,
    /// The pixel under the cursor, or the one pinned by a click.
    pub probe: Option<(u32, u32)>,
    pub probe_pinned: bool,
    /// Rendering paused by the user (space).
    pub paused: bool,
    pub message: Option<String>,
    /// The "Cut" section's edit of the first stone's cut (kept while it does not build).
    pub cut_edit: CutEdit,
    /// The loupe follows the cursor over the image, magnified `loupe_zoom` times.
    pub loupe: bool,
    pub loupe_zoom: f64,
    /// "Export at resolution…" and sequence settings.
    pub offline: OfflineSettings,
    /// The user's saved materials (None: no configuration directory, or not loaded).
    pub library: Option<Library>,
    /// Why the library could not be read (then nothing is saved over it).
    pub library_error: Option<String>,
    /// The name the "Save material" button saves under.
    pub material_name: String,
    /// The shipped scenes, for the scene picker.
    pub scene_files: Vec<PathBuf>,
    /// Render at the size the image is shown ([`super::screen`]); off, the scene's own size
    /// (the inline renderer of the UI tests).
    pub fit_window: bool,
    pub screen: ScreenFit,
    /// Fraction of the shown pixels rendered per side (one of [`super::screen::RENDER_SCALES`]).
    pub render_scale: f32,
    /// A held image is compared with the current one; where the divider is (0–1 of the width).
    pub comparing: bool,
    pub split: f32,
    /// The Save scene window is on screen (when no native dialog answers), and its path.
    pub save_scene_dialog_shown: bool,
    pub save_scene_path: String,
    /// Ask the desktop for file dialogs ([`super::dialogs`]); off after one failed to answer,
    /// and in tests.
    pub native_dialogs: bool,
    /// The path length the absorption colour pickers show and set (mm).
    pub colour_path_mm: f64,
}

impl ViewerState {
    /// The state of a viewer that has just opened `desc` (loaded from `source`, if from a file).
    pub(super) fn new(mut desc: SceneDesc, source: Option<PathBuf>) -> Self {
        crate::scene::instruments::explicit_analyzer(&mut desc);
        let polarizer_angle = desc.camera.polarizer_deg.unwrap_or(0.0);
        // The scene's own size is what "Render and save" exports at.
        let offline = OfflineSettings {
            width: desc.render.width,
            height: desc.render.height,
            ..OfflineSettings::default()
        };
        Self {
            original: desc.clone(),
            desc,
            source,
            export_dialog_shown: false,
            export_path: "gemscope.png".into(),
            export_16bit: false,
            open_dialog_shown: false,
            open_path: String::new(),
            polarizer_angle,
            view: ViewMode::Colour,
            denoised_view: true,
            probe: None,
            probe_pinned: false,
            paused: false,
            message: None,
            cut_edit: CutEdit::default(),
            loupe: false,
            loupe_zoom: 4.0,
            offline,
            library: None,
            library_error: None,
            material_name: String::new(),
            scene_files: crate::scene::shipped::picker_paths(),
            fit_window: false,
            screen: ScreenFit::default(),
            render_scale: 1.0,
            comparing: false,
            split: 0.5,
            save_scene_dialog_shown: false,
            save_scene_path: String::new(),
            native_dialogs: false,
            colour_path_mm: 5.0,
        }
    }

    /// The scene as the viewer renders it: as edited, at the size the image is shown.
    pub fn shown_desc(&self) -> SceneDesc {
        screen_desc(&self.desc, self.shown_box())
    }

    /// The space for the image in rendered pixels (None: render at the scene's own size).
    pub fn shown_box(&self) -> Option<[f32; 2]> {
        let s = self.render_scale;
        self.screen
            .box_px
            .filter(|_| self.fit_window)
            .map(|b| [b[0] * s, b[1] * s])
    }
}

/// What the Export window's offline renders are asked for.
#[derive(Clone, Debug, PartialEq)]
pub struct OfflineSettings {
    pub width: u32,
    pub height: u32,
    pub spp: u32,
    pub motion: Motion,
    pub frames: u32,
    pub dir: String,
}

impl Default for OfflineSettings {
    fn default() -> Self {
        Self {
            width: 1600,
            height: 1600,
            spp: 256,
            motion: Motion::Turntable,
            frames: 36,
            dir: "gemscope-frames".into(),
        }
    }
}
