//! `rsx repl` on a terminal, driven through a pseudo-terminal (rexpect):
//! prompts, the continuation prompt, Tab completion, Ctrl-C during a loop
//! and during a paced wait, Ctrl-C at an empty prompt, Ctrl-D, and history
//! kept across sessions.
//!
//! Every wait has a generous limit (a loaded CI machine is slow), every
//! expected text is one that the typed input does not itself contain (the
//! line editor echoes what is typed), and nothing depends on the terminal
//! size (the pty has none; the editor then assumes 80 columns).

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use rexpect::process::WaitStatus;
use rexpect::session::{spawn_with_options, Options, PtySession};

/// Limit for each expected output.
const TIMEOUT_MS: u64 = 30_000;

struct TempHome(PathBuf);

impl TempHome {
    fn new(name: &str) -> TempHome {
        let p = std::env::temp_dir().join(format!("rsx-repl-pty-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&p);
        std::fs::create_dir_all(&p).expect("a temporary directory");
        TempHome(p)
    }
}

impl Drop for TempHome {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn spawn(home: &Path, args: &[&str]) -> PtySession {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_rsx"));
    cmd.arg("repl")
        .args(args)
        .env("TERM", "xterm")
        .env("NO_COLOR", "1")
        .env("HOME", home)
        .env("XDG_DATA_HOME", home.join("data"))
        .env_remove("COLUMNS")
        .env_remove("LINES");
    let options = Options::new()
        .timeout_ms(Some(TIMEOUT_MS))
        .strip_ansi_escape_codes(true);
    let mut p = spawn_with_options(cmd, options).expect("the REPL starts on a pty");
    p.exp_string("Type :help").expect("the banner");
    prompt(&mut p);
    p
}

fn prompt(p: &mut PtySession) {
    p.exp_string("rsx> ").expect("the prompt");
}

fn send_line(p: &mut PtySession, line: &str) {
    p.send(line).expect("send");
    p.send("\r").expect("send Enter");
    p.flush().expect("flush");
}

/// Leaves with Ctrl-D and checks the exit status.
fn leave(mut p: PtySession) {
    p.send_control('d').expect("Ctrl-D");
    p.exp_eof().expect("the REPL ends on Ctrl-D");
    match p.process().wait() {
        Ok(WaitStatus::Exited(_, code)) => assert_eq!(code, 0, "exit status after Ctrl-D"),
        other => panic!("the REPL did not exit normally: {other:?}"),
    }
}

#[test]
fn prompt_results_and_continuation_prompt() {
    let home = TempHome::new("prompt");
    let mut p = spawn(&home.0, &["--virtual-time"]);
    send_line(&mut p, "let x = 6");
    prompt(&mut p);
    send_line(&mut p, "x * 7");
    p.exp_string("42").expect("the value of an expression");
    prompt(&mut p);
    send_line(&mut p, "func sq(n)");
    p.exp_string("...> ")
        .expect("the continuation prompt after `func`");
    send_line(&mut p, "  return n * n");
    p.exp_string("...> ")
        .expect("the continuation prompt inside the body");
    send_line(&mut p, "end");
    prompt(&mut p);
    send_line(&mut p, "sq(x + 3)");
    p.exp_string("81").expect("the function defined over three lines");
    prompt(&mut p);
    // An error is shown and the session goes on with its state.
    send_line(&mut p, "print(1 / 0)");
    p.exp_string("division by zero").expect("the diagnostic");
    prompt(&mut p);
    send_line(&mut p, "sq(x) + 1");
    p.exp_string("37").expect("state kept after an error");
    prompt(&mut p);
    leave(p);
}

#[test]
fn tab_completes_defined_names_and_keywords() {
    let home = TempHome::new("complete");
    let mut p = spawn(&home.0, &["--virtual-time"]);
    send_line(&mut p, "let zebra_count = 40");
    prompt(&mut p);
    // `zeb` + Tab becomes `zebra_count`: the only name starting so.
    p.send("zeb\t").expect("send");
    p.flush().expect("flush");
    p.exp_string("zebra_count").expect("the completed name");
    send_line(&mut p, " + 2");
    p.exp_string("42").expect("the completed line runs");
    prompt(&mut p);
    // A keyword: `whil` + Tab is `while`.
    p.send("whil\t").expect("send");
    p.flush().expect("flush");
    p.exp_string("while").expect("the completed keyword");
    send_line(&mut p, " false do end");
    prompt(&mut p);
    leave(p);
}

#[test]
fn ctrl_c_stops_a_running_loop_and_keeps_state() {
    let home = TempHome::new("loop");
    let mut p = spawn(&home.0, &["--virtual-time"]);
    send_line(&mut p, "let n = 0");
    prompt(&mut p);
    send_line(&mut p, "print(\"loop\" + \"ing\"); while true do n = n + 1 end");
    // Once the loop has printed, the editor has handed the terminal back.
    p.exp_string("looping").expect("the loop started");
    std::thread::sleep(Duration::from_millis(200));
    p.send_control('c').expect("Ctrl-C");
    p.exp_string("interrupted").expect("the loop is stopped");
    prompt(&mut p);
    send_line(&mut p, "n > 0 and \"still \" + \"here\"");
    p.exp_string("still here").expect("the state after Ctrl-C");
    prompt(&mut p);
    leave(p);
}

#[test]
fn ctrl_c_stops_a_paced_wait_at_once() {
    let home = TempHome::new("wait");
    // Real (paced) robot time: `wait 600` would take a minute.
    let mut p = spawn(&home.0, &[]);
    send_line(&mut p, "print(\"wait\" + \"ing\"); wait 600");
    p.exp_string("waiting").expect("the wait started");
    std::thread::sleep(Duration::from_millis(300));
    let start = Instant::now();
    p.send_control('c').expect("Ctrl-C");
    p.exp_string("interrupted").expect("the wait is stopped");
    assert!(
        start.elapsed() < Duration::from_secs(25),
        "Ctrl-C took {:?}",
        start.elapsed()
    );
    prompt(&mut p);
    send_line(&mut p, "time() < 60000");
    p.exp_string("true")
        .expect("robot time did not run the whole wait");
    prompt(&mut p);
    leave(p);
}

#[test]
fn ctrl_c_at_the_prompt_does_not_leave() {
    let home = TempHome::new("prompt-c");
    let mut p = spawn(&home.0, &["--virtual-time"]);
    p.send_control('c').expect("Ctrl-C");
    p.exp_string("Ctrl-D or :quit leaves").expect("the hint");
    prompt(&mut p);
    // Ctrl-C in a continuation abandons the unfinished entry.
    send_line(&mut p, "if true then");
    p.exp_string("...> ").expect("the continuation prompt");
    p.send_control('c').expect("Ctrl-C");
    prompt(&mut p);
    send_line(&mut p, "20 + 22");
    p.exp_string("42").expect("the REPL is still running");
    prompt(&mut p);
    leave(p);
}

#[test]
fn quit_command_and_history_across_sessions() {
    let home = TempHome::new("history");
    let mut p = spawn(&home.0, &["--virtual-time"]);
    send_line(&mut p, "300 + 33");
    p.exp_string("333").expect("first session");
    prompt(&mut p);
    send_line(&mut p, ":quit");
    p.exp_eof().expect("`:quit` leaves");
    let history = home.0.join("data").join("rsx").join("history");
    let saved = std::fs::read_to_string(&history).expect("the history file is written");
    assert!(saved.contains("300 + 33"), "history file: {saved:?}");

    // A new session recalls the entry with the Up arrow (twice: the last
    // entry was `:quit`).
    let mut p = spawn(&home.0, &["--virtual-time"]);
    p.send("\x1b[A").expect("Up");
    p.flush().expect("flush");
    p.exp_string(":quit").expect("the last entry");
    p.send("\x1b[A").expect("Up");
    p.flush().expect("flush");
    p.exp_string("300 + 33").expect("the recalled entry");
    p.send("\r").expect("Enter");
    p.flush().expect("flush");
    p.exp_string("333").expect("the recalled entry runs");
    prompt(&mut p);
    leave(p);
}
