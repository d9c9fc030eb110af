//! The formatter (`rsx fmt`, and the language server's formatting): one
//! canonical layout for `.rsx` programs, printed from the parser's tree
//! and the comments the lexer hands over ([`trivia`]), never from a
//! second parser. The rules are in docs/editor.md ("Formatter").
//!
//! What it writes is checked before it is returned: it must parse to the
//! same tree as what it read ([`shape`]) and hold the same comments, or the
//! formatter refuses with an error instead of changing a program.
//!
//! Plain Rascal (`.rbx`, `.rbxScript`) is returned as it is: the Robix
//! host reports error positions as offsets in the whole script and counts
//! blanks in its columns, blanks inside a command matter (`nod  2` runs
//! once, a tab is part of a macro's name), so no change of layout is
//! provably harmless there.

mod doc;
mod expr;
mod print;
pub mod shape;
mod trivia;

use std::path::Path;

use crate::ast::Block;
use crate::diag::Diagnostic;
use crate::parser;
use crate::source::FileId;

/// The width lines are kept within, where they can be broken.
pub const WIDTH: usize = 100;

/// Columns per level of indentation.
pub const INDENT: usize = doc::INDENT;

/// What language a text is in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// An `.rsx` program.
    Rsx,
    /// Plain Robix Rascal, run by the host rules: left as it is.
    Rascal,
}

impl Kind {
    /// The kind a file's name says: `.rbx` and `.rbxScript` are plain
    /// Rascal, anything else `.rsx`.
    pub fn for_path(path: &Path) -> Kind {
        if crate::rascal::file::is_plain_path(path) {
            Kind::Rascal
        } else {
            Kind::Rsx
        }
    }
}

/// The text in the canonical layout. A text that does not parse gives
/// its diagnostics (spans in [`FileId`] 0, the text given). Plain Rascal
/// comes back unchanged.
pub fn format_source(text: &str, kind: Kind) -> Result<String, Vec<Diagnostic>> {
    if kind == Kind::Rascal {
        return Ok(text.to_string());
    }
    let parsed = parser::parse(text, FileId(0));
    if !parsed.diags.is_empty() {
        return Err(parsed.diags);
    }
    let mut trivia = trivia::Trivia::new(text);
    let mut out = {
        let doc = print::Printer::new(&mut trivia).program(&parsed.block);
        doc::render(&doc, WIDTH)
    };
    if !out.is_empty() {
        out.push('\n');
    }
    check_same(&parsed.block, text, trivia.all_comments(), &out)?;
    if text.starts_with('\u{feff}') {
        out.insert(0, '\u{feff}');
    }
    if uses_crlf(text) {
        out = out.replace('\n', "\r\n");
    }
    Ok(out)
}

/// A tree printed in the canonical layout, without comments (what the
/// tests build trees for).
pub fn print_tree(block: &Block) -> String {
    let mut trivia = trivia::Trivia::none();
    let doc = print::Printer::new(&mut trivia).program(block);
    let mut out = doc::render(&doc, WIDTH);
    if !out.is_empty() {
        out.push('\n');
    }
    out
}

/// Whether a text's first line ends with CRLF (the output keeps it).
fn uses_crlf(text: &str) -> bool {
    text.find(['\n', '\r'])
        .is_some_and(|at| text.get(at..at + 2) == Some("\r\n"))
}

/// The formatted text must mean what the original does: the same tree,
/// the same comments.
fn check_same(
    before: &Block,
    text: &str,
    comments: &[trivia::Comment],
    out: &str,
) -> Result<(), Vec<Diagnostic>> {
    let again = parser::parse(out, FileId(0));
    let mut want: Vec<&str> = comments.iter().map(|c| c.text.as_str()).collect();
    let found = crate::lexer::comments(out, FileId(0));
    let mut got: Vec<&str> = found
        .iter()
        .map(|s| out.get(s.range()).unwrap_or("").trim_end())
        .collect();
    want.sort_unstable();
    got.sort_unstable();
    if again.diags.is_empty()
        && want == got
        && shape::shape(&again.block, Some(out)) == shape::shape(before, Some(text))
    {
        Ok(())
    } else {
        Err(vec![Diagnostic::bare(
            "the formatter would change what this program means, so it is left as it is \
             (this is a bug in rsx; please report it with the program)",
        )])
    }
}

#[cfg(test)]
mod tests;
