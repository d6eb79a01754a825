//! `gemscope compare A B`: one image checked against a reference `B` with the metrics the
//! speed-against-accuracy chart uses ([`crate::accuracy::metrics`]): the RMS S-CIELAB ΔE2000
//! seen at [`metrics::DISPLAY_SAMPLES_PER_DEGREE`] (linearised at the reference,
//! [`metrics::DeltaEField`]), the mean CIEDE2000 of the 8-bit displayed pixels, the relative
//! RMSE of the linear pixels and, when both are EXRs with Stokes channels, the RMSE of S1–S3;
//! optionally a false-colour map of the per-pixel ΔE as a PNG.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};

use crate::accuracy::metrics;
use crate::accuracy::regions::{self, RegionError};
use crate::render::output::{self, LinearImage};

/// ΔE2000 at the top of the map's colour ramp.
const MAP_FULL_SCALE: f64 = 5.0;

#[derive(clap::Args, Debug, Clone)]
pub struct CompareArgs {
    /// The image to check: gemscope's EXR (linear, with Stokes channels) or a PNG (sRGB).
    pub a: PathBuf,
    /// The reference, .exr or .png, of the same size.
    pub b: PathBuf,
    /// Also write a false-colour PNG of the per-pixel CIEDE2000 of the displayed pixels,
    /// 0 (dark blue) to 5 ΔE or more (yellow).
    #[arg(long, value_name = "OUT.png")]
    pub map: Option<PathBuf>,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// Display exposure in stops, the same for both images (a PNG's pixels already carry the
    /// exposure it was written with).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub exposure_ev: f64,
    /// Also split the RMS ΔE over what this scene's pixels see (its stone, the floor behind
    /// the stone from a softbox, the rest of the floor, the rest), the scene taken at the
    /// images' size: where the error is.
    #[arg(long, value_name = "SCENE")]
    pub regions: Option<PathBuf>,
}

/// What `gemscope compare` reports; `--json` prints it as is.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct CompareReport {
    /// sqrt of the mean square linearised S-CIELAB ΔE2000 ([`metrics::DeltaEField`]).
    pub rms_delta_e: f64,
    /// Mean CIEDE2000 of the 8-bit displayed pixels ([`metrics::mean_delta_e2000`]).
    pub mean_delta_e: f64,
    /// [`metrics::rel_rmse`] of the linear RGB pixels.
    pub rel_rmse: f64,
    /// [`metrics::stokes_rmse`] (S1, S2, S3), when both images have Stokes channels.
    pub stokes_rmse: Option<[f64; 3]>,
    /// The 99th percentile and the largest of the 4×4 blocks' ([`metrics::BLOCK`]) relative luminance difference
    /// ([`metrics::block_errors`]): a difference on a few facets that the means hide.
    pub block_p99: f64,
    pub block_max: f64,
    pub width: u32,
    pub height: u32,
    /// With `--regions`: the error's share in each region of the scene's image.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub regions: Option<Vec<RegionError>>,
}

/// The metrics of `test` against `reference` (same size) shown at `2^exposure_ev`.
pub fn compare(
    test: &LinearImage,
    reference: &LinearImage,
    exposure_ev: f64,
) -> Result<CompareReport, metrics::MetricError> {
    let (w, h) = (reference.width as usize, reference.height as usize);
    let field = metrics::DeltaEField::new(
        &reference.linear,
        w,
        h,
        metrics::DISPLAY_SAMPLES_PER_DEGREE,
        exposure_ev,
    )?;
    let rms_delta_e = field.mean_square(&test.linear, &reference.linear)?.sqrt();
    let shown = output::to_srgb8(&test.linear, exposure_ev);
    let ref_display = output::to_srgb8(&reference.linear, exposure_ev);
    let stokes_rmse = match (&test.stokes, &reference.stokes) {
        (Some(t), Some(r)) => Some(metrics::stokes_rmse(t, r)?),
        _ => None,
    };
    let blocks = metrics::block_errors(&test.linear, &reference.linear, reference.width)?;
    Ok(CompareReport {
        block_p99: metrics::quantile(&blocks, 0.99),
        block_max: blocks.last().copied().unwrap_or(0.0),
        rms_delta_e,
        mean_delta_e: metrics::mean_delta_e2000(&shown, &ref_display)?,
        rel_rmse: metrics::rel_rmse(&test.linear, &reference.linear)?,
        stokes_rmse,
        width: reference.width,
        height: reference.height,
        regions: None,
    })
}

