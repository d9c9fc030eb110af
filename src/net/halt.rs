//! [`HaltSignal`]: how a halt reaches a running program — the first
//! reason is kept and the interpreter's interrupt flag is tripped, so a
//! program stops at once and every blocking wait of a link ends.
//!
//! Uses the one lock rule (`sync`) only.

use std::sync::{Arc, Mutex};

use crate::sync::Interrupt;

/// Raised when the system must halt: records the reason and trips the
/// interpreter's interrupt flag so a running program stops at once.
#[derive(Clone, Debug, Default)]
pub struct HaltSignal {
    reason: Arc<Mutex<Option<String>>>,
    interrupt: Interrupt,
}

impl HaltSignal {
    /// A signal that trips `interrupt`.
    pub fn new(interrupt: Interrupt) -> HaltSignal {
        HaltSignal {
            reason: Arc::default(),
            interrupt,
        }
    }

    /// Records the first reason and stops the program.
    pub fn raise(&self, reason: String) {
        let mut r = crate::sync::lock(&self.reason);
        if r.is_none() {
            *r = Some(reason);
        }
        drop(r);
        self.interrupt.raise();
    }

    /// Whether the program was told to stop (Ctrl-C or a halt): a link's
    /// waits on its condition variables are woken by the raise
    /// ([`Interrupt::on_raise`]) and end at once; a socket read looks at
    /// this at least every [`SLICE`](crate::net::inbox::SLICE).
    pub fn stopping(&self) -> bool {
        self.interrupt.is_raised()
    }

    /// The interrupt flag this signal trips.
    pub fn flag(&self) -> Interrupt {
        self.interrupt.clone()
    }

    /// Why the system halted, if it did.
    pub fn reason(&self) -> Option<String> {
        crate::sync::lock(&self.reason).clone()
    }
}
