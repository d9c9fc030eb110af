//! The lexer: source text to tokens, with logos.
//!
//! Words are folded to lower case (the language is case-insensitive) and
//! keywords are recognised after folding; the original spelling stays
//! available through the token's span. Newlines and `;` are real tokens
//! because they end statements. [`layout`] then applies the line rules of
//! docs/language.md ("Text"): newlines inside brackets or after a binary operator or a
//! comma do not end a statement, and a `:` outside brackets is Rascal's
//! other command separator.

use std::fmt;

use logos::Logos;

use crate::diag::Diagnostic;
pub use crate::lang::quote_into;
use crate::source::{FileId, Span};
use crate::vocab::words::{Verb, COMMANDS};

/// Why a piece of text is not a token.
#[derive(Clone, Debug, Default, PartialEq)]
pub enum LexError {
    #[default]
    BadChar,
    IntTooLarge,
    BadFloat,
    Unterminated,
    /// The character after the backslash, and the backslash's offset from
    /// the token's start.
    BadEscape(char, usize),
    SingleQuoted,
}

/// Raw tokens as logos sees them (before keyword folding).
#[derive(Logos, Clone, Debug, PartialEq)]
#[logos(skip r"[ \t\x0C]+")]
#[logos(skip(r"#[^\r\n]*", allow_greedy = true))]
#[logos(error = LexError)]
enum Raw {
    #[regex(r"[A-Za-z_][A-Za-z0-9_]*", |lex| lex.slice().to_ascii_lowercase())]
    Word(String),
    #[regex(r"[0-9]+", int_literal)]
    Int(IntLit),
    #[regex(r"[0-9]+\.[0-9]+([eE][+-]?[0-9]+)?", parse_float)]
    #[regex(r"[0-9]+[eE][+-]?[0-9]+", parse_float)]
    Float(f64),
    #[token("\"", lex_string)]
    Str(String),
    /// `'...'`: a string in the wrong quotes, reported as one error.
    #[regex(r"'[^'\r\n]*'?", single_quoted)]
    SingleQuoted,
    /// A line ends at LF, CRLF or a lone CR (old Mac files).
    #[regex(r"\n|\r\n?")]
    Newline,
    #[token("+")]
    Plus,
    #[token("-")]
    Minus,
    #[token("*")]
    Star,
    #[token("/")]
    Slash,
    #[token("//")]
    SlashSlash,
    #[token("%")]
    Percent,
    #[token("==")]
    EqEq,
    #[token("!=")]
    NotEq,
    #[token("<")]
    Lt,
    #[token("<=")]
    Le,
    #[token(">")]
    Gt,
    #[token(">=")]
    Ge,
    #[token("=")]
    Assign,
    #[token("(")]
    LParen,
    #[token(")")]
    RParen,
    #[token("[")]
    LBracket,
    #[token("]")]
    RBracket,
    #[token("{")]
    LBrace,
    #[token("}")]
    RBrace,
    #[token(",")]
    Comma,
    #[token(".")]
    Dot,
    #[token(":")]
    Colon,
    #[token(";")]
    Semi,
    /// Operators of other languages, each read as the rsx one it stands
    /// for, with an error that says so (see [`foreign`]).
    #[token("&&")]
    AndAnd,
    #[token("&")]
    Amp,
    #[token("||")]
    OrOr,
    #[token("|")]
    Pipe,
    #[token("!")]
    Bang,
    #[token("<>")]
    LtGt,
    #[token("=!")]
    EqBang,
    #[token("+=")]
    PlusEq,
    #[token("-=")]
    MinusEq,
    #[token("*=")]
    StarEq,
    #[token("/=")]
    SlashEq,
    #[token("%=")]
    PercentEq,
}

