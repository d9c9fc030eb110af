//! The debugger's hold on the VM: an observer at instruction boundaries.
//!
//! A [`Hook`] attached to a VM ([`Vm::attach`]) is called before an
//! instruction runs while the VM *watches* (the hook asked for every
//! instruction: stepping, breakpoints set; or its attention flag was
//! raised from another thread: a pause, a new breakpoint), and when an
//! error is raised (if it asked for that). It sees the stopped program
//! through [`Paused`]: the frames, their variables, the globals, the host,
//! and a way to evaluate an expression on top of the stopped frames.
//!
//! The dispatch loop is compiled twice (`const DEBUG: bool`): a VM with no
//! hook runs the copy without any of these checks, so a plain run pays
//! nothing. The debugging copy runs the fast path as usual while it does
//! not watch, and only the general path, one instruction at a time, while
//! it does.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use crate::host::Host;
use crate::resolve::Chunk;
use crate::source::Span;
use crate::value::error::{RtError, RtResult, StopKind};
use crate::value::Value;

use super::code::{Code, Slot};
use super::frame::Frame;
use super::{Exec, Vm};

/// What the debugger does at the VM's instruction boundaries.
pub trait Hook {
    /// Before the instruction [`Paused::pc`] of the innermost frame runs
    /// (only while the VM watches). The program is stopped for as long as
    /// this runs.
    /// An error ends the program with it (the front end said to end it).
    fn instruction(&mut self, at: &mut Paused<'_>) -> RtResult<()>;
    /// `error` was raised by the innermost frame's instruction
    /// [`Paused::pc`] (only when the hook asked, see
    /// [`Paused::watch_raises`]); `caught` when a `try` of the program
    /// will handle it. The frames are still as they were when it was
    /// raised.
    /// An error replaces the one raised (the front end said to end it).
    fn raised(&mut self, at: &mut Paused<'_>, error: &RtError, caught: bool) -> RtResult<()>;
}

/// A hook and what it asked the VM to watch.
pub(super) struct Attached {
    /// `None` while it runs (it is lent the VM).
    hook: Option<Box<dyn Hook>>,
    every: bool,
    raises: bool,
    /// Raised from anywhere to have the hook called at the next instruction.
    attention: Arc<AtomicBool>,
}

impl Vm {
    /// Attaches a debugger; `attention`, raised from any thread, has it
    /// called before the next instruction.
    pub fn attach(&mut self, hook: Box<dyn Hook>, attention: Arc<AtomicBool>) {
        self.debug = Some(Box::new(Attached {
            hook: Some(hook),
            every: false,
            raises: false,
            attention,
        }));
    }

    /// Takes the debugger off (the next runs are plain again).
    pub fn detach(&mut self) -> Option<Box<dyn Hook>> {
        self.debug.take().and_then(|d| d.hook)
    }

    /// What the attached debugger watches: every instruction, raised errors.
    pub fn set_watch(&mut self, every: bool, raises: bool) {
        if let Some(d) = self.debug.as_mut() {
            d.every = every;
            d.raises = raises;
        }
    }

    /// Every function lowered so far (the debugger's line tables).
    pub fn functions(&self) -> &[Rc<Code>] {
        &self.funcs
    }

    /// Whether the dispatch loop should run the debugging copy.
    #[inline]
    pub(super) fn debugging(&self) -> bool {
        self.debug.as_ref().is_some_and(|d| d.hook.is_some())
    }

    /// Whether the debugging copy calls the hook before this instruction.
    #[inline(always)]
    pub(super) fn watching(&self) -> bool {
        match &self.debug {
            Some(d) => d.every || d.attention.load(Ordering::Relaxed),
            None => false,
        }
    }

    /// Calls the hook before instruction `pc` of the innermost frame.
    #[cold]
    #[inline(never)]
    pub(super) fn debug_instruction(&mut self, host: &mut Host, pc: usize) -> RtResult<()> {
        let Some(mut hook) = self.debug.as_mut().and_then(|d| d.hook.take()) else {
            return Ok(());
        };
        let r = hook.instruction(&mut Paused { vm: self, host, pc });
        if let Some(d) = self.debug.as_mut() {
            d.hook = Some(hook);
        }
        r
    }

    /// Tells the hook about an error raised at instruction `pc` of the
    /// innermost frame, if it asked; the dispatch loop started at frame
    /// `entry` unwinds it afterwards.
    #[cold]
    #[inline(never)]
    /// `Some`: the error that replaces it (the front end ended the program).
    pub(super) fn debug_raised(
        &mut self,
        host: &mut Host,
        e: &RtError,
        entry: usize,
        pc: usize,
    ) -> Option<Box<RtError>> {
        if e.kind != StopKind::Error || !self.debug.as_ref().is_some_and(|d| d.raises) {
            return None;
        }
        let caught = self.handlers.last().is_some_and(|h| h.frame >= entry);
        let mut hook = self.debug.as_mut().and_then(|d| d.hook.take())?;
        let r = hook.raised(&mut Paused { vm: self, host, pc }, e, caught);
        if let Some(d) = self.debug.as_mut() {
            d.hook = Some(hook);
        }
        r.err()
    }

    /// Runs function `main` (a chunk lowered by [`Vm::load`]) on top of
    /// the frames there are, to its end, without the debugger.
    fn run_nested(&mut self, host: &mut Host, main: u32) -> RtResult<Option<Value>> {
        let Some(code) = self.funcs.get(main as usize).cloned() else {
            return Err(Box::new(RtError::new("no such chunk", Span::default())));
        };
        let action = self.action.take();
        let after = self.after_robot.take();
        let depth = self.depth;
        let base = self.stack.len();
        self.stack.resize(base + code.nregs as usize, Value::Nil);
        let cell_base = self.cells.len();
        self.cells.resize(cell_base + code.ncells as usize, None);
        self.frames.push(Frame {
            code,
            closure: None,
            pc: 0,
            base: base as u32,
            cell_base: cell_base as u32,
            ret: 0,
            stop: true,
            again: false,
        });
        let entry = self.frames.len() - 1;
        let result = self.execute(host, entry);
        // A run that suspended (it cannot here) leaves its frames: drop them.
        while self.frames.len() > entry {
            if self.pop_frame(host).is_none() {
                break;
            }
        }
        self.kept.retain(|k| (k.frame as usize) < entry);
        self.stack.truncate(base);
        self.cells.truncate(cell_base);
        self.depth = depth;
        self.action = action;
        self.after_robot = after;
        match result? {
            Exec::Done(v) => Ok(v),
            Exec::Paused => Err(Box::new(RtError::new(
                "this cannot wait here: the program is stopped in the debugger",
                Span::default(),
            ))),
        }
    }
}

use std::rc::Rc;

/// One frame of a stopped program.
#[derive(Clone)]
pub struct FrameAt {
    /// Its index on the frame stack (0: the outermost).
    pub index: usize,
    pub code: Rc<Code>,
    /// The instruction it is at: the innermost frame's next one, a
    /// caller's call.
    pub pc: usize,
}

impl FrameAt {
    /// The source of the instruction it is at.
    pub fn span(&self) -> Span {
        self.code.span_at(self.pc)
    }
}

/// A stopped program, as a [`Hook`] sees it.
pub struct Paused<'a> {
    vm: &'a mut Vm,
    host: &'a mut Host,
    pc: usize,
}

impl Paused<'_> {
    /// The innermost frame's instruction (about to run, or that raised).
    pub fn pc(&self) -> usize {
        self.pc
    }

