//! The progressive render session: a coordinator thread, its own rayon pool, a generation
//! counter, and a latest-wins snapshot.
//!
//! `restart` bumps the generation; workers check it between tiles, so stale work stops
//! within one tile and is dropped, never finished. After a restart the session first shows a
//! preview ladder (one sample per 8×8, then 4×4 block), then full-resolution waves whose sample
//! count doubles up to a cap. Each finished step replaces the snapshot and calls `notify`
//! (the viewer passes `request_repaint`; the session knows nothing about the UI).

use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use super::denoise;
use super::film::{self, Film};
use super::progressive::{self, Budget};
use crate::integrator::PathStats;
use crate::scene::Scene;

/// What the viewer shows: mean linear radiance and how it was obtained.
#[derive(Clone, Debug)]
pub struct Snapshot {
    pub generation: u64,
    pub scene: Arc<Scene>,
    pub width: u32,
    pub height: u32,
    /// Samples per pixel of the full-resolution film; 0 while only a preview exists.
    pub spp: u32,
    /// Block size of a preview (1 for the full-resolution film).
    pub block: u32,
    /// Mean Stokes vectors per pixel and channel (see [`film::PixelStokes`]).
    pub stokes: Arc<Vec<film::PixelStokes>>,
    /// The denoised view of `stokes` ([`super::denoise`]), while it differs from the raw
    /// image and the session denoises; None for previews.
    pub denoised: Option<Arc<Vec<film::PixelStokes>>>,
    /// Mean path statistics per pixel (see [`film::PixelPaths`]), same order.
    pub path_stats: Arc<Vec<film::PixelPaths>>,
    /// Time since the restart.
    pub elapsed: Duration,
    pub paths: u64,
    pub segments: u64,
    pub bad_samples: u64,
}

#[derive(Clone, Debug)]
pub struct SessionOptions {
    pub threads: usize,
    /// Largest number of samples per pixel in one wave.
    pub wave_cap: u32,
    /// Preview block sizes shown before the first full pass, coarse first.
    pub ladder: Vec<u32>,
    /// Whether snapshots carry the denoised view as well as the raw image.
    pub denoise: bool,
}

impl Snapshot {
    /// Linear colour through the camera polarizer, if any.
    pub fn colour(&self, polarizer_deg: Option<f64>) -> Vec<[f32; 3]> {
        super::output::colour(&self.stokes, polarizer_deg)
    }

    /// The Stokes image to show: the denoised view if asked for and there is one, else raw.
    pub fn shown_stokes(&self, denoised: bool) -> &Arc<Vec<film::PixelStokes>> {
        match &self.denoised {
            Some(d) if denoised => d,
            _ => &self.stokes,
        }
    }

    /// Whether [`Snapshot::shown_stokes`]`(true)` is a denoised view.
    pub fn has_denoised(&self) -> bool {
        self.denoised.is_some()
    }
}

impl Default for SessionOptions {
    fn default() -> Self {
        Self {
            threads: std::thread::available_parallelism().map_or(2, |n| n.get()),
            wave_cap: 4,
            ladder: vec![8, 4],
            denoise: true,
        }
    }
}

struct Request {
    scene: Arc<Scene>,
    generation: u64,
    stop: bool,
    paused: bool,
}

struct Shared {
    generation: AtomicU64,
    request: Mutex<Request>,
    wake: Condvar,
    snapshot: Mutex<Option<Arc<Snapshot>>>,
    notify: Box<dyn Fn() + Send + Sync>,
    live_workers: AtomicUsize,
    stopping: AtomicBool,
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    // A worker that panicked must not take the UI down with a poisoned lock.
    m.lock().unwrap_or_else(|e| e.into_inner())
}

pub struct RenderSession {
    shared: Arc<Shared>,
    coordinator: Option<JoinHandle<()>>,
}

impl RenderSession {
    pub fn new(
        scene: Arc<Scene>,
        options: SessionOptions,
        notify: Box<dyn Fn() + Send + Sync>,
    ) -> Self {
        let shared = Arc::new(Shared {
            generation: AtomicU64::new(1),
            request: Mutex::new(Request {
                scene,
                generation: 1,
                stop: false,
                paused: false,
            }),
            wake: Condvar::new(),
            snapshot: Mutex::new(None),
            notify,
            live_workers: AtomicUsize::new(0),
            stopping: AtomicBool::new(false),
        });
        let worker_count = Arc::clone(&shared);
        let exit_count = Arc::clone(&shared);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(options.threads.max(1))
            .thread_name(|i| format!("gemscope-render-{i}"))
            .start_handler(move |_| {
                worker_count.live_workers.fetch_add(1, Ordering::SeqCst);
            })
            .exit_handler(move |_| {
                exit_count.live_workers.fetch_sub(1, Ordering::SeqCst);
            })
            .build();
        let s = Arc::clone(&shared);
        let coordinator = std::thread::Builder::new()
            .name("gemscope-session".into())
            .spawn(move || match pool {
                Ok(pool) => coordinate(&s, &pool, &options),
                Err(e) => log::error!("cannot start render threads: {e}"),
            })
            .ok();
        Self {
            shared,
            coordinator,
        }
    }

    /// Starts over on a new scene; returns the new generation.
    pub fn restart(&self, scene: Arc<Scene>) -> u64 {
        let mut req = lock(&self.shared.request);
        req.generation += 1;
        req.scene = scene;
        self.shared
            .generation
            .store(req.generation, Ordering::SeqCst);
        self.shared.wake.notify_all();
        req.generation
    }

    pub fn generation(&self) -> u64 {
        self.shared.generation.load(Ordering::SeqCst)
    }

