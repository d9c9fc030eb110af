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

/// The robot scope of a mobile robot in an arena shows its pose, and
/// `list` shows the program around the stop, then the next lines.
#[test]
fn the_robot_scope_has_the_arena_pose_and_list_goes_on() {
    let dir = TempDir::new("arena");
    let arena = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples/arena.toml");
    let lines: Vec<String> = (1..=14).map(|i| format!("let v{i} = {i}\n")).collect();
    std::fs::write(
        dir.0.join("w.rsx"),
        format!("import world\n{}print(world.here())\n", lines.concat()),
    )
    .expect("write");
    let world = arena.display().to_string();
    let (code, out, err) = piped(
        &dir.0,
        "w.rsx",
        "break 3\nrun\nrobot\nlist\nlist\nlist\ncontinue\n",
        &["--world", &world],
    );
    assert_eq!(code, 0, "{out}{err}");
    assert!(
        out.contains("arena pose: x 0.2, y 0.2, heading 0.0\nrobot time: 0 ms\n"),
        "{out}"
    );
    let listed = "\
(rsx) list
    1  import world
    2  let v1 = 1
>   3  let v2 = 2
    4  let v3 = 3
    5  let v4 = 4
    6  let v5 = 5
    7  let v6 = 6
    8  let v7 = 7
    9  let v8 = 8
   10  let v9 = 9
(rsx) list
   11  let v10 = 10
   12  let v11 = 11
   13  let v12 = 12
   14  let v13 = 13
   15  let v14 = 14
   16  print(world.here())
(rsx) list
(the end of w.rsx)
";
    assert!(out.contains(listed), "{out}");
}

/// A robot on a hub: the robot scope lists the messages that came and
/// were not taken yet (here one that came while the program waited for
/// another). Real time, as robots on a hub run.
#[test]
fn the_robot_scope_lists_the_inbox_on_a_hub() {
    use crate::net_process::{free_port, rsx, Killer};
    use std::io::Write;
    let dir = TempDir::new("inbox");
    let addr = format!("127.0.0.1:{}", free_port());
    // The hub expects both robots: a message to one not connected yet waits.
    let hub = Killer(
        rsx()
            .args(["hub", "--listen", &addr, "--robots", "a,b"])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("the hub starts"),
    );
    let end = std::time::Instant::now() + std::time::Duration::from_secs(10);
    while std::net::TcpStream::connect(&addr).is_err() {
        assert!(std::time::Instant::now() < end, "the hub does not listen");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    std::fs::write(
        dir.0.join("b.rsx"),
        "import msg\nlet go = msg.expect(\"a\", \"go\", 20000)\nprint(go[\"data\"])\n",
    )
    .expect("write");
    std::fs::write(
        dir.0.join("a.rsx"),
        "import msg\nmsg.send(\"b\", \"hello\", [1, \"two\"])\nmsg.send(\"b\", \"go\", 7)\n",
    )
    .expect("write");
    let mut b = Command::new(env!("CARGO_BIN_EXE_rsx"))
        .args(["debug", "b.rsx", "--robot", "b", "--hub", &addr])
        .current_dir(&dir.0)
        .env("NO_COLOR", "1")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("rsx debug starts");
    b.stdin
        .take()
        .expect("stdin")
        .write_all(b"break 3\nrun\nrobot\ncontinue\n")
        .expect("write the commands");
    let a = rsx()
        .args(["run", "a.rsx", "--robot", "a", "--hub", &addr])
        .current_dir(&dir.0)
        .output()
        .expect("robot a runs");
    assert!(a.status.success(), "{}", String::from_utf8_lossy(&a.stderr));
    let out = b.wait_with_output().expect("rsx debug ends");
    drop(hub);
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        text.contains("inbox: 1 message\n  hello from a: [1, \"two\"]\n(rsx) continue\n7\n"),
        "{text}"
    );
}

/// Stepping in real time (a paced run, no `--virtual-time`): a step over
/// a motion waits for it as `rsx run` would, and robot time is the motion's.
/// (`finish` stops where the caller goes on: here the call's value went
/// straight into `a`, so that is the next line.)
#[test]
fn stepping_works_in_real_time() {
    use std::io::Write;
    let dir = TempDir::new("paced");
    std::fs::write(
        dir.0.join("p.rsx"),
        "func go(n)\n  move 1 to n\n  return pos(1)\nend\nlet a = go(100)\nprint(a)\n",
    )
    .expect("write");
    let mut child = Command::new(env!("CARGO_BIN_EXE_rsx"))
        .args(["debug", "p.rsx"])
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
        .write_all(b"break 5\nrun\nstep\nnext\nprint pos(1)\nprint time()\nfinish\nnext\n")
        .expect("write the commands");
    let started = std::time::Instant::now();
    let out = child.wait_with_output().expect("rsx debug ends");
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{text}");
    let expected = "\
(rsx) break 5
breakpoint 1 at p.rsx:5
(rsx) run
breakpoint 1: main at p.rsx:5
    5  let a = go(100)
(rsx) step
go at p.rsx:2
    2    move 1 to n
(rsx) next
go at p.rsx:3
    3    return pos(1)
(rsx) print pos(1)
100
(rsx) print time()
200
(rsx) finish
main at p.rsx:6
    6  print(a)
(rsx) next
100
the program ended with exit code 0
";
    assert_eq!(text, expected);
    assert!(
        started.elapsed() >= std::time::Duration::from_millis(190),
        "the motion took its time on the wall clock"
    );
}
