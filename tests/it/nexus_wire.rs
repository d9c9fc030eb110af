//! The wire dialect against the real captures and hostile input: every
//! captured message parses and is written back byte for byte; garbage,
//! oversized and deeply nested input never panics and never grows memory
//! past the frame limit.

use crate::nexus_support::{read, Dir, FIXTURES};
use proptest::prelude::*;
use rsx::nexus::wire::frame::{Frame, Framer};
use rsx::nexus::wire::{client_msg, server_msg};
use rsx::nexus::{MAX_DEPTH, MAX_MSG_BYTES};

#[test]
fn every_server_line_parses_and_round_trips() {
    let mut n = 0;
    for f in FIXTURES {
        for line in read(f).into_iter().filter(|l| l.dir == Dir::ToClient) {
            let Some(msg) = line.msg else { continue };
            let parsed = server_msg::parse(&msg).unwrap_or_else(|e| panic!("{f}: {msg}: {e:?}"));
            assert_eq!(server_msg::write(parsed.id, &parsed.elems), msg, "{f}");
            n += 1;
        }
    }
    assert!(n >= 140, "only {n} server lines");
}

#[test]
fn every_client_line_parses_and_round_trips() {
    let mut n = 0;
    for f in FIXTURES {
        for line in read(f).into_iter().filter(|l| l.dir == Dir::ToServer) {
            let Some(msg) = line.msg else { continue };
            let inc = client_msg::parse(&msg);
            if msg.contains("<bogus/>") {
                assert_eq!(inc.error.map(|e| e.code), Some(124));
                continue;
            }
            assert_eq!(inc.error, None, "{f}: {msg}");
            let elems: Vec<_> = inc.elems.into_iter().map(|(e, _)| e).collect();
            assert_eq!(client_msg::write(inc.id, &elems), msg, "{f}");
            n += 1;
        }
    }
    assert!(n > 40, "only {n} client lines");
}

#[test]
fn framer_cuts_a_whole_capture_fed_in_odd_chunks() {
    let lines = read("raw_usbor_session.trace");
    let msgs: Vec<String> = lines.into_iter().filter_map(|l| l.msg).collect();
    let stream = msgs.join("\r\n ");
    for chunk in [1, 7, 64, 4096] {
        let mut f = Framer::new(MAX_MSG_BYTES, MAX_DEPTH);
        let mut got = Vec::new();
        for c in stream.as_bytes().chunks(chunk) {
            for fr in f.feed(c) {
                match fr {
                    Frame::Msg(b) => got.push(String::from_utf8(b).unwrap()),
                    other => panic!("unexpected {other:?}"),
                }
            }
        }
        assert_eq!(got, msgs, "chunk {chunk}");
    }
}

#[test]
fn oversized_and_deep_frames_are_dropped_and_the_stream_resyncs() {
    let mut f = Framer::new(MAX_MSG_BYTES, MAX_DEPTH);
    let mut events = Vec::new();
    let big = format!(
        "<msg id=\"3\"><runQuickScript podId=\"1\" seq=\"1\" scriptName=\"x\">{}",
        "move 1 to 5;".repeat(MAX_MSG_BYTES / 8)
    );
    for c in big.as_bytes().chunks(65536) {
        events.extend(f.feed(c));
        assert!(f.pending() <= MAX_MSG_BYTES);
    }
    events.extend(f.feed(b"</runQuickScript></msg>"));
    events.extend(f.feed(format!("<msg>{}</msg>", "<a>".repeat(100)).as_bytes()));
    events.extend(f.feed(b"<msg id=\"4\"><ping time=\"1\"/></msg>"));
    assert!(matches!(&events[0], Frame::Oversized(h) if h.starts_with(b"<msg id=\"3\">")));
    assert!(matches!(&events[1], Frame::Oversized(_)));
    assert_eq!(
        events[2],
        Frame::Msg(b"<msg id=\"4\"><ping time=\"1\"/></msg>".to_vec())
    );
    assert_eq!(events.len(), 3);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn parsers_never_panic_on_random_bytes(data in proptest::collection::vec(any::<u8>(), 0..2000)) {
        let mut f = Framer::new(4096, MAX_DEPTH);
        for fr in f.feed(&data) {
            let (Frame::Msg(b) | Frame::Broken(b) | Frame::Oversized(b)) = fr;
            let s = String::from_utf8_lossy(&b);
            let _ = client_msg::parse(&s);
            let _ = server_msg::parse(&s);
        }
        prop_assert!(f.pending() <= 4096);
    }

    #[test]
    fn parsers_never_panic_on_message_like_text(
        parts in proptest::collection::vec(
            prop_oneof![
                Just("<msg".to_string()), Just("<msg id=\"1\">".to_string()), Just("</msg>".to_string()),
                Just("<".to_string()), Just(">".to_string()), Just("/".to_string()), Just("\"".to_string()),
                Just("=".to_string()), Just("&amp;".to_string()), Just("&bad;".to_string()), Just("&".to_string()),
                Just("<ping time=\"5\"/>".to_string()), Just("<pss podId=\"1\">".to_string()), Just("</pss>".to_string()),
                Just("<act code=\"0\" descrip=\"idle\"/>".to_string()), Just("<pHb podId=\"1\"><pos>s1 5</pos>".to_string()),
                "[a-zA-Z0-9 _+-]{0,8}", "\\PC{0,4}",
            ],
            0..40,
        )
    ) {
        let text = parts.concat();
        let mut f = Framer::new(MAX_MSG_BYTES, MAX_DEPTH);
        for fr in f.feed(text.as_bytes()) {
            let (Frame::Msg(b) | Frame::Broken(b) | Frame::Oversized(b)) = fr;
            let s = String::from_utf8_lossy(&b);
            let inc = client_msg::parse(&s);
            // Whatever parsed must write and read back the same.
            if inc.error.is_none() {
                let elems: Vec<_> = inc.elems.into_iter().map(|(e, _)| e).collect();
                let again = client_msg::parse(&client_msg::write(inc.id, &elems));
                prop_assert_eq!(again.elems.into_iter().map(|(e, _)| e).collect::<Vec<_>>(), elems);
            }
            if let Ok(m) = server_msg::parse(&s) {
                let again = server_msg::parse(&server_msg::write(m.id, &m.elems));
                prop_assert_eq!(again.ok(), Some(m));
            }
        }
    }
}
