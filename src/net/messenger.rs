//! What a robot keeps about its messaging: the link, messages that arrived
//! while it waited for others (at most [`PENDING_MAX`]: past that the
//! oldest are dropped and counted). The periodic position reports are
//! the robot's (`net::report`), over the same link.

use std::collections::VecDeque;

use crate::net::inbox::Stats;
use crate::net::link::Link;
use crate::net::wire::Message;

/// Messages received and not yet taken, at most: past this the oldest is
/// dropped (and counted), so a program that never takes its messages
/// cannot grow without bound.
pub const PENDING_MAX: usize = 10_000;

/// How a robot reaches the hub (from the command line or a scenario).
#[derive(Clone, Debug, Default)]
pub struct NetConfig {
    /// Default hub address for `winsock()`.
    pub hub: Option<String>,
    /// This robot's name.
    pub robot: Option<String>,
    pub token: Option<String>,
    /// The robot's position reports (`--report-every`), which share the
    /// link this robot opens: `None` when it does not report.
    pub reports: Option<crate::net::report::Reports>,
}

pub struct Messenger {
    pub link: Box<dyn Link>,
    /// The address it connected to (`winsock` reuses the connection).
    pub addr: String,
    /// Received but not yet taken by `recv`/`expect`.
    pub pending: VecDeque<Message>,
    /// Messages dropped from `pending` (the link counts its own).
    pub dropped: Stats,
    /// Messages this robot sent.
    pub sent: u64,
    /// Drops already told in the trace.
    pub told_drops: u64,
}

impl Messenger {
    pub fn new(link: Box<dyn Link>, addr: String) -> Messenger {
        Messenger {
            link,
            addr,
            pending: VecDeque::new(),
            dropped: Stats::default(),
            sent: 0,
            told_drops: 0,
        }
    }

    /// Keeps a message for a later `recv` or `expect`; past
    /// [`PENDING_MAX`] the oldest is dropped and counted. Returns the one
    /// dropped.
    pub fn keep(&mut self, m: Message) -> Option<Message> {
        self.pending.push_back(m);
        if self.pending.len() <= PENDING_MAX {
            return None;
        }
        let old = self.pending.pop_front()?;
        self.dropped.drop_kind(&old.kind);
        Some(old)
    }

    /// Everything counted: the link's and the pending queue's drops.
    pub fn stats(&self) -> Stats {
        let mut s = self.link.stats();
        s.add(&self.dropped);
        s
    }

    pub fn name(&self) -> &str {
        self.link.name()
    }

    /// Takes the first pending message that `wanted` accepts.
    pub fn take_pending(&mut self, wanted: &dyn Fn(&Message) -> bool) -> Option<Message> {
        let i = self.pending.iter().position(wanted)?;
        self.pending.remove(i)
    }
}
