//! The viewer's saved state: `viewer.toml` in the configuration directory
//! (`$GEMSCOPE_CONFIG_DIR`, else the platform's, as for the material library), the one file
//! the viewer keeps between sessions. It stays small: the edited scene as TOML with meshes by
//! reference (path and hash, [`crate::geometry::cuts::MeshCut`]), the display settings and the
//! window's size. It is written through [`crate::io::write_atomic`] when it has changed, at
//! most every [`SAVE_EVERY`] and on exit, so a kill mid-write leaves the previous whole file.
//! eframe's own storage is not used: it writes its file in place, and it named its folder after
//! the window's title.

use std::path::{Path, PathBuf};
use std::time::Duration;

use crate::render::views::ViewMode;
use crate::scene::{Scene, SceneDesc};

use super::{CutEdit, GemscopeApp};

/// The state file's name in the configuration directory.
pub const FILE: &str = "viewer.toml";

/// How often a changed state is written while the viewer runs.
pub const SAVE_EVERY: Duration = Duration::from_secs(2);

/// Where the state lives, if there is a configuration directory.
pub fn state_path() -> Option<PathBuf> {
    crate::scene::library::config_dir().map(|d| d.join(FILE))
}

/// The saved state at `path`: `Ok(None)` when there is none, an error naming the file and line
/// when it does not parse (the viewer then starts afresh and says so).
pub fn read(path: &Path) -> Result<Option<Persisted>, String> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(format!("{}: {e}", path.display())),
    };
    toml::from_str(&text)
        .map(Some)
        .map_err(|e| crate::scene::library::toml_error(path, &text, &e))
}

fn write_state(path: &Path, text: &str) -> Result<(), String> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    crate::io::write_atomic(path, text.as_bytes()).map_err(|e| e.to_string())
}

/// The state as the text [`read`] takes.
pub fn to_text(p: &Persisted) -> String {
    toml::to_string(p).unwrap_or_default()
}

/// What survives a restart of the viewer: the scene as edited, where it came from, the
/// display settings and the window's size.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Persisted {
    /// The edited scene as TOML (validated again when restored).
    pub scene_toml: String,
    pub source: Option<PathBuf>,
    pub view: ViewMode,
    pub polarizer_angle: f64,
    #[serde(default)]
    pub loupe: bool,
    #[serde(default = "default_loupe_zoom")]
    pub loupe_zoom: f64,
    /// The window's inner size in points.
    #[serde(default)]
    pub window_size: Option<[f32; 2]>,
    /// One of [`super::screen::RENDER_SCALES`].
    #[serde(default = "default_render_scale")]
    pub render_scale: f32,
}

fn default_loupe_zoom() -> f64 {
    4.0
}

fn default_render_scale() -> f32 {
    1.0
}

impl GemscopeApp {
    pub fn persisted(&self) -> Persisted {
        Persisted {
            scene_toml: toml::to_string(&self.state.desc).unwrap_or_default(),
            // Absolute, so that a viewer started elsewhere names the same file.
            source: self
                .state
                .source
                .as_deref()
                .map(|p| std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf())),
            view: self.state.view,
            polarizer_angle: self.state.polarizer_angle,
            loupe: self.state.loupe,
            loupe_zoom: self.state.loupe_zoom,
            window_size: self.window_size,
            render_scale: self.state.render_scale,
        }
    }

    /// Writes the state to the viewer's state file if it changed since the last write (a
    /// viewer without one, as in tests, writes nothing). Errors go to the status line.
    pub fn save_state(&mut self) {
        let Some(path) = self.state_file.clone() else {
            return;
        };
        // A write still under way (a slow disk's fsync): try again at the next tick.
        if self.state_writer.as_ref().is_some_and(|h| !h.is_finished()) {
            return;
        }
        if let Some(h) = self.state_writer.take()
            && let Ok(Err(e)) = h.join()
        {
            self.state.message = Some(format!("state not saved: {e}"));
            self.saved_state = None;
        }
        let text = to_text(&self.persisted());
        if self.saved_state.as_deref() == Some(text.as_str()) {
            return;
        }
        self.saved_state = Some(text.clone());
        // Off the UI thread: an fsync under load can take hundreds of milliseconds.
        self.state_writer = std::thread::Builder::new()
            .name("gemscope-state".into())
            .spawn(move || write_state(&path, &text))
            .ok();
    }

    /// Waits for a state write under way (on exit, and in tests).
    pub fn flush_state(&mut self) {
        if let Some(h) = self.state_writer.take()
            && let Ok(Err(e)) = h.join()
        {
            self.state.message = Some(format!("state not saved: {e}"));
        }
    }

    /// Restores display settings; the scene itself is restored by [`restore_scene`].
    pub fn restore_display(&mut self, p: &Persisted) {
        self.state.view = p.view;
        self.state.polarizer_angle = p.polarizer_angle;
        self.state.loupe = p.loupe;
        if (2.0..=16.0).contains(&p.loupe_zoom) {
            self.state.loupe_zoom = p.loupe_zoom;
        }
        if super::screen::RENDER_SCALES
            .iter()
            .any(|(s, _)| *s == p.render_scale)
        {
            self.state.render_scale = p.render_scale;
        }
    }

    /// Back to the built-in default scene and display settings.
    pub fn reset_to_defaults(&mut self) {
        let desc = crate::scene::default_desc();
        self.state.original = desc.clone();
        self.state.desc = desc;
        self.state.source = None;
        self.state.cut_edit = CutEdit::default();
        self.state.view = ViewMode::Colour;
        self.state.polarizer_angle = 0.0;
        self.state.loupe = false;
        self.state.loupe_zoom = default_loupe_zoom();
        self.state.render_scale = default_render_scale();
        self.watch = None;
        // Back to the defaults is one undo step.
        self.history.touched(f64::NEG_INFINITY);
        self.restart();
    }
}

/// The scene saved by the last session, if it still parses and builds.
pub fn restore_scene(p: &Persisted) -> Option<SceneDesc> {
    let desc = crate::scene::parse(&p.scene_toml, "saved viewer state", &[]).ok()?;
    Scene::build(&desc).ok().map(|_| desc)
}
