//! A robot's inbox: what a link's reader thread received and the program
//! has not taken yet, bounded in bytes. When it is full the reader waits
//! (so it stops reading, and the hub's or broker's rule for a client that
//! does not read applies) instead of growing without limit.
//!
//! Besides messages it carries the events a program must hear about once:
//! the connection was lost (`recv` reports `No connection` once), and the
//! answers of directory queries. A `halt` raises the halt signal the moment
//! it is pushed, before it waits for room.
//!
//! Uses only `net::wire` and `net::HaltSignal`.

use std::collections::VecDeque;
use std::sync::{Condvar, Mutex, MutexGuard};
use std::time::{Duration, Instant};

use crate::net::wire::Message;
use crate::net::HaltSignal;

/// Bytes an inbox holds before its reader waits: a robot busy for a while
/// may fall this far behind.
pub const DEFAULT_LIMIT: usize = 8 * 1024 * 1024;

/// What `Inbox::take` hands out.
#[derive(Debug)]
pub enum Incoming {
    Msg(Message),
    /// The connection went down (the link may come back by itself).
    Lost(String),
}

struct State {
    queue: VecDeque<(Incoming, usize)>,
    bytes: usize,
    /// Set when the link is closed for good: readers stop waiting for room.
    shut: bool,
    /// Threads waiting for something to arrive, and for room: a condition
    /// variable is signalled only when someone waits on it (signalling is
    /// a system call even when no one does).
    wait_arrival: usize,
    wait_room: usize,
}

pub struct Inbox {
    state: Mutex<State>,
    /// Signalled when something arrives.
    arrived: Condvar,
    /// Signalled when room is made.
    room: Condvar,
    limit: usize,
    halt: HaltSignal,
}

/// The reason a halt message gives, with its sender.
pub fn halt_reason(m: &Message) -> String {
    let reason = m
        .data
        .get("reason")
        .and_then(|r| r.as_str())
        .map(str::to_string)
        .unwrap_or_else(|| "halt".to_string());
    format!("{reason} (from {})", m.from)
}

impl Inbox {
    pub fn new(limit: usize, halt: HaltSignal) -> Inbox {
        Inbox {
            state: Mutex::new(State {
                queue: VecDeque::new(),
                bytes: 0,
                shut: false,
                wait_arrival: 0,
                wait_room: 0,
            }),
            arrived: Condvar::new(),
            room: Condvar::new(),
            limit: limit.max(1),
            halt,
        }
    }

    fn lock(&self) -> MutexGuard<'_, State> {
        // Nothing panics while holding it; the queue stays consistent.
        self.state.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Queues a received message of `size` wire bytes, waiting while the
    /// inbox is full. A `halt` stops the program at once. Returns false when
    /// the inbox was shut meanwhile.
    pub fn push(&self, m: Message, size: usize) -> bool {
        if m.kind == "halt" {
            self.halt.raise(halt_reason(&m));
        }
        let mut s = self.lock();
        while !s.shut && !s.queue.is_empty() && s.bytes + size > self.limit {
            s = self.wait_for_room(s);
        }
        if s.shut {
            return false;
        }
        s.bytes += size;
        s.queue.push_back((Incoming::Msg(m), size));
        self.tell_arrival(&s);
        true
    }

