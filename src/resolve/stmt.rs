//! Resolving statements, function and macro bodies, and modules.

use std::collections::HashSet;
use std::path::PathBuf;
use std::rc::Rc;

use super::StdModule;
use super::{
    captures, Binding, FileFrame, FnCtx, FnKind, Found, ModuleInfo, ModuleInit, Namespace, Resolver,
    Undeclared,
};
use crate::ast::{self, ExprKind, StmtKind};
use crate::diag::Diagnostic;
use crate::ir::{Expr, FuncProto, Literal, MacroProto, Names, Place, Stmt};
use crate::parser;
use crate::source::{SourceMap, Span};

/// Where a module's text comes from.
pub enum ModuleSource {
    Std(&'static StdModule),
    /// Full path, and the path as written in the import.
    File(PathBuf, String),
}

impl Resolver {
    pub(super) fn block(&mut self, stmts: &[ast::Stmt]) -> Vec<Stmt> {
        self.push_scope();
        let mut out = Vec::with_capacity(stmts.len());
        self.block_stmts(stmts, &mut out);
        self.pop_scope();
        out
    }

    fn loop_body(&mut self, stmts: &[ast::Stmt]) -> Vec<Stmt> {
        self.ctx().loop_depth += 1;
        let body = self.block(stmts);
        self.ctx().loop_depth -= 1;
        body
    }

    pub(super) fn stmt(&mut self, s: &ast::Stmt, out: &mut Vec<Stmt>) {
        if !self.enter(s.span) {
            self.leave();
            return;
        }
        let before = out.len();
        self.stmt_inner(s, out);
        if out.len() > before {
            // Where the statement starts, for the debugger's line table.
            out.insert(before, Stmt::At(s.span));
            let ctx = self.ctx();
            ctx.last_end = ctx.last_end.max(s.span.end);
        }
        self.leave();
    }

