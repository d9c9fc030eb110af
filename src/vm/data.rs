//! The operations on values that the dispatch loop calls out of line:
//! indexing and fields of lists, maps and strings, literals, the set-up
//! and steps of `for` loops, and the error of calling what is not a
//! function.

use crate::value::error::{rt_err, RtError, RtResult};
use crate::value::{Key, Value};

#[cold]
pub(super) fn not_callable(v: &Value, span: crate::source::Span) -> Box<RtError> {
    Box::new(RtError::new(
        format!("cannot call {}: it is not a function", v.a_type_name()),
        span,
    ))
}

/// A macro's repeat count: an int, or a float rounded.
pub(super) fn repeat_count(v: &Value, span: crate::source::Span) -> RtResult<i64> {
    match v {
        Value::Int(n) => Ok(*n),
        Value::Float(x) if x.is_finite() => Ok(x.round() as i64),
        other => rt_err(
            format!(
                "a macro's repeat count must be a number, not {}",
                other.type_name()
            ),
            span,
        ),
    }
}

/// Sets up a numeric `for` in `r` (counter, limit, step, start, value):
/// false when the loop runs no times.
pub(super) fn for_prep(r: &mut [Value], span: crate::source::Span) -> RtResult<bool> {
    let (from, to, step) = (r[0].clone(), r[1].clone(), r[2].clone());
    match (&from, &to, &step) {
        (Value::Int(a), Value::Int(b), Value::Int(st)) => {
            if *st == 0 {
                return rt_err("`for` step is 0: the loop would never end", span);
            }
            if (*st > 0 && a > b) || (*st < 0 && a < b) {
                return Ok(false);
            }
            r[4] = Value::Int(*a);
            Ok(true)
        }
        _ => {
            let num = |v: &Value| match v {
                Value::Int(n) => Some(*n as f64),
                Value::Float(x) => Some(*x),
                _ => None,
            };
            let (Some(a), Some(b), Some(st)) = (num(&from), num(&to), num(&step)) else {
                return rt_err(crate::value::ops::for_range_error(&from, &to, &step), span);
            };
            if st == 0.0 || !st.is_finite() {
                return rt_err("`for` step must be a non-zero number", span);
            }
            if a.is_nan() || b.is_nan() {
                let part = if a.is_nan() { "start" } else { "end" };
                return rt_err(
                    format!("`for` {part} value is nan: the loop could never end"),
                    span,
                );
            }
            if (st > 0.0 && a > b) || (st < 0.0 && a < b) {
                return Ok(false);
            }
            if let Some(why) = crate::value::ops::for_float_error(a, b, st) {
                return rt_err(why, span);
            }
            // Float mode: the counter counts steps, the value is
            // start + k * step (no drift from repeated addition).
            r[0] = Value::Float(0.0);
            r[1] = Value::Float(b);
            r[2] = Value::Float(st);
            r[3] = Value::Float(a);
            r[4] = Value::Float(a);
            Ok(true)
        }
    }
}

/// Steps a numeric `for`: the next value, or `None` when it is done.
#[inline]
pub(super) fn for_step(r: &mut [Value]) -> Option<Value> {
    match (&r[0], &r[1], &r[2]) {
        (Value::Int(i), Value::Int(end), Value::Int(st)) => {
            let next = i.checked_add(*st)?;
            if (*st > 0 && next > *end) || (*st < 0 && next < *end) {
                return None;
            }
            Value::put(&mut r[0], Value::Int(next));
            Some(Value::Int(next))
        }
        (Value::Float(k), Value::Float(end), Value::Float(st)) => {
            let (k, end, st) = (*k + 1.0, *end, *st);
            let a = match r[3] {
                Value::Float(a) => a,
                _ => return None,
            };
            let x = a + k * st;
            if (st > 0.0 && x > end) || (st < 0.0 && x < end) {
                return None;
            }
            r[0] = Value::Float(k);
            Some(Value::Float(x))
        }
        _ => None,
    }
}

/// The items `for x in v` walks: a snapshot, so the body may change `v`.
pub(super) fn snapshot(v: &Value, span: crate::source::Span) -> RtResult<Vec<Value>> {
    Ok(match v {
        Value::List(l) => l.borrow().clone(),
        Value::Map(m) => m.borrow().keys().map(|k| k.to_value()).collect(),
        Value::Str(s) => {
            crate::limits::check_items(s.len(), 64, "list of characters", span)?;
            s.chars()
                .map(|c| Value::str(c.encode_utf8(&mut [0; 4])))
                .collect()
        }
        other => {
            return rt_err(
                format!(
                    "cannot loop over {}: `for ... in` takes a list, a map or a string",
                    other.a_type_name()
                ),
                span,
            )
        }
    })
}

