//! Arithmetic and comparison (docs/language.md, "Operators"): checked 64-bit ints, `/` is
//! float division, `//` floor division, `%` floor modulo (the sign of the
//! divisor, as in Python), `+` also joins strings and lists.

use crate::value::Text;
use std::cmp::Ordering;

use super::error::{rt_err, RtError, RtResult};
use super::order::Unordered;
use super::Value;
use crate::lang::BinOp;
use crate::source::Span;

pub(crate) fn neg(v: Value, span: Span) -> RtResult<Value> {
    match v {
        Value::Int(n) => match n.checked_neg() {
            Some(m) => Ok(Value::Int(m)),
            None => overflow("-", span),
        },
        Value::Float(x) => Ok(Value::Float(-x)),
        other => rt_err(format!("cannot negate {}", other.a_type_name()), span),
    }
}

fn overflow<T>(op: &str, span: Span) -> RtResult<T> {
    Err(Box::new(
        RtError::new(format!("integer overflow in `{op}`"), span)
            .with_hint("ints are 64-bit; use a float (e.g. `float(x)`) for larger values"),
    ))
}

fn type_error<T>(op: BinOp, l: &Value, r: &Value, span: Span) -> RtResult<T> {
    let mut e = RtError::new(
        format!(
            "cannot apply `{}` to {} and {}",
            op.symbol(),
            l.type_name(),
            r.type_name()
        ),
        span,
    );
    if matches!(op, BinOp::Add) && (matches!(l, Value::Str(_)) || matches!(r, Value::Str(_))) {
        e = e.with_hint("convert with `str(x)` to join text and numbers");
    }
    Err(Box::new(e))
}

/// The result of an arithmetic or comparison fast path: a number or a
/// truth value, stored into a register in place ([`Scalar::put`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Scalar {
    Int(i64),
    Float(f64),
    Bool(bool),
}

impl Scalar {
    /// Stores the result in `slot`. A slot that holds a value of the same
    /// kind gets only its payload written (registers keep their kind in
    /// loops): one store, and no copy through a temporary.
    #[inline(always)]
    pub(crate) fn put(self, slot: &mut Value) {
        match (self, &mut *slot) {
            (Scalar::Int(n), Value::Int(x)) => *x = n,
            (Scalar::Float(f), Value::Float(x)) => *x = f,
            (Scalar::Bool(b), Value::Bool(x)) => *x = b,
            (s, _) => Value::put(slot, s.into()),
        }
    }
}

impl From<Scalar> for Value {
    #[inline(always)]
    fn from(s: Scalar) -> Value {
        match s {
            Scalar::Int(n) => Value::Int(n),
            Scalar::Float(f) => Value::Float(f),
            Scalar::Bool(b) => Value::Bool(b),
        }
    }
}

/// The common int cases without error paths; `None` sends the operation to
/// [`binary`] (overflow, division, modulo).
#[inline(always)]
pub(crate) fn int_fast(op: BinOp, a: i64, b: i64) -> Option<Scalar> {
    Some(match op {
        BinOp::Add => Scalar::Int(a.checked_add(b)?),
        BinOp::Sub => Scalar::Int(a.checked_sub(b)?),
        BinOp::Mul => Scalar::Int(a.checked_mul(b)?),
        BinOp::Eq => Scalar::Bool(a == b),
        BinOp::Ne => Scalar::Bool(a != b),
        BinOp::Lt => Scalar::Bool(a < b),
        BinOp::Le => Scalar::Bool(a <= b),
        BinOp::Gt => Scalar::Bool(a > b),
        BinOp::Ge => Scalar::Bool(a >= b),
        BinOp::Mod if b != 0 => {
            let r = a.checked_rem(b)?;
            Scalar::Int(if r != 0 && ((r < 0) != (b < 0)) { r + b } else { r })
        }
        BinOp::FloorDiv if b != 0 => {
            let q = a.checked_div(b)?;
            Scalar::Int(if a % b != 0 && ((a < 0) != (b < 0)) {
                q - 1
            } else {
                q
            })
        }
        _ => return None,
    })
}

