//! Diagnostics: the one error type every stage produces, and its rendering.
//!
//! Lexer, parser, resolver and interpreter all report problems as a
//! [`Diagnostic`]; [`render`] turns them into ariadne reports (byte-indexed
//! spans, file:line:col header, underlined source, message and hint).
//! Long source lines are cut around the place shown ([`cut`]).

mod cut;

use std::collections::HashMap;
use std::fmt;
use std::io::{self, IsTerminal, Write};
use std::rc::Rc;

use ariadne::{Cache, Color, Config, IndexType, Label, Report, ReportKind, Source};

use crate::source::{FileId, SourceMap, Span};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Severity {
    Error,
    Warning,
}

/// A problem found in a program, with where it is and what might help.
#[derive(Clone, Debug, PartialEq)]
pub struct Diagnostic {
    pub severity: Severity,
    pub message: String,
    pub span: Option<Span>,
    /// Text under the primary span (defaults to the message).
    pub label: Option<String>,
    /// Secondary spans ("defined here", "while running this macro").
    pub labels: Vec<(Span, String)>,
    pub hint: Option<String>,
    pub notes: Vec<String>,
}

impl Diagnostic {
    pub fn error(message: impl Into<String>, span: Span) -> Diagnostic {
        Diagnostic {
            severity: Severity::Error,
            message: message.into(),
            span: Some(span),
            label: None,
            labels: Vec::new(),
            hint: None,
            notes: Vec::new(),
        }
    }

    /// A warning at `span`: reported, but the program runs.
    pub fn warning(message: impl Into<String>, span: Span) -> Diagnostic {
        Diagnostic {
            severity: Severity::Warning,
            ..Diagnostic::error(message, span)
        }
    }

    /// An error that belongs to no place in the source (a missing file, say).
    pub fn bare(message: impl Into<String>) -> Diagnostic {
        Diagnostic {
            severity: Severity::Error,
            message: message.into(),
            span: None,
            label: None,
            labels: Vec::new(),
            hint: None,
            notes: Vec::new(),
        }
    }

    pub fn with_label(mut self, label: impl Into<String>) -> Diagnostic {
        self.label = Some(label.into());
        self
    }

    pub fn with_hint(mut self, hint: impl Into<String>) -> Diagnostic {
        self.hint = Some(hint.into());
        self
    }

    pub fn with_secondary(mut self, span: Span, text: impl Into<String>) -> Diagnostic {
        self.labels.push((span, text.into()));
        self
    }

    pub fn with_note(mut self, note: impl Into<String>) -> Diagnostic {
        self.notes.push(note.into());
        self
    }
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

/// Whether diagnostics written to stderr should be coloured: only on a
/// terminal, and never when `NO_COLOR` is set.
pub fn stderr_wants_color() -> bool {
    std::env::var_os("NO_COLOR").is_none() && io::stderr().is_terminal()
}

/// An ariadne cache over a [`SourceMap`] (with the long lines of some
/// files cut).
struct MapCache<'a> {
    map: &'a SourceMap,
    sources: HashMap<FileId, Source<Rc<str>>>,
    cut: &'a HashMap<FileId, cut::Cut>,
}

impl Cache<FileId> for MapCache<'_> {
    type Storage = Rc<str>;

    fn fetch(&mut self, id: &FileId) -> Result<&Source<Rc<str>>, impl fmt::Debug> {
        let map = self.map;
        let cut = self.cut;
        match map.get(*id) {
            Some(file) => Ok(self.sources.entry(*id).or_insert_with(|| match cut.get(id) {
                Some(c) => Source::from(Rc::from(c.text.as_str())),
                None => Source::from(file.text.clone()),
            })),
            None => Err(format!("no source file {}", id.0)),
        }
    }

    fn display<'b>(&self, id: &'b FileId) -> Option<impl fmt::Display + 'b> {
        Some(self.map.name(*id).to_string())
    }
}