/// A map from key/value pairs in consecutive registers.
pub(super) fn build_map(regs: &mut [Value], span: crate::source::Span) -> RtResult<crate::value::MapData> {
    let mut m = crate::value::MapData::with_capacity_and_hasher(regs.len() / 2, Default::default());
    for pair in regs.chunks_mut(2) {
        let [k, v] = pair else { continue };
        let Some(key) = Key::from_value(k) else {
            return rt_err(
                format!(
                    "a map key must be a string, an int or a bool, not {}",
                    k.type_name()
                ),
                span,
            );
        };
        m.insert(key, std::mem::take(v));
    }
    Ok(m)
}

/// `a[i]` on lists, maps and strings.
pub(crate) fn index(o: &Value, i: &Value, span: crate::source::Span) -> RtResult<Value> {
    match o {
        Value::List(l) => {
            let l = l.borrow();
            let idx = list_index(i, l.len(), "list", span)?;
            Ok(l.get(idx).cloned().unwrap_or_default())
        }
        Value::Map(m) => {
            let Some(k) = Key::from_value(i) else {
                return rt_err(
                    format!(
                        "a map key must be a string, an int or a bool, not {}",
                        i.type_name()
                    ),
                    span,
                );
            };
            match m.borrow().get(&k) {
                Some(v) => Ok(v.clone()),
                None => Err(Box::new(
                    RtError::new(format!("key {} is not in the map", k.to_value().repr()), span)
                        .with_hint("check with `has(m, k)` first"),
                )),
            }
        }
        Value::Str(s) => {
            let n = s.char_count();
            let idx = list_index(i, n, "string", span)?;
            let c = s.char_at(idx).unwrap_or(' ');
            Ok(Value::str(c.encode_utf8(&mut [0; 4])))
        }
        other => rt_err(format!("cannot index into {}", other.a_type_name()), span),
    }
}

pub(super) fn set_index(o: &Value, i: Value, v: Value, span: crate::source::Span) -> RtResult<()> {
    match o {
        Value::List(l) => {
            let mut l = l.borrow_mut();
            let idx = list_index(&i, l.len(), "list", span)?;
            if let Some(slot) = l.get_mut(idx) {
                *slot = v;
            }
            Ok(())
        }
        Value::Map(m) => {
            let Some(k) = Key::from_value(&i) else {
                return rt_err(
                    format!(
                        "a map key must be a string, an int or a bool, not {}",
                        i.type_name()
                    ),
                    span,
                );
            };
            crate::limits::check_grow(m.borrow().len(), "map", span)?;
            m.borrow_mut().insert(k, v);
            Ok(())
        }
        Value::Str(_) => rt_err("strings cannot be changed in place", span),
        other => rt_err(format!("cannot index into {}", other.a_type_name()), span),
    }
}

pub(super) fn field(o: &Value, name: &crate::value::Text, span: crate::source::Span) -> RtResult<Value> {
    match o {
        Value::Map(m) => match m.borrow().get(&Key::Str(name.clone())) {
            Some(v) => Ok(v.clone()),
            None => Err(Box::new(
                RtError::new(format!("the map has no field `{name}`"), span)
                    .with_hint(format!("check with `has(m, \"{name}\")` first")),
            )),
        },
        other => rt_err(
            format!(
                "cannot read field `{name}` of {}: only maps have fields",
                other.a_type_name()
            ),
            span,
        ),
    }
}

/// An index into a list or string (`what`; negative counts from the end)
/// checked against `len`.
pub(crate) fn list_index(i: &Value, len: usize, what: &str, span: crate::source::Span) -> RtResult<usize> {
    let Value::Int(n) = i else {
        return rt_err(
            format!("a {what} index must be an int, not {}", i.type_name()),
            span,
        );
    };
    let n = *n;
    let idx = if n < 0 {
        (len as i64).checked_add(n)
    } else {
        Some(n)
    };
    match idx {
        Some(k) if k >= 0 && (k as usize) < len => Ok(k as usize),
        _ => Err(Box::new(
            RtError::new(
                format!("index {n} is out of range for a {what} of length {len}"),
                span,
            )
            .with_hint(format!("{what}s are indexed from 0; -1 is the last item")),
        )),
    }
}
