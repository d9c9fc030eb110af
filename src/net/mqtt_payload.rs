//! The payloads of the MQTT topics (see [`crate::net::mqtt`]), encoded and
//! decoded: messages `{from, to, kind, data, time, id}`, retained presence
//! records, the retained roster and heartbeats. Everything a broker hands
//! over goes through a decoder here; what does not decode is `None` and
//! the link ignores it.
//!
//! Uses `net::link`, `net::wire`; serde_json.

use serde::{Deserialize, Serialize};

use crate::net::link::Tasks;
use crate::net::wire::Message;

/// A retained presence record.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Presence {
    pub robot: String,
    pub online: bool,
    #[serde(default)]
    pub session: String,
    #[serde(default)]
    pub tasks: Tasks,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
}

/// The retained roster.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Roster {
    pub robots: Vec<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hold_ms: Option<u64>,
}

#[derive(Serialize)]
struct WithId<'a> {
    #[serde(flatten)]
    msg: &'a Message,
    id: &'a str,
}

#[derive(Deserialize)]
struct IdOnly {
    #[serde(default)]
    id: Option<String>,
}

/// A message's payload, with the id receivers drop duplicates by.
pub fn encode_message(msg: &Message, id: &str) -> Result<Vec<u8>, String> {
    serde_json::to_vec(&WithId { msg, id }).map_err(|e| format!("cannot encode a message: {e}"))
}

/// Decodes a message payload: the message and its id, if any.
pub fn decode_message(payload: &[u8]) -> Option<(Message, Option<String>)> {
    let msg: Message = serde_json::from_slice(payload).ok()?;
    let id = serde_json::from_slice::<IdOnly>(payload).ok().and_then(|i| i.id);
    Some((msg, id))
}

/// A presence record's payload.
pub fn encode_presence(p: &Presence) -> Vec<u8> {
    serde_json::to_vec(p).unwrap_or_default()
}

/// Decodes the presence record on `P/presence/ROBOT`. An empty payload (a
/// retained record cleared) says `robot` is offline.
pub fn decode_presence(robot: &str, payload: &[u8]) -> Option<Presence> {
    if payload.is_empty() {
        return Some(Presence {
            robot: robot.to_string(),
            ..Presence::default()
        });
    }
    serde_json::from_slice(payload).ok()
}

/// The roster's payload.
pub fn encode_roster(r: &Roster) -> Vec<u8> {
    serde_json::to_vec(r).unwrap_or_default()
}

/// Decodes the roster on `P/roster`.
pub fn decode_roster(payload: &[u8]) -> Option<Roster> {
    serde_json::from_slice(payload).ok()
}

/// A heartbeat's payload `{robot, session}`.
pub fn encode_beat(robot: &str, session: &str) -> Vec<u8> {
    serde_json::to_vec(&serde_json::json!({"robot": robot, "session": session})).unwrap_or_default()
}

/// The session a heartbeat on `P/beat/NAME` comes from, if it names one.
pub fn beat_session(payload: &[u8]) -> Option<String> {
    serde_json::from_slice::<serde_json::Value>(payload)
        .ok()?
        .get("session")?
        .as_str()
        .map(str::to_string)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_message_keeps_its_id_and_garbage_is_none() {
        let m = Message {
            from: "A1".into(),
            to: Some("A2".into()),
            kind: "go".into(),
            data: serde_json::json!({"n": [1, 2.5, null]}),
            time: 7,
        };
        let bytes = encode_message(&m, "s-1").unwrap();
        assert_eq!(decode_message(&bytes), Some((m, Some("s-1".into()))));
        assert_eq!(decode_message(b"{\"from\":1}"), None);
        assert_eq!(decode_message(b""), None);
    }

    #[test]
    fn an_empty_presence_says_offline_and_a_beat_names_its_session() {
        let p = decode_presence("B", b"").unwrap();
        assert_eq!((p.robot.as_str(), p.online), ("B", false));
        assert_eq!(decode_presence("B", b"[]"), None);
        assert_eq!(beat_session(&encode_beat("B", "abc")).as_deref(), Some("abc"));
        assert_eq!(beat_session(b"{\"session\": 3}"), None);
        let r = Roster {
            robots: vec!["A".into()],
            hold_ms: Some(5),
        };
        assert_eq!(decode_roster(&encode_roster(&r)), Some(r));
    }
}
