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
//! (`native::stopped_in`). Nothing recognises a stop by its text: the
//! text `interrupted` is what [`Stop::Interrupted`] shows, never what
//! decides.
//!
//! Something that takes robot time (a clock's advance, a robot's command
//! or sleep) says how it went in its return value, [`Timed`]: over where
//! it was called, or to go on while the program is suspended, or stopped.
//! That value is the one way a device asks for a suspension; nothing is
//! set on the side for the interpreter to look at afterwards.

use std::task::Poll;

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

/// What a device returns from something that takes robot time:
///
/// - `Ok(Poll::Ready(()))`: the time has passed where it was called (a
///   virtual clock counted it, a paced one slept, a live robot moved);
/// - `Ok(Poll::Pending)`: it cannot wait where it is called (a robot of a
///   virtual-time scenario, whose time passes while the scheduler runs the
///   others): the program must suspend here, and it is resumed once the
///   time has passed. Every layer between the device and the
///   interpreter hands this on as it is (decorators of a robot too);
/// - `Err(e)`: it was stopped or failed ([`Stop`], or a robot's own error).
///
/// A message link says "would wait" the same way, with a `Poll` of what it
/// received (`net::link::Link::recv`).
pub type Timed<E = Stop> = Result<Poll<()>, E>;

/// A failure that is only a message.
impl From<String> for Stop {
    fn from(message: String) -> Stop {
        Stop::Failed(message)
    }
}
