//! Position reports: what a robot tells the others about where it is (the
//! seed paper: "each robot will send its position at constant intervals of
//! time and at landmark points"), and the periodic report of
//! `--report-every`.

use indexmap::IndexMap;

use super::error::{RtError, RtResult};
use super::value::{Key, Value};
use super::Interp;
use crate::net::convert::to_json;
use crate::net::wire::Message;
use crate::source::Span;

impl Interp {
    /// The data of a `position` message: the landmark (or nil), the robot,
    /// and the pose of a mobile robot or the servo positions of an arm.
    pub fn position_report(&self, landmark: Value) -> Value {
        let mut m = IndexMap::new();
        m.insert(Key::str("landmark"), landmark);
        if let Some(p) = self.robot.pose() {
            m.insert(Key::str("x"), Value::Float((p.x * 1000.0).round() / 1000.0));
            m.insert(Key::str("y"), Value::Float((p.y * 1000.0).round() / 1000.0));
        } else if let Some(pod) = self.robot.pod() {
            m.insert(
                Key::str("servos"),
                Value::list(pod.servos.iter().map(|s| Value::Int(s.pos)).collect()),
            );
        }
        if let Some(net) = &self.net {
            m.insert(Key::str("robot"), Value::str(net.name()));
        }
        Value::map(m)
    }

    /// Broadcasts the periodic position report when one is due
    /// (`--report-every`); the landmark is the one the robot stands on.
    pub(crate) fn report_position_if_due(&mut self, span: Span) -> RtResult<()> {
        let now = self.robot.now_ms();
        let due = self
            .net
            .as_mut()
            .is_some_and(|n| n.link.connected() && n.report_due(now));
        if !due {
            return Ok(());
        }
        let here = match (self.robot.world(), self.robot.pose()) {
            (Some(w), Some(p)) => w.at(p.x, p.y).map(|l| Value::str(&l.name)).unwrap_or(Value::Nil),
            _ => Value::Nil,
        };
        let data = to_json(&self.position_report(here)).map_err(|m| Box::new(RtError::new(m, span)))?;
        let Some(net) = self.net.as_mut() else {
            return Ok(());
        };
        let msg = Message {
            from: net.name().to_string(),
            to: None,
            kind: "position".to_string(),
            data,
            time: now,
        };
        net.link.send(msg).map_err(|m| Box::new(RtError::new(m, span)))
    }
}
