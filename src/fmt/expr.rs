//! The printer, part two: expressions. Operators get the parentheses the
//! program wrote and those the precedence needs, no others; names and
//! literals keep their spelling (`1e3`, `"\t"`, `Speed`, `on`); lists,
//! maps, argument and parameter lists go on one line when they fit and
//! otherwise one item per line with a trailing comma; a chain of one
//! operator breaks after each operator.

use super::doc::Doc;
use super::print::Printer;
use crate::ast::{BinOp, Expr, ExprKind, FuncDef, Ident, StmtKind, UnOp};
use crate::lexer::Token;
use crate::source::Span;

/// Precedence levels, loosest first (docs/language.md, "Operators").
const OR: u8 = 1;
const AND: u8 = 2;
const NOT: u8 = 3;
const COMPARE: u8 = 4;
const SUM: u8 = 5;
const PRODUCT: u8 = 6;
const PREFIX: u8 = 7;
/// A value, a call, an index or a field: what a suffix may follow.
pub const POSTFIX: u8 = 8;

fn op_level(op: BinOp) -> u8 {
    match op {
        BinOp::Or => OR,
        BinOp::And => AND,
        BinOp::Eq | BinOp::Ne | BinOp::Lt | BinOp::Le | BinOp::Gt | BinOp::Ge => COMPARE,
        BinOp::Add | BinOp::Sub => SUM,
        BinOp::Mul | BinOp::Div | BinOp::FloorDiv | BinOp::Mod => PRODUCT,
    }
}

/// How tightly an expression's printed form holds together.
fn level(e: &Expr) -> u8 {
    match &e.kind {
        ExprKind::Binary(op, ..) => op_level(*op),
        ExprKind::Unary(UnOp::Not, _) => NOT,
        ExprKind::Unary(UnOp::Neg, _) => PREFIX,
        // A negative literal is written with its minus.
        ExprKind::Int(n) if *n < 0 => PREFIX,
        ExprKind::Float(x) if x.is_sign_negative() => PREFIX,
        _ => POSTFIX,
    }
}

/// A group, broken for sure when `forced` (it holds comments).
pub fn group(doc: Doc, forced: bool) -> Doc {
    if forced {
        Doc::Group {
            doc: Box::new(doc),
            broken: true,
        }
    } else {
        Doc::group(doc)
    }
}

/// An item of a bracketed list.
enum Item<'a> {
    Expr(&'a Expr),
    Entry(&'a Expr, &'a Expr),
    Param(&'a Ident),
}

impl Item<'_> {
    fn range(&self) -> (usize, usize) {
        let s = match self {
            Item::Expr(e) => e.span,
            Item::Entry(k, v) => k.span.to(v.span),
            Item::Param(p) => p.span,
        };
        (s.start as usize, s.end as usize)
    }
}

impl Printer<'_, '_> {
    pub fn expr(&mut self, e: &Expr) -> Doc {
        self.expr_at(e, 0)
    }

    /// `e` where the place needs at least `min` (parenthesized if it is
    /// looser, or if the program wrote the parentheses).
    pub fn expr_at(&mut self, e: &Expr, min: u8) -> Doc {
        let wrap = level(e) < min || self.t.parenthesized(e.span);
        let inner = self.expr_inner(e);
        if wrap {
            Doc::concat(vec![Doc::text("("), inner, Doc::text(")")])
        } else {
            inner
        }
    }

