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
use std::collections::HashMap;

use super::javastr::{fold_key, len16, parse_int};
use super::script::{Cmd, Kind, Script, Span};

/// A script error as the Nexus reports it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ScriptError {
    pub code: i64,
    pub token: Option<String>,
    /// Where the Nexus says the error is.
    pub span: Span,
    /// Where it really is: the same, except for a `wait` argument, which
    /// the Nexus places beyond it (it counts the column twice).
    pub at: Span,
}

impl ScriptError {
    pub fn new(code: i64, token: Option<String>, span: Span) -> ScriptError {
        ScriptError {
            code,
            token,
            span,
            at: span,
        }
    }
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Step {
    /// Run native command `cmd` on the device.
    Native { cmd: Box<Cmd> },
    /// Sleep `ms` milliseconds after motion has finished: `wait N` is
    /// N × 100 ms computed in a Java `int`, so it wraps (`wait 42949673`
    /// sleeps 4 ms); `tenths` is what the Nexus reports as `waitCount`,
    /// ms / 100 (N, unless it wrapped).
    Wait { cmd: Box<Cmd>, tenths: i64, ms: u64 },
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
    /// How many frames of each macro (folded name) are on the stack.
    active: HashMap<String, u32>,
    /// Run a macro repeated forever just once (`rsx check` walks a script
    /// without running it for ever).
    forever_once: bool,
}

/// How many commands one call of [`Exec::step`] may walk past.
const SLICE: usize = 10_000;

fn err(code: i64, token: Option<String>, span: Span) -> Step {
    Step::Error(ScriptError::new(code, token, span))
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
            active: HashMap::new(),
            forever_once: false,
        }
    }

    /// `runMainMacro(name, n)`; unknown names are 104 with the name as token.
    pub fn call(script: Arc<Script>, name: &str, iters: i64) -> Result<Exec, ScriptError> {
        let Some(body) = script.find_macro(name) else {
            // The Nexus reports no extent for the name (endPos 0).
            let nowhere = Span {
                start: 0,
                end: 0,
                line: 0,
                column: 0,
            };
            return Err(ScriptError::new(
                codes::NOT_RECOGNIZED,
                Some(name.to_string()),
                nowhere,
            ));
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
            active: HashMap::from([(fold_key(name), 1)]),
            forever_once: false,
        })
    }

    /// Macros repeated forever run once (for checking a script).
    pub fn forever_once(mut self) -> Exec {
        self.forever_once = true;
        if let Some(f) = self.frames.first_mut() {
            f.left.get_or_insert(1);
        }
        self
    }

    pub fn script(&self) -> &Arc<Script> {
        &self.script
    }

    fn pop_frame(&mut self) {
        if let Some(f) = self.frames.pop() {
            if let Some(n) = self.active.get_mut(&fold_key(&f.name)) {
                *n = n.saturating_sub(1);
            }
        }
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
                self.pop_frame();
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
        let Some(c) = cmds.get(i) else {
            // Past the last command (a line range never points there).
            return Some(Step::Done);
        };
        match &c.kind {
            Kind::MacroDef { .. } => {
                if in_macro {
                    return Some(err(codes::NOT_IN_MACRO, Some("macro".into()), c.token(0, 5)));
                }
                // Definitions are inert in line flow: skip to the next `end`.
                let next = cmds
                    .iter()
                    .skip(i + 1)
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
                        self.pop_frame();
                    }
                }
                None
            }
            Kind::MacroRef { name, iters } => {
                let tok = |code| Some(err(code, Some(name.clone()), c.token(0, len16(name))));
                if self.active.get(&fold_key(name)).is_some_and(|n| *n > 0) {
                    return tok(codes::RECURSION);
                }
                let Some(body) = script.find_macro(name) else {
                    return tok(codes::NOT_RECOGNIZED);
                };
                let left = if *iters > 0 || self.forever_once {
                    Some((*iters).max(1))
                } else {
                    None
                };
                *self.active.entry(fold_key(name)).or_insert(0) += 1;
                self.frames.push(Frame {
                    body,
                    pc: body,
                    left,
                    name: name.clone(),
                });
                None
            }
            Kind::Wait { arg, arg_off } => match wait_ms(arg) {
                Some(ms) => Some(Step::Wait {
                    cmd: Box::new(c.clone()),
                    tenths: (ms / 100) as i64,
                    ms,
                }),
                // A bare `wait`: the whole command, with an empty token.
                None if arg.is_empty() => Some(err(codes::NUMBER_INVALID, Some(String::new()), c.whole())),
                None => Some(Step::Error(ScriptError {
                    code: codes::NUMBER_INVALID,
                    token: Some(arg.clone()),
                    // The Nexus adds the column twice here.
                    span: c.token(c.col + arg_off, len16(arg)),
                    at: c.token(*arg_off, len16(arg)),
                })),
            },
            Kind::Pause => Some(err(codes::PAUSE, Some(String::new()), c.whole())),
            Kind::Native => Some(Step::Native {
                cmd: Box::new(c.clone()),
            }),
        }
    }
}