    /// Pauses between waves (a minimised window); the current wave finishes first.
    pub fn set_paused(&self, paused: bool) {
        let mut req = lock(&self.shared.request);
        req.paused = paused;
        self.shared.wake.notify_all();
    }

    /// The newest snapshot of the newest generation, if any.
    pub fn latest(&self) -> Option<Arc<Snapshot>> {
        lock(&self.shared.snapshot).clone()
    }

    /// Render worker threads currently alive (for tests of `stop`).
    pub fn live_workers(&self) -> usize {
        self.shared.live_workers.load(Ordering::SeqCst)
    }

    /// Stops rendering and joins the coordinator and every worker thread. Returns the number
    /// of render threads still alive afterwards (0 unless one hung for over 10 s).
    pub fn stop(mut self) -> usize {
        self.shutdown();
        self.live_workers()
    }

    fn shutdown(&mut self) {
        {
            let mut req = lock(&self.shared.request);
            req.stop = true;
            self.shared.stopping.store(true, Ordering::SeqCst);
            self.shared.generation.fetch_add(1, Ordering::SeqCst);
            self.shared.wake.notify_all();
        }
        if let Some(h) = self.coordinator.take() {
            let _ = h.join();
        }
        // The pool was dropped with the coordinator; rayon ends its threads asynchronously.
        let deadline = Instant::now() + Duration::from_secs(10);
        while self.shared.live_workers.load(Ordering::SeqCst) > 0 && Instant::now() < deadline {
            std::thread::sleep(Duration::from_millis(1));
        }
    }
}

impl Drop for RenderSession {
    fn drop(&mut self) {
        if self.coordinator.is_some() {
            self.shutdown();
        }
    }
}

/// What a snapshot of `film` shows: its means, and its denoised view when there is a
/// `denoiser` and the view still differs from the raw image; none if `cancelled` says so
/// while its guides are traced.
fn wave_image(
    film: &Film,
    scene: &Scene,
    denoiser: Option<&mut denoise::Denoiser>,
    pool: &rayon::ThreadPool,
    cancelled: &(dyn Fn() -> bool + Sync),
) -> (film::Image, Option<Vec<film::PixelStokes>>) {
    pool.install(|| {
        let image = (film.mean(), film.mean_paths());
        let denoised = denoiser
            .filter(|_| denoise::applies(scene) && denoise::is_active(scene, film.spp))
            .and_then(|d| d.view_unless(scene, film, &image.0, cancelled));
        (image, denoised)
    })
}

fn coordinate(shared: &Shared, pool: &rayon::ThreadPool, options: &SessionOptions) {
    let mut finished = 0u64;
    // The last generation's film, whose buffers the next one reuses (`Film::recycle`).
    let mut last: Option<Film> = None;
    // The guides are traced at the first wave that is denoised, and kept across restarts
    // that leave them unchanged (`denoise::Denoiser`).
    let mut denoiser = denoise::Denoiser::default();
    loop {
        let (scene, generation) = {
            let mut req = lock(&shared.request);
            loop {
                if req.stop {
                    return;
                }
                if req.generation != finished {
                    break (Arc::clone(&req.scene), req.generation);
                }
                req = shared.wake.wait(req).unwrap_or_else(|e| e.into_inner());
            }
        };
        let cancelled = || shared.generation.load(Ordering::SeqCst) != generation;
        let start = Instant::now();
        let mut preview_stats = PathStats::default();
        let publish = |spp: u32,
                       block: u32,
                       image: film::Image,
                       denoised: Option<Vec<film::PixelStokes>>,
                       stats: PathStats,
                       bad: u64| {
            // Checked under the request lock, so no snapshot of a stale generation can land
            // after `restart` returned.
            let req = lock(&shared.request);
            if req.generation != generation {
                return;
            }
            *lock(&shared.snapshot) = Some(Arc::new(Snapshot {
                generation,
                scene: Arc::clone(&scene),
                width: scene.width,
                height: scene.height,
                spp,
                block,
                stokes: Arc::new(image.0),
                denoised: denoised.map(Arc::new),
                path_stats: Arc::new(image.1),
                elapsed: start.elapsed(),
                paths: stats.paths,
                segments: stats.segments,
                bad_samples: bad,
            }));
            drop(req);
            (shared.notify)();
        };
        for &block in &options.ladder {
            if cancelled() {
                break;
            }
            let image = pool.install(|| film::preview(&scene, block.max(2), &mut preview_stats));
            publish(0, block, image, None, preview_stats, 0);
        }
        let mut film = match last.take() {
            Some(f) => f.recycle(scene.width, scene.height),
            None => Film::new(scene.width, scene.height),
        };
        let wait_while_paused = || {
            let req = lock(&shared.request);
            let still = |r: &mut Request| r.paused && !r.stop && r.generation == generation;
            drop(
                shared
                    .wake
                    .wait_while(req, still)
                    .unwrap_or_else(|e| e.into_inner()),
            );
        };
        let target = scene.desc.render.spp;
        wait_while_paused();
        progressive::render(
            &scene,
            &mut film,
            Budget::Samples(target),
            options.wave_cap,
            pool,
            &cancelled,
            |film| {
                let mut stats = film.stats.paths;
                stats += preview_stats;
                let denoiser = options.denoise.then_some(&mut denoiser);
                let (image, denoised) = wave_image(film, &scene, denoiser, pool, &cancelled);
                publish(film.spp, 1, image, denoised, stats, film.stats.bad_samples);
                // A paused session (a minimised window) waits between waves.
                if film.spp < target {
                    wait_while_paused();
                }
            },
        );
        if !cancelled() {
            finished = generation;
            // Done and waiting for the next change: its first pass needs one film's worth.
            film.shed_spares();
        }
        last = Some(film);
        if shared.stopping.load(Ordering::SeqCst) {
            return;
        }
    }
}
