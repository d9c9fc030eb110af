//! The robot scope: each servo (`servo 1`, its position; expanded, its
//! target, speed and properties), the digital outputs, the sensors, the
//! arena pose when there is an arena, robot time, and the inbox when the
//! program talks to other robots. Read from the target at the moment the
//! program stopped: a command runs to its end before the next statement,
//! so a stopped program's servos are where their last command sent them.

use crate::robot::pod::PROP_NAMES;
use crate::value::Value;

use super::inspect::{Node, Stop, Var};

fn plain(name: impl Into<String>, value: impl Into<String>, type_name: &str) -> Var {
    Var {
        name: name.into(),
        value: value.into(),
        type_name: type_name.to_string(),
        reference: 0,
    }
}

fn with_parts(stop: &mut Stop<'_, '_>, name: impl Into<String>, value: String, node: Node) -> Var {
    let reference = stop.session.handles.add(node);
    Var {
        name: name.into(),
        value,
        type_name: "robot".to_string(),
        reference,
    }
}

/// How many servos, digital outputs and sensors the robot has.
fn counts(stop: &mut Stop<'_, '_>) -> (usize, usize, usize) {
    let fallback = (
        stop.session.pod.servos.len(),
        stop.session.pod.digouts,
        stop.session.pod.sensors,
    );
    match stop.paused.host().robot.pod() {
        Some(p) => (p.servos.len(), p.digouts.len(), p.config.sensors),
        None => fallback,
    }
}

fn on_off(b: bool) -> &'static str {
    if b {
        "on"
    } else {
        "off"
    }
}

/// The robot scope's variables.
pub(super) fn robot(stop: &mut Stop<'_, '_>) -> Vec<Var> {
    let (servos, digouts, sensors) = counts(stop);
    let mut out = Vec::new();
    for n in 1..=servos as i64 {
        let pos = match stop.paused.host().robot.pos(n) {
            Ok(p) => p.to_string(),
            Err(e) => format!("({e})"),
        };
        out.push(with_parts(stop, format!("servo {n}"), pos, Node::Servo(n)));
    }
    let outs: Option<Vec<bool>> = stop.paused.host().robot.pod().map(|p| p.digouts.clone());
    if let Some(outs) = outs.filter(|_| digouts > 0) {
        let text = outs.iter().map(|b| on_off(*b)).collect::<Vec<_>>().join(", ");
        out.push(with_parts(
            stop,
            "digital outputs",
            format!("[{text}]"),
            Node::Digouts,
        ));
    }
    if sensors > 0 {
        let values = read_sensors(stop, sensors);
        out.push(with_parts(
            stop,
            "sensors",
            format!("[{}]", values.join(", ")),
            Node::Sensors,
        ));
    }
    let pose = stop.paused.host().robot.pose();
    if let Some(p) = pose {
        let text = format!("x {:.1}, y {:.1}, heading {:.1}", p.x, p.y, p.heading);
        out.push(with_parts(stop, "arena pose", text, Node::Pose));
    }
    let now = stop.paused.host().robot.now_ms();
    out.push(plain("robot time", format!("{now} ms"), "int"));
    if let Some(n) = inbox_len(stop) {
        let text = format!("{n} message{}", if n == 1 { "" } else { "s" });
        out.push(with_parts(stop, "inbox", text, Node::Inbox));
    }
    out
}

fn read_sensors(stop: &mut Stop<'_, '_>, n: usize) -> Vec<String> {
    (1..=n as i64)
        .map(|i| match stop.paused.host().robot.sensor(i) {
            Ok(v) => v.to_string(),
            Err(_) => "?".to_string(),
        })
        .collect()
}

/// One servo: position, target, speed, properties.
pub(super) fn servo(stop: &mut Stop<'_, '_>, n: i64) -> Vec<Var> {
    let robot = &mut stop.paused.host().robot;
    let mut out = Vec::new();
    let pos = robot.pos(n);
    let text = |r: &Result<i64, crate::stop::Stop>| match r {
        Ok(v) => v.to_string(),
        Err(e) => format!("({e})"),
    };
    out.push(plain("position", text(&pos), "int"));
    out.push(plain("target", text(&pos), "int"));
    out.push(plain("speed", text(&robot.prop(n, "maxspd")), "int"));
    for name in PROP_NAMES.iter().filter(|p| !matches!(**p, "pos" | "absi")) {
        out.push(plain(*name, text(&robot.prop(n, name)), "int"));
    }
    out
}

pub(super) fn digouts(stop: &mut Stop<'_, '_>) -> Vec<Var> {
    let outs: Vec<bool> = stop
        .paused
        .host()
        .robot
        .pod()
        .map(|p| p.digouts.clone())
        .unwrap_or_default();
    outs.iter()
        .enumerate()
        .map(|(i, b)| plain(format!("dout {}", i + 1), on_off(*b), "bool"))
        .collect()
}

pub(super) fn sensors(stop: &mut Stop<'_, '_>) -> Vec<Var> {
    let (_, _, n) = counts(stop);
    read_sensors(stop, n)
        .into_iter()
        .enumerate()
        .map(|(i, v)| plain(format!("sensor {}", i + 1), v, "int"))
        .collect()
}

pub(super) fn pose(stop: &mut Stop<'_, '_>) -> Vec<Var> {
    match stop.paused.host().robot.pose() {
        Some(p) => vec![
            plain("x", format!("{:.1}", p.x), "float"),
            plain("y", format!("{:.1}", p.y), "float"),
            plain("heading", format!("{:.1}", p.heading), "float"),
        ],
        None => Vec::new(),
    }
}

/// How many messages wait to be taken, after taking in what the link has
/// received (without waiting: the program takes them from the same queue).
fn inbox_len(stop: &mut Stop<'_, '_>) -> Option<usize> {
    let st = crate::stdlib::msg::st(stop.paused.host());
    let net = st.net.as_mut()?;
    for _ in 0..1000 {
        match net.link.recv(0) {
            Ok(std::task::Poll::Ready((Some(m), _))) => net.pending.push_back(m),
            _ => break,
        }
    }
    Some(net.pending.len())
}

/// The messages received and not taken yet, oldest first, each as
/// `KIND from SENDER: DATA` (the data as `print` shows it in a list).
pub(super) fn messages(stop: &mut Stop<'_, '_>) -> Vec<String> {
    let st = crate::stdlib::msg::st(stop.paused.host());
    let Some(net) = st.net.as_ref() else {
        return Vec::new();
    };
    net.pending
        .iter()
        .map(|m| {
            let data = super::inspect::shown(&crate::stdlib::json::from_json(&m.data));
            format!("{} from {}: {data}", m.kind, m.from)
        })
        .collect()
}

/// The inbox's variables: its messages, oldest first.
pub(super) fn inbox(stop: &mut Stop<'_, '_>) -> Vec<Var> {
    messages(stop)
        .into_iter()
        .enumerate()
        .map(|(i, text)| {
            let mut var = stop.var(format!("[{i}]"), &Value::str(&text));
            var.type_name = "message".to_string();
            var
        })
        .collect()
}
