//! The formatter's rules, one by one (docs/editor.md, "Formatter").

use super::{format_source, print_tree, Kind};

fn fmt(src: &str) -> String {
    match format_source(src, Kind::Rsx) {
        Ok(s) => {
            // Every result is a fixed point.
            assert_eq!(
                format_source(&s, Kind::Rsx).as_deref(),
                Ok(s.as_str()),
                "not idempotent"
            );
            s
        }
        Err(d) => panic!("does not format: {d:?}\n{src}"),
    }
}

#[test]
fn spaces_indentation_and_one_statement_per_line() {
    assert_eq!(
        fmt("let  x=1+2*3;y=-x\nif x>1 then print( x ,2) elseif x then z=[ ] else end"),
        "let x = 1 + 2 * 3\ny = -x\nif x > 1 then\n  print(x, 2)\nelseif x then\n  z = []\nelse\nend\n"
    );
    assert_eq!(
        fmt("for i = 1 to 10 step 2 do print(i) end\nwhile not done and n < 10 do n = n+1 end"),
        "for i = 1 to 10 step 2 do\n  print(i)\nend\nwhile not done and n < 10 do\n  n = n + 1\nend\n"
    );
    assert_eq!(
        fmt("try risky() catch e print(e) end\nfunc f(a,b) return a end\nmacro m\nmove 1 to 0\nend"),
        "try\n  risky()\ncatch e\n  print(e)\nend\nfunc f(a, b)\n  return a\nend\nmacro m\n  move 1 to 0\nend\n"
    );
}

#[test]
fn keywords_lower_case_names_and_literals_as_written() {
    assert_eq!(
        fmt("LET Speed = 80: Print(SPEED, 1e3, 0.50, 007, \"\\t\", ON, True)"),
        "let Speed = 80\nPrint(SPEED, 1e3, 0.50, 007, \"\\t\", on, true)\n"
    );
    assert_eq!(
        fmt("MOVE All To InitPos\nDIGOUT 1 ON"),
        "move all to initpos\ndigout 1 on\n"
    );
    // The Rascal shape of motion and the repeat count with its sign.
    assert_eq!(
        fmt("move 1 to 500,2 to -250\njump 3,4 by +10\nmaxspd ALL default\nsway -2\nnod +3"),
        "move 1 to 500, 2 to -250\njump 3, 4 by 10\nmaxspd all default\nsway -2\nnod +3\n"
    );
    // A bracketed count after a space is a repeat, brackets right after
    // the name a call: the space is kept (`lower (n + 1)` ≠ `lower(n + 1)`).
    assert_eq!(
        fmt("lower  (n+1)\nlower(n+1)\nf (x)\nprint(f (x))"),
        "lower (n + 1)\nlower(n + 1)\nf (x)\nprint(f(x))\n"
    );
    assert_eq!(
        fmt("w = {end: 1, \"s\": 2, (q): 3, Key: 4}"),
        "w = {end: 1, \"s\": 2, (q): 3, Key: 4}\n"
    );
    // A key ending with a function's `end` keeps its parentheses: `end:`
    // would be a word.
    assert_eq!(
        fmt("w = {(func () return 1 end): 1}"),
        "w = {(func () return 1 end): 1}\n"
    );
}

#[test]
fn parentheses_written_are_kept_and_needed_ones_added() {
    assert_eq!(fmt("y = (a+b)*c - (d)"), "y = (a + b) * c - (d)\n");
    assert_eq!(
        fmt("x = a - (b - c)\nx = (-1).x\nx = not (a == b)"),
        "x = a - (b - c)\nx = (-1).x\nx = not (a == b)\n"
    );
    // A tree built without a text gets just the parentheses it needs.
    let parsed = crate::parser::parse("x = (a - (b - c)) * -(d.e) + (-1)[0]", crate::source::FileId(0));
    assert_eq!(print_tree(&parsed.block), "x = (a - (b - c)) * -d.e + (-1)[0]\n");
}

#[test]
fn comments_stay_where_they_were() {
    let src = "# header\n\nx = 1 # one\nif x then # why\n  # first\n  a = 1\n  # before else\nelse # in else\n  c = 3\n  # last\nend # after\n# the end\n";
    assert_eq!(fmt(src), src);
    // In lists and after operators and motion commas, the expression breaks.
    assert_eq!(
        fmt("x = [1,2,  # after two\n  3]"),
        "x = [\n  1,\n  2, # after two\n  3,\n]\n"
    );
    assert_eq!(fmt("let x = 1 + # more\n  2"), "let x = 1 + # more\n  2\n");
    assert_eq!(
        fmt("move 1 to 5, # first\n 2 to 6"),
        "move 1 to 5, # first\n  2 to 6\n"
    );
    assert_eq!(
        fmt("f(\n  # why\n  a, # a\n  b\n  # after b\n)"),
        "f(\n  # why\n  a, # a\n  b,\n  # after b\n)\n"
    );
    // Where no line break may go, the comment gets a line of its own
    // after the statement.
    assert_eq!(fmt("x = (1 # one\n) + 2\ny = 3"), "x = (1) + 2\n# one\ny = 3\n");
}

