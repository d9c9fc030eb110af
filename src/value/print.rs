//! How values print (`print`, `str`, `join`, the REPL, messages).
//!
//! Strings print raw at the top level and quoted inside lists and maps,
//! floats always with a decimal point. Lists and maps print in full at any
//! depth: the printer keeps an explicit stack of the containers it is
//! inside, so nothing recurses on the Rust stack. Only a real cycle is cut:
//! a list or map met again inside itself prints as `[...]` or `{...}`.
//! The text stops growing past the longest string (whoever keeps it
//! refuses it). Shared parts are printed once and copied after that.
//!
//! Uses only the value types of this module.

use std::collections::{HashMap, HashSet};
use std::fmt::Write as _;
use std::rc::Rc;

use foldhash::fast::FixedState;

use super::{List, Map, Value};

/// Shared containers open at the same time before their identities go
/// into a set (the outer ones are searched directly).
const SCANNED: usize = 64;

/// A list or map being printed, and how many of its items are done.
enum Open {
    List(List, usize),
    Map(Map, usize),
}

impl Open {
    /// Whether the container has an owner besides the item it was reached
    /// through and this frame. Only such a one can be met again while it
    /// is open (a cycle passes a container owned twice where it is
    /// entered), so the others stay out of the set.
    fn shared(&self) -> bool {
        match self {
            Open::List(l, _) => Rc::strong_count(l) > 2,
            Open::Map(m, _) => Rc::strong_count(m) > 2,
        }
    }

    fn id(&self) -> usize {
        match self {
            Open::List(l, _) => Rc::as_ptr(l) as usize,
            Open::Map(m, _) => Rc::as_ptr(m) as usize,
        }
    }

    /// Writes the next items up to one that is a list or map (returned, to
    /// be opened) or to the end of this container (`None`, its closing
    /// bracket written).
    fn next(&mut self, out: &mut String) -> Option<Open> {
        match self {
            Open::List(l, i) => {
                let Ok(items) = l.try_borrow() else {
                    out.push(']');
                    return None;
                };
                while let Some(v) = items.get(*i) {
                    if too_long(out) {
                        return None;
                    }
                    if *i > 0 {
                        out.push_str(", ");
                    }
                    *i += 1;
                    if let Some(c) = write_scalar(out, v, true) {
                        return Some(c);
                    }
                }
                out.push(']');
                None
            }
            Open::Map(m, i) => {
                let Ok(entries) = m.try_borrow() else {
                    out.push('}');
                    return None;
                };
                while let Some((k, v)) = entries.get_index(*i) {
                    if too_long(out) {
                        return None;
                    }
                    if *i > 0 {
                        out.push_str(", ");
                    }
                    *i += 1;
                    // Keys are scalars.
                    let _ = write_scalar(out, &k.to_value(), true);
                    out.push_str(": ");
                    if let Some(c) = write_scalar(out, v, true) {
                        return Some(c);
                    }
                }
                out.push('}');
                None
            }
        }
    }
}

fn too_long(out: &str) -> bool {
    out.len() > crate::limits::MAX_STR_BYTES
}

/// Writes a value that is not a list or map; returns a list or map to open
/// instead of writing it.
fn write_scalar(out: &mut String, v: &Value, nested: bool) -> Option<Open> {
    match v {
        Value::Nil => out.push_str("nil"),
        Value::Bool(b) => out.push_str(if *b { "true" } else { "false" }),
        Value::Int(n) => out.push_str(itoa::Buffer::new().format(*n)),
        Value::Float(x) => out.push_str(&format_float(*x)),
        Value::Str(s) => {
            if nested {
                crate::lang::quote_into(out, s);
            } else {
                out.push_str(s);
            }
        }
        Value::Func(c) => {
            let _ = write!(out, "<func {}>", c.name);
        }
        Value::Native(n) => {
            let _ = write!(out, "<func {}>", n.name);
        }
        Value::List(l) => return Some(Open::List(l.clone(), 0)),
        Value::Map(m) => return Some(Open::Map(m.clone(), 0)),
    }
    None
}

/// Where an open container's identity is kept (see [`write_value`]).
#[derive(Clone, Copy, PartialEq)]
enum Kept {
    /// The value printed: its identity is kept apart (printing a flat list
    /// keeps nothing in a collection).
    Root,
    /// Not kept: owned once, it cannot be met again while open.
    No,
    /// In the short list that is searched directly.
    Scanned,
    /// In the set.
    Hashed,
}

/// A container being printed: where its text starts, and how many cycles
/// had been cut before it.
struct Frame {
    open: Open,
    kept: Kept,
    start: usize,
    cuts: usize,
}

