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
}

/// Why a program stopped before its end.
#[derive(Clone, Debug, PartialEq)]
pub struct RtError {
    pub kind: StopKind,
    pub message: String,
    pub span: Span,
    pub hint: Option<String>,
    /// Calls that were running, innermost first: (what, call site).
    pub trace: Vec<(String, Span)>,
}

impl RtError {
    pub fn new(message: impl Into<String>, span: Span) -> RtError {
        RtError {
            kind: StopKind::Error,
            message: message.into(),
            span,
            hint: None,
            trace: Vec::new(),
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
        }
    }

    pub fn interrupted(span: Span) -> RtError {
        RtError {
            kind: StopKind::Interrupted,
            message: "interrupted".to_string(),
            span,
            hint: None,
            trace: Vec::new(),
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
        // Consecutive identical frames (recursion) are shown once.
        let mut frames: Vec<(&String, Span, usize)> = Vec::new();
        for (what, span) in &self.trace {
            match frames.last_mut() {
                Some((w, s, n)) if *w == what && *s == *span => *n += 1,
                _ => frames.push((what, *span, 1)),
            }
        }
        for (what, span, n) in frames.iter().take(4) {
            let times = if *n > 1 {
                format!(" ({n} times)")
            } else {
                String::new()
            };
            d = d.with_secondary(*span, format!("in {what} called here{times}"));
        }
        if frames.len() > 4 {
            d = d.with_note(format!("... and {} more calls", frames.len() - 4));
        }
        d
    }
}

pub type RtResult<T> = Result<T, Box<RtError>>;

/// Shorthand for a boxed run-time error.
pub fn rt_err<T>(message: impl Into<String>, span: Span) -> RtResult<T> {
    Err(Box::new(RtError::new(message, span)))
}