/// An operator of another language (C, Python, Pascal): the rsx token it
/// is read as, so parsing goes on as meant, and the error that reports it.
/// `text` is the source, `at` the operator's place in it.
fn foreign(raw: &Raw, text: &str, at: std::ops::Range<usize>, span: Span) -> Option<(Token, Diagnostic)> {
    let said = |msg: String, hint: String| Diagnostic::error(msg, span).with_hint(hint);
    let (token, d) = match raw {
        Raw::AndAnd | Raw::Amp => (
            Token::And,
            said(
                format!("rsx writes `and`, not `{}`", text.get(at.clone()).unwrap_or("&&")),
                "`a and b`: true when both are".into(),
            ),
        ),
        Raw::OrOr | Raw::Pipe => (
            Token::Or,
            said(
                format!("rsx writes `or`, not `{}`", text.get(at.clone()).unwrap_or("||")),
                "`a or b`: true when either is".into(),
            ),
        ),
        Raw::Bang => (
            Token::Not,
            said(
                "rsx writes `not`, not `!`".into(),
                "`not done`; `!=` is \"not equal\"".into(),
            ),
        ),
        Raw::LtGt => (
            Token::NotEq,
            said(
                "rsx writes `!=` for \"not equal\", not `<>`".into(),
                "`a != b`".into(),
            ),
        ),
        Raw::EqBang => (
            Token::NotEq,
            said(
                "`=!` is not an operator: \"not equal\" is `!=`".into(),
                "`a != b`".into(),
            ),
        ),
        Raw::PlusEq | Raw::MinusEq | Raw::StarEq | Raw::SlashEq | Raw::PercentEq => {
            let op = text.get(at.start..at.end - 1).unwrap_or("+");
            let line_start = text
                .get(..at.start)
                .map_or(0, |b| b.rfind('\n').map_or(0, |i| i + 1));
            let target = text.get(line_start..at.start).unwrap_or("").trim();
            let target = if target.is_empty() || target.len() > 40 {
                "x"
            } else {
                target
            };
            let line_end = text
                .get(at.end..)
                .and_then(|r| r.find(['\n', ';', '#']))
                .map_or(text.len(), |i| at.end + i);
            let value = text.get(at.end..line_end).unwrap_or("").trim();
            let value = if value.is_empty() || value.len() > 40 {
                "..."
            } else {
                value
            };
            (
                Token::Assign,
                said(
                    format!("rsx has no `{op}=`"),
                    format!("write `{target} = {target} {op} {value}`"),
                ),
            )
        }
        _ => return None,
    };
    Some((token, d.with_label("not an rsx operator")))
}

fn parse_float(lex: &mut logos::Lexer<Raw>) -> Result<f64, LexError> {
    match lex.slice().parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(LexError::BadFloat),
    }
}

fn single_quoted(_: &mut logos::Lexer<Raw>) -> Result<(), LexError> {
    Err(LexError::SingleQuoted)
}

/// Reads a string literal after its opening quote. A string ends at the
/// closing quote; a newline or the end of the file before it is an error.
fn lex_string(lex: &mut logos::Lexer<Raw>) -> Result<String, LexError> {
    let rest = lex.remainder();
    let mut out = String::new();
    let mut chars = rest.char_indices();
    while let Some((i, c)) = chars.next() {
        match c {
            '"' => {
                lex.bump(i + 1);
                return Ok(out);
            }
            '\n' | '\r' => {
                lex.bump(i);
                return Err(LexError::Unterminated);
            }
            '\\' => match chars.next() {
                Some((_, 'n')) => out.push('\n'),
                Some((_, 't')) => out.push('\t'),
                Some((_, 'r')) => out.push('\r'),
                Some((_, '0')) => out.push('\0'),
                Some((_, '"')) => out.push('"'),
                Some((_, '\\')) => out.push('\\'),
                Some((j, other)) => {
                    // Skip to the end of the string so one bad escape is one error.
                    let end = rest[j..]
                        .find(['"', '\n', '\r'])
                        .map(|k| {
                            let at = j + k;
                            if rest.as_bytes().get(at) == Some(&b'"') {
                                at + 1
                            } else {
                                at
                            }
                        })
                        .unwrap_or(rest.len());
                    lex.bump(end);
                    // `i` counts from after the opening quote.
                    return Err(LexError::BadEscape(other, i + 1));
                }
                None => {
                    lex.bump(rest.len());
                    return Err(LexError::Unterminated);
                }
            },
            _ => out.push(c),
        }
    }
    lex.bump(rest.len());
    Err(LexError::Unterminated)
}

