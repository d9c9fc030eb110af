//! What a robot keeps about its messaging: the link, messages that arrived
//! while it waited for others, and the periodic position reports.

use std::collections::VecDeque;

use crate::net::link::Link;
use crate::net::wire::Message;

/// How a robot reaches the hub (from the command line or a scenario).
#[derive(Clone, Debug, Default)]
pub struct NetConfig {
    /// Default hub address for `winsock()`.
    pub hub: Option<String>,
    /// This robot's name.
    pub robot: Option<String>,
    pub token: Option<String>,
    /// Send a `position` report every this many ms of robot time.
    pub report_every: Option<i64>,
}

pub struct Messenger {
    pub link: Box<dyn Link>,
    /// The address it connected to (`winsock` reuses the connection).
    pub addr: String,
    /// Received but not yet taken by `recv`/`expect`.
    pub pending: VecDeque<Message>,
    pub report_every: Option<i64>,
    next_report: i64,
}

impl Messenger {
    pub fn new(link: Box<dyn Link>, addr: String, report_every: Option<i64>, now: i64) -> Messenger {
        Messenger {
            link,
            addr,
            pending: VecDeque::new(),
            report_every: report_every.filter(|ms| *ms > 0),
            next_report: now,
        }
    }

    pub fn name(&self) -> &str {
        self.link.name()
    }

    /// Takes the first pending message that `wanted` accepts.
    pub fn take_pending(&mut self, wanted: &dyn Fn(&Message) -> bool) -> Option<Message> {
        let i = self.pending.iter().position(wanted)?;
        self.pending.remove(i)
    }

    /// Milliseconds from `now` until the next periodic report, if any.
    pub fn until_report(&self, now: i64) -> Option<i64> {
        self.report_every.map(|_| (self.next_report - now).max(0))
    }

    /// Whether a periodic report is due at robot time `now` (and schedules
    /// the next one).
    pub fn report_due(&mut self, now: i64) -> bool {
        let Some(every) = self.report_every else {
            return false;
        };
        if now < self.next_report {
            return false;
        }
        while self.next_report <= now {
            self.next_report = self.next_report.saturating_add(every);
        }
        true
    }
}
