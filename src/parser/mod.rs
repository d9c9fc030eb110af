//! The parser: tokens to a spanned syntax tree, with chumsky.
//!
//! [`parse`] lexes, applies the line rules and parses one file. Syntax errors
//! do not stop parsing: a statement that fails is skipped up to the end of
//! its line and parsing goes on, so every independent error of a file is
//! reported in one run. Grammar: `grammar/rsx.ebnf`.

mod grammar;
mod mistakes;
mod nesting;
mod unclosed;

pub use nesting::MAX_NESTING;

use chumsky::error::{Rich, RichPattern, RichReason};
use chumsky::span::SimpleSpan;

use crate::ast::Block;
use crate::diag::Diagnostic;
use crate::lexer::{self, Token};
use crate::source::{FileId, Span};

/// What parsing one file (or one REPL entry) gave.
#[derive(Debug)]
pub struct Parsed {
    /// The statements; those that failed to parse are `StmtKind::Error`.
    pub block: Block,
    /// Lexing and parsing errors, in source order.
    pub diags: Vec<Diagnostic>,
    /// True when the text ended inside an unfinished construct (an open
    /// block or bracket): the REPL reads another line instead of failing.
    pub incomplete: bool,
}

/// The tokens of `src` the grammar reads (lexed, with the common
/// mistakes repaired and the layout applied), and the lexer's diagnostics.
fn lexed(src: &str, file: FileId) -> (Vec<(Token, Span)>, Vec<Diagnostic>) {
    let (mut tokens, mut diags) = lexer::lex(src, file);
    diags.extend(mistakes::repair(&mut tokens, src));
    (lexer::layout(tokens), diags)
}

/// Tokens with the spans chumsky reads.
fn spanned(tokens: Vec<(Token, Span)>) -> Vec<(Token, SimpleSpan)> {
    tokens
        .into_iter()
        .map(|(t, s)| (t, SimpleSpan::from(s.start as usize..s.end as usize)))
        .collect()
}

/// Lexes and parses `src` as file `file`.
pub fn parse(src: &str, file: FileId) -> Parsed {
    let (tokens, mut diags) = lexed(src, file);
    if let Some(d) = nesting::check(&tokens) {
        diags.push(d);
        return Parsed {
            block: Vec::new(),
            diags,
            incomplete: false,
        };
    }
    let keyword_names = keyword_macro_names(&tokens);
    let len = src.len();
    let eoi = SimpleSpan::from(len..len);
    let (block, errors) = grammar::parse_program(spanned(tokens), eoi, file);
    // The parser owned its tokens: the diagnostics read them again (the
    // lexer gives the same for the same text), only when there are some.
    let simple = if errors.is_empty() {
        Vec::new()
    } else {
        spanned(lexed(src, file).0)
    };
    let mut incomplete = false;
    // Where the lexer reported errors: a parse error later on the same line
    // is a consequence of the same mistake (a string that ran to the end of
    // the line, say) and is not reported again.
    let lex_errors: Vec<usize> = diags
        .iter()
        .filter_map(|d| d.span)
        .map(|s| s.start as usize)
        .collect();
    let after_lex_error = |at: usize| {
        // An error at the end of the text belongs to its last line.
        let at = src.get(..at).map_or(at, |t| t.trim_end().len());
        lex_errors
            .iter()
            .any(|&l| l <= at && !src.get(l..at).is_some_and(|t| t.contains('\n')))
    };
    // Where a word of rsx stands for a name: the parser's other errors
    // there (a misplaced `end`, say) are that one mistake again.
    let mut word_as_name: Vec<usize> = Vec::new();
    let mut parse_diags = Vec::new();
    for err in errors {
        if err.found().is_none() {
            incomplete = true;
        }
        // Text the lexer could not read has its own diagnostic already.
        if matches!(err.found(), Some(Token::Error)) || after_lex_error(err.span().start) {
            continue;
        }
        let (kind, d) = to_diagnostic(&err, file, src, &simple);
        if kind == Found::WordAsName {
            word_as_name.push(err.span().start);
        }
        parse_diags.push((err.span().start, kind, d));
    }
    // At the end of the text, several constructs may be cut off at once:
    // when one says what it lacks there (an operand), the block around it
    // is not reported at its start as well.
    let plain_end = parse_diags.iter().any(|(_, k, _)| *k == Found::EndOfInput);
    diags.extend(
        parse_diags
            .into_iter()
            .filter(|(at, k, _)| !word_as_name.contains(at) || *k == Found::WordAsName)
            .filter(|(_, k, _)| !(plain_end && *k == Found::NoEnd))
            .map(|(_, _, d)| d),
    );
    for d in &mut diags {
        if let Some(kw) = d
            .span
            .and_then(|s| keyword_names.iter().find(|(at, _)| *at == s.start))
        {
            d.hint.get_or_insert_with(|| {
                format!(
                    "`{}` is a word of rsx, so it cannot name a macro in a .rsx program; plain Rascal \
                     allows it: run the file as plain Rascal (a .rbx file, or `rsx run --rascal`)",
                    kw.1
                )
            });
        }
    }
    diags.sort_by_key(|d| d.span.map(|s| (s.start, s.end)));
    Parsed {
        block: block.unwrap_or_default(),
        diags: merge_duplicates(diags),
        incomplete,
    }
}

