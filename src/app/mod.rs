//! The viewer: an eframe window over a render session.
//!
//! The UI edits a [`SceneDesc`] (the same description the CLI renders), sends it down as a new
//! scene when a parameter changes, and shows the latest snapshot. It never touches the film or
//! the integrator. Display-only settings (exposure) re-tonemap the snapshot without a restart.

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicI32, Ordering};

use eframe::egui;

use crate::render::offline::Export;
use crate::render::views::ViewMode;
use crate::render::{RenderSession, SessionOptions, Snapshot};
use crate::scene::library::Library;
use crate::scene::{Scene, SceneDesc};

mod command;
mod controls;
mod cut_panel;
pub mod dialogs;
mod export;
pub mod history;
mod loading;
mod loupe;
pub mod persist;
pub mod screen;
mod smoke;
mod soak;
mod state;
mod status;
mod viewport;
pub mod watch;
mod windows;

pub use command::Command;
pub use cut_panel::CutEdit;
pub use loupe::LOUPE_SIZE;
pub use persist::{Persisted, restore_scene};
pub use smoke::{FrameTimes, percentile};
pub use state::{OfflineSettings, ViewerState};
pub use viewport::{orbit, reset_view, zoom};

use loupe::Loupe;
use smoke::{FrameProbe, Smoke};
use soak::Soak;
use viewport::TextureKey;

/// How the viewer gets its pixels.
pub enum Renderer {
    /// Background workers (the real viewer).
    Live(RenderSession),
    /// No threads: each restart renders a one-sample image on the calling thread. For UI tests
    /// that must be deterministic.
    Inline { latest: Option<Arc<Snapshot>> },
}

pub struct GemscopeApp {
    pub state: ViewerState,
    pub renderer: Renderer,
    /// Number of restarts sent to the renderer (tests watch it).
    pub restarts: u64,
    texture: Option<egui::TextureHandle>,
    /// What the texture's contents were made from (snapshot and display settings).
    texture_key: Option<TextureKey>,
    smoke: Option<Smoke>,
    frame_probe: Option<FrameProbe>,
    soak: Option<Soak>,
    scene: Arc<Scene>,
    /// How background renderers ask for a repaint (None: inline rendering).
    repaint: Option<Arc<dyn Fn() + Send + Sync>>,
    loupe: Option<Loupe>,
    /// The loupe was on screen last frame (the main render pauses for it).
    loupe_active: bool,
    /// An offline export in progress (the main render pauses for it).
    pub job: Option<Export>,
    /// A display conversion is running on its own thread; its result lands in `converted`.
    converting: bool,
    converted: Arc<std::sync::Mutex<Option<(TextureKey, egui::ColorImage)>>>,
    /// Recent frames: time spent in [`GemscopeApp::frame`] and between frame starts.
    pub frame_times: FrameTimes,
    /// Commands queued by the parts of the frame drawn so far (see [`GemscopeApp::frame`]).
    commands: Vec<Command>,
    /// Where [`GemscopeApp::save_state`] writes (None: nowhere, as in tests).
    pub state_file: Option<PathBuf>,
    /// The state text last written, and when the state was last looked at.
    saved_state: Option<String>,
    last_save: std::time::Instant,
    /// The thread writing the state, if one is.
    state_writer: Option<std::thread::JoinHandle<Result<(), String>>>,
    /// The window's inner size in points, as last seen.
    window_size: Option<[f32; 2]>,
    /// The window title last sent.
    title: String,
    /// A file being opened in the background, and whether it is the opened file reloading.
    pub loading: Option<loading::Loading>,
    reloading: bool,
    /// Scene edits to undo and redo.
    pub history: history::History,
    /// The opened file, reloaded when it changes.
    pub watch: Option<watch::Watch>,
    /// A desktop file dialog on screen.
    dialog: Option<dialogs::Asked>,
    /// The image held for a before/after comparison.
    before: Option<egui::TextureHandle>,
}

