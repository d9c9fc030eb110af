//! Running a script the way the Nexus's Scripter does (docs/nexus.md, "How a Nexus runs a script";
//! `Pod.runMainLines`/`runMacro`), as a step machine: [`Exec::step`] walks
//! the commands and stops at each native command and each `wait`, which the
//! caller performs (on the device, in real time), or at the first error,
//! which ends the pod command. Host commands (macro calls, `end`) never
//! leave the engine.
//!
//! Error positions follow `PodState.syntaxError`: no token (511, 517) is the
//! whole command; a token (104, 512, 513) starts at the command; a `wait`
//! argument error counts the command's column twice (the real bug).

use std::sync::Arc;

use super::codes;
use super::javastr::{eq_ignore_case, len16, parse_int};
use super::script::{Kind, Script, Span};

/// A script error as the Nexus reports it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ScriptError {
    pub code: i64,
    pub token: Option<String>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Step {
    /// Run native command `cmd` on the device.
    Native { cmd: usize },
    /// Sleep `tenths` tenths of a second (after motion has finished).
    Wait { cmd: usize, tenths: i64 },
    /// The pod command fails here.
    Error(ScriptError),
    /// Work was done but nothing to perform yet (lets the caller check for
    /// a stop; an endless loop of empty macros keeps returning this).
    Busy,
    /// The pod command is complete.
    Done,
}

struct Frame {
    /// Index of the first body command.
    body: usize,
    pc: usize,
    /// Iterations left including this one; `None` = forever.
    left: Option<i64>,
    name: String,
}

/// One running pod command.
pub struct Exec {
    script: Arc<Script>,
    /// Top-level flow: next index and the end (exclusive); `None` when the
    /// command is a single macro call (`runMainMacro`).
    top: Option<(usize, usize)>,
    frames: Vec<Frame>,
}

/// How many commands one call of [`Exec::step`] may walk past.
const SLICE: usize = 10_000;

fn err(code: i64, token: Option<String>, span: Span) -> Step {
    Step::Error(ScriptError { code, token, span })
}

impl Exec {
    /// `runMainLines(a, b)` (a quick script is lines -1..-1): from the first
    /// command with line >= a to the last with line <= b; -1 means first/last.
    pub fn lines(script: Arc<Script>, a: i64, b: i64) -> Exec {
        let n = script.cmds.len();
        let first = if a < 0 {
            0
        } else {
            script.cmds.iter().position(|c| c.line as i64 >= a).unwrap_or(n)
        };
        let end = if b < 0 {
            n
        } else {
            script
                .cmds
                .iter()
                .rposition(|c| c.line as i64 <= b)
                .map_or(0, |i| i + 1)
        };
        Exec {
            script,
            top: Some((first, end.max(first))),
            frames: Vec::new(),
        }
    }

    /// `runMainMacro(name, n)`; unknown names are 104 with the name as token.
    pub fn call(script: Arc<Script>, name: &str, iters: i64) -> Result<Exec, ScriptError> {
        let Some(body) = script.find_macro(name) else {
            return Err(ScriptError {
                code: codes::NOT_RECOGNIZED,
                token: Some(name.to_string()),
                span: Span {
                    start: 0,
                    end: len16(name) as i64,
                    line: 0,
                    column: 0,
                },
            });
        };
        Ok(Exec {
            script,
            top: None,
            frames: vec![Frame {
                body,
                pc: body,
                left: (iters > 0).then_some(iters),
                name: name.to_string(),
            }],
        })
    }

    pub fn script(&self) -> &Arc<Script> {
        &self.script
    }

    /// The next thing to do.
    pub fn step(&mut self) -> Step {
        for _ in 0..SLICE {
            if let Some(step) = self.advance() {
                return step;
            }
        }
        Step::Busy
    }

