//! Time to a clean image: from a cold restart, how long until the image the viewer shows
//! reaches RMS S-CIELAB ΔE2000 < 1 (and relative RMSE < 2 %) against a converged reference
//! of the same scene. This is what a person waits for after moving a slider, so it is the
//! project's headline speed figure (`gemscope bench SCENE --clean`).
//!
//! The reference is rendered from other seeds, so its own noise adds to every measured
//! error: the squares add (`metrics::DeltaEField` is a quadratic form), and the reference's
//! noise, known from its two halves, is subtracted, as the chart does. The clock runs while
//! the film renders and while its mean is taken (the viewer needs that mean to show anything);
//! it stops while the error is measured.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use serde::Serialize;

use crate::render::denoise;
use crate::render::film::{self, Film};
use crate::render::output::colour;
use crate::render::progressive::{self, Budget};
use crate::render::tone::Display;
use crate::scene::Scene;
use crate::scene::description::Tone;

use super::metrics::{self, MetricError};
use super::reference::Reference;

/// What counts as clean.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Thresholds {
    /// RMS linearised S-CIELAB ΔE2000 (1: a difference at the edge of visibility).
    pub delta_e: f64,
    /// Relative RMSE of linear radiance.
    pub rel_rmse: f64,
}

impl Default for Thresholds {
    fn default() -> Self {
        Self {
            delta_e: 1.0,
            rel_rmse: 0.02,
        }
    }
}

/// One checkpoint of a converging render.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Checkpoint {
    pub seconds: f64,
    pub spp: u32,
    /// Error against the truth: the reference's own noise taken off.
    pub rms_delta_e: f64,
    pub rel_rmse: f64,
}

/// How one way of rendering converged.
#[derive(Clone, Debug, Serialize)]
pub struct Convergence {
    /// Seconds until the RMS ΔE fell below the threshold (None: not within the time limit).
    pub delta_e_s: Option<f64>,
    pub delta_e_spp: Option<u32>,
    /// Seconds until the relative RMSE fell below its threshold.
    pub rel_rmse_s: Option<f64>,
    pub rel_rmse_spp: Option<u32>,
    pub checkpoints: Vec<Checkpoint>,
}

/// How a shown image is compared with the reference: through the display transform it is
/// shown with (ΔE is of what the eye sees; the relative RMSE stays of linear radiance).
struct Judge {
    /// None: the clip, which the reference's own field applies.
    display: Option<Display>,
    field: metrics::DeltaEField,
    truth: Vec<[f32; 3]>,
    /// `truth` through `display`, mapped once rather than at every checkpoint.
    shown_truth: Vec<[f32; 3]>,
    /// The reference's noise as shown.
    noise_rms_delta_e: f64,
}

impl Judge {
    fn new(reference: &Reference, tone: Tone) -> Result<Self, MetricError> {
        let truth = reference.colour();
        let (display, field) = reference.display_field(tone)?;
        let noise_rms_delta_e = match tone {
            Tone::Clip => reference.noise_rms_delta_e,
            Tone::Compress => reference.noise_rms_delta_e_compress,
        };
        let shown_truth = display.map_or_else(|| truth.clone(), |d| d.map(&truth));
        Ok(Self {
            display,
            field,
            truth,
            shown_truth,
            noise_rms_delta_e,
        })
    }
}

/// Errors of `shown` (linear colour) against the reference, with its noise taken off.
fn error(
    reference: &Reference,
    judge: &Judge,
    shown: &[[f32; 3]],
) -> Result<(f64, f64), MetricError> {
    let truth = &judge.truth;
    let d2 = match judge.display {
        None => judge.field.mean_square(shown, truth)?,
        Some(d) => judge.field.mean_square(&d.map(shown), &judge.shown_truth)?,
    };
    let rel = metrics::rel_rmse(shown, truth)?;
    let rms = (d2 - judge.noise_rms_delta_e.powi(2)).max(0.0).sqrt();
    let rel = (rel * rel - reference.noise_rel_rmse.powi(2))
        .max(0.0)
        .sqrt();
    Ok((rms, rel))
}

