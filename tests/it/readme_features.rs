//! README features no other test covers, through the built binary: `rsx
//! hub` defaults and `--token`, `rsx nexus` flags, `rsx scenario
//! --virtual-time --timeline`, colour on a terminal versus `NO_COLOR`, and
//! paced versus `--virtual-time` runs printing the same.

use std::io::{BufRead, BufReader};
use std::net::{TcpListener, TcpStream};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

fn rsx() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_rsx"));
    c.env("NO_COLOR", "1").stdin(Stdio::null());
    c
}

/// A loopback port that was free a moment ago.
fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .map(|a| a.port())
        .expect("a free port")
}

/// A server process, killed when dropped.
struct Server(Child);

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn wait_listening(port: u16) {
    let end = Instant::now() + Duration::from_secs(20);
    while TcpStream::connect(("127.0.0.1", port)).is_err() {
        assert!(Instant::now() < end, "nothing listens on port {port}");
        std::thread::sleep(Duration::from_millis(50));
    }
}

fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).expect("write a file");
    p
}

#[test]
fn hub_defaults_and_token_on_the_command_line() {
    let help = rsx().args(["hub", "--help"]).output().expect("rsx runs");
    assert!(String::from_utf8_lossy(&help.stdout).contains("[default: 127.0.0.1:7070]"));
    // Beyond loopback without a token: refused as a usage error.
    let open = rsx()
        .args(["hub", "--listen", "0.0.0.0:0"])
        .output()
        .expect("rsx runs");
    assert_eq!(
        open.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&open.stderr)
    );

    let port = free_port();
    let addr = format!("127.0.0.1:{port}");
    let _hub = Server(
        rsx()
            .args(["hub", "--listen", &addr, "--token", "s3cret"])
            .stderr(Stdio::null())
            .spawn()
            .expect("the hub starts"),
    );
    wait_listening(port);
    let dir = tempfile::tempdir().expect("a temporary directory");
    let prog = write(dir.path(), "w.rsx", "print(winsock())\n");
    let with = rsx()
        .args(["run", "--robot", "A", "--hub", &addr, "--token", "s3cret"])
        .arg(&prog)
        .output()
        .expect("rsx runs");
    assert_eq!(
        String::from_utf8_lossy(&with.stdout),
        "true\n",
        "{}",
        String::from_utf8_lossy(&with.stderr)
    );
    let without = rsx()
        .args(["run", "--robot", "B", "--hub", &addr])
        .arg(&prog)
        .output()
        .expect("rsx runs");
    assert_eq!(
        String::from_utf8_lossy(&without.stdout),
        "false\n",
        "no token, no connection"
    );
}