    /// One command; `None` when it was a host command with nothing to report.
    fn advance(&mut self) -> Option<Step> {
        let script = Arc::clone(&self.script);
        let cmds = &script.cmds;
        let in_macro = !self.frames.is_empty();
        let i = if let Some(f) = self.frames.last_mut() {
            if f.pc >= cmds.len() {
                // A body without `end` runs to the end of the script once.
                self.frames.pop();
                return None;
            }
            f.pc += 1;
            f.pc - 1
        } else {
            match &mut self.top {
                Some((pc, end)) if *pc < *end => {
                    *pc += 1;
                    *pc - 1
                }
                _ => return Some(Step::Done),
            }
        };
        let c = &cmds[i];
        match &c.kind {
            Kind::MacroDef { .. } => {
                if in_macro {
                    return Some(err(codes::NOT_IN_MACRO, Some("macro".into()), c.token(0, 5)));
                }
                // Definitions are inert in line flow: skip to the next `end`.
                let next = cmds[i + 1..]
                    .iter()
                    .position(|k| k.kind == Kind::MacroEnd)
                    .map_or(cmds.len(), |j| i + 1 + j + 1);
                if let Some((pc, _)) = &mut self.top {
                    *pc = next;
                }
                None
            }
            Kind::MacroEnd => {
                let Some(f) = self.frames.last_mut() else {
                    return Some(err(codes::MISPLACED_END, None, c.whole()));
                };
                match &mut f.left {
                    None => f.pc = f.body,
                    Some(n) if *n > 1 => {
                        *n -= 1;
                        f.pc = f.body;
                    }
                    Some(_) => {
                        self.frames.pop();
                    }
                }
                None
            }
            Kind::MacroRef { name, iters } => {
                let tok = |code| Some(err(code, Some(name.clone()), c.token(0, len16(name))));
                if self.frames.iter().any(|f| eq_ignore_case(&f.name, name)) {
                    return tok(codes::RECURSION);
                }
                let Some(body) = script.find_macro(name) else {
                    return tok(codes::NOT_RECOGNIZED);
                };
                self.frames.push(Frame {
                    body,
                    pc: body,
                    left: (*iters > 0).then_some(*iters),
                    name: name.clone(),
                });
                None
            }
            Kind::Wait { arg, arg_off } => match parse_int(arg) {
                Some(n) if n >= 0 => Some(Step::Wait { cmd: i, tenths: n }),
                _ => Some(err(
                    codes::NUMBER_INVALID,
                    Some(arg.clone()),
                    // The Nexus adds the column twice here.
                    c.token(c.col + arg_off, len16(arg)),
                )),
            },
            Kind::Pause => Some(err(codes::PAUSE, None, c.whole())),
            Kind::Native => Some(Step::Native { cmd: i }),
        }
    }
}

