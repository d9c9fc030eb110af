//! `rsx repl` honours every flag its `--help` lists, as `rsx run` does:
//! checked against a live hub (with a token), another robot process, and
//! the session's `args()`, reports and limits.

use std::io::{BufRead, BufReader, Read, Write};
use std::process::Stdio;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use crate::net_process::{finish, free_port, program, robot_with, rsx, Killer};

#[test]
fn the_repl_joins_the_hub_with_its_name_token_reports_and_arguments() {
    let addr = format!("127.0.0.1:{}", free_port());
    let mut hub = rsx()
        .args(["hub", "--listen", &addr, "--token", "secret"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the hub starts");
    let hub_log = BufReader::new(hub.stderr.take().expect("the hub's log"));
    let log = Arc::new(Mutex::new(Vec::<String>::new()));
    {
        let log = log.clone();
        std::thread::spawn(move || {
            for line in hub_log.lines().map_while(Result::ok) {
                log.lock().expect("the log").push(line);
            }
        });
    }
    let _hub = Killer(hub);
    let end = std::time::Instant::now() + Duration::from_secs(10);
    while std::net::TcpStream::connect(&addr).is_err() {
        assert!(std::time::Instant::now() < end, "the hub does not listen");
        std::thread::sleep(Duration::from_millis(20));
    }
    let dir = tempfile::tempdir().expect("a temporary directory");
    let watcher = program(
        &dir,
        "w.rsx",
        "import msg\nprint(winsock())\nlet got = 0\nwhile got < 2 do\n  let m = msg.recv(20000)\n  if m == nil then break end\n  print(m.from, m.kind)\n  got = got + 1\nend\n",
    );
    let mut w = robot_with("W", &addr, &watcher, &["--token", "secret"]);
    let mut wout = BufReader::new(w.stdout.take().expect("W's output"));
    let mut line = String::new();
    wout.read_line(&mut line).expect("W says whether it joined");
    assert_eq!(line, "true\n", "W joins with the token");

    let mut repl = rsx()
        .args([
            "repl",
            "--hub",
            &addr,
            "--robot",
            "A1",
            "--token",
            "secret",
            "--report-every",
            "100",
            "--max-steps",
            "5000",
            "--",
            "alpha",
            "beta",
        ])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the REPL starts");
    let input = "print(winsock())\nimport msg\nprint(msg.name())\nprint(args())\nmove 1 to 500\nmsg.send(\"W\", \"hello\", 1)\nwhile true do end\nprint(\"still here\")\n";
    repl.stdin
        .take()
        .expect("the REPL's input")
        .write_all(input.as_bytes())
        .expect("input is written");
    let (code, out, err) = finish(repl, Duration::from_secs(60));
    // A piped session with a failed entry ends with 1.
    assert_eq!(code, 1, "{err}");
    assert_eq!(out, "true\nA1\n[\"alpha\", \"beta\"]\nstill here\n", "{err}");
    // --max-steps: the endless loop is stopped with an error that points
    // at it, and the session goes on.
    assert!(err.contains("more than 5000 steps"), "{err}");
    assert!(err.contains("while true"), "{err}");
    // The report (--report-every) after the motion, then the message.
    let (code, _, err) = finish(w, Duration::from_secs(30));
    assert_eq!(code, 0, "{err}");
    let mut rest = String::new();
    wout.read_to_string(&mut rest).expect("W's output");
    assert_eq!(rest, "A1 position\nA1 hello\n");
    // The hub knows the REPL by its --robot name.
    let log = log.lock().expect("the log").clone();
    assert!(log.iter().any(|l| l.contains("hub: A1 joined")), "{log:?}");
}

#[test]
fn reset_keeps_the_sessions_arguments_and_call_depth_limit() {
    let mut repl = rsx()
        .args(["repl", "--max-depth", "50", "--", "gamma"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the REPL starts");
    let input = "func f(n); if n == 0 then return 0 end; return f(n - 1); end\n:reset\nfunc g(n); if n == 0 then return 0 end; return g(n - 1); end\nprint(g(40))\nprint(g(60))\nprint(args())\n";
    repl.stdin
        .take()
        .expect("the REPL's input")
        .write_all(input.as_bytes())
        .expect("input is written");
    let (code, out, err) = finish(repl, Duration::from_secs(60));
    assert_eq!(code, 1, "{err}");
    assert_eq!(
        out, "reset: every definition is forgotten; the robot is at initpos\n0\n[\"gamma\"]\n",
        "{err}"
    );
    assert!(err.contains("more than 50"), "{err}");
}