impl GemscopeApp {
    /// A viewer with background rendering; `repaint` is called when a new snapshot is ready.
    pub fn new_live(
        desc: SceneDesc,
        source: Option<PathBuf>,
        repaint: Box<dyn Fn() + Send + Sync>,
    ) -> Result<Self, String> {
        let scene = Arc::new(Scene::build(&desc)?);
        let repaint: Arc<dyn Fn() + Send + Sync> = Arc::from(repaint);
        let r = Arc::clone(&repaint);
        let session = RenderSession::new(
            Arc::clone(&scene),
            SessionOptions::default(),
            Box::new(move || r()),
        );
        let mut app = Self::with_renderer(desc, source, Renderer::Live(session), scene);
        app.repaint = Some(repaint);
        app.state.fit_window = true;
        app.state.native_dialogs = std::env::var_os("GEMSCOPE_NO_NATIVE_DIALOGS").is_none();
        if let Some(dir) = crate::scene::library::config_dir() {
            app.use_library(&dir);
        }
        Ok(app)
    }

    /// Reads the user's materials from `dir` (the live viewer uses the platform's
    /// configuration directory; tests pass their own).
    pub fn use_library(&mut self, dir: &std::path::Path) {
        match Library::load(dir) {
            Ok(l) => {
                self.state.library = Some(l);
                self.state.library_error = None;
            }
            Err(e) => {
                self.state.library = None;
                self.state.library_error = Some(e);
            }
        }
    }

    /// A viewer without threads (see [`Renderer::Inline`]).
    pub fn new_inline(desc: SceneDesc) -> Result<Self, String> {
        let scene = Arc::new(Scene::build(&desc)?);
        let mut app = Self::with_renderer(
            desc,
            None,
            Renderer::Inline { latest: None },
            Arc::clone(&scene),
        );
        app.render_inline();
        Ok(app)
    }

    fn with_renderer(
        desc: SceneDesc,
        source: Option<PathBuf>,
        renderer: Renderer,
        scene: Arc<Scene>,
    ) -> Self {
        let watch = source.as_deref().and_then(watch::Watch::scene);
        let history = history::History::new(&desc);
        Self {
            state: ViewerState::new(desc, source),
            renderer,
            restarts: 0,
            texture: None,
            texture_key: None,
            smoke: None,
            frame_probe: None,
            soak: None,
            scene,
            repaint: None,
            loupe: None,
            loupe_active: false,
            job: None,
            converting: false,
            converted: Arc::default(),
            frame_times: FrameTimes::default(),
            commands: Vec::new(),
            state_file: None,
            saved_state: None,
            last_save: std::time::Instant::now(),
            state_writer: None,
            window_size: None,
            title: String::new(),
            loading: None,
            reloading: false,
            history,
            watch,
            dialog: None,
            before: None,
        }
    }

    /// The scene the renderer is working on.
    pub fn scene(&self) -> &Arc<Scene> {
        &self.scene
    }

    pub fn latest(&self) -> Option<Arc<Snapshot>> {
        match &self.renderer {
            Renderer::Live(s) => s.latest(),
            Renderer::Inline { latest } => latest.clone(),
        }
    }

    fn render_inline(&mut self) {
        if let Renderer::Inline { latest } = &mut self.renderer {
            *latest = Some(inline_snapshot(&self.scene, self.restarts + 1));
        }
    }

    /// Rebuilds the scene from the edited description and restarts rendering. An invalid
    /// combination (which the sliders' ranges should prevent) keeps the previous image.
    pub fn restart(&mut self) {
        match Scene::build(&self.state.shown_desc()) {
            Ok(scene) => {
                self.adopt(scene);
                self.state.message = None;
            }
            Err(e) => self.state.message = Some(format!("not rendered: {e}")),
        }
    }

    /// Renders `scene` (built from the description as edited) from scratch.
    fn adopt(&mut self, scene: Scene) {
        self.scene = Arc::new(scene);
        self.restarts += 1;
        match &self.renderer {
            Renderer::Live(s) => {
                s.restart(Arc::clone(&self.scene));
            }
            Renderer::Inline { .. } => self.render_inline(),
        }
    }

