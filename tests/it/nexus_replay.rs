//! The client side of every wire capture, replayed against `rsx nexus`
//! (in-process, ephemeral loopback port) with the captured timing; the
//! server's answers must have the shapes the real Nexus sent (element and
//! attribute names in order, request ids and error codes), apart from the
//! timing-dependent heartbeats. Replies to requests a capture left out
//! (one capture dropped its pings) are not expected.

use std::collections::BTreeMap;
use std::time::{Duration, Instant};

use crate::nexus_support::{read, server_with, shape, Dir, Raw};
use rsx::nexus::server::ServerConfig;
use rsx::robot::pod::PodConfig;

const HEARTBEATS: [&str; 4] = ["<pHb", "<sHb", "<uHb", "<nHb"];

fn is_heartbeat(m: &str) -> bool {
    HEARTBEATS
        .iter()
        .any(|h| m.starts_with(&format!("<msg>{}", &h[1..])) || m.contains(&format!("<msg>{h}")))
}

fn request_id(m: &str) -> Option<String> {
    let rest = m.strip_prefix("<msg id=\"")?;
    Some(rest[..rest.find('"')?].to_string())
}

fn multiset(msgs: &[String]) -> BTreeMap<String, usize> {
    let mut m = BTreeMap::new();
    // A pod command that ends with the next one already queued is one
    // `podCmdFinish` + `podCmdStart` pss without `act`, as the real Nexus
    // sends it; in the capture the next one came just late enough to get
    // its own. Count both ways alike.
    const MERGED: &str = "<msg><pss podId><podCmdFinish repName seq><podCmdStart repName seq>";
    for s in msgs.iter().filter(|s| !is_heartbeat(s)) {
        let sh = shape(s);
        if sh == MERGED {
            for part in [
                "<msg><pss podId><podCmdFinish repName seq><act code=0 descrip>",
                "<msg><pss podId><podCmdStart repName seq><act code=1 descrip>",
            ] {
                *m.entry(part.to_string()).or_insert(0) += 1;
            }
        } else {
            *m.entry(sh).or_insert(0) += 1;
        }
    }
    m
}

