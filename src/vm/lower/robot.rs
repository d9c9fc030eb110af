//! Lowering motion statements: their expressions are evaluated into
//! consecutive registers, in the order they are written, and the
//! statement's shape (which register is which argument) is kept in the
//! function's robot table for the `Robot` instruction.

use crate::diag::Diagnostic;
use crate::ir::{Expr, GroupIr, ListIr, PosIr, RobotIr, RobotIrKind};

use super::{Builder, LResult, Tables};
use crate::vm::code::{GroupShape, ListShape, PosShape, RobotKind, RobotShape};
use crate::vm::op::{Op, Reg};

impl Builder {
    pub(super) fn robot(&mut self, r: &RobotIr, t: &mut Tables<'_>) -> LResult<()> {
        let mut exprs: Vec<&Expr> = Vec::new();
        let kind = match &r.kind {
            RobotIrKind::Move { jump, groups } => {
                let mut out = Vec::with_capacity(groups.len());
                for GroupIr {
                    servos,
                    relative,
                    value,
                    value_span,
                } in groups
                {
                    let servos = list(servos, &mut exprs);
                    let value = match value {
                        PosIr::Word(w) => PosShape::Word(*w),
                        PosIr::Expr(e) => PosShape::Value(push(&mut exprs, e)),
                    };
                    out.push(GroupShape {
                        servos,
                        relative: *relative,
                        value,
                        value_span: *value_span,
                    });
                }
                RobotKind::Move {
                    jump: *jump,
                    groups: out.into_boxed_slice(),
                }
            }
            RobotIrKind::Prop { prop, servos, value } => {
                let servos = list(servos, &mut exprs);
                let value = value.as_ref().map(|e| push(&mut exprs, e));
                RobotKind::Prop {
                    prop: *prop,
                    servos,
                    value,
                }
            }
            RobotIrKind::Switch { cmd, list: l, value } => {
                let l = list(l, &mut exprs);
                let value = push(&mut exprs, value);
                RobotKind::Switch {
                    cmd: *cmd,
                    list: l,
                    value,
                }
            }
            RobotIrKind::Wait(e) => RobotKind::Wait(push(&mut exprs, e)),
            RobotIrKind::Restart => RobotKind::Restart,
        };
        let base = self.temps(exprs.len() as u32)?;
        for (i, e) in exprs.iter().enumerate() {
            self.expr_to(e, base + i as Reg, t)?;
        }
        let idx = u16::try_from(self.robots.len())
            .map_err(|_| Diagnostic::error("too many motion statements in one function", r.span))?;
        self.robots.push(RobotShape {
            kind,
            value_span: r.value_span,
            span: r.span,
        });
        self.emit_at(Op::Robot { idx, base }, r.span);
        Ok(())
    }
}

fn push<'e>(exprs: &mut Vec<&'e Expr>, e: &'e Expr) -> u16 {
    exprs.push(e);
    (exprs.len() - 1) as u16
}

fn list<'e>(l: &'e ListIr, exprs: &mut Vec<&'e Expr>) -> ListShape {
    match l {
        ListIr::All(span) => ListShape::All(*span),
        ListIr::Items(items) => {
            ListShape::Items(items.iter().map(|(e, span)| (push(exprs, e), *span)).collect())
        }
    }
}