#[test]
fn blank_lines_kept_once_and_not_at_block_edges() {
    assert_eq!(
        fmt("\n\na = 1\n\n\n\nb = 2\nif a then\n\n  c = 3\n\nend\n\n\n"),
        "a = 1\n\nb = 2\nif a then\n  c = 3\nend\n"
    );
}

#[test]
fn long_lines_break_at_the_width() {
    let args: Vec<String> = (1..=12).map(|i| format!("argument_{i}")).collect();
    let src = format!("print({})", args.join(", "));
    let want = format!(
        "print(\n{}\n)\n",
        args.iter()
            .map(|a| format!("  {a},"))
            .collect::<Vec<_>>()
            .join("\n")
    );
    assert_eq!(fmt(&src), want);
    let terms: Vec<String> = (1..=12).map(|i| format!("value_number_{i}")).collect();
    let out = fmt(&format!("total = {}", terms.join(" + ")));
    assert!(
        out.starts_with("total = value_number_1 +\n  value_number_2 +\n"),
        "{out}"
    );
    assert!(out.lines().all(|l| l.len() <= super::WIDTH));
    // The first line of a block continues further in than its body.
    let conds: Vec<String> = (1..=8).map(|i| format!("condition_number_{i}")).collect();
    let out = fmt(&format!("if {} then\n  go()\nend", conds.join(" and ")));
    assert!(
        out.starts_with("if condition_number_1 and\n    condition_number_2 and\n"),
        "{out}"
    );
    assert!(out.ends_with(" then\n  go()\nend\n"), "{out}");
    // A function as the last argument keeps the call on its first line.
    assert_eq!(
        fmt("world.goto(\"target\", func (p)\n  print(p)\nend)"),
        "world.goto(\"target\", func (p)\n  print(p)\nend)\n"
    );
    assert_eq!(
        fmt("let f = func (x) return x*2 end"),
        "let f = func (x) return x * 2 end\n"
    );
}

#[test]
fn line_ends_and_byte_order_mark_are_kept() {
    assert_eq!(fmt("a=1\r\nb=2\r\n"), "a = 1\r\nb = 2\r\n");
    assert_eq!(fmt("\u{feff}a=1\n"), "\u{feff}a = 1\n");
    assert_eq!(fmt(""), "");
    assert_eq!(fmt("\n\n# only\n"), "# only\n");
}

#[test]
fn what_does_not_parse_is_refused_and_plain_rascal_left_alone() {
    let err = format_source("let x = (1 +\nprint(x)\n", Kind::Rsx).expect_err("does not parse");
    assert!(!err.is_empty() && err.iter().all(|d| d.span.is_some()), "{err:?}");
    let rbx = "MOVE 1 TO 500 :  nod  2\n\tnod\t3\n";
    assert_eq!(format_source(rbx, Kind::Rascal).as_deref(), Ok(rbx));
    assert_eq!(Kind::for_path(std::path::Path::new("a/b.RBX")), Kind::Rascal);
    assert_eq!(Kind::for_path(std::path::Path::new("x.rbxScript")), Kind::Rascal);
    assert_eq!(Kind::for_path(std::path::Path::new("x.rsx")), Kind::Rsx);
}

#[test]
fn a_result_that_would_mean_something_else_is_refused() {
    let before = crate::parser::parse("x = 1 # c\n", crate::source::FileId(0)).block;
    let comments = super::trivia::Trivia::new("x = 1 # c\n").all_comments().to_vec();
    let text = "x = 1 # c\n";
    assert!(super::check_same(&before, text, &comments, "x = 1 # c\n").is_ok());
    assert!(super::check_same(&before, text, &comments, "x = 2 # c\n").is_err());
    assert!(super::check_same(&before, text, &comments, "x = 1\n").is_err());
    assert!(super::check_same(&before, text, &comments, "x = (1\n").is_err());
    // Spelling and a count's `+` are part of what a program means.
    assert!(super::check_same(&before, text, &comments, "X = 1 # c\n").is_err());
    let before = crate::parser::parse("x +1\n", crate::source::FileId(0)).block;
    assert!(super::check_same(&before, "x +1\n", &[], "x +1\n").is_ok());
    assert!(super::check_same(&before, "x +1\n", &[], "x 1\n").is_err());
}
