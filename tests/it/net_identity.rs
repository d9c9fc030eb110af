//! Who may use a name on the hub, and the hub's limits, with `rsx hub` as
//! a process: a lost robot's name stays reserved for its own connection
//! (which presents the key its welcome gave), a robot bound to a secret of
//! its own proves itself, tokens come from a file or the environment
//! (never only the command line), a short token is refused beyond
//! loopback, and the number of robots is capped.

use std::io::Write;
use std::net::TcpStream;
use std::process::Stdio;
use std::time::{Duration, Instant};

use rsx::net::client::TcpLink;
use rsx::net::link::LinkError;
use rsx::net::wire::{self, Frame};
use rsx::net::HaltSignal;

use crate::net_process::{finish, free_port, program, rsx, Killer};

fn hub(args: &[&str], env: &[(&str, &str)]) -> (Killer, String) {
    let addr = format!("127.0.0.1:{}", free_port());
    let mut c = rsx();
    c.args(["hub", "--listen", &addr])
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::null());
    for (k, v) in env {
        c.env(k, v);
    }
    let child = c.spawn().expect("hub starts");
    let end = Instant::now() + Duration::from_secs(10);
    while TcpStream::connect(&addr).is_err() {
        assert!(Instant::now() < end, "the hub does not listen");
        std::thread::sleep(Duration::from_millis(20));
    }
    (Killer(child), addr)
}

/// Registers `name` on a raw connection (with a resume key) and returns
/// it with the hub's answer.
fn register(addr: &str, name: &str, token: Option<&str>, resume: &str) -> (TcpStream, Frame) {
    let mut s = TcpStream::connect(addr).unwrap();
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
    s.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
    let f = wire::read_frame(&mut s).unwrap().unwrap();
    (s, f)
}

fn refusal(r: Result<TcpLink, LinkError>) -> String {
    match r {
        Ok(_) => "registered".into(),
        Err(e) => e.to_string(),
    }
}

#[test]
fn a_lost_robots_name_is_reserved_for_it_unless_it_has_a_secret_of_its_own() {
    let (_hub, addr) = hub(&["--robots", "B:bbbbbbbbbbbbbbbbbbbb"], &[]);
    // A registers and its connection is lost (no goodbye).
    let (a, welcome) = register(&addr, "A", None, "key-of-a");
    assert!(matches!(welcome, Frame::Welcome { .. }), "{welcome:?}");
    drop(a);
    std::thread::sleep(Duration::from_millis(300));
    // Another client may not take the name now.
    let e = refusal(TcpLink::connect(&addr, "A", None, HaltSignal::default()));
    assert!(
        e.contains("the name A is reserved for its lost connection"),
        "{e}"
    );
    let (_, other) = register(&addr, "A", None, "a-guess");
    assert!(matches!(other, Frame::Refused { .. }), "{other:?}");
    // A's own connection, with its key, takes it back.
    let (_back, back) = register(&addr, "A", None, "key-of-a");
    assert!(matches!(back, Frame::Welcome { .. }), "{back:?}");
    // B has a secret of its own: only it gets in, and at once after a loss.
    let e = refusal(TcpLink::connect(&addr, "B", None, HaltSignal::default()));
    assert!(e.contains("bad token"), "{e}");
    let (b, welcome) = register(&addr, "B", Some("bbbbbbbbbbbbbbbbbbbb"), "key-of-b");
    assert!(matches!(welcome, Frame::Welcome { .. }), "{welcome:?}");
    drop(b);
    std::thread::sleep(Duration::from_millis(300));
    let back = TcpLink::connect(
        &addr,
        "B",
        Some("bbbbbbbbbbbbbbbbbbbb".into()),
        HaltSignal::default(),
    );
    assert!(back.is_ok(), "{:?}", back.err());
}

