//! File dialogs: the desktop's own, and gemscope's windows where none answers.
//!
//! The desktop's dialogs come from `rfd` (the XDG desktop portal on Linux, zenity when no portal
//! runs; the system panels on macOS and Windows). A dialog blocks whoever asks, so it runs on
//! its own thread and the window keeps drawing; its answer is taken by [`poll`]. Where no
//! dialog service answers (Xvfb, CI, a bare window manager) rfd returns "nothing chosen" and
//! says why only in the log, so the log is watched for rfd's errors ([`init_log`]) to tell
//! "no dialog" from "cancelled"; the viewer then opens its own window instead
//! ([`super::export`]'s Open, Save scene and Export windows), whose path field has the
//! keyboard, Enter confirms and Esc closes.

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc;

/// Errors rfd has logged (see the module doc).
static DIALOG_ERRORS: AtomicU64 = AtomicU64::new(0);

/// Installs `logger` as the process's log, counting rfd's error records on the way (they are
/// counted whatever the filter lets through).
pub fn init_log(logger: env_logger::Logger) {
    let max = logger.filter().max(log::LevelFilter::Error);
    if log::set_boxed_logger(Box::new(Watched(logger))).is_ok() {
        log::set_max_level(max);
    }
}

struct Watched(env_logger::Logger);

impl log::Log for Watched {
    fn enabled(&self, m: &log::Metadata) -> bool {
        is_dialog_error(m) || self.0.enabled(m)
    }

    fn log(&self, record: &log::Record) {
        if is_dialog_error(record.metadata()) {
            DIALOG_ERRORS.fetch_add(1, Ordering::SeqCst);
        }
        self.0.log(record);
    }

    fn flush(&self) {
        self.0.flush();
    }
}

fn is_dialog_error(m: &log::Metadata) -> bool {
    m.level() == log::Level::Error && m.target().starts_with("rfd")
}

/// What a dialog is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Purpose {
    /// A scene, design, mesh or gemscope image to open.
    Open,
    /// Where to write the scene as edited (TOML).
    SaveScene,
    /// Where the Export window saves the image (PNG or EXR).
    ExportPath,
}

/// How a dialog ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Answer {
    Chosen(PathBuf),
    Cancelled,
    /// No dialog service answered: use gemscope's own window.
    Unavailable,
}

/// A dialog on screen.
pub struct Asked {
    pub purpose: Purpose,
    answer: mpsc::Receiver<Answer>,
}

/// Shows the desktop's dialog for `purpose`, starting at `start` (a file or folder);
/// `repaint` wakes the window when it is answered.
pub fn ask(
    purpose: Purpose,
    start: Option<PathBuf>,
    repaint: Option<Arc<dyn Fn() + Send + Sync>>,
) -> Asked {
    let (tx, rx) = mpsc::channel();
    let failed = tx.clone();
    let spawned = std::thread::Builder::new()
        .name("gemscope-dialog".into())
        .spawn(move || {
            let _ = tx.send(run(purpose, start));
            if let Some(r) = repaint {
                r();
            }
        });
    if spawned.is_err() {
        let _ = failed.send(Answer::Unavailable);
    }
    Asked {
        purpose,
        answer: rx,
    }
}

/// The answer, once there is one.
pub fn poll(asked: &Asked) -> Option<Answer> {
    match asked.answer.try_recv() {
        Ok(a) => Some(a),
        Err(mpsc::TryRecvError::Empty) => None,
        Err(mpsc::TryRecvError::Disconnected) => Some(Answer::Unavailable),
    }
}

fn run(purpose: Purpose, start: Option<PathBuf>) -> Answer {
    let before = DIALOG_ERRORS.load(Ordering::SeqCst);
    let mut d = rfd::AsyncFileDialog::new();
    if let Some(s) = &start {
        let dir = if s.is_dir() {
            Some(s.as_path())
        } else {
            s.parent().filter(|p| p.is_dir())
        };
        if let Some(dir) = dir {
            d = d.set_directory(dir);
        }
    }
    let name = start
        .as_ref()
        .filter(|s| !s.is_dir())
        .and_then(|s| s.file_name())
        .map(|n| n.to_string_lossy().into_owned());
    let chosen = match purpose {
        Purpose::Open => pollster::block_on(
            d.set_title("Open — gemscope")
                .add_filter(
                    "Scenes, designs, meshes, gemscope images",
                    &["toml", "asc", "obj", "png", "exr"],
                )
                .add_filter("All files", &["*"])
                .pick_file(),
        ),
        Purpose::SaveScene => pollster::block_on(
            d.set_title("Save scene — gemscope")
                .add_filter("Scene (TOML)", &["toml"])
                .set_file_name(name.unwrap_or_else(|| "scene.toml".into()))
                .save_file(),
        ),
        Purpose::ExportPath => pollster::block_on(
            d.set_title("Export image — gemscope")
                .add_filter("PNG", &["png"])
                .add_filter("OpenEXR (linear, with Stokes layers)", &["exr"])
                .set_file_name(name.unwrap_or_else(|| "gemscope.png".into()))
                .save_file(),
        ),
    };
    match chosen {
        Some(h) => Answer::Chosen(h.path().to_path_buf()),
        None if DIALOG_ERRORS.load(Ordering::SeqCst) != before => Answer::Unavailable,
        None => Answer::Cancelled,
    }
}
