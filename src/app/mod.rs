//! The viewer: an eframe window over a render session.
//!
//! The UI edits a [`SceneDesc`] (the same description the CLI renders), sends it down as a new
//! scene when a parameter changes, and shows the latest snapshot. It never touches the film or
//! the integrator. Display-only settings (exposure) re-tonemap the snapshot without a restart.

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicI32, Ordering};

use eframe::egui;
use glam::{DQuat, DVec3, EulerRot};

use crate::render::offline::{Export, ExportJob, Outcome};
use crate::render::views::{ViewMode, dichroscope_pixels, dop_aop, stokes_luminance, view_pixels};
use crate::render::{RenderSession, SessionOptions, Snapshot, output};
use crate::scene::description::{
    AbsorptionSwitch, Coherence, ColourSwitch, CrystalSwitch, DomeModel, Instrument, Switch,
};
use crate::scene::instruments::Motion;
use crate::scene::library::Library;
use crate::scene::{Scene, SceneDesc};

mod cut_panel;
pub use cut_panel::CutEdit;

/// How the viewer gets its pixels.
pub enum Renderer {
    /// Background workers (the real viewer).
    Live(RenderSession),
    /// No threads: each restart renders a one-sample image on the calling thread. For UI tests
    /// that must be deterministic.
    Inline { latest: Option<Arc<Snapshot>> },
}

/// Everything the panels edit or show, apart from the renderer.
pub struct ViewerState {
    /// The scene as currently edited; what a restart renders and an export records.
    pub desc: SceneDesc,
    /// The scene as loaded, for "reset view".
    pub original: SceneDesc,
    pub source: Option<PathBuf>,
    pub export_open: bool,
    pub export_path: String,
    /// Export PNGs at 16 bits per channel.
    pub export_16bit: bool,
    pub open_open: bool,
    pub open_path: String,
    /// The polarizer's angle, kept while the filter is off.
    pub polarizer_angle: f64,
    /// Display-only view of the Stokes film.
    pub view: ViewMode,
    /// The pixel under the cursor, or the one pinned by a click.
    pub probe: Option<(u32, u32)>,
    pub probe_pinned: bool,
    /// Rendering paused by the user (space).
    pub paused: bool,
    /// "Defaults" was clicked (handled by the app after the panels).
    pub reset_requested: bool,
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
    /// A file picked in the scene picker (opened by the app after the panels).
    pub open_request: Option<PathBuf>,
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

/// Side of the loupe's image in pixels.
pub const LOUPE_SIZE: u32 = 160;

/// The loupe's own renderer: a crop window of the current scene around the cursor. While it
/// is shown the main render pauses, so the loupe refines at the machine's full rate.
struct Loupe {
    renderer: Renderer,
    scene: Arc<Scene>,
    /// Main-image pixel it is centred on, and the main restart count it was made for.
    centre: (u32, u32),
    restarts: u64,
    zoom: f64,
    texture: Option<egui::TextureHandle>,
    shown: Option<Shown>,
}

pub struct GemscopeApp {
    pub state: ViewerState,
    pub renderer: Renderer,
    /// Number of restarts sent to the renderer (tests watch it).
    pub restarts: u64,
    texture: Option<egui::TextureHandle>,
    /// (generation, spp, block, exposure) of the texture's contents.
    shown: Option<Shown>,
    smoke: Option<Smoke>,
    frame_probe: Option<FrameProbe>,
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
    converted: Arc<std::sync::Mutex<Option<(Shown, egui::ColorImage)>>>,
    /// Recent frames: time spent in [`GemscopeApp::frame`] and between frame starts.
    pub frame_times: FrameTimes,
}

/// Timing of the last frames, to show that the UI never waits on the renderer.
#[derive(Clone, Debug, Default)]
pub struct FrameTimes {
    /// Milliseconds spent updating the UI, per frame (at most [`FrameTimes::KEEP`]).
    pub update_ms: std::collections::VecDeque<f64>,
    /// Milliseconds from one frame's start to the next's.
    pub interval_ms: std::collections::VecDeque<f64>,
    last_start: Option<std::time::Instant>,
}

impl FrameTimes {
    pub const KEEP: usize = 10_000;

