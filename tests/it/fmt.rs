//! `rsx fmt` (docs/editor.md, "Formatter"), over the whole corpus and
//! through the built binary:
//! - idempotent: formatting a formatted program changes nothing, for every
//!   example, every golden case (and the files they import) and every
//!   program in the documentation;
//! - comments kept: the same comment texts before and after;
//! - meaning kept: the golden suite formatted in place (with `rsx fmt` on
//!   a copy) still passes, but for the cases listed in [`MOVED_POSITIONS`];
//! - the command line: stdin to stdout, in place, `--check`, exit codes,
//!   programs that do not parse never rewritten, plain Rascal left alone.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use rsx::fmt::{format_source, Kind};
use rsx::source::FileId;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn rsx_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.expect("a directory entry").path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            rsx_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rsx") {
            out.push(p);
        }
    }
}

fn comment_texts(text: &str) -> Vec<String> {
    let mut v: Vec<String> = rsx::lexer::comments(text, FileId(0))
        .iter()
        .map(|s| text[s.range()].trim_end().to_string())
        .collect();
    v.sort();
    v
}

/// Formats `text`; if it parses, the result must be a fixed point and
/// keep every comment. Whether it parsed.
fn check_idempotent(name: &str, text: &str) -> Result<bool, String> {
    let parses = rsx::parser::parse(text, FileId(0)).diags.is_empty();
    match format_source(text, Kind::Rsx) {
        Ok(once) => {
            if !parses {
                return Err(format!("{name}: formatted although it does not parse"));
            }
            let twice = format_source(&once, Kind::Rsx)
                .map_err(|d| format!("{name}: the formatted text does not format: {d:?}\n{once}"))?;
            if twice != once {
                return Err(format!(
                    "{name}: not idempotent\n--- once ---\n{once}--- twice ---\n{twice}"
                ));
            }
            if comment_texts(text) != comment_texts(&once) {
                return Err(format!("{name}: the comments differ\n{once}"));
            }
            Ok(true)
        }
        Err(d) if parses => Err(format!("{name}: parses but does not format: {d:?}")),
        Err(_) => Ok(false),
    }
}

