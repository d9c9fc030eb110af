//! Unit tests of the parser: Rascal forms, one-line blocks, recovery, incompleteness.

use super::*;
use crate::ast::*;

fn ok(src: &str) -> Block {
    let p = parse(src, FileId(0));
    assert!(
        p.diags.is_empty(),
        "unexpected errors for {src:?}: {:#?}",
        p.diags
    );
    p.block
}

#[test]
fn parses_rascal_move() {
    let b = ok("move 1,2 to 500, 3 by -250");
    assert_eq!(b.len(), 1);
    match &b[0].kind {
        StmtKind::Robot(RobotStmt::Move { jump: false, groups }) => {
            assert_eq!(groups.len(), 2);
            assert!(!groups[0].target.relative());
            assert!(groups[1].target.relative());
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn minpos_keeps_rascal_meaning() {
    let b = ok("minpos 4 -1000");
    match &b[0].kind {
        StmtKind::Robot(RobotStmt::Prop {
            prop: PropCmd::Minpos,
            servos: ServoList::List(items),
            value: Setting::Value(v),
        }) => {
            assert_eq!(items.len(), 1);
            assert_eq!(v.kind, ExprKind::Int(-1000));
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn one_line_blocks() {
    let b = ok("if d < 0 then move 1 to 0 end");
    assert!(matches!(b[0].kind, StmtKind::If { .. }));
    ok("macro nod; move 2 to 300; move 2 to -300; end; nod 4");
    ok("for i = 1 to 10 step 2 do print(i) end");
    ok("while x do x = false end");
    ok("try error(\"x\") catch e print(e) end");
}

#[test]
fn several_errors_reported() {
    let p = parse("let = 1\nprint(1)\nx = = 2\nmove 1 300\n", FileId(0));
    assert!(p.diags.len() >= 3, "{:#?}", p.diags);
}

#[test]
fn incomplete_input() {
    assert!(parse("func f(x)\n  return x", FileId(0)).incomplete);
    assert!(parse("print(1,", FileId(0)).incomplete);
    assert!(!parse("print(1)", FileId(0)).incomplete);
}

#[test]
fn the_smallest_int_is_a_literal() {
    let b = ok("let m = -9223372036854775808");
    match &b[0].kind {
        StmtKind::Let { value: Some(v), .. } => assert_eq!(v.kind, ExprKind::Int(i64::MIN)),
        other => panic!("{other:?}"),
    }
    // Negated once more it is an expression (that overflows when run).
    let b = ok("x = --9223372036854775808");
    match &b[0].kind {
        StmtKind::Assign { value, .. } => {
            assert!(matches!(&value.kind, ExprKind::Unary(UnOp::Neg, x) if x.kind == ExprKind::Int(i64::MIN)))
        }
        other => panic!("{other:?}"),
    }
    for src in [
        "x = 9223372036854775808",
        "x = 1 - 9223372036854775808",
        "x = -(9223372036854775808)",
    ] {
        let p = parse(src, FileId(0));
        assert_eq!(p.diags.len(), 1, "{src}: {:#?}", p.diags);
        assert_eq!(p.diags[0].message, "integer literal is too large", "{src}");
    }
}

fn messages(src: &str) -> Vec<String> {
    parse(src, FileId(0))
        .diags
        .into_iter()
        .map(|d| d.message)
        .collect()
}

/// Which of a file's parse errors are reported is chosen by what each was
/// found to be: a block cut off where an operand is missing is that one
/// error (not also the block's missing `end`); a block cut off alone is
/// its `end`; a word of rsx as a name is that error alone.
#[test]
fn the_errors_reported_are_chosen_by_kind() {
    assert_eq!(messages("if 1 then\n  print(1 +"), ["unexpected end of input"]);
    assert_eq!(
        messages("if 1 then\n  print(2)\nelse"),
        ["this `if` has no `end`"]
    );
    let word = messages("func f(x, while)\n  return x\nend\n");
    assert_eq!(
        word,
        ["`while` is a word of rsx and cannot be a name"],
        "{word:?}"
    );
}
