//! The debugger's hold on the VM: an observer at instruction boundaries.
//!
//! A [`Hook`] attached to a VM ([`Vm::attach`]) is asked before an
//! instruction runs, while the VM *watches* it (the hook asked for every
//! instruction: stepping; or for the instructions of some functions:
//! those with a breakpoint; or its attention flag was raised from another
//! thread: a pause, a new breakpoint — seen at the next call, return or
//! backward jump), whether the
//! program stops there ([`Hook::check`], with a read-only [`Look`] at the
//! machine). When it does, and when an error is raised (if the hook asked
//! for those), the dispatch loop leaves as a suspended run does, and the
//! hook gets the whole stopped program ([`Hook::stop`], [`Hook::raised`],
//! through [`Paused`]): the frames, their variables, the globals, the host,
//! a way to evaluate a chunk on top of the stopped frames. Then the run
//! goes on where it stopped.
//!
//! The dispatch loop is compiled three times (`const DEBUG, WATCH:
//! bool`): a VM with no hook runs the copy without any of these checks, so
//! a plain run pays nothing; a debugged run that watches nothing (no
//! breakpoint, not stepping) runs a copy that sees raised errors and looks
//! at the attention flag only at calls, returns, builtins, robot commands
//! and budget checks (every [`crate::limits::TICK`] steps), and it
//! changes to the watching copy (leaving the loop and coming back) when
//! that is raised or there is something to watch.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use crate::host::Host;
use crate::resolve::Chunk;
use crate::source::Span;
use crate::value::error::{RtError, RtResult, StopKind};
use crate::value::Value;

use super::code::{Code, Slot};
use super::frame::Frame;
use super::{Exec, Machine, Program, Vm};

/// What the debugger does at the VM's instruction boundaries.
pub trait Hook {
    /// Whether the program stops before instruction [`Look::pc`] of the
    /// innermost frame (asked only while the VM watches); it may also say
    /// what to watch from now on.
    fn check(&mut self, at: &Look<'_>) -> Verdict;
    /// The program stopped where [`Hook::check`] said: it stays stopped
    /// for as long as this runs. An error ends the program with it (the
    /// front end said to end it).
    fn stop(&mut self, at: &mut Paused<'_>) -> RtResult<()>;
    /// `error` was raised by the innermost frame's instruction
    /// [`Paused::pc`] (only when the hook asked, see [`Verdict::watch`]);
    /// `caught` when a `try` of the program will handle it. The frames are
    /// as they were when it was raised. An error replaces the one raised.
    fn raised(&mut self, at: &mut Paused<'_>, error: &RtError, caught: bool) -> RtResult<()>;
}

/// What [`Hook::check`] decided.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Verdict {
    /// Stop before the instruction.
    pub stop: bool,
    /// What to watch from now on.
    pub watch: Option<Watch>,
}

/// What the VM asks the hook about.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Watch {
    /// Every instruction (stepping).
    pub every: bool,
    /// The instructions of these functions (by index: where breakpoints
    /// are); the others run without asking.
    pub funcs: Vec<u32>,
    /// Raised errors ([`Hook::raised`]).
    pub raises: bool,
}

/// Why the loop left for the debugger.
enum Pending {
    /// Before instruction `pc` of the innermost frame.
    Instruction(usize),
    /// An error raised at instruction `pc` of the innermost frame.
    Raise {
        error: Box<RtError>,
        caught: bool,
        pc: usize,
    },
}

/// A hook and what it asked the VM to watch.
pub(super) struct Attached {
    /// `None` while it runs.
    hook: Option<Box<dyn Hook>>,
    every: bool,
    raises: bool,
    /// Functions whose instructions are watched, by index.
    funcs: Vec<bool>,
    /// Raised from anywhere to have the hook asked at the next instruction.
    attention: Arc<AtomicBool>,
    pending: Option<Pending>,
    /// Where the run goes on after a stop (frames, instruction): the hook
    /// is not asked again there.
    resumed: Option<(usize, usize)>,
    /// The loop left only to go on in its other debugging copy (see
    /// [`wants_watch`]).
    switch: bool,
}

impl Vm {
    /// Attaches a debugger; `attention`, raised from any thread, has it
    /// asked before the next instruction.
    pub fn attach(&mut self, hook: Box<dyn Hook>, attention: Arc<AtomicBool>) {
        self.m.debug = Some(Box::new(Attached {
            hook: Some(hook),
            every: false,
            raises: false,
            funcs: Vec::new(),
            attention,
            pending: None,
            resumed: None,
            switch: false,
        }));
    }

