//! Messaging benchmark (`cargo bench --bench hub`), everything in one run
//! on loopback, each transport with the same topology — robot A → relay →
//! robot B → relay → robot A — and the same frames:
//!
//! 1. round trip A → B → A: through the embedded hub (its default
//!    configuration), through Mosquitto (started here on a free port; the
//!    Debian package `mosquitto` must be installed), and through a raw TCP
//!    byte relay that only forwards length-prefixed frames (the floor any
//!    relay has to pay). Goals: the hub within 1.5x the raw relay at p50,
//!    and faster than Mosquitto.
//! 2. one-way throughput A → B through the hub (goal >= 200 000 msg/s).
//! 3. 100 connected robots all broadcasting.
//!
//! Every answer is checked (right sequence number, nothing missing): a
//! wrong or missing result ends the run with an error, not a figure. A
//! goal that is MISSED fails the bench too (exit code 1, after every part
//! has printed its figures).
//!
//! `cargo bench --bench hub -- raw hub mosquitto throughput broadcast` runs
//! only the parts named (for profiling one path); no names: all of them.

use std::io::{Read, Write};
use std::net::{TcpListener, TcpStream};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::task::Poll;
use std::time::{Duration, Instant};

use rsx::net::client::TcpLink;
use rsx::net::hub::{HubConfig, HubHandle};
use rsx::net::link::Link;
use rsx::net::mqtt::MqttLink;
use rsx::net::wire::{self, Frame, Message};
use rsx::net::HaltSignal;

const ROUNDS: usize = 5000;
const WARMUP: usize = 200;

fn msg(to: Option<&str>, kind: &str, n: i64) -> Message {
    Message {
        from: String::new(),
        to: to.map(str::to_string),
        kind: kind.to_string(),
        data: serde_json::json!({ "n": n }),
        time: 0,
    }
}

fn percentile(v: &mut [Duration], p: f64) -> Duration {
    v.sort();
    v[((v.len() as f64 - 1.0) * p) as usize]
}

fn us(d: Duration) -> f64 {
    d.as_secs_f64() * 1e6
}

/// Round trips between two robots on any link: B answers every `ping n`
/// with `pong n`; A checks each answer.
fn link_round_trips(mut a: Box<dyn Link + Send>, mut b: Box<dyn Link + Send>, what: &str) -> Vec<Duration> {
    let who = what.to_string();
    let echo = std::thread::spawn(move || {
        let what = who;
        for _ in 0..ROUNDS + WARMUP {
            match b.recv(10_000) {
                Ok(Poll::Ready((Some(m), _))) if m.kind == "ping" => {
                    let n = m.data["n"].as_i64().unwrap_or(-1);
                    b.send(msg(Some(&m.from), "pong", n)).expect("pong sent");
                }
                other => panic!("{what}: B got {other:?} instead of a ping"),
            }
        }
        b
    });
    let mut times = Vec::with_capacity(ROUNDS);
    for i in 0..ROUNDS + WARMUP {
        let t = Instant::now();
        a.send(msg(Some("B"), "ping", i as i64)).expect("ping sent");
        match a.recv(10_000) {
            Ok(Poll::Ready((Some(m), _))) if m.kind == "pong" && m.data["n"] == i as i64 => {}
            other => panic!("{what}: round {i} got {other:?} instead of pong {i}"),
        }
        if i >= WARMUP {
            times.push(t.elapsed());
        }
    }
    let mut b = echo.join().expect("echo thread");
    b.close();
    a.close();
    times
}

fn read_frame(s: &mut TcpStream, buf: &mut Vec<u8>) -> std::io::Result<()> {
    let mut len = [0u8; 4];
    s.read_exact(&mut len)?;
    buf.resize(u32::from_be_bytes(len) as usize, 0);
    s.read_exact(buf)?;
    Ok(())
}

/// A raw relay: two clients connect; every length-prefixed frame from one
/// goes to the other as one write, nothing parsed.
fn raw_relay() -> String {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = listener.local_addr().unwrap().to_string();
    std::thread::spawn(move || {
        let (a, _) = listener.accept().unwrap();
        let (b, _) = listener.accept().unwrap();
        for s in [&a, &b] {
            s.set_nodelay(true).unwrap();
        }
        let forward = |mut from: TcpStream, mut to: TcpStream| {
            std::thread::spawn(move || {
                let mut body = Vec::new();
                let mut out = Vec::new();
                while read_frame(&mut from, &mut body).is_ok() {
                    out.clear();
                    out.extend_from_slice(&(body.len() as u32).to_be_bytes());
                    out.extend_from_slice(&body);
                    if to.write_all(&out).is_err() {
                        break;
                    }
                }
            })
        };
        forward(a.try_clone().unwrap(), b.try_clone().unwrap());
        forward(b, a);
    });
    addr
}

