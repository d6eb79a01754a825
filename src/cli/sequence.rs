//! `gemscope sequence`: a turntable or a rock as numbered PNGs, whole or one shard of it.

use std::path::PathBuf;

use anyhow::Result;

use super::{SceneArgs, print_model, scene_from_args};
use crate::render::offline::{Export, ExportJob, Outcome, shard_frames};
use crate::render::output;

/// `I/N` with 1 ≤ I ≤ N (checked against the frame count when the sequence starts).
pub(super) fn parse_shard(s: &str) -> Result<(u32, u32), String> {
    let bad = || format!("`{s}`: a shard is I/N, e.g. 2/8");
    let (i, n) = s.split_once('/').ok_or_else(bad)?;
    let (i, n): (u32, u32) = (
        i.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if i == 0 || i > n {
        return Err(format!("`{s}`: I must be 1 to N"));
    }
    Ok((i, n))
}

pub(super) fn sequence_cmd(
    args: &SceneArgs,
    dir: PathBuf,
    frames: u32,
    shard: Option<(u32, u32)>,
    rock: bool,
    spp: Option<u32>,
    png16: bool,
) -> Result<()> {
    if let Some((i, n)) = shard {
        shard_frames(frames, i, n).map_err(anyhow::Error::msg)?;
    }
    let scene = scene_from_args(args)?;
    print_model(&scene);
    let job = ExportJob::Sequence {
        desc: scene.desc.clone(),
        motion: if rock {
            crate::scene::instruments::Motion::Rock
        } else {
            crate::scene::instruments::Motion::Turntable
        },
        frames,
        spp: spp.unwrap_or(scene.desc.render.spp),
        dir: dir.clone(),
        png_depth: if png16 {
            output::PngDepth::Sixteen
        } else {
            output::PngDepth::Eight
        },
        shard,
    };
    let threads = args
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(2, |n| n.get()));
    let export = Export::start(job, threads).map_err(anyhow::Error::msg)?;
    let count = match shard {
        Some((i, n)) => shard_frames(frames, i, n).map_or(frames, |r| r.end - r.start),
        None => frames,
    };
    let bar = super::progress::counting(u64::from(count), "frames");
    while !export.is_finished() {
        bar.set_position((f64::from(export.progress()) * f64::from(count)) as u64);
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    bar.finish_and_clear();
    match export.wait() {
        Outcome::Saved(paths) => {
            println!("wrote {} frames in {}", paths.len(), dir.display());
            Ok(())
        }
        Outcome::Cancelled(_) => anyhow::bail!("cancelled"),
        Outcome::Failed(e, kept) => anyhow::bail!("{e} ({} frames were written)", kept.len()),
    }
}
