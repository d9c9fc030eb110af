//! Lowering motion statements: their arguments are evaluated into
//! consecutive registers, in the order they are written, and the
//! statement's shape (argument `i` is register `base + i`) is kept in the
//! function's robot table for the `Robot` instruction.

use crate::diag::Diagnostic;
use crate::ir::RobotIr;

use super::{Builder, LResult, Tables};
use crate::vm::code::RobotShape;
use crate::vm::op::{Op, Reg};

impl Builder {
    pub(super) fn robot(&mut self, r: &RobotIr, t: &mut Tables<'_>) -> LResult<()> {
        let count = u32::try_from(r.args.len())
            .map_err(|_| Diagnostic::error("too many values in one motion statement", r.span))?;
        let base = self.temps(count)?;
        for (i, e) in r.args.iter().enumerate() {
            self.expr_to(e, base + i as Reg, t)?;
        }
        let idx = u16::try_from(self.robots.len())
            .map_err(|_| Diagnostic::error("too many motion statements in one function", r.span))?;
        self.robots.push(RobotShape {
            kind: r.kind.clone(),
            span: r.span,
        });
        self.emit_at(Op::Robot { idx, base }, r.span);
        Ok(())
    }
}
