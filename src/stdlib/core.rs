//! Builtins (docs/language.md): always in scope, shadowable by declarations.

use crate::value::Text;

use rand::RngExt as _;

use crate::host::Host;
use crate::native::Ctx;
use crate::native::{required, NativeDef};
use crate::native::{too_few, Flow};
use crate::source::Span;
use crate::value::error::{rt_err, RtError, RtResult};
use crate::value::{Key, Value};
use std::io::Write as _;
use std::task::Poll;

/// Longest list `range` builds (protects memory).
const MAX_RANGE: i64 = 50_000_000;

pub static BUILTINS: &[NativeDef] = &crate::native::table(
    0,
    [
        native!("print", 0, None, print),
        native!("len", 1, Some(1), len),
        native!("str", 1, Some(1), to_str),
        native!("int", 1, Some(1), to_int),
        native!("float", 1, Some(1), to_float),
        native!("abs", 1, Some(1), abs),
        native!("min", 1, None, min),
        native!("max", 1, None, max),
        native!("sqrt", 1, Some(1), sqrt),
        native!("floor", 1, Some(1), floor),
        native!("ceil", 1, Some(1), ceil),
        native!("round", 1, Some(1), round),
        native!("range", 1, Some(3), range),
        native!("push", 2, Some(2), push),
        native!("pop", 1, Some(1), pop),
        native!("keys", 1, Some(1), keys),
        native!("values", 1, Some(1), values),
        native!("has", 2, Some(2), has),
        native!("remove", 2, Some(2), remove),
        native!("type", 1, Some(1), type_of),
        native!("assert", 1, Some(2), assert),
        native!("error", 1, Some(1), error),
        native!("random", 2, Some(2), random),
        native!("time", 0, Some(0), time),
        native!("pos", 1, Some(1), pos),
        native!("prop", 2, Some(2), prop),
        native!("sensor", 1, Some(1), sensor),
        native!(flow "synchronize", 1, Some(2), synchronize),
        native!("winsock", 0, Some(1), winsock),
        native!(flow "start", 3, Some(4), start),
        native!("args", 0, Some(0), args_of),
        native!("sort", 1, Some(1), sort),
        native!("join", 2, Some(2), join),
        native!("split", 2, Some(2), split),
    ],
);

fn type_err<T>(f: &str, expected: &str, got: &Value, span: Span) -> RtResult<T> {
    rt_err(format!("`{f}` expects {expected}, not {}", got.type_name()), span)
}

fn int_arg(f: &str, v: &Value, span: Span) -> RtResult<i64> {
    match v {
        Value::Int(n) => Ok(*n),
        other => type_err(f, "an int", other, span),
    }
}

fn num_arg(f: &str, v: &Value, span: Span) -> RtResult<f64> {
    match v {
        Value::Int(n) => Ok(*n as f64),
        Value::Float(x) => Ok(*x),
        other => type_err(f, "a number", other, span),
    }
}

fn print(cx: &mut Ctx<'_>, args: &[Value], span: Span) -> RtResult<Value> {
    let it = cx.host();
    let mut line = String::new();
    for (i, a) in args.iter().enumerate() {
        if i > 0 {
            line.push(' ');
        }
        let part = a.display();
        crate::limits::check_concat_str(line.len(), part.len(), span)?;
        line.push_str(&part);
    }
    line.push('\n');
    it.out
        .write_all(line.as_bytes())
        .map_err(|e| Box::new(RtError::new(format!("cannot write output: {e}"), span)))?;
    Ok(Value::Nil)
}

fn len(cx: &mut Ctx<'_>, args: &[Value], span: Span) -> RtResult<Value> {
    let [v] = required::<1>("len", args, span)?;
    let n = match v {
        Value::Str(s) => s.char_count(),
        Value::List(l) => l.borrow().len(),
        Value::Map(m) => m.borrow().len(),
        other => return type_err("len", "a string, list or map", other, cx.arg_span(0)),
    };
    Ok(Value::Int(n as i64))
}

