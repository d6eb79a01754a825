//! What the panels edit.

use std::path::PathBuf;

use crate::render::views::ViewMode;
use crate::scene::SceneDesc;
use crate::scene::instruments::Motion;
use crate::scene::library::Library;

use super::CutEdit;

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
}

impl ViewerState {
    /// The state of a viewer that has just opened `desc` (loaded from `source`, if from a file).
    pub(super) fn new(mut desc: SceneDesc, source: Option<PathBuf>) -> Self {
        crate::scene::instruments::explicit_analyzer(&mut desc);
        let polarizer_angle = desc.camera.polarizer_deg.unwrap_or(0.0);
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
            offline: OfflineSettings::default(),
            library: None,
            library_error: None,
            material_name: String::new(),
            scene_files: crate::scene::shipped::picker_paths(),
        }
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
