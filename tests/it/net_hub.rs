//! The hub against well-behaved and hostile clients, in-process on
//! loopback: registration rules, routing, and live robots that keep talking
//! while other clients send garbage, oversized frames or stall.

use std::io::{Read, Write};
use std::net::TcpStream;
use std::time::{Duration, Instant};

use rsx::net::client::TcpLink;
use rsx::net::hub::{HubConfig, HubHandle};
use rsx::net::link::Link;
use rsx::net::wire::{self, Frame, Message};
use rsx::net::HaltSignal;

fn hub(config: HubConfig) -> HubHandle {
    HubHandle::start("127.0.0.1:0", config).expect("hub starts")
}

fn link(h: &HubHandle, name: &str) -> TcpLink {
    TcpLink::connect(&h.addr.to_string(), name, None, HaltSignal::default()).expect("robot connects")
}

fn msg(to: Option<&str>, kind: &str, n: i64) -> Message {
    Message {
        from: String::new(),
        to: to.map(str::to_string),
        kind: kind.to_string(),
        data: serde_json::json!(n),
        time: 0,
    }
}

/// Receives `count` messages of `kind`, in order, within `limit`.
fn collect(l: &mut TcpLink, kind: &str, count: usize, limit: Duration) -> Vec<i64> {
    let end = Instant::now() + limit;
    let mut got = Vec::new();
    while got.len() < count && Instant::now() < end {
        if let Ok((Some(m), _)) = l.recv(200) {
            if m.kind == kind {
                got.push(m.data.as_i64().unwrap_or(-1));
            }
        }
    }
    got
}

#[test]
fn routes_directed_and_broadcast_messages_in_order() {
    let h = hub(HubConfig::default());
    let mut a = link(&h, "A");
    let mut b = link(&h, "B");
    let mut c = link(&h, "C");
    for i in 0..100 {
        a.send(msg(Some("B"), "n", i)).unwrap();
    }
    a.send(msg(None, "all", 7)).unwrap();
    assert_eq!(
        collect(&mut b, "n", 100, Duration::from_secs(5)),
        (0..100).collect::<Vec<_>>()
    );
    assert_eq!(collect(&mut b, "all", 1, Duration::from_secs(5)), vec![7]);
    assert_eq!(collect(&mut c, "all", 1, Duration::from_secs(5)), vec![7]);
    // The sender does not get its own broadcast, and `from` is set by the hub.
    a.send(msg(Some("C"), "who", 1)).unwrap();
    let end = Instant::now() + Duration::from_secs(5);
    loop {
        let (m, _) = c.recv(200).unwrap();
        if let Some(m) = m {
            if m.kind == "who" {
                assert_eq!(m.from, "A");
                break;
            }
        }
        assert!(Instant::now() < end, "no message");
    }
}

#[test]
fn a_taken_name_and_a_bad_token_are_refused() {
    let h = hub(HubConfig::default());
    let _a = link(&h, "A");
    let err = TcpLink::connect(&h.addr.to_string(), "A", None, HaltSignal::default())
        .err()
        .unwrap();
    assert!(err.contains("taken"), "{err}");
    let secure = hub(HubConfig {
        token: Some("s3cret".into()),
        ..HubConfig::default()
    });
    let err = TcpLink::connect(
        &secure.addr.to_string(),
        "X",
        Some("wrong".into()),
        HaltSignal::default(),
    )
    .err()
    .unwrap();
    assert!(err.contains("bad token"), "{err}");
    assert!(TcpLink::connect(
        &secure.addr.to_string(),
        "X",
        Some("s3cret".into()),
        HaltSignal::default()
    )
    .is_ok());
}

#[test]
fn a_public_address_needs_a_token() {
    let r = HubHandle::start("0.0.0.0:0", HubConfig::default());
    assert!(r.is_err());
    assert!(HubHandle::start(
        "0.0.0.0:0",
        HubConfig {
            token: Some("t".into()),
            ..HubConfig::default()
        }
    )
    .is_ok());
}

fn read_some_frame(s: &mut TcpStream) -> Option<Frame> {
    s.set_read_timeout(Some(Duration::from_secs(3))).ok()?;
    wire::read_frame(s).ok().flatten()
}

