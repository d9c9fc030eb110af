//! Lowering: the resolved IR of one function becomes flat register code.
//!
//! The resolver's frame slots are the first registers; temporaries are
//! allocated above them like a stack. Control flow becomes jumps patched
//! once their targets are known. Captured variables live in cells, not
//! registers: each captured slot gets a cell index. Nested functions are
//! lowered into the VM's function table and referred to by index.
//! Recursion here follows the nesting of the program, which the parser
//! bounds (200 levels).

mod expr;
mod robot;
mod stmt;
#[cfg(test)]
mod tests;

use std::collections::HashMap;
use std::rc::Rc;

use crate::diag::Diagnostic;

/// A lowering result: a boxed diagnostic on failure.
pub type LResult<T> = Result<T, Box<Diagnostic>>;
use crate::ir::{Capture, FuncProto, MacroProto, Names, Place, Stmt};
use crate::native::{NativeDef, Natives};
use crate::sig::NativeSig;
use crate::source::Span;
use crate::value::{Text, Value};

use super::code::{ClosureDef, Code, Kind, LocalInfo, RobotShape, Slot};
use super::op::{Op, Reg};

/// Where lowered functions and interned natives go: the VM's tables.
pub struct Tables<'a> {
    pub funcs: &'a mut Vec<Code>,
    pub natives: &'a mut Vec<&'static NativeDef>,
    pub native_ids: &'a mut HashMap<usize, u16>,
    /// Where the natives the program names are found, by id.
    pub registry: Natives,
}

impl Tables<'_> {
    fn native(&mut self, sig: &'static NativeSig) -> LResult<u16> {
        let key = (usize::from(sig.id.table) << 16) | usize::from(sig.id.index);
        if let Some(&id) = self.native_ids.get(&key) {
            return Ok(id);
        }
        let def = self.registry.get(sig.id).ok_or_else(|| {
            Diagnostic::bare(format!(
                "internal error: `{}` is not a native of this interpreter",
                sig.name
            ))
        })?;
        let id = u16::try_from(self.natives.len())
            .map_err(|_| Diagnostic::bare("the program uses too many builtins"))?;
        self.natives.push(def);
        self.native_ids.insert(key, id);
        Ok(id)
    }
}

