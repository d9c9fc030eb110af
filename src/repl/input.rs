//! Reading REPL input: lines from the line editor (a terminal) or from a
//! pipe, gathered into complete entries.
//!
//! An entry is complete when the parser does not report that the text ended
//! inside an unfinished construct (`Parsed::incomplete`): `func …`,
//! `if … then`, `macro …` or an open bracket keep reading lines, with the
//! continuation prompt on a terminal. A meta command (`:help`) is always one
//! line.

use std::ffi::OsString;
use std::io::{self, BufRead};
use std::path::PathBuf;

use rustyline::error::ReadlineError;
use rustyline::history::FileHistory;
use rustyline::{Config, Editor};

use crate::parser;
use crate::repl::complete::ReplHelper;
use crate::source::FileId;

/// The prompt of a new entry.
pub const PROMPT: &str = "rsx> ";
/// The prompt of a line that continues an unfinished entry.
pub const CONTINUE: &str = "...> ";

/// Longest entry (bytes and lines): protects memory and keeps re-parsing an
/// unfinished entry on every line cheap.
pub const MAX_ENTRY_BYTES: usize = 1 << 20;
pub const MAX_ENTRY_LINES: usize = 5_000;

/// What one read gave.
#[derive(Debug, PartialEq)]
pub enum Read {
    Line(String),
    /// Ctrl-C at the prompt.
    Interrupted,
    /// Ctrl-D or the end of the piped input.
    Eof,
    /// A piped line that is not UTF-8 text (its 1-based line number).
    NotUtf8(usize),
}

/// True when `text` starts a meta command (`:help`, `:load FILE`).
pub fn is_meta(text: &str) -> bool {
    let t = text.trim_start();
    t.strip_prefix(':')
        .and_then(|rest| rest.chars().next())
        .is_some_and(|c| c.is_ascii_alphabetic())
}

/// True when `text` ends inside an unfinished construct and more lines
/// should be read before it is run. The text is parsed as the user sent it,
/// with its line end: `move 1 to` then Enter is an error now, while
/// `print(1 +` goes on (a line may continue after an operator).
///
/// A syntax error inside an unfinished block is reported once the block is
/// complete (the parser cannot tell it apart from the unfinished rest);
/// Ctrl-C abandons such an entry.
pub fn needs_more(text: &str) -> bool {
    !is_meta(text) && parser::parse(&entry_source(text), FileId(0)).incomplete
}

/// Lines gathered into one entry. Short entries ask the parser after every
/// line whether they are complete; past [`EXACT_LINES`] lines the parser is
/// asked only when no block or bracket is open (counted per line with the
/// lexer), so a long pasted block costs linear, not quadratic, time.
#[derive(Debug, Default)]
pub struct Gather {
    text: String,
    lines: usize,
    /// `if`/`while`/`for`/`func`/`macro`/`try` not yet closed by `end`.
    blocks: i64,
    /// Open `(`, `[`, `{`.
    brackets: i64,
}

/// Entries up to this many lines are checked with the parser on every line.
pub const EXACT_LINES: usize = 100;

impl Gather {
    pub fn new(first: String) -> Gather {
        let mut g = Gather::default();
        g.count(&first);
        g.text = first;
        g.lines = 1;
        g
    }

    pub fn push(&mut self, line: &str) {
        self.count(line);
        self.text.push('\n');
        self.text.push_str(line);
        self.lines += 1;
    }

    fn count(&mut self, line: &str) {
        use crate::lexer::Token;
        // Strings and comments end with their line, so lines lex alone.
        let tokens = crate::lexer::lex(line, FileId(0)).0;
        for (i, (tok, _)) in tokens.iter().enumerate() {
            let prev = i.checked_sub(1).and_then(|j| tokens.get(j)).map(|t| &t.0);
            let as_name = crate::lexer::is_name_here(prev, tokens.get(i + 1).map(|t| &t.0));
            if tok.opens_block() && !as_name {
                self.blocks += 1;
            } else if *tok == Token::End && !as_name {
                self.blocks -= 1;
            } else if tok.opens_bracket() {
                self.brackets += 1;
            } else if tok.closes_bracket() {
                self.brackets -= 1;
            }
        }
    }

    /// True when more lines should be read before the entry is run.
    pub fn needs_more(&self) -> bool {
        if self.lines > EXACT_LINES && (self.blocks > 0 || self.brackets > 0) && !is_meta(&self.text) {
            return true;
        }
        needs_more(&self.text)
    }

    pub fn text(&self) -> &str {
        &self.text
    }

    pub fn into_text(self) -> String {
        self.text
    }

    pub fn lines(&self) -> usize {
        self.lines
    }

    pub fn len(&self) -> usize {
        self.text.len()
    }

    pub fn is_empty(&self) -> bool {
        self.text.is_empty()
    }
}

