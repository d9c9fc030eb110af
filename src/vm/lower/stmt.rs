//! Lowering statements: assignments, control flow, loops, `try`, macro
//! calls and module initialisation.

use crate::diag::Diagnostic;
use crate::ir::{Expr, ForIn, ForRange, Place, Stmt, Try};

use super::{Builder, LResult, LoopCtx, Tables};
use crate::vm::op::{Op, Reg, NO_REG};

impl Builder {
    /// A chunk's top level: the last statement's value (when it is an
    /// expression) is returned, for the REPL.
    pub(super) fn main_body(&mut self, body: &[Stmt], t: &mut Tables<'_>) -> LResult<()> {
        let Some((last, init)) = body.split_last() else {
            self.emit(Op::ReturnNil);
            return Ok(());
        };
        self.block(init, t)?;
        match last {
            Stmt::Expr(e) => {
                let r = self.temp()?;
                self.expr_to(e, r, t)?;
                self.emit(Op::Return { src: r });
            }
            Stmt::Bare(e, span) => {
                let r = self.temp()?;
                self.expr_to(e, r, t)?;
                self.emit_at(Op::CallIfFunc { reg: r }, *span);
                self.emit(Op::Return { src: r });
            }
            other => {
                self.stmt(other, t)?;
                self.emit(Op::ReturnNil);
            }
        }
        Ok(())
    }

    pub(super) fn block(&mut self, body: &[Stmt], t: &mut Tables<'_>) -> LResult<()> {
        for s in body {
            self.stmt(s, t)?;
        }
        Ok(())
    }

    fn stmt(&mut self, s: &Stmt, t: &mut Tables<'_>) -> LResult<()> {
        let mark = self.mark();
        match s {
            Stmt::At(span) => self.stmts.push((self.here() as u32, *span)),
            Stmt::Expr(e) => {
                let r = self.temp()?;
                self.expr_to(e, r, t)?;
            }
            Stmt::Bare(e, span) => {
                let r = self.temp()?;
                self.expr_to(e, r, t)?;
                self.emit_at(Op::CallIfFunc { reg: r }, *span);
            }
            Stmt::Let(place, e) => self.assign(*place, e, true, t)?,
            Stmt::Set(place, e) => self.assign(*place, e, false, t)?,
            Stmt::SetIndex(set) => {
                let (obj, idx, val, span) = &**set;
                let o = self.expr_reg(obj, t)?;
                let i = self.expr_reg(idx, t)?;
                let v = self.expr_reg(val, t)?;
                self.emit_at(
                    Op::SetIndex {
                        obj: o,
                        idx: i,
                        src: v,
                    },
                    *span,
                );
            }
            Stmt::SetField(set) => {
                let (obj, name, val, span) = &**set;
                let o = self.expr_reg(obj, t)?;
                let v = self.expr_reg(val, t)?;
                let k = self.field_name(name, *span)?;
                self.emit_at(Op::SetField { obj: o, k, src: v }, *span);
            }
            Stmt::If(arms, otherwise) => {
                let mut ends = Vec::new();
                for (i, (cond, body)) in arms.iter().enumerate() {
                    let skip = self.jump_unless(cond, t)?;
                    self.block(body, t)?;
                    // The last arm with nothing after it falls through.
                    if i + 1 < arms.len() || !otherwise.is_empty() {
                        ends.push(self.emit(Op::Jump { off: 0 }));
                    }
                    self.patch_here(skip)?;
                }
                self.block(otherwise, t)?;
                for at in ends {
                    self.patch_here(at)?;
                }
            }
            Stmt::While(cond, body, span) => {
                let top = self.here();
                let exit = self.jump_unless(cond, t)?;
                self.loops.push(LoopCtx {
                    breaks: Vec::new(),
                    continues: Vec::new(),
                    tries: self.tries,
                });
                self.block(body, t)?;
                let back = self.emit_at(Op::Loop { off: 0 }, *span);
                self.patch(back, top)?;
                self.patch_here(exit)?;
                self.close_loop(top)?;
            }
            Stmt::ForRange(f) => self.for_range(f, t)?,
            Stmt::ForIn(f) => self.for_in(f, t)?,
            Stmt::Break | Stmt::Continue => {
                let tries = match self.loops.last() {
                    Some(l) => self.tries.saturating_sub(l.tries),
                    None => return Err(Box::new(Diagnostic::error("`break` outside a loop", self.cur))),
                };
                for _ in 0..tries {
                    self.emit(Op::TryEnd);
                }
                let at = self.emit(Op::Jump { off: 0 });
                if let Some(l) = self.loops.last_mut() {
                    if matches!(s, Stmt::Break) {
                        l.breaks.push(at);
                    } else {
                        l.continues.push(at);
                    }
                }
            }
            Stmt::Return(e) => match e {
                Some(e) => {
                    let r = self.expr_reg(e, t)?;
                    self.emit(Op::Return { src: r });
                }
                None => {
                    self.emit(Op::ReturnNil);
                }
            },
            Stmt::Try(tr) => self.try_stmt(tr, t)?,
            Stmt::MacroCall { id, count, span } => {
                let count = match count {
                    Some(e) => self.expr_reg(e, t)?,
                    None => NO_REG,
                };
                self.emit_at(Op::Macro { count, id: *id }, *span);
            }
            Stmt::InitModule(id) => {
                self.emit(Op::InitModule { id: *id });
            }
            Stmt::Robot(r) => self.robot(r, t)?,
        }
        self.release(mark);
        Ok(())
    }

