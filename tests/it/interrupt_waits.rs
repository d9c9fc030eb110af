//! Ctrl-C ends every blocking wait at once: a real SIGINT sent to `rsx
//! run` while it waits for a message (`recv`, `expect`), for time (a paced
//! `synchronize`), for a busy robot (`start`), for an MQTT broker, or for
//! a Nexus that does not answer. The run ends with exit code 130 well
//! within a second (an uninterruptible wait took its full 30 s); the
//! bound has a margin for a loaded machine: the waits themselves are
//! woken by the raise (`rsx::sync::Interrupt`), a socket read looks at the
//! flag every 20 ms.

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

#[cfg(feature = "mqtt")]
use crate::mqtt_support::Broker;
use crate::net_process::{free_port, program, robot, rsx, start_hub};

/// How long after SIGINT the run may take to end.
const BOUND: Duration = Duration::from_millis(1500);

/// Waits for the child's first line, sends it SIGINT and returns its exit
/// code, how long it took to end and its standard error.
fn interrupt_after_first_line(mut child: Child) -> (i32, Duration, String) {
    let mut out = BufReader::new(child.stdout.take().unwrap());
    let mut line = String::new();
    out.read_line(&mut line).unwrap();
    assert_eq!(line, "up\n");
    // Into the wait proper.
    std::thread::sleep(Duration::from_millis(300));
    interrupt(child)
}

