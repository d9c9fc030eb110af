//! Resolving Rascal commands: the statement keeps its shape; its
//! expressions are resolved in the order they are written and become its
//! numbered arguments (`vocab::shape::Args`).

use super::Resolver;
use crate::ast::{self, PosWord, RobotStmt, Statement, Syntax, WordAt};
use crate::diag::Diagnostic;
use crate::ir::{Expr, RobotIr};
use crate::source::Span;
use crate::vocab::shape::{Arg, Args, Restage};

/// Resolves each value into the statement's argument list.
struct Lift<'r> {
    r: &'r mut Resolver,
    args: Vec<Expr>,
}

impl Restage<Syntax, Args> for Lift<'_> {
    fn value(&mut self, e: &ast::Expr) -> Arg {
        let x = self.r.expr(e);
        self.args.push(x);
        Arg {
            index: self.args.len() as u32 - 1,
            span: e.span,
        }
    }

    fn at(&mut self, at: Span) -> Span {
        at
    }

    fn word(&mut self, w: PosWord, at: WordAt) -> Span {
        if at.by {
            self.r.error(
                Diagnostic::error(
                    format!("`by {}` is not allowed: `by` needs a number", w.text()),
                    at.span,
                )
                .with_hint(format!("write `to {}` to go to that position", w.text()))
                .with_note("Rascal: \"Requires 'to', not 'by'.\""),
            );
        }
        at.span
    }
}

impl Resolver {
    pub(super) fn robot(&mut self, r: &RobotStmt, span: Span) -> Option<RobotIr> {
        let mut lift = Lift {
            r: self,
            args: Vec::new(),
        };
        let kind = match r {
            RobotStmt::Switch { cmd, list, value } => {
                let list = list.map(&mut lift);
                let vspan = value.span;
                // `digout 1 yes`: a word that is no name here is a state
                // that does not exist, not a variable to declare.
                if let ast::ExprKind::Name(n) = &value.kind {
                    if lift.r.lookup(n).is_none() {
                        let shown = lift.r.spelled(n, vspan);
                        let states = match cmd {
                            ast::SwitchCmd::Power => "`on`, `off` or a percentage (0 to 100)",
                            _ => "`on` or `off`",
                        };
                        lift.r.error(
                            Diagnostic::error(format!("`{shown}` is not a state"), vspan)
                                .with_label(format!("`{}` takes {states}", cmd.text()))
                                .with_hint(format!(
                                    "write `{} ... on` or `{} ... off`",
                                    cmd.text(),
                                    cmd.text()
                                ))
                                .with_note("Rascal: \"State expected: on, off.\""),
                        );
                        return None;
                    }
                }
                Statement::Switch {
                    cmd: *cmd,
                    list,
                    value: lift.value(value),
                }
            }
            other => other.map(&mut lift),
        };
        Some(RobotIr {
            kind,
            args: lift.args,
            span,
        })
    }
}
