//! The engine both front ends share: the [`Session`] (the program's
//! sources and names, the breakpoints, the exception filters, how the
//! program goes on) and the VM hook that decides where it stops and hands
//! the stopped program to a [`Frontend`].
//!
//! Where it stops: at the start of a statement (the lowering records them)
//! that has a breakpoint whose condition and hit condition hold; at the
//! next statement when stepping in; at the next statement of the same
//! frame or a caller when stepping over; as soon as the frame returns when
//! stepping out; at an error raised (every one, or the uncaught ones); at
//! the next instruction when a pause was asked for.

use std::cell::RefCell;
use std::rc::Rc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use crate::resolve::Resolver;
use crate::robot::pod::PodConfig;
use crate::source::{FileId, SourceMap};
use crate::value::error::{RtError, RtResult};
use crate::vm::debug::{Hook, Look, Paused, Verdict, Watch};

use super::breakpoints::Breakpoints;
use super::inspect::Handles;
use super::lines::{starts_at, statement_at, CodeLines, LineIndex};

/// Why the program stopped.
#[derive(Clone, Debug, PartialEq)]
pub enum Why {
    /// Before its first statement (stop on entry).
    Entry,
    /// A step finished.
    Step,
    /// At breakpoints (their ids).
    Breakpoint(Vec<u32>),
    /// A pause was asked for.
    Pause,
    /// An error was raised; `uncaught` when no `try` handles it.
    Exception { message: String, uncaught: bool },
}

impl Why {
    /// The reason as the Debug Adapter Protocol names it.
    pub fn reason(&self) -> &'static str {
        match self {
            Why::Entry => "entry",
            Why::Step => "step",
            Why::Breakpoint(_) => "breakpoint",
            Why::Pause => "pause",
            Why::Exception { .. } => "exception",
        }
    }
}

/// How a stopped program goes on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Resume {
    Continue,
    /// To the next statement, wherever it is.
    StepIn,
    /// To the next statement of this frame or a caller.
    Next,
    /// Until this frame returns.
    StepOut,
    /// End the program (it stops as when interrupted).
    Kill,
}

/// What the front end wants when it raised the attention flag while the
/// program runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Attend {
    /// Go on (it changed breakpoints, say).
    Go,
    /// Stop now.
    Pause,
    /// End the program.
    Kill,
}

/// A front end: the terminal's command loop, or the DAP server.
pub trait Frontend {
    /// The program stopped: answer requests through `at` until one says
    /// how it goes on.
    fn stopped(&mut self, at: &mut super::inspect::Stop<'_, '_>) -> Resume;
    /// The attention flag was raised while the program runs: take what
    /// the front end sent (breakpoints changed, a pause, the end).
    fn attend(&mut self, session: &mut Session) -> Attend;
}

/// Which raised errors stop the program.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Exceptions {
    /// Errors no `try` handles (the program would end with them).
    pub uncaught: bool,
    /// Every error raised, handled or not.
    pub raised: bool,
}

/// How the program is going on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Step {
    Run,
    /// Stop at the next statement (stop on entry, step in); `depth`: the
    /// frames when it started (a return stops too); `from`: the line it
    /// started from (a statement on that line of that frame does not
    /// stop it).
    In {
        depth: usize,
        entry: bool,
        from: Option<Line>,
    },
    Over {
        depth: usize,
        from: Option<Line>,
    },
    Out {
        depth: usize,
    },
}

/// A line of a frame: (frames, file, line).
pub(super) type Line = (usize, FileId, u32);

