//! Entering and leaving frames out of the dispatch loop's fast path:
//! calls of values (callbacks, long argument lists), macros and modules,
//! natives on a window of registers, the general return, and unwinding to
//! a `try`.

use std::cell::RefCell;
use std::rc::Rc;

use crate::host::Host;
use crate::ir::Capture;
use crate::native::{ArgSpans, Ctx, Flow, NativeDef};
use crate::robot::{MacroAction, MacroCall};
use crate::sig::NativeSig;
use crate::source::Span;
use crate::value::error::{rt_err, RtError, RtResult};
use crate::value::{Closure, Value};

use super::code::{Code, Kind};
use super::frame::{Frame, Repeat};
use super::op::Reg;
use super::{Action, Machine, Program, Running};

/// What a call of a value did.
pub(super) enum Called {
    /// It pushed the frame of an rsx function (or failed to).
    Frame(RtResult<()>),
    /// It called a native, with this result.
    Native(RtResult<Flow>),
}

impl Machine {
    /// Pushes the frame of a call of function `func` (`code`) already
    /// checked (arity, depth), its arguments at `start` on the stack and
    /// its closure at `closure` (below `start`). The dispatch loop makes
    /// room for its registers.
    #[inline(always)]
    pub(super) fn push_call(&mut self, func: u32, code: &Code, start: usize, closure: usize, ret: Reg) {
        let cell_base = self.cells.len();
        if code.ncells > 0 {
            self.box_params(code, start, cell_base);
        }
        self.depth += 1;
        self.frames
            .push(Frame::call(func, start, closure, cell_base, ret, 0));
    }

    /// Makes the cells of a function frame, with the parameters that
    /// closures capture moved into theirs.
    #[cold]
    #[inline(never)]
    fn box_params(&mut self, code: &Code, start: usize, cell_base: usize) {
        self.cells.resize(cell_base + code.ncells as usize, None);
        for &(reg, cell) in code.boxed_params.iter() {
            let v = self
                .stack
                .get_mut(start + reg as usize)
                .map(std::mem::take)
                .unwrap_or_default();
            if let Some(slot) = self.cells.get_mut(cell_base + cell as usize) {
                *slot = Some(crate::value::cycles::new_cell(v));
            }
        }
    }

    /// Why a call of `code` with `argc` arguments cannot be made: a wrong
    /// number of arguments, or calls nested too deeply.
    #[cold]
    #[inline(never)]
    pub(super) fn call_error(&self, code: &Code, argc: usize, span: Span) -> Box<RtError> {
        if argc != code.arity as usize {
            let s = if code.arity == 1 { "" } else { "s" };
            let were = if argc == 1 { "was" } else { "were" };
            return Box::new(RtError::new(
                format!(
                    "`{}` takes {} argument{s}, but {argc} {were} given",
                    code.name, code.arity
                ),
                span,
            ));
        }
        Box::new(
            RtError::new(
                format!("calls are nested too deeply (more than {})", self.max_depth),
                span,
            )
            .with_hint("is a recursion missing its base case?"),
        )
    }

    /// Pushes the frame of a call of function `func` whose `argc`
    /// arguments are at `start` on the stack (its closure, if it has
    /// upvalues, at `start - 1`), after checking the call.
    pub(super) fn enter(
        &mut self,
        prog: &Program,
        func: u32,
        start: usize,
        argc: usize,
        ret: Reg,
        span: Span,
    ) -> RtResult<()> {
        let Some(code) = prog.code(func) else {
            return rt_err("internal error: unknown function", span);
        };
        if argc != code.arity as usize || self.depth >= self.max_depth {
            return Err(self.call_error(code, argc, span));
        }
        let need = start + code.nregs as usize;
        if self.stack.len() < need {
            self.stack.resize(need, Value::Nil);
        }
        self.push_call(func, code, start, start.saturating_sub(1), ret);
        Ok(())
    }