    fn stmt_inner(&mut self, s: &ast::Stmt, out: &mut Vec<Stmt>) {
        match &s.kind {
            StmtKind::Expr(e) => {
                // `react (n + 1)` as a statement is a macro repeat with a
                // count in brackets; `react(2)`, brackets right after the
                // name, reads as a call with an argument, which a macro
                // does not take.
                if let ExprKind::Call(f, args) = &e.kind {
                    if let ExprKind::Name(n) = &f.kind {
                        if let Some(Found::Binding(Binding::Macro { id, .. })) = self.lookup(n) {
                            if !args.is_empty() && self.followed_by(f.span, '(') {
                                let shown = self.spelled(n, f.span);
                                let count = match args.as_slice() {
                                    [a] => self
                                        .texts
                                        .get(&a.span.file)
                                        .and_then(|t| t.get(a.span.range()))
                                        .unwrap_or("3")
                                        .to_string(),
                                    _ => "3".to_string(),
                                };
                                self.error(
                                    Diagnostic::error(format!("macro `{shown}` takes no arguments"), e.span)
                                        .with_hint(format!(
                                            "a repeat count goes after a space: `{shown} {count}`; \
                                         to pass values, define a function (`func {shown}(...) ... end`)"
                                        )),
                                );
                                return;
                            }
                            if args.len() > 1 {
                                let shown = self.spelled(n, f.span);
                                self.error(Diagnostic::error(
                                    format!("macro `{shown}` takes at most one value: its repeat count"),
                                    e.span,
                                ));
                                return;
                            }
                            let count = args.first().map(|a| self.expr(a));
                            self.macro_call(id, count, e.span, out);
                            return;
                        }
                    }
                }
                if self.program && !has_effect(e) {
                    self.no_effect(e);
                }
                let e = self.expr(e);
                out.push(Stmt::Expr(e));
            }
            StmtKind::Let {
                name,
                value,
                constant,
            } => {
                let value = match value {
                    Some(v) => self.expr(v),
                    None => Expr::Const(Literal::Nil),
                };
                // In a block with functions, a captured variable's cell
                // exists from the block's start (`hoist.rs`).
                let precelled = !self.at_top_level() && self.precelled(&name.name);
                let place = self.declare(name, *constant);
                out.push(match place {
                    Place::Cell(_) if precelled => Stmt::Set(place, value),
                    _ => Stmt::Let(place, value),
                });
            }
            StmtKind::Assign { target, value } => self.assign(target, value, s.span, out),
            StmtKind::If { arms, otherwise } => {
                let arms = arms
                    .iter()
                    .map(|(c, b)| {
                        let c = self.expr(c);
                        (c, self.block(b))
                    })
                    .collect();
                let otherwise = otherwise.as_ref().map(|b| self.block(b)).unwrap_or_default();
                out.push(Stmt::If(arms, otherwise));
            }
            StmtKind::While { cond, body } => {
                // The loop's head, `while COND`: what a step limit points at.
                let head = Span {
                    end: cond.span.end.max(s.span.start),
                    ..s.span
                };
                let cond = self.expr(cond);
                let body = self.loop_body(body);
                out.push(Stmt::While(cond, body, head));
            }
            StmtKind::ForRange {
                var,
                from,
                to,
                step,
                body,
            } => {
                let from = self.expr(from);
                let to = self.expr(to);
                let step = step.as_ref().map(|e| self.expr(e));
                self.push_scope();
                let var_place = self.declare(var, false);
                let body = self.loop_body(body);
                self.pop_scope();
                out.push(Stmt::ForRange(Box::new(crate::ir::ForRange {
                    var: var_place,
                    from,
                    to,
                    step,
                    body,
                    span: s.span,
                })));
            }
            StmtKind::ForIn { var, iter, body } => {
                let iter_span = iter.span;
                let iter = self.expr(iter);
                self.push_scope();
                let var_place = self.declare(var, false);
                let body = self.loop_body(body);
                self.pop_scope();
                out.push(Stmt::ForIn(Box::new(crate::ir::ForIn {
                    var: var_place,
                    iter,
                    body,
                    span: iter_span,
                })));
            }
            StmtKind::Break | StmtKind::Continue => {
                let word = if matches!(s.kind, StmtKind::Break) {
                    "break"
                } else {
                    "continue"
                };
                if self.ctx().loop_depth == 0 {
                    self.error(
                        Diagnostic::error(format!("`{word}` outside a loop"), s.span)
                            .with_hint(format!("`{word}` belongs inside `while` or `for`")),
                    );
                    return;
                }
                out.push(if matches!(s.kind, StmtKind::Break) {
                    Stmt::Break
                } else {
                    Stmt::Continue
                });
            }
            StmtKind::Return(value) => {
                if self.ctx().kind != FnKind::Func {
                    let d = Diagnostic::error("`return` outside a function", s.span);
                    let d = if self.ctx().kind == FnKind::Macro {
                        d.with_hint("macros run to their `end`; use a `func` to return a value")
                    } else {
                        d
                    };
                    self.error(d);
                    return;
                }
                let v = value.as_ref().map(|e| self.expr(e));
                out.push(Stmt::Return(v));
            }
            // Definitions are hoisted: `block_stmts` (blocks) and
            // `resolve_file_body` (the top level) resolve them.
            StmtKind::Func(_) => {}
            StmtKind::Macro(def) => {
                self.error(
                    Diagnostic::error(
                        "macros are defined only at the top level of a file",
                        def.name.span,
                    )
                    .with_note("Rascal: \"Not allowed in macro definitions.\""),
                );
            }
            StmtKind::Import(_) => {
                self.error(Diagnostic::error(
                    "`import` is allowed only at the top level of a file",
                    s.span,
                ));
            }
            StmtKind::Try { body, var, handler } => {
                let body = self.block(body);
                self.push_scope();
                let var = var.as_ref().map(|v| self.declare(v, false));
                let handler = self.block(handler);
                self.pop_scope();
                out.push(Stmt::Try(Box::new(crate::ir::Try { body, var, handler })));
            }
            StmtKind::Bare { name, count } => self.bare(name, count.as_ref(), s.span, out),
            StmtKind::Robot(r) => {
                if let Some(ir) = self.robot(r, s.span) {
                    out.push(Stmt::Robot(Box::new(ir)));
                }
            }
            StmtKind::Pause => self.error(
                Diagnostic::error("`pause` is not a command: it was replaced by `wait`", s.span)
                    .with_hint("use `wait N` (N tenths of a second)")
                    .with_note("Rascal: \"Please use 'wait'. 'wait' replaces 'pause'.\""),
            ),
            StmtKind::Error => {}
        }
    }

    fn macro_call(&mut self, id: u32, count: Option<Expr>, span: Span, out: &mut Vec<Stmt>) {
        if let Some(current) = self.current_macro {
            if self.fns.last().is_some_and(|c| c.kind == FnKind::Macro) {
                self.macro_calls.entry(current).or_default().push((id, span));
            }
        }
        out.push(Stmt::MacroCall { id, count, span });
    }