    /// One frame of the whole window.
    ///
    /// Each part of the frame queues [`Command`]s, and they are applied before the next part
    /// draws, so that part already shows their effect: the shortcuts' before the panels, the
    /// side panel's before the status line and the image, the image's and the Export window's
    /// before the export is polled, the Open window's before the render restarts.
    pub fn frame(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        let mut changed = false;
        self.shortcuts(&ctx);
        self.poll_dialog();
        self.run_commands(&ctx, &mut changed);
        if let Renderer::Live(s) = &self.renderer {
            let minimized = ctx.input(|i| i.viewport().minimized.unwrap_or(false));
            s.set_paused(minimized || self.state.paused || self.loupe_active || self.job.is_some());
        }
        egui::Panel::left("controls")
            .resizable(false)
            .exact_size(330.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| {
                    changed |= controls::show(
                        ui,
                        &mut self.state,
                        &self.scene.model_reasons,
                        &mut self.commands,
                        [self.history.can_undo(), self.history.can_redo()],
                    )
                })
            });
        self.run_commands(&ctx, &mut changed);
        // A fixed height: the status line's text (the probe wraps as its numbers change) must
        // not move the image's box, which would restart the render at a new size.
        egui::Panel::bottom("status")
            .resizable(false)
            .exact_size(STATUS_HEIGHT)
            .show(ui, |ui| self.status_line(ui));
        // A new size of the image restarts it too; as an edit it is no undo step (the
        // scene is unchanged).
        egui::CentralPanel::default().show(ui, |ui| changed |= self.viewport(ui));
        self.file_windows(&ctx);
        self.run_commands(&ctx, &mut changed);
        let now = ctx.input(|i| i.time);
        if changed {
            self.history.touched(now);
        }
        if changed {
            self.restart();
        }
        self.history
            .settle(&self.state.desc, now, ctx.input(|i| i.pointer.any_down()));
        self.poll_loading(&ctx);
        self.poll_watch();
        self.smoke_step(&ctx);
        self.window_chrome(&ctx);
    }

    /// The Export, Open and Save scene windows that are on screen, and the export under way.
    fn file_windows(&mut self, ctx: &egui::Context) {
        if self.state.export_dialog_shown {
            self.export_window(ctx);
        }
        self.poll_job(ctx);
        if self.state.open_dialog_shown {
            self.open_window(ctx);
        }
        if self.state.save_scene_dialog_shown {
            self.save_scene_window(ctx);
        }
    }

    /// Keeps the title naming the opened file, notes the window's size, and saves the state
    /// every [`persist::SAVE_EVERY`] when it changed.
    fn window_chrome(&mut self, ctx: &egui::Context) {
        let title = window_title(self.state.source.as_deref());
        if title != self.title {
            ctx.send_viewport_cmd(egui::ViewportCommand::Title(title.clone()));
            self.title = title;
        }
        if let Some(r) = ctx.input(|i| i.viewport().inner_rect) {
            self.window_size = Some([r.width(), r.height()]);
        }
        if self.last_save.elapsed() >= persist::SAVE_EVERY {
            self.last_save = std::time::Instant::now();
            self.save_state();
        }
    }
}

/// One sample per pixel rendered on the calling thread (the inline renderer).
fn inline_snapshot(scene: &Arc<Scene>, generation: u64) -> Arc<Snapshot> {
    let mut f = crate::render::Film::new(scene.width, scene.height);
    f.add_wave(scene, 1, &|| false);
    Arc::new(Snapshot {
        generation,
        scene: Arc::clone(scene),
        width: scene.width,
        height: scene.height,
        spp: f.spp,
        block: 1,
        stokes: Arc::new(f.mean()),
        denoised: None,
        path_stats: Arc::new(f.mean_paths()),
        elapsed: std::time::Duration::ZERO,
        paths: f.stats.paths.paths,
        segments: f.stats.paths.segments,
        bad_samples: f.stats.bad_samples,
    })
}

fn lock_ignoring_poison<T>(m: &std::sync::Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    // A conversion thread that panicked must not take the UI down with it.
    m.lock().unwrap_or_else(|e| e.into_inner())
}

impl eframe::App for GemscopeApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let start = std::time::Instant::now();
        self.frame(ui);
        self.frame_times.record(start, start.elapsed());
        self.frame_probe(ui.ctx());
        self.soak_step(ui.ctx(), start.elapsed().as_secs_f64() * 1e3);
    }

    fn on_exit(&mut self) {
        self.flush_state();
        self.save_state();
        self.flush_state();
    }
}

/// "gemscope — FILE" for a scene opened from a file, else "gemscope".
pub fn window_title(source: Option<&std::path::Path>) -> String {
    match source {
        Some(p) => format!("gemscope — {}", p.display()),
        None => "gemscope".to_string(),
    }
}

/// The status line's height in points: a row of figures and two of the pixel probe.
const STATUS_HEIGHT: f32 = 62.0;

