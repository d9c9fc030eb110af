//! Which names nested functions use.
//!
//! Before a function body is resolved, every name that appears inside a
//! function nested in it is collected. A local of the body whose name is in
//! that set is stored in a cell so closures can share it. The set is an
//! over-approximation (a nested function's parameters are left out, its
//! `let`s are not: a name used before its `let` is the outer one); boxing a
//! variable that no closure captures costs a little speed, never
//! correctness.

use std::collections::HashSet;

use crate::ast::*;

/// Names used inside functions nested anywhere in `block`.
pub fn names_in_nested_functions(block: &Block) -> HashSet<String> {
    let mut out = HashSet::new();
    for s in block {
        stmt(s, false, &mut out);
    }
    out
}

/// Names the top-level definitions of a file use: everything inside its
/// functions (at any depth) and inside its macro bodies. A top-level
/// variable none of them names can live in a register of the main frame.
pub fn names_in_definitions(block: &Block) -> HashSet<String> {
    let mut out = names_in_nested_functions(block);
    for s in block {
        if let StmtKind::Macro(m) = &s.kind {
            body(&m.body, true, &mut out);
        }
    }
    out
}

fn add(name: &str, inside: bool, out: &mut HashSet<String>) {
    if inside {
        out.insert(name.to_string());
    }
}

fn body(b: &Block, inside: bool, out: &mut HashSet<String>) {
    for s in b {
        stmt(s, inside, out);
    }
}

/// The names a nested function uses from outside: every name in its body
/// (and in the functions nested in it) but its parameters, which are its
/// own for the whole body. Its own name too: the enclosing block uses it.
fn func(def: &FuncDef, out: &mut HashSet<String>) {
    if let Some(n) = &def.name {
        out.insert(n.name.clone());
    }
    let mut inner = HashSet::new();
    body(&def.body, true, &mut inner);
    for p in &def.params {
        inner.remove(&p.name);
    }
    out.extend(inner);
}

fn stmt(s: &Stmt, inside: bool, out: &mut HashSet<String>) {
    match &s.kind {
        StmtKind::Expr(e) => expr(e, inside, out),
        StmtKind::Let { name, value, .. } => {
            add(&name.name, inside, out);
            if let Some(v) = value {
                expr(v, inside, out);
            }
        }
        StmtKind::Assign { target, value } => {
            expr(target, inside, out);
            expr(value, inside, out);
        }
        StmtKind::If { arms, otherwise } => {
            for (c, b) in arms {
                expr(c, inside, out);
                body(b, inside, out);
            }
            if let Some(b) = otherwise {
                body(b, inside, out);
            }
        }
        StmtKind::While { cond, body: b } => {
            expr(cond, inside, out);
            body(b, inside, out);
        }
        StmtKind::ForRange {
            var,
            from,
            to,
            step,
            body: b,
        } => {
            add(&var.name, inside, out);
            expr(from, inside, out);
            expr(to, inside, out);
            if let Some(st) = step {
                expr(st, inside, out);
            }
            body(b, inside, out);
        }
        StmtKind::ForIn { var, iter, body: b } => {
            add(&var.name, inside, out);
            expr(iter, inside, out);
            body(b, inside, out);
        }
        StmtKind::Return(Some(e)) => expr(e, inside, out),
        StmtKind::Func(def) => {
            // The function's own name is used by the enclosing block too.
            if let Some(n) = &def.name {
                add(&n.name, inside, out);
            }
            func(def, out);
        }
        StmtKind::Macro(m) => body(&m.body, inside, out),
        StmtKind::Try {
            body: b,
            var,
            handler,
        } => {
            body(b, inside, out);
            if let Some(v) = var {
                add(&v.name, inside, out);
            }
            body(handler, inside, out);
        }
        StmtKind::Bare { name, count } => {
            add(&name.name, inside, out);
            if let Some(c) = count {
                expr(c, inside, out);
            }
        }
        StmtKind::Robot(r) => robot(r, inside, out),
        StmtKind::Return(None)
        | StmtKind::Break
        | StmtKind::Continue
        | StmtKind::Import(_)
        | StmtKind::Pause
        | StmtKind::Error => {}
    }
}

fn robot(r: &RobotStmt, inside: bool, out: &mut HashSet<String>) {
    for e in r.values() {
        expr(e, inside, out);
    }
}

fn expr(mut e: &Expr, inside: bool, out: &mut HashSet<String>) {
    // Left-leaning chains (`a + b + c ...`, `a.b.c`, `f(x)(y)`, `not not x`)
    // are walked in a loop: they may be any length. Only operands nest.
    loop {
        match &e.kind {
            ExprKind::Binary(_, a, b) | ExprKind::Index(a, b) => {
                expr(b, inside, out);
                e = a;
            }
            ExprKind::Call(f, args) => {
                args.iter().for_each(|x| expr(x, inside, out));
                e = f;
            }
            ExprKind::Unary(_, x) | ExprKind::Field(x, _) => e = x,
            ExprKind::Name(n) => return add(n, inside, out),
            ExprKind::List(items) => return items.iter().for_each(|x| expr(x, inside, out)),
            ExprKind::Map(kvs) => {
                return kvs.iter().for_each(|(k, v)| {
                    expr(k, inside, out);
                    expr(v, inside, out)
                })
            }
            ExprKind::Func(def) => return func(def, out),
            ExprKind::Nil
            | ExprKind::Bool(_)
            | ExprKind::Int(_)
            | ExprKind::Float(_)
            | ExprKind::Str(_)
            | ExprKind::Error => return,
        }
    }
}