    fn record(&mut self, start: std::time::Instant, update: std::time::Duration) {
        if let Some(prev) = self.last_start {
            push(&mut self.interval_ms, (start - prev).as_secs_f64() * 1e3);
        }
        self.last_start = Some(start);
        push(&mut self.update_ms, update.as_secs_f64() * 1e3);
    }
}

fn push(q: &mut std::collections::VecDeque<f64>, v: f64) {
    if q.len() == FrameTimes::KEEP {
        q.pop_front();
    }
    q.push_back(v);
}

/// The `p`-th percentile (0–100) of some values, by the nearest-rank method.
pub fn percentile(values: impl IntoIterator<Item = f64>, p: f64) -> Option<f64> {
    let mut v: Vec<f64> = values.into_iter().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let rank = ((p / 100.0 * v.len() as f64).ceil() as usize).clamp(1, v.len());
    Some(v[rank - 1])
}

/// What the texture currently shows; any change re-derives it from the snapshot.
#[derive(Clone, Copy, PartialEq)]
struct Shown {
    generation: u64,
    spp: u32,
    block: u32,
    exposure_ev: f64,
    polarizer_deg: Option<f64>,
    view: ViewMode,
    dichroscope: bool,
}

/// With SMOKE_FRAMES=n: turn the stone a little every few frames (each turn restarts the
/// render) for n frames, print the UI's frame-time percentiles, and close.
struct FrameProbe {
    frames: usize,
    seen: usize,
}

impl GemscopeApp {
    fn frame_probe(&mut self, ctx: &egui::Context) {
        let Some(p) = &mut self.frame_probe else {
            return;
        };
        p.seen += 1;
        let (seen, frames) = (p.seen, p.frames);
        if seen % 8 == 0 {
            orbit(&mut self.state.desc, 3.0, 0.0);
            self.restart();
        }
        if seen < frames {
            ctx.request_repaint();
            return;
        }
        let t = &self.frame_times;
        let q = |v: &std::collections::VecDeque<f64>, p: f64| {
            percentile(v.iter().copied(), p).unwrap_or(f64::NAN)
        };
        let (w, h) = (self.scene.width, self.scene.height);
        println!(
            "frames {} at {w}×{h}, {} restarts: UI update p50 {:.2} ms, p99 {:.2} ms, max {:.2} ms; frame interval p50 {:.1} ms, p99 {:.1} ms",
            t.update_ms.len(),
            self.restarts,
            q(&t.update_ms, 50.0),
            q(&t.update_ms, 99.0),
            q(&t.update_ms, 100.0),
            q(&t.interval_ms, 50.0),
            q(&t.interval_ms, 99.0),
        );
        self.frame_probe = None;
        ctx.send_viewport_cmd(egui::ViewportCommand::Close);
    }
}

struct Smoke {
    path: PathBuf,
    /// Samples per pixel to wait for before the capture (SMOKE_SPP, default 1).
    spp: u32,
    requested: bool,
    started: std::time::Instant,
    /// 0 drew, 1 blank, 2 not finished; read by [`run`] after the window closes.
    status: Arc<AtomicI32>,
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
        let polarizer_angle = desc.camera.polarizer_deg.unwrap_or(0.0);
        Self {
            state: ViewerState {
                original: desc.clone(),
                desc,
                source,
                export_open: false,
                export_path: "gemscope.png".into(),
                export_16bit: false,
                open_open: false,
                open_path: String::new(),
                polarizer_angle,
                view: ViewMode::Colour,
                probe: None,
                probe_pinned: false,
                paused: false,
                reset_requested: false,
                message: None,
                cut_edit: CutEdit::default(),
                loupe: false,
                loupe_zoom: 4.0,
                offline: OfflineSettings::default(),
                library: None,
                library_error: None,
                material_name: String::new(),
                scene_files: crate::scene::load::scenes_dir()
                    .map(|d| crate::scene::load::scene_files(&d))
                    .unwrap_or_default(),
                open_request: None,
            },
            renderer,
            restarts: 0,
            texture: None,
            shown: None,
            smoke: None,
            frame_probe: None,
            scene,
            repaint: None,
            loupe: None,
            loupe_active: false,
            job: None,
            converting: false,
            converted: Arc::default(),
            frame_times: FrameTimes::default(),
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
        match Scene::build(&self.state.desc) {
            Ok(scene) => {
                self.scene = Arc::new(scene);
                self.restarts += 1;
                self.state.message = None;
                match &self.renderer {
                    Renderer::Live(s) => {
                        s.restart(Arc::clone(&self.scene));
                    }
                    Renderer::Inline { .. } => self.render_inline(),
                }
            }
            Err(e) => self.state.message = Some(format!("not rendered: {e}")),
        }
    }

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

