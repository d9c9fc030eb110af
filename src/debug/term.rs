//! `rsx debug FILE [-- ARGS]`: the engine in a terminal, with gdb-like
//! commands. Lines come from the REPL's line editor (history, completion)
//! when standard input is a terminal, and are read plainly when it is
//! piped (each echoed after the prompt, so the output reads as a
//! transcript). Ctrl-C while the program runs stops it where it is. At the end
//! `rsx debug` exits with the program's exit code.

use std::io::{self, IsTerminal, Write};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use crate::driver::exit::{EXIT_INTERRUPTED, EXIT_OK};
use crate::driver::options::RunOptions;
use crate::driver::program::Program;
use crate::repl::complete::ReplHelper;
use crate::repl::input::{history_path, Read, Reader};
use crate::sink::Sinks;
use crate::source::FileId;
use crate::sync::Interrupt;

use super::breakpoints::{Breakpoint, Wanted};
use super::engine::{Attend, Frontend, Resume, Session, Why};
use super::inspect::{FrameInfo, RobotPart, Scope, Stop};

/// The prompt.
pub const PROMPT: &str = "(rsx) ";

/// The commands, for `help`.
const HELP: &str = "\
break LINE [if EXPR]   stop at LINE (FILE:LINE in another file), when EXPR holds
delete [N]             remove breakpoint N (all of them without N)
info breakpoints       list the breakpoints
run                    start the program
continue (c)           go on to the next breakpoint
step (s)               go on to the next statement, into a call
next (n)               go on to the next statement of this function
finish                 go on until this function returns
print EXPR (p)         show the value of EXPR here
display EXPR           show the value of EXPR at every stop (watch it)
undisplay [N]          stop showing display N (all of them without N)
set NAME = EXPR        change a variable
where (bt)             the stack, innermost first
frame N                look at frame N of `where` (0: the innermost)
locals                 the variables of the frame
robot                  the servos, outputs, sensors and robot time
list [LINE]            the program around LINE (or where it stopped)
quit (q)               end the program and the debugger";

/// The terminal front end.
pub struct Term {
    reader: Reader,
    /// Ctrl-C asked for a pause.
    pause: Arc<AtomicBool>,
    /// The frame `print` and `locals` look at (an index into `where`).
    selected: usize,
    /// Where `list` goes on from.
    listed: Option<(FileId, u32)>,
    /// The expressions shown at every stop.
    displays: Vec<String>,
}

/// Runs `rsx debug`; the exit code.
pub fn run(program: &Program, opts: &RunOptions) -> i32 {
    let mut sinks = Sinks::stdio();
    let interactive = io::stdin().is_terminal();
    if !interactive {
        sinks.color = false;
    }
    let mut prepared = match super::launch::prepare(program, opts, &mut sinks) {
        Ok(p) => p,
        Err(code) => return code,
    };
    let reader = if interactive {
        let mut helper = ReplHelper::default();
        helper.refresh(&prepared.session.resolver);
        let history = history_path().map(|p| p.with_file_name("debug_history"));
        match Reader::editor_with(helper, history) {
            Ok(r) => r,
            Err(msg) => {
                eprintln!("error: {msg}");
                return crate::driver::exit::EXIT_ERROR;
            }
        }
    } else {
        Reader::piped(Box::new(io::stdin().lock()))
    };
    // As pdb does: an error nothing catches stops the program where it is
    // raised, to be looked at, before it ends it.
    prepared.session.exceptions.uncaught = true;
    let pause = Arc::new(AtomicBool::new(false));
    install_ctrlc(
        pause.clone(),
        prepared.session.attention.clone(),
        opts.interrupt.clone(),
    );
    let mut term = Term {
        reader,
        pause,
        selected: 0,
        listed: None,
        displays: Vec::new(),
    };
    if interactive {
        println!(
            "rsx debug {}: `break LINE`, then `run`; `help` lists the commands.",
            program.name
        );
    }
    if !term.before_run(&mut prepared.session) {
        return EXIT_OK;
    }
    let (code, _) = super::launch::run(prepared, term, &mut sinks);
    let _ = io::stderr().flush();
    println!("the program ended with exit code {code}");
    code
}

