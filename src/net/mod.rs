//! Messaging between robots: the embedded hub, the wire format, and the
//! robot side (a [`Link`] to the other robots — over TCP to the hub, or
//! through an MQTT broker — plus the [`Messenger`] state the interpreter
//! keeps). The `msg` standard module and the `winsock`, `start` and
//! `synchronize(robot, ms)` builtins are built on it.
//!
//! Uses nothing else of rsx but the robot's observer (for [`observed`]):
//! the messages carry JSON, and the `msg` module converts values to and
//! from it (`stdlib::json`).

pub mod client;
pub mod hub;
pub mod inbox;
pub mod link;
pub mod messenger;
#[cfg(feature = "mqtt")]
pub mod mqtt;
pub mod mqtt_payload;
pub mod msg_frame;
pub mod observed;
pub mod outbox;
pub mod route;
pub mod tasks;
pub mod url;
pub mod watch;
pub mod wire;

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};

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

    /// Whether the program was told to stop (Ctrl-C or a halt): every
    /// blocking wait of a link looks at this at least every
    /// [`inbox::SLICE`] and ends.
    pub fn stopping(&self) -> bool {
        self.interrupt.load(Ordering::Relaxed)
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

/// Locks a mutex whose data stays consistent even if a thread panicked
/// while holding it (every update under these locks is one step), so a
/// poisoned lock is used as it is rather than spreading the panic.
pub fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// A fresh random key (32 hex digits): the std hasher's per-process random
/// keys over the clock, the process id and a counter — unguessable by
/// another client, though not meant for cryptography.
pub fn session_key() -> String {
    use std::hash::{BuildHasher, Hasher};
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = NEXT.fetch_add(1, Ordering::Relaxed);
    let mut out = String::with_capacity(32);
    for half in 0..2u8 {
        let mut h = std::collections::hash_map::RandomState::new().build_hasher();
        h.write_u128(
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map(|d| d.as_nanos())
                .unwrap_or(0),
        );
        h.write_u32(std::process::id());
        h.write_u64(n);
        h.write_u8(half);
        out.push_str(&format!("{:016x}", h.finish()));
    }
    out
}
