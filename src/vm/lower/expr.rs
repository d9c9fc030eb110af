//! Lowering expressions into a target register, and conditions into
//! compare-and-jump instructions.

use crate::ast::BinOp;
use crate::diag::Diagnostic;
use crate::ir::{ChainOp, Expr, Literal, Place};
use crate::value::{Text, Value};

use super::{Builder, LResult, Tables};
use crate::vm::code::ClosureDef;
use crate::vm::op::{Op, Reg};

/// Most items one list or map instruction takes; longer literals are built
/// in parts.
const PART: usize = 256;

/// Most arguments passed in registers; longer argument lists are passed as
/// a list.
const MAX_ARGS: usize = 200;

impl Builder {
    /// The register holding `e`'s value: a variable's own register when `e`
    /// reads a local, else a fresh temporary.
    pub(super) fn expr_reg(&mut self, e: &Expr, t: &mut Tables<'_>) -> LResult<Reg> {
        match e {
            Expr::Local(slot) | Expr::Get(Place::Local(slot), _) => Ok(*slot as Reg),
            _ => {
                let r = self.temp()?;
                self.expr_to(e, r, t)?;
                Ok(r)
            }
        }
    }

    /// Evaluates `e` into `dst`.
    pub(super) fn expr_to(&mut self, e: &Expr, dst: Reg, t: &mut Tables<'_>) -> LResult<()> {
        // Forms that write `dst` before they have read all their operands
        // go through a temporary when `dst` is a variable.
        if self.is_local(dst) && matches!(e, Expr::And(..) | Expr::Or(..) | Expr::Chain(..)) {
            let mark = self.mark();
            let r = self.temp()?;
            self.expr_to(e, r, t)?;
            self.emit(Op::Move { dst, src: r });
            self.release(mark);
            return Ok(());
        }
        let mark = self.mark();
        match e {
            Expr::Const(v) => self.load_const(v, dst)?,
            Expr::Local(slot) => self.mov(dst, *slot as Reg),
            Expr::Get(place, span) => {
                let saved = std::mem::replace(&mut self.cur, *span);
                self.load_place(*place, dst)?;
                self.cur = saved;
            }
            Expr::Global(slot, _, span) => {
                self.emit_at(Op::GetGlobal { dst, slot: *slot }, *span);
            }
            Expr::List(items) => self.collection(items.iter().map(Item::One), items.len(), dst, t, false)?,
            Expr::Map(kvs, span) => {
                let saved = std::mem::replace(&mut self.cur, *span);
                let r = self.collection(kvs.iter().map(|(k, v)| Item::Two(k, v)), kvs.len(), dst, t, true);
                self.cur = saved;
                r?
            }
            Expr::Neg(x, span) => {
                let r = self.expr_reg(x, t)?;
                self.emit_at(Op::Neg { dst, src: r }, *span);
            }
            Expr::Not(x) => {
                let r = self.expr_reg(x, t)?;
                self.emit(Op::Not { dst, src: r });
            }
            Expr::Binary(op, a, b, span) => match &**b {
                Expr::Const(Literal::Int(y)) => {
                    let ra = self.expr_reg(a, t)?;
                    self.binary_int(*op, dst, ra, *y, *span)?;
                }
                _ => {
                    let ra = self.expr_reg(a, t)?;
                    let rb = self.expr_reg(b, t)?;
                    self.binary(*op, dst, ra, rb, *span);
                }
            },
            Expr::And(a, b) => {
                self.expr_to(a, dst, t)?;
                let skip = self.emit(Op::JumpIfFalse { cond: dst, off: 0 });
                self.expr_to(b, dst, t)?;
                self.patch_here(skip)?;
            }
            Expr::Or(a, b) => {
                self.expr_to(a, dst, t)?;
                let skip = self.emit(Op::JumpIfTrue { cond: dst, off: 0 });
                self.expr_to(b, dst, t)?;
                self.patch_here(skip)?;
            }
            Expr::Chain(first, rest) => {
                self.expr_to(first, dst, t)?;
                for (op, x) in rest {
                    match op {
                        ChainOp::And | ChainOp::Or => {
                            let skip = if matches!(op, ChainOp::And) {
                                self.emit(Op::JumpIfFalse { cond: dst, off: 0 })
                            } else {
                                self.emit(Op::JumpIfTrue { cond: dst, off: 0 })
                            };
                            self.expr_to(x, dst, t)?;
                            self.patch_here(skip)?;
                        }
                        ChainOp::Binary(op, span) => {
                            let m = self.mark();
                            match x {
                                Expr::Const(Literal::Int(y)) => self.binary_int(*op, dst, dst, *y, *span)?,
                                _ => {
                                    let r = self.expr_reg(x, t)?;
                                    self.binary(*op, dst, dst, r, *span);
                                }
                            }
                            self.release(m);
                        }
                    }
                }
            }
            Expr::Call(f, args, span) if args.len() > MAX_ARGS => {
                let base = self.temps(2)?;
                self.expr_to(f, base, t)?;
                self.collection(args.iter().map(Item::One), args.len(), base + 1, t, false)?;
                self.emit_at(Op::CallList { base, dst }, *span);
            }
            Expr::CallGlobal(slot, args, span) if args.len() > MAX_ARGS => {
                let base = self.temps(2)?;
                self.emit_at(
                    Op::GetGlobal {
                        dst: base,
                        slot: *slot,
                    },
                    *span,
                );
                self.collection(args.iter().map(Item::One), args.len(), base + 1, t, false)?;
                self.emit_at(Op::CallList { base, dst }, *span);
            }
            Expr::CallNative(def, args, span, _) if args.len() > MAX_ARGS => {
                let base = self.temps(2)?;
                self.load_const(&Literal::Native(def), base)?;
                self.collection(args.iter().map(Item::One), args.len(), base + 1, t, false)?;
                self.emit_at(Op::CallList { base, dst }, *span);
            }
            Expr::Call(f, args, span) => {
                // A variable is called where it is (no copy of the
                // closure); anything else is evaluated first, into a
                // temporary below the arguments.
                let callee = self.expr_reg(f, t)?;
                let base = self.temps(args.len() as u32)?;
                self.args(args, base, t)?;
                let argc = self.argc(args.len())?;
                self.emit_at(
                    Op::Call {
                        argc,
                        callee,
                        base,
                        dst,
                    },
                    *span,
                );
            }
            Expr::CallGlobal(slot, args, span) => {
                let base = self.temps(1 + args.len() as u32)?;
                self.args(args, base + 1, t)?;
                let argc = self.argc(args.len())?;
                match u16::try_from(*slot) {
                    Ok(slot) => {
                        self.emit_at(
                            Op::CallGlobal {
                                argc,
                                slot,
                                base,
                                dst,
                            },
                            *span,
                        );
                    }
                    Err(_) => {
                        self.emit_at(
                            Op::GetGlobal {
                                dst: base,
                                slot: *slot,
                            },
                            *span,
                        );
                        self.emit_at(
                            Op::Call {
                                argc,
                                callee: base,
                                base: base + 1,
                                dst,
                            },
                            *span,
                        );
                    }
                }
            }
            Expr::CallNative(def, args, span, arg_spans) => {
                let base = self.temps(args.len() as u32)?;
                self.args(args, base, t)?;
                let argc = self.argc(args.len())?;
                let nat = t.native(def)?;
                let at = self.emit_at(Op::CallNative { argc, nat, base, dst }, *span);
                if !arg_spans.is_empty() {
                    self.arg_spans.push((at as u32, arg_spans.clone()));
                }
            }
            Expr::Index(a, i, span) => {
                let o = self.expr_reg(a, t)?;
                let ix = self.expr_reg(i, t)?;
                self.emit_at(Op::Index { dst, obj: o, idx: ix }, *span);
            }
            Expr::Field(obj, name, span) => {
                let o = self.expr_reg(obj, t)?;
                let k = self.field_name(name, *span)?;
                self.emit_at(Op::Field { dst, obj: o, k }, *span);
            }
            Expr::Closure(proto, captures) => {
                let func = super::lower(super::Unit::Func(proto), t)?;
                let captures = self.captures(captures)?;
                let idx = u16::try_from(self.closures.len()).map_err(|_| {
                    Diagnostic::error(
                        format!(
                            "a function may define at most {} functions directly in its body",
                            1 << 16
                        ),
                        proto.span,
                    )
                    .with_hint(
                        "`func` definitions and `func (...)` values count; split it into smaller functions",
                    )
                })?;
                self.closures.push(ClosureDef {
                    func,
                    name: Text::from(proto.name.as_str()),
                    captures,
                });
                self.emit(Op::Closure { dst, idx });
            }
        }
        self.release(mark);
        Ok(())
    }

