//! Exit codes, and the one mapping from why a program stopped to its exit
//! code (`rsx run`, plain Rascal, the REPL, `rsx compile` and scenario
//! robots all end through [`stopped`]).

use crate::interp::StopKind;
use crate::stop::INTERRUPTED;

/// The program ran to its end (or the command did what it was asked).
pub const EXIT_OK: i32 = 0;
/// A syntax, name, run-time or robot error (reported as a diagnostic).
pub const EXIT_ERROR: i32 = 1;
/// A usage error: bad flags, a file that cannot be read, before anything runs.
pub const EXIT_USAGE: i32 = 2;
/// The system was told to halt (a `halt` message).
pub const EXIT_HALT: i32 = 3;
/// Ctrl-C (or a time limit that interrupted a wait).
pub const EXIT_INTERRUPTED: i32 = 130;

/// How a program that stopped early ends.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Stopped {
    pub code: i32,
    /// The line that says why (`halted: REASON`, `interrupted`); `None`
    /// for an error, which is reported as a diagnostic instead.
    pub line: Option<String>,
}

/// The exit code and message of a program stopped for `kind`.
pub fn stopped(kind: &StopKind) -> Stopped {
    match kind {
        StopKind::Halt(reason) => Stopped {
            code: EXIT_HALT,
            line: Some(format!("{HALTED}{reason}")),
        },
        StopKind::Interrupted => Stopped {
            code: EXIT_INTERRUPTED,
            line: Some(INTERRUPTED.to_string()),
        },
        StopKind::Error | StopKind::Refused => Stopped {
            code: EXIT_ERROR,
            line: None,
        },
    }
}

/// What the line of a halt starts with (`halted: REASON`).
const HALTED: &str = "halted: ";

/// Whether `line`, from the stderr of an rsx that exited with `code`, is
/// the line [`stopped`] wrote for that code. A scenario's real-time robots
/// are processes of their own: the exit code says how one stopped, and
/// this line, found by it, says why (a halt's reason is only text there).
pub fn is_stop_line(code: i32, line: &str) -> bool {
    match code {
        EXIT_HALT => line.starts_with(HALTED),
        EXIT_INTERRUPTED => line == INTERRUPTED,
        _ => false,
    }
}

/// The exit code of several runs together (a scenario's robots): a halt
/// first, then an interruption, then any error.
pub fn combined(codes: &[i32]) -> i32 {
    if codes.contains(&EXIT_HALT) {
        EXIT_HALT
    } else if codes.contains(&EXIT_INTERRUPTED) {
        EXIT_INTERRUPTED
    } else if codes.iter().any(|&c| c != EXIT_OK) {
        EXIT_ERROR
    } else {
        EXIT_OK
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_stop_has_its_code_and_line() {
        let halt = stopped(&StopKind::Halt("no go".into()));
        assert_eq!((halt.code, halt.line.as_deref()), (3, Some("halted: no go")));
        let int = stopped(&StopKind::Interrupted);
        assert_eq!((int.code, int.line.as_deref()), (130, Some("interrupted")));
        assert_eq!(stopped(&StopKind::Error), Stopped { code: 1, line: None });
        assert_eq!(stopped(&StopKind::Refused).code, 1);
    }

    #[test]
    fn a_halt_outranks_an_interruption_which_outranks_an_error() {
        assert_eq!(combined(&[0, 1, 130, 3]), 3);
        assert_eq!(combined(&[0, 1, 130]), 130);
        assert_eq!(combined(&[0, 2, 0]), 1);
        assert_eq!(combined(&[0, 0]), 0);
        assert_eq!(combined(&[]), 0);
    }
}
