//! `rsx nexus` at the protocol level, with raw clients: the handshake's
//! error answers, the script engine's behaviour on the wire (macros with
//! iterations, forever and stop, error positions, dumping until
//! `ackFlush`), round-robin scheduling across clients, pause versus
//! `wait`, the last client stopping the pods, and clients that send
//! garbage, oversized messages or stop reading without disturbing others.

use std::io::{Read, Write};
use std::net::TcpStream;
use std::time::{Duration, Instant};

use crate::nexus_support::{server, Raw};

fn quick(seq: u32, text: &str) -> String {
    format!("<msg id=\"{}\"><runQuickScript podId=\"1\" seq=\"{seq}\" scriptName=\"t\">{text}</runQuickScript></msg>", seq + 100)
}

fn closes(r: &mut Raw) -> bool {
    let end = Instant::now() + Duration::from_secs(5);
    while !r.eof && Instant::now() < end {
        r.pump();
    }
    r.eof
}

#[test]
fn handshake_errors() {
    let srv = server(10.0);
    let mut r = Raw::connect(srv.addr);
    r.send("<msg id=\"1\"><open><usbor myName=\"x\" usborName=\"NOPE\"/></open></msg>");
    r.wait_for(
        "<msg id=\"1\"><err ern=\"-1\" ermp=\"514\" ert=\"NOPE\" errMsg=\"Unknown Usbor.\"/></msg>",
        5.0,
    );
    assert!(closes(&mut r));
    let mut r = Raw::connect(srv.addr);
    r.send("<msg id=\"1\"><open><camera myName=\"x\" camName=\"cam0\"/></open></msg>");
    r.wait_for(
        "<msg id=\"1\"><err ern=\"-1\" ermp=\"518\" ert=\"cam0\" errMsg=\"Unknown camera.\"/></msg>",
        5.0,
    );
    assert!(closes(&mut r));
    let mut r = Raw::connect(srv.addr);
    r.send("<msg id=\"1\"><ping time=\"1\"/></msg>");
    r.wait_for(
        "<msg id=\"1\"><err ern=\"-1\" ermp=\"104\" errMsg=\"Command not recognized.\"/></msg>",
        5.0,
    );
    assert!(closes(&mut r));
    let mut r = Raw::connect(srv.addr);
    r.send("<msg><open><nexus myName=\"x\"/></open></msg>");
    r.wait_for("<msg id=\"0\"><err ern=\"-1\" ermp=\"104\"", 5.0);
    assert!(closes(&mut r));
    // Names count per myName: x-0, x-1, ...; escaping is the asymmetric one.
    let mut r = Raw::connect(srv.addr);
    r.send("<msg id=\"1\"><open><nexus myName=\"a&amp;b <c>\"/></open></msg>");
    r.wait_for(
        "<msg><openAck><nexus repName=\"a&amp;b <c>-0\"/></openAck></msg>",
        5.0,
    );
    let mut r2 = Raw::connect(srv.addr);
    r2.send("<msg id=\"1\"><open><usbor myName=\"a&amp;b <c>\" usborName=\"SIM00000001\"/></open></msg>");
    r2.wait_for("repName=\"a&amp;b <c>-1\"", 5.0);
    // Several elements in one message: each answered, one OK.
    r.send("<msg id=\"9\"><ping time=\"5\"/><ping time=\"6\"/></msg>");
    r.wait_for("<pong time=\"5\"/>", 5.0);
    r.wait_for("<pong time=\"6\"/>", 5.0);
    r.wait_for("<msg id=\"9\"><OK/></msg>", 5.0);
    // Pod commands on the nexus connection are not expected there.
    r.send(&quick(1, "move 1 to 5"));
    r.wait_for(
        "<msg id=\"101\"><err ern=\"124\" ermp=\"15\" ert=\"runQuickScript\"",
        5.0,
    );
}

