//! The real-time faults of the messaging issue, each with robots (and the
//! hub) as separate processes on loopback: messages for robots that have
//! not joined yet, sends to robots that are not there, bounded memory for
//! busy robots and slow readers, a frozen hub, idle connections, `start`
//! on a busy robot, position reports while waiting, and the wording of
//! the smaller errors.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use rsx::net::client::TcpLink;
use rsx::net::link::Link;
use rsx::net::wire::{self, Frame, Message};
use rsx::net::HaltSignal;

use crate::net_process::{finish, free_port, program, robot, robot_with, rsx, Killer};

fn hub_with(args: &[&str]) -> (Killer, String, u32) {
    let addr = format!("127.0.0.1:{}", free_port());
    let child = rsx()
        .args(["hub", "--listen", &addr])
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("hub starts");
    let pid = child.id();
    let end = Instant::now() + Duration::from_secs(10);
    while TcpStream::connect(&addr).is_err() {
        assert!(Instant::now() < end, "the hub does not listen");
        std::thread::sleep(Duration::from_millis(20));
    }
    (Killer(child), addr, pid)
}

fn read_line(r: &mut impl BufRead) -> String {
    let mut line = String::new();
    r.read_line(&mut line).unwrap();
    line
}

/// Resident memory of a process, in MiB.
fn rss_mib(pid: u32) -> f64 {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
        .map(|kb| kb / 1024.0)
        .unwrap_or(0.0)
}

fn signal(pid: u32, sig: &str) {
    let _ = Command::new("kill").arg(sig).arg(pid.to_string()).status();
}

fn msg(to: Option<&str>, kind: &str, data: serde_json::Value) -> Message {
    Message {
        from: String::new(),
        to: to.map(str::to_string),
        kind: kind.to_string(),
        data,
        time: 0,
    }
}

fn registered(addr: &str, name: &str) -> TcpStream {
    let mut s = TcpStream::connect(addr).unwrap();
    s.write_all(
        &wire::encode(&Frame::Hello {
            name: name.into(),
            token: None,
            resume: None,
            reports: None,
        })
        .unwrap(),
    )
    .unwrap();
    s
}

#[test]
fn a_hub_that_expects_the_robots_holds_a1s_go_for_a3_in_the_papers_order() {
    let (_hub, addr, _) = hub_with(&["--robots", "A1,A2,A3"]);
    let ex = PathBuf::from("examples/three_agents");
    // A2 (real time, it ticks every 2 s), A1 a second later, A3 four
    // seconds after that: A1's `go` waits in the hub for A3.
    let a2 = robot_with("A2", &addr, &ex.join("a2.rsx"), &[]);
    std::thread::sleep(Duration::from_secs(1));
    let a1 = robot_with("A1", &addr, &ex.join("a1.rsx"), &["--virtual-time"]);
    std::thread::sleep(Duration::from_secs(4));
    let a3 = robot_with("A3", &addr, &ex.join("a3.rsx"), &["--virtual-time"]);
    let (c1, o1, e1) = finish(a1, Duration::from_secs(60));
    let (c3, _, e3) = finish(a3, Duration::from_secs(60));
    let (c2, _, e2) = finish(a2, Duration::from_secs(60));
    assert_eq!((c1, c2, c3), (0, 0, 0), "A1: {e1}\nA2: {e2}\nA3: {e3}");
    assert!(o1.contains("A3 is out: evacuate"), "{o1}");
}

#[test]
fn a_message_to_a_robot_that_is_not_there_is_an_error_unless_the_hub_expects_it() {
    let (_hub, addr, _) = hub_with(&["--robots", "LATE", "--hold", "1500"]);
    let dir = tempfile::tempdir().unwrap();
    let p = program(
        &dir,
        "s.rsx",
        "import msg\nwinsock()\nmsg.send(\"LATE\", \"hello\", 1)\nprint(\"held\")\ntry\n  msg.send(\"NOBODY\", \"hello\", 1)\ncatch e\n  print(\"caught:\", e)\nend\nsynchronize(2500)\nprint(msg.last_error())\n",
    );
    let (code, out, err) = finish(robot("S", &addr, &p), Duration::from_secs(20));
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        out,
        "held\ncaught: no robot named NOBODY is connected\nLATE did not join within 1.5 s: the `hello` message to it was not delivered\n"
    );
    // Sent to LATE before it joins, within the hold time: it gets it.
    let late = program(
        &dir,
        "late.rsx",
        "import msg\nwinsock()\nprint(msg.recv(3000).data)\n",
    );
    let early = program(
        &dir,
        "early.rsx",
        "import msg\nwinsock()\nmsg.send(\"LATE\", \"n\", 42)\n",
    );
    let (code, _, err) = finish(robot("E", &addr, &early), Duration::from_secs(20));
    assert_eq!(code, 0, "{err}");
    let (code, out, err) = finish(robot("LATE", &addr, &late), Duration::from_secs(20));
    assert_eq!((code, out.as_str()), (0, "42\n"), "{err}");
}