/// The value of a run of digits.
#[derive(Clone, Debug, PartialEq)]
enum IntLit {
    Fits(i64),
    /// 9223372036854775808 (2^63): an int only negated (the smallest int).
    MinMagnitude,
}

fn int_literal(lex: &mut logos::Lexer<'_, Raw>) -> Result<IntLit, LexError> {
    let digits = lex.slice();
    match digits.parse::<i64>() {
        Ok(n) => Ok(IntLit::Fits(n)),
        Err(_) if digits.parse::<u64>() == Ok(i64::MIN.unsigned_abs()) => Ok(IntLit::MinMagnitude),
        Err(_) => Err(LexError::IntTooLarge),
    }
}

/// The diagnostic for an integer literal outside the 64-bit range.
pub(crate) fn int_too_large(span: Span) -> Diagnostic {
    Diagnostic::error(INT_TOO_LARGE, span)
        .with_label("does not fit in 64 bits")
        .with_hint("integers range from -9223372036854775808 to 9223372036854775807")
}

/// The message of [`int_too_large`] (the parser reports it too).
pub(crate) const INT_TOO_LARGE: &str = "integer literal is too large";

/// A token of the language.
#[derive(Clone, Debug, PartialEq)]
pub enum Token {
    Int(i64),
    /// The literal 9223372036854775808, which is an int only after a unary
    /// minus (`-9223372036854775808`, the smallest int).
    MinIntMagnitude,
    Float(f64),
    Str(String),
    /// A name, folded to lower case.
    Ident(String),

    // Keywords of the extended language.
    Let,
    Const,
    If,
    Then,
    Elseif,
    Else,
    End,
    While,
    Do,
    For,
    To,
    In,
    Break,
    Continue,
    Func,
    Return,
    Macro,
    Import,
    Try,
    Catch,
    And,
    Or,
    Not,
    True,
    False,
    Nil,

    /// A Rascal command word (`move`, `maxspd`, `wait`, ...: the table
    /// `vocab::words::COMMANDS`).
    Command(Verb),
    // Rascal value words.
    All,
    By,
    Default,
    On,
    Off,

    // Punctuation.
    Plus,
    Minus,
    Star,
    Slash,
    SlashSlash,
    Percent,
    EqEq,
    NotEq,
    Lt,
    Le,
    Gt,
    Ge,
    Assign,
    LParen,
    RParen,
    LBracket,
    RBracket,
    LBrace,
    RBrace,
    Comma,
    Dot,
    Colon,
    Semi,
    Newline,
    /// Text that is not a token; the lexer has already reported it.
    Error,
}

/// Every keyword but the command words (which are the table
/// `vocab::words::COMMANDS`), in the order of [`Token`], with its
/// spelling.
pub const KEYWORDS: &[(&str, Token)] = &[
    ("let", Token::Let),
    ("const", Token::Const),
    ("if", Token::If),
    ("then", Token::Then),
    ("elseif", Token::Elseif),
    ("else", Token::Else),
    ("end", Token::End),
    ("while", Token::While),
    ("do", Token::Do),
    ("for", Token::For),
    ("to", Token::To),
    ("in", Token::In),
    ("break", Token::Break),
    ("continue", Token::Continue),
    ("func", Token::Func),
    ("return", Token::Return),
    ("macro", Token::Macro),
    ("import", Token::Import),
    ("try", Token::Try),
    ("catch", Token::Catch),
    ("and", Token::And),
    ("or", Token::Or),
    ("not", Token::Not),
    ("true", Token::True),
    ("false", Token::False),
    ("nil", Token::Nil),
    ("all", Token::All),
    ("by", Token::By),
    ("default", Token::Default),
    ("on", Token::On),
    ("off", Token::Off),
];

