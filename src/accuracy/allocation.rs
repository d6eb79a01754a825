//! The most any per-pixel sample allocation could gain on a scene, measured
//! (`gemscope bench SCENE --allocation`): what adaptive sampling can win at best.
//!
//! Why: adaptive sampling moves samples between pixels, and what it can win is fixed by how
//! unevenly the visible noise *per unit of time* is spread. A pixel whose mean of n samples
//! errs visibly by v_i/n (v_i the per-sample visible variance) and whose sample takes c_i,
//! given n_i ∝ √(v_i/c_i) samples (the optimum at a fixed total time; J. Neyman, J. R. Stat.
//! Soc. 97(4):558, 1934; W. G. Cochran, *Sampling Techniques*, 3rd ed., §5.5), reaches the
//! same summed error as equal counts in E[v]·E[c]/E[√(v·c)]² less time (docs/physics.md §10,
//! "Allocation"). Where the noisiest pixels are also the dearest (a stone's long paths), it
//! is near 1 and no allocation pays.
//!
//! Measured, not modelled: two independent passes of `spp` camera samples per pixel, each
//! pixel's samples timed on its thread (c_i, ns), and v_i from the linearised S-CIELAB
//! ΔE2000 of the difference of each pass's two halves ([`metrics::DeltaEField::per_pixel`],
//! the metric the bench measures; the halves are the first and the second half of the
//! pixel's samples, each stratified as the whole is), both averaged over the pixel's 3×3 box.
//! Three figures come of it:
//! - `gain`, the optimum computed from and judged on the same pass: what knowing that pass's
//!   noise would win. Not a strict bound on the true optimum: knowing where a pass's noise
//!   fell overstates it, while a few samples per pixel can miss rare bright ones and
//!   understate it (the diamond's ×1.87 from 8 spp, ×2.05 from 32); it is read where it holds
//!   as the samples grow;
//! - `estimated_gain`, the optimum computed from the second pass and judged on the first:
//!   what an allocation that knew `spp` samples of every pixel beforehand wins (a pilot knows
//!   fewer), with the plan's bounds on the rates;
//! - `plan_gain`, the scene's own adaptive plan, fixed from its pilot render, judged alike.
//!
//! The camera paths alone: light paths (`integrator::caustics`) are traced per nominal sample
//! whatever the allocation, so their time and noise only dilute every figure towards 1. Nor
//! does the measure see what uneven counts cost a wave (tiles of unequal work on few
//! threads): a real render's gain is below these.

use std::time::Instant;

use rayon::prelude::*;
use serde::Serialize;

use super::metrics::{self, DISPLAY_SAMPLES_PER_DEGREE};
use crate::integrator::PathStats;
use crate::render::adaptive::{MAX_RATE, MIN_RATE, PILOT_SPP};
use crate::render::film::{self, PixelStokes};
use crate::render::output::colour;
use crate::render::progressive;
use crate::scene::Scene;
use crate::scene::description::Sampling;

/// What the best per-pixel allocation could gain, the camera paths alone (the light paths,
/// traced per nominal sample whatever the allocation, only dilute it).
#[derive(Clone, Copy, Debug, Serialize)]
pub struct AllocationBound {
    /// Samples per pixel of each of the two passes.
    pub spp: u32,
    /// Time to the same summed visible error, equal counts over the optimum, each pixel's
    /// measured time per sample counted; the optimum judged on the very pass it is computed
    /// from: what knowing that pass's noise would win (see the module doc for how far it
    /// stands for the true optimum).
    pub gain: f64,
    /// The same if every sample cost alike.
    pub gain_equal_cost: f64,
    /// The optimum as the second pass estimates it, judged on the first: what an allocation
    /// that knew `spp` samples of every pixel beforehand would win.
    pub estimated_gain: f64,
    /// What the scene's adaptive plan ([`crate::render::adaptive::Plan`], fixed from its own
    /// pilot render) wins on the same measure at [`PLAN_NOMINAL`] samples per pixel nominal,
    /// the pilot included.
    pub plan_gain: f64,
    /// The mean time of a pixel's sample on one thread, nanoseconds.
    pub nanos_per_sample: f64,
}

