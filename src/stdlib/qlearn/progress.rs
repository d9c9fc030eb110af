//! The progress bar shown while a long training runs: only on a terminal
//! (stderr), and only once training has run for about a second, so short
//! runs and redirected output stay quiet.

use std::io::IsTerminal;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// How long training runs before the bar appears.
pub const DELAY: Duration = Duration::from_millis(1000);

pub struct Progress {
    total: u64,
    start: Instant,
    enabled: bool,
    bar: Option<ProgressBar>,
}

impl Progress {
    /// A bar for `total` episodes; it stays hidden unless stderr is a
    /// terminal.
    pub fn new(total: u64) -> Progress {
        Progress {
            total,
            start: Instant::now(),
            enabled: std::io::stderr().is_terminal(),
            bar: None,
        }
    }

    /// Reports that `episode` episodes are done.
    pub fn update(&mut self, episode: u64) {
        if !self.enabled {
            return;
        }
        if self.bar.is_none() {
            if self.start.elapsed() < DELAY {
                return;
            }
            let bar = ProgressBar::with_draw_target(Some(self.total), ProgressDrawTarget::stderr());
            let style = ProgressStyle::with_template(
                "qlearn.train [{bar:32.cyan/blue}] {human_pos}/{human_len} episodes, {elapsed} elapsed, about {eta} left",
            );
            if let Ok(style) = style {
                bar.set_style(style.progress_chars("=> "));
            }
            self.bar = Some(bar);
        }
        if let Some(bar) = &self.bar {
            bar.set_position(episode);
        }
    }

    /// Removes the bar (training finished or stopped).
    pub fn finish(self) {
        if let Some(bar) = self.bar {
            bar.finish_and_clear();
        }
    }
}
