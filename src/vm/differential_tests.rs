//! Every comparison and arithmetic operator computed as a value
//! (`print(a >= b)`) against the same operator where the VM decides a jump
//! with it (`if a >= b`, `while`, `not`), and with each operand a register,
//! a literal (ints that fit an instruction's immediate among them), a
//! global and a loop-carried register, over ints, floats, equal values,
//! mixed ints and floats, the ends of the int range, infinities and nan.
//! Whatever shape the VM's dispatch takes (a fast path and a general one,
//! fused compare-and-jump instructions, immediates), every form must give
//! the same answer, or the same error; comparisons must also give what the
//! language reference says (docs/language.md, "Operators"), computed here
//! independently, and int arithmetic its exact checked result.
//!
//! A unit test of the VM (it runs whole programs through `crate::run`)
//! so that `cargo mutants -C --lib` checks the dispatch loop's compare and
//! arithmetic paths against it without building the integration tests.

use crate::run;

/// One operand: its value as rsx text when it can be written as a literal,
/// and an expression that builds it.
#[derive(Clone, Copy, Debug)]
enum Num {
    Int(i64),
    Float(f64),
}

impl Num {
    /// An expression of this value: a literal, or `float("nan")` and the
    /// like for what has no literal.
    fn expr(self) -> String {
        match self {
            Num::Int(n) => format!("{n}"),
            Num::Float(x) if x.is_nan() => "float(\"nan\")".into(),
            Num::Float(x) if x.is_infinite() => {
                format!("float(\"{}\")", if x > 0.0 { "inf" } else { "-inf" })
            }
            Num::Float(x) => format!("{x:?}"),
        }
    }

    fn as_f64(self) -> f64 {
        match self {
            Num::Int(n) => n as f64,
            Num::Float(x) => x,
        }
    }
}

fn operands() -> Vec<Num> {
    use Num::{Float as F, Int as I};
    vec![
        I(0),
        I(1),
        I(-1),
        I(3),
        I(-7),
        I(32767),
        I(40000),
        I(i64::MAX),
        I(i64::MIN),
        I(1 << 53),
        // 2^53 + 1: no float holds it, so comparing it with 2^53 as floats
        // would say "equal" (ints and floats compare exactly).
        I((1 << 53) + 1),
        F(0.0),
        F(-0.0),
        F(1.5),
        F(3.0),
        F(-2.5),
        F(1e300),
        F(9007199254740992.0),
        // 2^63: i64::MAX rounds to it as a float, yet is less.
        F(9223372036854775808.0),
        F(f64::INFINITY),
        F(f64::NEG_INFINITY),
        F(f64::NAN),
    ]
}

const COMPARISONS: [&str; 6] = ["==", "!=", "<", "<=", ">", ">="];
const ARITHMETIC: [&str; 6] = ["+", "-", "*", "/", "//", "%"];

/// What the reference says a comparison gives: numbers compare exactly (an
/// int is not rounded to a float: `2^53 + 1 > 2^53` as ints and floats
/// alike), `==`/`!=` of nan are false/true, and ordering nan is an error.
fn expected_comparison(op: &str, a: Num, b: Num) -> String {
    use std::cmp::Ordering;
    // An int against a float, exactly: the float's floor as an i128 (every
    // float below 2^64 in size has one), then its fraction.
    let int_float = |i: i64, f: f64| -> Option<Ordering> {
        if f.is_nan() {
            return None;
        }
        if f.abs() >= 18446744073709551616.0 {
            return Some(if f > 0.0 {
                Ordering::Less
            } else {
                Ordering::Greater
            });
        }
        let fl = f.floor();
        Some(
            i128::from(i)
                .cmp(&(fl as i128))
                .then(if f > fl { Ordering::Less } else { Ordering::Equal }),
        )
    };
    let ord = match (a, b) {
        (Num::Int(x), Num::Int(y)) => Some(x.cmp(&y)),
        (Num::Int(x), Num::Float(y)) => int_float(x, y),
        (Num::Float(x), Num::Int(y)) => int_float(y, x).map(Ordering::reverse),
        (Num::Float(x), Num::Float(y)) => x.partial_cmp(&y),
    };
    let Some(ord) = ord else {
        return match op {
            "==" => "false".into(),
            "!=" => "true".into(),
            _ => "nan (not a number) has no order: it is neither less nor more than anything; \
                  test for it with `x != x`"
                .into(),
        };
    };
    let holds = match op {
        "==" => ord == Ordering::Equal,
        "!=" => ord != Ordering::Equal,
        "<" => ord == Ordering::Less,
        "<=" => ord != Ordering::Greater,
        ">" => ord == Ordering::Greater,
        _ => ord != Ordering::Less,
    };
    holds.to_string()
}

