//! The deterministic scheduler of a virtual-time scenario.
//!
//! All robots share one virtual clock. Exactly one robot runs at a time;
//! when it waits (a motion, a `synchronize`, a `recv`) it hands over to the
//! lowest-numbered robot that can run. When every robot is waiting, the
//! clock jumps to the earliest moment one of them wakes. Messages are
//! delivered the moment they are sent and wake a robot waiting for mail.
//! Because the order of events depends only on the programs, every run of a
//! scenario is identical, and minutes of robot time take milliseconds.

use std::collections::VecDeque;
use std::sync::{Condvar, Mutex, MutexGuard};

use crate::net::link::Tasks;
use crate::net::wire::Message;
use crate::net::HaltSignal;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum State {
    /// Not started yet, or woken: may be picked.
    Ready,
    Running,
    /// Waiting for the clock to reach this time.
    Sleeping(i64),
    /// Waiting for a message until this time.
    Waiting(i64),
    Done,
}

/// Something that happened, for the log and the timeline.
#[derive(Clone, Debug, PartialEq)]
pub enum Event {
    /// A line a robot printed (or a trace line when `trace`).
    Line {
        time: i64,
        robot: usize,
        text: String,
        trace: bool,
    },
    /// A message sent; `to` is `None` for a broadcast.
    Sent { time: i64, msg: Message, to: Vec<usize> },
    /// A robot waited for mail from `from` to `until`.
    Wait { robot: usize, from: i64, until: i64 },
    /// A robot's program ended (`code` is its exit code).
    Finished {
        time: i64,
        robot: usize,
        code: i32,
        reason: Option<String>,
    },
}

struct Inner {
    now: i64,
    states: Vec<State>,
    names: Vec<String>,
    inboxes: Vec<VecDeque<Message>>,
    offers: Vec<Tasks>,
    halts: Vec<HaltSignal>,
    halted: Option<String>,
    events: Vec<Event>,
}

pub struct Scheduler {
    inner: Mutex<Inner>,
    turn: Condvar,
    /// Which robots are busy with a task, from every message sent (for
    /// `start()` on a busy robot).
    pub tasks: crate::net::tasks::TaskBoard,
}

impl Scheduler {
    pub fn new(names: Vec<String>, halts: Vec<HaltSignal>) -> Scheduler {
        let n = names.len();
        Scheduler {
            inner: Mutex::new(Inner {
                now: 0,
                states: vec![State::Ready; n],
                names,
                inboxes: vec![VecDeque::new(); n],
                offers: vec![Tasks::new(); n],
                halts,
                halted: None,
                events: Vec::new(),
            }),
            turn: Condvar::new(),
            tasks: Default::default(),
        }
    }

