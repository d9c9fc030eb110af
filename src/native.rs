//! Native (Rust) functions, the context they run in, and the table the
//! runtime finds them in by id.
//!
//! This module joins the runtime and the host: a value names a native by
//! its plain signature ([`NativeSig`]), and only here does a signature
//! meet its function ([`NativeDef`]) and the [`Host`] the function is
//! lent. The VM looks a native up by its id ([`Natives::get`]) once per
//! call site, when it lowers the program, and calls it through its
//! [`NativeDef`] from then on.
//!
//! A native is `fn(&mut Ctx, &[Value], Span)`: it sees its arguments as a
//! slice (a window of the caller's registers), the span of the call, and a
//! context that lends it the [`Host`]. It never sees the interpreter's
//! internals. Nearly every native only computes and returns its value
//! ([`NativeFn::Value`]); the few that need the interpreter's help return
//! a [`Flow`] instead ([`NativeFn::Flow`]), as piccolo's callbacks return a
//! `CallbackReturn`.
//!
//! A native never runs rsx code itself (that would nest the interpreter
//! on the Rust stack). One that needs a callback or a macro run asks for
//! it ([`Ctx::then_call`], [`Ctx::then_macro`]), keeps how far it got
//! ([`Ctx::keep`]) and returns [`Flow::Again`]; the interpreter runs the
//! call and then calls the native again with the same arguments, where it
//! takes its state back ([`Ctx::resume`]). A native that would wait (a
//! scenario robot's message wait) does the same with [`Flow::Pause`]: the
//! program is suspended, and the native called again once it resumes. It
//! knows it would wait from what the device returned (`Poll::Pending`,
//! see [`crate::stop::Timed`]), never from anything set on the side. An
//! error is only ever an error: nothing that means "suspend" travels in a
//! [`RtError`].

use std::fmt;

use std::any::Any;
use std::task::Poll;

use crate::host::Host;
use crate::net::HaltSignal;
pub use crate::sig::{NativeId, NativeSig};
use crate::source::Span;
use crate::value::error::{RtError, RtResult};
use crate::value::Value;

/// A native function: builtins and the native half of stdlib modules.
pub struct NativeDef {
    /// Its name, arity and place in [`Natives`].
    pub sig: NativeSig,
    pub func: NativeFn,
}

/// Numbers the rows of native table `table` (their [`NativeId`]s), at
/// compile time: `static T: &[NativeDef] = &table(1, [...]);`.
pub const fn table<const N: usize>(table: u16, mut defs: [NativeDef; N]) -> [NativeDef; N] {
    let mut rest: &mut [NativeDef] = &mut defs;
    let mut index = 0;
    while let [def, tail @ ..] = rest {
        def.sig.id = NativeId { table, index };
        // More than `u16::MAX` rows fail to compile here.
        index += 1;
        rest = tail;
    }
    defs
}

/// Every native there is, as tables numbered by [`table`]: what a
/// [`NativeId`] points into.
#[derive(Clone, Copy)]
pub struct Natives(pub &'static [&'static [NativeDef]]);

impl Natives {
    /// No natives at all.
    pub const NONE: Natives = Natives(&[]);

    /// The native `id` names, if there is one.
    #[inline]
    pub fn get(&self, id: NativeId) -> Option<&'static NativeDef> {
        let tables: &'static [&'static [NativeDef]] = self.0;
        let def = tables.get(usize::from(id.table))?.get(usize::from(id.index))?;
        (def.sig.id == id).then_some(def)
    }

    /// Every native, table by table.
    pub fn iter(&self) -> impl Iterator<Item = &'static NativeDef> {
        let tables: &'static [&'static [NativeDef]] = self.0;
        tables.iter().flat_map(|t| t.iter())
    }
}

impl fmt::Debug for Natives {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "<{} natives>", self.iter().count())
    }
}