    /// Takes the debugger off (the next runs are plain again).
    pub fn detach(&mut self) -> Option<Box<dyn Hook>> {
        self.m.debug.take().and_then(|d| d.hook)
    }

    /// What the attached debugger watches.
    pub fn set_watch(&mut self, watch: &Watch) {
        if let Some(d) = self.m.debug.as_mut() {
            d.set(watch);
        }
    }

    /// Every function lowered so far, by index (the debugger's line
    /// tables).
    pub fn functions(&self) -> &[Code] {
        &self.prog.funcs
    }

    /// Runs the frames from `entry` up until they end or suspend; with a
    /// debugger, its stops in between (each leaves the loop, is handed to
    /// the hook, and the loop goes on where it was).
    pub(super) fn run_entry(&mut self, host: &mut Host, entry: usize) -> RtResult<Exec> {
        loop {
            let result = self.m.execute(&self.prog, host, entry);
            let Some(pending) = self.m.debug.as_mut().and_then(|d| d.pending.take()) else {
                return result;
            };
            let Some(mut hook) = self.m.debug.as_mut().and_then(|d| d.hook.take()) else {
                return result;
            };
            let (pc, error) = match pending {
                Pending::Instruction(pc) => (pc, None),
                Pending::Raise { error, caught, pc } => (pc, Some((error, caught))),
            };
            let outcome = {
                let mut at = Paused { vm: self, host, pc };
                match &error {
                    None => hook.stop(&mut at),
                    Some((e, caught)) => hook.raised(&mut at, e, *caught),
                }
            };
            let depth = self.m.frames.len();
            if let Some(d) = self.m.debug.as_mut() {
                d.hook = Some(hook);
                d.resumed = error.is_none().then_some((depth, pc));
            }
            let unwinding = match (outcome, error) {
                (Ok(()), None) => None,
                (Ok(()), Some((e, _))) => Some(e),
                (Err(end), _) => Some(end),
            };
            if let Some(e) = unwinding {
                if let Some(d) = self.m.debug.as_mut() {
                    d.resumed = None;
                }
                self.m.save_pc(pc + 1);
                self.m.throw(&self.prog, host, e, entry)?;
            }
        }
    }

    /// Runs function `main` (a chunk lowered by [`Vm::load`]) on top of
    /// the frames there are, to its end, without the debugger.
    fn run_nested(&mut self, host: &mut Host, main: u32) -> RtResult<Option<Value>> {
        let Some(code) = self.prog.code(main) else {
            return Err(Box::new(RtError::new("no such chunk", Span::default())));
        };
        let (nregs, ncells) = (code.nregs as usize, code.ncells as usize);
        let m = &mut self.m;
        let action = m.action.take();
        let after = m.after_robot.take();
        let depth = m.depth;
        let base = m.stack.len();
        // The slot below the registers (a chunk has no closure).
        m.stack.push(Value::Nil);
        m.stack.resize(base + 1 + nregs, Value::Nil);
        let cell_base = m.cells.len();
        m.cells.resize(cell_base + ncells, None);
        m.frames.push(Frame::new(
            main,
            base + 1,
            cell_base,
            0,
            Frame::STOP | Frame::OTHER,
        ));
        let entry = m.frames.len() - 1;
        let result = m.execute(&self.prog, host, entry);
        let m = &mut self.m;
        // A run that suspended (it cannot here) leaves its frames: drop them.
        while m.frames.len() > entry {
            if m.pop_frame(&self.prog, host).is_none() {
                break;
            }
        }
        m.kept.retain(|k| (k.frame as usize) < entry);
        m.stack.truncate(base);
        m.cells.truncate(cell_base);
        m.depth = depth;
        m.action = action;
        m.after_robot = after;
        m.paused_entry = None;
        match result? {
            Exec::Done(v) => Ok(v),
            Exec::Paused => Err(Box::new(RtError::new(
                "this cannot wait here: the program is stopped in the debugger",
                Span::default(),
            ))),
        }
    }
}

impl Attached {
    fn set(&mut self, watch: &Watch) {
        self.every = watch.every;
        self.raises = watch.raises;
        self.funcs.clear();
        for &f in &watch.funcs {
            let i = f as usize;
            if self.funcs.len() <= i {
                self.funcs.resize(i + 1, false);
            }
            if let Some(w) = self.funcs.get_mut(i) {
                *w = true;
            }
        }
    }
}

/// Whether the debugging copy asks the hook before the next instruction
/// of the innermost of `frames`.
#[inline(always)]
pub(super) fn watching(debug: &Option<Box<Attached>>, frames: &[Frame]) -> bool {
    match debug {
        Some(d) => {
            d.every
                || d.attention.load(Ordering::Relaxed)
                || (!d.funcs.is_empty()
                    && frames
                        .last()
                        .is_some_and(|f| d.funcs.get(f.func as usize).copied().unwrap_or(false)))
        }
        None => false,
    }
}

/// Whether the debugging run needs the copy of the loop that can ask the
/// hook before instructions (stepping, breakpoints somewhere, or the
/// attention flag raised); without, it runs the copy that only sees
/// raised errors and, at calls, returns, builtins, robot commands and
/// every budget check, the attention flag.
#[inline(always)]
pub(super) fn wants_watch(debug: &Option<Box<Attached>>) -> bool {
    debug
        .as_ref()
        .is_some_and(|d| d.every || !d.funcs.is_empty() || d.attention.load(Ordering::Relaxed))
}

/// Whether the attention flag is raised.
#[inline(always)]
pub(super) fn attention(debug: &Option<Box<Attached>>) -> bool {
    debug
        .as_ref()
        .is_some_and(|d| d.attention.load(Ordering::Relaxed))
}

/// Whether the hook was asked about instruction `pc` of the innermost of
/// `depth` frames just before (the loop took the registers again after
/// asking, or went on after a stop there): it is not asked twice.
#[inline]
pub(super) fn asked(debug: &mut Option<Box<Attached>>, depth: usize, pc: usize) -> bool {
    match debug {
        Some(d) => d.resumed.take() == Some((depth, pc)),
        None => true,
    }
}

impl Machine {
    /// Leaves the loop to go on in the other debugging copy.
    #[cold]
    #[inline(never)]
    pub(super) fn switch_copy(&mut self, pc: usize) {
        if let Some(f) = self.frames.last_mut() {
            f.pc = pc as u32;
        }
        if let Some(d) = self.debug.as_mut() {
            d.switch = true;
        }
    }