/// The spelling of every keyword, the command words included.
pub fn keywords() -> impl Iterator<Item = &'static str> {
    KEYWORDS
        .iter()
        .map(|(k, _)| *k)
        .chain(COMMANDS.iter().map(|c| c.word))
}

impl Token {
    /// The keywords that open a block closed by `end`: `if`, `while`,
    /// `for`, `func`, `macro`, `try`. The one list the layout rules, the
    /// nesting limit and the REPL's line gathering all use.
    pub fn opens_block(&self) -> bool {
        matches!(
            self,
            Token::If | Token::While | Token::For | Token::Func | Token::Macro | Token::Try
        )
    }

    /// Words that can only start a statement, never stand inside brackets
    /// (outside a function body there): a line that starts with one ends a
    /// bracket left open on the lines before.
    pub fn starts_statement_only(&self) -> bool {
        matches!(
            self,
            Token::Let
                | Token::Const
                | Token::If
                | Token::While
                | Token::For
                | Token::Return
                | Token::Break
                | Token::Continue
                | Token::Macro
                | Token::Import
                | Token::Try
        ) || matches!(self, Token::Command(v) if v.statement_only())
    }

    /// `(`, `[` or `{`.
    pub fn opens_bracket(&self) -> bool {
        matches!(self, Token::LParen | Token::LBracket | Token::LBrace)
    }

    /// `)`, `]` or `}`.
    pub fn closes_bracket(&self) -> bool {
        matches!(self, Token::RParen | Token::RBracket | Token::RBrace)
    }

    /// The keyword's spelling, if this token is a keyword.
    pub fn keyword_text(&self) -> Option<&'static str> {
        match self {
            Token::Command(v) => Some(v.word()),
            _ => KEYWORDS.iter().find(|(_, t)| t == self).map(|(s, _)| *s),
        }
    }

    fn from_word(word: String) -> Token {
        if let Some((_, t)) = KEYWORDS.iter().find(|(s, _)| *s == word) {
            return t.clone();
        }
        match Verb::from_word(&word) {
            Some(v) => Token::Command(v),
            None => Token::Ident(word),
        }
    }

    /// Binary operators and the comma: a newline after them continues the
    /// statement.
    fn continues_line(&self) -> bool {
        self.is_binary_operator() || *self == Token::Comma
    }

    /// `+ - * / // % == != < <= > >= and or`.
    pub fn is_binary_operator(&self) -> bool {
        matches!(
            self,
            Token::Plus
                | Token::Minus
                | Token::Star
                | Token::Slash
                | Token::SlashSlash
                | Token::Percent
                | Token::EqEq
                | Token::NotEq
                | Token::Lt
                | Token::Le
                | Token::Gt
                | Token::Ge
                | Token::And
                | Token::Or
        )
    }

    /// Tokens after which a new statement begins.
    fn starts_statement_after(&self) -> bool {
        matches!(
            self,
            Token::Newline | Token::Semi | Token::Then | Token::Do | Token::Else | Token::Catch
        )
    }
}

impl fmt::Display for Token {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(k) = self.keyword_text() {
            return write!(f, "`{k}`");
        }
        let s = match self {
            Token::Int(n) => return write!(f, "`{n}`"),
            Token::MinIntMagnitude => "`9223372036854775808`",
            Token::Float(x) => return write!(f, "`{x}`"),
            Token::Str(_) => "a string",
            Token::Ident(name) => return write!(f, "`{name}`"),
            Token::Plus => "`+`",
            Token::Minus => "`-`",
            Token::Star => "`*`",
            Token::Slash => "`/`",
            Token::SlashSlash => "`//`",
            Token::Percent => "`%`",
            Token::EqEq => "`==`",
            Token::NotEq => "`!=`",
            Token::Lt => "`<`",
            Token::Le => "`<=`",
            Token::Gt => "`>`",
            Token::Ge => "`>=`",
            Token::Assign => "`=`",
            Token::LParen => "`(`",
            Token::RParen => "`)`",
            Token::LBracket => "`[`",
            Token::RBracket => "`]`",
            Token::LBrace => "`{`",
            Token::RBrace => "`}`",
            Token::Comma => "`,`",
            Token::Dot => "`.`",
            Token::Colon => "`:`",
            Token::Semi => "`;`",
            Token::Newline => "end of line",
            Token::Error => "invalid text",
            _ => "a keyword",
        };
        f.write_str(s)
    }
}

