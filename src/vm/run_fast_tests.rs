//! The dispatch loop's inline paths are taken where its doc says they are
//! (int and float arithmetic and order, a compare-and-jump on two ints or
//! two non-NaN floats) and give there what the general path gives. That
//! every form agrees everywhere is the differential test's
//! (`vm::differential_tests`); a fast path that declined everything would
//! pass it, only slowly, so this one says that the fast path is taken.

use super::{arith, float_fast, holds};
use crate::lang::BinOp;
use crate::source::Span;
use crate::value::ops::{self, Scalar};
use crate::value::Value;

const ARITH: [BinOp; 3] = [BinOp::Add, BinOp::Sub, BinOp::Mul];
const ORDER: [BinOp; 4] = [BinOp::Lt, BinOp::Le, BinOp::Gt, BinOp::Ge];

/// `a op b` by the general path.
fn general(op: BinOp, a: &Value, b: &Value) -> Value {
    match ops::binary(op, a.clone(), b.clone(), Span::default()) {
        Ok(v) => v,
        Err(e) => panic!("{a:?} {op:?} {b:?} failed: {e:?}"),
    }
}

/// Whether an inline result is the general path's value, to the bit.
fn same(fast: Scalar, want: &Value) -> bool {
    match (fast, want) {
        (Scalar::Int(x), Value::Int(y)) => x == *y,
        (Scalar::Float(x), Value::Float(y)) => x.to_bits() == y.to_bits(),
        (Scalar::Bool(x), Value::Bool(y)) => x == *y,
        _ => false,
    }
}

#[test]
fn arithmetic_and_order_of_two_numbers_are_done_inline_as_the_general_path_does_them() {
    let floats = [0.0, -0.0, 1.5, -2.5, 3.0, 1e300];
    let ints = [0, 1, -7, 40_000];
    let mut pairs: Vec<(Value, Value)> = Vec::new();
    for a in floats {
        for b in floats {
            pairs.push((Value::Float(a), Value::Float(b)));
        }
    }
    for a in ints {
        for b in ints {
            pairs.push((Value::Int(a), Value::Int(b)));
        }
    }
    for (a, b) in &pairs {
        for op in ARITH.iter().chain(&ORDER) {
            let Some(fast) = arith(*op, a, b) else {
                panic!("{a:?} {op:?} {b:?} is not done inline");
            };
            let want = general(*op, a, b);
            assert!(
                same(fast, &want),
                "{a:?} {op:?} {b:?}: inline {fast:?}, general {want:?}"
            );
        }
    }
    // An int and a float: arithmetic inline, as floats.
    for op in ARITH {
        for (a, b) in [
            (Value::Int(3), Value::Float(0.5)),
            (Value::Float(0.5), Value::Int(3)),
        ] {
            let Some(fast) = arith(op, &a, &b) else {
                panic!("{a:?} {op:?} {b:?} is not done inline");
            };
            let want = general(op, &a, &b);
            assert!(
                same(fast, &want),
                "{a:?} {op:?} {b:?}: inline {fast:?}, general {want:?}"
            );
        }
    }
}

#[test]
fn a_compare_and_jump_on_two_ints_or_two_floats_is_decided_inline() {
    let pairs = [
        (Value::Int(1), Value::Int(2)),
        (Value::Int(2), Value::Int(2)),
        (Value::Int(3), Value::Int(2)),
        (Value::Float(1.5), Value::Float(1.5)),
        (Value::Float(-0.0), Value::Float(0.0)),
        (Value::Float(2.0), Value::Float(-1.0)),
        (Value::Float(-1.0), Value::Float(2.0)),
    ];
    for (a, b) in &pairs {
        for op in ORDER {
            let Some(fast) = holds(op, a, b) else {
                panic!("{a:?} {op:?} {b:?} is not decided inline");
            };
            assert_eq!(fast, general(op, a, b).truthy(), "{a:?} {op:?} {b:?}");
        }
    }
    // A float's own inline path too (what `Binary` and the immediates use).
    for (a, b) in [(1.5, 1.5), (1.0, 2.0), (2.0, 1.0)] {
        for op in ORDER {
            let want = general(op, &Value::Float(a), &Value::Float(b));
            assert!(
                float_fast(op, a, b).is_some_and(|f| same(f, &want)),
                "{a} {op:?} {b}"
            );
        }
    }
    // NaN is the general path's to decide.
    assert_eq!(
        holds(BinOp::Lt, &Value::Float(f64::NAN), &Value::Float(1.0)),
        None
    );
    assert_eq!(float_fast(BinOp::Ge, 1.0, f64::NAN), None);
}
