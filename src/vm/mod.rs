//! The execution core: a register bytecode VM.
//!
//! [`lower`] turns the resolved IR into flat per-function [`code`]; the
//! dispatch loop ([`run`]) executes it over one value stack of register
//! windows, with calls, macro repeats and module initialisation pushed as
//! heap [`frame`]s. No rsx call, however deep, recurses on the Rust stack:
//! a native that needs a callback or a macro run asks for it and is called
//! again afterwards (see [`crate::native`]).
//!
//! A program can be suspended where it would wait — a scenario robot's
//! motion or message wait — and resumed ([`Vm::start`], [`Vm::resume`]):
//! the instruction that would wait is run again on resumption, so the
//! scheduler of a virtual-time scenario can run every robot as a
//! coroutine on one thread.
//!
//! A [`Vm`] is a `Program` (the compiled functions, builtins, macro and
//! module tables: only [`Vm::load`] changes it, between runs) and a
//! `Machine` (the stacks, frames, globals and the bookkeeping of natives
//! and suspension). The dispatch loop borrows the program while it changes
//! the machine, so it runs `&Code` with nothing reference-counted per call.
//! Everything a program touches outside the VM (robot, output, random
//! streams, arguments, module state) is the [`Host`] the caller lends to
//! each run.

// register and constant indices are proven in bounds by verify.rs, which runs on every lowered function
#![allow(clippy::indexing_slicing)]

mod call;
pub mod code;
mod data;
pub mod debug;
#[cfg(test)]
mod differential_tests;
mod frame;
mod grow;
pub mod lower;
#[cfg(test)]
mod not_value_tests;
pub mod op;
mod robot;
mod run;
mod step;
mod verify;

use std::cell::RefCell;
use std::collections::HashMap;
use std::rc::Rc;

use crate::host::Host;
use crate::native::{Engine, NativeDef, Natives};
use crate::resolve::Chunk;
use crate::source::Span;
use crate::value::error::{RtError, RtResult};
use crate::value::Value;

use code::Code;
use frame::{Frame, Handler, Repeat};
use lower::{Tables, Unit};

/// The default limit of nested calls (functions and macros).
pub const DEFAULT_MAX_DEPTH: usize = 10_000;

/// How a run of a program's code ended.
#[derive(Debug)]
pub enum Exec {
    /// It ran to its end: the value of the last statement when that is an
    /// expression.
    Done(Option<Value>),
    /// It is suspended where it would wait; [`Vm::resume`] goes on.
    Paused,
}

/// What a native asked the interpreter to run before calling it again.
pub(crate) enum Action {
    Call(Value, Vec<Value>),
    Macro(u32, i64),
}

/// State a native kept for its next call at one place.
pub(crate) struct Kept {
    pub frame: u32,
    pub pc: u32,
    pub state: Box<dyn std::any::Any>,
}

/// A loaded program and the machine that runs it.
pub struct Vm {
    prog: Program,
    m: Machine,
}

/// What a run reads and never changes: the compiled functions, the
/// builtins they call, the macro and module tables. Only [`Vm::load`]
/// adds to it, between runs; the dispatch loop holds `&Code` borrowed from
/// here, so nothing is reference-counted per call.
pub(crate) struct Program {
    funcs: Vec<Code>,
    natives: Vec<&'static NativeDef>,
    native_ids: HashMap<usize, u16>,
    /// Every native there is, by id: where the lowering finds the
    /// function of a native the program names, and a call of a native
    /// value its function.
    registry: Natives,
    /// Macro id → function index.
    macros: Vec<Option<u32>>,
    /// Module id → function index.
    modules: Vec<Option<u32>>,
}

impl Program {
    /// The code of function `func`.
    #[inline(always)]
    pub(crate) fn code(&self, func: u32) -> Option<&Code> {
        self.funcs.get(func as usize)
    }
}

/// The execution state: the value stack of register windows, the cells of
/// captured variables, the frames, handlers, globals and the bookkeeping
/// of macros, natives and suspension.
pub(crate) struct Machine {
    stack: Vec<Value>,
    /// Cells of captured variables, per frame (`None`: not made yet).
    cells: Vec<Option<Rc<RefCell<Value>>>>,
    frames: Vec<Frame>,
    /// Repeat counts of the running macro calls.
    repeats: Vec<Repeat>,
    handlers: Vec<Handler>,
    /// Global slots; `None` until the definition has run.
    globals: Vec<Option<Value>>,
    module_done: Vec<bool>,
    /// Macros being run (a macro may not call itself).
    macro_stack: Vec<u32>,
    /// Function and macro frames on the stack.
    depth: usize,
    max_depth: usize,
    /// Argument buffers lent to natives (reused, not reallocated).
    arg_bufs: Vec<Vec<Value>>,
    /// What a native asked for before it runs again.
    action: Option<Action>,
    /// States natives kept between their calls.
    kept: Vec<Kept>,
    /// A motion command whose robot said `Pending` and that has not
    /// finished yet (its robot time passes while the program is
    /// suspended): the motion instruction's continuation, see
    /// [`robot::AfterCommand`].
    after_robot: Option<robot::AfterCommand>,
    /// The entry frame of the run that was suspended.
    paused_entry: Option<usize>,
    /// The debugger, when one is attached ([`debug`]).
    debug: Option<Box<debug::Attached>>,
}