    fn bare(&mut self, name: &ast::Ident, count: Option<&ast::Expr>, span: Span, out: &mut Vec<Stmt>) {
        let found = self.lookup(&name.name);
        let shown = self.spelled(&name.name, name.span);
        if !matches!(found, Some(Found::Binding(Binding::Macro { .. }))) {
            // A macro that runs a function or reads a variable is not plain.
            if let Some(current) = self.current_macro {
                self.impure_macros.insert(current);
            }
        }
        match found {
            Some(Found::Binding(Binding::Macro { id, .. })) => {
                let count = count.map(|c| self.expr(c));
                self.macro_call(id, count, span, out);
            }
            Some(Found::Binding(b @ (Binding::Func { .. } | Binding::Native(_)))) => {
                if count.is_some() {
                    self.error(
                        Diagnostic::error(format!("`{shown}` is a function, not a macro"), name.span)
                            .with_hint(format!("call it with parentheses: `{shown}(...)`")),
                    );
                    return;
                }
                let call = match b {
                    Binding::Native(def) => {
                        self.check_arity(def, &shown, 0, name.span);
                        Expr::CallNative(def, Vec::new(), span, Box::new([]))
                    }
                    Binding::Func { slot, span: defined } => {
                        self.check_func_arity(slot, &shown, 0, name.span, defined);
                        Expr::Call(
                            Box::new(self.read(Place::Global(slot), &name.name, name.span)),
                            Vec::new(),
                            span,
                        )
                    }
                    _ => return,
                };
                out.push(Stmt::Expr(call));
            }
            Some(Found::Binding(Binding::Module { .. })) => {
                self.error(
                    Diagnostic::error(format!("`{shown}` is a module, not a command"), name.span)
                        .with_hint(format!("use its members: `{shown}.name(...)`")),
                );
            }
            Some(Found::Binding(Binding::Var { slot, .. })) => {
                self.bare_var(Place::Global(slot), name, count, span, out)
            }
            Some(Found::Place(place, _)) => self.bare_var(place, name, count, span, out),
            // Perhaps a name the failed import would have brought.
            None if self.files.last().is_some_and(|f| f.broken_import) => {}
            None => {
                let mut d = Diagnostic::error(format!("unknown command `{shown}`"), name.span)
                    .with_label("no macro, function or variable has this name")
                    .with_note("Rascal: \"Command not recognized.\"");
                if let Some(h) = self.suggest(&name.name) {
                    d = d.with_hint(h);
                }
                self.error(d);
            }
        }
    }

    fn bare_var(
        &mut self,
        place: Place,
        name: &ast::Ident,
        count: Option<&ast::Expr>,
        span: Span,
        out: &mut Vec<Stmt>,
    ) {
        match count {
            None => out.push(Stmt::Bare(self.read(place, &name.name, name.span), span)),
            // `x -1` or `x +1` at the start of a line, with `x` a variable:
            // a subtraction or an addition after all.
            Some(ast::Expr {
                kind: ExprKind::Int(n),
                span: count_span,
            }) if *n < 0
                || self
                    .texts
                    .get(&count_span.file)
                    .and_then(|t| t.get(count_span.range()))
                    .is_some_and(|t| t.starts_with('+')) =>
            {
                // `x -9223372036854775808`: x - 2^63 is x plus the smallest int.
                let (op, n) = match n.checked_neg() {
                    Some(k) if *n < 0 => (ast::BinOp::Sub, k),
                    _ => (ast::BinOp::Add, *n),
                };
                let sum = Expr::Binary(
                    op,
                    Box::new(self.read(place, &name.name, name.span)),
                    Box::new(Expr::Const(Literal::Int(n))),
                    span,
                );
                out.push(Stmt::Expr(sum));
            }
            Some(_) => self.error(
                Diagnostic::error(
                    format!(
                        "`{}` is a variable, not a macro",
                        self.spelled(&name.name, name.span)
                    ),
                    name.span,
                )
                .with_hint("only macros take a repeat count (`name N`)"),
            ),
        }
    }

