//! Structural equality of values (`==`, `!=`, `has`).
//!
//! Ints and floats compare by value, lists item by item, maps as sets of
//! entries (order does not matter), functions by identity; values of
//! different types are unequal. The walk is a loop over an explicit stack
//! of the list and map pairs being compared, so any nesting depth fits and
//! nothing recurses on the Rust stack.
//!
//! Past the first few container pairs, every pair entered that could be
//! met again is remembered, and meeting a remembered pair again counts as
//! equal. A remembered pair is one still being compared or one that proved
//! equal (any difference ends the whole comparison at once), so this is
//! exact: structures that contain themselves compare without endless work
//! (the same shape is equal), and structures that share parts (`l = [l, l]`
//! repeated) take time polynomial in their size instead of exponential in
//! their depth. A pair can be met again only if one of its two containers
//! has another owner than the item it was reached through (every path that
//! meets a pair twice passes a shared container where the paths join), so
//! a long chain of containers owned once each is compared without hashing.
//!
//! Uses only the value types of this module.

use std::collections::HashSet;
use std::rc::Rc;

use foldhash::fast::FixedState;

use super::{List, Map, Value};

/// Container pairs compared before pairs are remembered (small values
/// never pay for the set).
const REMEMBER_AFTER: usize = 32;

/// A pair of lists or maps being compared, and the position reached.
enum Pair {
    Lists(List, List, usize),
    Maps(Map, Map, usize),
}

/// What comparing two values without descending gave.
enum Step {
    Same,
    Differ,
    Open(Pair),
}

impl Pair {
    /// Whether one of the containers has an owner besides the item it was
    /// reached through and this pair (only then can the pair recur).
    fn shared(&self) -> bool {
        match self {
            Pair::Lists(a, b, _) => Rc::strong_count(a) > 2 || Rc::strong_count(b) > 2,
            Pair::Maps(a, b, _) => Rc::strong_count(a) > 2 || Rc::strong_count(b) > 2,
        }
    }

    /// The identity of the pair, for the remembered set.
    fn key(&self) -> (usize, usize) {
        match self {
            Pair::Lists(a, b, _) => (Rc::as_ptr(a) as usize, Rc::as_ptr(b) as usize),
            Pair::Maps(a, b, _) => (Rc::as_ptr(a) as usize, Rc::as_ptr(b) as usize),
        }
    }

    /// Compares the next items of the pair up to the first that differs or
    /// needs descending into; `Same` once every item compared equal.
    fn next(&mut self) -> Step {
        match self {
            Pair::Lists(a, b, i) => {
                let (a, b) = (a.borrow(), b.borrow());
                while let Some(x) = a.get(*i) {
                    let Some(y) = b.get(*i) else {
                        return Step::Differ;
                    };
                    *i += 1;
                    match shallow(x, y) {
                        Step::Same => {}
                        other => return other,
                    }
                }
                if b.len() == *i {
                    Step::Same
                } else {
                    Step::Differ
                }
            }
            Pair::Maps(a, b, i) => {
                let (a, b) = (a.borrow(), b.borrow());
                while let Some((k, x)) = a.get_index(*i) {
                    let Some(y) = b.get(k) else {
                        return Step::Differ;
                    };
                    *i += 1;
                    match shallow(x, y) {
                        Step::Same => {}
                        other => return other,
                    }
                }
                Step::Same
            }
        }
    }
}

/// Compares two values up to their first level: scalars completely, lists
/// and maps by identity and size.
fn shallow(a: &Value, b: &Value) -> Step {
    let same = |t: bool| if t { Step::Same } else { Step::Differ };
    match (a, b) {
        (Value::Nil, Value::Nil) => Step::Same,
        (Value::Bool(a), Value::Bool(b)) => same(a == b),
        (Value::Int(a), Value::Int(b)) => same(a == b),
        (Value::Float(a), Value::Float(b)) => same(a == b),
        (Value::Int(a), Value::Float(b)) | (Value::Float(b), Value::Int(a)) => {
            same(super::order::cmp_int_float(*a, *b) == Some(std::cmp::Ordering::Equal))
        }
        (Value::Str(a), Value::Str(b)) => same(a == b),
        (Value::List(a), Value::List(b)) => {
            if Rc::ptr_eq(a, b) {
                Step::Same
            } else if a.borrow().len() != b.borrow().len() {
                Step::Differ
            } else {
                Step::Open(Pair::Lists(a.clone(), b.clone(), 0))
            }
        }
        (Value::Map(a), Value::Map(b)) => {
            if Rc::ptr_eq(a, b) {
                Step::Same
            } else if a.borrow().len() != b.borrow().len() {
                Step::Differ
            } else {
                Step::Open(Pair::Maps(a.clone(), b.clone(), 0))
            }
        }
        (Value::Func(a), Value::Func(b)) => same(Rc::ptr_eq(a, b)),
        (Value::Native(a), Value::Native(b)) => same(a.id == b.id),
        _ => Step::Differ,
    }
}

