//! A robot's inbox: what a link's reader thread received and the program
//! has not taken yet, bounded in bytes. When a message does not fit, the
//! oldest messages make room for it: they are dropped and counted by kind
//! ([`Stats`], which `msg.stats()` reports), so a robot that never reads —
//! one that only sends — keeps reading its link and is never cut off
//! from the others, and its memory stays bounded. A `halt` is never
//! dropped, and it stops the program the moment it is pushed.
//!
//! Waiting ([`Inbox::take`]) is one sleep, to the deadline or until a
//! message comes; it ends at once when the program's interrupt is raised
//! (Ctrl-C, a halt), which wakes it ([`Wake`]).
//!
//! Uses only `net::wire`, `net::route`, `net::HaltSignal` and the base.

use std::collections::{BTreeMap, VecDeque};
use std::sync::{Arc, Condvar, Mutex, MutexGuard, Weak};
use std::time::{Duration, Instant};

use crate::net::halt::HaltSignal;
use crate::net::route::halt_reason;
use crate::net::wire::Message;
use crate::sync::Wake;

/// Bytes an inbox holds before its oldest messages are dropped: a robot
/// busy for a while may fall this far behind.
pub const DEFAULT_LIMIT: usize = 8 * 1024 * 1024;

/// The longest a blocking wait that cannot be woken by the interrupt (a
/// socket read) goes without looking at it.
pub const SLICE: Duration = Duration::from_millis(20);

/// What a link counted: messages received, and those dropped unread (by
/// kind) because the robot did not take them in time, or because they
/// were over the size limit.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    pub received: u64,
    pub dropped: u64,
    pub dropped_kinds: BTreeMap<String, u64>,
    /// Messages refused for their size (counted in `dropped` too).
    pub oversized: u64,
    /// Messages received twice and dropped the second time.
    pub duplicates: u64,
    /// Connections made again after a loss.
    pub reconnects: u64,
}

impl Stats {
    /// Counts a message dropped unread.
    pub fn drop_kind(&mut self, kind: &str) {
        self.dropped += 1;
        match self.dropped_kinds.get_mut(kind) {
            Some(n) => *n += 1,
            None => {
                self.dropped_kinds.insert(kind.to_string(), 1);
            }
        }
    }

    /// Adds `other`'s counts to these.
    pub fn add(&mut self, other: &Stats) {
        self.received += other.received;
        self.dropped += other.dropped;
        self.oversized += other.oversized;
        self.duplicates += other.duplicates;
        self.reconnects += other.reconnects;
        for (k, n) in &other.dropped_kinds {
            *self.dropped_kinds.entry(k.clone()).or_default() += n;
        }
    }
}

struct State {
    queue: VecDeque<(Message, usize)>,
    bytes: usize,
    /// Set when the link is closed for good.
    shut: bool,
    /// Threads waiting for something to arrive: the condition variable is
    /// signalled only when someone waits on it (signalling is a system
    /// call even when no one does).
    waiting: usize,
    stats: Stats,
}

pub struct Inbox {
    core: Arc<Core>,
    limit: usize,
    halt: HaltSignal,
}

/// What a waiting taker sleeps on; the interrupt wakes it too.
struct Core {
    state: Mutex<State>,
    /// Signalled when something arrives, and when the program is
    /// interrupted.
    arrived: Condvar,
}

impl Wake for Core {
    fn wake(&self) {
        // Under the lock: a taker between its look at the flag and its
        // wait is not missed.
        let s = crate::sync::lock(&self.state);
        if s.waiting > 0 {
            self.arrived.notify_all();
        }
    }
}

impl Inbox {
    pub fn new(limit: usize, halt: HaltSignal) -> Inbox {
        let core = Arc::new(Core {
            state: Mutex::new(State {
                queue: VecDeque::new(),
                bytes: 0,
                shut: false,
                waiting: 0,
                stats: Stats::default(),
            }),
            arrived: Condvar::new(),
        });
        let waker: Arc<dyn Wake> = core.clone();
        let waker: Weak<dyn Wake> = Arc::downgrade(&waker);
        halt.flag().on_raise(waker);
        Inbox {
            core,
            limit: limit.max(1),
            halt,
        }
    }

