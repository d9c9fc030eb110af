//! Mistakes a newcomer from another language makes, found on the tokens
//! before parsing and repaired: each gets an error that names the rsx way,
//! and the token stream is mended so the rest of the file parses as meant
//! (one error, not a cascade). The operators (`&&`, `+=`, …) are mended by
//! the lexer; here are the words and the `++` of a statement:
//!
//! - `function f(x)`, `def f(x)`, `fn f(x)` start a function: `func`;
//! - `var x = 1`, `local x = 1` declare a variable: `let`;
//! - a misspelt `for` (`fro i = 1 to 3`) is read as `for`;
//! - `i++` / `i--` at the end of a statement is dropped;
//! - a word of rsx where a name is declared (`let move = 5`, `func
//!   wait()`, `for end = 1 to 3`, a parameter `func f(if)`) is read as a
//!   name.
//!
//! A word is mended only where it cannot be anything else: at the start
//! of a statement, followed by a name and then the bracket, `=` or `in`
//! that `func`, `let` or `for` would have there (a macro run with a
//! repeat count, `nod f(2)`, is left alone when the file defines a macro
//! of that name).

use std::collections::HashSet;

use crate::diag::Diagnostic;
use crate::lexer::Token;
use crate::source::Span;

/// Words that start a function in other languages.
const FUNC_WORDS: &[&str] = &[
    "function",
    "def",
    "fn",
    "fun",
    "sub",
    "proc",
    "procedure",
    "method",
];
/// Words that declare a variable in other languages.
const LET_WORDS: &[&str] = &["var", "local", "dim", "my", "val", "auto"];

/// Mends the mistakes in `tokens` (see the module doc) and reports each.
pub fn repair(tokens: &mut Vec<(Token, Span)>, src: &str) -> Vec<Diagnostic> {
    let mut diags = Vec::new();
    let defined = defined_names(tokens);
    let mut drop: Vec<usize> = Vec::new();
    for at in declared_words(tokens) {
        if let Some((tok, span)) = tokens.get_mut(at) {
            let Some(word) = tok.keyword_text() else { continue };
            diags.push(
                Diagnostic::error(format!("`{word}` is a word of rsx and cannot be a name"), *span)
                    .with_label("a word of rsx")
                    .with_hint(format!(
                        "the words of rsx and of Rascal (`if`, `end`, `move`, `wait`, ...) cannot name a variable, a function or a parameter: choose another, such as `{word}_1`"
                    )),
            );
            *tok = Token::Ident(word.to_string());
        }
    }
    for i in 0..tokens.len() {
        let at_start = i == 0
            || tokens.get(i - 1).is_some_and(|(t, _)| {
                matches!(
                    t,
                    Token::Newline | Token::Semi | Token::Then | Token::Do | Token::Else
                )
            });
        if let (Some((Token::Ident(word), span)), true) = (tokens.get(i), at_start) {
            let (word, span) = (word.clone(), *span);
            let named = matches!(tokens.get(i + 1), Some((Token::Ident(_), _)));
            let after = tokens.get(i + 2).map(|(t, _)| t.clone());
            let mended = match after {
                _ if !named || defined.contains(&word) => None,
                Some(Token::LParen) if FUNC_WORDS.contains(&word.as_str()) || near(&word, "func") => Some((
                    Token::Func,
                    format!("rsx starts a function with `func`, not `{word}`"),
                    "`func name(a, b) ... end`",
                )),
                Some(Token::Assign) if LET_WORDS.contains(&word.as_str()) || near(&word, "let") => Some((
                    Token::Let,
                    format!("rsx declares a variable with `let`, not `{word}`"),
                    "`let name = value` (`const` for one that never changes)",
                )),
                Some(Token::Assign | Token::In) if near(&word, "for") => Some((
                    Token::For,
                    format!("`{word}` is not a word of rsx: did you mean `for`?"),
                    "`for i = 1 to 3 do ... end`",
                )),
                _ => None,
            };
            if let Some((token, message, hint)) = mended {
                diags.push(
                    Diagnostic::error(message, span)
                        .with_label("read as `".to_string() + token_word(&token) + "`")
                        .with_hint(hint),
                );
                if let Some(t) = tokens.get_mut(i) {
                    t.0 = token;
                }
            }
        }
        // `i++` / `i--` ending a statement (`+ +` could only go on to the
        // next line as a unary plus, which is never what was meant).
        if let (Some((a, sa)), Some((b, sb))) = (tokens.get(i), tokens.get(i + 1)) {
            let pair = matches!((a, b), (Token::Plus, Token::Plus) | (Token::Minus, Token::Minus));
            let ends = matches!(
                tokens.get(i + 2),
                None | Some((Token::Newline | Token::Semi | Token::RParen, _))
            );
            let after_operand = i > 0
                && tokens
                    .get(i - 1)
                    .is_some_and(|(t, _)| matches!(t, Token::Ident(_) | Token::RBracket | Token::RParen));
            if pair && ends && after_operand && sa.end == sb.start && !drop.contains(&i) {
                let op = if *a == Token::Plus { "+" } else { "-" };
                let target = target_before(src, sa.start as usize);
                let d = Diagnostic::error(format!("rsx has no `{op}{op}`"), Span { end: sb.end, ..*sa })
                    .with_label("not an rsx operator")
                    .with_hint(format!("write `{target} = {target} {op} 1`"));
                diags.push(d);
                drop.extend([i, i + 1]);
            }
        }
    }
    if !drop.is_empty() {
        let mut k = 0;
        tokens.retain(|_| {
            let keep = !drop.contains(&k);
            k += 1;
            keep
        });
    }
    diags
}