    fn mov(&mut self, dst: Reg, src: Reg) {
        if dst != src {
            self.emit(Op::Move { dst, src });
        }
    }

    /// Loads a constant of the text: nil, a bool and an int that fits 32
    /// bits are instructions of their own; anything else becomes a value
    /// of the constant pool here, once, and is read from it at run time.
    fn load_const(&mut self, lit: &Literal, dst: Reg) -> LResult<()> {
        let value = match lit {
            Literal::Nil => {
                self.emit(Op::Nil { dst });
                return Ok(());
            }
            Literal::Bool(b) => {
                self.emit(Op::Bool { dst, value: *b });
                return Ok(());
            }
            Literal::Int(n) => match i32::try_from(*n) {
                Ok(value) => {
                    self.emit(Op::Int { dst, value });
                    return Ok(());
                }
                Err(_) => Value::Int(*n),
            },
            Literal::Float(x) => Value::Float(*x),
            Literal::Str(s) => Value::Str(Text::from(&**s)),
            Literal::Native(def) => Value::Native(def),
        };
        let k = self.constant(value)?;
        self.emit(Op::Const { dst, k });
        Ok(())
    }

    fn load_place(&mut self, place: Place, dst: Reg) -> LResult<()> {
        match place {
            Place::Local(slot) => self.mov(dst, slot as Reg),
            Place::Cell(slot) => {
                let cell = self.cell(slot)?;
                self.emit(Op::GetCell { dst, cell });
            }
            Place::Upval(up) => {
                let up = u16::try_from(up)
                    .map_err(|_| Diagnostic::error("too many captured variables", self.cur))?;
                self.emit(Op::GetUpval { dst, up });
            }
            Place::Global(slot) => {
                self.emit(Op::GetGlobal { dst, slot });
            }
        }
        Ok(())
    }