/// The function of a native, by what it may return.
#[derive(Clone, Copy)]
pub enum NativeFn {
    /// It computes its value (nearly every native).
    Value(fn(&mut Ctx<'_>, &[Value], Span) -> RtResult<Value>),
    /// It may ask the interpreter for a call first, or to suspend.
    Flow(fn(&mut Ctx<'_>, &[Value], Span) -> RtResult<Flow>),
}

/// What a call of a native comes to, besides an error.
#[derive(Debug, PartialEq)]
pub enum Flow {
    /// It is done: its result.
    Value(Value),
    /// It asked for a call of rsx code ([`Ctx::then_call`],
    /// [`Ctx::then_macro`]); call it again, with the same arguments, once
    /// that returns.
    Again,
    /// It would wait where it cannot (a robot of a virtual-time scenario):
    /// suspend the program, and call it again once it resumes.
    Pause,
}

impl Flow {
    /// The flow of a wait that is ready (its result) or still pending
    /// (suspend, see [`Flow::Pause`]).
    pub fn of(waited: Poll<RtResult<Value>>) -> RtResult<Flow> {
        match waited {
            Poll::Ready(r) => r.map(Flow::Value),
            Poll::Pending => Ok(Flow::Pause),
        }
    }
}

impl fmt::Debug for NativeDef {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "<native {}>", self.sig.name)
    }
}

impl NativeDef {
    /// Calls the native on `args` (the call at `span`).
    #[inline]
    pub fn call(&self, cx: &mut Ctx<'_>, args: &[Value], span: Span) -> RtResult<Flow> {
        match self.func {
            NativeFn::Value(f) => f(cx, args, span).map(Flow::Value),
            NativeFn::Flow(f) => f(cx, args, span),
        }
    }

    /// Whether `n` arguments are acceptable.
    pub fn takes(&self, n: usize) -> bool {
        self.sig.takes(n)
    }
}

/// The error of a program that found its interrupt flag set at `span`:
/// the time limit when it is up (an ordinary, catchable limit error,
/// wherever the program was: in a loop, in a paced `wait` or a
/// `synchronize`), else a halt or Ctrl-C.
pub fn stopped_in(host: &Host, span: Span) -> Box<RtError> {
    if host.halt.reason().is_none() && host.budget.timed_out() {
        return host.budget.timeout_error(span).into();
    }
    Box::new(stopped(&host.halt, span))
}

/// The error of what a device (a robot, its clock) did not do, at
/// `span`: its interruption is the run's stop ([`stopped_in`]: a halt,
/// Ctrl-C or the time limit), its refusal for good ends the program
/// (`StopKind::Refused`), its failure is an ordinary error.
pub fn of_stop(host: &Host, stop: crate::stop::Stop, span: Span) -> Box<RtError> {
    match stop {
        crate::stop::Stop::Interrupted => stopped_in(host, span),
        crate::stop::Stop::Refused(m) => RtError::refused(m, span),
        crate::stop::Stop::Failed(m) => Box::new(RtError::new(m, span)),
    }
}

/// The error that ends a program whose interrupt flag is set: a halt
/// when the system was told to halt, else an interruption (Ctrl-C).
pub fn stopped(halt: &HaltSignal, span: Span) -> RtError {
    match halt.reason() {
        Some(reason) => RtError::halt(reason, span),
        None => RtError::interrupted(span),
    }
}

/// The first `N` arguments of the native `f`, or a run-time error at the
/// call (`span`) when fewer were passed. The arity check before a call
/// rules that out; a wrong arity table still must not become a panic, so
/// natives read the arguments they need through this, never `args[i]`.
pub fn required<'v, const N: usize>(f: &str, args: &'v [Value], span: Span) -> RtResult<&'v [Value; N]> {
    args.first_chunk::<N>()
        .ok_or_else(|| too_few(f, N, args.len(), span))
}

/// The error of a native `f` that needs `n` arguments and was passed `got`.
pub fn too_few(f: &str, n: usize, got: usize, span: Span) -> Box<RtError> {
    let s = if n == 1 { "" } else { "s" };
    let were = if got == 1 { "was" } else { "were" };
    Box::new(RtError::new(
        format!("`{f}` needs {n} argument{s} here, but {got} {were} passed"),
        span,
    ))
}

/// What the interpreter offers a native beyond its arguments.
pub trait Engine {
    fn host(&mut self) -> &mut Host;
    /// Calls the function value `f` with `args` once the native has
    /// returned [`Flow::Again`]; false when `f` is not a function.
    fn then_call(&mut self, f: &Value, args: Vec<Value>) -> bool;
    /// Runs the program's macro `name` `count` times once the native has
    /// returned [`Flow::Again`]; false when there is no such macro.
    fn then_macro(&mut self, name: &str, count: i64) -> bool;
    /// The state this call of the native kept when it last returned
    /// early, if any.
    fn resume(&mut self) -> Option<Box<dyn Any>>;
    /// Keeps state for the next call of this native at this place.
    fn keep(&mut self, state: Box<dyn Any>);
}

