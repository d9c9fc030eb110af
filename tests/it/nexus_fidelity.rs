//! The Nexus link as the real Robix software behaves (issue 12), on
//! `rsx nexus` set up to behave the same way: the heartbeat that reports a
//! finished motion comes after `podCmdFinish`, the Usbor is listed a while
//! after the port opens, a pause is reported at once, Ctrl-C sends one
//! `stp`, and plain Rascal sent as typed gets the Robix codes and
//! positions the server's engine gives.

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use crate::nexus_support::{server_with, Raw};
use rsx::nexus::server::ServerConfig;
use rsx::run::{run_program, Program, RunOptions, TargetSpec};
use rsx::sink::Captured;
use rsx::sync::Interrupt;

fn config(time_scale: f64) -> ServerConfig {
    ServerConfig {
        listen: "127.0.0.1:0".into(),
        time_scale,
        ..ServerConfig::default()
    }
}

fn run(name: &str, text: &str, url: &str, interrupt: Option<Interrupt>) -> (i32, String, String) {
    let cap = Captured::new();
    let program = Program {
        name: name.into(),
        path: Some(name.into()),
        text: text.into(),
    };
    let opts = RunOptions {
        target: TargetSpec::Nexus(url.to_string()),
        interrupt,
        ..RunOptions::default()
    };
    let code = run_program(&program, &opts, cap.sinks());
    (code, cap.out.contents(), cap.err.contents())
}

/// Every read of a position after a motion sees the motion.
const STALE: &str = r#"
let stale = 0
for i = 1 to 12 do
  move 1 to i * 10
  if pos(1) != i * 10 then stale = stale + 1 end
  move 2 to pos(1) + 50
  if pos(2) != i * 10 + 50 then stale = stale + 1 end
end
print("stale", stale)
"#;

#[test]
fn positions_after_a_motion_are_fresh_when_the_heartbeat_comes_late() {
    let srv = server_with(ServerConfig {
        late_heartbeat: Some(Duration::from_millis(30)),
        ..config(20.0)
    });
    // The server does what a real Nexus does: podCmdFinish, then the pHb.
    let mut w = Raw::usbor(srv.addr, "w");
    w.send("<msg id=\"2\"><runQuickScript podId=\"1\" seq=\"1\" scriptName=\"q\">move 1 to 333</runQuickScript></msg>");
    w.wait_for("<podCmdFinish repName=\"w-0\" seq=\"1\"/>", 5.0);
    w.wait_for("<pos>s1 333 ", 5.0);
    let (code, out, err) = run("stale.rsx", STALE, &srv.url(), None);
    assert_eq!((code, out.as_str()), (0, "stale 0\n"), "{err}");
}

#[test]
fn the_client_waits_for_a_usbor_to_be_listed() {
    let srv = server_with(ServerConfig {
        usbor_delay: Duration::from_millis(1500),
        ..config(20.0)
    });
    let mut n = Raw::connect(srv.addr);
    n.send("<msg id=\"1\"><open><nexus myName=\"n\"/></open></msg><msg id=\"2\"><refreshNexus/></msg>");
    n.wait_for("<usborList><numUsbor>0</numUsbor></usborList>", 5.0);
    let start = Instant::now();
    let (code, out, err) = run("p.rsx", "move 1 to 50\nprint(pos(1))\n", &srv.url(), None);
    assert_eq!((code, out.as_str()), (0, "50\n"), "{err}");
    assert!(
        start.elapsed() >= Duration::from_millis(1000),
        "{:?}",
        start.elapsed()
    );
    n.wait_for(
        "<usborList><numUsbor>1</numUsbor><usbor name=\"SIM00000001\"/></usborList>",
        5.0,
    );
}

#[test]
fn a_pause_is_reported_at_once() {
    let srv = server_with(config(1.0));
    let mut w = Raw::usbor(srv.addr, "w");
    w.send("<msg id=\"2\"><runQuickScript podId=\"1\" seq=\"1\" scriptName=\"q\">move 1 to 1000; wait 30</runQuickScript></msg>");
    w.wait_for("<currCmd quickScript=\"1\"", 5.0);
    std::thread::sleep(Duration::from_millis(100));
    let sent = Instant::now();
    w.send("<msg id=\"3\"><pse podId=\"1\"/></msg>");
    w.wait_for("<pse>1</pse>", 5.0);
    // The periodic heartbeat comes every 312 ms; this one comes at once.
    assert!(
        sent.elapsed() < Duration::from_millis(150),
        "{:?}",
        sent.elapsed()
    );
    w.send("<msg id=\"4\"><upse podId=\"1\"/></msg>");
    w.wait_for("<pse>0</pse>", 1.0);
}

