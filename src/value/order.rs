//! Ordering of values for `<`, `<=`, `>`, `>=`, `sort`, `min` and `max`.
//!
//! Ints, strings and bools order among themselves, ints and floats by
//! value, lists lexicographically (item by item, then the shorter first).
//! Anything else cannot be ordered. Like equality (`eq.rs`), the walk keeps
//! an explicit stack of the list pairs being compared: any depth fits and
//! nothing recurses on the Rust stack.
//!
//! Past the first few list pairs, every pair entered that could be met
//! again (one of its lists has another owner, as in `eq.rs`) is
//! remembered: one that proved equal is not compared again (shared parts
//! take polynomial time), and meeting one that is still being compared
//! means the lists contain themselves along the way, so no first
//! difference can ever be found: such lists cannot be ordered
//! ([`Unordered::Cycle`]).
//!
//! Uses only the value types of this module.

use std::cmp::Ordering;
use std::collections::HashMap;
use std::rc::Rc;

use foldhash::fast::FixedState;

use super::{List, Value};

/// List pairs compared before pairs are remembered.
const REMEMBER_AFTER: usize = 32;

/// Why two values have no order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Unordered {
    /// Two values (perhaps inside the lists) of types that do not order,
    /// or a NaN.
    Types,
    /// Lists that contain themselves, equal as far as they go.
    Cycle,
}

/// A pair of lists being compared, the position reached, and whether the
/// pair is remembered.
struct Pair {
    a: List,
    b: List,
    at: usize,
    remembered: bool,
}

enum Step {
    Decided(Ordering),
    Open(Pair),
    Unordered,
}

impl Pair {
    fn new(a: &List, b: &List) -> Pair {
        Pair {
            a: a.clone(),
            b: b.clone(),
            at: 0,
            remembered: false,
        }
    }

    /// Whether a list has an owner besides the item it was reached
    /// through and this pair (only then can the pair recur).
    fn shared(&self) -> bool {
        Rc::strong_count(&self.a) > 2 || Rc::strong_count(&self.b) > 2
    }

    fn key(&self) -> (usize, usize) {
        (Rc::as_ptr(&self.a) as usize, Rc::as_ptr(&self.b) as usize)
    }

    /// Compares the next items up to the first that differs or needs
    /// descending into; `Decided(Equal)` when the pair is equal.
    fn next(&mut self) -> Step {
        let (a, b) = (self.a.borrow(), self.b.borrow());
        while let (Some(x), Some(y)) = (a.get(self.at), b.get(self.at)) {
            self.at += 1;
            match shallow(x, y) {
                Step::Decided(Ordering::Equal) => {}
                other => return other,
            }
        }
        Step::Decided(a.len().cmp(&b.len()))
    }
}

/// The exact order of an int and a float (`None` for nan), as Python and
/// Lua 5.4 compare them: the int is not rounded to a float first, so
/// `9007199254740993 > 9007199254740992.0` and equality stays transitive.
pub fn cmp_int_float(i: i64, f: f64) -> Option<Ordering> {
    // 2^63: the first float above every int.
    const TOP: f64 = 9_223_372_036_854_775_808.0;
    if f.is_nan() {
        return None;
    }
    if f >= TOP {
        return Some(Ordering::Less);
    }
    if f < -TOP {
        return Some(Ordering::Greater);
    }
    // In range: the floor is an int exactly.
    let fl = f.floor();
    Some(match i.cmp(&(fl as i64)) {
        Ordering::Equal if f > fl => Ordering::Less,
        o => o,
    })
}

/// Orders two values without descending into lists.
fn shallow(l: &Value, r: &Value) -> Step {
    match (l, r) {
        (Value::Int(a), Value::Int(b)) => Step::Decided(a.cmp(b)),
        (Value::Str(a), Value::Str(b)) => Step::Decided(a.cmp(b)),
        (Value::Bool(a), Value::Bool(b)) => Step::Decided(a.cmp(b)),
        (Value::List(a), Value::List(b)) => {
            if Rc::ptr_eq(a, b) {
                Step::Decided(Ordering::Equal)
            } else {
                Step::Open(Pair::new(a, b))
            }
        }
        (Value::Float(a), Value::Float(b)) => a.partial_cmp(b).map_or(Step::Unordered, Step::Decided),
        (Value::Int(a), Value::Float(b)) => cmp_int_float(*a, *b).map_or(Step::Unordered, Step::Decided),
        (Value::Float(a), Value::Int(b)) => cmp_int_float(*b, *a)
            .map(Ordering::reverse)
            .map_or(Step::Unordered, Step::Decided),
        _ => Step::Unordered,
    }
}

/// The order of two values, or why they have none (see the module doc).
pub fn order(l: &Value, r: &Value) -> Result<Ordering, Unordered> {
    let mut cur = match shallow(l, r) {
        Step::Decided(o) => return Ok(o),
        Step::Unordered => return Err(Unordered::Types),
        Step::Open(pair) => pair,
    };
    let mut outer: Vec<Pair> = Vec::new();
    let mut opened = 1usize;
    // A remembered pair: true once it proved equal, false while open.
    let mut remembered: HashMap<(usize, usize), bool, FixedState> = HashMap::default();
    loop {
        match cur.next() {
            Step::Decided(Ordering::Equal) => {
                if cur.remembered {
                    remembered.insert(cur.key(), true);
                }
                match outer.pop() {
                    Some(up) => cur = up,
                    None => return Ok(Ordering::Equal),
                }
            }
            Step::Decided(o) => return Ok(o),
            Step::Unordered => return Err(Unordered::Types),
            Step::Open(mut pair) => {
                opened += 1;
                if opened > REMEMBER_AFTER && pair.shared() {
                    match remembered.get(&pair.key()) {
                        Some(true) => continue,
                        Some(false) => return Err(Unordered::Cycle),
                        None => {
                            remembered.insert(pair.key(), false);
                            pair.remembered = true;
                        }
                    }
                }
                outer.push(std::mem::replace(&mut cur, pair));
            }
        }
    }
}