/// Appends a copy of `out[start..end]` to `out`, only as much as takes it
/// just past the longest string.
fn repeat_text(out: &mut String, start: usize, end: usize) {
    let room = (crate::limits::MAX_STR_BYTES + 1).saturating_sub(out.len());
    let mut stop = end.min(start.saturating_add(room));
    while stop < end && !out.is_char_boundary(stop) {
        stop += 1;
    }
    if let Some(piece) = out.get(start..stop).map(str::to_owned) {
        out.push_str(&piece);
    }
}

/// Appends the text of `v` to `out`; `nested` quotes a string.
///
/// The identities of the shared containers being printed are kept to find
/// cycles: the first `SCANNED` in a list searched directly (cheap for the
/// shallow structures most sharing makes), the rest in a set. The text of a
/// shared container printed without cutting a cycle is the same wherever
/// it appears, so it is printed once and copied after that (a list holding
/// the same list twice, many levels deep, prints in time linear in its
/// text).
pub(super) fn write_value(out: &mut String, v: &Value, nested: bool) {
    if too_long(out) {
        return;
    }
    let mut open: Vec<Frame> = Vec::new();
    let mut scanned: Vec<usize> = Vec::new();
    let mut hashed: HashSet<usize, FixedState> = HashSet::default();
    let mut printed: HashMap<usize, (usize, usize), FixedState> = HashMap::default();
    let mut cuts = 0usize;
    // The identity of the value printed, once it is open (no container
    // has identity 0).
    let mut root = 0usize;
    let mut next = write_scalar(out, v, nested);
    loop {
        // Open the container met.
        if let Some(frame) = next.take() {
            let id = frame.id();
            let shared = frame.shared();
            if shared {
                if let Some(&(start, end)) = printed.get(&id) {
                    repeat_text(out, start, end);
                    continue;
                }
            }
            let busy = match &frame {
                Open::List(l, _) => l.try_borrow().is_err(),
                Open::Map(m, _) => m.try_borrow().is_err(),
            };
            let inside = id == root
                || shared && (scanned.contains(&id) || (!hashed.is_empty() && hashed.contains(&id)));
            let (cut, opening) = match frame {
                Open::List(..) => ("[...]", '['),
                Open::Map(..) => ("{...}", '{'),
            };
            if inside || busy {
                out.push_str(cut);
                cuts += 1;
                continue;
            }
            let start = out.len();
            out.push(opening);
            let kept = if open.is_empty() {
                root = id;
                Kept::Root
            } else if !shared {
                Kept::No
            } else if scanned.len() < SCANNED {
                scanned.push(id);
                Kept::Scanned
            } else {
                hashed.insert(id);
                Kept::Hashed
            };
            open.push(Frame {
                open: frame,
                kept,
                start,
                cuts,
            });
        }
        let Some(top) = open.last_mut() else { return };
        if too_long(out) {
            return;
        }
        next = top.open.next(out);
        if next.is_some() || too_long(out) {
            continue;
        }
        // The container on top is done.
        let Some(done) = open.pop() else { return };
        match done.kept {
            Kept::Root | Kept::No => continue,
            Kept::Scanned => {
                scanned.pop();
            }
            Kept::Hashed => {
                hashed.remove(&done.open.id());
            }
        }
        if done.cuts == cuts {
            printed.insert(done.open.id(), (done.start, out.len()));
        }
    }
}

