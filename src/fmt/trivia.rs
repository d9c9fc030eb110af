//! What the syntax tree does not keep and the formatter must: the comments
//! (from the lexer, [`crate::lexer::comments`]), blank lines, the spelling
//! of names and literals, the brackets a program wrote, and where the
//! keywords that open and close blocks stand. All answered from the text
//! and its tokens; for a tree printed without a text (`Trivia::none`)
//! every question has the empty answer.

use crate::lexer::{self, Token};
use crate::source::{FileId, Span};

/// One comment: where it is, and its text (without trailing blanks).
#[derive(Clone, Debug)]
pub struct Comment {
    pub start: usize,
    pub end: usize,
    pub text: String,
}

pub struct Trivia<'s> {
    src: &'s str,
    comments: Vec<Comment>,
    used: Vec<bool>,
    /// Comments before this index have all been printed.
    next: usize,
    /// The tokens (line breaks left out), with their spans.
    tokens: Vec<(Token, Span)>,
    /// For the token at an opening bracket, the index of its closing one.
    closer: Vec<Option<usize>>,
}

impl<'s> Trivia<'s> {
    pub fn new(src: &'s str) -> Trivia<'s> {
        let file = FileId(0);
        let comments: Vec<Comment> = lexer::comments(src, file)
            .into_iter()
            .map(|s| Comment {
                start: s.start as usize,
                end: s.end as usize,
                text: src.get(s.range()).unwrap_or("").trim_end().to_string(),
            })
            .collect();
        let tokens: Vec<(Token, Span)> = lexer::lex(src, file)
            .0
            .into_iter()
            .filter(|(t, _)| *t != Token::Newline)
            .collect();
        let mut closer = vec![None; tokens.len()];
        let mut open: Vec<usize> = Vec::new();
        for (i, (t, _)) in tokens.iter().enumerate() {
            if t.opens_bracket() {
                open.push(i);
            } else if t.closes_bracket() {
                if let Some(o) = open.pop() {
                    if let Some(c) = closer.get_mut(o) {
                        *c = Some(i);
                    }
                }
            }
        }
        Trivia {
            src,
            used: vec![false; comments.len()],
            comments,
            next: 0,
            tokens,
            closer,
        }
    }

    /// No text: a tree printed on its own.
    pub fn none() -> Trivia<'static> {
        Trivia::new("")
    }

    /// Every comment of the text, in order.
    pub fn all_comments(&self) -> &[Comment] {
        &self.comments
    }

    /// The comments not printed yet that start before `pos`, in order;
    /// they count as printed from now on.
    pub fn take_before(&mut self, pos: usize) -> Vec<Comment> {
        let mut out = Vec::new();
        while let Some(c) = self.comments.get(self.next) {
            if c.start >= pos {
                break;
            }
            if let Some(used) = self.used.get_mut(self.next) {
                if !*used {
                    *used = true;
                    out.push(c.clone());
                }
            }
            self.next += 1;
        }
        out
    }

    /// The comments not printed yet that start in `from..to`; they count
    /// as printed from now on.
    pub fn take_between(&mut self, from: usize, to: usize) -> Vec<Comment> {
        let first = self.comments.partition_point(|c| c.start < from);
        let mut out = Vec::new();
        for i in first..self.comments.len() {
            let (Some(c), Some(used)) = (self.comments.get(i), self.used.get_mut(i)) else {
                break;
            };
            if c.start >= to {
                break;
            }
            if !*used {
                *used = true;
                out.push(c.clone());
            }
        }
        out
    }

    /// Whether any comment not printed yet starts in `from..to`.
    pub fn any_between(&self, from: usize, to: usize) -> bool {
        let first = self.comments.partition_point(|c| c.start < from);
        self.comments
            .iter()
            .zip(&self.used)
            .skip(first)
            .take_while(|(c, _)| c.start < to)
            .any(|(_, used)| !used)
    }

    /// Whether `from..to` holds no line break (false when `to < from`).
    pub fn same_line(&self, from: usize, to: usize) -> bool {
        from <= to && self.src.get(from..to).is_some_and(|t| !t.contains(['\n', '\r']))
    }