/// The map: each pixel's CIEDE2000 between the displayed pixels (`metrics::DeltaEField` gives
/// only the image's mean square, not per-pixel values) through [`crate::render::views::ramp`],
/// 0 → [`MAP_FULL_SCALE`], as 8-bit RGB.
pub fn delta_e_map(test: &LinearImage, reference: &LinearImage, exposure_ev: f64) -> Vec<u8> {
    let shown = output::to_srgb8(&test.linear, exposure_ev);
    let ref_display = output::to_srgb8(&reference.linear, exposure_ev);
    shown
        .chunks_exact(3)
        .zip(ref_display.chunks_exact(3))
        .flat_map(|(t, r)| {
            let de = if t == r {
                0.0
            } else {
                metrics::ciede2000(
                    metrics::srgb8_to_lab([t[0], t[1], t[2]]),
                    metrics::srgb8_to_lab([r[0], r[1], r[2]]),
                )
            };
            crate::render::views::ramp(de / MAP_FULL_SCALE)
        })
        .collect()
}

pub fn compare_cmd(args: &CompareArgs) -> Result<()> {
    if !args.exposure_ev.is_finite() {
        bail!("--exposure-ev must be a finite number of stops");
    }
    if let Some(map) = &args.map
        && output::extension(map) != "png"
    {
        bail!(
            "--map {}: the error map is written as PNG; give it a .png name",
            map.display()
        );
    }
    let test = output::read_image(&args.a)?;
    let reference = output::read_image(&args.b)?;
    if (test.width, test.height) != (reference.width, reference.height) {
        bail!(
            "{} is {}×{} but the reference {} is {}×{}: sizes must match",
            args.a.display(),
            test.width,
            test.height,
            args.b.display(),
            reference.width,
            reference.height
        );
    }
    let mut report = compare(&test, &reference, args.exposure_ev).with_context(|| {
        format!(
            "cannot compare {} with {}",
            args.a.display(),
            args.b.display()
        )
    })?;
    if let Some(path) = &args.regions {
        let size = [
            format!("render.width={}", reference.width),
            format!("render.height={}", reference.height),
        ];
        let desc = crate::scene::load_desc(path, &size)?;
        let scene = crate::scene::Scene::build(&desc)
            .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
        let split = regions::split(&scene, &test.linear, &reference.linear, args.exposure_ev)
            .with_context(|| format!("cannot split the error over {}", path.display()))?;
        report.regions = Some(split);
    }
    if let Some(map) = &args.map {
        write_map(map, &test, &reference, args.exposure_ev)?;
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_report(args, &report);
    }
    if let Some(map) = &args.map {
        // On stderr with --json, so that stdout stays one JSON object.
        let line = format!(
            "wrote {} (per-pixel ΔE2000 of the displayed pixels, 0 → {MAP_FULL_SCALE})",
            map.display()
        );
        if args.json {
            eprintln!("{line}");
        } else {
            println!("{line}");
        }
    }
    Ok(())
}

fn write_map(
    path: &Path,
    test: &LinearImage,
    reference: &LinearImage,
    exposure_ev: f64,
) -> Result<()> {
    let rgb = delta_e_map(test, reference, exposure_ev);
    let text = [
        (
            "Software",
            format!("gemscope {}", env!("CARGO_PKG_VERSION")),
        ),
        (
            "gemscope:compare",
            format!("per-pixel CIEDE2000 of the displayed pixels, 0 to {MAP_FULL_SCALE} ΔE"),
        ),
    ];
    let png = output::encode_png(reference.width, reference.height, &rgb, &text)?;
    crate::io::write_atomic(path, &png)?;
    Ok(())
}

fn print_report(args: &CompareArgs, r: &CompareReport) {
    println!(
        "{} against the reference {} ({}×{}, exposure {} EV)",
        args.a.display(),
        args.b.display(),
        r.width,
        r.height,
        args.exposure_ev
    );
    println!(
        "RMS S-CIELAB ΔE2000   {:.4}  (at {} px/degree)",
        r.rms_delta_e,
        metrics::DISPLAY_SAMPLES_PER_DEGREE
    );
    println!(
        "mean ΔE2000           {:.4}  (8-bit displayed pixels)",
        r.mean_delta_e
    );
    println!(
        "relative RMSE         {:.5}  (linear RGB, of the reference's mean)",
        r.rel_rmse
    );
    match r.stokes_rmse {
        Some([s1, s2, s3]) => {
            println!("Stokes RMSE S1 S2 S3  {s1:.5} {s2:.5} {s3:.5}  (of the reference's mean S0)")
        }
        None => println!("Stokes RMSE           n/a (needs two EXRs with Stokes channels)"),
    }
    println!(
        "{b}×{b} blocks            {:.2} % at the 99th percentile, {:.2} % at most  (relative luminance)",
        100.0 * r.block_p99,
        100.0 * r.block_max,
        b = metrics::BLOCK
    );
    for e in r.regions.iter().flatten() {
        println!(
            "region {:<20} {:5.1} % of the pixels, {:5.1} % of the mean square ΔE, RMS ΔE {:.3}",
            format!("{:?}", e.region),
            100.0 * e.pixels,
            100.0 * e.share,
            e.rms_delta_e
        );
    }
}
