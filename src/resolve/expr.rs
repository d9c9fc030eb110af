//! Resolving expressions.

use super::{Binding, Found, Resolver, Undeclared};
use crate::ast::{self, BinOp, ExprKind, UnOp};
use crate::diag::Diagnostic;
use crate::ir::{ChainOp, Expr, Literal, Place};
use crate::sig::NativeSig;
use crate::source::Span;

/// Operator chains with at least this many operations become one
/// [`Expr::Chain`]; shorter ones stay nested [`Expr::Binary`] nodes (the
/// fast path of the interpreter).
const CHAIN_MIN: usize = 16;

impl Resolver {
    pub(super) fn expr(&mut self, e: &ast::Expr) -> Expr {
        if !self.enter(e.span) {
            self.leave();
            return Expr::Const(Literal::Nil);
        }
        let out = self.expr_inner(e);
        self.leave();
        out
    }

    fn expr_inner(&mut self, e: &ast::Expr) -> Expr {
        let span = e.span;
        match &e.kind {
            ExprKind::Nil | ExprKind::Error => Expr::Const(Literal::Nil),
            ExprKind::Bool(b) => Expr::Const(Literal::Bool(*b)),
            ExprKind::Int(n) => Expr::Const(Literal::Int(*n)),
            ExprKind::Float(x) => Expr::Const(Literal::Float(*x)),
            ExprKind::Str(s) => Expr::Const(Literal::Str(s.as_str().into())),
            ExprKind::Name(n) => self.name(n, span),
            ExprKind::List(items) => Expr::List(items.iter().map(|x| self.expr(x)).collect()),
            ExprKind::Map(kvs) => Expr::Map(
                kvs.iter()
                    .map(|(k, v)| {
                        let k = self.expr(k);
                        (k, self.expr(v))
                    })
                    .collect(),
                span,
            ),
            ExprKind::Unary(UnOp::Neg, x) => Expr::Neg(Box::new(self.expr(x)), span),
            ExprKind::Unary(UnOp::Not, x) => Expr::Not(Box::new(self.expr(x))),
            ExprKind::Binary(..) => self.chain(e),
            ExprKind::Call(f, args) => self.call(f, args, span),
            ExprKind::Index(a, i) => Expr::Index(Box::new(self.expr(a)), Box::new(self.expr(i)), span),
            ExprKind::Field(obj, field) => {
                if let Some(member) = self.module_member(obj, field) {
                    return member;
                }
                Expr::Field(Box::new(self.expr(obj)), field.name.as_str().into(), span)
            }
            ExprKind::Func(def) => self.function(def),
        }
    }

    /// A binary operation and the left-leaning chain below it (`a + b - c`
    /// is `(a + b) - c`): the chain is walked in a loop, so a flat chain of
    /// any length is one level of nesting; only its operands nest further.
    /// Long chains become one [`Expr::Chain`] the interpreter runs in a
    /// loop too.
    fn chain(&mut self, e: &ast::Expr) -> Expr {
        let mut spine: Vec<(BinOp, &ast::Expr, Span)> = Vec::new();
        let mut leftmost = e;
        while let ExprKind::Binary(op, a, b) = &leftmost.kind {
            spine.push((*op, b, leftmost.span));
            leftmost = a;
        }
        let first = self.expr(leftmost);
        // Left to right: the innermost operation of the tree comes first.
        let steps = spine.into_iter().rev();
        if steps.len() < CHAIN_MIN {
            let mut acc = first;
            for (op, b, span) in steps {
                let r = Box::new(self.expr(b));
                acc = match op {
                    BinOp::And => Expr::And(Box::new(acc), r),
                    BinOp::Or => Expr::Or(Box::new(acc), r),
                    op => Expr::Binary(op, Box::new(acc), r, span),
                };
            }
            return acc;
        }
        let mut rest = Vec::with_capacity(steps.len());
        for (op, b, span) in steps {
            let step = match op {
                BinOp::And => ChainOp::And,
                BinOp::Or => ChainOp::Or,
                op => ChainOp::Binary(op, span),
            };
            rest.push((step, self.expr(b)));
        }
        Expr::Chain(Box::new(first), rest)
    }

    fn name(&mut self, n: &str, span: Span) -> Expr {
        match self.lookup(n) {
            Some(Found::Place(Place::Local(slot), _)) => Expr::Local(slot),
            Some(Found::Place(p, _)) => self.read(p, n, span),
            Some(Found::Binding(b)) => self.binding_value(n, b, span),
            None => {
                self.undeclared(n, span, Undeclared::Variable);
                Expr::Const(Literal::Nil)
            }
        }
    }

    fn binding_value(&mut self, n: &str, b: Binding, span: Span) -> Expr {
        let n = &self.spelled(n, span);
        match b {
            Binding::Var { slot, .. } | Binding::Func { slot, .. } => self.read(Place::Global(slot), n, span),
            Binding::Native(def) => Expr::Const(Literal::Native(def)),
            Binding::Macro { .. } => {
                self.error(
                    Diagnostic::error(format!("`{n}` is a macro, not a value"), span)
                        .with_hint(format!("run it as a statement: `{n}` or `{n} 3`")),
                );
                Expr::Const(Literal::Nil)
            }
            Binding::Module { .. } => {
                self.error(
                    Diagnostic::error(format!("module `{n}` is not a value"), span)
                        .with_hint(format!("use its members: `{n}.name`")),
                );
                Expr::Const(Literal::Nil)
            }
        }
    }