    fn lock(&self) -> MutexGuard<'_, Inner> {
        // Robot threads never panic while holding the lock (no user code
        // runs under it), so a poisoned lock still holds consistent state.
        self.inner.lock().unwrap_or_else(|e| e.into_inner())
    }

    pub fn now(&self) -> i64 {
        self.lock().now
    }

    pub fn names(&self) -> Vec<String> {
        self.lock().names.clone()
    }

    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.lock().names.iter().position(|n| n == name)
    }

    /// Picks who runs next (the caller holds the lock and has just stopped
    /// running). Advances the clock when everyone waits.
    fn pick(inner: &mut Inner) {
        if inner.states.contains(&State::Running) {
            return;
        }
        loop {
            if let Some(i) = inner.states.iter().position(|s| *s == State::Ready) {
                inner.states[i] = State::Running;
                return;
            }
            let next = inner
                .states
                .iter()
                .filter_map(|s| match s {
                    State::Sleeping(t) | State::Waiting(t) => Some(*t),
                    _ => None,
                })
                .min();
            let Some(t) = next else { return };
            inner.now = inner.now.max(t);
            for s in inner.states.iter_mut() {
                match *s {
                    State::Sleeping(u) | State::Waiting(u) if u <= inner.now => *s = State::Ready,
                    _ => {}
                }
            }
        }
    }

    /// Blocks robot `id` until it is its turn.
    fn wait_turn<'a>(&'a self, mut inner: MutexGuard<'a, Inner>, id: usize) -> MutexGuard<'a, Inner> {
        while inner.states[id] != State::Running {
            inner = self.turn.wait(inner).unwrap_or_else(|e| e.into_inner());
        }
        inner
    }

    /// Called by each robot thread before it runs anything.
    pub fn begin(&self, id: usize) {
        let mut inner = self.lock();
        Self::pick(&mut inner);
        self.turn.notify_all();
        drop(self.wait_turn(inner, id));
    }

    /// Robot `id` lets `ms` of robot time pass. Fails when the system halted.
    pub fn sleep(&self, id: usize, ms: i64) -> Result<(), String> {
        let mut inner = self.lock();
        if inner.halted.is_some() {
            return Err("interrupted".into());
        }
        let until = inner.now.saturating_add(ms.max(0));
        inner.states[id] = State::Sleeping(until);
        Self::pick(&mut inner);
        self.turn.notify_all();
        let inner = self.wait_turn(inner, id);
        if inner.halted.is_some() {
            return Err("interrupted".into());
        }
        Ok(())
    }

    /// Robot `id` takes its next message, waiting up to `ms` for one.
    pub fn recv(&self, id: usize, ms: i64) -> Option<Message> {
        let mut inner = self.lock();
        if let Some(m) = inner.inboxes[id].pop_front() {
            return Some(m);
        }
        if inner.halted.is_some() {
            return None;
        }
        let from = inner.now;
        let until = from.saturating_add(ms.max(0));
        inner.states[id] = State::Waiting(until);
        Self::pick(&mut inner);
        self.turn.notify_all();
        let mut inner = self.wait_turn(inner, id);
        let got = inner.inboxes[id].pop_front();
        let now = inner.now;
        if now > from {
            inner.events.push(Event::Wait {
                robot: id,
                from,
                until: now,
            });
        }
        got
    }

    /// Delivers a message from robot `id` (to one robot or all others).
    /// Returns false when the receiver does not exist or has finished.
    pub fn send(&self, id: usize, mut msg: Message) -> bool {
        let mut inner = self.lock();
        msg.from = inner.names[id].clone();
        msg.time = inner.now;
        self.tasks.note(&msg);
        let targets: Vec<usize> = match &msg.to {
            Some(name) => match inner.names.iter().position(|n| n == name) {
                Some(t) if inner.states[t] != State::Done => vec![t],
                _ => return false,
            },
            None => (0..inner.names.len())
                .filter(|&t| t != id && inner.states[t] != State::Done)
                .collect(),
        };
        for &t in &targets {
            inner.inboxes[t].push_back(msg.clone());
            if let State::Waiting(_) = inner.states[t] {
                inner.states[t] = State::Ready;
            }
        }
        let now = inner.now;
        if msg.kind == "halt" && inner.halted.is_none() {
            let reason = msg
                .data
                .get("reason")
                .and_then(|r| r.as_str())
                .unwrap_or("halt")
                .to_string();
            let reason = format!("{reason} (from {})", msg.from);
            inner.halted = Some(reason.clone());
            for (t, h) in inner.halts.iter().enumerate() {
                if t != id {
                    h.raise(reason.clone());
                }
            }
            for s in inner.states.iter_mut() {
                if matches!(s, State::Sleeping(_) | State::Waiting(_)) {
                    *s = State::Ready;
                }
            }
        }
        inner.events.push(Event::Sent {
            time: now,
            msg,
            to: targets,
        });
        true
    }

    pub fn offer(&self, id: usize, tasks: Tasks) {
        self.lock().offers[id] = tasks;
    }

    /// What `robot` offers, `None` if it is unknown or finished.
    pub fn query(&self, robot: &str) -> Option<Tasks> {
        let inner = self.lock();
        let i = inner.names.iter().position(|n| n == robot)?;
        (inner.states[i] != State::Done).then(|| inner.offers[i].clone())
    }

    pub fn connected(&self, id: usize) -> bool {
        self.lock().states[id] != State::Done
    }

    /// A line of output from robot `id`.
    pub fn line(&self, id: usize, text: String, trace: bool) {
        let mut inner = self.lock();
        let time = inner.now;
        inner.events.push(Event::Line {
            time,
            robot: id,
            text,
            trace,
        });
    }

    /// Robot `id` is finished; the next robot runs.
    pub fn finish(&self, id: usize, code: i32, reason: Option<String>) {
        let mut inner = self.lock();
        let time = inner.now;
        inner.states[id] = State::Done;
        inner.events.push(Event::Finished {
            time,
            robot: id,
            code,
            reason,
        });
        Self::pick(&mut inner);
        self.turn.notify_all();
    }

    /// Everything that happened, in order.
    pub fn take_events(&self) -> Vec<Event> {
        std::mem::take(&mut self.lock().events)
    }

    pub fn halted(&self) -> Option<String> {
        self.lock().halted.clone()
    }
}
