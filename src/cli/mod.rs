//! Command line: `gemscope` opens the viewer; `render`, `bench`, `compare` … run headless.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::time::{Duration, Instant};

use anyhow::Result;
use clap::{Parser, Subcommand};

use crate::render::{Budget, Film, denoise, film, output, progressive};
use crate::scene::{Scene, load_desc};

mod bench;
use bench::bench_cmd;
mod clean;
pub mod compare;
mod design;
mod limits;
use limits::{FRAMES_RANGE, MAX_TIME_S, SPP_RANGE, pool};
mod mesh_export;
mod progress;
mod sequence;
mod suggest;

const EXAMPLES: &str = "Examples:
  gemscope                                        the viewer on the built-in tourmaline
  gemscope scenes/diamond.toml                    the viewer on a scene (.toml, .asc, .obj, or a .png/.exr it saved)
  gemscope render default -o stone.png --spp 64   a still
  gemscope render scenes/diamond.toml -o d.exr --set gem.0.material.n=2.2
  gemscope design scenes/sapphire-oval.toml -o oval.asc
  gemscope bench default --clean                  seconds to a clean image";

#[derive(Parser, Debug)]
#[command(
    name = "gemscope",
    version,
    about = "Faceted gemstones rendered with crystal optics",
    after_help = EXAMPLES
)]
pub struct Cli {
    /// Scene to open in the viewer (default: the built-in tourmaline).
    pub scene: Option<PathBuf>,
    #[command(subcommand)]
    pub command: Option<Command>,
}

#[derive(clap::Args, Debug, Clone, Default)]
pub struct SceneArgs {
    /// Scene file (TOML); `default` is the built-in tourmaline scene.
    pub scene: PathBuf,
    /// Image width in pixels (overrides render.width).
    #[arg(long)]
    pub width: Option<u32>,
    /// Image height in pixels (overrides render.height).
    #[arg(long)]
    pub height: Option<u32>,
    /// Sampling seed (overrides render.seed).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Override any scene key, e.g. `--set gem.0.material.n=1.7` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Render threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
}

