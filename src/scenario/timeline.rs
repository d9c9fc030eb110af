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

/// Message labels placed so far, and the arrows, to keep new labels off
/// both.
#[derive(Default)]
struct Labels {
    /// (x, baseline, width) of each label.
    boxes: Vec<(f64, f64, f64)>,
    /// (x, top, bottom) of each arrow.
    arrows: Vec<(f64, f64, f64)>,
}

/// How far a label's text reaches above and below its baseline.
const ABOVE: f64 = 9.0;
const BELOW: f64 = 2.0;

impl Labels {
    /// Whether a label `w` wide at `x` with baseline `y` is clear of every
    /// label and arrow.
    fn free(&self, x: f64, y: f64, w: f64) -> bool {
        self.boxes
            .iter()
            .all(|(bx, by, bw)| (by - y).abs() >= ABOVE + BELOW || x + w <= *bx || *bx + bw <= x)
            && self.arrows.iter().all(|(ax, top, bottom)| {
                *ax <= x - 1.0 || *ax >= x + w + 1.0 || *bottom <= y - ABOVE || *top >= y + BELOW
            })
    }

    /// Where a label `w` wide goes for the arrow at `x`, with its baseline
    /// between `top` and `bottom`: right of the arrow, or else left of it,
    /// on the first line clear of other labels and arrows; `None` when no
    /// place is clear (the label is left out).
    fn place(&mut self, x: f64, w: f64, top: f64, bottom: f64) -> Option<(f64, f64)> {
        let right = (x + 3.0).min(WIDTH - RIGHT - w);
        let left = x - 3.0 - w;
        let mut y = top;
        while y <= bottom {
            for lx in [right, left] {
                if lx >= LEFT && self.free(lx, y, w) {
                    self.boxes.push((lx, y, w));
                    return Some((lx, y));
                }
            }
            y += ABOVE + BELOW;
        }
        None
    }
}

/// The colour of a message's arrow.
fn arrow_color(kind: &str, directed: bool) -> &'static str {
    match kind {
        "halt" | "task_failure" => "#d9534f",
        "warning" => "#e08e0b",
        "position" => "#7a7a7a",
        _ if directed => "#222",
        _ => "#555",
    }
}

