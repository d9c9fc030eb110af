//! One REPL session: a resolver and an interpreter shared by every entry, so
//! variables, functions, macros and the robot's state carry from one line to
//! the next.
//!
//! Each entry becomes its own source file (`<repl:N>`), is parsed, resolved
//! against the session's names and run with [`Interp::run_chunk`]. A failing
//! entry never ends the session: a syntax or name error keeps nothing of it
//! (the resolver rolls back), and after a run-time error, a halt or Ctrl-C
//! the names the entry declared are dropped again, while what earlier
//! entries made stays as it was (changes the entry already made to existing
//! variables and to the robot remain, as in any language).

use std::io::Write;
use std::sync::Arc;

use crate::diag::{self, Diagnostic};
use crate::driver::exit::{self, EXIT_INTERRUPTED};
use crate::driver::options::RunOptions;
use crate::driver::program::Program;
use crate::driver::view;
use crate::host::Host;
use crate::interp::Interp;
use crate::parser;
use crate::repl::input::{entry_source, is_meta};
use crate::repl::meta::{self, Meta};
use crate::repl::output;
use crate::resolve::Resolver;
use crate::robot::observe::Level;
use crate::sink::Sinks;
use crate::source::{FileId, SourceMap};
use crate::stop::INTERRUPTED;
use crate::sync::Interrupt;

/// How an entry went.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    Ok,
    /// A syntax, name or run-time error, or a halt (already reported).
    Failed,
    /// Stopped by Ctrl-C (reported).
    Interrupted,
    /// `:reset` was asked for: call [`Session::reset`].
    Reset,
    /// `:quit`.
    Quit,
}

pub struct Session {
    resolver: Resolver,
    pub interp: Interp,
    sources: SourceMap,
    entries: u32,
    interrupt: Interrupt,
    err: Box<dyn Write>,
    color: bool,
    seed: u64,
    /// The trace writer while `:trace off` has put it aside.
    trace_parked: Option<Box<dyn Write>>,
    /// On a terminal (Ctrl-C has echoed `^C`: messages start a new line).
    pub interactive: bool,
    /// Plain-Rascal mode (`:rascal`).
    plain: bool,
    /// The script the plain entries have made so far (the Nexus's main
    /// script): their macros stay callable, also after `:rascal off` and
    /// on again, until `:reset`.
    plain_script: String,
    /// Set once standard output is found closed (`rsx repl | head`).
    closed: crate::sink::Closed,
}

impl Session {
    /// Builds the robot and the interpreter. `interrupt` is the flag Ctrl-C
    /// sets (shared with the robot's clock).
    pub fn new(opts: &RunOptions, mut sinks: Sinks, interrupt: Interrupt) -> Result<Session, String> {
        // The REPL's simulated robot stands in the built-in arena (when no
        // --world is given), so `import world` works at any point.
        let mut opts = opts.clone();
        opts.arena = true;
        let opts = &opts;
        let robot = crate::driver::target::make_robot(opts, &mut sinks, interrupt.clone())
            .map_err(|e| e.to_string())?;
        // `--record`, `--live`: the robot, the output and the trace observed.
        let robot = view::observed_robot(robot, opts);
        let out = std::mem::replace(&mut sinks.out, Box::new(std::io::sink()));
        let out = view::observed_lines(out, opts, Level::Info);
        // Every run option as for `rsx run`: hub, robot name, token,
        // reports, limits, arguments.
        let mut interp = opts.interp(robot, out, interrupt.clone());
        let trace = std::mem::replace(&mut sinks.trace, Box::new(std::io::sink()));
        let trace = view::observed_lines(trace, opts, Level::Debug);
        let trace_parked = if opts.trace {
            interp.host.trace = Some(trace);
            None
        } else {
            Some(trace)
        };
        Ok(Session {
            resolver: crate::driver::loader::resolver(),
            interp,
            sources: SourceMap::new(),
            entries: 0,
            interrupt,
            err: sinks.err,
            color: sinks.color,
            seed: opts.seed,
            trace_parked,
            interactive: false,
            plain: opts.rascal,
            plain_script: String::new(),
            closed: sinks.closed,
        })
    }

