//! Call frames and `try` handlers: the VM's explicit stack, kept on the
//! heap so that no rsx call nests a Rust call.

use std::rc::Rc;

use crate::source::Span;
use crate::value::Closure;

use super::code::Code;
use super::op::Reg;

/// A running function, macro, module or chunk.
pub(crate) struct Frame {
    pub code: Rc<Code>,
    /// The next instruction.
    pub pc: usize,
    /// Where register 0 is on the value stack.
    pub base: usize,
    /// Where cell 0 is on the cell stack.
    pub cell_base: usize,
    /// The closure being run (its upvalues).
    pub closure: Option<Rc<Closure>>,
    /// The caller's register for the result.
    pub ret: Reg,
    /// Where the call was made (error traces).
    pub call_span: Span,
    /// Repeats of a macro call.
    pub repeat: Option<Repeat>,
    /// The dispatch loop that pushed this frame returns when it ends (the
    /// entry of a chunk, or a call made by a native).
    pub stop: bool,
}

/// The repeat count of a macro call.
#[derive(Clone, Copy)]
pub(crate) struct Repeat {
    /// 0 or less: until the program is stopped.
    pub times: i64,
    pub done: i64,
}

/// An open `try`.
pub(crate) struct Handler {
    /// The frame it belongs to (index into the frame stack).
    pub frame: usize,
    /// Where the handler starts.
    pub pc: usize,
    /// The register that receives the error message.
    pub var: Reg,
}