/// The nominal sample count at which the plan is judged: about where the bench's scenes
/// reach ΔE < 1.
pub const PLAN_NOMINAL: u32 = 24;

/// The time to the same summed visible error of counts n_i = N·m_i (E[m] = 1) over equal
/// counts: E[v]·E[c] / (E[v/m]·E[m·c]).
pub fn allocation_gain(v: &[f64], c: &[f64], m: &[f64]) -> f64 {
    let n = v.len().max(1) as f64;
    let mean = |f: &dyn Fn(usize) -> f64| (0..v.len()).map(f).sum::<f64>() / n;
    let ev = mean(&|i| v[i]);
    let ec = mean(&|i| c[i]);
    let error = mean(&|i| v[i] / m[i]);
    let time = mean(&|i| m[i] * c[i]);
    if error > 0.0 {
        ev * ec / (error * time)
    } else {
        1.0
    }
}

/// Neyman's gain E[v]·E[c]/E[√(v·c)]² of the optimum allocation over equal counts (1 where
/// nothing is noisy).
pub fn neyman_gain(v: &[f64], c: &[f64]) -> f64 {
    let n = v.len().max(1) as f64;
    let ev = v.iter().sum::<f64>() / n;
    let ec = c.iter().sum::<f64>() / n;
    let esq = v.iter().zip(c).map(|(v, c)| (v * c).sqrt()).sum::<f64>() / n;
    if esq > 0.0 {
        ev * ec / (esq * esq)
    } else {
        1.0
    }
}

/// Each value replaced by the mean of its 3×3 box (clipped at the edges).
fn box3(v: &[f64], width: usize, height: usize) -> Vec<f64> {
    let mut out = vec![0.0; v.len()];
    for y in 0..height {
        for x in 0..width {
            let (mut sum, mut k) = (0.0, 0.0);
            for yy in y.saturating_sub(1)..(y + 2).min(height) {
                for xx in x.saturating_sub(1)..(x + 2).min(width) {
                    sum += v[yy * width + xx];
                    k += 1.0;
                }
            }
            out[y * width + x] = sum / k;
        }
    }
    out
}

/// One pass over every pixel of `scene` (its seed moved by `seed_offset`): per pixel, the
/// camera samples' mean colour in two halves (its first and its second half of samples), and
/// the nanoseconds a sample took there.
struct Pass {
    halves: [Vec<[f32; 3]>; 2],
    nanos: Vec<f64>,
}

fn pass(
    scene: &Scene,
    spp: u32,
    seed_offset: u64,
    pool: &rayon::ThreadPool,
) -> Result<Pass, String> {
    let mut desc = scene.desc.clone();
    desc.render.seed = desc.render.seed.wrapping_add(seed_offset);
    let s = Scene::build(&desc)?;
    let (w, h) = (s.width, s.height);
    let first_half = first_half(spp);
    let pixels: Vec<([PixelStokes; 2], f64)> = pool.install(|| {
        (0..w * h)
            .into_par_iter()
            .map(|i| {
                let (x, y) = (i % w, i / w);
                let mut stats = PathStats::default();
                let mut sums = [[0.0f64; 12]; 2];
                let start = Instant::now();
                for k in 0..spp {
                    let v = film::sample_pixel(&s, x, y, k, &mut stats, true);
                    // As a film does: a sample with a non-finite value adds nothing.
                    if v.iter().flatten().all(|e| e.is_finite()) {
                        let half = &mut sums[usize::from(k >= first_half)];
                        for (sum, e) in half.iter_mut().zip(v.iter().flatten()) {
                            *sum += e;
                        }
                    }
                }
                let nanos = start.elapsed().as_nanos() as f64 / f64::from(spp);
                let mean = |h: &[f64; 12], n: u32| h.map(|v| (v / f64::from(n.max(1))) as f32);
                (
                    [mean(&sums[0], first_half), mean(&sums[1], spp - first_half)],
                    nanos,
                )
            })
            .collect()
    });
    let polarizer = s.desc.camera.polarizer_deg;
    let half = |k: usize| {
        colour(
            &pixels.iter().map(|p| p.0[k]).collect::<Vec<_>>(),
            polarizer,
        )
    };
    Ok(Pass {
        halves: [half(0), half(1)],
        nanos: pixels.iter().map(|p| p.1).collect(),
    })
}