#[inline(never)]
pub(crate) fn binary(op: BinOp, l: Value, r: Value, span: Span) -> RtResult<Value> {
    // The int fast path first: loops and counters live here.
    if let (Value::Int(a), Value::Int(b)) = (&l, &r) {
        let (a, b) = (*a, *b);
        return match op {
            BinOp::Add => a
                .checked_add(b)
                .map(Value::Int)
                .map_or_else(|| overflow("+", span), Ok),
            BinOp::Sub => a
                .checked_sub(b)
                .map(Value::Int)
                .map_or_else(|| overflow("-", span), Ok),
            BinOp::Mul => a
                .checked_mul(b)
                .map(Value::Int)
                .map_or_else(|| overflow("*", span), Ok),
            BinOp::Div => {
                if b == 0 {
                    return rt_err("division by zero", span);
                }
                Ok(Value::Float(a as f64 / b as f64))
            }
            BinOp::FloorDiv => {
                if b == 0 {
                    return rt_err("division by zero", span);
                }
                match a.checked_div(b) {
                    Some(q) if a % b != 0 && ((a < 0) != (b < 0)) => Ok(Value::Int(q - 1)),
                    Some(q) => Ok(Value::Int(q)),
                    None => overflow("//", span),
                }
            }
            BinOp::Mod => {
                if b == 0 {
                    return rt_err("modulo by zero", span);
                }
                let r = a.checked_rem(b).unwrap_or(0);
                Ok(Value::Int(if r != 0 && ((r < 0) != (b < 0)) { r + b } else { r }))
            }
            BinOp::Eq => Ok(Value::Bool(a == b)),
            BinOp::Ne => Ok(Value::Bool(a != b)),
            BinOp::Lt => Ok(Value::Bool(a < b)),
            BinOp::Le => Ok(Value::Bool(a <= b)),
            BinOp::Gt => Ok(Value::Bool(a > b)),
            BinOp::Ge => Ok(Value::Bool(a >= b)),
            BinOp::And | BinOp::Or => Ok(Value::Nil),
        };
    }
    match op {
        BinOp::Eq => return Ok(Value::Bool(l.equals(&r))),
        BinOp::Ne => return Ok(Value::Bool(!l.equals(&r))),
        BinOp::Lt | BinOp::Le | BinOp::Gt | BinOp::Ge => {
            let ord = match super::order::order(&l, &r) {
                Ok(ord) => ord,
                Err(Unordered::Types) => return rt_err(order_error(&l, &r), span),
                Err(Unordered::Cycle) => return rt_err("cannot order lists that contain themselves", span),
            };
            let b = match op {
                BinOp::Lt => ord == Ordering::Less,
                BinOp::Le => ord != Ordering::Greater,
                BinOp::Gt => ord == Ordering::Greater,
                _ => ord != Ordering::Less,
            };
            return Ok(Value::Bool(b));
        }
        _ => {}
    }
    if let (Some(a), Some(b)) = (as_float(&l), as_float(&r)) {
        return match op {
            BinOp::Add => Ok(Value::Float(a + b)),
            BinOp::Sub => Ok(Value::Float(a - b)),
            BinOp::Mul => Ok(Value::Float(a * b)),
            BinOp::Div => {
                if b == 0.0 {
                    return rt_err("division by zero", span);
                }
                Ok(Value::Float(a / b))
            }
            BinOp::FloorDiv => {
                if b == 0.0 {
                    return rt_err("division by zero", span);
                }
                Ok(Value::Float(float_divmod(a, b).0))
            }
            BinOp::Mod => {
                if b == 0.0 {
                    return rt_err("modulo by zero", span);
                }
                Ok(Value::Float(float_divmod(a, b).1))
            }
            _ => type_error(op, &l, &r, span),
        };
    }
    match (op, &l, &r) {
        (BinOp::Add, Value::Str(a), Value::Str(b)) => {
            crate::limits::check_concat_str(a.len(), b.len(), span)?;
            Ok(Value::Str(Text::concat(a, b)))
        }
        (BinOp::Add, Value::List(a), Value::List(b)) => {
            crate::limits::check_items(
                a.borrow().len().saturating_add(b.borrow().len()),
                16,
                "list",
                span,
            )?;
            let mut v = a.borrow().clone();
            v.extend(b.borrow().iter().cloned());
            Ok(Value::list(v))
        }
        _ => type_error(op, &l, &r, span),
    }
}

