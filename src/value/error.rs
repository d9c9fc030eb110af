//! Run-time errors and other ways a program stops early.

use crate::diag::Diagnostic;
use crate::source::Span;

#[derive(Clone, Debug, PartialEq)]
pub enum StopKind {
    /// A run-time error; `try ... catch` can catch it.
    Error,
    /// The whole system was told to halt (a `halt` message); the reason.
    Halt(String),
    /// Ctrl-C.
    Interrupted,
    /// The target refused what the program asked of it, for good: a read
    /// `rsx compile` cannot write down (a sensor, the clock, a message, a
    /// file write). Not catchable: a program that caught it would go on
    /// differently from the same program run, so the error ends it.
    Refused,
}

/// Why a program stopped before its end.
#[derive(Clone, Debug, PartialEq)]
pub struct RtError {
    pub kind: StopKind,
    pub message: String,
    pub span: Span,
    pub hint: Option<String>,
    /// Calls that were running, innermost first: (what, call site, how
    /// many times that call was on the stack). At most [`MAX_FRAMES`]
    /// entries are kept.
    pub trace: Vec<(String, Span, usize)>,
    /// Calls not kept in `trace` (beyond [`MAX_FRAMES`] entries).
    pub dropped: usize,
}

/// A limit the program reached (`crate::limits`): a catchable error.
impl From<crate::limits::Limit> for Box<RtError> {
    fn from(l: crate::limits::Limit) -> Box<RtError> {
        Box::new(RtError::new(l.message, l.span).with_hint(l.hint))
    }
}

/// How many distinct call frames an error keeps.
pub const MAX_FRAMES: usize = 64;

impl RtError {
    pub fn new(message: impl Into<String>, span: Span) -> RtError {
        RtError {
            kind: StopKind::Error,
            message: message.into(),
            span,
            hint: None,
            trace: Vec::new(),
            dropped: 0,
        }
    }

    pub fn with_hint(mut self, hint: impl Into<String>) -> RtError {
        self.hint = Some(hint.into());
        self
    }

    pub fn halt(reason: impl Into<String>, span: Span) -> RtError {
        let reason = reason.into();
        RtError {
            kind: StopKind::Halt(reason.clone()),
            message: format!("halted: {reason}"),
            span,
            hint: None,
            trace: Vec::new(),
            dropped: 0,
        }
    }

    /// The target's refusal of a read it cannot do (see
    /// [`StopKind::Refused`]): it ends the program, `try` cannot catch it.
    pub fn refused(message: impl Into<String>, span: Span) -> Box<RtError> {
        Box::new(RtError {
            kind: StopKind::Refused,
            ..RtError::new(message, span)
        })
    }

    /// The error of a program that found its interrupt flag set at `span`:
    /// the time limit when it is up (an ordinary, catchable limit error,
    /// wherever the program was: in a loop, in a paced `wait` or a
    /// `synchronize`), else a halt or Ctrl-C.
    pub fn stopped_in(host: &crate::host::Host, span: Span) -> Box<RtError> {
        if host.halt.reason().is_none() && host.budget.timed_out() {
            return host.budget.timeout_error(span).into();
        }
        Box::new(RtError::stopped(&host.halt, span))
    }

    /// The error of what a device (a robot, its clock) did not do, at
    /// `span`: its interruption is the run's stop ([`stopped_in`](Self::stopped_in):
    /// a halt, Ctrl-C or the time limit), its refusal for good ends the
    /// program ([`StopKind::Refused`]), its failure is an ordinary error.
    pub fn of_stop(host: &crate::host::Host, stop: crate::stop::Stop, span: Span) -> Box<RtError> {
        match stop {
            crate::stop::Stop::Interrupted => RtError::stopped_in(host, span),
            crate::stop::Stop::Refused(m) => RtError::refused(m, span),
            crate::stop::Stop::Failed(m) => Box::new(RtError::new(m, span)),
        }
    }

    pub fn interrupted(span: Span) -> RtError {
        RtError {
            kind: StopKind::Interrupted,
            message: crate::stop::INTERRUPTED.to_string(),
            span,
            hint: None,
            trace: Vec::new(),
            dropped: 0,
        }
    }

    /// The error that ends a program whose interrupt flag is set: a halt
    /// when the system was told to halt, else an interruption (Ctrl-C).
    pub fn stopped(halt: &crate::net::HaltSignal, span: Span) -> RtError {
        match halt.reason() {
            Some(reason) => RtError::halt(reason, span),
            None => RtError::interrupted(span),
        }
    }

    /// Records that the error passed out of a call of `what` made at
    /// `span`; a call site already in the trace (recursion, direct or
    /// mutual) is counted instead of listed again.
    pub fn push_frame(&mut self, what: &str, span: Span) {
        if let Some((_, _, n)) = self.trace.iter_mut().find(|(w, s, _)| *s == span && w == what) {
            *n += 1;
            return;
        }
        if self.trace.len() < MAX_FRAMES {
            self.trace.push((what.to_string(), span, 1));
        } else {
            self.dropped += 1;
        }
    }

    pub fn catchable(&self) -> bool {
        self.kind == StopKind::Error
    }

    /// The diagnostic shown for this error.
    pub fn to_diagnostic(&self) -> Diagnostic {
        let mut d = Diagnostic::error(self.message.clone(), self.span);
        if let Some(h) = &self.hint {
            d = d.with_hint(h.clone());
        }
        let frames = &self.trace;
        for (what, span, n) in frames.iter().take(4) {
            let times = if *n > 1 {
                format!(" ({n} times)")
            } else {
                String::new()
            };
            d = d.with_secondary(*span, format!("in {what} called here{times}"));
        }
        let more: usize = frames.iter().skip(4).map(|(_, _, n)| n).sum::<usize>() + self.dropped;
        if more > 0 {
            d = d.with_note(format!("... and {more} more calls"));
        }
        d
    }
}

pub type RtResult<T> = Result<T, Box<RtError>>;

/// Shorthand for a boxed run-time error.
pub fn rt_err<T>(message: impl Into<String>, span: Span) -> RtResult<T> {
    Err(Box::new(RtError::new(message, span)))
}
