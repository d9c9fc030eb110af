//! The lowering turns the resolver's literals into values once: into
//! instructions of their own or entries of the constant pool.

use super::{lower, Tables, Unit};
use crate::ir::{Expr, Literal, Stmt};
use crate::value::Value;
use crate::vm::code::Code;
use crate::vm::op::Op;

/// The lowered main unit whose statements are `lits`, each as an
/// expression statement.
fn lowered(lits: &[Literal]) -> Code {
    let mut funcs = Vec::new();
    let (mut natives, mut ids) = (Vec::new(), Default::default());
    let mut t = Tables {
        funcs: &mut funcs,
        natives: &mut natives,
        native_ids: &mut ids,
        registry: crate::native::Natives::NONE,
    };
    let body: Vec<Stmt> = lits.iter().map(|l| Stmt::Expr(Expr::Const(l.clone()))).collect();
    let names = Default::default();
    let id = lower(
        Unit::Main {
            body: &body,
            nslots: 0,
            names: &names,
        },
        &mut t,
    );
    assert!(id.is_ok(), "the lowering refused literals: {:?}", id.err());
    funcs.pop().unwrap_or_else(|| panic!("no function was lowered"))
}

#[test]
fn literals_become_instructions_or_pool_values() {
    let code = lowered(&[
        Literal::Nil,
        Literal::Bool(true),
        Literal::Int(7),
        Literal::Int(1 << 40),
        Literal::Float(1.5),
        Literal::Str("hi".into()),
        Literal::Str("hi".into()),
    ]);
    let pool: Vec<String> = code.consts.iter().map(|v| format!("{v:?}")).collect();
    let want: Vec<String> = [Value::Int(1 << 40), Value::Float(1.5), Value::Str("hi".into())]
        .iter()
        .map(|v| format!("{v:?}"))
        .collect();
    // The same string twice is one entry of the pool.
    assert_eq!(pool, want);
    assert!(code.ops.iter().any(|op| matches!(op, Op::Nil { .. })));
    assert!(code
        .ops
        .iter()
        .any(|op| matches!(op, Op::Bool { value: true, .. })));
    assert!(code.ops.iter().any(|op| matches!(op, Op::Int { value: 7, .. })));
    let loads = code
        .ops
        .iter()
        .filter(|op| matches!(op, Op::Const { .. }))
        .count();
    assert_eq!(loads, 4, "{:?}", code.ops);
}