    /// Whether the loop left only to change copies (and forgets it); a
    /// run going on in the copy that never asks the hook forgets where
    /// it was asked last.
    pub(super) fn take_switch(&mut self) -> bool {
        self.debug.as_mut().is_some_and(|d| std::mem::take(&mut d.switch))
    }

    /// Forgets where the hook was asked last (the copy that never asks
    /// runs next).
    pub(super) fn forget_asked(&mut self) {
        if let Some(d) = self.debug.as_mut() {
            d.resumed = None;
        }
    }

    /// Whether the dispatch loop should run the debugging copy.
    #[inline]
    pub(super) fn debugging(&self) -> bool {
        self.debug.as_ref().is_some_and(|d| d.hook.is_some())
    }

    /// Asks the hook about instruction `pc` of the innermost frame; true
    /// when the loop must leave for it to stop there.
    #[cold]
    #[inline(never)]
    pub(super) fn debug_check(&mut self, prog: &Program, pc: usize) -> bool {
        let Some(d) = self.debug.as_mut() else {
            return false;
        };
        let Some(mut hook) = d.hook.take() else {
            return false;
        };
        let verdict = hook.check(&Look { m: self, prog, pc });
        let Some(d) = self.debug.as_mut() else {
            return false;
        };
        d.hook = Some(hook);
        if let Some(w) = &verdict.watch {
            d.set(w);
        }
        if verdict.stop {
            d.pending = Some(Pending::Instruction(pc));
        } else {
            d.resumed = Some((self.frames.len(), pc));
        }
        verdict.stop
    }

    /// An error raised at instruction `pc`: `None` when the loop must
    /// leave for the hook to see it first (it unwinds afterwards), else
    /// the error to unwind now.
    #[cold]
    #[inline(never)]
    pub(super) fn debug_raise(&mut self, e: Box<RtError>, pc: usize, entry: usize) -> Option<Box<RtError>> {
        let caught = e.catchable() && self.handlers.last().is_some_and(|h| h.frame >= entry);
        match self.debug.as_mut() {
            Some(d) if d.raises && d.hook.is_some() && e.kind == StopKind::Error => {
                d.pending = Some(Pending::Raise { error: e, caught, pc });
                None
            }
            _ => Some(e),
        }
    }
}

/// The machine as [`Hook::check`] sees it, between two instructions.
pub struct Look<'a> {
    m: &'a Machine,
    prog: &'a Program,
    pc: usize,
}

impl Look<'_> {
    /// The innermost frame's next instruction.
    pub fn pc(&self) -> usize {
        self.pc
    }

    /// How many frames there are.
    pub fn depth(&self) -> usize {
        self.m.frames.len()
    }

    /// The innermost frame's function (an index) and code.
    pub fn code(&self) -> Option<(u32, &Code)> {
        let f = self.m.frames.last()?;
        Some((f.func, self.prog.code(f.func)?))
    }
}