/// The source text of an entry: what was typed, with its final line end.
pub fn entry_source(text: &str) -> String {
    let mut s = String::with_capacity(text.len() + 1);
    s.push_str(text);
    s.push('\n');
    s
}

/// Where lines come from.
pub enum Reader {
    /// A terminal, through rustyline (history, completion, Ctrl-R).
    Editor {
        editor: Box<Editor<ReplHelper, FileHistory>>,
        history: Option<PathBuf>,
    },
    /// Standard input that is not a terminal.
    Piped { input: Box<dyn BufRead>, line: usize },
}

impl Reader {
    /// A line editor on the terminal, with the history file loaded.
    pub fn editor(helper: ReplHelper) -> Result<Reader, String> {
        Reader::editor_with(helper, history_path())
    }

    /// A line editor whose history is kept in `history` (`rsx debug`
    /// keeps its own).
    pub fn editor_with(helper: ReplHelper, history: Option<PathBuf>) -> Result<Reader, String> {
        let config = Config::builder()
            .auto_add_history(false)
            .history_ignore_space(true)
            .completion_type(rustyline::CompletionType::List)
            .max_history_size(1000)
            .and_then(|b| b.history_ignore_dups(true))
            .map_err(|e| format!("cannot set up the line editor: {e}"))?
            .build();
        let mut editor: Editor<ReplHelper, FileHistory> =
            Editor::with_config(config).map_err(|e| format!("cannot set up the line editor: {e}"))?;
        editor.set_helper(Some(helper));
        if let Some(path) = &history {
            // A missing file is the normal first start; an unreadable one only
            // costs the old history.
            let _ = editor.load_history(path);
        }
        Ok(Reader::Editor {
            editor: Box::new(editor),
            history,
        })
    }

    pub fn piped(input: Box<dyn BufRead>) -> Reader {
        Reader::Piped { input, line: 0 }
    }

    pub fn interactive(&self) -> bool {
        matches!(self, Reader::Editor { .. })
    }

    /// Reads one line (without its line end).
    pub fn read(&mut self, prompt: &str) -> io::Result<Read> {
        match self {
            Reader::Editor { editor, .. } => match editor.readline(prompt) {
                Ok(line) => Ok(Read::Line(line)),
                Err(ReadlineError::Interrupted) => Ok(Read::Interrupted),
                Err(ReadlineError::Eof) => Ok(Read::Eof),
                Err(ReadlineError::Io(e)) => Err(e),
                Err(e) => Err(io::Error::other(e.to_string())),
            },
            Reader::Piped { input, line } => {
                let mut buf = Vec::new();
                let n =
                    io::Read::take(&mut **input, MAX_ENTRY_BYTES as u64 + 1).read_until(b'\n', &mut buf)?;
                if n == 0 {
                    return Ok(Read::Eof);
                }
                *line += 1;
                if buf.len() > MAX_ENTRY_BYTES {
                    // Skip the rest of an overlong line.
                    let mut rest = Vec::new();
                    while !buf.ends_with(b"\n") {
                        rest.clear();
                        let n = io::Read::take(&mut **input, 1 << 16).read_until(b'\n', &mut rest)?;
                        if n == 0 {
                            break;
                        }
                        buf.clear();
                        buf.extend_from_slice(&rest);
                    }
                    return Err(io::Error::new(
                        io::ErrorKind::InvalidData,
                        format!("line {line} of the input is longer than {MAX_ENTRY_BYTES} bytes"),
                    ));
                }
                if buf.ends_with(b"\n") {
                    buf.pop();
                    if buf.ends_with(b"\r") {
                        buf.pop();
                    }
                }
                match String::from_utf8(buf) {
                    Ok(s) => Ok(Read::Line(s)),
                    Err(_) => Ok(Read::NotUtf8(*line)),
                }
            }
        }
    }

    /// Records a finished entry in the history (and its file).
    pub fn add_history(&mut self, entry: &str) {
        if let Reader::Editor { editor, history } = self {
            if let Ok(true) = editor.add_history_entry(entry) {
                if let Some(path) = history {
                    if let Some(dir) = path.parent() {
                        let _ = std::fs::create_dir_all(dir);
                    }
                    // History is a convenience: a read-only home must not
                    // stop the session.
                    let _ = editor.append_history(path);
                }
            }
        }
    }

    /// The completion helper, to refresh the names it offers.
    pub fn helper_mut(&mut self) -> Option<&mut ReplHelper> {
        match self {
            Reader::Editor { editor, .. } => editor.helper_mut(),
            Reader::Piped { .. } => None,
        }
    }
}

/// The history file: `$XDG_DATA_HOME/rsx/history`, or
/// `~/.local/share/rsx/history` (XDG base directory rules: a relative
/// `XDG_DATA_HOME` is ignored). None when there is no home.
pub fn history_path() -> Option<PathBuf> {
    history_path_from(std::env::var_os("XDG_DATA_HOME"), std::env::var_os("HOME"))
}

