//! The fast path of the dispatch loop.
//!
//! It runs the instructions that need nothing but the VM's own state —
//! moves, int and float arithmetic, comparisons and jumps, loop steps,
//! list indexing, and calls of rsx functions and their returns — with the
//! current frame's registers borrowed as a slice, so the compiler keeps
//! them in machine registers. It returns at the first instruction it does
//! not handle, or whose operands it does not expect (an int overflow, a
//! string `+`, a wrong number of arguments), without having changed
//! anything for it: the general path in [`super::run`] then runs that one
//! instruction with its full semantics and errors, and enters the fast
//! path again. Nothing here touches the host.

use crate::ast::BinOp;
use crate::limits::Budget;
use crate::value::ops::{int_fast, Scalar};
use crate::value::Value;

use std::rc::Rc;

use super::code::{Code, Kind};
use super::op::Op;
use super::Vm;

/// Why the fast path returned.
pub(super) enum Exit {
    /// The instruction at `pc` needs the general path.
    Slow,
    /// The loop step of instruction `.0` used up the step budget's fuel:
    /// check the budget (and Ctrl-C) before going on at `pc`.
    Check(usize),
}

/// A float operation the fast path does itself (no errors possible).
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

/// `a op b` when the fast path can do it.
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

/// Whether `a op b` holds, for a comparison the fast path can do.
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

