//! Robots as separate processes talking through a real Mosquitto
//! (`--hub mqtt://…`): the seed paper's three agents, a killed robot seen
//! through its last will, a broker restarted under running robots, a
//! client that is not rsx, taken names and credentials.

use std::io::{BufRead, BufReader};
use std::process::Stdio;
use std::time::{Duration, Instant};

use crate::mqtt_support::{tool, Broker};
use crate::net_process::{finish, program, robot_with, rsx};

fn read_line(r: &mut impl BufRead) -> String {
    let mut line = String::new();
    r.read_line(&mut line).unwrap();
    line
}

/// The numbers of a printed list like `[0, 1, 5]`.
fn numbers(line: &str) -> Vec<i64> {
    line.trim()
        .trim_start_matches('[')
        .trim_end_matches(']')
        .split(',')
        .filter_map(|s| s.trim().parse().ok())
        .collect()
}

#[test]
fn the_three_agents_in_the_papers_order_over_mosquitto() {
    let broker = Broker::start();
    let url = broker.url("three", "?robots=A1,A2,A3");
    let ex = std::path::PathBuf::from("examples/three_agents");
    // The order of the scenario file's comment: A2, A1 a second later, A3
    // later still. A1's `go` to A3 waits for A3 (it is on the roster).
    // A2 ticks in real time; A1's and A3's motion runs in virtual time.
    let a2 = robot_with("A2", &url, &ex.join("a2.rsx"), &[]);
    std::thread::sleep(Duration::from_secs(1));
    let a1 = robot_with("A1", &url, &ex.join("a1.rsx"), &["--virtual-time"]);
    std::thread::sleep(Duration::from_secs(4));
    let a3 = robot_with("A3", &url, &ex.join("a3.rsx"), &["--virtual-time"]);
    let (c1, o1, e1) = finish(a1, Duration::from_secs(60));
    let (c3, o3, e3) = finish(a3, Duration::from_secs(60));
    let (c2, o2, e2) = finish(a2, Duration::from_secs(60));
    assert_eq!((c1, c2, c3), (0, 0, 0), "A1: {e1}\nA2: {e2}\nA3: {e3}");
    assert!(o1.contains("A2 is alive (tick"), "{o1}");
    assert!(o1.contains("A3 is out: evacuate"), "{o1}");
    assert_eq!(o2, "sent 6 ticks\n");
    assert_eq!(
        o3,
        "learned route: C -> D -> B -> F\nroom D reached at w1\nroom B reached at w5\nroom F reached at target\n"
    );
}

