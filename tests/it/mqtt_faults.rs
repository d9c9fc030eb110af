//! MQTT faults with a real Mosquitto and robots as processes: a message
//! over the size limit (a poison message the persistent session would
//! deliver again and again), a retained message on a message topic, and a
//! flood that fills a robot's inbox while its keepalive must go on, and
//! the robot's timeout (`?timeout=MS`) that its keepalive and its silence
//! rule follow: a frozen robot or a frozen broker is noticed within it.

use std::io::{BufRead, BufReader, Read};
use std::time::{Duration, Instant};

use rsx::net::link::Link;
use rsx::net::mqtt::MqttLink;
use rsx::net::wire::Message;
use rsx::net::HaltSignal;

use crate::mqtt_support::Broker;
use crate::net_process::{finish, program, robot};

fn read_line(r: &mut impl BufRead) -> String {
    let mut line = String::new();
    r.read_line(&mut line).unwrap();
    line
}

/// A message map of about `size` bytes from S to R.
fn payload(kind: &str, size: usize) -> String {
    format!(
        "{{\"from\": \"S\", \"to\": \"R\", \"kind\": \"{kind}\", \"data\": \"{}\", \"time\": 0}}",
        "x".repeat(size)
    )
}

/// Runs R, which waits for S's `after` and prints what it counted, while
/// the broker gets a 300 KB message for R and then `after`.
fn poison_run(broker: &Broker) -> (i32, String, String) {
    let dir = tempfile::tempdir().unwrap();
    let p = program(
        &dir,
        "r.rsx",
        "import msg\nwinsock()\nprint(\"up\")\nlet m = msg.expect(\"S\", \"after\", 30000)\nlet s = msg.stats()\nprint(len(m.data), s.oversized, s.dropped_kinds, s.reconnects <= 2)\n",
    );
    let mut r = robot("R", &broker.url("poison", ""), &p);
    let mut out = BufReader::new(r.stdout.take().unwrap());
    assert_eq!(read_line(&mut out), "up\n");
    let _ = broker.try_publish("poison/inbox/R", &payload("big", 300_000), false);
    broker.publish("poison/inbox/R", &payload("after", 10));
    let (code, _, err) = finish(r, Duration::from_secs(60));
    let mut rest = String::new();
    let _ = out.read_to_string(&mut rest);
    (code, rest, err)
}

/// Over rsx's limit (64 KiB), a message is read once, dropped, counted and
/// acknowledged: the robot goes on and gets the next message, instead of
/// reconnecting forever to the same message.
#[test]
fn a_message_over_the_limit_is_dropped_and_counted_not_delivered_forever() {
    let broker = Broker::start();
    let (code, out, err) = poison_run(&broker);
    assert_eq!(code, 0, "{err}");
    assert_eq!(out, "10 1 {\"big\": 1} true\n");
}

/// With the `max_packet_size` docs/messaging-mqtt.md gives, the broker
/// itself refuses the oversized message: it never reaches the robot.
#[test]
fn the_documented_max_packet_size_keeps_oversized_messages_off_the_broker() {
    let broker = Broker::start_with("allow_anonymous true\nmax_packet_size 68608\n");
    let (code, out, err) = poison_run(&broker);
    assert_eq!(code, 0, "{err}");
    assert_eq!(out, "10 0 {} true\n");
}

