//! Counting a program's steps against its budget
//! ([`crate::limits::Budget`]): every loop iteration, call and macro
//! repetition is one step, and every [`crate::limits::TICK`] steps the
//! budget, Ctrl-C and a halt are checked.

use crate::host::Host;
use crate::source::Span;
use crate::value::error::RtResult;

/// Counts one step of the program `host` runs (a loop iteration, a call, a
/// macro repetition): `Err` when it must stop at `span` — Ctrl-C, a halt,
/// or a limit of its [`Budget`](crate::limits::Budget).
#[inline(always)]
pub fn step(host: &mut Host, span: Span) -> RtResult<()> {
    if host.budget.tick() {
        return check_step(host, span);
    }
    Ok(())
}

/// The check [`step`] makes when the fuel is spent (for a caller that
/// counted the step itself with [`Budget::tick`](crate::limits::Budget::tick)).
#[cold]
#[inline(never)]
pub fn check_step(host: &mut Host, span: Span) -> RtResult<()> {
    // An interrupt the watchdog raised is the time limit, reported as such.
    if host.interrupted() && !host.budget.timed_out() {
        return Err(Box::new(crate::native::stopped(&host.halt, span)));
    }
    host.budget.refill(span)?;
    Ok(())
}
