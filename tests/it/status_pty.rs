//! On a terminal, a real-time `rsx run` shows a one-line status while the
//! robot works (robot time and the command), and clears it: the program's
//! own output is whole. Driven through a pseudo-terminal (rexpect).

use std::process::Command;

use rexpect::session::{spawn_with_options, Options};

#[test]
fn a_long_command_shows_robot_time_and_the_command() {
    let dir = tempfile::tempdir().expect("a temporary directory");
    let program = dir.path().join("slow.rsx");
    std::fs::write(&program, "print(\"before\")\nwait 15\nprint(\"after\", time())\n").expect("write");
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_rsx"));
    cmd.arg("run")
        .arg(&program)
        .env("TERM", "xterm")
        .env("NO_COLOR", "1");
    let options = Options::new()
        .timeout_ms(Some(30_000))
        .strip_ansi_escape_codes(true);
    let mut p = spawn_with_options(cmd, options).expect("rsx starts on a pty");
    p.exp_string("before").expect("the first line");
    p.exp_string("· wait 15")
        .expect("the status line names the command");
    p.exp_string("after 1500")
        .expect("the program goes on after the wait");
    p.exp_eof().expect("the run ends");
}

#[test]
fn short_commands_and_redirected_output_show_no_status() {
    // Not a terminal: nothing but the program's output on stderr.
    let dir = tempfile::tempdir().expect("a temporary directory");
    let program = dir.path().join("slow.rsx");
    std::fs::write(&program, "wait 6\nprint(\"done\")\n").expect("write");
    let out = Command::new(env!("CARGO_BIN_EXE_rsx"))
        .arg("run")
        .arg(&program)
        .output()
        .expect("rsx runs");
    assert!(out.status.success());
    assert_eq!(String::from_utf8_lossy(&out.stdout), "done\n");
    assert!(out.stderr.is_empty(), "{}", String::from_utf8_lossy(&out.stderr));
}

/// Ctrl-C on the terminal (a real SIGINT from the line discipline) while
/// the status line shows: the run stops at once, the line is cleared
/// before `interrupted` is printed, and the exit code is 130.
#[test]
fn ctrl_c_clears_the_status_line_and_stops_at_once() {
    let dir = tempfile::tempdir().expect("a temporary directory");
    let program = dir.path().join("slow.rsx");
    std::fs::write(&program, "print(\"before\")\nwait 300\nprint(\"never\")\n").expect("write");
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_rsx"));
    cmd.arg("run")
        .arg(&program)
        .env("TERM", "xterm")
        .env("NO_COLOR", "1");
    let options = Options::new().timeout_ms(Some(20_000));
    let mut p = spawn_with_options(cmd, options).expect("rsx starts on a pty");
    p.exp_string("before").expect("the first line");
    p.exp_string("· wait 300").expect("the status line");
    let t0 = std::time::Instant::now();
    p.send_control('c').expect("Ctrl-C");
    let shown = p.exp_string("interrupted").expect("interrupted");
    assert!(
        t0.elapsed() < std::time::Duration::from_secs(2),
        "{:?}",
        t0.elapsed()
    );
    // What came between the status line and `interrupted` clears the line.
    assert!(shown.contains("\u{1b}[2K"), "{shown:?}");
    assert!(!shown.contains("never"));
    p.exp_eof().expect("the run ends");
}

/// `rsx check` says `ok: N files` on a terminal, and nothing when its
/// output is not one (success is the exit code).
#[test]
fn check_sums_up_on_a_terminal_only() {
    let dir = tempfile::tempdir().expect("a temporary directory");
    for name in ["a.rsx", "b.rsx"] {
        std::fs::write(dir.path().join(name), "print(1)\n").expect("write");
    }
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_rsx"));
    cmd.args(["check", "a.rsx", "b.rsx"])
        .current_dir(dir.path())
        .env("TERM", "xterm")
        .env("NO_COLOR", "1");
    let options = Options::new()
        .timeout_ms(Some(30_000))
        .strip_ansi_escape_codes(true);
    let mut p = spawn_with_options(cmd, options).expect("rsx starts on a pty");
    p.exp_string("ok: 2 files").expect("the summary");
    p.exp_eof().expect("the check ends");
    let out = Command::new(env!("CARGO_BIN_EXE_rsx"))
        .args(["check", "a.rsx"])
        .current_dir(dir.path())
        .output()
        .expect("rsx runs");
    assert!(out.status.success());
    assert_eq!(
        (out.stdout.as_slice(), out.stderr.as_slice()),
        (&b""[..], &b""[..])
    );
}
