//! The dispatch loop: one `match` per instruction, the only loop that runs
//! code.
//!
//! The loop keeps the running code (`&Code`, borrowed from the
//! [`Program`]), the instruction index and the register base in locals,
//! with the current frame's registers borrowed as a slice, so the compiler
//! keeps them in machine registers. Calls and returns of rsx functions
//! switch frames in place: no Rust frame per rsx call, and nothing
//! reference-counted per call (a [`Frame`] is plain data, written in place
//! on the frame stack).
//!
//! The common cases — int and float arithmetic, compare-and-jump, loop
//! steps, list indexing, cells and upvalues, calls and returns — are done
//! inline; every other case (an overflow, a string `+`, a wrong number of
//! arguments, an error) goes to a `#[cold]` helper with the full
//! semantics. Whatever needs the whole machine (natives, macros, errors)
//! is a call after which the loop takes the frame's registers again.
//!
//! A function frame's closure is a value below its registers: the
//! caller's register it was called from (a `Call` copies nothing), or the
//! slot just below the frame where a call of a global puts it. Its place
//! is kept in the frame; upvalue reads go through it.
//!
//! A return frees what the frame's registers hold on the heap, so that a
//! value lives no longer than the call that held it, and looks only where
//! there can be something to free (`heap`, two bits): the registers past
//! the parameters when the frame may have stored a heap value in one
//! ([`STORED`]: set by every store of a value that is not a number, and by
//! anything done out of the loop's sight), the parameters when its caller
//! had ([`PARAMS`]: the arguments are registers the caller wrote, and the
//! stack above a frame holds no heap value). So a function that computes
//! with numbers, called by one that does too, returns without looking at
//! its registers. A frame's bits are saved in its
//! [`super::frame::Frame`] whenever it hands over to another.

use std::task::Poll;

use crate::ast::BinOp;
use crate::host::Host;
use crate::native::Flow;
use crate::source::Span;
use crate::value::error::{RtError, RtResult};
use crate::value::ops::{self, int_fast, Scalar};
use crate::value::{Key, Value};

use super::call::Called;
use super::code::{Code, Kind};
use super::data::{self, for_prep, for_step};
use super::frame::Handler;
use super::op::{Op, Reg, NO_REG};
use super::step::check_step;
use super::{Exec, Machine, Program};

/// `heap` bit: the frame may have stored a heap value in its registers
/// since it was entered.
pub(super) const STORED: u8 = 1;
/// `heap` bit: the frame's parameters may hold heap values (its caller had
/// [`STORED`] when it made the call).
pub(super) const PARAMS: u8 = 2;
/// What a frame entered out of the loop's sight may hold: anything.
pub(super) const UNKNOWN: u8 = STORED | PARAMS;

/// A float operation done inline (no errors possible).
#[inline(always)]
fn float_fast(op: BinOp, a: f64, b: f64) -> Option<Scalar> {
    if op.is_comparison() && (a.is_nan() || b.is_nan()) {
        // The general path decides what comparing with NaN means.
        return None;
    }
    Some(match op {
        BinOp::Add => Scalar::Float(a + b),
        BinOp::Sub => Scalar::Float(a - b),
        BinOp::Mul => Scalar::Float(a * b),
        BinOp::Lt => Scalar::Bool(a < b),
        BinOp::Le => Scalar::Bool(a <= b),
        BinOp::Gt => Scalar::Bool(a > b),
        BinOp::Ge => Scalar::Bool(a >= b),
        _ => return None,
    })
}

/// `a op b` when it is done inline.
#[inline(always)]
fn arith(op: BinOp, a: &Value, b: &Value) -> Option<Scalar> {
    match (a, b) {
        (Value::Int(x), Value::Int(y)) => int_fast(op, *x, *y),
        (Value::Float(x), Value::Float(y)) => float_fast(op, *x, *y),
        // An int and a float compare exactly (the general path).
        (Value::Int(_), Value::Float(_)) | (Value::Float(_), Value::Int(_)) if op.is_comparison() => None,
        (Value::Int(x), Value::Float(y)) => float_fast(op, *x as f64, *y),
        (Value::Float(x), Value::Int(y)) => float_fast(op, *x, *y as f64),
        _ => None,
    }
}

/// Whether `a op b` holds, for a comparison done inline.
#[inline(always)]
fn holds(op: BinOp, a: &Value, b: &Value) -> Option<bool> {
    match (a, b) {
        (Value::Int(x), Value::Int(y)) => Some(op.compare(x.cmp(y))),
        (Value::Float(x), Value::Float(y)) if !x.is_nan() && !y.is_nan() => Some(match op {
            BinOp::Lt => x < y,
            BinOp::Le => x <= y,
            BinOp::Gt => x > y,
            BinOp::Ge => x >= y,
            _ => return None,
        }),
        _ => None,
    }
}

