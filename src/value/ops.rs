//! Arithmetic and comparison (docs/language.md, "Operators"): checked 64-bit ints, `/` is
//! float division, `//` floor division, `%` floor modulo (the sign of the
//! divisor, as in Python), `+` also joins strings and lists.

use crate::value::Text;
use std::cmp::Ordering;

use super::error::{rt_err, RtError, RtResult};
use super::order::Unordered;
use super::Value;
use crate::ast::BinOp;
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