/// Where a keyword follows `macro` (plain Rascal may name a macro `if`;
/// rsx cannot), with the keyword.
fn keyword_macro_names(tokens: &[(Token, Span)]) -> Vec<(u32, &'static str)> {
    tokens
        .iter()
        .zip(tokens.iter().skip(1))
        .filter(|(first, _)| first.0 == Token::Macro)
        .filter_map(|(_, (name, at))| name.keyword_text().map(|k| (at.start, k)))
        // Names a Nexus reads as its own commands cannot be called there either.
        .filter(|(_, k)| {
            !["macro", "end", "wait", "pause"].contains(k)
                && !crate::vocab::words::native_words().any(|p| k.starts_with(p))
        })
        .collect()
}

/// One diagnostic per place and message: at the end of the text, the
/// statement that is cut off and each block around it report the same
/// thing. The first says what was expected; a repeat adds what was being
/// parsed ("while parsing this function definition") when the first does
/// not say.
fn merge_duplicates(diags: Vec<Diagnostic>) -> Vec<Diagnostic> {
    let mut out: Vec<Diagnostic> = Vec::with_capacity(diags.len());
    for d in diags {
        if let Some(prev) = out.last_mut() {
            if prev.span == d.span && prev.message == d.message {
                if prev.labels.is_empty() {
                    prev.labels = d.labels;
                }
                if prev.hint.is_none() {
                    prev.hint = d.hint;
                }
                continue;
            }
        }
        out.push(d);
    }
    out
}

fn pattern_text(p: &RichPattern<'_, Token>) -> String {
    match p {
        RichPattern::Token(t) => t.to_string(),
        RichPattern::Label(l) => l.to_string(),
        RichPattern::Identifier(i) => format!("`{i}`"),
        RichPattern::Any => "something".to_string(),
        RichPattern::SomethingElse => "something else".to_string(),
        RichPattern::EndOfInput => "end of input".to_string(),
        _ => "something else".to_string(),
    }
}

/// Operators and postfix brackets could follow almost any expression; they
/// are listed only when nothing more telling is expected.
fn is_continuation(p: &RichPattern<'_, Token>) -> bool {
    match p {
        RichPattern::Token(t) => {
            t.is_binary_operator()
                || matches!(
                    &**t,
                    Token::LParen | Token::LBracket | Token::Dot | Token::Comma | Token::Assign
                )
        }
        RichPattern::SomethingElse | RichPattern::Any => true,
        _ => false,
    }
}

