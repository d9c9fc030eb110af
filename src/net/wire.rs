//! The hub's wire format: every frame is a 4-byte big-endian length and
//! that many bytes of JSON (a [`Frame`]). Frames are capped at
//! [`MAX_FRAME`] bytes; a bigger length, or bytes that are not a frame,
//! end the connection with an error.

use serde::{Deserialize, Serialize};

/// Largest frame payload, in bytes.
pub const MAX_FRAME: usize = 64 * 1024;

/// One message between robots.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Message {
    pub from: String,
    /// `None`: a broadcast to every other robot.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub to: Option<String>,
    pub kind: String,
    #[serde(default)]
    pub data: serde_json::Value,
    /// The sender's robot time when it sent the message, ms.
    #[serde(default)]
    pub time: i64,
}

/// Everything that travels between a robot and the hub.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Frame {
    /// Robot → hub, first frame: register under `name`.
    Hello {
        name: String,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        token: Option<String>,
    },
    /// Hub → robot: registered; the robots connected now, and the robots
    /// the hub was told to expect (messages to those wait for them).
    Welcome {
        name: String,
        robots: Vec<String>,
        #[serde(default, skip_serializing_if = "Vec::is_empty")]
        declared: Vec<String>,
    },
    /// Hub → robot: registration refused (name taken, bad token); the hub
    /// closes the connection.
    Refused { reason: String },
    /// A message, either way.
    Msg(Message),
    /// Robot → hub: the tasks this robot offers (option → valid selections,
    /// `null` for any), for `start()`.
    Offer {
        tasks: serde_json::Map<String, serde_json::Value>,
    },
    /// Robot → hub: what does `robot` offer? Hub → robot: the answer
    /// (`connected` false when no such robot is connected).
    Query { robot: String },
    Directory {
        robot: String,
        connected: bool,
        #[serde(default)]
        tasks: serde_json::Map<String, serde_json::Value>,
    },
    /// Hub → robots: a robot joined or left (`reason`: why it left, when
    /// it did not say goodbye).
    Presence {
        robot: String,
        joined: bool,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        reason: Option<String>,
    },
    /// Hub → robot: a message this robot sent could not be delivered (its
    /// receiver did not join in time); the connection stays up.
    Undelivered {
        to: String,
        kind: String,
        reason: String,
    },
    /// Either way, about once a second: "still here".
    Heartbeat,
    /// Hub → robot: something was wrong with what the robot sent; the hub
    /// closes the connection after a protocol error.
    Error { reason: String },
    /// Robot → hub: leaving.
    Bye,
}

/// Encodes a frame with its length prefix, ready for one write.
pub fn encode(frame: &Frame) -> Result<Vec<u8>, String> {
    let body = serde_json::to_vec(frame).map_err(|e| format!("cannot encode a frame: {e}"))?;
    if body.len() > MAX_FRAME {
        return Err(format!(
            "the message is {} bytes; the limit is {MAX_FRAME} bytes",
            body.len()
        ));
    }
    let mut out = Vec::with_capacity(4 + body.len());
    out.extend_from_slice(&(body.len() as u32).to_be_bytes());
    out.extend_from_slice(&body);
    Ok(out)
}

/// Checks a length prefix.
pub fn frame_len(prefix: [u8; 4]) -> Result<usize, String> {
    let n = u32::from_be_bytes(prefix) as usize;
    if n > MAX_FRAME {
        return Err(format!("frame of {n} bytes is over the limit of {MAX_FRAME}"));
    }
    Ok(n)
}

pub fn decode(body: &[u8]) -> Result<Frame, String> {
    serde_json::from_slice(body).map_err(|e| format!("not a valid frame: {e}"))
}

/// Reads one frame from a blocking reader. `Ok(None)` at a clean end of
/// stream.
pub fn read_frame(r: &mut impl std::io::Read) -> Result<Option<Frame>, String> {
    let mut prefix = [0u8; 4];
    match r.read_exact(&mut prefix) {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => return Ok(None),
        Err(e) => return Err(e.to_string()),
    }
    let n = frame_len(prefix)?;
    let mut body = vec![0u8; n];
    r.read_exact(&mut body).map_err(|e| e.to_string())?;
    decode(&body).map(Some)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip() {
        let f = Frame::Msg(Message {
            from: "A1".into(),
            to: Some("A2".into()),
            kind: "ready".into(),
            data: serde_json::json!({"n": 1}),
            time: 42,
        });
        let bytes = encode(&f).unwrap();
        let mut r = &bytes[..];
        assert_eq!(read_frame(&mut r).unwrap(), Some(f));
    }

    #[test]
    fn rejects_oversized_and_garbage() {
        assert!(frame_len((MAX_FRAME as u32 + 1).to_be_bytes()).is_err());
        assert!(decode(b"{not json").is_err());
        assert!(decode(br#"{"type":"launch_missiles"}"#).is_err());
        let big = Frame::Msg(Message {
            from: "A".into(),
            to: None,
            kind: "k".into(),
            data: serde_json::Value::String("x".repeat(MAX_FRAME)),
            time: 0,
        });
        assert!(encode(&big).is_err());
    }
}