/// The scene of a command that renders nothing (`design`, `mesh`): only the file and its
/// overrides.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct StoneArgs {
    /// Scene file (TOML), GemCad design (.asc) or mesh (.obj); `default` is the built-in
    /// tourmaline scene.
    pub scene: PathBuf,
    /// Override any scene key, e.g. `--set gem.0.cut.table=0.55` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Render a scene to PNG (8-bit sRGB, 16-bit with --png16) or EXR (linear float with the
    /// Stokes channels).
    Render {
        #[command(flatten)]
        scene: SceneArgs,
        /// Output file, .png or .exr.
        #[arg(long, short = 'o')]
        out: PathBuf,
        /// Samples per pixel (default: render.spp of the scene).
        #[arg(long, value_parser = clap::value_parser!(u32).range(SPP_RANGE), conflicts_with = "time")]
        spp: Option<u32>,
        /// Render for this many seconds instead of a fixed sample count.
        #[arg(long)]
        time: Option<f64>,
        /// Hide the progress bar.
        #[arg(long)]
        quiet: bool,
        /// Write a 16-bit-per-channel PNG instead of 8-bit.
        #[arg(long)]
        png16: bool,
        /// Write the denoised view, as the viewer shows it after as many samples, instead of
        /// the raw (unbiased) image; the PNG's metadata says which (`gemscope:image`).
        #[arg(long)]
        denoised: bool,
    },
    /// Render a converged full-model reference (spectral, polarized, full o/e, pleochroic,
    /// bounce limit 1000) to EXR with S0–S3, as two halves that state its noise.
    Reference {
        #[command(flatten)]
        scene: SceneArgs,
        /// Output file (.exr keeps the Stokes channels; .png is the displayed image).
        #[arg(long, short = 'o')]
        out: PathBuf,
        /// Samples per pixel, split over the two halves.
        #[arg(long, value_parser = clap::value_parser!(u32).range(SPP_RANGE), default_value_t = 4096)]
        spp: u32,
    },
    /// Chart error against render time for every model choice of the chart scenes and write
    /// docs/speed-vs-accuracy.md with its SVG charts.
    Chart {
        /// A reduced run (small images, few samples, one switch at a time), for CI.
        #[arg(long)]
        quick: bool,
        /// Redraw the report and charts from the last run's charts/chart-data.json.
        #[arg(long, conflicts_with = "quick")]
        replot: bool,
        /// Directory holding the scene files.
        #[arg(long, default_value = "scenes")]
        scenes: PathBuf,
        /// Where the report and charts/ go.
        #[arg(long, default_value = "docs")]
        out: PathBuf,
        /// Render threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
    },
    /// Run the stability sweep (grazing and critical angles, degenerate axes, extreme indices,
    /// absorptions, bounce limits, sizes …) and write docs/stability.md.
    Stability {
        /// Smaller renders (what `cargo test` runs).
        #[arg(long)]
        quick: bool,
        /// Where stability.md goes.
        #[arg(long, default_value = "docs")]
        out: PathBuf,
        /// Render threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
    },
    /// Write the first stone's cut as a cuttable GemCad `.asc` design: a 96-tooth gear,
    /// every facet on a whole tooth, angles to 0.01°, at unit width.
    Design {
        #[command(flatten)]
        scene: StoneArgs,
        /// The design file to write (.asc).
        #[arg(long, short = 'o')]
        out: PathBuf,
    },
    /// Render a turntable (one turn about the vertical) or a rock (±30°) as numbered PNGs
    /// `frame_0000.png`… in a folder.
    Sequence {
        #[command(flatten)]
        scene: SceneArgs,
        /// Folder for the frames (created if missing).
        #[arg(long, short = 'o')]
        out: PathBuf,
        /// Frames in the whole sequence.
        #[arg(long, value_parser = clap::value_parser!(u32).range(FRAMES_RANGE), default_value_t = 36)]
        frames: u32,
        /// Render only slice I of N (1-based) of the frames, with the pixels the whole run
        /// gives them: spreads a sequence over machines (docs/batch.md).
        #[arg(long, value_name = "I/N", value_parser = sequence::parse_shard)]
        shard: Option<(u32, u32)>,
        /// Rock the stone instead of turning it.
        #[arg(long)]
        rock: bool,
        /// Samples per pixel per frame (default: render.spp of the scene).
        #[arg(long, value_parser = clap::value_parser!(u32).range(SPP_RANGE))]
        spp: Option<u32>,
        /// Write 16-bit PNGs.
        #[arg(long)]
        png16: bool,
    },
    /// Write the first stone, as rendered (scene mm), as a triangulated OBJ mesh.
    Mesh {
        #[command(flatten)]
        scene: StoneArgs,
        /// The mesh file to write (.obj).
        #[arg(long, short = 'o')]
        out: PathBuf,
    },
    /// Check image A against the reference B (.exr or .png, same size): RMS S-CIELAB ΔE2000,
    /// mean ΔE2000 of the displayed pixels, relative RMSE, Stokes RMSE (two EXRs).
    Compare(compare::CompareArgs),
    /// Measure throughput: preview latency, first full pass, paths/s and segments/s.
    Bench {
        #[command(flatten)]
        scene: SceneArgs,
        /// Samples per pixel for the throughput run.
        #[arg(long, value_parser = clap::value_parser!(u32).range(SPP_RANGE), default_value_t = 4)]
        spp: u32,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
        /// Also time the two kernels of a segment in isolation (one intersection, one
        /// interface event) and report the renderer's fraction of the bound they imply.
        #[arg(long)]
        bound: bool,
        /// Also time one 1-spp pass sample by sample on one thread, split into the samples
        /// whose path met a stone and the others: what a change of the stone's optics
        /// re-renders at the least.
        #[arg(long)]
        split: bool,
        /// Instead: time to a clean image. From a cold restart, the seconds until the image
        /// the viewer shows reaches RMS S-CIELAB ΔE2000 < 1 and relative RMSE < 2 % against
        /// a converged reference of the same scene (rendered once, then cached): uniform
        /// sampling with caustics from the camera paths alone and with caustics also traced
        /// from the lights, adaptive sampling, all raw, and the viewer's denoised view
        /// through the clip and through the compress display transform.
        #[arg(long)]
        clean: bool,
        /// Instead: the most any per-pixel sample allocation could gain on this scene
        /// (Neyman's bound on the visible noise per unit of time), from two passes of --spp
        /// camera samples per pixel, every pixel timed: what adaptive sampling can win at
        /// best.
        #[arg(long, conflicts_with = "clean")]
        allocation: bool,
        /// With --clean: samples per pixel of the reference.
        #[arg(long, value_parser = clap::value_parser!(u32).range(SPP_RANGE), default_value_t = 256)]
        reference_spp: u32,
        /// With --clean: give up after this much render time per sampler (seconds).
        #[arg(long, default_value_t = 120.0)]
        max_seconds: f64,
    },
}

