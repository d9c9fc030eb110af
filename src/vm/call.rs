//! Entering and leaving frames: calls of closures, macros and modules,
//! natives on a window of registers, returns, and unwinding to a `try`.

use std::cell::RefCell;
use std::rc::Rc;

use crate::host::Host;
use crate::ir::Capture;
use crate::robot::{MacroAction, MacroCall};
use crate::source::Span;
use crate::value::error::{rt_err, RtError, RtResult};
use crate::value::native::Ctx;
use crate::value::{Closure, NativeDef, Value};

use super::code::{Code, Kind};
use super::frame::{Frame, Repeat};
use super::op::Reg;
use super::{Action, Running, Vm};

impl Vm {
    /// Pushes the frame of a call of `closure` whose `argc` arguments are
    /// at `start` on the stack.
    /// (`closure` is kept for its upvalues, when it has any.)
    #[inline]
    pub(super) fn enter(
        &mut self,
        func: u32,
        closure: Option<Rc<Closure>>,
        start: usize,
        argc: usize,
        ret: Reg,
        span: Span,
    ) -> RtResult<()> {
        let Some(code) = self.funcs.get(func as usize).cloned() else {
            return rt_err("internal error: unknown function", span);
        };
        if argc != code.arity as usize {
            let s = if code.arity == 1 { "" } else { "s" };
            let were = if argc == 1 { "was" } else { "were" };
            return rt_err(
                format!(
                    "`{}` takes {} argument{s}, but {argc} {were} given",
                    code.name, code.arity
                ),
                span,
            );
        }
        if self.depth >= self.max_depth {
            return Err(Box::new(
                RtError::new(
                    format!("calls are nested too deeply (more than {})", self.max_depth),
                    span,
                )
                .with_hint("is a recursion missing its base case?"),
            ));
        }
        self.push_call(code, closure, start, ret);
        Ok(())
    }

    /// Pushes the frame of a call already checked (arity, depth).
    #[inline(always)]
    pub(super) fn push_call(&mut self, code: Rc<Code>, closure: Option<Rc<Closure>>, start: usize, ret: Reg) {
        let need = start + code.nregs as usize;
        if self.stack.len() < need {
            self.stack.resize(need, Value::Nil);
        }
        let cell_base = self.cells.len();
        if code.ncells > 0 {
            self.cells.resize(cell_base + code.ncells as usize, None);
            for &(reg, cell) in code.boxed_params.iter() {
                let v = self
                    .stack
                    .get_mut(start + reg as usize)
                    .map(std::mem::take)
                    .unwrap_or_default();
                if let Some(slot) = self.cells.get_mut(cell_base + cell as usize) {
                    *slot = Some(Rc::new(RefCell::new(v)));
                }
            }
        }
        self.depth += 1;
        self.frames.push(Frame {
            code,
            closure,
            pc: 0,
            base: start as u32,
            cell_base: cell_base as u32,
            ret,
            stop: false,
            again: false,
        });
    }

    /// Where the call that made frame `index` was written: the caller's
    /// current instruction (its `pc` is saved before every call).
    pub(super) fn call_span(&self, index: usize) -> Span {
        let again = self.frames.get(index).is_some_and(|f| f.again);
        match index.checked_sub(1).and_then(|i| self.frames.get(i)) {
            Some(caller) if again => caller.code.span_at(caller.pc as usize),
            Some(caller) => caller.code.span_at((caller.pc as usize).saturating_sub(1)),
            None => Span::default(),
        }
    }

