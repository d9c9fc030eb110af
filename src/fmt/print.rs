//! The printer, part one: blocks and statements to a layout document,
//! with the comments and blank lines placed between them. Expressions are
//! in `expr.rs`.
//!
//! Where the comments go: a comment on the line of a statement's end
//! stays after it; one on the line of a block's first line (`if c then
//! # why`) stays there; any other comment gets a line of its own, in
//! order, before the next statement or the word that closes the block.
//! Inside an expression, comments after an item of a list, a map, an
//! argument or parameter list, after a binary operator and after the
//! comma between motion groups stay there (the expression then breaks
//! over lines); any other comment inside a statement (in an index, in
//! parentheses) goes on a line of its own after it. A comment never ends
//! up where a line break would change what the program means.

use std::rc::Rc;

use super::doc::Doc;
use super::trivia::Trivia;
use crate::ast::{
    Block, FuncDef, Ident, ImportTarget, MacroDef, RobotStmt, ServoList, Setting, Stmt, StmtKind, Target,
};
use crate::lexer::Token;

pub struct Printer<'t, 's> {
    pub(super) t: &'t mut Trivia<'s>,
}

/// One line's worth of a block: a statement or a comment of its own.
struct Item {
    doc: Doc,
    start: usize,
    end: usize,
    trailing: Option<String>,
}

/// A printed block body.
pub(super) struct Body {
    /// A comment on the block's first line, after its header.
    pub header_comment: Option<String>,
    /// The statements and comments, one per line; `None` when empty.
    pub doc: Option<Doc>,
    /// Whether any comment went in.
    pub comments: bool,
}

impl<'t, 's> Printer<'t, 's> {
    pub fn new(t: &'t mut Trivia<'s>) -> Printer<'t, 's> {
        Printer { t }
    }

    /// A whole program: its statements and every comment.
    pub fn program(&mut self, block: &Block) -> Doc {
        self.block(block, None, usize::MAX)
            .doc
            .unwrap_or_else(|| Doc::text(""))
    }

    /// The statements of a block and the comments up to `end` (where the
    /// word that closes the block stands). `header_end`: where the block's
    /// first line ends in the text.
    pub(super) fn block(
        &mut self,
        stmts: &[crate::ast::Stmt],
        header_end: Option<usize>,
        end: usize,
    ) -> Body {
        let mut items: Vec<Item> = Vec::new();
        let mut header_comment = None;
        for s in stmts {
            self.comments_into(&mut items, &mut header_comment, header_end, s.span.start as usize);
            let doc = self.stmt(s);
            items.push(Item {
                doc,
                start: s.span.start as usize,
                end: s.span.end as usize,
                trailing: None,
            });
        }
        self.comments_into(&mut items, &mut header_comment, header_end, end);
        let count = items.len();
        let comments =
            header_comment.is_some() || count > stmts.len() || items.iter().any(|i| i.trailing.is_some());
        let mut parts = Vec::with_capacity(items.len() * 3);
        let mut prev_end = None;
        for it in items {
            if let Some(p) = prev_end {
                parts.push(Doc::HardLine);
                if self.t.blank_between(p, it.start) {
                    parts.push(Doc::HardLine);
                }
            }
            parts.push(it.doc);
            if let Some(c) = it.trailing {
                parts.push(Doc::Trailing(format!(" {c}")));
            }
            prev_end = Some(it.end);
        }
        Body {
            header_comment,
            doc: (count > 0).then(|| Doc::concat(parts)),
            comments,
        }
    }

    /// The comments before `pos` not printed yet: after the last item on
    /// its line, after the header on its line, or on lines of their own.
    fn comments_into(
        &mut self,
        items: &mut Vec<Item>,
        header_comment: &mut Option<String>,
        header_end: Option<usize>,
        pos: usize,
    ) {
        for c in self.t.take_before(pos) {
            let after_last = items
                .last()
                .is_some_and(|last| last.trailing.is_none() && self.t.same_line(last.end, c.start));
            let after_header = items.is_empty()
                && header_comment.is_none()
                && header_end.is_some_and(|h| self.t.same_line(h, c.start));
            if after_last {
                if let Some(last) = items.last_mut() {
                    last.trailing = Some(c.text);
                }
            } else if after_header {
                *header_comment = Some(c.text);
            } else {
                items.push(Item {
                    doc: Doc::text(c.text),
                    start: c.start,
                    end: c.end,
                    trailing: None,
                });
            }
        }
    }