/// `a op b` with its full semantics and errors (the cases not done
/// inline).
#[cold]
#[inline(never)]
fn binary_slow(op: BinOp, a: &Value, b: &Value, span: Span) -> RtResult<Value> {
    ops::binary(op, a.clone(), b.clone(), span)
}

/// Whether `a op b` holds, for a comparison not done inline.
#[cold]
#[inline(never)]
fn holds_slow(op: BinOp, a: &Value, b: &Value, span: Span) -> RtResult<bool> {
    Ok(ops::binary(op, a.clone(), b.clone(), span)?.truthy())
}

/// The code of function `func`, or the internal error of a frame that
/// names none.
#[inline(always)]
fn code_of(prog: &Program, func: u32) -> RtResult<&Code> {
    match prog.code(func) {
        Some(c) => Ok(c),
        None => Err(unknown_function()),
    }
}

#[cold]
#[inline(never)]
fn unknown_function() -> Box<RtError> {
    Box::new(RtError::new("internal error: unknown function", Span::default()))
}

// The dispatch loop's register operands and instruction fetches are not
// bounds-checked: every function is verified before it can run
// (`super::verify`, called by the lowering, the only maker of a `Code`),
// which proves that every register an instruction names is below the
// frame's `nregs`, that every jump lands on an instruction and that the
// code ends with a return or a jump, so that falling through never runs
// past its end. The loop borrows exactly `nregs` registers as `regs`, and
// every instruction index it runs comes from a jump, from an instruction
// that falls through, from 0 or from a `pc` saved past a call (never the
// last instruction). Debug builds (the tests) check both anyway.

/// Register `r` of the running frame.
#[inline(always)]
fn reg(regs: &[Value], r: usize) -> &Value {
    debug_assert!(r < regs.len(), "register {r} outside a frame of {}", regs.len());
    // SAFETY: `r` is an operand of verified code, below the frame's
    // `nregs`, which is `regs.len()` (see above).
    unsafe { regs.get_unchecked(r) }
}

/// Register `r` of the running frame, to write.
#[inline(always)]
fn reg_mut(regs: &mut [Value], r: usize) -> &mut Value {
    debug_assert!(r < regs.len(), "register {r} outside a frame of {}", regs.len());
    // SAFETY: as for `reg`.
    unsafe { regs.get_unchecked_mut(r) }
}

/// What a cell holds, to copy out at once: a read without the borrow
/// count's increment and decrement (`None` while it is borrowed to write,
/// which the loop never leaves it).
#[inline(always)]
fn peek<T>(cell: &std::cell::RefCell<T>) -> Option<&T> {
    // SAFETY: the reference is used only to copy a number or clone a
    // value (a reference count's increment) before the loop does anything
    // else: nothing can borrow the cell to write while it lives.
    unsafe { cell.try_borrow_unguarded().ok() }
}

/// Instruction `at` of the running code, by reference: each arm of the
/// loop's `match` loads the operands it uses from the instruction itself
/// (loaded whole, the instruction's operands were taken apart before the
/// jump to the arm, for every arm, and held in machine registers).
#[inline(always)]
fn fetch(ops: &[Op], at: usize) -> &Op {
    debug_assert!(at < ops.len(), "instruction {at} past the end of {}", ops.len());
    // SAFETY: verified code is entered at 0 or at a saved `pc` past a
    // call, jumps land on instructions, and its last instruction never
    // falls through (see above).
    unsafe { ops.get_unchecked(at) }
}

/// Frees what registers hold on the heap (a returning frame's).
#[inline(never)]
fn clear_heap(regs: &mut [Value]) {
    for slot in regs.iter_mut() {
        if !slot.is_scalar() {
            *slot = Value::Nil;
        }
    }
}

/// What a native call came to, for the loop.
enum Native {
    /// It returned a value for `dst`.
    Value(Value),
    /// It was suspended or asked for a call: the frames changed.
    Reload,
    /// It would wait: the program is suspended.
    Paused,
}

impl Machine {
    /// Runs until the frame on top of the stack when called (a frame
    /// marked [`super::frame::Frame::STOP`]) returns; its value, `None` for a chunk
    /// without one. Calls and returns switch the running code in place:
    /// this loop is the only Rust frame, whatever the depth of rsx calls.
    pub(super) fn execute(&mut self, prog: &Program, host: &mut Host, entry: usize) -> RtResult<Exec> {
        if !self.debugging() {
            return self.dispatch::<false, false>(prog, host, entry);
        }
        loop {
            let result = if super::debug::wants_watch(&self.debug) {
                self.dispatch::<true, true>(prog, host, entry)
            } else {
                self.forget_asked();
                self.dispatch::<true, false>(prog, host, entry)
            };
            if matches!(result, Ok(Exec::Paused)) && self.take_switch() {
                continue;
            }
            return result;
        }
    }

