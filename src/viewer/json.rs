//! The JSON of a servo sample, written straight into a reused buffer (no
//! serde per sample: a recording holds 20 of them a second of robot time
//! for every moving servo). A sample along a motion is lean (`servo`,
//! `pos`, `target`, `speed`, `moving`: what the schema requires); the
//! sample where a command starts or a motion ends carries the servo's
//! whole state, and the command and the property it changed.

use crate::robot::observe::ServoSample;

/// Writes `s` as one JSON object into `buf` (cleared first).
pub fn servo(buf: &mut Vec<u8>, s: &ServoSample) {
    buf.clear();
    let mut n = itoa::Buffer::new();
    let mut int = |buf: &mut Vec<u8>, key: &[u8], v: i64| {
        buf.extend_from_slice(key);
        buf.extend_from_slice(n.format(v).as_bytes());
    };
    int(buf, b"{\"servo\":", i64::try_from(s.servo).unwrap_or(i64::MAX));
    int(buf, b",\"pos\":", s.pos);
    int(buf, b",\"target\":", s.target);
    int(buf, b",\"speed\":", s.speed);
    let full = s.command.is_some() || s.changed.is_some() || !s.moving;
    if full {
        int(buf, b",\"accel\":", s.accel);
        int(buf, b",\"decel\":", s.decel);
        int(buf, b",\"minpos\":", s.minpos);
        int(buf, b",\"maxpos\":", s.maxpos);
        int(buf, b",\"power\":", s.power);
        buf.extend_from_slice(if s.invert {
            b",\"invert\":true"
        } else {
            b",\"invert\":false"
        });
    }
    buf.extend_from_slice(if s.moving {
        b",\"moving\":true"
    } else {
        b",\"moving\":false"
    });
    if let Some(changed) = s.changed {
        string(buf, b",\"changed\":", changed);
    }
    if let Some(command) = &s.command {
        string(buf, b",\"command\":", command);
    }
    buf.push(b'}');
}

/// `key` and `text` as a JSON string (serde's escaping: once a command).
fn string(buf: &mut Vec<u8>, key: &[u8], text: &str) {
    buf.extend_from_slice(key);
    if serde_json::to_writer(&mut *buf, text).is_err() {
        buf.extend_from_slice(b"null");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> ServoSample {
        ServoSample {
            servo: 2,
            pos: -500,
            target: 1000,
            speed: 100,
            accel: 10,
            decel: 12,
            minpos: -1400,
            maxpos: 1400,
            power: 100,
            invert: true,
            moving: true,
            changed: None,
            command: None,
        }
    }

    fn json(s: &ServoSample) -> serde_json::Value {
        let mut buf = vec![b'x'];
        servo(&mut buf, s);
        serde_json::from_slice(&buf).unwrap()
    }

    #[test]
    fn a_sample_along_a_motion_is_lean() {
        assert_eq!(
            json(&sample()),
            serde_json::json!({"servo": 2, "pos": -500, "target": 1000, "speed": 100, "moving": true})
        );
    }

    #[test]
    fn a_command_sample_carries_the_whole_state_and_the_escaped_command() {
        let s = ServoSample {
            changed: Some("maxspd"),
            command: Some("move 2 to \"x\"\n".into()),
            ..sample()
        };
        assert_eq!(
            json(&s),
            serde_json::json!({"servo": 2, "pos": -500, "target": 1000, "speed": 100,
                "accel": 10, "decel": 12, "minpos": -1400, "maxpos": 1400, "power": 100,
                "invert": true, "moving": true, "changed": "maxspd",
                "command": "move 2 to \"x\"\n"})
        );
    }

    #[test]
    fn the_end_of_a_motion_carries_the_whole_state() {
        let s = ServoSample {
            pos: 1000,
            moving: false,
            invert: false,
            ..sample()
        };
        let v = json(&s);
        assert_eq!(v["moving"], false);
        assert_eq!(v["invert"], false);
        assert_eq!(v["maxpos"], 1400);
        assert!(v.get("command").is_none());
    }
}
