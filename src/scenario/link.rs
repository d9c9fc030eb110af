//! What a robot in a virtual-time scenario talks through: its clock, its
//! messages and its output all go through the shared [`Scheduler`].

use std::io::{self, Write};
use std::sync::Arc;

use crate::net::link::{Link, Tasks};
use crate::net::wire::Message;
use crate::robot::clock::Clock;
use crate::scenario::sched::Scheduler;

/// Robot time is the scheduler's shared clock.
pub struct SchedClock {
    pub sched: Arc<Scheduler>,
    pub id: usize,
}

impl Clock for SchedClock {
    fn now(&self) -> i64 {
        self.sched.now()
    }

    fn advance(&mut self, ms: i64) -> Result<(), String> {
        self.sched.sleep(self.id, ms)
    }

    fn passed(&mut self, _ms: i64) {
        // Waiting for mail already moved the shared clock.
    }
}

/// Messages through the scheduler.
pub struct SimLink {
    pub sched: Arc<Scheduler>,
    pub id: usize,
    pub name: String,
}

impl Link for SimLink {
    fn name(&self) -> &str {
        &self.name
    }

    fn connected(&self) -> bool {
        true
    }

    fn send(&mut self, msg: Message) -> Result<(), String> {
        // Every robot of the scenario is declared: a message to one that
        // has finished is dropped (as the hub drops it once its hold time
        // is over); a name that is not in the scenario is an error.
        if let Some(to) = &msg.to {
            if self.sched.index_of(to).is_none() {
                return Err(format!("no robot named {to} in this scenario"));
            }
        }
        self.sched.send(self.id, msg);
        Ok(())
    }

    fn recv(&mut self, ms: i64) -> Result<(Option<Message>, i64), String> {
        Ok((self.sched.recv(self.id, ms), 0))
    }

    fn query(&mut self, robot: &str) -> Result<Option<Tasks>, String> {
        Ok(self.sched.query(robot))
    }

    fn offer(&mut self, tasks: Tasks) -> Result<(), String> {
        self.sched.offer(self.id, tasks);
        Ok(())
    }

    fn busy(&self, robot: &str) -> Option<crate::net::tasks::Busy> {
        self.sched.tasks.busy(robot)
    }

    fn close(&mut self) {}
}

/// A robot's printed lines (or trace lines) into the scenario log.
pub struct LineSink {
    pub sched: Arc<Scheduler>,
    pub id: usize,
    pub trace: bool,
    buf: Vec<u8>,
}

impl LineSink {
    pub fn new(sched: Arc<Scheduler>, id: usize, trace: bool) -> LineSink {
        LineSink {
            sched,
            id,
            trace,
            buf: Vec::new(),
        }
    }
}

impl Write for LineSink {
    fn write(&mut self, data: &[u8]) -> io::Result<usize> {
        self.buf.extend_from_slice(data);
        while let Some(i) = self.buf.iter().position(|&b| b == b'\n') {
            let line: Vec<u8> = self.buf.drain(..=i).collect();
            let text = String::from_utf8_lossy(&line[..line.len() - 1]).into_owned();
            self.sched.line(self.id, text, self.trace);
        }
        if self.buf.len() > crate::sink::CAPTURE_LIMIT {
            return Err(io::Error::other("a line of output is too long"));
        }
        Ok(data.len())
    }

    fn flush(&mut self) -> io::Result<()> {
        if !self.buf.is_empty() {
            let text = String::from_utf8_lossy(&self.buf).into_owned();
            self.buf.clear();
            self.sched.line(self.id, text, self.trace);
        }
        Ok(())
    }
}