/// The result of `+ - * /` on floats (an int beside a float is one), and of
/// `/` on ints, as IEEE arithmetic gives it (`str` of the float), or the
/// error of a division by zero; `None` for the other cases.
fn expected_float_arithmetic(op: &str, a: Num, b: Num) -> Option<String> {
    if matches!((a, b), (Num::Int(_), Num::Int(_))) && op != "/" {
        return None;
    }
    let (x, y) = (a.as_f64(), b.as_f64());
    let v = match op {
        "+" => x + y,
        "-" => x - y,
        "*" => x * y,
        "/" if y == 0.0 => return Some("division by zero".into()),
        "/" => x / y,
        _ => return None,
    };
    Some(crate::value::format_float(v))
}

/// The exact result of int arithmetic (checked, floor division and modulo),
/// or its error; `None` when a float is involved or for `/`.
fn expected_int_arithmetic(op: &str, a: Num, b: Num) -> Option<String> {
    let (Num::Int(x), Num::Int(y)) = (a, b) else {
        return None;
    };
    let (x, y) = (i128::from(x), i128::from(y));
    let exact =
        |v: i128| i64::try_from(v).map_or_else(|_| format!("integer overflow in `{op}`"), |v| v.to_string());
    Some(match op {
        "+" => exact(x + y),
        "-" => exact(x - y),
        "*" => exact(x * y),
        "//" if y == 0 => "division by zero".into(),
        // Floor division and modulo: the remainder has the divisor's sign.
        "//" => exact(if x % y != 0 && ((x < 0) != (y < 0)) {
            x / y - 1
        } else {
            x / y
        }),
        "%" if y == 0 => "modulo by zero".into(),
        "%" => exact(if x % y != 0 && ((x < 0) != (y < 0)) {
            x % y + y
        } else {
            x % y
        }),
        _ => return None,
    })
}

/// `try`-wrapped code that pushes what `body` gives (or the error) to `out`.
fn attempt(body: &str) -> String {
    format!("  try {body} catch e; push(out, e) end\n")
}

/// A value form: the expression's result, as text.
fn value(expr: &str) -> String {
    attempt(&format!("push(out, str({expr}))"))
}

/// A jump form: the condition decides which branch runs.
fn branch(cond: &str) -> String {
    attempt(&format!(
        "if {cond} then push(out, \"true\") else push(out, \"false\") end"
    ))
}

/// The forms of `x OP y` in the code of a function that pushes them to
/// `out`: as a value and in jump position.
fn forms(op: &str, x: &str, y: &str) -> String {
    let e = format!("{x} {op} {y}");
    let mut f = value(&e);
    if COMPARISONS.contains(&op) {
        f.push_str(&branch(&e));
        f.push_str(&attempt(&format!(
            "let w = \"false\"; while {e} do w = \"true\"; break end; push(out, w)"
        )));
        f.push_str(&attempt(&format!(
            "if not ({e}) then push(out, \"false\") else push(out, \"true\") end"
        )));
        f.push_str(&attempt(&format!(
            "let r = \"false\"; if {e} and true then r = \"true\" end; push(out, r)"
        )));
    } else {
        // The result compared in jump position with itself as a value.
        f.push_str(&attempt(&format!(
            "let v = {e}; if {e} == v or v != v then push(out, str(v)) else push(out, \"differs\") end"
        )));
        if x == "a" {
            // In place: the register already holds a value of the left kind.
            f.push_str(&attempt(&format!("let x = a; x = x {op} {y}; push(out, str(x))")));
            // Loop-carried: once round a loop whose register keeps its kind.
            f.push_str(&attempt(&format!(
                "let x = a; let n = 0; while n < 1 do x = x {op} {y}; n = n + 1 end; push(out, str(x))"
            )));
        }
    }
    f
}

/// A function of the operands `params` whose body holds `body`, returning
/// what it pushed, joined by `|`.
fn function(name: &str, params: &str, body: &str) -> String {
    format!("func {name}({params})\n  let out = []\n{body}  return join(out, \"|\")\nend\n")
}

/// Operands that also appear as literals (ints among them that fit an
/// instruction's immediate and one that does not).
fn literal_operands() -> Vec<Num> {
    use Num::{Float as F, Int as I};
    vec![I(0), I(1), I(-7), I(40000), I(i64::MAX), F(-0.0), F(1.5), F(3.0)]
}

