//! Which robots are busy with a task, as a link sees it: a `task_start`
//! for a robot (its own, or one `start()` sent for it) makes it busy with
//! that task until it sends `task_complete` or `task_failure`. Links feed
//! it every message they send and every one that arrives, as it arrives
//! (whether or not the program has read it yet), so `start()` can wait
//! for a busy robot.
//!
//! Uses `net::wire` only.

use std::collections::HashMap;
use std::sync::Mutex;

use crate::net::wire::Message;

/// A task a robot is busy with: its id and type, as the `task_start` gave.
#[derive(Clone, Debug, PartialEq)]
pub struct Busy {
    pub id: serde_json::Value,
    pub kind: serde_json::Value,
}

#[derive(Default)]
pub struct TaskBoard {
    busy: Mutex<HashMap<String, Busy>>,
}

impl TaskBoard {
    /// Notes what a message says about tasks.
    pub fn note(&self, m: &Message) {
        let robot = m
            .data
            .get("robot")
            .and_then(|r| r.as_str())
            .unwrap_or(&m.from)
            .to_string();
        let mut busy = crate::sync::lock(&self.busy);
        match m.kind.as_str() {
            "task_start" => {
                busy.insert(
                    robot,
                    Busy {
                        id: m.data.get("id").cloned().unwrap_or_default(),
                        kind: m.data.get("type").cloned().unwrap_or_default(),
                    },
                );
            }
            "task_complete" | "task_failure" => {
                busy.remove(&m.from);
            }
            _ => {}
        }
    }

    /// Forgets a robot (it left).
    pub fn gone(&self, robot: &str) {
        crate::sync::lock(&self.busy).remove(robot);
    }

    /// The task `robot` is busy with, if any.
    pub fn busy(&self, robot: &str) -> Option<Busy> {
        crate::sync::lock(&self.busy).get(robot).cloned()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn m(from: &str, kind: &str, data: serde_json::Value) -> Message {
        Message {
            from: from.into(),
            to: None,
            kind: kind.into(),
            data,
            time: 0,
        }
    }

    #[test]
    fn a_started_task_keeps_its_robot_busy_until_it_ends() {
        let b = TaskBoard::default();
        b.note(&m(
            "A",
            "task_start",
            serde_json::json!({"id": 3, "type": "mix", "robot": "B"}),
        ));
        assert_eq!(b.busy("B").map(|t| t.id), Some(serde_json::json!(3)));
        b.note(&m(
            "B",
            "task_start",
            serde_json::json!({"id": 3, "type": "mix", "robot": "B"}),
        ));
        b.note(&m(
            "C",
            "task_complete",
            serde_json::json!({"id": 3, "robot": "C"}),
        ));
        assert!(b.busy("B").is_some(), "only B ends B's task");
        b.note(&m(
            "B",
            "task_complete",
            serde_json::json!({"id": 3, "robot": "B"}),
        ));
        assert!(b.busy("B").is_none());
    }
}
