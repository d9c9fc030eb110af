//! A reader that stops reading (`rsx run x.rsx --target emit | head -5`):
//! rsx ends quietly, with exit code 0 and nothing on stderr, whether the
//! closed output was the emitted Rascal of a `.rsx` or a `.rbx` program,
//! a program's `print`, the REPL's results or a compiled script. Every
//! program here would run forever (or far longer than the deadline) if the
//! closed pipe did not end it.

use std::io::{BufRead, BufReader, Write};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Runs rsx in `dir`, reads the first line of its stdout, closes the pipe
/// and waits for rsx to end; its exit code and stderr.
fn first_line_then_close(dir: &Path, args: &[&str], stdin: Option<String>) -> (String, Option<i32>, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_rsx"))
        .args(args)
        .current_dir(dir)
        .env("NO_COLOR", "1")
        .stdin(if stdin.is_some() {
            Stdio::piped()
        } else {
            Stdio::null()
        })
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("rsx starts");
    if let Some(text) = stdin {
        let mut input = child.stdin.take().expect("stdin");
        // The REPL may stop reading once its output is closed.
        std::thread::spawn(move || {
            let _ = input.write_all(text.as_bytes());
        });
    }
    let mut first = String::new();
    {
        let mut out = BufReader::new(child.stdout.take().expect("stdout"));
        out.read_line(&mut first).expect("a first line");
    }
    let deadline = Instant::now() + Duration::from_secs(30);
    let status = loop {
        if let Some(s) = child.try_wait().expect("wait") {
            break s;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            panic!("{args:?}: still running 30 s after its output was closed");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let mut err = String::new();
    let _ = std::io::Read::read_to_string(&mut child.stderr.take().expect("stderr"), &mut err);
    (first, status.code(), err)
}

fn dir_with(files: &[(&str, &str)]) -> tempfile::TempDir {
    let dir = tempfile::tempdir().expect("a temporary directory");
    for (name, text) in files {
        std::fs::write(dir.path().join(name), text).expect("write a file");
    }
    dir
}

#[test]
fn emitted_rascal_to_a_closed_pipe_ends_quietly() {
    let dir = dir_with(&[
        (
            "sway.rsx",
            "while true do\n  move 1 to 100\n  move 1 to -100\nend\n",
        ),
        (
            "sway.rbx",
            "macro sway\nmove 1 to 100\nmove 1 to -100\nend\nsway 0\n",
        ),
    ]);
    for file in ["sway.rsx", "sway.rbx"] {
        let (first, code, err) = first_line_then_close(
            dir.path(),
            &["run", file, "--target", "emit", "--virtual-time"],
            None,
        );
        assert_eq!(first, "move 1 to 100\n", "{file}");
        assert_eq!((code, err.as_str()), (Some(0), ""), "{file}");
    }
}

#[test]
fn printing_to_a_closed_pipe_ends_quietly() {
    let dir = dir_with(&[(
        "count.rsx",
        "let i = 0\nwhile true do\n  print(i)\n  i = i + 1\nend\n",
    )]);
    let (first, code, err) = first_line_then_close(dir.path(), &["run", "count.rsx"], None);
    assert_eq!(first, "0\n");
    assert_eq!((code, err.as_str()), (Some(0), ""));
    // The REPL with piped input: results and prints to a closed pipe.
    let lines = "print(7)\n".repeat(200_000);
    let (first, code, err) = first_line_then_close(dir.path(), &["repl"], Some(lines));
    assert_eq!(first, "7\n");
    assert_eq!((code, err.as_str()), (Some(0), ""));
}

#[test]
fn a_compiled_script_to_a_closed_pipe_ends_quietly() {
    // About 300 KB of script: more than a pipe holds, so the write meets
    // the closed pipe.
    let dir = dir_with(&[("long.rsx", "for i = 1 to 20000 do move 1 to i % 1000 end\n")]);
    let (first, code, err) = first_line_then_close(dir.path(), &["compile", "long.rsx"], None);
    assert_eq!(first, "move 1 to 1\n");
    assert_eq!((code, err.as_str()), (Some(0), ""));
}

#[test]
fn an_error_with_the_output_open_is_still_reported() {
    let dir = dir_with(&[("bad.rsx", "print(\"before\")\nmove 9 to 0\n")]);
    let (first, code, err) = first_line_then_close(dir.path(), &["run", "bad.rsx", "--virtual-time"], None);
    assert_eq!(first, "before\n");
    assert_eq!(code, Some(1));
    assert!(err.contains("servo 9 does not exist"), "{err}");
}