fn to_str(_: &mut Ctx<'_>, args: &[Value], span: Span) -> RtResult<Value> {
    let [v] = required::<1>("str", args, span)?;
    Ok(match v {
        Value::Str(s) => Value::Str(s.clone()),
        // The usual case, straight into the string (no text built first).
        Value::Int(n) => {
            let mut digits = itoa::Buffer::new();
            let text = digits.format(*n);
            crate::limits::check_str(text.len(), span)?;
            Value::str(text)
        }
        other => {
            let text = other.display();
            crate::limits::check_str(text.len(), span)?;
            Value::str(&text)
        }
    })
}

/// A whole float as an int: every float from -2^63 (the smallest int,
/// exactly a float) up to, not including, 2^63 fits.
fn float_to_int(x: f64, f: &str, span: Span) -> RtResult<i64> {
    const TWO_63: f64 = 9_223_372_036_854_775_808.0;
    if (-TWO_63..TWO_63).contains(&x) {
        Ok(x as i64)
    } else {
        rt_err(
            format!("`{f}`: {} does not fit in an int", crate::value::format_float(x)),
            span,
        )
    }
}

fn to_int(cx: &mut Ctx<'_>, args: &[Value], call: Span) -> RtResult<Value> {
    let [v] = required::<1>("int", args, call)?;
    let span = cx.arg_span(0);
    Ok(Value::Int(match v {
        Value::Int(n) => *n,
        Value::Float(x) => float_to_int(x.trunc(), "int", span)?,
        Value::Bool(b) => *b as i64,
        Value::Str(s) => match s.trim().parse::<i64>() {
            Ok(n) => n,
            Err(e) if matches!(e.kind(), std::num::IntErrorKind::PosOverflow | std::num::IntErrorKind::NegOverflow) => {
                return rt_err(
                    format!("`int`: \"{}\" is too large for an int (ints range from -9223372036854775808 to 9223372036854775807)", s.trim()),
                    span,
                )
            }
            Err(_) => return rt_err(format!("`int`: \"{s}\" is not an integer"), span),
        },
        other => return type_err("int", "a number, a bool or a string", other, span),
    }))
}

fn to_float(cx: &mut Ctx<'_>, args: &[Value], call: Span) -> RtResult<Value> {
    let [v] = required::<1>("float", args, call)?;
    let span = cx.arg_span(0);
    Ok(Value::Float(match v {
        Value::Int(n) => *n as f64,
        Value::Float(x) => *x,
        // Like `int(true)`: 1.0 and 0.0.
        Value::Bool(b) => f64::from(u8::from(*b)),
        Value::Str(s) => match s.trim().parse::<f64>() {
            Ok(x) => x,
            Err(_) => return rt_err(format!("`float`: \"{s}\" is not a number"), span),
        },
        other => return type_err("float", "a number, a bool or a string", other, span),
    }))
}

fn abs(cx: &mut Ctx<'_>, args: &[Value], call: Span) -> RtResult<Value> {
    let [v] = required::<1>("abs", args, call)?;
    let span = cx.arg_span(0);
    match v {
        Value::Int(n) => match n.checked_abs() {
            Some(m) => Ok(Value::Int(m)),
            None => rt_err("integer overflow in `abs`", span),
        },
        Value::Float(x) => Ok(Value::Float(x.abs())),
        other => type_err("abs", "a number", other, span),
    }
}

fn extreme(cx: &Ctx<'_>, f: &str, args: &[Value], span: Span, want: std::cmp::Ordering) -> RtResult<Value> {
    let (items, one_list): (Vec<Value>, bool) = match args {
        [Value::List(l)] => (l.borrow().clone(), true),
        _ => (args.to_vec(), false),
    };
    // The argument at fault: the list, or the value itself.
    let at = |i: usize| cx.arg_span(if one_list { 0 } else { i });
    let mut best: Option<Value> = None;
    for (i, v) in items.into_iter().enumerate() {
        if !matches!(v, Value::Int(_) | Value::Float(_) | Value::Str(_)) {
            return type_err(f, "numbers or strings", &v, at(i));
        }
        if matches!(v, Value::Float(x) if x.is_nan()) {
            return rt_err(
                format!("`{f}`: {}", crate::value::ops::order_error(&v, &v)),
                at(i),
            );
        }
        best = match best {
            None => Some(v),
            Some(b) => match crate::value::ops::compare(&v, &b) {
                Some(o) if o == want => Some(v),
                Some(_) => Some(b),
                None => {
                    return rt_err(
                        format!("`{f}`: {}", crate::value::ops::order_error(&v, &b)),
                        at(i),
                    )
                }
            },
        };
    }
    best.ok_or_else(|| Box::new(RtError::new(format!("`{f}` of an empty list"), span)))
}