    /// Where the word that closes or continues a block stands (`end`,
    /// `else`, `elseif`, `catch`): the first word after its content.
    pub(super) fn closing_word(&self, body: &[Stmt], header_end: usize) -> (usize, usize) {
        let from = body.last().map_or(header_end, |s| s.span.end as usize);
        match self.t.next_word(from) {
            Some((_, s)) => (s.start as usize, s.end as usize),
            None => (from, from),
        }
    }

    /// A block's body after its header line: the header comment, the
    /// indented lines, and the line break before the closing word.
    /// Returns where the closing word ends.
    fn body(&mut self, parts: &mut Vec<Doc>, stmts: &[Stmt], header_end: usize) -> usize {
        let (close, close_end) = self.closing_word(stmts, header_end);
        let b = self.block(stmts, Some(header_end), close);
        if let Some(c) = b.header_comment {
            parts.push(Doc::Trailing(format!(" {c}")));
        }
        if let Some(d) = b.doc {
            parts.push(Doc::indent(Doc::concat(vec![Doc::HardLine, d])));
        }
        parts.push(Doc::HardLine);
        close_end
    }

    /// An expression on a block's first line: its continuation lines go
    /// one level further in than the body's, to stand apart from it.
    fn header_expr(&mut self, e: &crate::ast::Expr) -> Doc {
        Doc::indent(self.expr(e))
    }

    /// A name as the program spelled it.
    pub(super) fn ident(&self, id: &Ident) -> String {
        match self.t.single(id.span) {
            Some((_, text)) if text.eq_ignore_ascii_case(&id.name) => text.to_string(),
            _ => id.name.clone(),
        }
    }