/// One frame of a stopped program.
#[derive(Clone, Copy, Debug)]
pub struct FrameAt {
    /// Its index on the frame stack (0: the outermost).
    pub index: usize,
    /// Its function, an index into [`Vm::functions`].
    pub func: u32,
    /// The instruction it is at: the innermost frame's next one (or the
    /// one that raised), a caller's call.
    pub pc: usize,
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
        self.vm.m.frames.len()
    }

    /// The code of function `func`.
    pub fn code(&self, func: u32) -> Option<&Code> {
        self.vm.prog.code(func)
    }

    /// The innermost frame's function and code.
    pub fn top_code(&self) -> Option<(u32, &Code)> {
        let f = self.vm.m.frames.last()?;
        Some((f.func, self.vm.prog.code(f.func)?))
    }

    /// The frames, innermost first.
    pub fn frames(&self) -> Vec<FrameAt> {
        let frames = &self.vm.m.frames;
        let top = frames.len().saturating_sub(1);
        let mut out = Vec::with_capacity(frames.len());
        for (index, f) in frames.iter().enumerate().rev() {
            let pc = if index == top {
                self.pc
            } else if frames.get(index + 1).is_some_and(|callee| callee.again()) {
                f.pc as usize
            } else {
                (f.pc as usize).saturating_sub(1)
            };
            out.push(FrameAt {
                index,
                func: f.func,
                pc,
            });
        }
        out
    }

    /// The value of a variable of frame `index`.
    pub fn read(&self, index: usize, slot: Slot) -> Option<Value> {
        let m = &self.vm.m;
        let f = m.frames.get(index)?;
        match slot {
            Slot::Reg(r) => m.stack.get(f.base as usize + r as usize).cloned(),
            Slot::Cell(c) => {
                let cell = m.cells.get(f.cell_base as usize + c as usize)?.as_ref()?;
                Some(cell.borrow().clone())
            }
        }
    }

    /// Sets a variable of frame `index`; false when it has no such one.
    pub fn write(&mut self, index: usize, slot: Slot, v: Value) -> bool {
        let m = &mut self.vm.m;
        let Some(f) = m.frames.get(index) else {
            return false;
        };
        match slot {
            Slot::Reg(r) => match m.stack.get_mut(f.base as usize + r as usize) {
                Some(s) => {
                    *s = v;
                    true
                }
                None => false,
            },
            Slot::Cell(c) => match m.cells.get(f.cell_base as usize + c as usize) {
                Some(Some(cell)) => {
                    *cell.borrow_mut() = v;
                    true
                }
                _ => false,
            },
        }
    }

    /// The cell of upvalue `i` of the closure frame `index` runs (kept
    /// below the frame's registers).
    fn upval_cell(&self, index: usize, i: usize) -> Option<&std::rc::Rc<std::cell::RefCell<Value>>> {
        let m = &self.vm.m;
        let f = m.frames.get(index)?;
        if f.closure >= f.base {
            return None;
        }
        match m.stack.get(f.closure as usize)? {
            Value::Func(c) => c.upvals.get(i),
            _ => None,
        }
    }

    /// Upvalue `i` of the closure frame `index` runs.
    pub fn upval(&self, index: usize, i: usize) -> Option<Value> {
        self.upval_cell(index, i).map(|c| c.borrow().clone())
    }

    /// Sets upvalue `i` of the closure frame `index` runs.
    pub fn set_upval(&mut self, index: usize, i: usize, v: Value) -> bool {
        match self.upval_cell(index, i) {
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
        let globals = &mut self.vm.m.globals;
        let i = slot as usize;
        if globals.len() <= i {
            globals.resize(i + 1, None);
        }
        match globals.get_mut(i) {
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

    /// What the VM watches from now on.
    pub fn watch(&mut self, watch: &Watch) {
        self.vm.set_watch(watch);
    }

    /// Loads a resolved chunk; its function, for [`Paused::run_loaded`].
    pub fn load(&mut self, chunk: &Chunk) -> Result<u32, Box<crate::diag::Diagnostic>> {
        self.vm.load(chunk)
    }

    /// Runs function `main` (a chunk [`Paused::load`]ed) on top of the
    /// stopped frames (without the debugger), `inject` set first; its
    /// value, `nil` when its last statement is not an expression.
    pub fn run_loaded(&mut self, main: u32, inject: &[(u32, Value)]) -> RtResult<Value> {
        for (slot, v) in inject {
            self.set_global(*slot, v.clone());
        }
        Ok(self.vm.run_nested(self.host, main)?.unwrap_or_default())
    }
}