#[test]
fn macros_iterations_and_errors_on_the_wire() {
    let srv = server(20.0);
    let mut r = Raw::usbor(srv.addr, "m");
    r.send("<msg id=\"2\"><assignMainScript podId=\"1\" seq=\"1\" scriptName=\"main\">macro Step\nmove 1 by 10\nend\nmacro spin\nspin\nend</assignMainScript></msg>");
    r.wait_for("<podCmdFinish repName=\"m-0\" seq=\"1\"/>", 5.0);
    r.send("<msg id=\"3\"><runMainMacro podId=\"1\" seq=\"2\" macroName=\"STEP\" macroIter=\"3\"/></msg>");
    let done = r.wait_for("<podCmdFinish repName=\"m-0\" seq=\"2\"/>", 5.0);
    let _ = done;
    let currs = r
        .got
        .iter()
        .filter(|m| {
            m.contains("<currCmd quickScript=\"0\" scriptMod=\"2\" startPos=\"11\" endPos=\"23\" line=\"1\"")
        })
        .count();
    assert_eq!(currs, 3);
    assert!(r.got.iter().any(|m| m.contains("<pos>s1 30 ")));
    // Recursion: 513 at the call, in pss to all and psx to the issuer.
    r.send("<msg id=\"4\"><runMainMacro podId=\"1\" seq=\"3\" macroName=\"spin\" macroIter=\"1\"/></msg>");
    r.wait_for("<pss podId=\"1\"><err quickScript=\"0\" scriptMod=\"2\" startPos=\"39\" endPos=\"43\" line=\"4\" column=\"0\" ern=\"513\" ert=\"spin\"", 5.0);
    r.wait_for("<psx podId=\"1\"><err quickScript=\"0\"", 5.0);
    // Dumping until ackFlush.
    r.send(&quick(4, "move 1 to 0"));
    r.wait_for("<msg id=\"104\"><err ern=\"515\"", 5.0);
    r.send("<msg id=\"5\"><ackFlush podId=\"1\"/></msg>");
    r.wait_for("<msg id=\"5\"><OK/>", 5.0);
    // Host errors and their positions (the wait column is counted twice).
    for (seq, text, want) in [
        (5, "move 1 to 100; wait x", "startPos=\"34\" endPos=\"35\" line=\"0\" column=\"33\" ern=\"101\" ert=\"x\""),
        (6, "move 1 to 1; end", "startPos=\"13\" endPos=\"16\" line=\"0\" column=\"12\" ern=\"511\" errMsg"),
        (7, "pause 5", "startPos=\"0\" endPos=\"7\" line=\"0\" column=\"0\" ern=\"517\" ert=\"\" errMsg=\"Please use 'wait'. 'wait' replaces 'pause'.\""),
        (8, "go\nmacro go\nmacro inner\nend", "startPos=\"12\" endPos=\"17\" line=\"2\" column=\"0\" ern=\"512\" ert=\"macro\""),
        (9, "react", "ern=\"104\" ert=\"react\""),
        (10, "move 1 to 0\nmove 99 to 5", "startPos=\"17\" endPos=\"19\" line=\"1\" column=\"5\" ern=\"503\" ert=\"99\""),
        (11, "move 1 300", "startPos=\"7\" endPos=\"10\" line=\"0\" column=\"7\" ern=\"107\" ert=\"300\""),
    ] {
        r.send(&quick(seq, text));
        let psx = r.wait_for("<psx podId=\"1\"><err", 5.0);
        assert!(psx.contains(want), "{text}: {psx}");
        r.wait_for(&format!("<podCmdFinish repName=\"m-0\" seq=\"{seq}\"/>"), 5.0);
        r.send("<msg id=\"5\"><ackFlush podId=\"1\"/></msg>");
        r.wait_for("<msg id=\"5\"><OK/>", 5.0);
    }
    // A quick script cannot call the main script's macros.
    r.send(&quick(12, "step"));
    assert!(r.wait_for("<psx", 5.0).contains("ern=\"104\" ert=\"step\""));
}