fn interrupt(mut child: Child) -> (i32, Duration, String) {
    let t0 = Instant::now();
    let _ = Command::new("kill")
        .arg("-INT")
        .arg(child.id().to_string())
        .status();
    let end = t0 + Duration::from_secs(40);
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if Instant::now() > end {
            let _ = child.kill();
            panic!("still running 40 s after Ctrl-C");
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let took = t0.elapsed();
    let mut err = String::new();
    if let Some(mut e) = child.stderr.take() {
        let _ = std::io::Read::read_to_string(&mut e, &mut err);
    }
    (status.code().unwrap_or(-1), took, err)
}

fn check(what: &str, (code, took, err): (i32, Duration, String)) {
    assert_eq!(code, 130, "{what}: {err}");
    assert!(err.contains("interrupted"), "{what}: {err}");
    eprintln!("{what}: ended {took:?} after Ctrl-C");
    assert!(took < BOUND, "{what}: ended {took:?} after Ctrl-C");
}

#[test]
fn ctrl_c_ends_a_wait_for_a_message_on_the_hub() {
    let (_hub, addr) = start_hub();
    let dir = tempfile::tempdir().unwrap();
    let recv = program(
        &dir,
        "r.rsx",
        "import msg\nwinsock()\nprint(\"up\")\nmsg.recv(30000)\n",
    );
    check("recv", interrupt_after_first_line(robot("R", &addr, &recv)));
    let expect = program(
        &dir,
        "e.rsx",
        "import msg\nwinsock()\nprint(\"up\")\nmsg.expect(\"V\", \"done\", 30000)\n",
    );
    check("expect", interrupt_after_first_line(robot("E", &addr, &expect)));
    let sync = program(
        &dir,
        "s.rsx",
        "import msg\nwinsock()\nprint(\"up\")\nsynchronize(\"V\", 30000)\n",
    );
    check(
        "synchronize(robot, ms)",
        interrupt_after_first_line(robot("S", &addr, &sync)),
    );
}

#[test]
fn ctrl_c_ends_a_paced_wait_and_a_start_on_a_busy_robot() {
    let dir = tempfile::tempdir().unwrap();
    let paced = program(&dir, "p.rsx", "print(\"up\")\nsynchronize(30000)\n");
    let child = rsx()
        .arg("run")
        .arg(&paced)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    check("synchronize(ms)", interrupt_after_first_line(child));
    let (_hub, addr) = start_hub();
    // W becomes busy once C is there to see it.
    let worker = program(
        &dir,
        "w.rsx",
        "import msg\nwinsock()\nmsg.offer({job: nil})\nprint(\"ready\")\nmsg.expect(\"C\", \"hello\", 30000)\nmsg.task_start(1, \"job\")\nsynchronize(60000)\n",
    );
    let mut w = robot("W", &addr, &worker);
    let mut wout = BufReader::new(w.stdout.take().unwrap());
    let mut line = String::new();
    wout.read_line(&mut line).unwrap();
    let caller = program(
        &dir,
        "c.rsx",
        "import msg\nwinsock()\nmsg.send(\"W\", \"hello\")\nmsg.expect(\"W\", \"task_start\", 30000)\nprint(\"up\")\nstart(\"W\", \"job\", 2, 30000)\n",
    );
    check("start", interrupt_after_first_line(robot("C", &addr, &caller)));
    let _ = w.kill();
    let _ = w.wait();
}

#[cfg(feature = "mqtt")]
#[test]
fn ctrl_c_ends_a_wait_for_a_message_over_mqtt() {
    let broker = Broker::start();
    let url = broker.url("stop", "");
    let dir = tempfile::tempdir().unwrap();
    let p = program(
        &dir,
        "r.rsx",
        "import msg\nwinsock()\nprint(\"up\")\nmsg.recv(30000)\n",
    );
    check("recv over MQTT", interrupt_after_first_line(robot("R", &url, &p)));
}

/// A "broker" that takes the connection and never answers: Ctrl-C while
/// the robot joins is the run's stop (130, `interrupted`), not a failed
/// connection (`No connection: interrupted`, 1) — the link says
/// `LinkError::Interrupted` and the interpreter stops.
#[cfg(feature = "mqtt")]
#[test]
fn ctrl_c_while_joining_a_silent_broker_is_an_interruption() {
    let port = free_port();
    let listener = std::net::TcpListener::bind(("127.0.0.1", port)).unwrap();
    let held = std::thread::spawn(move || listener.accept().map(|(s, _)| s));
    let dir = tempfile::tempdir().unwrap();
    let p = program(
        &dir,
        "r.rsx",
        &format!("print(\"up\")\ntry winsock(\"mqtt://127.0.0.1:{port}\") catch e print(\"caught\") end\nprint(\"after\")\n"),
    );
    let child = rsx()
        .arg("run")
        .arg(&p)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut child = child;
    let mut out = BufReader::new(child.stdout.take().unwrap());
    let mut line = String::new();
    out.read_line(&mut line).unwrap();
    assert_eq!(line, "up\n");
    let _conn = held.join().unwrap().unwrap();
    std::thread::sleep(Duration::from_millis(300));
    let result = interrupt(child);
    let mut rest = String::new();
    let _ = std::io::Read::read_to_string(&mut out, &mut rest);
    assert_eq!(rest, "", "the program went on after Ctrl-C");
    assert!(!result.2.contains("No connection"), "{}", result.2);
    check("joining a silent broker", result);
}

/// A robot that sends as fast as it can to a frozen broker (SIGSTOP): its
/// publishes wait for room in the client's queue, and Ctrl-C ends that wait.
#[cfg(feature = "mqtt")]
#[test]
fn ctrl_c_ends_a_publish_to_a_frozen_broker() {
    let broker = Broker::start();
    let url = broker.url("frozen", "");
    let dir = tempfile::tempdir().unwrap();
    let p = program(
        &dir,
        "r.rsx",
        "import msg\nwinsock()\nlet big = \"\"\nfor i = 1 to 1000 do big = big + \"0123456789\" end\nprint(\"up\")\nwhile true do\n  try msg.broadcast(\"bulk\", big) catch e end\nend\n",
    );
    let mut child = robot("R", &url, &p);
    let mut out = BufReader::new(child.stdout.take().unwrap());
    let mut line = String::new();
    out.read_line(&mut line).unwrap();
    assert_eq!(line, "up\n");
    broker.signal("STOP");
    // Long enough for the socket and the client's queue to fill.
    std::thread::sleep(Duration::from_millis(1500));
    let result = interrupt(child);
    broker.signal("CONT");
    check("a publish to a frozen broker", result);
}

/// A "Nexus" that takes the connection and never answers: the run waits
/// for the reply to its `open` (up to the Nexway's 60 s) until Ctrl-C.
#[test]
fn ctrl_c_ends_a_wait_for_a_nexus_reply() {
    let port = free_port();
    let listener = std::net::TcpListener::bind(("127.0.0.1", port)).unwrap();
    let held = std::thread::spawn(move || listener.accept().map(|(s, _)| s));
    let dir = tempfile::tempdir().unwrap();
    let p = program(&dir, "a.rsx", "print(\"never\")\n");
    let child = rsx()
        .arg("run")
        .arg("--target")
        .arg(format!("nexus://127.0.0.1:{port}"))
        .arg(&p)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let _conn = held.join().unwrap().unwrap();
    std::thread::sleep(Duration::from_millis(300));
    let (code, took, err) = interrupt(child);
    assert_eq!(code, 130, "{err}");
    assert!(took < BOUND, "ended {took:?} after Ctrl-C: {err}");
}

/// A real-time scenario: one robot waits for a message, the other in a
/// paced wait; Ctrl-C stops both at once and the scenario ends with 130.
#[test]
fn ctrl_c_ends_a_real_time_scenario() {
    let dir = tempfile::tempdir().unwrap();
    program(
        &dir,
        "a.rsx",
        "import msg\nwinsock()\nprint(\"up\")\nmsg.recv(30000)\n",
    );
    program(&dir, "b.rsx", "print(\"up\")\nsynchronize(30000)\n");
    let toml = program(
        &dir,
        "s.toml",
        "[[robot]]\nname = \"a\"\nprogram = \"a.rsx\"\n[[robot]]\nname = \"b\"\nprogram = \"b.rsx\"\n",
    );
    let mut child = rsx()
        .arg("scenario")
        .arg(&toml)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut out = BufReader::new(child.stdout.take().unwrap());
    let mut seen = String::new();
    for _ in 0..2 {
        let mut line = String::new();
        out.read_line(&mut line).unwrap();
        assert!(line.ends_with("  up\n"), "{line}");
        seen.push_str(&line);
    }
    std::thread::sleep(Duration::from_millis(300));
    let (code, took, err) = interrupt(child);
    let mut rest = String::new();
    let _ = std::io::Read::read_to_string(&mut out, &mut rest);
    assert_eq!(code, 130, "{seen}{rest}{err}");
    for robot in ["a", "b"] {
        assert!(
            rest.contains(&format!("{robot}  stopped: interrupted")),
            "{seen}{rest}{err}"
        );
    }
    eprintln!("scenario: ended {took:?} after Ctrl-C");
    assert!(took < BOUND, "scenario: ended {took:?} after Ctrl-C");
}
