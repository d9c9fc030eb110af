//! The Robix host rules against what the real Robix Nexus did: every
//! script in `tests/fixtures/rascal/observed.json` was run as a quick
//! script by the Usbor 1.1.0 Nexus (whose simulated Usbor accepted every
//! native command), and the rsx engine must send the same native commands,
//! count the same waits and stop at the same error, at the same position.
//! Then the same scripts through the plain-Rascal mode (`.rbx`) on the
//! simulator: wherever the firmware stand-in accepts what the real engine
//! sent, the emitted commands and the Robix error must be the same.

use std::sync::Arc;

use rsx::rascal::engine::{Exec, Step};
use rsx::rascal::script::Script;
use serde_json::Value;

fn cases() -> Vec<Value> {
    let text = std::fs::read_to_string("tests/fixtures/rascal/observed.json").expect("fixture");
    let v: Value = serde_json::from_str(&text).expect("json");
    v["cases"].as_array().expect("cases").clone()
}

/// What the engine does with a script when every native command is
/// accepted: native texts, wait counts, the error (code, token, line,
/// column, start, end).
type Run = (Vec<String>, Vec<i64>, Option<(i64, String, i64, i64, i64, i64)>);

fn engine_run(script: &str, max_natives: usize) -> Run {
    let mut e = Exec::lines(Arc::new(Script::parse(script)), -1, -1);
    let (mut natives, mut waits) = (Vec::new(), Vec::new());
    for _ in 0..100_000 {
        match e.step() {
            Step::Native { cmd } => {
                natives.push(cmd.text);
                if natives.len() >= max_natives {
                    break;
                }
            }
            Step::Wait { tenths, .. } => waits.push(tenths),
            Step::Error(x) => {
                let s = x.span;
                let tok = x.token.unwrap_or_default();
                return (
                    natives,
                    waits,
                    Some((x.code, tok, s.line, s.column, s.start, s.end)),
                );
            }
            Step::Busy => {}
            Step::Done => break,
        }
    }
    (natives, waits, None)
}

fn expected_error(c: &Value) -> Option<(i64, String, i64, i64, i64, i64)> {
    let e = c.get("error").filter(|e| !e.is_null())?;
    let n = |k: &str| e[k].as_i64().expect("number");
    Some((
        n("code"),
        e["token"].as_str().unwrap_or("").to_string(),
        n("line"),
        n("column"),
        n("start"),
        n("end"),
    ))
}

fn strings(v: &Value) -> Vec<String> {
    v.as_array()
        .into_iter()
        .flatten()
        .map(|s| s.as_str().unwrap_or("").to_string())
        .collect()
}

#[test]
fn engine_matches_the_real_nexus() {
    let cases = cases();
    assert!(cases.len() >= 100, "the fixture lost its cases");
    let mut bad = Vec::new();
    for c in &cases {
        let name = c["name"].as_str().unwrap_or("?");
        let script = c["script"].as_str().unwrap_or("");
        let natives = strings(&c["natives"]);
        let forever = c["forever"].as_bool().unwrap_or(false);
        let (got_n, got_w, got_e) = engine_run(script, if forever { natives.len() } else { usize::MAX });
        let waits: Vec<i64> = c["waits"]
            .as_array()
            .into_iter()
            .flatten()
            .filter_map(Value::as_i64)
            .collect();
        if got_n != natives || (!forever && (got_w != waits || got_e != expected_error(c))) {
            bad.push(format!(
                "{name}: robix {natives:?} {waits:?} {:?}\n   rsx   {got_n:?} {got_w:?} {got_e:?}",
                expected_error(c)
            ));
        }
    }
    assert!(bad.is_empty(), "{} differ:\n{}", bad.len(), bad.join("\n"));
}

/// Runs a script in `.rbx` mode on the simulator with `--target emit`.
fn plain_run(name: &str, script: &str) -> (Vec<String>, String) {
    let cap = rsx::sink::Captured::new();
    let program = rsx::run::Program {
        name: format!("{name}.rbx"),
        path: Some(format!("{name}.rbx").into()),
        text: script.to_string(),
    };
    let opts = rsx::run::RunOptions {
        target: rsx::run::TargetSpec::Emit,
        virtual_time: true,
        ..Default::default()
    };
    rsx::run::run_program(&program, &opts, cap.sinks());
    let emitted = cap.emit.contents();
    let natives = emitted
        .lines()
        .filter(|l| !l.trim_start().to_ascii_lowercase().starts_with("wait"))
        .map(str::to_string)
        .collect();
    (natives, cap.err.contents())
}

#[test]
fn plain_mode_matches_the_real_nexus_where_the_firmware_agrees() {
    let mut compared = 0;
    let mut bad = Vec::new();
    for c in cases() {
        let name = c["name"].as_str().unwrap_or("?");
        let script = c["script"].as_str().unwrap_or("");
        if c["forever"].as_bool().unwrap_or(false) {
            continue;
        }
        let natives = strings(&c["natives"]);
        let (got, err) = plain_run(name, script);
        // A native command the stand-in refuses (the real firmware's rules
        // are unknown; the observed Usbor accepted everything) ends the
        // comparison.
        if err.contains(rsx::rascal::plain::STAND_IN_NOTE) {
            continue;
        }
        compared += 1;
        let want = expected_error(&c).map(|e| {
            format!(
                "Robix error {}: line {}, column {}, characters {}..{}",
                e.0, e.2, e.3, e.4, e.5
            )
        });
        let got_err = regex_like(&err);
        if got != natives || got_err != want {
            bad.push(format!(
                "{name}: robix {natives:?} {want:?}\n   rsx   {got:?} {got_err:?}\n{err}"
            ));
        }
    }
    assert!(compared >= 100, "only {compared} cases compared");
    assert!(bad.is_empty(), "{} differ:\n{}", bad.len(), bad.join("\n"));
}

/// `Robix error N: line L, column C, characters A..B` from a rendered
/// plain-mode diagnostic.
fn regex_like(err: &str) -> Option<String> {
    let code = err.split("Robix error ").nth(1)?.split(':').next()?.to_string();
    let pos = err
        .split("reports it at ")
        .nth(1)?
        .split(" (0-based)")
        .next()?
        .to_string();
    Some(format!("Robix error {code}: {pos}"))
}