#[test]
fn forever_macros_stop_and_round_robin() {
    let srv = server(20.0);
    let mut a = Raw::usbor(srv.addr, "a");
    let mut b = Raw::usbor(srv.addr, "b");
    a.send("<msg id=\"2\"><assignMainScript podId=\"1\" seq=\"1\" scriptName=\"m\">macro sway; move 4 by 200; move 4 by -200; end</assignMainScript></msg>");
    a.wait_for("<podCmdFinish repName=\"a-0\" seq=\"1\"/>", 5.0);
    a.send("<msg id=\"3\"><runMainMacro podId=\"1\" seq=\"2\" macroName=\"sway\" macroIter=\"0\"/></msg>");
    for _ in 0..6 {
        a.wait_for("<currCmd quickScript=\"0\"", 5.0);
    }
    // b queues while a's forever macro runs; b's stp stops a's command.
    b.send(&quick(1, "move 1 to 7"));
    b.wait_for("<msg id=\"101\"><OK/>", 5.0);
    b.send("<msg id=\"4\"><stp podId=\"1\"/></msg>");
    a.wait_for("<psx podId=\"1\"><stopped stopper=\"b-0\"/></psx>", 5.0);
    b.wait_for("<podCmdFinish repName=\"b-0\" seq=\"1\"/>", 5.0);
    assert!(b.got.iter().any(|m| m == "<msg id=\"4\"><OK/></msg>"));
    assert!(b
        .got
        .iter()
        .any(|m| m.contains("<podCmdStart repName=\"b-0\" seq=\"1\"/>")));
    // Round robin: while a's command 9 runs, a queues 10 and 11, b queues
    // 12; after 9 (a's) comes b's 12, then a's 10 and 11.
    a.send("<msg id=\"5\"><ackFlush podId=\"1\"/></msg>");
    a.wait_for("<msg id=\"5\"><OK/>", 5.0);
    a.send(&quick(9, "wait 100"));
    a.wait_for("<podCmdStart repName=\"a-0\" seq=\"9\"/>", 5.0);
    a.send(&format!("{}{}", quick(10, "wait 1"), quick(11, "wait 1")));
    a.wait_for("<msg id=\"111\"><OK/>", 5.0);
    b.send(&quick(12, "wait 1"));
    b.wait_for("<msg id=\"112\"><OK/>", 5.0);
    a.wait_for("seq=\"11\"/><act code=\"0\"", 10.0);
    let starts: Vec<&str> = a
        .got
        .iter()
        .filter_map(|m| m.split("<podCmdStart repName=\"").nth(1))
        .filter_map(|m| m.split("seq=\"").nth(1))
        .filter_map(|m| m.split('"').next())
        .collect();
    assert_eq!(&starts[starts.len() - 4..], ["9", "12", "10", "11"]);
}

#[test]
fn pause_holds_motion_but_not_wait() {
    let srv = server(1.0);
    let mut r = Raw::usbor(srv.addr, "p");
    r.send(&quick(1, "wait 5"));
    r.wait_for("<waitCount", 5.0);
    r.send("<msg id=\"2\"><pse podId=\"1\"/></msg>");
    let t = Instant::now();
    r.wait_for("<podCmdFinish repName=\"p-0\" seq=\"1\"/>", 5.0);
    assert!(t.elapsed() < Duration::from_secs(3));
    r.send("<msg id=\"3\"><upse podId=\"1\"/></msg>");
    r.wait_for("<msg id=\"3\"><OK/>", 5.0);
    r.send(&quick(2, "move 1 to 400"));
    r.wait_for("<currCmd", 5.0);
    r.send("<msg id=\"4\"><pse podId=\"1\"/></msg>");
    r.wait_for("<pse>1</pse>", 5.0);
    let held = r.drain(1.0);
    assert!(
        !held.iter().any(|m| m.contains("podCmdFinish")),
        "motion went on while paused"
    );
    r.send("<msg id=\"5\"><upse podId=\"1\"/></msg>");
    r.wait_for("<podCmdFinish repName=\"p-0\" seq=\"2\"/>", 5.0);
    assert!(r.got.iter().any(|m| m.contains("<pos>s1 400 ")));
}

