//! Messaging benchmark (run with `cargo bench --bench hub`):
//!
//! 1. round trip between two robots through the hub, against a raw TCP
//!    echo of the same frame size in the same run (goal: p50 <= 2x raw);
//! 2. one-way throughput from one robot to another (goal >= 100 000 msg/s);
//! 3. 100 connected robots all broadcasting.
//!
//! Everything runs on loopback in this process; figures are printed.

use std::io::{Read, Write};
use std::net::{TcpListener, TcpStream};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use rsx::net::client::TcpLink;
use rsx::net::hub::{HubConfig, HubHandle};
use rsx::net::link::Link;
use rsx::net::wire::Message;
use rsx::net::HaltSignal;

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

fn raw_echo(rounds: usize, size: usize) -> Vec<Duration> {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = listener.local_addr().unwrap();
    std::thread::spawn(move || {
        let (mut s, _) = listener.accept().unwrap();
        s.set_nodelay(true).unwrap();
        let mut buf = vec![0u8; size];
        while s.read_exact(&mut buf).is_ok() {
            if s.write_all(&buf).is_err() {
                break;
            }
        }
    });
    let mut c = TcpStream::connect(addr).unwrap();
    c.set_nodelay(true).unwrap();
    let out = vec![7u8; size];
    let mut back = vec![0u8; size];
    let mut times = Vec::with_capacity(rounds);
    for _ in 0..rounds {
        let t = Instant::now();
        c.write_all(&out).unwrap();
        c.read_exact(&mut back).unwrap();
        times.push(t.elapsed());
    }
    times
}

fn link(addr: &str, name: &str) -> TcpLink {
    TcpLink::connect(addr, name, None, HaltSignal::default()).expect("connect")
}

fn main() {
    let hub = HubHandle::start("127.0.0.1:0", HubConfig::default()).expect("hub");
    let addr = hub.addr.to_string();
    let frame_size = rsx::net::wire::encode(&rsx::net::wire::Frame::Msg(msg(Some("B"), "ping", 1)))
        .unwrap()
        .len();

    // 1. Round trip.
    let rounds = 5000;
    let mut raw = raw_echo(rounds, frame_size);
    let mut a = link(&addr, "A");
    let mut b = link(&addr, "B");
    let echo = std::thread::spawn(move || {
        let mut n = 0;
        while n < rounds + 100 {
            if let Ok((Some(m), _)) = b.recv(5000) {
                let _ = b.send(msg(Some(&m.from), "pong", n as i64));
                n += 1;
            } else {
                break;
            }
        }
        b
    });
    for _ in 0..100 {
        a.send(msg(Some("B"), "ping", 0)).unwrap();
        let _ = a.recv(5000).unwrap();
    }
    let mut hubbed = Vec::with_capacity(rounds);
    for i in 0..rounds {
        let t = Instant::now();
        a.send(msg(Some("B"), "ping", i as i64)).unwrap();
        let (m, _) = a.recv(5000).unwrap();
        assert!(m.is_some(), "no pong");
        hubbed.push(t.elapsed());
    }
    let mut b = echo.join().unwrap();
    let (r50, r99) = (percentile(&mut raw, 0.5), percentile(&mut raw, 0.99));
    let (h50, h99) = (percentile(&mut hubbed, 0.5), percentile(&mut hubbed, 0.99));
    println!("round trip ({rounds} rounds, {frame_size}-byte frames)");
    println!(
        "  raw TCP echo     p50 {:>7.1} us  p99 {:>7.1} us",
        r50.as_secs_f64() * 1e6,
        r99.as_secs_f64() * 1e6
    );
    println!(
        "  through the hub  p50 {:>7.1} us  p99 {:>7.1} us   ({:.2}x raw at p50; goal <= 2x)",
        h50.as_secs_f64() * 1e6,
        h99.as_secs_f64() * 1e6,
        h50.as_secs_f64() / r50.as_secs_f64()
    );

    // 2. One-way throughput.
    let total = 200_000;
    let counter = std::thread::spawn(move || {
        let mut got = 0;
        let start = Instant::now();
        while got < total {
            match b.recv(5000) {
                Ok((Some(m), _)) if m.kind == "bulk" => got += 1,
                Ok((Some(_), _)) => {}
                _ => break,
            }
        }
        (got, start.elapsed())
    });
    let t = Instant::now();
    for i in 0..total {
        a.send(msg(Some("B"), "bulk", i as i64)).unwrap();
    }
    let sent = t.elapsed();
    let (got, _) = counter.join().unwrap();
    let all = t.elapsed();
    println!("one-way throughput ({total} messages A -> B)");
    println!(
        "  sent in {:.3} s, all {got} received in {:.3} s: {:.0} messages/s (goal >= 100000)",
        sent.as_secs_f64(),
        all.as_secs_f64(),
        got as f64 / all.as_secs_f64()
    );

    // 3. 100 robots broadcasting.
    let robots = 100;
    let each = 20;
    let links: Vec<TcpLink> = (0..robots).map(|i| link(&addr, &format!("R{i}"))).collect();
    let received = Arc::new(AtomicUsize::new(0));
    let expected = robots * (robots - 1) * each;
    let t = Instant::now();
    let handles: Vec<_> = links
        .into_iter()
        .map(|mut l| {
            let received = received.clone();
            std::thread::spawn(move || {
                for i in 0..each {
                    l.send(msg(None, "cast", i as i64)).unwrap();
                }
                let mut got = 0;
                while got < (robots - 1) * each {
                    match l.recv(10_000) {
                        Ok((Some(m), _)) if m.kind == "cast" => got += 1,
                        Ok((Some(_), _)) => {}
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
    println!("{robots} robots broadcasting {each} messages each");
    println!(
        "  {n} of {expected} deliveries in {:.3} s: {:.0} deliveries/s",
        took.as_secs_f64(),
        n as f64 / took.as_secs_f64()
    );
    drop(a);
    hub.stop();
}
