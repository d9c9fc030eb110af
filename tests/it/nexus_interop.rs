//! rsx's Nexus client against rsx's Nexus server (in-process, ephemeral
//! loopback ports): programs behave as on the plain simulator (same
//! output, same `--trace` commands; robot time differs, since the Nexus
//! runs in real time, so the times are left out), errors point at the rsx
//! statement, Ctrl-C and stops from other clients end the command, pause
//! holds motion, and broken, hostile or silent servers end the run with a
//! clear error instead of a hang.

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::time::{Duration, Instant};

use crate::nexus_support::{server, Raw};
use rsx::nexus::wire::frame::{Frame, Framer};
use rsx::run::{run_program, Program, RunOptions, TargetSpec};
use rsx::sink::Captured;
use rsx::sync::Interrupt;

struct Outcome {
    code: i32,
    out: String,
    err: String,
    trace: String,
}

fn run_with(text: &str, target: TargetSpec, interrupt: Option<Interrupt>) -> Outcome {
    let cap = Captured::new();
    let program = Program {
        name: "prog.rsx".into(),
        path: None,
        text: text.into(),
    };
    let opts = RunOptions {
        virtual_time: target == TargetSpec::Sim,
        target,
        trace: true,
        interrupt,
        ..RunOptions::default()
    };
    let code = run_program(&program, &opts, cap.sinks());
    Outcome {
        code,
        out: cap.out.contents(),
        err: cap.err.contents(),
        trace: cap.trace.contents(),
    }
}

fn nexus(url: &str) -> TargetSpec {
    TargetSpec::Nexus(url.to_string())
}

/// Trace lines without their robot time (`[  1.250s] `).
fn untimed(trace: &str) -> Vec<String> {
    trace
        .lines()
        .map(|l| l.split_once("] ").map_or(l, |(_, rest)| rest).to_string())
        .collect()
}

const PROGRAM: &str = r#"
# Every kind of command; positions and properties printed as it goes.
let home = 100
maxspd all 200
accdec 1,2 40
macro nod
  move 2 by 150
  move 2 by -150
end
for i = 1 to 3 do
  move 1 to home * i, 3 by -50
  print(i, pos(1), pos(3), prop(3, "pinned"))
end
nod 2
jump 4 to maxpos
print(pos(4), prop(4, "pinned"))
minpos 5 -1000; maxpos 5 default; initpos 6 10
invert 6 on
power 1,2 50
digout 1 on
wait 2
digout all off
print(prop(1, "power"), prop(6, "invert"), prop(5, "minpos"), prop(6, "initpos"), sensor(1))
move all to initpos
p0pos 5 3100
print(pos(5), pos(6), prop(5, "p0pos"), prop(1, "maxspd"), prop(2, "accel"), prop(2, "decel"))
move 3 to minpos
restart
print(pos(3), prop(3, "pinned"))
"#;

#[test]
fn programs_run_as_on_the_simulator() {
    let srv = server(10.0);
    let sim = run_with(PROGRAM, TargetSpec::Sim, None);
    assert_eq!(sim.code, 0, "{}", sim.err);
    let nx = run_with(PROGRAM, nexus(&srv.url()), None);
    assert_eq!(nx.code, 0, "{}", nx.err);
    assert_eq!(nx.out, sim.out);
    assert_eq!(untimed(&nx.trace), untimed(&sim.trace));
    assert!(untimed(&sim.trace).len() > 20);
    // Robot time is real time on the Nexus: it moves forward.
    assert!(nx
        .trace
        .lines()
        .last()
        .is_some_and(|l| !l.starts_with("[  0.000s]")));
}

#[test]
fn refused_commands_point_at_the_statement() {
    let srv = server(10.0);
    let r = run_with(
        "move 1 to 200\nprint(pos(1))\nmove 2 to 1500\nprint(\"not reached\")\n",
        nexus(&srv.url()),
        None,
    );
    assert_eq!(r.code, 1);
    assert_eq!(r.out, "200\n");
    assert!(
        r.err
            .contains("Robix error 102: Number is out of range. at `1500`"),
        "{}",
        r.err
    );
    assert!(r.err.contains("prog.rsx:3:11"), "{}", r.err);
    let r = run_with("move 1, 9 to 5\n", nexus(&srv.url()), None);
    assert_eq!(r.code, 1);
    assert!(r.err.contains("Robix error 503"), "{}", r.err);
    assert!(r.err.contains("prog.rsx:1:9"), "{}", r.err);
    let r = run_with("let t = -3\nwait t\n", nexus(&srv.url()), None);
    assert_eq!(r.code, 1);
    assert!(r.err.contains("Robix error 101"), "{}", r.err);
    assert!(r.err.contains("prog.rsx:2:6"), "{}", r.err);
    // The server is left clean: the next run is served normally.
    let r = run_with("move 1 to 10\nprint(pos(1))\n", nexus(&srv.url()), None);
    assert_eq!((r.code, r.out.as_str()), (0, "10\n"), "{}", r.err);
}