    fn lock(&self) -> MutexGuard<'_, State> {
        crate::sync::lock(&self.core.state)
    }

    /// Queues a received message of `size` wire bytes; never waits. When
    /// the inbox is over its limit the oldest messages (never a `halt`)
    /// are dropped and counted. A `halt` stops the program at once.
    pub fn push(&self, m: Message, size: usize) {
        if crate::net::route::is_halt(&m) {
            self.halt.raise(halt_reason(&m));
        }
        let mut s = self.lock();
        if s.shut {
            return;
        }
        s.stats.received += 1;
        s.bytes += size;
        s.queue.push_back((m, size));
        while s.bytes > self.limit {
            let oldest = s.queue.iter().position(|(m, _)| !crate::net::route::is_halt(m));
            let Some((old, n)) = oldest.and_then(|i| s.queue.remove(i)) else {
                break;
            };
            s.bytes -= n;
            s.stats.drop_kind(&old.kind);
        }
        if s.waiting > 0 {
            self.core.arrived.notify_all();
        }
    }

    /// Counts a message that was never queued (over the size limit).
    pub fn refused(&self, kind: &str) {
        let mut s = self.lock();
        s.stats.received += 1;
        s.stats.oversized += 1;
        s.stats.drop_kind(kind);
    }

    /// Counts a message received a second time (and dropped).
    pub fn duplicate(&self) {
        self.lock().stats.duplicates += 1;
    }

    /// Stops the program for a `halt` that did not go through the inbox.
    pub fn raise_halt(&self, m: &Message) {
        self.halt.raise(halt_reason(m));
    }

    /// Whether the program was told to stop (Ctrl-C, a halt): waits end.
    pub fn stopping(&self) -> bool {
        self.halt.stopping()
    }

    /// Takes the next message, waiting up to `wait`; `None` also when the
    /// program is told to stop meanwhile.
    pub fn take(&self, wait: Duration) -> Option<Message> {
        let deadline = Instant::now() + wait;
        let mut s = self.lock();
        loop {
            if let Some((item, size)) = s.queue.pop_front() {
                s.bytes -= size;
                return Some(item);
            }
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() || s.shut || self.stopping() {
                return None;
            }
            s.waiting += 1;
            s = crate::sync::wait_timeout(&self.core.arrived, s, left);
            s.waiting -= 1;
        }
    }

    /// Bytes waiting now.
    pub fn bytes(&self) -> usize {
        self.lock().bytes
    }

    /// Messages waiting now.
    pub fn len(&self) -> usize {
        self.lock().queue.len()
    }

    /// Whether nothing waits.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// What was counted so far.
    pub fn stats(&self) -> Stats {
        self.lock().stats.clone()
    }

    /// Closes the inbox: waiting readers give up.
    pub fn shut(&self) {
        let mut s = self.lock();
        s.shut = true;
        self.core.arrived.notify_all();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sync::Interrupt;

    fn m(kind: &str) -> Message {
        Message {
            from: "A".into(),
            to: None,
            kind: kind.into(),
            data: serde_json::Value::Null,
            time: 0,
        }
    }

    fn kind(i: Option<Message>) -> Option<String> {
        i.map(|m| m.kind)
    }

    #[test]
    fn a_full_inbox_drops_its_oldest_messages_and_counts_them_by_kind() {
        let inbox = Inbox::new(100, HaltSignal::default());
        inbox.push(m("a"), 40);
        inbox.push(m("b"), 40);
        inbox.push(m("c"), 40);
        inbox.push(m("c"), 40);
        assert_eq!(inbox.bytes(), 80);
        assert_eq!(kind(inbox.take(Duration::ZERO)).as_deref(), Some("c"));
        let s = inbox.stats();
        assert_eq!((s.received, s.dropped), (4, 2));
        assert_eq!(
            s.dropped_kinds.into_iter().collect::<Vec<_>>(),
            vec![("a".to_string(), 1), ("b".to_string(), 1)]
        );
    }

    #[test]
    fn a_halt_is_never_dropped_and_stops_the_program_at_once() {
        let flag = Interrupt::new();
        let halt = HaltSignal::new(flag.clone());
        let inbox = Inbox::new(20, halt.clone());
        inbox.push(m("halt"), 10);
        assert!(flag.is_raised());
        assert_eq!(halt.reason().as_deref(), Some("halt (from A)"));
        for _ in 0..5 {
            inbox.push(m("x"), 10);
        }
        assert_eq!(kind(inbox.take(Duration::ZERO)).as_deref(), Some("halt"));
        assert_eq!(kind(inbox.take(Duration::ZERO)).as_deref(), Some("x"));
        assert!(inbox.take(Duration::ZERO).is_none());
        assert_eq!(inbox.stats().dropped, 4);
    }

    #[test]
    fn a_waiting_taker_is_woken_at_once() {
        let inbox = Arc::new(Inbox::new(100, HaltSignal::default()));
        let taker = {
            let inbox = inbox.clone();
            std::thread::spawn(move || {
                let t = Instant::now();
                (kind(inbox.take(Duration::from_secs(20))), t.elapsed())
            })
        };
        std::thread::sleep(Duration::from_millis(100));
        inbox.push(m("a"), 10);
        let (got, took) = taker.join().unwrap();
        assert_eq!(got.as_deref(), Some("a"));
        assert!(took < Duration::from_secs(10), "the taker slept to its timeout");
    }

    #[test]
    fn an_interrupt_ends_a_wait_at_once() {
        let flag = Interrupt::new();
        let inbox = Arc::new(Inbox::new(100, HaltSignal::new(flag.clone())));
        let taker = {
            let inbox = inbox.clone();
            std::thread::spawn(move || {
                let t = Instant::now();
                (inbox.take(Duration::from_secs(30)).is_none(), t.elapsed())
            })
        };
        std::thread::sleep(Duration::from_millis(100));
        let t = Instant::now();
        flag.raise();
        let (none, _) = taker.join().unwrap();
        assert!(none);
        // Scheduling on a loaded machine may add to it; 30 s is what an
        // uninterruptible wait would take.
        assert!(t.elapsed() < Duration::from_secs(5), "{:?}", t.elapsed());
    }
}
