//! Offline exports that run beside the viewer: one still at a chosen size and sample count,
//! or a numbered PNG sequence of a turntable or a rock. A job renders on its own thread and
//! rayon pool, reports progress through an atomic, stops within one tile when cancelled, and
//! writes each file atomically, so a cancelled or failed job never leaves half a file (a
//! sequence keeps the frames finished before it stopped, and says which).

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::thread::JoinHandle;

use super::film::Film;
use super::output::{self, PngDepth};
use super::progressive::{self, Budget, Ended};
use crate::scene::instruments::{Motion, sequence_frame};
use crate::scene::{Scene, SceneDesc};

/// What to export.
#[derive(Clone, Debug)]
pub enum ExportJob {
    /// The scene at `width`×`height` and `spp`, saved to `path` (PNG or EXR by extension).
    Still {
        desc: SceneDesc,
        width: u32,
        height: u32,
        spp: u32,
        path: PathBuf,
        png_depth: PngDepth,
    },
    /// `frames` PNGs `frame_0000.png`… in `dir`, the stones turned or rocked frame by frame.
    /// With `shard = Some((i, n))` only the i-th of n contiguous slices of the frames
    /// (1-based, see [`shard_frames`]): each frame depends on its number alone, so the slices
    /// of n machines are the frames of one run.
    Sequence {
        desc: SceneDesc,
        motion: Motion,
        frames: u32,
        spp: u32,
        dir: PathBuf,
        png_depth: PngDepth,
        shard: Option<(u32, u32)>,
    },
}

/// A running export.
pub struct Export {
    /// Samples done and samples to do, over all frames.
    done: Arc<AtomicU64>,
    total: u64,
    cancel: Arc<AtomicBool>,
    handle: Option<JoinHandle<Finished>>,
}

/// The files written, and why the job stopped early (None: it finished).
type Finished = (Vec<PathBuf>, Option<String>);

/// How a finished export ended; each variant lists the files written, every one complete.
#[derive(Debug, PartialEq)]
pub enum Outcome {
    Saved(Vec<PathBuf>),
    Cancelled(Vec<PathBuf>),
    Failed(String, Vec<PathBuf>),
}

impl Export {
    /// Validates the job (every frame's scene must build) and starts it on `threads` threads.
    pub fn start(job: ExportJob, threads: usize) -> Result<Self, String> {
        let plan = plan(&job)?;
        let total = plan.iter().map(|(s, _)| s.desc.render.spp as u64).sum();
        let done = Arc::new(AtomicU64::new(0));
        let cancel = Arc::new(AtomicBool::new(false));
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads.max(1))
            .thread_name(|i| format!("gemscope-export-{i}"))
            .build()
            .map_err(|e| format!("cannot start export threads: {e}"))?;
        let png_depth = match &job {
            ExportJob::Still { png_depth, .. } | ExportJob::Sequence { png_depth, .. } => {
                *png_depth
            }
        };
        let (d, c) = (Arc::clone(&done), Arc::clone(&cancel));
        let handle = std::thread::Builder::new()
            .name("gemscope-export".into())
            .spawn(move || run(plan, png_depth, &pool, &d, &c))
            .map_err(|e| format!("cannot start the export: {e}"))?;
        Ok(Self {
            done,
            total,
            cancel,
            handle: Some(handle),
        })
    }

    /// Fraction done, 0 to 1.
    pub fn progress(&self) -> f32 {
        (self.done.load(Ordering::Relaxed) as f64 / self.total.max(1) as f64) as f32
    }

    /// Asks the job to stop; it does within one tile.
    pub fn cancel(&self) {
        self.cancel.store(true, Ordering::SeqCst);
    }

    pub fn is_finished(&self) -> bool {
        self.handle.as_ref().is_none_or(JoinHandle::is_finished)
    }

    /// Waits for the job and says how it ended.
    pub fn wait(mut self) -> Outcome {
        let cancelled = self.cancel.load(Ordering::SeqCst);
        match self.handle.take().map(JoinHandle::join) {
            Some(Ok((paths, None))) => Outcome::Saved(paths),
            Some(Ok((paths, Some(_)))) if cancelled => Outcome::Cancelled(paths),
            Some(Ok((paths, Some(e)))) => Outcome::Failed(e, paths),
            Some(Err(_)) => Outcome::Failed("the export thread panicked".into(), Vec::new()),
            None => Outcome::Cancelled(Vec::new()),
        }
    }
}

