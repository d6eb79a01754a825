//! `gemscope bench SCENE`: the viewer's first frames, throughput of camera and light paths,
//! and (with `--bound`, `--split`) the kernel bound and the pass split.

use std::time::Instant;

use anyhow::Result;

use super::{SceneArgs, pool, scene_from_args};
use crate::integrator::PathStats;
use crate::render::{film, render_film};
use crate::scene::Scene;

/// Figures of one bench run.
#[derive(Debug, serde::Serialize)]
pub struct BenchReport {
    pub scene: String,
    pub width: u32,
    pub height: u32,
    pub threads: usize,
    /// The model `auto` resolved to, and why (as the viewer lists it).
    pub model: Vec<String>,
    pub preview_ms: f64,
    /// The first 1-spp pass of a fresh process: every film buffer newly faulted in.
    pub first_pass_ms: f64,
    /// The first 1-spp pass after a restart, as after a slider change: on a film recycled
    /// from the previous one ([`Film::recycle`]), as the viewer's session does.
    pub restart_pass_ms: f64,
    pub spp: u32,
    pub seconds: f64,
    pub paths_per_s: f64,
    pub segments_per_s: f64,
    pub segments_per_path: f64,
    /// Light paths traced beside the camera paths (`integrator::caustics`), per camera path,
    /// and their segments per light path (the join to the camera included).
    pub light_paths_per_path: f64,
    pub light_segments_per_path: f64,
    /// With `--bound`: the kernels timed alone and the segments/s they allow.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kernel_bound: Option<crate::accuracy::bound::KernelBound>,
    /// segments_per_s / kernel_bound.segments_per_s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fraction_of_bound: Option<f64>,
    /// With `--split`: one pass's samples timed by whether their path met a stone.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub split: Option<crate::accuracy::bound::PassSplit>,
}

pub(super) fn bench_cmd(
    args: &SceneArgs,
    spp: u32,
    json: bool,
    bound: bool,
    split: bool,
) -> Result<()> {
    let scene = scene_from_args(args)?;
    let pool = pool(args.threads)?;
    let (report, p) = bench_report(args, &scene, &pool, spp, bound, split);
    if json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_bench(&report, &p, bound);
    }
    Ok(())
}

/// Milliseconds to the viewer's first frames.
struct FirstFrames {
    /// The 8×8 preview, after one warm-up preview.
    preview_ms: f64,
    /// The first 1-spp pass on a fresh film.
    first_pass_ms: f64,
    /// The first 1-spp pass on a film recycled from that one.
    restart_pass_ms: f64,
}

fn time_first_frames(scene: &Scene, pool: &rayon::ThreadPool) -> FirstFrames {
    let mut st = PathStats::default();
    // Warm up caches and the pool once.
    pool.install(|| film::preview(scene, 16, &mut st));
    let t = Instant::now();
    pool.install(|| film::preview(scene, 8, &mut st));
    let preview_ms = t.elapsed().as_secs_f64() * 1e3;
    let t = Instant::now();
    let first = render_film(scene, 1, pool);
    let first_pass_ms = t.elapsed().as_secs_f64() * 1e3;
    let t = Instant::now();
    let mut again = first.recycle(scene.width, scene.height);
    pool.install(|| again.add_wave(scene, 1, &|| false));
    let restart_pass_ms = t.elapsed().as_secs_f64() * 1e3;
    drop(again);
    FirstFrames {
        preview_ms,
        first_pass_ms,
        restart_pass_ms,
    }
}

