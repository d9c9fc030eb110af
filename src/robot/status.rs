//! A one-line status on the terminal while a real-time run waits for its
//! robot: the robot time and the command in progress, as the training
//! progress bar shows the training's. A decorator around any [`Robot`]: the
//! interpreter knows nothing of it.
//!
//! The line appears only while a command has been running for a moment
//! (short commands never show it) and is cleared before the command
//! returns, so it never mixes with what the program prints between
//! commands. Its thread sleeps while no command runs (a command that
//! starts wakes it) and ticks only while one shows its line. Uses the
//! robot layer, the base's locks and indicatif, nothing else.

use std::sync::{Arc, Condvar, Mutex};
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use super::{Command, Robot, RobotError};
use crate::source::Span;
use crate::sync::{lock, wait, wait_timeout};

/// How long a command runs before its status line appears.
pub const DELAY: Duration = Duration::from_millis(400);

/// How often a line that shows moves its robot time on.
const TICK: Duration = Duration::from_millis(100);

/// The command in progress, as the ticker thread sees it.
#[derive(Default)]
struct Current {
    /// When it started, robot time then (ms), and its text.
    running: Option<(Instant, i64, String)>,
    bar: Option<ProgressBar>,
    done: bool,
    /// The ticker sleeps until told (no command runs).
    idle: bool,
}

/// The command in progress and what wakes the ticker.
#[derive(Default)]
struct Shared {
    current: Mutex<Current>,
    changed: Condvar,
}

pub struct StatusRobot {
    inner: Box<dyn Robot>,
    shared: Arc<Shared>,
}

/// The status text: robot time (paced to the wall clock, so it moves on
/// with the time the command has taken) and the command.
fn line(start_ms: i64, since: Duration, text: &str) -> String {
    let ms = start_ms.saturating_add(since.as_millis() as i64);
    format!("robot time {:.1} s · {text}", ms as f64 / 1000.0)
}

impl StatusRobot {
    /// Wraps `inner`; a thread keeps the line up to date while commands run.
    pub fn new(inner: Box<dyn Robot>) -> StatusRobot {
        let shared = Arc::new(Shared::default());
        let ticking = shared.clone();
        // Without the thread there is simply no status line.
        let _ = std::thread::Builder::new()
            .name("rsx-status".into())
            .spawn(move || ticker(ticking));
        StatusRobot { inner, shared }
    }

    fn begin(&mut self, text: String) {
        let now = self.inner.now_ms();
        let mut c = lock(&self.shared.current);
        c.running = Some((Instant::now(), now, text));
        if c.idle {
            self.shared.changed.notify_one();
        }
    }

    fn end(&mut self) {
        let mut c = lock(&self.shared.current);
        c.running = None;
        if let Some(bar) = c.bar.take() {
            bar.finish_and_clear();
        }
    }

    fn around<T>(&mut self, text: String, f: impl FnOnce(&mut dyn Robot) -> T) -> T {
        self.begin(text);
        let out = f(self.inner.as_mut());
        self.end();
        out
    }
}

impl Drop for StatusRobot {
    fn drop(&mut self) {
        self.end();
        lock(&self.shared.current).done = true;
        self.shared.changed.notify_one();
    }
}

/// Shows the line once a command has run for [`DELAY`], and moves its
/// robot time on every [`TICK`]; sleeps while no command runs.
fn ticker(shared: Arc<Shared>) {
    let mut c = lock(&shared.current);
    loop {
        if c.done {
            return;
        }
        let Some((started, start_ms, text)) = c.running.clone() else {
            c.idle = true;
            c = wait(&shared.changed, c);
            c.idle = false;
            continue;
        };
        let since = started.elapsed();
        if since < DELAY {
            c = wait_timeout(&shared.changed, c, DELAY - since);
            continue;
        }
        let msg = line(start_ms, since, &text);
        match &c.bar {
            Some(bar) => bar.set_message(msg),
            None => {
                let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr());
                if let Ok(style) = ProgressStyle::with_template("{spinner} {msg}") {
                    bar.set_style(style);
                }
                bar.set_message(msg);
                bar.tick();
                c.bar = Some(bar);
            }
        }
        c = wait_timeout(&shared.changed, c, TICK);
    }
}

impl Robot for StatusRobot {
    crate::robot::forward::forward!(
        inner: pos, prop, sensor, now_ms, label, read_clock, messaging_allowed, waited, time_passed, next_wake, macro_start, macro_step, macro_end, pod, servo_count, world, pose, motion, watch_motions,
    );
    fn exec(&mut self, cmd: &Command) -> crate::stop::Timed<RobotError> {
        self.around(cmd.to_string(), |r| r.exec(cmd))
    }
    fn exec_at(&mut self, cmd: &Command, origin: Span) -> crate::stop::Timed<RobotError> {
        self.around(cmd.to_string(), |r| r.exec_at(cmd, origin))
    }
    fn exec_native(
        &mut self,
        text: &str,
        parsed: Result<&Command, &super::Refusal>,
    ) -> crate::stop::Timed<super::NativeError> {
        self.around(text.to_string(), |r| r.exec_native(text, parsed))
    }
    fn sleep_ms(&mut self, ms: i64) -> crate::stop::Timed {
        self.around(format!("waiting {ms} ms"), |r| r.sleep_ms(ms))
    }
    fn stop(&mut self) {
        self.end();
        self.inner.stop()
    }
    fn reset(&mut self) -> crate::stop::Timed<RobotError> {
        self.around("restart".into(), |r| r.reset())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_line_shows_robot_time_and_the_command() {
        assert_eq!(
            line(1200, Duration::from_millis(850), "move 1 to 500"),
            "robot time 2.0 s · move 1 to 500"
        );
    }
}
