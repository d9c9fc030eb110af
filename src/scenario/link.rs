//! What a robot in a virtual-time scenario talks through: its clock, its
//! messages and its output all go through the shared [`Scheduler`]. Where
//! the robot would wait, they ask its program to suspend ([`Pause`]); the
//! scheduler resumes it when the wait is over.

use std::io::{self, Write};
use std::rc::Rc;

use crate::host::Pause;
use crate::net::link::{Link, LinkError, Tasks};
use crate::net::wire::Message;
use crate::robot::clock::Clock;
use crate::scenario::sched::{Mail, Scheduler};

/// Robot time is the scheduler's shared clock.
pub struct SchedClock {
    pub sched: Rc<Scheduler>,
    pub id: usize,
    pub pause: Pause,
}

impl Clock for SchedClock {
    fn now(&self) -> i64 {
        self.sched.time_of(self.id)
    }

    fn advance(&mut self, ms: i64) -> Result<(), crate::stop::Stop> {
        self.sched.sleep(self.id, ms)?;
        self.pause.request();
        Ok(())
    }

    fn passed(&mut self, _ms: i64) {
        // Waiting for mail already moved the shared clock.
    }
}

/// Messages through the scheduler.
pub struct SimLink {
    pub sched: Rc<Scheduler>,
    pub id: usize,
    pub name: String,
    pub pause: Pause,
}

impl Link for SimLink {
    fn name(&self) -> &str {
        &self.name
    }

    fn connected(&self) -> bool {
        true
    }

    fn send(&mut self, msg: Message) -> Result<(), LinkError> {
        // Every robot of the scenario is declared: a message to one that
        // has finished is dropped (as the hub drops it once its hold time
        // is over); a name that is not in the scenario is an error.
        if let Some(to) = &msg.to {
            if self.sched.index_of(to).is_none() {
                return Err(LinkError::Failed(format!("no robot named {to} in this scenario")));
            }
        }
        self.sched.send(self.id, msg);
        Ok(())
    }

    fn recv(&mut self, ms: i64) -> Result<(Option<Message>, i64), LinkError> {
        match self.sched.recv(self.id, ms) {
            Mail::Got(m) => Ok((Some(m), 0)),
            Mail::None => Ok((None, 0)),
            Mail::Wait => {
                self.pause.request();
                Ok((None, 0))
            }
        }
    }

    fn query(&mut self, robot: &str) -> Result<Option<Tasks>, LinkError> {
        Ok(self.sched.query(robot))
    }

    fn offer(&mut self, tasks: Tasks) -> Result<(), LinkError> {
        self.sched.offer(self.id, tasks);
        Ok(())
    }

    fn busy(&self, robot: &str) -> Option<crate::net::tasks::Busy> {
        self.sched.tasks.busy(robot)
    }

    fn real_time(&self) -> bool {
        false
    }

    fn close(&mut self) {}
}

/// A robot's printed lines (or trace lines) into the scenario log.
pub struct LineSink {
    pub sched: Rc<Scheduler>,
    pub id: usize,
    pub trace: bool,
    buf: Vec<u8>,
}

impl LineSink {
    pub fn new(sched: Rc<Scheduler>, id: usize, trace: bool) -> LineSink {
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
            let mut line: Vec<u8> = self.buf.drain(..=i).collect();
            line.pop();
            let text = String::from_utf8_lossy(&line).into_owned();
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