    /// How many frames there are.
    pub fn depth(&self) -> usize {
        self.vm.frames.len()
    }

    /// The innermost frame's code.
    pub fn code(&self) -> Option<&Rc<Code>> {
        self.vm.frames.last().map(|f| &f.code)
    }

    /// The frames, innermost first.
    pub fn frames(&self) -> Vec<FrameAt> {
        let frames = &self.vm.frames;
        let top = frames.len().saturating_sub(1);
        let mut out = Vec::with_capacity(frames.len());
        for (index, f) in frames.iter().enumerate().rev() {
            let pc = if index == top {
                self.pc
            } else if frames.get(index + 1).is_some_and(|callee| callee.again) {
                f.pc as usize
            } else {
                (f.pc as usize).saturating_sub(1)
            };
            out.push(FrameAt {
                index,
                code: f.code.clone(),
                pc,
            });
        }
        out
    }

    /// The value of a variable of frame `index`.
    pub fn read(&self, index: usize, slot: Slot) -> Option<Value> {
        let f = self.vm.frames.get(index)?;
        match slot {
            Slot::Reg(r) => self.vm.stack.get(f.base as usize + r as usize).cloned(),
            Slot::Cell(c) => {
                let cell = self.vm.cells.get(f.cell_base as usize + c as usize)?.as_ref()?;
                Some(cell.borrow().clone())
            }
        }
    }