    /// The resolver (for completion).
    pub fn resolver(&self) -> &Resolver {
        &self.resolver
    }

    /// Runs one complete entry: a meta command or rsx text.
    pub fn eval(&mut self, text: &str) -> Outcome {
        self.entries += 1;
        if is_meta(text) {
            return self.meta(text);
        }
        if self.plain {
            return self.run_plain(text);
        }
        let name = format!("<repl:{}>", self.entries);
        let file = self.sources.add(name, None, entry_source(text));
        self.run_file(file)
    }

    fn run_file(&mut self, file: FileId) -> Outcome {
        let Some(text) = self.sources.get(file).map(|f| f.text.clone()) else {
            return Outcome::Failed;
        };
        let parsed = parser::parse(&text, file);
        if !parsed.diags.is_empty() {
            self.report(&parsed.diags);
            return Outcome::Failed;
        }
        let checkpoint = self.resolver.checkpoint();
        let chunk = match self.resolver.resolve_main(&parsed.block, file, &mut self.sources) {
            Ok(c) => c,
            Err(mut diags) => {
                if let Some(h) = meta_hint(&text) {
                    for d in diags.iter_mut().filter(|d| d.hint.is_none()) {
                        d.hint = Some(h.to_string());
                    }
                }
                self.report(&diags);
                return Outcome::Failed;
            }
        };
        self.interrupt.clear();
        // Each entry has the whole step and time budget.
        self.interp.host.budget.restart();
        let result = self.interp.run_limited(chunk);
        self.interrupt.clear();
        self.flush();
        match result {
            Ok(value) => {
                if let Some(shown) = value.as_ref().and_then(output::result_text) {
                    let _ = writeln!(self.interp.host.out, "{shown}");
                    let _ = self.interp.host.out.flush();
                }
                Outcome::Ok
            }
            Err(e) => {
                self.interp.host.robot.stop();
                self.interrupt.clear();
                self.resolver.rollback(checkpoint);
                let stop = exit::stopped(&e.kind);
                match stop.line {
                    // Nobody reads the output any more: no report.
                    _ if self.closed.is_set() => Outcome::Failed,
                    _ if stop.code == EXIT_INTERRUPTED => {
                        self.interrupted();
                        Outcome::Interrupted
                    }
                    Some(line) => {
                        self.message(&line);
                        view::observe_stop(self.interp.host.observer.as_ref(), &line);
                        Outcome::Failed
                    }
                    None => {
                        self.report(&[e.to_diagnostic()]);
                        Outcome::Failed
                    }
                }
            }
        }
    }

    /// Whether standard output was found closed: the REPL ends quietly.
    pub fn output_closed(&self) -> bool {
        self.closed.is_set()
    }

    /// Whether entries are plain Rascal (`:rascal`).
    pub fn is_plain(&self) -> bool {
        self.plain
    }

    /// Runs a plain-Rascal entry: its lines join the session's script
    /// (so its macros stay callable) and run as the Nexus runs main-script
    /// lines. An entry that fails or is stopped leaves the script again.
    fn run_plain(&mut self, text: &str) -> Outcome {
        let script = &mut self.plain_script;
        let kept = script.len();
        let first = script.matches('\n').count() as i64;
        script.push_str(text);
        script.push('\n');
        let last = script.matches('\n').count() as i64 - 1;
        let parsed = Arc::new(crate::rascal::script::Script::parse(script));
        let exec = crate::rascal::engine::Exec::lines(parsed, first, last);
        self.interrupt.clear();
        // The script's text becomes a source file only if an error needs it.
        let pending = FileId(u32::MAX);
        let host = &mut self.interp.host;
        let ended = crate::rascal::plain::Runner {
            robot: host.robot.as_mut(),
            trace: host.trace.as_mut().map(|t| t.as_mut() as &mut dyn Write),
            interrupt: &self.interrupt,
        }
        .run(exec, pending);
        self.interrupt.clear();
        self.flush();
        let outcome = match ended {
            crate::rascal::plain::Ended::Done => return Outcome::Ok,
            crate::rascal::plain::Ended::Interrupted => {
                self.interp.host.robot.stop();
                self.interrupted();
                Outcome::Interrupted
            }
            crate::rascal::plain::Ended::Failed(mut d) => {
                self.interp.host.robot.stop();
                let whole = self.plain_script.clone();
                let file = self
                    .sources
                    .add(format!("<rascal:{}>", self.entries), None, whole);
                if let Some(sp) = d.span.as_mut() {
                    sp.file = file;
                }
                self.report(&[*d]);
                Outcome::Failed
            }
        };
        self.plain_script.truncate(kept);
        outcome
    }

