//! The hub against well-behaved and hostile clients, in-process on
//! loopback: registration rules, routing, and live robots that keep talking
//! while other clients send garbage, oversized frames or stall.

use std::io::{Read, Write};
use std::net::TcpStream;
use std::time::{Duration, Instant};

use rsx::net::client::TcpLink;
use rsx::net::hub::{HubConfig, HubHandle};
use rsx::net::link::{LastError, Link, LinkError};
use rsx::net::wire::{self, Fault, Frame, Message, Refusal};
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
        if let Ok(std::task::Poll::Ready((Some(m), _))) = l.recv(200) {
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
        let std::task::Poll::Ready((m, _)) = c.recv(200).unwrap() else {
            panic!("a TCP link never suspends")
        };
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
        .unwrap()
        .to_string();
    assert!(err.contains("taken"), "{err}");
    let secure = hub(HubConfig {
        token: Some("s3cret".into()),
        ..HubConfig::default()
    });
    // Another token, one of the right length that differs in one byte,
    // a prefix of the real one, the real one and more, an empty one, none.
    for given in [
        Some("wrong"),
        Some("s3creT"),
        Some("t3cret"),
        Some("s3cre"),
        Some("s3cret!"),
        Some(""),
        None,
    ] {
        let err = TcpLink::connect(
            &secure.addr.to_string(),
            "X",
            given.map(str::to_string),
            HaltSignal::default(),
        )
        .err()
        .unwrap_or_else(|| panic!("the token {given:?} is accepted"))
        .to_string();
        assert!(err.contains("bad token"), "{given:?}: {err}");
    }
    assert!(TcpLink::connect(
        &secure.addr.to_string(),
        "X",
        Some("s3cret".into()),
        HaltSignal::default()
    )
    .is_ok());
}

/// The hub's answer to a hello of `name` (with `token` and a resume key
/// of its own) on a raw connection, and the connection.
fn answer(h: &HubHandle, name: &str, token: Option<&str>, resume: &str) -> (TcpStream, Option<Frame>) {
    let mut s = TcpStream::connect(h.addr).expect("connect to the hub");
    s.write_all(
        &wire::encode(&Frame::Hello {
            name: name.into(),
            token: token.map(str::to_string),
            resume: Some(resume.into()),
            reports: None,
        })
        .unwrap(),
    )
    .unwrap();
    let f = read_some_frame(&mut s);
    (s, f)
}

/// The code of a refusal, or what came instead.
fn code(f: Option<Frame>) -> Result<Refusal, String> {
    match f {
        Some(Frame::Refused { code, .. }) => Ok(code),
        other => Err(format!("not a refusal: {other:?}")),
    }
}

