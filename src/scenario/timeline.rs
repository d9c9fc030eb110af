//! A scenario as a picture: one lane per robot on the robot-time axis, its
//! tasks (from `task_start` to `task_complete` or `task_failure`), its
//! waits for messages, and an arrow for every message between robots.
//! Plain hand-written SVG.

use std::fmt::Write as _;

use crate::scenario::sched::Event;

const LEFT: f64 = 90.0;
const RIGHT: f64 = 30.0;
const TOP: f64 = 50.0;
const LANE: f64 = 64.0;
const WIDTH: f64 = 1100.0;

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A tick step giving about eight ticks over `span` ms.
fn tick_step(span: i64) -> i64 {
    let raw = (span.max(1) as f64 / 8.0).max(1.0);
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    step.max(1.0) as i64
}

struct Task {
    robot: usize,
    id: String,
    kind: String,
    start: i64,
    end: Option<(i64, bool)>,
}

fn field(data: &serde_json::Value, key: &str) -> String {
    match data.get(key) {
        Some(serde_json::Value::String(s)) => s.clone(),
        Some(v) if !v.is_null() => v.to_string(),
        _ => String::new(),
    }
}

pub fn render(events: &[Event], names: &[String], title: &str) -> String {
    let end = events
        .iter()
        .map(|e| match e {
            Event::Line { time, .. } | Event::Sent { time, .. } | Event::Finished { time, .. } => *time,
            Event::Wait { until, .. } => *until,
        })
        .max()
        .unwrap_or(0)
        .max(1);
    let plot = WIDTH - LEFT - RIGHT;
    let x = |t: i64| LEFT + (t as f64 / end as f64) * plot;
    let lane_y = |i: usize| TOP + i as f64 * LANE;
    let height = TOP + names.len() as f64 * LANE + 40.0;
    let index = |name: &str| names.iter().position(|n| n == name);

    // Tasks from their start and end messages.
    let mut tasks: Vec<Task> = Vec::new();
    for e in events {
        if let Event::Sent { time, msg, .. } = e {
            let robot_name = {
                let r = field(&msg.data, "robot");
                if r.is_empty() {
                    msg.from.clone()
                } else {
                    r
                }
            };
            let Some(robot) = index(&robot_name) else { continue };
            let id = field(&msg.data, "id");
            match msg.kind.as_str() {
                "task_start" => tasks.push(Task {
                    robot,
                    id,
                    kind: field(&msg.data, "type"),
                    start: *time,
                    end: None,
                }),
                "task_complete" | "task_failure" => {
                    let ok = msg.kind == "task_complete";
                    if let Some(t) = tasks
                        .iter_mut()
                        .rev()
                        .find(|t| t.robot == robot && t.end.is_none() && (t.id == id || id.is_empty()))
                    {
                        t.end = Some((*time, ok));
                    }
                }
                _ => {}
            }
        }
    }

    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" height="{height}" viewBox="0 0 {WIDTH} {height}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(
        s,
        r##"<defs><marker id="arrow" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="7" markerHeight="7" orient="auto-start-reverse"><path d="M 0 0 L 10 5 L 0 10 z" fill="#333"/></marker><pattern id="hatch" width="6" height="6" patternUnits="userSpaceOnUse" patternTransform="rotate(45)"><line x1="0" y1="0" x2="0" y2="6" stroke="#bbb" stroke-width="2"/></pattern></defs>"##
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        s,
        r#"<text x="{LEFT}" y="22" font-size="15" font-weight="bold">{}</text>"#,
        esc(title)
    );
    // Axis.
    let axis_y = TOP + names.len() as f64 * LANE + 6.0;
    let _ = writeln!(
        s,
        r##"<line x1="{LEFT}" y1="{axis_y}" x2="{}" y2="{axis_y}" stroke="#333"/>"##,
        WIDTH - RIGHT
    );
    let step = tick_step(end);
    let mut t = 0;
    while t <= end {
        let tx = x(t);
        let _ = writeln!(
            s,
            r##"<line x1="{tx:.1}" y1="{TOP}" x2="{tx:.1}" y2="{}" stroke="#eee"/><text x="{tx:.1}" y="{}" text-anchor="middle" fill="#555">{:.1}s</text>"##,
            axis_y + 4.0,
            axis_y + 18.0,
            t as f64 / 1000.0
        );
        t += step;
    }
    // Lanes.
    for (i, name) in names.iter().enumerate() {
        let y = lane_y(i);
        let _ = writeln!(
            s,
            r##"<line x1="{LEFT}" y1="{:.1}" x2="{}" y2="{:.1}" stroke="#ccc"/><text x="10" y="{:.1}" font-weight="bold">{}</text>"##,
            y + LANE / 2.0,
            WIDTH - RIGHT,
            y + LANE / 2.0,
            y + LANE / 2.0 + 4.0,
            esc(name)
        );
    }
    // Waits.
    for e in events {
        if let Event::Wait { robot, from, until } = e {
            let y = lane_y(*robot) + LANE / 2.0 - 6.0;
            let _ = writeln!(
                s,
                r##"<rect x="{:.1}" y="{y:.1}" width="{:.1}" height="12" fill="url(#hatch)" stroke="#aaa"><title>{} waits {} ms</title></rect>"##,
                x(*from),
                (x(*until) - x(*from)).max(1.0),
                esc(&names[*robot]),
                until - from
            );
        }
    }
    // Tasks.
    for task in &tasks {
        let (stop, color) = match task.end {
            Some((t, true)) => (t, "#4a90d9"),
            Some((t, false)) => (t, "#d9534f"),
            None => (end, "#999"),
        };
        let y = lane_y(task.robot) + 10.0;
        let w = (x(stop) - x(task.start)).max(2.0);
        let _ = writeln!(
            s,
            r#"<rect x="{:.1}" y="{y:.1}" width="{w:.1}" height="14" rx="3" fill="{color}" opacity="0.85"><title>{} {} ({} ms)</title></rect><text x="{:.1}" y="{:.1}" font-size="10" fill="white">{}</text>"#,
            x(task.start),
            esc(&task.kind),
            esc(&task.id),
            stop - task.start,
            x(task.start) + 3.0,
            y + 11.0,
            esc(&task.kind)
        );
    }
    // Messages.
    for e in events {
        if let Event::Sent { time, msg, to } = e {
            let Some(from) = index(&msg.from) else { continue };
            for &target in to {
                let (x0, y0) = (x(*time), lane_y(from) + LANE / 2.0);
                let y1 = lane_y(target) + LANE / 2.0;
                let (y0, y1) = if y1 > y0 {
                    (y0 + 3.0, y1 - 3.0)
                } else {
                    (y0 - 3.0, y1 + 3.0)
                };
                let color = match msg.kind.as_str() {
                    "halt" | "task_failure" => "#d9534f",
                    "warning" => "#f0ad4e",
                    _ => "#333",
                };
                let _ = writeln!(
                    s,
                    r#"<line x1="{x0:.1}" y1="{y0:.1}" x2="{:.1}" y2="{y1:.1}" stroke="{color}" stroke-width="1.2" marker-end="url(#arrow)" opacity="{}"><title>{} → {}: {} at {} ms</title></line>"#,
                    x0 + 4.0,
                    if msg.to.is_some() { "0.9" } else { "0.45" },
                    esc(&msg.from),
                    esc(&names[target]),
                    esc(&msg.kind),
                    time
                );
            }
        }
    }
    // Ends.
    for e in events {
        if let Event::Finished {
            time, robot, code, ..
        } = e
        {
            let (cx, cy) = (x(*time), lane_y(*robot) + LANE / 2.0);
            let color = if *code == 0 { "#2e7d32" } else { "#d9534f" };
            let _ = writeln!(s, r#"<circle cx="{cx:.1}" cy="{cy:.1}" r="5" fill="{color}"/>"#);
        }
    }
    s.push_str("</svg>\n");
    s
}
