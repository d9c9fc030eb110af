//! A [`Link`] whose messages an observer sees (the recorder's
//! `/rsx/messages`): every message the robot sends and every message it
//! receives, which pass unchanged.

use std::task::Poll;

use crate::net::link::{Link, LinkError, Received, Tasks};
use crate::net::wire::Message;
use crate::robot::observe::{Direction, Mail, Shared};

pub struct ObservedLink {
    inner: Box<dyn Link>,
    obs: Shared,
}

impl ObservedLink {
    pub fn new(inner: Box<dyn Link>, obs: Shared) -> ObservedLink {
        ObservedLink { inner, obs }
    }
}

fn report(obs: &Shared, direction: Direction, m: &Message) {
    obs.message(&Mail {
        direction,
        from: &m.from,
        to: m.to.as_deref(),
        kind: &m.kind,
        data: &m.data,
        time: m.time,
    });
}

impl Link for ObservedLink {
    fn name(&self) -> &str {
        self.inner.name()
    }
    fn connected(&self) -> bool {
        self.inner.connected()
    }
    fn send(&mut self, msg: Message) -> Result<(), LinkError> {
        let mut shown = msg.clone();
        self.inner.send(msg)?;
        if shown.from.is_empty() {
            shown.from = self.inner.name().to_string();
        }
        report(&self.obs, Direction::Sent, &shown);
        Ok(())
    }
    fn recv(&mut self, ms: i64) -> Result<Poll<Received>, LinkError> {
        let got = self.inner.recv(ms)?;
        if let Poll::Ready((Some(m), _)) = &got {
            report(&self.obs, Direction::Received, m);
        }
        Ok(got)
    }
    fn query(&mut self, robot: &str) -> Result<Option<Tasks>, LinkError> {
        self.inner.query(robot)
    }
    fn offer(&mut self, tasks: Tasks) -> Result<(), LinkError> {
        self.inner.offer(tasks)
    }
    fn busy(&self, robot: &str) -> Option<crate::net::tasks::Busy> {
        self.inner.busy(robot)
    }
    fn last_error(&self) -> Option<crate::net::link::LastError> {
        self.inner.last_error()
    }
    fn close(&mut self) {
        self.inner.close()
    }
}
