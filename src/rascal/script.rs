//! Nexus scripts as the Nexus sees them (docs/nexus.md, "How a Nexus runs a script";
//! `com.robix.usbor.Script`/`ScriptCmd`): splitting into commands on
//! `;` `:` newline and `#` comments, the (buggy) column rule, the
//! classification of each command, and the macro table.
//!
//! Positions are Java character offsets (UTF-16 units) in the whole
//! script; lines are 0-based and only `\n` counts.

use std::collections::HashMap;

use super::javastr::{eq_ignore_case, fold_key, len16, parse_int, starts_with_ci, trim_java};

/// The 14 prefixes that make a command native (sent to the firmware):
/// the firmware's words of the command table.
pub use crate::vocab::words::native_words;

#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Kind {
    /// `macro NAME` (the name keeps case and inner blanks; may be empty).
    MacroDef { name: String },
    /// `end`.
    MacroEnd,
    /// `wait ARG`; `arg_off` is where ARG starts inside the command text.
    Wait { arg: String, arg_off: usize },
    /// `pause ...`: always error 517.
    Pause,
    /// A firmware command, sent as typed.
    Native,
    /// Anything else: a macro call, `iters <= 0` meaning forever.
    MacroRef { name: String, iters: i64 },
}

/// One command of a script.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Cmd {
    /// The trimmed text, case kept.
    pub text: String,
    pub start: usize,
    pub end: usize,
    pub line: usize,
    /// The column the Nexus reports (see [`split`] for its bug).
    pub col: usize,
    pub kind: Kind,
}

/// A position the Nexus reports for a command or an error.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Span {
    pub start: i64,
    pub end: i64,
    pub line: i64,
    pub column: i64,
}

impl Cmd {
    /// The whole command.
    pub fn whole(&self) -> Span {
        Span {
            start: self.start as i64,
            end: self.end as i64,
            line: self.line as i64,
            column: self.col as i64,
        }
    }

    /// A token `off` units into the command, `len` long.
    pub fn token(&self, off: usize, len: usize) -> Span {
        let start = (self.start + off) as i64;
        Span {
            start,
            end: start + len as i64,
            line: self.line as i64,
            column: (self.col + off) as i64,
        }
    }
}

/// A parsed script: its commands and its macro table.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct Script {
    pub text: String,
    pub cmds: Vec<Cmd>,
    /// Macro name (folded, see [`fold_key`]) to the index of the first
    /// command of its body; the first definition of a name wins.
    pub macros: HashMap<String, usize>,
}

impl Script {
    pub fn parse(text: &str) -> Script {
        let cmds = split(text);
        let mut macros = HashMap::new();
        for (i, c) in cmds.iter().enumerate() {
            if let Kind::MacroDef { name } = &c.kind {
                macros.entry(fold_key(name)).or_insert(i + 1);
            }
        }
        Script {
            text: text.to_string(),
            cmds,
            macros,
        }
    }

    /// The body start of a macro (case-insensitive name).
    pub fn find_macro(&self, name: &str) -> Option<usize> {
        self.macros.get(&fold_key(name)).copied()
    }
}

/// Whether `text` ends inside a macro definition (a `macro` header with
/// no `end` after it): the REPL's plain mode reads on until it closes.
pub fn open_definition(text: &str) -> bool {
    let mut open = false;
    for c in split(text) {
        match c.kind {
            Kind::MacroDef { .. } => open = true,
            Kind::MacroEnd => open = false,
            _ => {}
        }
    }
    open
}

fn is_sep(c: char) -> bool {
    matches!(c, ';' | ':' | '\n' | '#')
}

/// Splits a script (`Script.parseCmds`).
///
/// The column is the one the Nexus computes: the segment's start minus
/// the start of the previous segment (or of the line), so it is right for
/// the first two segments on a line and then repeats the previous
/// segment's length (`a;b;c;d` gives 0, 2, 2, 2).
pub fn split(text: &str) -> Vec<Cmd> {
    let mut out = Vec::new();
    let mut in_comment = false;
    let mut line = 0usize;
    let (mut start_b, mut start_u) = (0usize, 0usize);
    let mut base = 0usize;
    let mut col = 0usize;
    let mut pos = 0usize;
    for (i, c) in text.char_indices() {
        let w = c.len_utf16();
        if is_sep(c) {
            if !in_comment {
                emit(&mut out, &text[start_b..i], start_u, line, col);
            }
            if c == '#' {
                in_comment = true;
            }
            if c == '\n' {
                in_comment = false;
                line += 1;
                col = 0;
                base = pos + 1;
            } else {
                col = pos + 1 - base;
                base = pos + 1;
            }
            start_b = i + 1;
            start_u = pos + 1;
        }
        pos += w;
    }
    if !in_comment && start_b < text.len() {
        emit(&mut out, &text[start_b..], start_u, line, col);
    }
    out
}

fn emit(out: &mut Vec<Cmd>, seg: &str, seg_start: usize, line: usize, col: usize) {
    let (t, off) = trim_java(seg);
    if t.is_empty() {
        return;
    }
    let start = seg_start + off;
    out.push(Cmd {
        text: t.to_string(),
        start,
        end: start + len16(t),
        line,
        col,
        kind: classify(t),
    });
}