#[test]
fn a_killed_robot_is_seen_through_its_last_will_and_the_waiter_halts_everyone_in_time() {
    let broker = Broker::start();
    let url = broker.url("will", "");
    let dir = tempfile::tempdir().unwrap();
    let victim = program(
        &dir,
        "victim.rsx",
        "import msg\nwinsock()\nprint(\"up\")\nsynchronize(60000)\n",
    );
    let waiter = program(
        &dir,
        "waiter.rsx",
        "import msg\nwinsock()\nprint(\"waiting\")\nmsg.expect(\"V\", \"done\", 1000)\nprint(\"never\")\n",
    );
    let bystander = program(
        &dir,
        "by.rsx",
        "import msg\nwinsock()\nprint(\"up\")\nsynchronize(60000)\nprint(\"never\")\n",
    );
    let mut v = robot_with("V", &url, &victim, &[]);
    let mut vout = BufReader::new(v.stdout.take().unwrap());
    assert_eq!(read_line(&mut vout), "up\n");
    let mut by = robot_with("BY", &url, &bystander, &[]);
    let mut byout = BufReader::new(by.stdout.take().unwrap());
    assert_eq!(read_line(&mut byout), "up\n");
    v.kill().unwrap();
    let _ = v.wait();
    // The broker publishes V's last will: its retained presence says gone.
    let end = Instant::now() + Duration::from_secs(10);
    loop {
        let presence = broker.sub("will/presence/V", 1, 2);
        if presence.contains("\"online\":false") {
            assert!(presence.contains("connection lost"), "{presence}");
            break;
        }
        assert!(Instant::now() < end, "no last will: {presence}");
    }
    let mut w = robot_with("W", &url, &waiter, &[]);
    let mut wout = BufReader::new(w.stdout.take().unwrap());
    assert_eq!(read_line(&mut wout), "waiting\n");
    let t0 = Instant::now();
    let (cw, _, ew) = finish(w, Duration::from_secs(20));
    let (cb, _, eb) = finish(by, Duration::from_secs(20));
    let elapsed = t0.elapsed();
    assert_eq!(cw, 3, "the waiter halts: {ew}");
    assert_eq!(cb, 3, "the bystander halts too: {eb}");
    assert!(ew.contains("halted: no `done` from V within 1000 ms"), "{ew}");
    assert!(eb.contains("halted: no `done` from V"), "{eb}");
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

#[test]
fn robots_reconnect_after_a_broker_restart_and_lose_no_qos1_message() {
    let mut broker = Broker::start();
    let url = broker.url("restart", "?robots=S,R");
    let dir = tempfile::tempdir().unwrap();
    let receiver = program(
        &dir,
        "r.rsx",
        "import msg\nwinsock()\nprint(\"ready\")\nlet got = []\nlet lost = 0\nwhile true do\n  try\n    let m = msg.recv(1000)\n    if m != nil then\n      if m.kind == \"done\" then break end\n      if m.kind == \"m\" then push(got, m.data) end\n    end\n  catch e\n    lost = lost + 1\n  end\nend\nprint(got)\nprint(\"noticed\", msg.stats().reconnects >= 1, lost)\n",
    );
    let sender = program(
        &dir,
        "s.rsx",
        "import msg\nwinsock()\nprint(\"ready\")\nlet sent = []\nlet failed = 0\nfor i = 0 to 399 do\n  try\n    msg.send(\"R\", \"m\", i)\n    push(sent, i)\n  catch e\n    failed = failed + 1\n  end\n  synchronize(8)\nend\nlet told = false\nwhile not told do\n  try\n    msg.send(\"R\", \"done\", nil)\n    told = true\n  catch e\n    synchronize(200)\n  end\nend\nprint(sent)\nprint(\"failed\", failed)\n",
    );
    let mut r = robot_with("R", &url, &receiver, &[]);
    let mut rout = BufReader::new(r.stdout.take().unwrap());
    assert_eq!(read_line(&mut rout), "ready\n");
    let mut s = robot_with("S", &url, &sender, &[]);
    let mut sout = BufReader::new(s.stdout.take().unwrap());
    assert_eq!(read_line(&mut sout), "ready\n");
    std::thread::sleep(Duration::from_millis(1000));
    broker.restart();
    let (cs, _, es) = finish(s, Duration::from_secs(60));
    let (cr, _, er) = finish(r, Duration::from_secs(60));
    let mut s_rest = String::new();
    let _ = std::io::Read::read_to_string(&mut sout, &mut s_rest);
    let mut r_rest = String::new();
    let _ = std::io::Read::read_to_string(&mut rout, &mut r_rest);
    assert_eq!((cs, cr), (0, 0), "S: {es}\nR: {er}");
    let sent = numbers(s_rest.lines().next().unwrap_or(""));
    let got = numbers(r_rest.lines().next().unwrap_or(""));
    assert!(sent.len() >= 200, "the sender sent too little: {s_rest}");
    assert!(
        sent.iter().any(|i| *i > 300),
        "nothing sent after the restart: {s_rest}"
    );
    let missing: Vec<i64> = sent.iter().filter(|i| !got.contains(i)).copied().collect();
    assert!(missing.is_empty(), "lost {missing:?}\nsent {sent:?}\ngot {got:?}");
    let mut unique = got.clone();
    unique.dedup();
    assert_eq!(unique.len(), got.len(), "a message came twice: {got:?}");
    assert!(
        r_rest.contains("noticed true"),
        "the receiver did not reconnect: {r_rest}"
    );
}

#[test]
fn a_client_that_is_not_rsx_sends_a_robot_a_go() {
    let broker = Broker::start();
    let url = broker.url("lab", "");
    let dir = tempfile::tempdir().unwrap();
    let p = program(
        &dir,
        "a3.rsx",
        "import msg\nwinsock()\nprint(\"ready\")\nlet m = msg.expect(\"dashboard\", \"go\", 10000)\nprint(m.kind, m.data.limit_ms, m.to)\nmsg.broadcast(\"going\", {limit: m.data.limit_ms})\n",
    );
    let mut a3 = robot_with("A3", &url, &p, &[]);
    let mut out = BufReader::new(a3.stdout.take().unwrap());
    assert_eq!(read_line(&mut out), "ready\n");
    // The dashboard listens to broadcasts and sends the go, both with
    // Mosquitto's own command-line clients.
    let port = broker.port.to_string();
    let listener = std::process::Command::new(tool("mosquitto_sub"))
        .args([
            "-h",
            "127.0.0.1",
            "-p",
            &port,
            "-t",
            "lab/all",
            "-C",
            "1",
            "-W",
            "10",
        ])
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(300));
    broker.publish(
        "lab/inbox/A3",
        r#"{"from": "dashboard", "kind": "go", "data": {"limit_ms": 500}, "time": 0}"#,
    );
    let (code, _, err) = finish(a3, Duration::from_secs(20));
    assert_eq!(code, 0, "{err}");
    assert_eq!(read_line(&mut out), "go 500 A3\n");
    let heard = listener.wait_with_output().unwrap();
    let heard: serde_json::Value = serde_json::from_slice(&heard.stdout).expect("a JSON message");
    assert_eq!(heard["from"], "A3");
    assert_eq!(heard["kind"], "going");
    assert_eq!(heard["data"]["limit"], 500);
}