/// Float `a // b` and `a % b` (`b` not 0) as Python's `divmod` computes
/// them: the remainder exact (`fmod`) with the divisor's sign (a zero one
/// too), the quotient from it, so `(a // b) * b + a % b` is `a` up to
/// rounding (`1 // 0.1` is `9.0`, as `1 % 0.1` is almost `0.1`).
fn float_divmod(a: f64, b: f64) -> (f64, f64) {
    let mut m = a % b;
    let mut div = (a - m) / b;
    if m != 0.0 {
        if (b < 0.0) != (m < 0.0) {
            m += b;
            div -= 1.0;
        }
    } else {
        m = 0.0f64.copysign(b);
    }
    let q = if div != 0.0 {
        let f = div.floor();
        if div - f > 0.5 {
            f + 1.0
        } else {
            f
        }
    } else {
        0.0f64.copysign(a / b)
    };
    (q, m)
}

fn as_float(v: &Value) -> Option<f64> {
    match v {
        Value::Int(n) => Some(*n as f64),
        Value::Float(x) => Some(*x),
        _ => None,
    }
}

pub use super::order::compare;

/// Why two values have no order (`<` and the like, `min`, `sort`).
pub fn order_error(l: &Value, r: &Value) -> String {
    let nan = |v: &Value| matches!(v, Value::Float(x) if x.is_nan());
    if nan(l) || nan(r) {
        "nan (not a number) has no order: it is neither less nor more than anything; \
         test for it with `x != x`"
            .to_string()
    } else if let Some((x, y)) = unordered_items(l, r, 0) {
        let shown = |v: &Value| {
            let s = v.repr();
            if s.chars().count() > 30 {
                v.type_name().to_string()
            } else {
                s
            }
        };
        let why = if nan(&x) || nan(&y) {
            "nan has no order".to_string()
        } else {
            format!("{} and {} have no order", x.a_type_name(), y.a_type_name())
        };
        format!(
            "cannot compare {} with {}: they differ first at the items {} and {} ({why})",
            l.type_name(),
            r.type_name(),
            shown(&x),
            shown(&y)
        )
    } else {
        format!("cannot compare {} with {}", l.type_name(), r.type_name())
    }
}

/// The first pair of items of lists `l` and `r` (nested up to a depth)
/// that has no order: the pair ordering the lists stumbled on.
fn unordered_items(l: &Value, r: &Value, depth: usize) -> Option<(Value, Value)> {
    let (Value::List(a), Value::List(b)) = (l, r) else {
        return None;
    };
    if depth > 64 || std::rc::Rc::ptr_eq(a, b) {
        return None;
    }
    let (a, b) = (a.borrow(), b.borrow());
    for (x, y) in a.iter().zip(b.iter()) {
        if let (Value::List(_), Value::List(_)) = (x, y) {
            match unordered_items(x, y, depth + 1) {
                Some(p) => return Some(p),
                None if x.equals(y) => continue,
                None => return None,
            }
        }
        match super::order::order(x, y) {
            Ok(std::cmp::Ordering::Equal) => continue,
            Ok(_) => return None,
            Err(_) => return Some((x.clone(), y.clone())),
        }
    }
    None
}

