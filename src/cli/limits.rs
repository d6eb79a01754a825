//! The ranges of the command line's numeric flags, and the render pool they size
//! (docs/reliability.md).

use anyhow::{Context, Result};

/// Samples per pixel a command accepts: 2²⁴ is days of rendering at any size, and keeps
/// every per-pixel count far inside 32 bits even at the adaptive sampler's highest rate.
pub(super) const SPP_RANGE: std::ops::RangeInclusive<i64> = 1..=(1 << 24);
/// Frames of a sequence.
pub(super) const FRAMES_RANGE: std::ops::RangeInclusive<i64> = 1..=100_000;
/// Render threads per core: more only adds switching (and 10⁵ threads never start).
const THREADS_PER_CORE: usize = 4;
/// The longest `--time`: about 11.6 days.
pub(super) const MAX_TIME_S: f64 = 1e6;

pub(super) fn pool(threads: Option<usize>) -> Result<rayon::ThreadPool> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(t) = threads {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let max = THREADS_PER_CORE * cores;
        if !(1..=max).contains(&t) {
            anyhow::bail!(
                "--threads must be 1 to {max} ({THREADS_PER_CORE} × this machine's {cores} cores)"
            );
        }
        b = b.num_threads(t);
    }
    b.build().context("cannot start render threads")
}
