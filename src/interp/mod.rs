//! The interpreter: runs resolved chunks.
//!
//! A tree-walking evaluator over the slot-addressed [`ir`](crate::ir):
//! locals live on one value stack (a frame per call), captured variables in
//! shared cells, globals in a vector. Motion statements are evaluated to
//! typed robot commands and run to completion on the [`Robot`] target.

pub mod error;
mod eval;
mod exec;
mod ops;
mod report;
pub use ops::compare;
mod robot;
pub mod value;

use std::cell::RefCell;
use std::io::Write;
use std::rc::Rc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use rand_chacha::rand_core::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::ir::{MacroProto, Stmt};
use crate::resolve::Chunk;
use crate::robot::Robot;
use crate::source::Span;

pub use error::{RtError, RtResult, StopKind};
use value::{Closure, Value};

/// Deepest call nesting before a clean "too deep" error (the interpreter
/// runs on a thread with a large stack, see `cli`).
pub const MAX_CALL_DEPTH: usize = 10_000;

/// How a statement finished.
pub(crate) enum Flow {
    Normal,
    Break,
    Continue,
    Return(Value),
}

pub struct Interp {
    pub globals: Vec<Value>,
    stack: Vec<Value>,
    base: usize,
    closure: Option<Rc<Closure>>,
    macros: Vec<Option<Rc<MacroProto>>>,
    modules: Vec<Option<Rc<Vec<Stmt>>>>,
    module_slots: Vec<u32>,
    module_done: Vec<bool>,
    macro_stack: Vec<u32>,
    depth: usize,
    pub robot: Box<dyn Robot>,
    pub out: Box<dyn Write>,
    pub trace: Option<Box<dyn Write>>,
    pub rng: ChaCha8Rng,
    pub seed: u64,
    /// Random streams handed out so far to natives that need a generator
    /// of their own (`qlearn.train`: stream n of `seed` for its n-th call).
    pub streams: u64,
    pub interrupt: Arc<AtomicBool>,
    /// Messaging state, once the program talks to a hub.
    pub net: Option<crate::net::Messenger>,
    /// How to reach the hub (`--hub`, `--robot`, a scenario).
    pub net_config: crate::net::NetConfig,
    /// Set when the whole system must halt (a `halt` message).
    pub halt: crate::net::HaltSignal,
    /// The program's command-line arguments (`args()`).
    pub args: Vec<String>,
    /// Steps, time and heap this run may use (checked with Ctrl-C).
    pub budget: crate::limits::Budget,
}

impl Interp {
    pub fn new(robot: Box<dyn Robot>, out: Box<dyn Write>, seed: u64) -> Interp {
        Interp {
            globals: Vec::new(),
            stack: Vec::with_capacity(1024),
            base: 0,
            closure: None,
            macros: Vec::new(),
            modules: Vec::new(),
            module_slots: Vec::new(),
            module_done: Vec::new(),
            macro_stack: Vec::new(),
            depth: 0,
            robot,
            out,
            trace: None,
            rng: ChaCha8Rng::seed_from_u64(seed),
            seed,
            streams: 0,
            interrupt: Arc::new(AtomicBool::new(false)),
            net: None,
            net_config: crate::net::NetConfig::default(),
            halt: crate::net::HaltSignal::default(),
            args: Vec::new(),
            budget: crate::limits::Budget::default(),
        }
    }

    /// Installs what a chunk defines and runs its top-level code. Returns
    /// the value of the last statement when it is an expression (for the
    /// REPL).
    pub fn run_chunk(&mut self, chunk: Chunk) -> RtResult<Option<Value>> {
        if self.globals.len() < chunk.globals as usize {
            self.globals.resize(chunk.globals as usize, Value::Undef);
        }
        for (id, proto) in chunk.macros {
            let i = id as usize;
            if self.macros.len() <= i {
                self.macros.resize(i + 1, None);
            }
            self.macros[i] = Some(proto);
        }
        for m in chunk.modules {
            let i = m.id as usize;
            if self.modules.len() <= i {
                self.modules.resize(i + 1, None);
                self.module_slots.resize(i + 1, 0);
                self.module_done.resize(i + 1, false);
            }
            self.modules[i] = Some(Rc::new(m.body));
            self.module_slots[i] = m.nslots;
        }
        self.macro_stack.clear();
        self.depth = 0;
        self.closure = None;
        let base = self.stack.len();
        self.stack.resize(base + chunk.nslots as usize, Value::Nil);
        let saved_base = self.base;
        self.base = base;
        let result = self.run_top(&chunk.body);
        self.stack.truncate(base);
        self.base = saved_base;
        result
    }

