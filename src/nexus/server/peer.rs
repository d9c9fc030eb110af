//! The sending side of one client connection of the server, and the
//! clients bound to the Usbor: what the connection handlers, the pods and
//! the device heartbeats send to, through the connection's bounded
//! outbox (`net::outbox`); a client too far behind is cut off.

use std::sync::{Arc, Mutex};

use tokio::sync::Notify;

use crate::net::outbox::{Drain, Outbox};
pub use crate::sync::lock;

/// Most bytes queued for one client before it counts as stalled.
pub const MAX_OUTBOX_BYTES: usize = 16 << 20;

/// The sending side of one connection.
#[derive(Clone)]
pub struct Peer {
    pub conn: u64,
    pub rep: Arc<str>,
    out: Outbox<Arc<str>>,
    kill: Arc<Notify>,
}

impl Peer {
    /// A connection's sending side, and what its writer drains.
    pub fn new(conn: u64, rep: Arc<str>, kill: Arc<Notify>) -> (Peer, Drain<Arc<str>>) {
        let (out, drain) = crate::net::outbox::new(MAX_OUTBOX_BYTES);
        (Peer { conn, rep, out, kill }, drain)
    }

    /// Queues a message; a client too far behind is cut off.
    pub fn send(&self, msg: impl Into<Arc<str>>) {
        if !self.out.push(msg.into()) {
            self.kill.notify_one();
        }
    }
}

/// The clients bound to the Usbor.
pub type Clients = Arc<Mutex<Vec<Peer>>>;

pub fn broadcast(clients: &Clients, msg: &str) {
    let msg: Arc<str> = msg.into();
    for p in lock(clients).iter() {
        p.send(Arc::clone(&msg));
    }
}