/// A unit to lower.
pub enum Unit<'a> {
    Main {
        body: &'a [Stmt],
        nslots: u32,
        names: &'a Names,
    },
    Func(&'a Rc<FuncProto>),
    Macro(&'a MacroProto),
    Module {
        body: &'a [Stmt],
        nslots: u32,
        name: &'a str,
        names: &'a Names,
    },
}

/// Lowers one unit and adds it (and the functions nested in it) to the
/// function table; returns its index.
pub fn lower(unit: Unit<'_>, tables: &mut Tables<'_>) -> LResult<u32> {
    let (mut b, body, names) = match unit {
        Unit::Main { body, nslots, names } => (
            Builder::new("main", Kind::Main, 0, nslots, Span::default()),
            body,
            names,
        ),
        Unit::Func(p) => {
            let mut b = Builder::new(&p.name, Kind::Func, p.arity, p.nslots, p.span);
            b.boxed_params = p.boxed_params.clone();
            (b, &p.body[..], &p.names)
        }
        Unit::Macro(m) => (
            Builder::new(&m.name, Kind::Macro { plain: m.plain }, 0, m.nslots, m.span),
            &m.body[..],
            &m.names,
        ),
        Unit::Module {
            body,
            nslots,
            name,
            names,
        } => (
            Builder::new(name, Kind::Module, 0, nslots, Span::default()),
            body,
            names,
        ),
    };
    let result = if b.kind == Kind::Main {
        b.main_body(body, tables)
    } else {
        b.block(body, tables).map(|()| {
            b.emit(Op::ReturnNil);
        })
    };
    result?;
    let code = b.finish(names)?;
    if let Err(m) = super::verify::verify(&code) {
        return Err(Box::new(Diagnostic::error(
            format!("internal error: the compiled program is invalid ({m}); this is a bug in rsx"),
            code.span,
        )));
    }
    if std::env::var_os("RSX_DUMP_CODE").is_some() {
        eprint!("{}", code.listing());
    }
    let id = tables.funcs.len() as u32;
    tables.funcs.push(code);
    Ok(id)
}

/// A loop being lowered: where `break` and `continue` go.
struct LoopCtx {
    breaks: Vec<usize>,
    continues: Vec<usize>,
    /// `try` blocks open when the loop began.
    tries: u32,
}

struct Builder {
    name: Text,
    kind: Kind,
    arity: u32,
    span: Span,
    nslots: u32,
    next: u32,
    max: u32,
    ops: Vec<Op>,
    spans: Vec<Span>,
    consts: Vec<Value>,
    str_consts: HashMap<String, u32>,
    fields: Vec<Text>,
    field_ids: HashMap<Box<str>, u16>,
    closures: Vec<ClosureDef>,
    robots: Vec<RobotShape>,
    arg_spans: Vec<(u32, Box<[Span]>)>,
    cells: HashMap<u32, u16>,
    boxed_params: Vec<u32>,
    loops: Vec<LoopCtx>,
    tries: u32,
    cur: Span,
    /// Statement starts: (instruction, span).
    stmts: Vec<(u32, Span)>,
}

fn too_large() -> Box<Diagnostic> {
    Box::new(Diagnostic::bare(
        "a function of this program is too large to compile",
    ))
}

/// Most registers one function may use (operands are 16 bits; the top
/// value means "none").
const MAX_REGS: u32 = u16::MAX as u32 - 1;

impl Builder {
    fn new(name: &str, kind: Kind, arity: u32, nslots: u32, span: Span) -> Builder {
        Builder {
            name: Text::from(name),
            kind,
            arity,
            span,
            nslots,
            next: nslots,
            max: nslots,
            ops: Vec::new(),
            spans: Vec::new(),
            consts: Vec::new(),
            str_consts: HashMap::new(),
            fields: Vec::new(),
            field_ids: HashMap::new(),
            closures: Vec::new(),
            robots: Vec::new(),
            arg_spans: Vec::new(),
            cells: HashMap::new(),
            boxed_params: Vec::new(),
            loops: Vec::new(),
            tries: 0,
            cur: span,
            stmts: Vec::new(),
        }
    }

    /// Where the variables of `names` live in this code: their registers,
    /// or their cells (a captured variable never stored has none, and is
    /// left out).
    fn locals(&self, names: &Names) -> Box<[LocalInfo]> {
        names
            .locals
            .iter()
            .filter_map(|l| {
                let slot = if l.boxed {
                    Slot::Cell(*self.cells.get(&l.slot)?)
                } else {
                    Slot::Reg(Reg::try_from(l.slot).ok()?)
                };
                Some(LocalInfo {
                    name: Text::from(l.name.as_str()),
                    slot,
                    from: l.from,
                    to: l.to,
                })
            })
            .collect()
    }

    fn finish(mut self, names: &Names) -> LResult<Code> {
        if self.max > MAX_REGS {
            return Err(Box::new(
                Diagnostic::error(
                    format!(
                        "`{}` is too large: it needs more than {MAX_REGS} registers",
                        self.name
                    ),
                    self.span,
                )
                .with_hint("split it into smaller functions"),
            ));
        }
        let mut boxed = Vec::with_capacity(self.boxed_params.len());
        for slot in std::mem::take(&mut self.boxed_params) {
            let cell = self.cell(slot)?;
            boxed.push((slot as Reg, cell));
        }
        let locals = self.locals(names);
        Ok(Code {
            name: self.name,
            kind: self.kind,
            arity: self.arity,
            nregs: self.max,
            ncells: self.cells.len() as u32,
            boxed_params: boxed.into_boxed_slice(),
            ops: self.ops.into_boxed_slice(),
            spans: self.spans.into_boxed_slice(),
            consts: self.consts.into_boxed_slice(),
            fields: self.fields.into_boxed_slice(),
            closures: self.closures.into_boxed_slice(),
            robots: self.robots.into_boxed_slice(),
            arg_spans: {
                let mut sites = self.arg_spans;
                sites.sort_unstable_by_key(|(at, _)| *at);
                sites.into_boxed_slice()
            },
            span: self.span,
            stmts: self.stmts.into_boxed_slice(),
            locals,
            upval_names: names.upvals.iter().map(|n| Text::from(n.as_str())).collect(),
        })
    }

    fn emit(&mut self, op: Op) -> usize {
        self.ops.push(op);
        self.spans.push(self.cur);
        self.ops.len() - 1
    }

    /// Emits `op` pointing at `span`.
    fn emit_at(&mut self, op: Op, span: Span) -> usize {
        let saved = std::mem::replace(&mut self.cur, span);
        let at = self.emit(op);
        self.cur = saved;
        at
    }

    fn here(&self) -> usize {
        self.ops.len()
    }

    /// A fresh temporary register.
    fn temp(&mut self) -> LResult<Reg> {
        let r = self.next;
        self.next += 1;
        self.max = self.max.max(self.next);
        if r >= MAX_REGS {
            return Err(Box::new(
                Diagnostic::error(
                    format!(
                        "`{}` is too large: it needs more than {MAX_REGS} registers",
                        self.name
                    ),
                    self.cur,
                )
                .with_hint("split it into smaller functions or expressions"),
            ));
        }
        Ok(r as Reg)
    }

    /// `n` consecutive fresh temporaries; the first.
    fn temps(&mut self, n: u32) -> LResult<Reg> {
        let first = self.next;
        for _ in 0..n {
            self.temp()?;
        }
        if n == 0 {
            // A call with no arguments still needs a valid base.
            self.max = self.max.max(first + 1);
        }
        Ok(first as Reg)
    }

    fn mark(&self) -> u32 {
        self.next
    }

    fn release(&mut self, mark: u32) {
        self.next = mark;
    }

    /// Whether `r` is a variable's register (not a temporary).
    fn is_local(&self, r: Reg) -> bool {
        (r as u32) < self.nslots
    }

    fn cell(&mut self, slot: u32) -> LResult<u16> {
        if let Some(&c) = self.cells.get(&slot) {
            return Ok(c);
        }
        let c = u16::try_from(self.cells.len())
            .map_err(|_| Diagnostic::error("too many captured variables in one function", self.span))?;
        self.cells.insert(slot, c);
        Ok(c)
    }

    fn constant(&mut self, v: Value) -> LResult<u32> {
        if let Value::Str(s) = &v {
            if let Some(&k) = self.str_consts.get(&**s) {
                return Ok(k);
            }
            self.str_consts.insert(s.to_string(), self.consts.len() as u32);
        }
        self.consts.push(v);
        Ok(self.consts.len() as u32 - 1)
    }

    /// The index of field name `s` in this function's table of them.
    fn field_name(&mut self, s: &str, span: Span) -> LResult<u16> {
        if let Some(&k) = self.field_ids.get(s) {
            return Ok(k);
        }
        let k = u16::try_from(self.fields.len()).map_err(|_| {
            Box::new(
                Diagnostic::error(
                    format!("a function may use at most {} different field names", 1 << 16),
                    span,
                )
                .with_hint("split it into smaller functions, or index the map with strings: `m[\"name\"]`"),
            )
        })?;
        self.fields.push(Text::from(s));
        self.field_ids.insert(s.into(), k);
        Ok(k)
    }

    /// Points jump `at` to the next instruction. A fused compare-and-jump
    /// whose short offset cannot reach gets a trampoline here: it jumps to
    /// code that compares into a scratch register and jumps on.
    fn patch_here(&mut self, at: usize) -> LResult<()> {
        let target = self.here();
        let off = target as i64 - (at as i64 + 1);
        let fused = matches!(
            self.ops.get(at),
            Some(Op::JumpUnless { .. } | Op::JumpUnlessInt { .. })
        );
        if !fused || i16::try_from(off).is_ok() {
            return self.patch(at, target);
        }
        let (op, compare_span) = match (self.ops.get(at).copied(), self.spans.get(at).copied()) {
            (Some(op), Some(span)) => (op, span),
            _ => return Err(too_large()),
        };
        let scratch = self.max as Reg;
        self.max += 1;
        let compare = match op {
            Op::JumpUnless { op, a, b, .. } => Op::Binary {
                op,
                dst: scratch,
                a,
                b,
            },
            Op::JumpUnlessInt { op, a, imm, .. } => Op::BinaryInt {
                op,
                dst: scratch,
                a,
                imm,
            },
            _ => return Err(too_large()),
        };
        // Code falling through here goes over the trampoline.
        let over = self.emit(Op::Jump { off: 0 });
        let tramp = self.here();
        self.emit_at(compare, compare_span);
        let on_false = self.emit(Op::JumpIfFalse {
            cond: scratch,
            off: 0,
        });
        let back = self.emit(Op::Jump { off: 0 });
        if let Some(slot) = self.ops.get_mut(at) {
            *slot = Op::Jump { off: 0 };
        }
        self.patch(at, tramp)?;
        self.patch(back, at + 1)?;
        self.patch_here(over)?;
        self.patch_here(on_false)
    }

    /// Points jump `at` to instruction `target`.
    fn patch(&mut self, at: usize, target: usize) -> LResult<()> {
        let off = target as i64 - (at as i64 + 1);
        let op = self.ops.get(at).copied().ok_or_else(too_large)?;
        let off32 = i32::try_from(off).map_err(|_| too_large())?;
        let short = || i16::try_from(off).map_err(|_| too_large());
        let patched = match op {
            Op::Jump { .. } => Op::Jump { off: off32 },
            Op::Loop { .. } => Op::Loop { off: off32 },
            Op::JumpIfFalse { cond, .. } => Op::JumpIfFalse { cond, off: off32 },
            Op::JumpIfTrue { cond, .. } => Op::JumpIfTrue { cond, off: off32 },
            Op::ForPrep { base, .. } => Op::ForPrep { base, off: off32 },
            Op::ForLoop { base, .. } => Op::ForLoop { base, off: off32 },
            Op::IterNext { base, .. } => Op::IterNext { base, off: off32 },
            Op::TryBegin { var, .. } => Op::TryBegin { var, off: off32 },
            Op::JumpUnless { op, a, b, .. } => Op::JumpUnless {
                op,
                a,
                b,
                off: short()?,
            },
            Op::JumpUnlessInt { op, a, imm, .. } => Op::JumpUnlessInt {
                op,
                a,
                imm,
                off: short()?,
            },
            Op::ForLoopTo { base, var, .. } => Op::ForLoopTo {
                base,
                var,
                off: short()?,
            },
            _ => return Err(too_large()),
        };
        if let Some(slot) = self.ops.get_mut(at) {
            *slot = patched;
        }
        Ok(())
    }

    /// Stores the value in `src` into a variable.
    fn store(&mut self, place: Place, src: Reg, init: bool) -> LResult<()> {
        match place {
            Place::Local(slot) => {
                if slot as Reg != src {
                    self.emit(Op::Move {
                        dst: slot as Reg,
                        src,
                    });
                }
            }
            Place::Cell(slot) => {
                let cell = self.cell(slot)?;
                if init {
                    self.emit(Op::InitCell { cell, src });
                } else {
                    self.emit(Op::SetCell { cell, src });
                }
            }
            Place::Upval(up) => {
                let up = u16::try_from(up)
                    .map_err(|_| Diagnostic::error("too many captured variables", self.cur))?;
                self.emit(Op::SetUpval { up, src });
            }
            Place::Global(slot) => {
                self.emit(Op::SetGlobal { src, slot });
            }
        }
        Ok(())
    }

    /// The captures of a nested function, with cell slots turned into
    /// this frame's cell indices.
    fn captures(&mut self, caps: &[Capture]) -> LResult<Box<[Capture]>> {
        caps.iter()
            .map(|c| match *c {
                Capture::Cell(slot) => self.cell(slot).map(|c| Capture::Cell(c as u32)),
                Capture::Upval(i) => Ok(Capture::Upval(i)),
            })
            .collect()
    }
}