    fn assign(&mut self, target: &ast::Expr, value: &ast::Expr, span: Span, out: &mut Vec<Stmt>) {
        match &target.kind {
            ExprKind::Name(n) => {
                let v = self.expr(value);
                match self.lookup(n) {
                    Some(Found::Place(place, constant)) => {
                        if constant {
                            let shown = self.spelled(n, target.span);
                            self.error(
                                Diagnostic::error(
                                    format!("cannot assign to constant `{shown}`"),
                                    target.span,
                                )
                                .with_hint("declare it with `let` if it must change"),
                            );
                            return;
                        }
                        out.push(Stmt::Set(place, v));
                    }
                    Some(Found::Binding(b)) => {
                        let shown = self.spelled(n, target.span);
                        self.error(Diagnostic::error(
                            format!("cannot assign to `{shown}`: it is a {}", super::binding_kind(&b)),
                            target.span,
                        ));
                    }
                    None => self.undeclared(n, target.span, Undeclared::Variable),
                }
            }
            ExprKind::Index(obj, idx) => {
                let o = self.expr(obj);
                let i = self.expr(idx);
                let v = self.expr(value);
                out.push(Stmt::SetIndex(Box::new((o, i, v, span))));
            }
            ExprKind::Field(obj, field) => {
                let o = self.expr(obj);
                let v = self.expr(value);
                out.push(Stmt::SetField(Box::new((o, field.name.as_str().into(), v, span))));
            }
            _ => {}
        }
    }

    /// Resolves a function definition into a closure expression.
    pub(super) fn function(&mut self, def: &ast::FuncDef) -> Expr {
        // Parameters used by nested functions are in this set too.
        let captured = captures::names_in_nested_functions(&def.body);
        self.fns.push(FnCtx::new(FnKind::Func, captured));
        self.push_scope();
        let mut seen: HashSet<&str> = HashSet::new();
        let mut boxed_params = Vec::new();
        for p in &def.params {
            if !seen.insert(&p.name) {
                self.error(Diagnostic::error(
                    format!("parameter `{}` appears twice", self.spelled(&p.name, p.span)),
                    p.span,
                ));
            }
            if let Place::Cell(slot) = self.declare(p, false) {
                boxed_params.push(slot);
            }
        }
        let mut body = Vec::with_capacity(def.body.len());
        self.block_stmts(&def.body, &mut body);
        self.pop_scope();
        let ctx = self.fns.pop();
        let (nslots, upvals, names) = match ctx {
            Some(c) => {
                let nslots = c.max_slot;
                let upvals: Vec<_> = c.upvals.iter().map(|(_, cap, _)| *cap).collect();
                (nslots, upvals, c.into_names())
            }
            None => (0, Vec::new(), Names::default()),
        };
        // As spelled at its definition: run-time messages quote it.
        let name = def
            .name
            .as_ref()
            .map(|n| self.spelled(&n.name, n.span))
            .unwrap_or_else(|| "anonymous".to_string());
        let proto = FuncProto {
            name,
            arity: def.params.len() as u32,
            nslots: nslots.max(def.params.len() as u32),
            boxed_params,
            body,
            span: def.span,
            names,
        };
        Expr::Closure(Rc::new(proto), upvals)
    }

    pub(super) fn macro_body(&mut self, def: &ast::MacroDef) -> MacroProto {
        let captured = captures::names_in_nested_functions(&def.body);
        self.fns.push(FnCtx::new(FnKind::Macro, captured));
        let body = self.block(&def.body);
        let (nslots, names) = match self.fns.pop() {
            Some(c) => (c.max_slot, c.into_names()),
            None => (0, Names::default()),
        };
        MacroProto {
            name: def.name.name.clone(),
            plain: plain_body(&def.body),
            nslots,
            body,
            span: def.span,
            names,
        }
    }