    /// The loop itself. `DEBUG`: a copy for a debugged run, that shows
    /// raised errors to the debugger's hook ([`super::debug`]); `WATCH`
    /// (with `DEBUG`): the copy that also asks it at instruction
    /// boundaries while it watches, and leaves the loop (as a suspension)
    /// when it would stop. A debugging copy leaves the loop for the other
    /// at the start of a frame (a call, a return, after a builtin or a
    /// robot command) when [`super::debug::wants_watch`] changed. The
    /// plain copy has none of these checks.
    fn dispatch<const DEBUG: bool, const WATCH: bool>(
        &mut self,
        prog: &Program,
        host: &mut Host,
        entry: usize,
    ) -> RtResult<Exec> {
        let Some(top) = self.frames.last() else {
            return Ok(Exec::Done(None));
        };
        let mut code: &Code = code_of(prog, top.func)?;
        let mut pc = top.pc as usize;
        let mut base = top.base as usize;
        // Where the running closure is on the stack (below `base`).
        let mut clo = top.closure as usize;
        // Where the running frame's registers may hold heap values
        // ([`STORED`], [`PARAMS`]): where its return has to look.
        let mut heap = UNKNOWN;
        self.grow_stack(base + code.nregs as usize);
        'frame: loop {
            let ops = &*code.ops;
            let mut at = pc;
            // The watching copy asks its hook about this frame's
            // instructions only if it watches them (decided again at every
            // call, return and stop, and when the attention flag is seen
            // at a backward jump).
            if DEBUG && super::debug::wants_watch(&self.debug) != WATCH {
                self.switch_copy(pc);
                return Ok(Exec::Paused);
            }
            let watched = WATCH && super::debug::watching(&self.debug, &self.frames);
            // A frame's closure is below its registers.
            let (below, window) = self.stack.split_at_mut(base);
            let Some(regs) = window.get_mut(..code.nregs as usize) else {
                return Err(unknown_function());
            };
            // A register operand: `regs` is exactly the frame's registers,
            // and the verifier proved every operand of this code inside
            // them (see `reg`).
            macro_rules! r {
                ($r:expr) => {
                    (*reg(regs, $r as usize))
                };
            }
            macro_rules! set {
                ($r:expr, $v:expr) => {{
                    let v = $v;
                    heap |= STORED;
                    Value::put(reg_mut(regs, $r as usize), v)
                }};
            }
            // Stores a `Scalar` in place (see `Scalar::put`).
            macro_rules! put {
                ($r:expr, $v:expr) => {{
                    let v: Scalar = $v;
                    v.put(reg_mut(regs, $r as usize))
                }};
            }
            // Saves the frame's next instruction (and whether it may hold
            // heap values) before the machine changes hands.
            macro_rules! save {
                ($pc:expr) => {{
                    let pc: usize = $pc;
                    if let Some(f) = self.frames.last_mut() {
                        f.pc = pc as u32;
                        f.heap = heap;
                    }
                }};
            }
            macro_rules! cell_base {
                () => {
                    self.frames.last().map_or(0, |f| f.cell_base as usize)
                };
            }
            macro_rules! span {
                () => {
                    code.span_at(at)
                };
            }
            macro_rules! to {
                ($off:expr) => {
                    (at as i64 + 1 + $off as i64) as usize
                };
            }
            // Takes the top frame again after the frames changed.
            macro_rules! reload {
                () => {{
                    match self.frames.last() {
                        Some(f) => {
                            code = code_of(prog, f.func)?;
                            pc = f.pc as usize;
                            base = f.base as usize;
                            clo = f.closure as usize;
                        }
                        None => return Ok(Exec::Done(None)),
                    }
                    // The frames changed out of this loop's sight.
                    heap = UNKNOWN;
                    self.grow_stack(base + code.nregs as usize);
                    continue 'frame;
                }};
            }
            // Goes on at instruction `$pc` of this frame after a call that
            // needed the whole machine.
            macro_rules! resume_at {
                ($pc:expr) => {{
                    pc = $pc;
                    continue 'frame;
                }};
            }
            // Unwinds to a `try` or out of this run (the frame's `pc` is
            // already saved).
            macro_rules! unwind {
                ($e:expr) => {{
                    let e: Box<RtError> = $e;
                    // The debugger sees the error before anything unwinds.
                    let e = if DEBUG {
                        match self.debug_raise(e, at, entry) {
                            Some(e) => e,
                            None => return Ok(Exec::Paused),
                        }
                    } else {
                        e
                    };
                    match self.throw(prog, host, e, entry) {
                        Ok(()) => reload!(),
                        Err(e) => return Err(e),
                    }
                }};
            }
            macro_rules! throw {
                ($e:expr) => {{
                    let e: Box<RtError> = $e;
                    save!(at + 1);
                    unwind!(e)
                }};
            }
            macro_rules! tri {
                ($e:expr) => {
                    match $e {
                        Ok(v) => v,
                        Err(e) => throw!(e),
                    }
                };
            }
            // A backward jump: one step of the budget.
            macro_rules! back_edge {
                ($target:expr) => {{
                    let from = at;
                    at = $target;
                    if host.budget.tick() {
                        if let Some(f) = self.frames.last_mut() {
                            f.pc = at as u32;
                        }
                        if let Err(e) = check_step(host, code.span_at(from)) {
                            unwind!(e);
                        }
                        // The copy that does not watch sees the attention
                        // flag here (and at the start of every frame).
                        if DEBUG && !WATCH && super::debug::attention(&self.debug) {
                            resume_at!(at)
                        }
                    }
                    if WATCH && !watched && super::debug::attention(&self.debug) {
                        resume_at!(at)
                    }
                    continue;
                }};
            }
            // A call of rsx function `func` with `argc` arguments at
            // register `first`, its closure (when it has upvalues) at
            // `closure` on the stack, the result to `dst`.
            macro_rules! call {
                ($func:expr, $argc:expr, $first:expr, $dst:expr, $closure:expr) => {{
                    let func: u32 = $func;
                    let Some(callee) = prog.code(func) else {
                        throw!(unknown_function())
                    };
                    if callee.arity != $argc as u32 || self.depth >= self.max_depth {
                        throw!(self.call_error(callee, $argc as usize, span!()));
                    }
                    save!(at + 1);
                    let start = base + $first as usize;
                    self.grow_stack(start + callee.nregs as usize);
                    let closure: usize = $closure;
                    self.push_call(func, callee, start, closure, $dst);
                    if host.budget.tick() {
                        if let Err(e) = check_step(host, span!()) {
                            unwind!(e);
                        }
                    }
                    code = callee;
                    pc = 0;
                    base = start;
                    clo = closure;
                    // Its parameters are the caller's registers: they may
                    // hold heap values only if the caller stored some.
                    heap = (heap & STORED) << 1;
                    continue 'frame;
                }};
            }
            // A native call's result for `dst`.
            macro_rules! native {
                ($result:expr, $dst:expr) => {{
                    let result = $result;
                    match self.native_done(prog, host, result, at, base, code, $dst, entry) {
                        Ok(Native::Value(v)) => {
                            heap = UNKNOWN;
                            if let Some(slot) = self.stack.get_mut(base + $dst as usize) {
                                Value::put(slot, v);
                            }
                            resume_at!(at + 1)
                        }
                        Ok(Native::Reload) => reload!(),
                        Ok(Native::Paused) => return Ok(Exec::Paused),
                        Err(e) => unwind!(e),
                    }
                }};
            }
            // A return of `value` (`None`: `ReturnNil`). A plain function
            // frame returns here; the others (a chunk, a macro that repeats,
            // a frame a native waits for) in `leave`.
            macro_rules! ret {
                ($value:expr) => {{
                    let value: Option<Value> = $value;
                    let frame = match self.frames.last() {
                        Some(f) if f.flags == 0 => *f,
                        _ => {
                            save!(at + 1);
                            match self.leave(prog, host, value) {
                                Ok(Some(done)) => return Ok(Exec::Done(done)),
                                Ok(None) => reload!(),
                                Err(e) => unwind!(e),
                            }
                        }
                    };
                    let value = value.unwrap_or_default();
                    // Free what the registers hold on the heap: the
                    // parameters if the caller may have passed a heap value,
                    // the rest if the frame may have stored one. The stack
                    // keeps its length (scalars left behind are overwritten
                    // before they are read).
                    #[cfg(debug_assertions)]
                    {
                        // The bits never miss a heap value (checked in
                        // debug builds, the tests).
                        let (params, rest) = regs.split_at((code.arity as usize).min(regs.len()));
                        debug_assert!(heap & PARAMS != 0 || params.iter().all(Value::is_scalar));
                        debug_assert!(heap & STORED != 0 || rest.iter().all(Value::is_scalar));
                    }
                    if heap != 0 {
                        let (params, rest) = regs.split_at_mut((code.arity as usize).min(regs.len()));
                        if heap & PARAMS != 0 {
                            for slot in params.iter_mut() {
                                if !slot.is_scalar() {
                                    *slot = Value::Nil;
                                }
                            }
                        }
                        if heap & STORED != 0 {
                            clear_heap(rest);
                        }
                    }
                    self.frames.pop();
                    if self.cells.len() > frame.cell_base as usize {
                        self.cells.truncate(frame.cell_base as usize);
                    }
                    self.depth = self.depth.saturating_sub(1);
                    let Some(caller) = self.frames.last() else {
                        return Ok(Exec::Done(Some(value)));
                    };
                    code = code_of(prog, caller.func)?;
                    pc = caller.pc as usize;
                    base = caller.base as usize;
                    clo = caller.closure as usize;
                    heap = caller.heap | u8::from(!value.is_scalar());
                    if let Some(slot) = self.stack.get_mut(base + frame.ret as usize) {
                        Value::put(slot, value);
                    }
                    continue 'frame;
                }};
            }

            loop {
                if watched && !super::debug::asked(&mut self.debug, self.frames.len(), at) {
                    // The hook looks at the whole machine: the registers are
                    // taken again afterwards (and it is not asked again here).
                    if let Some(f) = self.frames.last_mut() {
                        f.pc = at as u32;
                    }
                    if self.debug_check(prog, at) {
                        return Ok(Exec::Paused);
                    }
                    // It may have stored any value in a register.
                    heap = UNKNOWN;
                    resume_at!(at)
                }
                let op = fetch(ops, at);
                match *op {
                    Op::Move { dst, src } => match &r!(src) {
                        // Numbers are copied as numbers: a 16-byte copy of a
                        // register just written in two halves would stall.
                        Value::Int(n) => put!(dst, Scalar::Int(*n)),
                        Value::Float(f) => put!(dst, Scalar::Float(*f)),
                        v => {
                            let v = v.clone();
                            set!(dst, v);
                        }
                    },
                    Op::Nil { dst } => set!(dst, Value::Nil),
                    Op::Bool { dst, value } => put!(dst, Scalar::Bool(value)),
                    Op::Int { dst, value } => put!(dst, Scalar::Int(value as i64)),
                    Op::Const { dst, k } => {
                        let v = code.consts[k as usize].clone();
                        set!(dst, v);
                    }
                    // A global whose `let` has not run yet (read by a hoisted
                    // function) is nil, as a block's variable is.
                    Op::GetGlobal { dst, slot } => {
                        let v = match self.globals.get(slot as usize) {
                            Some(Some(v)) => v.clone(),
                            _ => Value::Nil,
                        };
                        set!(dst, v);
                    }
                    Op::SetGlobal { src, slot } => {
                        let v = r!(src).clone();
                        match self.globals.get_mut(slot as usize) {
                            Some(Some(g)) => Value::put(g, v),
                            Some(g) => *g = Some(v),
                            None => {}
                        }
                    }
                    Op::GetCell { dst, cell } => {
                        let at = cell_base!() + cell as usize;
                        let v = match self.cells.get(at) {
                            Some(Some(c)) => c.borrow().clone(),
                            _ => Value::Nil,
                        };
                        set!(dst, v);
                    }
                    Op::SetCell { cell, src } => {
                        let v = r!(src).clone();
                        let at = cell_base!() + cell as usize;
                        if let Some(slot) = self.cells.get_mut(at) {
                            match slot {
                                Some(c) => *c.borrow_mut() = v,
                                None => *slot = Some(crate::value::cycles::new_cell(v)),
                            }
                        }
                    }
                    Op::InitCell { cell, src } => {
                        let v = r!(src).clone();
                        let at = cell_base!() + cell as usize;
                        if let Some(slot) = self.cells.get_mut(at) {
                            *slot = Some(crate::value::cycles::new_cell(v));
                        }
                    }
                    Op::GetUpval { dst, up } => {
                        let v = match below.get(clo) {
                            Some(Value::Func(c)) => match c.upvals.get(up as usize) {
                                Some(cell) => match peek(cell) {
                                    Some(Value::Int(n)) => Ok(Scalar::Int(*n)),
                                    Some(Value::Float(f)) => Ok(Scalar::Float(*f)),
                                    Some(v) => Err(v.clone()),
                                    None => Err(cell.borrow().clone()),
                                },
                                None => Err(Value::Nil),
                            },
                            _ => Err(Value::Nil),
                        };
                        match v {
                            Ok(n) => put!(dst, n),
                            Err(v) => set!(dst, v),
                        }
                    }
                    Op::SetUpval { up, src } => {
                        let v = r!(src).clone();
                        if let Some(Value::Func(c)) = below.get(clo) {
                            if let Some(cell) = c.upvals.get(up as usize) {
                                *cell.borrow_mut() = v;
                            }
                        }
                    }

                    Op::Add { dst, a, b } => match arith(BinOp::Add, &r!(a), &r!(b)) {
                        Some(v) => put!(dst, v),
                        None => {
                            let v = tri!(binary_slow(BinOp::Add, &r!(a), &r!(b), span!()));
                            set!(dst, v);
                        }
                    },
                    Op::Sub { dst, a, b } => match arith(BinOp::Sub, &r!(a), &r!(b)) {
                        Some(v) => put!(dst, v),
                        None => {
                            let v = tri!(binary_slow(BinOp::Sub, &r!(a), &r!(b), span!()));
                            set!(dst, v);
                        }
                    },
                    Op::Binary { op, dst, a, b } => match arith(op, &r!(a), &r!(b)) {
                        Some(v) => put!(dst, v),
                        None => {
                            let v = tri!(binary_slow(op, &r!(a), &r!(b), span!()));
                            set!(dst, v);
                        }
                    },
                    Op::AddInt { dst, a, imm } => match &r!(a) {
                        Value::Int(x) if x.checked_add(imm as i64).is_some() => {
                            put!(dst, Scalar::Int(x.wrapping_add(imm as i64)))
                        }
                        Value::Float(x) => put!(dst, Scalar::Float(x + imm as f64)),
                        x => {
                            let v = tri!(binary_slow(BinOp::Add, x, &Value::Int(imm as i64), span!()));
                            set!(dst, v);
                        }
                    },
                    Op::SubInt { dst, a, imm } => match &r!(a) {
                        Value::Int(x) if x.checked_sub(imm as i64).is_some() => {
                            put!(dst, Scalar::Int(x.wrapping_sub(imm as i64)))
                        }
                        Value::Float(x) => put!(dst, Scalar::Float(x - imm as f64)),
                        x => {
                            let v = tri!(binary_slow(BinOp::Sub, x, &Value::Int(imm as i64), span!()));
                            set!(dst, v);
                        }
                    },
                    Op::BinaryInt { op, dst, a, imm } => {
                        let v = match &r!(a) {
                            Value::Int(x) => int_fast(op, *x, imm as i64),
                            Value::Float(x) => float_fast(op, *x, imm as f64),
                            _ => None,
                        };
                        match v {
                            Some(v) => put!(dst, v),
                            None => {
                                let v = tri!(binary_slow(op, &r!(a), &Value::Int(imm as i64), span!()));
                                set!(dst, v);
                            }
                        }
                    }
                    Op::Neg { dst, src } => match &r!(src) {
                        Value::Int(n) if *n != i64::MIN => put!(dst, Scalar::Int(-*n)),
                        Value::Float(x) => put!(dst, Scalar::Float(-*x)),
                        v => {
                            let v = tri!(ops::neg(v.clone(), span!()));
                            set!(dst, v);
                        }
                    },
                    Op::Not { dst, src } => {
                        let v = !r!(src).truthy();
                        put!(dst, Scalar::Bool(v));
                    }

                    Op::Jump { off } => {
                        at = to!(off);
                        continue;
                    }
                    Op::Loop { off } => back_edge!(to!(off)),
                    Op::JumpIfFalse { cond, off } => {
                        if !r!(cond).truthy() {
                            at = to!(off);
                            continue;
                        }
                    }
                    Op::JumpIfTrue { cond, off } => {
                        if r!(cond).truthy() {
                            at = to!(off);
                            continue;
                        }
                    }
                    Op::JumpUnless { op, a, b, off } => {
                        let held = match holds(op, &r!(a), &r!(b)) {
                            Some(h) => h,
                            None => tri!(holds_slow(op, &r!(a), &r!(b), span!())),
                        };
                        if !held {
                            at = to!(off);
                            continue;
                        }
                    }
                    Op::JumpUnlessInt { op, a, imm, off } => {
                        let held = match &r!(a) {
                            Value::Int(x) => op.compare(x.cmp(&(imm as i64))),
                            x => match holds(op, x, &Value::Float(imm as f64)) {
                                Some(h) => h,
                                None => tri!(holds_slow(op, x, &Value::Int(imm as i64), span!())),
                            },
                        };
                        if !held {
                            at = to!(off);
                            continue;
                        }
                    }

                    Op::ForPrep { base: b, off } => {
                        let b = b as usize;
                        if !tri!(for_prep(&mut regs[b..b + 5], span!())) {
                            at = to!(off);
                            continue;
                        }
                    }
                    Op::ForLoop { base: b, off } => {
                        let b = b as usize;
                        if let Some(v) = for_step(&mut regs[b..b + 4]) {
                            set!(b + 4, v);
                            back_edge!(to!(off));
                        }
                    }
                    Op::ForLoopTo { base: b, var, off } => {
                        let b = b as usize;
                        if let (Value::Int(i), Value::Int(end), Value::Int(st)) =
                            (&r!(b), &r!(b + 1), &r!(b + 2))
                        {
                            let (i, end, st) = (*i, *end, *st);
                            match i.checked_add(st) {
                                Some(next) if (st > 0 && next <= end) || (st < 0 && next >= end) => {
                                    put!(b, Scalar::Int(next));
                                    put!(var, Scalar::Int(next));
                                    back_edge!(to!(off));
                                }
                                _ => {}
                            }
                        } else if let Some(v) = for_step(&mut regs[b..b + 4]) {
                            set!(var, v);
                            back_edge!(to!(off));
                        }
                    }
                    Op::IterPrep { base: b, src } => {
                        let items = tri!(data::snapshot(&r!(src), span!()));
                        set!(b, Value::list(items));
                        put!(b + 1, Scalar::Int(0));
                    }
                    Op::IterNext { base: b, off } => {
                        let next = match (&r!(b), &r!(b + 1)) {
                            (Value::List(items), Value::Int(i)) => {
                                items.borrow().get(*i as usize).cloned().map(|v| (*i, v))
                            }
                            _ => None,
                        };
                        if let Some((i, v)) = next {
                            put!(b + 1, Scalar::Int(i + 1));
                            set!(b + 2, v);
                            back_edge!(to!(off));
                        }
                    }

                    Op::Call {
                        argc,
                        callee,
                        base: b,
                        dst,
                    } => match &r!(callee) {
                        Value::Func(f) => {
                            let func = f.func;
                            call!(func, argc, b, dst, base + callee as usize)
                        }
                        Value::Native(def) => {
                            let def = *def;
                            save!(at + 1);
                            let v = self.call_sig(
                                prog,
                                host,
                                def,
                                base + b as usize,
                                argc as usize,
                                span!(),
                                code.args_at(at),
                            );
                            native!(v, dst)
                        }
                        other => throw!(data::not_callable(other, span!())),
                    },
                    Op::CallGlobal {
                        argc,
                        slot,
                        base: b,
                        dst,
                    } => match self.globals.get(slot as usize) {
                        Some(Some(Value::Func(f))) => {
                            let func = f.func;
                            if !f.upvals.is_empty() {
                                // The frame's closure goes below its registers.
                                let f = Value::Func(f.clone());
                                set!(b, f);
                            }
                            call!(func, argc, b + 1, dst, base + b as usize)
                        }
                        Some(Some(Value::Native(def))) => {
                            let def = *def;
                            save!(at + 1);
                            let v = self.call_sig(
                                prog,
                                host,
                                def,
                                base + b as usize + 1,
                                argc as usize,
                                span!(),
                                crate::native::ArgSpans::NONE,
                            );
                            native!(v, dst)
                        }
                        Some(Some(other)) => throw!(data::not_callable(other, span!())),
                        _ => throw!(data::not_callable(&Value::Nil, span!())),
                    },
                    Op::CallNative {
                        argc,
                        nat,
                        base: b,
                        dst,
                    } => {
                        let Some(&def) = prog.natives.get(nat as usize) else {
                            throw!(Box::new(RtError::new("internal error: unknown builtin", span!())));
                        };
                        save!(at + 1);
                        let v = self.call_native(
                            prog,
                            host,
                            def,
                            base + b as usize,
                            argc as usize,
                            span!(),
                            code.args_at(at),
                        );
                        native!(v, dst)
                    }
                    Op::CallList { base: b, dst } => {
                        let callee = r!(b).clone();
                        let args = match &r!(b + 1) {
                            Value::List(l) => l.borrow().clone(),
                            _ => Vec::new(),
                        };
                        save!(at + 1);
                        // The callee and the arguments go above this frame's
                        // registers.
                        let start = base + code.nregs as usize;
                        match self.call_value(prog, host, callee, args, start, dst, span!()) {
                            Called::Native(v) => native!(v, dst),
                            Called::Frame(Ok(())) => reload!(),
                            Called::Frame(Err(e)) => unwind!(e),
                        }
                    }
                    Op::CallIfFunc { reg } => {
                        if r!(reg).is_callable() {
                            let callee = r!(reg).clone();
                            save!(at + 1);
                            let start = base + code.nregs as usize;
                            match self.call_value(prog, host, callee, Vec::new(), start, reg, span!()) {
                                Called::Native(v) => native!(v, reg),
                                Called::Frame(Ok(())) => reload!(),
                                Called::Frame(Err(e)) => unwind!(e),
                            }
                        }
                    }
                    Op::Return { src } => {
                        // A number is copied (its register is a scalar left
                        // behind); anything else is moved out.
                        let v = match &r!(src) {
                            Value::Int(n) => Value::Int(*n),
                            Value::Float(f) => Value::Float(*f),
                            _ => std::mem::take(reg_mut(regs, src as usize)),
                        };
                        ret!(Some(v))
                    }
                    Op::ReturnNil => ret!(None),

                    Op::List { dst, start, n } => {
                        let s = start as usize;
                        let items: Vec<Value> =
                            regs[s..s + n as usize].iter_mut().map(std::mem::take).collect();
                        set!(dst, Value::list(items));
                    }
                    Op::Map { dst, start, n } => {
                        let s = start as usize;
                        let m = tri!(data::build_map(&mut regs[s..s + 2 * n as usize], span!()));
                        set!(dst, Value::map_data(m));
                    }
                    Op::Extend { dst, start, n } => {
                        let s = start as usize;
                        match &r!(dst).clone() {
                            Value::List(l) => {
                                let mut l = l.borrow_mut();
                                l.extend(regs[s..s + n as usize].iter_mut().map(std::mem::take));
                            }
                            Value::Map(m) => {
                                let more = tri!(data::build_map(&mut regs[s..s + 2 * n as usize], span!()));
                                m.borrow_mut().extend(more);
                            }
                            _ => {}
                        }
                    }
                    Op::Index { dst, obj, idx } => {
                        let v = match (&r!(obj), &r!(idx)) {
                            (Value::List(l), Value::Int(i)) if *i >= 0 => {
                                peek(l).and_then(|items| items.get(*i as usize)).cloned()
                            }
                            _ => None,
                        };
                        let v = match v {
                            Some(v) => v,
                            None => tri!(data::index(&r!(obj), &r!(idx), span!())),
                        };
                        set!(dst, v);
                    }
                    Op::SetIndex { obj, idx, src } => {
                        let v = r!(src).clone();
                        let left = match (&r!(obj), &r!(idx)) {
                            (Value::List(l), Value::Int(i)) if *i >= 0 => {
                                match l.borrow_mut().get_mut(*i as usize) {
                                    Some(slot) => {
                                        Value::put(slot, v);
                                        None
                                    }
                                    None => Some(v),
                                }
                            }
                            _ => Some(v),
                        };
                        if let Some(v) = left {
                            let i = r!(idx).clone();
                            tri!(data::set_index(&r!(obj), i, v, span!()));
                        }
                    }
                    Op::Field { dst, obj, k } => {
                        let name = code.fields.get(k as usize).cloned().unwrap_or_default();
                        let v = tri!(data::field(&r!(obj), &name, span!()));
                        set!(dst, v);
                    }
                    Op::SetField { obj, k, src } => {
                        let name = code.fields.get(k as usize).cloned().unwrap_or_default();
                        let v = r!(src).clone();
                        match &r!(obj) {
                            Value::Map(m) => {
                                m.borrow_mut().insert(Key::Str(name), v);
                            }
                            other => throw!(Box::new(RtError::new(
                                format!(
                                    "cannot set field `{name}` on {}: only maps have fields",
                                    other.a_type_name()
                                ),
                                span!(),
                            ))),
                        }
                    }
                    Op::Closure { dst, idx } => {
                        let cell_base = cell_base!();
                        let current = if code.kind == Kind::Func {
                            below.get(clo)
                        } else {
                            None
                        };
                        let v = super::call::make_closure(&mut self.cells, cell_base, current, code, idx);
                        set!(dst, v);
                    }

                    Op::Robot { idx, base: b } => {
                        save!(at + 1);
                        match self.robot_op(host, code, idx, base + b as usize) {
                            Poll::Ready(Ok(())) => resume_at!(at + 1),
                            Poll::Pending => {
                                save!(at);
                                self.paused_entry = Some(entry);
                                return Ok(Exec::Paused);
                            }
                            Poll::Ready(Err(e)) => unwind!(e),
                        }
                    }
                    Op::Macro { count, id } => {
                        let times = if count == NO_REG {
                            1
                        } else {
                            tri!(data::repeat_count(&r!(count), span!()))
                        };
                        save!(at + 1);
                        let start = base + code.nregs as usize;
                        match self.begin_macro(prog, host, id, times, span!(), start, false) {
                            Ok(true) => reload!(),
                            Ok(false) => resume_at!(at + 1),
                            Err(e) => unwind!(e),
                        }
                    }
                    Op::InitModule { id } => {
                        save!(at + 1);
                        let start = base + code.nregs as usize;
                        if self.begin_module(prog, id, start) {
                            reload!();
                        }
                        resume_at!(at + 1)
                    }

                    Op::TryBegin { var, off } => {
                        // The frame's return pops its handlers (the general
                        // return).
                        if let Some(f) = self.frames.last_mut() {
                            f.flags |= super::frame::Frame::HANDLER;
                        }
                        self.handlers.push(Handler {
                            frame: self.frames.len() - 1,
                            pc: to!(off),
                            var,
                        });
                    }
                    Op::TryEnd => {
                        self.handlers.pop();
                    }
                }
                at += 1;
            }
        }
    }

    /// Saves the current frame's next instruction.
    #[inline(always)]
    pub(super) fn save_pc(&mut self, pc: usize) {
        if let Some(f) = self.frames.last_mut() {
            f.pc = pc as u32;
        }
    }

    /// Makes room for registers up to `end` on the value stack.
    #[inline(always)]
    fn grow_stack(&mut self, end: usize) {
        if self.stack.len() < end {
            self.resize_stack(end);
        }
    }

    #[cold]
    #[inline(never)]
    fn resize_stack(&mut self, end: usize) {
        // By a quarter once big, and only what is needed near the memory
        // limit (see [`super::grow`]).
        self.grow_stacks(end);
    }

    /// Sorts out a native's result: a value for its destination, or a
    /// yield (run what it asked for, or suspend, and call it again
    /// afterwards). The caller's `pc` is past the native's instruction
    /// `at`; an error comes back with it saved for unwinding.
    #[allow(clippy::too_many_arguments)]
    #[inline(never)]
    fn native_done(
        &mut self,
        prog: &Program,
        host: &mut Host,
        result: RtResult<Flow>,
        at: usize,
        base: usize,
        code: &Code,
        dst: Reg,
        entry: usize,
    ) -> RtResult<Native> {
        match result? {
            Flow::Value(v) => Ok(Native::Value(v)),
            Flow::Again => {
                self.save_pc(at);
                let start = base + code.nregs as usize;
                self.start_action(prog, host, start, dst, code.span_at(at))?;
                Ok(Native::Reload)
            }
            Flow::Pause => {
                self.save_pc(at);
                self.paused_entry = Some(entry);
                Ok(Native::Paused)
            }
        }
    }
}

#[cfg(test)]
#[path = "run_fast_tests.rs"]
mod fast_tests;
