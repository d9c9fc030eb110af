//! The failure rule and delivery under real faults, with the hub and the
//! robots as separate processes on loopback: a deadline that unrelated
//! traffic does not stretch, a robot stopped and continued (SIGSTOP,
//! SIGCONT) that keeps its connection, a halt kept for a robot that was
//! away, a hub restarted under running robots, and the pending queue's
//! counted drops. Timings are asserted as bounds with margins (the test
//! machine may be loaded), never as exact values.

use std::io::{BufRead, BufReader, Read};
use std::process::Command;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use rsx::net::client::TcpLink;
use rsx::net::link::Link;
use rsx::net::wire::Message;
use rsx::net::HaltSignal;

use crate::net_process::{finish, program, robot, rsx, start_hub, Killer};

fn read_line(r: &mut impl BufRead) -> String {
    let mut line = String::new();
    r.read_line(&mut line).unwrap();
    line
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

/// Sends `to` a message until the hub takes it (the robot may be between
/// connections).
fn send_when_there(link: &mut TcpLink, to: &str, kind: &str, data: serde_json::Value) {
    let end = Instant::now() + Duration::from_secs(30);
    while link.send(msg(Some(to), kind, data.clone())).is_err() {
        assert!(Instant::now() < end, "{to} never came back");
        std::thread::sleep(Duration::from_millis(100));
    }
}

/// A robot waiting in `expect(…, 2000)` while another floods it with
/// messages warns after 2 s and halts after 4 s: the deadline is an
/// instant, whatever arrives meanwhile (it was 5.2 s and 11.2 s at 1000
/// messages a second).
#[test]
fn unrelated_traffic_does_not_stretch_the_failure_rule() {
    let (_hub, addr) = start_hub();
    let mut watch = TcpLink::connect(&addr, "WATCH", None, HaltSignal::default()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let p = program(
        &dir,
        "w.rsx",
        "import msg\nwinsock()\nprint(\"waiting\")\nmsg.expect(\"V\", \"done\", 2000)\n",
    );
    let mut w = robot("W", &addr, &p);
    let mut out = BufReader::new(w.stdout.take().unwrap());
    // The flood starts before the wait, at about 1000 messages a second.
    let stop = Arc::new(AtomicBool::new(false));
    let sent = Arc::new(AtomicUsize::new(0));
    let flood = {
        let (stop, sent, addr) = (stop.clone(), sent.clone(), addr.clone());
        std::thread::spawn(move || {
            let mut f = TcpLink::connect(&addr, "F", None, HaltSignal::default()).unwrap();
            send_when_there(&mut f, "W", "noise", serde_json::json!(0));
            while !stop.load(Ordering::Relaxed) {
                for i in 0..10 {
                    if f.send(msg(Some("W"), "noise", serde_json::json!(i))).is_ok() {
                        sent.fetch_add(1, Ordering::Relaxed);
                    }
                }
                std::thread::sleep(Duration::from_millis(10));
            }
        })
    };
    assert_eq!(read_line(&mut out), "waiting\n");
    let t0 = Instant::now();
    let (mut warned, mut halted) = (None, None);
    while halted.is_none() && t0.elapsed() < Duration::from_secs(20) {
        if let Ok(std::task::Poll::Ready((Some(m), _))) = watch.recv(20) {
            match (m.from.as_str(), m.kind.as_str()) {
                ("W", "warning") => warned = Some(t0.elapsed()),
                ("W", "halt") => halted = Some(t0.elapsed()),
                _ => {}
            }
        }
    }
    let during = sent.load(Ordering::Relaxed);
    stop.store(true, Ordering::Relaxed);
    let _ = flood.join();
    let (code, _, err) = finish(w, Duration::from_secs(20));
    assert_eq!(code, 3, "{err}");
    let (warned, halted) = (warned.expect("no warning"), halted.expect("no halt"));
    assert!(during >= 1000, "only {during} messages flooded the wait");
    // The calculated time is 2 s, then 2 s more; the margins are for a
    // loaded machine (the line "waiting" is read a little after the wait
    // began, never before).
    assert!(
        warned >= Duration::from_millis(1800) && warned <= Duration::from_millis(2900),
        "warned after {warned:?}"
    );
    assert!(
        halted >= Duration::from_millis(3800) && halted <= Duration::from_millis(5000),
        "halted after {halted:?}"
    );
}

/// Stopping and continuing a robot (SIGSTOP for 0.2 s, five times) while
/// it waits interrupts its socket reads (EINTR): that is not a lost
/// connection, and the robot never reconnects.
#[test]
fn a_robot_stopped_and_continued_keeps_its_connection() {
    let (_hub, addr) = start_hub();
    let dir = tempfile::tempdir().unwrap();
    let p = program(
        &dir,
        "r.rsx",
        "import msg\nwinsock()\nprint(\"up\")\nlet m = msg.expect(\"X\", \"ping\", 30000)\nprint(\"got\", m.data, msg.stats().reconnects)\n",
    );
    let mut r = robot("R", &addr, &p);
    let pid = r.id();
    let mut out = BufReader::new(r.stdout.take().unwrap());
    assert_eq!(read_line(&mut out), "up\n");
    for _ in 0..5 {
        signal(pid, "-STOP");
        std::thread::sleep(Duration::from_millis(200));
        signal(pid, "-CONT");
        std::thread::sleep(Duration::from_millis(300));
    }
    let mut x = TcpLink::connect(&addr, "X", None, HaltSignal::default()).unwrap();
    send_when_there(&mut x, "R", "ping", serde_json::json!(7));
    let (code, _, err) = finish(r, Duration::from_secs(30));
    let mut rest = String::new();
    let _ = out.read_to_string(&mut rest);
    assert_eq!(code, 0, "{err}");
    assert_eq!(rest, "got 7 0\n", "{err}");
}

/// A robot frozen for longer than the hub's silence limit is dropped; a
/// halt sent meanwhile is kept for it, and it halts the moment it comes
/// back instead of going on working.
#[test]
fn a_halt_reaches_a_robot_that_was_away_when_it_was_sent() {
    let (_hub, addr) = start_hub();
    let dir = tempfile::tempdir().unwrap();
    let p = program(
        &dir,
        "r.rsx",
        "import msg\nwinsock()\nprint(\"up\")\nfor i = 1 to 300 do synchronize(100) end\nprint(\"went on working\")\n",
    );
    let mut r = robot("R", &addr, &p);
    let pid = r.id();
    let mut out = BufReader::new(r.stdout.take().unwrap());
    assert_eq!(read_line(&mut out), "up\n");
    let mut h = TcpLink::connect(&addr, "H", None, HaltSignal::default()).unwrap();
    signal(pid, "-STOP");
    // The hub drops R after 5 s of silence.
    let end = Instant::now() + Duration::from_secs(20);
    while h.query("R").unwrap().is_some() {
        assert!(Instant::now() < end, "the hub never dropped the frozen robot");
        std::thread::sleep(Duration::from_millis(100));
    }
    h.send(msg(None, "halt", serde_json::json!({"reason": "stop all"})))
        .unwrap();
    std::thread::sleep(Duration::from_millis(300));
    signal(pid, "-CONT");
    let t0 = Instant::now();
    let (code, _, err) = finish(r, Duration::from_secs(20));
    let mut rest = String::new();
    let _ = out.read_to_string(&mut rest);
    assert_eq!(code, 3, "{rest}{err}");
    assert!(err.contains("halted: stop all (from H)"), "{err}");
    assert_eq!(rest, "");
    assert!(t0.elapsed() < Duration::from_secs(10), "{:?}", t0.elapsed());
}

/// A hub restarted on the same address under running robots without
/// `try`: the one waiting for a message keeps waiting and gets the one sent
/// after the restart; the one sending every 100 ms goes on (a send waits
/// for the link to come back). Both end with exit code 0.
#[test]
fn robots_without_try_ride_out_a_hub_restart() {
    let (hub, addr) = start_hub();
    let dir = tempfile::tempdir().unwrap();
    let waiter = program(
        &dir,
        "w.rsx",
        "import msg\nwinsock()\nprint(\"up\")\nprint(msg.expect(\"X\", \"go\", 30000).data)\n",
    );
    let sender = program(
        &dir,
        "s.rsx",
        "import msg\nwinsock()\nprint(\"up\")\nfor i = 1 to 60 do\n  msg.broadcast(\"tick\", i)\n  synchronize(100)\nend\nprint(\"sent\", msg.stats().sent, msg.stats().reconnects >= 1)\n",
    );
    let mut w = robot("W", &addr, &waiter);
    let mut wout = BufReader::new(w.stdout.take().unwrap());
    assert_eq!(read_line(&mut wout), "up\n");
    let mut s = robot("S", &addr, &sender);
    let mut sout = BufReader::new(s.stdout.take().unwrap());
    assert_eq!(read_line(&mut sout), "up\n");
    std::thread::sleep(Duration::from_millis(1000));
    drop(hub);
    std::thread::sleep(Duration::from_millis(500));
    let child = rsx()
        .args(["hub", "--listen", &addr])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let _hub = Killer(child);
    let end = Instant::now() + Duration::from_secs(10);
    let mut x = loop {
        match TcpLink::connect(&addr, "X", None, HaltSignal::default()) {
            Ok(x) => break x,
            Err(e) => {
                assert!(Instant::now() < end, "the new hub does not listen: {e}");
                std::thread::sleep(Duration::from_millis(50));
            }
        }
    };
    send_when_there(&mut x, "W", "go", serde_json::json!("after"));
    let (cw, _, ew) = finish(w, Duration::from_secs(30));
    let (cs, _, es) = finish(s, Duration::from_secs(60));
    let (mut wrest, mut srest) = (String::new(), String::new());
    let _ = wout.read_to_string(&mut wrest);
    let _ = sout.read_to_string(&mut srest);
    assert_eq!((cw, cs), (0, 0), "W: {ew}\nS: {es}");
    assert_eq!(wrest, "after\n");
    assert_eq!(srest, "sent 60 true\n");
}

/// Past 10 000 messages kept while waiting for another, the oldest are
/// dropped: counted by kind in `msg.stats()` and said in `last_error()`.
#[test]
fn the_pending_queue_counts_what_it_drops() {
    let (_hub, addr) = start_hub();
    let dir = tempfile::tempdir().unwrap();
    let p = program(
        &dir,
        "r.rsx",
        "import msg\nwinsock()\nprint(\"up\")\nmsg.expect(\"S\", \"last\", 60000)\nlet s = msg.stats()\nprint(s.dropped, s.dropped_kinds.noise, s.pending)\nprint(msg.last_error())\n",
    );
    let mut r = robot("R", &addr, &p);
    let mut out = BufReader::new(r.stdout.take().unwrap());
    assert_eq!(read_line(&mut out), "up\n");
    let mut s = TcpLink::connect(&addr, "S", None, HaltSignal::default()).unwrap();
    for i in 0..10_050 {
        s.send(msg(Some("R"), "noise", serde_json::json!(i))).unwrap();
    }
    s.send(msg(Some("R"), "last", serde_json::json!(0))).unwrap();
    let (code, _, err) = finish(r, Duration::from_secs(120));
    let mut rest = String::new();
    let _ = out.read_to_string(&mut rest);
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        rest,
        "50 50 10000\nmore than 10000 messages were waiting to be taken: the oldest (`noise` from S) was dropped\n"
    );
}

/// A TCP proxy to `target` that can be paused (nothing goes either way
/// while it is): a partition between one robot and the hub.
fn pausing_proxy(target: String) -> (String, Arc<AtomicBool>) {
    let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = listener.local_addr().unwrap().to_string();
    let paused = Arc::new(AtomicBool::new(false));
    let flag = paused.clone();
    std::thread::spawn(move || {
        for client in listener.incoming().flatten() {
            let Ok(server) = std::net::TcpStream::connect(&target) else {
                continue;
            };
            for (from, to) in [
                (client.try_clone().unwrap(), server.try_clone().unwrap()),
                (server, client),
            ] {
                let paused = flag.clone();
                std::thread::spawn(move || pump(from, to, &paused));
            }
        }
    });
    (addr, paused)
}

fn pump(mut from: std::net::TcpStream, mut to: std::net::TcpStream, paused: &AtomicBool) {
    use std::io::Write;
    let _ = from.set_read_timeout(Some(Duration::from_millis(20)));
    let mut buf = [0u8; 16 * 1024];
    loop {
        if paused.load(Ordering::Relaxed) {
            std::thread::sleep(Duration::from_millis(10));
            continue;
        }
        match from.read(&mut buf) {
            Ok(0) => break,
            Ok(n) => {
                if to.write_all(&buf[..n]).is_err() {
                    break;
                }
            }
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                ) => {}
            Err(_) => break,
        }
    }
    let _ = to.shutdown(std::net::Shutdown::Both);
}