/// Everything the debugger knows besides the VM.
pub struct Session {
    pub sources: SourceMap,
    pub(super) resolver: Resolver,
    pub(super) index: LineIndex,
    pub(super) code_lines: CodeLines,
    /// The lines of each function's statements, by function index.
    func_lines: Vec<Vec<(FileId, u32)>>,
    pub breakpoints: Breakpoints,
    pub exceptions: Exceptions,
    pub(super) step: Step,
    pub(super) handles: Handles,
    /// Texts evaluated before, compiled (see [`super::eval::Compiled`]).
    pub(super) evals: std::collections::HashMap<(String, Vec<String>), Result<super::eval::Compiled, String>>,
    /// The last statement start each frame ran: (code, line, instruction),
    /// by frame (see [`Session::arrives`]).
    lasts: Vec<Option<(usize, u32, usize)>>,
    /// The pod the robot scope lists when the target has no simulated one.
    pub(super) pod: PodConfig,
    /// The program runs against a real arm (`nexus://`).
    pub real_arm: bool,
    /// Raised to have the hook called at the next instruction.
    pub attention: Arc<AtomicBool>,
    /// The program's main file.
    pub main_file: FileId,
}

impl Session {
    pub fn new(sources: SourceMap, resolver: Resolver, main_file: FileId, pod: PodConfig) -> Session {
        Session {
            sources,
            resolver,
            index: LineIndex::default(),
            code_lines: CodeLines::default(),
            func_lines: Vec::new(),
            breakpoints: Breakpoints::default(),
            exceptions: Exceptions::default(),
            step: Step::Run,
            handles: Handles::default(),
            evals: Default::default(),
            lasts: Vec::new(),
            pod,
            real_arm: false,
            attention: Arc::new(AtomicBool::new(false)),
            main_file,
        }
    }

    /// Learns the statements of the lowered program (before breakpoints
    /// are set).
    pub fn learn(&mut self, codes: &[crate::vm::code::Code]) {
        self.code_lines = CodeLines::new(codes.iter(), &self.sources, &mut self.index);
        self.func_lines = codes
            .iter()
            .map(|c| {
                let mut lines: Vec<(FileId, u32)> = c
                    .stmts
                    .iter()
                    .map(|(_, s)| (s.file, self.index.line(&self.sources, s.file, s.start)))
                    .collect();
                lines.dedup();
                lines
            })
            .collect();
    }

    pub fn code_lines(&self) -> &CodeLines {
        &self.code_lines
    }

    /// Stop before the first statement.
    pub fn stop_on_entry(&mut self) {
        self.step = Step::In {
            depth: 0,
            entry: true,
            from: None,
        };
    }

    /// Whether the statement starting at instruction `pc` of `code`, in
    /// the frame `depth` deep, arrives at a line: it is on another line
    /// than the frame's last statement, or the frame jumped back to it
    /// (a loop). A `for` line's own steps (the loop's start, its
    /// iteration) are one arrival. Only seen while the VM watches every
    /// instruction.
    fn arrives(&mut self, depth: usize, func: u32, pc: usize, starts: &[(u32, crate::source::Span)]) -> bool {
        let Some((_, span)) = starts.last() else {
            return false;
        };
        let line = self.line(span.file, span.start);
        let id = func as usize;
        self.lasts.truncate(depth);
        self.lasts.resize(depth, None);
        let Some(last) = depth.checked_sub(1).and_then(|i| self.lasts.get_mut(i)) else {
            return true;
        };
        let again = matches!(*last, Some((c, l, p)) if c == id && l == line && pc > p);
        *last = Some((id, line, pc));
        !again
    }

    /// What the VM must ask the hook about: every instruction while
    /// stepping, else those of the functions with a breakpoint; raised
    /// errors when an exception filter is on.
    pub fn watch(&self) -> Watch {
        let every = self.step != Step::Run;
        let funcs = if every || self.breakpoints.is_empty() {
            Vec::new()
        } else {
            self.func_lines
                .iter()
                .enumerate()
                .filter(|(_, lines)| lines.iter().any(|&(f, l)| !self.breakpoints.at(f, l).is_empty()))
                .map(|(i, _)| i as u32)
                .collect()
        };
        Watch {
            every,
            funcs,
            raises: self.exceptions.uncaught || self.exceptions.raised,
        }
    }

