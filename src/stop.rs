//! How a device says it was stopped: the one type a clock, a robot target
//! or a message link returns when the run's interrupt flag (Ctrl-C, a
//! halt, the time limit) cut short what it was doing, beside the ordinary
//! failure that is only a message.
//!
//! A device cannot tell those three causes apart — it sees one flag — so it
//! says [`Stop::Interrupted`] and the interpreter, which knows the host's
//! halt signal and budget, decides which of them it was
//! (`RtError::stopped_in`). Nothing recognises a stop by its text: the
//! text `interrupted` is what [`Stop::Interrupted`] shows, never what
//! decides.

/// Why a device did not finish what it was asked to do.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum Stop {
    /// The run's interrupt flag was raised while it waited or moved.
    #[error("interrupted")]
    Interrupted,
    /// It failed; the message says why (a clock that would overflow, a
    /// connection that was lost).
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
