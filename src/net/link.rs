//! The robot side of messaging, whatever carries it: a TCP connection to
//! the embedded hub ([`TcpLink`](crate::net::client::TcpLink)), an MQTT
//! broker ([`MqttLink`](crate::net::mqtt::MqttLink)) or the in-process
//! scheduler of a virtual-time scenario.

use std::task::Poll;

use crate::net::wire::Message;

/// What [`Link::recv`] got: the message (`None` when the time is up, or
/// the program was told to stop) and the milliseconds of robot time that
/// passed which the robot's own clock has not counted yet.
pub type Received = (Option<Message>, i64);

/// What a robot can ask the hub about another robot: the tasks it offers
/// (option → valid selections, `null` for any), `None` when that robot is
/// not connected.
pub type Tasks = serde_json::Map<String, serde_json::Value>;

/// Why a link call did not do what it was asked.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum LinkError {
    /// The run's interrupt flag (Ctrl-C, a halt, the time limit) ended
    /// its wait.
    #[error("{}", crate::stop::INTERRUPTED)]
    Interrupted,
    /// The hub or broker cannot be reached; why, when the link knows.
    #[error("No connection{}", .0.as_deref().map(|why| format!(": {why}")).unwrap_or_default())]
    NoConnection(Option<String>),
    /// It failed otherwise; the message says why.
    #[error("{0}")]
    Failed(String),
}

impl LinkError {
    /// The error of a link that is down, from what it last recorded: why
    /// the connection was lost, or whatever else it was told last.
    pub fn down(last_error: Option<&LastError>) -> LinkError {
        LinkError::NoConnection(last_error.map(|e| e.reason().to_string()))
    }
}

/// What a link recorded last that went wrong ([`Link::last_error`]), kept
/// as what it is, so the error of a link that is down is built from it
/// rather than read back from its text.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum LastError {
    /// The connection was lost, or could not be made again: why.
    #[error("No connection: {0}")]
    Lost(String),
    /// Something else went wrong, the connection up or not: a message the
    /// hub could not deliver, one the link dropped or ignored.
    #[error("{0}")]
    Other(String),
}

impl LastError {
    /// Why, without the `No connection` a lost connection is shown with.
    pub fn reason(&self) -> &str {
        match self {
            LastError::Lost(why) | LastError::Other(why) => why,
        }
    }
}

/// A failure that is only a message (a frame that cannot be encoded).
impl From<String> for LinkError {
    fn from(message: String) -> LinkError {
        LinkError::Failed(message)
    }
}

/// A robot's connection to the other robots.
pub trait Link {
    /// This robot's name on the hub.
    fn name(&self) -> &str;
    /// Whether the connection is up.
    fn connected(&self) -> bool;
    /// Sends a message (its `from` is set by the hub).
    fn send(&mut self, msg: Message) -> Result<(), LinkError>;
    /// Waits up to `ms` of robot time for the next message: `Ready` with
    /// what it got ([`Received`]), or `Pending` when the robot cannot wait
    /// here (a robot of a virtual-time scenario: its program suspends, and
    /// the scheduler resumes it when a message comes or the time is up, as
    /// [`crate::stop::Timed`] says for robot time). A connection that is
    /// down is no error here: the wait goes on while the link reconnects
    /// (the caller asks [`connected`](Link::connected) when its wait is
    /// over).
    fn recv(&mut self, ms: i64) -> Result<Poll<Received>, LinkError>;
    /// What `robot` offers, or `None` if it is not connected.
    fn query(&mut self, robot: &str) -> Result<Option<Tasks>, LinkError>;
    /// Announces the tasks this robot offers.
    fn offer(&mut self, tasks: Tasks) -> Result<(), LinkError>;
    /// The task `robot` is busy with, as far as this link has seen.
    fn busy(&self, _robot: &str) -> Option<crate::net::tasks::Busy> {
        None
    }
    /// Why the last thing that went wrong went wrong (a lost connection, a
    /// failed reconnection, a message that could not be delivered).
    fn last_error(&self) -> Option<LastError> {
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
