//! The JSON schemas of rsx's own topics (name, JSON Schema text): what a
//! Foxglove panel or any MCAP reader learns about `/rsx/servo/N`,
//! `/rsx/messages` and `/rsx/qlearn` from the recording itself.

/// `/rsx/servo/N`.
pub const SERVO: (&str, &str) = (
    "rsx.Servo",
    r#"{
  "$schema": "https://json-schema.org/draft/2020-12/schema",
  "title": "rsx.Servo",
  "description": "One servo of the pod at one moment of robot time",
  "type": "object",
  "properties": {
    "servo": {"type": "integer", "description": "servo number, from 1"},
    "pos": {"type": "integer", "description": "position (simulated or reported)"},
    "target": {"type": "integer", "description": "where the servo is going"},
    "speed": {"type": "integer", "description": "maxspd (20 units/s per point)"},
    "accel": {"type": "integer"},
    "decel": {"type": "integer"},
    "minpos": {"type": "integer"},
    "maxpos": {"type": "integer"},
    "power": {"type": "integer", "description": "percent"},
    "invert": {"type": "boolean"},
    "moving": {"type": "boolean"},
    "changed": {"type": "string", "description": "the property a command changed"},
    "command": {"type": "string", "description": "the command that starts here"}
  },
  "required": ["servo", "pos", "target", "speed", "moving"]
}"#,
);

/// `/rsx/messages`.
pub const MESSAGE: (&str, &str) = (
    "rsx.Message",
    r#"{
  "$schema": "https://json-schema.org/draft/2020-12/schema",
  "title": "rsx.Message",
  "description": "A message a robot sent or received through the hub",
  "type": "object",
  "properties": {
    "direction": {"enum": ["sent", "received"]},
    "from": {"type": "string"},
    "to": {"type": ["string", "null"], "description": "null: a broadcast"},
    "kind": {"type": "string"},
    "data": {"description": "the message's data, any JSON"},
    "time": {"type": "integer", "description": "the sender's robot time, ms"}
  },
  "required": ["direction", "from", "to", "kind", "data", "time"]
}"#,
);

/// `/rsx/qlearn`.
pub const TRAINING: (&str, &str) = (
    "rsx.Training",
    r#"{
  "$schema": "https://json-schema.org/draft/2020-12/schema",
  "title": "rsx.Training",
  "description": "Progress of a qlearn.train call",
  "type": "object",
  "properties": {
    "episode": {"type": "integer", "description": "episodes done"},
    "episodes": {"type": "integer", "description": "episodes in all"},
    "steps": {"type": "integer", "description": "moves (Q updates) so far"},
    "episode_steps": {"type": "integer", "description": "moves of the last finished episode"},
    "reward": {"type": "number", "description": "total reward of the last finished episode"}
  },
  "required": ["episode", "episodes", "steps", "episode_steps", "reward"]
}"#,
);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_schema_is_json_naming_its_required_fields() {
        for (name, text) in [SERVO, MESSAGE, TRAINING] {
            let v: serde_json::Value = serde_json::from_str(text).unwrap();
            assert_eq!(v["title"], name);
            for field in v["required"].as_array().unwrap() {
                assert!(
                    v["properties"].get(field.as_str().unwrap()).is_some(),
                    "{name}: {field}"
                );
            }
        }
    }
}
