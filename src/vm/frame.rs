//! Call frames and `try` handlers: the VM's explicit stack, kept on the
//! heap so that no rsx call nests a Rust call.

use super::op::Reg;

/// A running function, macro, module or chunk: plain data (no reference
/// count, no drop), written in place on the frame stack at every call.
/// Where a call was made is the caller's current instruction, so it is not
/// stored; the closure being run is the value just below the frame's
/// registers (see [`super::run`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Frame {
    /// The running code: an index into the program's function table.
    pub func: u32,
    /// The next instruction.
    pub pc: u32,
    /// Where register 0 is on the value stack.
    pub base: u32,
    /// Where cell 0 is on the cell stack.
    pub cell_base: u32,
    /// The caller's register for the result.
    pub ret: Reg,
    /// [`Frame::STOP`], [`Frame::AGAIN`], [`Frame::OTHER`]: a frame with
    /// none of them is a plain function call, whose return the dispatch
    /// loop does itself.
    pub flags: u8,
}

impl Frame {
    /// The dispatch loop that pushed this frame returns when it ends (the
    /// entry of a chunk).
    pub const STOP: u8 = 1;
    /// Pushed for a native that runs again when it returns: the caller's
    /// `pc` is at that native's instruction, not past it.
    pub const AGAIN: u8 = 2;
    /// Not a function: a chunk, a macro or a module.
    pub const OTHER: u8 = 4;

    /// A frame of function `func` with its registers at `base`.
    #[inline(always)]
    pub fn new(func: u32, base: usize, cell_base: usize, ret: Reg, flags: u8) -> Frame {
        Frame {
            func,
            pc: 0,
            base: base as u32,
            cell_base: cell_base as u32,
            ret,
            flags,
        }
    }

    pub fn stop(&self) -> bool {
        self.flags & Frame::STOP != 0
    }

    pub fn again(&self) -> bool {
        self.flags & Frame::AGAIN != 0
    }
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

#[cfg(test)]
mod tests {
    #[test]
    fn a_frame_is_twenty_bytes_of_plain_data() {
        assert_eq!(std::mem::size_of::<super::Frame>(), 20);
        assert!(!std::mem::needs_drop::<super::Frame>());
    }
}