/// How long `wait ARG` sleeps, in ms, or `None` when the Nexus refuses it
/// (101): ARG must be a Java `int` and ARG × 100, computed in a Java `int`
/// (so it wraps), must not be negative. Hence the largest plain wait is
/// 21474836 tenths, `wait 21474837` is refused, and `wait 42949673` wraps
/// round to 4 ms.
pub fn wait_ms(arg: &str) -> Option<u64> {
    let n = i32::try_from(parse_int(arg)?).ok()?;
    u64::try_from(n.wrapping_mul(100)).ok()
}

/// A firmware refusal of native command `c` as the Nexus reports it.
pub fn firmware_error(c: &Cmd, r: &crate::robot::Refusal) -> ScriptError {
    let (span, token) = firmware_span(c, r.ersp, r.ert.as_deref());
    ScriptError::new(r.code, token, span)
}

/// The position of a firmware error inside command `c`: offset `ersp`
/// (clamped to the command, dropping the token), length of the token.
pub fn firmware_span(c: &Cmd, ersp: usize, ert: Option<&str>) -> (Span, Option<String>) {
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
                Step::Native { cmd } => seen.push(cmd.text),
                Step::Wait { tenths, ms, .. } => seen.push(format!("WAIT {tenths} {ms}")),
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
                "WAIT 3 300"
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
        assert_eq!(quick("wait +").0, ["WAIT 0 0"]);
        // Robix's wait range: N × 100 ms in a Java int.
        assert_eq!(quick("wait 21474836").0, ["WAIT 21474836 2147483600"]);
        assert_eq!(quick("wait 42949673").0, ["WAIT 0 4"]);
        for bad in [
            "wait 21474837",
            "wait 42949672",
            "wait 2147483648",
            "wait 1e3",
            "wait -",
        ] {
            assert_eq!(quick(bad).1.unwrap().code, 101, "{bad}");
        }
        // A bare wait: the whole command, with an empty token.
        let e = quick("move 1 to 100\nwait").1.unwrap();
        assert_eq!(
            (
                e.span.start,
                e.span.end,
                e.span.line,
                e.span.column,
                e.token.as_deref()
            ),
            (14, 18, 1, 0, Some(""))
        );
        let e = quick("pause 3").1.unwrap();
        assert_eq!((e.span.start, e.span.end, e.token.as_deref()), (0, 7, Some("")));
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
        let (span, tok) = firmware_span(&s.cmds[2], 5, Some("99"));
        assert_eq!(
            (span.start, span.end, span.line, span.column, tok.as_deref()),
            (30, 32, 1, 17, Some("99"))
        );
        let (span, tok) = firmware_span(&s.cmds[2], 50, Some("99"));
        assert_eq!((span.start, span.end, tok), (36, 37, None));
    }
}