    /// `let`/assignment of `e` to `place`.
    fn assign(&mut self, place: Place, e: &Expr, init: bool, t: &mut Tables<'_>) -> LResult<()> {
        match place {
            Place::Local(slot) => self.expr_to(e, slot as Reg, t),
            _ => {
                let r = self.expr_reg(e, t)?;
                self.store(place, r, init)
            }
        }
    }

    /// Patches a finished loop's `break`s to here and its `continue`s to
    /// `cont`.
    fn close_loop(&mut self, cont: usize) -> LResult<()> {
        let Some(l) = self.loops.pop() else {
            return Ok(());
        };
        for at in l.breaks {
            self.patch_here(at)?;
        }
        for at in l.continues {
            self.patch(at, cont)?;
        }
        Ok(())
    }

    fn for_range(&mut self, f: &ForRange, t: &mut Tables<'_>) -> LResult<()> {
        let base = self.temps(5)?;
        self.expr_to(&f.from, base, t)?;
        self.expr_to(&f.to, base + 1, t)?;
        match &f.step {
            Some(s) => self.expr_to(s, base + 2, t)?,
            None => {
                self.emit(Op::Int {
                    dst: base + 2,
                    value: 1,
                });
            }
        }
        let prep = self.emit_at(Op::ForPrep { base, off: 0 }, f.span);
        let direct = match f.var {
            Place::Local(slot) => Some(slot as Reg),
            _ => None,
        };
        let out = base + 4;
        self.loops.push(LoopCtx {
            breaks: Vec::new(),
            continues: Vec::new(),
            tries: self.tries,
        });
        // The first value goes to the variable before the body; each later
        // one is stored by the loop instruction (straight into a local) or
        // by the store at the top.
        let top = match direct {
            Some(var) => {
                self.emit(Op::Move { dst: var, src: out });
                self.here()
            }
            None => {
                let top = self.here();
                self.store(f.var, out, true)?;
                top
            }
        };
        self.block(&f.body, t)?;
        let cont = self.here();
        // The loop's step is a statement of the `for` line (each iteration
        // passes it, as a debugger shows).
        self.stmts.push((cont as u32, f.span));
        let back_off = top as i64 - (cont as i64 + 1);
        match direct {
            Some(var) if i16::try_from(back_off).is_ok() => {
                let at = self.emit_at(Op::ForLoopTo { base, var, off: 0 }, f.span);
                self.patch(at, top)?;
            }
            Some(var) => {
                // Too long a body for the short jump: store, then jump.
                let at = self.emit_at(Op::ForLoop { base, off: 0 }, f.span);
                let over = self.emit(Op::Jump { off: 0 });
                let store = self.here();
                self.emit(Op::Move { dst: var, src: out });
                let again = self.emit(Op::Jump { off: 0 });
                self.patch(at, store)?;
                self.patch(again, top)?;
                self.patch_here(over)?;
            }
            None => {
                let at = self.emit_at(Op::ForLoop { base, off: 0 }, f.span);
                self.patch(at, top)?;
            }
        }
        self.patch_here(prep)?;
        self.close_loop(cont)
    }

    fn for_in(&mut self, f: &ForIn, t: &mut Tables<'_>) -> LResult<()> {
        let base = self.temps(3)?;
        let src = self.expr_reg(&f.iter, t)?;
        self.emit_at(Op::IterPrep { base, src }, f.span);
        let first = self.emit(Op::Jump { off: 0 });
        self.loops.push(LoopCtx {
            breaks: Vec::new(),
            continues: Vec::new(),
            tries: self.tries,
        });
        let top = self.here();
        self.store(f.var, base + 2, true)?;
        self.block(&f.body, t)?;
        let next = self.here();
        self.stmts.push((next as u32, f.span));
        self.patch(first, next)?;
        let at = self.emit_at(Op::IterNext { base, off: 0 }, f.span);
        self.patch(at, top)?;
        self.close_loop(next)
    }

    fn try_stmt(&mut self, tr: &Try, t: &mut Tables<'_>) -> LResult<()> {
        let var = self.temp()?;
        let begin = self.emit(Op::TryBegin { var, off: 0 });
        self.tries += 1;
        self.block(&tr.body, t)?;
        self.tries -= 1;
        self.emit(Op::TryEnd);
        let end = self.emit(Op::Jump { off: 0 });
        self.patch_here(begin)?;
        if let Some(place) = tr.var {
            self.store(place, var, true)?;
        }
        self.block(&tr.handler, t)?;
        self.patch_here(end)
    }
}
