//! A camera path's wavelengths parted at its first dispersive refraction: the sub-paths that
//! wait while the path before them is followed ([`Forks`]), each a [`Walk`] that resumes
//! at the facet where it parted (docs/physics.md §13).

use glam::DVec3;

use super::{CHANNELS, Channels, PathState, Transport};
use crate::geometry::Ray;

/// A camera path from segment `depth` on, or one of its wavelength sub-paths from the event
/// where it parted ([`Forks`]), whose facet `hit` it meets again at its own wavelength.
pub(super) struct Walk<T> {
    pub depth: u32,
    pub ray: Ray,
    pub hit: Option<(usize, f64, DVec3)>,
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
    waiting: [Option<Walk<T>>; CHANNELS - 1],
}

impl<T: Transport> Forks<T> {
    pub fn new(paths: u32) -> Self {
        Self {
            paths: (paths as usize).clamp(1, CHANNELS),
            depth: 0,
            waiting: [None, None, None],
        }
    }

    /// Parts the path, about to refract at facet (`g`, `t`, `n`) along `ray` with throughput
    /// `beta` and state `path` (its secondaries ended, its event count from before this
    /// event): the sub-paths of the other kept wavelengths wait; returns the hero's weight.
    #[allow(clippy::too_many_arguments)]
    pub fn part(
        &mut self,
        beta: &T,
        path: &PathState,
        channels: &Channels,
        ray: &Ray,
        g: usize,
        t: f64,
        n: DVec3,
    ) -> f64 {
        let weight = CHANNELS as f64 / self.paths as f64;
        for j in 1..self.paths {
            let c = j * CHANNELS / self.paths;
            let mut beta = beta.clone();
            beta.keep_channel(c, weight);
            self.waiting[j - 1] = Some(Walk {
                depth: self.depth,
                ray: *ray,
                hit: Some((g, t, n)),
                beta,
                path: path.clone(),
                channels: Channels(channels.0.map(|s| s.rotated(c))),
            });
        }
        weight
    }

    pub fn pop(&mut self) -> Option<Walk<T>> {
        self.waiting.iter_mut().find_map(Option::take)
    }
}
