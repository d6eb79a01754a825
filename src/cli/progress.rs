//! The progress bars of the long commands (`render`, `reference`, `sequence`, `stability`,
//! `chart`): one style, with the time taken and an estimate of the time left. indicatif draws
//! on stderr and hides the bar when stderr is not a terminal, so logs and CI output stay clean.

use indicatif::{ProgressBar, ProgressStyle};

/// A bar counting `len` things named `unit` (samples, frames, cases).
pub fn counting(len: u64, unit: &str) -> ProgressBar {
    styled(
        ProgressBar::new(len),
        &format!("{{elapsed_precise}} [{{bar:40}}] {{pos}}/{{len}} {unit}, {{eta}} left {{msg}}"),
    )
}

/// A bar over a fraction of the work done, set with [`set_fraction`].
pub fn fraction() -> ProgressBar {
    styled(
        ProgressBar::new(FRACTION_STEPS),
        "{elapsed_precise} [{bar:40}] {percent}%, {eta} left {msg}",
    )
}

const FRACTION_STEPS: u64 = 1000;

/// Moves a [`fraction`] bar to `f` (0–1) of the work.
pub fn set_fraction(bar: &ProgressBar, f: f64) {
    bar.set_position((f.clamp(0.0, 1.0) * FRACTION_STEPS as f64) as u64);
}

fn styled(bar: ProgressBar, template: &str) -> ProgressBar {
    bar.with_style(
        ProgressStyle::with_template(template)
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    )
}
