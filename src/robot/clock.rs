//! Robot time. Every robot has a clock in milliseconds that starts at 0 and
//! advances by the duration of each command. A paced clock also sleeps so
//! that robot time keeps step with the wall clock (people can watch); a
//! virtual clock does not sleep, so runs are instant and identical.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

pub trait Clock {
    /// Robot time now, in ms.
    fn now(&self) -> i64;
    /// Lets `ms` of robot time pass. Fails only when interrupted.
    fn advance(&mut self, ms: i64) -> Result<(), String>;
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

    fn advance(&mut self, ms: i64) -> Result<(), String> {
        self.now = self.now.saturating_add(ms.max(0));
        Ok(())
    }
}

/// Robot time paced to the wall clock.
#[derive(Debug)]
pub struct PacedClock {
    now: i64,
    start: Instant,
    interrupt: Option<Arc<AtomicBool>>,
}

impl PacedClock {
    pub fn new(interrupt: Option<Arc<AtomicBool>>) -> PacedClock {
        PacedClock {
            now: 0,
            start: Instant::now(),
            interrupt,
        }
    }
}

impl Clock for PacedClock {
    fn now(&self) -> i64 {
        self.now
    }

    fn advance(&mut self, ms: i64) -> Result<(), String> {
        self.now = self.now.saturating_add(ms.max(0));
        let due = self.start + Duration::from_millis(self.now as u64);
        loop {
            if let Some(flag) = &self.interrupt {
                if flag.load(Ordering::Relaxed) {
                    return Err("interrupted".to_string());
                }
            }
            let now = Instant::now();
            if now >= due {
                return Ok(());
            }
            // Short slices so Ctrl-C is noticed quickly.
            std::thread::sleep((due - now).min(Duration::from_millis(20)));
        }
    }
}