/// The order of two values, if they have one.
pub fn compare(l: &Value, r: &Value) -> Option<Ordering> {
    order(l, r).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ints_and_floats_compare_exactly() {
        use Ordering::*;
        let two53 = 9_007_199_254_740_992i64;
        assert_eq!(cmp_int_float(two53 + 1, two53 as f64), Some(Greater));
        assert_eq!(cmp_int_float(two53, two53 as f64), Some(Equal));
        assert_eq!(cmp_int_float(i64::MAX, 9_223_372_036_854_775_808.0), Some(Less));
        assert_eq!(cmp_int_float(i64::MIN, -9_223_372_036_854_775_808.0), Some(Equal));
        assert_eq!(cmp_int_float(i64::MIN, -1.0e19), Some(Greater));
        assert_eq!(cmp_int_float(3, 3.5), Some(Less));
        assert_eq!(cmp_int_float(-3, -2.5), Some(Less));
        assert_eq!(cmp_int_float(-3, -3.5), Some(Greater));
        assert_eq!(cmp_int_float(0, -0.0), Some(Equal));
        assert_eq!(cmp_int_float(1, f64::INFINITY), Some(Less));
        assert_eq!(cmp_int_float(1, f64::NEG_INFINITY), Some(Greater));
        assert_eq!(cmp_int_float(1, f64::NAN), None);
    }

    fn nested(depth: usize, leaf: Value) -> Value {
        let mut v = leaf;
        for _ in 0..depth {
            v = Value::list(vec![v]);
        }
        v
    }

    fn ints(v: &[i64]) -> Value {
        Value::list(v.iter().map(|&n| Value::Int(n)).collect())
    }

    #[test]
    fn the_shallow_rules_hold() {
        assert_eq!(compare(&Value::Int(1), &Value::Float(1.5)), Some(Ordering::Less));
        assert_eq!(compare(&Value::str("B"), &Value::str("a")), Some(Ordering::Less));
        assert_eq!(
            compare(&Value::Bool(true), &Value::Bool(false)),
            Some(Ordering::Greater)
        );
        assert_eq!(compare(&ints(&[1, 2]), &ints(&[1, 3])), Some(Ordering::Less));
        assert_eq!(compare(&ints(&[1]), &ints(&[1, 0])), Some(Ordering::Less));
        assert_eq!(compare(&ints(&[2]), &ints(&[1, 0])), Some(Ordering::Greater));
        assert_eq!(compare(&ints(&[1, 2]), &ints(&[1, 2])), Some(Ordering::Equal));
        assert_eq!(order(&Value::Nil, &Value::Nil), Err(Unordered::Types));
        assert_eq!(order(&Value::Int(1), &Value::str("1")), Err(Unordered::Types));
        assert_eq!(
            order(&Value::Float(f64::NAN), &Value::Float(1.0)),
            Err(Unordered::Types)
        );
        let mixed = Value::list(vec![Value::Int(1), Value::str("a")]);
        assert_eq!(order(&mixed, &ints(&[1, 2])), Err(Unordered::Types));
        // The first difference decides before an unorderable pair is met.
        assert_eq!(compare(&mixed, &ints(&[2, 2])), Some(Ordering::Less));
    }

    #[test]
    fn any_depth_orders_without_recursion() {
        let a = nested(200_000, Value::Int(1));
        let b = nested(200_000, Value::Int(2));
        assert_eq!(compare(&a, &b), Some(Ordering::Less));
        assert_eq!(compare(&b, &a), Some(Ordering::Greater));
        assert_eq!(
            compare(&a, &nested(200_000, Value::Int(1))),
            Some(Ordering::Equal)
        );
        // At the bottom an int meets a list.
        assert_eq!(order(&a, &Value::list(vec![a.clone()])), Err(Unordered::Types));
    }

    #[test]
    fn self_containing_lists_are_refused_not_followed() {
        let cyclic = |first: i64| {
            let l = Value::list(vec![Value::Int(first)]);
            if let Value::List(inner) = &l {
                inner.borrow_mut().push(l.clone());
            }
            l
        };
        let (a, b, c) = (cyclic(1), cyclic(1), cyclic(2));
        assert_eq!(order(&a, &b), Err(Unordered::Cycle));
        assert_eq!(compare(&a, &a), Some(Ordering::Equal));
        // A difference before the cycle closes still decides.
        assert_eq!(compare(&a, &c), Some(Ordering::Less));
        for v in [&a, &b, &c] {
            if let Value::List(l) = v {
                l.borrow_mut().clear();
            }
        }
    }

    #[test]
    fn a_cycle_entered_from_outside_is_refused() {
        use crate::value::print::tests::{break_cycle, entered_cycle};
        let (a, b) = (entered_cycle(), entered_cycle());
        assert_eq!(order(&a, &b), Err(Unordered::Cycle));
        break_cycle(&a);
        break_cycle(&b);
    }

    #[test]
    fn shared_parts_take_polynomial_time() {
        let build = |last: i64| {
            let mut l = ints(&[1]);
            for _ in 0..200 {
                l = Value::list(vec![l.clone(), l]);
            }
            Value::list(vec![l, Value::Int(last)])
        };
        assert_eq!(compare(&build(1), &build(1)), Some(Ordering::Equal));
        assert_eq!(compare(&build(1), &build(2)), Some(Ordering::Less));
    }
}