    fn binary(&mut self, op: BinOp, dst: Reg, a: Reg, b: Reg, span: crate::source::Span) {
        let op = match op {
            BinOp::Add => Op::Add { dst, a, b },
            BinOp::Sub => Op::Sub { dst, a, b },
            op => Op::Binary { op, dst, a, b },
        };
        self.emit_at(op, span);
    }

    fn binary_int(&mut self, op: BinOp, dst: Reg, a: Reg, y: i64, span: crate::source::Span) -> LResult<()> {
        match i16::try_from(y) {
            Ok(imm) if op == BinOp::Add => {
                self.emit_at(Op::AddInt { dst, a, imm }, span);
            }
            Ok(imm) if op == BinOp::Sub => {
                self.emit_at(Op::SubInt { dst, a, imm }, span);
            }
            Ok(imm) => {
                self.emit_at(Op::BinaryInt { op, dst, a, imm }, span);
            }
            Err(_) => {
                let m = self.mark();
                let r = self.temp()?;
                self.load_const(&Literal::Int(y), r)?;
                self.binary(op, dst, a, r, span);
                self.release(m);
            }
        }
        Ok(())
    }

    fn args(&mut self, args: &[Expr], first: Reg, t: &mut Tables<'_>) -> LResult<()> {
        for (i, a) in args.iter().enumerate() {
            self.expr_to(a, first + i as Reg, t)?;
        }
        Ok(())
    }

