//! The dispatch loop.
//!
//! One `match` per instruction over the current frame's registers. The
//! loop keeps the running code, the instruction index and the register
//! base in locals, and reloads them from the top frame whenever a call,
//! a return or a caught error changes frames. The common int cases of
//! arithmetic and comparisons are handled inline; everything else goes to
//! the value operations of [`crate::value::ops`].

use std::rc::Rc;

use crate::ast::BinOp;
use crate::host::Host;
use crate::value::error::{rt_err, RtError, RtResult, Yield};
use crate::value::ops::{self, int_fast};
use crate::value::{Key, Value};

use super::code::Code;
use super::frame::Handler;
use super::op::{Op, NO_REG};
use super::{Exec, Vm};

impl Vm {
    /// Runs until the frame on top of the stack when called (a frame
    /// marked `stop`) returns; its value, `None` for a chunk without one.
    /// Calls and returns switch the running code in place: this loop is
    /// the only Rust frame, whatever the depth of rsx calls.
    pub(super) fn execute(&mut self, host: &mut Host, entry: usize) -> RtResult<Exec> {
        let Some(top) = self.frames.last() else {
            return Ok(Exec::Done(None));
        };
        let (mut code_rc, mut pc, mut base) = (top.code.clone(), top.pc as usize, top.base as usize);
        {
            macro_rules! reload {
                () => {{
                    match self.frames.last() {
                        Some(f) => {
                            let next = f.code.clone();
                            pc = f.pc as usize;
                            base = f.base as usize;
                            code_rc = next;
                        }
                        None => return Ok(Exec::Done(None)),
                    }
                    continue;
                }};
            }
            macro_rules! save {
                () => {
                    if let Some(f) = self.frames.last_mut() {
                        f.pc = pc as u32;
                    }
                };
            }
            macro_rules! throw {
                ($e:expr) => {{
                    let e: Box<RtError> = $e;
                    save!();
                    match self.throw(host, e, entry) {
                        Ok(()) => reload!(),
                        Err(e) => return Err(e),
                    }
                }};
            }
            macro_rules! tri {
                ($e:expr) => {
                    match $e {
                        Ok(v) => v,
                        Err(e) => throw!(e),
                    }
                };
            }
            // Suspends the program at the instruction just run (it runs
            // again on resumption).
            macro_rules! pause {
                () => {{
                    pc -= 1;
                    save!();
                    self.paused_entry = Some(entry);
                    return Ok(Exec::Paused);
                }};
            }
            // The result of a native call that writes `dst`: a value, an
            // error, or a yield (run what it asked for, or suspend, and
            // call it again afterwards).
            macro_rules! native {
                ($result:expr, $dst:expr) => {{
                    match $result {
                        Ok(v) => set!($dst, v),
                        Err(e) => match e.yielded() {
                            Some(Yield::Again) => {
                                pc -= 1;
                                save!();
                                let at = base + code_rc.nregs as usize;
                                let span = code_rc.span_at(pc);
                                tri!(self.start_action(host, at, $dst, span));
                                reload!();
                            }
                            Some(Yield::Pause) => pause!(),
                            None => throw!(e),
                        },
                    }
                }};
            }
            macro_rules! set {
                ($r:expr, $v:expr) => {{
                    let v = $v;
                    Value::put(&mut self.stack[base + $r as usize], v)
                }};
            }
            macro_rules! r {
                ($r:expr) => {
                    self.stack[base + $r as usize]
                };
            }
            macro_rules! span {
                () => {
                    code_rc.span_at(pc - 1)
                };
            }
            macro_rules! jump {
                ($off:expr) => {
                    pc = (pc as i64 + $off as i64) as usize
                };
            }
            macro_rules! tick {
                () => {{
                    if let Err(e) = super::step::step(host, span!()) {
                        throw!(e);
                    }
                }};
            }

            loop {
                let fast = super::fast::run(self, &mut host.budget, &mut code_rc, &mut pc, &mut base);
                // The fast path may have switched frames.
                let code: &Code = &code_rc;
                let ops = &*code.ops;
                // The frame's registers are always on the stack, and the
                // verifier checked that every operand is one of them: the
                // indexing below cannot fail.
                let end = base + code.nregs as usize;
                if self.stack.len() < end {
                    self.stack.resize(end, Value::Nil);
                }
                if let super::fast::Exit::Check(at) = fast {
                    if let Err(e) = super::step::check_step(host, code.span_at(at)) {
                        throw!(e);
                    }
                    continue;
                }
                let Some(&op) = ops.get(pc) else {
                    throw!(Box::new(RtError::new(
                        "internal error: ran past the end of the code",
                        code.span
                    )));
                };
                pc += 1;
                match op {
                    Op::Move { dst, src } => {
                        let v = r!(src).clone();
                        set!(dst, v);
                    }
                    Op::Nil { dst } => r!(dst) = Value::Nil,
                    Op::Bool { dst, value } => r!(dst) = Value::Bool(value),
                    Op::Int { dst, value } => r!(dst) = Value::Int(value as i64),
                    Op::Const { dst, k } => {
                        let v = code.consts.get(k as usize).cloned().unwrap_or_default();
                        set!(dst, v);
                    }
                    // A global whose `let` has not run yet (read by a hoisted
                    // function) is nil, as a block's variable is.
                    Op::GetGlobal { dst, slot } => {
                        let v = match self.globals.get(slot as usize) {
                            Some(Some(v)) => v.clone(),
                            _ => Value::Nil,
                        };
                        set!(dst, v);
                    }
                    Op::SetGlobal { src, slot } => {
                        let v = r!(src).clone();
                        match self.globals.get_mut(slot as usize) {
                            Some(Some(g)) => Value::put(g, v),
                            Some(g) => *g = Some(v),
                            None => {}
                        }
                    }
                    Op::GetCell { dst, cell } => {
                        let at = self.cell_base() + cell as usize;
                        let v = match self.cells.get(at) {
                            Some(Some(c)) => c.borrow().clone(),
                            _ => Value::Nil,
                        };
                        set!(dst, v);
                    }
                    Op::SetCell { cell, src } => {
                        let v = r!(src).clone();
                        let at = self.cell_base() + cell as usize;
                        if let Some(slot) = self.cells.get_mut(at) {
                            match slot {
                                Some(c) => *c.borrow_mut() = v,
                                None => *slot = Some(Rc::new(std::cell::RefCell::new(v))),
                            }
                        }
                    }
                    Op::InitCell { cell, src } => {
                        let v = r!(src).clone();
                        let at = self.cell_base() + cell as usize;
                        if let Some(slot) = self.cells.get_mut(at) {
                            *slot = Some(Rc::new(std::cell::RefCell::new(v)));
                        }
                    }
                    Op::GetUpval { dst, up } => {
                        let v = self
                            .frames
                            .last()
                            .and_then(|f| f.closure.as_ref())
                            .and_then(|c| c.upvals.get(up as usize))
                            .map(|c| c.borrow().clone())
                            .unwrap_or_default();
                        set!(dst, v);
                    }
                    Op::SetUpval { up, src } => {
                        let v = r!(src).clone();
                        if let Some(c) = self
                            .frames
                            .last()
                            .and_then(|f| f.closure.as_ref())
                            .and_then(|c| c.upvals.get(up as usize))
                        {
                            *c.borrow_mut() = v;
                        }
                    }

                    Op::Add { dst, a, b } => {
                        if let (Value::Int(x), Value::Int(y)) = (&r!(a), &r!(b)) {
                            if let Some(s) = x.checked_add(*y) {
                                set!(dst, Value::Int(s));
                                continue;
                            }
                        }
                        let v = tri!(ops::binary(BinOp::Add, r!(a).clone(), r!(b).clone(), span!()));
                        set!(dst, v);
                    }
                    Op::Sub { dst, a, b } => {
                        if let (Value::Int(x), Value::Int(y)) = (&r!(a), &r!(b)) {
                            if let Some(s) = x.checked_sub(*y) {
                                set!(dst, Value::Int(s));
                                continue;
                            }
                        }
                        let v = tri!(ops::binary(BinOp::Sub, r!(a).clone(), r!(b).clone(), span!()));
                        set!(dst, v);
                    }
                    Op::AddInt { dst, a, imm } => {
                        if let Value::Int(x) = r!(a) {
                            if let Some(s) = x.checked_add(imm as i64) {
                                set!(dst, Value::Int(s));
                                continue;
                            }
                        }
                        let v = tri!(ops::binary(
                            BinOp::Add,
                            r!(a).clone(),
                            Value::Int(imm as i64),
                            span!()
                        ));
                        set!(dst, v);
                    }
                    Op::Binary { op, dst, a, b } => {
                        if let (Value::Int(x), Value::Int(y)) = (&r!(a), &r!(b)) {
                            if let Some(v) = int_fast(op, *x, *y) {
                                set!(dst, v.into());
                                continue;
                            }
                        }
                        let v = tri!(ops::binary(op, r!(a).clone(), r!(b).clone(), span!()));
                        set!(dst, v);
                    }
                    Op::BinaryInt { op, dst, a, imm } => {
                        if let Value::Int(x) = r!(a) {
                            if let Some(v) = int_fast(op, x, imm as i64) {
                                set!(dst, v.into());
                                continue;
                            }
                        }
                        let v = tri!(ops::binary(op, r!(a).clone(), Value::Int(imm as i64), span!()));
                        set!(dst, v);
                    }
                    Op::Neg { dst, src } => {
                        let v = tri!(ops::neg(r!(src).clone(), span!()));
                        set!(dst, v);
                    }
                    Op::Not { dst, src } => {
                        let v = !r!(src).truthy();
                        set!(dst, Value::Bool(v));
                    }

                    Op::Jump { off } => jump!(off),
                    Op::Loop { off } => {
                        tick!();
                        jump!(off);
                    }
                    Op::JumpIfFalse { cond, off } => {
                        if !r!(cond).truthy() {
                            jump!(off);
                        }
                    }
                    Op::JumpIfTrue { cond, off } => {
                        if r!(cond).truthy() {
                            jump!(off);
                        }
                    }
                    Op::JumpUnless { op, a, b, off } => {
                        let holds = match (&r!(a), &r!(b)) {
                            (Value::Int(x), Value::Int(y)) => op.compare(x.cmp(y)),
                            (x, y) => tri!(ops::binary(op, x.clone(), y.clone(), span!())).truthy(),
                        };
                        if !holds {
                            jump!(off);
                        }
                    }
                    Op::JumpUnlessInt { op, a, imm, off } => {
                        let holds = match &r!(a) {
                            Value::Int(x) => op.compare(x.cmp(&(imm as i64))),
                            x => tri!(ops::binary(op, x.clone(), Value::Int(imm as i64), span!())).truthy(),
                        };
                        if !holds {
                            jump!(off);
                        }
                    }

                    Op::ForPrep { base: b, off } => {
                        let b = base + b as usize;
                        match tri!(for_prep(&mut self.stack[b..b + 5], span!())) {
                            true => {}
                            false => jump!(off),
                        }
                    }
                    Op::ForLoop { base: b, off } => {
                        let b = base + b as usize;
                        if let Some(v) = for_step(&mut self.stack[b..b + 4]) {
                            Value::put(&mut self.stack[b + 4], v);
                            tick!();
                            jump!(off);
                        }
                    }
                    Op::ForLoopTo { base: b, var, off } => {
                        let b = base + b as usize;
                        if let Some(v) = for_step(&mut self.stack[b..b + 4]) {
                            set!(var, v);
                            tick!();
                            jump!(off);
                        }
                    }
                    Op::IterPrep { base: b, src } => {
                        let items = tri!(snapshot(&r!(src), span!()));
                        set!(b, Value::list(items));
                        set!(b + 1, Value::Int(0));
                    }
                    Op::IterNext { base: b, off } => {
                        let (Value::List(items), Value::Int(i)) = (&r!(b), &r!(b + 1)) else {
                            continue;
                        };
                        let i = *i;
                        let next = items.borrow().get(i as usize).cloned();
                        if let Some(v) = next {
                            set!(b + 1, Value::Int(i + 1));
                            set!(b + 2, v);
                            tick!();
                            jump!(off);
                        }
                    }

                    Op::Call { argc, base: b, dst } => {
                        let callee = callee_of(&r!(b));
                        save!();
                        let start = base + b as usize + 1;
                        match callee {
                            Callee::Func(func, closure) => {
                                tri!(self.enter(func, closure, start, argc as usize, dst, span!()));
                                tick!();
                                reload!();
                            }
                            Callee::Native(def) => {
                                let span = span!();
                                let v = self.call_native(
                                    host,
                                    def,
                                    start,
                                    argc as usize,
                                    span,
                                    code.args_at(pc - 1),
                                );
                                native!(v, dst);
                            }
                            Callee::Not(other) => throw!(not_callable(&other, span!())),
                        }
                    }
                    Op::CallGlobal {
                        argc,
                        slot,
                        base: b,
                        dst,
                    } => {
                        let callee = match self.globals.get(slot as usize) {
                            Some(Some(v)) => callee_of(v),
                            _ => Callee::Not(Value::Nil),
                        };
                        save!();
                        let start = base + b as usize + 1;
                        match callee {
                            Callee::Func(func, closure) => {
                                tri!(self.enter(func, closure, start, argc as usize, dst, span!()));
                                tick!();
                                reload!();
                            }
                            Callee::Native(def) => {
                                let span = span!();
                                let v = self.call_native(host, def, start, argc as usize, span, &[]);
                                native!(v, dst);
                            }
                            Callee::Not(other) => throw!(not_callable(&other, span!())),
                        }
                    }
                    Op::CallNative {
                        argc,
                        nat,
                        base: b,
                        dst,
                    } => {
                        let Some(&def) = self.natives.get(nat as usize) else {
                            throw!(Box::new(RtError::new("internal error: unknown builtin", span!())));
                        };
                        save!();
                        let span = span!();
                        let v = self.call_native(
                            host,
                            def,
                            base + b as usize,
                            argc as usize,
                            span,
                            code.args_at(pc - 1),
                        );
                        native!(v, dst);
                    }
                    Op::CallList { base: b, dst } => {
                        let callee = r!(b).clone();
                        let args = match &r!(b + 1) {
                            Value::List(l) => l.borrow().clone(),
                            _ => Vec::new(),
                        };
                        save!();
                        // The arguments go above this frame's registers.
                        let start = base + code.nregs as usize;
                        self.stack.truncate(start);
                        let n = args.len();
                        self.stack.extend(args);
                        match &callee {
                            Value::Func(c) => {
                                let closure = (!c.upvals.is_empty()).then(|| c.clone());
                                tri!(self.enter(c.func, closure, start, n, dst, span!()));
                                tick!();
                                reload!();
                            }
                            Value::Native(def) => {
                                let span = span!();
                                let v = self.call_native(host, def, start, n, span, &[]);
                                self.stack.truncate(start);
                                native!(v, dst);
                            }
                            other => {
                                self.stack.truncate(start);
                                throw!(not_callable(other, span!()))
                            }
                        }
                    }
                    Op::CallIfFunc { reg } => {
                        let callee = r!(reg).clone();
                        save!();
                        let start = base + code.nregs as usize;
                        match &callee {
                            Value::Func(c) => {
                                let closure = (!c.upvals.is_empty()).then(|| c.clone());
                                tri!(self.enter(c.func, closure, start, 0, reg, span!()));
                                tick!();
                                reload!();
                            }
                            Value::Native(def) => {
                                let span = span!();
                                let v = self.call_native(host, def, start, 0, span, &[]);
                                native!(v, reg);
                            }
                            _ => {}
                        }
                    }
                    Op::Return { src } => {
                        let v = std::mem::take(&mut r!(src));
                        save!();
                        match self.leave(host, Some(v)) {
                            Ok(Some(done)) => return Ok(Exec::Done(done)),
                            Ok(None) => reload!(),
                            Err(e) => throw!(e),
                        }
                    }
                    Op::ReturnNil => {
                        save!();
                        match self.leave(host, None) {
                            Ok(Some(done)) => return Ok(Exec::Done(done)),
                            Ok(None) => reload!(),
                            Err(e) => throw!(e),
                        }
                    }

                    Op::List { dst, start, n } => {
                        let s = base + start as usize;
                        let items: Vec<Value> = self.stack[s..s + n as usize]
                            .iter_mut()
                            .map(std::mem::take)
                            .collect();
                        set!(dst, Value::list(items));
                    }
                    Op::Map { dst, start, n } => {
                        let s = base + start as usize;
                        let m = tri!(build_map(&mut self.stack[s..s + 2 * n as usize], span!()));
                        set!(dst, Value::map_data(m));
                    }
                    Op::Extend { dst, start, n } => {
                        let s = base + start as usize;
                        match &r!(dst).clone() {
                            Value::List(l) => {
                                let mut l = l.borrow_mut();
                                l.extend(self.stack[s..s + n as usize].iter_mut().map(std::mem::take));
                            }
                            Value::Map(m) => {
                                let more = tri!(build_map(&mut self.stack[s..s + 2 * n as usize], span!()));
                                m.borrow_mut().extend(more);
                            }
                            _ => {}
                        }
                    }
                    Op::Index { dst, obj, idx } => {
                        let v = tri!(index(&r!(obj), &r!(idx), span!()));
                        set!(dst, v);
                    }
                    Op::SetIndex { obj, idx, src } => {
                        let v = r!(src).clone();
                        let i = r!(idx).clone();
                        tri!(set_index(&r!(obj), i, v, span!()));
                    }
                    Op::Field { dst, obj, k } => {
                        let name = code.fields.get(k as usize).cloned().unwrap_or_default();
                        let v = tri!(field(&r!(obj), &name, span!()));
                        set!(dst, v);
                    }
                    Op::SetField { obj, k, src } => {
                        let name = code.fields.get(k as usize).cloned().unwrap_or_default();
                        let v = r!(src).clone();
                        match &r!(obj) {
                            Value::Map(m) => {
                                m.borrow_mut().insert(Key::Str(name), v);
                            }
                            other => throw!(Box::new(RtError::new(
                                format!(
                                    "cannot set field `{name}` on {}: only maps have fields",
                                    other.a_type_name()
                                ),
                                span!(),
                            ))),
                        }
                    }
                    Op::Closure { dst, idx } => {
                        let v = self.make_closure(code, idx);
                        set!(dst, v);
                    }

                    Op::Robot { idx, base: b } => {
                        save!();
                        match self.robot_op(host, code, idx, base + b as usize) {
                            Ok(()) => {}
                            Err(e) if e.yielded() == Some(Yield::Pause) => pause!(),
                            Err(e) => throw!(e),
                        }
                    }
                    Op::Macro { count, id } => {
                        let times = if count == NO_REG {
                            1
                        } else {
                            tri!(repeat_count(&r!(count), span!()))
                        };
                        save!();
                        let at = base + code.nregs as usize;
                        if tri!(self.begin_macro(host, id, times, span!(), at, false)) {
                            reload!();
                        }
                    }
                    Op::InitModule { id } => {
                        save!();
                        let at = base + code.nregs as usize;
                        if self.begin_module(id, at) {
                            reload!();
                        }
                    }

                    Op::TryBegin { var, off } => {
                        let target = (pc as i64 + off as i64) as usize;
                        self.handlers.push(Handler {
                            frame: self.frames.len() - 1,
                            pc: target,
                            var,
                        });
                    }
                    Op::TryEnd => {
                        self.handlers.pop();
                    }
                }
            }
        }
    }