#[test]
fn nexus_flags_on_the_command_line() {
    let port = free_port();
    let listen = format!("127.0.0.1:{port}");
    let pod = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/arm.toml");
    let mut child = rsx()
        .args([
            "nexus",
            "--listen",
            &listen,
            "--pods",
            "2",
            "--serial",
            "TEST0000042",
            "--log",
            "--pod",
            pod,
        ])
        .stderr(Stdio::piped())
        .spawn()
        .expect("the virtual Nexus starts");
    let log = child.stderr.take().expect("its log");
    let _nexus = Server(child);
    let lines = std::sync::Arc::new(std::sync::Mutex::new(Vec::<String>::new()));
    let sink = lines.clone();
    std::thread::spawn(move || {
        for line in BufReader::new(log).lines().map_while(Result::ok) {
            if let Ok(mut l) = sink.lock() {
                l.push(line);
            }
        }
    });
    wait_listening(port);
    let dir = tempfile::tempdir().expect("a temporary directory");
    // Pod 2 of Usbor TEST0000042 is the arm: its servo 1 stops at 1000.
    let prog = write(
        dir.path(),
        "arm.rsx",
        "move 1 to 100\nprint(pos(1), prop(1, \"maxpos\"))\n",
    );
    let target = format!("nexus://127.0.0.1:{port}?usbor=TEST0000042&pod=2");
    let out = rsx()
        .args(["run", "--target", &target])
        .arg(&prog)
        .output()
        .expect("rsx runs");
    assert_eq!(
        String::from_utf8_lossy(&out.stdout),
        "100 1000\n",
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let wrong = rsx()
        .args(["run", "--target", &format!("nexus://127.0.0.1:{port}?usbor=NOPE")])
        .arg(&prog)
        .output()
        .expect("rsx runs");
    assert_eq!(
        wrong.status.code(),
        Some(1),
        "an unknown Usbor is an error of the run"
    );
    // --log: every message in and out.
    let end = Instant::now() + Duration::from_secs(10);
    loop {
        let logged = lines.lock().map(|l| l.join("\n")).unwrap_or_default();
        if logged.contains("runQuickScript") && logged.contains("move 1 to 100") {
            break;
        }
        assert!(Instant::now() < end, "the log shows the messages:\n{logged}");
        std::thread::sleep(Duration::from_millis(50));
    }
}

#[test]
fn scenario_timeline_is_written() {
    let dir = tempfile::tempdir().expect("a temporary directory");
    let svg = dir.path().join("three.svg");
    let scenario = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/three_agents/scenario.toml");
    let out = rsx()
        .args(["scenario", scenario, "--virtual-time", "--timeline"])
        .arg(&svg)
        .output()
        .expect("rsx runs");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = std::fs::read_to_string(&svg).expect("the timeline is written");
    assert!(text.starts_with("<svg") && text.trim_end().ends_with("</svg>"));
    for robot in ["A1", "A2", "A3"] {
        assert!(text.contains(robot), "a lane for {robot}");
    }
}

#[test]
fn paced_and_virtual_time_print_the_same() {
    let dir = tempfile::tempdir().expect("a temporary directory");
    let prog = write(
        dir.path(),
        "p.rsx",
        "maxspd all 400\nmove 1 to 600\nprint(time())\njump 2 to 300\nwait 2\nprint(time(), pos(1), pos(2))\n",
    );
    let run = |virtual_time: bool| {
        let mut c = rsx();
        c.args(["run", "--trace"]);
        if virtual_time {
            c.arg("--virtual-time");
        }
        let t0 = Instant::now();
        let o = c.arg(&prog).output().expect("rsx runs");
        (
            String::from_utf8_lossy(&o.stdout).into_owned(),
            String::from_utf8_lossy(&o.stderr).into_owned(),
            t0.elapsed(),
        )
    };
    let (paced_out, paced_trace, paced_took) = run(false);
    let (virtual_out, virtual_trace, _) = run(true);
    assert_eq!(paced_out, virtual_out);
    assert_eq!(paced_trace, virtual_trace);
    assert!(paced_out.ends_with("740 600 300\n"), "{paced_out}");
    assert!(
        paced_took >= Duration::from_millis(500),
        "paced robot time takes real time"
    );
}

#[cfg(unix)]
#[test]
fn colour_on_a_terminal_and_never_with_no_color() {
    use rexpect::session::{spawn_with_options, Options};
    let dir = tempfile::tempdir().expect("a temporary directory");
    let prog = write(dir.path(), "bad.rsx", "print(1 // 0)\n");
    let shown = |no_color: bool| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_rsx"));
        c.arg("run")
            .arg(&prog)
            .env("TERM", "xterm")
            .env_remove("NO_COLOR");
        if no_color {
            c.env("NO_COLOR", "1");
        }
        let options = Options::new()
            .timeout_ms(Some(30_000))
            .strip_ansi_escape_codes(false);
        let mut p = spawn_with_options(c, options).expect("rsx starts on a pty");
        p.exp_eof().expect("the run ends")
    };
    let coloured = shown(false);
    assert!(coloured.contains("division by zero"));
    assert!(coloured.contains("\u{1b}["), "colour on a terminal: {coloured:?}");
    let plain = shown(true);
    assert!(plain.contains("division by zero"));
    assert!(!plain.contains("\u{1b}["), "no colour with NO_COLOR: {plain:?}");
}