    /// Calls the value `callee` with `args`, which go at `start + 1` on the
    /// stack (above the caller's registers), the callee itself at `start`.
    /// An rsx function's frame is pushed and its step counted; a native
    /// is called at once.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn call_value(
        &mut self,
        prog: &Program,
        host: &mut Host,
        callee: Value,
        args: Vec<Value>,
        start: usize,
        ret: Reg,
        span: Span,
    ) -> Called {
        let n = args.len();
        let need = start + 1 + n;
        if self.stack.len() < need {
            self.stack.resize(need, Value::Nil);
        }
        for (i, v) in args.into_iter().enumerate() {
            if let Some(slot) = self.stack.get_mut(start + 1 + i) {
                *slot = v;
            }
        }
        match &callee {
            Value::Func(c) => {
                let func = c.func;
                if let Some(slot) = self.stack.get_mut(start) {
                    *slot = callee;
                }
                Called::Frame(
                    self.enter(prog, func, start + 1, n, ret, span)
                        .and_then(|()| super::step::step(host, span)),
                )
            }
            Value::Native(sig) => {
                Called::Native(self.call_sig(prog, host, sig, start + 1, n, span, ArgSpans::NONE))
            }
            other => Called::Frame(Err(super::data::not_callable(other, span))),
        }
    }

    /// Where the call that made frame `index` was written: the caller's
    /// current instruction (its `pc` is saved before every call).
    pub(super) fn call_span(&self, prog: &Program, index: usize) -> Span {
        let again = self.frames.get(index).is_some_and(|f| f.again());
        let Some(caller) = index.checked_sub(1).and_then(|i| self.frames.get(i)) else {
            return Span::default();
        };
        let Some(code) = prog.code(caller.func) else {
            return Span::default();
        };
        if again {
            code.span_at(caller.pc as usize)
        } else {
            code.span_at((caller.pc as usize).saturating_sub(1))
        }
    }

    /// Pops the top frame as it returns `value` (`None`: `ReturnNil`),
    /// for the frames the dispatch loop does not return from itself.
    /// `Ok(Some(v))` when it was the frame the dispatch loop was started
    /// for (its result `v`); `Ok(None)` to go on with the caller. A macro
    /// frame instead runs its body again while repeats are left.
    #[inline(never)]
    pub(super) fn leave(
        &mut self,
        prog: &Program,
        host: &mut Host,
        value: Option<Value>,
    ) -> RtResult<Option<Option<Value>>> {
        let top = self.frames.len().saturating_sub(1);
        if let Some(rep) = self.repeats.last_mut().filter(|r| r.frame as usize == top) {
            rep.done += 1;
            let (times, done) = (rep.times, rep.done);
            return self.repeat_macro(prog, host, top, times, done);
        }
        let Some(frame) = self.pop_frame(prog, host) else {
            return Ok(Some(value));
        };
        let kind = prog.code(frame.func).map(|c| c.kind);
        let value = match (value, kind) {
            (Some(v), _) => Some(v),
            (None, Some(Kind::Main)) => None,
            (None, _) => Some(Value::Nil),
        };
        if frame.stop() {
            self.stack.truncate((frame.base as usize).saturating_sub(1));
            return Ok(Some(value));
        }
        if matches!(kind, Some(Kind::Func | Kind::Main)) {
            if let Some(caller) = self.frames.last() {
                let at = caller.base as usize + frame.ret as usize;
                if let Some(slot) = self.stack.get_mut(at) {
                    Value::put(slot, value.unwrap_or_default());
                }
            }
        }
        Ok(None)
    }

    /// The end of one run of a macro's body (frame `top`): the robot's
    /// step, then the body again while repeats are left.
    #[cold]
    fn repeat_macro(
        &mut self,
        prog: &Program,
        host: &mut Host,
        top: usize,
        times: i64,
        done: i64,
    ) -> RtResult<Option<Option<Value>>> {
        let name = match self.frames.get(top).and_then(|f| prog.code(f.func)) {
            Some(code) => code.name.clone(),
            None => return Ok(None),
        };
        let span = self.call_span(prog, top);
        if let Err(e) = host.robot.macro_step(&name) {
            self.abandon_frame(prog, host);
            return Err(super::robot::robot_error(host, e, span));
        }
        if times > 0 && done >= times {
            let frame = self.frames.get(top).copied();
            self.pop_frame(prog, host);
            if let Some(f) = frame.filter(|f| f.stop()) {
                self.stack.truncate((f.base as usize).saturating_sub(1));
                return Ok(Some(Some(Value::Nil)));
            }
            return Ok(None);
        }
        if let Err(e) = super::step::step(host, span) {
            self.abandon_frame(prog, host);
            return Err(e);
        }
        if let Some(f) = self.frames.get_mut(top) {
            f.pc = 0;
        }
        Ok(None)
    }

    /// Pops the top frame on an error raised on its caller's behalf (a
    /// macro's step or interruption): no trace entry, its stack freed.
    fn abandon_frame(&mut self, prog: &Program, host: &mut Host) {
        if let Some(frame) = self.pop_frame(prog, host) {
            if frame.stop() {
                self.stack.truncate((frame.base as usize).saturating_sub(1));
            }
        }
    }

    /// Pops the top frame and what belongs to it (its cells, its `try`
    /// handlers, a macro's bookkeeping).
    pub(super) fn pop_frame(&mut self, prog: &Program, host: &mut Host) -> Option<Frame> {
        let frame = self.frames.pop()?;
        let index = self.frames.len();
        if !self.kept.is_empty() {
            self.kept.retain(|k| (k.frame as usize) < index);
        }
        let code = prog.code(frame.func);
        // Free what the frame's registers hold on the heap; the stack keeps
        // its length (the scalars left behind are overwritten before use).
        let base = frame.base as usize;
        let nregs = code.map_or(0, |c| c.nregs as usize);
        let end = (base + nregs).min(self.stack.len());
        if let Some(window) = self.stack.get_mut(base..end) {
            for slot in window {
                if !slot.is_scalar() {
                    *slot = Value::Nil;
                }
            }
        }
        while self.handlers.last().is_some_and(|h| h.frame >= index) {
            self.handlers.pop();
        }
        self.cells.truncate(frame.cell_base as usize);
        match code.map(|c| c.kind) {
            Some(Kind::Func) => self.depth = self.depth.saturating_sub(1),
            Some(Kind::Macro { .. }) => {
                self.depth = self.depth.saturating_sub(1);
                self.macro_stack.pop();
                if self.repeats.last().is_some_and(|r| r.frame as usize == index) {
                    self.repeats.pop();
                }
                if let Some(code) = code {
                    host.robot.macro_end(&code.name);
                }
            }
            Some(Kind::Main | Kind::Module) | None => {}
        }
        Some(frame)
    }

    /// Handles an error: unwinds to the innermost `try` of the frames this
    /// dispatch loop runs (`entry` and above) and goes on there, or pops
    /// them all and returns the error, with the calls it passed out of.
    #[cold]
    #[inline(never)]
    pub(super) fn throw(
        &mut self,
        prog: &Program,
        host: &mut Host,
        mut e: Box<RtError>,
        entry: usize,
    ) -> RtResult<()> {
        loop {
            if self.frames.len() <= entry {
                return Err(e);
            }
            let top = self.frames.len() - 1;
            if e.catchable() {
                if let Some(h) = self.handlers.last() {
                    if h.frame == top && h.frame >= entry {
                        let (pc, var) = (h.pc, h.var);
                        self.handlers.pop();
                        if let Some(f) = self.frames.last_mut() {
                            f.pc = pc as u32;
                            let at = f.base as usize + var as usize;
                            if let Some(slot) = self.stack.get_mut(at) {
                                *slot = Value::str(&e.message);
                            }
                            let end = f.base as usize + prog.code(f.func).map_or(0, |c| c.nregs as usize);
                            self.shrink_stacks(end);
                        }
                        return Ok(());
                    }
                }
            }
            let call_span = self.call_span(prog, top);
            let Some(frame) = self.pop_frame(prog, host) else {
                return Err(e);
            };
            if let Some(code) = prog.code(frame.func) {
                match code.kind {
                    Kind::Func => e.push_frame(&format!("`{}`", code.name), call_span),
                    Kind::Macro { .. } => e.push_frame(&format!("macro `{}`", code.name), call_span),
                    Kind::Main | Kind::Module => {}
                }
            }
            if frame.stop() || self.frames.len() <= entry {
                self.stack.truncate((frame.base as usize).saturating_sub(1));
                return Err(e);
            }
        }
    }

    /// Calls a native with the `argc` arguments at `start`, lent as a slice.
    /// A native that yields (to be called again) gets its arguments put
    /// back, so the instruction can run again as it was.
    /// Calls the native a native value names, its function found by id.
    #[allow(clippy::too_many_arguments)]
    #[inline(never)]
    pub(super) fn call_sig(
        &mut self,
        prog: &Program,
        host: &mut Host,
        sig: &'static NativeSig,
        start: usize,
        argc: usize,
        span: Span,
        arg_spans: ArgSpans<'_>,
    ) -> RtResult<Flow> {
        match prog.registry.get(sig.id) {
            Some(def) => self.call_native(prog, host, def, start, argc, span, arg_spans),
            None => rt_err(
                format!(
                    "internal error: `{}` is not a native of this interpreter",
                    sig.name
                ),
                span,
            ),
        }
    }

    #[allow(clippy::too_many_arguments)]
    #[inline(never)]
    pub(super) fn call_native(
        &mut self,
        prog: &Program,
        host: &mut Host,
        def: &'static NativeDef,
        start: usize,
        argc: usize,
        span: Span,
        arg_spans: ArgSpans<'_>,
    ) -> RtResult<Flow> {
        if !def.takes(argc) {
            return rt_err(
                format!(
                    "`{}` got {argc} argument{}, which it does not take",
                    def.sig.name,
                    if argc == 1 { "" } else { "s" }
                ),
                span,
            );
        }
        let mut args = self.arg_bufs.pop().unwrap_or_default();
        let end = (start + argc).min(self.stack.len());
        if let Some(window) = self.stack.get_mut(start..end) {
            args.extend(window.iter_mut().map(std::mem::take));
        }
        let key = self.native_key();
        let result = {
            let mut running = Running {
                m: self,
                prog,
                host,
                key,
            };
            def.call(&mut Ctx::new(&mut running, span, arg_spans), &args, span)
        };
        if matches!(&result, Ok(Flow::Again | Flow::Pause)) {
            if let Some(window) = self.stack.get_mut(start..end) {
                for (slot, v) in window.iter_mut().zip(args.drain(..)) {
                    *slot = v;
                }
            }
        }
        args.clear();
        self.arg_bufs.push(args);
        result
    }

    /// Which call a native's kept state belongs to: its frame and the
    /// instruction (the caller's saved `pc` is just past it).
    fn native_key(&self) -> (u32, u32) {
        let frame = self.frames.len().saturating_sub(1) as u32;
        let pc = self.frames.last().map(|f| f.pc.saturating_sub(1)).unwrap_or(0);
        (frame, pc)
    }

    /// Starts what a native asked for before it runs again (see
    /// [`crate::native`]): a call of a function, its result into
    /// `ret` (the native's own destination, written again when it
    /// returns), or a macro run; the new frame goes at `at`, above the
    /// caller's registers. The caller's `pc` already points back at the
    /// native's instruction.
    pub(super) fn start_action(
        &mut self,
        prog: &Program,
        host: &mut Host,
        at: usize,
        ret: Reg,
        span: Span,
    ) -> RtResult<()> {
        let before = self.frames.len();
        let r = self.push_action(prog, host, at, ret, span);
        if self.frames.len() > before {
            if let Some(f) = self.frames.last_mut() {
                f.flags |= Frame::AGAIN;
            }
        }
        r
    }

    fn push_action(
        &mut self,
        prog: &Program,
        host: &mut Host,
        at: usize,
        ret: Reg,
        span: Span,
    ) -> RtResult<()> {
        match self.action.take() {
            Some(Action::Call(f, args)) => match &f {
                Value::Func(_) => match self.call_value(prog, host, f, args, at, ret, span) {
                    Called::Frame(r) => r,
                    Called::Native(r) => r.map(|_| ()),
                },
                Value::Native(def) => {
                    let n = args.len();
                    let need = at + n;
                    if self.stack.len() < need {
                        self.stack.resize(need, Value::Nil);
                    }
                    for (i, v) in args.into_iter().enumerate() {
                        if let Some(slot) = self.stack.get_mut(at + i) {
                            *slot = v;
                        }
                    }
                    match self.call_sig(prog, host, def, at, n, span, ArgSpans::NONE) {
                        Ok(Flow::Again | Flow::Pause) => {
                            rt_err(format!("`{}` cannot be used as this callback", def.name), span)
                        }
                        other => other.map(|_| ()),
                    }
                }
                other => rt_err(
                    format!("cannot call {}: it is not a function", other.a_type_name()),
                    span,
                ),
            },
            Some(Action::Macro(id, count)) => self
                .begin_macro(prog, host, id, count, span, at, false)
                .map(|_| ()),
            None => rt_err(
                "internal error: a native asked to be called again for nothing",
                span,
            ),
        }
    }

    /// Starts a call of macro `id` repeated `times` (0 or less: forever),
    /// its frame at `at`. False when the robot says to skip it.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn begin_macro(
        &mut self,
        prog: &Program,
        host: &mut Host,
        id: u32,
        times: i64,
        span: Span,
        at: usize,
        stop: bool,
    ) -> RtResult<bool> {
        let Some((func, code)) = prog
            .macros
            .get(id as usize)
            .copied()
            .flatten()
            .and_then(|f| Some((f, prog.code(f)?)))
        else {
            return rt_err("this macro is not defined", span);
        };
        if self.macro_stack.contains(&id) {
            return Err(Box::new(
                RtError::new(format!("macro `{}` calls itself", code.name), span)
                    .with_hint("Rascal: \"Cannot call the same macro in its own definition.\""),
            ));
        }
        if self.depth >= self.max_depth {
            return rt_err("calls are nested too deeply", span);
        }
        let plain = matches!(code.kind, Kind::Macro { plain: true });
        let call = MacroCall {
            name: &code.name,
            plain,
            count: times,
            origin: span,
            defined: code.span,
        };
        let times = match host.robot.macro_start(call) {
            MacroAction::Skip => return Ok(false),
            MacroAction::Once => 1,
            MacroAction::Run => times,
        };
        // A slot below the registers, as every frame has.
        let base = at + 1;
        let need = base + code.nregs as usize;
        if self.stack.len() < need {
            self.stack.resize(need, Value::Nil);
        }
        let cell_base = self.cells.len();
        self.cells.resize(cell_base + code.ncells as usize, None);
        self.macro_stack.push(id);
        self.depth += 1;
        self.repeats.push(Repeat {
            frame: self.frames.len() as u32,
            times,
            done: 0,
        });
        let flags = Frame::OTHER | if stop { Frame::STOP } else { 0 };
        self.frames.push(Frame::new(func, base, cell_base, 0, flags));
        if let Err(e) = super::step::step(host, span) {
            self.abandon_frame(prog, host);
            return Err(e);
        }
        Ok(true)
    }

    /// Starts a module's top-level code, the first time; false when it has
    /// already run.
    pub(super) fn begin_module(&mut self, prog: &Program, id: u32, at: usize) -> bool {
        let i = id as usize;
        if self.module_done.get(i).copied().unwrap_or(true) {
            return false;
        }
        if let Some(done) = self.module_done.get_mut(i) {
            *done = true;
        }
        let Some((func, code)) = prog
            .modules
            .get(i)
            .copied()
            .flatten()
            .and_then(|f| Some((f, prog.code(f)?)))
        else {
            return false;
        };
        let base = at + 1;
        let need = base + code.nregs as usize;
        if self.stack.len() < need {
            self.stack.resize(need, Value::Nil);
        }
        let cell_base = self.cells.len();
        self.cells.resize(cell_base + code.ncells as usize, None);
        self.frames
            .push(Frame::new(func, base, cell_base, 0, Frame::OTHER));
        true
    }
}