/// A retained `halt` on the broadcast topic (left by any client) would
/// halt every robot that joins later: robots ignore the retain flag on
/// message topics, and count what they ignored.
#[test]
fn a_retained_message_on_a_message_topic_is_ignored() {
    let broker = Broker::start();
    broker.publish_retained(
        "ret/all",
        "{\"from\": \"X\", \"kind\": \"halt\", \"data\": {\"reason\": \"old\"}, \"time\": 0}",
    );
    let dir = tempfile::tempdir().unwrap();
    let p = program(
        &dir,
        "r.rsx",
        "import msg\nwinsock()\nprint(\"up\")\nlet m = msg.expect(\"S\", \"after\", 30000)\nprint(m.data, msg.stats().dropped_kinds)\n",
    );
    let mut r = robot("R", &broker.url("ret", ""), &p);
    let mut out = BufReader::new(r.stdout.take().unwrap());
    assert_eq!(read_line(&mut out), "up\n");
    broker.publish(
        "ret/inbox/R",
        "{\"from\": \"S\", \"to\": \"R\", \"kind\": \"after\", \"data\": 5, \"time\": 0}",
    );
    let (code, _, err) = finish(r, Duration::from_secs(30));
    let mut rest = String::new();
    let _ = out.read_to_string(&mut rest);
    assert_eq!(code, 0, "{err}");
    assert_eq!(rest, "5 {\"(retained)\": 1}\n");
}

/// A robot busy elsewhere while 20 MB of messages come for it: its inbox
/// drops the oldest (counted) instead of stopping the MQTT event loop, so
/// the keepalive goes on and the robot never loses its connection.
#[test]
fn a_flooded_robot_keeps_its_broker_connection() {
    // The broker queues every message for the robot (its default of 1000
    // queued messages drops the rest when the robot reads slowly, on a
    // loaded machine): the dropping tested is the robot's own.
    let broker = Broker::start_with("allow_anonymous true\nmax_queued_messages 0\n");
    // The shortest timeout (a keepalive of 1 s): pings answered behind
    // megabytes of messages must not count the broker silent.
    let url = broker.url("flood", "?timeout=1500");
    let n = 20_000;
    let dir = tempfile::tempdir().unwrap();
    let p = program(
        &dir,
        "r.rsx",
        &format!(
            "import msg\nwinsock()\nprint(\"up\")\nwhile msg.stats().received < {n} do synchronize(50) end\nlet s = msg.stats()\nprint(s.dropped > 5000, s.reconnects, msg.connected())\n"
        ),
    );
    let mut r = robot("R", &url, &p);
    let mut out = BufReader::new(r.stdout.take().unwrap());
    assert_eq!(read_line(&mut out), "up\n");
    let url = match rsx::net::url::parse(&url, None).unwrap() {
        rsx::net::url::HubAddr::Mqtt(u) => u,
        _ => unreachable!(),
    };
    let mut s = MqttLink::connect(&url, "S", HaltSignal::default()).unwrap();
    let kib = serde_json::Value::String("x".repeat(1000));
    let end = Instant::now() + Duration::from_secs(120);
    for i in 0..n {
        let m = Message {
            from: String::new(),
            to: Some("R".into()),
            kind: "bulk".into(),
            data: kib.clone(),
            time: 0,
        };
        while let Err(e) = s.send(m.clone()) {
            assert!(Instant::now() < end, "message {i}: {e}");
            std::thread::sleep(Duration::from_millis(10));
        }
    }
    let (code, _, err) = finish(r, Duration::from_secs(120));
    let mut rest = String::new();
    let _ = out.read_to_string(&mut rest);
    assert_eq!(code, 0, "{err}");
    assert_eq!(rest, "true 0 true\n");
}