impl Drop for Export {
    fn drop(&mut self) {
        self.cancel();
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
    }
}

/// Every frame's scene and file, built up front so a bad job fails before any work.
fn plan(job: &ExportJob) -> Result<Vec<(Scene, PathBuf)>, String> {
    match job {
        ExportJob::Still {
            desc,
            width,
            height,
            spp,
            path,
            ..
        } => {
            let mut d = desc.clone();
            d.render.width = *width;
            d.render.height = *height;
            d.render.spp = *spp;
            Ok(vec![(Scene::build(&d)?, path.clone())])
        }
        ExportJob::Sequence {
            desc,
            motion,
            frames,
            spp,
            dir,
            shard,
            ..
        } => {
            if *frames == 0 || *frames > 10_000 {
                return Err("frames must be 1 to 10000".into());
            }
            let range = match shard {
                Some((i, n)) => shard_frames(*frames, *i, *n)?,
                None => 0..*frames,
            };
            std::fs::create_dir_all(dir)
                .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
            // Before any frame is rendered, as for a still's path.
            crate::io::check_writable(&frame_path(dir, range.start)).map_err(|e| e.to_string())?;
            range
                .map(|k| {
                    let mut d = sequence_frame(desc, *motion, k, *frames);
                    d.render.spp = *spp;
                    Ok((Scene::build(&d)?, frame_path(dir, k)))
                })
                .collect()
        }
    }
}

/// The frames of shard `i` of `n` (1-based): the i-th of n contiguous slices of `0..frames`,
/// as even as whole frames allow; together the n slices are every frame once.
pub fn shard_frames(frames: u32, i: u32, n: u32) -> Result<std::ops::Range<u32>, String> {
    if n == 0 || i == 0 || i > n || n > frames {
        return Err(format!(
            "shard {i}/{n}: need 1 ≤ I ≤ N ≤ the {frames} frames"
        ));
    }
    let at = |k: u32| (u64::from(frames) * u64::from(k) / u64::from(n)) as u32;
    Ok(at(i - 1)..at(i))
}

/// `dir/frame_0007.png`.
pub fn frame_path(dir: &Path, k: u32) -> PathBuf {
    dir.join(format!("frame_{k:04}.png"))
}