/// Structural equality (see the module doc).
pub(super) fn equals(a: &Value, b: &Value) -> bool {
    let mut cur = match shallow(a, b) {
        Step::Same => return true,
        Step::Differ => return false,
        Step::Open(pair) => pair,
    };
    // The pairs around `cur`, outermost first.
    let mut outer: Vec<Pair> = Vec::new();
    let mut opened = 1usize;
    let mut remembered: HashSet<(usize, usize), FixedState> = HashSet::default();
    loop {
        match cur.next() {
            Step::Same => match outer.pop() {
                Some(up) => cur = up,
                None => return true,
            },
            Step::Differ => return false,
            Step::Open(pair) => {
                opened += 1;
                if opened > REMEMBER_AFTER && pair.shared() && !remembered.insert(pair.key()) {
                    continue;
                }
                outer.push(std::mem::replace(&mut cur, pair));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::value::Key;
    use indexmap::IndexMap;

    fn nested(depth: usize, leaf: i64) -> Value {
        let mut v = Value::Int(leaf);
        for _ in 0..depth {
            v = Value::list(vec![v]);
        }
        v
    }

    #[test]
    fn the_shallow_rules_hold() {
        assert!(Value::Int(1).equals(&Value::Float(1.0)));
        assert!(!Value::Float(f64::NAN).equals(&Value::Float(f64::NAN)));
        assert!(!Value::Nil.equals(&Value::Bool(false)));
        assert!(!Value::Int(3).equals(&Value::str("3")));
        let l = Value::list(vec![Value::Float(f64::NAN)]);
        assert!(l.equals(&l.clone()), "the same list is equal to itself");
        let mut m1 = IndexMap::new();
        m1.insert(Key::str("a"), Value::Int(1));
        m1.insert(Key::str("b"), Value::list(vec![Value::Int(2)]));
        let mut m2 = IndexMap::new();
        m2.insert(Key::str("b"), Value::list(vec![Value::Float(2.0)]));
        m2.insert(Key::str("a"), Value::Int(1));
        assert!(Value::map(m1.clone()).equals(&Value::map(m2.clone())));
        m2.insert(Key::str("c"), Value::Nil);
        assert!(!Value::map(m1).equals(&Value::map(m2)));
        assert!(!Value::list(vec![Value::Int(1)]).equals(&Value::list(vec![Value::Int(1), Value::Int(2)])));
    }

    #[test]
    fn any_depth_compares_without_recursion() {
        // Two hundred thousand levels: far more than a recursive walk fits in the
        // test thread's stack.
        let (a, b, c) = (nested(200_000, 1), nested(200_000, 1), nested(200_000, 2));
        assert!(a.equals(&b));
        assert!(!a.equals(&c));
        assert!(!a.equals(&nested(199_999, 1)));
    }

    #[test]
    fn self_containing_structures_terminate() {
        let cyclic = || {
            let l = Value::list(vec![Value::Int(1)]);
            if let Value::List(inner) = &l {
                inner.borrow_mut().push(l.clone());
            }
            l
        };
        let (a, b) = (cyclic(), cyclic());
        assert!(a.equals(&b));
        let other = Value::list(vec![Value::Int(1), Value::list(vec![Value::Int(2)])]);
        assert!(!a.equals(&other));
        // Break the cycles so the lists are freed.
        for v in [&a, &b] {
            if let Value::List(l) = v {
                l.borrow_mut().clear();
            }
        }
    }

    #[test]
    fn a_cycle_entered_from_outside_terminates() {
        use crate::value::print::tests::{break_cycle, entered_cycle};
        let (a, b) = (entered_cycle(), entered_cycle());
        assert!(a.equals(&b));
        break_cycle(&a);
        break_cycle(&b);
    }

    #[test]
    fn shared_parts_take_polynomial_time() {
        // 2^200 paths through each, 200 distinct lists: without remembering
        // pairs this would not finish (the difference is found last).
        let build = |last: i64| {
            let mut l = Value::list(vec![Value::Int(1)]);
            for _ in 0..200 {
                l = Value::list(vec![l.clone(), l]);
            }
            Value::list(vec![l, Value::Int(last)])
        };
        assert!(build(1).equals(&build(1)));
        assert!(!build(1).equals(&build(2)));
    }
}
