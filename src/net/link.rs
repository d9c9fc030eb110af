//! The robot side of messaging, whatever carries it: a TCP connection to
//! the embedded hub ([`TcpLink`](crate::net::client::TcpLink)), an MQTT
//! broker ([`MqttLink`](crate::net::mqtt::MqttLink)) or the in-process
//! scheduler of a virtual-time scenario.

use crate::net::wire::Message;

/// What a robot can ask the hub about another robot: the tasks it offers
/// (option → valid selections, `null` for any), `None` when that robot is
/// not connected.
pub type Tasks = serde_json::Map<String, serde_json::Value>;

/// A robot's connection to the other robots.
pub trait Link {
    /// This robot's name on the hub.
    fn name(&self) -> &str;
    /// Whether the connection is up.
    fn connected(&self) -> bool;
    /// Sends a message (its `from` is set by the hub).
    fn send(&mut self, msg: Message) -> Result<(), String>;
    /// Waits up to `ms` of robot time for the next message. Returns it (or
    /// `None` when the time is up, or the program was told to stop) and
    /// the milliseconds of robot time that passed which the robot's own
    /// clock has not counted yet. A connection that is down is no error
    /// here: the wait goes on while the link reconnects (the caller asks
    /// [`connected`](Link::connected) when its wait is over).
    fn recv(&mut self, ms: i64) -> Result<(Option<Message>, i64), String>;
    /// What `robot` offers, or `None` if it is not connected.
    fn query(&mut self, robot: &str) -> Result<Option<Tasks>, String>;
    /// Announces the tasks this robot offers.
    fn offer(&mut self, tasks: Tasks) -> Result<(), String>;
    /// The task `robot` is busy with, as far as this link has seen.
    fn busy(&self, _robot: &str) -> Option<crate::net::tasks::Busy> {
        None
    }
    /// Why the last thing that went wrong went wrong (a lost connection, a
    /// failed reconnection, a message that could not be delivered).
    fn last_error(&self) -> Option<String> {
        None
    }
    /// What the link counted: messages received and dropped unread.
    fn stats(&self) -> crate::net::inbox::Stats {
        crate::net::inbox::Stats::default()
    }
    /// Whether waits on this link take real time (every link but the
    /// in-process scheduler of a virtual-time scenario): a wait's deadline
    /// is then an instant of the wall clock.
    fn real_time(&self) -> bool {
        true
    }
    /// Leaves the hub.
    fn close(&mut self);
}