#[test]
fn every_refusal_says_its_code() {
    let h = hub(HubConfig {
        token: Some("s3cret".into()),
        max_robots: 2,
        ..HubConfig::default()
    });
    let t = Some("s3cret");
    assert_eq!(code(answer(&h, "X", Some("wrong"), "k").1), Ok(Refusal::BadToken));
    assert_eq!(code(answer(&h, "X", None, "k").1), Ok(Refusal::BadToken));
    assert_eq!(code(answer(&h, "no spaces", t, "k").1), Ok(Refusal::BadName));
    let (_a, welcome) = answer(&h, "A", t, "key-of-a");
    assert!(matches!(welcome, Some(Frame::Welcome { .. })), "{welcome:?}");
    assert_eq!(code(answer(&h, "A", t, "another").1), Ok(Refusal::Taken));
    // B's connection is lost: its name is kept for it a while.
    let (b, welcome) = answer(&h, "B", t, "key-of-b");
    assert!(matches!(welcome, Some(Frame::Welcome { .. })), "{welcome:?}");
    drop(b);
    let end = Instant::now() + Duration::from_secs(5);
    loop {
        match code(answer(&h, "B", t, "a-guess").1) {
            Ok(Refusal::Reserved) => break,
            // The hub has not seen B go yet.
            Ok(Refusal::Taken) => assert!(Instant::now() < end, "B is never seen gone"),
            other => panic!("B while reserved: {other:?}"),
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let (_c, welcome) = answer(&h, "C", t, "key-of-c");
    assert!(matches!(welcome, Some(Frame::Welcome { .. })), "{welcome:?}");
    assert_eq!(code(answer(&h, "D", t, "key-of-d").1), Ok(Refusal::Full));
}

/// A link whose hub goes away records why as a lost connection, and what
/// it then writes (an offer) fails with that reason (typed, not read back
/// from text).
#[test]
fn a_link_that_lost_its_hub_reports_the_typed_reason() {
    let h = hub(HubConfig::default());
    let mut a = link(&h, "A");
    assert_eq!(a.last_error(), None);
    h.stop();
    let end = Instant::now() + Duration::from_secs(10);
    while a.connected() {
        assert!(Instant::now() < end, "the link never saw its hub go");
        std::thread::sleep(Duration::from_millis(20));
    }
    let last = a.last_error();
    let Some(LastError::Lost(why)) = &last else {
        panic!("not a lost connection: {last:?}");
    };
    assert!(!why.is_empty() && !why.contains("No connection"), "{why}");
    assert_eq!(
        last.as_ref().map(ToString::to_string),
        Some(format!("No connection: {why}"))
    );
    match a.offer(Default::default()) {
        Err(LinkError::NoConnection(Some(reason))) => {
            assert!(
                !reason.is_empty() && !reason.contains("No connection"),
                "{reason}"
            )
        }
        other => panic!("an offer over a lost link: {other:?}"),
    }
}

#[test]
fn a_public_address_needs_a_token() {
    let r = HubHandle::start("0.0.0.0:0", HubConfig::default());
    assert!(r.is_err());
    let short = HubHandle::start(
        "0.0.0.0:0",
        HubConfig {
            token: Some("fifteen-chars-x".into()),
            ..HubConfig::default()
        },
    );
    assert!(short.err().is_some_and(|e| e.contains("at least 16")));
    assert!(HubHandle::start(
        "0.0.0.0:0",
        HubConfig {
            token: Some("a-token-of-16-chars".into()),
            ..HubConfig::default()
        }
    )
    .is_ok());
}

fn read_some_frame(s: &mut TcpStream) -> Option<Frame> {
    s.set_read_timeout(Some(Duration::from_secs(3))).ok()?;
    wire::read_frame(s).ok().flatten()
}

/// Whether the hub hangs up on `s` within `limit` (reads until the end of
/// the stream, discarding what comes).
fn hung_up_within(s: &mut TcpStream, limit: Duration) -> bool {
    let end = Instant::now() + limit;
    let _ = s.set_read_timeout(Some(Duration::from_millis(200)));
    let mut buf = vec![0u8; 1 << 16];
    while Instant::now() < end {
        match s.read(&mut buf) {
            Ok(0) => return true,
            Ok(_) => {}
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                ) => {}
            Err(_) => return true,
        }
    }
    false
}

fn hello(s: &mut TcpStream, name: &str) {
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
}

/// Sends a heartbeat on a clone of `s` every 200 ms until `stop`.
fn keep_alive(
    s: &TcpStream,
    stop: std::sync::Arc<std::sync::atomic::AtomicBool>,
) -> std::thread::JoinHandle<()> {
    let mut w = s.try_clone().expect("clone the socket");
    std::thread::spawn(move || {
        let beat = wire::encode(&Frame::Heartbeat).unwrap();
        while !stop.load(std::sync::atomic::Ordering::Relaxed) {
            if w.write_all(&beat).is_err() {
                break;
            }
            std::thread::sleep(Duration::from_millis(200));
        }
    })
}

#[test]
fn garbage_oversized_and_half_frames_are_hung_up() {
    let h = hub(HubConfig {
        hello_timeout: Duration::from_millis(800),
        ..HubConfig::default()
    });
    let mut a = link(&h, "A");
    let mut b = link(&h, "B");

    // Garbage instead of a hello: an error, then the hub hangs up.
    let mut g = TcpStream::connect(h.addr).unwrap();
    g.write_all(&[0, 0, 0, 5, b'{', b'x', b'!', b'!', b'!']).unwrap();
    assert!(matches!(read_some_frame(&mut g), Some(Frame::Error { .. })));
    assert!(
        hung_up_within(&mut g, Duration::from_secs(5)),
        "the garbage client is hung up"
    );
    // An oversized frame after registering: an error, then the hang-up.
    let mut o = TcpStream::connect(h.addr).unwrap();
    hello(&mut o, "big");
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
    assert!(
        hung_up_within(&mut o, Duration::from_secs(5)),
        "the oversized client is hung up"
    );
    // Half a length prefix and then silence: no hello comes in time.
    let mut half = TcpStream::connect(h.addr).unwrap();
    half.write_all(&[0, 0]).unwrap();
    assert!(
        hung_up_within(&mut half, Duration::from_secs(5)),
        "the half-frame client is hung up"
    );
    // The live robots were not disturbed.
    a.send(msg(Some("B"), "still", 1)).unwrap();
    assert_eq!(collect(&mut b, "still", 1, Duration::from_secs(5)), vec![1]);
}

fn raw_frame(body: &str) -> Vec<u8> {
    let mut out = (body.len() as u32).to_be_bytes().to_vec();
    out.extend_from_slice(body.as_bytes());
    out
}

/// What the hub forwards as the bytes that came and what it rewrites:
/// a message naming another sender arrives with its real sender; one in
/// unusual but valid JSON (spaces, escapes, extra keys) arrives as the
/// same message; one whose data is not valid JSON for a message (a number
/// out of range) is a protocol error, and the client is hung up.
#[test]
fn senders_are_set_by_the_hub_and_forwarded_frames_are_checked() {
    let h = hub(HubConfig::default());
    let mut b = link(&h, "B");
    let mut r = TcpStream::connect(h.addr).unwrap();
    hello(&mut r, "R");
    assert!(matches!(read_some_frame(&mut r), Some(Frame::Welcome { .. })));
    r.write_all(&raw_frame(
        r#"{"type":"msg","from":"B","to":"B","kind":"forged","data":1}"#,
    ))
    .unwrap();
    r.write_all(&raw_frame(
        r#" { "kind" : "odd", "extra": [1, {"x": null}], "to":"\u0042", "data": {"s":"\u00e9\n"},
            "type": "msg", "from": "R", "time": 7 } "#,
    ))
    .unwrap();
    r.write_all(&raw_frame(
        r#"{"type":"msg","from":"R","to":"B","kind":"bad","data":1e400}"#,
    ))
    .unwrap();
    let end = Instant::now() + Duration::from_secs(5);
    let mut got = Vec::new();
    while got.len() < 2 && Instant::now() < end {
        if let Ok(std::task::Poll::Ready((Some(m), _))) = b.recv(200) {
            if m.kind != "presence" {
                got.push(m);
            }
        }
    }
    assert_eq!(got.len(), 2, "{got:?}");
    assert_eq!((got[0].from.as_str(), got[0].kind.as_str()), ("R", "forged"));
    assert_eq!(got[0].data, serde_json::json!(1));
    assert_eq!(
        got[1],
        Message {
            from: "R".into(),
            to: Some("B".into()),
            kind: "odd".into(),
            data: serde_json::json!({"s": "\u{e9}\n"}),
            time: 7,
        }
    );
    let mut refused = false;
    for _ in 0..5 {
        match read_some_frame(&mut r) {
            Some(Frame::Error { code, reason }) => {
                assert_eq!(code, Fault::BadFrame, "{reason}");
                refused = true;
                break;
            }
            Some(_) => continue,
            None => break,
        }
    }
    assert!(refused, "the out-of-range number is a protocol error");
    assert!(hung_up_within(&mut r, Duration::from_secs(5)), "and R is hung up");
    assert!(
        b.recv(300)
            .map(|got| match got {
                std::task::Poll::Ready((m, _)) => m.is_none_or(|m| m.kind != "bad"),
                std::task::Poll::Pending => true,
            })
            .unwrap_or(true),
        "the bad frame went nowhere"
    );
}

