//! Hoisting the `func` definitions of a block (a function body, the body
//! of an `if`, a loop, a `try`, a macro), as the top level of a file hoists
//! its own: every function of the block can be called anywhere in it, also
//! above its definition, and the functions can call each other.
//!
//! When the block starts, a cell is made for each of its functions and
//! each closure is created at once, before the first statement. A
//! function's body is resolved after the block's statements, so it sees
//! every name the block declares (as a top-level function sees every
//! global); the variables of the block that a nested function may capture
//! get their cells when the block starts too, and their `let` assigns to
//! that cell. A variable read through a hoisted function before its `let`
//! has run is `nil`.
//!
//! A block without a `func` definition resolves statement by statement,
//! exactly as before.

use std::rc::Rc;

use super::Resolver;
use crate::ast::{self, StmtKind};
use crate::diag::Diagnostic;
use crate::ir::{Expr, Literal, Place, Stmt};
use crate::source::Span;

impl Resolver {
    /// Resolves the statements of a block into `out`, in the scope just
    /// pushed for it, hoisting its `func` definitions.
    pub(super) fn block_stmts(&mut self, stmts: &[ast::Stmt], out: &mut Vec<Stmt>) {
        let funcs: Vec<&Rc<ast::FuncDef>> = stmts
            .iter()
            .filter_map(|s| match &s.kind {
                StmtKind::Func(def) if def.name.is_some() => Some(def),
                _ => None,
            })
            .collect();
        if funcs.is_empty() {
            for s in stmts {
                self.stmt(s, out);
            }
            return;
        }
        let mut prelude = Vec::new();
        // The block's variables that a function may capture: their cells
        // exist before the closures are made.
        for s in stmts {
            if let StmtKind::Let { name, .. } = &s.kind {
                let is_func = funcs
                    .iter()
                    .any(|f| f.name.as_ref().is_some_and(|n| n.name == name.name));
                if !is_func {
                    self.reserve(name, &mut prelude);
                }
            }
        }
        let mut hoisted: Vec<(Place, &Rc<ast::FuncDef>)> = Vec::new();
        for def in funcs {
            let Some(name) = &def.name else { continue };
            if let Some(place) = self.declare_func(name) {
                prelude.push(Stmt::Let(place, Expr::Const(Literal::Nil)));
                hoisted.push((place, def));
            }
        }
        let mut body = Vec::with_capacity(stmts.len());
        for s in stmts {
            if !matches!(s.kind, StmtKind::Func(_)) {
                self.stmt(s, &mut body);
            }
        }
        for (place, def) in hoisted {
            // At the depth the definition has in the block.
            if self.enter(def.span) {
                let closure = self.function(def);
                prelude.push(Stmt::Set(place, closure));
            }
            self.leave();
        }
        out.extend(prelude);
        out.extend(body);
    }

    /// Gives a variable that the block declares with `let`, and that a
    /// nested function may capture, its cell when the block starts; the
    /// name stays hidden until its `let`. Every `let` gets a cell of its
    /// own, so a second `let` of a name makes a new variable here too (a
    /// function made before it keeps the first; the hoisted functions,
    /// resolved after the block, see the last).
    fn reserve(&mut self, name: &ast::Ident, prelude: &mut Vec<Stmt>) {
        let ctx = self.ctx();
        if !ctx.captured.contains(&name.name) {
            return;
        }
        let Some(scope) = ctx.scopes.last_mut() else {
            return;
        };
        let slot = ctx.next_slot;
        ctx.next_slot += 1;
        ctx.max_slot = ctx.max_slot.max(ctx.next_slot);
        scope.push(super::Local {
            name: name.name.clone(),
            slot,
            boxed: true,
            constant: false,
            span: name.span,
            hidden: true,
            func: false,
            precelled: true,
        });
        prelude.push(Stmt::Let(Place::Cell(slot), Expr::Const(Literal::Nil)));
    }

    /// Declares a function of the block; `None` (and a diagnostic) when
    /// the block already has a function or parameter of that name.
    fn declare_func(&mut self, name: &ast::Ident) -> Option<Place> {
        let first = self
            .fns
            .last()
            .and_then(|c| c.scopes.last())
            .and_then(|s| s.find(&name.name))
            .map(|l| l.span);
        if let Some(first) = first {
            let shown = self.spelled(&name.name, name.span);
            self.error(
                Diagnostic::error(format!("`{shown}` is defined twice"), name.span)
                    .with_label("second definition")
                    .with_secondary(first, "first defined here")
                    .with_hint("rename one of them"),
            );
            return None;
        }
        let ctx = self.ctx();
        let boxed = ctx.captured.contains(&name.name);
        let slot = ctx.next_slot;
        ctx.next_slot += 1;
        ctx.max_slot = ctx.max_slot.max(ctx.next_slot);
        let scope = ctx.scopes.last_mut()?;
        scope.push(super::Local {
            name: name.name.clone(),
            slot,
            boxed,
            constant: false,
            span: name.span,
            hidden: false,
            func: true,
            precelled: true,
        });
        Some(if boxed {
            Place::Cell(slot)
        } else {
            Place::Local(slot)
        })
    }

    /// Where the function of this name in the current block is defined,
    /// if the block has one.
    pub(super) fn same_scope_func(&self, name: &str) -> Option<Span> {
        let ctx = self.fns.last()?;
        ctx.scopes.last()?.all(name).find(|l| l.func).map(|l| l.span)
    }

    /// Whether `let name` in the current block assigns to a cell made when
    /// the block started (one [`reserve`](Resolver::reserve) kept for it).
    pub(super) fn precelled(&self, name: &str) -> bool {
        self.fns
            .last()
            .and_then(|c| c.scopes.last())
            .is_some_and(|s| s.all(name).any(|l| l.precelled && l.hidden))
    }
}
