//! The plain-Rascal mode: a script run exactly as the Robix Nexus runs it
//! (`.rbx` and `.rbxScript` files, `--rascal`, the REPL's `:rascal`).
//!
//! The script is split and stepped by the same [`engine`] as `rsx nexus`
//! uses, from the top, the way the Nexus runs a quick script: macro
//! definitions are inert until called, errors are found only when reached
//! (after the commands before them have run), and the first error stops
//! the script. Native commands go to the robot target as typed
//! ([`Robot::exec_native`]): the simulator and `emit` read them with the
//! firmware stand-in ([`native`]), a Nexus gets the text itself. A refusal
//! is reported with the Robix code and text (`Robix error 101: Number is
//! invalid.`) at the place the Nexus names, and a note gives the line,
//! column and character range the Nexus itself reports (0-based, with its
//! column quirks), so they can be matched with the Nexway.
//!
//! May use: `rascal` (engine, native, codes), `robot`, `diag`, `source`.
//! The front doors (`rsx run`, `check`, `compile` of a plain program) are
//! in [`crate::driver::plain`].

use std::io::Write;
use std::sync::Arc;

use super::codes;
use super::engine::{firmware_error, Exec, ScriptError, Step};
use super::native;
use super::script::{Cmd, Script, Span as RbxSpan};
use crate::diag::Diagnostic;
use crate::robot::command::Command;
use crate::robot::{NativeError, Robot, RobotError};
use crate::source::{FileId, Span};
use crate::sync::Interrupt;

/// How a plain script run ended.
#[derive(Debug)]
pub enum Ended {
    Done,
    /// A Robix error (or a failure of the target), ready to render.
    Failed(Box<Diagnostic>),
    Interrupted,
}

/// Byte offset of UTF-16 offset `u16_off` in `text` (clamped to the end).
fn byte_at(text: &str, u16_off: i64) -> usize {
    let mut units = 0i64;
    for (i, c) in text.char_indices() {
        if units >= u16_off {
            return i;
        }
        units += c.len_utf16() as i64;
    }
    text.len()
}

fn source_span(text: &str, file: FileId, s: RbxSpan) -> Span {
    let start = byte_at(text, s.start.max(0));
    let end = byte_at(text, s.end.max(s.start).max(0));
    Span::new(file, start, end)
}

/// A token as it can be shown (tabs and other controls escaped).
fn shown(tok: &str) -> String {
    let mut out = String::with_capacity(tok.len());
    for c in tok.chars() {
        if c.is_control() {
            out.extend(c.escape_debug());
        } else {
            out.push(c);
        }
    }
    out
}

/// Where an error comes from: the Nexus's own rules, or the device's
/// parser of native commands (with the simulator's reason, if any;
/// `stand_in` when it is rsx's stand-in for the firmware).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Origin<'a> {
    Host,
    Firmware { why: Option<&'a str>, stand_in: bool },
}

/// The note on errors of the firmware stand-in.
pub const STAND_IN_NOTE: &str =
    "refused by rsx's stand-in for the Usbor firmware (the real firmware's rules are not all known)";

/// What went wrong, in rsx's words, under the Robix code.
fn explain(e: &ScriptError, origin: Origin<'_>) -> String {
    let tok = shown(e.token.as_deref().unwrap_or(""));
    match (origin, e.code) {
        (Origin::Firmware { why: Some(why), .. }, _) => why.to_string(),
        (Origin::Firmware { .. }, _) if tok.is_empty() => "the Usbor refuses this command".to_string(),
        (Origin::Firmware { .. }, _) => format!("the Usbor refuses `{tok}`"),
        (_, codes::NUMBER_INVALID) if tok.is_empty() => {
            "`wait` needs a number: tenths of a second, 0 to 21474836".to_string()
        }
        (_, codes::NUMBER_INVALID) => format!("`{tok}` is not a whole number Robix accepts here"),
        (_, codes::NOT_RECOGNIZED) => {
            format!("`{tok}` is not a command, and this script defines no macro of that name")
        }
        (_, codes::MISPLACED_END) => "this `end` closes no macro definition".to_string(),
        (_, codes::NOT_IN_MACRO) => "a macro definition inside a macro that is running".to_string(),
        (_, codes::RECURSION) => format!("`{tok}` is already running: a macro cannot call itself"),
        (_, codes::PAUSE) => "`pause` was replaced by `wait` in Robix".to_string(),
        (_, c) => codes::text(c).to_string(),
    }
}

fn hint(e: &ScriptError) -> Option<String> {
    let tok = e.token.as_deref().unwrap_or("");
    match e.code {
        codes::NOT_RECOGNIZED if tok.contains('\t') => Some(format!(
            "a tab after a macro name is part of the name; call it with one space: `{}`",
            tok.replacen('\t', " ", 1)
        )),
        codes::NUMBER_INVALID if tok.contains('.') || tok.contains(['e', 'E']) => {
            Some("plain Rascal has no fractions: `wait 15` waits 1.5 s".to_string())
        }
        codes::PAUSE => Some("`wait N` waits N tenths of a second".to_string()),
        _ => None,
    }
}