/// Times the first frames, then an `spp` render (and, when asked, the kernel bound and the
/// pass split); the report with the render's path counts.
fn bench_report(
    args: &SceneArgs,
    scene: &Scene,
    pool: &rayon::ThreadPool,
    spp: u32,
    bound: bool,
    split: bool,
) -> (BenchReport, PathStats) {
    let first = time_first_frames(scene, pool);
    let t = Instant::now();
    let film = render_film(scene, spp.max(1), pool);
    let seconds = t.elapsed().as_secs_f64();
    let p = film.stats.paths;
    let threads = pool.current_num_threads();
    // After the render, so the timing loops do not share the cores with it.
    let kernel_bound = bound
        .then(|| crate::accuracy::bound::measure(scene, threads, 0.3))
        .flatten()
        .map(|b| b.with_counts(&p));
    let split = split.then(|| crate::accuracy::bound::split_pass(scene));
    let segments_per_s = p.segments as f64 / seconds;
    let report = BenchReport {
        scene: args.scene.display().to_string(),
        width: scene.width,
        height: scene.height,
        threads,
        model: scene.model_reasons.clone(),
        preview_ms: first.preview_ms,
        first_pass_ms: first.first_pass_ms,
        restart_pass_ms: first.restart_pass_ms,
        spp: film.spp,
        seconds,
        paths_per_s: p.paths as f64 / seconds,
        segments_per_s,
        segments_per_path: p.segments as f64 / p.paths.max(1) as f64,
        light_paths_per_path: film.stats.light.paths as f64 / p.paths.max(1) as f64,
        light_segments_per_path: film.stats.light.segments as f64
            / film.stats.light.paths.max(1) as f64,
        kernel_bound,
        fraction_of_bound: kernel_bound
            .and_then(|b| b.segments_per_s)
            .map(|b| segments_per_s / b),
        split,
    };
    (report, p)
}

/// The report as text; `bound` says whether `--bound` was asked for.
fn print_bench(report: &BenchReport, p: &PathStats, bound: bool) {
    println!("scene            {}", report.scene);
    println!(
        "image            {}×{}, {} threads",
        report.width, report.height, report.threads
    );
    for why in &report.model {
        println!("model            {why}");
    }
    println!("preview (8×8)    {:.1} ms", report.preview_ms);
    println!(
        "first 1-spp pass {:.1} ms ({:.1} ms after a restart)",
        report.first_pass_ms, report.restart_pass_ms
    );
    println!(
        "throughput       {:.3} Mpaths/s, {:.3} Msegments/s ({:.2} segments/path) over {} spp in {:.2} s",
        report.paths_per_s / 1e6,
        report.segments_per_s / 1e6,
        report.segments_per_path,
        report.spp,
        report.seconds
    );
    if report.light_paths_per_path > 0.0 {
        println!(
            "light paths      {:.3} per camera path, {:.2} segments each (caustics from the softboxes)",
            report.light_paths_per_path, report.light_segments_per_path
        );
    }
    if let Some(b) = report.kernel_bound {
        print_kernel_bound(report, &b, p);
    } else if bound {
        println!("kernel bound     no camera ray meets a stone");
    }
    if let Some(s) = report.split {
        print_split(report, &s);
    }
}

fn print_kernel_bound(
    report: &BenchReport,
    b: &crate::accuracy::bound::KernelBound,
    p: &PathStats,
) {
    println!(
        "kernels (1 thread) exit {:.0} ns + inside event {:.0} ns; enter {:.0} ns + outside event {:.0} ns",
        b.exit_ns, b.inside_event_ns, b.enter_ns, b.outside_event_ns
    );
    println!(
        "stone segments   {} inside, {} entering, of {} segments",
        p.stone_inner, p.stone_entries, p.segments
    );
    println!(
        "kernel bound     {:.3} Msegments/s for this render's kernel counts on {} threads ({:.3} if every segment were inside a stone)",
        b.segments_per_s.unwrap_or(f64::NAN) / 1e6,
        b.threads,
        b.crystal_segments_per_s / 1e6
    );
    if let Some(f) = report.fraction_of_bound {
        println!(
            "fraction         the renderer reaches {:.0} % of the bound",
            100.0 * f
        );
    }
}

fn print_split(report: &BenchReport, s: &crate::accuracy::bound::PassSplit) {
    println!(
        "split (1 thread) {} samples met a stone, {:.0} ns each; {} others, {:.0} ns each",
        s.stone_samples, s.stone_ns_per_sample, s.other_samples, s.other_ns_per_sample
    );
    println!(
        "                 the stone's samples are {:.0} % of the pass: alone, {:.1} ms on {} threads",
        100.0 * s.stone_share(),
        s.stone_only_pass_ms(report.threads),
        report.threads
    );
}