/// Splits `src` into tokens. Text that is not a token becomes
/// [`Token::Error`] and a diagnostic; lexing never stops early.
pub fn lex(src: &str, file: FileId) -> (Vec<(Token, Span)>, Vec<Diagnostic>) {
    let mut tokens = Vec::new();
    let mut diags = Vec::new();
    let mut lexer = Raw::lexer(src);
    // A byte order mark at the start is not part of the program.
    if src.starts_with('\u{feff}') {
        lexer.bump('\u{feff}'.len_utf8());
    }
    while let Some(result) = lexer.next() {
        let range = lexer.span();
        let span = Span::new(file, range.start, range.end);
        let token = match result {
            Ok(raw) => match foreign(&raw, src, range.clone(), span) {
                Some((token, d)) => {
                    diags.push(d);
                    token
                }
                None => convert(raw),
            },
            Err(err) => {
                diags.push(lex_error(err, span, &src[range.clone()]));
                Token::Error
            }
        };
        tokens.push((token, span));
    }
    (tokens, diags)
}

/// The comments of `src` in order, each from its `#` to the end of its
/// line (the line break not included). [`lex`] skips them; the formatter
/// keeps them. A comment is whatever the lexer skipped from a `#` on (the
/// text between two tokens is only blanks and at most one comment), so a
/// `#` inside a string is never one.
pub fn comments(src: &str, file: FileId) -> Vec<Span> {
    let mut out = Vec::new();
    let mut lexer = Raw::lexer(src);
    let mut gap_start = 0;
    if src.starts_with('\u{feff}') {
        lexer.bump('\u{feff}'.len_utf8());
        gap_start = '\u{feff}'.len_utf8();
    }
    let gap = |from: usize, to: usize, out: &mut Vec<Span>| {
        if let Some(at) = src.get(from..to).and_then(|g| g.find('#')) {
            out.push(Span::new(file, from + at, to));
        }
    };
    while lexer.next().is_some() {
        let range = lexer.span();
        gap(gap_start, range.start, &mut out);
        gap_start = range.end;
    }
    gap(gap_start, src.len(), &mut out);
    out
}

fn convert(raw: Raw) -> Token {
    match raw {
        Raw::Word(w) => Token::from_word(w),
        Raw::Int(IntLit::Fits(n)) => Token::Int(n),
        Raw::Int(IntLit::MinMagnitude) => Token::MinIntMagnitude,
        Raw::Float(x) => Token::Float(x),
        Raw::Str(s) => Token::Str(s),
        Raw::SingleQuoted => Token::Error,
        Raw::Newline => Token::Newline,
        Raw::Plus => Token::Plus,
        Raw::Minus => Token::Minus,
        Raw::Star => Token::Star,
        Raw::Slash => Token::Slash,
        Raw::SlashSlash => Token::SlashSlash,
        Raw::Percent => Token::Percent,
        Raw::EqEq => Token::EqEq,
        Raw::NotEq => Token::NotEq,
        Raw::Lt => Token::Lt,
        Raw::Le => Token::Le,
        Raw::Gt => Token::Gt,
        Raw::Ge => Token::Ge,
        Raw::Assign => Token::Assign,
        Raw::LParen => Token::LParen,
        Raw::RParen => Token::RParen,
        Raw::LBracket => Token::LBracket,
        Raw::RBracket => Token::RBracket,
        Raw::LBrace => Token::LBrace,
        Raw::RBrace => Token::RBrace,
        Raw::Comma => Token::Comma,
        Raw::Dot => Token::Dot,
        Raw::Colon => Token::Colon,
        Raw::Semi => Token::Semi,
        // Read by `foreign` (never reaches here).
        Raw::AndAnd | Raw::Amp => Token::And,
        Raw::OrOr | Raw::Pipe => Token::Or,
        Raw::Bang => Token::Not,
        Raw::LtGt | Raw::EqBang => Token::NotEq,
        Raw::PlusEq | Raw::MinusEq | Raw::StarEq | Raw::SlashEq | Raw::PercentEq => Token::Assign,
    }
}

