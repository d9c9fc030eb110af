//! The instruction set: register operations of eight bytes each.
//!
//! Every function runs in a window of registers on the VM's value stack:
//! its parameters first, then its other locals (the resolver's slots),
//! then temporaries. Operands name registers of the current window
//! (`Reg`), constants of the function's pool (`k`), global slots, cells of
//! the frame (captured variables) or upvalues of the running closure.
//! Jump offsets count instructions from the one after the jump.
//! Comparisons that decide a jump are fused with it, and common shapes
//! have their own instructions (an int immediate, a numeric `for` pair,
//! direct calls of top-level functions and builtins), as in Lua 5.4.

use crate::ast::BinOp;

/// A register of the current frame.
pub type Reg = u16;

/// A register operand meaning "none" (a macro call without a count).
pub const NO_REG: Reg = Reg::MAX;

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Op {
    Move {
        dst: Reg,
        src: Reg,
    },
    Nil {
        dst: Reg,
    },
    Bool {
        dst: Reg,
        value: bool,
    },
    Int {
        dst: Reg,
        value: i32,
    },
    Const {
        dst: Reg,
        k: u32,
    },

    GetGlobal {
        dst: Reg,
        slot: u32,
    },
    SetGlobal {
        src: Reg,
        slot: u32,
    },
    GetCell {
        dst: Reg,
        cell: u16,
    },
    SetCell {
        cell: u16,
        src: Reg,
    },
    /// `let` of a captured variable: a fresh cell, so closures made by
    /// earlier iterations keep theirs.
    InitCell {
        cell: u16,
        src: Reg,
    },
    GetUpval {
        dst: Reg,
        up: u16,
    },
    SetUpval {
        up: u16,
        src: Reg,
    },

    /// Any binary operator but `and`/`or`.
    Binary {
        op: BinOp,
        dst: Reg,
        a: Reg,
        b: Reg,
    },
    Add {
        dst: Reg,
        a: Reg,
        b: Reg,
    },
    Sub {
        dst: Reg,
        a: Reg,
        b: Reg,
    },
    /// `a op imm`, `op` any binary operator but `and`/`or`.
    BinaryInt {
        op: BinOp,
        dst: Reg,
        a: Reg,
        imm: i16,
    },
    AddInt {
        dst: Reg,
        a: Reg,
        imm: i16,
    },
    SubInt {
        dst: Reg,
        a: Reg,
        imm: i16,
    },
    Neg {
        dst: Reg,
        src: Reg,
    },
    Not {
        dst: Reg,
        src: Reg,
    },

    Jump {
        off: i32,
    },
    /// A backward jump that also checks for an interruption.
    Loop {
        off: i32,
    },
    JumpIfFalse {
        cond: Reg,
        off: i32,
    },
    JumpIfTrue {
        cond: Reg,
        off: i32,
    },
    /// Jumps unless `a op b` (`op` a comparison).
    JumpUnless {
        op: BinOp,
        a: Reg,
        b: Reg,
        off: i16,
    },
    /// Jumps unless `a op imm` (`op` a comparison).
    JumpUnlessInt {
        op: BinOp,
        a: Reg,
        imm: i16,
        off: i16,
    },

    /// Numeric `for`: `base..base+3` hold the counter, the limit, the step
    /// and (floats) the start; `base+4` receives the loop value. Checks the
    /// operands, stores the first value, or jumps past the loop when it
    /// runs no times.
    ForPrep {
        base: Reg,
        off: i32,
    },
    /// Steps the counter and jumps back while it is in range, storing the
    /// loop value in `base+4`.
    ForLoop {
        base: Reg,
        off: i32,
    },
    /// `ForLoop` storing the loop value straight into the variable `var`.
    ForLoopTo {
        base: Reg,
        var: Reg,
        off: i16,
    },
    /// `for x in src`: `base` gets a snapshot of the items, `base+1` the
    /// position.
    IterPrep {
        base: Reg,
        src: Reg,
    },
    /// Stores the next item in `base+2` and jumps back, or falls through
    /// when the items are done.
    IterNext {
        base: Reg,
        off: i32,
    },

    /// Calls the function in `callee` with the `argc` arguments in
    /// `base..`; the result goes to `dst`. The callee stays where it is
    /// (a register below `base`), and is the frame's closure while it runs.
    Call {
        argc: u8,
        callee: Reg,
        base: Reg,
        dst: Reg,
    },
    /// Calls the top-level function in global `slot` with the arguments in
    /// `base..`.
    CallGlobal {
        argc: u8,
        slot: u16,
        base: Reg,
        dst: Reg,
    },
    /// Calls builtin `nat` (an index into the VM's native table) with the
    /// arguments in `base..`.
    CallNative {
        argc: u8,
        nat: u16,
        base: Reg,
        dst: Reg,
    },
    /// Calls the function in `base` with the items of the list in
    /// `base + 1` as its arguments (calls with very many arguments).
    CallList {
        base: Reg,
        dst: Reg,
    },
    /// A bare name as a statement: calls the value in `reg` (with no
    /// arguments, result into `reg`) if it is a function.
    CallIfFunc {
        reg: Reg,
    },
    Return {
        src: Reg,
    },
    ReturnNil,

    /// A list of the `n` values in `start..`.
    List {
        dst: Reg,
        start: Reg,
        n: u16,
    },
    /// A map of the `n` key/value pairs in `start..`.
    Map {
        dst: Reg,
        start: Reg,
        n: u16,
    },
    /// Appends the `n` values (list) or pairs (map) in `start..` to the
    /// list or map in `dst` (long literals are built in parts).
    Extend {
        dst: Reg,
        start: Reg,
        n: u16,
    },
    Index {
        dst: Reg,
        obj: Reg,
        idx: Reg,
    },
    SetIndex {
        obj: Reg,
        idx: Reg,
        src: Reg,
    },
    /// `obj.name`, the name being field name `k` (`Code::fields`).
    Field {
        dst: Reg,
        obj: Reg,
        k: u16,
    },
    SetField {
        obj: Reg,
        k: u16,
        src: Reg,
    },
    /// A closure of nested function `idx` of this function.
    Closure {
        dst: Reg,
        idx: u16,
    },

    /// Motion statement `idx` of this function, its evaluated arguments in
    /// `base..`.
    Robot {
        idx: u16,
        base: Reg,
    },
    /// Calls macro `id`, repeated by the count in `count` (or once).
    Macro {
        count: Reg,
        id: u32,
    },
    /// Runs a module's top-level code the first time.
    InitModule {
        id: u32,
    },

    /// Enters a `try`: a catchable error jumps to the handler at `off`,
    /// with the message in `var`.
    TryBegin {
        var: Reg,
        off: i32,
    },
    /// Leaves the innermost `try` normally.
    TryEnd,
}

#[cfg(test)]
mod tests {
    #[test]
    fn instructions_are_eight_bytes() {
        assert_eq!(std::mem::size_of::<super::Op>(), 8);
    }
}