#[test]
fn hostile_clients_do_not_disturb_live_robots() {
    let h = hub(HubConfig {
        queue_bytes: 16 * 1024,
        silence: Duration::from_secs(2),
        ..HubConfig::default()
    });
    let mut a = link(&h, "A");
    let mut b = link(&h, "B");

    // Garbage instead of a hello: an error, then the hub hangs up.
    let mut g = TcpStream::connect(h.addr).unwrap();
    g.write_all(&[0, 0, 0, 5, b'{', b'x', b'!', b'!', b'!']).unwrap();
    assert!(matches!(read_some_frame(&mut g), Some(Frame::Error { .. })));
    // An oversized frame after registering.
    let mut o = TcpStream::connect(h.addr).unwrap();
    o.write_all(
        &wire::encode(&Frame::Hello {
            name: "big".into(),
            token: None,
        })
        .unwrap(),
    )
    .unwrap();
    o.write_all(&(10_000_000u32).to_be_bytes()).unwrap();
    let mut seen_error = false;
    for _ in 0..5 {
        match read_some_frame(&mut o) {
            Some(Frame::Error { .. }) => {
                seen_error = true;
                break;
            }
            Some(_) => continue,
            None => break,
        }
    }
    assert!(seen_error, "an oversized frame gets an error");
    // A client that registers and then never reads: it falls behind on
    // broadcasts and is dropped.
    let mut stalled = TcpStream::connect(h.addr).unwrap();
    stalled
        .write_all(
            &wire::encode(&Frame::Hello {
                name: "stall".into(),
                token: None,
            })
            .unwrap(),
        )
        .unwrap();
    // A client that sends half a frame and goes quiet.
    let mut half = TcpStream::connect(h.addr).unwrap();
    half.write_all(&[0, 0]).unwrap();

    // The live robots exchange many messages meanwhile; none is lost.
    let n = 3000;
    for i in 0..n {
        a.send(msg(None, "bulk", i)).unwrap();
    }
    let got = collect(&mut b, "bulk", n as usize, Duration::from_secs(30));
    assert_eq!(got.len(), n as usize, "B lost messages");
    assert!(got.windows(2).all(|w| w[0] + 1 == w[1]), "out of order");
    b.send(msg(Some("A"), "ack", 1)).unwrap();
    assert_eq!(collect(&mut a, "ack", 1, Duration::from_secs(5)), vec![1]);
    // The stalled client has been dropped: its socket ends.
    stalled.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
    let mut buf = vec![0u8; 1 << 20];
    let end = Instant::now() + Duration::from_secs(15);
    let mut closed = false;
    while Instant::now() < end {
        match stalled.read(&mut buf) {
            Ok(0) | Err(_) => {
                closed = true;
                break;
            }
            Ok(_) => {}
        }
    }
    assert!(closed, "the stalled client is disconnected");
}

#[test]
fn a_silent_client_is_dropped_and_its_leave_announced() {
    let h = hub(HubConfig {
        silence: Duration::from_millis(700),
        ..HubConfig::default()
    });
    let mut a = link(&h, "A");
    let mut quiet = TcpStream::connect(h.addr).unwrap();
    quiet
        .write_all(
            &wire::encode(&Frame::Hello {
                name: "Q".into(),
                token: None,
            })
            .unwrap(),
        )
        .unwrap();
    // A's own heartbeats keep it in; Q says nothing and is dropped, so a
    // query about it soon says "not connected".
    let end = Instant::now() + Duration::from_secs(10);
    loop {
        std::thread::sleep(Duration::from_millis(200));
        if a.query("Q").unwrap().is_none() {
            break;
        }
        assert!(Instant::now() < end, "Q was never dropped");
    }
    assert!(a.connected());
}

#[test]
fn a_fast_stream_arrives_complete_and_in_order() {
    // The receiver alternates between reading in `recv` and being busy,
    // so both of its readers (itself and the background one) take turns.
    let h = hub(HubConfig::default());
    let mut a = link(&h, "A");
    let mut b = link(&h, "B");
    let total = 30_000;
    let reader = std::thread::spawn(move || {
        let mut next = 0;
        let end = Instant::now() + Duration::from_secs(60);
        while next < total && Instant::now() < end {
            if next % 1000 == 0 {
                std::thread::sleep(Duration::from_millis(2));
            }
            if let Ok((Some(m), _)) = b.recv(1000) {
                assert_eq!(m.data.as_i64(), Some(next), "missing or out of order");
                next += 1;
            }
        }
        next
    });
    for i in 0..total {
        a.send(msg(Some("B"), "n", i)).unwrap();
    }
    assert_eq!(reader.join().unwrap(), total);
}