    /// The file of a path as an editor names it (the same file, however
    /// it is written), or by its name as shown.
    pub fn file_of(&self, path: &str) -> Option<FileId> {
        let want = std::fs::canonicalize(path).ok();
        self.sources.files().find_map(|(id, f)| {
            let same = match (&want, &f.path) {
                (Some(w), Some(p)) => std::fs::canonicalize(p).ok().as_ref() == Some(w),
                _ => false,
            };
            (same || f.name == path).then_some(id)
        })
    }

    /// The 1-based line of a byte of a file.
    pub fn line(&mut self, file: FileId, offset: u32) -> u32 {
        self.index.line(&self.sources, file, offset)
    }

    /// The text of 1-based `line` of `file` (without its line end).
    pub fn line_text(&mut self, file: FileId, line: u32) -> Option<String> {
        let start = self.index.start_of(&self.sources, file, line)? as usize;
        let text = self.sources.text(file);
        let rest = text.get(start..)?;
        let end = rest.find(['\n', '\r']).unwrap_or(rest.len());
        rest.get(..end).map(str::to_string)
    }

    /// The number of lines of a file.
    pub fn line_count(&mut self, file: FileId) -> u32 {
        let len = self.sources.text(file).len() as u32;
        let ends = self.sources.text(file).ends_with(['\n', '\r']);
        let last = self.line(file, len);
        // A final line end does not start another line.
        if ends {
            last.saturating_sub(1).max(1)
        } else {
            last
        }
    }
}

/// The engine as the VM's hook: the session and the front end.
pub struct Engine<F: Frontend> {
    pub session: Session,
    pub front: F,
    /// What the last check found.
    found: Option<Found>,
}

impl<F: Frontend> Engine<F> {
    pub fn new(session: Session, front: F) -> Engine<F> {
        Engine {
            session,
            front,
            found: None,
        }
    }
}

/// A shared engine: the VM holds one handle as its hook, the launcher
/// the other (to get the front end back when the program has ended).
pub struct Shared<F: Frontend>(pub Rc<RefCell<Engine<F>>>);

impl<F: Frontend> Hook for Shared<F> {
    fn check(&mut self, at: &Look<'_>) -> Verdict {
        match self.0.try_borrow_mut() {
            Ok(mut e) => e.check(at),
            Err(_) => Verdict::default(),
        }
    }

    fn stop(&mut self, at: &mut Paused<'_>) -> RtResult<()> {
        let Ok(mut e) = self.0.try_borrow_mut() else {
            return Ok(());
        };
        e.stopped(at)
    }

    fn raised(&mut self, at: &mut Paused<'_>, error: &RtError, caught: bool) -> RtResult<()> {
        let Ok(mut e) = self.0.try_borrow_mut() else {
            return Ok(());
        };
        let ex = e.session.exceptions;
        if ex.raised || (ex.uncaught && !caught) {
            let why = Why::Exception {
                message: error.message.clone(),
                uncaught: !caught,
            };
            return e.stop(at, why);
        }
        Ok(())
    }
}

/// What [`Engine::check`] found, for [`Engine::stopped`] to act on.
#[derive(Clone, Debug, PartialEq)]
enum Found {
    /// Stop for this.
    Stop(Why),
    /// Breakpoints reached (their conditions and hit counts still to be
    /// seen), and the step's own stop, if it stops here too.
    Breakpoints(Vec<u32>, Option<Why>),
    /// End the program.
    Kill,
}

