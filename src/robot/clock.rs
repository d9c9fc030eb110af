//! Robot time. Every robot has a clock in milliseconds that starts at 0 and
//! advances by the duration of each command. A paced clock also sleeps so
//! that robot time keeps step with the wall clock (people can watch); a
//! virtual clock does not sleep, so runs are instant and identical.

use std::time::{Duration, Instant};

use crate::stop::{Stop, Timed};
use crate::sync::{Interrupt, Woke};

pub trait Clock {
    /// Robot time now, in ms.
    fn now(&self) -> i64;
    /// Lets `ms` of robot time pass: `Ready` once it has passed here,
    /// `Pending` when it passes while the program is suspended (a robot of
    /// a virtual-time scenario, see [`Timed`]). Stops with
    /// [`Stop::Interrupted`] when the interrupt flag is raised; robot time
    /// ([`now`](Clock::now)) is then where it had got to, so a target can
    /// tell how far the interrupted command went. Fails, without moving,
    /// when robot time would overflow (targets check first, see
    /// [`Pod::apply_within`](crate::robot::pod::Pod::apply_within)).
    fn advance(&mut self, ms: i64) -> Timed;
    /// `ms` of robot time passed while the robot waited for something
    /// outside it (a message): the time is already gone, so nothing sleeps.
    fn passed(&mut self, ms: i64) {
        let _ = self.advance(ms);
    }
    /// Whether robot time keeps step with the wall clock (a command's
    /// [`advance`](Clock::advance) sleeps while it runs).
    fn paced(&self) -> bool {
        false
    }
}

/// Robot time `ms` after `now` (a negative `ms` is none), or the
/// failure of a clock that would overflow.
pub fn later(now: i64, ms: i64) -> Result<i64, Stop> {
    now.checked_add(ms.max(0)).ok_or_else(|| {
        Stop::Failed(format!(
            "robot time would overflow: {now} ms + {ms} ms is past {} ms",
            i64::MAX
        ))
    })
}

/// The wall-clock instant `ms` after `start` (`None`: beyond what an
/// `Instant` holds, never).
fn instant_at(start: Instant, ms: i64) -> Option<Instant> {
    start.checked_add(Duration::from_millis(u64::try_from(ms).unwrap_or(0)))
}

/// Robot time that runs as fast as the CPU allows.
#[derive(Debug, Default)]
pub struct VirtualClock {
    now: i64,
}

impl VirtualClock {
    pub fn new() -> VirtualClock {
        VirtualClock::default()
    }
}

impl Clock for VirtualClock {
    fn now(&self) -> i64 {
        self.now
    }

    fn advance(&mut self, ms: i64) -> Timed {
        self.now = later(self.now, ms)?;
        Ok(std::task::Poll::Ready(()))
    }
}

/// How late a paced command may start and still end on time (see
/// [`PacedClock::advance`]).
pub const SLACK: Duration = Duration::from_millis(50);

/// Robot time paced to the wall clock.
#[derive(Debug)]
pub struct PacedClock {
    now: i64,
    start: Instant,
    /// What ends a wait early (`None` given: one never raised).
    interrupt: Interrupt,
}

impl PacedClock {
    pub fn new(interrupt: Option<Interrupt>) -> PacedClock {
        PacedClock {
            now: 0,
            start: Instant::now(),
            interrupt: interrupt.unwrap_or_default(),
        }
    }

    /// Sleeps until `due` (`None`: never), in one wait that a raised
    /// interrupt ends at once.
    fn sleep_until(&self, due: Option<Instant>) -> Woke {
        self.interrupt.sleep_until_or_never(due)
    }
}

impl Clock for PacedClock {
    fn now(&self) -> i64 {
        self.now
    }

    fn paced(&self) -> bool {
        true
    }

    fn passed(&mut self, ms: i64) {
        // Time that really passed: it cannot reach the end of an i64.
        self.now = later(self.now, ms).unwrap_or(self.now);
        // Robot time and the wall clock agree again from here.
        if let Some(start) = Instant::now().checked_sub(Duration::from_millis(self.now as u64)) {
            self.start = start;
        }
    }