/// A motion value that is a float no int can hold (`move 1 to 1e300`).
pub fn motion_range_error(what: &str, x: f64) -> String {
    if x.is_nan() {
        format!("{what} is nan (not a number)")
    } else {
        format!("{what} {} is out of range", crate::value::format_float(x))
    }
}

/// What is wrong with the values of `for i = FROM to TO [step STEP]`:
/// the first that is not a number (the step only when it is one).
pub fn for_range_error(from: &Value, to: &Value, step: &Value) -> String {
    let number = |v: &Value| matches!(v, Value::Int(_) | Value::Float(_));
    let (part, v) = if !number(from) {
        ("the start value (after `=`)", from)
    } else if !number(to) {
        ("the end value (after `to`)", to)
    } else {
        ("the step", step)
    };
    format!("`for` counts with numbers: {part} is {}", v.a_type_name())
}

/// Why a float `for` from `a` to `b` (not nan, in the step's direction) by
/// `st` could not end: a step too small to change the start, or more
/// rounds than its counter (a float, exact up to 2^53) can count.
pub fn for_float_error(a: f64, b: f64, st: f64) -> Option<String> {
    let f = crate::value::format_float;
    if a + st == a {
        return Some(format!(
            "`for` step {} is too small to change {}: the loop would never end",
            f(st),
            f(a)
        ));
    }
    let rounds = (b - a) / st;
    if rounds.is_nan() || rounds >= 9_007_199_254_740_992.0 {
        return Some(format!(
            "`for` from {} to {} by {} would count more than 2^53 rounds: the loop would never end",
            f(a),
            f(b),
            f(st)
        ));
    }
    None
}

#[cfg(test)]
mod tests {
    //! The operators against a reference computed independently: i128
    //! arithmetic for ints, Python's `divmod` for floats.

    use super::*;
    use BinOp::*;

    const ALL: [BinOp; 12] = [Add, Sub, Mul, Div, FloorDiv, Mod, Eq, Ne, Lt, Le, Gt, Ge];

    fn run(op: BinOp, l: Value, r: Value) -> Result<Value, String> {
        binary(op, l, r, Span::default()).map_err(|e| e.message)
    }

    fn ints() -> Vec<i64> {
        vec![
            0,
            1,
            -1,
            2,
            -2,
            3,
            -3,
            6,
            -6,
            7,
            -7,
            1 << 40,
            i64::MAX,
            i64::MIN,
            i64::MAX - 1,
            i64::MIN + 1,
        ]
    }

    /// What `a op b` is for ints, from i128 arithmetic: `//` and `%` round
    /// towards minus infinity (the remainder takes the divisor's sign).
    fn int_reference(op: BinOp, a: i64, b: i64) -> Result<Value, String> {
        let (x, y) = (i128::from(a), i128::from(b));
        let int = |v: i128, sym: &str| {
            i64::try_from(v)
                .map(Value::Int)
                .map_err(|_| format!("integer overflow in `{sym}`"))
        };
        let floor_div = |x: i128, y: i128| x.div_euclid(y) - i128::from(y < 0 && x.rem_euclid(y) != 0);
        Ok(match op {
            Add => int(x + y, "+")?,
            Sub => int(x - y, "-")?,
            Mul => int(x * y, "*")?,
            Div if y == 0 => return Err("division by zero".into()),
            Div => Value::Float(a as f64 / b as f64),
            FloorDiv if y == 0 => return Err("division by zero".into()),
            FloorDiv => int(floor_div(x, y), "//")?,
            Mod if y == 0 => return Err("modulo by zero".into()),
            // With an i128 remainder even i64::MIN % -1 is exact (0).
            Mod => Value::Int(i64::try_from(x - y * floor_div(x, y)).unwrap()),
            Eq => Value::Bool(x == y),
            Ne => Value::Bool(x != y),
            Lt => Value::Bool(x < y),
            Le => Value::Bool(x <= y),
            Gt => Value::Bool(x > y),
            Ge => Value::Bool(x >= y),
            And | Or => Value::Nil,
        })
    }