pub fn main() -> ExitCode {
    // Warnings of every crate (eframe's, wgpu's) and gemscope's own notes, unless RUST_LOG
    // says otherwise (`RUST_LOG=debug`, `RUST_LOG=wgpu_core=info`).
    let logger = env_logger::Builder::from_env(
        env_logger::Env::default().default_filter_or("warn,gemscope=info"),
    )
    .format_timestamp(None)
    .format_target(false)
    .build();
    #[cfg(feature = "gui")]
    crate::app::dialogs::init_log(logger);
    #[cfg(not(feature = "gui"))]
    {
        let max = logger.filter();
        if log::set_boxed_logger(Box::new(logger)).is_ok() {
            log::set_max_level(max);
        }
    }
    crate::io::remove_partial_files_on_interrupt();
    let cli = Cli::parse();
    let result = match cli.command {
        None => match cli.scene.as_deref().and_then(suggest::not_a_file) {
            Some(e) => Err(anyhow::anyhow!(e)),
            None => run_viewer(cli.scene),
        },
        Some(Command::Render {
            scene,
            out,
            spp,
            time,
            quiet,
            png16,
            denoised,
        }) => render_cmd(&scene, &out, spp, time, quiet, png16, denoised),
        Some(Command::Bench {
            scene,
            json,
            clean: true,
            reference_spp,
            max_seconds,
            ..
        }) => clean::clean_cmd(&scene, json, reference_spp, max_seconds),
        Some(Command::Bench {
            scene,
            spp,
            json,
            allocation: true,
            ..
        }) => clean::allocation_cmd(&scene, spp, json),
        Some(Command::Bench {
            scene,
            spp,
            json,
            bound,
            split,
            ..
        }) => bench_cmd(&scene, spp, json, bound, split),
        Some(Command::Reference { scene, out, spp }) => reference_cmd(&scene, &out, spp),
        Some(Command::Design { scene, out }) => design::design_cmd(&scene, &out),
        Some(Command::Sequence {
            scene,
            out,
            frames,
            shard,
            rock,
            spp,
            png16,
        }) => sequence::sequence_cmd(&scene, out, frames, shard, rock, spp, png16),
        Some(Command::Mesh { scene, out }) => mesh_export::mesh_cmd(&scene, &out),
        Some(Command::Compare(args)) => compare::compare_cmd(&args),
        Some(Command::Chart {
            quick,
            replot,
            scenes,
            out,
            threads,
        }) => {
            if replot {
                crate::accuracy::chart::replot(&out).map(|_| ())
            } else {
                chart_cmd(quick, &scenes, &out, threads)
            }
        }
        Some(Command::Stability {
            quick,
            out,
            threads,
        }) => stability_cmd(quick, &out, threads),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("gemscope: {e:#}");
            ExitCode::FAILURE
        }
    }
}

#[cfg(feature = "gui")]
fn run_viewer(scene: Option<PathBuf>) -> Result<()> {
    let desc = match &scene {
        Some(p) => load_desc(p, &[])?,
        None => crate::scene::default_desc(),
    };
    crate::app::run(desc, scene)
}

#[cfg(not(feature = "gui"))]
fn run_viewer(_scene: Option<PathBuf>) -> Result<()> {
    anyhow::bail!(
        "this build has no viewer (built without the `gui` feature); use `gemscope render`"
    )
}