    /// Loads, parses and resolves a module once; returns its id.
    pub(super) fn load_module(
        &mut self,
        key: String,
        source: ModuleSource,
        span: Span,
        sources: &mut SourceMap,
    ) -> Option<u32> {
        if let Some(&id) = self.module_keys.get(&key) {
            return Some(id);
        }
        if let Some(at) = self.loading.iter().position(|(k, _)| *k == key) {
            // The files from the one imported again to this one, then it.
            let mut chain: Vec<&str> = self.loading.iter().skip(at).map(|(_, n)| n.as_str()).collect();
            let again = match &source {
                ModuleSource::Std(def) => def.name,
                ModuleSource::File(_, written) => written.as_str(),
            };
            chain.push(again);
            let d = Diagnostic::error(format!("import cycle: {}", chain.join(" -> ")), span)
                .with_label("this import closes the cycle")
                .with_hint("files cannot import each other: move what they share into a file both import");
            self.error(d);
            return None;
        }
        let (name, text, path, natives, dir) = match &source {
            ModuleSource::Std(def) => (
                def.name.to_string(),
                def.source.to_string(),
                None,
                &def.natives[..],
                None,
            ),
            ModuleSource::File(full, written) => match self.loader.read(full) {
                Ok(text) => (
                    written.clone(),
                    text,
                    Some(full.clone()),
                    &[][..],
                    full.parent().map(|p| p.to_path_buf()),
                ),
                Err(e) => {
                    self.error(Diagnostic::error(format!("cannot read \"{written}\": {e}"), span));
                    return None;
                }
            },
        };
        let shown = match &source {
            ModuleSource::Std(def) => format!("stdlib/{}.rsx", def.name),
            ModuleSource::File(_, written) => written.clone(),
        };
        let file = sources.add(shown.clone(), path.as_deref(), text.as_str());
        if let Some(f) = sources.get(file) {
            self.texts.insert(file, f.text.clone());
        }
        let parsed = parser::parse(&text, file);
        if !parsed.diags.is_empty() {
            self.diags.extend(parsed.diags);
            return None;
        }
        self.loading.push((key.clone(), shown));
        let saved_fns = std::mem::take(&mut self.fns);
        let saved_macro = self.current_macro.take();
        self.files.push(FileFrame {
            dir,
            ns: Namespace {
                names: Default::default(),
                natives,
                imported: Default::default(),
            },
            defined: HashSet::new(),
            broken_import: false,
        });
        let (body, nslots, names) = self.resolve_file_body(&parsed.block, sources);
        let frame = self.files.pop();
        self.fns = saved_fns;
        self.current_macro = saved_macro;
        self.loading.pop();
        let frame = frame?;
        let mut exports: std::collections::HashMap<String, Binding> = frame
            .ns
            .names
            .into_iter()
            .filter(|(n, b)| !n.starts_with('_') && !matches!(b, Binding::Module { .. }))
            .collect();
        for &n in natives {
            if !n.name.starts_with("__") {
                exports.entry(n.name.to_string()).or_insert(Binding::Native(n));
            }
        }
        let id = self.modules.len() as u32;
        self.modules.push(ModuleInfo { name, exports });
        self.module_keys.insert(key, id);
        self.out_modules.push(ModuleInit {
            id,
            body,
            nslots,
            names,
        });
        Some(id)
    }
}

/// Whether a macro body is plain Rascal on its own: motion commands with
/// literal arguments and bare names with literal repeat counts. (Whether
/// those names are plain macros is checked after all macros are known.)
pub(super) fn plain_body(body: &ast::Block) -> bool {
    fn lit(e: &ast::Expr) -> bool {
        match &e.kind {
            ExprKind::Int(_) | ExprKind::Bool(_) => true,
            ExprKind::Unary(ast::UnOp::Neg, x) => matches!(x.kind, ExprKind::Int(_)),
            _ => false,
        }
    }
    body.iter().all(|s| match &s.kind {
        StmtKind::Robot(r) => r.values().into_iter().all(lit),
        StmtKind::Bare { count, .. } => count.as_ref().is_none_or(lit),
        _ => false,
    })
}

/// Whether evaluating `e` can do anything but compute a value: a call
/// anywhere in it (or a part that did not parse, so as not to warn about
/// it). Walked with a stack: an expression may be a million levels deep.
fn has_effect(e: &ast::Expr) -> bool {
    let mut todo = vec![e];
    while let Some(e) = todo.pop() {
        match &e.kind {
            ExprKind::Call(..) | ExprKind::Error => return true,
            ExprKind::List(items) => todo.extend(items),
            ExprKind::Map(kvs) => todo.extend(kvs.iter().flat_map(|(k, v)| [k, v])),
            ExprKind::Unary(_, a) => todo.push(a),
            ExprKind::Binary(_, a, b) | ExprKind::Index(a, b) => todo.extend([&**a, &**b]),
            ExprKind::Field(a, _) => todo.push(a),
            _ => {}
        }
    }
    false
}

impl Resolver {
    /// The warning for a statement that computes a value and drops it.
    fn no_effect(&mut self, e: &ast::Expr) {
        let d = match &e.kind {
            ExprKind::Binary(crate::ast::BinOp::Eq, ..) => {
                Diagnostic::warning("this comparison has no effect: its result is dropped", e.span)
                    .with_hint("to assign, write `=`: `x = 2`; to test, use `if`")
            }
            ExprKind::Binary(op, ..) if op.is_comparison() => {
                Diagnostic::warning("this comparison has no effect: its result is dropped", e.span)
                    .with_hint("to test it, use `if`")
            }
            _ => Diagnostic::warning("this expression has no effect: its value is dropped", e.span)
                .with_hint("assign it (`let y = ...`) or print it (`print(...)`)"),
        };
        self.warnings.push(d);
    }
}