    fn same(a: &Result<Value, String>, b: &Result<Value, String>) -> bool {
        match (a, b) {
            (Ok(Value::Float(x)), Ok(Value::Float(y))) => x.to_bits() == y.to_bits(),
            (Ok(x), Ok(y)) => std::mem::discriminant(x) == std::mem::discriminant(y) && x.equals(y),
            (Err(x), Err(y)) => x == y,
            _ => false,
        }
    }

    #[test]
    fn int_operators_match_exact_arithmetic() {
        let mut wrong = Vec::new();
        for op in ALL {
            for &a in &ints() {
                for &b in &ints() {
                    let got = run(op, Value::Int(a), Value::Int(b));
                    let want = int_reference(op, a, b);
                    if !same(&got, &want) {
                        wrong.push(format!("{a} {} {b}: {got:?}, expected {want:?}", op.symbol()));
                    }
                }
            }
        }
        assert!(wrong.is_empty(), "{}", wrong.join("\n"));
    }

    /// The fast path gives what the general one does whenever it answers,
    /// and answers every case it exists for: `+ - *` without overflow, the
    /// comparisons, `//` and `%` by a divisor other than 0 (never `/`).
    #[test]
    fn the_int_fast_path_takes_its_cases_and_agrees() {
        for op in ALL {
            for &a in &ints() {
                for &b in &ints() {
                    let general = run(op, Value::Int(a), Value::Int(b));
                    let fast = int_fast(op, a, b);
                    let expected_fast = match op {
                        Div => false,
                        Add | Sub | Mul | FloorDiv => general.is_ok(),
                        Mod => b != 0 && a.checked_rem(b).is_some(),
                        _ => true,
                    };
                    assert_eq!(fast.is_some(), expected_fast, "{a} {} {b}: {fast:?}", op.symbol());
                    if let Some(s) = fast {
                        assert!(
                            same(&Ok(s.into()), &general),
                            "{a} {} {b}: {s:?} {general:?}",
                            op.symbol()
                        );
                    }
                }
            }
            assert_eq!(int_fast(And, 1, 2), None);
        }
    }

    /// Python's `divmod(a, b)` of these floats (the sign of a zero counts).
    const DIVMOD: [(f64, f64, f64, f64); 19] = [
        (7.5, 2.0, 3.0, 1.5),
        (-7.5, 2.0, -4.0, 0.5),
        (7.5, -2.0, -4.0, -0.5),
        (-7.5, -2.0, 3.0, -1.5),
        (6.0, 2.0, 3.0, 0.0),
        (6.0, -2.0, -3.0, -0.0),
        (-6.0, 2.0, -3.0, 0.0),
        (1.0, 0.1, 9.0, 0.09999999999999995),
        (0.3, 0.01, 29.0, 0.009999999999999983),
        (2.2, 0.7, 3.0, 0.10000000000000031),
        (0.7, -0.1, -7.0, -8.326672684688674e-17),
        (0.5, 2.0, 0.0, 0.5),
        (0.5, -2.0, -1.0, -1.5),
        (-0.5, 2.0, -1.0, 1.5),
        (0.0, -1.0, -0.0, -0.0),
        (-0.0, 1.0, -0.0, 0.0),
        (-0.0, -1.0, 0.0, -0.0),
        (0.0, 1.0, 0.0, 0.0),
        (5.0, 0.5, 10.0, 0.0),
    ];