impl<F: Frontend> Engine<F> {
    /// Whether the program stops before this instruction (what for goes
    /// to `found`).
    fn check(&mut self, at: &Look<'_>) -> Verdict {
        let mut verdict = Verdict::default();
        if self.session.attention.swap(false, Ordering::SeqCst) {
            let attend = self.front.attend(&mut self.session);
            verdict.watch = Some(self.session.watch());
            match attend {
                Attend::Go => {}
                Attend::Pause => return self.found(verdict, Found::Stop(Why::Pause)),
                Attend::Kill => return self.found(verdict, Found::Kill),
            }
        }
        let depth = at.depth();
        let Some((func, code)) = at.code() else {
            return verdict;
        };
        let starts = starts_at(code, at.pc());
        let is_start = !starts.is_empty() && self.session.arrives(depth, func, at.pc(), starts);
        let mut ids = Vec::new();
        if is_start && !self.session.breakpoints.is_empty() {
            for (_, span) in starts {
                let line = self.session.line(span.file, span.start);
                ids.extend(self.session.breakpoints.at(span.file, line));
            }
        }
        // A statement on another line than the one the step started from.
        let elsewhere = |from: Option<Line>, session: &mut Session| {
            let Some(from) = from else {
                return is_start;
            };
            is_start
                && starts.iter().any(|(_, span)| {
                    let line = session.line(span.file, span.start);
                    (depth, span.file, line) != from
                })
        };
        let step = match self.session.step {
            Step::Run => None,
            Step::In {
                depth: d,
                entry,
                from,
            } => (depth < d || elsewhere(from, &mut self.session)).then_some(if entry {
                Why::Entry
            } else {
                Why::Step
            }),
            Step::Over { depth: d, from } => {
                (depth < d || (depth <= d && elsewhere(from, &mut self.session))).then_some(Why::Step)
            }
            Step::Out { depth: d } => (depth < d).then_some(Why::Step),
        };
        match (ids.is_empty(), step) {
            (false, step) => self.found(verdict, Found::Breakpoints(ids, step)),
            (true, Some(why)) => self.found(verdict, Found::Stop(why)),
            (true, None) => verdict,
        }
    }

    fn found(&mut self, mut verdict: Verdict, found: Found) -> Verdict {
        self.found = Some(found);
        verdict.stop = true;
        verdict
    }

    /// The program left the loop where [`Engine::check`] said: stops it
    /// (unless its breakpoints' conditions say otherwise).
    fn stopped(&mut self, at: &mut Paused<'_>) -> RtResult<()> {
        let why = match self.found.take() {
            None => return Ok(()),
            Some(Found::Kill) => return Err(Box::new(RtError::interrupted(Default::default()))),
            Some(Found::Stop(why)) => why,
            Some(Found::Breakpoints(ids, step)) => {
                match super::inspect::breakpoints_hit(&mut self.session, at, &ids) {
                    Ok(hit) if !hit.is_empty() => Why::Breakpoint(hit),
                    Ok(_) => match step {
                        Some(why) => why,
                        None => return Ok(()),
                    },
                    Err(message) => Why::Exception {
                        message,
                        uncaught: false,
                    },
                }
            }
        };
        self.stop(at, why)
    }
    /// Hands the stopped program to the front end; then goes on as it says.
    fn stop(&mut self, at: &mut Paused<'_>, why: Why) -> RtResult<()> {
        self.session.handles.clear();
        let resume = {
            let mut stop = super::inspect::Stop {
                session: &mut self.session,
                paused: at,
                why,
            };
            self.front.stopped(&mut stop)
        };
        self.session.handles.clear();
        let depth = at.depth();
        let from = at
            .top_code()
            .and_then(|(_, c)| statement_at(c, at.pc()))
            .map(|span| {
                let line = self.session.line(span.file, span.start);
                (depth, span.file, line)
            });
        self.session.step = match resume {
            Resume::Continue | Resume::Kill => Step::Run,
            Resume::StepIn => Step::In {
                depth,
                entry: false,
                from,
            },
            Resume::Next => Step::Over { depth, from },
            Resume::StepOut => Step::Out { depth },
        };
        at.watch(&self.session.watch());
        if resume == Resume::Kill {
            return Err(Box::new(RtError::interrupted(Default::default())));
        }
        Ok(())
    }
}
