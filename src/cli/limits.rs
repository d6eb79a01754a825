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

/// Samples that came out NaN or infinite are zeroed and counted; past this fraction of all
/// samples a render fails instead of writing (pbrt-v4 stops at the first): a stray one is a
/// rounding corner, more is a bug that would darken the image without a word.
pub const MAX_BAD_FRACTION: f64 = 1e-6;

/// The verdict on a render's NaN/Inf samples out of `samples`: nothing to say, a warning, or
/// (past [`MAX_BAD_FRACTION`]) an error; both name the pixel and sample of the first, which
/// the same scene and seed reproduce.
pub fn bad_samples(
    stats: &crate::render::film::WaveStats,
    samples: u64,
) -> Result<Option<String>, String> {
    if stats.bad_samples == 0 {
        return Ok(None);
    }
    let at = stats.first_bad.map_or(String::new(), |b| {
        format!(
            "; the first at pixel ({}, {}), sample {} (the same scene and seed reproduce it)",
            b.x, b.y, b.sample
        )
    });
    let what = format!(
        "{} of {samples} samples were NaN or infinite{at}",
        stats.bad_samples
    );
    if stats.bad_samples as f64 > MAX_BAD_FRACTION * samples as f64 {
        Err(format!(
            "{what}: more than one in {:.0}, so nothing was written",
            1.0 / MAX_BAD_FRACTION
        ))
    } else {
        Ok(Some(format!("warning: {what}; they were zeroed")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::film::{BadSample, WaveStats};

    /// None is silent, one in a million warns, more fails; both name where to look.
    #[test]
    fn bad_samples_warn_then_fail_naming_the_first() {
        let mut stats = WaveStats::default();
        assert_eq!(bad_samples(&stats, 1000), Ok(None));
        stats.bad_samples = 1;
        stats.first_bad = Some(BadSample {
            x: 3,
            y: 4,
            sample: 5,
        });
        let w = bad_samples(&stats, 2_000_000)
            .expect("a warning")
            .expect("said");
        assert!(w.contains("pixel (3, 4), sample 5"), "{w}");
        let e = bad_samples(&stats, 1000).expect_err("too many");
        assert!(
            e.contains("pixel (3, 4), sample 5") && e.contains("nothing was written"),
            "{e}"
        );
    }
}
