//! Values nested far deeper than any recursion could follow compare, order
//! and print right, through the built `rsx` binary in its own process (the
//! process's real stack, not a test thread's): lists nested 50 000 deep
//! (the depth that used to answer `==` wrongly) and a million deep (a
//! recursive walk would overflow the 64 MiB command thread long before).

use std::io::Write;
use std::process::{Command, Stdio};

/// Runs `rsx run` on `program` (a temporary file); exit code and stdout,
/// with stderr in the panic message when the exit code is not 0.
fn run(program: &str) -> String {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("deep.rsx");
    let mut f = std::fs::File::create(&path).expect("temp file");
    f.write_all(program.as_bytes()).expect("write program");
    drop(f);
    let out = Command::new(env!("CARGO_BIN_EXE_rsx"))
        .arg("run")
        .arg(&path)
        .env("NO_COLOR", "1")
        .stdin(Stdio::null())
        .output()
        .expect("run rsx");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    assert!(stderr.is_empty(), "{stderr}");
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// A program building `a`, `b` (equal, around `[]`), `one` and `two`
/// (around 1 and 2) nested `depth` deep, then running `tail`.
fn deep(depth: u32, tail: &str) -> String {
    format!(
        "let a = []\nlet b = []\nlet one = 1\nlet two = 2\n\
         for i = 1 to {depth} do a = [a]; b = [b]; one = [one]; two = [two] end\n{tail}"
    )
}

#[test]
fn lists_50000_deep_compare_and_order() {
    let out = run(&deep(
        50_000,
        "print(a == b, a != b, a == [b], one < two, two <= one, one == one)\n",
    ));
    assert_eq!(out, "true false false true false true\n");
}

#[test]
fn lists_50000_deep_print_in_full() {
    let out = run(&deep(
        50_000,
        "print(one)\nprint(str(one) == str(two), len(str(a)))\n",
    ));
    let expected = format!("{}1{}\nfalse 100002\n", "[".repeat(50_000), "]".repeat(50_000));
    assert!(out == expected, "the output is not the list in full");
}

#[test]
fn lists_a_million_deep_compare_order_and_print() {
    let out = run(&deep(
        1_000_000,
        "print(a == b, one < two, two > one, len(str(one)), str(one) == str(two))\n",
    ));
    assert_eq!(out, "true true true 2000001 false\n");
}

#[test]
fn maps_half_a_million_deep_compare_and_print() {
    let out = run("let m = {}\nlet n = {}\n\
         for i = 1 to 500000 do m = {next: m}; n = {next: n} end\n\
         print(m == n, m == {next: n}, len(str(m)))\n");
    // `{"next": ` is 9 bytes, `}` one, the innermost `{}` two.
    assert_eq!(out, "true false 5000002\n");
}