#[test]
fn a_taken_name_is_refused_and_an_unknown_robot_is_an_error() {
    let broker = Broker::start();
    let url = broker.url("names", "");
    let dir = tempfile::tempdir().unwrap();
    let first = program(
        &dir,
        "x.rsx",
        "import msg\nwinsock()\nprint(\"up\")\nmsg.recv(8000)\n",
    );
    let second = program(
        &dir,
        "y.rsx",
        "import msg\nprint(winsock())\nprint(msg.last_error())\n",
    );
    let mut x = robot_with("X", &url, &first, &[]);
    let mut xout = BufReader::new(x.stdout.take().unwrap());
    assert_eq!(read_line(&mut xout), "up\n");
    let (code, out, err) = finish(robot_with("X", &url, &second, &[]), Duration::from_secs(20));
    assert_eq!(code, 0, "{err}");
    assert!(out.starts_with("false\n"), "{out}");
    assert!(out.contains("the name X is taken"), "{out}");
    let unknown = program(
        &dir,
        "z.rsx",
        "import msg\nwinsock()\nmsg.send(\"NOBODY\", \"k\", 1)\n",
    );
    let (code, _, err) = finish(robot_with("Z", &url, &unknown, &[]), Duration::from_secs(20));
    assert_eq!(code, 1);
    assert!(err.contains("no robot named NOBODY is connected"), "{err}");
    let _ = x.kill();
    let _ = x.wait();
}