    /// One frame of the whole window.
    pub fn frame(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        if ctx.input_mut(|i| i.consume_key(egui::Modifiers::COMMAND, egui::Key::S)) {
            self.state.export_open = true;
        }
        if ctx.input_mut(|i| i.consume_key(egui::Modifiers::COMMAND, egui::Key::O)) {
            self.state.open_open = true;
        }
        let dropped: Vec<PathBuf> = ctx.input(|i| {
            i.raw
                .dropped_files
                .iter()
                .map(|f| f.path().to_path_buf())
                .collect()
        });
        if let Some(path) = dropped.into_iter().next() {
            self.open(&path);
        }
        let mut changed = false;
        // Single-key shortcuts only while no text field has the keyboard.
        if !ctx.egui_wants_keyboard_input() {
            if ctx.input_mut(|i| i.consume_key(egui::Modifiers::NONE, egui::Key::R)) {
                reset_view(&mut self.state);
                changed = true;
            }
            if ctx.input_mut(|i| i.consume_key(egui::Modifiers::NONE, egui::Key::P)) {
                let cam = &mut self.state.desc.camera;
                cam.polarizer_deg = match cam.polarizer_deg {
                    Some(_) => None,
                    None => Some(self.state.polarizer_angle),
                };
                changed = true;
            }
            if ctx.input_mut(|i| i.consume_key(egui::Modifiers::NONE, egui::Key::Space)) {
                self.state.paused = !self.state.paused;
            }
        }
        if let Renderer::Live(s) = &self.renderer {
            let minimized = ctx.input(|i| i.viewport().minimized.unwrap_or(false));
            s.set_paused(minimized || self.state.paused || self.loupe_active || self.job.is_some());
        }
        egui::Panel::left("controls")
            .resizable(false)
            .exact_size(330.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| {
                    changed |= controls(ui, &mut self.state, &self.scene.model_reasons)
                })
            });
        egui::Panel::bottom("status").show(ui, |ui| self.status_line(ui));
        egui::CentralPanel::default().show(ui, |ui| changed |= self.viewport(ui));
        if self.state.export_open {
            self.export_window(&ctx);
        }
        self.poll_job(&ctx);
        if self.state.open_open {
            self.open_window(&ctx);
        }
        if std::mem::take(&mut self.state.reset_requested) {
            self.reset_to_defaults();
        } else if let Some(path) = self.state.open_request.take() {
            self.open(&path);
        } else if changed {
            self.restart();
        }
        self.smoke_step(&ctx);
    }

    fn status_line(&self, ui: &mut egui::Ui) {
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
                } else {
                    format!("{} spp", s.spp)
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

    /// The image, with orbit (drag), zoom (wheel) and reset (double-click). True if the view
    /// changed.
    fn viewport(&mut self, ui: &mut egui::Ui) -> bool {
        let Some(snap) = self.latest() else {
            ui.centered_and_justified(|ui| ui.spinner());
            return false;
        };
        let key = shown_key(&self.state, &snap);
        self.refresh_texture(ui.ctx(), &snap, key);
        let Some(texture) = &self.texture else {
            return false;
        };
        // The dichroscope shows the image twice, side by side.
        let copies = if key.dichroscope { 2 } else { 1 };
        let avail = ui.available_size();
        let aspect = (copies * snap.width) as f32 / snap.height as f32;
        let size = if avail.x / avail.y > aspect {
            egui::vec2(avail.y * aspect, avail.y)
        } else {
            egui::vec2(avail.x, avail.x / aspect)
        };
        let response = ui
            .centered_and_justified(|ui| {
                ui.add(egui::Image::new((texture.id(), size)).sense(egui::Sense::click_and_drag()))
            })
            .inner;
        self.axis_gizmo(ui, response.rect);
        if key.dichroscope {
            dichroscope_labels(ui, response.rect);
        } else if self.state.view != ViewMode::Colour {
            legend(ui, response.rect, self.state.view, snap.scene.max_depth);
        }
        let to_pixel = |pos: egui::Pos2| {
            let r = response.rect;
            let fx = (pos.x - r.min.x) / r.width();
            let fy = (pos.y - r.min.y) / r.height();
            ((0.0..1.0).contains(&fx) && (0.0..1.0).contains(&fy)).then(|| {
                (
                    ((fx * (copies * snap.width) as f32) as u32) % snap.width,
                    (fy * snap.height as f32) as u32,
                )
            })
        };
        let hover = response
            .hover_pos()
            .and_then(|p| to_pixel(p).map(|px| (p, px)));
        self.loupe_active = false;
        if self.state.loupe
            && !key.dichroscope
            && let Some((pos, pixel)) = hover
        {
            self.show_loupe(ui, response.rect, pos, pixel);
            self.loupe_active = true;
        }
        if !self.loupe_active
            && let Some(Loupe {
                renderer: Renderer::Live(s),
                ..
            }) = &self.loupe
        {
            s.set_paused(true);
        }
        if response.clicked() {
            self.state.probe = response.interact_pointer_pos().and_then(to_pixel);
            self.state.probe_pinned = self.state.probe.is_some();
        } else if !self.state.probe_pinned {
            self.state.probe = response.hover_pos().and_then(to_pixel);
        }
        let mut changed = false;
        if response.double_clicked() {
            reset_view(&mut self.state);
            return true;
        }
        if response.dragged() {
            let d = response.drag_delta();
            if d != egui::Vec2::ZERO {
                orbit(&mut self.state.desc, d.x as f64, d.y as f64);
                changed = true;
            }
        }
        if response.hovered() {
            let scroll = ui.ctx().input(|i| i.smooth_scroll_delta.y);
            if scroll != 0.0 {
                zoom(&mut self.state.desc, (-scroll as f64 * 0.002).exp());
                changed = true;
            }
        }
        changed
    }

    /// Brings the texture up to `key`. With background rendering the conversion to display
    /// pixels (tens of milliseconds at 800×800) runs on its own thread and the texture shows
    /// the previous image until it is done, so no UI frame waits for it; inline, it is done
    /// at once (deterministic tests).
    fn refresh_texture(&mut self, ctx: &egui::Context, snap: &Arc<Snapshot>, key: Shown) {
        let ready = lock_ignoring_poison(&self.converted).take();
        if let Some((k, image)) = ready {
            upload(ctx, &mut self.texture, "render", image);
            self.shown = Some(k);
            self.converting = false;
        }
        if self.shown == Some(key) && self.texture.is_some() {
            return;
        }
        if self.repaint.is_none() {
            upload(ctx, &mut self.texture, "render", display_image(snap, key));
            self.shown = Some(key);
            return;
        }
        if self.converting {
            return;
        }
        let (s, out, c) = (Arc::clone(snap), Arc::clone(&self.converted), ctx.clone());
        let spawned = std::thread::Builder::new()
            .name("gemscope-display".into())
            .spawn(move || {
                let image = display_image(&s, key);
                *lock_ignoring_poison(&out) = Some((key, image));
                c.request_repaint();
            });
        match spawned {
            Ok(_) => self.converting = true,
            // No thread to spare: convert here rather than show nothing.
            Err(_) => {
                upload(ctx, &mut self.texture, "render", display_image(snap, key));
                self.shown = Some(key);
            }
        }
    }

    /// Size in pixels of the image on screen (twice the render's width in the dichroscope).
    pub fn displayed_size(&self) -> Option<[usize; 2]> {
        self.texture.as_ref().map(|t| t.size())
    }

    /// The loupe's snapshot, if it has one.
    pub fn loupe_latest(&self) -> Option<Arc<Snapshot>> {
        match &self.loupe.as_ref()?.renderer {
            Renderer::Live(s) => s.latest(),
            Renderer::Inline { latest } => latest.clone(),
        }
    }

    /// Centres the loupe on `pixel` (restarting it if the pixel or the scene changed) and
    /// draws it beside the cursor.
    fn show_loupe(&mut self, ui: &egui::Ui, rect: egui::Rect, pos: egui::Pos2, pixel: (u32, u32)) {
        let stale = self.loupe.as_ref().is_none_or(|l| {
            l.centre != pixel || l.restarts != self.restarts || l.zoom != self.state.loupe_zoom
        });
        if stale {
            let desc = crate::scene::instruments::loupe(
                &self.state.desc,
                pixel.0 as f64 + 0.5,
                pixel.1 as f64 + 0.5,
                self.state.loupe_zoom,
                LOUPE_SIZE,
            );
            let Ok(scene) = Scene::build(&desc).map(Arc::new) else {
                return;
            };
            let reuse = self.loupe.take();
            let renderer = match (reuse, &self.repaint) {
                (Some(l), _) if matches!(l.renderer, Renderer::Live(_)) => {
                    if let Renderer::Live(s) = &l.renderer {
                        s.restart(Arc::clone(&scene));
                    }
                    l.renderer
                }
                (_, Some(repaint)) => {
                    let r = Arc::clone(repaint);
                    let options = SessionOptions {
                        ladder: vec![4],
                        ..SessionOptions::default()
                    };
                    Renderer::Live(RenderSession::new(
                        Arc::clone(&scene),
                        options,
                        Box::new(move || r()),
                    ))
                }
                (_, None) => Renderer::Inline {
                    latest: Some(inline_snapshot(&scene, self.restarts + 1)),
                },
            };
            self.loupe = Some(Loupe {
                renderer,
                scene,
                centre: pixel,
                restarts: self.restarts,
                zoom: self.state.loupe_zoom,
                texture: None,
                shown: None,
            });
        }
        let Some(l) = &mut self.loupe else { return };
        if let Renderer::Live(s) = &l.renderer {
            s.set_paused(self.state.paused);
        }
        let snap = match &l.renderer {
            Renderer::Live(s) => s.latest(),
            Renderer::Inline { latest } => latest.clone(),
        };
        let Some(snap) = snap.filter(|s| Arc::ptr_eq(&s.scene, &l.scene)) else {
            return;
        };
        let key = Shown {
            dichroscope: false,
            ..shown_key(&self.state, &snap)
        };
        if l.shown != Some(key) || l.texture.is_none() {
            upload(ui.ctx(), &mut l.texture, "loupe", display_image(&snap, key));
            l.shown = Some(key);
        }
        let Some(texture) = &l.texture else { return };
        let side = LOUPE_SIZE as f32;
        // Beside the cursor, flipped to stay inside the image.
        let mut min = pos + egui::vec2(24.0, 24.0);
        if min.x + side > rect.max.x {
            min.x = pos.x - 24.0 - side;
        }
        if min.y + side > rect.max.y {
            min.y = pos.y - 24.0 - side;
        }
        let frame = egui::Rect::from_min_size(min, egui::vec2(side, side));
        let painter = ui.painter_at(ui.clip_rect());
        painter.image(
            texture.id(),
            frame,
            egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0)),
            egui::Color32::WHITE,
        );
        painter.rect_stroke(
            frame,
            2.0,
            egui::Stroke::new(1.5, egui::Color32::from_rgb(255, 210, 80)),
            egui::StrokeKind::Outside,
        );
        painter.text(
            frame.left_bottom() + egui::vec2(4.0, -4.0),
            egui::Align2::LEFT_BOTTOM,
            format!("×{:.0} · {} spp", self.state.loupe_zoom, snap.spp),
            egui::FontId::proportional(10.0),
            egui::Color32::WHITE,
        );
    }

    /// The optic axis of the first stone, projected on the image, in the top-left corner.
    fn axis_gizmo(&self, ui: &egui::Ui, rect: egui::Rect) {
        let Some(gem) = self.scene.gems.first() else {
            return;
        };
        if !gem.stone.birefringent() && !gem.stone.pleochroic() {
            return;
        }
        let (x, y) = self.scene.camera.project(gem.stone.axis);
        let centre = rect.left_top() + egui::vec2(36.0, 36.0);
        let tip = egui::vec2(x as f32, -y as f32) * 26.0;
        let painter = ui.painter_at(rect);
        painter.circle_filled(centre, 30.0, egui::Color32::from_black_alpha(120));
        let stroke = egui::Stroke::new(2.5, egui::Color32::from_rgb(255, 210, 80));
        painter.line_segment([centre - tip, centre + tip], stroke);
        painter.circle_filled(centre + tip, 3.0, stroke.color);
        painter.text(
            centre + egui::vec2(0.0, 22.0),
            egui::Align2::CENTER_CENTER,
            "optic axis c",
            egui::FontId::proportional(10.0),
            egui::Color32::WHITE,
        );
    }

    /// Loads a scene (`.toml`), a GemCad design (`.asc`) or a mesh (`.obj`); on failure the
    /// previous scene stays and the error is shown.
    pub fn open(&mut self, path: &std::path::Path) {
        match crate::scene::load_desc(path, &[])
            .map_err(|e| e.to_string())
            .and_then(|d| Scene::build(&d).map(|_| d))
        {
            Ok(desc) => {
                self.state.original = desc.clone();
                self.state.desc = desc;
                self.state.source = Some(path.to_path_buf());
                self.state.cut_edit = CutEdit::default();
                self.restart();
                self.state.message = Some(format!("opened {}", path.display()));
            }
            Err(e) => self.state.message = Some(format!("cannot open {}: {e:#}", path.display())),
        }
    }

    fn open_window(&mut self, ctx: &egui::Context) {
        let mut open = true;
        let mut go = false;
        egui::Window::new("Open")
            .open(&mut open)
            .collapsible(false)
            .anchor(egui::Align2::CENTER_CENTER, egui::Vec2::ZERO)
            .show(ctx, |ui| {
                ui.label("A scene (.toml), a GemCad design (.asc) or a mesh (.obj); files can also be dropped on the window.");
                ui.horizontal(|ui| {
                    let label = ui.label("File");
                    ui.add(egui::TextEdit::singleline(&mut self.state.open_path).desired_width(260.0))
                        .labelled_by(label.id);
                });
                go = ui.button("Open").clicked();
            });
        if go {
            let path = PathBuf::from(self.state.open_path.trim());
            self.open(&path);
            self.state.open_open = false;
        } else if !open {
            self.state.open_open = false;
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
    fn poll_job(&mut self, ctx: &egui::Context) {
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

    fn export_window(&mut self, ctx: &egui::Context) {
        let mut open = true;
        let mut save = false;
        let mut start: Option<bool> = None;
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
                        job.cancel();
                    }
                }
            });
        if let Some(sequence) = start {
            self.start_job(sequence);
        }
        if save {
            self.state.message = Some(match self.export() {
                Ok(p) => format!("saved {}", p.display()),
                Err(e) => format!("export failed: {e}"),
            });
            self.state.export_open = false;
        } else if !open {
            self.state.export_open = false;
        }
    }

    /// With SMOKE_SCREENSHOT set: once a full-resolution pass is on screen, capture the
    /// window, check that it drew something, save it, and close.
    fn smoke_step(&mut self, ctx: &egui::Context) {
        let spp = self.latest().map_or(0, |s| s.spp);
        let Some(smoke) = &mut self.smoke else { return };
        if smoke.started.elapsed().as_secs() > 120 {
            eprintln!("gemscope: smoke test timed out before a full pass was shown");
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
            return;
        }
        if !smoke.requested && spp >= smoke.spp && self.shown.is_some_and(|s| s.spp >= smoke.spp) {
            smoke.requested = true;
            let path = smoke.path.clone();
            let status = Arc::clone(&smoke.status);
            let c = ctx.clone();
            ctx.request_screenshot(move |img| {
                let ok = screenshot_drew(&img);
                let rgb: Vec<u8> = img
                    .pixels
                    .iter()
                    .flat_map(|p| [p.r(), p.g(), p.b()])
                    .collect();
                let saved = output::encode_png(img.size[0] as u32, img.size[1] as u32, &rgb, &[])
                    .map_err(|e| e.to_string())
                    .and_then(|b| crate::io::write_atomic(&path, &b).map_err(|e| e.to_string()));
                if let Err(e) = &saved {
                    eprintln!("gemscope: cannot save the smoke screenshot: {e}");
                }
                status.store(if ok && saved.is_ok() { 0 } else { 1 }, Ordering::SeqCst);
                c.send_viewport_cmd(egui::ViewportCommand::Close);
                c.request_repaint();
            });
        }
        ctx.request_repaint_after(std::time::Duration::from_millis(50));
    }
}