fn history_path_from(xdg: Option<OsString>, home: Option<OsString>) -> Option<PathBuf> {
    let xdg = xdg.map(PathBuf::from).filter(|p| p.is_absolute());
    let base = match xdg {
        Some(p) => p,
        None => home
            .map(PathBuf::from)
            .filter(|p| p.is_absolute())?
            .join(".local")
            .join("share"),
    };
    Some(base.join("rsx").join("history"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn history_file_follows_xdg() {
        let p = |x: Option<&str>, h: Option<&str>| history_path_from(x.map(Into::into), h.map(Into::into));
        assert_eq!(
            p(Some("/x/data"), Some("/home/u")),
            Some("/x/data/rsx/history".into())
        );
        assert_eq!(
            p(None, Some("/home/u")),
            Some("/home/u/.local/share/rsx/history".into())
        );
        // A relative XDG_DATA_HOME is ignored (XDG base directory rules).
        assert_eq!(
            p(Some("rel"), Some("/home/u")),
            Some("/home/u/.local/share/rsx/history".into())
        );
        assert_eq!(p(Some(""), None), None);
    }

    #[test]
    fn unfinished_blocks_need_more() {
        assert!(needs_more("func f(x)"));
        assert!(needs_more("func f(x)\n  return x"));
        assert!(!needs_more("func f(x)\n  return x\nend"));
        assert!(needs_more("if 1 < 2 then"));
        assert!(needs_more("macro wave"));
        assert!(needs_more("let a = [1,"));
        assert!(needs_more("print(1 +"));
        assert!(needs_more("while 1 do\n  x = x +"));
        assert!(needs_more("if 1 then\n print(2)\nelse"));
        assert!(needs_more("try\n error(1)\ncatch e"));
        assert!(!needs_more("if 1 then\n print(2)\nelse\n print(3)\nend"));
        assert!(!needs_more("print(1 + 2)"));
        assert!(!needs_more("let x = 2"));
        assert!(!needs_more(""));
    }

    #[test]
    fn long_entries_gather_like_short_ones() {
        let mut g = Gather::new("func f()".to_string());
        for i in 0..3 * EXACT_LINES {
            assert!(g.needs_more(), "after line {i}");
            g.push(&format!("  let v{i} = [{i},"));
            g.push(&format!("    {i}] # ) end"));
        }
        g.push("  return \"end (\"");
        assert!(g.needs_more());
        g.push("end");
        assert!(!g.needs_more());
        assert_eq!(g.lines(), 6 * EXACT_LINES + 3);
        assert!(!crate::parser::parse(&entry_source(g.text()), FileId(0)).incomplete);
    }

    #[test]
    fn errors_do_not_wait_for_more() {
        // A complete entry with a syntax error is run (and reported) at once.
        assert!(!needs_more("let = 3"));
        assert!(!needs_more("print(1))"));
        // A statement cannot continue after `to`: Enter ends it (an error).
        assert!(!needs_more("move 1 to"));
        assert!(!needs_more("\"unterminated"));
    }

    #[test]
    fn meta_commands_are_one_line() {
        assert!(is_meta(":help"));
        assert!(is_meta("  :load x.rsx"));
        assert!(!is_meta(": move 1 to 0"));
        assert!(!is_meta("x"));
        assert!(!needs_more(":load (unbalanced"));
    }

    #[test]
    fn piped_lines_keep_order_and_strip_line_ends() {
        let data: &[u8] = b"let x = 2\r\nprint(x)\nlast";
        let mut r = Reader::piped(Box::new(data));
        assert_eq!(r.read("").unwrap(), Read::Line("let x = 2".into()));
        assert_eq!(r.read("").unwrap(), Read::Line("print(x)".into()));
        assert_eq!(r.read("").unwrap(), Read::Line("last".into()));
        assert_eq!(r.read("").unwrap(), Read::Eof);
    }

    #[test]
    fn piped_invalid_utf8_is_reported_with_its_line() {
        let data: &[u8] = b"ok\n\xff\xfe\nafter\n";
        let mut r = Reader::piped(Box::new(data));
        assert_eq!(r.read("").unwrap(), Read::Line("ok".into()));
        assert_eq!(r.read("").unwrap(), Read::NotUtf8(2));
        assert_eq!(r.read("").unwrap(), Read::Line("after".into()));
    }

    #[test]
    fn piped_overlong_line_is_an_error_and_skipped() {
        let mut data = vec![b'x'; MAX_ENTRY_BYTES + 10];
        data.extend_from_slice(b"\nnext\n");
        let mut r = Reader::piped(Box::new(std::io::Cursor::new(data)));
        assert!(r.read("").is_err());
        assert_eq!(r.read("").unwrap(), Read::Line("next".into()));
    }
}