fn scene_from_args(args: &SceneArgs) -> Result<Arc<Scene>> {
    let mut set = args.set.clone();
    if let Some(w) = args.width {
        set.push(format!("render.width={w}"));
    }
    if let Some(h) = args.height {
        set.push(format!("render.height={h}"));
    }
    if let Some(s) = args.seed {
        set.push(format!("render.seed={s}"));
    }
    let desc = load_desc(&args.scene, &set)?;
    film::check_memory(desc.render.width, desc.render.height)
        .map_err(|e| anyhow::anyhow!("{}: {e}", args.scene.display()))?;
    let scene =
        Scene::build(&desc).map_err(|e| anyhow::anyhow!("{}: {e}", args.scene.display()))?;
    Ok(Arc::new(scene))
}

pub use crate::render::output::png_metadata;

/// The model `auto` resolved to and why, one line each on stderr (the viewer lists the same).
fn print_model(scene: &Scene) {
    for why in &scene.model_reasons {
        eprintln!("model: {why}");
    }
}

fn render_cmd(
    args: &SceneArgs,
    out: &Path,
    spp: Option<u32>,
    time: Option<f64>,
    quiet: bool,
    png16: bool,
    denoised: bool,
) -> Result<()> {
    output::check_image_path(out)?;
    let scene = scene_from_args(args)?;
    if !quiet {
        print_model(&scene);
    }
    let pool = pool(args.threads)?;
    let bar = if quiet {
        indicatif::ProgressBar::hidden()
    } else {
        progress::counting(1, "spp")
    };
    let start = Instant::now();
    scene.list_exits_now();
    let budget = match time {
        Some(secs) => {
            if !(secs.is_finite() && secs > 0.0 && secs <= MAX_TIME_S) {
                anyhow::bail!("--time must be more than 0 and at most {MAX_TIME_S} seconds");
            }
            bar.set_length(0);
            Budget::Time(Duration::from_secs_f64(secs))
        }
        None => {
            let spp = spp.unwrap_or(scene.desc.render.spp).max(1);
            bar.set_length(spp as u64);
            Budget::Samples(spp)
        }
    };
    let mut film = Film::new(scene.width, scene.height);
    progressive::render(
        &scene,
        &mut film,
        budget,
        progressive::WAVE_CAP,
        &pool,
        &|| false,
        |f| {
            if time.is_some() {
                bar.set_length(f.spp as u64);
            }
            bar.set_position(f.spp as u64);
        },
    );
    bar.finish_and_clear();
    let elapsed = start.elapsed().as_secs_f64();
    let mut stokes = pool.install(|| film.mean());
    // As the viewer shows it: never for the conoscope, whose rings the filter would blur.
    if denoised && !denoise::applies(&scene) {
        eprintln!("note: a conoscopic image is never denoised; writing the raw image");
    }
    let denoised = denoised && denoise::applies(&scene);
    if denoised {
        stokes = pool.install(|| denoise::Denoiser::default().view(&scene, &film, &stokes));
    }
    if let Some(w) = limits::bad_samples(&film.stats, film.stats.paths.paths)
        .map_err(|e| anyhow::anyhow!("{}: {e}", out.display()))?
    {
        eprintln!("gemscope: {w}");
    }
    let mut metadata = png_metadata(&scene.desc, film.spp);
    metadata.push((
        "gemscope:image",
        if denoised { "denoised" } else { "raw" }.into(),
    ));
    output::save_image(
        out,
        film.width,
        film.height,
        &output::colour(&stokes, scene.analyzer_deg),
        Some(&stokes),
        output::Display::of(&scene.desc.render),
        if png16 {
            output::PngDepth::Sixteen
        } else {
            output::PngDepth::Eight
        },
        &metadata,
    )?;
    if !quiet {
        eprintln!(
            "wrote {} ({}×{}, {} spp, {:.2} s, {:.2} Mpaths/s)",
            out.display(),
            film.width,
            film.height,
            film.spp,
            elapsed,
            film.stats.paths.paths as f64 / elapsed / 1e6
        );
    }
    Ok(())
}