    /// Reads a place; a global read keeps the name as written at `span`.
    pub(super) fn read(&self, place: Place, name: &str, span: Span) -> Expr {
        match place {
            Place::Global(slot) => Expr::Global(slot, self.spelled(name, span).into(), span),
            _ => Expr::Get(place, span),
        }
    }

    /// `module.member`, when `obj` names an imported module.
    fn module_member(&mut self, obj: &ast::Expr, field: &ast::Ident) -> Option<Expr> {
        let ExprKind::Name(n) = &obj.kind else {
            return None;
        };
        let Some(Found::Binding(Binding::Module { id })) = self.lookup(n) else {
            return None;
        };
        let n = &self.spelled(n, obj.span);
        let member = self.spelled(&field.name, field.span);
        let module = self.modules.get(id as usize)?;
        match module.exports.get(&field.name).cloned() {
            Some(b) => Some(self.binding_value(&field.name, b, field.span)),
            None => {
                let mut d = Diagnostic::error(format!("module `{n}` has no member `{member}`"), field.span);
                let best = module
                    .exports
                    .keys()
                    .map(|k| (strsim::jaro_winkler(&field.name, k), k.clone()))
                    .filter(|(s, _)| *s > 0.8)
                    .max_by(|a, b| a.0.total_cmp(&b.0));
                if let Some((_, k)) = best {
                    d = d.with_hint(format!("did you mean `{n}.{k}`?"));
                } else {
                    let mut names: Vec<&String> = module.exports.keys().collect();
                    names.sort();
                    let list: Vec<&str> = names.iter().map(|s| s.as_str()).collect();
                    d = d.with_hint(format!("its members are {}", list.join(", ")));
                }
                self.error(d);
                Some(Expr::Const(Literal::Nil))
            }
        }
    }

    /// Checks the argument count of a call of a native; `shown` is its name
    /// as written at the call.
    pub(super) fn check_arity(&mut self, def: &NativeSig, shown: &str, n: usize, span: Span) {
        if !def.takes(n) {
            let expected = match def.max_args {
                Some(m) if m == def.min_args => format!("{m}"),
                Some(m) => format!("{} to {m}", def.min_args),
                None => format!("at least {}", def.min_args),
            };
            let singular = def.min_args == 1 && def.max_args.is_none_or(|m| m == 1);
            let s = if singular { "" } else { "s" };
            let were = if n == 1 { "was" } else { "were" };
            self.error(Diagnostic::error(
                format!("`{shown}` takes {expected} argument{s}, but {n} {were} given"),
                span,
            ));
        }
    }

    /// Checks the argument count of a call of the top-level function in
    /// global slot `slot` (defined at `defined`), as a run would.
    pub(super) fn check_func_arity(&mut self, slot: u32, shown: &str, n: usize, span: Span, defined: Span) {
        let Some(&arity) = self.func_arity.get(&slot) else {
            return;
        };
        if n != arity {
            let s = if arity == 1 { "" } else { "s" };
            let were = if n == 1 { "was" } else { "were" };
            self.error(
                Diagnostic::error(
                    format!("`{shown}` takes {arity} argument{s}, but {n} {were} given"),
                    span,
                )
                .with_secondary(defined, "defined here"),
            );
        }
    }

    fn call(&mut self, f: &ast::Expr, args: &[ast::Expr], span: Span) -> Expr {
        let callee = match &f.kind {
            ExprKind::Name(n) => match self.lookup(n) {
                Some(Found::Binding(Binding::Native(def))) => Some((def, self.spelled(n, f.span))),
                Some(Found::Binding(Binding::Func { slot, span: defined })) => {
                    let shown = self.spelled(n, f.span);
                    self.check_func_arity(slot, &shown, args.len(), span, defined);
                    let args = args.iter().map(|a| self.expr(a)).collect();
                    return Expr::CallGlobal(slot, args, span);
                }
                Some(Found::Binding(Binding::Macro { .. })) => {
                    let n = self.spelled(n, f.span);
                    self.error(
                        Diagnostic::error(format!("`{n}` is a macro: run it as a statement"), f.span)
                            .with_hint(format!("`{n}` runs it once, `{n} 3` three times")),
                    );
                    return Expr::Const(Literal::Nil);
                }
                None => {
                    self.undeclared(n, f.span, Undeclared::Function);
                    let _: Vec<Expr> = args.iter().map(|a| self.expr(a)).collect();
                    return Expr::Const(Literal::Nil);
                }
                _ => None,
            },
            ExprKind::Field(obj, field) => match self.module_member(obj, field) {
                Some(Expr::Const(Literal::Native(def))) => Some((def, self.spelled(&field.name, field.span))),
                Some(member) => {
                    let args = args.iter().map(|a| self.expr(a)).collect();
                    return Expr::Call(Box::new(member), args, span);
                }
                None => None,
            },
            _ => None,
        };
        if let Some((def, shown)) = callee {
            self.check_arity(def, &shown, args.len(), span);
            let spans = args.iter().map(|a| a.span).collect();
            let args = args.iter().map(|a| self.expr(a)).collect();
            return Expr::CallNative(def, args, span, spans);
        }
        let f = self.expr(f);
        let args = args.iter().map(|a| self.expr(a)).collect();
        Expr::Call(Box::new(f), args, span)
    }
}