/// Formats a float so that it always shows a decimal point: `2.0`, `2.5`,
/// `1.0e20`, `inf`, `nan`.
pub fn format_float(x: f64) -> String {
    if x.is_nan() {
        return "nan".to_string();
    }
    if x.is_infinite() {
        return if x > 0.0 { "inf" } else { "-inf" }.to_string();
    }
    let s = format!("{x:?}");
    if s.contains('.') {
        s
    } else if let Some(e) = s.find('e') {
        format!("{}.0{}", &s[..e], &s[e..])
    } else {
        format!("{s}.0")
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use crate::value::{Key, Value};
    use indexmap::IndexMap;

    fn nested(depth: usize) -> Value {
        let mut v = Value::str("x");
        for _ in 0..depth {
            v = Value::list(vec![v]);
        }
        v
    }

    #[test]
    fn any_depth_prints_in_full() {
        let depth = 200_000;
        let text = nested(depth).display();
        assert_eq!(text.len(), 2 * depth + 3);
        assert!(text.starts_with("[[[") && text.contains("[\"x\"]") && text.ends_with("]]]"));
        // Deeper than the old cut-off, different values print differently.
        assert_ne!(nested(70).display(), nested(71).display());
    }

    #[test]
    fn only_a_real_cycle_is_cut() {
        let l = Value::list(vec![Value::Int(1)]);
        let mut m = IndexMap::new();
        m.insert(Key::str("k"), Value::Nil);
        let m = Value::map(m);
        if let (Value::List(inner), Value::Map(mm)) = (&l, &m) {
            inner.borrow_mut().push(l.clone());
            inner.borrow_mut().push(m.clone());
            mm.borrow_mut().insert(Key::str("me"), m.clone());
            mm.borrow_mut().insert(Key::str("l"), l.clone());
        }
        assert_eq!(l.display(), r#"[1, [...], {"k": nil, "me": {...}, "l": [...]}]"#);
        assert_eq!(m.repr(), r#"{"k": nil, "me": {...}, "l": [1, [...], {...}]}"#);
        // The same list twice side by side is no cycle.
        let shared = Value::list(vec![Value::Int(2)]);
        let twice = Value::list(vec![shared.clone(), shared]);
        assert_eq!(twice.display(), "[[2], [2]]");
        for v in [&l, &m] {
            match v {
                Value::List(x) => x.borrow_mut().clear(),
                Value::Map(x) => x.borrow_mut().clear(),
                _ => {}
            }
        }
    }

    #[test]
    fn a_cycle_deep_inside_is_found() {
        // The list meets itself 100 levels down (past the searched ones).
        let top = Value::list(Vec::new());
        let mut inner = top.clone();
        for _ in 0..100 {
            let next = Value::list(Vec::new());
            if let Value::List(l) = &inner {
                l.borrow_mut().push(next.clone());
            }
            inner = next;
        }
        if let Value::List(l) = &inner {
            l.borrow_mut().push(top.clone());
        }
        let text = top.display();
        assert_eq!(text, format!("{}[...]{}", "[".repeat(101), "]".repeat(101)));
        if let Value::List(l) = &top {
            l.borrow_mut().clear();
        }
    }

    /// `[[x1]]` where x1 -> x2 -> ... -> x100 -> x1, with no other owner
    /// of any of them: the cycle is entered from outside.
    pub(crate) fn entered_cycle() -> Value {
        let entry = Value::list(Vec::new());
        let mut last = entry.clone();
        for _ in 1..100 {
            let next = Value::list(Vec::new());
            if let Value::List(l) = &last {
                l.borrow_mut().push(next.clone());
            }
            last = next;
        }
        if let Value::List(l) = &last {
            l.borrow_mut().push(entry.clone());
        }
        Value::list(vec![Value::list(vec![entry])])
    }

    pub(crate) fn break_cycle(outer: &Value) {
        if let Value::List(l) = outer {
            if let Some(Value::List(inner)) = l.borrow().first() {
                inner.borrow_mut().clear();
            }
        }
    }

    #[test]
    fn a_cycle_entered_from_outside_is_found() {
        let v = entered_cycle();
        assert_eq!(
            v.display(),
            format!("{}[...]{}", "[".repeat(102), "]".repeat(102))
        );
        break_cycle(&v);
    }

    #[test]
    fn shared_parts_print_as_if_copied() {
        // The same shape, once with every level holding one list twice and
        // once built fresh everywhere.
        fn fresh(depth: u32) -> Value {
            if depth == 0 {
                return Value::list(vec![Value::Int(1), Value::str("a")]);
            }
            Value::list(vec![fresh(depth - 1), fresh(depth - 1)])
        }
        let mut shared = Value::list(vec![Value::Int(1), Value::str("a")]);
        for _ in 0..12 {
            shared = Value::list(vec![shared.clone(), shared]);
        }
        assert_eq!(shared.display(), fresh(12).display());
    }

    #[test]
    fn a_part_printed_with_a_cut_is_printed_again() {
        // x = [1, z], z = [x], w = [x, z]: inside x, z meets x; but z on its
        // own meets z.
        let x = Value::list(vec![Value::Int(1)]);
        let z = Value::list(vec![x.clone()]);
        if let Value::List(l) = &x {
            l.borrow_mut().push(z.clone());
        }
        let w = Value::list(vec![x.clone(), z.clone()]);
        assert_eq!(w.display(), "[[1, [[...]]], [[1, [...]]]]");
        if let Value::List(l) = &x {
            l.borrow_mut().clear();
        }
    }

    #[test]
    fn copies_stop_past_the_longest_string() {
        let mut l = Value::list(vec![Value::str("é")]);
        for _ in 0..40 {
            l = Value::list(vec![l.clone(), l]);
        }
        let text = l.display();
        assert!(text.len() > crate::limits::MAX_STR_BYTES);
        assert!(text.len() < crate::limits::MAX_STR_BYTES + 64);
    }

    #[test]
    fn strings_are_quoted_inside_only() {
        let l = Value::list(vec![Value::str("a\"b\n"), Value::Float(2.0)]);
        assert_eq!(l.display(), r#"["a\"b\n", 2.0]"#);
        assert_eq!(Value::str("a\"b").display(), "a\"b");
        assert_eq!(Value::str("a").repr(), "\"a\"");
    }
}