fn reference_cmd(args: &SceneArgs, out: &Path, spp: u32) -> Result<()> {
    use crate::accuracy::reference;
    output::check_image_path(out)?;
    let desc = load_desc(&args.scene, &args.set)?;
    let mut desc = desc;
    if let Some(w) = args.width {
        desc.render.width = w;
    }
    if let Some(h) = args.height {
        desc.render.height = h;
    }
    if let Some(s) = args.seed {
        desc.render.seed = s;
    }
    let pool = pool(args.threads)?;
    let bar = progress::counting(u64::from(spp), "spp");
    let r = reference::render_reference(&desc, spp, &pool, &|done, all| {
        bar.set_length(u64::from(all));
        bar.set_position(u64::from(done));
    })
    .map_err(anyhow::Error::msg)?;
    bar.finish_and_clear();
    let full = reference::full_model(&desc);
    output::save_image(
        out,
        r.width,
        r.height,
        &r.colour(),
        Some(&r.stokes),
        output::Display {
            exposure_ev: r.exposure_ev,
            tone: desc.render.tone,
        },
        output::PngDepth::Eight,
        &png_metadata(&full, r.spp),
    )?;
    println!(
        "wrote {} ({}×{}, {} spp in {:.1} s); noise: rel. RMSE {:.5}, ΔE2000 {:.4}",
        out.display(),
        r.width,
        r.height,
        r.spp,
        r.seconds,
        r.noise_rel_rmse,
        r.noise_delta_e
    );
    Ok(())
}

fn stability_cmd(quick: bool, out: &Path, threads: Option<usize>) -> Result<()> {
    use crate::accuracy::{chart, stability};
    let pool = pool(threads)?;
    let effort = if quick {
        stability::Effort::quick()
    } else {
        stability::Effort::full()
    };
    let t = Instant::now();
    let bar = progress::counting(stability::CASES as u64, "cases");
    let cases = stability::run_reporting(effort, &pool, &|c| {
        bar.inc(1);
        bar.set_message(c.name.clone());
    });
    bar.finish_and_clear();
    let total = t.elapsed().as_secs_f64();
    for c in &cases {
        println!(
            "{} {:70} {}",
            if c.passed { "pass" } else { "FAIL" },
            c.name,
            c.measured
        );
    }
    let command = format!("gemscope stability{}", if quick { " --quick" } else { "" });
    let md = stability::markdown(
        &cases,
        &command,
        &chart::machine(pool.current_num_threads()),
        &chart::today(),
        total,
    );
    std::fs::create_dir_all(out)?;
    crate::io::write_atomic(&out.join("stability.md"), md.as_bytes())?;
    let failed = cases.iter().filter(|c| !c.passed).count();
    if failed > 0 {
        anyhow::bail!(
            "{failed} stability case(s) failed; see {}",
            out.join("stability.md").display()
        );
    }
    Ok(())
}

fn chart_cmd(quick: bool, scenes: &Path, out: &Path, threads: Option<usize>) -> Result<()> {
    use crate::accuracy::chart;
    let cfg = if quick {
        chart::ChartConfig::quick()
    } else {
        chart::ChartConfig::full()
    };
    let pool = pool(threads)?;
    let command = format!(
        "gemscope chart{}{}",
        if quick { " --quick" } else { "" },
        if out == Path::new("docs") {
            String::new()
        } else {
            format!(" --out {}", out.display())
        }
    );
    let bar = progress::fraction();
    let run = chart::run(scenes, out, &cfg, &command, &pool, |f, m| {
        progress::set_fraction(&bar, f);
        bar.set_message(m.to_string());
    })?;
    bar.finish_and_clear();
    for s in &run.scenes {
        if let Some(a) = s.auto() {
            println!(
                "{:18} auto = {:40} floor ΔE {:.3}, beyond the full model {:.3}",
                s.name, a.label, a.floor_delta_e, a.excess_delta_e
            );
        }
    }
    println!(
        "wrote {} in {:.0} s",
        out.join("speed-vs-accuracy.md").display(),
        run.total_seconds
    );
    Ok(())
}