/// A client that keeps sending heartbeats (so it is never silent) but
/// never reads falls behind on broadcasts: its queue fills and it is
/// dropped for that at once, while the live robots lose nothing (their
/// queue holds what a short pause of theirs lets pile up).
#[test]
fn a_client_that_stops_reading_is_dropped_when_its_queue_fills() {
    let h = hub(HubConfig {
        queue_bytes: 4 * 1024 * 1024,
        silence: Duration::from_secs(120),
        ..HubConfig::default()
    });
    let mut a = link(&h, "A");
    let mut b = link(&h, "B");
    let mut stalled = TcpStream::connect(h.addr).unwrap();
    hello(&mut stalled, "stall");
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let beats = keep_alive(&stalled, stop.clone());
    // Wait until the hub has it registered.
    let end = Instant::now() + Duration::from_secs(10);
    while a.query("stall").unwrap().is_none() {
        assert!(Instant::now() < end, "the stalled client never registered");
        std::thread::sleep(Duration::from_millis(50));
    }
    // Broadcasts big enough to fill the socket buffers and then its queue,
    // while B reads them as a live robot does (were B only to read after
    // the last send, its own inbox and socket buffers would have to hold
    // all 32 MB, and B would count as stalled too).
    let started = Instant::now();
    let payload = "x".repeat(8000);
    // 32 MB: more than the queue and the socket buffers of the client that
    // does not read.
    let n = 4000;
    let reader = std::thread::spawn(move || {
        let end = Instant::now() + Duration::from_secs(30);
        let mut got = Vec::new();
        while got.len() < n && Instant::now() < end {
            if let Ok(std::task::Poll::Ready((Some(m), _))) = b.recv(200) {
                if m.kind == "bulk" {
                    got.push(m.data[0].as_i64().unwrap_or(-1));
                }
            }
        }
        got
    });
    for i in 0..n {
        a.send(Message {
            from: String::new(),
            to: None,
            kind: "bulk".into(),
            data: serde_json::json!([i, payload]),
            time: 0,
        })
        .unwrap();
    }
    let got = reader.join().unwrap();
    assert_eq!(
        got,
        (0..n as i64).collect::<Vec<_>>(),
        "B lost messages or got them out of order"
    );
    // Dropped long before any silence limit: it was the full queue.
    assert!(
        hung_up_within(&mut stalled, Duration::from_secs(20)),
        "the stalled client is disconnected"
    );
    assert!(started.elapsed() < Duration::from_secs(60));
    let end = Instant::now() + Duration::from_secs(10);
    while a.query("stall").unwrap().is_some() {
        assert!(Instant::now() < end, "the hub still lists the stalled client");
        std::thread::sleep(Duration::from_millis(50));
    }
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    let _ = beats.join();
}

