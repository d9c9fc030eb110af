//! The deterministic scheduler of a virtual-time scenario.
//!
//! All robots share one virtual clock and run as coroutines on one thread:
//! exactly one robot runs at a time; when it would wait (a motion, a
//! `synchronize`, a `recv`) its program is suspended and the lowest-numbered
//! robot that can run goes on. When every robot is waiting, the clock jumps
//! to the earliest moment one of them wakes. Messages are delivered the
//! moment they are sent and wake a robot waiting for mail. Because the order
//! of events depends only on the programs, every run of a scenario is
//! identical, and minutes of robot time take milliseconds.
//!
//! Every step costs the same whatever the number of robots: the robots
//! that can run are kept in an ordered set, the wake-up times in a heap,
//! and names in a map (a ring of 10 000 robots runs in linear time).
//!
//! The robots' clocks, message links and output sinks ([`super::link`])
//! share the [`Scheduler`] through an `Rc`; the scenario's run loop
//! ([`super::run_virtual`]) picks who runs ([`Scheduler::pick`]) and
//! resumes that robot's program.

use std::cell::{Cell, RefCell};
use std::cmp::Reverse;
use std::collections::{BTreeSet, BinaryHeap, HashMap, VecDeque};
use std::rc::Rc;

use crate::net::link::Tasks;
use crate::net::route;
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

/// What a robot's `recv` finds.
pub enum Mail {
    Got(Message),
    /// Nothing came in time (or the system halted).
    None,
    /// It must wait (its program is suspended).
    Wait,
}

struct Inner {
    now: i64,
    states: Vec<State>,
    /// The robots whose state is `Ready`, lowest first.
    ready: BTreeSet<usize>,
    /// Wake-up times of sleeping and waiting robots; an entry whose robot
    /// is no longer in that state at that time is stale and skipped.
    timers: BinaryHeap<Reverse<(i64, usize)>>,
    /// Each robot's number by name.
    index: HashMap<String, usize>,
    /// When a robot that waits for mail began to wait.
    wait_from: Vec<i64>,
    /// Whether a robot was woken from a wait for mail (its next `recv`
    /// reports what the wait brought, instead of waiting again).
    woke: Vec<bool>,
    names: Vec<String>,
    inboxes: Vec<VecDeque<Message>>,
    offers: Vec<Tasks>,
    halts: Vec<HaltSignal>,
    halted: Option<String>,
    events: Vec<Event>,
}

impl Inner {
    /// Puts robot `id` in `state`, keeping the ready set and the timers.
    fn set(&mut self, id: usize, state: State) {
        let Some(s) = self.states.get_mut(id) else {
            return;
        };
        *s = state;
        if state == State::Ready {
            self.ready.insert(id);
        } else {
            self.ready.remove(&id);
        }
        if let State::Sleeping(t) | State::Waiting(t) = state {
            self.timers.push(Reverse((t, id)));
        }
    }

    fn state(&self, id: usize) -> Option<State> {
        self.states.get(id).copied()
    }

    /// Ends robot `id`'s wait for mail: it may be picked, its next `recv`
    /// reports what the wait brought, and the wait goes on the timeline
    /// now (a wait that timed out may be the program's last: the second
    /// wait after a warning is).
    fn end_wait(&mut self, id: usize) {
        self.set(id, State::Ready);
        if let Some(w) = self.woke.get_mut(id) {
            *w = true;
        }
        let from = self.wait_from.get(id).copied().unwrap_or(0);
        if self.now > from {
            self.events.push(Event::Wait {
                robot: id,
                from,
                until: self.now,
            });
        }
    }

    /// Wakes every robot whose time has come by the shared clock (a mail
    /// wait that runs out is woken to hear it got nothing).
    fn wake_due(&mut self) {
        while let Some(&Reverse((t, id))) = self.timers.peek() {
            if t > self.now {
                break;
            }
            self.timers.pop();
            match self.state(id) {
                Some(State::Sleeping(u)) if u == t => self.set(id, State::Ready),
                Some(State::Waiting(u)) if u == t => self.end_wait(id),
                _ => {}
            }
        }
    }