#[test]
fn ctrl_c_stops_the_pod() {
    let srv = server(1.0);
    let mut watch = Raw::usbor(srv.addr, "watcher");
    let flag = Interrupt::new();
    let f = flag.clone();
    let t = std::thread::spawn(move || {
        std::thread::sleep(Duration::from_millis(700));
        f.raise();
    });
    let start = Instant::now();
    let r = run_with(
        "move 1 to 100\nwait 100\nprint(\"after\")\n",
        nexus(&srv.url()),
        Some(flag),
    );
    let _ = t.join();
    assert_eq!(r.code, 130, "{}", r.err);
    assert!(start.elapsed() < Duration::from_secs(8));
    assert_eq!(r.out, "");
    watch.wait_for("<act code=\"2\" descrip=\"stopping\"/>", 5.0);
    watch.wait_for("<podCmdFinish repName=\"rsx-", 5.0);
}

#[test]
fn a_stop_from_another_client_ends_the_statement() {
    let srv = server(1.0);
    let mut other = Raw::usbor(srv.addr, "other");
    let t = std::thread::spawn(move || {
        other.wait_for("<waitCount", 10.0);
        other.send("<msg id=\"2\"><stp podId=\"1\"/></msg>");
        other.wait_for("<msg id=\"2\"><OK/>", 10.0);
    });
    let r = run_with("wait 100\n", nexus(&srv.url()), None);
    let _ = t.join();
    assert_eq!(r.code, 1);
    assert!(r.err.contains("was stopped on the Nexus (by other-"), "{}", r.err);
}

#[test]
fn pause_holds_motion() {
    let srv = server(1.0);
    let mut other = Raw::usbor(srv.addr, "pauser");
    let t = std::thread::spawn(move || {
        other.wait_for("<currCmd", 10.0);
        other.send("<msg id=\"2\"><pse podId=\"1\"/></msg>");
        other.wait_for("<pse>1</pse>", 5.0);
        std::thread::sleep(Duration::from_millis(800));
        other.send("<msg id=\"3\"><upse podId=\"1\"/></msg>");
        other.wait_for("<msg id=\"3\"><OK/>", 5.0);
    });
    let start = Instant::now();
    // 0 -> 1000 takes 0.7 s unpaused.
    let r = run_with("move 1 to 1000\nprint(pos(1))\n", nexus(&srv.url()), None);
    let _ = t.join();
    assert_eq!((r.code, r.out.as_str()), (0, "1000\n"), "{}", r.err);
    assert!(
        start.elapsed() >= Duration::from_millis(1400),
        "{:?}",
        start.elapsed()
    );
}

#[test]
fn two_clients_on_two_pods() {
    let srv = server(10.0);
    let url = srv.url();
    let handles: Vec<_> = (1..=2)
        .map(|pod| {
            let url = format!("{url}?pod={pod}");
            std::thread::spawn(move || {
                let r = run_with(
                    &format!("for i = 1 to 5 do\n move 1 by {pod}0\nend\nprint(pos(1))\n"),
                    TargetSpec::Nexus(url),
                    None,
                );
                (r.code, r.out, r.err)
            })
        })
        .collect();
    for (pod, h) in handles.into_iter().enumerate() {
        let (code, out, err) = h.join().expect("thread");
        assert_eq!(code, 0, "{err}");
        assert_eq!(out, format!("{}\n", (pod + 1) * 50));
    }
}

#[test]
fn setup_errors_are_clear() {
    let srv = server(10.0);
    let r = run_with("move 1 to 5\n", nexus(&format!("{}?usbor=NOPE", srv.url())), None);
    assert_eq!(r.code, 1);
    assert!(
        r.err.contains("has no Usbor `NOPE` (it has SIM00000001)"),
        "{}",
        r.err
    );
    let r = run_with("move 1 to 5\n", nexus(&format!("{}?pod=9", srv.url())), None);
    assert_eq!(r.code, 1);
    assert!(r.err.contains("has no pod 9"), "{}", r.err);
    let port = {
        let l = TcpListener::bind("127.0.0.1:0").expect("bind");
        l.local_addr().expect("addr").port()
    };
    let r = run_with("move 1 to 5\n", nexus(&format!("nexus://127.0.0.1:{port}")), None);
    assert_eq!(r.code, 1);
    assert!(r.err.contains("connection refused"), "{}", r.err);
}