fn min(cx: &mut Ctx<'_>, args: &[Value], span: Span) -> RtResult<Value> {
    extreme(cx, "min", args, span, std::cmp::Ordering::Less)
}

fn max(cx: &mut Ctx<'_>, args: &[Value], span: Span) -> RtResult<Value> {
    extreme(cx, "max", args, span, std::cmp::Ordering::Greater)
}

fn sqrt(cx: &mut Ctx<'_>, args: &[Value], call: Span) -> RtResult<Value> {
    let [v] = required::<1>("sqrt", args, call)?;
    let span = cx.arg_span(0);
    let x = num_arg("sqrt", v, span)?;
    if x < 0.0 {
        return rt_err(format!("`sqrt` of a negative number ({})", v.repr()), span);
    }
    Ok(Value::Float(x.sqrt()))
}

fn rounding(cx: &Ctx<'_>, f: &str, args: &[Value], call: Span, op: fn(f64) -> f64) -> RtResult<Value> {
    let [v] = required::<1>(f, args, call)?;
    let span = cx.arg_span(0);
    match v {
        Value::Int(n) => Ok(Value::Int(*n)),
        Value::Float(x) => Ok(Value::Int(float_to_int(op(*x), f, span)?)),
        other => type_err(f, "a number", other, span),
    }
}

fn floor(cx: &mut Ctx<'_>, args: &[Value], call: Span) -> RtResult<Value> {
    rounding(cx, "floor", args, call, f64::floor)
}

fn ceil(cx: &mut Ctx<'_>, args: &[Value], call: Span) -> RtResult<Value> {
    rounding(cx, "ceil", args, call, f64::ceil)
}

fn round(cx: &mut Ctx<'_>, args: &[Value], call: Span) -> RtResult<Value> {
    // f64::round rounds halves away from zero.
    rounding(cx, "round", args, call, f64::round)
}

fn range(cx: &mut Ctx<'_>, args: &[Value], span: Span) -> RtResult<Value> {
    let int = |i: usize, v: &Value| int_arg("range", v, cx.arg_span(i));
    let (a, b, step) = match args {
        [] => return Err(too_few("range", 1, 0, span)),
        [b] => (0, int(0, b)?, 1),
        [a, b] => (int(0, a)?, int(1, b)?, 1),
        [a, b, step, ..] => (int(0, a)?, int(1, b)?, int(2, step)?),
    };
    if step == 0 {
        return rt_err("`range` step is 0", cx.arg_span(2));
    }
    let count = if step > 0 {
        (b as i128 - a as i128).max(0) as u128 / step as u128
            + u128::from(!((b as i128 - a as i128).max(0) as u128).is_multiple_of(step as u128))
    } else {
        let d = (a as i128 - b as i128).max(0) as u128;
        let s = (-(step as i128)) as u128;
        d / s + u128::from(!d.is_multiple_of(s))
    };
    if count > MAX_RANGE as u128 {
        return rt_err(
            format!("`range` would make {count} items; the limit is {MAX_RANGE}"),
            span,
        );
    }
    crate::limits::check_items(count as usize, 16, "list", span)?;
    let mut out = Vec::with_capacity(count as usize);
    let mut i = a;
    for _ in 0..count {
        out.push(Value::Int(i));
        i = i.wrapping_add(step);
    }
    Ok(Value::list(out))
}

fn push(cx: &mut Ctx<'_>, args: &[Value], call: Span) -> RtResult<Value> {
    let [target, item] = required::<2>("push", args, call)?;
    let span = cx.arg_span(0);
    match target {
        Value::List(list) => {
            crate::limits::check_grow(list.borrow().len(), "list", span)?;
            list.borrow_mut().push(item.clone());
            Ok(Value::Nil)
        }
        other => type_err("push", "a list", other, span),
    }
}

fn pop(cx: &mut Ctx<'_>, args: &[Value], call: Span) -> RtResult<Value> {
    let [v] = required::<1>("pop", args, call)?;
    let span = cx.arg_span(0);
    match v {
        Value::List(l) => l
            .borrow_mut()
            .pop()
            .ok_or_else(|| Box::new(RtError::new("`pop` from an empty list", span))),
        other => type_err("pop", "a list", other, span),
    }
}

