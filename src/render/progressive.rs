//! The one progressive-render loop: a film gains waves of samples until a budget is met or
//! the caller cancels. The viewer's session, offline exports, the CLI and the accuracy tools
//! all render through [`render`], so the same scene, seed and sample count give the same
//! pixels everywhere.
//!
//! Waves follow the viewer's schedule ([`film::wave_size`]: 1, 1, 2, 2, 2, 4 … samples per pixel,
//! at most `wave_cap`). The film adds samples in order whatever the wave sizes
//! (`Film::add_wave`), so the schedule changes when pixels appear, never their values.

use std::time::{Duration, Instant};

use super::film::{self, Film};
use crate::scene::Scene;

/// How far a progressive render goes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Budget {
    /// Until the film holds this many samples per pixel.
    Samples(u32),
    /// Until this much time has passed since the call, and at least one sample per pixel.
    Time(Duration),
}

/// Largest wave of the viewer's schedule: small enough that a restart is seen within one
/// wave, large enough that a wave's fixed costs (the means, a snapshot) stay small.
pub const WAVE_CAP: u32 = 4;

/// How a render ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ended {
    /// The budget was met.
    Done,
    /// `cancelled` turned true; the film keeps every wave that finished before it.
    Cancelled,
}

/// Renders `scene` onto `film` (fresh, recycled or already partly rendered) on `pool`, wave by
/// wave, until `budget` is met or `cancelled` returns true. After each finished wave,
/// `on_wave` sees the film (progress bars, snapshots, checkpoints).
pub fn render(
    scene: &Scene,
    film: &mut Film,
    budget: Budget,
    wave_cap: u32,
    pool: &rayon::ThreadPool,
    cancelled: &(dyn Fn() -> bool + Sync),
    mut on_wave: impl FnMut(&Film),
) -> Ended {
    let start = Instant::now();
    loop {
        let target = match budget {
            Budget::Samples(n) => n,
            Budget::Time(limit) if film.spp > 0 && start.elapsed() >= limit => film.spp,
            Budget::Time(_) => u32::MAX,
        };
        if film.spp >= target {
            return Ended::Done;
        }
        if cancelled() {
            return Ended::Cancelled;
        }
        let n = film::wave_size(film.spp, target, wave_cap);
        if !pool.install(|| film.add_wave(scene, n, cancelled)) {
            return Ended::Cancelled;
        }
        on_wave(film);
    }
}

/// A fresh film of `scene` rendered to `spp` samples per pixel with the viewer's schedule:
/// the pixels the viewer shows after the same number of samples.
pub fn render_film(scene: &Scene, spp: u32, pool: &rayon::ThreadPool) -> Film {
    let mut film = Film::new(scene.width, scene.height);
    render(
        scene,
        &mut film,
        Budget::Samples(spp),
        WAVE_CAP,
        pool,
        &|| false,
        |_| {},
    );
    film
}