/// Reads frames from `s` until one satisfies `want`, within `limit`.
fn wait_frame(s: &mut TcpStream, limit: Duration, want: impl Fn(&Frame) -> bool) -> bool {
    let end = Instant::now() + limit;
    let _ = s.set_read_timeout(Some(Duration::from_millis(200)));
    while Instant::now() < end {
        match wire::read_frame(s) {
            Ok(Some(f)) if want(&f) => return true,
            Ok(Some(_)) => {}
            Ok(None) => return false,
            Err(_) => {}
        }
    }
    false
}

#[test]
fn a_silent_client_is_dropped_and_its_leave_announced() {
    let h = hub(HubConfig {
        silence: Duration::from_millis(1500),
        ..HubConfig::default()
    });
    let mut a = link(&h, "A");
    // A watcher that keeps itself alive and reads the presence frames.
    let mut w = TcpStream::connect(h.addr).unwrap();
    hello(&mut w, "W");
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let beats = keep_alive(&w, stop.clone());
    assert!(
        wait_frame(
            &mut w,
            Duration::from_secs(5),
            |f| matches!(f, Frame::Welcome { name, .. } if name == "W")
        ),
        "the watcher is welcomed"
    );
    let mut quiet = TcpStream::connect(h.addr).unwrap();
    hello(&mut quiet, "Q");
    // Q registers: its join is announced and A can see it.
    assert!(
        wait_frame(&mut w, Duration::from_secs(5), |f| {
            matches!(f, Frame::Presence { robot, joined: true, .. } if robot == "Q")
        }),
        "Q's join is announced"
    );
    assert!(a.query("Q").unwrap().is_some(), "Q is registered");
    // Q says nothing more and is dropped: its leave is announced, and a
    // query about it says "not connected".
    assert!(
        wait_frame(&mut w, Duration::from_secs(10), |f| {
            matches!(f, Frame::Presence { robot, joined: false, .. } if robot == "Q")
        }),
        "Q's leave is announced"
    );
    assert!(a.query("Q").unwrap().is_none(), "Q is no longer listed");
    assert!(
        hung_up_within(&mut quiet, Duration::from_secs(5)),
        "Q's connection is closed"
    );
    // A's and the watcher's heartbeats kept them in.
    assert!(a.connected());
    assert!(a.query("W").unwrap().is_some());
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    let _ = beats.join();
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
            if let Ok(std::task::Poll::Ready((Some(m), _))) = b.recv(1000) {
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

/// A halt that came in the same read as the message `recv` returned waits
/// in the link's buffer, not on the socket: the background reader must
/// still take it at once (not when the next bytes, a heartbeat a second
/// later, arrive), so a program that goes on computing is stopped.
#[test]
fn a_halt_buffered_behind_a_received_message_stops_the_program_at_once() {
    let h = hub(HubConfig::default());
    let mut s = TcpStream::connect(h.addr).unwrap();
    hello(&mut s, "S");
    assert!(matches!(read_some_frame(&mut s), Some(Frame::Welcome { .. })));
    for round in 0..4 {
        let halt = HaltSignal::default();
        let name = format!("L{round}");
        let mut l = TcpLink::connect(&h.addr.to_string(), &name, None, halt.clone()).unwrap();
        // Both frames in one write, so they arrive together.
        let frame = |kind: &str| {
            wire::encode(&Frame::Msg(Message {
                from: "S".into(),
                to: Some(name.clone()),
                kind: kind.into(),
                data: serde_json::json!({"reason": "stop"}),
                time: 0,
            }))
            .unwrap()
        };
        let mut both = frame("first");
        both.extend(frame("halt"));
        // L waits in `recv` first (so it, not the background reader,
        // reads the two frames off the socket).
        let waiting = std::thread::spawn(move || {
            let got = l.recv(5000);
            (l, got)
        });
        std::thread::sleep(Duration::from_millis(100));
        s.write_all(&both).unwrap();
        let (mut l, got) = waiting.join().unwrap();
        let std::task::Poll::Ready((m, _)) = got.unwrap() else {
            panic!("a TCP link never suspends")
        };
        assert_eq!(m.map(|m| m.kind), Some("first".to_string()));
        let end = Instant::now() + Duration::from_millis(200);
        while halt.reason().is_none() {
            assert!(
                Instant::now() < end,
                "round {round}: the halt waited in the buffer"
            );
            std::thread::sleep(Duration::from_millis(2));
        }
        assert_eq!(halt.reason().as_deref(), Some("stop (from S)"));
        l.close();
    }
}