fn keys(cx: &mut Ctx<'_>, args: &[Value], call: Span) -> RtResult<Value> {
    let [v] = required::<1>("keys", args, call)?;
    let span = cx.arg_span(0);
    match v {
        Value::Map(m) => Ok(Value::list(m.borrow().keys().map(Key::to_value).collect())),
        other => type_err("keys", "a map", other, span),
    }
}

fn values(cx: &mut Ctx<'_>, args: &[Value], call: Span) -> RtResult<Value> {
    let [v] = required::<1>("values", args, call)?;
    let span = cx.arg_span(0);
    match v {
        Value::Map(m) => Ok(Value::list(m.borrow().values().cloned().collect())),
        other => type_err("values", "a map", other, span),
    }
}

fn has(cx: &mut Ctx<'_>, args: &[Value], span: Span) -> RtResult<Value> {
    let [haystack, needle] = required::<2>("has", args, span)?;
    Ok(Value::Bool(match haystack {
        Value::Map(m) => Key::from_value(needle).is_some_and(|k| m.borrow().contains_key(&k)),
        Value::List(l) => l.borrow().iter().any(|v| v.equals(needle)),
        Value::Str(s) => match needle {
            Value::Str(sub) => s.contains(&**sub),
            other => return type_err("has", "a string to look for in a string", other, cx.arg_span(1)),
        },
        other => return type_err("has", "a map, a list or a string", other, cx.arg_span(0)),
    }))
}

/// `remove(map, key)`: takes the key out of the map (the others keep their
/// order) and returns its value; a key the map does not have is an error,
/// as reading it is.
fn remove(cx: &mut Ctx<'_>, args: &[Value], span: Span) -> RtResult<Value> {
    let [map, key] = required::<2>("remove", args, span)?;
    let Value::Map(m) = map else {
        return type_err("remove", "a map", map, cx.arg_span(0));
    };
    let Some(k) = Key::from_value(key) else {
        return type_err(
            "remove",
            "a key (a string, an int or a bool)",
            key,
            cx.arg_span(1),
        );
    };
    let removed = m.borrow_mut().shift_remove(&k);
    removed.ok_or_else(|| {
        Box::new(RtError::new(
            format!("key {} is not in the map", key.repr()),
            cx.arg_span(1),
        ))
    })
}

fn type_of(_: &mut Ctx<'_>, args: &[Value], span: Span) -> RtResult<Value> {
    let [v] = required::<1>("type", args, span)?;
    Ok(Value::str(v.type_name()))
}

fn assert(_: &mut Ctx<'_>, args: &[Value], span: Span) -> RtResult<Value> {
    let [cond] = required::<1>("assert", args, span)?;
    if cond.truthy() {
        return Ok(Value::Nil);
    }
    let msg = match args.get(1) {
        Some(m) => format!("assertion failed: {}", m.display()),
        None => "assertion failed".to_string(),
    };
    rt_err(msg, span)
}

fn error(_: &mut Ctx<'_>, args: &[Value], span: Span) -> RtResult<Value> {
    let [message] = required::<1>("error", args, span)?;
    rt_err(message.display(), span)
}

/// A uniform integer in `lo..=hi` from the program's seeded generator
/// (`rand`'s uniform sampling over ChaCha8).
pub fn uniform(it: &mut Host, lo: i64, hi: i64) -> i64 {
    it.rng.random_range(lo..=hi)
}

fn random(cx: &mut Ctx<'_>, args: &[Value], span: Span) -> RtResult<Value> {
    let [a, b] = required::<2>("random", args, span)?;
    let a = int_arg("random", a, cx.arg_span(0))?;
    let b = int_arg("random", b, cx.arg_span(1))?;
    let it = cx.host();
    if a > b {
        return rt_err(
            format!("`random({a}, {b})`: the first bound is above the second"),
            span,
        );
    }
    Ok(Value::Int(uniform(it, a, b)))
}

fn time(cx: &mut Ctx<'_>, _: &[Value], span: Span) -> RtResult<Value> {
    let it = cx.host();
    it.robot
        .read_clock()
        .map(Value::Int)
        .map_err(|s| crate::native::of_stop(it, s, span))
}