    fn expr_inner(&mut self, e: &Expr) -> Doc {
        match &e.kind {
            ExprKind::Nil => Doc::text("nil"),
            ExprKind::Bool(b) => Doc::text(self.bool_text(*b, e.span)),
            ExprKind::Int(n) => Doc::text(self.int_text(*n, e.span)),
            ExprKind::Float(x) => Doc::text(self.float_text(*x, e.span)),
            ExprKind::Str(s) => Doc::text(self.str_text(s, e.span)),
            ExprKind::Name(n) => Doc::text(match self.t.single(e.span) {
                Some((Token::Ident(m), text)) if m == n => text.to_string(),
                _ => n.clone(),
            }),
            ExprKind::List(xs) => {
                let items = xs.iter().map(Item::Expr).collect();
                let (start, end) = (e.span.start as usize, e.span.end as usize);
                let open = self.t.end_of_next(start, &Token::LBracket).unwrap_or(start);
                self.seq("[", "]", open, end, items)
            }
            ExprKind::Map(kvs) => {
                let items = kvs.iter().map(|(k, v)| Item::Entry(k, v)).collect();
                let (start, end) = (e.span.start as usize, e.span.end as usize);
                let open = self.t.end_of_next(start, &Token::LBrace).unwrap_or(start);
                self.seq("{", "}", open, end, items)
            }
            ExprKind::Unary(UnOp::Neg, x) => Doc::concat(vec![Doc::text("-"), self.expr_at(x, PREFIX)]),
            ExprKind::Unary(UnOp::Not, x) => Doc::concat(vec![Doc::text("not "), self.expr_at(x, NOT)]),
            ExprKind::Binary(..) => self.chain(e),
            ExprKind::Call(f, args) => self.call(e, f, args),
            ExprKind::Index(a, i) => {
                let a = self.expr_at(a, POSTFIX);
                let i = self.expr(i);
                Doc::concat(vec![a, Doc::text("["), i, Doc::text("]")])
            }
            ExprKind::Field(a, f) => {
                let a = self.expr_at(a, POSTFIX);
                Doc::concat(vec![a, Doc::text(format!(".{}", self.ident(f)))])
            }
            ExprKind::Func(f) => self.lambda(f),
            ExprKind::Error => Doc::text("<error>"),
        }
    }

    fn bool_text(&self, b: bool, span: Span) -> String {
        match self.t.single(span) {
            Some((Token::True | Token::On, text)) if b => text.to_ascii_lowercase(),
            Some((Token::False | Token::Off, text)) if !b => text.to_ascii_lowercase(),
            _ => b.to_string(),
        }
    }

    fn int_text(&self, n: i64, span: Span) -> String {
        match self.t.single(span) {
            Some((Token::Int(m), text)) if *m == n => return text.to_string(),
            _ => {}
        }
        match self.t.negated(span) {
            Some((Token::Int(m), text)) if m.checked_neg() == Some(n) => format!("-{text}"),
            Some((Token::MinIntMagnitude, text)) if n == i64::MIN => format!("-{text}"),
            _ => n.to_string(),
        }
    }

    fn float_text(&self, x: f64, span: Span) -> String {
        match self.t.single(span) {
            Some((Token::Float(y), text)) if y.to_bits() == x.to_bits() => return text.to_string(),
            _ => {}
        }
        match self.t.negated(span) {
            Some((Token::Float(y), text)) if (-y).to_bits() == x.to_bits() => format!("-{text}"),
            // Shortest text that reads back as the same float, always
            // with a point or an exponent (`1000.0`, `1e300`).
            _ => format!("{x:?}"),
        }
    }

    pub(super) fn str_text(&self, s: &str, span: Span) -> String {
        match self.t.single(span) {
            Some((Token::Str(t), text)) if t == s => text.to_string(),
            _ => escape(s),
        }
    }

    /// Whether `e` is printed ending with the `end` of a function.
    fn ends_with_end(&self, e: &Expr) -> bool {
        let mut cur = e;
        loop {
            if std::ptr::eq(cur, e) || !self.t.parenthesized(cur.span) {
                match &cur.kind {
                    ExprKind::Func(_) => return true,
                    ExprKind::Binary(_, _, r) => {
                        cur = r;
                        continue;
                    }
                    ExprKind::Unary(_, x) => {
                        cur = x;
                        continue;
                    }
                    _ => {}
                }
            }
            return false;
        }
    }

