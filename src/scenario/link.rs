//! What a robot in a virtual-time scenario talks through: its clock, its
//! messages and its output all go through the shared [`Scheduler`]. Where
//! the robot would wait, they say so in what they return (`Poll::Pending`,
//! see [`crate::stop::Timed`]): the program suspends there, and the
//! scheduler resumes it when the wait is over.

use std::io::{self, Write};
use std::rc::Rc;
use std::task::Poll;

use crate::net::link::{Link, LinkError, Received, Tasks};
use crate::net::wire::Message;
use crate::robot::clock::Clock;
use crate::scenario::sched::{Mail, Scheduler};

/// Robot time is the scheduler's shared clock.
pub struct SchedClock {
    pub sched: Rc<Scheduler>,
    pub id: usize,
}

impl Clock for SchedClock {
    fn now(&self) -> i64 {
        self.sched.time_of(self.id)
    }

    /// Never here: the robot sleeps in the scheduler, which runs the
    /// others meanwhile, so its program suspends.
    fn advance(&mut self, ms: i64) -> crate::stop::Timed {
        self.sched.sleep(self.id, ms)?;
        Ok(Poll::Pending)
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

    fn recv(&mut self, ms: i64) -> Result<Poll<Received>, LinkError> {
        Ok(match self.sched.recv(self.id, ms) {
            Mail::Got(m) => Poll::Ready((Some(m), 0)),
            Mail::None => Poll::Ready((None, 0)),
            Mail::Wait => Poll::Pending,
        })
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

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::*;
    use crate::net::observed::ObservedLink;
    use crate::net::report::Reports;
    use crate::net::HaltSignal;
    use crate::robot::command::{Command, Group, Servos, Target};
    use crate::robot::observe::{ObservedRobot, Observer};
    use crate::robot::pod::PodConfig;
    use crate::robot::sim::SimRobot;

    /// An observer that only looks.
    struct Quiet;
    impl Observer for Quiet {}

    fn sched(n: usize) -> Rc<Scheduler> {
        let names = (0..n).map(|i| format!("r{i}")).collect();
        Rc::new(Scheduler::new(
            names,
            (0..n).map(|_| HaltSignal::default()).collect(),
        ))
    }

    /// A scheduled clock never waits where it is called: its `advance`
    /// says `Pending`, which is all there is to ask for the suspension
    /// (nothing is set on the side), and the scheduler keeps the robot
    /// asleep until its time while the others run.
    #[test]
    fn a_scheduled_clock_says_pending_and_sleeps_in_the_scheduler() {
        let s = sched(2);
        assert_eq!(s.pick(), Some(0));
        let mut clock = SchedClock {
            sched: s.clone(),
            id: 0,
        };
        assert_eq!(clock.advance(250), Ok(Poll::Pending));
        // Its own time is counted ahead; the shared clock has not moved.
        assert_eq!((clock.now(), s.now()), (250, 0));
        s.suspended(0);
        // Robot 1 runs meanwhile; once it sleeps longer, robot 0 wakes at 250.
        assert_eq!(s.pick(), Some(1));
        assert_eq!(s.sleep(1, 1000), Ok(()));
        s.suspended(1);
        assert_eq!(s.pick(), Some(0));
        assert_eq!((s.now(), clock.now()), (250, 250));
    }

    /// A command or a sleep on a scheduled clock is `Pending` all the way
    /// up: the simulator and its decorators (an observer, position
    /// reports) hand the value on unchanged.
    #[test]
    fn a_command_on_a_scheduled_clock_is_pending_through_the_decorators() {
        let s = sched(1);
        assert_eq!(s.pick(), Some(0));
        let clock = SchedClock {
            sched: s.clone(),
            id: 0,
        };
        let sim = SimRobot::new(PodConfig::classic(), Box::new(clock));
        let observed = ObservedRobot::new(Box::new(sim), Arc::new(Quiet));
        let (mut robot, reports) = Reports::decorate(Box::new(observed), Some(100));
        assert!(reports.is_some(), "the reports decorate the robot");
        let mv = Command::Move {
            jump: false,
            groups: vec![Group {
                servos: Servos::List(vec![1]),
                target: Target::To(1000),
                at: (),
            }],
        };
        // 700 ms of robot time, counted ahead of the shared clock.
        assert_eq!(robot.exec(&mv), Ok(Poll::Pending));
        assert_eq!(robot.now_ms(), 700);
        assert_eq!(robot.sleep_ms(50), Ok(Poll::Pending));
        assert_eq!((robot.now_ms(), s.now()), (750, 0));
    }

    /// A link through the scheduler says `Pending` while its robot must
    /// wait for mail (through an observed link too), and hands over what
    /// came once it is resumed.
    #[test]
    fn a_scheduled_link_says_pending_until_a_message_is_there() {
        let s = sched(2);
        let a = SimLink {
            sched: s.clone(),
            id: 0,
            name: "r0".into(),
        };
        let mut a = ObservedLink::new(Box::new(a), Arc::new(Quiet));
        let mut b = SimLink {
            sched: s.clone(),
            id: 1,
            name: "r1".into(),
        };
        assert_eq!(s.pick(), Some(0));
        assert_eq!(a.recv(500), Ok(Poll::Pending));
        s.suspended(0);
        assert_eq!(s.pick(), Some(1));
        let msg = Message {
            from: String::new(),
            to: Some("r0".into()),
            kind: "ping".into(),
            data: serde_json::json!(1),
            time: 0,
        };
        assert_eq!(b.send(msg), Ok(()));
        s.suspended(1);
        assert_eq!(s.pick(), Some(0));
        match a.recv(500) {
            Ok(Poll::Ready((Some(m), 0))) => assert_eq!((m.from.as_str(), m.kind.as_str()), ("r1", "ping")),
            other => panic!("robot 0 got {other:?} instead of the ping"),
        }
    }
}