fn pos(cx: &mut Ctx<'_>, args: &[Value], call: Span) -> RtResult<Value> {
    let [n] = required::<1>("pos", args, call)?;
    let span = cx.arg_span(0);
    let n = int_arg("pos", n, span)?;
    let it = cx.host();
    it.robot
        .pos(n)
        .map(Value::Int)
        .map_err(|s| crate::native::of_stop(it, s, span))
}

fn prop(cx: &mut Ctx<'_>, args: &[Value], span: Span) -> RtResult<Value> {
    let [n, name] = required::<2>("prop", args, span)?;
    let (servo_at, name_at) = (cx.arg_span(0), cx.arg_span(1));
    let n = int_arg("prop", n, servo_at)?;
    let name = match name {
        Value::Str(s) => s.clone(),
        other => return type_err("prop", "a property name string (\"maxspd\")", other, name_at),
    };
    let it = cx.host();
    // A servo the pod does not have is the servo's fault, anything else
    // (an unknown property) the name's.
    if let Err(s) = it.robot.pos(n) {
        return Err(crate::native::of_stop(it, s, servo_at));
    }
    it.robot
        .prop(n, &name)
        .map(Value::Int)
        .map_err(|s| crate::native::of_stop(it, s, name_at))
}

fn sensor(cx: &mut Ctx<'_>, args: &[Value], call: Span) -> RtResult<Value> {
    let [n] = required::<1>("sensor", args, call)?;
    let span = cx.arg_span(0);
    let n = int_arg("sensor", n, span)?;
    let it = cx.host();
    it.robot
        .sensor(n)
        .map(Value::Int)
        .map_err(|s| crate::native::of_stop(it, s, span))
}

/// A `synchronize(ms)` whose time has been counted, run again after the
/// program was suspended for it (a robot of a virtual-time scenario).
struct Slept;

fn synchronize(cx: &mut Ctx<'_>, args: &[Value], span: Span) -> RtResult<Flow> {
    let first = cx.arg_span(0);
    if args.len() == 2 {
        return super::msg::synchronize_robot(cx, args, span);
    }
    if cx.resume::<Slept>().is_some() {
        let it = cx.host();
        if it.interrupted() {
            // A halt, Ctrl-C or the time limit cut the wait short.
            return Err(crate::native::stopped_in(it, span));
        }
        super::msg::time_passed(it, span)?;
        return Ok(Flow::Value(Value::Nil));
    }
    let [ms] = required::<1>("synchronize", args, span)?;
    let it = cx.host();
    let ms = match ms {
        Value::Int(n) => *n,
        Value::Float(x) if x.is_finite() => x.round() as i64,
        other => return type_err("synchronize", "a time in ms", other, first),
    };
    if ms < 0 {
        return rt_err(
            format!("`synchronize({ms})`: the time must be 0 or more ms"),
            first,
        );
    }
    match it.robot.sleep_ms(ms) {
        Err(s) => return Err(crate::native::of_stop(it, s, span)),
        // The time passes while the program is suspended.
        Ok(Poll::Pending) => {
            cx.keep(Slept);
            return Ok(Flow::Pause);
        }
        Ok(Poll::Ready(())) => {}
    }
    super::msg::time_passed(it, span)?;
    Ok(Flow::Value(Value::Nil))
}

fn winsock(cx: &mut Ctx<'_>, args: &[Value], span: Span) -> RtResult<Value> {
    super::msg::winsock(cx, args, span)
}

fn start(cx: &mut Ctx<'_>, args: &[Value], span: Span) -> RtResult<Flow> {
    super::msg::start(cx, args, span)
}

fn sort(cx: &mut Ctx<'_>, args: &[Value], call: Span) -> RtResult<Value> {
    let [v] = required::<1>("sort", args, call)?;
    let span = cx.arg_span(0);
    let Value::List(l) = v else {
        return type_err("sort", "a list", v, span);
    };
    let mut items = l.borrow().clone();
    let mut failed: Option<String> = None;
    items.sort_by(|a, b| {
        crate::value::ops::compare(a, b).unwrap_or_else(|| {
            failed.get_or_insert_with(|| crate::value::ops::order_error(a, b));
            std::cmp::Ordering::Equal
        })
    });
    if let Some(why) = failed {
        return rt_err(
            format!("`sort`: the list holds values that cannot be ordered: {why}"),
            span,
        );
    }
    Ok(Value::list(items))
}

