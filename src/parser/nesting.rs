//! The nesting limit, checked on the tokens before parsing.
//!
//! Brackets and blocks (`if`/`while`/`for`/`func`/`macro`/`try` … `end`)
//! nest the parser's recursion; text nested thousands of levels deep would
//! cost the parser memory and stack out of all proportion, so such a file is
//! refused with one diagnostic before it is parsed. Flat text of any length
//! (long operator chains, lists, argument lists, blocks) is not affected.
//! The count only needs to be close: a stray `end` or a missing bracket is
//! the parser's to report.

use crate::diag::Diagnostic;
use crate::lexer::Token;
use crate::source::Span;

/// Deepest nesting of brackets and blocks the parser accepts.
pub const MAX_NESTING: usize = 200;

/// Whether a keyword is a name here: after `.` and before `:` (a map key).
fn keyword_as_name(tokens: &[(Token, Span)], i: usize) -> bool {
    let prev = i.checked_sub(1).map(|j| &tokens[j].0);
    let next = tokens.get(i + 1).map(|t| &t.0);
    matches!(prev, Some(Token::Dot)) || matches!(next, Some(Token::Colon))
}

/// The diagnostic for the first place the text nests more than
/// [`MAX_NESTING`] levels deep, if it does.
pub fn check(tokens: &[(Token, Span)]) -> Option<Diagnostic> {
    let mut depth: usize = 0;
    for (i, (tok, span)) in tokens.iter().enumerate() {
        let as_name = keyword_as_name(tokens, i);
        match tok {
            Token::LParen | Token::LBracket | Token::LBrace => depth += 1,
            Token::If | Token::While | Token::For | Token::Func | Token::Macro | Token::Try if !as_name => {
                depth += 1
            }
            Token::RParen | Token::RBracket | Token::RBrace => depth = depth.saturating_sub(1),
            Token::End if !as_name => depth = depth.saturating_sub(1),
            _ => {}
        }
        if depth > MAX_NESTING {
            return Some(
                Diagnostic::error("this is nested too deeply", *span)
                    .with_label(format!("more than {MAX_NESTING} levels of brackets and blocks"))
                    .with_hint(format!(
                        "rsx accepts up to {MAX_NESTING} levels of nested brackets and blocks; \
                         name parts with `let`, or move them into functions"
                    )),
            );
        }
    }
    None
}
