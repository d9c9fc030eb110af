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
                "qlearn.train [{bar:32.cyan/blue}] {human_pos}/{human_len} episodes, {elapsed} elapsed, {msg}",
            );
            if let Ok(style) = style {
                bar.set_style(style.progress_chars("=> "));
            }
            self.bar = Some(bar);
        }
        if let Some(bar) = &self.bar {
            bar.set_position(episode);
            bar.set_message(estimate(self.start.elapsed(), episode, self.total));
        }
    }

    /// Removes the bar (training finished or stopped).
    pub fn finish(self) {
        if let Some(bar) = self.bar {
            bar.finish_and_clear();
        }
    }
}

/// The time left, from the whole time so far and the share of episodes
/// done (indicatif's own estimate follows the recent rate, and the bar
/// appears only after a second, with many episodes done at once: it then
/// says "0s left" at a quarter of the way).
pub fn estimate(elapsed: Duration, done: u64, total: u64) -> String {
    if done == 0 || done >= total {
        return "estimating the time left".to_string();
    }
    let left = elapsed.as_secs_f64() * (total - done) as f64 / done as f64;
    format!(
        "about {} left",
        indicatif::HumanDuration(Duration::from_secs_f64(left))
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_estimate_is_in_proportion_to_the_work_done() {
        // A quarter done in 10 s: 30 s to go.
        assert_eq!(
            estimate(Duration::from_secs(10), 250, 1000),
            "about 30 seconds left"
        );
        assert_eq!(
            estimate(Duration::from_secs(3), 0, 1000),
            "estimating the time left"
        );
    }
}