/// The smallest and largest window a saved size restores (points).
const WINDOW_SIZES: std::ops::RangeInclusive<f32> = 320.0..=16384.0;

/// Opens the window and runs until it is closed.
pub fn run(desc: SceneDesc, source: Option<PathBuf>) -> anyhow::Result<()> {
    let smoke_path = std::env::var_os("SMOKE_SCREENSHOT").map(PathBuf::from);
    // A smoke run shows the built-in scene and leaves the user's state alone.
    let state_file = persist::state_path().filter(|_| smoke_path.is_none());
    let (saved, state_error) = match state_file.as_deref().map(persist::read) {
        Some(Ok(p)) => (p, None),
        Some(Err(e)) => (None, Some(format!("saved state ignored: {e}"))),
        None => (None, None),
    };
    let size = saved
        .as_ref()
        .and_then(|p| p.window_size)
        .filter(|s| s.iter().all(|v| WINDOW_SIZES.contains(v)))
        .unwrap_or([1130.0, 860.0]);
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_app_id("gemscope")
            .with_title(window_title(source.as_deref()))
            .with_inner_size(size),
        ..Default::default()
    };
    let smoke_status = Arc::new(AtomicI32::new(2));
    let status_for_app = Arc::clone(&smoke_status);
    eframe::run_native(
        "gemscope",
        options,
        Box::new(move |cc| {
            let ctx = cc.egui_ctx.clone();
            // The last session's scene, unless a file was named on the command line.
            let restored = match (&source, &saved) {
                (None, Some(p)) => restore_scene(p).map(|d| (d, p.source.clone())),
                _ => None,
            };
            let (desc, source) = restored.unwrap_or((desc, source));
            let mut app =
                GemscopeApp::new_live(desc, source, Box::new(move || ctx.request_repaint()))?;
            if let Some(p) = &saved {
                app.restore_display(p);
            }
            app.state_file = state_file;
            if state_error.is_some() {
                app.state.message = state_error;
            }
            // SMOKE_VIEW picks the view mode of the capture (docs screenshots).
            if let Ok(v) = std::env::var("SMOKE_VIEW") {
                app.state.view = ViewMode::ALL
                    .into_iter()
                    .find(|m| format!("{m:?}").eq_ignore_ascii_case(&v))
                    .unwrap_or_default();
            }
            app.frame_probe = std::env::var("SMOKE_FRAMES")
                .ok()
                .and_then(|v| v.parse().ok())
                .map(|frames| FrameProbe { frames, seen: 0 });
            app.soak = std::env::var("SMOKE_SOAK")
                .ok()
                .and_then(|v| v.parse::<f64>().ok())
                .filter(|s| s.is_finite() && *s > 0.0)
                .map(Soak::new);
            // SMOKE_LOUPE=1 turns the loupe on (docs screenshots move the cursor with xdotool).
            if std::env::var_os("SMOKE_LOUPE").is_some() {
                app.state.loupe = true;
            }
            let spp = std::env::var("SMOKE_SPP")
                .ok()
                .and_then(|v| v.parse().ok())
                .unwrap_or(1u32);
            // SMOKE_RAW=1 shows the raw image (the denoised view off).
            if std::env::var_os("SMOKE_RAW").is_some() {
                app.state.denoised_view = false;
            }
            let after_change_s = std::env::var("SMOKE_AFTER_CHANGE")
                .ok()
                .and_then(|v| v.parse::<f64>().ok())
                .filter(|s| s.is_finite() && *s >= 0.0 && *s <= 60.0);
            app.smoke = smoke_path.map(|path| Smoke {
                path,
                spp: spp.max(1),
                after_change_s,
                changed_at: None,
                requested: false,
                started: std::time::Instant::now(),
                status: status_for_app,
            });
            Ok(Box::new(app))
        }),
    )
    .map_err(|e| anyhow::anyhow!("cannot open the window: {e}"))?;
    if std::env::var_os("SMOKE_SCREENSHOT").is_some() {
        match smoke_status.load(Ordering::SeqCst) {
            0 => eprintln!("gemscope: smoke screenshot saved; the window drew"),
            1 => anyhow::bail!("smoke test: the window looks blank"),
            _ => anyhow::bail!("smoke test: no screenshot was taken"),
        }
    }
    Ok(())
}