fn join(cx: &mut Ctx<'_>, args: &[Value], span: Span) -> RtResult<Value> {
    let [list, sep] = required::<2>("join", args, span)?;
    let (Value::List(l), Value::Str(sep)) = (list, sep) else {
        let bad = usize::from(matches!(list, Value::List(_)));
        return rt_err("`join` expects a list and a separator string", cx.arg_span(bad));
    };
    let mut out = String::new();
    for (i, v) in l.borrow().iter().enumerate() {
        let part = v.display();
        let sep = if i > 0 { &**sep } else { "" };
        crate::limits::check_concat_str(out.len(), sep.len().saturating_add(part.len()), span)?;
        out.push_str(sep);
        out.push_str(&part);
    }
    Ok(Value::Str(Text::from(out)))
}

fn split(cx: &mut Ctx<'_>, args: &[Value], span: Span) -> RtResult<Value> {
    let [text, sep] = required::<2>("split", args, span)?;
    let (Value::Str(s), Value::Str(sep)) = (text, sep) else {
        let bad = usize::from(matches!(text, Value::Str(_)));
        return rt_err(
            "`split` expects a string and a separator string",
            cx.arg_span(bad),
        );
    };
    if sep.is_empty() {
        return rt_err("`split`: the separator is empty", cx.arg_span(1));
    }
    // A one-character separator (the usual case) is found with `memchr`,
    // a longer one with the general substring search.
    let mut one = sep.chars();
    let parts: Vec<Value> = match (one.next(), one.next()) {
        (Some(c), None) => {
            crate::limits::check_items(s.matches(c).count().saturating_add(1), 64, "list", span)?;
            s.split(c).map(Value::str).collect()
        }
        _ => {
            crate::limits::check_items(s.matches(&**sep).count().saturating_add(1), 64, "list", span)?;
            s.split(&**sep).map(Value::str).collect()
        }
    };
    Ok(Value::list(parts))
}

fn args_of(cx: &mut Ctx<'_>, _: &[Value], _: Span) -> RtResult<Value> {
    let it = cx.host();
    Ok(Value::list(it.args.iter().map(|a| Value::str(a)).collect()))
}

#[cfg(test)]
mod tests {
    use super::float_to_int;
    use crate::source::{FileId, Span};

    #[test]
    fn floats_from_the_smallest_int_up_to_2_63_fit() {
        let span = Span::new(FileId(0), 0, 0);
        let fits = |x: f64| float_to_int(x, "int", span).ok();
        assert_eq!(fits(-9_223_372_036_854_775_808.0), Some(i64::MIN));
        assert_eq!(fits(9_223_372_036_854_774_784.0), Some(i64::MAX - 1023));
        assert_eq!(fits(9.2e18), Some(9_200_000_000_000_000_000));
        assert_eq!(fits(9_223_372_036_854_775_808.0), None);
        assert_eq!(fits(-9_223_372_036_854_777_856.0), None);
        assert_eq!(fits(f64::NAN), None);
        assert_eq!(fits(f64::NEG_INFINITY), None);
    }

    /// `str` of an int and an int printed (both written with `itoa`)
    /// agree with Rust's own decimal form, at the ends of the range too,
    /// and `str` of an int is a string (its length is its digits').
    #[test]
    fn ints_become_their_decimal_digits() {
        let ints = [0, 7, -7, 10, -10, 99_999, i64::MAX, i64::MIN, i64::MIN + 1];
        let mut text = String::new();
        let mut want = String::new();
        for n in ints {
            // i64::MIN has no literal: it is built.
            let e = if n == i64::MIN {
                format!("({} - 1)", i64::MIN + 1)
            } else {
                format!("({n})")
            };
            text.push_str(&format!("print(str{e}, len(str{e}), {e}, [{e}])\n"));
            want.push_str(&format!("{n} {} {n} [{n}]\n", n.to_string().len()));
        }
        let (code, out, err) = crate::run::run_captured("ints.rsx", text);
        assert_eq!(code, 0, "{err}");
        assert_eq!(out, want);
    }
}
