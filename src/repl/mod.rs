//! `rsx repl`: interactive control of a robot, one line at a time (the
//! Robix Nexway GUI's teach mode and line-by-line runner, in a terminal).
//!
//! - [`session`]: the shared resolver and interpreter, running entries;
//! - [`input`]: reading lines (rustyline on a terminal, plain lines from a
//!   pipe) and gathering them into complete entries;
//! - [`complete`]: Tab completion;
//! - [`meta`]: the `:` commands;
//! - [`output`]: results, the `:servos` table, the `:time` line.
//!
//! On a terminal: prompts, line editing, history in
//! `$XDG_DATA_HOME/rsx/history`, Ctrl-C stops a running command (and the
//! robot) and returns to the prompt, Ctrl-D leaves. With standard input not
//! a terminal: no prompts and no colour; lines are run in order, errors go
//! to stderr, and the exit code is 1 when any entry failed.

pub mod complete;
pub mod input;
pub mod meta;
pub mod output;
pub mod session;

use std::io::{self, IsTerminal, Write};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use crate::driver::exit::{EXIT_ERROR, EXIT_INTERRUPTED, EXIT_OK};
use crate::driver::options::RunOptions;
use crate::sink::Sinks;
use crate::sync::Interrupt;
use complete::ReplHelper;
use input::{Gather, Read, Reader, CONTINUE, MAX_ENTRY_BYTES, MAX_ENTRY_LINES, PROMPT};
use session::{Outcome, Session};

/// Runs the REPL on standard input; returns the exit code.
pub fn run(opts: &RunOptions) -> i32 {
    let interactive = io::stdin().is_terminal();
    let interrupt = opts.interrupt.clone().unwrap_or_default();
    let running = Arc::new(AtomicBool::new(false));
    install_ctrlc(interactive, interrupt.clone(), running.clone());
    let mut sinks = Sinks::stdio();
    if !interactive {
        sinks.color = false;
    }
    let mut session = match Session::new(opts, sinks, interrupt) {
        Ok(s) => s,
        Err(msg) => {
            eprintln!("error: {msg}");
            return EXIT_ERROR;
        }
    };
    let reader = if interactive {
        match Reader::editor(ReplHelper::default()) {
            Ok(r) => r,
            Err(msg) => {
                eprintln!("error: {msg}");
                return EXIT_ERROR;
            }
        }
    } else {
        Reader::piped(Box::new(io::stdin().lock()))
    };
    session.interactive = interactive;
    if interactive {
        println!(
            "rsx {} on {} ({}). Type :help for help, Ctrl-D to leave.",
            env!("CARGO_PKG_VERSION"),
            session.interp.host.robot.label(),
            opts.target.name()
        );
    }
    run_loop(session, reader, &running)
}

/// Ctrl-C sets the interrupt flag, which stops the running entry. On a
/// terminal Ctrl-C at the prompt is a key the line editor reads; with piped
/// input, Ctrl-C while no entry runs ends the REPL.
fn install_ctrlc(interactive: bool, interrupt: Interrupt, running: Arc<AtomicBool>) {
    // Fails only when a handler is already installed (the process already
    // reacts to Ctrl-C then).
    let _ = ctrlc::set_handler(move || {
        if !interactive && !running.load(Ordering::SeqCst) {
            std::process::exit(EXIT_INTERRUPTED);
        }
        interrupt.raise();
    });
}

/// What reading one entry gave.
enum Entry {
    Text(String),
    /// Nothing to run (Ctrl-C, an empty line, an input error already shown).
    Skip {
        failed: bool,
    },
    /// No more input (`failed`: it broke off with an error).
    End {
        failed: bool,
    },
}