    fn argc(&self, n: usize) -> LResult<u8> {
        u8::try_from(n).map_err(|_| {
            Box::new(Diagnostic::error(
                "internal error: too many arguments in registers",
                self.cur,
            ))
        })
    }

    /// A list or map literal, built from parts of at most [`PART`] items.
    fn collection<'e>(
        &mut self,
        items: impl Iterator<Item = Item<'e>>,
        len: usize,
        dst: Reg,
        t: &mut Tables<'_>,
        map: bool,
    ) -> LResult<()> {
        let per = if map { 2 } else { 1 };
        let result = self.temp()?;
        let mut first = true;
        let mut items = items.peekable();
        let mut remaining = len;
        while first || remaining > 0 {
            let n = remaining.min(PART);
            let m = self.mark();
            let start = self.temps((n * per) as u32)?;
            for i in 0..n {
                match items.next() {
                    Some(Item::One(e)) => self.expr_to(e, start + i as Reg, t)?,
                    Some(Item::Two(k, v)) => {
                        self.expr_to(k, start + (2 * i) as Reg, t)?;
                        self.expr_to(v, start + (2 * i + 1) as Reg, t)?;
                    }
                    None => {}
                }
            }
            let n16 = n as u16;
            let op = match (map, first) {
                (false, true) => Op::List {
                    dst: result,
                    start,
                    n: n16,
                },
                (true, true) => Op::Map {
                    dst: result,
                    start,
                    n: n16,
                },
                (_, false) => Op::Extend {
                    dst: result,
                    start,
                    n: n16,
                },
            };
            self.emit(op);
            self.release(m);
            remaining -= n;
            first = false;
        }
        self.mov(dst, result);
        Ok(())
    }

    /// Emits a jump taken when `cond` is false; returns it for patching.
    pub(super) fn jump_unless(&mut self, cond: &Expr, t: &mut Tables<'_>) -> LResult<usize> {
        let mark = self.mark();
        let at = match cond {
            Expr::Binary(op, a, b, span) if op.is_comparison() && small_int(b).is_some() => {
                let ra = self.expr_reg(a, t)?;
                let imm = small_int(b).unwrap_or_default();
                self.emit_at(
                    Op::JumpUnlessInt {
                        op: *op,
                        a: ra,
                        imm,
                        off: 0,
                    },
                    *span,
                )
            }
            Expr::Binary(op, a, b, span) if op.is_comparison() => {
                let ra = self.expr_reg(a, t)?;
                let rb = self.expr_reg(b, t)?;
                self.emit_at(
                    Op::JumpUnless {
                        op: *op,
                        a: ra,
                        b: rb,
                        off: 0,
                    },
                    *span,
                )
            }
            Expr::Not(x) => {
                let r = self.expr_reg(x, t)?;
                self.emit(Op::JumpIfTrue { cond: r, off: 0 })
            }
            _ => {
                let r = self.expr_reg(cond, t)?;
                self.emit(Op::JumpIfFalse { cond: r, off: 0 })
            }
        };
        self.release(mark);
        Ok(at)
    }
}

/// The value of an int constant that fits an instruction's immediate.
fn small_int(e: &Expr) -> Option<i16> {
    match e {
        Expr::Const(Literal::Int(y)) => i16::try_from(*y).ok(),
        _ => None,
    }
}

/// One item of a list or map literal.
enum Item<'e> {
    One(&'e Expr),
    Two(&'e Expr, &'e Expr),
}
