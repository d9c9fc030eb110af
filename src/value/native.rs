//! Native (Rust) functions and the context they run in.
//!
//! A native is `fn(&mut Ctx, &[Value], Span) -> RtResult<Value>`: it sees
//! its arguments as a slice (a window of the caller's registers), the span
//! of the call, and a context that lends it the [`Host`] and lets it call
//! back into the program. It never sees the interpreter's internals.

use std::fmt;

use super::error::RtResult;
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

/// What the interpreter offers a native beyond its arguments.
pub trait Engine {
    fn host(&mut self) -> &mut Host;
    /// Calls a function value with `args`.
    fn call(&mut self, f: &Value, args: &[Value], span: Span) -> RtResult<Value>;
    /// Runs the program's macro `name` `count` times; `Ok(false)` when the
    /// program defines no such macro.
    fn call_macro(&mut self, name: &str, count: i64, span: Span) -> RtResult<bool>;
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

    /// Calls a function value (a callback the program passed in).
    pub fn call(&mut self, f: &Value, args: &[Value], span: Span) -> RtResult<Value> {
        self.engine.call(f, args, span)
    }

    /// Runs the program's macro `name` `count` times; `Ok(false)` when
    /// there is no such macro.
    pub fn call_macro(&mut self, name: &str, count: i64, span: Span) -> RtResult<bool> {
        self.engine.call_macro(name, count, span)
    }
}