/// With the example ACL (examples/mosquitto/acl) and a user per robot,
/// robots talk as usual, and a client logged in as another user cannot
/// take a robot's name: its subscriptions are refused and `winsock()`
/// says so.
#[test]
fn the_example_acl_binds_each_robot_to_its_name() {
    let dir = tempfile::tempdir().unwrap();
    let passwd = dir.path().join("passwd");
    for (i, (user, pw)) in [("A1", "pw-a1"), ("A2", "pw-a2")].iter().enumerate() {
        let mut c = std::process::Command::new(crate::mqtt_support::tool("mosquitto_passwd"));
        if i == 0 {
            c.arg("-c");
        }
        let st = c.arg("-b").arg(&passwd).args([user, pw]).status().unwrap();
        assert!(st.success());
    }
    let acl = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/mosquitto/acl");
    let broker = Broker::start_with(&format!(
        "allow_anonymous false\npassword_file {}\nacl_file {}\n",
        passwd.display(),
        acl.display()
    ));
    let url = |user: &str, pw: &str| format!("mqtt://{user}:{pw}@127.0.0.1:{}/lab", broker.port);
    let a2 = program(
        &dir,
        "a2.rsx",
        "import msg\nwinsock()\nprint(\"up\")\nprint(msg.expect(\"A1\", \"hello\", 20000).data)\n",
    );
    let a1 = program(
        &dir,
        "a1.rsx",
        "import msg\nwinsock()\nmsg.send(\"A2\", \"hello\", 42)\nprint(\"sent\")\n",
    );
    let mut r2 = robot("A2", &url("A2", "pw-a2"), &a2);
    let mut out2 = BufReader::new(r2.stdout.take().unwrap());
    assert_eq!(read_line(&mut out2), "up\n");
    let (c1, o1, e1) = finish(robot("A1", &url("A1", "pw-a1"), &a1), Duration::from_secs(30));
    assert_eq!((c1, o1.as_str()), (0, "sent\n"), "{e1}");
    let (c2, _, e2) = finish(r2, Duration::from_secs(30));
    let mut rest = String::new();
    let _ = out2.read_to_string(&mut rest);
    assert_eq!((c2, rest.as_str()), (0, "42\n"), "{e2}");
    // User A2 trying to be robot A1.
    let impostor = program(
        &dir,
        "i.rsx",
        "import msg\nprint(winsock())\nprint(msg.last_error())\n",
    );
    let (c, o, e) = finish(
        robot("A1", &url("A2", "pw-a2"), &impostor),
        Duration::from_secs(30),
    );
    assert_eq!(c, 0, "{e}");
    assert!(o.starts_with("false\n"), "{o}");
    assert!(
        o.contains("(access control: may this user use the name A1?)"),
        "{o}"
    );
}

/// The failure rule over Mosquitto: a robot waiting in `expect(…, 2000)`
/// while another sends it about 2000 messages a second warns after 2 s and
/// halts after 4 s (it was 4.1 s and 7.1 s): the deadline is an instant,
/// whatever arrives meanwhile.
#[test]
fn unrelated_traffic_does_not_stretch_the_failure_rule_over_mqtt() {
    use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
    use std::sync::Arc;
    let broker = Broker::start();
    let addr = broker.url("rule", "");
    let link = |name: &str| {
        let url = match rsx::net::url::parse(&addr, None).unwrap() {
            rsx::net::url::HubAddr::Mqtt(u) => u,
            _ => unreachable!(),
        };
        MqttLink::connect(&url, name, HaltSignal::default()).unwrap()
    };
    let mut watch = link("WATCH");
    let dir = tempfile::tempdir().unwrap();
    let p = program(
        &dir,
        "w.rsx",
        "import msg\nwinsock()\nprint(\"waiting\")\nmsg.expect(\"V\", \"done\", 2000)\n",
    );
    let mut w = robot("W", &addr, &p);
    let mut out = BufReader::new(w.stdout.take().unwrap());
    assert_eq!(read_line(&mut out), "waiting\n");
    let stop = Arc::new(AtomicBool::new(false));
    let sent = Arc::new(AtomicUsize::new(0));
    let mut f = link("F");
    let flood = {
        let (stop, sent) = (stop.clone(), sent.clone());
        std::thread::spawn(move || {
            while !stop.load(Ordering::Relaxed) {
                for i in 0..20 {
                    let m = Message {
                        from: String::new(),
                        to: Some("W".into()),
                        kind: "noise".into(),
                        data: serde_json::json!(i),
                        time: 0,
                    };
                    if f.send(m).is_ok() {
                        sent.fetch_add(1, Ordering::Relaxed);
                    }
                }
                std::thread::sleep(Duration::from_millis(10));
            }
        })
    };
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
    assert!(during >= 2000, "only {during} messages flooded the wait");
    // The calculated time is 2 s, then 2 s more; "waiting" is read a
    // little after the wait began, never before, and the flood starts
    // just after it; the margins are for a loaded machine.
    assert!(
        warned >= Duration::from_millis(1700) && warned <= Duration::from_millis(2900),
        "warned after {warned:?}"
    );
    assert!(
        halted >= Duration::from_millis(3700) && halted <= Duration::from_millis(5000),
        "halted after {halted:?}"
    );
}

