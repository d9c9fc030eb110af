//! How a device says it was stopped: the one type a clock, a robot target
//! (its waits, its reads, its start-up) returns when the run's interrupt
//! flag (Ctrl-C, a halt, the time limit) cut short what it was doing,
//! beside the target's refusal for good and the ordinary failure that is
//! only a message. A message link says the same with its own type
//! (`net::link::LinkError`), which also knows a connection that is down.
//!
//! A device cannot tell those three causes apart — it sees one flag — so it
//! says [`Stop::Interrupted`] and the interpreter, which knows the host's
//! halt signal and budget, decides which of them it was
//! (`RtError::stopped_in`). Nothing recognises a stop by its text: the
//! text `interrupted` is what [`Stop::Interrupted`] shows, never what
//! decides.

/// What an interruption says to the user (on stderr, in a REPL, in a
/// scenario's log): the one place the text is written. Code never compares
/// with it; `tests/it/stop_text.rs` fails if any comes to.
pub const INTERRUPTED: &str = "interrupted";

/// Why a device did not finish what it was asked to do.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum Stop {
    /// The run's interrupt flag was raised while it waited or moved.
    #[error("{}", INTERRUPTED)]
    Interrupted,
    /// The target refuses this kind of request for good (`rsx compile`
    /// cannot write down a sensor read, the clock or a wait on it): the
    /// program ends, `try` cannot catch it (`StopKind::Refused`).
    #[error("{0}")]
    Refused(String),
    /// It failed; the message says why (a clock that would overflow, a
    /// connection that was lost, a servo the pod does not have).
    #[error("{0}")]
    Failed(String),
}

impl Stop {
    /// Whether this is the interrupt flag's stop rather than a failure.
    pub fn is_interrupt(&self) -> bool {
        matches!(self, Stop::Interrupted)
    }
}

/// A failure that is only a message.
impl From<String> for Stop {
    fn from(message: String) -> Stop {
        Stop::Failed(message)
    }
}