    fn meta(&mut self, line: &str) -> Outcome {
        let cmd = match meta::parse(line) {
            Ok(c) => c,
            Err(msg) => {
                self.report(&[Diagnostic::bare(msg)]);
                return Outcome::Failed;
            }
        };
        match cmd {
            Meta::Help => self.say(&meta::help_text()),
            Meta::Servos => match self.interp.host.robot.pod() {
                Some(pod) => {
                    let table = output::servo_table(pod);
                    self.say(&table)
                }
                None => {
                    let label = self.interp.host.robot.label();
                    self.say(&format!(
                        "{label}: this target has no simulated pod to show; use prop(servo, name)\n"
                    ))
                }
            },
            Meta::Time => {
                let line = output::time_text(self.interp.host.robot.now_ms());
                self.say(&format!("{line}\n"))
            }
            Meta::Trace(on) => {
                match on {
                    Some(true) => {
                        if let Some(t) = self.trace_parked.take() {
                            self.interp.host.trace = Some(t);
                        }
                    }
                    Some(false) => {
                        if let Some(t) = self.interp.host.trace.take() {
                            self.trace_parked = Some(t);
                        }
                    }
                    None => {}
                }
                let state = if self.interp.host.trace.is_some() {
                    "on"
                } else {
                    "off"
                };
                self.say(&format!("trace {state}\n"))
            }
            Meta::Rascal(on) => {
                let on = on.unwrap_or(!self.plain);
                self.plain = on;
                self.say(if on {
                    "plain Rascal: each entry runs with the Robix host rules (`:rascal off` for rsx)\n"
                } else {
                    "rsx: entries are rsx again\n"
                })
            }
            Meta::Load(path) => match Program::load(&path) {
                Ok(p) if p.is_plain(&RunOptions::default()) => {
                    // A plain script runs on its own, from the top.
                    let file = self.sources.add(p.name, p.path.as_deref(), p.text.as_str());
                    let exec = crate::rascal::engine::Exec::lines(
                        Arc::new(crate::rascal::script::Script::parse(&p.text)),
                        -1,
                        -1,
                    );
                    self.interrupt.clear();
                    let host = &mut self.interp.host;
                    let ended = crate::rascal::plain::Runner {
                        robot: host.robot.as_mut(),
                        trace: host.trace.as_mut().map(|t| t.as_mut() as &mut dyn Write),
                        interrupt: &self.interrupt,
                    }
                    .run(exec, file);
                    self.interrupt.clear();
                    self.flush();
                    match ended {
                        crate::rascal::plain::Ended::Done => Outcome::Ok,
                        crate::rascal::plain::Ended::Interrupted => {
                            self.interp.host.robot.stop();
                            self.interrupted();
                            Outcome::Interrupted
                        }
                        crate::rascal::plain::Ended::Failed(d) => {
                            self.interp.host.robot.stop();
                            self.report(&[*d]);
                            Outcome::Failed
                        }
                    }
                }
                Ok(p) => {
                    let file = self.sources.add(p.name, p.path.as_deref(), p.text.as_str());
                    self.run_file(file)
                }
                Err(msg) => {
                    self.report(&[Diagnostic::bare(msg)]);
                    Outcome::Failed
                }
            },
            Meta::Reset => Outcome::Reset,
            Meta::Quit => Outcome::Quit,
        }
    }

