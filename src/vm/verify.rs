//! The bytecode verifier: every function the lowering makes is checked
//! before it can run. Every register an instruction names (with the
//! windows of calls, lists, loops) lies inside the frame, every jump lands
//! on an instruction, and every constant, nested function and motion
//! statement it refers to exists. The dispatch loop relies on this: it
//! borrows exactly the frame's registers as a slice and indexes it with
//! Rust's bounds checks, which therefore never fail (a failing one would
//! be a bug of the lowering or of this verifier, never of a program).

use super::code::{Code, Kind};
use super::op::{Op, Reg, NO_REG};
use crate::ast::Statement;
use crate::vocab::shape::Args;

/// What is wrong with a function's code (a bug of the lowering).
pub fn verify(code: &Code) -> Result<(), String> {
    let n = code.ops.len();
    let regs = code.nregs as usize;
    let bad = |at: usize, what: &str| Err(format!("`{}`, instruction {at}: {what}", code.name));
    if code.spans.len() != n {
        return bad(0, "spans and instructions differ in number");
    }
    for (at, op) in code.ops.iter().enumerate() {
        // Registers `first .. first + count` must be in the frame.
        let window =
            |first: Reg, count: usize| (first as usize).checked_add(count).is_some_and(|end| end <= regs);
        let reg = |r: Reg| (r as usize) < regs;
        let target = |off: i64| {
            let t = at as i64 + 1 + off;
            t >= 0 && (t as usize) < n
        };
        let ok = match *op {
            Op::Move { dst, src } => reg(dst) && reg(src),
            Op::Nil { dst } | Op::Bool { dst, .. } | Op::Int { dst, .. } => reg(dst),
            Op::Const { dst, k } => reg(dst) && (k as usize) < code.consts.len(),
            Op::GetGlobal { dst, .. } => reg(dst),
            Op::SetGlobal { src, .. } => reg(src),
            Op::GetCell { dst, cell } => reg(dst) && u32::from(cell) < code.ncells,
            Op::SetCell { cell, src } | Op::InitCell { cell, src } => {
                reg(src) && u32::from(cell) < code.ncells
            }
            // Only a function runs with a closure (the value below its
            // registers).
            Op::GetUpval { dst, .. } => reg(dst) && code.kind == Kind::Func,
            Op::SetUpval { src, .. } => reg(src) && code.kind == Kind::Func,
            Op::Binary { dst, a, b, .. } | Op::Add { dst, a, b } | Op::Sub { dst, a, b } => {
                reg(dst) && reg(a) && reg(b)
            }
            Op::BinaryInt { dst, a, .. } | Op::AddInt { dst, a, .. } | Op::SubInt { dst, a, .. } => {
                reg(dst) && reg(a)
            }
            Op::Neg { dst, src } | Op::Not { dst, src } => reg(dst) && reg(src),
            Op::Jump { off } | Op::Loop { off } => target(off.into()),
            Op::JumpIfFalse { cond, off } | Op::JumpIfTrue { cond, off } => reg(cond) && target(off.into()),
            Op::JumpUnless { a, b, off, .. } => reg(a) && reg(b) && target(off.into()),
            Op::JumpUnlessInt { a, off, .. } => reg(a) && target(off.into()),
            Op::ForPrep { base, off } => window(base, 5) && target(off.into()),
            Op::ForLoop { base, off } => window(base, 5) && target(off.into()),
            Op::ForLoopTo { base, var, off } => window(base, 5) && reg(var) && target(off.into()),
            Op::IterPrep { base, src } => window(base, 3) && reg(src),
            Op::IterNext { base, off } => window(base, 3) && target(off.into()),
            // The callee lies below the callee's frame (which starts at `base`).
            Op::Call {
                argc,
                callee,
                base,
                dst,
            } => callee < base && window(base, argc as usize) && reg(dst),
            Op::CallGlobal { argc, base, dst, .. } => window(base, 1 + argc as usize) && reg(dst),
            Op::CallNative { argc, base, dst, .. } => window(base, argc as usize) && reg(dst),
            Op::CallList { base, dst } => window(base, 2) && reg(dst),
            Op::CallIfFunc { reg: r } => reg(r),
            Op::Return { src } => reg(src),
            Op::ReturnNil | Op::TryEnd | Op::InitModule { .. } => true,
            Op::List { dst, start, n } | Op::Extend { dst, start, n } => {
                reg(dst) && window(start, n as usize)
            }
            Op::Map { dst, start, n } => reg(dst) && window(start, 2 * n as usize),
            Op::Index { dst, obj, idx } => reg(dst) && reg(obj) && reg(idx),
            Op::SetIndex { obj, idx, src } => reg(obj) && reg(idx) && reg(src),
            Op::Field { dst, obj, k } => reg(dst) && reg(obj) && (k as usize) < code.fields.len(),
            Op::SetField { obj, k, src } => reg(obj) && reg(src) && (k as usize) < code.fields.len(),
            Op::Closure { dst, idx } => reg(dst) && (idx as usize) < code.closures.len(),
            Op::Robot { idx, base } => match code.robots.get(idx as usize) {
                Some(shape) => window(base, robot_args(&shape.kind)),
                None => false,
            },
            Op::Macro { count, .. } => count == NO_REG || reg(count),
            Op::TryBegin { var, off } => reg(var) && target(off.into()),
        };
        if !ok {
            return bad(at, &format!("{op:?} reaches outside its function"));
        }
    }
    match code.ops.last() {
        Some(Op::Return { .. } | Op::ReturnNil | Op::Jump { .. } | Op::Loop { .. }) => Ok(()),
        _ => bad(n, "the code does not end with a return"),
    }
}

