//! Positions as LSP counts them: a 0-based line and a column in UTF-16
//! code units, converted to and from the byte offsets of the front end.
//! A line ends at LF, CRLF or a lone CR (as in the lexer and the LSP
//! specification). A position past the end of its line means the end of
//! the line; a line past the end of the text, the end of the text.

use lsp_types::{Position, Range};

/// Where each line of one text starts.
#[derive(Clone, Debug)]
pub struct Lines {
    /// Byte offset of the start of every line (the first is 0).
    starts: Vec<usize>,
    len: usize,
}

impl Lines {
    pub fn new(text: &str) -> Lines {
        let bytes = text.as_bytes();
        let mut starts = vec![0];
        let mut i = 0;
        while let Some(&b) = bytes.get(i) {
            if b == b'\n' || (b == b'\r' && bytes.get(i + 1) != Some(&b'\n')) {
                starts.push(i + 1);
            }
            i += 1;
        }
        Lines {
            starts,
            len: text.len(),
        }
    }

    /// The 0-based line a byte offset is on.
    fn line_of(&self, offset: usize) -> usize {
        self.starts.partition_point(|&s| s <= offset).saturating_sub(1)
    }

    /// Where line `line` starts and where its text ends (before the line
    /// break), in bytes; `None` past the last line.
    pub fn line_range(&self, text: &str, line: usize) -> Option<(usize, usize)> {
        let start = *self.starts.get(line)?;
        let next = self.starts.get(line + 1).copied().unwrap_or(self.len);
        let body = text.get(start..next).unwrap_or("");
        let end = start + body.trim_end_matches(['\n', '\r']).len();
        Some((start, end))
    }

    /// The position of a byte offset (clamped to the text, and down to a
    /// character boundary).
    pub fn position(&self, text: &str, offset: usize) -> Position {
        let mut offset = offset.min(text.len());
        while offset > 0 && !text.is_char_boundary(offset) {
            offset -= 1;
        }
        let line = self.line_of(offset);
        let start = self.starts.get(line).copied().unwrap_or(0).min(offset);
        let col: usize = text
            .get(start..offset)
            .unwrap_or("")
            .chars()
            .map(char::len_utf16)
            .sum();
        Position::new(to_u32(line), to_u32(col))
    }

    /// The byte offset of a position: past the end of its line, the end
    /// of the line; inside a character (half a surrogate pair), its start;
    /// past the last line, the end of the text.
    pub fn offset(&self, text: &str, pos: Position) -> usize {
        let Some((start, end)) = self.line_range(text, pos.line as usize) else {
            return text.len();
        };
        let mut units = 0usize;
        for (i, c) in text.get(start..end).unwrap_or("").char_indices() {
            units += c.len_utf16();
            if units > pos.character as usize {
                return start + i;
            }
        }
        end
    }

    pub fn range(&self, text: &str, start: usize, end: usize) -> Range {
        Range::new(self.position(text, start), self.position(text, end.max(start)))
    }
}

fn to_u32(n: usize) -> u32 {
    u32::try_from(n).unwrap_or(u32::MAX)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn utf16_columns_on_a_line_with_non_ascii_text() {
        // é is 2 bytes and 1 unit; 🤖 is 4 bytes and 2 units.
        let text = "let a = 1\nprint(\"é🤖\", b)\r\nx\ry";
        let lines = Lines::new(text);
        let b = text.find("b)").unwrap_or(0);
        assert_eq!(lines.position(text, b), Position::new(1, 13));
        assert_eq!(lines.offset(text, Position::new(1, 13)), b);
        // Inside the surrogate pair: the character's start.
        let robot = text.find('🤖').unwrap_or(0);
        assert_eq!(lines.offset(text, Position::new(1, 9)), robot);
        // Past the end of a line: its end, before the CRLF.
        assert_eq!(
            lines.offset(text, Position::new(1, 99)),
            text.find("\r\n").unwrap_or(0)
        );
        // A lone CR ends a line too; past the last line: the end.
        assert_eq!(lines.position(text, text.len()), Position::new(3, 1));
        assert_eq!(
            lines.offset(text, Position::new(2, 0)),
            text.find('x').unwrap_or(0)
        );
        assert_eq!(lines.offset(text, Position::new(40, 3)), text.len());
        // An offset inside a character or past the end is clamped.
        assert_eq!(lines.position(text, robot + 1), lines.position(text, robot));
        assert_eq!(lines.position(text, 10_000), Position::new(3, 1));
    }
}
