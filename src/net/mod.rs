//! Messaging between robots: the hub, the wire format, and the robot side
//! (a [`Link`] to the other robots plus the [`Messenger`] state the
//! interpreter keeps). The `msg` standard module and the `winsock`,
//! `start` and `synchronize(robot, ms)` builtins are built on it.

pub mod client;
pub mod convert;
pub mod hub;
pub mod inbox;
pub mod link;
pub mod messenger;
pub mod wire;

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

pub use link::Link;
pub use messenger::{Messenger, NetConfig};

/// Raised when the system must halt: records the reason and trips the
/// interpreter's interrupt flag so a running program stops at once.
#[derive(Clone, Debug, Default)]
pub struct HaltSignal {
    reason: Arc<Mutex<Option<String>>>,
    interrupt: Arc<AtomicBool>,
}

impl HaltSignal {
    /// A signal that trips `interrupt`.
    pub fn new(interrupt: Arc<AtomicBool>) -> HaltSignal {
        HaltSignal {
            reason: Arc::default(),
            interrupt,
        }
    }

    /// Records the first reason and stops the program.
    pub fn raise(&self, reason: String) {
        if let Ok(mut r) = self.reason.lock() {
            if r.is_none() {
                *r = Some(reason);
            }
        }
        self.interrupt.store(true, Ordering::Relaxed);
    }

    /// The interrupt flag this signal trips.
    pub fn flag(&self) -> Arc<AtomicBool> {
        self.interrupt.clone()
    }

    /// Why the system halted, if it did.
    pub fn reason(&self) -> Option<String> {
        self.reason.lock().ok().and_then(|r| r.clone())
    }
}