/// Task messages a robot sends while it is cut off from the hub (a
/// partition of 6 s, longer than both sides' silence limits) all arrive,
/// once each and in order, once it is back: the sender keeps what the hub
/// has not acknowledged and sends it again on its next connection (all
/// of them were lost before).
#[test]
fn task_messages_sent_through_a_partition_arrive_once_each_when_it_heals() {
    let addr = format!("127.0.0.1:{}", crate::net_process::free_port());
    let child = rsx()
        .args(["hub", "--listen", &addr, "--robots", "R,S"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let _hub = Killer(child);
    let end = Instant::now() + Duration::from_secs(10);
    while std::net::TcpStream::connect(&addr).is_err() {
        assert!(Instant::now() < end, "the hub does not listen");
        std::thread::sleep(Duration::from_millis(20));
    }
    let (via, paused) = pausing_proxy(addr.clone());
    let dir = tempfile::tempdir().unwrap();
    let receiver = program(
        &dir,
        "r.rsx",
        "import msg\nwinsock()\nprint(\"up\")\nlet got = []\nfor i = 1 to 10 do push(got, msg.expect(\"S\", \"job\", 30000).data) end\nprint(got)\n",
    );
    let sender = program(
        &dir,
        "s.rsx",
        "import msg\nwinsock()\nprint(\"up\")\nmsg.expect(\"T\", \"go\", 30000)\nfor i = 1 to 10 do\n  msg.send(\"R\", \"job\", i)\n  synchronize(500)\nend\nprint(\"sent\", msg.stats().reconnects >= 1)\n",
    );
    let mut r = robot("R", &addr, &receiver);
    let mut rout = BufReader::new(r.stdout.take().unwrap());
    assert_eq!(read_line(&mut rout), "up\n");
    let mut s = robot("S", &via, &sender);
    let mut sout = BufReader::new(s.stdout.take().unwrap());
    assert_eq!(read_line(&mut sout), "up\n");
    let mut t = TcpLink::connect(&addr, "T", None, HaltSignal::default()).unwrap();
    send_when_there(&mut t, "S", "go", serde_json::json!(0));
    // S sends for 5 s; the partition starts at about its first message.
    std::thread::sleep(Duration::from_millis(200));
    paused.store(true, Ordering::Relaxed);
    std::thread::sleep(Duration::from_secs(6));
    paused.store(false, Ordering::Relaxed);
    let (cs, _, es) = finish(s, Duration::from_secs(60));
    let (cr, _, er) = finish(r, Duration::from_secs(60));
    let (mut srest, mut rrest) = (String::new(), String::new());
    let _ = sout.read_to_string(&mut srest);
    let _ = rout.read_to_string(&mut rrest);
    assert_eq!((cs, cr), (0, 0), "S: {es}\nR: {er}");
    assert_eq!(srest, "sent true\n");
    assert_eq!(rrest, "[1, 2, 3, 4, 5, 6, 7, 8, 9, 10]\n");
}