/// The position of a firmware error inside command `cmd`: offset `ersp`
/// (clamped to the command, dropping the token), length of the token.
pub fn firmware_span(script: &Script, cmd: usize, ersp: usize, ert: Option<&str>) -> (Span, Option<String>) {
    let c = &script.cmds[cmd];
    let len = len16(&c.text);
    let clamped = ersp >= len;
    let off = if clamped { len.saturating_sub(1) } else { ersp };
    match ert.filter(|_| !clamped) {
        Some(t) => (c.token(off, len16(t)), Some(t.to_string())),
        None => {
            let mut s = c.token(off, 0);
            s.end = c.end as i64;
            (s, None)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Runs a script to its end, treating native commands as done at once;
    /// returns the texts of native/wait commands and the final error code.
    fn run(mut e: Exec) -> (Vec<String>, Option<ScriptError>) {
        let mut seen = Vec::new();
        for _ in 0..1000 {
            match e.step() {
                Step::Native { cmd } => seen.push(e.script().cmds[cmd].text.clone()),
                Step::Wait { tenths, .. } => seen.push(format!("WAIT {tenths}")),
                Step::Error(x) => return (seen, Some(x)),
                Step::Busy => seen.push("BUSY".into()),
                Step::Done => return (seen, None),
            }
        }
        (seen, None)
    }

    fn quick(s: &str) -> (Vec<String>, Option<ScriptError>) {
        run(Exec::lines(Arc::new(Script::parse(s)), -1, -1))
    }

    #[test]
    fn macros_and_iterations() {
        let (seen, e) = quick("macro nod; move 2 to 300; move 2 to -300; end; nod 2; wait 3");
        assert_eq!(e, None);
        assert_eq!(
            seen,
            [
                "move 2 to 300",
                "move 2 to -300",
                "move 2 to 300",
                "move 2 to -300",
                "WAIT 3"
            ]
        );
        // Forward reference, nested calls, case-insensitive names.
        let (seen, e) = quick("SWEEP 2\nmacro left; move 1 to -7; end\nmacro right; move 1 to 7; end\nmacro sweep; Left; right; end");
        assert_eq!(e, None);
        assert_eq!(
            seen,
            ["move 1 to -7", "move 1 to 7", "move 1 to -7", "move 1 to 7"]
        );
    }

    #[test]
    fn errors_and_positions() {
        let (_, e) = quick("move 1 to 100; wait x");
        let e = e.unwrap();
        assert_eq!(
            (e.code, e.span.column, e.span.start, e.span.end),
            (101, 33, 34, 35)
        );
        let (_, e) = quick("mov 1 to 1");
        let e = e.unwrap();
        assert_eq!(
            (e.code, e.span.start, e.span.end, e.token.as_deref()),
            (104, 0, 3, Some("mov"))
        );
        let (seen, e) = quick("move 1 to 1; end");
        assert_eq!(seen.len(), 1);
        let e = e.unwrap();
        assert_eq!(
            (e.code, e.span.start, e.span.end, e.span.column, e.token),
            (511, 13, 16, 12, None)
        );
        assert_eq!(quick("pause 5").1.unwrap().code, 517);
        assert_eq!(quick("macro spin; spin; end; spin").1.unwrap().code, 513);
        assert_eq!(quick("macro a; b; end; macro b; a; end; a").1.unwrap().code, 513);
        let (_, e) = quick("macro outer\nmacro inner; end\nend");
        assert_eq!(e.unwrap().code, 511);
        let (_, e) = quick("outer\nmacro outer\nmacro inner; end\nend");
        let e = e.unwrap();
        assert_eq!((e.code, e.token.as_deref()), (512, Some("macro")));
        for bad in ["wait -2", "wait 1.5", "wait"] {
            assert_eq!(quick(bad).1.unwrap().code, 101, "{bad}");
        }
        assert_eq!(quick("wait +").0, ["WAIT 0"]);
    }

    #[test]
    fn forever_is_stoppable_and_open_bodies() {
        let mut e = Exec::lines(Arc::new(Script::parse("macro a; end; a 0")), -1, -1);
        assert_eq!(e.step(), Step::Busy);
        assert_eq!(e.step(), Step::Busy);
        // A body with no `end` runs once to the end of the script.
        let (seen, err) = quick("x 3\nmacro x\nmove 1 to 1");
        assert_eq!(err, None);
        assert_eq!(seen, ["move 1 to 1"]);
    }

    #[test]
    fn line_ranges_and_macro_calls() {
        let s = Arc::new(Script::parse("macro react\nmove 1 to 800\nend\nmove 2 to 5"));
        assert_eq!(run(Exec::lines(s.clone(), 3, 3)).0, ["move 2 to 5"]);
        assert_eq!(run(Exec::lines(s.clone(), -1, -1)).0, ["move 2 to 5"]);
        assert_eq!(
            run(Exec::call(s.clone(), "REACT", 2).unwrap()).0,
            ["move 1 to 800", "move 1 to 800"]
        );
        assert_eq!(Exec::call(s, "nope", 1).err().unwrap().code, 104);
    }

    #[test]
    fn firmware_positions() {
        // A captured case: `move 99 to 5` at offset 25, ersp 5, ert "99".
        let s = Script::parse("move 1 to 50\nmove 1 to 5;move 99 to 5");
        let (span, tok) = firmware_span(&s, 2, 5, Some("99"));
        assert_eq!(
            (span.start, span.end, span.line, span.column, tok.as_deref()),
            (30, 32, 1, 17, Some("99"))
        );
        let (span, tok) = firmware_span(&s, 2, 50, Some("99"));
        assert_eq!((span.start, span.end, tok), (36, 37, None));
    }
}