#[test]
fn credentials_come_from_the_environment_and_are_never_shown() {
    let dir = tempfile::tempdir().unwrap();
    let passwd = dir.path().join("passwd");
    let status = std::process::Command::new(tool("mosquitto_passwd"))
        .args(["-b", "-c"])
        .arg(&passwd)
        .args(["robo", "s3cret-pw"])
        .status()
        .unwrap();
    assert!(status.success());
    let broker = Broker::start_with(&format!(
        "allow_anonymous false\npassword_file {}\n",
        passwd.display()
    ));
    let url = format!("mqtt://robo@127.0.0.1:{}/cred", broker.port);
    let p = program(
        &dir,
        "r.rsx",
        "print(winsock())\nimport msg\nprint(msg.last_error())\n",
    );
    let run = |password: &str| {
        let out = rsx()
            .args(["run", "--robot", "R", "--hub", &url])
            .arg(&p)
            .env("RSX_MQTT_PASSWORD", password)
            .output()
            .unwrap();
        (
            String::from_utf8_lossy(&out.stdout).into_owned(),
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    };
    let (out, err) = run("s3cret-pw");
    assert!(out.starts_with("true\n"), "{out}{err}");
    let (out, err) = run("wrong-pw");
    assert!(out.starts_with("false\n"), "{out}");
    assert!(out.contains("wrong user name or password"), "{out}");
    assert!(
        !out.contains("wrong-pw") && !err.contains("wrong-pw"),
        "{out}{err}"
    );
    // In the URL too, the password is never printed.
    let inline = format!("mqtt://robo:wrong-pw@127.0.0.1:{}/cred", broker.port);
    let out = rsx().args(["run", "--hub", &inline]).arg(&p).output().unwrap();
    let all = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(all.contains("wrong user name or password"), "{all}");
    assert!(!all.contains("wrong-pw"), "{all}");
}

/// A CA and a server certificate for `localhost` / 127.0.0.1, made with
/// the openssl command-line tool.
fn make_certs(dir: &std::path::Path) {
    let run = |args: &[&str]| {
        let out = std::process::Command::new("openssl")
            .args(args)
            .current_dir(dir)
            .output()
            .expect("openssl runs");
        assert!(
            out.status.success(),
            "openssl {args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    };
    run(&[
        "req",
        "-x509",
        "-newkey",
        "rsa:2048",
        "-nodes",
        "-keyout",
        "ca.key",
        "-out",
        "ca.pem",
        "-days",
        "2",
        "-subj",
        "/CN=rsx test CA",
    ]);
    run(&[
        "req",
        "-newkey",
        "rsa:2048",
        "-nodes",
        "-keyout",
        "server.key",
        "-out",
        "server.csr",
        "-subj",
        "/CN=localhost",
    ]);
    std::fs::write(dir.join("san.ext"), "subjectAltName=DNS:localhost,IP:127.0.0.1\n").unwrap();
    run(&[
        "x509",
        "-req",
        "-in",
        "server.csr",
        "-CA",
        "ca.pem",
        "-CAkey",
        "ca.key",
        "-CAcreateserial",
        "-out",
        "server.pem",
        "-days",
        "2",
        "-extfile",
        "san.ext",
    ]);
}

#[test]
fn mqtts_checks_the_broker_against_the_given_ca() {
    let certs = tempfile::tempdir().unwrap();
    make_certs(certs.path());
    let c = certs.path();
    let broker = Broker::start_with(&format!(
        "allow_anonymous true\ncafile {}\ncertfile {}\nkeyfile {}\n",
        c.join("ca.pem").display(),
        c.join("server.pem").display(),
        c.join("server.key").display()
    ));
    let url = format!("mqtts://localhost:{}/tls", broker.port);
    let dir = tempfile::tempdir().unwrap();
    let b = program(
        &dir,
        "b.rsx",
        "import msg\nwinsock()\nprint(\"up\")\nprint(msg.recv(10000).data)\n",
    );
    let a = program(
        &dir,
        "a.rsx",
        "import msg\nprint(winsock())\nprint(msg.last_error())\nmsg.send(\"B\", \"n\", 7)\n",
    );
    let with_ca = |name: &str, p: &std::path::PathBuf| {
        rsx()
            .args(["run", "--robot", name, "--hub", &url])
            .arg(p)
            .env("RSX_MQTT_CA", c.join("ca.pem"))
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
    };
    let mut rb = with_ca("B", &b);
    let mut bout = BufReader::new(rb.stdout.take().unwrap());
    assert_eq!(read_line(&mut bout), "up\n");
    let (code, out, err) = finish(with_ca("A", &a), Duration::from_secs(20));
    assert_eq!((code, out.as_str()), (0, "true\nnil\n"), "{err}");
    let (code, _, err) = finish(rb, Duration::from_secs(20));
    assert_eq!(code, 0, "{err}");
    assert_eq!(read_line(&mut bout), "7\n");
    // Without the CA the broker's certificate is not trusted.
    let out = rsx()
        .args(["run", "--robot", "C", "--hub", &url])
        .arg(&a)
        .env_remove("RSX_MQTT_CA")
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.starts_with("false\n"), "{text}");
    assert!(text.contains("TLS") || text.contains("certificate"), "{text}");
}

#[test]
fn two_links_in_one_process_talk_at_once_after_joining() {
    use rsx::net::link::Link;
    use rsx::net::mqtt::MqttLink;
    let broker = Broker::start();
    let url = match rsx::net::url::parse(&broker.url("pair", ""), None).unwrap() {
        rsx::net::url::HubAddr::Mqtt(u) => u,
        other => panic!("{other:?}"),
    };
    let halt = rsx::net::HaltSignal::default();
    let mut a = MqttLink::connect(&url, "A", halt.clone()).unwrap();
    let mut b = MqttLink::connect(&url, "B", halt).unwrap();
    for i in 0..50 {
        let m = rsx::net::wire::Message {
            from: String::new(),
            to: Some("B".into()),
            kind: "ping".into(),
            data: serde_json::json!(i),
            time: 0,
        };
        a.send(m).unwrap();
        let std::task::Poll::Ready((got, _)) = b.recv(5000).unwrap() else {
            panic!("an MQTT link never suspends")
        };
        let got = got.expect("a ping");
        assert_eq!((got.from.as_str(), got.data.as_i64()), ("A", Some(i)));
    }
    assert!(a.connected() && b.connected());
}

#[test]
fn the_repl_talks_through_the_broker_of_its_hub_flag() {
    let broker = Broker::start();
    let url = broker.url("repl", "");
    let dir = tempfile::tempdir().unwrap();
    let peer = program(&dir, "p.rsx", "import msg\nwinsock()\nprint(\"up\")\nlet m = msg.recv(10000)\nmsg.send(m.from, \"echo\", m.data + 1)\n");
    let mut p = robot_with("PEER", &url, &peer, &[]);
    let mut pout = BufReader::new(p.stdout.take().unwrap());
    assert_eq!(read_line(&mut pout), "up\n");
    let mut repl = rsx()
        .args(["repl", "--robot", "R1", "--hub", &url])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::io::Write::write_all(
        repl.stdin.as_mut().unwrap(),
        b"import msg\nprint(winsock(), msg.name())\nmsg.send(\"PEER\", \"n\", 41)\nprint(msg.expect(\"PEER\", \"echo\", 5000).data)\n",
    )
    .unwrap();
    drop(repl.stdin.take());
    let (code, out, err) = finish(repl, Duration::from_secs(20));
    assert_eq!((code, out.as_str()), (0, "true R1\n42\n"), "{err}");
    let (code, _, err) = finish(p, Duration::from_secs(10));
    assert_eq!(code, 0, "{err}");
}
