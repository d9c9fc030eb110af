//! Native (Rust) functions and the context they run in.
//!
//! A native is `fn(&mut Ctx, &[Value], Span) -> RtResult<Value>`: it sees
//! its arguments as a slice (a window of the caller's registers), the span
//! of the call, and a context that lends it the [`Host`]. It never sees the
//! interpreter's internals.
//!
//! A native never runs rsx code itself (that would nest the interpreter
//! on the Rust stack). One that needs a callback or a macro run asks for
//! it ([`Ctx::then_call`], [`Ctx::then_macro`]), keeps how far it got
//! ([`Ctx::keep`]) and returns [`RtError::again`]; the interpreter runs the
//! call and then calls the native again with the same arguments, where it
//! takes its state back ([`Ctx::resume`]). A native that would wait (a
//! scenario robot's message wait) does the same with [`RtError::pause`]:
//! the program is suspended, and the native called again once it resumes.

use std::fmt;

use std::any::Any;

use super::error::{RtError, RtResult};
use super::Value;
use crate::host::Host;
use crate::source::Span;

/// A native function: builtins and the native half of stdlib modules.
pub struct NativeDef {
    pub name: &'static str,
    pub min_args: usize,
    /// `None`: any number of arguments.
    pub max_args: Option<usize>,
    pub func: NativeFn,
}

pub type NativeFn = fn(&mut Ctx<'_>, &[Value], Span) -> RtResult<Value>;

impl fmt::Debug for NativeDef {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "<native {}>", self.name)
    }
}

impl NativeDef {
    /// Whether `n` arguments are acceptable.
    pub fn takes(&self, n: usize) -> bool {
        n >= self.min_args && self.max_args.is_none_or(|m| n <= m)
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
    /// returned [`RtError::again`]; false when `f` is not a function.
    fn then_call(&mut self, f: &Value, args: Vec<Value>) -> bool;
    /// Runs the program's macro `name` `count` times once the native has
    /// returned [`RtError::again`]; false when there is no such macro.
    fn then_macro(&mut self, name: &str, count: i64) -> bool;
    /// The state this call of the native kept when it last returned
    /// early, if any.
    fn resume(&mut self) -> Option<Box<dyn Any>>;
    /// Keeps state for the next call of this native at this place.
    fn keep(&mut self, state: Box<dyn Any>);
}

/// The context of one native call.
pub struct Ctx<'a> {
    engine: &'a mut dyn Engine,
    span: Span,
    arg_spans: &'a [Span],
}

impl<'a> Ctx<'a> {
    pub fn new(engine: &'a mut dyn Engine, span: Span, arg_spans: &'a [Span]) -> Ctx<'a> {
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
        self.arg_spans.get(i).copied().unwrap_or(self.span)
    }

    /// Asks for a call of `f(args)` before this native runs again (then
    /// return [`RtError::again`]); false when `f` is not a function.
    pub fn then_call(&mut self, f: &Value, args: Vec<Value>) -> bool {
        self.engine.then_call(f, args)
    }

    /// Asks for a run of the program's macro `name`, `count` times, before
    /// this native runs again (then return [`RtError::again`]); false when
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