/// A robot that does not read (it only sends, like A2 of the three
/// agents) is flooded with 20 MB: it keeps the newest 8 MiB, drops the
/// oldest (counted), stays connected, and its memory stays bounded. No
/// timing: the flood is a number of messages, however long it takes.
#[cfg(target_os = "linux")]
#[test]
fn a_busy_robot_flooded_with_messages_stays_small() {
    let (_hub, addr, _) = hub_with(&[]);
    let dir = tempfile::tempdir().unwrap();
    let n = 20_000;
    // It counts what arrived without taking it (stats), then takes the
    // last message, which the dropping of the oldest kept.
    let p = program(
        &dir,
        "busy.rsx",
        &format!(
            "import msg\nwinsock()\nprint(\"up\")\nwhile msg.stats().received < {} do synchronize(50) end\nlet s = msg.stats()\nprint(s.dropped > 5000, s.dropped_kinds.bulk == s.dropped, msg.connected())\nprint(msg.expect(\"FLOOD\", \"last\", 30000).data)\n",
            n + 1
        ),
    );
    let mut busy = robot("BUSY", &addr, &p);
    let pid = busy.id();
    let mut out = BufReader::new(busy.stdout.take().unwrap());
    assert_eq!(read_line(&mut out), "up\n");
    let before = rss_mib(pid);
    let mut sender = TcpLink::connect(&addr, "FLOOD", None, HaltSignal::default()).unwrap();
    let kib = serde_json::Value::String("x".repeat(1000));
    let mut peak: f64 = 0.0;
    for i in 0..n {
        sender
            .send(msg(Some("BUSY"), "bulk", kib.clone()))
            .unwrap_or_else(|e| panic!("message {i}: {e}"));
        if i % 2000 == 0 {
            peak = peak.max(rss_mib(pid));
        }
    }
    sender
        .send(msg(Some("BUSY"), "last", serde_json::json!(n)))
        .unwrap();
    let (code, _, err) = finish(busy, Duration::from_secs(180));
    let mut rest = String::new();
    let _ = out.read_to_string(&mut rest);
    assert_eq!(code, 0, "{err}");
    assert_eq!(rest, format!("true true true\n{n}\n"));
    // 20 MB were headed its way; it holds at most its 8 MiB inbox.
    assert!(
        peak < before + 40.0,
        "the busy robot grew from {before:.1} to {peak:.1} MiB"
    );
}

