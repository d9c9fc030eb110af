//! The nesting limit, checked on the tokens before parsing.
//!
//! Text nested thousands of levels deep would cost the parser, the
//! resolver and the interpreter stack and memory out of all proportion, so
//! a file that nests deeper than [`MAX_NESTING`] is refused with one
//! diagnostic before it is parsed. One rule counts every kind of nesting
//! the same way, one level each:
//! - a bracket of any kind, `(`, `[` or `{` (grouping, a call's arguments,
//!   an index, a list, a map), until it closes;
//! - a block opened by one of [`Token::opens_block`]'s keywords, until its
//!   `end` (a block left open inside brackets closes with them);
//! - a prefix operator (`not`, unary `-`), until the operand it belongs to
//!   ends;
//! - a suffix of a chain (`a.b[i](x)`): a `.field` from the dot, an index
//!   or a call from its closing bracket (while open it is a bracket), each
//!   until the operand ends, so `f(g(x))` is two levels and a chain of n
//!   suffixes n levels.
//!
//! Flat text of any length (operator chains, lists, argument lists,
//! statements in a block) does not nest and is not limited. The count is
//! made before the parser sees the text, so it does not depend on how the
//! text parses: a stray `end` or a missing bracket is the parser's to
//! report.

use crate::diag::Diagnostic;
use crate::lexer::{is_name_here, Token};
use crate::source::Span;

/// Deepest nesting of brackets, blocks and operators the parser accepts.
pub const MAX_NESTING: usize = 200;

/// An open bracket or block, with the prefix and suffix levels of the
/// operand being read inside it.
struct Frame {
    bracket: bool,
    /// A call's or an index's bracket: when it closes, the suffix counts
    /// in the frame around it.
    suffix: bool,
    /// Whether the frame is a level (a function's parameter list, which
    /// holds only names, is part of its header and is not).
    level: usize,
    operand_levels: usize,
}

/// Tokens that complete an operand: after one, `.`, `(` and `[` are
/// suffixes and `-` is a binary minus.
fn completes_operand(t: &Token) -> bool {
    matches!(
        t,
        Token::Ident(_)
            | Token::Int(_)
            | Token::MinIntMagnitude
            | Token::Float(_)
            | Token::Str(_)
            | Token::True
            | Token::False
            | Token::Nil
            | Token::On
            | Token::Off
            | Token::RParen
            | Token::RBracket
            | Token::RBrace
    )
}

