//! The execution core: a register bytecode VM.
//!
//! [`lower`] turns the resolved IR into flat per-function [`code`]; the
//! dispatch loop ([`run`]) executes it over one value stack of register
//! windows, with calls, macro repeats and module initialisation pushed as
//! heap [`frame`]s. No rsx call, however deep, recurses on the Rust stack;
//! only a native that calls back into the program (a callback) runs a
//! nested loop, and those nest at most [`MAX_NATIVE_NESTING`] deep.
//!
//! The VM holds only execution state. Everything a program touches
//! outside it (robot, output, random streams, arguments, module state) is
//! the [`Host`] the caller lends to each run.

mod call;
pub mod code;
mod fast;
mod frame;
pub mod lower;
pub mod op;
mod robot;
mod run;

use std::cell::RefCell;
use std::collections::HashMap;
use std::rc::Rc;

use crate::host::Host;
use crate::resolve::Chunk;
use crate::source::Span;
use crate::value::error::{RtError, RtResult};
use crate::value::native::Engine;
use crate::value::{NativeDef, Value};

use code::Code;
use frame::{Frame, Handler, Repeat};
use lower::{Tables, Unit};

/// The default limit of nested calls (functions and macros).
pub const DEFAULT_MAX_DEPTH: usize = 10_000;

/// How deeply natives that call back into the program may nest.
pub const MAX_NATIVE_NESTING: u32 = 200;

pub struct Vm {
    stack: Vec<Value>,
    /// Cells of captured variables, per frame (`None`: not made yet).
    cells: Vec<Option<Rc<RefCell<Value>>>>,
    frames: Vec<Frame>,
    /// Repeat counts of the running macro calls.
    repeats: Vec<Repeat>,
    handlers: Vec<Handler>,
    /// Global slots; `None` until the definition has run.
    globals: Vec<Option<Value>>,
    funcs: Vec<Rc<Code>>,
    natives: Vec<&'static NativeDef>,
    native_ids: HashMap<usize, u16>,
    /// Macro id → function index.
    macros: Vec<Option<u32>>,
    /// Module id → function index.
    modules: Vec<Option<u32>>,
    module_done: Vec<bool>,
    /// Macros being run (a macro may not call itself).
    macro_stack: Vec<u32>,
    /// Function and macro frames on the stack.
    depth: usize,
    max_depth: usize,
    /// Argument buffers lent to natives (reused, not reallocated).
    arg_bufs: Vec<Vec<Value>>,
    native_nesting: u32,
}

impl Default for Vm {
    fn default() -> Vm {
        Vm::new()
    }
}

impl Vm {
    pub fn new() -> Vm {
        Vm {
            stack: Vec::with_capacity(1024),
            cells: Vec::new(),
            frames: Vec::new(),
            repeats: Vec::new(),
            handlers: Vec::new(),
            globals: Vec::new(),
            funcs: Vec::new(),
            natives: Vec::new(),
            native_ids: HashMap::new(),
            macros: Vec::new(),
            modules: Vec::new(),
            module_done: Vec::new(),
            macro_stack: Vec::new(),
            depth: 0,
            max_depth: DEFAULT_MAX_DEPTH,
            arg_bufs: Vec::new(),
            native_nesting: 0,
        }
    }

    /// Sets the limit of nested calls.
    pub fn set_max_depth(&mut self, depth: usize) {
        self.max_depth = depth.max(1);
    }

    /// A global's value, if its definition has run.
    pub fn global(&self, slot: u32) -> Option<&Value> {
        self.globals.get(slot as usize)?.as_ref()
    }

    fn tables(&mut self) -> Tables<'_> {
        Tables {
            funcs: &mut self.funcs,
            natives: &mut self.natives,
            native_ids: &mut self.native_ids,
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
            };
            modules.push((m.id, lower::lower(unit, &mut self.tables())?));
        }
        let main = lower::lower(
            Unit::Main {
                body: &chunk.body,
                nslots: chunk.nslots,
            },
            &mut self.tables(),
        )?;
        if self.globals.len() < chunk.globals as usize {
            self.globals.resize(chunk.globals as usize, None);
        }
        for (id, f) in macros {
            let i = id as usize;
            if self.macros.len() <= i {
                self.macros.resize(i + 1, None);
            }
            self.macros[i] = Some(f);
        }
        for (id, f) in modules {
            let i = id as usize;
            if self.modules.len() <= i {
                self.modules.resize(i + 1, None);
                self.module_done.resize(i + 1, false);
            }
            self.modules[i] = Some(f);
        }
        Ok(main)
    }

    /// Runs the top-level code of a loaded chunk. Returns the value of its
    /// last statement when that is an expression (for the REPL).
    pub fn run_main(&mut self, host: &mut Host, main: u32) -> RtResult<Option<Value>> {
        let Some(code) = self.funcs.get(main as usize).cloned() else {
            return Err(Box::new(RtError::new("no such chunk", Span::default())));
        };
        self.macro_stack.clear();
        self.repeats.clear();
        self.depth = 0;
        self.native_nesting = 0;
        let base = self.stack.len();
        let need = base + code.nregs as usize;
        self.stack.resize(need, Value::Nil);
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
        });
        let result = self.execute(host);
        self.stack.truncate(base);
        self.cells.truncate(cell_base);
        result
    }

    /// Lowers and runs a chunk.
    pub fn run_chunk(&mut self, host: &mut Host, chunk: &Chunk) -> RtResult<Option<Value>> {
        let main = self
            .load(chunk)
            .map_err(|d| Box::new(RtError::new(d.message.clone(), d.span.unwrap_or_default())))?;
        self.run_main(host, main)
    }
}

/// What the VM lends a native: the host, and calls back into the program.
struct Running<'a> {
    vm: &'a mut Vm,
    host: &'a mut Host,
}

impl Engine for Running<'_> {
    fn host(&mut self) -> &mut Host {
        self.host
    }

    fn call(&mut self, f: &Value, args: &[Value], span: Span) -> RtResult<Value> {
        self.vm.call_value(self.host, f, args, span)
    }

    fn call_macro(&mut self, name: &str, count: i64, span: Span) -> RtResult<bool> {
        self.vm.call_macro_named(self.host, name, count, span)
    }
}
