//! Where a missing `end` or closing bracket belongs. The parser finds out
//! that something is missing only where the text goes on without it (at
//! the end of the file, or on a later line); these guesses point the error
//! at the block or bracket that was left open instead.
//!
//! A block's `end` is matched with the innermost open block; when an `end`
//! that starts its line is indented less than the line of the block it
//! closes, that block is an inner one whose own `end` is missing (the
//! `end` belongs to a block around it): that is the one reported. Without
//! such a clue, the innermost block still open at the end of the text is.

use chumsky::span::SimpleSpan;

use crate::lexer::{is_name_here, Token};

/// A block left open: its keyword, where it is, and whether it is an `if`
/// right after `else` on its line (`else if`, meant as `elseif`).
pub struct OpenBlock {
    pub keyword: Token,
    pub span: SimpleSpan,
    pub after_else: bool,
}

/// The block whose `end` is missing, if one is.
pub fn unclosed_block(tokens: &[(Token, SimpleSpan)], src: &str) -> Option<OpenBlock> {
    let mut open: Vec<OpenBlock> = Vec::new();
    let mut suspect: Option<OpenBlock> = None;
    // The last `else if` closed inside a block that is still open: its
    // `end` was taken for the outer `if`'s.
    let mut else_if: Option<(OpenBlock, usize)> = None;
    for (i, (tok, span)) in tokens.iter().enumerate() {
        let prev = i.checked_sub(1).and_then(|p| tokens.get(p)).map(|(t, _)| t);
        let next = tokens.get(i + 1).map(|(t, _)| t);
        if is_name_here(prev, next) {
            continue;
        }
        if tok.opens_block() {
            let after_else = *tok == Token::If
                && matches!(prev, Some(Token::Else))
                && !between(
                    src,
                    i.checked_sub(1)
                        .and_then(|p| tokens.get(p))
                        .map_or(0, |(_, s)| s.end),
                    span.start,
                )
                .contains('\n');
            open.push(OpenBlock {
                keyword: tok.clone(),
                span: *span,
                after_else,
            });
        } else if *tok == Token::End {
            let Some(block) = open.pop() else { continue };
            let starts_line = between(src, line_start(src, span.start), span.start)
                .trim()
                .is_empty();
            let same_line = !between(src, block.span.start, span.start).contains('\n');
            if suspect.is_none()
                && starts_line
                && !same_line
                && indent(src, span.start) < indent(src, block.span.start)
            {
                suspect = Some(block);
            } else if block.after_else {
                else_if = Some((block, open.len()));
            }
        }
    }
    if suspect.is_some() {
        return suspect;
    }
    match else_if {
        // Its outer block is the one still open at the end.
        Some((b, depth)) if depth > 0 && depth == open.len() => Some(b),
        _ => open.pop(),
    }
}

/// The innermost bracket still open at byte `at`, and its token.
pub fn unclosed_bracket(tokens: &[(Token, SimpleSpan)], at: usize) -> Option<(Token, SimpleSpan)> {
    let mut open: Vec<(Token, SimpleSpan)> = Vec::new();
    for (tok, span) in tokens.iter().take_while(|(_, s)| s.start < at) {
        if tok.opens_bracket() {
            open.push((tok.clone(), *span));
        } else if tok.closes_bracket() {
            open.pop();
        }
    }
    open.pop()
}

/// The text from `a` to `b`.
pub fn between(src: &str, a: usize, b: usize) -> &str {
    src.get(a.min(b)..b).unwrap_or("")
}

fn line_start(src: &str, at: usize) -> usize {
    src.get(..at).and_then(|t| t.rfind('\n')).map_or(0, |i| i + 1)
}

/// The width of the indentation of the line `at` is on.
fn indent(src: &str, at: usize) -> usize {
    let start = line_start(src, at);
    src.get(start..)
        .unwrap_or("")
        .chars()
        .take_while(|c| *c == ' ' || *c == '\t')
        .map(|c| if c == '\t' { 4 } else { 1 })
        .sum()
}
