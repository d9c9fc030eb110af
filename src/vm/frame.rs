//! Call frames and `try` handlers: the VM's explicit stack, kept on the
//! heap so that no rsx call nests a Rust call.

use std::rc::Rc;

use crate::value::Closure;

use super::code::Code;
use super::op::Reg;

/// A running function, macro, module or chunk. Kept small (it is pushed
/// and popped on every call); where a call was made is the caller's
/// current instruction, so it is not stored.
pub(crate) struct Frame {
    pub code: Rc<Code>,
    /// The closure being run, when it has upvalues.
    pub closure: Option<Rc<Closure>>,
    /// The next instruction.
    pub pc: u32,
    /// Where register 0 is on the value stack.
    pub base: u32,
    /// Where cell 0 is on the cell stack.
    pub cell_base: u32,
    /// The caller's register for the result.
    pub ret: Reg,
    /// The dispatch loop that pushed this frame returns when it ends (the
    /// entry of a chunk).
    pub stop: bool,
    /// Pushed for a native that runs again when it returns: the caller's
    /// `pc` is at that native's instruction, not past it.
    pub again: bool,
}

/// The repeat count of a running macro call (one per macro frame, on a
/// stack of their own).
#[derive(Clone, Copy)]
pub(crate) struct Repeat {
    /// The macro's frame (index into the frame stack).
    pub frame: u32,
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