    /// A map key: a bare word as written (`{end: 1}`), else an expression;
    /// a name in parentheses, since a bare name is a string key.
    fn key(&mut self, k: &Expr) -> Doc {
        if let ExprKind::Str(s) = &k.kind {
            if let Some((t, text)) = self.t.single(k.span) {
                let word = matches!(t, Token::Ident(_)) || t.keyword_text().is_some();
                if word && !self.t.parenthesized(k.span) && text.eq_ignore_ascii_case(s) {
                    return Doc::text(text);
                }
            }
        }
        // A key that ends with a function's `end` needs them too: `end`
        // before `:` is a word, not the end of the function.
        if (matches!(k.kind, ExprKind::Name(_)) || self.ends_with_end(k)) && !self.t.parenthesized(k.span) {
            return Doc::concat(vec![Doc::text("("), self.expr(k), Doc::text(")")]);
        }
        self.expr(k)
    }

    fn item(&mut self, it: &Item) -> Doc {
        match it {
            Item::Expr(e) => self.expr(e),
            Item::Entry(k, v) => {
                let k = self.key(k);
                let v = self.expr(v);
                Doc::concat(vec![k, Doc::text(": "), v])
            }
            Item::Param(p) => Doc::text(self.ident(p)),
        }
    }

    /// The comments in `from..to` not printed yet, into `parts`: one on
    /// the line `from` is on after it, the others on lines of their own.
    /// Whether there were any.
    pub(super) fn gap_comments(&mut self, parts: &mut Vec<Doc>, from: usize, to: usize) -> bool {
        let cs = self.t.take_between(from, to);
        for (i, c) in cs.iter().enumerate() {
            if i == 0 && self.t.same_line(from, c.start) {
                parts.push(Doc::Trailing(format!(" {}", c.text)));
            } else {
                parts.push(Doc::HardLine);
                parts.push(Doc::text(c.text.clone()));
            }
        }
        !cs.is_empty()
    }

    /// `open item, item close`, the items' comments kept. `open_end` is
    /// where the opening bracket ends and `end` where the list does.
    fn seq(&mut self, open: &str, close: &str, open_end: usize, end: usize, items: Vec<Item>) -> Doc {
        let mut inner = Vec::new();
        let first = items.first().map_or(end, |it| it.range().0);
        let mut forced = self.gap_comments(&mut inner, open_end, first);
        if items.is_empty() && !forced {
            return Doc::text(format!("{open}{close}"));
        }
        for (i, it) in items.iter().enumerate() {
            inner.push(if i == 0 { Doc::SoftLine } else { Doc::Line });
            inner.push(self.item(it));
            inner.push(if i + 1 < items.len() {
                Doc::text(",")
            } else {
                Doc::IfBreak(",")
            });
            let next = items.get(i + 1).map_or(end, |n| n.range().0);
            forced |= self.gap_comments(&mut inner, it.range().1, next);
        }
        group(
            Doc::concat(vec![
                Doc::text(open),
                Doc::indent(Doc::concat(inner)),
                Doc::SoftLine,
                Doc::text(close),
            ]),
            forced,
        )
    }
}

impl Printer<'_, '_> {
    /// A chain of operators of one precedence (`a + b - c`): on one line,
    /// or broken after every operator, the operands after the first
    /// indented.
    fn chain(&mut self, e: &Expr) -> Doc {
        let lvl = level(e);
        // The left spine of the same level, walked in a loop (a chain of a
        // million terms is a tree a million levels deep).
        let mut rights: Vec<(BinOp, &Expr)> = Vec::new();
        let mut cur = e;
        while let ExprKind::Binary(op, l, r) = &cur.kind {
            if op_level(*op) != lvl || (!std::ptr::eq(cur, e) && self.t.parenthesized(cur.span)) {
                break;
            }
            rights.push((*op, r));
            cur = l;
        }
        rights.reverse();
        let first = self.expr_at(cur, lvl);
        let mut prev_end = cur.span.end as usize;
        let mut rest = Vec::with_capacity(rights.len() * 3);
        let mut forced = false;
        for (op, r) in rights {
            rest.push(Doc::text(format!(" {}", op.symbol())));
            forced |= self.gap_comments(&mut rest, prev_end, r.span.start as usize);
            rest.push(Doc::Line);
            // Left-associative: an operand on the right of the same level
            // needs parentheses.
            rest.push(self.expr_at(r, lvl + 1));
            prev_end = r.span.end as usize;
        }
        group(Doc::concat(vec![first, Doc::indent(Doc::concat(rest))]), forced)
    }

