//! Lines: byte offsets to line numbers, the statement an instruction
//! belongs to (from the statement starts the lowering records in
//! [`Code::stmts`]), and the lines of each file that have code (where a
//! breakpoint can be).

use std::collections::{BTreeSet, HashMap};

use crate::source::{FileId, SourceMap, Span};
use crate::vm::code::Code;

/// Where each line of each file starts.
#[derive(Default)]
pub struct LineIndex {
    starts: HashMap<FileId, Vec<u32>>,
}

impl LineIndex {
    /// The 1-based line of byte `offset` of `file`.
    pub fn line(&mut self, sources: &SourceMap, file: FileId, offset: u32) -> u32 {
        let starts = self
            .starts
            .entry(file)
            .or_insert_with(|| line_starts(sources.text(file)));
        starts.partition_point(|&s| s <= offset).max(1) as u32
    }

    /// The byte where 1-based `line` of `file` starts (`None`: past the end).
    pub fn start_of(&mut self, sources: &SourceMap, file: FileId, line: u32) -> Option<u32> {
        let starts = self
            .starts
            .entry(file)
            .or_insert_with(|| line_starts(sources.text(file)));
        starts.get((line as usize).checked_sub(1)?).copied()
    }
}

/// The byte offsets where the lines of `text` start (a line ends at LF,
/// CRLF or a lone CR, as in the lexer).
fn line_starts(text: &str) -> Vec<u32> {
    let bytes = text.as_bytes();
    let mut out = vec![0];
    for (i, &b) in bytes.iter().enumerate() {
        let ends = b == b'\n' || (b == b'\r' && bytes.get(i + 1) != Some(&b'\n'));
        if ends {
            out.push((i + 1) as u32);
        }
    }
    out
}

/// The statements that start at instruction `pc` (outermost first).
pub fn starts_at(code: &Code, pc: usize) -> &[(u32, Span)] {
    let pc = pc as u32;
    let from = code.stmts.partition_point(|(p, _)| *p < pc);
    let to = code.stmts.partition_point(|(p, _)| *p <= pc);
    code.stmts.get(from..to).unwrap_or(&[])
}

/// The statement instruction `pc` belongs to: the last one started at or
/// before it (`None` before the first).
pub fn statement_at(code: &Code, pc: usize) -> Option<Span> {
    let pc = pc as u32;
    let n = code.stmts.partition_point(|(p, _)| *p <= pc);
    n.checked_sub(1).and_then(|i| code.stmts.get(i)).map(|(_, s)| *s)
}

/// The lines of each file where a statement starts.
#[derive(Default)]
pub struct CodeLines {
    lines: HashMap<FileId, BTreeSet<u32>>,
}

impl CodeLines {
    /// The lines of the statements of `codes`.
    pub fn new<'a>(
        codes: impl Iterator<Item = &'a Code>,
        sources: &SourceMap,
        index: &mut LineIndex,
    ) -> CodeLines {
        let mut lines: HashMap<FileId, BTreeSet<u32>> = HashMap::new();
        for code in codes {
            for (_, span) in code.stmts.iter() {
                let line = index.line(sources, span.file, span.start);
                lines.entry(span.file).or_default().insert(line);
            }
        }
        CodeLines { lines }
    }

    /// The first line at or after `line` of `file` with a statement.
    pub fn at_or_after(&self, file: FileId, line: u32) -> Option<u32> {
        self.lines.get(&file)?.range(line..).next().copied()
    }

    /// Whether `line` of `file` has a statement.
    pub fn has(&self, file: FileId, line: u32) -> bool {
        self.lines.get(&file).is_some_and(|s| s.contains(&line))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_start_after_every_kind_of_line_end() {
        assert_eq!(line_starts("a\nb\r\nc\rd"), vec![0, 2, 5, 7]);
        let mut sources = SourceMap::new();
        let f = sources.add("t", None, "ab\ncd\n\nef");
        let mut ix = LineIndex::default();
        assert_eq!(ix.line(&sources, f, 0), 1);
        assert_eq!(ix.line(&sources, f, 2), 1);
        assert_eq!(ix.line(&sources, f, 3), 2);
        assert_eq!(ix.line(&sources, f, 7), 4);
        assert_eq!(ix.start_of(&sources, f, 3), Some(6));
        assert_eq!(ix.start_of(&sources, f, 9), None);
    }
}