/// Ctrl-C while the program runs stops it (a pause); a second one before
/// it has stopped ends it.
fn install_ctrlc(pause: Arc<AtomicBool>, attention: Arc<AtomicBool>, interrupt: Option<Interrupt>) {
    let _ = ctrlc::set_handler(move || {
        if pause.swap(true, Ordering::SeqCst) {
            match &interrupt {
                Some(i) => {
                    i.raise();
                }
                None => std::process::exit(EXIT_INTERRUPTED),
            }
        }
        attention.store(true, Ordering::SeqCst);
    });
}

/// A command's word and the rest of its line.
fn split(line: &str) -> (&str, &str) {
    let line = line.trim();
    match line.split_once(char::is_whitespace) {
        Some((w, rest)) => (w, rest.trim()),
        None => (line, ""),
    }
}

impl Term {
    /// Reads a line; `None` at the end of the input.
    fn read(&mut self) -> Option<String> {
        loop {
            match self.reader.read(PROMPT) {
                Ok(Read::Line(l)) => {
                    if !self.reader.interactive() {
                        // A piped session reads as a transcript.
                        println!("{PROMPT}{l}");
                    } else if !l.trim().is_empty() {
                        self.reader.add_history(&l);
                    }
                    return Some(l);
                }
                Ok(Read::Interrupted) => continue,
                Ok(Read::NotUtf8(n)) => println!("line {n} of the input is not UTF-8 text"),
                Ok(Read::Eof) => return None,
                Err(e) => {
                    println!("cannot read the input: {e}");
                    return None;
                }
            }
        }
    }

    /// The commands before `run`; false when the session ends there.
    fn before_run(&mut self, session: &mut Session) -> bool {
        loop {
            let _ = io::stdout().flush();
            let Some(line) = self.read() else {
                return false;
            };
            let (word, rest) = split(&line);
            match word {
                "" => {}
                "run" | "r" => return true,
                "quit" | "q" => return false,
                "help" | "h" => println!("{HELP}"),
                "list" | "l" => self.list(session, None, rest),
                _ => {
                    if !self.breakpoint_command(session, word, rest) {
                        println!("the program is not running yet: `run` starts it");
                    }
                }
            }
        }
    }

    /// `break`, `delete`, `info breakpoints`; false for another command.
    fn breakpoint_command(&mut self, session: &mut Session, word: &str, rest: &str) -> bool {
        match word {
            "break" | "b" => self.add_break(session, rest),
            "delete" | "d" => {
                if rest.is_empty() {
                    session.breakpoints.clear();
                    println!("deleted every breakpoint");
                } else {
                    match rest.parse::<u32>() {
                        Ok(id) if session.breakpoints.delete(id) => println!("deleted breakpoint {id}"),
                        _ => println!("there is no breakpoint {rest}"),
                    }
                }
            }
            "info" if rest == "breakpoints" || rest == "break" || rest == "b" => {
                let all: Vec<Breakpoint> = session.breakpoints.list().cloned().collect();
                if all.is_empty() {
                    println!("no breakpoints");
                }
                for b in all {
                    let at = match b.line {
                        Some(l) => format!("{}:{l}", session.sources.name(b.file)),
                        None => format!("{}:{} (no code)", session.sources.name(b.file), b.asked),
                    };
                    let cond = b.condition.map(|c| format!(" if {c}")).unwrap_or_default();
                    println!("{} at {at}{cond}, reached {} time(s)", b.id, b.count);
                }
            }
            _ => return false,
        }
        true
    }

    /// `break [FILE:]LINE [if EXPR]`.
    fn add_break(&mut self, session: &mut Session, rest: &str) {
        let (place, condition) = match rest.split_once(" if ") {
            Some((p, c)) => (p.trim(), Some(c.trim().to_string())),
            None => (rest.trim(), None),
        };
        let (file, line) = match place.rsplit_once(':') {
            Some((f, l)) => (session.file_of(f), l),
            None => (self.listed.map(|(f, _)| f).or(Some(session.main_file)), place),
        };
        let (Some(file), Ok(line)) = (file, line.parse::<u32>()) else {
            println!("write `break LINE` or `break FILE:LINE` (the file must be part of the program)");
            return;
        };
        let wanted = Wanted {
            line,
            condition,
            hits: None,
        };
        let added = session.breakpoints.add(file, &wanted, &session.code_lines);
        match added {
            Ok(b) => {
                let name = session.sources.name(file).to_string();
                match (b.line, b.message()) {
                    (Some(l), None) => println!("breakpoint {} at {name}:{l}", b.id),
                    (Some(l), Some(m)) => println!("breakpoint {} at {name}:{l} ({m})", b.id),
                    (None, Some(m)) => println!("breakpoint {} not set: {m}", b.id),
                    (None, None) => {}
                }
            }
            Err(m) => println!("{m}"),
        }
    }