/// Writes one diagnostic to `out`.
pub fn render(map: &SourceMap, diag: &Diagnostic, color: bool, out: &mut dyn Write) -> io::Result<()> {
    let kind = match diag.severity {
        Severity::Error => ReportKind::Error,
        Severity::Warning => ReportKind::Warning,
    };
    let Some(span) = diag.span.filter(|s| map.get(s.file).is_some()) else {
        let head = match diag.severity {
            Severity::Error => "error",
            Severity::Warning => "warning",
        };
        writeln!(out, "{head}: {}", diag.message)?;
        if let Some(hint) = &diag.hint {
            writeln!(out, "  help: {hint}")?;
        }
        for note in &diag.notes {
            writeln!(out, "  note: {note}")?;
        }
        return Ok(());
    };
    let span = clamp(map, span);
    let config = Config::new().with_index_type(IndexType::Byte).with_color(color);
    let primary = if color { Color::Red } else { Color::Primary };
    let mut report = Report::build(kind, (span.file, span.range()))
        .with_config(config)
        .with_message(&diag.message);
    let secondary = if color { Color::Blue } else { Color::Primary };
    let mut labels: Vec<(Span, &str, Color)> =
        vec![(span, diag.label.as_deref().unwrap_or(&diag.message), primary)];
    for (s, text) in &diag.labels {
        if map.get(s.file).is_some() {
            labels.push((clamp(map, *s), text, secondary));
        }
    }
    // ariadne starts a new source group (headed by the primary location)
    // whenever a label ends on a line above the one before it, so labels go
    // in in order of where they end (the primary file first): one group per
    // file, with the right line in its header.
    labels.sort_by_key(|(s, _, _)| (s.file != span.file, s.file, s.end, s.start));
    // Files with long lines are shown cut, with the labels moved into the
    // cut text.
    let mut cuts: HashMap<FileId, cut::Cut> = HashMap::new();
    for (s, _, _) in &labels {
        if cuts.contains_key(&s.file) {
            continue;
        }
        let starts: Vec<usize> = labels
            .iter()
            .filter(|(l, _, _)| l.file == s.file)
            .map(|(l, _, _)| l.start as usize)
            .collect();
        if let Some(c) = cut::Cut::new(map.text(s.file), &starts) {
            cuts.insert(s.file, c);
        }
    }
    let moved = |s: Span| match cuts.get(&s.file) {
        Some(c) => Span::new(s.file, c.map(s.start as usize), c.map(s.end as usize)),
        None => s,
    };
    if !cuts.is_empty() {
        let at = moved(span);
        report = Report::build(kind, (at.file, at.range()))
            .with_config(config)
            .with_message(&diag.message);
    }
    let starts: Vec<Span> = labels.iter().map(|(s, _, _)| *s).collect();
    for (s, text, c) in labels {
        let s = moved(s);
        report = report.with_label(Label::new((s.file, s.range())).with_message(text).with_color(c));
    }
    if let Some(hint) = &diag.hint {
        report = report.with_help(hint);
    }
    for note in &diag.notes {
        report = report.with_note(note);
    }
    let cache = MapCache {
        map,
        sources: HashMap::new(),
        cut: &cuts,
    };
    if cuts.is_empty() {
        return report.finish().write(cache, out);
    }
    // The renderer counted columns in the cut text: put the real ones in
    // its headers.
    let mut buf = Vec::new();
    report.finish().write(cache, &mut buf)?;
    let mut text = String::from_utf8_lossy(&buf).into_owned();
    for s in starts {
        if let Some(c) = cuts.get(&s.file) {
            text = c.fix_header(text, map.name(s.file), map.text(s.file), s.start as usize);
        }
    }
    out.write_all(text.as_bytes())
}

/// Keeps a span inside its file's text and on character boundaries, so a
/// stale or synthetic span can never make the renderer fail.
fn clamp(map: &SourceMap, span: Span) -> Span {
    let text = map.text(span.file);
    let mut start = (span.start as usize).min(text.len());
    let mut end = (span.end as usize).min(text.len()).max(start);
    while start > 0 && !text.is_char_boundary(start) {
        start -= 1;
    }
    while end < text.len() && !text.is_char_boundary(end) {
        end += 1;
    }
    Span::new(span.file, start, end)
}

/// Renders every diagnostic in order.
pub fn render_all(map: &SourceMap, diags: &[Diagnostic], color: bool, out: &mut dyn Write) -> io::Result<()> {
    for d in diags {
        render(map, d, color, out)?;
    }
    Ok(())
}

/// Renders diagnostics to a string, without colour (tests, golden files).
pub fn render_to_string(map: &SourceMap, diags: &[Diagnostic]) -> String {
    let mut buf = Vec::new();
    // Writing to a Vec cannot fail.
    let _ = render_all(map, diags, false, &mut buf);
    String::from_utf8_lossy(&buf).into_owned()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A diagnostic on a line of a million characters shows a window of it
    /// with the real line and column, however long the line.
    #[test]
    fn a_long_line_is_shown_cut_with_the_real_column() {
        let mut map = SourceMap::new();
        let text = format!("let x = 1\nlet s = {}q\nprint(x)\n", "1 + ".repeat(250_000));
        let at = text.find('q').expect("q");
        let file = map.add("long.rsx", None, text.as_str());
        let d = Diagnostic::error("variable `q` is not declared", Span::new(file, at, at + 1))
            .with_secondary(Span::new(file, 0, 3), "here");
        let shown = render_to_string(&map, &[d]);
        assert!(shown.len() < 2_000, "{} bytes", shown.len());
        assert!(shown.contains("long.rsx:2:1000009 "), "{shown}");
        assert!(shown.contains("…1 + 1"), "{shown}");
        assert!(shown.contains("+ q\n"), "{shown}");
    }
}