fn run(
    plan: Vec<(Scene, PathBuf)>,
    png_depth: PngDepth,
    pool: &rayon::ThreadPool,
    done: &AtomicU64,
    cancel: &AtomicBool,
) -> Finished {
    let cancelled = || cancel.load(Ordering::Relaxed);
    let mut saved = Vec::new();
    let mut last: Option<Film> = None;
    for (scene, path) in plan {
        let target = scene.desc.render.spp;
        let mut f = match last.take() {
            Some(l) => l.recycle(scene.width, scene.height),
            None => Film::new(scene.width, scene.height),
        };
        let mut counted = f.spp;
        let ended = progressive::render(
            &scene,
            &mut f,
            Budget::Samples(target),
            progressive::WAVE_CAP,
            pool,
            &cancelled,
            |f| {
                done.fetch_add(u64::from(f.spp - counted), Ordering::Relaxed);
                counted = f.spp;
            },
        );
        if ended == Ended::Cancelled {
            return (saved, Some("cancelled".into()));
        }
        let stokes = pool.install(|| f.mean());
        let written = output::save_image(
            &path,
            f.width,
            f.height,
            &output::colour(&stokes, scene.analyzer_deg),
            Some(&stokes),
            output::Display::of(&scene.desc.render),
            png_depth,
            &output::png_metadata(&scene.desc, f.spp),
        );
        if let Err(e) = written {
            return (saved, Some(format!("{}: {e}", path.display())));
        }
        saved.push(path);
        last = Some(f);
    }
    (saved, None)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::default_desc;

    fn small() -> SceneDesc {
        let mut d = default_desc();
        d.render.width = 16;
        d.render.height = 12;
        d
    }

    #[test]
    fn a_still_is_saved_at_the_size_asked_for() {
        let dir = tempfile::tempdir().expect("tmp");
        let path = dir.path().join("still.png");
        let job = ExportJob::Still {
            desc: small(),
            width: 20,
            height: 10,
            spp: 2,
            path: path.clone(),
            png_depth: PngDepth::Eight,
        };
        let e = Export::start(job, 2).expect("start");
        assert_eq!(e.wait(), Outcome::Saved(vec![path.clone()]));
        let img = image::open(&path).expect("decodes");
        assert_eq!((img.width(), img.height()), (20, 10));
    }

    #[test]
    fn a_sequence_numbers_its_frames_and_each_differs() {
        let dir = tempfile::tempdir().expect("tmp");
        for motion in [Motion::Turntable, Motion::Rock] {
            let sub = dir.path().join(format!("{motion:?}"));
            let job = ExportJob::Sequence {
                desc: small(),
                motion,
                frames: 3,
                spp: 1,
                dir: sub.clone(),
                png_depth: PngDepth::Eight,
                shard: None,
            };
            let Outcome::Saved(paths) = Export::start(job, 2).expect("start").wait() else {
                panic!("not saved")
            };
            assert_eq!(
                paths,
                (0..3).map(|k| frame_path(&sub, k)).collect::<Vec<_>>()
            );
            let px: Vec<Vec<u8>> = paths
                .iter()
                .map(|p| image::open(p).expect("decodes").to_rgb8().into_raw())
                .collect();
            assert_ne!(px[0], px[1], "{motion:?}: the stone moved");
        }
    }

    #[test]
    fn cancelling_stops_without_leaving_a_file() {
        let dir = tempfile::tempdir().expect("tmp");
        let path = dir.path().join("big.exr");
        let job = ExportJob::Still {
            desc: small(),
            width: 400,
            height: 400,
            spp: 100_000,
            path: path.clone(),
            png_depth: PngDepth::Eight,
        };
        let e = Export::start(job, 2).expect("start");
        e.cancel();
        assert_eq!(e.wait(), Outcome::Cancelled(Vec::new()));
        assert!(!path.exists());
        assert_eq!(std::fs::read_dir(dir.path()).expect("dir").count(), 0);
    }

    /// A sequence cancelled after its first frame keeps that frame, whole, and says so.
    #[test]
    fn a_cancelled_sequence_keeps_its_finished_frames() {
        let dir = tempfile::tempdir().expect("tmp");
        let mut desc = small();
        desc.render.width = 64;
        desc.render.height = 64;
        let job = ExportJob::Sequence {
            desc,
            motion: Motion::Turntable,
            frames: 3,
            spp: 64,
            dir: dir.path().to_path_buf(),
            png_depth: PngDepth::Eight,
            shard: None,
        };
        let e = Export::start(job, 2).expect("start");
        let first = frame_path(dir.path(), 0);
        while !first.exists() && !e.is_finished() {
            std::thread::sleep(std::time::Duration::from_millis(1));
        }
        e.cancel();
        let Outcome::Cancelled(paths) = e.wait() else {
            panic!("not cancelled")
        };
        assert!(!paths.is_empty() && paths.len() < 3, "{paths:?}");
        for p in &paths {
            image::open(p).expect("every kept frame decodes");
        }
        let on_disk = std::fs::read_dir(dir.path()).expect("dir").count();
        assert_eq!(on_disk, paths.len(), "no partial or temporary file is left");
    }

    #[test]
    fn a_bad_job_is_refused_before_any_work() {
        let job = ExportJob::Still {
            desc: small(),
            width: 0,
            height: 10,
            spp: 1,
            path: "x.png".into(),
            png_depth: PngDepth::Eight,
        };
        let err = Export::start(job, 1).err().expect("refused");
        assert!(err.contains("render.width"), "{err}");
    }
}
