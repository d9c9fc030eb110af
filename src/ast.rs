//! The syntax tree the parser produces. Every node carries its [`Span`].
//!
//! Names are already folded to lower case. Rascal commands keep their value
//! words (`to maxpos`, `default`) so that they can be emitted as written.

use std::rc::Rc;

pub use crate::lang::BinOp;
/// Motion words and the shape of a motion statement are the motion
/// vocabulary's, which the robot devices share.
pub use crate::vocab::shape::{self, Group, Servos, Stage, Statement, Target};
pub use crate::vocab::words::{PosWord, PropCmd, SwitchCmd};

use crate::source::Span;

#[derive(Clone, Debug, PartialEq)]
pub struct Ident {
    pub name: String,
    pub span: Span,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UnOp {
    Neg,
    Not,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Expr {
    pub kind: ExprKind,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum ExprKind {
    Nil,
    Bool(bool),
    Int(i64),
    Float(f64),
    Str(String),
    Name(String),
    List(Vec<Expr>),
    /// `{key: value, ...}`; a bare name as key is the string of that name.
    Map(Vec<(Expr, Expr)>),
    Unary(UnOp, Box<Expr>),
    Binary(BinOp, Box<Expr>, Box<Expr>),
    Call(Box<Expr>, Vec<Expr>),
    Index(Box<Expr>, Box<Expr>),
    Field(Box<Expr>, Ident),
    /// An anonymous `func (params) ... end`.
    Func(Rc<FuncDef>),
    /// Stands in for an expression that failed to parse.
    Error,
}

/// Dropping an expression takes its subexpressions apart in a loop, not by
/// recursion: a flat chain of a million terms (`1 + 1 + ...`) is a tree a
/// million levels deep, which a recursive drop would overflow the stack on.
impl Drop for ExprKind {
    fn drop(&mut self) {
        let mut pending: Vec<ExprKind> = Vec::new();
        take_children(self, &mut pending);
        while let Some(mut kind) = pending.pop() {
            take_children(&mut kind, &mut pending);
            // `kind` has no subexpressions left: its own drop is shallow.
        }
    }
}

/// Moves the subexpressions of `kind` (not those inside function bodies,
/// which nest only as deep as blocks do) to `out`, leaving `Nil` behind.
fn take_children(kind: &mut ExprKind, out: &mut Vec<ExprKind>) {
    let mut take = |e: &mut Expr| {
        if !matches!(
            e.kind,
            ExprKind::Nil | ExprKind::Bool(_) | ExprKind::Int(_) | ExprKind::Float(_) | ExprKind::Error
        ) {
            out.push(std::mem::replace(&mut e.kind, ExprKind::Nil));
        }
    };
    match kind {
        ExprKind::Unary(_, x) | ExprKind::Field(x, _) => take(x),
        ExprKind::Binary(_, a, b) | ExprKind::Index(a, b) => {
            take(a);
            take(b);
        }
        ExprKind::Call(f, args) => {
            take(f);
            args.iter_mut().for_each(take);
        }
        ExprKind::List(items) => items.iter_mut().for_each(take),
        ExprKind::Map(kvs) => kvs.iter_mut().for_each(|(k, v)| {
            take(k);
            take(v);
        }),
        ExprKind::Nil
        | ExprKind::Bool(_)
        | ExprKind::Int(_)
        | ExprKind::Float(_)
        | ExprKind::Str(_)
        | ExprKind::Name(_)
        | ExprKind::Func(_)
        | ExprKind::Error => {}
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct FuncDef {
    pub name: Option<Ident>,
    pub params: Vec<Ident>,
    pub body: Block,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct MacroDef {
    pub name: Ident,
    pub body: Block,
    pub span: Span,
}

pub type Block = Vec<Stmt>;

#[derive(Clone, Debug, PartialEq)]
pub struct Stmt {
    pub kind: StmtKind,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum ImportTarget {
    /// `import qlearn`: a standard-library module.
    Module(Ident),
    /// `import "lib/arm.rsx"`: another file, relative to this one.
    File(String, Span),
}

#[derive(Clone, Debug, PartialEq)]
pub enum StmtKind {
    Expr(Expr),
    Let {
        name: Ident,
        value: Option<Expr>,
        constant: bool,
    },
    Assign {
        target: Expr,
        value: Expr,
    },
    If {
        arms: Vec<(Expr, Block)>,
        otherwise: Option<Block>,
    },
    While {
        cond: Expr,
        body: Block,
    },
    ForRange {
        var: Ident,
        from: Expr,
        to: Expr,
        step: Option<Expr>,
        body: Block,
    },
    ForIn {
        var: Ident,
        iter: Expr,
        body: Block,
    },
    Break,
    Continue,
    Return(Option<Expr>),
    Func(Rc<FuncDef>),
    Macro(Rc<MacroDef>),
    Import(ImportTarget),
    Try {
        body: Block,
        var: Option<Ident>,
        handler: Block,
    },
    /// A bare name, optionally with a repeat count: a macro run, a call of a
    /// zero-argument function, or (for a variable) an expression statement.
    Bare {
        name: Ident,
        count: Option<Expr>,
    },
    Robot(RobotStmt),
    /// `pause n`: removed from Rascal; always an error.
    Pause,
    /// Stands in for a statement that failed to parse.
    Error,
}

/// The syntax tree's stage of a motion statement: values are expressions,
/// words keep their spans.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Syntax;

impl Stage for Syntax {
    type Value = Expr;
    type At = Span;
    type WordAt = WordAt;
}

/// Where a position word (`to maxpos`) was written, and whether it came
/// after `by` (kept for the formatter; the resolver refuses it).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct WordAt {
    pub span: Span,
    pub by: bool,
}

/// A servo (or digout) list: `all` or items separated by commas.
pub type ServoList = Servos<Syntax>;
/// One group of a `move`/`jump`.
pub type MoveGroup = Group<Syntax>;
/// The value of a property command: an expression or `default`.
pub type Setting = shape::Setting<Syntax>;
/// A motion statement as written.
pub type RobotStmt = Statement<Syntax>;

#[cfg(test)]
mod tests {
    use super::*;

    fn leaf() -> Expr {
        Expr {
            kind: ExprKind::Int(1),
            span: Span::default(),
        }
    }

    #[test]
    fn dropping_deep_trees_does_not_recurse() {
        // A million levels: far more than the test thread's stack allows
        // for a recursive drop.
        let mut e = leaf();
        for i in 0..1_000_000 {
            let kind = match i % 4 {
                0 => ExprKind::Binary(BinOp::Add, Box::new(e), Box::new(leaf())),
                1 => ExprKind::Unary(UnOp::Neg, Box::new(e)),
                2 => ExprKind::Call(Box::new(e), vec![leaf()]),
                _ => ExprKind::List(vec![e, leaf()]),
            };
            e = Expr {
                kind,
                span: Span::default(),
            };
        }
        drop(e);
    }
}
