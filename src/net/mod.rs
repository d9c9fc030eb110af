//! Messaging between robots: the embedded hub, the wire format, and the
//! robot side (a [`Link`] to the other robots — over TCP to the hub, or
//! through an MQTT broker — plus the [`Messenger`] state the interpreter
//! keeps). The `msg` standard module and the `winsock`, `start` and
//! `synchronize(robot, ms)` builtins are built on it.
//!
//! Uses nothing else of rsx but the robot: its observer (for
//! [`observed`]) and the robot trait (for [`report`], the periodic
//! position reports, a decorator of the robot). The messages carry JSON,
//! and the `msg` module converts values to and from it (`stdlib::json`).

pub mod client;
pub mod halt;
pub mod hub;
pub mod inbox;
pub mod key;
pub mod link;
pub mod messenger;
#[cfg(feature = "mqtt")]
pub mod mqtt;
pub mod mqtt_payload;
pub mod msg_frame;
pub mod observed;
pub mod outbox;
pub mod readable;
pub mod report;
pub mod route;
pub mod tasks;
pub mod url;
pub mod watch;
pub mod wire;

pub use halt::HaltSignal;
pub use link::{Link, LinkError};
pub use messenger::{Messenger, NetConfig};

/// Opens a robot's link to the hub or broker at `addr` (`HOST:PORT` or an
/// `mqtt://`/`mqtts://` URL) under `name`. Errors never show a password;
/// [`LinkError::Interrupted`] when the run was told to stop while it
/// waited for the broker.
pub fn open(
    addr: &str,
    name: &str,
    token: Option<String>,
    halt: HaltSignal,
) -> Result<Box<dyn Link>, LinkError> {
    match url::parse(addr, std::env::var("RSX_MQTT_PASSWORD").ok())? {
        url::HubAddr::Tcp(a) => Ok(Box::new(client::TcpLink::connect(&a, name, token, halt)?)),
        #[cfg(feature = "mqtt")]
        url::HubAddr::Mqtt(u) => Ok(Box::new(mqtt::MqttLink::connect(&u, name, halt)?)),
        #[cfg(not(feature = "mqtt"))]
        url::HubAddr::Mqtt(_) => Err(LinkError::Failed(url::WITHOUT_MQTT.to_string())),
    }
}