    /// `list [LINE]`: ten lines around LINE, or around where the frame
    /// is; `list` again goes on with the next ten.
    fn list(&mut self, session: &mut Session, here: Option<(FileId, u32)>, rest: &str) {
        let file = here.map(|(f, _)| f).unwrap_or(session.main_file);
        let from = match (rest.parse::<u32>(), self.listed) {
            (Ok(l), _) => l.saturating_sub(5),
            (Err(_), Some((f, last))) if f == file && rest.is_empty() => last + 1,
            _ => here.map(|(_, l)| l).unwrap_or(1).saturating_sub(5),
        }
        .max(1);
        let last = session.line_count(file);
        if from > last {
            let name = session.sources.name(file).to_string();
            println!("(the end of {name})");
            return;
        }
        let to = (from + 9).min(last);
        for n in from..=to {
            let text = session.line_text(file, n).unwrap_or_default();
            let mark = if here.is_some_and(|(f, l)| f == file && l == n) {
                '>'
            } else {
                ' '
            };
            println!("{mark}{n:>4}  {}", text.trim_end());
        }
        self.listed = Some((file, to));
    }

    /// Where the program stopped, as the stop is announced.
    fn announce(&mut self, stop: &mut Stop<'_, '_>, top: &FrameInfo) {
        match &stop.why {
            Why::Breakpoint(ids) => {
                let ids: Vec<String> = ids.iter().map(u32::to_string).collect();
                let s = if ids.len() == 1 { "" } else { "s" };
                println!("breakpoint{s} {}: {}", ids.join(", "), place(top));
            }
            Why::Exception { message, uncaught } => {
                let how = if *uncaught {
                    "not caught"
                } else {
                    "caught by a try"
                };
                println!("error ({how}): {message}");
                println!("{}", place(top));
            }
            Why::Pause => println!("paused: {}", place(top)),
            Why::Entry | Why::Step => println!("{}", place(top)),
        }
        if stop.session.real_arm && matches!(stop.why, Why::Breakpoint(_) | Why::Pause) {
            println!("(the arm finished its last command: it is never stopped mid-move)");
        }
        let text = stop.session.line_text(top.file, top.line).unwrap_or_default();
        println!("{:>5}  {}", top.line, text.trim_end());
    }

    /// The displayed expressions' values in frame `index`.
    fn show_displays(&mut self, stop: &mut Stop<'_, '_>, index: usize) {
        for (i, e) in self.displays.iter().enumerate() {
            match stop.evaluate(index, e) {
                Ok(v) => println!("{}: {e} = {}", i + 1, super::inspect::shown(&v)),
                Err(err) => println!("{}: {e}: {err}", i + 1),
            }
        }
    }

    /// `robot`: the robot scope, servos with their target and speed.
    fn robot(&mut self, stop: &mut Stop<'_, '_>) {
        let scopes = stop.scopes(stop.top());
        let Some(&(_, handle)) = scopes.iter().find(|(s, _)| *s == Scope::Robot) else {
            return;
        };
        for v in stop.variables(handle).unwrap_or_default() {
            let part = stop.part(v.reference);
            if matches!(part, Some(RobotPart::Servo(_))) {
                let parts = stop.variables(v.reference).unwrap_or_default();
                let get = |n: &str| {
                    parts
                        .iter()
                        .find(|p| p.name == n)
                        .map(|p| p.value.clone())
                        .unwrap_or_default()
                };
                println!(
                    "{}: {} (target {}, speed {}, min {}, max {})",
                    v.name,
                    v.value,
                    get("target"),
                    get("speed"),
                    get("minpos"),
                    get("maxpos")
                );
            } else {
                println!("{}: {}", v.name, v.value);
                if part == Some(RobotPart::Inbox) {
                    for m in super::robot_scope::messages(stop) {
                        println!("  {m}");
                    }
                }
            }
        }
    }