/// Where a name is declared and a word of rsx stands: after `let`,
/// `const`, `for`, a function's `func`, and among its parameters.
fn declared_words(tokens: &[(Token, Span)]) -> Vec<usize> {
    let is_word = |k: usize| {
        tokens
            .get(k)
            .is_some_and(|(t, _)| t.keyword_text().is_some() && *t != Token::LParen)
    };
    let mut out = Vec::new();
    for (i, (t, _)) in tokens.iter().enumerate() {
        match t {
            Token::Let | Token::Const | Token::For if is_word(i + 1) => out.push(i + 1),
            Token::Func => {
                let mut k = i + 1;
                if is_word(k) && tokens.get(k + 1).is_some_and(|(t, _)| *t == Token::LParen) {
                    out.push(k);
                    k += 1;
                } else if matches!(tokens.get(k), Some((Token::Ident(_), _))) {
                    k += 1;
                }
                if !matches!(tokens.get(k), Some((Token::LParen, _))) {
                    continue;
                }
                k += 1;
                while let Some((t, _)) = tokens.get(k) {
                    match t {
                        Token::RParen | Token::Newline => break,
                        Token::Comma | Token::Ident(_) => {}
                        _ if t.keyword_text().is_some() => out.push(k),
                        _ => break,
                    }
                    k += 1;
                }
            }
            _ => {}
        }
    }
    out
}

/// The names the file defines as a function, a macro or a variable (a
/// word so defined is never mended).
fn defined_names(tokens: &[(Token, Span)]) -> HashSet<String> {
    tokens
        .windows(2)
        .filter_map(|w| match w {
            [(Token::Func | Token::Macro | Token::Let | Token::Const, _), (Token::Ident(n), _)] => {
                Some(n.clone())
            }
            _ => None,
        })
        .collect()
}

/// The text of a statement from its line's start up to `at` (what `i++`
/// increments), or `x` when it is long or empty.
fn target_before(src: &str, at: usize) -> String {
    let before = src.get(..at).unwrap_or("");
    let line = before.rsplit(['\n', ';']).next().unwrap_or("").trim();
    if line.is_empty() || line.len() > 40 {
        "x".into()
    } else {
        line.into()
    }
}

/// Whether `word` is `keyword` with one letter wrong, missing, added or
/// two letters swapped.
fn near(word: &str, keyword: &str) -> bool {
    if word == keyword {
        return false;
    }
    let (a, b): (Vec<char>, Vec<char>) = (word.chars().collect(), keyword.chars().collect());
    let swapped = a.len() == b.len()
        && (0..a.len().saturating_sub(1)).any(|i| {
            let mut s = a.clone();
            s.swap(i, i + 1);
            s == b
        });
    swapped || edit_distance(&a, &b) == 1
}

fn edit_distance(a: &[char], b: &[char]) -> usize {
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.iter().enumerate() {
        let mut cur = vec![i + 1];
        for (j, cb) in b.iter().enumerate() {
            let sub = prev.get(j).copied().unwrap_or(0) + usize::from(ca != cb);
            let del = prev.get(j + 1).copied().unwrap_or(0) + 1;
            let ins = cur.get(j).copied().unwrap_or(0) + 1;
            cur.push(sub.min(del).min(ins));
        }
        prev = cur;
    }
    prev.last().copied().unwrap_or(0)
}

fn token_word(t: &Token) -> &'static str {
    t.keyword_text().unwrap_or("?")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn near_words_are_one_edit_or_one_swap_away() {
        assert!(near("fro", "for"));
        assert!(near("fo", "for"));
        assert!(near("forr", "for"));
        assert!(near("fucn", "func"));
        assert!(!near("for", "for"));
        assert!(!near("from", "for"));
        assert!(!near("nod", "for"));
    }
}