    fn wait_for_room<'a>(&self, mut s: MutexGuard<'a, State>) -> MutexGuard<'a, State> {
        s.wait_room += 1;
        let mut s = self.room.wait(s).unwrap_or_else(|e| e.into_inner());
        s.wait_room -= 1;
        s
    }

    fn tell_arrival(&self, s: &State) {
        if s.wait_arrival > 0 {
            self.arrived.notify_all();
        }
    }

    /// Stops the program for a `halt` that did not go through the inbox.
    pub fn raise_halt(&self, m: &Message) {
        self.halt.raise(halt_reason(m));
    }

    /// Queues a received message at once, even past the limit (by this one
    /// message); the reader then waits with [`wait_room`](Self::wait_room)
    /// before it reads the next. A `halt` stops the program at once.
    pub fn push_now(&self, m: Message, size: usize) {
        if m.kind == "halt" {
            self.halt.raise(halt_reason(&m));
        }
        let mut s = self.lock();
        s.bytes += size;
        s.queue.push_back((Incoming::Msg(m), size));
        self.tell_arrival(&s);
    }

    /// Waits while the inbox is over its limit; false when it was shut.
    pub fn wait_room(&self) -> bool {
        let mut s = self.lock();
        while !s.shut && s.bytes > self.limit {
            s = self.wait_for_room(s);
        }
        !s.shut
    }

    /// Whether a message of `size` bytes would have to wait for room.
    pub fn full_for(&self, size: usize) -> bool {
        let s = self.lock();
        !s.queue.is_empty() && s.bytes + size > self.limit
    }

    /// Reports a lost connection (never waits for room).
    pub fn lost(&self, reason: String) {
        let mut s = self.lock();
        // One pending report is enough.
        if !s.queue.iter().any(|(i, _)| matches!(i, Incoming::Lost(_))) {
            s.queue.push_back((Incoming::Lost(reason), 0));
        }
        self.tell_arrival(&s);
    }

    /// Takes the next item, waiting up to `wait`.
    pub fn take(&self, wait: Duration) -> Option<Incoming> {
        let deadline = Instant::now() + wait;
        let mut s = self.lock();
        loop {
            if let Some((item, size)) = s.queue.pop_front() {
                s.bytes -= size;
                if s.wait_room > 0 {
                    self.room.notify_all();
                }
                return Some(item);
            }
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() || s.shut {
                return None;
            }
            s.wait_arrival += 1;
            s = self
                .arrived
                .wait_timeout(s, left)
                .map(|(g, _)| g)
                .unwrap_or_else(|e| e.into_inner().0);
            s.wait_arrival -= 1;
        }
    }

    /// Bytes waiting now.
    pub fn bytes(&self) -> usize {
        self.lock().bytes
    }

    /// Closes the inbox: readers waiting for room give up.
    pub fn shut(&self) {
        let mut s = self.lock();
        s.shut = true;
        self.room.notify_all();
        self.arrived.notify_all();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;

    fn m(kind: &str) -> Message {
        Message {
            from: "A".into(),
            to: None,
            kind: kind.into(),
            data: serde_json::Value::Null,
            time: 0,
        }
    }

    #[test]
    fn a_full_inbox_makes_the_reader_wait_until_room_is_made() {
        let inbox = Arc::new(Inbox::new(100, HaltSignal::default()));
        assert!(inbox.push(m("a"), 60));
        let reader = {
            let inbox = inbox.clone();
            std::thread::spawn(move || inbox.push(m("b"), 60))
        };
        std::thread::sleep(Duration::from_millis(100));
        assert_eq!(inbox.bytes(), 60, "the second message waits");
        assert!(matches!(inbox.take(Duration::ZERO), Some(Incoming::Msg(x)) if x.kind == "a"));
        assert!(reader.join().unwrap());
        assert!(matches!(inbox.take(Duration::from_secs(1)), Some(Incoming::Msg(x)) if x.kind == "b"));
        assert!(inbox.take(Duration::from_millis(10)).is_none());
    }

    /// Signals go only to threads that wait: one waiting to take, and
    /// one waiting for room, are both woken at once, not at their timeout.
    #[test]
    fn waiting_takers_and_pushers_are_woken_at_once() {
        let inbox = Arc::new(Inbox::new(100, HaltSignal::default()));
        let taker = {
            let inbox = inbox.clone();
            std::thread::spawn(move || {
                let t = Instant::now();
                let got = inbox.take(Duration::from_secs(20));
                (
                    got.map(|i| matches!(i, Incoming::Msg(m) if m.kind == "a")),
                    t.elapsed(),
                )
            })
        };
        std::thread::sleep(Duration::from_millis(100));
        inbox.push_now(m("a"), 10);
        let (got, took) = taker.join().unwrap();
        assert_eq!(got, Some(true));
        assert!(took < Duration::from_secs(10), "the taker slept to its timeout");
        inbox.push_now(m("b"), 200);
        let (tx, rx) = std::sync::mpsc::channel();
        {
            let inbox = inbox.clone();
            std::thread::spawn(move || tx.send(inbox.wait_room()));
        }
        std::thread::sleep(Duration::from_millis(100));
        assert!(inbox.take(Duration::ZERO).is_some());
        assert_eq!(
            rx.recv_timeout(Duration::from_secs(10)),
            Ok(true),
            "the pusher was not woken"
        );
    }

    #[test]
    fn a_halt_stops_the_program_even_when_the_inbox_is_full() {
        let halt = HaltSignal::default();
        let inbox = Arc::new(Inbox::new(10, halt.clone()));
        assert!(inbox.push(m("x"), 10));
        let reader = {
            let inbox = inbox.clone();
            std::thread::spawn(move || inbox.push(m("halt"), 10))
        };
        let end = Instant::now() + Duration::from_secs(5);
        while halt.reason().is_none() {
            assert!(Instant::now() < end, "no halt");
            std::thread::sleep(Duration::from_millis(5));
        }
        inbox.shut();
        assert!(!reader.join().unwrap());
    }
}