    fn locals(&mut self, stop: &mut Stop<'_, '_>, frame: usize) {
        let scopes = stop.scopes(frame);
        let Some(&(_, handle)) = scopes.iter().find(|(s, _)| *s == Scope::Locals) else {
            return;
        };
        let vars = stop.variables(handle).unwrap_or_default();
        if vars.is_empty() {
            println!("no variables here");
        }
        for v in vars {
            println!("{} = {}", v.name, v.value);
        }
    }
}

/// `NAME at FILE:LINE`.
fn place(f: &FrameInfo) -> String {
    format!("{} at {}:{}", f.name, f.file_name, f.line)
}

impl Frontend for Term {
    fn stopped(&mut self, stop: &mut Stop<'_, '_>) -> Resume {
        let _ = stop.paused.host().out.flush();
        let frames = stop.frames();
        let Some(top) = frames.first().cloned() else {
            return Resume::Continue;
        };
        self.selected = 0;
        self.listed = None;
        self.announce(stop, &top);
        self.show_displays(stop, top.index);
        loop {
            let _ = io::stdout().flush();
            let Some(line) = self.read() else {
                return Resume::Kill;
            };
            let (word, rest) = split(&line);
            let frame = frames.get(self.selected).unwrap_or(&top).clone();
            match word {
                "" => {}
                "continue" | "c" | "run" | "r" => return Resume::Continue,
                "step" | "s" => return Resume::StepIn,
                "next" | "n" => return Resume::Next,
                "finish" | "fin" => return Resume::StepOut,
                "quit" | "q" | "kill" => return Resume::Kill,
                "help" | "h" => println!("{HELP}"),
                "print" | "p" => match stop.evaluate(frame.index, rest) {
                    Ok(v) => println!("{}", super::inspect::shown(&v)),
                    Err(e) => println!("error: {e}"),
                },
                "display" if rest.is_empty() => self.show_displays(stop, frame.index),
                "display" => {
                    self.displays.push(rest.to_string());
                    let n = self.displays.len();
                    match stop.evaluate(frame.index, rest) {
                        Ok(v) => println!("{n}: {rest} = {}", super::inspect::shown(&v)),
                        Err(e) => println!("{n}: {rest}: {e}"),
                    }
                }
                "undisplay" => match rest.parse::<usize>() {
                    Ok(n) if n >= 1 && n <= self.displays.len() => {
                        self.displays.remove(n - 1);
                    }
                    _ if rest.is_empty() => self.displays.clear(),
                    _ => println!("there is no display {rest}"),
                },
                "set" => match super::eval::set(stop, frame.index, rest) {
                    Ok(v) => println!(
                        "{} = {}",
                        rest.split('=').next().unwrap_or("").trim(),
                        super::inspect::shown(&v)
                    ),
                    Err(e) => println!("error: {e}"),
                },
                "where" | "bt" | "backtrace" => {
                    for f in &frames {
                        println!("{}:{} in {}", f.file_name, f.line, f.name);
                    }
                }
                "frame" | "f" => match rest.parse::<usize>() {
                    Ok(n) if n < frames.len() => {
                        self.selected = n;
                        if let Some(f) = frames.get(n) {
                            println!("#{n} {}", place(f));
                        }
                    }
                    _ => println!("there is no frame {rest}: `where` lists them, 0 first"),
                },
                "locals" | "info" if word == "locals" || rest == "locals" => self.locals(stop, frame.index),
                "robot" => self.robot(stop),
                "list" | "l" => self.list(stop.session, Some((frame.file, frame.line)), rest),
                _ => {
                    if !self.breakpoint_command(stop.session, word, rest) {
                        println!("unknown command `{word}`: `help` lists the commands");
                    }
                }
            }
        }
    }

    fn attend(&mut self, _session: &mut Session) -> Attend {
        if self.pause.swap(false, Ordering::SeqCst) {
            Attend::Pause
        } else {
            Attend::Go
        }
    }
}