    /// The earliest wake-up of a robot that still waits for it.
    fn next_wake(&mut self) -> Option<i64> {
        while let Some(&Reverse((t, id))) = self.timers.peek() {
            match self.state(id) {
                Some(State::Sleeping(u) | State::Waiting(u)) if u == t => return Some(t),
                _ => {
                    self.timers.pop();
                }
            }
        }
        None
    }
}

pub struct Scheduler {
    inner: RefCell<Inner>,
    /// Each robot's robot time while it runs past the shared clock: a
    /// command's time is counted at once, and the shared clock catches up
    /// when the robot is resumed.
    ahead: Vec<Rc<Cell<Option<i64>>>>,
    /// Which robots are busy with a task, from every message sent (for
    /// `start()` on a busy robot).
    pub tasks: crate::net::tasks::TaskBoard,
}

impl Scheduler {
    pub fn new(names: Vec<String>, halts: Vec<HaltSignal>) -> Scheduler {
        let n = names.len();
        Scheduler {
            inner: RefCell::new(Inner {
                now: 0,
                states: vec![State::Ready; n],
                ready: (0..n).collect(),
                timers: BinaryHeap::new(),
                index: names.iter().enumerate().map(|(i, n)| (n.clone(), i)).collect(),
                wait_from: vec![0; n],
                woke: vec![false; n],
                names,
                inboxes: vec![VecDeque::new(); n],
                offers: vec![Tasks::new(); n],
                halts,
                halted: None,
                events: Vec::new(),
            }),
            ahead: (0..n).map(|_| Rc::new(Cell::new(None))).collect(),
            tasks: Default::default(),
        }
    }

    /// The shared clock.
    pub fn now(&self) -> i64 {
        self.inner.borrow().now
    }

    /// Robot `id`'s time: the shared clock, or further on while it runs a
    /// command whose time has been counted.
    pub fn time_of(&self, id: usize) -> i64 {
        match self.ahead.get(id).and_then(|a| a.get()) {
            Some(t) => t,
            None => self.now(),
        }
    }