    #[test]
    fn float_floor_division_and_modulo_are_pythons() {
        let bits = |v: Result<Value, String>| match v {
            Ok(Value::Float(x)) => x.to_bits(),
            other => panic!("{other:?}"),
        };
        for (a, b, q, m) in DIVMOD {
            assert_eq!(
                bits(run(FloorDiv, Value::Float(a), Value::Float(b))),
                q.to_bits(),
                "{a} // {b}"
            );
            assert_eq!(
                bits(run(Mod, Value::Float(a), Value::Float(b))),
                m.to_bits(),
                "{a} % {b}"
            );
        }
        // An int on either side is a float.
        assert_eq!(
            bits(run(FloorDiv, Value::Int(7), Value::Float(2.0))),
            3.0f64.to_bits()
        );
        assert_eq!(
            bits(run(Mod, Value::Float(-7.5), Value::Int(2))),
            0.5f64.to_bits()
        );
        for op in [Div, FloorDiv] {
            assert_eq!(
                run(op, Value::Float(1.0), Value::Float(0.0)),
                Err("division by zero".into())
            );
            assert_eq!(
                run(op, Value::Float(1.0), Value::Int(0)),
                Err("division by zero".into())
            );
        }
        assert_eq!(
            run(Mod, Value::Float(1.0), Value::Float(-0.0)),
            Err("modulo by zero".into())
        );
    }

    #[test]
    fn float_and_mixed_arithmetic() {
        let f = |op, l, r| match run(op, l, r) {
            Ok(Value::Float(x)) => x,
            other => panic!("{other:?}"),
        };
        assert_eq!(f(Add, Value::Float(1.5), Value::Float(0.25)), 1.75);
        assert_eq!(f(Sub, Value::Float(1.5), Value::Float(0.25)), 1.25);
        assert_eq!(f(Mul, Value::Float(1.5), Value::Float(0.25)), 0.375);
        assert_eq!(f(Div, Value::Float(1.5), Value::Float(0.25)), 6.0);
        assert_eq!(f(Add, Value::Int(2), Value::Float(0.5)), 2.5);
        assert_eq!(f(Sub, Value::Float(0.5), Value::Int(2)), -1.5);
        assert_eq!(f(Mul, Value::Int(3), Value::Float(0.5)), 1.5);
        assert_eq!(f(Div, Value::Int(3), Value::Int(4)), 0.75);
        assert_eq!(f(Div, Value::Int(-3), Value::Float(4.0)), -0.75);
    }

    #[test]
    fn comparisons_of_floats_mixed_numbers_strings_and_lists() {
        let b = |op, l, r| match run(op, l, r) {
            Ok(Value::Bool(x)) => x,
            other => panic!("{other:?}"),
        };
        let (lo, hi) = (Value::Float(1.5), Value::Float(2.5));
        let cases = [
            (lo.clone(), hi.clone()),
            (hi.clone(), lo.clone()),
            (lo.clone(), lo.clone()),
            (Value::Int(1), Value::Float(1.5)),
            (Value::Float(2.0), Value::Int(2)),
            (Value::str("abc"), Value::str("abd")),
            (Value::str("b"), Value::str("a")),
            (
                Value::list(vec![Value::Int(1), Value::Int(2)]),
                Value::list(vec![Value::Int(1), Value::Int(3)]),
            ),
        ];
        for (l, r) in cases {
            let ord = compare(&l, &r).unwrap();
            let label = format!("{} vs {}", l.repr(), r.repr());
            assert_eq!(b(Lt, l.clone(), r.clone()), ord.is_lt(), "{label}");
            assert_eq!(b(Le, l.clone(), r.clone()), ord.is_le(), "{label}");
            assert_eq!(b(Gt, l.clone(), r.clone()), ord.is_gt(), "{label}");
            assert_eq!(b(Ge, l.clone(), r.clone()), ord.is_ge(), "{label}");
            assert_eq!(b(Eq, l.clone(), r.clone()), ord.is_eq(), "{label}");
            assert_eq!(b(Ne, l.clone(), r.clone()), ord.is_ne(), "{label}");
        }
        // Equality needs no order: nan is unequal even to itself, and
        // values of different types are unequal.
        let nan = Value::Float(f64::NAN);
        assert!(!b(Eq, nan.clone(), nan.clone()) && b(Ne, nan.clone(), nan.clone()));
        assert!(!b(Eq, Value::str("1"), Value::Int(1)) && b(Ne, Value::str("1"), Value::Int(1)));
        assert!(b(Eq, Value::Nil, Value::Nil) && !b(Ne, Value::Nil, Value::Nil));
        for op in [Lt, Le, Gt, Ge] {
            let e = run(op, nan.clone(), Value::Float(1.0)).unwrap_err();
            assert!(e.starts_with("nan (not a number) has no order"), "{e}");
            let e = run(op, Value::str("a"), Value::Int(1)).unwrap_err();
            assert_eq!(e, "cannot compare string with int");
        }
    }