/// What the marks mean, along the bottom.
fn legend(s: &mut String, y: f64) {
    enum Mark {
        Bar(&'static str),
        Hatch,
        Arrow(&'static str),
        Dot(&'static str),
    }
    let items = [
        (Mark::Bar("#4a90d9"), "task", 60.0),
        (Mark::Bar("#d9534f"), "failed task", 90.0),
        (Mark::Bar("#999"), "unfinished task", 110.0),
        (Mark::Hatch, "waiting for a message", 150.0),
        (Mark::Arrow("#222"), "message", 80.0),
        (Mark::Arrow("#d9534f"), "failure / halt", 105.0),
        (Mark::Arrow("#e08e0b"), "warning", 75.0),
        (Mark::Arrow("#7a7a7a"), "position", 75.0),
        (Mark::Dot("#2e7d32"), "finished", 75.0),
        (Mark::Dot("#d9534f"), "stopped", 70.0),
    ];
    let mut x = LEFT;
    for (mark, text, width) in items {
        let _ = match mark {
            Mark::Bar(c) => write!(
                s,
                r#"<rect x="{x:.1}" y="{y:.1}" width="14" height="10" rx="2" fill="{c}" opacity="0.85"/>"#
            ),
            Mark::Hatch => write!(
                s,
                r##"<rect x="{x:.1}" y="{y:.1}" width="14" height="10" fill="url(#hatch)" stroke="#aaa"/>"##
            ),
            Mark::Arrow(c) => write!(
                s,
                r#"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="{c}" stroke-width="1.5" marker-end="url(#arrow)"/>"#,
                x + 7.0,
                y - 2.0,
                x + 7.0,
                y + 11.0
            ),
            Mark::Dot(c) => write!(
                s,
                r#"<circle cx="{:.1}" cy="{:.1}" r="5" fill="{c}"/>"#,
                x + 7.0,
                y + 5.0
            ),
        };
        let _ = writeln!(
            s,
            r##"<text x="{:.1}" y="{:.1}" font-size="10" fill="#333">{text}</text>"##,
            x + 18.0,
            y + 9.0
        );
        x += width;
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
    let height = TOP + names.len() as f64 * LANE + 62.0;
    let index = |name: &str| names.iter().position(|n| n == name);
    // Robot numbers in the events are positions in `names`.
    let name_of = |i: usize| names.get(i).map_or("", String::as_str);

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
                esc(name_of(*robot)),
                until - from
            );
        }
    }
    // Tasks: the bar with its type and id; a label that does not fit in a
    // short bar goes beside it, in dark text.
    for task in &tasks {
        let (stop, color) = match task.end {
            Some((t, true)) => (t, "#4a90d9"),
            Some((t, false)) => (t, "#d9534f"),
            None => (end, "#999"),
        };
        let y = lane_y(task.robot) + 8.0;
        let w = (x(stop) - x(task.start)).max(3.0);
        let label = if task.id.is_empty() || task.id == task.kind {
            task.kind.clone()
        } else {
            format!("{} {}", task.kind, task.id)
        };
        let fits = label.chars().count() as f64 * 6.0 + 6.0 <= w;
        let (tx, fill) = if fits {
            (x(task.start) + 3.0, "white")
        } else {
            (x(task.start) + w + 3.0, "#1f3b5c")
        };
        let _ = writeln!(
            s,
            r#"<rect x="{:.1}" y="{y:.1}" width="{w:.1}" height="14" rx="3" fill="{color}" opacity="0.85"><title>{} {} ({} ms)</title></rect><text x="{tx:.1}" y="{:.1}" font-size="10" fill="{fill}">{}</text>"#,
            x(task.start),
            esc(&task.kind),
            esc(&task.id),
            stop - task.start,
            y + 11.0,
            esc(&label)
        );
    }
    // Messages: an arrow from the sender's lane to each receiver's, at the
    // moment it was sent (deliveries are instant: the arrows are vertical).
    let mut labels = Labels::default();
    let mut wanted = Vec::new();
    for e in events {
        if let Event::Sent { time, msg, to } = e {
            let Some(from) = index(&msg.from) else { continue };
            let x0 = x(*time);
            let color = arrow_color(&msg.kind, msg.to.is_some());
            let y_from = lane_y(from) + LANE / 2.0;
            for &target in to {
                let y1 = lane_y(target) + LANE / 2.0;
                let (y0, y1) = if y1 > y_from {
                    (y_from + 3.0, y1 - 3.0)
                } else {
                    (y_from - 3.0, y1 + 3.0)
                };
                labels.arrows.push((x0, y0.min(y1), y0.max(y1)));
                let _ = writeln!(
                    s,
                    r#"<line x1="{x0:.1}" y1="{y0:.1}" x2="{x0:.1}" y2="{y1:.1}" stroke="{color}" stroke-width="1.2" marker-end="url(#arrow)" opacity="{}"><title>{} → {}: {} at {} ms</title></line>"#,
                    if msg.to.is_some() { "0.9" } else { "0.55" },
                    esc(&msg.from),
                    esc(name_of(target)),
                    esc(&msg.kind),
                    time
                );
            }
            if let Some(&near) = to.iter().min_by_key(|t| t.abs_diff(from)) {
                let (lo, hi) = if near > from {
                    (y_from, lane_y(near) + LANE / 2.0)
                } else {
                    (lane_y(near) + LANE / 2.0, y_from)
                };
                // Directed messages are labelled first, then task events,
                // then the rest (periodic reports last).
                let rank = match msg.kind.as_str() {
                    _ if msg.to.is_some() => 0,
                    "halt" | "task_failure" | "warning" => 0,
                    "task_start" | "task_complete" => 1,
                    "position" => 3,
                    _ => 2,
                };
                wanted.push((rank, x0, lo, hi, msg.kind.clone(), color));
            }
        }
    }
    // One label per arrow fan where it fits between the lanes without
    // covering another; dense runs (periodic reports) thin out by
    // themselves.
    wanted.sort_by_key(|w| w.0);
    for (_, x0, lo, hi, kind, color) in wanted {
        let w = kind.chars().count() as f64 * 5.2 + 4.0;
        if let Some((lx, ly)) = labels.place(x0, w, lo + 12.0, hi - 4.0) {
            let _ = writeln!(
                s,
                r#"<text x="{lx:.1}" y="{ly:.1}" font-size="9" fill="{color}">{}</text>"#,
                esc(&kind)
            );
        }
    }
    // Ends: where each robot's program ended.
    for e in events {
        if let Event::Finished {
            time, robot, code, ..
        } = e
        {
            let (cx, cy) = (x(*time), lane_y(*robot) + LANE / 2.0);
            let (color, what) = if *code == 0 {
                ("#2e7d32", "finished")
            } else {
                ("#d9534f", "stopped")
            };
            let _ = writeln!(
                s,
                r#"<circle cx="{cx:.1}" cy="{cy:.1}" r="5" fill="{color}"><title>{} {what} at {:.3} s</title></circle>"#,
                esc(name_of(*robot)),
                *time as f64 / 1000.0
            );
        }
    }
    legend(&mut s, height - 22.0);
    s.push_str("</svg>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::net::wire::Message;

    /// The texts of the message labels of a drawing: (x, baseline, text).
    fn labels(svg: &str) -> Vec<(f64, f64, String)> {
        svg.lines()
            .filter(|l| l.starts_with("<text x=") && l.contains("font-size=\"9\""))
            .filter_map(|l| {
                let num = |key: &str| -> Option<f64> {
                    let at = l.find(key)? + key.len();
                    l.get(at..)?.split('"').next()?.parse().ok()
                };
                let text = l.split('>').nth(1)?.split('<').next()?.to_string();
                Some((num("x=\"")?, num("y=\"")?, text))
            })
            .collect()
    }

    /// Six messages `gap` ms apart on a 10 s timeline; the drawing and
    /// the arrows' x.
    fn burst(gap: i64) -> (String, Vec<f64>) {
        let names: Vec<String> = ["A", "B", "C"].iter().map(|s| s.to_string()).collect();
        let mut events = Vec::new();
        let mut arrow_x = Vec::new();
        for (i, (from, to, kind)) in [
            ("B", None, "tick"),
            ("A", None, "task_start"),
            ("A", Some("C"), "go"),
            ("C", None, "task_complete"),
            ("B", None, "tick"),
            ("C", None, "position"),
        ]
        .into_iter()
        .enumerate()
        {
            let targets: Vec<usize> = match to {
                Some(_) => vec![2],
                None => (0..3).filter(|&t| names[t] != from).collect(),
            };
            let time = gap * i as i64;
            arrow_x.push(LEFT + (time as f64 / 10_000.0) * (WIDTH - LEFT - RIGHT));
            events.push(Event::Sent {
                time,
                msg: Message {
                    from: from.into(),
                    to: to.map(str::to_string),
                    kind: kind.into(),
                    data: serde_json::json!({}),
                    time: 0,
                },
                to: targets,
            });
        }
        events.push(Event::Finished {
            time: 10_000,
            robot: 0,
            code: 0,
            reason: None,
        });
        (render(&events, &names, "burst"), arrow_x)
    }

    fn assert_clear(placed: &[(f64, f64, String)], arrow_x: &[f64]) {
        for (i, (x, y, text)) in placed.iter().enumerate() {
            let w = text.chars().count() as f64 * 5.2 + 4.0;
            for (x2, y2, text2) in placed.iter().skip(i + 1) {
                let w2 = text2.chars().count() as f64 * 5.2 + 4.0;
                let apart = (y - y2).abs() >= ABOVE + BELOW || x + w <= *x2 || x2 + w2 <= *x;
                assert!(apart, "`{text}` and `{text2}` overlap");
            }
            for ax in arrow_x {
                assert!(
                    *ax <= x - 1.0 || *ax >= x + w + 1.0,
                    "`{text}` at {x} lies on the arrow at {ax}"
                );
            }
            assert!(*x >= LEFT, "`{text}` runs into the robots' names");
        }
    }

    #[test]
    fn message_labels_keep_off_each_other_and_off_the_arrows() {
        // A second apart: every message has its label, clear of the rest.
        let (svg, arrows) = burst(1000);
        let placed = labels(&svg);
        assert_eq!(placed.len(), 6, "{placed:?}");
        assert_clear(&placed, &arrows);
        // A burst 150 ms apart, as at the start of a run: fewer labels fit,
        // and those that do are still clear (each arrow keeps its kind in
        // its tooltip).
        let (svg, arrows) = burst(150);
        let placed = labels(&svg);
        assert!(!placed.is_empty());
        assert_clear(&placed, &arrows);
        for kind in ["tick", "task_start", "go", "task_complete", "position"] {
            assert!(svg.contains(&format!(": {kind} at ")), "no tooltip for {kind}");
        }
    }

    #[test]
    fn a_wait_that_ends_a_program_is_drawn() {
        let names = vec!["waiter".to_string()];
        let events = vec![
            Event::Wait {
                robot: 0,
                from: 0,
                until: 1500,
            },
            Event::Wait {
                robot: 0,
                from: 1500,
                until: 3000,
            },
        ];
        let svg = render(&events, &names, "waits");
        assert_eq!(svg.matches("waiter waits 1500 ms").count(), 2);
    }
}