    fn stmt(&mut self, s: &Stmt) -> Doc {
        let start = s.span.start as usize;
        match &s.kind {
            // `name (x)` as a statement is a macro repeated `x` times where
            // `name(x)` is a call (an error for a macro): the space stays.
            StmtKind::Expr(e) => match &e.kind {
                crate::ast::ExprKind::Call(f, args)
                    if matches!(f.kind, crate::ast::ExprKind::Name(_))
                        && args.len() == 1
                        && !self.t.char_at(f.span.end as usize, '(') =>
                {
                    let callee = self.expr(f);
                    let arg = args.iter().map(|a| self.expr(a)).collect::<Vec<_>>();
                    let mut parts = vec![callee, Doc::text(" (")];
                    parts.extend(arg);
                    parts.push(Doc::text(")"));
                    Doc::concat(parts)
                }
                _ => self.expr(e),
            },
            StmtKind::Let {
                name,
                value,
                constant,
            } => {
                let mut parts = vec![Doc::text(if *constant { "const " } else { "let " })];
                parts.push(Doc::text(self.ident(name)));
                if let Some(v) = value {
                    parts.push(Doc::text(" = "));
                    parts.push(self.expr(v));
                }
                Doc::concat(parts)
            }
            StmtKind::Assign { target, value } => {
                let t = self.expr(target);
                let v = self.expr(value);
                Doc::concat(vec![t, Doc::text(" = "), v])
            }
            StmtKind::If { arms, otherwise } => {
                let mut parts = Vec::new();
                for (i, (cond, body)) in arms.iter().enumerate() {
                    parts.push(Doc::text(if i == 0 { "if " } else { "elseif " }));
                    parts.push(self.header_expr(cond));
                    parts.push(Doc::text(" then"));
                    let cond_end = cond.span.end as usize;
                    let then_end = self.t.end_of_next(cond_end, &Token::Then).unwrap_or(cond_end);
                    let close_end = self.body(&mut parts, body, then_end);
                    if i + 1 == arms.len() {
                        if let Some(other) = otherwise {
                            parts.push(Doc::text("else"));
                            self.body(&mut parts, other, close_end);
                        }
                    }
                }
                parts.push(Doc::text("end"));
                Doc::concat(parts)
            }
            StmtKind::While { cond, body } => {
                let mut parts = vec![Doc::text("while "), self.header_expr(cond), Doc::text(" do")];
                let end = cond.span.end as usize;
                let do_end = self.t.end_of_next(end, &Token::Do).unwrap_or(end);
                self.body(&mut parts, body, do_end);
                parts.push(Doc::text("end"));
                Doc::concat(parts)
            }
            StmtKind::ForRange {
                var,
                from,
                to,
                step,
                body,
            } => {
                let mut parts = vec![
                    Doc::text(format!("for {} = ", self.ident(var))),
                    self.header_expr(from),
                    Doc::text(" to "),
                    self.header_expr(to),
                ];
                if let Some(st) = step {
                    parts.push(Doc::text(" step "));
                    parts.push(self.header_expr(st));
                }
                parts.push(Doc::text(" do"));
                let last = step.as_ref().unwrap_or(to).span.end as usize;
                let do_end = self.t.end_of_next(last, &Token::Do).unwrap_or(last);
                self.body(&mut parts, body, do_end);
                parts.push(Doc::text("end"));
                Doc::concat(parts)
            }
            StmtKind::ForIn { var, iter, body } => {
                let mut parts = vec![
                    Doc::text(format!("for {} in ", self.ident(var))),
                    self.header_expr(iter),
                    Doc::text(" do"),
                ];
                let end = iter.span.end as usize;
                let do_end = self.t.end_of_next(end, &Token::Do).unwrap_or(end);
                self.body(&mut parts, body, do_end);
                parts.push(Doc::text("end"));
                Doc::concat(parts)
            }
            StmtKind::Break => Doc::text("break"),
            StmtKind::Continue => Doc::text("continue"),
            StmtKind::Return(value) => match value {
                Some(v) => Doc::concat(vec![Doc::text("return "), self.expr(v)]),
                None => Doc::text("return"),
            },
            StmtKind::Func(f) => self.func(f, start),
            StmtKind::Macro(m) => self.macro_def(m),
            StmtKind::Import(ImportTarget::Module(m)) => Doc::text(format!("import {}", self.ident(m))),
            StmtKind::Import(ImportTarget::File(f, span)) => {
                Doc::text(format!("import {}", self.str_text(f, *span)))
            }
            StmtKind::Try { body, var, handler } => {
                let mut parts = vec![Doc::text("try")];
                let try_end = self.t.end_of_next(start, &Token::Try).unwrap_or(start);
                let catch_end = self.body(&mut parts, body, try_end);
                parts.push(Doc::text("catch"));
                let mut header_end = catch_end;
                if let Some(v) = var {
                    parts.push(Doc::text(format!(" {}", self.ident(v))));
                    header_end = v.span.end as usize;
                }
                self.body(&mut parts, handler, header_end);
                parts.push(Doc::text("end"));
                Doc::concat(parts)
            }
            StmtKind::Bare { name, count } => {
                let name = Doc::text(self.ident(name));
                match count {
                    // `name -2` stays one token pair: a space before the
                    // sign and none after it (a repeat, docs/language.md).
                    // `x +1` keeps its plus: with `x` a variable it is an
                    // addition, where `x 1` is an error.
                    Some(c) => match (&c.kind, self.t.plus_signed(c.span)) {
                        (crate::ast::ExprKind::Int(_), Some(digits)) => {
                            Doc::concat(vec![name, Doc::text(format!(" +{digits}"))])
                        }
                        _ => Doc::concat(vec![name, Doc::text(" "), self.expr(c)]),
                    },
                    None => name,
                }
            }
            StmtKind::Robot(r) => self.robot(r),
            StmtKind::Pause => {
                // Always an error; the words after it are kept as written.
                let words = self.t.token_texts(s.span);
                match words.split_first() {
                    Some((_, rest)) if !rest.is_empty() => Doc::text(format!("pause {}", rest.join(" "))),
                    _ => Doc::text("pause"),
                }
            }
            StmtKind::Error => Doc::text("<error>"),
        }
    }