/// What the display of `snap` depends on under the current settings.
fn shown_key(state: &ViewerState, snap: &Snapshot) -> Shown {
    Shown {
        generation: snap.generation,
        spp: snap.spp,
        block: snap.block,
        exposure_ev: state.desc.render.exposure_ev,
        polarizer_deg: state.desc.camera.polarizer_deg,
        view: state.view,
        dichroscope: state.desc.instrument == Instrument::Dichroscope,
    }
}

/// The display pixels of a snapshot for a view (the dichroscope's two windows, or one view).
fn display_image(snap: &Snapshot, key: Shown) -> egui::ColorImage {
    let (w, h) = (snap.width as usize, snap.height as usize);
    if key.dichroscope {
        let rgb = dichroscope_pixels(&snap.stokes, snap.width, snap.height, key.exposure_ev);
        return egui::ColorImage::from_rgb([2 * w, h], &rgb);
    }
    let rgb = view_pixels(
        &snap.stokes,
        &snap.path_stats,
        key.view,
        key.polarizer_deg,
        key.exposure_ev,
        snap.scene.max_depth,
    );
    egui::ColorImage::from_rgb([w, h], &rgb)
}

/// The dichroscope's window titles and the line between the windows.
fn dichroscope_labels(ui: &egui::Ui, rect: egui::Rect) {
    let painter = ui.painter_at(rect);
    let mid = rect.center().x;
    painter.line_segment(
        [egui::pos2(mid, rect.min.y), egui::pos2(mid, rect.max.y)],
        egui::Stroke::new(2.0, egui::Color32::from_gray(20)),
    );
    for (x, text) in [
        (rect.min.x + 8.0, "analyzer 0° (image right)"),
        (mid + 8.0, "analyzer 90°"),
    ] {
        painter.text(
            egui::pos2(x, rect.max.y - 8.0),
            egui::Align2::LEFT_BOTTOM,
            text,
            egui::FontId::proportional(12.0),
            egui::Color32::WHITE,
        );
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

/// Puts `image` into `texture`, creating it on first use.
fn upload(
    ctx: &egui::Context,
    texture: &mut Option<egui::TextureHandle>,
    name: &str,
    image: egui::ColorImage,
) {
    match texture {
        Some(t) => t.set(image, egui::TextureOptions::LINEAR),
        None => *texture = Some(ctx.load_texture(name, image, egui::TextureOptions::LINEAR)),
    }
}

/// A window "drew" if its pixels are not all one colour and the centre is not the background.
fn screenshot_drew(img: &egui::ColorImage) -> bool {
    let n = img.pixels.len().max(1) as f64;
    let mean: f64 = img
        .pixels
        .iter()
        .map(|p| p.r() as f64 + p.g() as f64 + p.b() as f64)
        .sum::<f64>()
        / n;
    let var: f64 = img
        .pixels
        .iter()
        .map(|p| (p.r() as f64 + p.g() as f64 + p.b() as f64 - mean).powi(2))
        .sum::<f64>()
        / n;
    var.sqrt() > 5.0
}

/// Sliders; true if a parameter that affects the render changed.
fn controls(ui: &mut egui::Ui, state: &mut ViewerState, reasons: &[String]) -> bool {
    let mut changed = false;
    ui.heading("gemscope");
    ui.horizontal(|ui| {
        if ui.button("Export…").on_hover_text("Ctrl+S").clicked() {
            state.export_open = true;
        }
        if ui.button("Reset view").clicked() {
            reset_view(state);
            changed = true;
        }
        if ui
            .button("Open…")
            .on_hover_text("Ctrl+O, or drop a file")
            .clicked()
        {
            state.open_open = true;
        }
        if ui
            .button("Defaults")
            .on_hover_text("Reset to the built-in scene and settings")
            .clicked()
        {
            state.reset_requested = true;
        }
    });
    ui.small("Drag: rotate the stone · wheel: zoom · double-click or R: reset · P: polarizer · space: pause · click: pin the probe");
    if !state.scene_files.is_empty() {
        let current = state
            .source
            .as_ref()
            .and_then(|p| p.file_stem())
            .map_or("built-in tourmaline".to_string(), |s| {
                s.to_string_lossy().into_owned()
            });
        egui::ComboBox::from_label("Scene")
            .selected_text(current)
            .show_ui(ui, |ui| {
                for p in &state.scene_files {
                    let name = p.file_stem().map_or_else(
                        || p.display().to_string(),
                        |s| s.to_string_lossy().into_owned(),
                    );
                    if ui.selectable_label(false, name).clicked() {
                        state.open_request = Some(p.clone());
                    }
                }
            });
    }
    ui.separator();
    let d = &mut state.desc;
    if let Some(gem) = d.gems.first_mut() {
        let m = &mut gem.material;
        ui.label("Stone");
        egui::ComboBox::from_label("Material preset")
            .selected_text("choose…")
            .height(600.0)
            .show_ui(ui, |ui| {
                for p in crate::scene::presets::ALL {
                    if ui
                        .selectable_label(false, p.name)
                        .on_hover_text(p.source)
                        .clicked()
                    {
                        p.apply(m);
                        changed = true;
                    }
                }
                if let Some(lib) = &state.library
                    && !lib.entries.is_empty()
                {
                    ui.separator();
                    for e in &lib.entries {
                        if ui
                            .selectable_label(false, format!("{} (saved)", e.name))
                            .on_hover_text(lib.path.display().to_string())
                            .clicked()
                        {
                            e.apply(m);
                            changed = true;
                        }
                    }
                }
            });
        if state.library.is_some() {
            ui.horizontal(|ui| {
                let l = ui.label("Save as");
                ui.add(egui::TextEdit::singleline(&mut state.material_name).desired_width(120.0))
                    .labelled_by(l.id);
                if ui.button("Save material").clicked()
                    && let Some(lib) = &mut state.library
                {
                    state.message = Some(match lib.save(&state.material_name, m) {
                        Ok(()) => format!("saved material to {}", lib.path.display()),
                        Err(e) => format!("material not saved: {e}"),
                    });
                }
            });
        } else if let Some(e) = &state.library_error {
            ui.colored_label(ui.visuals().warn_fg_color, format!("saved materials: {e}"));
        }
        changed |= ui
            .add(
                egui::Slider::new(&mut m.n_o, 1.0..=3.0)
                    .text("n_o")
                    .max_decimals(4),
            )
            .changed();
        changed |= ui
            .add(
                egui::Slider::new(&mut m.n_e, 1.0..=3.0)
                    .text("n_e")
                    .max_decimals(4),
            )
            .changed();
        for (label, alpha) in [
            ("α_o", &mut m.alpha_o_per_mm),
            ("α_e", &mut m.alpha_e_per_mm),
        ] {
            for (i, ch) in ["R", "G", "B"].iter().enumerate() {
                changed |= ui
                    .add(
                        egui::Slider::new(&mut alpha[i], 0.0..=20.0)
                            .logarithmic(true)
                            .smallest_positive(1e-3)
                            .text(format!("{label} {ch} (1/mm)")),
                    )
                    .changed();
            }
            swatch(ui, &format!("{label}: 5 mm path"), alpha);
        }
        changed |= ui
            .add(egui::Slider::new(&mut m.axis_polar_deg, 0.0..=180.0).text("Axis polar (°)"))
            .changed();
        changed |= ui
            .add(
                egui::Slider::new(&mut m.axis_azimuth_deg, -180.0..=180.0).text("Axis azimuth (°)"),
            )
            .changed();
        changed |= ui
            .add(
                egui::Slider::new(&mut gem.size_mm, 1.0..=40.0)
                    .logarithmic(true)
                    .text("Size (mm)"),
            )
            .changed();
        changed |= cut_panel::show(ui, gem, &mut state.cut_edit);
    }
    ui.separator();
    ui.label("Polarizer (display only: turning it never restarts)");
    let mut on = d.camera.polarizer_deg.is_some();
    if ui
        .checkbox(&mut on, "Polarizer in front of the lens")
        .changed()
    {
        d.camera.polarizer_deg = on.then_some(state.polarizer_angle);
        // Switching the filter on may switch the auto model to polarized transport.
        changed = true;
    }
    let angle = ui.add(
        egui::Slider::new(&mut state.polarizer_angle, 0.0..=180.0).text("Polarizer angle (°)"),
    );
    if angle.changed() && d.camera.polarizer_deg.is_some() {
        d.camera.polarizer_deg = Some(state.polarizer_angle);
    }
    let views: Vec<(ViewMode, &str)> = ViewMode::ALL.iter().map(|v| (*v, v.label())).collect();
    // Display only: never restarts.
    combo(ui, "View", &mut state.view, &views);
    ui.separator();
    ui.label("Instruments");
    let mut kind = match d.instrument {
        Instrument::None => 0,
        Instrument::Polariscope { .. } => 1,
        Instrument::Dichroscope => 2,
    };
    if combo(
        ui,
        "Instrument",
        &mut kind,
        &[
            (0, "none"),
            (1, "polariscope (crossed polarizers)"),
            (2, "dichroscope (0° | 90°)"),
        ],
    ) {
        d.instrument = match kind {
            1 => {
                // The analyzer crossed with the light table's polarizer, and shown as such.
                if d.camera.polarizer_deg.is_none() {
                    let crossed = crate::scene::instruments::CROSSED_ANALYZER_DEG;
                    state.polarizer_angle = crossed;
                    d.camera.polarizer_deg = Some(crossed);
                }
                Instrument::Polariscope { turn_deg: 0.0 }
            }
            2 => Instrument::Dichroscope,
            _ => Instrument::None,
        };
        changed = true;
    }
    if let Instrument::Polariscope { turn_deg } = &mut d.instrument {
        changed |= ui
            .add(egui::Slider::new(turn_deg, -180.0..=180.0).text("Turn on the polariscope (°)"))
            .on_hover_text(
                "Or drag the image sideways; a doubly refracting stone goes dark every 90°",
            )
            .changed();
    }
    ui.checkbox(&mut state.loupe, "Loupe (follows the cursor)")
        .on_hover_text("A magnified inset; the main image pauses while it refines");
    if state.loupe {
        ui.add(
            egui::Slider::new(&mut state.loupe_zoom, 2.0..=16.0)
                .logarithmic(true)
                .text("Loupe zoom (×)"),
        );
    }
    ui.separator();
    ui.label("Model");
    changed |= combo(
        ui,
        "Polarization",
        &mut d.render.polarization,
        &[
            (Switch::Auto, "auto"),
            (Switch::On, "on (Mueller)"),
            (Switch::Off, "off (scalar)"),
        ],
    );
    changed |= combo(
        ui,
        "Colour",
        &mut d.render.colour,
        &[
            (ColourSwitch::Auto, "auto"),
            (ColourSwitch::Rgb, "RGB"),
            (ColourSwitch::Spectral, "spectral"),
        ],
    );
    changed |= combo(
        ui,
        "Crystal",
        &mut d.render.crystal,
        &[
            (CrystalSwitch::Auto, "auto"),
            (CrystalSwitch::IsotropicMean, "isotropic, mean n"),
            (CrystalSwitch::OrdinaryOnly, "ordinary only (seed)"),
            (CrystalSwitch::Full, "full o/e"),
        ],
    );
    changed |= combo(
        ui,
        "Absorption",
        &mut d.render.absorption,
        &[
            (AbsorptionSwitch::Auto, "auto"),
            (AbsorptionSwitch::Isotropic, "isotropic"),
            (AbsorptionSwitch::Pleochroic, "pleochroic"),
        ],
    );
    if let Some(g) = d.gems.first_mut() {
        changed |= combo(
            ui,
            "Plate optics",
            &mut g.coherence,
            &[
                (Coherence::Auto, "auto"),
                (Coherence::Thick, "thick: o and e rays"),
                (Coherence::Thin, "thin: coherent retarder"),
            ],
        );
    }
    ui.label("Running:");
    for r in reasons {
        ui.small(r);
    }
    ui.separator();
    ui.label("Light and render");
    changed |= ui
        .add(
            egui::Slider::new(&mut d.lighting.rotation_deg, -180.0..=180.0)
                .text("Light rotation (°)"),
        )
        .changed();
    changed |= ui
        .add(egui::Slider::new(&mut d.render.max_depth, 1..=64).text("Max bounces"))
        .changed();
    changed |= combo(
        ui,
        "Dome",
        &mut d.lighting.dome.model,
        &[
            (DomeModel::Gradient, "studio gradient"),
            (DomeModel::Iso, "ISO (uniform)"),
            (DomeModel::Cos, "COS (cosine from the zenith)"),
        ],
    );
    changed |= ui
        .add(
            egui::Slider::new(&mut d.lighting.dome.head_shadow_deg, 0.0..=45.0)
                .text("Head shadow (°)"),
        )
        .changed();
    changed |= ui
        .add(egui::Slider::new(&mut d.camera.rock_deg, -30.0..=30.0).text("Rock (°)"))
        .changed();
    // Exposure is display-only: it never restarts the render.
    ui.add(egui::Slider::new(&mut d.render.exposure_ev, -8.0..=8.0).text("Exposure (EV)"));
    changed
}

/// The colour key of a false-colour view, in the top-right corner of the image.
fn legend(ui: &egui::Ui, rect: egui::Rect, view: ViewMode, max_depth: u32) {
    let painter = ui.painter_at(rect);
    let (w, h) = (140.0, 12.0);
    let origin = rect.right_top() + egui::vec2(-w - 12.0, 12.0);
    // Only the number: the view's name, centred, says what is counted.
    let depth_top = crate::render::views::depth_scale(max_depth).to_string();
    let (lo, hi) = match view {
        ViewMode::S1 | ViewMode::S2 | ViewMode::S3 => ("−1", "+1"),
        ViewMode::Dop => ("0", "1"),
        ViewMode::Aop => ("−90°", "+90°"),
        ViewMode::Depth => ("0", depth_top.as_str()),
        ViewMode::ERays => ("all o", "all e"),
        _ => ("0", "max"),
    };
    painter.rect_filled(
        egui::Rect::from_min_size(
            origin - egui::vec2(6.0, 4.0),
            egui::vec2(w + 12.0, h + 26.0),
        ),
        3.0,
        egui::Color32::from_black_alpha(150),
    );
    for k in 0..w as usize {
        let t = k as f64 / (w as f64 - 1.0);
        let c = match view {
            ViewMode::S1 | ViewMode::S2 | ViewMode::S3 => {
                crate::render::views::diverging(2.0 * t - 1.0)
            }
            ViewMode::Aop => crate::render::views::hue((t - 0.5) * std::f64::consts::PI, 1.0),
            _ => crate::render::views::ramp(t),
        };
        let x = origin.x + k as f32;
        painter.line_segment(
            [egui::pos2(x, origin.y), egui::pos2(x, origin.y + h)],
            egui::Stroke::new(1.0, egui::Color32::from_rgb(c[0], c[1], c[2])),
        );
    }
    let font = egui::FontId::proportional(10.0);
    let y = origin.y + h + 8.0;
    painter.text(
        egui::pos2(origin.x, y),
        egui::Align2::LEFT_CENTER,
        lo,
        font.clone(),
        egui::Color32::WHITE,
    );
    painter.text(
        egui::pos2(origin.x + w, y),
        egui::Align2::RIGHT_CENTER,
        hi,
        font.clone(),
        egui::Color32::WHITE,
    );
    painter.text(
        egui::pos2(origin.x + w / 2.0, y),
        egui::Align2::CENTER_CENTER,
        view.label(),
        font,
        egui::Color32::WHITE,
    );
}

fn combo<T: PartialEq + Copy>(
    ui: &mut egui::Ui,
    label: &str,
    value: &mut T,
    options: &[(T, &str)],
) -> bool {
    let mut changed = false;
    let current = options
        .iter()
        .find(|(v, _)| v == value)
        .map_or("?", |(_, n)| n);
    egui::ComboBox::from_label(label)
        .selected_text(current)
        .show_ui(ui, |ui| {
            for (v, name) in options {
                if ui.selectable_label(v == value, *name).clicked() && v != value {
                    *value = *v;
                    changed = true;
                }
            }
        });
    changed
}

/// The colour a path of 5 mm through the stone would have, for one absorption triple.
fn swatch(ui: &mut egui::Ui, label: &str, alpha_per_mm: &[f64; 3]) {
    let px = output::to_srgb8(&[alpha_per_mm.map(|a| (-5.0 * a).exp() as f32)], 0.0);
    ui.horizontal(|ui| {
        let (rect, _) = ui.allocate_exact_size(egui::vec2(28.0, 14.0), egui::Sense::hover());
        ui.painter()
            .rect_filled(rect, 2.0, egui::Color32::from_rgb(px[0], px[1], px[2]));
        ui.small(label);
    });
}

/// Trackball: horizontal drag turns the stones about the vertical axis, vertical drag tips them
/// about the camera's horizontal axis; each stone turns about its own centre.
pub fn orbit(desc: &mut SceneDesc, dx: f64, dy: f64) {
    let cam = &desc.camera;
    let fwd = (DVec3::from(cam.look_at_mm) - DVec3::from(cam.position_mm)).normalize_or_zero();
    let right = fwd.cross(DVec3::from(cam.up)).normalize_or(DVec3::X);
    let turn =
        DQuat::from_axis_angle(DVec3::Z, dx * 0.01) * DQuat::from_axis_angle(right, dy * 0.01);
    for g in &mut desc.gems {
        let [x, y, z] = g.rotation_deg.map(f64::to_radians);
        let q = (turn * DQuat::from_euler(EulerRot::XYZ, x, y, z)).normalize();
        let (a, b, c) = q.to_euler(EulerRot::XYZ);
        g.rotation_deg = [a.to_degrees(), b.to_degrees(), c.to_degrees()];
    }
}

/// Moves the camera along its view line, keeping what it looks at; `factor` < 1 comes closer.
pub fn zoom(desc: &mut SceneDesc, factor: f64) {
    let target = DVec3::from(desc.camera.look_at_mm);
    let offset = DVec3::from(desc.camera.position_mm) - target;
    let len = offset.length();
    let new_len = (len * factor).clamp(1.0, 1.0e5);
    if len > 0.0 {
        desc.camera.position_mm = (target + offset * (new_len / len)).to_array();
    }
}

/// Puts the camera and the stones' orientation back as loaded (parameters stay as edited).
pub fn reset_view(state: &mut ViewerState) {
    state.desc.camera = state.original.camera.clone();
    for (g, o) in state.desc.gems.iter_mut().zip(&state.original.gems) {
        g.rotation_deg = o.rotation_deg;
    }
}

/// What survives a restart of the viewer (eframe storage): the scene as edited, where it came
/// from, and the display settings. The window's size and place are eframe's own.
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
}

fn default_loupe_zoom() -> f64 {
    4.0
}

const STORAGE_KEY: &str = "gemscope";

impl GemscopeApp {
    pub fn persisted(&self) -> Persisted {
        Persisted {
            scene_toml: toml::to_string(&self.state.desc).unwrap_or_default(),
            source: self.state.source.clone(),
            view: self.state.view,
            polarizer_angle: self.state.polarizer_angle,
            loupe: self.state.loupe,
            loupe_zoom: self.state.loupe_zoom,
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
        self.restart();
    }
}

/// The scene saved by the last session, if it still parses and builds.
pub fn restore_scene(p: &Persisted) -> Option<SceneDesc> {
    let desc = crate::scene::parse(&p.scene_toml, "saved viewer state", &[]).ok()?;
    Scene::build(&desc).ok().map(|_| desc)
}

impl eframe::App for GemscopeApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let start = std::time::Instant::now();
        self.frame(ui);
        self.frame_times.record(start, start.elapsed());
        self.frame_probe(ui.ctx());
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        eframe::set_value(storage, STORAGE_KEY, &self.persisted());
    }
}