/// A fake Nexus: answers each frame with `answer(frame)`, or sends
/// `greeting` first.
fn fake(greeting: Vec<u8>, answer: fn(&str) -> Vec<String>) -> SocketAddr {
    let l = TcpListener::bind("127.0.0.1:0").expect("bind");
    let addr = l.local_addr().expect("addr");
    std::thread::spawn(move || {
        for sock in l.incoming().take(2) {
            let Ok(mut sock) = sock else { return };
            let greeting = greeting.clone();
            std::thread::spawn(move || {
                let _ = sock.write_all(&greeting);
                let mut f = Framer::new(1 << 20, 16);
                let mut buf = [0u8; 4096];
                while let Ok(n) = sock.read(&mut buf) {
                    if n == 0 {
                        return;
                    }
                    for fr in f.feed(&buf[..n]) {
                        if let Frame::Msg(b) = fr {
                            for a in answer(&String::from_utf8_lossy(&b)) {
                                let _ = sock.write_all(a.as_bytes());
                            }
                        }
                    }
                }
            });
        }
    });
    addr
}

fn id_of(m: &str) -> String {
    m.split('"').nth(1).unwrap_or("0").to_string()
}

#[test]
fn a_nexus_of_another_version_is_refused() {
    let addr = fake(Vec::new(), |m| {
        let id = id_of(m);
        let mut v = Vec::new();
        if m.contains("<open>") {
            v.push("<msg><openAck><nexus repName=\"rsx-0\"/></openAck></msg>".to_string());
        }
        if m.contains("identifyNexus") {
            v.push("<msg><identifyNexus><nexusVer>1.2.0</nexusVer><rbxXmlVer>1.2.0</rbxXmlVer></identifyNexus></msg>".into());
        }
        v.push(format!("<msg id=\"{id}\"><OK/></msg>"));
        v
    });
    let r = run_with("move 1 to 5\n", nexus(&format!("nexus://{addr}")), None);
    assert_eq!(r.code, 1);
    assert!(
        r.err
            .contains("speaks Robix XML 1.2.0; rsx speaks only Robix XML 1.1.0"),
        "{}",
        r.err
    );
}

#[test]
fn a_silent_nexus_times_out() {
    let addr = fake(Vec::new(), |_| Vec::new());
    let start = Instant::now();
    let r = run_with(
        "move 1 to 5\n",
        nexus(&format!("nexus://{addr}?timeout=0.5")),
        None,
    );
    assert_eq!(r.code, 1);
    assert!(r.err.contains("did not answer `open` within 0.5 s"), "{}", r.err);
    assert!(start.elapsed() < Duration::from_secs(10));
}

#[test]
fn a_hostile_nexus_ends_the_run_cleanly() {
    // Random bytes, an oversized message, deep nesting and broken frames,
    // then silence.
    let mut junk: Vec<u8> = (0..200_000u32)
        .map(|i| (i.wrapping_mul(2654435761) >> 13) as u8)
        .collect();
    junk.extend(b"<msg id=\"1\"><openAck>");
    junk.extend(std::iter::repeat_n(b'x', 2 << 20));
    junk.extend(b"<msg>");
    junk.extend(b"<a>".repeat(10_000));
    junk.extend(b"<msg id=\"1\"><err ern=\"x\"/></msg><msg id=\"1\"><OK></msg><msg id=\"1\"><nHb><usborList><numUsbor>1</numUsbor><usbor/></usborList></nHb></msg>");
    let addr = fake(junk, |_| Vec::new());
    let r = run_with("move 1 to 5\n", nexus(&format!("nexus://{addr}?timeout=1")), None);
    assert_eq!(r.code, 1);
    assert!(r.err.contains("did not answer"), "{}", r.err);
    // A server that hangs up at once.
    let l = TcpListener::bind("127.0.0.1:0").expect("bind");
    let addr = l.local_addr().expect("addr");
    std::thread::spawn(move || {
        if let Ok((mut s, _)) = l.accept() {
            let _ = s.write_all(b"<msg><garbage");
        }
    });
    let r = run_with("move 1 to 5\n", nexus(&format!("nexus://{addr}")), None);
    assert_eq!(r.code, 1);
    // Closed or reset, depending on when the client's bytes reached it.
    assert!(
        r.err.contains("the Nexus closed the connection")
            || r.err.contains("lost the connection to the Nexus"),
        "{}",
        r.err
    );
    let _ = TcpStream::connect(addr);
}
