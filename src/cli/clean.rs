//! `gemscope bench SCENE --clean`: time to a clean image ([`crate::accuracy::clean`]); and
//! `--allocation`: what adaptive sampling could win at best ([`crate::accuracy::allocation`]).

use std::time::Duration;

use anyhow::Result;

use super::{SceneArgs, pool, scene_from_args};
use crate::accuracy::allocation;
use crate::accuracy::clean::{self, CleanReport, Thresholds};
use crate::accuracy::reference;
use crate::scene::Scene;
use crate::scene::description::{Caustics, Sampling, Tone};

/// Where cached references live: `$GEMSCOPE_CACHE_DIR`, else the platform's cache folder
/// (`~/.cache/gemscope` on Linux), else `target/gemscope-cache`.
fn cache_dir() -> std::path::PathBuf {
    if let Some(d) = std::env::var_os("GEMSCOPE_CACHE_DIR") {
        return d.into();
    }
    dirs::cache_dir().map_or_else(
        || std::path::PathBuf::from("target/gemscope-cache"),
        |d| d.join("gemscope"),
    )
}

pub(super) fn clean_cmd(
    args: &SceneArgs,
    json: bool,
    reference_spp: u32,
    max_seconds: f64,
) -> Result<()> {
    if !(max_seconds.is_finite() && (0.1..=3600.0).contains(&max_seconds)) {
        anyhow::bail!("--max-seconds must be 0.1 to 3600");
    }
    if !(2..=1 << 20).contains(&reference_spp) {
        anyhow::bail!("--reference-spp must be 2 to 1048576");
    }
    let scene = scene_from_args(args)?;
    let pool = pool(args.threads)?;
    let dir = cache_dir();
    if !json {
        eprintln!(
            "reference: {} spp of {} ({}×{}), cached in {}",
            reference_spp,
            args.scene.display(),
            scene.width,
            scene.height,
            dir.display()
        );
    }
    let (reference, cached) = reference::cached_halves(&scene.desc, reference_spp, &pool, &dir)
        .map_err(anyhow::Error::msg)?;
    if !json {
        eprintln!(
            "reference {} (its own noise: RMS ΔE {:.3}, rel. RMSE {:.4})",
            if cached {
                "read from the cache"
            } else {
                "rendered"
            },
            reference.noise_rms_delta_e,
            reference.noise_rel_rmse
        );
    }
    let thresholds = Thresholds::default();
    let limit = Duration::from_secs_f64(max_seconds);
    let with = |sampling: Sampling, caustics: Caustics| -> Result<Scene> {
        let mut desc = scene.desc.clone();
        desc.render.sampling = sampling;
        desc.render.caustics = caustics;
        Scene::build(&desc).map_err(anyhow::Error::msg)
    };
    let run = |s: &Scene, denoised: bool, tone: Tone| {
        clean::converge(s, &reference, thresholds, limit, (denoised, tone), &pool)
            .map_err(anyhow::Error::msg)
    };
    // The sampler before the means: uniform, and caustics left to the camera paths.
    let uniform = run(&with(Sampling::Uniform, Caustics::Path)?, false, Tone::Clip)?;
    let light = run(
        &with(Sampling::Uniform, Caustics::Light)?,
        false,
        Tone::Clip,
    )?;
    let caustics = scene.desc.render.caustics;
    let adaptive = run(&with(Sampling::Adaptive, caustics)?, false, Tone::Clip)?;
    // The viewer renders the scene as it is and shows the denoised view, through either
    // display transform.
    let viewer = run(&scene, true, Tone::Clip)?;
    let viewer_compress = run(&scene, true, Tone::Compress)?;
    let report = CleanReport::new(
        thresholds,
        &reference,
        [uniform, light, adaptive],
        [viewer, viewer_compress],
    );
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&serde_json::json!({ "clean": report }))?
        );
    } else {
        let s = |v: Option<f64>| v.map_or("not reached".into(), |v| format!("{v:.2} s"));
        println!(
            "time to RMS ΔE < {}: uniform {}, with caustics from the lights {}, adaptive {}, \
             viewer {} (seen through the compress transform: {})",
            thresholds.delta_e,
            s(report.uniform_s),
            s(report.light_caustics_s),
            s(report.adaptive_s),
            s(report.viewer_s),
            s(report.viewer_compress_s)
        );
        println!(
            "time to rel. RMSE < {}: uniform {}, with caustics from the lights {}, adaptive {}, \
             viewer {}",
            thresholds.rel_rmse,
            s(report.uniform.rel_rmse_s),
            s(report.light_caustics.rel_rmse_s),
            s(report.adaptive.rel_rmse_s),
            s(report.viewer.rel_rmse_s)
        );
    }
    Ok(())
}

pub(super) fn allocation_cmd(args: &SceneArgs, spp: u32, json: bool) -> Result<()> {
    let scene = scene_from_args(args)?;
    let pool = pool(args.threads)?;
    let b = allocation::measure(&scene, spp, &pool).map_err(anyhow::Error::msg)?;
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&serde_json::json!({ "allocation": b }))?
        );
    } else {
        println!(
            "the best per-pixel allocation, camera paths alone, from two passes of {} spp: \
             the same visible error in 1/{:.3} of the time with its noise known (1/{:.3} of the samples, \
             were every sample alike); 1/{:.3} with the optimum as the other pass estimates \
             it; the adaptive plan at {} spp: 1/{:.3}; {:.0} ns per sample on one thread",
            b.spp,
            b.gain,
            b.gain_equal_cost,
            b.estimated_gain,
            allocation::PLAN_NOMINAL,
            b.plan_gain,
            b.nanos_per_sample
        );
    }
    Ok(())
}