/// Two clients that never read, while 90 MB are broadcast: the hub holds
/// at most their queues, drops them (announced), and the reader that keeps
/// up loses nothing. The sender goes at the pace of that reader (never
/// more than 20 frames ahead of it), so no timing of the machine's
/// scheduling decides who counts as slow.
#[cfg(target_os = "linux")]
#[test]
fn slow_readers_cost_the_hub_a_bounded_number_of_bytes_and_their_leave_is_announced() {
    use std::sync::atomic::{AtomicUsize, Ordering};
    let (_hub, addr, hub_pid) = hub_with(&[]);
    let watcher = registered(&addr, "WATCH");
    // Two robots that register and never read (but are not silent).
    let _slow1 = registered(&addr, "SLOW1");
    let _slow2 = registered(&addr, "SLOW2");
    for s in [&_slow1, &_slow2] {
        let mut beat = s.try_clone().unwrap();
        std::thread::spawn(move || {
            let hb = wire::encode(&Frame::Heartbeat).unwrap();
            while beat.write_all(&hb).is_ok() {
                std::thread::sleep(Duration::from_millis(500));
            }
        });
    }
    std::thread::sleep(Duration::from_millis(200));
    let before = rss_mib(hub_pid);
    // The watcher reads everything on its own thread (decoding only the
    // small frames) and says it is alive every second.
    let (tx, rx) = std::sync::mpsc::channel();
    let big_seen = std::sync::Arc::new(AtomicUsize::new(0));
    {
        let mut w = watcher.try_clone().unwrap();
        let big_seen = big_seen.clone();
        w.set_read_timeout(Some(Duration::from_secs(60))).unwrap();
        std::thread::spawn(move || loop {
            let mut prefix = [0u8; 4];
            if w.read_exact(&mut prefix).is_err() {
                return;
            }
            let mut body = vec![0u8; u32::from_be_bytes(prefix) as usize];
            if w.read_exact(&mut body).is_err() {
                return;
            }
            if body.len() > 1000 {
                big_seen.fetch_add(1, Ordering::Relaxed);
            } else if let Ok(Frame::Presence {
                robot,
                joined: false,
                reason,
                ..
            }) = wire::decode(&body)
            {
                let _ = tx.send((robot, reason));
            }
        });
        let mut beat = watcher.try_clone().unwrap();
        std::thread::spawn(move || {
            let hb = wire::encode(&Frame::Heartbeat).unwrap();
            while beat.write_all(&hb).is_ok() {
                std::thread::sleep(Duration::from_millis(500));
            }
        });
    }
    let mut sender = TcpLink::connect(&addr, "SEND", None, HaltSignal::default()).unwrap();
    let big = serde_json::Value::String("y".repeat(60 * 1024));
    let mut peak: f64 = 0.0;
    let mut sent = 0;
    for i in 0..1500 {
        let end = Instant::now() + Duration::from_secs(60);
        while big_seen.load(Ordering::Relaxed) + 20 < i {
            assert!(Instant::now() < end, "the watcher stopped reading at {i}");
            std::thread::sleep(Duration::from_millis(1));
        }
        if sender.send(msg(None, "big", big.clone())).is_err() {
            break;
        }
        sent += 1;
        if i % 100 == 0 {
            peak = peak.max(rss_mib(hub_pid));
        }
    }
    std::thread::sleep(Duration::from_millis(1500));
    peak = peak.max(rss_mib(hub_pid));
    // 90 MB broadcast to two readers that never read.
    assert_eq!(sent, 1500);
    assert!(
        peak < before + 60.0,
        "the hub grew from {before:.1} to {peak:.1} MiB"
    );
    let mut left = Vec::new();
    let end = Instant::now() + Duration::from_secs(15);
    while left.len() < 2 && Instant::now() < end {
        if let Ok((robot, reason)) = rx.recv_timeout(Duration::from_millis(200)) {
            left.push((robot, reason));
        }
    }
    left.sort();
    assert_eq!(
        left,
        vec![
            (
                "SLOW1".to_string(),
                Some("it does not read its messages".to_string())
            ),
            (
                "SLOW2".to_string(),
                Some("it does not read its messages".to_string())
            )
        ]
    );
    let _ = watcher.shutdown(std::net::Shutdown::Both);
}

/// A frozen hub (SIGSTOP) is noticed within three heartbeats (the link
/// says so in `last_error()`); a robot waiting meanwhile rides it out: the
/// link reconnects by itself once the hub goes on, and the wait gets the
/// message sent afterwards.
#[test]
fn a_frozen_hub_is_ridden_out_by_a_waiting_robot_that_reconnects_by_itself() {
    let (_hub, addr, pid) = hub_with(&[]);
    let dir = tempfile::tempdir().unwrap();
    let p = program(
        &dir,
        "r.rsx",
        "import msg\nwinsock()\nprint(\"up\")\nlet m = msg.recv(60000)\nprint(\"got\", m.kind, msg.connected(), msg.stats().reconnects >= 1)\nprint(msg.last_error())\n",
    );
    let mut r = robot("R", &addr, &p);
    let mut out = BufReader::new(r.stdout.take().unwrap());
    assert_eq!(read_line(&mut out), "up\n");
    signal(pid, "-STOP");
    // Longer than the link's silence limit (3 s).
    std::thread::sleep(Duration::from_secs(5));
    signal(pid, "-CONT");
    let mut x = TcpLink::connect(&addr, "X", None, HaltSignal::default()).unwrap();
    let end = Instant::now() + Duration::from_secs(30);
    while x.send(msg(Some("R"), "ping", serde_json::json!(1))).is_err() {
        assert!(Instant::now() < end, "R never came back");
        std::thread::sleep(Duration::from_millis(100));
    }
    let (code, _, err) = finish(r, Duration::from_secs(30));
    let mut rest = String::new();
    let _ = out.read_to_string(&mut rest);
    assert_eq!(code, 0, "{err}");
    let mut lines = rest.lines();
    assert_eq!(lines.next(), Some("got ping true true"), "{rest}");
    let why = lines.next().unwrap_or("");
    assert!(why.starts_with("No connection: the hub is silent"), "{rest}");
    assert!(!why.contains("os error"), "{why}");
}