fn lex_error(err: LexError, span: Span, text: &str) -> Diagnostic {
    match err {
        LexError::BadChar => {
            let shown = text.chars().next().unwrap_or('?');
            let shown_text = if shown.is_control() || shown.is_whitespace() {
                shown.escape_default().to_string()
            } else {
                shown.to_string()
            };
            let d = Diagnostic::error(format!("unexpected character `{shown_text}`"), span)
                .with_label("not part of any token");
            if shown.is_alphabetic() {
                d.with_hint("names use ASCII letters, digits and `_`")
            } else {
                d
            }
        }
        LexError::IntTooLarge => int_too_large(span),
        LexError::BadFloat => Diagnostic::error("number literal is out of range", span),
        LexError::Unterminated => Diagnostic::error("unterminated string", span)
            .with_label("this string has no closing `\"` on its line"),
        LexError::SingleQuoted => Diagnostic::error("strings use double quotes", span)
            .with_label("single quotes do not make a string")
            .with_hint("write \"...\""),
        LexError::BadEscape(c, at) => {
            // Underline the escape itself, not the whole string.
            let start = span.start as usize + at;
            let escape = Span::new(span.file, start, start + 1 + c.len_utf8());
            Diagnostic::error(
                format!("unknown escape `\\{}` in string", c.escape_default()),
                escape,
            )
            .with_label("not an escape")
            .with_hint("the escapes are \\n \\t \\r \\0 \\\" and \\\\ (write \\\\ for a backslash)")
        }
    }
}

/// Whether a keyword at this place is a name: after `.` (a field) or
/// before `:` (a bare map key), where `end` or `if` opens or closes
/// nothing.
pub fn is_name_here(prev: Option<&Token>, next: Option<&Token>) -> bool {
    matches!(prev, Some(Token::Dot)) || matches!(next, Some(Token::Colon))
}

/// What an open bracket or block on the layout stack is.
#[derive(Clone, Copy, PartialEq)]
enum Open {
    /// `(`, `[` or `{`: newlines inside are dropped.
    Bracket,
    /// A block that `end` closes (`if`, `while`, `for`, `func`, `macro`,
    /// `try`): newlines inside separate statements again, also when the
    /// block sits inside brackets (a multi-line `func (x) ... end` passed
    /// as an argument).
    Block,
}