/// Renders `scene` as the viewer does after a restart (the preview ladder, then waves of the
/// viewer's schedule), measuring the error after every wave, until both thresholds are met or
/// `limit` of render time has passed. `denoised`: measure the denoised view, as the viewer
/// shows it (its guides and filter are timed too); `tone`: the display transform the error
/// is seen through.
pub fn converge(
    scene: &Scene,
    reference: &Reference,
    thresholds: Thresholds,
    limit: Duration,
    (denoised, tone): (bool, Tone),
    pool: &rayon::ThreadPool,
) -> Result<Convergence, String> {
    let polarizer = reference.polarizer_deg;
    let judge = Judge::new(reference, tone).map_err(|e| e.to_string())?;
    let start = Instant::now();
    let mut stats = crate::integrator::PathStats::default();
    for block in crate::render::SessionOptions::default().ladder {
        pool.install(|| film::preview(scene, block.max(2), &mut stats));
    }
    let mut clock = start.elapsed();
    let mut out = Convergence {
        delta_e_s: None,
        delta_e_spp: None,
        rel_rmse_s: None,
        rel_rmse_spp: None,
        checkpoints: Vec::new(),
    };
    let mut failure = None;
    let done = AtomicBool::new(false);
    let mut film = Film::new(scene.width, scene.height);
    let mut denoiser = denoise::Denoiser::default();
    let mut wave_start = Instant::now();
    progressive::render(
        scene,
        &mut film,
        Budget::Samples(u32::MAX),
        progressive::WAVE_CAP,
        pool,
        &|| done.load(Ordering::Relaxed),
        |f| {
            let mut stokes = pool.install(|| f.mean());
            if denoised && denoise::applies(scene) && denoise::is_active(scene, f.spp) {
                stokes = pool.install(|| denoiser.view(scene, f, &stokes));
            }
            clock += wave_start.elapsed();
            let seconds = clock.as_secs_f64();
            match error(reference, &judge, &colour(&stokes, polarizer)) {
                Ok((rms_delta_e, rel_rmse)) => {
                    out.checkpoints.push(Checkpoint {
                        seconds,
                        spp: f.spp,
                        rms_delta_e,
                        rel_rmse,
                    });
                    if out.delta_e_s.is_none() && rms_delta_e < thresholds.delta_e {
                        out.delta_e_s = Some(seconds);
                        out.delta_e_spp = Some(f.spp);
                    }
                    if out.rel_rmse_s.is_none() && rel_rmse < thresholds.rel_rmse {
                        out.rel_rmse_s = Some(seconds);
                        out.rel_rmse_spp = Some(f.spp);
                    }
                }
                Err(e) => failure = Some(e.to_string()),
            }
            let met = out.delta_e_s.is_some() && out.rel_rmse_s.is_some();
            if met || failure.is_some() || clock >= limit {
                done.store(true, Ordering::Relaxed);
            }
            wave_start = Instant::now();
        },
    );
    match failure {
        Some(e) => Err(e),
        None => Ok(out),
    }
}

/// Report of `gemscope bench --clean`.
#[derive(Clone, Debug, Serialize)]
pub struct CleanReport {
    pub threshold_delta_e: f64,
    pub threshold_rel_rmse: f64,
    /// The sampler before this measurement's means: uniform sampling, caustics found by the
    /// camera paths alone, raw image: seconds to ΔE < threshold.
    pub uniform_s: Option<f64>,
    /// Uniform sampling with the caustics also traced from the lights
    /// (`integrator::caustics`), raw image.
    pub light_caustics_s: Option<f64>,
    /// Adaptive sampling (`render::adaptive`) with the scene's own caustics, raw image.
    pub adaptive_s: Option<f64>,
    /// What the viewer shows by default: the scene's own sampling, denoised.
    pub viewer_s: Option<f64>,
    /// The same seen through the `compress` display transform instead of the clip.
    pub viewer_compress_s: Option<f64>,
    /// uniform_s / light_caustics_s.
    pub light_caustics_speedup: Option<f64>,
    /// uniform_s / adaptive_s.
    pub adaptive_speedup: Option<f64>,
    /// uniform_s / viewer_s.
    pub viewer_speedup: Option<f64>,
    pub reference_spp: u32,
    pub reference_noise_rms_delta_e: f64,
    pub uniform: Convergence,
    pub light_caustics: Convergence,
    pub adaptive: Convergence,
    pub viewer: Convergence,
    pub viewer_compress: Convergence,
}

impl CleanReport {
    pub fn new(
        thresholds: Thresholds,
        reference: &Reference,
        [uniform, light_caustics, adaptive]: [Convergence; 3],
        [viewer, viewer_compress]: [Convergence; 2],
    ) -> Self {
        let viewer_s = viewer.delta_e_s;
        let ratio = |v: Option<f64>| uniform.delta_e_s.zip(v).map(|(u, v)| u / v);
        Self {
            threshold_delta_e: thresholds.delta_e,
            threshold_rel_rmse: thresholds.rel_rmse,
            uniform_s: uniform.delta_e_s,
            light_caustics_s: light_caustics.delta_e_s,
            adaptive_s: adaptive.delta_e_s,
            viewer_s,
            viewer_compress_s: viewer_compress.delta_e_s,
            light_caustics_speedup: ratio(light_caustics.delta_e_s),
            adaptive_speedup: ratio(adaptive.delta_e_s),
            viewer_speedup: ratio(viewer_s),
            reference_spp: reference.spp,
            reference_noise_rms_delta_e: reference.noise_rms_delta_e,
            uniform,
            light_caustics,
            adaptive,
            viewer,
            viewer_compress,
        }
    }
}
