//! The interpreter: runs resolved chunks.
//!
//! A tree-walking evaluator over the slot-addressed [`ir`](crate::ir):
//! locals live on one value stack (a frame per call), captured variables in
//! shared cells, globals in a vector. Motion statements are evaluated to
//! typed robot commands and run to completion on the [`Robot`] target.

mod eval;
mod exec;
mod robot;

use std::cell::RefCell;
use std::rc::Rc;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use crate::host::Host;
use crate::ir::{MacroProto, Stmt};
use crate::resolve::Chunk;
use crate::source::Span;
use crate::value::native::Engine;

pub use crate::value::error::{RtError, RtResult, StopKind};
use crate::value::{Closure, Value};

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
    /// The robot, sinks, random streams and module state.
    pub host: Host,
    /// The bytecode VM, which runs the program unless `RSX_ENGINE=walk`
    /// selects this tree walker (kept while both engines are compared).
    vm: Option<crate::vm::Vm>,
}

impl Interp {
    pub fn new(host: Host) -> Interp {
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
            host,
            vm: (std::env::var("RSX_ENGINE").as_deref() != Ok("walk")).then(crate::vm::Vm::new),
        }
    }

    /// Installs what a chunk defines and runs its top-level code. Returns
    /// the value of the last statement when it is an expression (for the
    /// REPL).
    pub fn run_chunk(&mut self, chunk: Chunk) -> RtResult<Option<Value>> {
        if let Some(vm) = self.vm.as_mut() {
            return vm.run_chunk(&mut self.host, &chunk);
        }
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
    pub fn call_value(&mut self, f: &Value, args: &[Value], span: Span) -> RtResult<Value> {
        let base = self.stack.len();
        self.stack.extend_from_slice(args);
        self.call_at(f.clone(), base, args.len(), span)
    }

    /// Asks a running program to stop at its next step.
    pub fn interrupt_handle(&self) -> Arc<AtomicBool> {
        self.host.interrupt.clone()
    }

    #[inline]
    fn check_interrupt(&mut self, span: Span) -> RtResult<()> {
        crate::limits::step(&mut self.host, span)
    }

    pub(crate) fn new_cell(v: Value) -> Value {
        Value::Cell(Rc::new(RefCell::new(v)))
    }
}

impl Engine for Interp {
    fn host(&mut self) -> &mut Host {
        &mut self.host
    }

    fn call(&mut self, f: &Value, args: &[Value], span: Span) -> RtResult<Value> {
        self.call_value(f, args, span)
    }

    fn call_macro(&mut self, name: &str, count: i64, span: Span) -> RtResult<bool> {
        self.call_macro_named(name, count, span)
    }
}

/// The error that ends a program whose interrupt flag is set.
pub fn stop_error(host: &Host, span: Span) -> Box<RtError> {
    Box::new(RtError::stopped(&host.halt, span))
}