#[test]
fn tokens_come_from_a_file_or_the_environment_and_short_ones_are_refused_beyond_loopback() {
    let dir = tempfile::tempdir().unwrap();
    // Beyond loopback a token must be long.
    let out = rsx()
        .args(["hub", "--listen", "0.0.0.0:0", "--token", "short"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("at least 16"), "{err}");
    // The hub's token from a file, the robot's from the environment.
    let file = dir.path().join("token");
    std::fs::write(&file, "a-long-enough-secret\n").unwrap();
    let (_hub, addr) = hub(&["--token-file", file.to_str().unwrap()], &[]);
    let p = program(&dir, "r.rsx", "import msg\nprint(winsock())\n");
    let with = rsx()
        .args(["run", "--robot", "R", "--hub", &addr])
        .arg(&p)
        .env("RSX_HUB_TOKEN", "a-long-enough-secret")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let (code, out, err) = finish(with, Duration::from_secs(20));
    assert_eq!((code, out.as_str()), (0, "true\n"), "{err}");
    let without = rsx()
        .args(["run", "--robot", "S", "--hub", &addr])
        .arg(&p)
        .env_remove("RSX_HUB_TOKEN")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let (code, out, _) = finish(without, Duration::from_secs(20));
    assert_eq!((code, out.as_str()), (0, "false\n"));
    // The hub's token from the environment.
    let (_hub2, addr2) = hub(&[], &[("RSX_HUB_TOKEN", "another-long-secret")]);
    let e = refusal(TcpLink::connect(&addr2, "T", None, HaltSignal::default()));
    assert!(e.contains("bad token"), "{e}");
    assert!(TcpLink::connect(
        &addr2,
        "T",
        Some("another-long-secret".into()),
        HaltSignal::default()
    )
    .is_ok());
}

#[test]
fn the_hub_takes_at_most_max_robots() {
    let (_hub, addr) = hub(&["--max-robots", "2"], &[]);
    let _a = TcpLink::connect(&addr, "A", None, HaltSignal::default()).unwrap();
    let _b = TcpLink::connect(&addr, "B", None, HaltSignal::default()).unwrap();
    let e = refusal(TcpLink::connect(&addr, "C", None, HaltSignal::default()));
    assert!(e.contains("the hub is full (2 robots)"), "{e}");
}

/// A hub of the test's own: welcomes one robot, then sends it `frames`,
/// and answers every directory question with "not connected".
fn scripted_hub(frames: Vec<Frame>) -> String {
    let l = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = l.local_addr().unwrap().to_string();
    std::thread::spawn(move || {
        let (mut s, _) = l.accept().unwrap();
        s.set_read_timeout(Some(Duration::from_secs(20))).unwrap();
        let _hello = wire::read_frame(&mut s);
        let welcome = Frame::Welcome {
            name: "W".into(),
            robots: vec![],
            declared: vec![],
        };
        for f in std::iter::once(welcome).chain(frames) {
            s.write_all(&wire::encode(&f).unwrap()).unwrap();
        }
        while let Ok(Some(f)) = wire::read_frame(&mut s) {
            if let Frame::Query { robot } = f {
                let answer = Frame::Directory {
                    robot,
                    connected: false,
                    tasks: Default::default(),
                };
                s.write_all(&wire::encode(&answer).unwrap()).unwrap();
            }
        }
    });
    addr
}

fn presence(joined: bool, session: u64) -> Frame {
    Frame::Presence {
        robot: "X".into(),
        joined,
        reason: None,
        session: Some(session),
    }
}

#[test]
fn an_old_connections_leave_after_the_new_ones_join_is_stale() {
    use rsx::net::link::Link;
    let send_to_x = |frames: Vec<Frame>| {
        let addr = scripted_hub(frames);
        let mut w = TcpLink::connect(&addr, "W", None, HaltSignal::default()).unwrap();
        // The presence frames arrive before the send looks at them.
        std::thread::sleep(Duration::from_millis(300));
        w.send(rsx::net::wire::Message {
            from: String::new(),
            to: Some("X".into()),
            kind: "go".into(),
            data: serde_json::Value::Null,
            time: 0,
        })
    };
    // X's new connection (session 7) joined; its old one's (session 6)
    // leave comes after: X is still there, so the message goes.
    let r = send_to_x(vec![presence(true, 6), presence(true, 7), presence(false, 6)]);
    assert!(r.is_ok(), "{r:?}");
    // A leave of the newest session is believed.
    let r = send_to_x(vec![presence(true, 7), presence(false, 7)]);
    assert!(
        r.as_ref()
            .is_err_and(|e| e.to_string().contains("no robot named X")),
        "{r:?}"
    );
}