/// The diagnostic for a Robix error in `text` (the script in `file`).
pub fn diagnostic(e: &ScriptError, origin: Origin<'_>, text: &str, file: FileId) -> Diagnostic {
    let mut d = Diagnostic::error(
        format!("Robix error {}: {}", e.code, codes::text(e.code)),
        source_span(text, file, e.at),
    )
    .with_label(explain(e, origin))
    .with_note(format!(
        "the Robix Nexus reports it at line {}, column {}, characters {}..{} (0-based)",
        e.span.line, e.span.column, e.span.start, e.span.end
    ));
    if let Some(h) = hint(e) {
        d = d.with_hint(h);
    }
    if matches!(origin, Origin::Firmware { stand_in: true, .. }) {
        d = d.with_note(STAND_IN_NOTE);
    }
    d
}

/// What runs a plain script: the robot, where trace lines go, the flag
/// Ctrl-C sets.
pub struct Runner<'a> {
    pub robot: &'a mut dyn Robot,
    pub trace: Option<&'a mut dyn Write>,
    pub interrupt: &'a Interrupt,
}

impl Runner<'_> {
    /// Steps `exec` over `script` (whose text is `file`'s) to its end.
    pub fn run(&mut self, mut exec: Exec, file: FileId) -> Ended {
        let script = Arc::clone(exec.script());
        loop {
            if self.interrupt.is_raised() {
                return Ended::Interrupted;
            }
            let r = match exec.step() {
                Step::Done => return Ended::Done,
                Step::Busy => {
                    std::thread::yield_now();
                    Ok(())
                }
                Step::Error(e) => Err(Ended::Failed(Box::new(diagnostic(
                    &e,
                    Origin::Host,
                    &script.text,
                    file,
                )))),
                Step::Native { cmd } => self.native(&script, &cmd, file),
                Step::Wait { cmd, tenths, ms } => self.wait(&script, &cmd, tenths, ms, file),
            };
            if let Err(end) = r {
                return end;
            }
        }
    }

    fn traced(&mut self, start: i64, text: &str) {
        if let Some(t) = self.trace.as_mut() {
            let line = format!(
                "[{:>7.3}s] {}  {text}\n",
                start as f64 / 1000.0,
                self.robot.label()
            );
            // A trace that cannot be written must not stop the robot.
            let _ = t.write_all(line.as_bytes());
        }
    }

    /// Runs a native command; `Err` is how the script ends there.
    fn native(&mut self, script: &Script, c: &Cmd, file: FileId) -> Result<(), Ended> {
        let text = c.text.as_str();
        // Without a simulated pod (a Nexus) the device checks the numbers.
        let (servos, digouts) = self
            .robot
            .pod()
            .map_or((32, 32), |p| (p.servos.len(), p.digouts.len()));
        let parsed = native::parse(text, servos, digouts).and_then(|(cmd, offs)| {
            if let Some(pod) = self.robot.pod() {
                native::check_kinds(pod, text, &cmd, &offs)?;
            }
            Ok((cmd, offs))
        });
        let start = self.robot.now_ms();
        let simulated = self.robot.pod().is_some();
        // The engine never suspends: its targets (the simulator, `emit`, a
        // Nexus) are done when they return (`Ready`), and a `Pending` is
        // time that passes without it, as it would after a suspension.
        match self.robot.exec_native(text, parsed.as_ref().map(|(c, _)| c)) {
            Ok(_) => {
                self.traced(start, text);
                Ok(())
            }
            Err(NativeError::Device(r)) => {
                let e = firmware_error(c, &r);
                let origin = Origin::Firmware {
                    why: None,
                    stand_in: simulated,
                };
                Err(Ended::Failed(Box::new(diagnostic(
                    &e,
                    origin,
                    &script.text,
                    file,
                ))))
            }
            Err(NativeError::Robot(RobotError::Interrupted)) => Err(Ended::Interrupted),
            Err(NativeError::Robot(RobotError::Refused { message, at, hint })) => match &parsed {
                // The simulated pod refused it: the code the firmware would give.
                Ok((_, offs)) if simulated => {
                    let r = native::refusal(at, text, offs);
                    let err = firmware_error(c, &r);
                    let origin = Origin::Firmware {
                        why: Some(&message),
                        stand_in: true,
                    };
                    Err(Ended::Failed(Box::new(diagnostic(
                        &err,
                        origin,
                        &script.text,
                        file,
                    ))))
                }
                _ => {
                    let at = source_span(&script.text, file, c.whole());
                    let mut d = Diagnostic::error(message, at);
                    if let Some(h) = hint {
                        d = d.with_hint(h);
                    }
                    Err(Ended::Failed(Box::new(d)))
                }
            },
        }
    }

    fn wait(&mut self, script: &Script, c: &Cmd, tenths: i64, ms: u64, file: FileId) -> Result<(), Ended> {
        let start = self.robot.now_ms();
        let wait = Command::Wait { tenths };
        let failed = |e: RobotError| match e {
            RobotError::Interrupted => Ended::Interrupted,
            RobotError::Refused { message, .. } => Ended::Failed(Box::new(Diagnostic::error(
                message,
                source_span(&script.text, file, c.whole()),
            ))),
        };
        // Done when it returns (see `native`).
        match self.robot.exec_native(&c.text, Ok(&wait)) {
            Ok(_) => {}
            Err(NativeError::Robot(e)) => return Err(failed(e)),
            Err(NativeError::Device(r)) => {
                let e = firmware_error(c, &r);
                return Err(Ended::Failed(Box::new(diagnostic(
                    &e,
                    Origin::Host,
                    &script.text,
                    file,
                ))));
            }
        }
        // `wait N` past 21474836 wraps round to a few milliseconds.
        if !ms.is_multiple_of(100) {
            // Done when it returns (see `native`).
            let _slept = self
                .robot
                .sleep_ms((ms % 100) as i64)
                .map_err(|s| failed(RobotError::from(s)))?;
        }
        self.traced(start, &c.text);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::clock::VirtualClock;
    use crate::robot::pod::PodConfig;
    use crate::robot::sim::SimRobot;
    use crate::source::SourceMap;

    fn run(text: &str) -> (String, Option<Diagnostic>) {
        let mut sources = SourceMap::new();
        let file = sources.add("t.rbx", None, text);
        let mut sim = SimRobot::new(PodConfig::classic(), Box::new(VirtualClock::new()));
        let mut trace = Vec::new();
        let never = Interrupt::new();
        let ended = Runner {
            robot: &mut sim,
            trace: Some(&mut trace),
            interrupt: &never,
        }
        .run(Exec::lines(Arc::new(Script::parse(text)), -1, -1), file);
        let d = match ended {
            Ended::Failed(d) => Some(*d),
            _ => None,
        };
        (String::from_utf8_lossy(&trace).into_owned(), d)
    }

    fn cmds(trace: &str) -> Vec<&str> {
        trace
            .lines()
            .map(|l| l.split("  ").last().unwrap_or(""))
            .collect()
    }

    #[test]
    fn robix_repeat_counts_and_names() {
        let (t, d) = run("macro nod\nmove 2 by 10\nend\nnod +2\nnod 3 4\nnod  2\nnod x\n");
        assert!(d.is_none());
        assert_eq!(cmds(&t).len(), 5);
        let (t, d) = run("macro if\nmove 1 by 5\nend\nif 2\nmacro 2x; jump 1 to 0; end\n2x\n");
        assert!(d.is_none(), "{d:?}");
        assert_eq!(cmds(&t), ["move 1 by 5", "move 1 by 5", "jump 1 to 0"]);
        // The first definition wins, silently.
        let (t, _) = run("macro m; move 1 to 100; end\nmacro m; move 1 to 200; end\nm\n");
        assert_eq!(cmds(&t), ["move 1 to 100"]);
    }

    #[test]
    fn errors_only_when_reached_with_robix_codes() {
        // A bad macro that is never called is no error.
        let (t, d) = run("macro x\ndance\npause 5\nend\nmove 1 to 100\n");
        assert!(d.is_none());
        assert_eq!(cmds(&t), ["move 1 to 100"]);
        // The lines before an error run.
        let (t, d) = run("move 1 to 100; wait x\n");
        assert_eq!(cmds(&t), ["move 1 to 100"]);
        let d = d.unwrap();
        assert_eq!(d.message, "Robix error 101: Number is invalid.");
        assert_eq!(d.span.map(|s| (s.start, s.end)), Some((20, 21)));
        assert!(
            d.notes[0].contains("line 0, column 33, characters 34..35"),
            "{:?}",
            d.notes
        );
        // 511 at the third `end` of a nested definition.
        let (_, d) = run("macro outer\nmacro inner; end\nend\nouter\n");
        let d = d.unwrap();
        assert_eq!(d.message, "Robix error 511: Misplaced 'end' keyword.");
        assert_eq!(d.span.map(|s| (s.start, s.end)), Some((29, 32)));
        let (_, d) = run("nod\t3\n");
        assert!(d.unwrap().hint.unwrap().contains("`nod 3`"));
        let (_, d) = run("move 1 to 1500\n");
        let d = d.unwrap();
        assert_eq!(d.message, "Robix error 102: Number is out of range.");
        assert_eq!(d.span.map(|s| (s.start, s.end)), Some((10, 14)));
    }

    #[test]
    fn waits_as_robix_counts_them() {
        let (t, d) = run("wait +2\nwait 42949673\n");
        assert!(d.is_none());
        assert_eq!(cmds(&t), ["wait +2", "wait 42949673"]);
        for bad in ["wait 21474837", "wait 1e3", "wait 1.5", "wait"] {
            assert_eq!(
                run(bad).1.map(|d| d.message),
                Some("Robix error 101: Number is invalid.".to_string()),
                "{bad}"
            );
        }
    }

    #[test]
    fn utf16_positions_map_to_bytes() {
        assert_eq!(byte_at("a😀b", 3), 5);
        assert_eq!(byte_at("ab", 9), 2);
        let (_, d) = run("move 1 to 10; 😀 x; wait y\n");
        assert_eq!(d.unwrap().span.map(|s| (s.start, s.end)), Some((14, 18)));
    }
}
