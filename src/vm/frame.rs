//! Call frames and `try` handlers: the VM's explicit stack, kept on the
//! heap so that no rsx call nests a Rust call.

use super::op::Reg;

/// A running function, macro, module or chunk: plain data (no reference
/// count, no drop), written in place on the frame stack at every call.
/// Where a call was made is the caller's current instruction, so it is not
/// stored; the closure being run is a value below the frame's registers
/// (`closure`: the caller's register it was called from, or the slot just
/// below the frame).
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
    /// Where the running closure is on the value stack (below `base`).
    pub closure: u32,
    /// The caller's register for the result.
    pub ret: Reg,
    /// [`Frame::STOP`], [`Frame::AGAIN`], [`Frame::OTHER`],
    /// [`Frame::HANDLER`], [`Frame::KEPT`]: a frame with none of them is a plain function
    /// call, whose return the dispatch loop does itself.
    pub flags: u8,
    /// Where the frame's registers may hold a heap value (a string, list,
    /// map or closure): [`super::run::STORED`], [`super::run::PARAMS`];
    /// saved at each call it makes, so that its return clears registers
    /// only where there can be something to free (see [`super::run`]).
    pub heap: u8,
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
    /// A `try` of this frame has been entered: its handlers are popped by
    /// the general return.
    pub const HANDLER: u8 = 8;
    /// A native called by this frame kept state for its next call.
    pub const KEPT: u8 = 16;

    /// A frame of function `func` with its registers at `base` (its
    /// closure, if any, in the slot just below).
    #[inline(always)]
    pub fn new(func: u32, base: usize, cell_base: usize, ret: Reg, flags: u8) -> Frame {
        Frame::call(func, base, base.saturating_sub(1), cell_base, ret, flags)
    }

    /// A frame of function `func` with its registers at `base` and its
    /// closure at `closure`.
    #[inline(always)]
    pub fn call(func: u32, base: usize, closure: usize, cell_base: usize, ret: Reg, flags: u8) -> Frame {
        Frame {
            func,
            pc: 0,
            base: base as u32,
            cell_base: cell_base as u32,
            closure: closure as u32,
            ret,
            flags,
            heap: super::run::UNKNOWN,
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
    fn a_frame_is_twenty_four_bytes_of_plain_data() {
        assert_eq!(std::mem::size_of::<super::Frame>(), 24);
        assert!(!std::mem::needs_drop::<super::Frame>());
    }
}
