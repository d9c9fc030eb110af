//! Long source lines, cut for a diagnostic as rustc cuts them: a line
//! longer than [`LONG`] bytes is shown as a window around the first label
//! on it (`…` marks what is left out), so a 3 MB line costs no more to
//! report than a short one. The renderer is given the cut text and the
//! labels moved into it; the `line:column` it prints is put right after
//! (see [`Cut::fix_header`]).

/// Lines longer than this (in bytes) are cut.
pub const LONG: usize = 240;
/// How much of a cut line is kept before and after the first label on it.
const BEFORE: usize = 60;
const AFTER: usize = 120;
const MARK: &str = "…";

/// A text with its long lines cut, and the way positions move into it.
pub struct Cut {
    pub text: String,
    /// For each cut line: its range in the original text, the range kept,
    /// and where the kept part starts in the cut text.
    lines: Vec<CutLine>,
}

struct CutLine {
    start: usize,
    end: usize,
    keep: (usize, usize),
    /// Where the line starts in the cut text.
    new_start: usize,
}

impl Cut {
    /// Cuts the long lines of `text`, keeping each around the first of
    /// `starts` on it; `None` when no line is long.
    pub fn new(text: &str, starts: &[usize]) -> Option<Cut> {
        if text.len() <= LONG || !text.split('\n').any(|l| l.len() > LONG) {
            return None;
        }
        let mut out = String::with_capacity(text.len().min(1 << 20));
        let mut lines = Vec::new();
        let mut at = 0;
        for line in text.split_inclusive('\n') {
            let (start, end) = (at, at + line.trim_end_matches(['\n', '\r']).len());
            at += line.len();
            if end - start <= LONG {
                out.push_str(line);
                continue;
            }
            let anchor = starts
                .iter()
                .copied()
                .filter(|&s| s >= start && s <= end)
                .min()
                .unwrap_or(start);
            let keep_start = floor(text, anchor.saturating_sub(BEFORE).max(start));
            let keep_end = floor(text, (anchor + AFTER).min(end));
            let new_start = out.len();
            if keep_start > start {
                out.push_str(MARK);
            }
            out.push_str(text.get(keep_start..keep_end).unwrap_or(""));
            if keep_end < end {
                out.push_str(MARK);
            }
            out.push_str(text.get(end..at).unwrap_or("\n"));
            lines.push(CutLine {
                start,
                end,
                keep: (keep_start, keep_end),
                new_start,
            });
        }
        Some(Cut { text: out, lines })
    }

    /// Where original position `pos` is in the cut text (a position left
    /// out goes to the nearest kept one).
    pub fn map(&self, pos: usize) -> usize {
        let mut delta: isize = 0;
        for l in &self.lines {
            if pos < l.start {
                break;
            }
            let mark = if l.keep.0 > l.start { MARK.len() } else { 0 };
            if pos <= l.end {
                return l.new_start + mark + (pos.clamp(l.keep.0, l.keep.1) - l.keep.0);
            }
            let kept = l.keep.1 - l.keep.0;
            let marks = mark + if l.keep.1 < l.end { MARK.len() } else { 0 };
            delta += (kept + marks) as isize - (l.end - l.start) as isize;
        }
        (pos as isize + delta).max(0) as usize
    }

    /// The renderer counted the column of `pos` in the cut text; in its
    /// output, puts the column of the original text back.
    pub fn fix_header(&self, rendered: String, name: &str, original: &str, pos: usize) -> String {
        let cut_col = column(&self.text, self.map(pos));
        let real_col = column(original, pos);
        let line = original.get(..pos).map_or(0, |t| t.matches('\n').count()) + 1;
        rendered.replacen(
            &format!("{name}:{line}:{cut_col} "),
            &format!("{name}:{line}:{real_col} "),
            1,
        )
    }
}

/// The 1-based column (in characters) of byte `pos` of `text`.
fn column(text: &str, pos: usize) -> usize {
    let before = text.get(..pos).unwrap_or("");
    let line = before.rsplit('\n').next().unwrap_or("");
    line.chars().count() + 1
}

/// `pos`, moved back to a character boundary of `text`.
fn floor(text: &str, mut pos: usize) -> usize {
    pos = pos.min(text.len());
    while pos > 0 && !text.is_char_boundary(pos) {
        pos -= 1;
    }
    pos
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_long_line_is_cut_around_the_label_and_positions_follow() {
        let text = format!("let x = 1\nlet s = \"{}\nprint(x)\n", "a".repeat(10_000));
        let at = text.find('"').expect("a quote");
        let cut = Cut::new(&text, &[at]).expect("cut");
        assert!(cut.text.len() < 400, "{}", cut.text.len());
        assert_eq!(cut.text.get(cut.map(at)..cut.map(at) + 1), Some("\""));
        let p = text.find("print").expect("print");
        assert_eq!(cut.text.get(cut.map(p)..cut.map(p) + 5), Some("print"));
        assert!(cut.text.starts_with("let x = 1\nlet s = \"aaa"));
        assert!(cut.text.contains("a…\nprint(x)"));
        assert!(Cut::new("short\n", &[0]).is_none());
    }
}