    #[test]
    fn strings_and_lists_join_and_other_types_are_refused() {
        let joined = run(Add, Value::str("ab"), Value::str("cd")).unwrap();
        assert_eq!(joined.display(), "abcd");
        let list = |items: &[i64]| Value::list(items.iter().map(|&n| Value::Int(n)).collect());
        let both = run(Add, list(&[1, 2]), list(&[3])).unwrap();
        assert!(both.equals(&list(&[1, 2, 3])), "{}", both.repr());
        let err = |op, l, r| binary(op, l, r, Span::default()).unwrap_err();
        // Joining text and a number hints at `str(x)`, either way round;
        // nothing else does.
        let e = err(Add, Value::str("n = "), Value::Int(1));
        assert_eq!(e.message, "cannot apply `+` to string and int");
        assert!(e.hint.as_deref().is_some_and(|h| h.contains("str(x)")));
        assert!(err(Add, Value::Int(1), Value::str("x")).hint.is_some());
        for (op, l, r) in [
            (Sub, Value::str("a"), Value::Int(1)),
            (Mul, Value::str("a"), Value::str("b")),
            (Add, Value::Nil, Value::Int(1)),
            (Add, list(&[1]), Value::Int(1)),
        ] {
            let e = err(op, l, r);
            assert!(e.message.starts_with("cannot apply"), "{}", e.message);
            assert_eq!(e.hint, None, "{}", e.message);
        }
    }

    #[test]
    fn negation() {
        let neg = |v| super::neg(v, Span::default()).map_err(|e| e.message);
        assert!(same(&neg(Value::Int(5)), &Ok(Value::Int(-5))));
        assert!(same(&neg(Value::Int(i64::MAX)), &Ok(Value::Int(-i64::MAX))));
        assert!(same(&neg(Value::Float(1.5)), &Ok(Value::Float(-1.5))));
        assert!(same(&neg(Value::Float(0.0)), &Ok(Value::Float(-0.0))));
        assert_eq!(neg(Value::Int(i64::MIN)).unwrap_err(), "integer overflow in `-`");
        assert_eq!(neg(Value::str("a")).unwrap_err(), "cannot negate a string");
    }

    /// A result stored into a register: in place when the kind is the
    /// same, replacing the value otherwise.
    #[test]
    fn a_scalar_is_stored_whatever_the_slot_held() {
        for s in [Scalar::Int(7), Scalar::Float(2.5), Scalar::Bool(true)] {
            for mut slot in [
                Value::Int(1),
                Value::Float(1.0),
                Value::Bool(false),
                Value::Nil,
                Value::str("x"),
            ] {
                s.put(&mut slot);
                assert!(
                    same(&Ok(slot.clone()), &Ok(Value::from(s))),
                    "{s:?} into {}",
                    slot.repr()
                );
            }
        }
        assert!(matches!(Value::from(Scalar::Int(3)), Value::Int(3)));
        assert!(matches!(Value::from(Scalar::Bool(false)), Value::Bool(false)));
        assert!(matches!(Value::from(Scalar::Float(0.5)), Value::Float(x) if x == 0.5));
    }