    /// `func name(params) ... end`.
    fn func(&mut self, f: &Rc<FuncDef>, start: usize) -> Doc {
        let name = f.name.as_ref().map(|n| self.ident(n)).unwrap_or_default();
        let after_name = f.name.as_ref().map_or(start, |n| n.span.end as usize);
        let (params, header_end) = self.params(f, after_name);
        let mut parts = vec![Doc::text(format!("func {name}")), params];
        self.body(&mut parts, &f.body, header_end);
        parts.push(Doc::text("end"));
        Doc::concat(parts)
    }

    fn macro_def(&mut self, m: &Rc<MacroDef>) -> Doc {
        let mut parts = vec![Doc::text(format!("macro {}", self.ident(&m.name)))];
        self.body(&mut parts, &m.body, m.name.span.end as usize);
        parts.push(Doc::text("end"));
        Doc::concat(parts)
    }

    fn robot(&mut self, r: &RobotStmt) -> Doc {
        match r {
            RobotStmt::Move { jump, groups } => {
                let word = if *jump { "jump " } else { "move " };
                let mut rest = Vec::new();
                let mut first = None;
                let mut forced = false;
                for (i, g) in groups.iter().enumerate() {
                    let servos = self.servos(&g.servos);
                    let (by, value) = match &g.target {
                        Target::Word(w, at) => (at.by, Doc::text(w.text())),
                        Target::To(e) => (false, self.expr(e)),
                        Target::By(e) => (true, self.expr(e)),
                    };
                    let kw = if by { " by " } else { " to " };
                    let doc = Doc::concat(vec![servos, Doc::text(kw), value]);
                    if i == 0 {
                        first = Some(doc);
                    } else {
                        rest.push(doc);
                    }
                    if let Some(next) = groups.get(i + 1) {
                        let mut sep = vec![Doc::text(",")];
                        forced |= self.gap_comments(&mut sep, g.at.end as usize, next.at.start as usize);
                        sep.push(Doc::Line);
                        rest.push(Doc::concat(sep));
                    }
                }
                let doc = Doc::concat(vec![
                    first.unwrap_or_else(|| Doc::text("")),
                    Doc::indent(Doc::concat(rest)),
                ]);
                Doc::concat(vec![Doc::text(word), super::expr::group(doc, forced)])
            }
            RobotStmt::Prop { prop, servos, value } => {
                let servos = self.servos(servos);
                let value = match value {
                    Setting::Default(_) => Doc::text("default"),
                    Setting::Value(e) => self.expr(e),
                };
                Doc::concat(vec![
                    Doc::text(format!("{} ", prop.text())),
                    servos,
                    Doc::text(" "),
                    value,
                ])
            }
            RobotStmt::Switch { cmd, list, value } => {
                let servos = self.servos(list);
                let value = match &value.kind {
                    // Without a text to say, a switch reads best with `on`/`off`.
                    crate::ast::ExprKind::Bool(b) if self.t.single(value.span).is_none() => {
                        Doc::text(if *b { "on" } else { "off" })
                    }
                    _ => self.expr(value),
                };
                Doc::concat(vec![
                    Doc::text(format!("{} ", cmd.text())),
                    servos,
                    Doc::text(" "),
                    value,
                ])
            }
            RobotStmt::Wait(e) => Doc::concat(vec![Doc::text("wait "), self.expr(e)]),
            RobotStmt::Restart => Doc::text("restart"),
        }
    }

    fn servos(&mut self, list: &ServoList) -> Doc {
        match list {
            ServoList::All(_) => Doc::text("all"),
            ServoList::List(xs) => {
                let mut parts = Vec::new();
                for (i, x) in xs.iter().enumerate() {
                    if i > 0 {
                        parts.push(Doc::text(", "));
                    }
                    parts.push(self.expr_at(x, super::expr::POSTFIX));
                }
                Doc::concat(parts)
            }
        }
    }
}