#[test]
fn hub_flags_an_empty_token_and_a_host_name_to_listen_on() {
    let out = rsx()
        .args(["hub", "--listen", "0.0.0.0:0", "--token", ""])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("empty --token"));
    let port = free_port();
    let child = rsx()
        .args(["hub", "--listen", &format!("localhost:{port}")])
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let _hub = Killer(child);
    let addr = format!("127.0.0.1:{port}");
    let end = Instant::now() + Duration::from_secs(10);
    while TcpLink::connect(&addr, "X", None, HaltSignal::default()).is_err() {
        assert!(Instant::now() < end, "no hub on localhost:{port}");
        std::thread::sleep(Duration::from_millis(50));
    }
}

#[test]
fn idle_connections_that_never_say_hello_do_not_keep_robots_out() {
    let (_hub, addr, _) = hub_with(&[]);
    let idle: Vec<TcpStream> = (0..300).filter_map(|_| TcpStream::connect(&addr).ok()).collect();
    assert!(idle.len() >= 200);
    // A robot still gets in at once.
    let t0 = Instant::now();
    let link = TcpLink::connect(&addr, "REAL", None, HaltSignal::default());
    assert!(link.is_ok(), "{:?}", link.err());
    assert!(t0.elapsed() < Duration::from_secs(2));
    // The hub closed all but the newest few of the idle ones.
    let mut closed = 0;
    for mut s in idle {
        s.set_read_timeout(Some(Duration::from_millis(50))).unwrap();
        let mut buf = [0u8; 256];
        loop {
            match s.read(&mut buf) {
                Ok(0) => {
                    closed += 1;
                    break;
                }
                Ok(_) => continue,
                Err(_) => break,
            }
        }
    }
    assert!(closed >= 200, "only {closed} idle connections were closed");
}

#[test]
fn start_waits_for_a_busy_robot_and_synchronize_waits_for_the_started_task() {
    let (_hub, addr, _) = hub_with(&[]);
    let dir = tempfile::tempdir().unwrap();
    let worker = program(
        &dir,
        "w.rsx",
        "import msg\nwinsock()\nmsg.offer({job: nil})\nprint(\"ready\")\nwhile true do\n  let t = msg.next_task(5000)\n  if t == nil then break end\n  msg.task_start(t.id, t.type)\n  print(\"doing\", t.id)\n  synchronize(1000)\n  msg.task_complete(t.id, t.type)\nend\n",
    );
    let caller = program(
        &dir,
        "c.rsx",
        "import msg\nwinsock()\nstart(\"W\", \"job\", 1)\nsynchronize(200)\nlet t0 = time()\nstart(\"W\", \"job\", 2, 3000)\nprint(\"second start after\", time() - t0 >= 700)\nprint(\"done\", synchronize(\"W\", 3000).id)\n",
    );
    let mut w = robot("W", &addr, &worker);
    let mut wout = BufReader::new(w.stdout.take().unwrap());
    assert_eq!(read_line(&mut wout), "ready\n");
    let (code, out, err) = finish(robot("C", &addr, &caller), Duration::from_secs(30));
    assert_eq!(code, 0, "{err}");
    assert_eq!(out, "second start after true\ndone 2\n");
    let (code, _, err) = finish(w, Duration::from_secs(30));
    let mut rest = String::new();
    let _ = wout.read_to_string(&mut rest);
    assert_eq!(code, 0, "{err}");
    assert_eq!(rest, "doing 1\ndoing 2\n");
}

