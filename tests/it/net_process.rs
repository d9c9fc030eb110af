//! Robots as separate processes (`rsx hub` plus `rsx run --robot NAME
//! --hub ADDR`), on loopback: the same programs behave as in a scenario,
//! and the faults of the seed paper are handled — a killed robot makes the
//! robot waiting on it warn, fail and halt the system within the calculated
//! time (+10 %); a killed hub leaves robots with "No connection", not a hang.

use std::io::{BufRead, BufReader, Write};
use std::net::TcpListener;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

pub(crate) fn rsx() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_rsx"));
    c.env("NO_COLOR", "1");
    c
}

pub(crate) fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

pub(crate) struct Killer(pub(crate) Child);

impl Drop for Killer {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// Starts a hub and waits until it listens.
pub(crate) fn start_hub() -> (Killer, String) {
    let port = free_port();
    let addr = format!("127.0.0.1:{port}");
    let child = rsx()
        .args(["hub", "--listen", &addr])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("hub starts");
    let end = Instant::now() + Duration::from_secs(10);
    while std::net::TcpStream::connect(&addr).is_err() {
        assert!(Instant::now() < end, "the hub does not listen");
        std::thread::sleep(Duration::from_millis(20));
    }
    (Killer(child), addr)
}

pub(crate) fn program(dir: &tempfile::TempDir, name: &str, text: &str) -> PathBuf {
    let p = dir.path().join(name);
    std::fs::File::create(&p)
        .unwrap()
        .write_all(text.as_bytes())
        .unwrap();
    p
}

pub(crate) fn robot(name: &str, hub: &str, file: &PathBuf) -> Child {
    robot_with(name, hub, file, &[])
}

pub(crate) fn robot_with(name: &str, hub: &str, file: &PathBuf, flags: &[&str]) -> Child {
    rsx()
        .args(["run", "--robot", name, "--hub", hub])
        .args(flags)
        .arg(file)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("robot starts")
}

pub(crate) fn finish(child: Child, limit: Duration) -> (i32, String, String) {
    let start = Instant::now();
    let mut child = child;
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            let out = child.wait_with_output().unwrap();
            return (
                status.code().unwrap_or(-1),
                String::from_utf8_lossy(&out.stdout).into_owned(),
                String::from_utf8_lossy(&out.stderr).into_owned(),
            );
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            panic!("a robot did not finish within {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn two_processes_talk_through_the_hub() {
    let (_hub, addr) = start_hub();
    let dir = tempfile::tempdir().unwrap();
    let b = program(
        &dir,
        "b.rsx",
        "import msg\nwinsock()\nmsg.offer({echo: nil})\nwhile true do\n  let m = msg.recv(10000)\n  if m == nil or m.kind == \"bye\" then break end\n  if m.kind == \"ping\" then msg.send(m.from, \"pong\", m.data * 2) end\nend\nprint(\"b done\")\n",
    );
    let a = program(
        &dir,
        "a.rsx",
        "import msg\nwinsock()\nlet t = 0\nwhile not has(start_ok(), \"yes\") and t < 50 do synchronize(100); t = t + 1 end\nfor i = 1 to 5 do\n  msg.send(\"B\", \"ping\", i)\n  print(msg.expect(\"B\", \"pong\", 3000).data)\nend\nmsg.send(\"B\", \"bye\")\nfunc start_ok()\n  try start(\"B\", \"echo\", 1) catch e return e end\n  return \"yes\"\nend\n",
    );
    let rb = robot("B", &addr, &b);
    let ra = robot("A", &addr, &a);
    let (ca, oa, ea) = finish(ra, Duration::from_secs(30));
    let (cb, ob, _) = finish(rb, Duration::from_secs(30));
    assert_eq!(ca, 0, "{ea}");
    assert_eq!(oa, "2\n4\n6\n8\n10\n");
    assert_eq!(cb, 0);
    assert_eq!(ob, "b done\n");
}

#[test]
fn a_killed_robot_makes_the_waiter_halt_everyone_in_time() {
    let (_hub, addr) = start_hub();
    let dir = tempfile::tempdir().unwrap();
    // The victim registers, says it is up, then would work for a minute.
    let victim = program(
        &dir,
        "victim.rsx",
        "import msg\nwinsock()\nprint(\"up\")\nsynchronize(60000)\n",
    );
    // The waiter waits for `done` from the victim within the calculated time.
    let waiter = program(
        &dir,
        "waiter.rsx",
        "import msg\nwinsock()\nprint(\"waiting\")\nmsg.expect(\"V\", \"done\", 1000)\nprint(\"never\")\n",
    );
    // A bystander working on its own.
    let bystander = program(
        &dir,
        "by.rsx",
        "import msg\nwinsock()\nprint(\"up\")\nsynchronize(60000)\nprint(\"never\")\n",
    );
    let mut v = robot("V", &addr, &victim);
    let mut vout = BufReader::new(v.stdout.take().unwrap());
    let mut line = String::new();
    vout.read_line(&mut line).unwrap();
    assert_eq!(line, "up\n");
    let mut by = robot("BY", &addr, &bystander);
    let mut byout = BufReader::new(by.stdout.take().unwrap());
    line.clear();
    byout.read_line(&mut line).unwrap();
    // Kill the victim mid-task, then start the waiter.
    v.kill().unwrap();
    let _ = v.wait();
    let mut w = robot("W", &addr, &waiter);
    let mut wout = BufReader::new(w.stdout.take().unwrap());
    line.clear();
    wout.read_line(&mut line).unwrap();
    assert_eq!(line, "waiting\n");
    let t0 = Instant::now();
    // Warning after 1 s, failure and halt after the second 1 s.
    let (cw, _, ew) = finish(w, Duration::from_secs(20));
    let (cb, _, eb) = finish(by, Duration::from_secs(20));
    let elapsed = t0.elapsed();
    assert_eq!(cw, 3, "the waiter halts: {ew}");
    assert_eq!(cb, 3, "the bystander halts too: {eb}");
    assert!(ew.contains("halted: no `done` from V within 1000 ms"), "{ew}");
    assert!(eb.contains("halted"), "{eb}");
    // The calculated time is 2 x 1000 ms (wait, warning, wait again).
    assert!(
        elapsed <= Duration::from_millis(2200),
        "everything stopped {elapsed:?} after the wait began (limit 2.2 s)"
    );
    assert!(
        elapsed >= Duration::from_millis(1900),
        "halted too early: {elapsed:?}"
    );
}

/// A killed hub: a wait goes on to its end (the link tries to reconnect
/// meanwhile) and then fails with `No connection`; `winsock()` and a send
/// give the link a few seconds to come back, then report it gone.
#[test]
fn a_killed_hub_leaves_robots_without_connection_not_hanging() {
    let (mut hub, addr) = start_hub();
    let dir = tempfile::tempdir().unwrap();
    let p = program(
        &dir,
        "r.rsx",
        "import msg\nwinsock()\nprint(\"up\")\nlet t0 = time()\ntry\n  msg.recv(2000)\ncatch e\n  print(\"caught:\", e, time() - t0 >= 1900)\nend\nprint(winsock())\nmsg.broadcast(\"x\", 1)\n",
    );
    let mut r = robot("R", &addr, &p);
    let mut out = BufReader::new(r.stdout.take().unwrap());
    let mut line = String::new();
    out.read_line(&mut line).unwrap();
    let _ = hub.0.kill();
    let _ = hub.0.wait();
    let t0 = Instant::now();
    let (code, _, err) = finish(r, Duration::from_secs(30));
    let mut rest = String::new();
    let _ = std::io::Read::read_to_string(&mut out, &mut rest);
    // 2 s of waiting, then 5 s for winsock() and 5 s for the send.
    assert!(
        t0.elapsed() < Duration::from_secs(25),
        "noticed late: {:?}",
        t0.elapsed()
    );
    assert_eq!(rest, "caught: No connection true\nfalse\n");
    assert_eq!(code, 1);
    assert!(err.contains("No connection"), "{err}");
    assert!(err.contains("reconnect"), "the hint says the link retries: {err}");
}

#[test]
fn no_hub_at_all_is_a_clean_error() {
    let dir = tempfile::tempdir().unwrap();
    let p = program(
        &dir,
        "r.rsx",
        "print(winsock(\"127.0.0.1:9\"))\nimport msg\nmsg.send(\"X\", \"k\", 1)\n",
    );
    let (code, out, err) = finish(
        rsx()
            .arg("run")
            .arg(&p)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap(),
        Duration::from_secs(10),
    );
    assert_eq!(out, "false\n");
    assert_eq!(code, 1);
    assert!(err.contains("No connection"), "{err}");
}

#[test]
fn the_three_agents_run_as_processes_as_in_the_scenario() {
    let (_hub, addr) = start_hub();
    let ex = PathBuf::from("examples/three_agents");
    // A3 and A1 first (they wait), then A2 (it waits for nobody). Robot
    // time runs virtually in each process (motion takes no wall time);
    // waits for messages take the real time they take.
    let v = ["--virtual-time"];
    let a3 = robot_with("A3", &addr, &ex.join("a3.rsx"), &v);
    std::thread::sleep(Duration::from_millis(300));
    let a1 = robot_with("A1", &addr, &ex.join("a1.rsx"), &v);
    std::thread::sleep(Duration::from_millis(300));
    let a2 = robot_with("A2", &addr, &ex.join("a2.rsx"), &v);
    let (c1, o1, e1) = finish(a1, Duration::from_secs(120));
    let (c2, o2, _) = finish(a2, Duration::from_secs(120));
    let (c3, o3, e3) = finish(a3, Duration::from_secs(120));
    assert_eq!((c1, c2, c3), (0, 0, 0), "{e1}\n{e3}");
    assert!(o1.contains("A2 is alive (tick 1): starting"), "{o1}");
    assert!(o1.contains("A3 is out: evacuate"), "{o1}");
    assert_eq!(o2, "sent 6 ticks\n");
    assert_eq!(
        o3,
        "learned route: C -> D -> B -> F\nroom D reached at w1\nroom B reached at w5\nroom F reached at target\n"
    );
}

#[test]
fn a_real_time_scenario_draws_its_timeline_from_the_hub() {
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("start.svg");
    let out = rsx()
        .args(["scenario", "tests/golden/scenario/start.toml", "--timeline"])
        .arg(&svg)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("caller  done:"), "{text}");
    let picture = std::fs::read_to_string(&svg).unwrap();
    assert!(picture.starts_with("<svg"));
    // Both lanes, the `mix` task and arrows for its messages.
    assert!(
        picture.contains(">caller<") && picture.contains(">mixer<"),
        "{picture}"
    );
    assert!(
        picture.contains("task_start at") && picture.contains("task_complete at"),
        "{picture}"
    );
}

/// A message wait that times out in a process whose robot clock is virtual
/// (`--virtual-time`): the time waited passes on the robot clock too, so
/// the wait ends after its 500 ms (of the wall clock, which is what the
/// wait took) and robot time has moved on by as much.
#[test]
fn a_timed_out_message_wait_ends_in_virtual_time_too() {
    let (_hub, addr) = start_hub();
    let dir = tempfile::tempdir().unwrap();
    let p = program(
        &dir,
        "w.rsx",
        "import msg\nwinsock()\nlet t0 = time()\nprint(msg.recv(500))\nlet t = time() - t0\nprint(t >= 500, t < 5000)\nprint(msg.expect(\"Z\", \"go\", 300) == nil)\n",
    );
    let started = Instant::now();
    let r = robot_with("W", &addr, &p, &["--virtual-time"]);
    let (code, out, err) = finish(r, Duration::from_secs(20));
    // The expect misses twice (warning, then failure and halt): exit 3.
    assert_eq!((code, out.as_str()), (3, "nil\ntrue true\n"), "{err}");
    assert!(err.contains("halted"), "{err}");
    assert!(started.elapsed() >= Duration::from_millis(500 + 600));
}
