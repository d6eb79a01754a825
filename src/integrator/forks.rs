//! The sub-paths of one camera path that wait while the path before them is followed
//! ([`Forks`]), each a [`Walk`]: its wavelengths parted at its first dispersive refraction,
//! each resuming at the facet where it parted (docs/physics.md §13), and the reflection of
//! the camera's first facet, followed beside its refraction (§14). (A way out of a stone
//! split off inside it, §15, is followed at once, not kept here.)

use super::{CHANNELS, Channels, PathState, Transport};
use crate::geometry::{Ray, ShapeHit};

/// A camera path from segment `depth` on, or one of its wavelength sub-paths from the event
/// where it parted ([`Forks`]), whose facet `hit` it meets again at its own wavelength.
pub(super) struct Walk<T> {
    pub depth: u32,
    pub ray: Ray,
    pub hit: Option<(usize, ShapeHit)>,
    pub beta: T,
    pub path: PathState,
    pub channels: Channels,
}

/// The wavelength sub-paths of one camera path. At its first dispersive refraction the
/// path's wavelengths part; pbrt-v4 keeps the hero alone, ×4 (`TerminateSecondary`), so a
/// dispersive stone is seen at one wavelength per path, and its colour noise is that of a
/// one-sample spectral estimate. Here `paths` of the four wavelengths go on, each as the
/// hero of its own sub-path (the same path up to that event, then its own refraction and
/// branch choices), ×4/`paths`. Each of the four wavelengths is uniform on the spectrum on
/// its own (Wilkie et al., CGF 33(4) 2014), so any fixed set of them, so weighted, is an
/// unbiased estimate (docs/physics.md §13).
pub(super) struct Forks<T> {
    /// How many wavelengths go on past a dispersive refraction (1–4; 1 is pbrt's rule).
    paths: usize,
    /// The segment the walk being followed is on.
    pub depth: u32,
    waiting: [Option<Walk<T>>; WAITING],
}

/// Sub-paths one camera path can ever make: a walk parts at most once (a parted sub-path
/// carries one wavelength), and only the path itself and its first facet's reflection can
/// part (the reflection is split off once, from the path itself): 1 + 2 × 3.
const WAITING: usize = 1 + 2 * (CHANNELS - 1);

impl<T: Transport> Forks<T> {
    pub fn new(paths: u32) -> Self {
        Self {
            paths: (paths as usize).clamp(1, CHANNELS),
            depth: 0,
            waiting: std::array::from_fn(|_| None),
        }
    }

    /// Parts the path, about to refract at stone `g`'s facet `hit` along `ray` with throughput
    /// `beta` and state `path` (its secondaries ended, its event count from before this
    /// event): the sub-paths of the other kept wavelengths wait; returns the hero's weight.
    pub fn part(
        &mut self,
        beta: &T,
        path: &PathState,
        channels: &Channels,
        ray: &Ray,
        hit: (usize, ShapeHit),
    ) -> f64 {
        let weight = CHANNELS as f64 / self.paths as f64;
        for j in 1..self.paths {
            let c = j * CHANNELS / self.paths;
            let mut beta = beta.clone();
            beta.keep_channel(c, weight);
            self.push(Walk {
                depth: self.depth,
                ray: *ray,
                hit: Some(hit),
                beta,
                path: path.clone(),
                channels: Channels(channels.0.map(|s| s.rotated(c))),
            });
        }
        weight
    }

    /// A sub-path to follow once the walk being followed ends. There is always room
    /// ([`WAITING`] counts every sub-path a camera path can make).
    pub fn push(&mut self, walk: Walk<T>) {
        let free = self.waiting.iter_mut().find(|w| w.is_none());
        debug_assert!(free.is_some(), "more sub-paths than a camera path can make");
        if let Some(slot) = free {
            *slot = Some(walk);
        }
    }

    pub fn pop(&mut self) -> Option<Walk<T>> {
        // Found first, then taken: `take` on every empty slot would copy each slot's whole
        // kilobyte out and back.
        self.waiting.iter_mut().find(|w| w.is_some())?.take()
    }
}
