//! The layout document the printer builds and its renderer, in the style
//! of Wadler's "prettier printer" (as Prettier and ruff use it): a group
//! is printed on one line when it fits in the width, and otherwise every
//! line break directly inside it becomes a newline. Rendering is a loop
//! over an explicit stack, so a document of any length renders without
//! recursion.

/// A piece of layout.
#[derive(Debug)]
pub enum Doc {
    /// Text without line breaks.
    Text(String),
    /// A space on one line, a line break when the group breaks.
    Line,
    /// Nothing on one line, a line break when the group breaks.
    SoftLine,
    /// Always a line break; the groups around it break too.
    HardLine,
    /// The lines inside start [`INDENT`] columns further in.
    Indent(Box<Doc>),
    /// One line if it fits, else broken. `broken` is set when the content
    /// holds a hard line break.
    Group {
        doc: Box<Doc>,
        broken: bool,
    },
    Concat(Vec<Doc>),
    /// Text only when the group around it is broken (a trailing comma).
    IfBreak(&'static str),
    /// A comment at the end of a line: printed, but not counted when the
    /// printer measures whether a group fits (a long comment does not
    /// break the code before it). A line break always follows it.
    Trailing(String),
}

/// Columns per indentation level.
pub const INDENT: usize = 2;

impl Doc {
    pub fn text(s: impl Into<String>) -> Doc {
        Doc::Text(s.into())
    }

    pub fn concat(parts: Vec<Doc>) -> Doc {
        Doc::Concat(parts)
    }

    pub fn indent(doc: Doc) -> Doc {
        Doc::Indent(Box::new(doc))
    }

    pub fn group(doc: Doc) -> Doc {
        let broken = doc.has_hard_line();
        Doc::Group {
            doc: Box::new(doc),
            broken,
        }
    }