    /// Whether `from..to` holds a blank line: a line with nothing but
    /// blanks between two line breaks.
    pub fn blank_between(&self, from: usize, to: usize) -> bool {
        let Some(text) = self.src.get(from..to) else {
            return false;
        };
        let mut seen_break = false;
        let mut only_blanks = true;
        let mut chars = text.chars().peekable();
        while let Some(c) = chars.next() {
            match c {
                '\n' | '\r' => {
                    if c == '\r' && chars.peek() == Some(&'\n') {
                        chars.next();
                    }
                    if seen_break && only_blanks {
                        return true;
                    }
                    seen_break = true;
                    only_blanks = true;
                }
                ' ' | '\t' | '\x0C' => {}
                _ => only_blanks = false,
            }
        }
        false
    }

    /// The index of the first token starting at or after `pos`.
    fn index_at(&self, pos: usize) -> usize {
        self.tokens.partition_point(|(_, s)| (s.start as usize) < pos)
    }

    /// The first token at or after `pos` that is not a statement
    /// separator: after a block's last statement, the word that closes
    /// or continues the block.
    pub fn next_word(&self, pos: usize) -> Option<(&Token, Span)> {
        self.tokens
            .get(self.index_at(pos)..)?
            .iter()
            .find(|(t, _)| !matches!(t, Token::Semi | Token::Colon))
            .map(|(t, s)| (t, *s))
    }

    /// The end of the first `want` token at or after `pos`.
    pub fn end_of_next(&self, pos: usize, want: &Token) -> Option<usize> {
        self.tokens
            .get(self.index_at(pos)..)?
            .iter()
            .find(|(t, _)| t == want)
            .map(|(_, s)| s.end as usize)
    }

    /// The tokens of `span` inside the brackets it is wrapped in, if any
    /// (`((x))` gives `x`), and whether it was wrapped.
    fn unwrapped(&self, span: Span) -> (&[(Token, Span)], bool) {
        let (start, end) = (span.start as usize, span.end as usize);
        let mut lo = self.index_at(start);
        let mut hi = self.tokens.partition_point(|(_, s)| (s.end as usize) <= end);
        let mut wrapped = false;
        while lo < hi {
            let opens = matches!(self.tokens.get(lo), Some((Token::LParen, _)));
            if opens && self.closer.get(lo).copied().flatten() == Some(hi - 1) {
                lo += 1;
                hi -= 1;
                wrapped = true;
            } else {
                break;
            }
        }
        (self.tokens.get(lo..hi).unwrap_or(&[]), wrapped)
    }

    /// Whether the program wrote `span` in parentheses.
    pub fn parenthesized(&self, span: Span) -> bool {
        self.unwrapped(span).1
    }

    /// The single token `span` is (inside any parentheses), with its text.
    pub fn single(&self, span: Span) -> Option<(&Token, &'s str)> {
        match self.unwrapped(span).0 {
            [(t, s)] => Some((t, self.src.get(s.range())?)),
            _ => None,
        }
    }

    /// A minus and then a single token (a negative literal as written).
    pub fn negated(&self, span: Span) -> Option<(&Token, &'s str)> {
        match self.unwrapped(span).0 {
            [(Token::Minus, _), (t, s)] => Some((t, self.src.get(s.range())?)),
            _ => None,
        }
    }

    /// The digits after the `+` of a count written `+N`.
    pub fn plus_signed(&self, span: Span) -> Option<&'s str> {
        match self.unwrapped(span).0 {
            [(Token::Plus, p), (Token::Int(_), s)] if p.end == s.start => self.src.get(s.range()),
            _ => None,
        }
    }

    /// Whether the text at `pos` starts with `c`.
    pub fn char_at(&self, pos: usize, c: char) -> bool {
        self.src.get(pos..).is_some_and(|rest| rest.starts_with(c))
    }

    /// The texts of the tokens of `span`.
    pub fn token_texts(&self, span: Span) -> Vec<&'s str> {
        let (start, end) = (span.start as usize, span.end as usize);
        let lo = self.index_at(start);
        let hi = self.tokens.partition_point(|(_, s)| (s.end as usize) <= end);
        self.tokens
            .get(lo..hi.max(lo))
            .unwrap_or(&[])
            .iter()
            .filter_map(|(_, s)| self.src.get(s.range()))
            .collect()
    }
}