/// A loopback proxy that keeps what clients send.
fn recording_proxy(to: SocketAddr) -> (SocketAddr, Arc<Mutex<Vec<u8>>>) {
    let l = TcpListener::bind("127.0.0.1:0").expect("bind");
    let addr = l.local_addr().expect("addr");
    let seen = Arc::new(Mutex::new(Vec::new()));
    let keep = Arc::clone(&seen);
    std::thread::spawn(move || {
        for c in l.incoming().flatten() {
            let Ok(s) = TcpStream::connect(to) else { return };
            let (mut c2, mut s2) = (c.try_clone().expect("clone"), s.try_clone().expect("clone"));
            let keep = Arc::clone(&keep);
            std::thread::spawn(move || {
                let mut c = c;
                let mut buf = [0u8; 8192];
                while let Ok(n) = c.read(&mut buf) {
                    if n == 0 || s2.write_all(&buf[..n]).is_err() {
                        break;
                    }
                    keep.lock().expect("lock").extend_from_slice(&buf[..n]);
                }
                let _ = s2.shutdown(std::net::Shutdown::Both);
            });
            std::thread::spawn(move || {
                let mut s = s;
                let mut buf = [0u8; 8192];
                while let Ok(n) = s.read(&mut buf) {
                    if n == 0 || c2.write_all(&buf[..n]).is_err() {
                        break;
                    }
                }
                let _ = c2.shutdown(std::net::Shutdown::Both);
            });
        }
    });
    (addr, seen)
}

#[test]
fn ctrl_c_sends_one_stp() {
    let srv = server_with(config(1.0));
    let (addr, seen) = recording_proxy(srv.addr);
    let flag = Interrupt::new();
    let f = flag.clone();
    let t = std::thread::spawn(move || {
        std::thread::sleep(Duration::from_millis(700));
        f.raise();
    });
    let (code, _, err) = run("p.rsx", "wait 100\n", &format!("nexus://{addr}"), Some(flag));
    let _ = t.join();
    assert_eq!(code, 130, "{err}");
    std::thread::sleep(Duration::from_millis(200));
    let sent = String::from_utf8_lossy(&seen.lock().expect("lock")).into_owned();
    assert_eq!(sent.matches("<stp podId=\"1\"/>").count(), 1, "{sent}");
    let stp = sent.find("<stp ").unwrap_or(0);
    assert!(sent[stp..].contains("<ackFlush podId=\"1\"/>"), "{sent}");
}

#[test]
fn plain_rascal_goes_to_the_nexus_as_typed() {
    let srv = server_with(config(20.0));
    let mut w = Raw::usbor(srv.addr, "w");
    let script = "macro Nod\n  MOVE 2 by 10\nend\nnod +2\nwait +1\nmove 1 to 10\nmove 1 to 1500\n";
    let (code, _, err) = run("p.rbx", script, &srv.url(), None);
    assert_eq!(code, 1, "{err}");
    // The Usbor refused it: the position the Nexus gives for the whole script.
    assert!(err.contains("Robix error 102: Number is out of range."), "{err}");
    assert!(err.contains("line 6, column 10, characters 67..71"), "{err}");
    // The commands went as typed, one quick script each.
    w.wait_for("move 1 to 1500</quickScript>", 5.0);
    let texts: Vec<String> = w
        .got
        .iter()
        .filter_map(|m| m.split("<quickScript ").nth(1))
        .filter(|q| q.contains("scriptName=\"rsx\""))
        .filter_map(|q| {
            q.split_once('>')
                .map(|(_, t)| t.trim_end_matches("</quickScript></pss></msg>").to_string())
        })
        .collect();
    assert_eq!(
        texts,
        [
            "MOVE 2 by 10",
            "MOVE 2 by 10",
            "wait +1",
            "move 1 to 10",
            "move 1 to 1500"
        ]
    );
    // The same script run by the server itself reports the same place.
    w.send(&format!(
        "<msg id=\"9\"><runQuickScript podId=\"1\" seq=\"99\" scriptName=\"all\">{}</runQuickScript></msg>",
        script.replace('&', "&amp;").replace('<', "&lt;")
    ));
    let psx = w.wait_for("<psx podId=\"1\"><err", 10.0);
    assert!(
        psx.contains("startPos=\"67\" endPos=\"71\" line=\"6\" column=\"10\" ern=\"102\""),
        "{psx}"
    );
}
