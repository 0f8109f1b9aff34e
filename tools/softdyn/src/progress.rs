//! Progress display on stderr (indicatif), drawn only when stderr is a terminal, so that logs,
//! pipes and tests see nothing of it.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::time::Duration;

/// Position units of a bar whose length is a fraction: 1000 per whole.
pub const PER_MILLE: u64 = 1000;

fn target() -> ProgressDrawTarget {
    if std::io::stderr().is_terminal() {
        ProgressDrawTarget::stderr_with_hz(8)
    } else {
        ProgressDrawTarget::hidden()
    }
}

/// A spinner with the elapsed wall time and a message (for stages of unknown length).
pub fn spinner(prefix: &str) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(None, target());
    let style = ProgressStyle::with_template("{spinner} {prefix} [{elapsed_precise}] {msg}")
        .unwrap_or_else(|_| ProgressStyle::default_spinner());
    bar.set_style(style);
    bar.set_prefix(prefix.to_owned());
    if !bar.is_hidden() {
        bar.enable_steady_tick(Duration::from_millis(200));
    }
    bar
}

/// A bar of [`PER_MILLE`] units with percentage, ETA and a message.
pub fn fraction_bar(prefix: &str) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(Some(PER_MILLE), target());
    let style = ProgressStyle::with_template(
        "{prefix} [{elapsed_precise}] {wide_bar} {percent:>3}% ETA {eta} {msg}",
    )
    .unwrap_or_else(|_| ProgressStyle::default_bar());
    bar.set_style(style);
    bar.set_prefix(prefix.to_owned());
    bar
}

/// `x` in [0, 1] as bar units, clamped (NaN counts as 0).
pub fn units(x: f64) -> u64 {
    if x.is_nan() {
        0
    } else {
        (x.clamp(0.0, 1.0) * PER_MILLE as f64).round() as u64
    }
}