/// How many of `spp` (2 or more) samples make the first half; the rest are the second.
fn first_half(spp: u32) -> u32 {
    spp.div_ceil(2)
}

/// Per pixel, the visible variance of one sample ([`metrics::DeltaEField::per_pixel`] of the
/// two halves' difference, seen at `at`: the camera samples' mean of both passes), averaged
/// over its 3×3 box; and the time of a sample, averaged alike.
fn need_and_cost(
    pass: &Pass,
    at: &metrics::DeltaEField,
    spp: u32,
    (w, h): (usize, usize),
) -> Result<(Vec<f64>, Vec<f64>), String> {
    let q = at
        .per_pixel(&pass.halves[0], &pass.halves[1])
        .map_err(|e| e.to_string())?;
    // Var(A − B) = v·(1/n_A + 1/n_B).
    let first = first_half(spp);
    let spread = 1.0 / f64::from(first) + 1.0 / f64::from(spp - first);
    let v: Vec<f64> = q.iter().map(|q| q / spread).collect();
    Ok((box3(&v, w, h), box3(&pass.nanos, w, h)))
}

/// Measures the bound on `scene`: two independent passes of `spp` samples per pixel, each
/// pixel's samples timed; the scene's adaptive plan from its own pilot render.
pub fn measure(
    scene: &Scene,
    spp: u32,
    pool: &rayon::ThreadPool,
) -> Result<AllocationBound, String> {
    if spp < 2 {
        return Err(format!(
            "the allocation bound needs 2 or more samples per pixel (--spp), not {spp}: one \
             sample's noise is its own value"
        ));
    }
    let (w, h) = (scene.width as usize, scene.height as usize);
    let first = pass(scene, spp, 0, pool)?;
    let second = pass(scene, spp, 1, pool)?;
    let mid: Vec<[f32; 3]> = (0..w * h)
        .map(|i| {
            std::array::from_fn(|k| {
                0.25 * (first.halves[0][i][k]
                    + first.halves[1][i][k]
                    + second.halves[0][i][k]
                    + second.halves[1][i][k])
            })
        })
        .collect();
    let field = metrics::DeltaEField::new(
        &mid,
        w,
        h,
        DISPLAY_SAMPLES_PER_DEGREE,
        scene.desc.render.exposure_ev,
    )
    .map_err(|e| e.to_string())?;
    let (v, c) = need_and_cost(&first, &field, spp, (w, h))?;
    let (v2, c2) = need_and_cost(&second, &field, spp, (w, h))?;
    // The optimum's counts as the second pass estimates them, judged on the first: what an
    // allocation that knew spp samples of every pixel could win.
    let neyman = |v: &[f64], c: &[f64]| -> Vec<f64> {
        let raw: Vec<f64> = v
            .iter()
            .zip(c)
            .map(|(v, c)| (v / c.max(f64::MIN_POSITIVE)).sqrt())
            .collect();
        let mean = raw.iter().sum::<f64>() / raw.len().max(1) as f64;
        raw.iter()
            .map(|r| {
                if mean > 0.0 {
                    (r / mean).clamp(MIN_RATE, MAX_RATE)
                } else {
                    1.0
                }
            })
            .collect()
    };
    let plan = {
        let mut desc = scene.desc.clone();
        desc.render.sampling = Sampling::Adaptive;
        desc.render.seed = desc.render.seed.wrapping_add(2);
        let s = Scene::build(&desc)?;
        progressive::render_film(&s, PILOT_SPP, pool)
    };
    let counts: Vec<f64> = match plan.plan() {
        Some(p) => (0..w * h)
            .map(|i| f64::from(p.count(i, PLAN_NOMINAL)) / f64::from(PLAN_NOMINAL))
            .collect(),
        None => vec![1.0; w * h],
    };
    let mean_count = counts.iter().sum::<f64>() / counts.len().max(1) as f64;
    let counts: Vec<f64> = counts.iter().map(|m| m / mean_count).collect();
    Ok(AllocationBound {
        spp,
        gain: neyman_gain(&v, &c),
        gain_equal_cost: neyman_gain(&v, &vec![1.0; v.len()]),
        estimated_gain: allocation_gain(&v, &c, &neyman(&v2, &c2)),
        plan_gain: allocation_gain(&v, &c, &counts),
        nanos_per_sample: c.iter().sum::<f64>() / c.len().max(1) as f64,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bound_is_one_where_the_need_is_even_or_follows_the_cost() {
        assert!((neyman_gain(&[2.0; 10], &[3.0; 10]) - 1.0).abs() < 1e-12);
        // Noise proportional to cost: every pixel's v/c is the same, nothing to move.
        let c: Vec<f64> = (1..=10).map(f64::from).collect();
        assert!((neyman_gain(&c, &c) - 1.0).abs() < 1e-12);
        assert_eq!(neyman_gain(&[0.0; 4], &[1.0; 4]), 1.0);
    }

    #[test]
    fn the_bound_of_two_regions_is_the_closed_form() {
        // A fifth of the pixels with 16 times the variance, all samples alike:
        // E[v] = 0.2·16 + 0.8 = 4, E[√v] = 0.2·4 + 0.8 = 1.6, gain 4/1.6² = 1.5625.
        let v: Vec<f64> = (0..10).map(|i| if i < 2 { 16.0 } else { 1.0 }).collect();
        assert!((neyman_gain(&v, &[1.0; 10]) - 1.5625).abs() < 1e-12);
        // The same pixels four times as dear: E[c] = 1.6, E[√(vc)] = 0.2·8 + 0.8 = 2.4,
        // gain 4·1.6/2.4² = 1.1111.
        let c: Vec<f64> = (0..10).map(|i| if i < 2 { 4.0 } else { 1.0 }).collect();
        assert!((neyman_gain(&v, &c) - 4.0 * 1.6 / 5.76).abs() < 1e-12);
    }

    #[test]
    fn the_optimum_allocation_reaches_the_bound_and_equal_counts_gain_nothing() {
        let v: Vec<f64> = (0..10).map(|i| if i < 2 { 16.0 } else { 1.0 }).collect();
        let c: Vec<f64> = (0..10).map(|i| if i < 2 { 4.0 } else { 1.0 }).collect();
        assert!((allocation_gain(&v, &c, &[1.0; 10]) - 1.0).abs() < 1e-12);
        // n_i ∝ √(v_i/c_i): 2 against 1, scaled to mean 1.
        let raw: Vec<f64> = v.iter().zip(&c).map(|(v, c)| (v / c).sqrt()).collect();
        let mean = raw.iter().sum::<f64>() / 10.0;
        let m: Vec<f64> = raw.iter().map(|r| r / mean).collect();
        assert!((allocation_gain(&v, &c, &m) - neyman_gain(&v, &c)).abs() < 1e-12);
        // Any other allocation gains less.
        let worse: Vec<f64> = (0..10).map(|i| if i < 2 { 3.0 } else { 0.5 }).collect();
        assert!(allocation_gain(&v, &c, &worse) < neyman_gain(&v, &c));
    }

    #[test]
    fn a_box_keeps_a_flat_map_and_spreads_a_spike() {
        let flat = box3(&[2.0; 12], 4, 3);
        assert!(flat.iter().all(|&v| (v - 2.0).abs() < 1e-12));
        let mut spike = vec![0.0; 9];
        spike[4] = 9.0;
        assert!(box3(&spike, 3, 3).iter().all(|&v| v > 0.0));
    }
}
