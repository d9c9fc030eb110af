//! Long flat programs run; deeply nested ones end in one clean diagnostic.
//!
//! Generated programs (too large to keep as golden files) go through the
//! built `rsx` binary: flat operator chains, lists and argument lists of a
//! hundred thousand terms work; brackets, blocks, prefix operators and
//! postfix chains nested a hundred thousand deep are refused with "nested
//! too deeply" (exit 1, never a crash); values nested a million deep are
//! freed without overflowing the stack.

use std::io::Write;
use std::process::{Command, Stdio};

struct Outcome {
    code: Option<i32>,
    stdout: String,
    stderr: String,
}

/// Runs `rsx ARGS FILE` on `program`, written to a temporary file.
fn rsx(args: &[&str], name: &str, program: &str) -> Outcome {
    let dir = std::env::temp_dir().join(format!("rsx-nesting-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join(format!("{name}.rsx"));
    let mut f = std::fs::File::create(&path).expect("temp file");
    f.write_all(program.as_bytes()).expect("write program");
    drop(f);
    let out = Command::new(env!("CARGO_BIN_EXE_rsx"))
        .args(args)
        .arg(&path)
        .env("NO_COLOR", "1")
        .stdin(Stdio::null())
        .output()
        .expect("run rsx");
    let _ = std::fs::remove_file(&path);
    Outcome {
        code: out.status.code(),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

fn run(name: &str, program: &str) -> Outcome {
    rsx(&["run", "--virtual-time"], name, program)
}

const N: usize = 100_000;

fn assert_too_deep(name: &str, program: &str) {
    for args in [&["check"][..], &["run", "--virtual-time"][..]] {
        let o = rsx(args, name, program);
        assert_eq!(
            o.code,
            Some(1),
            "{name} ({args:?}): exit code; stderr: {}",
            o.stderr
        );
        assert!(
            o.stderr.contains("this is nested too deeply"),
            "{name} ({args:?}): {}",
            o.stderr
        );
        assert_eq!(o.stderr.matches("Error:").count(), 1, "{name}: one error only");
        assert!(o.stdout.is_empty(), "{name}: nothing runs");
    }
}

#[test]
fn flat_sum_of_many_terms() {
    let program = format!("print({})\n", vec!["1"; N].join(" + "));
    let o = run("flat_sum", &program);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    assert_eq!(o.stdout.trim(), N.to_string());
}

#[test]
fn long_mixed_chain_keeps_left_to_right_meaning() {
    // 1 + 2 - 3 * 4 + 5 - 6 * 7 ... with the usual precedence, checked
    // against the same sum computed here.
    let mut text = String::from("1");
    let mut total: i64 = 1;
    let mut pending_product: Option<(i64, i64)> = None; // (sign, value)
    for i in 2..5000i64 {
        match i % 3 {
            0 => {
                text.push_str(&format!(" * {i}"));
                let (s, v) = pending_product.take().unwrap_or((1, 0));
                pending_product = Some((s, v * i));
            }
            1 => {
                text.push_str(&format!(" + {i}"));
                if let Some((s, v)) = pending_product.take() {
                    total += s * v;
                }
                pending_product = Some((1, i));
            }
            _ => {
                text.push_str(&format!(" - {i}"));
                if let Some((s, v)) = pending_product.take() {
                    total += s * v;
                }
                pending_product = Some((-1, i));
            }
        }
    }
    if let Some((s, v)) = pending_product {
        total += s * v;
    }
    let o = run("mixed_chain", &format!("print({text})\n"));
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    assert_eq!(o.stdout.trim(), total.to_string());
}

#[test]
fn long_and_or_chains_short_circuit() {
    let ands = vec!["1"; 5000].join(" and ");
    let ors = vec!["0"; 5000].join(" or ");
    let program = format!(
        "print({ands} and \"last\")\nprint({ors} or \"found\")\n\
         print(0 and {})\nprint(1 or {})\n",
        vec!["error(\"evaluated\")"; 5000].join(" and "),
        vec!["error(\"evaluated\")"; 5000].join(" or "),
    );
    let o = run("and_or_chain", &program);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    assert_eq!(o.stdout, "last\nfound\n0\n1\n");
}

#[test]
fn error_inside_a_long_chain_points_at_its_operation() {
    let program = format!("print({} + \"x\" + 1)\n", vec!["1"; 3000].join(" + "));
    let o = run("chain_error", &program);
    assert_eq!(o.code, Some(1));
    assert!(
        o.stderr.contains("cannot apply `+` to int and string"),
        "{}",
        o.stderr
    );
    // The span is the operation that failed: the chain up to `"x"`.
    assert!(o.stderr.contains(":1:7 ]"), "{}", o.stderr);
}

#[test]
fn long_lists_and_argument_lists() {
    let items = (1..=N).map(|i| i.to_string()).collect::<Vec<_>>().join(", ");
    let program = format!("let l = [{items}]\nprint(len(l), l[-1])\nprint(max({items}))\n");
    let o = run("long_lists", &program);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    assert_eq!(o.stdout, format!("{N} {N}\n{N}\n"));
}

#[test]
fn deep_parentheses() {
    assert_too_deep("parens", &format!("print({}1{})\n", "(".repeat(N), ")".repeat(N)));
    assert_too_deep(
        "parens_sum",
        &format!("print({}1{})\n", "(1 + ".repeat(N), ")".repeat(N)),
    );
}

#[test]
fn deep_lists_maps_and_calls() {
    assert_too_deep("lists", &format!("let x = {}{}\n", "[".repeat(N), "]".repeat(N)));
    let n = 20_000;
    assert_too_deep(
        "maps",
        &format!("let x = {}1{}\n", "{a: ".repeat(n), "}".repeat(n)),
    );
    assert_too_deep(
        "calls",
        &format!("print({}1{})\n", "abs(".repeat(n), ")".repeat(n)),
    );
}

#[test]
fn deep_blocks() {
    assert_too_deep(
        "ifs",
        &format!("{}print(1)\n{}", "if true then\n".repeat(N), "end\n".repeat(N)),
    );
    assert_too_deep(
        "funcs",
        &format!("{}{}", "func f()\n".repeat(N), "end\n".repeat(N)),
    );
}

#[test]
fn long_prefix_and_postfix_chains() {
    // Neither brackets nor blocks: the resolver refuses these (one error).
    let n = 20_000;
    assert_too_deep("nots", &format!("print({}true)\n", "not ".repeat(n)));
    assert_too_deep("negs", &format!("let y = 1\nprint({}y)\n", "- ".repeat(n)));
    assert_too_deep("fields", &format!("let m = {{}}\nprint(m{})\n", ".x".repeat(n)));
    assert_too_deep("indexes", &format!("let a = [0]\nprint(a{})\n", "[0]".repeat(n)));
}

/// The limit is exactly 200 for every kind of nesting: 200 levels pass
/// `rsx check` (parser and resolver alike), 201 are refused.
#[test]
fn the_limit_is_exactly_200_for_every_kind() {
    fn nest(open: &str, inner: &str, close: &str, n: usize) -> String {
        format!("{}{inner}{}", open.repeat(n), close.repeat(n))
    }
    let pre = "let x = 0\nlet c = true\nlet m = {}\nfunc f(a) return a end\n";
    type Nest = Box<dyn Fn(usize) -> String>;
    let kinds: Vec<(&str, Nest)> = vec![
        (
            "parentheses",
            Box::new(|n| format!("x = {}", nest("(", "1", ")", n))),
        ),
        ("lists", Box::new(|n| format!("x = {}", nest("[", "1", "]", n)))),
        ("maps", Box::new(|n| format!("x = {}", nest("{a: ", "1", "}", n)))),
        ("calls", Box::new(|n| format!("x = {}", nest("f(", "1", ")", n)))),
        (
            "one-line ifs",
            Box::new(|n| nest("if c then ", "x = 1", " end", n)),
        ),
        (
            "multi-line whiles",
            Box::new(|n| nest("while c do\n", "x = 1", "\nend", n)),
        ),
        (
            "fors",
            Box::new(|n| nest("for i = 1 to 2 do ", "x = 1", " end", n)),
        ),
        ("trys", Box::new(|n| nest("try\n", "x = 1", "\ncatch e\nend", n))),
        ("inner funcs", Box::new(|n| nest("func g() ", "x = 1", " end", n))),
        ("nots", Box::new(|n| format!("x = {}c", "not ".repeat(n)))),
        ("minus signs", Box::new(|n| format!("x = {}1", "- ".repeat(n)))),
        ("field chains", Box::new(|n| format!("x = m{}", ".a".repeat(n)))),
    ];
    for (what, text) in kinds {
        let ok = rsx(&["check"], "limit_200", &format!("{pre}{}\n", text(200)));
        assert_eq!(ok.code, Some(0), "{what}: 200 levels are refused:\n{}", ok.stderr);
        let deep = rsx(&["check"], "limit_201", &format!("{pre}{}\n", text(201)));
        assert_eq!(deep.code, Some(1), "{what}: 201 levels: {}", deep.stderr);
        assert!(
            deep.stderr.contains("this is nested too deeply"),
            "{what}: 201 levels pass"
        );
        assert_eq!(deep.stderr.matches("Error:").count(), 1, "{what}: one error");
    }
}

/// The deepest text the nesting rule admits, of every kind and of every
/// kind inside the others, is parsed and resolved on the stack rsx runs
/// its front end on (`STACK_SIZE`), in whatever build this is. (In a debug
/// build 200 nested blocks need 9 to 16 MiB, more than that 8 MiB: the
/// parser's recursion relies on chumsky's `stacker` to grow the stack, so
/// the nesting rule alone does not make that feature unnecessary.)
#[test]
fn the_deepest_text_the_rule_admits_fits_a_quarter_of_the_stack() {
    const MAX: usize = 200; // the nesting rule's limit (parser::nesting)
    let pre = "let x = 0\nlet c = true\nlet m = {}\nfunc f(a) return a end\n";
    let nest = |open: &str, inner: &str, close: &str, n: usize| {
        format!("{}{inner}{}", open.repeat(n), close.repeat(n))
    };
    let mut texts: Vec<(String, String)> = [
        ("parentheses", format!("x = {}", nest("(", "1", ")", MAX))),
        ("lists", format!("x = {}", nest("[", "1", "]", MAX))),
        ("maps", format!("x = {}", nest("{a: ", "1", "}", MAX))),
        ("calls", format!("x = {}", nest("f(", "1", ")", MAX))),
        ("ifs", nest("if c then ", "x = 1", " end", MAX)),
        ("whiles", nest("while c do\n", "x = 1", "\nend", MAX)),
        ("fors", nest("for i = 1 to 2 do ", "x = 1", " end", MAX)),
        ("trys", nest("try\n", "x = 1", "\ncatch e\nend", MAX)),
        ("funcs", nest("func g() ", "x = 1", " end", MAX)),
        (
            "lambdas",
            format!("x = {}", nest("func () return ", "1", " end", MAX)),
        ),
        ("nots", format!("x = {}c", "not ".repeat(MAX))),
        ("minus signs", format!("x = {}x", "- ".repeat(MAX))),
        ("field chains", format!("x = m{}", ".a".repeat(MAX))),
        ("index chains", format!("x = m{}", "[0]".repeat(MAX))),
    ]
    .into_iter()
    .map(|(k, t)| (k.to_string(), t))
    .collect();
    // Every kind inside the others, round and round, to the limit.
    let opens = ["(", "[", "f(", "{a: ", "not (", "- ("];
    let closes = [")", "]", ")", "}", ")", ")"];
    let mut mixed = String::from("x = ");
    let mut depth = 0;
    let mut stack = Vec::new();
    while depth + 2 <= MAX {
        let k = stack.len() % opens.len();
        mixed.push_str(opens[k]);
        depth += if opens[k].contains(' ') && opens[k].ends_with('(') {
            2
        } else {
            1
        };
        stack.push(closes[k]);
    }
    mixed.push('1');
    while let Some(c) = stack.pop() {
        mixed.push_str(c);
    }
    texts.push(("all kinds inside each other".into(), mixed));
    for (what, text) in texts {
        let program = rsx::run::Program {
            name: "deep.rsx".into(),
            path: None,
            text: format!("{pre}{text}\n"),
        };
        let result = std::thread::Builder::new()
            .stack_size(rsx::cli::STACK_SIZE)
            .spawn(move || {
                rsx::run::load_program(&program)
                    .err()
                    .map(|r| format!("{:?}", r.diags))
            })
            .expect("a thread")
            .join()
            .expect("no panic");
        assert_eq!(result, None, "{what}");
    }
}

#[test]
fn nesting_just_under_the_limit_works() {
    let depth = 150;
    let program = format!(
        "let x = {}1{}\nlet d = 0\nwhile type(x) == \"list\" do x = x[0]; d = d + 1 end\nprint(d, x)\n",
        "[".repeat(depth),
        "]".repeat(depth)
    );
    let o = run("nested_150", &program);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    assert_eq!(o.stdout, format!("{depth} 1\n"));
}

#[test]
fn deeply_nested_values_are_freed() {
    // Three million levels overflowed the interpreter thread's stack when
    // values were freed by recursion.
    let program = "let x = []\nfor i = 1 to 3000000 do x = [x] end\n\
                   let m = {}\nfor i = 1 to 300000 do m = {next: m} end\n\
                   let f = func () return 0 end\n\
                   for i = 1 to 300000 do\n  let g = f\n  f = func () return g() end\nend\n\
                   print(len(x), len(m))\n";
    let o = run("deep_values", program);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    assert_eq!(o.stdout, "1 1\n");
}

/// Broken blocks nested deep: every error is reported once, and each block
/// is parsed once (error recovery used to parse a failed block again, once
/// per level: 2^depth attempts, so these never finished).
#[test]
fn nested_broken_blocks_report_each_error_once() {
    let depth = 150;
    let cases = [
        (
            "end_junk",
            format!("{}{}", "if 1 then\n".repeat(depth), "end x\n".repeat(depth)),
        ),
        (
            "bad_headers",
            format!("{}{}", "while x = do\n".repeat(depth), "end\n".repeat(depth)),
        ),
        (
            "try_without_catch",
            format!("{}{}", "try\n  print(1)\n".repeat(depth), "end\n".repeat(depth)),
        ),
    ];
    for (name, program) in cases {
        let o = rsx(&["check"], name, &program);
        assert_eq!(o.code, Some(1), "{name}");
        assert_eq!(o.stderr.matches("Error:").count(), depth, "{name}: {}", o.stderr);
    }
    // Cut off inside blocks, functions and brackets: one error (two for a
    // function literal inside a call).
    for (name, program) in [
        ("unclosed_ifs", "if true then\n".repeat(depth)),
        ("unclosed_lambdas", "let f = func ()\n".repeat(depth / 2)),
        ("unclosed_calls", "print(func ()\n".repeat(depth / 2)),
        ("unclosed_tries", "try\n  print(1)\ncatch e\n".repeat(depth)),
    ] {
        let o = rsx(&["check"], name, &program);
        // A call cut off inside a function literal reports the innermost
        // bracket and the function it holds: two errors, at the same place.
        let most = if name == "unclosed_calls" { 2 } else { 1 };
        let errors = o.stderr.matches("Error:").count();
        assert!((1..=most).contains(&errors), "{name}: {}", o.stderr);
        // Reported at the innermost block or bracket left open, with where
        // the text ends.
        assert!(
            o.stderr.contains("has no `end`") || o.stderr.contains("is not closed"),
            "{name}: {}",
            o.stderr
        );
        assert!(o.stderr.contains("the text ends here"), "{name}: {}", o.stderr);
    }
}

/// Deeply nested expressions inside a deep recursion: each rsx call is a
/// heap frame, so nesting times depth never reaches the Rust stack.
#[test]
fn nested_expressions_inside_deep_recursion() {
    // 40 brackets and 40 indexes: 80 levels, within the 200 allowed.
    let d = 40;
    let body = format!("{}f(n - 1){}{}", "[".repeat(d), "]".repeat(d), "[0]".repeat(d));
    let program =
        format!("func f(n)\n  if n == 0 then return 0 end\n  return {body} + 1\nend\nprint(f(9999))\n");
    let o = run("deep_recursion_lists", &program);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    assert_eq!(o.stdout, "9999\n");
    // 60 minus signs around 60 brackets: 120 levels.
    let neg = format!("{}f(n - 1){}", "-(".repeat(60), ")".repeat(60));
    let program = format!("func f(n)\n  if n == 0 then return 1 end\n  return {neg}\nend\nprint(f(9999))\n");
    let o = run("deep_recursion_negations", &program);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    assert_eq!(o.stdout, "1\n");
}

/// The call-depth limit is a setting: a clean error with the call's span.
#[test]
fn the_call_depth_limit_is_a_clean_error_and_a_setting() {
    let program = "func f(n)\n  if n == 0 then return 0 end\n  return f(n - 1) + 1\nend\nprint(f(50000))\n";
    let o = run("depth_default", program);
    assert_eq!(o.code, Some(1), "{}", o.stderr);
    assert!(
        o.stderr.contains("calls are nested too deeply (more than 10000)"),
        "{}",
        o.stderr
    );
    assert!(o.stderr.contains(":3:10"), "{}", o.stderr);
    let o = rsx(
        &["run", "--virtual-time", "--max-depth", "60000"],
        "depth_raised",
        program,
    );
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    assert_eq!(o.stdout, "50000\n");
    let o = rsx(
        &["run", "--virtual-time", "--max-depth", "100"],
        "depth_lowered",
        program,
    );
    assert_eq!(o.code, Some(1), "{}", o.stderr);
    assert!(o.stderr.contains("more than 100)"), "{}", o.stderr);
}