/// `keyword` followed by the end, a space or a tab.
fn keyword(t: &str, kw: &str) -> bool {
    starts_with_ci(t, kw) && matches!(t.as_bytes().get(kw.len()), None | Some(b' ') | Some(b'\t'))
}

fn after_blanks(s: &str) -> &str {
    s.trim_start_matches([' ', '\t'])
}

/// `ScriptCmd.createCmd`, in its order.
pub fn classify(t: &str) -> Kind {
    if keyword(t, "macro") {
        return Kind::MacroDef {
            name: after_blanks(&t[5..]).to_string(),
        };
    }
    if eq_ignore_case(t, "end") {
        return Kind::MacroEnd;
    }
    if keyword(t, "wait") {
        let arg = after_blanks(&t[4..]);
        let arg_off = 4 + (t.len() - 4 - arg.len());
        return Kind::Wait {
            arg: arg.to_string(),
            arg_off,
        };
    }
    if keyword(t, "pause") {
        return Kind::Pause;
    }
    if native_words().any(|p| starts_with_ci(t, p)) {
        return Kind::Native;
    }
    let (name, iters) = match t.find(' ') {
        Some(i) => (&t[..i], parse_int(&t[i + 1..]).unwrap_or(1)),
        None => (t, 1),
    };
    Kind::MacroRef {
        name: name.to_string(),
        iters,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cols(s: &str) -> Vec<(usize, usize, usize, usize)> {
        split(s).iter().map(|c| (c.start, c.end, c.line, c.col)).collect()
    }

    #[test]
    fn splitting_and_column_bug() {
        assert_eq!(
            cols("a;b;c;d"),
            vec![(0, 1, 0, 0), (2, 3, 0, 2), (4, 5, 0, 2), (6, 7, 0, 2)]
        );
        assert_eq!(
            cols("move 1,2 to 500; wait 10"),
            vec![(0, 15, 0, 0), (17, 24, 0, 16)]
        );
        assert_eq!(
            cols("move 1 to 100\nwait 30\nmove 1 to 200\n"),
            vec![(0, 13, 0, 0), (14, 21, 1, 0), (22, 35, 2, 0)]
        );
        let s = split("macro react\nmove 1 to 800\nend\nmove 2 to 5");
        assert_eq!((s[1].start, s[1].end, s[1].line), (12, 25, 1));
        assert_eq!((s[3].start, s[3].end, s[3].line), (30, 41, 3));
        // Comments hide separators; CRLF works; empty segments vanish.
        let s = split("  move 1 to 0   ;;  # a; b: c\r\nwait 5\r\n");
        assert_eq!(s.len(), 2);
        assert_eq!(s[0].text, "move 1 to 0");
        assert_eq!(s[1].text, "wait 5");
        assert_eq!(s[1].line, 1);
    }

    #[test]
    fn classification() {
        assert_eq!(
            classify("Macro  two words"),
            Kind::MacroDef {
                name: "two words".into()
            }
        );
        assert_eq!(classify("macro"), Kind::MacroDef { name: "".into() });
        assert_eq!(classify("END"), Kind::MacroEnd);
        assert_eq!(
            classify("end react"),
            Kind::MacroRef {
                name: "end".into(),
                iters: 1
            }
        );
        assert_eq!(
            classify("macroX"),
            Kind::MacroRef {
                name: "macroX".into(),
                iters: 1
            }
        );
        assert_eq!(
            classify("wait\t5"),
            Kind::Wait {
                arg: "5".into(),
                arg_off: 5
            }
        );
        assert_eq!(
            classify("wait  7"),
            Kind::Wait {
                arg: "7".into(),
                arg_off: 6
            }
        );
        assert_eq!(classify("pause 5"), Kind::Pause);
        assert_eq!(classify("movement 1 to 5"), Kind::Native);
        assert_eq!(classify("MOVE1 to 5"), Kind::Native);
        assert_eq!(
            classify("react 3"),
            Kind::MacroRef {
                name: "react".into(),
                iters: 3
            }
        );
        assert_eq!(
            classify("react 0"),
            Kind::MacroRef {
                name: "react".into(),
                iters: 0
            }
        );
        assert_eq!(
            classify("react x"),
            Kind::MacroRef {
                name: "react".into(),
                iters: 1
            }
        );
        assert_eq!(
            classify("react  3"),
            Kind::MacroRef {
                name: "react".into(),
                iters: 1
            }
        );
        assert_eq!(
            classify("react\t3"),
            Kind::MacroRef {
                name: "react\t3".into(),
                iters: 1
            }
        );
        assert_eq!(
            classify("waiting"),
            Kind::MacroRef {
                name: "waiting".into(),
                iters: 1
            }
        );
    }

    #[test]
    fn open_definitions() {
        assert!(open_definition("macro nod\nmove 1 to 5"));
        assert!(!open_definition("macro nod; move 1 to 5; end"));
        assert!(!open_definition("move 1 to 5 # macro x"));
        assert!(open_definition("macro if"));
    }

    #[test]
    fn macro_table_first_wins() {
        let s = Script::parse("macro A\nmove 1 to 1\nend\nmacro a\nmove 1 to 2\nend");
        assert_eq!(s.find_macro("a"), Some(1));
        assert_eq!(s.find_macro("b"), None);
    }
}