    #[inline]
    fn cell_base(&self) -> usize {
        self.frames.last().map(|f| f.cell_base as usize).unwrap_or(0)
    }
}

/// What a call instruction calls.
enum Callee {
    /// A function, with its closure when it has upvalues.
    Func(u32, Option<Rc<crate::value::Closure>>),
    Native(&'static crate::value::NativeDef),
    Not(Value),
}

#[inline]
fn callee_of(v: &Value) -> Callee {
    match v {
        Value::Func(c) => Callee::Func(c.func, (!c.upvals.is_empty()).then(|| c.clone())),
        Value::Native(def) => Callee::Native(def),
        other => Callee::Not(other.clone()),
    }
}

#[cold]
fn not_callable(v: &Value, span: crate::source::Span) -> Box<RtError> {
    Box::new(RtError::new(
        format!("cannot call {}: it is not a function", v.a_type_name()),
        span,
    ))
}

/// A macro's repeat count: an int, or a float rounded.
fn repeat_count(v: &Value, span: crate::source::Span) -> RtResult<i64> {
    match v {
        Value::Int(n) => Ok(*n),
        Value::Float(x) if x.is_finite() => Ok(x.round() as i64),
        other => rt_err(
            format!(
                "a macro's repeat count must be a number, not {}",
                other.type_name()
            ),
            span,
        ),
    }
}

/// Sets up a numeric `for` in `r` (counter, limit, step, start, value):
/// false when the loop runs no times.
fn for_prep(r: &mut [Value], span: crate::source::Span) -> RtResult<bool> {
    let (from, to, step) = (r[0].clone(), r[1].clone(), r[2].clone());
    match (&from, &to, &step) {
        (Value::Int(a), Value::Int(b), Value::Int(st)) => {
            if *st == 0 {
                return rt_err("`for` step is 0: the loop would never end", span);
            }
            if (*st > 0 && a > b) || (*st < 0 && a < b) {
                return Ok(false);
            }
            r[4] = Value::Int(*a);
            Ok(true)
        }
        _ => {
            let num = |v: &Value| match v {
                Value::Int(n) => Some(*n as f64),
                Value::Float(x) => Some(*x),
                _ => None,
            };
            let (Some(a), Some(b), Some(st)) = (num(&from), num(&to), num(&step)) else {
                return rt_err(crate::value::ops::for_range_error(&from, &to, &step), span);
            };
            if st == 0.0 || !st.is_finite() {
                return rt_err("`for` step must be a non-zero number", span);
            }
            if a.is_nan() || b.is_nan() {
                let part = if a.is_nan() { "start" } else { "end" };
                return rt_err(
                    format!("`for` {part} value is nan: the loop could never end"),
                    span,
                );
            }
            if (st > 0.0 && a > b) || (st < 0.0 && a < b) {
                return Ok(false);
            }
            if let Some(why) = crate::value::ops::for_float_error(a, b, st) {
                return rt_err(why, span);
            }
            // Float mode: the counter counts steps, the value is
            // start + k * step (no drift from repeated addition).
            r[0] = Value::Float(0.0);
            r[1] = Value::Float(b);
            r[2] = Value::Float(st);
            r[3] = Value::Float(a);
            r[4] = Value::Float(a);
            Ok(true)
        }
    }
}

/// Steps a numeric `for`: the next value, or `None` when it is done.
#[inline]
fn for_step(r: &mut [Value]) -> Option<Value> {
    match (&r[0], &r[1], &r[2]) {
        (Value::Int(i), Value::Int(end), Value::Int(st)) => {
            let next = i.checked_add(*st)?;
            if (*st > 0 && next > *end) || (*st < 0 && next < *end) {
                return None;
            }
            Value::put(&mut r[0], Value::Int(next));
            Some(Value::Int(next))
        }
        (Value::Float(k), Value::Float(end), Value::Float(st)) => {
            let (k, end, st) = (*k + 1.0, *end, *st);
            let a = match r[3] {
                Value::Float(a) => a,
                _ => return None,
            };
            let x = a + k * st;
            if (st > 0.0 && x > end) || (st < 0.0 && x < end) {
                return None;
            }
            r[0] = Value::Float(k);
            Some(Value::Float(x))
        }
        _ => None,
    }
}

/// The items `for x in v` walks: a snapshot, so the body may change `v`.
fn snapshot(v: &Value, span: crate::source::Span) -> RtResult<Vec<Value>> {
    Ok(match v {
        Value::List(l) => l.borrow().clone(),
        Value::Map(m) => m.borrow().keys().map(|k| k.to_value()).collect(),
        Value::Str(s) => {
            crate::limits::check_items(s.len(), 64, "list of characters", span)?;
            s.chars()
                .map(|c| Value::str(c.encode_utf8(&mut [0; 4])))
                .collect()
        }
        other => {
            return rt_err(
                format!(
                    "cannot loop over {}: `for ... in` takes a list, a map or a string",
                    other.a_type_name()
                ),
                span,
            )
        }
    })
}

/// A map from key/value pairs in consecutive registers.
fn build_map(regs: &mut [Value], span: crate::source::Span) -> RtResult<crate::value::MapData> {
    let mut m = crate::value::MapData::with_capacity_and_hasher(regs.len() / 2, Default::default());
    for pair in regs.chunks_mut(2) {
        let [k, v] = pair else { continue };
        let Some(key) = Key::from_value(k) else {
            return rt_err(
                format!(
                    "a map key must be a string, an int or a bool, not {}",
                    k.type_name()
                ),
                span,
            );
        };
        m.insert(key, std::mem::take(v));
    }
    Ok(m)
}

/// `a[i]` on lists, maps and strings.
pub(crate) fn index(o: &Value, i: &Value, span: crate::source::Span) -> RtResult<Value> {
    match o {
        Value::List(l) => {
            let l = l.borrow();
            let idx = list_index(i, l.len(), "list", span)?;
            Ok(l.get(idx).cloned().unwrap_or_default())
        }
        Value::Map(m) => {
            let Some(k) = Key::from_value(i) else {
                return rt_err(
                    format!(
                        "a map key must be a string, an int or a bool, not {}",
                        i.type_name()
                    ),
                    span,
                );
            };
            match m.borrow().get(&k) {
                Some(v) => Ok(v.clone()),
                None => Err(Box::new(
                    RtError::new(format!("key {} is not in the map", k.to_value().repr()), span)
                        .with_hint("check with `has(m, k)` first"),
                )),
            }
        }
        Value::Str(s) => {
            let n = s.chars().count();
            let idx = list_index(i, n, "string", span)?;
            let c = s.chars().nth(idx).unwrap_or(' ');
            Ok(Value::str(c.encode_utf8(&mut [0; 4])))
        }
        other => rt_err(format!("cannot index into {}", other.a_type_name()), span),
    }
}

fn set_index(o: &Value, i: Value, v: Value, span: crate::source::Span) -> RtResult<()> {
    match o {
        Value::List(l) => {
            let mut l = l.borrow_mut();
            let idx = list_index(&i, l.len(), "list", span)?;
            if let Some(slot) = l.get_mut(idx) {
                *slot = v;
            }
            Ok(())
        }
        Value::Map(m) => {
            let Some(k) = Key::from_value(&i) else {
                return rt_err(
                    format!(
                        "a map key must be a string, an int or a bool, not {}",
                        i.type_name()
                    ),
                    span,
                );
            };
            crate::limits::check_grow(m.borrow().len(), "map", span)?;
            m.borrow_mut().insert(k, v);
            Ok(())
        }
        Value::Str(_) => rt_err("strings cannot be changed in place", span),
        other => rt_err(format!("cannot index into {}", other.a_type_name()), span),
    }
}

fn field(o: &Value, name: &crate::value::Text, span: crate::source::Span) -> RtResult<Value> {
    match o {
        Value::Map(m) => match m.borrow().get(&Key::Str(name.clone())) {
            Some(v) => Ok(v.clone()),
            None => Err(Box::new(
                RtError::new(format!("the map has no field `{name}`"), span)
                    .with_hint(format!("check with `has(m, \"{name}\")` first")),
            )),
        },
        other => rt_err(
            format!(
                "cannot read field `{name}` of {}: only maps have fields",
                other.a_type_name()
            ),
            span,
        ),
    }
}

/// An index into a list or string (`what`; negative counts from the end)
/// checked against `len`.
pub(crate) fn list_index(i: &Value, len: usize, what: &str, span: crate::source::Span) -> RtResult<usize> {
    let Value::Int(n) = i else {
        return rt_err(
            format!("a {what} index must be an int, not {}", i.type_name()),
            span,
        );
    };
    let n = *n;
    let idx = if n < 0 {
        (len as i64).checked_add(n)
    } else {
        Some(n)
    };
    match idx {
        Some(k) if k >= 0 && (k as usize) < len => Ok(k as usize),
        _ => Err(Box::new(
            RtError::new(
                format!("index {n} is out of range for a {what} of length {len}"),
                span,
            )
            .with_hint(format!("{what}s are indexed from 0; -1 is the last item")),
        )),
    }
}
