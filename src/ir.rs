//! The resolved program the interpreter runs.
//!
//! The resolver turns the syntax tree into this form: every variable is a
//! slot (a frame slot, a captured cell, a global), every macro and builtin
//! is bound, and every node that can fail keeps its span.

use std::rc::Rc;

use crate::ast::{BinOp, Statement};
use crate::sig::NativeSig;
use crate::source::Span;
use crate::vocab::shape::Args;

/// Where a variable lives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Place {
    /// A slot of the current frame.
    Local(u32),
    /// A frame slot holding the cell of a captured variable.
    Cell(u32),
    /// A cell captured by the running closure.
    Upval(u32),
    Global(u32),
}

/// Where a closure's captured cell comes from when it is created.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Capture {
    /// A boxed slot of the creating frame.
    Cell(u32),
    /// An upvalue of the creating closure.
    Upval(u32),
}

#[derive(Debug)]
pub struct FuncProto {
    pub name: String,
    pub arity: u32,
    /// Frame size (parameters first).
    pub nslots: u32,
    /// Parameters that closures capture: boxed on entry.
    pub boxed_params: Vec<u32>,
    pub body: Vec<Stmt>,
    pub span: Span,
    /// Its variables' names (for the debugger).
    pub names: Names,
}

/// A variable's name and where it lives, for the debugger: a frame slot
/// (`boxed`: the slot's cell), visible from its declaration `from` to byte
/// `to` of the same file (the end of its block).
#[derive(Clone, Debug)]
pub struct LocalName {
    pub name: String,
    pub slot: u32,
    pub boxed: bool,
    pub from: Span,
    pub to: u32,
}

/// The names of a unit's variables and of the upvalues it captures, by
/// upvalue index (debug information: nothing runs from it).
#[derive(Clone, Debug, Default)]
pub struct Names {
    pub locals: Vec<LocalName>,
    pub upvals: Vec<String>,
}

#[derive(Debug)]
pub struct MacroProto {
    pub name: String,
    /// The body is plain Rascal: commands with constant arguments and calls
    /// of plain macros with constant counts (kept as a macro by `compile`).
    pub plain: bool,
    pub nslots: u32,
    pub body: Vec<Stmt>,
    pub span: Span,
    pub names: Names,
}

/// A constant of the program's text, as the resolver leaves it. The VM
/// turns each into a run-time value once, when it lowers the code
/// (`vm::lower`), so the front end never builds a value and a run pays
/// nothing for the difference.
#[derive(Clone, Debug)]
pub enum Literal {
    Nil,
    Bool(bool),
    Int(i64),
    Float(f64),
    Str(Box<str>),
    /// A builtin named as a value (`f = print`, `m.member`).
    Native(&'static NativeSig),
}

#[derive(Debug)]
pub enum Expr {
    Const(Literal),
    /// A frame slot (the most common read, kept apart from `Get`).
    Local(u32),
    Get(Place, Span),
    /// A global slot, with the name as written at the read (for the error
    /// when the slot's definition has not run yet).
    Global(u32, Box<str>, Span),
    List(Vec<Expr>),
    Map(Vec<(Expr, Expr)>, Span),
    Neg(Box<Expr>, Span),
    Not(Box<Expr>),
    Binary(BinOp, Box<Expr>, Box<Expr>, Span),
    And(Box<Expr>, Box<Expr>),
    Or(Box<Expr>, Box<Expr>),
    /// A long left-leaning operator chain (`a + b - c ...`, `and`, `or`),
    /// evaluated left to right in a loop rather than by recursion.
    Chain(Box<Expr>, Vec<(ChainOp, Expr)>),
    Call(Box<Expr>, Vec<Expr>, Span),
    /// A call of a top-level function (its global slot never changes).
    CallGlobal(u32, Vec<Expr>, Span),
    /// A call of a builtin known at resolve time, with the spans of its
    /// arguments.
    CallNative(&'static NativeSig, Vec<Expr>, Span, Box<[Span]>),
    Index(Box<Expr>, Box<Expr>, Span),
    Field(Box<Expr>, Box<str>, Span),
    Closure(Rc<FuncProto>, Vec<Capture>),
}

/// One step of an [`Expr::Chain`]: how the value so far meets the next
/// operand.
#[derive(Clone, Copy, Debug)]
pub enum ChainOp {
    Binary(BinOp, Span),
    /// `and`: the next operand only when the value so far is truthy.
    And,
    /// `or`: the next operand only when the value so far is falsy.
    Or,
}

#[derive(Debug)]
pub enum Stmt {
    /// Where the next statement of the program's text starts: no code, a
    /// line the debugger can stop at.
    At(Span),
    Expr(Expr),
    /// A bare variable: called if it holds a function, else its value is the
    /// statement's result (shown by the REPL).
    Bare(Expr, Span),
    /// `let`: initialises a place (a fresh cell for captured variables).
    Let(Place, Expr),
    Set(Place, Expr),
    /// `obj[index] = value` (boxed: statements stay small).
    SetIndex(Box<(Expr, Expr, Expr, Span)>),
    /// `obj.field = value`.
    SetField(Box<(Expr, Box<str>, Expr, Span)>),
    If(Vec<(Expr, Vec<Stmt>)>, Vec<Stmt>),
    /// `while`, with the span of its head (`while COND do`).
    While(Expr, Vec<Stmt>, Span),
    ForRange(Box<ForRange>),
    ForIn(Box<ForIn>),
    Break,
    Continue,
    Return(Option<Expr>),
    Try(Box<Try>),
    MacroCall {
        id: u32,
        count: Option<Expr>,
        span: Span,
    },
    /// Runs a module's top-level code once.
    InitModule(u32),
    Robot(Box<RobotIr>),
}

#[derive(Debug)]
pub struct ForRange {
    pub var: Place,
    pub from: Expr,
    pub to: Expr,
    pub step: Option<Expr>,
    pub body: Vec<Stmt>,
    pub span: Span,
}

#[derive(Debug)]
pub struct ForIn {
    pub var: Place,
    pub iter: Expr,
    pub body: Vec<Stmt>,
    pub span: Span,
}

#[derive(Debug)]
pub struct Try {
    pub body: Vec<Stmt>,
    pub var: Option<Place>,
    pub handler: Vec<Stmt>,
}

/// A motion statement: its shape, whose values are numbered arguments,
/// and the expressions of those arguments in the order they are written
/// (and evaluated).
#[derive(Debug)]
pub struct RobotIr {
    pub kind: Statement<Args>,
    pub args: Vec<Expr>,
    pub span: Span,
}