    pub fn names(&self) -> Vec<String> {
        self.inner.borrow().names.clone()
    }

    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.inner.borrow().index.get(name).copied()
    }

    /// Picks who runs next: the lowest-numbered robot that can run, the
    /// clock advanced to the earliest wake-up when every robot waits.
    /// `None` when every robot is done.
    pub fn pick(&self) -> Option<usize> {
        let mut inner = self.inner.borrow_mut();
        loop {
            if let Some(&i) = inner.ready.iter().next() {
                inner.set(i, State::Running);
                if let Some(a) = self.ahead.get(i) {
                    a.set(None);
                }
                return Some(i);
            }
            let next = inner.next_wake()?;
            inner.now = inner.now.max(next);
            inner.wake_due();
        }
    }

    /// Robot `id` was suspended: if it did not say what it waits for, it
    /// just goes back in the queue.
    pub fn suspended(&self, id: usize) {
        let mut inner = self.inner.borrow_mut();
        if inner.state(id) == Some(State::Running) {
            inner.set(id, State::Ready);
        }
    }

    /// Robot `id` lets `ms` of its robot time pass: it sleeps until then
    /// once its program is suspended. Fails when the system halted.
    pub fn sleep(&self, id: usize, ms: i64) -> Result<(), crate::stop::Stop> {
        if self.inner.borrow().halted.is_some() {
            return Err(crate::stop::Stop::Interrupted);
        }
        let until = self.time_of(id).saturating_add(ms.max(0));
        if let Some(a) = self.ahead.get(id) {
            a.set(Some(until));
        }
        self.inner.borrow_mut().set(id, State::Sleeping(until));
        Ok(())
    }

    /// Robot `id` takes its next message: one, none (its wait is over, or
    /// the system halted), or it must wait up to `ms` for one once its
    /// program is suspended.
    pub fn recv(&self, id: usize, ms: i64) -> Mail {
        let mut inner = self.inner.borrow_mut();
        let woke = inner.woke.get_mut(id).map(std::mem::take).unwrap_or(false);
        if let Some(m) = inner.inboxes.get_mut(id).and_then(|q| q.pop_front()) {
            return Mail::Got(m);
        }
        if woke || inner.halted.is_some() {
            return Mail::None;
        }
        let from = inner.now;
        let until = from.saturating_add(ms.max(0));
        inner.set(id, State::Waiting(until));
        if let Some(f) = inner.wait_from.get_mut(id) {
            *f = from;
        }
        Mail::Wait
    }

    /// Delivers a message from robot `id` (to one robot or all others).
    /// Returns false when the receiver does not exist or has finished.
    pub fn send(&self, id: usize, mut msg: Message) -> bool {
        let mut inner = self.inner.borrow_mut();
        msg.from = inner.names.get(id).cloned().unwrap_or_default();
        msg.time = inner.now;
        self.tasks.note(&msg);
        let targets: Vec<usize> = match &msg.to {
            Some(name) => match inner.index.get(name).copied() {
                Some(t) if inner.state(t) != Some(State::Done) => vec![t],
                _ => return false,
            },
            None => (0..inner.names.len())
                .filter(|&t| {
                    let to = inner.names.get(t).map(String::as_str).unwrap_or("");
                    route::goes_to(&msg.from, None, to) && inner.state(t) != Some(State::Done)
                })
                .collect(),
        };
        for &t in &targets {
            if let Some(q) = inner.inboxes.get_mut(t) {
                q.push_back(msg.clone());
            }
            if let Some(State::Waiting(_)) = inner.state(t) {
                inner.end_wait(t);
            }
        }
        let now = inner.now;
        if route::is_halt(&msg) && inner.halted.is_none() {
            let reason = route::halt_reason(&msg);
            inner.halted = Some(reason.clone());
            for (t, h) in inner.halts.iter().enumerate() {
                if t != id {
                    h.raise(reason.clone());
                }
            }
            for t in 0..inner.states.len() {
                match inner.state(t) {
                    Some(State::Sleeping(_)) => inner.set(t, State::Ready),
                    Some(State::Waiting(_)) => inner.end_wait(t),
                    _ => {}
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
        if let Some(o) = self.inner.borrow_mut().offers.get_mut(id) {
            *o = tasks;
        }
    }

    /// What `robot` offers, `None` if it is unknown or finished.
    pub fn query(&self, robot: &str) -> Option<Tasks> {
        let inner = self.inner.borrow();
        let i = inner.index.get(robot).copied()?;
        (inner.states.get(i) != Some(&State::Done))
            .then(|| inner.offers.get(i).cloned())
            .flatten()
    }

    pub fn connected(&self, id: usize) -> bool {
        self.inner.borrow().states.get(id) != Some(&State::Done)
    }

    /// A line of output from robot `id`.
    pub fn line(&self, id: usize, text: String, trace: bool) {
        let mut inner = self.inner.borrow_mut();
        let time = inner.now;
        inner.events.push(Event::Line {
            time,
            robot: id,
            text,
            trace,
        });
    }

    /// Robot `id` is finished.
    pub fn finish(&self, id: usize, code: i32, reason: Option<String>) {
        let mut inner = self.inner.borrow_mut();
        let time = inner.now;
        inner.set(id, State::Done);
        inner.events.push(Event::Finished {
            time,
            robot: id,
            code,
            reason,
        });
    }

    /// Everything that happened, in order.
    pub fn take_events(&self) -> Vec<Event> {
        std::mem::take(&mut self.inner.borrow_mut().events)
    }

    pub fn halted(&self) -> Option<String> {
        self.inner.borrow().halted.clone()
    }
}