fn raw_round_trips(frame: &[u8]) -> Vec<Duration> {
    let addr = raw_relay();
    let mut a = TcpStream::connect(&addr).unwrap();
    std::thread::sleep(Duration::from_millis(50));
    let mut b = TcpStream::connect(&addr).unwrap();
    a.set_nodelay(true).unwrap();
    b.set_nodelay(true).unwrap();
    let echo = std::thread::spawn(move || {
        let mut body = Vec::new();
        let mut out = Vec::new();
        for _ in 0..ROUNDS + WARMUP {
            read_frame(&mut b, &mut body).expect("relay delivers to B");
            out.clear();
            out.extend_from_slice(&(body.len() as u32).to_be_bytes());
            out.extend_from_slice(&body);
            b.write_all(&out).unwrap();
        }
    });
    let mut times = Vec::with_capacity(ROUNDS);
    let mut body = Vec::new();
    for i in 0..ROUNDS + WARMUP {
        let t = Instant::now();
        a.write_all(frame).unwrap();
        read_frame(&mut a, &mut body).expect("relay delivers to A");
        assert_eq!(body.len() + 4, frame.len(), "the relay changed a frame");
        if i >= WARMUP {
            times.push(t.elapsed());
        }
    }
    echo.join().unwrap();
    times
}

struct Mosquitto {
    child: Child,
    port: u16,
    _dir: tempfile::TempDir,
}

impl Drop for Mosquitto {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn mosquitto() -> Mosquitto {
    let exe = [
        "/usr/sbin/mosquitto",
        "/usr/bin/mosquitto",
        "/usr/local/sbin/mosquitto",
    ]
    .into_iter()
    .find(|p| std::path::Path::new(p).is_file())
    .unwrap_or_else(|| {
        panic!("mosquitto is not installed (Debian package `mosquitto`): the benchmark compares against it")
    });
    let port = TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let dir = tempfile::tempdir().unwrap();
    let conf = dir.path().join("m.conf");
    std::fs::write(
        &conf,
        format!("listener {port} 127.0.0.1\nallow_anonymous true\nset_tcp_nodelay true\n"),
    )
    .unwrap();
    let child = Command::new(exe)
        .arg("-c")
        .arg(&conf)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("mosquitto starts");
    let end = Instant::now() + Duration::from_secs(10);
    while TcpStream::connect(("127.0.0.1", port)).is_err() {
        assert!(Instant::now() < end, "mosquitto does not listen");
        std::thread::sleep(Duration::from_millis(20));
    }
    Mosquitto {
        child,
        port,
        _dir: dir,
    }
}

fn tcp(addr: &str, name: &str) -> Box<dyn Link + Send> {
    Box::new(TcpLink::connect(addr, name, None, HaltSignal::default()).expect("robot connects to the hub"))
}

fn report(label: &str, times: &mut [Duration]) -> Duration {
    let (p50, p99) = (percentile(times, 0.5), percentile(times, 0.99));
    println!("  {label:<22} p50 {:>7.1} us  p99 {:>7.1} us", us(p50), us(p99));
    p50
}

fn mosquitto_round_trips() -> Vec<Duration> {
    let broker = mosquitto();
    let url = match rsx::net::url::parse(&format!("mqtt://127.0.0.1:{}/bench", broker.port), None) {
        Ok(rsx::net::url::HubAddr::Mqtt(u)) => u,
        other => panic!("bad broker URL: {other:?}"),
    };
    let ma = Box::new(MqttLink::connect(&url, "A", HaltSignal::default()).expect("A joins Mosquitto"));
    let mb = Box::new(MqttLink::connect(&url, "B", HaltSignal::default()).expect("B joins Mosquitto"));
    link_round_trips(ma, mb, "mosquitto")
}

const PARTS: [&str; 5] = ["raw", "hub", "mosquitto", "throughput", "broadcast"];

fn main() {
    // `cargo bench` passes `--bench`; any other word names a part to run.
    let named: Vec<String> = std::env::args().skip(1).filter(|a| !a.starts_with('-')).collect();
    if let Some(bad) = named.iter().find(|a| !PARTS.contains(&a.as_str())) {
        eprintln!("unknown part `{bad}`; the parts are {}", PARTS.join(", "));
        std::process::exit(2);
    }
    let run = |part: &str| named.is_empty() || named.iter().any(|a| a == part);
    let hub = HubHandle::start("127.0.0.1:0", HubConfig::default()).expect("hub");
    let addr = hub.addr.to_string();
    let frame = wire::encode(&Frame::Msg(msg(Some("B"), "ping", 1))).unwrap();
    let mut missed: Vec<&str> = Vec::new();

    // 1. Round trips, three ways.
    if run("raw") || run("hub") || run("mosquitto") {
        println!(
            "round trip A -> B -> A ({ROUNDS} rounds after {WARMUP} warm-up, {}-byte frames, each way through a relay)",
            frame.len()
        );
        let raw = run("raw").then(|| raw_round_trips(&frame));
        let hubbed = run("hub").then(|| link_round_trips(tcp(&addr, "A"), tcp(&addr, "B"), "hub"));
        let mqtt = run("mosquitto").then(mosquitto_round_trips);
        let r50 = raw.map(|mut t| report("raw TCP relay", &mut t));
        let h50 = hubbed.map(|mut t| report("embedded hub", &mut t));
        let m50 = mqtt.map(|mut t| report("Mosquitto (QoS 1)", &mut t));
        if let (Some(r50), Some(h50), Some(m50)) = (r50, h50, m50) {
            let ratio = h50.as_secs_f64() / r50.as_secs_f64();
            println!(
                "  hub / raw relay at p50: {ratio:.2}x (goal <= 1.5x: {}); hub / Mosquitto: {:.2}x (goal < 1: {})",
                goal(ratio <= 1.5, "hub within 1.5x the raw relay", &mut missed),
                h50.as_secs_f64() / m50.as_secs_f64(),
                goal(h50 < m50, "hub faster than Mosquitto", &mut missed)
            );
        }
    }
    if run("throughput") {
        let rate = throughput(&addr);
        goal(rate >= 200_000.0, "200 000 messages/s one way", &mut missed);
    }
    if run("broadcast") {
        broadcast(&addr);
    }
    hub.stop();
    if !missed.is_empty() {
        eprintln!("goals MISSED: {}", missed.join("; "));
        std::process::exit(1);
    }
}

/// "met" or "MISSED" for a goal, noting a missed one.
fn goal(met: bool, what: &'static str, missed: &mut Vec<&'static str>) -> &'static str {
    if met {
        "met"
    } else {
        missed.push(what);
        "MISSED"
    }
}