    /// Pops the top frame as it returns `value` (`None`: `ReturnNil`).
    /// `Ok(Some(v))` when it was the frame the dispatch loop was started
    /// for (its result `v`); `Ok(None)` to go on with the caller. A macro
    /// frame instead runs its body again while repeats are left.
    #[inline]
    pub(super) fn leave(&mut self, host: &mut Host, value: Option<Value>) -> RtResult<Option<Option<Value>>> {
        let top = self.frames.len().saturating_sub(1);
        if let Some(rep) = self.repeats.last_mut().filter(|r| r.frame as usize == top) {
            rep.done += 1;
            let (times, done) = (rep.times, rep.done);
            return self.repeat_macro(host, top, times, done);
        }
        let Some(frame) = self.pop_frame(host) else {
            return Ok(Some(value));
        };
        let value = match (value, frame.code.kind) {
            (Some(v), _) => Some(v),
            (None, Kind::Main) => None,
            (None, _) => Some(Value::Nil),
        };
        if frame.stop {
            self.stack.truncate(frame.base as usize);
            return Ok(Some(value));
        }
        if matches!(frame.code.kind, Kind::Func | Kind::Main) {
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
        host: &mut Host,
        top: usize,
        times: i64,
        done: i64,
    ) -> RtResult<Option<Option<Value>>> {
        let name = match self.frames.get(top) {
            Some(f) => f.code.name.clone(),
            None => return Ok(None),
        };
        let span = self.call_span(top);
        if let Err(e) = host.robot.macro_step(&name) {
            self.abandon_frame(host);
            return Err(Box::new(RtError::new(e.message, span)));
        }
        if times > 0 && done >= times {
            let stop = self.frames.get(top).is_some_and(|f| f.stop);
            let base = self.frames.get(top).map(|f| f.base as usize).unwrap_or(0);
            self.pop_frame(host);
            if stop {
                self.stack.truncate(base);
                return Ok(Some(Some(Value::Nil)));
            }
            return Ok(None);
        }
        if let Err(e) = super::step::step(host, span) {
            self.abandon_frame(host);
            return Err(e);
        }
        if let Some(f) = self.frames.get_mut(top) {
            f.pc = 0;
        }
        Ok(None)
    }

    /// Pops the top frame on an error raised on its caller's behalf (a
    /// macro's step or interruption): no trace entry, its stack freed.
    fn abandon_frame(&mut self, host: &mut Host) {
        if let Some(frame) = self.pop_frame(host) {
            if frame.stop {
                self.stack.truncate(frame.base as usize);
            }
        }
    }

    /// Pops the top frame and what belongs to it (its cells, its `try`
    /// handlers, a macro's bookkeeping).
    #[inline]
    pub(super) fn pop_frame(&mut self, host: &mut Host) -> Option<Frame> {
        let frame = self.frames.pop()?;
        let index = self.frames.len();
        if !self.kept.is_empty() {
            self.kept.retain(|k| (k.frame as usize) < index);
        }
        // Free what the frame's registers hold on the heap; the stack keeps
        // its length (the scalars left behind are overwritten before use).
        let base = frame.base as usize;
        let end = (base + frame.code.nregs as usize).min(self.stack.len());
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
        match frame.code.kind {
            Kind::Func => self.depth = self.depth.saturating_sub(1),
            Kind::Macro { .. } => {
                self.depth = self.depth.saturating_sub(1);
                self.macro_stack.pop();
                if self.repeats.last().is_some_and(|r| r.frame as usize == index) {
                    self.repeats.pop();
                }
                host.robot.macro_end(&frame.code.name);
            }
            Kind::Main | Kind::Module => {}
        }
        Some(frame)
    }

    /// Handles an error: unwinds to the innermost `try` of the frames this
    /// dispatch loop runs (`entry` and above) and goes on there, or pops
    /// them all and returns the error, with the calls it passed out of.
    pub(super) fn throw(&mut self, host: &mut Host, mut e: Box<RtError>, entry: usize) -> RtResult<()> {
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
                        }
                        return Ok(());
                    }
                }
            }
            let call_span = self.call_span(top);
            let Some(frame) = self.pop_frame(host) else {
                return Err(e);
            };
            match frame.code.kind {
                Kind::Func => e.push_frame(&format!("`{}`", frame.code.name), call_span),
                Kind::Macro { .. } => e.push_frame(&format!("macro `{}`", frame.code.name), call_span),
                Kind::Main | Kind::Module => {}
            }
            if frame.stop || self.frames.len() <= entry {
                self.stack.truncate(frame.base as usize);
                return Err(e);
            }
        }
    }

    /// Calls a native with the `argc` arguments at `start`, lent as a slice.
    /// A native that yields (to be called again) gets its arguments put
    /// back, so the instruction can run again as it was.
    pub(super) fn call_native(
        &mut self,
        host: &mut Host,
        def: &'static NativeDef,
        start: usize,
        argc: usize,
        span: Span,
        arg_spans: &[Span],
    ) -> RtResult<Value> {
        if !def.takes(argc) {
            return rt_err(
                format!(
                    "`{}` got {argc} argument{}, which it does not take",
                    def.name,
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
            let mut running = Running { vm: self, host, key };
            (def.func)(&mut Ctx::new(&mut running, span, arg_spans), &args, span)
        };
        if matches!(&result, Err(e) if e.yielded().is_some()) {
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
    /// [`crate::value::native`]): a call of a function, its result into
    /// `ret` (the native's own destination, written again when it
    /// returns), or a macro run; the new frame goes at `at`, above the
    /// caller's registers. The caller's `pc` already points back at the
    /// native's instruction.
    pub(super) fn start_action(&mut self, host: &mut Host, at: usize, ret: Reg, span: Span) -> RtResult<()> {
        let before = self.frames.len();
        let r = self.push_action(host, at, ret, span);
        if self.frames.len() > before {
            if let Some(f) = self.frames.last_mut() {
                f.again = true;
            }
        }
        r
    }

    fn push_action(&mut self, host: &mut Host, at: usize, ret: Reg, span: Span) -> RtResult<()> {
        match self.action.take() {
            Some(Action::Call(f, args)) => {
                let need = at + args.len();
                if self.stack.len() < need {
                    self.stack.resize(need, Value::Nil);
                }
                let n = args.len();
                for (i, v) in args.into_iter().enumerate() {
                    if let Some(slot) = self.stack.get_mut(at + i) {
                        *slot = v;
                    }
                }
                match &f {
                    Value::Func(c) => {
                        let closure = (!c.upvals.is_empty()).then(|| c.clone());
                        self.enter(c.func, closure, at, n, ret, span)
                    }
                    Value::Native(def) => match self.call_native(host, def, at, n, span, &[]) {
                        Err(e) if e.yielded().is_some() => {
                            rt_err(format!("`{}` cannot be used as this callback", def.name), span)
                        }
                        other => other.map(|_| ()),
                    },
                    other => rt_err(
                        format!("cannot call {}: it is not a function", other.a_type_name()),
                        span,
                    ),
                }
            }
            Some(Action::Macro(id, count)) => self.begin_macro(host, id, count, span, at, false).map(|_| ()),
            None => rt_err(
                "internal error: a native asked to be called again for nothing",
                span,
            ),
        }
    }

    /// Starts a call of macro `id` repeated `times` (0 or less: forever),
    /// its frame at `at`. False when the robot says to skip it.
    pub(super) fn begin_macro(
        &mut self,
        host: &mut Host,
        id: u32,
        times: i64,
        span: Span,
        at: usize,
        stop: bool,
    ) -> RtResult<bool> {
        let Some(code) = self
            .macros
            .get(id as usize)
            .copied()
            .flatten()
            .and_then(|f| self.funcs.get(f as usize).cloned())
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
        let need = at + code.nregs as usize;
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
        self.frames.push(Frame {
            code,
            closure: None,
            pc: 0,
            base: at as u32,
            cell_base: cell_base as u32,
            ret: 0,
            stop,
            again: false,
        });
        if let Err(e) = super::step::step(host, span) {
            self.abandon_frame(host);
            return Err(e);
        }
        Ok(true)
    }

    /// Starts a module's top-level code, the first time; false when it has
    /// already run.
    pub(super) fn begin_module(&mut self, id: u32, at: usize) -> bool {
        let i = id as usize;
        if self.module_done.get(i).copied().unwrap_or(true) {
            return false;
        }
        if let Some(done) = self.module_done.get_mut(i) {
            *done = true;
        }
        let Some(code) = self
            .modules
            .get(i)
            .copied()
            .flatten()
            .and_then(|f| self.funcs.get(f as usize).cloned())
        else {
            return false;
        };
        let need = at + code.nregs as usize;
        if self.stack.len() < need {
            self.stack.resize(need, Value::Nil);
        }
        let cell_base = self.cells.len();
        self.cells.resize(cell_base + code.ncells as usize, None);
        self.frames.push(Frame {
            code,
            closure: None,
            pc: 0,
            base: at as u32,
            cell_base: cell_base as u32,
            ret: 0,
            stop: false,
            again: false,
        });
        true
    }

    /// A closure of nested function `idx` of `code`, capturing from the
    /// current frame.
    pub(super) fn make_closure(&mut self, code: &Code, idx: u16) -> Value {
        let Some(def) = code.closures.get(idx as usize) else {
            return Value::Nil;
        };
        let cell_base = self.frames.last().map(|f| f.cell_base as usize).unwrap_or(0);
        let mut upvals = Vec::with_capacity(def.captures.len());
        for c in def.captures.iter() {
            let cell = match *c {
                Capture::Cell(i) => {
                    let at = cell_base + i as usize;
                    match self.cells.get_mut(at) {
                        Some(Some(cell)) => cell.clone(),
                        Some(slot) => {
                            let cell = Rc::new(RefCell::new(Value::Nil));
                            *slot = Some(cell.clone());
                            cell
                        }
                        None => Rc::new(RefCell::new(Value::Nil)),
                    }
                }
                Capture::Upval(i) => match self
                    .frames
                    .last()
                    .and_then(|f| f.closure.as_ref())
                    .and_then(|c| c.upvals.get(i as usize))
                {
                    Some(cell) => cell.clone(),
                    None => Rc::new(RefCell::new(Value::Nil)),
                },
            };
            upvals.push(cell);
        }
        Value::Func(Rc::new(Closure {
            name: def.name.clone(),
            func: def.func,
            upvals: upvals.into_boxed_slice(),
        }))
    }
}