    /// `f(args)`. A function written as the last argument keeps the call's
    /// first line: `world.goto("target", func (p)` ... `end)`.
    fn call(&mut self, e: &Expr, f: &Expr, args: &[Expr]) -> Doc {
        let callee = self.expr_at(f, POSTFIX);
        let f_end = f.span.end as usize;
        let open = self.t.end_of_next(f_end, &Token::LParen).unwrap_or(f_end);
        let end = e.span.end as usize;
        if let Some(last) = args.last() {
            let (l_start, l_end) = (last.span.start as usize, last.span.end as usize);
            let hug = matches!(last.kind, ExprKind::Func(_))
                && !self.t.parenthesized(last.span)
                && !self.t.any_between(open, l_start)
                && !self.t.any_between(l_end, end);
            if hug {
                let mut docs: Vec<Doc> = args.iter().map(|a| self.expr(a)).collect();
                if docs.last().is_some_and(Doc::has_hard_line) {
                    let mut parts = vec![callee, Doc::text("(")];
                    let lambda = docs.pop();
                    for d in docs {
                        parts.push(d);
                        parts.push(Doc::text(", "));
                    }
                    parts.extend(lambda);
                    parts.push(Doc::text(")"));
                    return Doc::concat(parts);
                }
                let mut inner = Vec::new();
                let n = docs.len();
                for (i, d) in docs.into_iter().enumerate() {
                    inner.push(if i == 0 { Doc::SoftLine } else { Doc::Line });
                    inner.push(d);
                    inner.push(if i + 1 < n {
                        Doc::text(",")
                    } else {
                        Doc::IfBreak(",")
                    });
                }
                return group(
                    Doc::concat(vec![
                        callee,
                        Doc::text("("),
                        Doc::indent(Doc::concat(inner)),
                        Doc::SoftLine,
                        Doc::text(")"),
                    ]),
                    false,
                );
            }
        }
        let items = args.iter().map(Item::Expr).collect();
        let list = self.seq("(", ")", open, end, items);
        Doc::concat(vec![callee, list])
    }

    /// `(a, b)` of a function, and where its `)` ends. `from`: where the
    /// text before the list ends (the name, or `func`).
    pub(super) fn params(&mut self, f: &FuncDef, from: usize) -> (Doc, usize) {
        let open = self.t.end_of_next(from, &Token::LParen).unwrap_or(from);
        let last = f.params.last().map_or(open, |p| p.span.end as usize);
        let close = self.t.end_of_next(last, &Token::RParen).unwrap_or(last);
        let items = f.params.iter().map(Item::Param).collect();
        (self.seq("(", ")", open, close, items), close)
    }

    /// `func (params) ... end`. A body that only returns a value may stay
    /// on the line: `func (x) return x * 2 end`.
    fn lambda(&mut self, f: &FuncDef) -> Doc {
        let start = f.span.start as usize;
        let (params, header_end) = self.params(f, start);
        let simple = matches!(f.body.as_slice(), [s] if matches!(s.kind, StmtKind::Return(Some(_))));
        let (close, _) = self.closing_word(&f.body, header_end);
        let body = self.block(&f.body, Some(header_end), close);
        let mut parts = vec![Doc::text("func "), params];
        if simple && !body.comments {
            if let Some(d) = body.doc {
                parts.push(Doc::indent(Doc::concat(vec![Doc::Line, d])));
                parts.push(Doc::Line);
                parts.push(Doc::text("end"));
                return group(Doc::concat(parts), false);
            }
        }
        if let Some(c) = body.header_comment {
            parts.push(Doc::Trailing(format!(" {c}")));
        }
        if let Some(d) = body.doc {
            parts.push(Doc::indent(Doc::concat(vec![Doc::HardLine, d])));
        }
        parts.push(Doc::HardLine);
        parts.push(Doc::text("end"));
        Doc::concat(parts)
    }
}

/// A string literal for `s` (the escapes of docs/language.md, "Text").
fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    crate::lexer::quote_into(&mut out, s);
    out
}