#[test]
fn the_last_client_leaving_stops_the_pods() {
    let srv = server(1.0);
    let mut a = Raw::usbor(srv.addr, "a");
    a.send(&quick(1, "wait 600"));
    a.wait_for("<waitCount", 5.0);
    drop(a);
    std::thread::sleep(Duration::from_millis(300));
    let mut b = Raw::usbor(srv.addr, "b");
    b.send("<msg id=\"2\"><rfPd podId=\"1\"/></msg>");
    let full = b.wait_for("<pss podId=\"1\"><act", 5.0);
    assert!(full.contains("<act code=\"0\" descrip=\"idle\"/>"), "{full}");
}

#[test]
fn bad_clients_do_not_disturb_others() {
    let srv = server(5.0);
    let mut good = Raw::usbor(srv.addr, "good");
    // Garbage, an oversized message, deep nesting, an open that never ends.
    let mut junk = TcpStream::connect(srv.addr).expect("connect");
    let noise: Vec<u8> = (0..300_000u32)
        .map(|i| (i.wrapping_mul(2654435761) >> 11) as u8)
        .collect();
    let _ = junk.write_all(&noise);
    let mut big = Raw::usbor(srv.addr, "big");
    big.send(&format!(
        "<msg id=\"7\"><runQuickScript podId=\"1\" seq=\"1\" scriptName=\"x\">{}</runQuickScript></msg>",
        "wait 0;".repeat(200_000)
    ));
    big.wait_for("<msg id=\"7\"><err ern=\"100\"", 10.0);
    big.send(&format!("<msg id=\"8\">{}</msg>", "<a>".repeat(1000)));
    big.send("<msg id=\"9\"><ping time=\"3\"/></msg>");
    big.wait_for("<pong time=\"3\"/>", 5.0);
    let mut half = TcpStream::connect(srv.addr).expect("connect");
    let _ = half.write_all(b"<msg id=\"1\"><open><usbor myName=\"");
    // A client that stops reading while a lot is sent to everyone.
    let stalled = TcpStream::connect(srv.addr).expect("connect");
    let mut st = stalled.try_clone().expect("clone");
    let _ =
        st.write_all(b"<msg id=\"1\"><open><usbor myName=\"stall\" usborName=\"SIM00000001\"/></open></msg>");
    let pad = "#".repeat(900_000);
    for seq in 1..=60 {
        good.send(&quick(seq, &format!("wait 0\n{pad}")));
        good.wait_for(&format!("<podCmdFinish repName=\"good-0\" seq=\"{seq}\"/>"), 10.0);
    }
    // The good client is still served promptly.
    let t = Instant::now();
    good.send(&quick(99, "move 1 to 20"));
    good.wait_for("<podCmdFinish repName=\"good-0\" seq=\"99\"/>", 5.0);
    assert!(t.elapsed() < Duration::from_secs(3));
    // The stalled one was cut off: reading on finds the end of the stream.
    let mut s = stalled;
    s.set_read_timeout(Some(Duration::from_secs(5))).expect("timeout");
    let mut total = 0usize;
    let mut buf = vec![0u8; 1 << 20];
    loop {
        match s.read(&mut buf) {
            Ok(0) => break,
            Ok(n) => total += n,
            Err(e) => panic!("stalled client still connected after {total} bytes: {e}"),
        }
    }
    assert!(
        total < 60 * 900_000,
        "all {total} bytes were queued for the stalled client"
    );
    drop(junk);
    drop(half);
}

