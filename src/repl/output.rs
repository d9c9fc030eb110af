//! What the REPL shows: expression results, the `:servos` table and the
//! `:time` line.

use crate::robot::pod::{Pod, ServoKind, PROP_NAMES};
use crate::value::Value;

/// The text shown for an expression's value, or None for `nil`. Values are
/// shown as they appear inside a list (`repr`): strings quoted, so `"42"`
/// and `42` look different.
pub fn result_text(v: &Value) -> Option<String> {
    match v {
        Value::Nil => None,
        other => Some(other.repr()),
    }
}

/// The `:servos` table: one row per servo, one column per property of
/// `prop()` (in Robix order), then the servo kind; digital outputs below.
pub fn servo_table(pod: &Pod) -> String {
    let mut header: Vec<String> = vec!["servo".to_string()];
    header.extend(PROP_NAMES.iter().map(|p| p.to_string()));
    header.push("kind".to_string());
    let mut rows: Vec<Vec<String>> = Vec::new();
    for (i, servo) in pod.servos.iter().enumerate() {
        let n = i as i64 + 1;
        let mut row = vec![n.to_string()];
        for name in PROP_NAMES {
            let cell = match pod.prop(n, name) {
                Ok(v) if matches!(*name, "invert" | "pinned") => on_off(v != 0).to_string(),
                Ok(v) => v.to_string(),
                Err(_) => "?".to_string(),
            };
            row.push(cell);
        }
        row.push(
            match servo.config.kind {
                ServoKind::Vt => "vt",
                ServoKind::Jump => "jump",
            }
            .to_string(),
        );
        rows.push(row);
    }
    let mut widths: Vec<usize> = header.iter().map(String::len).collect();
    for row in &rows {
        for (w, cell) in widths.iter_mut().zip(row) {
            *w = (*w).max(cell.len());
        }
    }
    let mut out = String::new();
    for row in std::iter::once(&header).chain(rows.iter()) {
        let cells: Vec<String> = row
            .iter()
            .zip(&widths)
            .map(|(cell, w)| format!("{cell:>w$}"))
            .collect();
        out.push_str(cells.join("  ").trim_end());
        out.push('\n');
    }
    if !pod.digouts.is_empty() {
        let d: Vec<String> = pod
            .digouts
            .iter()
            .enumerate()
            .map(|(i, on)| format!("{} {}", i + 1, on_off(*on)))
            .collect();
        out.push_str(&format!("digouts: {}\n", d.join(", ")));
    }
    out
}

fn on_off(on: bool) -> &'static str {
    if on {
        "on"
    } else {
        "off"
    }
}

/// The `:time` line: `robot time 2150 ms (2.150 s)`.
pub fn time_text(ms: i64) -> String {
    let sign = if ms < 0 { "-" } else { "" };
    let a = ms.unsigned_abs();
    format!("robot time {ms} ms ({sign}{}.{:03} s)", a / 1000, a % 1000)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::pod::PodConfig;

    #[test]
    fn results_quote_strings_and_hide_nil() {
        assert_eq!(result_text(&Value::Int(3)).as_deref(), Some("3"));
        assert_eq!(result_text(&Value::str("hi")).as_deref(), Some("\"hi\""));
        assert_eq!(result_text(&Value::Float(2.0)).as_deref(), Some("2.0"));
        assert_eq!(result_text(&Value::Nil), None);
        assert_eq!(
            result_text(&Value::list(vec![Value::Int(1), Value::str("a")])).as_deref(),
            Some("[1, \"a\"]")
        );
    }

    #[test]
    fn servo_table_has_every_property_and_servo() {
        let mut pod = Pod::new(PodConfig::classic());
        pod.servos[1].pos = 500;
        pod.servos[2].invert = true;
        let t = servo_table(&pod);
        let lines: Vec<&str> = t.lines().collect();
        for p in PROP_NAMES {
            assert!(lines[0].contains(p), "{p} missing from {}", lines[0]);
        }
        // Header, six servos, digouts.
        assert_eq!(lines.len(), 8, "{t}");
        let row2: Vec<&str> = lines[2].split_whitespace().collect();
        assert_eq!(row2[0], "2");
        assert_eq!(row2[1], "500");
        let row3: Vec<&str> = lines[3].split_whitespace().collect();
        let invert_col = 1 + PROP_NAMES.iter().position(|p| *p == "invert").unwrap();
        assert_eq!(row3[invert_col], "on");
        assert_eq!(lines[7], "digouts: 1 off, 2 off");
    }

    #[test]
    fn time_line() {
        assert_eq!(time_text(2150), "robot time 2150 ms (2.150 s)");
        assert_eq!(time_text(7), "robot time 7 ms (0.007 s)");
    }
}
