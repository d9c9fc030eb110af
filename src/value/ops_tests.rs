//! The operators' edge cases that `ops.rs`'s own tests leave open, each
//! found by `cargo mutants` (docs/benchmarks.md): a float `//` whose
//! quotient lands half way between two ints before rounding, zero divided
//! by an infinity, the depth to which an order error looks into nested
//! lists, the length at which it names an item by its type, and the
//! bounds of a float `for` loop's count.

use super::ops::{binary, for_float_error, order_error};
use super::Value;
use crate::lang::BinOp::{FloorDiv, Mod};
use crate::source::Span;

/// The bits of a float result, so that the sign of a zero counts.
fn bits(op: crate::lang::BinOp, a: f64, b: f64) -> u64 {
    match binary(op, Value::Float(a), Value::Float(b), Span::default()) {
        Ok(Value::Float(x)) => x.to_bits(),
        other => panic!("{a} {} {b}: {other:?}", op.symbol()),
    }
}

/// Python's `divmod` of a float quotient near 2^51, where `(a - a % b) / b`
/// rounds to exactly half way between two ints: the quotient is the lower
/// one (Python rounds up only past the half).
#[test]
fn a_float_quotient_half_way_between_ints_rounds_down() {
    let (a, b) = (4508738502496204.0, 1.5084264882499818);
    assert_eq!(bits(FloorDiv, a, b), 2989034293429219.0f64.to_bits());
    assert_eq!(bits(Mod, a, b), 1.4662366736374794f64.to_bits());
}

/// Python's `divmod` of a zero or one by an infinity: the quotient's zero
/// has the sign of `a / b`, the remainder the divisor's sign.
#[test]
fn zero_and_one_divided_by_an_infinity_are_pythons() {
    let inf = f64::INFINITY;
    for (a, b, q, m) in [
        (0.0, inf, 0.0, 0.0),
        (-0.0, inf, -0.0, 0.0),
        (0.0, -inf, -0.0, -0.0),
        (-0.0, -inf, 0.0, -0.0),
        (1.0, inf, 0.0, 1.0),
        (-1.0, inf, -1.0, inf),
        (1.0, -inf, -1.0, -inf),
        (-1.0, -inf, 0.0, -1.0),
    ] {
        assert_eq!(bits(FloorDiv, a, b), f64::to_bits(q), "{a} // {b}");
        assert_eq!(bits(Mod, a, b), f64::to_bits(m), "{a} % {b}");
    }
}

/// `inner` in `levels` lists, one inside the other.
fn nested(inner: Value, levels: usize) -> Value {
    (0..levels).fold(inner, |v, _| Value::list(vec![v]))
}

/// An order error names the pair of items that have no order down to 64
/// lists inside the two compared; deeper, it names none.
#[test]
fn an_order_error_looks_64_lists_deep() {
    let pair = |levels| {
        let a = nested(Value::list(vec![Value::str("x")]), levels);
        let b = nested(Value::list(vec![Value::Int(2)]), levels);
        order_error(&a, &b)
    };
    let named = "cannot compare list with list: they differ first at the items \"x\" and 2 \
                 (a string and an int have no order)";
    assert_eq!(pair(0), named);
    assert_eq!(pair(63), named);
    assert_eq!(pair(64), named);
    assert_eq!(pair(65), "cannot compare list with list");
    assert_eq!(pair(80), "cannot compare list with list");
}

/// An item is shown as it prints up to 30 characters, by its type past.
#[test]
fn an_order_error_shows_an_item_of_up_to_30_characters() {
    let with = |text: &str| {
        order_error(
            &Value::list(vec![Value::str(text)]),
            &Value::list(vec![Value::Int(3)]),
        )
    };
    let y28 = "y".repeat(28);
    assert_eq!(
        with(&y28),
        format!(
            "cannot compare list with list: they differ first at the items \"{y28}\" and 3 \
             (a string and an int have no order)"
        )
    );
    assert_eq!(
        with(&"y".repeat(29)),
        "cannot compare list with list: they differ first at the items string and 3 \
         (a string and an int have no order)"
    );
}

const TWO_53: f64 = 9_007_199_254_740_992.0;

/// A step that changes the start going up but not going down (at a power
/// of two the floats below are twice as dense): which check refuses is
/// said by the message.
#[test]
fn a_float_for_step_too_small_is_told_from_too_many_rounds() {
    let half_ulp = 1.0 / TWO_53;
    assert_eq!(
        for_float_error(1.0, 2.0, half_ulp).as_deref(),
        Some("`for` step 1.1102230246251565e-16 is too small to change 1.0: the loop would never end")
    );
    assert_eq!(
        for_float_error(1.0, 0.0, -half_ulp).as_deref(),
        Some(
            "`for` from 1.0 to 0.0 by -1.1102230246251565e-16 would count more than 2^53 rounds: \
             the loop would never end"
        )
    );
}

/// The rounds are the distance over the step, whatever the start and the
/// step: 2^53 of them is too many, one fewer is not.
#[test]
fn a_float_for_counts_its_rounds_from_any_start_by_any_step() {
    let two52 = TWO_53 / 2.0;
    assert_eq!(
        for_float_error(0.0, two52, 0.5).as_deref(),
        Some(
            "`for` from 0.0 to 4503599627370496.0 by 0.5 would count more than 2^53 rounds: \
             the loop would never end"
        )
    );
    assert_eq!(for_float_error(0.0, two52 - 0.5, 0.5), None);
    assert_eq!(
        for_float_error(-two52, two52, 1.0).as_deref(),
        Some(
            "`for` from -4503599627370496.0 to 4503599627370496.0 by 1.0 would count more than \
             2^53 rounds: the loop would never end"
        )
    );
    assert_eq!(for_float_error(-two52, two52 - 1.0, 1.0), None);
    assert_eq!(
        for_float_error(two52, -two52, -1.0).as_deref(),
        Some(
            "`for` from 4503599627370496.0 to -4503599627370496.0 by -1.0 would count more than \
             2^53 rounds: the loop would never end"
        )
    );
}