/// Frames reserved up front (the frame stack grows past it as needed).
const FRAMES: usize = 256;

impl Vm {
    /// A VM whose programs may call the natives of `natives`.
    pub fn new(natives: Natives) -> Vm {
        crate::limits::set_reclaim(crate::value::cycles::reclaim);
        Vm {
            prog: Program {
                funcs: Vec::new(),
                natives: Vec::new(),
                native_ids: HashMap::new(),
                registry: natives,
                macros: Vec::new(),
                modules: Vec::new(),
            },
            m: Machine {
                stack: Vec::with_capacity(1024),
                cells: Vec::new(),
                frames: Vec::with_capacity(FRAMES),
                repeats: Vec::new(),
                handlers: Vec::new(),
                globals: Vec::new(),
                module_done: Vec::new(),
                macro_stack: Vec::new(),
                depth: 0,
                max_depth: DEFAULT_MAX_DEPTH,
                arg_bufs: Vec::new(),
                action: None,
                kept: Vec::new(),
                after_robot: None,
                paused_entry: None,
                debug: None,
            },
        }
    }

    /// The limit of nested calls ([`Vm::set_max_depth`]).
    pub fn max_depth(&self) -> usize {
        self.m.max_depth
    }

    /// Sets the limit of nested calls.
    pub fn set_max_depth(&mut self, depth: usize) {
        self.m.max_depth = depth.max(1);
    }

    /// A global's value, if its definition has run.
    pub fn global(&self, slot: u32) -> Option<&Value> {
        self.m.globals.get(slot as usize)?.as_ref()
    }