/// The diagnostic for the first place the text nests more than
/// [`MAX_NESTING`] levels deep, if it does.
pub fn check(tokens: &[(Token, Span)]) -> Option<Diagnostic> {
    let mut frames = vec![Frame {
        bracket: false,
        suffix: false,
        level: 0,
        operand_levels: 0,
    }];
    let mut depth: usize = 0;
    for (i, (tok, span)) in tokens.iter().enumerate() {
        let prev = i.checked_sub(1).and_then(|j| tokens.get(j)).map(|t| &t.0);
        let before_prev = i.checked_sub(2).and_then(|j| tokens.get(j)).map(|t| &t.0);
        let as_name = is_name_here(prev, tokens.get(i + 1).map(|t| &t.0));
        // A keyword after `.` is a field name: it completes an operand too.
        let field_name = before_prev == Some(&Token::Dot);
        let after_operand = prev.is_some_and(|p| completes_operand(p) || field_name);
        // A function's parameter list is not a call.
        let params = prev == Some(&Token::Func) || before_prev == Some(&Token::Func);
        let suffix = after_operand && !params && matches!(tok, Token::Dot | Token::LParen | Token::LBracket);
        let prefix = *tok == Token::Not || (*tok == Token::Minus && !after_operand);
        // Anything else after a complete operand ends it: its prefix and
        // suffix levels close.
        if after_operand && !suffix {
            if let Some(f) = frames.last_mut() {
                depth -= f.operand_levels;
                f.operand_levels = 0;
            }
        }
        if (suffix && *tok == Token::Dot) || prefix {
            if let Some(f) = frames.last_mut() {
                f.operand_levels += 1;
                depth += 1;
            }
        }
        if tok.opens_bracket() || (tok.opens_block() && !as_name) {
            let level = usize::from(!(params && *tok == Token::LParen));
            frames.push(Frame {
                bracket: tok.opens_bracket(),
                suffix,
                level,
                operand_levels: 0,
            });
            depth += level;
        } else if tok.closes_bracket() {
            // Up to and including the innermost open bracket.
            while frames.len() > 1 {
                let Some(f) = frames.pop() else { break };
                depth -= f.level + f.operand_levels;
                if f.bracket {
                    if f.suffix {
                        if let Some(outer) = frames.last_mut() {
                            outer.operand_levels += 1;
                            depth += 1;
                        }
                    }
                    break;
                }
            }
        } else if *tok == Token::Newline && frames.len() > 1 && frames.last().is_some_and(|f| f.bracket) {
            // The layout keeps a line end inside a bracket only where the
            // bracket was left open: it closes there.
            if let Some(f) = frames.pop() {
                depth -= f.level + f.operand_levels;
            }
        } else if *tok == Token::End
            && !as_name
            && frames.len() > 1
            && frames.last().is_some_and(|f| !f.bracket)
        {
            if let Some(f) = frames.pop() {
                depth -= f.level + f.operand_levels;
            }
        }
        if depth > MAX_NESTING {
            return Some(
                Diagnostic::error("this is nested too deeply", *span)
                    .with_label(format!(
                        "more than {MAX_NESTING} levels of brackets, blocks and operators"
                    ))
                    .with_hint(format!(
                        "rsx accepts up to {MAX_NESTING} levels of nested brackets, blocks and operators; \
                         name parts with `let`, or move them into functions"
                    )),
            );
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::source::FileId;

    /// The deepest level `src` reaches (by probing the limit).
    fn too_deep(src: &str) -> bool {
        let tokens = crate::lexer::layout(crate::lexer::lex(src, FileId(0)).0);
        check(&tokens).is_some()
    }

    /// `wrap(n)` nests n levels; n = 200 passes and 201 does not.
    fn boundary(what: &str, wrap: impl Fn(usize) -> String) {
        assert!(
            !too_deep(&wrap(MAX_NESTING)),
            "{what}: {MAX_NESTING} levels are refused"
        );
        assert!(
            too_deep(&wrap(MAX_NESTING + 1)),
            "{what}: {} levels pass",
            MAX_NESTING + 1
        );
    }

    fn nest(open: &str, inner: &str, close: &str, n: usize) -> String {
        format!("{}{inner}{}", open.repeat(n), close.repeat(n))
    }

    #[test]
    fn every_kind_counts_one_level() {
        boundary("parentheses", |n| format!("x = {}", nest("(", "1", ")", n)));
        boundary("lists", |n| format!("x = {}", nest("[", "1", "]", n)));
        boundary("maps", |n| format!("x = {}", nest("{a: ", "1", "}", n)));
        boundary("calls", |n| nest("f(", "1", ")", n));
        boundary("one-line ifs", |n| nest("if c then ", "x = 1", " end", n));
        boundary("multi-line whiles", |n| nest("while c do\n", "x = 1", "\nend", n));
        boundary("fors", |n| nest("for i = 1 to 2 do ", "x = 1", " end", n));
        boundary("funcs", |n| nest("func f() ", "x = 1", " end", n));
        boundary("trys", |n| nest("try ", "x = 1", " catch e end", n));
        boundary("not", |n| format!("x = {}true", "not ".repeat(n)));
        boundary("minus", |n| format!("x = {}1", "- ".repeat(n)));
        boundary("fields", |n| format!("x = m{}", ".a".repeat(n)));
        boundary("index chains", |n| format!("x = m{}", "[0]".repeat(n)));
        boundary("call chains", |n| format!("f{}", "(1)".repeat(n)));
        boundary("minus and parentheses", |n| {
            let odd = if n % 2 == 1 { "-" } else { "" };
            format!("x = {}{odd}1{}", "-(".repeat(n / 2), ")".repeat(n / 2))
        });
        boundary("blocks in brackets", |n| {
            let odd = if n % 2 == 1 { "(" } else { "" };
            let close = if n % 2 == 1 { ")" } else { "" };
            format!(
                "x = {odd}{}{close}",
                nest("[func () return ", "1", " end]", n / 2)
            )
        });
    }

    #[test]
    fn flat_text_and_names_do_not_nest() {
        let long = vec!["1"; 5000].join(" + ");
        assert!(!too_deep(&format!("x = {long}")));
        assert!(!too_deep(&format!("x = [{}]", vec!["[1]"; 5000].join(", "))));
        assert!(!too_deep(&"x = - 1\n".repeat(5000)));
        assert!(!too_deep(&"if c then x = 1 end\n".repeat(5000)));
        assert!(!too_deep(&"x = a - b - -c\n".repeat(5000)));
        // Keywords used as names open and close nothing.
        let ends = vec!["m.end"; 300].join(" + ");
        assert!(!too_deep(&format!("x = {ends}")));
        let keys = nest("{if: ", "1", "}", 150);
        assert!(!too_deep(&format!("x = {keys}")));
    }
}