/// Runs instructions from `*pc` of `*code` (registers at `*base`) until
/// one needs the general path; calls and returns update the three.
#[inline(never)]
pub(super) fn run(
    vm: &mut Vm,
    budget: &mut Budget,
    code: &mut Rc<Code>,
    pc: &mut usize,
    base: &mut usize,
) -> Exit {
    'frame: loop {
        let c: &Code = code;
        let ops = &*c.ops;
        let consts = &*c.consts;
        let mut at = *pc;
        let Some(regs) = vm.stack.get_mut(*base..*base + c.nregs as usize) else {
            return Exit::Slow;
        };
        macro_rules! slow {
            () => {{
                *pc = at;
                return Exit::Slow;
            }};
        }
        macro_rules! get {
            ($r:expr) => {
                match regs.get($r as usize) {
                    Some(v) => v,
                    None => slow!(),
                }
            };
        }
        macro_rules! set {
            ($r:expr, $v:expr) => {{
                let v = $v;
                match regs.get_mut($r as usize) {
                    Some(slot) => Value::put(slot, v),
                    None => slow!(),
                }
            }};
        }
        // Stores a `Scalar` in place (see `Scalar::put`).
        macro_rules! put {
            ($r:expr, $v:expr) => {{
                let v: Scalar = $v;
                match regs.get_mut($r as usize) {
                    Some(slot) => v.put(slot),
                    None => slow!(),
                }
            }};
        }
        macro_rules! to {
            ($off:expr) => {
                (at as i64 + 1 + $off as i64) as usize
            };
        }
        macro_rules! back_edge {
            ($target:expr) => {{
                let from = at;
                at = $target;
                if budget.tick() {
                    *pc = at;
                    return Exit::Check(from);
                }
                continue;
            }};
        }
        // A call of rsx function `func` with `argc` arguments at register
        // `first`, its result to `dst`; the general path reports what is
        // wrong with it (arity, depth) and counts the step when it is due.
        macro_rules! call {
            ($func:expr, $closure:expr, $argc:expr, $first:expr, $dst:expr) => {{
                let Some(callee) = vm.funcs.get($func as usize) else {
                    slow!()
                };
                if callee.arity != $argc as u32 || vm.depth >= vm.max_depth || budget.due() {
                    slow!();
                }
                let callee = callee.clone();
                budget.tick();
                if let Some(f) = vm.frames.last_mut() {
                    f.pc = (at + 1) as u32;
                }
                let start = *base + $first as usize;
                vm.push_call(callee.clone(), $closure, start, $dst);
                *code = callee;
                *pc = 0;
                *base = start;
                continue 'frame;
            }};
        }
        // A return of `value` from a plain function frame to its caller.
        macro_rules! ret {
            ($value:expr) => {{
                let top = vm.frames.len().wrapping_sub(1);
                match vm.frames.last() {
                    Some(f) if !f.stop && f.code.kind == Kind::Func => {}
                    _ => slow!(),
                }
                let value: Value = $value;
                for slot in regs.iter_mut() {
                    if !slot.is_scalar() {
                        *slot = Value::Nil;
                    }
                }
                let Some(frame) = vm.frames.pop() else {
                    slow!()
                };
                while vm.handlers.last().is_some_and(|h| h.frame >= top) {
                    vm.handlers.pop();
                }
                if frame.code.ncells > 0 {
                    vm.cells.truncate(frame.cell_base as usize);
                }
                vm.depth = vm.depth.saturating_sub(1);
                let Some(caller) = vm.frames.last() else {
                    *pc = at;
                    return Exit::Slow;
                };
                let (caller_code, caller_pc, caller_base) = (
                    caller.code.clone(),
                    caller.pc as usize,
                    caller.base as usize,
                );
                if let Some(slot) = vm.stack.get_mut(caller_base + frame.ret as usize) {
                    Value::put(slot, value);
                }
                *code = caller_code;
                *pc = caller_pc;
                *base = caller_base;
                continue 'frame;
            }};
        }
        loop {
            let Some(&op) = ops.get(at) else { slow!() };
            match op {
                Op::Move { dst, src } => match get!(src) {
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
                Op::Const { dst, k } => match consts.get(k as usize) {
                    Some(v) => set!(dst, v.clone()),
                    None => slow!(),
                },
                Op::GetGlobal { dst, slot } => match vm.globals.get(slot as usize) {
                    Some(Some(v)) => set!(dst, v.clone()),
                    _ => slow!(),
                },
                Op::SetGlobal { src, slot } => {
                    let v = get!(src).clone();
                    match vm.globals.get_mut(slot as usize) {
                        Some(Some(g)) => Value::put(g, v),
                        Some(g) => *g = Some(v),
                        None => slow!(),
                    }
                }
                Op::Add { dst, a, b } => match arith(BinOp::Add, get!(a), get!(b)) {
                    Some(v) => put!(dst, v),
                    None => slow!(),
                },
                Op::Sub { dst, a, b } => match arith(BinOp::Sub, get!(a), get!(b)) {
                    Some(v) => put!(dst, v),
                    None => slow!(),
                },
                Op::Binary { op, dst, a, b } => match arith(op, get!(a), get!(b)) {
                    Some(v) => put!(dst, v),
                    None => slow!(),
                },
                Op::AddInt { dst, a, imm } => match get!(a) {
                    Value::Int(x) => match x.checked_add(imm as i64) {
                        Some(s) => put!(dst, Scalar::Int(s)),
                        None => slow!(),
                    },
                    Value::Float(x) => put!(dst, Scalar::Float(x + imm as f64)),
                    _ => slow!(),
                },
                Op::BinaryInt { op, dst, a, imm } => {
                    let v = match get!(a) {
                        Value::Int(x) => int_fast(op, *x, imm as i64),
                        Value::Float(x) => float_fast(op, *x, imm as f64),
                        _ => None,
                    };
                    match v {
                        Some(v) => put!(dst, v),
                        None => slow!(),
                    }
                }
                Op::Not { dst, src } => {
                    let v = !get!(src).truthy();
                    put!(dst, Scalar::Bool(v));
                }
                Op::Jump { off } => {
                    at = to!(off);
                    continue;
                }
                Op::Loop { off } => back_edge!(to!(off)),
                Op::JumpIfFalse { cond, off } => {
                    if !get!(cond).truthy() {
                        at = to!(off);
                        continue;
                    }
                }
                Op::JumpIfTrue { cond, off } => {
                    if get!(cond).truthy() {
                        at = to!(off);
                        continue;
                    }
                }
                Op::JumpUnless { op, a, b, off } => match holds(op, get!(a), get!(b)) {
                    Some(true) => {}
                    Some(false) => {
                        at = to!(off);
                        continue;
                    }
                    None => slow!(),
                },
                Op::JumpUnlessInt { op, a, imm, off } => {
                    let held = match get!(a) {
                        Value::Int(x) => op.compare(x.cmp(&(imm as i64))),
                        Value::Float(x) => match holds(op, &Value::Float(*x), &Value::Float(imm as f64)) {
                            Some(h) => h,
                            None => slow!(),
                        },
                        _ => slow!(),
                    };
                    if !held {
                        at = to!(off);
                        continue;
                    }
                }
                Op::ForLoopTo { base: b, var, off } => {
                    let b = b as usize;
                    let (Value::Int(end), Value::Int(st)) = (get!(b + 1), get!(b + 2)) else {
                        slow!()
                    };
                    let (end, st) = (*end, *st);
                    let Some(Value::Int(i)) = regs.get_mut(b) else {
                        slow!()
                    };
                    let Some(next) = i.checked_add(st) else { slow!() };
                    if (st > 0 && next <= end) || (st < 0 && next >= end) {
                        *i = next;
                        put!(var, Scalar::Int(next));
                        back_edge!(to!(off));
                    }
                }
                Op::Index { dst, obj, idx } => {
                    let v = match (get!(obj), get!(idx)) {
                        (Value::List(l), Value::Int(i)) if *i >= 0 => match l.borrow().get(*i as usize) {
                            Some(v) => v.clone(),
                            None => slow!(),
                        },
                        _ => slow!(),
                    };
                    set!(dst, v);
                }
                Op::SetIndex { obj, idx, src } => {
                    let v = get!(src).clone();
                    match (get!(obj), get!(idx)) {
                        (Value::List(l), Value::Int(i)) if *i >= 0 => {
                            let mut l = l.borrow_mut();
                            match l.get_mut(*i as usize) {
                                Some(slot) => Value::put(slot, v),
                                None => slow!(),
                            }
                        }
                        _ => slow!(),
                    }
                }
                Op::Call { argc, base: b, dst } => match get!(b) {
                    Value::Func(f) => {
                        let closure = (!f.upvals.is_empty()).then(|| f.clone());
                        call!(f.func, closure, argc, b + 1, dst)
                    }
                    _ => slow!(),
                },
                Op::CallGlobal {
                    argc,
                    slot,
                    base: b,
                    dst,
                } => match vm.globals.get(slot as usize) {
                    Some(Some(Value::Func(f))) => {
                        let closure = (!f.upvals.is_empty()).then(|| f.clone());
                        call!(f.func, closure, argc, b + 1, dst)
                    }
                    _ => slow!(),
                },
                Op::Return { src } => {
                    let v = match regs.get_mut(src as usize) {
                        Some(slot) if !matches!(vm.frames.last(), Some(f) if f.stop || f.code.kind != Kind::Func) => {
                            std::mem::take(slot)
                        }
                        _ => slow!(),
                    };
                    ret!(v)
                }
                Op::ReturnNil => ret!(Value::Nil),
                _ => slow!(),
            }
            at += 1;
        }
    }
}