/// Replays `files` in order on one server; returns (expected, got) per
/// connection, and whether each connection saw the server close.
fn replay(files: &[&str]) -> Vec<(String, Vec<String>, Vec<String>, bool)> {
    // The captures' stand-in device moved about 6500 units/s; servos with
    // maxspd 1000 and accel 100 take the same ~70 ms for `move 1,2 to 500`.
    let mut pod = PodConfig::classic();
    for s in &mut pod.servos {
        s.maxspd = 1000;
        s.accel = 100;
        s.decel = 100;
    }
    let srv = server_with(ServerConfig {
        listen: "127.0.0.1:0".into(),
        pod,
        ..ServerConfig::default()
    });
    let mut out = Vec::new();
    for f in files {
        let lines = read(f);
        let t0 = lines.first().map_or(0, |l| l.ms);
        let start = Instant::now();
        let mut conns: BTreeMap<u32, Raw> = BTreeMap::new();
        let mut closed: Vec<u32> = Vec::new();
        for l in lines.iter().filter(|l| l.dir == Dir::ToServer) {
            // Signing off comes 400 ms late, so that a loaded machine
            // does not cut the last pod command short.
            let slack = if l.msg.as_deref().is_none_or(|m| m.contains("<signOff")) {
                400
            } else {
                0
            };
            let due = start + Duration::from_millis(l.ms - t0 + slack);
            while Instant::now() < due {
                for c in conns.values_mut() {
                    c.pump();
                }
                std::thread::sleep(Duration::from_millis(2));
            }
            match &l.msg {
                Some(m) => conns
                    .entry(l.conn)
                    .or_insert_with(|| Raw::connect(srv.addr))
                    .send(m),
                None => {
                    // The capture shows nothing after the client closed.
                    if let Some(c) = conns.get_mut(&l.conn) {
                        let _ = c.sock.shutdown(std::net::Shutdown::Both);
                    }
                    closed.push(l.conn);
                }
            }
        }
        let end = Instant::now() + Duration::from_millis(1500);
        while Instant::now() < end {
            for (n, c) in conns.iter_mut() {
                if !closed.contains(n) {
                    c.pump();
                }
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        for (n, c) in conns {
            // Replies to requests the capture left out (some drop the pings).
            let sent: Vec<String> = lines
                .iter()
                .filter(|l| l.dir == Dir::ToServer && l.conn == n)
                .filter_map(|l| l.msg.as_deref().and_then(request_id))
                .collect();
            let expected: Vec<String> = lines
                .iter()
                .filter(|l| l.dir == Dir::ToClient && l.conn == n)
                .filter_map(|l| l.msg.clone())
                .filter(|m| request_id(m).is_none_or(|id| sent.contains(&id)))
                .collect();
            out.push((format!("{f} #{n}"), expected, c.got, c.eof));
        }
    }
    out
}

#[test]
fn raw_sessions_get_the_captured_answers() {
    let r = replay(&["raw_nexus_session.trace", "raw_usbor_session.trace"]);
    for (name, expected, got, _) in &r {
        let (g, e) = (multiset(got), multiset(expected));
        let missing: Vec<_> = e.iter().filter(|(k, n)| g.get(*k) != Some(n)).collect();
        let extra: Vec<_> = g.iter().filter(|(k, n)| e.get(*k) != Some(n)).collect();
        assert!(
            missing.is_empty() && extra.is_empty(),
            "{name}: expected {missing:#?}\ngot {extra:#?}"
        );
    }
    // Exact answers where the capture is deterministic.
    let (_, _, nexus, eof) = &r[0];
    for exact in [
        "<msg><openAck><nexus repName=\"raw-client-0\"/></openAck></msg>",
        "<msg><identifyNexus><nexusVer>1.1.0</nexusVer><rbxXmlVer>1.1.0</rbxXmlVer></identifyNexus></msg>",
        "<msg><pong time=\"1234567890123\"/></msg>",
        "<msg id=\"5\"><err ern=\"124\" ermp=\"13\" ert=\"bogus\" errMsg=\"Unexpected element encountered. - bogus\"/></msg>",
        "<msg id=\"6\"><err ern=\"101\" ermp=\"-1\" ert=\"50\" errMsg=\"Number is invalid. - 50\"/></msg>",
        "<msg><signOff reason=\"Connection closed by peer.\n Reason: probe done\"/></msg>",
    ] {
        assert!(nexus.iter().any(|m| m == exact), "missing {exact}");
    }
    assert!(eof, "the server closes after signOff");
    assert!(nexus
        .iter()
        .any(|m| m.contains("<nHb><usborList><numUsbor>1</numUsbor><usbor name=\"SIM00000001\"/>")));
    let (_, _, usbor, _) = &r[1];
    for exact in [
        "<msg><openAck><usbor repName=\"raw-client-1\"/></openAck></msg>",
        "<msg><pss podId=\"1\"><currCmd quickScript=\"1\" scriptMod=\"2\" startPos=\"0\" endPos=\"15\" line=\"0\" column=\"0\"/></pss></msg>",
        "<msg><pss podId=\"1\"><currCmd quickScript=\"0\" scriptMod=\"2\" startPos=\"12\" endPos=\"25\" line=\"1\" column=\"0\"/></pss></msg>",
        "<msg><pss podId=\"1\"><currCmd quickScript=\"0\" scriptMod=\"2\" startPos=\"30\" endPos=\"41\" line=\"3\" column=\"0\"/></pss></msg>",
        "<msg><psx podId=\"1\"><stopped stopper=\"raw-client-1\"/></psx></msg>",
        "<msg id=\"13\"><err ern=\"515\" ermp=\"90\" errMsg=\"Cannot perform task at this time. Resynchronizing.\"/></msg>",
        "<msg><psx podId=\"1\"><err quickScript=\"1\" scriptMod=\"4\" startPos=\"0\" endPos=\"3\" line=\"0\" column=\"0\" ern=\"104\" ert=\"mov\" errMsg=\"Command not recognized.\"/></psx></msg>",
        "<msg id=\"20\"><err ern=\"502\" ermp=\"27\" ert=\"9\" errMsg=\"Invalid pod ID. - 9\"/></msg>",
    ] {
        assert!(usbor.iter().any(|m| m == exact), "missing {exact}:\n{}", usbor.join("\n"));
    }
    assert!(usbor.iter().any(|m| m.starts_with("<msg><pHb podId=\"1\"><pos>")));
}

#[test]
fn nexway_quick_session_gets_the_captured_answers() {
    for (name, expected, got, _) in replay(&["client_trace_quick.trace"]) {
        assert_eq!(multiset(&got), multiset(&expected), "{name}:\n{}", got.join("\n"));
    }
}

#[test]
fn nexway_stop_session_gets_the_captured_answers() {
    for (name, expected, got, _) in replay(&["client_trace_full.trace"]) {
        assert_eq!(multiset(&got), multiset(&expected), "{name}:\n{}", got.join("\n"));
    }
}

/// The details the Nexway sees (issue 12, item 4), captured from a fresh
/// real Nexus: every error it sent, and the pss that carries one (with
/// the last `currCmd` repeated before the `err`), must come from
/// `rsx nexus` exactly; so must the paused heartbeat and the Init Rep in
/// the first rep list.
#[test]
fn robix_details_get_the_captured_answers() {
    let files = ["raw_details_nexus.trace", "raw_details_usbor.trace"];
    let r = replay(&files);
    for ((name, expected, got, _), file) in r.iter().zip(files) {
        let (g, e) = (multiset(got), multiset(expected));
        let missing: Vec<_> = e.iter().filter(|(k, n)| g.get(*k) != Some(n)).collect();
        let extra: Vec<_> = g.iter().filter(|(k, n)| e.get(*k) != Some(n)).collect();
        assert!(
            missing.is_empty() && extra.is_empty(),
            "{name}: expected {missing:#?}\ngot {extra:#?}"
        );
        let exact: Vec<String> = read(file)
            .into_iter()
            .filter(|l| l.dir == Dir::ToClient)
            .filter_map(|l| l.msg)
            .filter(|m| m.contains("ern=") || m.contains("<pse>1</pse>"))
            .collect();
        assert!(!exact.is_empty() || file.contains("nexus"));
        for m in exact {
            let found = if m.contains("<pHb") {
                got.iter()
                    .any(|g| g.contains("<pHb podId=\"1\">") && g.contains("<pse>1</pse>"))
            } else {
                got.contains(&m)
            };
            assert!(found, "{name}: missing {m}\n{}", got.join("\n"));
        }
    }
    let (_, _, nexus, _) = &r[0];
    let first_list = nexus
        .iter()
        .find(|m| m.contains("<repList>"))
        .expect("a rep list");
    assert!(
        first_list.contains("<rep name=\"Init Rep for localhost\"/>"),
        "{first_list}"
    );
}