#[test]
fn position_reports_go_on_while_a_robot_waits_for_messages() {
    let (_hub, addr, _) = hub_with(&[]);
    let mut watcher = TcpLink::connect(&addr, "WATCH", None, HaltSignal::default()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let p = program(&dir, "w.rsx", "import msg\nwinsock()\nmsg.recv(2200)\n");
    let r = robot_with("R", &addr, &p, &["--report-every", "500"]);
    let mut reports = 0;
    let end = Instant::now() + Duration::from_secs(6);
    while Instant::now() < end {
        if let Ok(std::task::Poll::Ready((Some(m), _))) = watcher.recv(100) {
            if m.kind == "position" && m.from == "R" {
                reports += 1;
            }
        }
    }
    let (code, _, err) = finish(r, Duration::from_secs(10));
    assert_eq!(code, 0, "{err}");
    assert!((4..=6).contains(&reports), "{reports} reports in a 2.2 s wait");
}

#[test]
fn winsock_says_why_and_synchronize_says_what_it_wants() {
    let dir = tempfile::tempdir().unwrap();
    let port = free_port();
    let p = program(
        &dir,
        "r.rsx",
        &format!("import msg\nprint(winsock(\"127.0.0.1:{port}\"))\nprint(msg.last_error())\nsynchronize(\"A1\", -1)\n"),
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
    assert_eq!(code, 1);
    assert!(
        out.starts_with("false\ncannot reach the hub at 127.0.0.1:"),
        "{out}"
    );
    assert!(
        err.contains("`synchronize` expects a time of 0 or more ms, not -1"),
        "{err}"
    );
}

/// A program that reports position every 100 ms (its `--report-every`)
/// while it waits for the late reader's `done`, up to 30 s: it reports for
/// as long as the reader needs, however late either process starts on a
/// loaded machine.
pub(crate) const REPORTER: &str = "import msg\nwinsock()\nlet done = false\nlet i = 0\nwhile not done and i < 300 do\n  let m = msg.recv(100)\n  done = m != nil and m.kind == \"done\"\n  i = i + 1\nend\nprint(done)\n";

/// A program that takes nothing for 1.5 s (nothing is sent to it: the
/// count of what it received is 0), then reads until it has 8 position
/// reports (up to 10 s) and tells the reporter it is done.
pub(crate) const LATE_READER: &str = "import msg\nwinsock()\nsynchronize(1500)\nprint(msg.stats().received)\nlet n = 0\nlet i = 0\nwhile n < 8 and i < 100 do\n  let m = msg.recv(100)\n  if m != nil and m.kind == \"position\" then\n    n = n + 1\n  end\n  i = i + 1\nend\nprint(n >= 8)\nmsg.send(\"R\", \"done\", nil)\n";

/// The others' broadcast position reports go to a robot once it waits for
/// a message, not before (nobody would take them: they are most of a
/// fleet's traffic); a client whose hello does not say (another program
/// speaking the wire protocol) gets them all.
#[test]
fn position_reports_reach_a_robot_once_it_reads() {
    let (_hub, addr, _) = hub_with(&[]);
    let dir = tempfile::tempdir().unwrap();
    let reporter = program(&dir, "r.rsx", REPORTER);
    let late = program(&dir, "l.rsx", LATE_READER);
    let mut raw = registered(&addr, "RAW");
    raw.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
    let r = robot_with("R", &addr, &reporter, &["--report-every", "100"]);
    let l = robot("L", &addr, &late);
    let mut positions = 0;
    let end = Instant::now() + Duration::from_secs(2);
    while Instant::now() < end {
        match wire::read_frame(&mut raw) {
            Ok(Some(Frame::Msg(m))) if m.kind == "position" && m.from == "R" => positions += 1,
            Ok(Some(_)) => {}
            other => panic!("{other:?}"),
        }
    }
    let (code, out, err) = finish(l, Duration::from_secs(30));
    assert_eq!(code, 0, "{err}");
    assert_eq!(out, "0\ntrue\n");
    let (code, out, err) = finish(r, Duration::from_secs(30));
    assert_eq!((code, out.as_str()), (0, "true\n"), "{err}");
    assert!(positions >= 10, "{positions} reports in 2 s at 10 Hz");
}

/// A robot that sends its last reports and its goodbye and hangs up at
/// once (its socket closed with the hub's frames unread, so the hub's
/// next write to it fails) has every one of them routed: the hub's
/// writer finding the connection gone is not a robot that does not read,
/// and the hub reads what the robot sent up to the end.
#[test]
fn the_last_reports_of_a_robot_that_hangs_up_at_once_are_all_routed() {
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::sync::Arc;
    let (_hub, addr, hub_pid) = hub_with(&[]);
    let mut obs = TcpLink::connect(&addr, "OBS", None, HaltSignal::default()).unwrap();
    // It reads: the others' reports come to it.
    let _ = obs.recv(0).unwrap();
    // Keeps the hub writing to every robot.
    let stop = Arc::new(AtomicBool::new(false));
    let chatter = {
        let stop = stop.clone();
        let mut chat = TcpLink::connect(&addr, "CHAT", None, HaltSignal::default()).unwrap();
        std::thread::spawn(move || {
            while !stop.load(Ordering::Relaxed) {
                let _ = chat.send(msg(None, "note", serde_json::json!({})));
                std::thread::sleep(Duration::from_millis(1));
            }
        })
    };
    const ROUNDS: usize = 20;
    const REPORTS: i64 = 300;
    let mut robots = Vec::new();
    for round in 0..ROUNDS {
        let name = format!("S{round}");
        let mut s = registered(&addr, &name);
        s.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
        assert!(matches!(
            wire::read_frame(&mut s),
            Ok(Some(Frame::Welcome { .. }))
        ));
        robots.push((name, s));
    }
    // Frames come to them from now on (the chatter's notes), unread. With
    // the hub frozen, what they send and their hanging up wait in its
    // sockets, so that it finds their connections gone as it writes to
    // them with their frames still to be read.
    std::thread::sleep(Duration::from_millis(50));
    signal(hub_pid, "-STOP");
    for (name, mut s) in robots {
        let mut batch = Vec::new();
        for t in 1..=REPORTS {
            let mut m = msg(None, "position", serde_json::json!({"x": t}));
            m.from = name.clone();
            m.time = t;
            batch.extend(wire::encode(&Frame::Msg(m)).unwrap());
        }
        batch.extend(wire::encode(&Frame::Bye).unwrap());
        s.write_all(&batch).unwrap();
        drop(s);
    }
    std::thread::sleep(Duration::from_millis(100));
    signal(hub_pid, "-CONT");
    let mut got = std::collections::HashMap::<String, std::collections::BTreeSet<i64>>::new();
    let end = Instant::now() + Duration::from_secs(20);
    while got.values().map(|v| v.len()).sum::<usize>() < ROUNDS * REPORTS as usize && Instant::now() < end {
        if let Ok(std::task::Poll::Ready((Some(m), _))) = obs.recv(200) {
            if m.kind == "position" {
                got.entry(m.from).or_default().insert(m.time);
            }
        }
    }
    stop.store(true, Ordering::Relaxed);
    chatter.join().unwrap();
    for round in 0..ROUNDS {
        let n = got.get(&format!("S{round}")).map_or(0, |v| v.len());
        assert_eq!(n, REPORTS as usize, "S{round}: {n} of {REPORTS} reports routed");
    }
}

/// Position reports are counted: those sent, and those that were due
/// while the link was down (the hub frozen for 5 s: the link notices
/// within three heartbeats and reconnects once it goes on), never sent
/// and never silently gone: `msg.stats()` has one or the other for every
/// turn of the loop.
#[test]
fn position_reports_due_while_the_link_is_down_are_counted() {
    let (_hub, addr, hub_pid) = hub_with(&[]);
    let dir = tempfile::tempdir().unwrap();
    let file = program(
        &dir,
        "r.rsx",
        "import msg\nassert(winsock(), msg.last_error())\nfor i = 1 to 100 do\n  synchronize(100)\nend\nlet s = msg.stats()\nprint(s.reports + s.reports_missed)\nprint(s.reports_missed > 0)\nprint(s.reports > 0)\n",
    );
    let r = robot_with("R", &addr, &file, &["--report-every", "100"]);
    std::thread::sleep(Duration::from_millis(1500));
    signal(hub_pid, "-STOP");
    std::thread::sleep(Duration::from_secs(5));
    signal(hub_pid, "-CONT");
    let (code, out, err) = finish(r, Duration::from_secs(60));
    assert_eq!(code, 0, "{err}");
    assert_eq!(out, "100\ntrue\ntrue\n", "{err}");
}