    /// Whether the document always spans more than one line. A group
    /// answers from its flag, so each part is looked at by one group only.
    pub fn has_hard_line(&self) -> bool {
        let mut stack = vec![self];
        while let Some(d) = stack.pop() {
            match d {
                Doc::HardLine => return true,
                Doc::Group { broken, .. } => {
                    if *broken {
                        return true;
                    }
                }
                Doc::Indent(x) => stack.push(x),
                Doc::Concat(xs) => stack.extend(xs.iter()),
                Doc::Text(_) | Doc::Line | Doc::SoftLine | Doc::IfBreak(_) | Doc::Trailing(_) => {}
            }
        }
        false
    }
}

/// Dropping a document takes it apart in a loop, as the syntax tree does:
/// its depth follows the program's nesting.
impl Drop for Doc {
    fn drop(&mut self) {
        let mut pending: Vec<Doc> = Vec::new();
        let take = |d: &mut Doc, out: &mut Vec<Doc>| match d {
            Doc::Indent(x) | Doc::Group { doc: x, .. } => {
                out.push(std::mem::replace(&mut **x, Doc::Line));
            }
            Doc::Concat(xs) => out.append(xs),
            _ => {}
        };
        take(self, &mut pending);
        while let Some(mut d) = pending.pop() {
            take(&mut d, &mut pending);
        }
    }
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Mode {
    Flat,
    Break,
}

/// Renders `doc` in `width` columns. Lines carry no trailing blanks.
pub fn render(doc: &Doc, width: usize) -> String {
    let mut out = String::new();
    let mut col = 0usize;
    // The indentation to write before the next text (set at a line break).
    let mut pending: Option<usize> = None;
    let mut stack: Vec<(usize, Mode, &Doc)> = vec![(0, Mode::Break, doc)];
    while let Some((ind, mode, d)) = stack.pop() {
        match d {
            Doc::Text(s) | Doc::Trailing(s) => {
                if let Some(n) = pending.take() {
                    out.extend(std::iter::repeat_n(' ', n));
                }
                out.push_str(s);
                col += s.chars().count();
            }
            Doc::Line | Doc::SoftLine if mode == Mode::Flat => {
                if matches!(d, Doc::Line) {
                    out.push(' ');
                    col += 1;
                }
            }
            Doc::Line | Doc::SoftLine | Doc::HardLine => {
                out.push('\n');
                pending = Some(ind);
                col = ind;
            }
            Doc::Indent(x) => stack.push((ind + INDENT, mode, x)),
            Doc::Concat(xs) => stack.extend(xs.iter().rev().map(|x| (ind, mode, x))),
            Doc::IfBreak(s) => {
                if mode == Mode::Break {
                    if let Some(n) = pending.take() {
                        out.extend(std::iter::repeat_n(' ', n));
                    }
                    out.push_str(s);
                    col += s.chars().count();
                }
            }
            Doc::Group { doc, broken } => {
                let flat = !*broken && (mode == Mode::Flat || fits(width.saturating_sub(col), doc, &stack));
                stack.push((ind, if flat { Mode::Flat } else { Mode::Break }, doc));
            }
        }
    }
    out
}

/// Whether `doc`, on one line, and what follows it up to the next line
/// break fit in `room` columns.
fn fits(room: usize, doc: &Doc, rest: &[(usize, Mode, &Doc)]) -> bool {
    let mut room = room as isize;
    let mut local: Vec<(Mode, &Doc)> = vec![(Mode::Flat, doc)];
    let mut rest = rest.iter().rev();
    loop {
        let (mode, d) = match local.pop() {
            Some(x) => x,
            None => match rest.next() {
                Some((_, m, d)) => (*m, *d),
                None => return true,
            },
        };
        match d {
            Doc::Text(s) => {
                room -= s.chars().count() as isize;
                if room < 0 {
                    return false;
                }
            }
            Doc::Trailing(_) => {}
            Doc::Line | Doc::SoftLine if mode == Mode::Flat => {
                if matches!(d, Doc::Line) {
                    room -= 1;
                    if room < 0 {
                        return false;
                    }
                }
            }
            Doc::Line | Doc::SoftLine | Doc::HardLine => return true,
            Doc::Indent(x) => local.push((mode, x)),
            Doc::Concat(xs) => local.extend(xs.iter().rev().map(|x| (mode, x))),
            Doc::IfBreak(s) => {
                if mode == Mode::Break {
                    room -= s.chars().count() as isize;
                }
            }
            Doc::Group { doc, broken } => {
                local.push((if *broken { Mode::Break } else { mode }, doc));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn list(items: &[&str]) -> Doc {
        let mut inner = vec![Doc::SoftLine];
        for (i, it) in items.iter().enumerate() {
            if i > 0 {
                inner.push(Doc::text(","));
                inner.push(Doc::Line);
            }
            inner.push(Doc::text(*it));
        }
        inner.push(Doc::IfBreak(","));
        Doc::group(Doc::concat(vec![
            Doc::text("["),
            Doc::indent(Doc::concat(inner)),
            Doc::SoftLine,
            Doc::text("]"),
        ]))
    }

    #[test]
    fn a_group_breaks_only_when_it_does_not_fit() {
        let d = list(&["aa", "bb", "cc"]);
        assert_eq!(render(&d, 20), "[aa, bb, cc]");
        assert_eq!(render(&d, 11), "[\n  aa,\n  bb,\n  cc,\n]");
        // What follows the group on its line counts too.
        let d = Doc::concat(vec![list(&["aa"]), Doc::text(" + tail")]);
        assert_eq!(render(&d, 10), "[\n  aa,\n] + tail");
        assert_eq!(render(&d, 11), "[aa] + tail");
    }

    #[test]
    fn hard_lines_break_their_groups_and_comments_do_not_count() {
        let d = Doc::group(Doc::concat(vec![
            Doc::text("a"),
            Doc::Line,
            Doc::Trailing("# a very long comment that does not fit".into()),
            Doc::HardLine,
            Doc::HardLine,
            Doc::text("b"),
        ]));
        assert_eq!(render(&d, 10), "a\n# a very long comment that does not fit\n\nb");
        let d = Doc::concat(vec![Doc::text("x"), Doc::Trailing(" # long comment".into())]);
        let g = Doc::concat(vec![list(&["a"]), d]);
        assert_eq!(render(&g, 8), "[a]x # long comment");
    }

    #[test]
    fn blank_lines_have_no_indentation() {
        let d = Doc::indent(Doc::concat(vec![
            Doc::HardLine,
            Doc::text("a"),
            Doc::HardLine,
            Doc::HardLine,
            Doc::text("b"),
        ]));
        assert_eq!(render(&d, 80), "\n  a\n\n  b");
    }

    #[test]
    fn long_documents_render_and_drop_without_recursion() {
        // A long flat list, and groups nested as deep as programs nest.
        let items: Vec<String> = (0..200_000).map(|i| format!("y{i}")).collect();
        let refs: Vec<&str> = items.iter().map(String::as_str).collect();
        let mut d = list(&refs);
        for _ in 0..1000 {
            d = Doc::group(Doc::concat(vec![
                Doc::text("f("),
                d,
                Doc::SoftLine,
                Doc::text(")"),
            ]));
        }
        let s = render(&d, 100);
        assert_eq!(s.lines().count(), 200_000 + 2 + 1000);
    }
}
