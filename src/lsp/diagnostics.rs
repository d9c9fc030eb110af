//! Diagnostics as you type: exactly what `rsx check` reports — the same
//! front end ([`crate::driver::program::load_program`], and for plain
//! Rascal the Nexus engine's walk) — turned into LSP diagnostics. A
//! diagnostic keeps its range (in UTF-16 positions), its message, the
//! label under its span, its hint (`help: did you mean ...`) and its
//! notes; its other labels become related information. An error in a file
//! the document imports is shown on the document's `import` of it, with
//! the place in that file as related information.

use std::path::Path;
use std::str::FromStr;
use std::sync::Arc;
use std::time::{Duration, Instant};

use lsp_types::{DiagnosticRelatedInformation, DiagnosticSeverity, Location, Range, Uri};

use super::lines::Lines;
use crate::ast::{ImportTarget, StmtKind};
use crate::diag::{Diagnostic, Severity};
use crate::driver::program::{load_program, Program};
use crate::source::{FileId, SourceMap, Span};

/// How long the walk of a plain-Rascal script may take (a macro that runs
/// a macro a million times, each a million times, is a legal script).
const PLAIN_CHECK_TIME: Duration = Duration::from_secs(3);

/// The front end's diagnostics of one document, with the sources their
/// spans point into.
pub struct Checked {
    pub sources: SourceMap,
    pub diags: Vec<Diagnostic>,
    pub file: FileId,
}

/// Checks a document as `rsx check` would (`plain`: as a `.rbx` script).
pub fn check(name: &str, path: Option<&Path>, text: &str, plain: bool) -> Checked {
    let program = Program {
        name: name.to_string(),
        path: path.map(Path::to_path_buf),
        text: text.to_string(),
    };
    if plain {
        return check_plain(&program);
    }
    match load_program(&program) {
        Ok(loaded) => Checked {
            sources: loaded.sources,
            diags: Vec::new(),
            file: FileId(0),
        },
        Err(r) => Checked {
            sources: r.sources,
            diags: r.diags,
            file: FileId(0),
        },
    }
}

/// `rsx check` of a plain script (`driver::plain::check_program`), with a
/// deadline: a walk that takes longer is stopped, and reports nothing.
fn check_plain(program: &Program) -> Checked {
    use crate::rascal::engine::Exec;
    use crate::rascal::plain::{Ended, Runner};
    use crate::rascal::script::Script;
    use crate::robot::clock::VirtualClock;
    use crate::robot::pod::PodConfig;
    use crate::robot::sim::SimRobot;
    use crate::sync::Interrupt;

    let (sources, file) = program.sources();
    let mut sim = SimRobot::new(PodConfig::classic(), Box::new(VirtualClock::new()));
    let exec = Exec::lines(Arc::new(Script::parse(&program.text)), -1, -1).forever_once();
    let stop = Interrupt::new();
    let done = Interrupt::new();
    let watchdog = {
        let (stop, done) = (stop.clone(), done.clone());
        let end = Instant::now() + PLAIN_CHECK_TIME;
        // One wait, ended early when the walk is done.
        std::thread::spawn(move || {
            done.sleep_until(end);
            stop.raise();
        })
    };
    let ended = Runner {
        robot: &mut sim,
        trace: None,
        interrupt: &stop,
    }
    .run(exec, file);
    done.raise();
    let _ = watchdog.join();
    let diags = match ended {
        Ended::Failed(d) => vec![*d],
        _ => Vec::new(),
    };
    Checked { sources, diags, file }
}

/// The LSP form of the diagnostics of a document whose text is `text`.
pub fn to_lsp(checked: &Checked, text: &str, lines: &Lines) -> Vec<lsp_types::Diagnostic> {
    checked
        .diags
        .iter()
        .map(|d| convert(checked, d, text, lines))
        .collect()
}

fn convert(checked: &Checked, d: &Diagnostic, text: &str, lines: &Lines) -> lsp_types::Diagnostic {
    let mut related = Vec::new();
    let range = match d.span {
        Some(s) if s.file == checked.file => lines.range(text, s.start as usize, s.end as usize),
        Some(s) => {
            // In an imported file: on the import that brings it.
            if let Some(loc) = location(&checked.sources, s) {
                related.push(DiagnosticRelatedInformation {
                    location: loc,
                    message: d.label.clone().unwrap_or_else(|| d.message.clone()),
                });
            }
            import_of(checked, s.file, text).map_or_else(Range::default, |(a, b)| lines.range(text, a, b))
        }
        None => Range::default(),
    };
    for (s, label) in &d.labels {
        let loc = if s.file == checked.file {
            uri_of(&checked.sources, s.file).map(|uri| Location {
                uri,
                range: lines.range(text, s.start as usize, s.end as usize),
            })
        } else {
            location(&checked.sources, *s)
        };
        if let Some(location) = loc {
            related.push(DiagnosticRelatedInformation {
                location,
                message: label.clone(),
            });
        }
    }
    let mut message = d.message.clone();
    if let Some(label) = d.label.as_deref().filter(|l| *l != d.message) {
        message.push_str(&format!("\n{label}"));
    }
    if d.span.is_some_and(|s| s.file != checked.file) {
        let name = d.span.map_or("", |s| checked.sources.name(s.file));
        message = format!("in {name}: {message}");
    }
    if let Some(hint) = &d.hint {
        message.push_str(&format!("\nhelp: {hint}"));
    }
    for note in &d.notes {
        message.push_str(&format!("\nnote: {note}"));
    }
    lsp_types::Diagnostic {
        range,
        severity: Some(match d.severity {
            Severity::Error => DiagnosticSeverity::ERROR,
            Severity::Warning => DiagnosticSeverity::WARNING,
        }),
        source: Some("rsx".to_string()),
        message,
        related_information: (!related.is_empty()).then_some(related),
        ..Default::default()
    }
}

/// The URI of a file of the check (a file with a path).
fn uri_of(sources: &SourceMap, file: FileId) -> Option<Uri> {
    let path = sources.get(file)?.path.as_deref()?;
    let abs = if path.is_absolute() {
        path.to_path_buf()
    } else {
        std::env::current_dir().ok()?.join(path)
    };
    super::uri::from_path(&abs).or_else(|| Uri::from_str("untitled:document").ok())
}

/// Where a span of another file is, as a location.
fn location(sources: &SourceMap, s: Span) -> Option<Location> {
    let uri = uri_of(sources, s.file)?;
    let text = sources.text(s.file);
    let lines = Lines::new(text);
    Some(Location {
        uri,
        range: lines.range(text, s.start as usize, s.end as usize),
    })
}

/// The byte range of the document's `import` that brings `file` (the
/// first `import "…"` whose path is that file's, else the first import).
fn import_of(checked: &Checked, file: FileId, text: &str) -> Option<(usize, usize)> {
    let parsed = crate::parser::parse(text, checked.file);
    let target = checked.sources.get(file).and_then(|f| f.path.clone());
    let imports: Vec<(Span, Option<String>)> = parsed
        .block
        .iter()
        .filter_map(|s| match &s.kind {
            StmtKind::Import(ImportTarget::File(p, span)) => Some((*span, Some(p.clone()))),
            StmtKind::Import(ImportTarget::Module(n)) => Some((n.span, None)),
            _ => None,
        })
        .collect();
    let matching = imports.iter().find(|(_, p)| match (p, &target) {
        (Some(p), Some(t)) => t.ends_with(p),
        _ => false,
    });
    matching
        .or(imports.first())
        .map(|(s, _)| (s.start as usize, s.end as usize))
}