/// Where the arguments of a native call are written: looked up in its
/// code's table of call sites only when a native asks (to point an error
/// at an argument), so a call that goes well costs nothing for them.
#[derive(Clone, Copy)]
pub struct ArgSpans<'a> {
    /// Call sites by instruction index, sorted, each with its arguments'
    /// spans.
    sites: &'a [(u32, Box<[Span]>)],
    at: u32,
}

impl<'a> ArgSpans<'a> {
    /// No spans known (every argument is the whole call).
    pub const NONE: ArgSpans<'static> = ArgSpans { sites: &[], at: 0 };

    /// The spans of the call at instruction `at` in `sites` (sorted by
    /// instruction).
    pub fn at(sites: &'a [(u32, Box<[Span]>)], at: usize) -> ArgSpans<'a> {
        ArgSpans {
            sites,
            at: u32::try_from(at).unwrap_or(u32::MAX),
        }
    }

    /// The span of argument `i`, if known.
    pub fn get(&self, i: usize) -> Option<Span> {
        let site = self.sites.binary_search_by_key(&self.at, |(at, _)| *at).ok()?;
        self.sites.get(site)?.1.get(i).copied()
    }
}

/// The context of one native call.
pub struct Ctx<'a> {
    engine: &'a mut dyn Engine,
    span: Span,
    arg_spans: ArgSpans<'a>,
}

impl<'a> Ctx<'a> {
    pub fn new(engine: &'a mut dyn Engine, span: Span, arg_spans: ArgSpans<'a>) -> Ctx<'a> {
        Ctx {
            engine,
            span,
            arg_spans,
        }
    }

    /// The robot, sinks, random streams and module state.
    #[inline]
    pub fn host(&mut self) -> &mut Host {
        self.engine.host()
    }

    /// The span of argument `i` as written at the call (the whole call when
    /// it is not known).
    pub fn arg_span(&self, i: usize) -> Span {
        self.arg_spans.get(i).unwrap_or(self.span)
    }

    /// Asks for a call of `f(args)` before this native runs again (then
    /// return [`Flow::Again`]); false when `f` is not a function.
    pub fn then_call(&mut self, f: &Value, args: Vec<Value>) -> bool {
        self.engine.then_call(f, args)
    }

    /// Asks for a run of the program's macro `name`, `count` times, before
    /// this native runs again (then return [`Flow::Again`]); false when
    /// the program has no such macro.
    pub fn then_macro(&mut self, name: &str, count: i64) -> bool {
        self.engine.then_macro(name, count)
    }

    /// The state this native kept ([`Ctx::keep`]) when it last returned
    /// early from this call, taken back.
    pub fn resume<T: 'static>(&mut self) -> Option<T> {
        let b = self.engine.resume()?;
        b.downcast::<T>().ok().map(|b| *b)
    }

    /// Keeps `state` for the next call of this native at this place (it is
    /// dropped if the call is abandoned, by an error or a halt).
    pub fn keep<T: 'static>(&mut self, state: T) {
        self.engine.keep(Box::new(state));
    }
}

#[cfg(test)]
mod tests {
    use super::ArgSpans;
    use crate::source::{FileId, Span};

    fn span(at: usize) -> Span {
        Span::new(FileId::default(), at, at + 1)
    }

    #[test]
    fn a_call_sites_argument_spans_are_found_by_its_instruction() {
        let sites: Vec<(u32, Box<[Span]>)> = vec![
            (3, vec![span(10), span(12)].into()),
            (7, vec![span(20)].into()),
            (40, vec![span(30), span(32), span(34)].into()),
        ];
        assert_eq!(ArgSpans::at(&sites, 3).get(1), Some(span(12)));
        assert_eq!(ArgSpans::at(&sites, 7).get(0), Some(span(20)));
        assert_eq!(ArgSpans::at(&sites, 40).get(2), Some(span(34)));
        // An argument past those written, and a call with none recorded.
        assert_eq!(ArgSpans::at(&sites, 7).get(1), None);
        assert_eq!(ArgSpans::at(&sites, 5).get(0), None);
        assert_eq!(ArgSpans::NONE.get(0), None);
    }
}
