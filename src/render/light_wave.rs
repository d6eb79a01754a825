//! The light-traced caustics of one wave ([`crate::integrator::caustics`]): light paths
//! numbered in sample order, their splats added in that order, so that any split into waves
//! and any thread count give the same bits.

use rayon::prelude::*;

use crate::integrator::PathStats;
use crate::integrator::caustics::{self, Splat};
use crate::scene::Scene;

/// Light paths per task of a wave: enough to outweigh a task's overhead, few enough that a
/// restart cancels within a few milliseconds.
const LIGHT_CHUNK: u64 = 4096;

/// The light paths of nominal samples `first .. first + count`
/// ([`caustics::paths_per_sample`] each, numbered in sample order), their splats added to a
/// copy of `sums` in that order: so any split into waves and any thread count give the same
/// bits, and a wave holds one sample's splats at a time (the copy, 32 bytes a pixel, is what
/// keeps a cancelled wave from changing the film). Returns the new sums, the paths traced and
/// their counters; `Ok(None)` where the scene traces no caustics, `Err` if `cancelled` turned
/// true.
#[allow(clippy::type_complexity)]
pub(super) fn light_wave(
    scene: &Scene,
    sums: &[[f64; 4]],
    first: u32,
    count: u32,
    cancelled: &(dyn Fn() -> bool + Sync),
) -> Result<Option<(Vec<[f64; 4]>, u64, PathStats)>, ()> {
    let Some(emitters) = caustics::Emitters::new(scene) else {
        return Ok(None);
    };
    let pixels = scene.width as usize * scene.height as usize;
    let per_sample = caustics::paths_per_sample(pixels as u64);
    let mut out = sums.to_vec();
    out.resize(pixels, [0.0; 4]);
    let mut stats = PathStats::default();
    for s in first..first + count {
        let (start, end) = (u64::from(s) * per_sample, u64::from(s + 1) * per_sample);
        let chunks: Vec<u64> = (start..end).step_by(LIGHT_CHUNK as usize).collect();
        let done: Vec<Option<(Vec<Splat>, PathStats)>> = chunks
            .par_iter()
            .map(|&c| {
                if cancelled() {
                    return None;
                }
                let mut splats = Vec::new();
                let mut st = PathStats::default();
                for index in c..(c + LIGHT_CHUNK).min(end) {
                    caustics::light_path(scene, &emitters, index, &mut splats, &mut st);
                }
                Some((splats, st))
            })
            .collect();
        for d in done {
            let (splats, st) = d.ok_or(())?;
            stats += st;
            for sp in splats {
                let c = &mut out[sp.pixel as usize];
                for (a, b) in c.iter_mut().zip(sp.rgb) {
                    *a += b;
                }
                c[3] += crate::spectrum::colour::luminance(sp.rgb).powi(2);
            }
        }
    }
    Ok(Some((out, u64::from(count) * per_sample, stats)))
}