/// The program: every line it prints is `K I J|form|form...` for operator
/// `K` and operands `I`, `J` (indices into [`operands`]); a case's forms
/// come from several lines.
fn program() -> String {
    let nums = operands();
    let lits = literal_operands();
    let index = |n: Num| {
        nums.iter()
            .position(|m| m.expr() == n.expr())
            .expect("a literal operand is an operand")
    };
    let mut p = String::from("let ga = nil\nlet gb = nil\nlet o = nil\n");
    for (k, op) in COMPARISONS.iter().chain(ARITHMETIC.iter()).enumerate() {
        // Registers, and globals.
        let mut body = forms(op, "a", "b");
        body.push_str("  ga = a\n  gb = b\n");
        body.push_str(&forms(op, "ga", "gb"));
        p.push_str(&function(&format!("r{k}"), "a, b", &body));
        for (i, a) in nums.iter().enumerate() {
            for (j, b) in nums.iter().enumerate() {
                p.push_str(&format!(
                    "print(\"{k} {i} {j}|\" + r{k}({}, {}))\n",
                    a.expr(),
                    b.expr()
                ));
            }
        }
        // One operand a literal.
        for &l in &lits {
            let (li, text) = (index(l), l.expr());
            p.push_str(&function(&format!("lb{k}_{li}"), "a", &forms(op, "a", &text)));
            p.push_str(&function(&format!("la{k}_{li}"), "b", &forms(op, &text, "b")));
            for (i, a) in nums.iter().enumerate() {
                p.push_str(&format!("print(\"{k} {i} {li}|\" + lb{k}_{li}({}))\n", a.expr()));
                p.push_str(&format!("print(\"{k} {li} {i}|\" + la{k}_{li}({}))\n", a.expr()));
            }
        }
        // Both literals, at the top level.
        for &x in &lits {
            for &y in &lits {
                let mut body = String::from("o = []\n");
                body.push_str(&forms(op, &x.expr(), &y.expr()).replace("out", "o"));
                p.push_str(&body);
                p.push_str(&format!(
                    "print(\"{k} {} {}|\" + join(o, \"|\"))\n",
                    index(x),
                    index(y)
                ));
            }
        }
    }
    p
}

#[test]
fn every_operator_agrees_as_a_value_and_as_a_jump() {
    let (code, out, err) = run::run_captured("ops.rsx", program());
    assert_eq!(code, 0, "{err}");
    // Every form of every case, by (operator, left, right).
    let mut cases: std::collections::BTreeMap<(usize, usize, usize), Vec<String>> = Default::default();
    for line in out.lines() {
        let (key, forms) = line.split_once('|').expect("a case line");
        let k: Vec<usize> = key.split(' ').map(|n| n.parse().expect("an index")).collect();
        cases
            .entry((k[0], k[1], k[2]))
            .or_default()
            .extend(forms.split('|').map(str::to_string));
    }
    let nums = operands();
    let ops: Vec<&str> = COMPARISONS.iter().chain(ARITHMETIC.iter()).copied().collect();
    assert_eq!(cases.len(), ops.len() * nums.len() * nums.len(), "every case ran");
    let mut wrong = Vec::new();
    let mut forms = 0;
    for (&(k, i, j), got) in &cases {
        let (op, a, b) = (ops[k], nums[i], nums[j]);
        forms += got.len();
        let label = format!("{a:?} {op} {b:?}");
        let first = &got[0];
        let expected = if COMPARISONS.contains(&op) {
            Some(expected_comparison(op, a, b))
        } else {
            expected_int_arithmetic(op, a, b).or_else(|| expected_float_arithmetic(op, a, b))
        };
        if got.iter().any(|f| f != first) {
            wrong.push(format!("{label}: the forms disagree: {got:?}"));
        } else if let Some(e) = expected.filter(|e| e != first) {
            wrong.push(format!("{label}: {first:?}, expected {e:?}"));
        }
    }
    assert!(
        wrong.is_empty(),
        "{} of {} cases:\n{}",
        wrong.len(),
        cases.len(),
        wrong.join("\n")
    );
    assert!(forms > 20 * cases.len() / 2, "{forms} forms");
    // The run really covered what it claims: some of each outcome.
    for needle in [
        "true",
        "false",
        "integer overflow",
        "division by zero",
        "modulo by zero",
        "nan (not a number)",
    ] {
        assert!(out.contains(needle), "no case gave {needle:?}");
    }
}

/// Negation of every operand, from a register, a global and a literal:
/// ints exactly (`-i64::MIN` is an overflow), floats by their sign.
#[test]
fn negation_agrees_in_every_form() {
    let nums = operands();
    let mut p = String::from("let g = nil\nfunc n(a)\n  let out = []\n");
    p.push_str(&value("-a"));
    p.push_str("  g = a\n");
    p.push_str(&value("-g"));
    p.push_str(&attempt("let x = a; x = -x; push(out, str(x))"));
    p.push_str("  return join(out, \"|\")\nend\n");
    for a in &nums {
        let lit = match a {
            // A literal's minus is part of the number: negate a register.
            Num::Int(i64::MIN) => "-a".to_string(),
            _ => format!("-({})", a.expr()),
        };
        p.push_str(&format!(
            "let a = {}\nlet o = []\n{}print(n(a) + \"|\" + join(o, \"|\"))\n",
            a.expr(),
            value(&lit).replace("out", "o")
        ));
    }
    let (code, out, err) = run::run_captured("neg.rsx", p);
    assert_eq!(code, 0, "{err}");
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), nums.len(), "{out}");
    for (line, a) in lines.iter().zip(&nums) {
        let want = match *a {
            Num::Int(n) => n
                .checked_neg()
                .map_or("integer overflow in `-`".to_string(), |m| m.to_string()),
            Num::Float(x) => crate::value::format_float(-x),
        };
        let forms: Vec<&str> = line.split('|').collect();
        assert_eq!(forms.len(), 4, "{line}");
        assert!(
            forms.iter().all(|f| *f == want),
            "-{a:?}: {line}, expected {want}"
        );
    }
}