    fn advance(&mut self, ms: i64) -> Timed {
        // A command starts when the previous one has finished or now,
        // whichever is later: time spent idle (computing, or at a REPL
        // prompt) is not made up for by running later commands instantly.
        // Up to SLACK late (waking up, a little computing between
        // commands) is made up for, so a robot that does `synchronize(100)`
        // in a loop keeps 10 Hz of the wall clock, not of the wall clock
        // less every step's overhead.
        let wall = Instant::now();
        let next = later(self.now, ms)?;
        if instant_at(self.start, self.now).is_some_and(|prev_end| wall > prev_end + SLACK) {
            if let Some(start) = wall.checked_sub(Duration::from_millis(self.now as u64)) {
                self.start = start;
            }
        }
        let before = self.now;
        self.now = next;
        // `None`: so far ahead that it never comes (only an interrupt ends it).
        let due = instant_at(self.start, self.now);
        if self.sleep_until(due) == Woke::Raised {
            // Robot time stops where the interrupted command was.
            let reached = i64::try_from(self.start.elapsed().as_millis()).unwrap_or(i64::MAX);
            self.now = reached.clamp(before, self.now);
            return Err(Stop::Interrupted);
        }
        Ok(std::task::Poll::Ready(()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Time spent waiting for a message is counted on either clock, at
    /// once: a wait that timed out leaves robot time at its deadline.
    #[test]
    fn time_that_passed_outside_the_robot_is_counted_without_sleeping() {
        let mut v = VirtualClock::new();
        v.passed(500);
        v.passed(-5);
        assert_eq!(v.now(), 500);
        let mut p = PacedClock::new(None);
        let t = Instant::now();
        p.passed(1000);
        assert_eq!(p.now(), 1000);
        assert!(t.elapsed() < Duration::from_millis(500), "{:?}", t.elapsed());
    }

    #[test]
    fn paced_commands_take_their_time_even_after_idling() {
        let mut c = PacedClock::new(None);
        std::thread::sleep(Duration::from_millis(60));
        let t = Instant::now();
        assert!(c.advance(50).is_ok());
        assert!(t.elapsed() >= Duration::from_millis(50));
        assert_eq!(c.now(), 50);
    }

    #[test]
    fn a_little_lateness_is_made_up_for_and_a_long_idle_is_not() {
        let mut c = PacedClock::new(None);
        assert!(c.advance(20).is_ok());
        let anchor = c.start;
        // A step's overhead, well under SLACK: robot time keeps the wall
        // clock's pace from the same start.
        std::thread::sleep(Duration::from_millis(2));
        assert!(c.advance(20).is_ok());
        assert_eq!(c.start, anchor, "re-anchored after a little lateness");
        // Idle for longer than SLACK: robot time starts again from now.
        std::thread::sleep(SLACK + Duration::from_millis(30));
        let t = Instant::now();
        assert!(c.advance(20).is_ok());
        assert!(c.start > anchor);
        assert!(t.elapsed() >= Duration::from_millis(20));
        assert_eq!(c.now(), 60);
    }

    #[test]
    fn interrupted_advance_stops_robot_time_where_it_was() {
        let flag = Interrupt::new();
        let mut c = PacedClock::new(Some(flag.clone()));
        assert!(c.advance(10).is_ok());
        let setter = flag.raise_after(Duration::from_millis(50));
        assert_eq!(c.advance(600_000), Err(Stop::Interrupted));
        let _ = setter.join();
        assert!(c.now() >= 10 && c.now() < 600_000, "robot time {}", c.now());
    }

    /// A paced wait of seconds ends as soon as another thread raises the
    /// interrupt: well before its deadline, robot time where it had got to.
    #[test]
    fn a_paced_wait_of_seconds_ends_promptly_when_raised() {
        let flag = Interrupt::new();
        let mut c = PacedClock::new(Some(flag.clone()));
        let raiser = flag.raise_after(Duration::from_millis(100));
        let t = Instant::now();
        assert_eq!(c.advance(5_000), Err(Stop::Interrupted));
        let took = t.elapsed();
        let _ = raiser.join();
        assert!(
            took >= Duration::from_millis(100),
            "ended before the raise: {took:?}"
        );
        assert!(
            took < Duration::from_millis(2_500),
            "slept on past the raise: {took:?}"
        );
        assert!((100..2_500).contains(&c.now()), "robot time {}", c.now());
    }

    /// Raised before the command: it does not sleep, and robot time stays
    /// where the wall clock is (not at the command's end).
    #[test]
    fn a_paced_wait_raised_before_it_starts_returns_at_once() {
        let flag = Interrupt::new();
        flag.raise();
        let mut c = PacedClock::new(Some(flag));
        let t = Instant::now();
        assert_eq!(c.advance(5_000), Err(Stop::Interrupted));
        assert!(t.elapsed() < Duration::from_millis(2_500), "{:?}", t.elapsed());
        assert!(c.now() < 2_500, "robot time {}", c.now());
    }
}