/// The read-eval-print loop. Returns the exit code.
pub fn run_loop(mut session: Session, mut reader: Reader, running: &AtomicBool) -> i32 {
    let interactive = reader.interactive();
    let mut failed = false;
    loop {
        session.flush();
        if let Some(h) = reader.helper_mut() {
            h.refresh(session.resolver());
        }
        let entry = match read_entry(&mut reader, session.is_plain()) {
            Entry::Text(t) => t,
            Entry::Skip { failed: f } => {
                failed |= f;
                continue;
            }
            Entry::End { failed: f } => {
                failed |= f;
                break;
            }
        };
        reader.add_history(&entry);
        running.store(true, Ordering::SeqCst);
        let mut outcome = session.eval(&entry);
        if outcome == Outcome::Reset {
            (session, outcome) = session.reset();
        }
        running.store(false, Ordering::SeqCst);
        if session.output_closed() {
            // Nobody reads the output any more (`rsx repl | head`).
            return EXIT_OK;
        }
        match outcome {
            Outcome::Ok | Outcome::Reset => {}
            Outcome::Failed => failed = true,
            Outcome::Interrupted => {
                failed = true;
                if !interactive {
                    session.flush();
                    return EXIT_INTERRUPTED;
                }
            }
            Outcome::Quit => break,
        }
    }
    session.flush();
    if failed && !interactive {
        EXIT_ERROR
    } else {
        EXIT_OK
    }
}

/// The prompt in plain-Rascal mode (`:rascal`).
const PLAIN_PROMPT: &str = "rbx> ";

/// Reads lines until they make a complete entry (in plain-Rascal mode:
/// until every `macro` definition has its `end`).
fn read_entry(reader: &mut Reader, plain: bool) -> Entry {
    let interactive = reader.interactive();
    let first = match read_line(reader, if plain { PLAIN_PROMPT } else { PROMPT }) {
        Ok(Read::Line(l)) => l,
        Ok(Read::Interrupted) => {
            eprintln!("(Ctrl-C stops a running command; Ctrl-D or :quit leaves)");
            return Entry::Skip { failed: false };
        }
        Ok(Read::Eof) => {
            if interactive {
                println!();
            }
            return Entry::End { failed: false };
        }
        Ok(Read::NotUtf8(_)) => return Entry::Skip { failed: true },
        Err(end) => return end,
    };
    let mut entry = Gather::new(first);
    let more = |e: &Gather| {
        if plain && !crate::repl::input::is_meta(e.text()) {
            crate::rascal::script::open_definition(e.text())
        } else {
            e.needs_more()
        }
    };
    while more(&entry) {
        if entry.len() > MAX_ENTRY_BYTES || entry.lines() >= MAX_ENTRY_LINES {
            eprintln!(
                "error: this entry is longer than {MAX_ENTRY_LINES} lines or {MAX_ENTRY_BYTES} bytes \
                 and still unfinished; it was dropped (use :load FILE for long programs)"
            );
            return Entry::Skip { failed: true };
        }
        match read_line(reader, CONTINUE) {
            Ok(Read::Line(l)) => entry.push(&l),
            // Ctrl-C abandons the unfinished entry.
            Ok(Read::Interrupted) => return Entry::Skip { failed: false },
            Ok(Read::Eof) if interactive => {
                println!();
                return Entry::End { failed: false };
            }
            // The piped input ended inside the entry: run it, so its
            // syntax error is reported.
            Ok(Read::Eof) => break,
            Ok(Read::NotUtf8(_)) => return Entry::Skip { failed: true },
            Err(end) => return end,
        }
    }
    if entry.text().trim().is_empty() {
        return Entry::Skip { failed: false };
    }
    Entry::Text(entry.into_text())
}

/// Reads one line; input errors are reported here (an unreadable line is
/// skipped, a broken input ends the session).
fn read_line(reader: &mut Reader, prompt: &str) -> Result<Read, Entry> {
    let _ = io::stdout().flush();
    match reader.read(prompt) {
        Ok(Read::NotUtf8(n)) => {
            eprintln!("error: line {n} of the input is not UTF-8 text; it was skipped");
            Ok(Read::NotUtf8(n))
        }
        Ok(r) => Ok(r),
        Err(e) if e.kind() == io::ErrorKind::InvalidData => {
            eprintln!("error: {e}; it was skipped");
            Err(Entry::Skip { failed: true })
        }
        Err(e) => {
            eprintln!("error: cannot read the input: {e}");
            Err(Entry::End { failed: true })
        }
    }
}