    /// A fresh session on the same robot: every definition is forgotten,
    /// the random generator starts again from the seed and the robot goes
    /// back to its initpos (on the simulator its properties are restored
    /// too). Robot time goes on: the robot is the same.
    pub fn reset(self) -> (Session, Outcome) {
        let old = self.interp;
        let mut old_host = old.host;
        let mut host = Host::new(old_host.robot, old_host.out, self.seed);
        host.set_interrupt(self.interrupt.clone());
        host.trace = old_host.trace;
        host.budget = std::mem::take(&mut old_host.budget);
        host.args = std::mem::take(&mut old_host.args);
        host.files.dir = old_host.files.dir.take();
        host.observer = old_host.observer.take();
        host.ext.insert(
            old_host
                .ext
                .remove::<crate::stdlib::msg::MsgState>()
                .unwrap_or_default(),
        );
        let mut interp = Interp::new(host);
        interp.vm.set_max_depth(old.vm.max_depth());
        let mut session = Session {
            resolver: crate::driver::loader::resolver(),
            interp,
            sources: self.sources,
            entries: self.entries,
            interrupt: self.interrupt,
            err: self.err,
            color: self.color,
            seed: self.seed,
            trace_parked: self.trace_parked,
            interactive: self.interactive,
            plain: self.plain,
            plain_script: String::new(),
            closed: self.closed,
        };
        session.interrupt.clear();
        let moved = session.interp.host.robot.reset();
        let interrupted = session.interrupt.clear();
        let outcome = match moved {
            // The REPL's robot is done when it returns (it never suspends).
            Ok(_) => session.say("reset: every definition is forgotten; the robot is at initpos\n"),
            Err(_) if interrupted => {
                session.interp.host.robot.stop();
                session.interrupted();
                Outcome::Interrupted
            }
            Err(e) => {
                session.interp.host.robot.stop();
                session.report(&[Diagnostic::bare(format!(
                    "reset: definitions are forgotten, but the robot could not go to initpos: {e}"
                ))]);
                Outcome::Failed
            }
        };
        (session, outcome)
    }

    /// Writes REPL output (tables, help) to the program's output stream.
    fn say(&mut self, text: &str) -> Outcome {
        let _ = self.interp.host.out.write_all(text.as_bytes());
        let _ = self.interp.host.out.flush();
        Outcome::Ok
    }

    fn interrupted(&mut self) {
        let text = if self.interactive {
            format!("\n{INTERRUPTED}")
        } else {
            INTERRUPTED.to_string()
        };
        self.message(&text);
        view::observe_stop(self.interp.host.observer.as_ref(), INTERRUPTED);
    }

    /// A one-line message on the diagnostics stream.
    fn message(&mut self, text: &str) {
        let _ = writeln!(self.err, "{text}");
        let _ = self.err.flush();
    }

    fn report(&mut self, diags: &[Diagnostic]) {
        let _ = diag::render_all(&self.sources, diags, self.color, &mut self.err);
        let _ = self.err.flush();
        view::observe_diagnostics(self.interp.host.observer.as_ref(), &self.sources, diags);
    }

    /// Flushes printed output and the trace (before a prompt is shown).
    pub fn flush(&mut self) {
        let _ = self.interp.host.out.flush();
        if let Some(t) = self.interp.host.trace.as_mut() {
            let _ = t.flush();
        }
    }
}

/// The meta command meant by an entry that is a word other tools use
/// (`exit`, `quit`, `help`), when it is not a name the session knows.
fn meta_hint(entry: &str) -> Option<&'static str> {
    let word = entry.trim().trim_end_matches("()").trim().to_ascii_lowercase();
    match word.as_str() {
        "exit" | "quit" | "bye" | "q" => Some("to leave the REPL, type `:quit` (or press Ctrl-D)"),
        "help" | "?" => Some("for help, type `:help`"),
        _ => None,
    }
}

#[cfg(test)]
mod meta_hint_tests {
    #[test]
    fn words_of_other_tools_point_at_meta_commands() {
        assert!(super::meta_hint("exit").is_some_and(|h| h.contains(":quit")));
        assert!(super::meta_hint(" Quit() ").is_some_and(|h| h.contains(":quit")));
        assert!(super::meta_hint("help").is_some_and(|h| h.contains(":help")));
        assert!(super::meta_hint("exit_code").is_none());
    }
}
