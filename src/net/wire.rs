//! The hub's wire format: every frame is a 4-byte big-endian length and
//! that many bytes of JSON (a [`Frame`]). Frames are capped at
//! [`MAX_FRAME`] bytes; a bigger length, or bytes that are not a frame,
//! end the connection with an error.
//!
//! Msg frames are read in one pass by `net::msg_frame` (the same result as
//! serde's reading of [`Frame`], faster).

use serde::{Deserialize, Serialize};

use crate::net::msg_frame;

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
        /// A secret of the robot's own making, the same in every hello of
        /// one run: it takes the name back after a lost connection.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        resume: Option<String>,
        /// Whether to send this client the others' broadcast `position`
        /// reports (absent: yes). A robot says no until it first waits for
        /// a message, then sends [`Frame::Reports`].
        #[serde(default, skip_serializing_if = "Option::is_none")]
        reports: Option<bool>,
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
    /// closes the connection. A robot acts on the `code`; the `reason` is
    /// for people. A hub that sends no code (an older one) refused for a
    /// reason the robot does not know ([`Refusal::Other`]).
    Refused {
        #[serde(default)]
        code: Refusal,
        reason: String,
    },
    /// A message, either way.
    Msg(Message),
    /// A message that must arrive (everything but periodic reports):
    /// robot → hub numbered `n` within the sender's `session`, kept by the
    /// sender until the hub's [`Frame::Ack`] and sent again after a lost
    /// connection; the hub routes a number once, and passes the frame on
    /// (its `from` set), so a receiver drops a copy too.
    Tracked { session: String, n: u64, msg: Message },
    /// Hub → robot: the tracked messages of `session` up to `n` are routed.
    Ack { session: String, n: u64 },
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
        /// The session number of the connection it is about (growing):
        /// a "left" older than the robot's last "joined" is stale.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        session: Option<u64>,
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
    /// Hub → robot: something was wrong; the hub closes the connection
    /// after every error it sends now. A robot acts on the `code`; the
    /// `reason` is for people. A hub that sends no code (an older one,
    /// which also said so of a message to a robot that was not there and
    /// kept the connection) reads as [`Fault::Other`].
    Error {
        #[serde(default)]
        code: Fault,
        reason: String,
    },
    /// Robot → hub: leaving.
    Bye,
    /// Robot → hub: send me the others' broadcast `position` reports from
    /// now on (it waits for messages now).
    Reports,
}

/// Encodes a frame with its length prefix, ready for one write.
pub fn encode(frame: &Frame) -> Result<Vec<u8>, String> {
    // The body is written after room for its prefix (no second copy).
    let mut out = Vec::with_capacity(128);
    out.extend_from_slice(&[0; 4]);
    serde_json::to_writer(&mut out, frame).map_err(|e| format!("cannot encode a frame: {e}"))?;
    let n = out.len() - 4;
    if n > MAX_FRAME {
        return Err(format!(
            "the message is {n} bytes; the limit is {MAX_FRAME} bytes"
        ));
    }
    if let Some(prefix) = out.get_mut(..4) {
        prefix.copy_from_slice(&(n as u32).to_be_bytes());
    }
    Ok(out)
}

/// Why a hub refused a robot's hello ([`Frame::Refused`]'s `code`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Refusal {
    /// The token (or the robot's own secret) is wrong.
    BadToken,
    /// The name is not a robot name (1 to 64 letters, digits, `_`, `-`).
    BadName,
    /// Another robot has the name.
    Taken,
    /// The name is kept for a robot whose connection was lost.
    Reserved,
    /// The hub has as many robots as it takes.
    Full,
    /// Anything else: what a hub that sends no code, or a code this robot
    /// does not know, means.
    #[default]
    #[serde(other)]
    Other,
}

impl Refusal {
    /// Whether trying again cannot help: the hub will refuse the same
    /// hello for the same reason (the others may clear: a name is freed,
    /// a reservation runs out, a robot leaves a full hub).
    pub fn is_final(self) -> bool {
        matches!(self, Refusal::BadToken | Refusal::BadName)
    }
}

/// What a hub's [`Frame::Error`] is about (its `code`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Fault {
    /// The first frame was not a hello, or none came in time.
    NoHello,
    /// Too many connections had not said hello: this one was dropped.
    Crowded,
    /// A frame could not be read (over the size limit, not a frame, or the
    /// connection failed under it).
    BadFrame,
    /// A frame a robot does not send (a `welcome`, say).
    Unexpected,
    /// Nothing came from the robot for the hub's silence limit.
    Silent,
    /// The robot does not read its messages: its queue on the hub is full.
    NotReading,
    /// Anything else: what a hub that sends no code, or a code this robot
    /// does not know, means.
    #[default]
    #[serde(other)]
    Other,
}