fn signal(pid: u32, sig: &str) {
    let _ = std::process::Command::new("kill")
        .arg(format!("-{sig}"))
        .arg(pid.to_string())
        .status();
}

fn mqtt_url(s: &str) -> rsx::net::url::MqttUrl {
    match rsx::net::url::parse(s, None).unwrap() {
        rsx::net::url::HubAddr::Mqtt(u) => u,
        _ => unreachable!(),
    }
}

/// The keepalive a robot gives the broker in its CONNECT packet, read by
/// a listener standing in for the broker.
fn connect_keepalive(query: &str) -> u16 {
    use std::io::Read;
    let l = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = l.local_addr().unwrap().port();
    let dir = tempfile::tempdir().unwrap();
    let p = program(&dir, "r.rsx", "import msg\nprint(winsock())\n");
    let r = robot("R", &format!("mqtt://127.0.0.1:{port}/ka{query}"), &p);
    let (mut s, _) = l.accept().unwrap();
    s.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
    // The fixed header (type, then the remaining length in 7-bit groups),
    // the protocol name (2 + 4 bytes), level and flags, then the keepalive.
    let mut byte = [0u8; 1];
    s.read_exact(&mut byte).unwrap();
    assert_eq!(byte[0], 0x10, "a CONNECT packet");
    loop {
        s.read_exact(&mut byte).unwrap();
        if byte[0] & 0x80 == 0 {
            break;
        }
    }
    let mut head = [0u8; 10];
    s.read_exact(&mut head).unwrap();
    assert_eq!(&head[2..6], b"MQTT");
    drop(s);
    drop(l);
    let _ = finish(r, Duration::from_secs(30));
    u16::from_be_bytes([head[8], head[9]])
}

/// The keepalive follows the robot's timeout (`?timeout=MS`, default the
/// hub's 5 s): 1 s for 2 s, 3 s by default; `?keepalive=S` overrides it.
#[test]
fn the_keepalive_sent_to_the_broker_follows_the_timeout() {
    assert_eq!(connect_keepalive(""), 3);
    assert_eq!(connect_keepalive("?timeout=2000"), 1);
    assert_eq!(connect_keepalive("?timeout=30000"), 20);
    assert_eq!(connect_keepalive("?timeout=2000&keepalive=7"), 7);
}

/// A frozen robot whose timeout is 2 s (a keepalive of 1 s) is counted
/// gone by the broker, and its last will tells the others, within 1.5 s
/// plus Mosquitto's keepalive check (2.0 looks every 5 s) — not after the
/// 7.5 s and more of the old fixed keepalive.
#[test]
fn a_frozen_robot_is_counted_gone_after_its_keepalive() {
    let broker = Broker::start();
    let dir = tempfile::tempdir().unwrap();
    let p = program(
        &dir,
        "r.rsx",
        "import msg\nwinsock()\nprint(\"up\")\nsynchronize(60000)\n",
    );
    let mut r = robot("R", &broker.url("frz", "?timeout=2000"), &p);
    let mut out = BufReader::new(r.stdout.take().unwrap());
    assert_eq!(read_line(&mut out), "up\n");
    let mut w = MqttLink::connect(&mqtt_url(&broker.url("frz", "")), "W", HaltSignal::default()).unwrap();
    assert!(w.query("R").unwrap().is_some(), "R is online");
    signal(r.id(), "STOP");
    let frozen = Instant::now();
    while w.query("R").unwrap().is_some() {
        assert!(frozen.elapsed() < Duration::from_secs(15), "R is still online");
        std::thread::sleep(Duration::from_millis(20));
    }
    let gone = frozen.elapsed();
    signal(r.id(), "CONT");
    let _ = r.kill();
    let _ = r.wait();
    assert!(
        gone >= Duration::from_millis(1000) && gone < Duration::from_millis(7000),
        "counted gone after {gone:?}"
    );
}

