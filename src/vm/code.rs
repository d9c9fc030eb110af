//! A compiled function: its instructions, constant pool, and the side
//! tables that only slow paths read (spans per instruction, argument
//! spans of calls, the shapes of motion statements, names for messages).

use std::rc::Rc;

use crate::ast::Statement;
use crate::ir::Capture;
use crate::native::ArgSpans;
use crate::source::Span;
use crate::value::{Text, Value};
use crate::vocab::shape::Args;

use super::op::{Op, Reg};

/// What a unit of code is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// A chunk's top-level code (a file, a REPL entry).
    Main,
    /// A `func`.
    Func,
    /// A macro.
    Macro { plain: bool },
    /// A module's top-level code.
    Module,
}

#[derive(Debug)]
pub struct Code {
    pub name: Text,
    pub kind: Kind,
    pub arity: u32,
    /// Registers the frame needs: parameters, locals, temporaries.
    pub nregs: u32,
    /// Cells the frame holds for its captured variables.
    pub ncells: u32,
    /// Parameters that closures capture: (register, cell), boxed on entry.
    pub boxed_params: Box<[(Reg, u16)]>,
    pub ops: Box<[Op]>,
    /// The source of each instruction (what an error points at).
    pub spans: Box<[Span]>,
    pub consts: Box<[Value]>,
    /// The field names of `obj.name` and `obj.name = v`, by the index in
    /// the instruction.
    pub fields: Box<[Text]>,
    /// Nested functions this code makes closures of.
    pub closures: Box<[ClosureDef]>,
    /// Motion statements, by index.
    pub robots: Box<[RobotShape]>,
    /// Spans of the arguments of calls, by the call's instruction index
    /// (sorted by it; looked up only when a builtin reports an error).
    pub arg_spans: Box<[(u32, Box<[Span]>)]>,
    /// Where the function is defined.
    pub span: Span,
    /// Where the statements of the program's text start: (instruction,
    /// the statement's span), by instruction (the debugger's line table).
    pub stmts: Box<[(u32, Span)]>,
    /// The names of the frame's variables (for the debugger).
    pub locals: Box<[LocalInfo]>,
    /// The names of the upvalues, by index (for the debugger).
    pub upval_names: Box<[Text]>,
}

/// Where a frame keeps a variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Slot {
    Reg(Reg),
    /// A cell of the frame (a variable a closure captures).
    Cell(u16),
}

/// A variable of a frame, visible from its declaration `from` to byte
/// `to` of the same file.
#[derive(Debug)]
pub struct LocalInfo {
    pub name: Text,
    pub slot: Slot,
    pub from: Span,
    pub to: u32,
}

/// A nested function and where its captured variables come from.
#[derive(Debug)]
pub struct ClosureDef {
    /// Its index in the VM's function table.
    pub func: u32,
    /// Its name as written at the definition.
    pub name: Text,
    pub captures: Box<[Capture]>,
}

/// A motion statement with its expressions already evaluated into
/// consecutive registers: argument `i` of the shape (numbered as the
/// resolver numbered them) is register `base + i` of the instruction.
#[derive(Debug)]
pub struct RobotShape {
    pub kind: Statement<Args>,
    pub span: Span,
}

impl Code {
    /// The span of instruction `pc`.
    pub fn span_at(&self, pc: usize) -> Span {
        self.spans.get(pc).copied().unwrap_or(self.span)
    }

    /// The argument spans of the call at `pc`, if recorded.
    pub fn args_at(&self, pc: usize) -> ArgSpans<'_> {
        ArgSpans::at(&self.arg_spans, pc)
    }
}

/// Shorthand for a shared compiled function.
pub type CodeRef = Rc<Code>;

impl Code {
    /// A listing of the instructions, one per line (for debugging the
    /// compiler: `RSX_DUMP_CODE=1`).
    pub fn listing(&self) -> String {
        let mut out = format!(
            "{} ({:?}, {} regs, {} cells)\n",
            self.name, self.kind, self.nregs, self.ncells
        );
        for (i, op) in self.ops.iter().enumerate() {
            out.push_str(&format!("{i:5}  {op:?}\n"));
        }
        out
    }
}