/// Opens the window and runs until it is closed.
pub fn run(desc: SceneDesc, source: Option<PathBuf>) -> anyhow::Result<()> {
    let smoke_path = std::env::var_os("SMOKE_SCREENSHOT").map(PathBuf::from);
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("gemscope")
            .with_inner_size([1130.0, 860.0]),
        ..Default::default()
    };
    let title = match &source {
        Some(p) => format!("gemscope — {}", p.display()),
        None => "gemscope".to_string(),
    };
    let smoke_status = Arc::new(AtomicI32::new(2));
    let status_for_app = Arc::clone(&smoke_status);
    eframe::run_native(
        &title,
        options,
        Box::new(move |cc| {
            let ctx = cc.egui_ctx.clone();
            // The last session's scene, unless a file was named on the command line (or this
            // is a smoke run, which must show the built-in scene).
            let saved: Option<Persisted> =
                cc.storage.and_then(|s| eframe::get_value(s, STORAGE_KEY));
            let restored = match (&source, &saved, smoke_path.is_some()) {
                (None, Some(p), false) => restore_scene(p).map(|d| (d, p.source.clone())),
                _ => None,
            };
            let (desc, source) = restored.unwrap_or((desc, source));
            let mut app =
                GemscopeApp::new_live(desc, source, Box::new(move || ctx.request_repaint()))?;
            if let (Some(p), None) = (&saved, &smoke_path) {
                app.restore_display(p);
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
            // SMOKE_LOUPE=1 turns the loupe on (docs screenshots move the cursor with xdotool).
            if std::env::var_os("SMOKE_LOUPE").is_some() {
                app.state.loupe = true;
            }
            let spp = std::env::var("SMOKE_SPP")
                .ok()
                .and_then(|v| v.parse().ok())
                .unwrap_or(1u32);
            app.smoke = smoke_path.map(|path| Smoke {
                path,
                spp: spp.max(1),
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
