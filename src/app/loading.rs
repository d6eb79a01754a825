//! Opening a file in the background. Reading, checking and building a scene takes seconds to
//! minutes for a large mesh (parsing, welding, repair, the BVH), so it runs on its own thread
//! while the current scene keeps rendering; the status line shows the stage and the time
//! taken, with Cancel. The parsers cannot stop mid-file: Cancel takes effect at the next
//! stage, and whatever the thread finishes is dropped.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU8, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Instant;

use crate::scene::{Scene, SceneDesc, load_desc};

/// What a finished load hands back: the description and its built scene, or why not.
pub type Loaded = Result<(SceneDesc, Scene), String>;

/// A file being opened.
pub struct Loading {
    pub path: PathBuf,
    pub started: Instant,
    stage: Arc<AtomicU8>,
    cancel: Arc<AtomicBool>,
    result: Arc<Mutex<Option<Loaded>>>,
    thread: Option<std::thread::JoinHandle<()>>,
}

/// The error of a cancelled load.
pub const CANCELLED: &str = "cancelled";

const READING: u8 = 0;
const BUILDING: u8 = 1;
const DONE: u8 = 2;

impl Loading {
    /// Starts reading `path`, to be rendered to fill `shown_box` ([`super::screen`]); `done`
    /// is called from the loading thread when it has finished.
    pub fn start(
        path: &Path,
        done: Option<Arc<dyn Fn() + Send + Sync>>,
        shown_box: Option<[f32; 2]>,
    ) -> Self {
        let stage = Arc::new(AtomicU8::new(READING));
        let cancel = Arc::new(AtomicBool::new(false));
        let result = Arc::new(Mutex::new(None));
        let (s, c, r, p) = (
            Arc::clone(&stage),
            Arc::clone(&cancel),
            Arc::clone(&result),
            path.to_path_buf(),
        );
        let thread = std::thread::Builder::new()
            .name("gemscope-open".into())
            .spawn(move || {
                let loaded = load(&p, &s, &c, shown_box);
                s.store(DONE, Ordering::SeqCst);
                *super::lock_ignoring_poison(&r) = Some(loaded);
                if let Some(done) = done {
                    done();
                }
            })
            .ok();
        if thread.is_none() {
            *super::lock_ignoring_poison(&result) = Some(Err("cannot start a thread".into()));
        }
        Self {
            path: path.to_path_buf(),
            started: Instant::now(),
            stage,
            cancel,
            result,
            thread,
        }
    }

    /// What the thread is doing, for the status line.
    pub fn stage(&self) -> &'static str {
        match self.stage.load(Ordering::SeqCst) {
            READING => "reading",
            BUILDING => "building the scene",
            _ => "done",
        }
    }

    /// Asks the load to stop; its result will be dropped.
    pub fn cancel(&self) {
        self.cancel.store(true, Ordering::SeqCst);
    }

    /// The result, once the thread has finished; "cancelled" after [`Loading::cancel`],
    /// whatever the thread managed.
    pub fn take(&self) -> Option<Loaded> {
        let done = super::lock_ignoring_poison(&self.result).take()?;
        if self.cancel.load(Ordering::SeqCst) {
            return Some(Err(CANCELLED.into()));
        }
        Some(done)
    }

    /// Blocks until the thread has finished (tests, and a viewer closing).
    pub fn wait(&mut self) {
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

fn load(path: &Path, stage: &AtomicU8, cancel: &AtomicBool, shown_box: Option<[f32; 2]>) -> Loaded {
    let cancelled = || Err(CANCELLED.to_string());
    let mut desc = load_desc(path, &[]).map_err(|e| e.to_string())?;
    // As the viewer shows it (a polariscope's analyzer in the description), so that the
    // scene built here is the one a restart would build.
    crate::scene::instruments::explicit_analyzer(&mut desc);
    if cancel.load(Ordering::SeqCst) {
        return cancelled();
    }
    stage.store(BUILDING, Ordering::SeqCst);
    let scene = Scene::build(&super::screen::screen_desc(&desc, shown_box))?;
    if cancel.load(Ordering::SeqCst) {
        return cancelled();
    }
    Ok((desc, scene))
}
