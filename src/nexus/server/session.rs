//! What one connection of the server is while it is served, shared by the
//! connection loop (`conn`) and the two kinds of rep it may become
//! (`nexus_rep`, `usbor_rep`): the connection and what it is bound to,
//! the outcome of handling one element, work deferred until after a
//! reply, and the answers every rep gives the same way.

use std::sync::Arc;
use std::time::Duration;

use super::peer::Peer;
use super::state::ServerState;
use crate::nexus::wire::client_msg::{ClientElem, ElemInfo};
use crate::nexus::wire::server_msg::{self, NHb, ServerElem};
use crate::nexus::wire::tree::ProtoError;
use crate::rascal::codes;

/// What a connection is bound to.
pub enum Binding {
    Pending,
    Nexus(NexusConn),
    Usbor,
}

/// The result of handling one element.
pub enum Outcome {
    Done,
    /// Stop processing the message and answer with this error.
    Fail(ProtoError),
    /// Close the connection (after what was queued has been written).
    Close,
}

/// Work deferred until after the reply to a message.
pub enum Post {
    Wake(usize),
    FullHeartbeats(usize),
    UsborHeartbeat,
}

pub struct Conn {
    pub server: Arc<ServerState>,
    pub id: u64,
    pub host: String,
    pub peer: Peer,
    pub binding: Binding,
    pub post: Vec<Post>,
}

impl Conn {
    pub fn send(&self, msg: impl Into<Arc<str>>) {
        self.peer.send(msg);
    }
}

/// A nexus connection's heartbeat state.
pub struct NexusConn {
    pub period: Duration,
    pub next_nhb: tokio::time::Instant,
    /// Modification counters of the lists last sent (0 = never).
    seen_usbors: i64,
    seen_cams: i64,
    seen_reps: i64,
}

/// The camera list never changes in this server; the Usbor list changes
/// once, when the Usbor appears ([`ServerState::usbor_listed`]).
const LIST_MOD: i64 = 1;

impl NexusConn {
    pub fn new() -> NexusConn {
        let period = Duration::from_secs(1);
        NexusConn {
            period,
            next_nhb: tokio::time::Instant::now() + period,
            seen_usbors: 0,
            seen_cams: 0,
            seen_reps: 0,
        }
    }

    /// The next `nHb`: everything when `full`, else what changed.
    pub fn nhb(&mut self, server: &ServerState, conn: u64, full: bool) -> String {
        let (rep_mod, reps) = server.reps(conn);
        let mut h = NHb::default();
        let (usbor_mod, usbors) = if server.usbor_listed() {
            (LIST_MOD + 1, vec![server.usbor.serial.clone()])
        } else {
            (LIST_MOD, Vec::new())
        };
        if full || self.seen_usbors != usbor_mod {
            h.usbors = Some(usbors);
        }
        if full || self.seen_cams != LIST_MOD {
            h.cams = Some(Vec::new());
        }
        if full || self.seen_reps != rep_mod {
            h.reps = Some(reps);
        }
        self.seen_usbors = usbor_mod;
        self.seen_cams = LIST_MOD;
        self.seen_reps = rep_mod;
        server_msg::one(ServerElem::NHb(h))
    }
}

/// An element this connection does not take: 124 at its name.
pub fn unexpected(el: &ClientElem, info: &ElemInfo) -> Outcome {
    Outcome::Fail(ProtoError::new(codes::UNEXPECTED_ELEMENT, info.pos, el.name()))
}

/// The server's answer to `signOff`.
pub fn sign_off(c: &Conn, reason: &Option<String>) -> Outcome {
    let text = match reason {
        Some(r) => format!("Connection closed by peer.\n Reason: {r}"),
        None => "Connection closed by peer.".to_string(),
    };
    c.send(server_msg::one(ServerElem::SignOff { reason: Some(text) }));
    Outcome::Close
}