impl Fault {
    /// Whether the hub hangs up after saying so: every code it sends now.
    /// An error of no code it knows (an older hub's, or a newer hub's) is
    /// not taken to end the connection: if the hub does hang up, reading
    /// finds out.
    pub fn ends_connection(self) -> bool {
        !matches!(self, Fault::Other)
    }
}

/// Why a frame could not be read.
#[derive(Debug, thiserror::Error)]
pub enum WireError {
    /// The connection failed under it (a read timeout is one:
    /// [`timed_out`](WireError::timed_out)).
    #[error("{0}")]
    Io(#[from] std::io::Error),
    /// Its length prefix is over [`MAX_FRAME`].
    #[error("frame of {0} bytes is over the limit of {MAX_FRAME}")]
    TooLarge(usize),
    /// Its body is not a frame.
    #[error("not a valid frame: {0}")]
    Invalid(String),
}

impl WireError {
    /// Whether the read ended because nothing came in time.
    pub fn timed_out(&self) -> bool {
        matches!(self, WireError::Io(e) if matches!(
            e.kind(),
            std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
        ))
    }
}

/// Checks a length prefix.
pub fn frame_len(prefix: [u8; 4]) -> Result<usize, WireError> {
    let n = u32::from_be_bytes(prefix) as usize;
    if n > MAX_FRAME {
        return Err(WireError::TooLarge(n));
    }
    Ok(n)
}

pub fn decode(body: &[u8]) -> Result<Frame, WireError> {
    if let Some(m) = msg_frame::read::<String, serde_json::Value>(body) {
        return Ok(Frame::Msg(Message {
            from: m.from,
            to: m.to,
            kind: m.kind,
            data: m.data,
            time: m.time,
        }));
    }
    // A tracked frame is a plain struct: read in one pass too.
    if let Ok(t) = serde_json::from_slice::<TrackedFrame>(body) {
        if t.kind == "tracked" {
            return Ok(Frame::Tracked {
                session: t.session,
                n: t.n,
                msg: t.msg,
            });
        }
    }
    decode_buffered(body)
}

/// A tracked frame's fields, read without the enum's buffering.
#[derive(Deserialize)]
struct TrackedFrame {
    #[serde(rename = "type")]
    kind: String,
    session: String,
    n: u64,
    msg: Message,
}

/// Decodes any frame the way serde reads [`Frame`] (buffered).
fn decode_buffered(body: &[u8]) -> Result<Frame, WireError> {
    serde_json::from_slice(body).map_err(|e| WireError::Invalid(e.to_string()))
}

/// Reads one frame from a blocking reader. `Ok(None)` at a clean end of
/// stream.
pub fn read_frame(r: &mut impl std::io::Read) -> Result<Option<Frame>, WireError> {
    let mut prefix = [0u8; 4];
    match r.read_exact(&mut prefix) {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => return Ok(None),
        Err(e) => return Err(e.into()),
    }
    let n = frame_len(prefix)?;
    let mut body = vec![0u8; n];
    r.read_exact(&mut body)?;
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
    fn a_refusal_carries_its_code_and_old_or_unknown_codes_read_as_other() {
        let f = Frame::Refused {
            code: Refusal::BadToken,
            reason: "bad token".into(),
        };
        let bytes = encode(&f).unwrap();
        let body = std::str::from_utf8(&bytes[4..]).unwrap();
        assert!(body.contains(r#""code":"bad_token""#), "{body}");
        assert_eq!(decode(&bytes[4..]).unwrap(), f);
        // An older hub sends no code; a newer one may send a code this
        // robot does not know: both still read, as `Other`.
        for body in [
            r#"{"type":"refused","reason":"bad token"}"#,
            r#"{"type":"refused","code":"too_early","reason":"come back later"}"#,
        ] {
            match decode(body.as_bytes()) {
                Ok(Frame::Refused { code, .. }) => assert_eq!(code, Refusal::Other, "{body}"),
                other => panic!("{body}: {other:?}"),
            }
        }
    }

    #[test]
    fn an_error_carries_its_code_and_old_or_unknown_codes_read_as_other() {
        for code in [
            Fault::NoHello,
            Fault::Crowded,
            Fault::BadFrame,
            Fault::Unexpected,
            Fault::Silent,
            Fault::NotReading,
            Fault::Other,
        ] {
            let f = Frame::Error {
                code,
                reason: "why".into(),
            };
            let bytes = encode(&f).unwrap();
            assert_eq!(decode(&bytes[4..]).unwrap(), f);
        }
        let bytes = encode(&Frame::Error {
            code: Fault::NotReading,
            reason: "it does not read its messages".into(),
        })
        .unwrap();
        let body = std::str::from_utf8(&bytes[4..]).unwrap();
        assert!(body.contains(r#""code":"not_reading""#), "{body}");
        // An older hub sends no code (and said "no robot named …" so); a
        // newer one may send a code this robot does not know.
        for body in [
            r#"{"type":"error","reason":"no robot named A9 is connected"}"#,
            r#"{"type":"error","code":"too_loud","reason":"hush"}"#,
        ] {
            match decode(body.as_bytes()) {
                Ok(Frame::Error { code, .. }) => assert_eq!(code, Fault::Other, "{body}"),
                other => panic!("{body}: {other:?}"),
            }
        }
    }

    #[test]
    fn every_error_code_but_other_ends_the_connection() {
        for code in [
            Fault::NoHello,
            Fault::Crowded,
            Fault::BadFrame,
            Fault::Unexpected,
            Fault::Silent,
            Fault::NotReading,
        ] {
            assert!(code.ends_connection(), "{code:?}");
        }
        assert!(!Fault::Other.ends_connection());
    }

    #[test]
    fn only_a_refusal_that_cannot_change_is_final() {
        assert!(Refusal::BadToken.is_final());
        assert!(Refusal::BadName.is_final());
        for code in [Refusal::Taken, Refusal::Reserved, Refusal::Full, Refusal::Other] {
            assert!(!code.is_final(), "{code:?}");
        }
    }

    #[test]
    fn a_read_that_timed_out_is_told_by_its_kind_not_its_text() {
        struct Silent(std::io::ErrorKind);
        impl std::io::Read for Silent {
            fn read(&mut self, _: &mut [u8]) -> std::io::Result<usize> {
                Err(self.0.into())
            }
        }
        for kind in [std::io::ErrorKind::WouldBlock, std::io::ErrorKind::TimedOut] {
            assert!(
                read_frame(&mut Silent(kind)).is_err_and(|e| e.timed_out()),
                "{kind:?}"
            );
        }
        let reset = read_frame(&mut Silent(std::io::ErrorKind::ConnectionReset));
        assert!(reset.is_err_and(|e| !e.timed_out()));
        assert!(!WireError::TooLarge(MAX_FRAME + 1).timed_out());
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

    /// What the one-pass reader makes of `body` agrees with serde's
    /// buffered reading of a [`Frame`]: whenever it accepts a frame, the
    /// buffered reader accepts it too, as the same message, and the
    /// routing head reads the same sender, receiver and kind.
    fn agrees(body: &[u8]) -> bool {
        let fast = msg_frame::read::<String, serde_json::Value>(body);
        let head = msg_frame::head(body);
        assert_eq!(
            fast.is_some(),
            head.is_some(),
            "{}",
            String::from_utf8_lossy(body)
        );
        let (Some(m), Some(h)) = (fast, head) else {
            return false;
        };
        assert_eq!(
            (
                h.from.0.as_ref(),
                h.to.as_ref().map(|t| t.0.as_ref()),
                h.kind.0.as_ref(),
                h.time
            ),
            (m.from.as_str(), m.to.as_deref(), m.kind.as_str(), m.time)
        );
        let m = Message {
            from: m.from,
            to: m.to,
            kind: m.kind,
            data: m.data,
            time: m.time,
        };
        assert_eq!(
            decode_buffered(body).ok(),
            Some(Frame::Msg(m)),
            "{}",
            String::from_utf8_lossy(body)
        );
        true
    }

    #[test]
    fn one_pass_reading_of_msg_frames_agrees_with_serde() {
        let plain = encode(&Frame::Msg(Message {
            from: "A1".into(),
            to: Some("A2".into()),
            kind: "ready".into(),
            data: serde_json::json!({"n": 1, "list": [1.5, -2, "é", null, true], "deep": {"x": {}}}),
            time: 42,
        }))
        .unwrap();
        assert!(agrees(&plain[4..]), "an ordinary msg frame takes the fast path");
        let accepted: &[&str] = &[
            r#"{"type":"msg","from":"A","kind":"k"}"#,
            r#" {"kind":"k","from":"A","to":null,"type":"msg","x":[1,{"y":2}]} "#,
            r#"{"type":"m\u0073g","fr\u006fm":"A\n","to":"B\u00e9","kind":"k","data":1e300,"time":-5}"#,
            r#"{"type":"msg","from":"A","kind":"k","data":18446744073709551615,"time":9223372036854775807}"#,
            r#"{"type":"msg","from":"A","kind":"k","data":{"a":1,"a":2},"name":7}"#,
        ];
        for body in accepted {
            assert!(agrees(body.as_bytes()), "{body}");
        }
        // Left to the buffered reader (which accepts some and refuses most).
        let declined: &[&[u8]] = &[
            br#"["msg","A","B","k",null,0]"#,
            br#"{"type":"hello","name":"A"}"#,
            br#"{"type":{"msg":null},"from":"A","kind":"k"}"#,
            br#"{"type":"msg","type":"msg","from":"A","kind":"k"}"#,
            br#"{"type":"msg","from":"A","from":"B","kind":"k"}"#,
            br#"{"type":"msg","from":"A","kind":"k","time":1.0}"#,
            br#"{"type":"msg","from":"A","kind":"k","time":9223372036854775808}"#,
            br#"{"type":"msg","from":"A","kind":"k","x":1e400}"#,
            br#"{"type":"msg","from":"A","kind":"k","x":"\ud800"}"#,
            b"{\"type\":\"msg\",\"from\":\"A\",\"kind\":\"k\",\"x\":\"\xff\"}",
            br#"{"type":"msg","from":"A","kind":"k"} x"#,
            br#"{"type":"msg","from":"A"}"#,
            br#"{"from":"A","kind":"k"}"#,
            br#"{"type":"msg","from":5,"kind":"k"}"#,
        ];
        for body in declined {
            assert!(!agrees(body), "{}", String::from_utf8_lossy(body));
        }
        // From the sixth on, the buffered reader refuses them too.
        for body in &declined[5..] {
            assert!(
                decode_buffered(body).is_err(),
                "{}",
                String::from_utf8_lossy(body)
            );
        }
    }

    use proptest::prelude::*;

    const PIECES: &[&str] = &[
        "\"msg\"",
        "\"hello\"",
        "\"A\"",
        "\"B\\u0041\"",
        "null",
        "0",
        "-1",
        "1.5",
        "1e400",
        "18446744073709551615",
        "9223372036854775808",
        "-9223372036854775809",
        "{\"n\":1}",
        "[1,[2,{}]]",
        "\"\\ud800\"",
        "\"\\ud83d\\ude00\"",
        "true",
        "{\"msg\":null}",
        "\"\u{e9}\"",
        "\"\\q\"",
        "[",
        "}",
        "{\"a\":1e400}",
        "1.0",
        "\"\\u00\"",
        "01",
    ];
    const KEYS: &[&str] = &[
        "\"type\"",
        "\"from\"",
        "\"to\"",
        "\"kind\"",
        "\"data\"",
        "\"time\"",
        "\"name\"",
        "\"x\"",
        "\"fr\\u006fm\"",
        "\"typ\"",
        "1",
    ];

    /// Objects made of msg-like keys and awkward values: the one-pass
    /// reader never accepts what serde refuses, nor reads it otherwise;
    /// and it does take many of them (the test would not notice a reader
    /// that declines everything otherwise).
    #[test]
    fn one_pass_reading_agrees_on_msg_like_objects() {
        use rand::RngExt as _;
        use rand_chacha::rand_core::SeedableRng;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(13);
        let tails = ["", " ", "x", ",", "}"];
        let (mut taken, mut left) = (0, 0);
        for _ in 0..20_000 {
            let mut parts: Vec<String> = (0..rng.random_range(0..6))
                .map(|_| {
                    let k = KEYS[rng.random_range(0..KEYS.len())];
                    let v = PIECES[rng.random_range(0..PIECES.len())];
                    format!("{k}:{v}")
                })
                .collect();
            if rng.random_range(0..4) > 0 {
                parts.insert(rng.random_range(0..=parts.len()), "\"type\":\"msg\"".into());
                parts.insert(rng.random_range(0..=parts.len()), "\"from\":\"A\"".into());
                parts.insert(rng.random_range(0..=parts.len()), "\"kind\":\"k\"".into());
            }
            let tail = if rng.random_range(0..4) == 0 {
                tails[rng.random_range(0..tails.len())]
            } else {
                ""
            };
            let body = format!("{{{}}}{tail}", parts.join(","));
            if agrees(body.as_bytes()) {
                taken += 1;
            } else {
                left += 1;
            }
        }
        assert!(taken > 2000 && left > 2000, "taken {taken}, left {left}");
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(3000))]

        /// A real msg frame with bytes changed, inserted or cut.
        #[test]
        fn one_pass_reading_agrees_on_damaged_frames(
            edits in prop::collection::vec((any::<prop::sample::Index>(), any::<u8>(), 0..3u8), 1..4),
        ) {
            let mut body = encode(&Frame::Msg(Message {
                from: "A1".into(),
                to: Some("A2".into()),
                kind: "ready".into(),
                data: serde_json::json!({"n": 12, "s": "x\u{e9}y", "l": [1.25, null]}),
                time: 42,
            }))
            .unwrap()[4..]
                .to_vec();
            for (at, byte, op) in edits {
                let i = at.index(body.len());
                match op {
                    0 => body[i] = byte,
                    1 => body.insert(i, byte),
                    _ => {
                        body.remove(i);
                    }
                }
                if body.is_empty() {
                    break;
                }
            }
            agrees(&body);
        }
    }
}