#[test]
fn idempotent_on_every_example_golden_case_and_stdlib_module() {
    let mut files = Vec::new();
    for d in ["examples", "tests/golden", "stdlib"] {
        rsx_files(&repo().join(d), &mut files);
    }
    let mut failures = Vec::new();
    let mut formatted = 0;
    for f in &files {
        let text = std::fs::read_to_string(f).expect("readable");
        match check_idempotent(&f.display().to_string(), &text) {
            Ok(true) => formatted += 1,
            Ok(false) => {}
            Err(m) => failures.push(m),
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
    // Every program that parses formats: most of the corpus.
    assert!(
        formatted > 250,
        "only {formatted} of {} files formatted",
        files.len()
    );
}

#[test]
fn idempotent_on_every_program_in_the_documentation() {
    let mut pages = vec![repo().join("README.md")];
    for e in std::fs::read_dir(repo().join("docs")).expect("docs/").flatten() {
        if e.path().extension().is_some_and(|x| x == "md") {
            pages.push(e.path());
        }
    }
    pages.sort();
    let mut failures = Vec::new();
    let mut formatted = 0;
    for page in &pages {
        for b in crate::docs_examples::blocks(page) {
            if b.kind != "rsx" && b.kind != "fmt" {
                continue;
            }
            match check_idempotent(&b.at, &b.text) {
                Ok(true) => formatted += 1,
                Ok(false) => {}
                Err(m) => failures.push(m),
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
    assert!(
        formatted > 25,
        "only {formatted} documentation programs formatted"
    );
}

/// Golden cases whose expected diagnostics name line and column positions
/// (and show source lines) that the new layout moves, mostly because a
/// one-line block (`try f() catch e print(e) end`) opens up. Each must
/// still give the same output and exit code, and the same diagnostics:
/// the same messages, labels, hints and notes, only elsewhere.
const MOVED_POSITIONS: &[&str] = &[
    "builtins/abs.rsx",
    "builtins/assert.rsx",
    "builtins/error.rsx",
    "builtins/float.rsx",
    "builtins/floor_ceil_round.rsx",
    "builtins/int.rsx",
    "builtins/keys_has.rsx",
    "builtins/len.rsx",
    "builtins/min_max.rsx",
    "builtins/pos_prop.rsx",
    "builtins/push_pop.rsx",
    "builtins/random_bounds.rsx",
    "builtins/range.rsx",
    "builtins/sensor.rsx",
    "builtins/sqrt.rsx",
    "builtins/synchronize.rsx",
    "compile/refuse_caught.rsx",
    "compile/refuse_clock_caught.rsx",
    "compile/refuse_write_caught.rsx",
    "errors/arity_func.rsx",
    "errors/arity_runtime.rsx",
    "errors/call_non_function.rsx",
    "errors/digout_list.rsx",
    "errors/division_by_zero.rsx",
    "errors/duplicate_definitions.rsx",
    "errors/duplicate_servo.rsx",
    "errors/for_never_ends.rsx",
    "errors/for_range_types.rsx",
    "errors/import_missing.rsx",
    "errors/index_out_of_range.rsx",
    "errors/int_overflow.rsx",
    "errors/jumps_outside.rsx",
    "errors/macro_self_indirect.rsx",
    "errors/macro_self_through_func.rsx",
    "errors/maxspd_zero.rsx",
    "errors/missing_key.rsx",
    "errors/module_name_taken.rsx",
    "errors/motion_by_out_of_range.rsx",
    "errors/motion_out_of_range.rsx",
    "errors/mutual_recursion.rsx",
    "errors/names_as_spelled.rsx",
    "errors/nan_compare.rsx",
    "errors/nested_definitions_twice.rsx",
    "errors/runtime_names_as_spelled.rsx",
    "errors/servo_zero_and_digout.rsx",
    "errors/undeclared.rsx",
    "errors/wrong_types.rsx",
    "lang/try_catch.rsx",
    "rascal/i08_duplicate_servo.rsx",
    "rascal/i09_duplicate_digout.rsx",
    "rascal/i11_macro_recursion.rsx",
    "rascal/i12_nested_macro.rsx",
    "rascal/v23_repeat_forever.rsx",
];

/// What a rendered diagnostic says, without where: per diagnostic, its
/// message line, then its labels, hints and notes (sorted: they come in
/// the order of their positions).
fn messages(stderr: &str) -> Vec<Vec<String>> {
    let mut out: Vec<Vec<String>> = Vec::new();
    for line in stderr.lines() {
        if !line.starts_with(|c: char| c.is_whitespace() || ('\u{2500}'..='\u{257f}').contains(&c)) {
            out.push(vec![line.to_string()]);
            continue;
        }
        let said = if let Some(at) = line.find('\u{2570}') {
            line[at + '\u{2570}'.len_utf8()..]
                .trim_start_matches('\u{2500}')
                .trim()
        } else if let Some(at) = line.find("Help: ").or_else(|| line.find("Note: ")) {
            line[at..].trim()
        } else {
            ""
        };
        if let (false, Some(last)) = (said.is_empty(), out.last_mut()) {
            last.push(said.to_string());
        }
    }
    for d in &mut out {
        d[1..].sort();
    }
    out
}

fn copy_tree(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).expect("mkdir");
    for e in std::fs::read_dir(from).expect("readable").flatten() {
        let p = e.path();
        let dest = to.join(e.file_name());
        if p.is_dir() {
            copy_tree(&p, &dest);
        } else {
            std::fs::copy(&p, &dest).expect("copy");
        }
    }
}

#[test]
fn the_golden_suite_formatted_in_place_still_passes() {
    // The cases import and run examples/ as `../../../examples/...`: the
    // copy keeps that layout, and the examples are formatted too.
    let dir = tempfile::tempdir().expect("a temporary directory");
    let golden = dir.path().join("tests/golden");
    copy_tree(&repo().join("tests/golden"), &golden);
    copy_tree(&repo().join("examples"), &dir.path().join("examples"));
    let mut files = Vec::new();
    rsx_files(&golden, &mut files);
    rsx_files(&dir.path().join("examples"), &mut files);
    let before: Vec<String> = files
        .iter()
        .map(|f| std::fs::read_to_string(f).expect("readable"))
        .collect();
    // `rsx fmt` rewrites them all at once; some do not parse (exit 2).
    let out = Command::new(env!("CARGO_BIN_EXE_rsx"))
        .arg("fmt")
        .args(&files)
        .env("NO_COLOR", "1")
        .output()
        .expect("rsx runs");
    assert_eq!(
        out.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut changed = 0;
    for (f, old) in files.iter().zip(&before) {
        let now = std::fs::read_to_string(f).expect("readable");
        match format_source(old, Kind::Rsx) {
            Ok(want) => {
                assert_eq!(now, want, "{}: rewritten as format_source says", f.display());
                changed += usize::from(now != *old);
            }
            Err(_) => assert_eq!(&now, old, "{}: does not parse, so is left as it was", f.display()),
        }
    }
    assert!(
        changed > 20,
        "only {changed} cases changed: the test tests little"
    );
    let cases = rsx::golden::collect(std::slice::from_ref(&golden)).expect("the cases");
    assert!(cases.len() > 250, "{} cases", cases.len());
    let rel = |p: &Path| p.strip_prefix(&golden).unwrap_or(p).display().to_string();
    let mut failures = Vec::new();
    let mut moved_seen = Vec::new();
    for case in &cases {
        let name = rel(case);
        let result = rsx::golden::check_case(case, false);
        let moved = MOVED_POSITIONS.contains(&name.as_str());
        match result.status {
            rsx::golden::Status::Passed => {
                assert!(!moved, "{name} passes: take it off MOVED_POSITIONS");
            }
            rsx::golden::Status::Failed(why) if moved => {
                assert!(
                    why.iter().all(|w| w.starts_with("stderr")),
                    "{name} differs in more than where its errors are: {why:?}"
                );
                let expected = std::fs::read_to_string(case.with_extension("stderr")).unwrap_or_default();
                let got = rsx::golden::run_case(case).expect("the case runs").stderr;
                assert!(
                    !messages(&expected).is_empty(),
                    "{name}: no diagnostics in {expected}"
                );
                assert_eq!(
                    messages(&got),
                    messages(&expected),
                    "{name}: other diagnostics\n{got}"
                );
                moved_seen.push(name);
            }
            other => failures.push(format!("{name}: {other:?}")),
        }
    }
    assert!(
        failures.is_empty(),
        "formatting changed these cases:\n{}",
        failures.join("\n")
    );
    assert_eq!(moved_seen.len(), MOVED_POSITIONS.len(), "{moved_seen:?}");
}

struct Out {
    code: Option<i32>,
    stdout: String,
    stderr: String,
}

fn rsx_fmt(dir: &Path, args: &[&str], stdin: &str) -> Out {
    use std::io::Write;
    let mut child = Command::new(env!("CARGO_BIN_EXE_rsx"))
        .arg("fmt")
        .args(args)
        .current_dir(dir)
        .env("NO_COLOR", "1")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("rsx runs");
    if let Some(mut i) = child.stdin.take() {
        i.write_all(stdin.as_bytes()).expect("write stdin");
    }
    let out = child.wait_with_output().expect("rsx ends");
    Out {
        code: out.status.code(),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

const MESSY: &str = "let  x=1 # one\nif x>0 then print( x ) end\n";
const TIDY: &str = "let x = 1 # one\nif x > 0 then\n  print(x)\nend\n";
const BROKEN: &str = "print((1 + 2)\n";

#[test]
fn standard_input_to_standard_output() {
    let dir = tempfile::tempdir().expect("tempdir");
    for args in [&[][..], &["-"]] {
        let o = rsx_fmt(dir.path(), args, MESSY);
        assert_eq!(
            (o.code, o.stdout.as_str(), o.stderr.as_str()),
            (Some(0), TIDY, ""),
            "{args:?}"
        );
    }
    let o = rsx_fmt(dir.path(), &["--check"], MESSY);
    assert_eq!((o.code, o.stdout.as_str()), (Some(1), "<stdin>\n"));
    let o = rsx_fmt(dir.path(), &["--check", "-"], TIDY);
    assert_eq!((o.code, o.stdout.as_str()), (Some(0), ""));
    // A program that does not parse: the usual diagnostic, exit 2, no output.
    let o = rsx_fmt(dir.path(), &[], BROKEN);
    assert_eq!((o.code, o.stdout.as_str()), (Some(2), ""));
    assert!(o.stderr.contains("<stdin>:1:"), "{}", o.stderr);
    // Plain Rascal comes back as it was.
    let rbx = "MOVE 1 TO 500 :  nod  2\n";
    let o = rsx_fmt(dir.path(), &["--rascal"], rbx);
    assert_eq!((o.code, o.stdout.as_str()), (Some(0), rbx));
}

#[test]
fn files_in_place_and_check() {
    let dir = tempfile::tempdir().expect("tempdir");
    let p = |n: &str| dir.path().join(n);
    let read = |n: &str| std::fs::read_to_string(dir.path().join(n)).expect("readable");
    std::fs::write(p("messy.rsx"), MESSY).expect("write");
    std::fs::write(p("tidy.rsx"), TIDY).expect("write");
    std::fs::write(p("broken.rsx"), BROKEN).expect("write");
    std::fs::write(p("plain.rbx"), "move 1 to 500:nod  2\n").expect("write");

    // --check rewrites nothing and lists what would change.
    let o = rsx_fmt(dir.path(), &["--check", "messy.rsx", "tidy.rsx", "plain.rbx"], "");
    assert_eq!(
        (o.code, o.stdout.as_str()),
        (Some(1), "messy.rsx\n"),
        "{}",
        o.stderr
    );
    assert!(
        o.stderr.contains("plain.rbx is plain Rascal: left as it is"),
        "{}",
        o.stderr
    );
    assert_eq!(read("messy.rsx"), MESSY);
    let o = rsx_fmt(dir.path(), &["--check", "tidy.rsx"], "");
    assert_eq!((o.code, o.stdout.as_str(), o.stderr.as_str()), (Some(0), "", ""));

    // A file that does not parse: exit 2 and its diagnostic, with --check
    // or without, and it is never rewritten; the other files still are.
    let o = rsx_fmt(dir.path(), &["--check", "broken.rsx", "messy.rsx"], "");
    assert_eq!((o.code, o.stdout.as_str()), (Some(2), "messy.rsx\n"));
    assert!(o.stderr.contains("broken.rsx:1:"), "{}", o.stderr);
    let o = rsx_fmt(dir.path(), &["broken.rsx", "messy.rsx", "plain.rbx"], "");
    assert_eq!(o.code, Some(2), "{}", o.stderr);
    assert_eq!(read("broken.rsx"), BROKEN);
    assert_eq!(read("messy.rsx"), TIDY);
    assert_eq!(read("plain.rbx"), "move 1 to 500:nod  2\n");

    // In place: exit 0, nothing printed, and formatted files stay as they are.
    std::fs::write(p("messy.rsx"), MESSY).expect("write");
    let o = rsx_fmt(dir.path(), &["messy.rsx", "tidy.rsx"], "");
    assert_eq!((o.code, o.stdout.as_str(), o.stderr.as_str()), (Some(0), "", ""));
    assert_eq!(read("messy.rsx"), TIDY);
    assert_eq!(read("tidy.rsx"), TIDY);
    // The atomic write leaves no temporary file behind.
    let mut names: Vec<String> = std::fs::read_dir(dir.path())
        .expect("readable")
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["broken.rsx", "messy.rsx", "plain.rbx", "tidy.rsx"]);

    // A file that cannot be read is exit 2 too.
    let o = rsx_fmt(dir.path(), &["missing.rsx"], "");
    assert_eq!(o.code, Some(2));
    assert!(o.stderr.contains("cannot read missing.rsx"), "{}", o.stderr);
    std::fs::write(p("latin1.rsx"), b"print(\"\xe9\")\n").expect("write");
    let o = rsx_fmt(dir.path(), &["--check", "latin1.rsx"], "");
    assert_eq!(o.code, Some(2));
    assert!(o.stderr.contains("not UTF-8"), "{}", o.stderr);
}