/// A robot whose timeout is 2 s counts a frozen broker gone once nothing at
/// all came for 2 s (a live broker echoes its heartbeat every second), and
/// says so; it reconnects once the broker goes on.
#[test]
fn a_frozen_broker_is_noticed_within_the_robots_timeout() {
    let broker = Broker::start();
    let dir = tempfile::tempdir().unwrap();
    let p = program(
        &dir,
        "r.rsx",
        "import msg\nwinsock()\nprint(\"up\")\nwhile msg.connected() do synchronize(20) end\nprint(msg.last_error())\nwhile not msg.connected() do synchronize(20) end\nprint(\"back\", msg.stats().reconnects)\n",
    );
    let mut r = robot("R", &broker.url("silent", "?timeout=2000"), &p);
    let mut out = BufReader::new(r.stdout.take().unwrap());
    assert_eq!(read_line(&mut out), "up\n");
    // Its first heartbeats go round.
    std::thread::sleep(Duration::from_millis(1500));
    broker.signal("STOP");
    let frozen = Instant::now();
    let why = read_line(&mut out);
    let noticed = frozen.elapsed();
    broker.signal("CONT");
    assert_eq!(why, "No connection: the broker is silent (nothing for 2 s)\n");
    assert!(
        noticed >= Duration::from_millis(900) && noticed < Duration::from_millis(3500),
        "noticed after {noticed:?}"
    );
    assert_eq!(read_line(&mut out), "back 1\n");
    let (code, _, err) = finish(r, Duration::from_secs(30));
    assert_eq!(code, 0, "{err}");
}

/// The keepalive for a timeout: the longest whole number of seconds
/// whose one and a half stays within it; `?keepalive=S` overrides it.
#[test]
fn the_keepalive_is_derived_from_the_timeout() {
    use rsx::net::mqtt::{keepalive_for, timing, TIMEOUT};
    assert_eq!(TIMEOUT, Duration::from_secs(5));
    assert_eq!(keepalive_for(TIMEOUT), Duration::from_secs(3));
    assert_eq!(keepalive_for(Duration::from_millis(1500)), Duration::from_secs(1));
    assert_eq!(keepalive_for(Duration::from_secs(30)), Duration::from_secs(20));
    let u = mqtt_url("mqtt://h?timeout=9000");
    assert_eq!(timing(&u), (Duration::from_secs(6), Duration::from_secs(9)));
    let u = mqtt_url("mqtt://h?timeout=9000&keepalive=2");
    assert_eq!(timing(&u), (Duration::from_secs(2), Duration::from_secs(9)));
}

/// Over MQTT too, the others' position reports (`P/position/NAME`) reach a
/// robot once it waits for a message: it subscribes to them then.
#[test]
fn position_reports_reach_a_robot_once_it_reads_over_mqtt() {
    let broker = Broker::start();
    let url = broker.url("rep", "");
    let dir = tempfile::tempdir().unwrap();
    let reporter = program(&dir, "r.rsx", crate::net_faults::REPORTER);
    let late = program(&dir, "l.rsx", crate::net_faults::LATE_READER);
    let r = crate::net_process::robot_with("R", &url, &reporter, &["--report-every", "100"]);
    let l = robot("L", &url, &late);
    let topic = broker.sub("rep/position/R", 5, 10);
    assert_eq!(topic.lines().count(), 5, "{topic}");
    let (code, out, err) = finish(l, Duration::from_secs(30));
    assert_eq!(code, 0, "{err}");
    assert_eq!(out, "0\ntrue\n");
    let (code, out, err) = finish(r, Duration::from_secs(30));
    assert_eq!((code, out.as_str()), (0, "true\n"), "{err}");
}
