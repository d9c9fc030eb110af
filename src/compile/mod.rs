//! `rsx compile`: a whole plain Rascal script equivalent to a program.
//!
//! The program runs once on a [`Recorder`](recorder::Recorder): all
//! computation is evaluated, loops unrolled and functions inlined simply by
//! running them, and every command is validated on the simulated pod.
//! Macros whose bodies are plain Rascal stay `macro … end` definitions,
//! called as `name N`; other macros are inlined. A program that reads a
//! sensor or the clock is refused with an error at the first such read.
//!
//! Output follows docs/rascal.md ("Writing plain Rascal"): lower case, one command per line, single
//! spaces, lists as `1,2,3`, groups joined by `, `, no `:` separators, no
//! `pause`, and macro names that a real Nexus cannot misread.

pub mod recorder;

use std::collections::{HashMap, HashSet};
use std::fmt::Write as _;

use crate::diag::{self, Diagnostic};
use crate::driver::exit::{self, EXIT_ERROR, EXIT_OK};
use crate::driver::options::RunOptions;
use crate::driver::program::{load_program, Loaded, Program};
use crate::driver::target::sim;
use crate::robot::clock::VirtualClock;
use crate::sink::Sinks;
use crate::source::{SourceMap, Span};
use crate::vocab::words::native_words;
use recorder::{Line, Recorder, Recording};
use std::cell::RefCell;
use std::rc::Rc;

/// Words a Nexus reads as its own commands (docs/nexus.md, "How a Nexus runs a script"): a macro name
/// may not be one of these nor start with a native command's prefix
/// ([`native_words`], the Nexus's own list).
const HOST_WORDS: &[&str] = &["end", "wait", "pause", "macro"];

/// A macro name the Nexus will run as a macro call.
fn safe_name(name: &str) -> bool {
    !HOST_WORDS.contains(&name) && !native_words().any(|p| name.starts_with(p))
}

/// Picks Rascal names for the recorded macros (renaming unsafe ones).
fn rascal_names(defs: &[recorder::MacroDef]) -> HashMap<String, String> {
    let taken: HashSet<&str> = defs.iter().map(|d| d.name.as_str()).collect();
    let mut used: HashSet<String> = HashSet::new();
    let mut out = HashMap::new();
    for d in defs {
        let mut name = d.name.clone();
        if !safe_name(&name) {
            let mut k = 0;
            name = format!("m_{}", d.name);
            while taken.contains(name.as_str()) || used.contains(&name) || !safe_name(&name) {
                k += 1;
                name = format!("m{k}_{}", d.name);
            }
        }
        used.insert(name.clone());
        out.insert(d.name.clone(), name);
    }
    out
}

fn write_line(out: &mut String, line: &Line, names: &HashMap<String, String>, annotate: Option<&SourceMap>) {
    let origin = match line {
        Line::Cmd(_, s) | Line::Call(_, _, s) => *s,
    };
    if let Some(map) = annotate {
        annotation(out, map, origin);
    }
    match line {
        Line::Cmd(cmd, _) => {
            let _ = writeln!(out, "{cmd}");
        }
        Line::Call(name, count, _) => {
            let n = names.get(name).map(String::as_str).unwrap_or(name);
            match count {
                1 => {
                    let _ = writeln!(out, "{n}");
                }
                c if *c <= 0 => {
                    let _ = writeln!(out, "{n} 0");
                }
                c => {
                    let _ = writeln!(out, "{n} {c}");
                }
            }
        }
    }
}

fn annotation(out: &mut String, map: &SourceMap, span: Span) {
    if map.get(span.file).is_none() || (span.start == 0 && span.end == 0) {
        return;
    }
    let (line, _) = map.line_col(span.file, span.start);
    let name = map.name(span.file);
    let short = std::path::Path::new(name)
        .file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_else(|| name.to_string());
    let _ = writeln!(out, "# {short}:{line}");
}

/// The plain script from a finished recording.
fn render(rec: &Recording, annotate: Option<&SourceMap>) -> String {
    let names = rascal_names(&rec.defs);
    let mut out = String::new();
    for d in &rec.defs {
        if let Some(map) = annotate {
            annotation(&mut out, map, d.origin);
        }
        let _ = writeln!(out, "macro {}", names.get(&d.name).unwrap_or(&d.name));
        for line in &d.body {
            write_line(&mut out, line, &names, annotate);
        }
        out.push_str("end\n");
    }
    for line in &rec.top {
        write_line(&mut out, line, &names, annotate);
    }
    out
}

/// Compiles a program; on success the script goes to `sinks.emit`.
/// Returns the exit code.
pub fn compile_program(program: &Program, opts: &RunOptions, annotate: bool, mut sinks: Sinks) -> i32 {
    let fail = |sources: &SourceMap, diags: &[Diagnostic], sinks: &mut Sinks| {
        let _ = diag::render_all(sources, diags, sinks.color, &mut sinks.err);
        EXIT_ERROR
    };
    if program.is_plain(opts) {
        return crate::driver::plain::compile_program(program, opts, sinks);
    }
    let Loaded {
        sources,
        resolver,
        mut chunk,
    } = match load_program(program) {
        Ok(l) => l,
        Err(r) => return fail(&r.sources, &r.diags, &mut sinks),
    };
    let warnings = std::mem::take(&mut chunk.warnings);
    let _ = diag::render_all(&sources, &warnings, sinks.color, &mut sinks.err);
    let mut opts = opts.clone();
    opts.arena |= resolver.imports_module("world");
    let sim = match sim::simulator(&opts, Box::new(VirtualClock::new())) {
        Ok(s) => s,
        Err(m) => return fail(&sources, &[Diagnostic::bare(m)], &mut sinks),
    };
    let recording = Rc::new(RefCell::new(Recording::default()));
    let recorder = Recorder::new(sim, recording.clone());
    // What the program prints is not part of the script: it goes to the
    // diagnostics stream.
    let out = std::mem::replace(&mut sinks.err, Box::new(std::io::sink()));
    let interrupt = opts.interrupt.clone().unwrap_or_default();
    let mut interp = opts.interp(Box::new(recorder), out, interrupt);
    interp.host.files.no_writes = Some(
        "`rsx compile` writes no files: the compiled script is all it produces (run the program to write it)"
            .into(),
    );
    let result = interp.run_limited(chunk);
    let _ = interp.host.out.flush();
    sinks.err = std::mem::replace(&mut interp.host.out, Box::new(std::io::sink()));
    // A program that does not run to its end has no script: a halt or an
    // interruption is an error here too, said as a run would say it.
    if let Err(e) = result {
        let d = match exit::stopped(&e.kind).line {
            Some(line) => Diagnostic::bare(line),
            None => e.to_diagnostic(),
        };
        return fail(&sources, &[d], &mut sinks);
    }
    if recording.borrow().top.is_empty() {
        let mut d = Diagnostic::bare(format!(
            "{} makes no robot command: the compiled script is empty",
            program.name
        ));
        d.severity = diag::Severity::Warning;
        let _ = diag::render_all(&sources, &[d], sinks.color, &mut sinks.err);
    }
    let text = render(&recording.borrow(), annotate.then_some(&sources));
    if let Err(e) = sinks
        .emit
        .write_all(text.as_bytes())
        .and_then(|_| sinks.emit.flush())
    {
        if sinks.closed.is_set() {
            return EXIT_OK;
        }
        return fail(
            &sources,
            &[Diagnostic::bare(format!("cannot write the compiled script: {e}"))],
            &mut sinks,
        );
    }
    EXIT_OK
}

use std::io::Write as _;
