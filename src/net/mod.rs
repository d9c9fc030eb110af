//! Messaging between robots: the embedded hub, the wire format, and the
//! robot side (a [`Link`] to the other robots — over TCP to the hub, or
//! through an MQTT broker — plus the [`Messenger`] state the interpreter
//! keeps). The `msg` standard module and the `winsock`, `start` and
//! `synchronize(robot, ms)` builtins are built on it.
//!
//! Uses nothing else of rsx: the messages carry JSON, and the `msg`
//! module converts values to and from it (`stdlib::json`).

pub mod client;
pub mod hub;
pub mod inbox;
pub mod link;
pub mod messenger;
#[cfg(feature = "mqtt")]
pub mod mqtt;
pub mod mqtt_payload;
pub mod msg_frame;
pub mod tasks;
pub mod url;
pub mod watch;
pub mod wire;

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

pub use link::Link;
pub use messenger::{Messenger, NetConfig};

/// Opens a robot's link to the hub or broker at `addr` (`HOST:PORT` or an
/// `mqtt://`/`mqtts://` URL) under `name`. Errors never show a password.
pub fn open(
    addr: &str,
    name: &str,
    token: Option<String>,
    halt: HaltSignal,
) -> Result<Box<dyn Link>, String> {
    match url::parse(addr, std::env::var("RSX_MQTT_PASSWORD").ok())? {
        url::HubAddr::Tcp(a) => Ok(Box::new(client::TcpLink::connect(&a, name, token, halt)?)),
        #[cfg(feature = "mqtt")]
        url::HubAddr::Mqtt(u) => Ok(Box::new(mqtt::MqttLink::connect(&u, name, halt)?)),
        #[cfg(not(feature = "mqtt"))]
        url::HubAddr::Mqtt(_) => Err(url::WITHOUT_MQTT.to_string()),
    }
}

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