    fn run_top(&mut self, body: &[Stmt]) -> RtResult<Option<Value>> {
        let Some((last, init)) = body.split_last() else {
            return Ok(None);
        };
        for s in init {
            if let Flow::Return(_) = self.exec(s)? {
                return Ok(None);
            }
        }
        match last {
            Stmt::Expr(e) => Ok(Some(self.eval(e)?)),
            Stmt::Bare(e, span) => Ok(Some(self.bare(e, *span)?)),
            other => {
                self.exec(other)?;
                Ok(None)
            }
        }
    }

    /// Runs a module's top-level code the first time it is imported.
    fn init_module(&mut self, id: u32) -> RtResult<()> {
        let i = id as usize;
        if self.module_done.get(i).copied().unwrap_or(true) {
            return Ok(());
        }
        self.module_done[i] = true;
        let Some(body) = self.modules[i].clone() else {
            return Ok(());
        };
        let nslots = self.module_slots[i] as usize;
        let base = self.stack.len();
        self.stack.resize(base + nslots, Value::Nil);
        let saved = (self.base, self.closure.take());
        self.base = base;
        let r = self.exec_block(&body);
        self.stack.truncate(base);
        self.base = saved.0;
        self.closure = saved.1;
        r.map(|_| ())
    }

    /// Calls any function value (used by natives that take callbacks).
    pub fn call_value(&mut self, f: &Value, args: Vec<Value>, span: Span) -> RtResult<Value> {
        let base = self.stack.len();
        let n = args.len();
        self.stack.extend(args);
        self.call_at(f.clone(), base, n, span)
    }

    /// Asks a running program to stop at its next step.
    pub fn interrupt_handle(&self) -> Arc<AtomicBool> {
        self.interrupt.clone()
    }

    #[inline]
    fn check_interrupt(&mut self, span: Span) -> RtResult<()> {
        if self.budget.tick() {
            if self.interrupt.load(Ordering::Relaxed) && !self.budget.timed_out() {
                return Err(self.stop_error(span));
            }
            self.budget.refill(span)?;
        }
        Ok(())
    }

    /// The error that ends a program whose interrupt flag is set: a halt
    /// when the system was told to halt, else an interruption (Ctrl-C).
    pub fn stop_error(&self, span: Span) -> Box<RtError> {
        match self.halt.reason() {
            Some(reason) => Box::new(RtError::halt(reason, span)),
            None => Box::new(RtError::interrupted(span)),
        }
    }

    /// Uses `halt` (shared with whoever may raise it) and its flag.
    pub fn set_halt(&mut self, halt: crate::net::HaltSignal) {
        self.interrupt = halt.flag();
        self.halt = halt;
    }

    /// Makes `halt` share this interpreter's interrupt flag.
    pub fn set_interrupt(&mut self, flag: Arc<AtomicBool>) {
        self.interrupt = flag.clone();
        self.halt = crate::net::HaltSignal::new(flag);
    }

    /// Writes one line of `print` output.
    pub fn write_out(&mut self, text: &str, span: Span) -> RtResult<()> {
        let r = self.out.write_all(text.as_bytes());
        r.map_err(|e| Box::new(RtError::new(format!("cannot write output: {e}"), span)))
    }

    pub(crate) fn new_cell(v: Value) -> Value {
        Value::Cell(Rc::new(RefCell::new(v)))
    }
}
