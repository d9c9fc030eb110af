//! [`Interrupt`]: the flag that stops a running program (Ctrl-C, a halt,
//! a time limit), and the one way to sleep while watching it.
//!
//! Looking at the flag is one atomic load, as cheap as before. Sleeping is
//! one wait on a condition variable that [`Interrupt::raise`] signals: a
//! robot that paces its time or waits for a message wakes once, at its
//! deadline or the moment it is interrupted, not every few milliseconds to
//! look at the flag (at 20 ms that was 50 wake-ups a second per robot
//! process, 10 000 for a fleet of 200 on one machine).
//!
//! A wait on a condition variable of its own (a link's inbox) registers a
//! [`Wake`] with [`Interrupt::on_raise`]; a raise calls it, so that wait
//! ends at once too.
//!
//! Uses the one lock rule (`sync`) only.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Condvar, Mutex, Weak};
use std::time::Instant;

use super::{lock, wait, wait_timeout};

/// What is told when an [`Interrupt`] is raised (registered with
/// [`Interrupt::on_raise`]): a wait on a condition variable of its own
/// wakes. Called on the raising thread, with no lock of the interrupt
/// held; it must not block for long.
pub trait Wake: Send + Sync {
    fn wake(&self);
}

/// How a sleep ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Woke {
    /// The deadline came.
    Due,
    /// The interrupt was raised (before the sleep or during it).
    Raised,
}

/// A shared interrupt flag that wakes whoever sleeps on it. Clones share
/// the flag.
#[derive(Clone, Default)]
pub struct Interrupt(Arc<Inner>);

#[derive(Default)]
struct Inner {
    raised: AtomicBool,
    /// Held while a sleeper looks at the flag and while a raise signals:
    /// a raise between the look and the wait is not missed.
    gate: Mutex<()>,
    woken: Condvar,
    /// Waits elsewhere to wake on a raise (dropped ones are forgotten).
    wakers: Mutex<Vec<Weak<dyn Wake>>>,
}

impl std::fmt::Debug for Interrupt {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Interrupt")
            .field("raised", &self.is_raised())
            .finish()
    }
}

impl Interrupt {
    /// A flag not raised.
    pub fn new() -> Interrupt {
        Interrupt::default()
    }

    /// Whether it was raised (and not cleared since).
    #[inline]
    pub fn is_raised(&self) -> bool {
        self.0.raised.load(Ordering::Relaxed)
    }

    /// Raises the flag and wakes every sleeper and every registered
    /// [`Wake`]. Returns whether it was raised already.
    pub fn raise(&self) -> bool {
        let was = self.0.raised.swap(true, Ordering::SeqCst);
        drop(lock(&self.0.gate));
        self.0.woken.notify_all();
        let wakers: Vec<Arc<dyn Wake>> = lock(&self.0.wakers).iter().filter_map(Weak::upgrade).collect();
        for w in wakers {
            w.wake();
        }
        was
    }

    /// Lowers the flag (the REPL, after an interrupted entry); returns
    /// whether it was raised.
    pub fn clear(&self) -> bool {
        self.0.raised.swap(false, Ordering::SeqCst)
    }

    /// Calls `waker` at every later raise, for as long as it lives.
    pub fn on_raise(&self, waker: Weak<dyn Wake>) {
        let mut w = lock(&self.0.wakers);
        w.retain(|w| w.strong_count() > 0);
        w.push(waker);
    }

    /// Sleeps until `deadline`, or less when the flag is raised: one wait,
    /// whatever its length.
    pub fn sleep_until(&self, deadline: Instant) -> Woke {
        self.sleep_until_or_never(Some(deadline))
    }

    /// Sleeps until `deadline` (`None`: until the flag is raised).
    pub fn sleep_until_or_never(&self, deadline: Option<Instant>) -> Woke {
        let mut g = lock(&self.0.gate);
        loop {
            if self.0.raised.load(Ordering::SeqCst) {
                return Woke::Raised;
            }
            g = match deadline {
                Some(d) => {
                    let left = d.saturating_duration_since(Instant::now());
                    if left.is_zero() {
                        return Woke::Due;
                    }
                    wait_timeout(&self.0.woken, g, left)
                }
                None => wait(&self.0.woken, g),
            };
        }
    }
}

#[cfg(test)]
impl Interrupt {
    /// Raises this flag from another thread `after` from now (tests of
    /// waits that a raise must end).
    pub(crate) fn raise_after(&self, after: std::time::Duration) -> std::thread::JoinHandle<()> {
        let i = self.clone();
        std::thread::spawn(move || {
            std::thread::sleep(after);
            i.raise();
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::AtomicUsize;
    use std::time::Duration;

    #[test]
    fn a_long_sleep_ends_when_another_thread_raises() {
        let i = Interrupt::new();
        let t = Instant::now();
        let raiser = i.raise_after(Duration::from_millis(50));
        assert_eq!(i.sleep_until(t + Duration::from_secs(10)), Woke::Raised);
        let took = t.elapsed();
        let _ = raiser.join();
        assert!(
            took >= Duration::from_millis(50),
            "woke before the raise: {took:?}"
        );
        assert!(took < Duration::from_secs(5), "slept past the raise: {took:?}");
        assert!(i.is_raised());
    }

    #[test]
    fn a_sleep_without_deadline_ends_only_when_raised() {
        let i = Interrupt::new();
        let raiser = i.raise_after(Duration::from_millis(30));
        assert_eq!(i.sleep_until_or_never(None), Woke::Raised);
        let _ = raiser.join();
    }

    #[test]
    fn a_raise_before_the_sleep_returns_at_once_and_clear_lowers_it() {
        let i = Interrupt::new();
        assert!(!i.raise(), "raised before");
        assert!(i.raise(), "the second raise knows the first");
        let t = Instant::now();
        assert_eq!(i.sleep_until(t + Duration::from_secs(10)), Woke::Raised);
        assert!(t.elapsed() < Duration::from_secs(5), "{:?}", t.elapsed());
        assert!(i.clear());
        assert!(!i.is_raised());
        assert!(!i.clear());
        let t = Instant::now();
        assert_eq!(i.sleep_until(t + Duration::from_millis(20)), Woke::Due);
        assert!(t.elapsed() >= Duration::from_millis(20));
    }

    struct Count(AtomicUsize);
    impl Wake for Count {
        fn wake(&self) {
            self.0.fetch_add(1, Ordering::SeqCst);
        }
    }

    #[test]
    fn a_raise_calls_the_wakers_that_still_live() {
        let i = Interrupt::new();
        let kept = Arc::new(Count(AtomicUsize::new(0)));
        let kept_dyn: Arc<dyn Wake> = kept.clone();
        i.on_raise(Arc::downgrade(&kept_dyn));
        let gone: Arc<dyn Wake> = Arc::new(Count(AtomicUsize::new(0)));
        i.on_raise(Arc::downgrade(&gone));
        drop(gone);
        i.raise();
        assert_eq!(kept.0.load(Ordering::SeqCst), 1);
        // Registering forgets the dropped one.
        i.on_raise(Arc::downgrade(&kept_dyn));
        assert_eq!(lock(&i.0.wakers).len(), 2);
    }
}
