//! The MQTT payload decoders, on what a broker could deliver: a message
//! (`P/inbox/NAME`, `P/all`), a retained presence record, the retained
//! roster and a heartbeat. The first byte picks the topic (a presence
//! record's topic names robot `R`); a payload that decodes must encode and
//! decode to itself. A message's data also goes the way a program reads
//! it (into rsx values) and past the task board.
#![no_main]

use libfuzzer_sys::fuzz_target;
use rsx::net::mqtt_payload as p;
use rsx::net::{convert, tasks::TaskBoard};

fuzz_target!(|data: &[u8]| {
    let Some((&pick, payload)) = data.split_first() else {
        return;
    };
    match pick % 4 {
        0 => {
            if let Some((msg, id)) = p::decode_message(payload) {
                let bytes = match &id {
                    Some(id) => p::encode_message(&msg, id).ok(),
                    None => serde_json::to_vec(&msg).ok(),
                };
                if let Some(bytes) = bytes {
                    assert_eq!(p::decode_message(&bytes), Some((msg.clone(), id)));
                }
                let value = convert::from_json(&msg.data);
                let _ = convert::to_json(&value);
                TaskBoard::default().note(&msg);
            }
        }
        1 => {
            if let Some(rec) = p::decode_presence("R", payload) {
                let bytes = p::encode_presence(&rec);
                assert_eq!(p::decode_presence("R", &bytes), Some(rec));
            }
        }
        2 => {
            if let Some(r) = p::decode_roster(payload) {
                let bytes = p::encode_roster(&r);
                assert_eq!(p::decode_roster(&bytes), Some(r));
            }
        }
        _ => {
            if let Some(s) = p::beat_session(payload) {
                assert_eq!(p::beat_session(&p::encode_beat("R", &s)), Some(s));
            }
        }
    }
});