/// How many argument registers a motion statement reads.
fn robot_args(kind: &Statement<Args>) -> usize {
    kind.values()
        .iter()
        .map(|a| a.index as usize + 1)
        .max()
        .unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ir::Stmt;
    use crate::vm::lower::{lower, Tables, Unit};

    fn code_of(ops: Vec<Op>, nregs: u32) -> Code {
        Code {
            name: "f".into(),
            kind: Kind::Func,
            arity: 0,
            nregs,
            ncells: 0,
            boxed_params: Box::new([]),
            spans: vec![Default::default(); ops.len()].into_boxed_slice(),
            ops: ops.into_boxed_slice(),
            consts: Box::new([]),
            fields: Box::new([]),
            closures: Box::new([]),
            robots: Box::new([]),
            arg_spans: Default::default(),
            span: Default::default(),
            stmts: Box::new([]),
            locals: Box::new([]),
            upval_names: Box::new([]),
        }
    }

    #[test]
    fn registers_and_jumps_outside_the_function_are_refused() {
        assert!(verify(&code_of(vec![Op::Move { dst: 0, src: 1 }, Op::ReturnNil], 2)).is_ok());
        assert!(verify(&code_of(vec![Op::Move { dst: 0, src: 2 }, Op::ReturnNil], 2)).is_err());
        assert!(verify(&code_of(vec![Op::Jump { off: 5 }, Op::ReturnNil], 1)).is_err());
        assert!(verify(&code_of(vec![Op::Jump { off: -2 }, Op::ReturnNil], 1)).is_err());
        assert!(verify(&code_of(
            vec![
                Op::Call {
                    argc: 3,
                    callee: 0,
                    base: 1,
                    dst: 0
                },
                Op::ReturnNil
            ],
            3
        ))
        .is_err());
        assert!(verify(&code_of(vec![Op::Move { dst: 0, src: 0 }], 1)).is_err());
        assert!(verify(&code_of(vec![Op::Const { dst: 0, k: 0 }, Op::ReturnNil], 1)).is_err());
    }

    #[test]
    fn what_the_lowering_makes_passes() {
        let mut funcs = Vec::new();
        let (mut natives, mut ids) = (Vec::new(), Default::default());
        let mut t = Tables {
            funcs: &mut funcs,
            natives: &mut natives,
            native_ids: &mut ids,
            registry: crate::native::Natives::NONE,
        };
        let body: Vec<Stmt> = Vec::new();
        assert!(lower(
            Unit::Main {
                body: &body,
                nslots: 0,
                names: &Default::default(),
            },
            &mut t
        )
        .is_ok());
    }
}