    #[test]
    fn why_values_have_no_order() {
        let nan = Value::Float(f64::NAN);
        assert!(order_error(&nan, &Value::Int(1)).starts_with("nan (not a number) has no order"));
        assert!(order_error(&Value::Int(1), &nan).starts_with("nan (not a number) has no order"));
        assert_eq!(
            order_error(&Value::Nil, &Value::Int(1)),
            "cannot compare nil with int"
        );
        let l = |items: Vec<Value>| Value::list(items);
        // Lists: the first pair of items that has no order, nested too.
        let a = l(vec![Value::Int(1), Value::str("x"), Value::Int(9)]);
        let b = l(vec![Value::Int(1), Value::Int(2), Value::Int(0)]);
        assert_eq!(
            order_error(&a, &b),
            "cannot compare list with list: they differ first at the items \"x\" and 2 (a string and an int have no order)"
        );
        let a = l(vec![l(vec![Value::Int(1), nan.clone()])]);
        let b = l(vec![l(vec![Value::Int(1), Value::Float(2.0)])]);
        assert!(
            order_error(&a, &b).ends_with("the items nan and 2.0 (nan has no order)"),
            "{}",
            order_error(&a, &b)
        );
        // An equal nested list is passed over to the pair after it.
        let a = l(vec![l(vec![Value::Int(1)]), Value::Nil]);
        let b = l(vec![l(vec![Value::Int(1)]), Value::Int(3)]);
        assert!(
            order_error(&a, &b).contains("the items nil and 3"),
            "{}",
            order_error(&a, &b)
        );
        // Long items are named by their type.
        let long = Value::str(&"y".repeat(40));
        let a = l(vec![long]);
        let b = l(vec![Value::Int(3)]);
        assert!(
            order_error(&a, &b).contains("the items string and 3"),
            "{}",
            order_error(&a, &b)
        );
        // Lists that order up to a pair of other lists that differ: no
        // pair to blame.
        let a = l(vec![l(vec![Value::Int(1)]), Value::Nil]);
        let b = l(vec![l(vec![Value::Int(2)]), Value::Nil]);
        assert_eq!(order_error(&a, &b), "cannot compare list with list");
    }

    #[test]
    fn why_a_motion_or_a_for_loop_cannot_run() {
        assert_eq!(
            motion_range_error("position", f64::NAN),
            "position is nan (not a number)"
        );
        assert_eq!(
            motion_range_error("position", 1e300),
            "position 1.0e300 is out of range"
        );
        let (i, s) = (Value::Int(1), Value::str("s"));
        assert_eq!(
            for_range_error(&s, &i, &i),
            "`for` counts with numbers: the start value (after `=`) is a string"
        );
        assert_eq!(
            for_range_error(&i, &Value::Bool(true), &s),
            "`for` counts with numbers: the end value (after `to`) is a bool"
        );
        assert_eq!(
            for_range_error(&i, &Value::Float(2.0), &s),
            "`for` counts with numbers: the step is a string"
        );
        assert_eq!(for_float_error(0.0, 1.0, 0.5), None);
        assert_eq!(for_float_error(1.0, 0.0, -0.25), None);
        let tiny = for_float_error(1e20, 2e20, 1.0).unwrap();
        assert!(tiny.contains("step 1.0 is too small to change"), "{tiny}");
        let many = for_float_error(0.0, 1e300, 1e-10).unwrap();
        assert!(many.contains("more than 2^53 rounds"), "{many}");
        // Exactly 2^53 rounds is too many; one fewer is not.
        let two53 = 9_007_199_254_740_992.0;
        assert!(for_float_error(0.0, two53, 1.0).is_some());
        assert_eq!(for_float_error(0.0, two53 - 1.0, 1.0), None);
        assert!(for_float_error(0.0, f64::NAN, 1.0).is_some());
    }
}