    fn tables(&mut self) -> Tables<'_> {
        Tables {
            funcs: &mut self.prog.funcs,
            natives: &mut self.prog.natives,
            native_ids: &mut self.prog.native_ids,
            registry: self.prog.registry,
        }
    }

    /// Lowers a chunk and installs what it defines (globals, macros,
    /// modules); returns the function of its top-level code.
    pub fn load(&mut self, chunk: &Chunk) -> Result<u32, Box<crate::diag::Diagnostic>> {
        let mut macros = Vec::with_capacity(chunk.macros.len());
        for (id, proto) in &chunk.macros {
            macros.push((*id, lower::lower(Unit::Macro(proto), &mut self.tables())?));
        }
        let mut modules = Vec::with_capacity(chunk.modules.len());
        for m in &chunk.modules {
            let name = format!("module {}", m.id);
            let unit = Unit::Module {
                body: &m.body,
                nslots: m.nslots,
                name: &name,
                names: &m.names,
            };
            modules.push((m.id, lower::lower(unit, &mut self.tables())?));
        }
        let main = lower::lower(
            Unit::Main {
                body: &chunk.body,
                nslots: chunk.nslots,
                names: &chunk.names,
            },
            &mut self.tables(),
        )?;
        let m = &mut self.m;
        if m.globals.len() < chunk.globals as usize {
            m.globals.resize(chunk.globals as usize, None);
        }
        let prog = &mut self.prog;
        for (id, f) in macros {
            let i = id as usize;
            if prog.macros.len() <= i {
                prog.macros.resize(i + 1, None);
            }
            prog.macros[i] = Some(f);
        }
        for (id, f) in modules {
            let i = id as usize;
            if prog.modules.len() <= i {
                prog.modules.resize(i + 1, None);
                m.module_done.resize(i + 1, false);
            }
            prog.modules[i] = Some(f);
        }
        Ok(main)
    }

    /// Runs the top-level code of a loaded chunk to its end. Returns the
    /// value of its last statement when that is an expression (for the
    /// REPL). A program run this way never waits by suspending.
    pub fn run_main(&mut self, host: &mut Host, main: u32) -> RtResult<Option<Value>> {
        match self.start(host, main)? {
            Exec::Done(v) => Ok(v),
            Exec::Paused => {
                self.abandon(host);
                Err(Box::new(RtError::new(
                    "internal error: the program was suspended outside a scenario",
                    Span::default(),
                )))
            }
        }
    }

    /// Starts the top-level code of a loaded chunk; it runs until its end
    /// or until it would wait ([`Exec::Paused`]).
    pub fn start(&mut self, host: &mut Host, main: u32) -> RtResult<Exec> {
        let Some(code) = self.prog.code(main) else {
            return Err(Box::new(RtError::new("no such chunk", Span::default())));
        };
        let m = &mut self.m;
        m.macro_stack.clear();
        m.repeats.clear();
        m.kept.clear();
        m.action = None;
        m.after_robot = None;
        m.paused_entry = None;
        m.depth = 0;
        let base = m.stack.len();
        // The slot below the registers is where a function frame keeps its
        // closure; a chunk has none.
        m.stack.push(Value::Nil);
        let need = base + 1 + code.nregs as usize;
        m.stack.resize(need, Value::Nil);
        let cell_base = m.cells.len();
        m.cells.resize(cell_base + code.ncells as usize, None);
        m.frames.push(Frame::new(
            main,
            base + 1,
            cell_base,
            0,
            Frame::STOP | Frame::OTHER,
        ));
        let entry = m.frames.len() - 1;
        let result = self.run_entry(host, entry);
        self.m.finish_run(base, cell_base, &result);
        result
    }

    /// Goes on with a program suspended by [`Exec::Paused`].
    pub fn resume(&mut self, host: &mut Host) -> RtResult<Exec> {
        let m = &mut self.m;
        let Some(entry) = m.paused_entry.take() else {
            return Ok(Exec::Done(None));
        };
        let (base, cell_base) = match m.frames.get(entry) {
            Some(f) => ((f.base as usize).saturating_sub(1), f.cell_base as usize),
            None => (0, 0),
        };
        let result = self.run_entry(host, entry);
        self.m.finish_run(base, cell_base, &result);
        result
    }

    /// Drops a suspended run (its robot will not go on).
    pub fn abandon(&mut self, host: &mut Host) {
        let m = &mut self.m;
        if let Some(entry) = m.paused_entry.take() {
            while m.frames.len() > entry {
                if m.pop_frame(&self.prog, host).is_none() {
                    break;
                }
            }
            m.stack.clear();
            m.cells.clear();
            m.kept.clear();
            m.action = None;
            m.after_robot = None;
        }
    }

    /// Lowers and runs a chunk.
    pub fn run_chunk(&mut self, host: &mut Host, chunk: &Chunk) -> RtResult<Option<Value>> {
        let main = self
            .load(chunk)
            .map_err(|d| Box::new(RtError::new(d.message.clone(), d.span.unwrap_or_default())))?;
        self.run_main(host, main)
    }
}

impl Machine {
    /// Frees the stack of a run that ended (or remembers where a
    /// suspended one goes on).
    fn finish_run(&mut self, base: usize, cell_base: usize, result: &RtResult<Exec>) {
        if !matches!(result, Ok(Exec::Paused)) {
            self.stack.truncate(base);
            self.cells.truncate(cell_base);
        }
    }
}

/// What the VM lends a native: the host, its requests for calls, and the
/// state it keeps at its place (`key`: frame and instruction).
struct Running<'a> {
    m: &'a mut Machine,
    prog: &'a Program,
    host: &'a mut Host,
    key: (u32, u32),
}

impl Engine for Running<'_> {
    fn host(&mut self) -> &mut Host {
        self.host
    }

    fn then_call(&mut self, f: &Value, args: Vec<Value>) -> bool {
        if !f.is_callable() {
            return false;
        }
        self.m.action = Some(Action::Call(f.clone(), args));
        true
    }

    fn then_macro(&mut self, name: &str, count: i64) -> bool {
        let prog = self.prog;
        let found = prog.macros.iter().enumerate().find_map(|(id, f)| {
            let code = prog.code((*f)?)?;
            (&*code.name == name).then_some(id as u32)
        });
        match found {
            Some(id) => {
                self.m.action = Some(Action::Macro(id, count));
                true
            }
            None => false,
        }
    }

    fn resume(&mut self) -> Option<Box<dyn std::any::Any>> {
        let (frame, pc) = self.key;
        let i = self.m.kept.iter().position(|k| k.frame == frame && k.pc == pc)?;
        Some(self.m.kept.swap_remove(i).state)
    }

    fn keep(&mut self, state: Box<dyn std::any::Any>) {
        let (frame, pc) = self.key;
        self.m.kept.retain(|k| !(k.frame == frame && k.pc == pc));
        self.m.kept.push(Kept { frame, pc, state });
        // Its frame returns the general way, which drops what it kept.
        if let Some(f) = self.m.frames.get_mut(frame as usize) {
            f.flags |= Frame::KEPT;
        }
    }
}