fn summarize_expected(expected: &[RichPattern<'_, Token>]) -> String {
    let telling: Vec<String> = expected
        .iter()
        .filter(|p| !is_continuation(p))
        .map(pattern_text)
        .collect();
    if telling.is_empty() {
        join_alternatives(expected.iter().map(pattern_text).collect())
    } else {
        join_alternatives(telling)
    }
}

fn join_alternatives(mut items: Vec<String>) -> String {
    items.sort();
    items.dedup();
    match items.len() {
        0 => "something else".to_string(),
        1 => items.remove(0),
        _ => {
            let last = items.pop().unwrap_or_default();
            format!("{} or {}", items.join(", "), last)
        }
    }
}

/// A hint for a token that is not what the parser expected, from the token
/// and the text just before it.
fn hint_for(found: &Token, expected: &[RichPattern<'_, Token>], before: &str) -> Option<String> {
    let wanted_field = expected
        .iter()
        .any(|p| matches!(p, RichPattern::Label(l) if *l == grammar::label::FIELD_NAME));
    match found {
        // `if x = 1 then`, `print(x = 1)`: a comparison was meant.
        Token::Assign
            if expected.iter().any(|p| {
                matches!(p, RichPattern::Token(t) if matches!(&**t, Token::Then | Token::Do | Token::RParen | Token::Comma | Token::RBracket))
            }) =>
        {
            Some("`=` assigns a value; to compare, write `==`".to_string())
        }
        Token::Ident(w) if w == "elsif" || w == "elif" => Some("write `elseif`".to_string()),
        // `move i+1 to 0`: the servo list ended at `i`.
        Token::Plus | Token::Minus | Token::Star | Token::Slash | Token::SlashSlash | Token::Percent
            if expected
                .iter()
                .any(|p| matches!(p, RichPattern::Label(l) if *l == grammar::label::MOVE_TYPE)) =>
        {
            Some(
                "a servo in a servo list is a number, a name or a call: put a computed servo in parentheses, \
                 as in `move (i + 1) to 0`"
                    .to_string(),
            )
        }
        // `aux 1 on` reads as a repeat of a macro `aux`, which `on` cannot
        // follow.
        _ if before
            .rsplit('\n')
            .next()
            .unwrap_or("")
            .trim_start()
            .to_ascii_lowercase()
            .starts_with("aux ") =>
        {
            Some(
                "`aux` outputs belong to the parallel-port Robix controller; the USB pod has digital outputs: `digout 1 on`"
                    .to_string(),
            )
        }
        // `elif x < 1 then` on a line of its own reads as a statement that
        // the `then` cannot follow.
        _ if {
            let line = before.rsplit('\n').next().unwrap_or("").trim_start();
            let word: String = line.chars().take_while(|c| c.is_ascii_alphabetic()).collect();
            let word = word.to_ascii_lowercase();
            (word == "elsif" || word == "elif") && line.len() > word.len()
        } =>
        {
            Some("write `elseif`".to_string())
        }
        Token::Dot if wanted_field && before.ends_with('.') => {
            Some("rsx has no `..`: count with `for i = 1 to 3 do`, or make a list with `range(1, 4)`".to_string())
        }
        _ if wanted_field => {
            // `1.` or `1.5.2`: the text before the dot is a number.
            let head = before.strip_suffix('.')?;
            let number: String = head
                .chars()
                .rev()
                .take_while(|c| c.is_ascii_digit() || *c == '.')
                .collect();
            if let (true, Token::Int(n)) = (number.is_empty(), found) {
                // `l.0`: a list indexed as in some other languages.
                let name: String = head
                    .chars()
                    .rev()
                    .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                    .collect::<Vec<_>>()
                    .into_iter()
                    .rev()
                    .collect();
                let name = if name.is_empty() { "l".to_string() } else { name };
                return Some(format!(
                    "`.` reads a map's field by its name; index a list with brackets: `{name}[{n}]`"
                ));
            }
            if number.is_empty() || !head.ends_with(|c: char| c.is_ascii_digit()) {
                return None;
            }
            if number.contains('.') {
                Some("a number has one decimal point at most".to_string())
            } else {
                Some(format!(
                    "a float needs a digit after its point: `{}.0`",
                    number.chars().rev().collect::<String>()
                ))
            }
        }
        _ => None,
    }
}

/// What a parse error was found to be, for choosing which errors of a
/// file to report (told by this, never by the message's text).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Found {
    /// A word of rsx where a name must be.
    WordAsName,
    /// A block with no `end`, the text ending inside it.
    NoEnd,
    /// The text ended where something else was expected.
    EndOfInput,
    Other,
}

/// The error for something missing that the parser noticed only later (a
/// block's `end`, a closing bracket), pointed at what was left open; or
/// for a word of rsx where a name must be.
fn misplaced(
    err: &Rich<'_, Token, SimpleSpan>,
    file: FileId,
    src: &str,
    tokens: &[(Token, SimpleSpan)],
) -> Option<(Found, Diagnostic)> {
    let s = err.span();
    let span = Span::new(file, s.start, s.end);
    let RichReason::ExpectedFound { expected, found } = err.reason() else {
        return None;
    };
    let wants = |t: Token| {
        expected
            .iter()
            .any(|p| matches!(p, RichPattern::Token(x) if **x == t))
    };
    let wants_name = expected
        .iter()
        .any(|p| matches!(p, RichPattern::Label(l) if *l == grammar::label::NAME));
    // A macro's name has its own hint (plain Rascal allows these words).
    let after_macro = tokens
        .iter()
        .take_while(|(_, t)| t.start < s.start)
        .last()
        .is_some_and(|(t, _)| *t == Token::Macro);
    if let (true, false, Some(word)) = (
        wants_name,
        after_macro,
        found.as_deref().and_then(Token::keyword_text),
    ) {
        return Some((
            Found::WordAsName,
            Diagnostic::error(format!("`{word}` is a word of rsx and cannot be a name"), span)
                .with_label("a word of rsx")
                .with_hint(format!(
                    "the words of rsx and of Rascal (`if`, `end`, `move`, `wait`, ...) cannot name a variable, a function or a parameter: choose another, such as `{word}_1`"
                )),
        ));
    }
    let closer = [Token::RParen, Token::RBracket, Token::RBrace]
        .into_iter()
        .find(|t| wants(t.clone()));
    if let Some(closer) = closer {
        let (open, at) = unclosed::unclosed_bracket(tokens, s.start)?;
        if !unclosed::between(src, at.end, s.start).contains('\n') {
            return None;
        }
        let here = Span::new(file, at.start, at.end);
        return Some((
            Found::Other,
            Diagnostic::error(format!("this {open} is not closed"), here)
                .with_label(format!("opened here; {closer} is missing"))
                .with_secondary(span, format!("expected {closer} before this"))
                .with_hint("a bracket may go on over several lines, but it must be closed"),
        ));
    }
    // (After an operator, the missing operand is the thing to say.)
    let wants_operand = expected
        .iter()
        .any(|p| matches!(p, RichPattern::Label(l) if *l == grammar::label::EXPRESSION));
    if found.is_none() && wants(Token::End) && !wants_operand {
        let block = unclosed::unclosed_block(tokens, src)?;
        let word = block.keyword.keyword_text().unwrap_or("block");
        let here = Span::new(file, block.span.start, block.span.end);
        let d = Diagnostic::error(format!("this `{word}` has no `end`"), here)
            .with_label("opened here")
            .with_secondary(span, "the text ends here, inside it");
        return Some((
            Found::NoEnd,
            if block.after_else {
                d.with_hint(
                    "`else if` starts a new `if` inside the `else`, which needs its own `end`: write `elseif`",
                )
            } else {
                d.with_hint(format!("add the `end` of this `{word}` where its block stops"))
            },
        ));
    }
    None
}

fn to_diagnostic(
    err: &Rich<'_, Token, SimpleSpan>,
    file: FileId,
    src: &str,
    tokens: &[(Token, SimpleSpan)],
) -> (Found, Diagnostic) {
    let s = err.span();
    let span = Span::new(file, s.start, s.end);
    if let Some(found) = misplaced(err, file, src, tokens) {
        return found;
    }
    // 9223372036854775808 without a minus: reported as the lexer reports
    // any literal too large (what was being parsed adds nothing).
    if matches!(err.reason(), RichReason::Custom(m) if m == lexer::INT_TOO_LARGE) {
        return (Found::Other, lexer::int_too_large(span));
    }
    let mut kind = Found::Other;
    let mut diag = match err.reason() {
        RichReason::ExpectedFound { expected, found } => {
            let found_text = match found {
                Some(t) => t.to_string(),
                None => "end of input".to_string(),
            };
            let expected = summarize_expected(expected);
            let top_level = err.contexts().next().is_none();
            let stray_end = top_level && matches!(found.as_deref(), Some(Token::End));
            let before = src.get(..s.start).unwrap_or("").trim_end_matches([' ', '\t']);
            let line_start = before
                .rsplit('\n')
                .next()
                .unwrap_or("")
                .trim_start()
                .to_ascii_lowercase();
            let message = if stray_end {
                "misplaced `end`: nothing here to close".to_string()
            } else if line_start.starts_with("aux ") {
                "`aux` is not a command of the USB pod".to_string()
            } else {
                if found.is_none() {
                    kind = Found::EndOfInput;
                }
                format!("unexpected {found_text}")
            };
            let hint = found
                .as_deref()
                .and_then(|t| hint_for(t, err.expected().cloned().collect::<Vec<_>>().as_slice(), before));
            let d = Diagnostic::error(message, span).with_label(format!("expected {expected}"));
            if let Some(h) = hint {
                d.with_hint(h)
            } else if stray_end {
                d.with_hint("`end` closes `if`, `while`, `for`, `func`, `macro` and `try`")
            } else if found.is_none() {
                d.with_hint(
                    "the text ends inside an unfinished statement (is an `end` or a bracket missing?)",
                )
            } else {
                d
            }
        }
        RichReason::Custom(msg) => match msg.split_once(grammar::HINT) {
            Some((m, h)) => Diagnostic::error(m, span).with_hint(h),
            None => Diagnostic::error(msg.clone(), span),
        },
    };
    // The innermost construct being parsed (the enclosing ones add little,
    // and many nested ones make an unreadable picture).
    if let Some((ctx, cs)) = err.contexts().next() {
        let what = pattern_text(ctx);
        let what = what
            .strip_prefix("a ")
            .or_else(|| what.strip_prefix("an "))
            .unwrap_or(&what);
        diag = diag.with_secondary(
            Span::new(file, cs.start, cs.end),
            format!("while parsing this {what}"),
        );
    }
    (kind, diag)
}

#[cfg(test)]
mod tests;