#[test]
fn settings_power_and_teach_commands() {
    let srv = server(10.0);
    let mut r = Raw::usbor(srv.addr, "s");
    r.send("<msg id=\"2\"><setPhbIntvl value=\"30\"/></msg>");
    r.wait_for("<msg id=\"2\"><OK/>", 5.0);
    r.wait_for("<uHb><phbi>30</phbi><shbi>20</shbi><uhbi>63</uhbi>", 5.0);
    r.send("<msg id=\"3\"><setShbIntvl value=\"64\"/></msg>");
    r.wait_for("<msg id=\"3\"><err ern=\"102\" ermp=\"-1\" ert=\"64\"", 5.0);
    r.send("<msg id=\"4\"><pwrServos podId=\"1\" value=\"maybe\"/></msg>");
    r.wait_for("<msg id=\"4\"><err ern=\"110\" ermp=\"45\" ert=\"maybe\"", 5.0);
    r.send("<msg id=\"5\"><runTeachCmd podId=\"1\">jump 1 by 10,3 by -10</runTeachCmd></msg>");
    r.wait_for("<pos>s1 10 s2 0 s3 -10 ", 5.0);
    r.wait_for("<msg id=\"5\"><OK/>", 5.0);
    r.send("<msg id=\"6\"><pwrServos podId=\"1\" value=\"off\"/></msg>");
    r.wait_for("<pwr>s1 0 s2 0 s3 0 s4 0 s5 0 s6 0</pwr>", 5.0);
    // An unpowered servo refuses to move (the stand-in firmware's 130).
    r.send(&quick(1, "move 1 to 50"));
    assert!(r.wait_for("<psx", 5.0).contains("ern=\"130\""));
    r.send("<msg id=\"7\"><ackFlush podId=\"1\"/><pwrServos podId=\"1\" value=\"on\"/></msg>");
    r.wait_for("<msg id=\"7\"><OK/>", 5.0);
    r.send(&quick(2, "move 1 to 50"));
    r.wait_for("<podCmdFinish repName=\"s-0\" seq=\"2\"/>", 5.0);
    let mut n = Raw::connect(srv.addr);
    n.send("<msg id=\"1\"><open><nexus myName=\"n\"/></open></msg><msg id=\"2\"><setNhbIntvl value=\"100\"/></msg>");
    n.wait_for("<msg id=\"2\"><OK/>", 5.0);
    // The first heartbeat has every list.
    n.wait_for("<msg><nHb><usborList>", 5.0);
}

/// The rep lists a nexus connection gets, in order.
fn rep_lists(msgs: &[String]) -> Vec<String> {
    msgs.iter()
        .filter_map(|m| m.find("<repList>").map(|i| m[i..].to_string()))
        .collect()
}

/// As the real Nexus: every new connection (a Usbor client's too) has an
/// "Init Rep" that the nexus connections list for two heartbeats after its
/// `open` (the connection's own list included), then it leaves (a list is
/// sent when it changes).
#[test]
fn init_reps_are_listed_by_every_nexus_connection_for_two_heartbeats() {
    let srv = server(10.0);
    let mut a = Raw::connect(srv.addr);
    a.send("<msg id=\"1\"><open><nexus myName=\"a\"/></open></msg>");
    a.wait_for("<msg id=\"1\"><OK/>", 5.0);
    a.send("<msg id=\"3\"><refreshNexus/></msg>");
    let init = |l: &String| l.matches("Init Rep for").count();
    // Its own: in the first list (and the heartbeat after it), then gone.
    let own = rep_lists(&a.drain(3.5));
    assert_eq!(own.len(), 2, "{own:?}");
    assert_eq!(init(&own[0]), 1, "{own:?}");
    assert!(
        init(&own[1]) == 0 && own[1].contains("Nexus Rep for a-0"),
        "{own:?}"
    );
    // A Usbor client's Init Rep shows in the nexus connection's lists too,
    // for as long: opened just after a heartbeat, it is still there at the
    // next one, a second later.
    a.wait_for("<nHb", 3.0);
    let _u = Raw::usbor(srv.addr, "u");
    let after = rep_lists(&a.drain(3.5));
    assert!(after.iter().any(|l| init(l) == 1), "{after:?}");
    assert!(
        after
            .last()
            .is_some_and(|l| init(l) == 0 && l.contains("Usbor Rep for u-0")),
        "{after:?}"
    );
}