/// A closure of nested function `idx` of `code`, capturing from the
/// current frame: its cells (from `cell_base` in `cells`) and the upvalues
/// of the closure it runs (`current`).
pub(super) fn make_closure(
    cells: &mut [Option<Rc<RefCell<Value>>>],
    cell_base: usize,
    current: Option<&Value>,
    code: &Code,
    idx: u16,
) -> Value {
    let Some(def) = code.closures.get(idx as usize) else {
        return Value::Nil;
    };
    let upvals_of_current = match current {
        Some(Value::Func(c)) => &c.upvals[..],
        _ => &[],
    };
    let mut upvals = Vec::with_capacity(def.captures.len());
    for c in def.captures.iter() {
        let cell = match *c {
            Capture::Cell(i) => match cells.get_mut(cell_base + i as usize) {
                Some(Some(cell)) => cell.clone(),
                Some(slot) => {
                    let cell = crate::value::cycles::new_cell(Value::Nil);
                    *slot = Some(cell.clone());
                    cell
                }
                None => Rc::new(RefCell::new(Value::Nil)),
            },
            Capture::Upval(i) => match upvals_of_current.get(i as usize) {
                Some(cell) => cell.clone(),
                None => Rc::new(RefCell::new(Value::Nil)),
            },
        };
        upvals.push(cell);
    }
    Value::closure(Closure {
        name: def.name.clone(),
        func: def.func,
        upvals: upvals.into_boxed_slice(),
    })
}
