//! Resolving Rascal commands.

use super::Resolver;
use crate::ast::{PosVal, RobotStmt, ServoList, Setting};
use crate::diag::Diagnostic;
use crate::ir::{GroupIr, ListIr, PosIr, RobotIr, RobotIrKind};
use crate::source::Span;

impl Resolver {
    fn list(&mut self, l: &ServoList) -> ListIr {
        match l {
            ServoList::All(s) => ListIr::All(*s),
            ServoList::Items(items) => ListIr::Items(items.iter().map(|e| (self.expr(e), e.span)).collect()),
        }
    }

    pub(super) fn robot(&mut self, r: &RobotStmt, span: Span) -> Option<RobotIr> {
        let (kind, value_span) = match r {
            RobotStmt::Move { jump, groups } => {
                let mut out = Vec::with_capacity(groups.len());
                for g in groups {
                    let servos = self.list(&g.servos);
                    let (value, value_span) = match &g.value {
                        PosVal::Word(w, wspan) => {
                            if g.relative {
                                self.error(
                                    Diagnostic::error(
                                        format!("`by {}` is not allowed: `by` needs a number", w.text()),
                                        *wspan,
                                    )
                                    .with_hint(format!("write `to {}` to go to that position", w.text()))
                                    .with_note("Rascal: \"Requires 'to', not 'by'.\""),
                                );
                            }
                            (PosIr::Word(*w), *wspan)
                        }
                        PosVal::Expr(e) => (PosIr::Expr(self.expr(e)), e.span),
                    };
                    out.push(GroupIr {
                        servos,
                        relative: g.relative,
                        value,
                        value_span,
                    });
                }
                (
                    RobotIrKind::Move {
                        jump: *jump,
                        groups: out,
                    },
                    span,
                )
            }
            RobotStmt::Prop { prop, servos, value } => {
                let servos = self.list(servos);
                let (value, vspan) = match value {
                    Setting::Default(s) => (None, *s),
                    Setting::Expr(e) => (Some(self.expr(e)), e.span),
                };
                (
                    RobotIrKind::Prop {
                        prop: *prop,
                        servos,
                        value,
                    },
                    vspan,
                )
            }
            RobotStmt::Switch { cmd, list, value } => {
                let list = self.list(list);
                let vspan = value.span;
                // `digout 1 yes`: a word that is no name here is a state
                // that does not exist, not a variable to declare.
                if let crate::ast::ExprKind::Name(n) = &value.kind {
                    if self.lookup(n).is_none() {
                        let shown = self.spelled(n, vspan);
                        let states = match cmd {
                            crate::ast::SwitchCmd::Power => "`on`, `off` or a percentage (0 to 100)",
                            _ => "`on` or `off`",
                        };
                        self.error(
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
                (
                    RobotIrKind::Switch {
                        cmd: *cmd,
                        list,
                        value: self.expr(value),
                    },
                    vspan,
                )
            }
            RobotStmt::Wait(e) => (RobotIrKind::Wait(self.expr(e)), e.span),
            RobotStmt::Restart => (RobotIrKind::Restart, span),
        };
        Some(RobotIr {
            kind,
            value_span,
            span,
        })
    }
}