    /// Sets a variable of frame `index`; false when it has no such one.
    pub fn write(&mut self, index: usize, slot: Slot, v: Value) -> bool {
        let Some(f) = self.vm.frames.get(index) else {
            return false;
        };
        match slot {
            Slot::Reg(r) => match self.vm.stack.get_mut(f.base as usize + r as usize) {
                Some(s) => {
                    *s = v;
                    true
                }
                None => false,
            },
            Slot::Cell(c) => match self.vm.cells.get(f.cell_base as usize + c as usize) {
                Some(Some(cell)) => {
                    *cell.borrow_mut() = v;
                    true
                }
                _ => false,
            },
        }
    }

    /// Upvalue `i` of the closure frame `index` runs.
    pub fn upval(&self, index: usize, i: usize) -> Option<Value> {
        let f = self.vm.frames.get(index)?;
        let cell = f.closure.as_ref()?.upvals.get(i)?;
        Some(cell.borrow().clone())
    }

    /// Sets upvalue `i` of the closure frame `index` runs.
    pub fn set_upval(&mut self, index: usize, i: usize, v: Value) -> bool {
        let cell = self
            .vm
            .frames
            .get(index)
            .and_then(|f| f.closure.as_ref())
            .and_then(|c| c.upvals.get(i));
        match cell {
            Some(cell) => {
                *cell.borrow_mut() = v;
                true
            }
            None => false,
        }
    }

    /// A global's value, once its definition has run.
    pub fn global(&self, slot: u32) -> Option<Value> {
        self.vm.global(slot).cloned()
    }

    /// Sets a global (defined or not).
    pub fn set_global(&mut self, slot: u32, v: Value) -> bool {
        match self.vm.globals.get_mut(slot as usize) {
            Some(g) => {
                *g = Some(v);
                true
            }
            None => false,
        }
    }

    /// The robot, the output, the program's host.
    pub fn host(&mut self) -> &mut Host {
        self.host
    }

    /// Evaluates a resolved chunk on top of the stopped frames (without
    /// the debugger): `inject` sets global slots first (the stopped
    /// frame's variables, under names the chunk was resolved with). Its
    /// value, `nil` when its last statement is not an expression.
    pub fn eval(&mut self, chunk: &Chunk, inject: &[(u32, Value)]) -> RtResult<Value> {
        let main = self
            .vm
            .load(chunk)
            .map_err(|d| Box::new(RtError::new(d.message.clone(), d.span.unwrap_or_default())))?;
        self.run_loaded(main, inject)
    }

    /// Runs function `main`, loaded before (a condition evaluated again),
    /// with `inject` set first; see [`Paused::eval`].
    pub fn run_loaded(&mut self, main: u32, inject: &[(u32, Value)]) -> RtResult<Value> {
        for (slot, v) in inject {
            let i = *slot as usize;
            if self.vm.globals.len() <= i {
                self.vm.globals.resize(i + 1, None);
            }
            self.set_global(*slot, v.clone());
        }
        Ok(self.vm.run_nested(self.host, main)?.unwrap_or_default())
    }

    /// The function [`Paused::eval`] last loaded would be: for a caller
    /// that keeps a compiled condition ([`Paused::run_loaded`]).
    pub fn load(&mut self, chunk: &Chunk) -> Result<u32, Box<crate::diag::Diagnostic>> {
        self.vm.load(chunk)
    }

    /// Watch every instruction (`true`), or only when the attention flag
    /// is raised.
    pub fn watch(&mut self, every: bool) {
        if let Some(d) = self.vm.debug.as_mut() {
            d.every = every;
        }
    }

    /// Be told about raised errors ([`Hook::raised`]).
    pub fn watch_raises(&mut self, raises: bool) {
        if let Some(d) = self.vm.debug.as_mut() {
            d.raises = raises;
        }
    }
}