/// Applies the line rules to a token list:
/// - a newline inside `(`, `[` or `{` (and not inside a block opened
///   within them), or after a binary operator or a comma, does not end the
///   statement and is dropped;
/// - a `:` outside brackets is a statement separator (Rascal's `:`), so it
///   becomes `;`;
/// - at the start of a statement, `name -N` or `name +N` (space before
///   the sign, none after it) is Rascal's macro repeat with a signed
///   count, so the sign and the number become one integer.
pub fn layout(tokens: Vec<(Token, Span)>) -> Vec<(Token, Span)> {
    let mut out: Vec<(Token, Span)> = Vec::with_capacity(tokens.len());
    let mut open: Vec<Open> = Vec::new();
    // The tokens with two of lookahead: `ahead[0]` is the next one.
    let mut rest = tokens.into_iter();
    let mut ahead: [Option<(Token, Span)>; 2] = [rest.next(), rest.next()];
    fn peek(ahead: &[Option<(Token, Span)>; 2], k: usize) -> Option<&Token> {
        ahead.get(k)?.as_ref().map(|(t, _)| t)
    }
    let mut advance = |ahead: &mut [Option<(Token, Span)>; 2]| {
        let second = ahead[1].take();
        let next = std::mem::replace(&mut ahead[0], second);
        ahead[1] = rest.next();
        next
    };
    let mut current = advance(&mut ahead);
    while let Some((tok, span)) = current.take() {
        // A keyword after `.` or before a map key's `:` is a name.
        let as_name = is_name_here(out.last().map(|(t, _)| t), peek(&ahead, 0));
        match tok {
            ref t if t.opens_bracket() => open.push(Open::Bracket),
            ref t if t.closes_bracket() => {
                // Blocks left open inside the brackets (a missing `end`,
                // reported by the parser) close with them.
                while let Some(o) = open.pop() {
                    if o == Open::Bracket {
                        break;
                    }
                }
            }
            ref t if t.opens_block() && !as_name => open.push(Open::Block),
            Token::End if !as_name && open.last() == Some(&Open::Block) => {
                open.pop();
            }
            _ => {}
        }
        let in_brackets = open.last() == Some(&Open::Bracket);
        match tok {
            Token::Newline => {
                let continues = out.last().map(|(t, _)| t.continues_line()).unwrap_or(false);
                // A new statement on the next line: the bracket was left
                // open by mistake. The line ends here (the parser reports
                // the missing bracket) and the rest of the file is read as
                // usual.
                let unclosed = in_brackets
                    && peek(&ahead, 0).is_some_and(|t| t.starts_statement_only())
                    && !is_name_here(Some(&Token::Newline), peek(&ahead, 1));
                if unclosed {
                    open.pop();
                    out.push((Token::Newline, span));
                } else if !(in_brackets || continues) {
                    out.push((Token::Newline, span));
                }
            }
            Token::Colon if !in_brackets => out.push((Token::Semi, span)),
            Token::Minus | Token::Plus if !in_brackets => {
                let at_repeat = match out.as_slice() {
                    [.., (before, _), (Token::Ident(_), name)] => {
                        before.starts_statement_after() && name.end < span.start
                    }
                    [(Token::Ident(_), name)] => name.end < span.start,
                    _ => false,
                };
                match &ahead[0] {
                    Some((Token::Int(n), num)) if at_repeat && num.start == span.end => {
                        let value = if tok == Token::Plus {
                            *n
                        } else {
                            n.checked_neg().unwrap_or(i64::MIN)
                        };
                        let merged = span.to(*num);
                        advance(&mut ahead);
                        out.push((Token::Int(value), merged));
                    }
                    Some((Token::MinIntMagnitude, num))
                        if tok == Token::Minus && at_repeat && num.start == span.end =>
                    {
                        let merged = span.to(*num);
                        advance(&mut ahead);
                        out.push((Token::Int(i64::MIN), merged));
                    }
                    _ => out.push((tok, span)),
                }
            }
            other => out.push((other, span)),
        }
        current = advance(&mut ahead);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn toks(src: &str) -> Vec<Token> {
        let (t, d) = lex(src, FileId(0));
        assert!(d.is_empty(), "{d:?}");
        layout(t).into_iter().map(|(t, _)| t).collect()
    }

    #[test]
    fn keywords_fold_case() {
        assert_eq!(
            toks("MOVE All To InitPos"),
            vec![
                Token::Command(Verb::Move { jump: false }),
                Token::All,
                Token::To,
                Token::Command(Verb::Prop(crate::vocab::words::PropCmd::Initpos))
            ]
        );
        assert_eq!(toks("Speed"), vec![Token::Ident("speed".into())]);
    }

    #[test]
    fn newline_rules() {
        assert_eq!(
            toks("f(1,\n2)\nx"),
            vec![
                Token::Ident("f".into()),
                Token::LParen,
                Token::Int(1),
                Token::Comma,
                Token::Int(2),
                Token::RParen,
                Token::Newline,
                Token::Ident("x".into())
            ]
        );
        assert_eq!(toks("1 +\n2"), vec![Token::Int(1), Token::Plus, Token::Int(2)]);
        assert_eq!(
            toks("a: b"),
            vec![Token::Ident("a".into()), Token::Semi, Token::Ident("b".into())]
        );
    }

    #[test]
    fn negative_repeat_count() {
        assert_eq!(toks("sway -2"), vec![Token::Ident("sway".into()), Token::Int(-2)]);
        assert_eq!(toks("x - 2").len(), 3);
        assert_eq!(toks("x-2").len(), 3);
        assert_eq!(toks("y = x -2").len(), 5);
        assert_eq!(toks("nod +2"), vec![Token::Ident("nod".into()), Token::Int(2)]);
        assert_eq!(toks("x + 2").len(), 3);
    }

    #[test]
    fn a_statement_word_ends_an_unclosed_bracket() {
        let t = toks("f(a,\nb\nlet x = [1\nprint(x)");
        // Inside the brackets the line goes on; `let` ends the `(`.
        assert_eq!(t.iter().filter(|t| **t == Token::Newline).count(), 1, "{t:?}");
        let t = toks("f(a\nlet x = 1\nprint(x)\n");
        assert_eq!(t.iter().filter(|t| **t == Token::Newline).count(), 3, "{t:?}");
        // Inside a function body in brackets, lines are statements anyway.
        let t = toks("f(func ()\nlet y = 1\nend)");
        assert_eq!(t.iter().filter(|t| **t == Token::Newline).count(), 2, "{t:?}");
    }

    #[test]
    fn blocks_inside_brackets_keep_newlines() {
        let t = toks("f(func ()\na\nb\nend,\n1)");
        let newlines = t.iter().filter(|t| **t == Token::Newline).count();
        assert_eq!(newlines, 3, "{t:?}");
        // Keywords used as names do not open or close blocks.
        assert!(!toks("({end: 1,\nif: 2})").contains(&Token::Newline));
        assert!(!toks("(m.end\n+ m.if)").contains(&Token::Newline));
        assert_eq!(toks("step"), vec![Token::Ident("step".into())]);
    }

    #[test]
    fn strings_and_errors() {
        assert_eq!(toks(r#""a\n\"b""#), vec![Token::Str("a\n\"b".into())]);
        let (t, d) = lex("\"abc\nx", FileId(0));
        assert_eq!(d.len(), 1);
        assert_eq!(t[0].0, Token::Error);
        let (_, d) = lex("x = 1 @ 2 $", FileId(0));
        assert_eq!(d.len(), 2);
        let (_, d) = lex("99999999999999999999", FileId(0));
        assert_eq!(d.len(), 1);
    }

    #[test]
    fn two_to_the_63_is_a_token_of_its_own() {
        assert_eq!(
            toks("-9223372036854775808"),
            vec![Token::Minus, Token::MinIntMagnitude]
        );
        assert_eq!(toks("09223372036854775808"), vec![Token::MinIntMagnitude]);
        assert_eq!(toks("9223372036854775807"), vec![Token::Int(i64::MAX)]);
        // A repeat count merges with its minus.
        assert_eq!(
            toks("sway -9223372036854775808"),
            vec![Token::Ident("sway".into()), Token::Int(i64::MIN)]
        );
        let (_, d) = lex("9223372036854775809", FileId(0));
        assert_eq!(d.len(), 1);
    }

    #[test]
    fn comments_are_what_the_lexer_skips() {
        let src = "x = 1 # one\n# two\nprint(\"# not\") #three\r\n'#' # four";
        let texts: Vec<&str> = comments(src, FileId(0)).iter().map(|s| &src[s.range()]).collect();
        assert_eq!(texts, ["# one", "# two", "#three", "# four"]);
        assert!(comments("\u{feff}#bom", FileId(0)).len() == 1);
        assert!(comments("x = \"#", FileId(0)).is_empty());
    }

    #[test]
    fn comments_and_numbers() {
        assert_eq!(
            toks("1 2.5 1e3 # move ; x"),
            vec![Token::Int(1), Token::Float(2.5), Token::Float(1000.0)]
        );
    }
}
