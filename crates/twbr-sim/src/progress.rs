//! A progress bar for long runs (indicatif), on stderr.
//!
//! It appears only when enabled (the CLI enables it when stdout is a terminal
//! and `--quiet` is not given) and only once a run has taken longer than
//! [`DELAY`], so short runs print nothing.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::time::{Duration, Instant};

/// How long a run goes before the bar appears.
pub const DELAY: Duration = Duration::from_secs(1);

/// Progress of one run, in rows.
pub struct Progress {
    bar: Option<ProgressBar>,
    label: String,
    enabled: bool,
    start: Instant,
}

impl Progress {
    /// A progress reporter; `label` names the run (e.g. `fall (derived)`).
    pub fn new(enabled: bool, label: impl Into<String>) -> Progress {
        Progress {
            bar: None,
            label: label.into(),
            enabled,
            start: Instant::now(),
        }
    }

    /// Row `k` of `n` is done.
    pub fn update(&mut self, k: usize, n: usize) {
        if !self.enabled {
            return;
        }
        // A look at the clock (tens of ns) is cheap next to a row (at least
        // one step of the integrator, microseconds).
        if self.bar.is_none() && self.start.elapsed() >= DELAY && k < n {
            let bar = ProgressBar::with_draw_target(Some(n as u64), ProgressDrawTarget::stderr());
            bar.set_style(
                ProgressStyle::with_template(
                    "{msg} [{bar:40}] {percent:>3}% ({pos}/{len} rows, {elapsed})",
                )
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("=> "),
            );
            bar.set_message(self.label.clone());
            self.bar = Some(bar);
        }
        if let Some(bar) = &self.bar {
            bar.set_position(k as u64);
        }
    }

    /// Removes the bar (if it was shown).
    pub fn finish(self) {
        if let Some(bar) = self.bar {
            bar.finish_and_clear();
        }
    }
}

impl Progress {
    /// Whether the bar is showing.
    pub fn is_visible(&self) -> bool {
        self.bar.is_some()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn disabled_never_shows() {
        let mut p = Progress::new(false, "x");
        std::thread::sleep(DELAY + Duration::from_millis(50));
        p.update(1, 10);
        assert!(!p.is_visible());
    }

    #[test]
    fn enabled_shows_only_after_the_delay_and_not_at_the_end() {
        let mut p = Progress::new(true, "x");
        p.update(1, 10);
        assert!(!p.is_visible(), "shown before the delay");
        std::thread::sleep(DELAY + Duration::from_millis(50));
        p.update(10, 10);
        assert!(!p.is_visible(), "shown for a finished run");
        p.update(2, 10);
        assert!(p.is_visible());
        p.finish();
    }
}
