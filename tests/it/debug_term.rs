//! `rsx debug` both ways: commands piped in (each echoed after the prompt,
//! the program's exit code at the end), and typed on a terminal through a
//! pseudo-terminal (the line editor's prompt, Ctrl-C stopping a running
//! loop, `quit`). The sessions of docs/debugging.md are more of the piped
//! kind (tests/it/docs_examples.rs).

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> TempDir {
        let p = std::env::temp_dir().join(format!("rsx-debug-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&p);
        std::fs::create_dir_all(&p).expect("a temporary directory");
        TempDir(p)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Runs `rsx debug FILE --virtual-time` in `dir` with `input` piped; the
/// exit code, stdout and stderr.
fn piped(dir: &Path, file: &str, input: &str, extra: &[&str]) -> (i32, String, String) {
    use std::io::Write;
    let mut child = Command::new(env!("CARGO_BIN_EXE_rsx"))
        .args(["debug", file, "--virtual-time"])
        .args(extra)
        .current_dir(dir)
        .env("NO_COLOR", "1")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("rsx debug starts");
    child
        .stdin
        .take()
        .expect("stdin")
        .write_all(input.as_bytes())
        .expect("write the commands");
    let out = child.wait_with_output().expect("rsx debug ends");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

const PROGRAM: &str = "\
func area(w, h)
  let a = w * h
  return a
end
let sizes = [[2, 3], [4, 5]]
let total = 0
for s in sizes do
  total = total + area(s[0], s[1])
end
print(\"total\", total)
";

#[test]
fn a_piped_session_reads_as_a_transcript_and_ends_with_the_exit_code() {
    let dir = TempDir::new("piped");
    std::fs::write(dir.0.join("area.rsx"), PROGRAM).expect("write");
    let input =
        "break 2 if w == 4\nrun\nwhere\nlocals\nprint a\nnext\nprint a + 1\nfinish\nprint total\ncontinue\n";
    let (code, out, err) = piped(&dir.0, "area.rsx", input, &[]);
    assert_eq!(code, 0, "{out}{err}");
    let expected = "\
(rsx) break 2 if w == 4
breakpoint 1 at area.rsx:2
(rsx) run
breakpoint 1: area at area.rsx:2
    2    let a = w * h
(rsx) where
area.rsx:2 in area
area.rsx:8 in main
(rsx) locals
w = 4
h = 5
(rsx) print a
error: there is no variable `a` here
(rsx) next
area at area.rsx:3
    3    return a
(rsx) print a + 1
21
(rsx) finish
main at area.rsx:8
    8    total = total + area(s[0], s[1])
(rsx) print total
6
(rsx) continue
total 26
the program ended with exit code 0
";
    assert_eq!(out, expected);
    assert_eq!(err, "");
}

#[test]
fn quitting_a_stopped_program_ends_it_as_interrupted() {
    let dir = TempDir::new("quit");
    std::fs::write(dir.0.join("area.rsx"), PROGRAM).expect("write");
    let (code, out, err) = piped(&dir.0, "area.rsx", "break 3\nrun\nquit\n", &[]);
    assert_eq!(code, 130, "{out}{err}");
    assert!(!out.contains("total"), "the program did not go on: {out}");
    assert!(out.ends_with("the program ended with exit code 130\n"), "{out}");
    assert_eq!(err, "interrupted\n");
    // The end of the input before `run`: nothing runs.
    let (code, out, _) = piped(&dir.0, "area.rsx", "break 3\n", &[]);
    assert_eq!((code, out.contains("ended")), (0, false), "{out}");
}

#[test]
fn an_uncaught_error_stops_where_it_is_raised_then_ends_the_program() {
    let dir = TempDir::new("error");
    std::fs::write(
        dir.0.join("bad.rsx"),
        "func pick(xs, i)\n  return xs[i]\nend\ntry\n  pick([1], 5)\ncatch e\n  print(\"caught\")\nend\nprint(pick([1, 2], 2))\n",
    )
    .expect("write");
    let (code, out, err) = piped(&dir.0, "bad.rsx", "run\nwhere\nprint i\ncontinue\n", &[]);
    assert_eq!(code, 1, "{out}{err}");
    assert!(
        out.contains("caught\nerror (not caught): index 2 is out of range"),
        "the caught error did not stop it, the uncaught one did: {out}"
    );
    assert!(out.contains("bad.rsx:2 in pick\nbad.rsx:9 in main\n"), "{out}");
    assert!(out.contains("(rsx) print i\n2\n"), "{out}");
    assert!(
        err.contains("index 2 is out of range"),
        "reported as `rsx run` does: {err}"
    );
}

#[test]
fn the_program_gets_its_arguments_and_the_run_flags() {
    let dir = TempDir::new("args");
    std::fs::write(
        dir.0.join("a.rsx"),
        "print(args())\nmove 1 to 50\nprint(pos(1))\n",
    )
    .expect("write");
    let (code, out, err) = piped(&dir.0, "a.rsx", "run\n", &["--", "x", "y"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("[\"x\", \"y\"]\n50\n"), "{out}");
    let (code, _, err) = piped(&dir.0, "missing.rsx", "run\n", &[]);
    assert_eq!(code, 2, "a file that cannot be read is a usage error: {err}");
}

#[cfg(unix)]
mod pty {
    use super::TempDir;
    use rexpect::process::WaitStatus;
    use rexpect::session::{spawn_with_options, Options};
    use std::process::Command;

    #[test]
    fn on_a_terminal_ctrl_c_stops_a_running_loop() {
        let dir = TempDir::new("pty");
        std::fs::write(
            dir.0.join("spin.rsx"),
            "let n = 0\nwhile true do\n  n = n + 1\nend\n",
        )
        .expect("write");
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_rsx"));
        cmd.args(["debug", "spin.rsx", "--virtual-time"])
            .current_dir(&dir.0)
            .env("TERM", "xterm")
            .env("NO_COLOR", "1")
            .env("HOME", &dir.0)
            .env("XDG_DATA_HOME", dir.0.join("data"))
            .env_remove("COLUMNS")
            .env_remove("LINES");
        let options = Options::new()
            .timeout_ms(Some(30_000))
            .strip_ansi_escape_codes(true);
        let mut p = spawn_with_options(cmd, options).expect("rsx debug starts on a pty");
        p.exp_string("`help` lists the commands").expect("the banner");
        p.exp_string("(rsx) ").expect("the prompt");
        p.send_line("run").expect("run");
        std::thread::sleep(std::time::Duration::from_millis(500));
        p.send_control('c').expect("Ctrl-C");
        p.exp_string("paused: main at spin.rsx:")
            .expect("stopped by Ctrl-C");
        p.exp_string("(rsx) ").expect("the prompt again");
        p.send_line("print n > 0").expect("print");
        p.exp_string("true").expect("the loop ran");
        p.exp_string("(rsx) ").expect("the prompt");
        p.send_line("quit").expect("quit");
        p.exp_string("exit code 130").expect("the end");
        p.exp_eof().expect("it ends");
        match p.process().wait() {
            Ok(WaitStatus::Exited(_, code)) => assert_eq!(code, 130),
            other => panic!("rsx debug did not exit normally: {other:?}"),
        }
        assert!(
            dir.0.join("data").join("rsx").join("debug_history").exists(),
            "the commands went into the debugger's own history"
        );
    }
}

#[test]
fn frames_name_macros_and_imported_files() {
    let dir = TempDir::new("frames");
    std::fs::write(
        dir.0.join("lib.rsx"),
        "let scale = 3\nfunc grow(x)\n  let y = x * scale\n  return y\nend\n",
    )
    .expect("write");
    std::fs::write(
        dir.0.join("prog.rsx"),
        "import \"lib.rsx\"\nmacro wave\n  move 1 to grow(10)\n  move 1 to 0\nend\nwave 2\nprint(grow(2))\n",
    )
    .expect("write");
    let input = "break lib.rsx:1\nbreak lib.rsx:3\nrun\nwhere\ncontinue\nwhere\nlocals\nprint scale * x\ndelete\ncontinue\n";
    let (code, out, err) = piped(&dir.0, "prog.rsx", input, &[]);
    assert_eq!(code, 0, "{out}{err}");
    let expected = "\
(rsx) break lib.rsx:1
breakpoint 1 at lib.rsx:1
(rsx) break lib.rsx:3
breakpoint 2 at lib.rsx:3
(rsx) run
breakpoint 1: module lib.rsx at lib.rsx:1
    1  let scale = 3
(rsx) where
lib.rsx:1 in module lib.rsx
prog.rsx:1 in main
(rsx) continue
breakpoint 2: grow at lib.rsx:3
    3    let y = x * scale
(rsx) where
lib.rsx:3 in grow
prog.rsx:3 in macro wave
prog.rsx:6 in main
(rsx) locals
x = 10
(rsx) print scale * x
30
(rsx) delete
deleted every breakpoint
(rsx) continue
6
the program ended with exit code 0
";
    assert_eq!(out, expected);
}

/// On a real arm (here the virtual Nexus) the program stops between
/// commands, and says that the arm is not stopped mid-move; the robot
/// scope reads the device.
#[test]
fn on_a_nexus_the_stop_is_between_commands() {
    use std::io::Write;
    let srv = crate::nexus_support::server(10.0);
    let dir = TempDir::new("nexus");
    std::fs::write(dir.0.join("arm.rsx"), "move 1 to 300\nprint(pos(1))\n").expect("write");
    let mut child = Command::new(env!("CARGO_BIN_EXE_rsx"))
        .args(["debug", "arm.rsx", "--target", &srv.url()])
        .current_dir(&dir.0)
        .env("NO_COLOR", "1")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("rsx debug starts");
    child
        .stdin
        .take()
        .expect("stdin")
        .write_all(b"break 2\nrun\nrobot\ncontinue\n")
        .expect("write the commands");
    let out = child.wait_with_output().expect("rsx debug ends");
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        text.contains("breakpoint 1: main at arm.rsx:2\n(the arm finished its last command: it is never stopped mid-move)\n"),
        "{text}"
    );
    assert!(text.contains("servo 1: 300 "), "the device's position: {text}");
    assert!(
        text.contains("300\nthe program ended with exit code 0\n"),
        "{text}"
    );
}