/// 2. One-way throughput through the hub; messages per second.
fn throughput(addr: &str) -> f64 {
    let total = 200_000usize;
    let mut a = TcpLink::connect(addr, "TA", None, HaltSignal::default()).expect("TA");
    let mut b = TcpLink::connect(addr, "TB", None, HaltSignal::default()).expect("TB");
    let counter = std::thread::spawn(move || {
        let mut next = 0i64;
        while (next as usize) < total {
            match b.recv(10_000) {
                Ok(Poll::Ready((Some(m), _))) if m.kind == "bulk" => {
                    let n = m.data["n"].as_i64().unwrap_or(-1);
                    assert_eq!(n, next, "message {next} is missing or out of order");
                    next += 1;
                }
                Ok(Poll::Ready((Some(_), _))) => {}
                other => panic!("throughput: {next} of {total} received, then {other:?}"),
            }
        }
        next as usize
    });
    let t = Instant::now();
    for i in 0..total {
        a.send(msg(Some("TB"), "bulk", i as i64)).expect("bulk send");
    }
    let sent = t.elapsed();
    let got = counter.join().expect("every message arrives, in order");
    let all = t.elapsed();
    let rate = got as f64 / all.as_secs_f64();
    println!("one-way throughput through the hub ({total} messages TA -> TB)");
    println!(
        "  sent in {:.3} s, all {got} received in order in {:.3} s: {rate:.0} messages/s (goal >= 200000: {})",
        sent.as_secs_f64(),
        all.as_secs_f64(),
        if rate >= 200_000.0 { "met" } else { "MISSED" }
    );
    drop(a);
    rate
}

/// 3. 100 robots broadcasting.
fn broadcast(addr: &str) {
    let robots = 100;
    let each = 20;
    let links: Vec<TcpLink> = (0..robots)
        .map(|i| TcpLink::connect(addr, &format!("R{i}"), None, HaltSignal::default()).expect("robot"))
        .collect();
    let received = Arc::new(AtomicUsize::new(0));
    let expected = robots * (robots - 1) * each;
    let t = Instant::now();
    let handles: Vec<_> = links
        .into_iter()
        .map(|mut l| {
            let received = received.clone();
            std::thread::spawn(move || {
                for i in 0..each {
                    l.send(msg(None, "cast", i as i64)).expect("broadcast");
                }
                let mut got = 0;
                while got < (robots - 1) * each {
                    match l.recv(10_000) {
                        Ok(Poll::Ready((Some(m), _))) if m.kind == "cast" => got += 1,
                        Ok(Poll::Ready((Some(_), _))) => {}
                        _ => break,
                    }
                }
                received.fetch_add(got, Ordering::Relaxed);
            })
        })
        .collect();
    for h in handles {
        let _ = h.join();
    }
    let took = t.elapsed();
    let n = received.load(Ordering::Relaxed);
    assert_eq!(n, expected, "broadcast deliveries went missing");
    println!("{robots} robots broadcasting {each} messages each");
    println!(
        "  {n} of {expected} deliveries in {:.3} s: {:.0} deliveries/s",
        took.as_secs_f64(),
        n as f64 / took.as_secs_f64()
    );
}
