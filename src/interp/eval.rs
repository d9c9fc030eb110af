//! Evaluating expressions and calling functions.

use std::cell::RefCell;
use std::rc::Rc;

use super::exec::list_index;
use super::{Flow, Interp, MAX_CALL_DEPTH};
use crate::ir::{Capture, ChainOp, Expr, Place};
use crate::source::Span;
use crate::value::error::{rt_err, RtError, RtResult};
use crate::value::Ctx;
use crate::value::{Closure, Key, Value};

impl Interp {
    #[inline]
    pub(crate) fn get(&self, place: Place, span: Span) -> RtResult<Value> {
        Ok(match place {
            Place::Local(slot) => self.stack[self.base + slot as usize].clone(),
            Place::Cell(slot) => match &self.stack[self.base + slot as usize] {
                Value::Cell(c) => c.borrow().clone(),
                other => other.clone(),
            },
            Place::Upval(i) => match self.closure.as_ref().and_then(|c| c.upvals.get(i as usize)) {
                Some(cell) => cell.borrow().clone(),
                None => Value::Nil,
            },
            Place::Global(slot) => match &self.globals[slot as usize] {
                Value::Undef => {
                    return rt_err("this name is used before its definition has run", span);
                }
                v => v.clone(),
            },
        })
    }

    /// The hot cases stay in this small function (a small stack frame for
    /// deep recursion); everything else is in [`Interp::eval_cold`].
    pub(crate) fn eval(&mut self, e: &Expr) -> RtResult<Value> {
        match e {
            Expr::Local(slot) => Ok(self.stack[self.base + *slot as usize].clone()),
            Expr::Const(v) => Ok(v.clone()),
            Expr::Get(place, span) => self.get(*place, *span),
            Expr::Global(slot, name, span) => match &self.globals[*slot as usize] {
                Value::Undef => Err(unset_global(name, *span)),
                v => Ok(v.clone()),
            },
            Expr::BinaryInt(op, a, y, span) => {
                let l = self.eval(a)?;
                if let Value::Int(x) = l {
                    if let Some(v) = crate::value::ops::int_fast(*op, x, *y) {
                        return Ok(v);
                    }
                }
                crate::value::ops::binary(*op, l, Value::Int(*y), *span)
            }
            Expr::Binary(op, a, b, span) => {
                let l = self.eval(a)?;
                let r = self.eval(b)?;
                if let (Value::Int(x), Value::Int(y)) = (&l, &r) {
                    if let Some(v) = crate::value::ops::int_fast(*op, *x, *y) {
                        return Ok(v);
                    }
                }
                crate::value::ops::binary(*op, l, r, *span)
            }
            Expr::Call(f, args, span) => {
                let fv = self.eval(f)?;
                self.call_with(fv, args, *span)
            }
            Expr::CallGlobal(slot, args, span) => {
                let fv = self.globals[*slot as usize].clone();
                self.call_with(fv, args, *span)
            }
            _ => self.eval_cold(e),
        }
    }

    #[inline(never)]
    fn eval_cold(&mut self, e: &Expr) -> RtResult<Value> {
        match e {
            Expr::Local(_)
            | Expr::Const(_)
            | Expr::Get(..)
            | Expr::Global(..)
            | Expr::BinaryInt(..)
            | Expr::Binary(..)
            | Expr::Call(..)
            | Expr::CallGlobal(..) => self.eval(e),
            Expr::List(items) => {
                let mut out = Vec::with_capacity(items.len());
                for x in items {
                    out.push(self.eval(x)?);
                }
                Ok(Value::list(out))
            }
            Expr::Map(kvs, span) => {
                let mut m = crate::value::MapData::with_capacity_and_hasher(kvs.len(), Default::default());
                for (k, v) in kvs {
                    let kv = self.eval(k)?;
                    let Some(key) = Key::from_value(&kv) else {
                        return rt_err(
                            format!(
                                "a map key must be a string, an int or a bool, not {}",
                                kv.type_name()
                            ),
                            *span,
                        );
                    };
                    let vv = self.eval(v)?;
                    m.insert(key, vv);
                }
                Ok(Value::map_data(m))
            }
            Expr::Neg(x, span) => {
                let v = self.eval(x)?;
                crate::value::ops::neg(v, *span)
            }
            Expr::Not(x) => Ok(Value::Bool(!self.eval(x)?.truthy())),
            Expr::And(a, b) => {
                let l = self.eval(a)?;
                if !l.truthy() {
                    return Ok(l);
                }
                self.eval(b)
            }
            Expr::Or(a, b) => {
                let l = self.eval(a)?;
                if l.truthy() {
                    return Ok(l);
                }
                self.eval(b)
            }
            Expr::Chain(first, rest) => self.chain(first, rest),
            Expr::CallNative(def, args, span, _) => {
                let mut vals = Vec::with_capacity(args.len());
                for a in args {
                    vals.push(self.eval(a)?);
                }
                (def.func)(&mut Ctx::new(self, *span, &[]), &vals, *span)
            }
            Expr::Index(a, i, span) => {
                let o = self.eval(a)?;
                let i = self.eval(i)?;
                index(&o, &i, *span)
            }
            Expr::Field(obj, name, span) => {
                let o = self.eval(obj)?;
                match &o {
                    Value::Map(m) => match m.borrow().get(&Key::Str(name.clone())) {
                        Some(v) => Ok(v.clone()),
                        None => Err(Box::new(
                            RtError::new(format!("the map has no field `{name}`"), *span)
                                .with_hint(format!("check with `has(m, \"{name}\")` first")),
                        )),
                    },
                    other => rt_err(
                        format!(
                            "cannot read field `{name}` of {}: only maps have fields",
                            other.a_type_name()
                        ),
                        *span,
                    ),
                }
            }
            Expr::Closure(proto, captures) => {
                let mut upvals = Vec::with_capacity(captures.len());
                for c in captures {
                    let cell = match c {
                        Capture::Cell(slot) => {
                            let at = self.base + *slot as usize;
                            match &self.stack[at] {
                                Value::Cell(cell) => cell.clone(),
                                other => {
                                    // Box it now; later reads go through the cell.
                                    let cell = Rc::new(RefCell::new(other.clone()));
                                    self.stack[at] = Value::Cell(cell.clone());
                                    cell
                                }
                            }
                        }
                        Capture::Upval(i) => {
                            match self.closure.as_ref().and_then(|c| c.upvals.get(*i as usize)) {
                                Some(cell) => cell.clone(),
                                None => Rc::new(RefCell::new(Value::Nil)),
                            }
                        }
                    };
                    upvals.push(cell);
                }
                Ok(Value::Func(Rc::new(Closure {
                    proto: proto.clone(),
                    upvals: upvals.into_boxed_slice(),
                    func: u32::MAX,
                })))
            }
        }
    }

    /// A long operator chain, left to right in a loop (see [`Expr::Chain`]).
    fn chain(&mut self, first: &Expr, rest: &[(ChainOp, Expr)]) -> RtResult<Value> {
        let mut acc = self.eval(first)?;
        for (op, x) in rest {
            acc = match op {
                ChainOp::And if !acc.truthy() => acc,
                ChainOp::Or if acc.truthy() => acc,
                ChainOp::And | ChainOp::Or => self.eval(x)?,
                ChainOp::Binary(op, span) => {
                    let r = self.eval(x)?;
                    if let (Value::Int(a), Value::Int(b)) = (&acc, &r) {
                        if let Some(v) = crate::value::ops::int_fast(*op, *a, *b) {
                            acc = v;
                            continue;
                        }
                    }
                    crate::value::ops::binary(*op, acc, r, *span)?
                }
            };
        }
        Ok(acc)
    }

    /// Calls `f` with the `n` arguments on top of the stack at `base`.
    /// Evaluates the arguments onto the stack and calls `f`.
    #[inline]
    fn call_with(&mut self, f: Value, args: &[Expr], span: Span) -> RtResult<Value> {
        let base = self.stack.len();
        for a in args {
            match self.eval(a) {
                Ok(v) => self.stack.push(v),
                Err(e) => {
                    self.stack.truncate(base);
                    return Err(e);
                }
            }
        }
        self.call_at(f, base, args.len(), span)
    }

    /// The truth of a condition; comparisons of ints skip making a bool.
    #[inline]
    pub(crate) fn truth(&mut self, e: &Expr) -> RtResult<bool> {
        match e {
            Expr::BinaryInt(op, a, y, span) if op.is_comparison() => {
                let l = self.eval(a)?;
                if let Value::Int(x) = l {
                    return Ok(op.compare(x.cmp(y)));
                }
                Ok(crate::value::ops::binary(*op, l, Value::Int(*y), *span)?.truthy())
            }
            Expr::Binary(op, a, b, span) if op.is_comparison() => {
                let l = self.eval(a)?;
                let r = self.eval(b)?;
                if let (Value::Int(x), Value::Int(y)) = (&l, &r) {
                    return Ok(op.compare(x.cmp(y)));
                }
                Ok(crate::value::ops::binary(*op, l, r, *span)?.truthy())
            }
            _ => Ok(self.eval(e)?.truthy()),
        }
    }

    pub(crate) fn call_at(&mut self, f: Value, base: usize, n: usize, span: Span) -> RtResult<Value> {
        match &f {
            Value::Func(closure) => {
                let proto = &closure.proto;
                if n != proto.arity as usize {
                    self.stack.truncate(base);
                    let s = if proto.arity == 1 { "" } else { "s" };
                    let were = if n == 1 { "was" } else { "were" };
                    return rt_err(
                        format!(
                            "`{}` takes {} argument{s}, but {n} {were} given",
                            proto.name, proto.arity
                        ),
                        span,
                    );
                }
                if self.depth >= MAX_CALL_DEPTH {
                    self.stack.truncate(base);
                    return Err(Box::new(
                        RtError::new(
                            format!("calls are nested too deeply (more than {MAX_CALL_DEPTH})"),
                            span,
                        )
                        .with_hint("is a recursion missing its base case?"),
                    ));
                }
                self.stack.resize(base + proto.nslots as usize, Value::Nil);
                for &slot in &proto.boxed_params {
                    let at = base + slot as usize;
                    let v = std::mem::take(&mut self.stack[at]);
                    self.stack[at] = Interp::new_cell(v);
                }
                let saved_base = self.base;
                let saved_closure = self.closure.replace(closure.clone());
                self.base = base;
                self.depth += 1;
                let r = self.exec_block(&closure.proto.body);
                self.depth -= 1;
                self.base = saved_base;
                self.closure = saved_closure;
                self.stack.truncate(base);
                self.check_interrupt(span)?;
                match r {
                    Ok(Flow::Return(v)) => Ok(v),
                    Ok(_) => Ok(Value::Nil),
                    Err(mut e) => {
                        e.push_frame(&format!("`{}`", closure.proto.name), span);
                        Err(e)
                    }
                }
            }
            Value::Native(def) => {
                if !def.takes(n) {
                    self.stack.truncate(base);
                    return rt_err(
                        format!(
                            "`{}` got {n} argument{}, which it does not take",
                            def.name,
                            if n == 1 { "" } else { "s" }
                        ),
                        span,
                    );
                }
                let args: Vec<Value> = self.stack.drain(base..).collect();
                (def.func)(&mut Ctx::new(self, span, &[]), &args, span)
            }
            other => {
                self.stack.truncate(base);
                rt_err(
                    format!("cannot call {}: it is not a function", other.a_type_name()),
                    span,
                )
            }
        }
    }
}

/// `a[i]` on lists, maps and strings.
pub(crate) fn index(o: &Value, i: &Value, span: Span) -> RtResult<Value> {
    match o {
        Value::List(l) => {
            let l = l.borrow();
            let idx = list_index(i, l.len(), "list", span)?;
            Ok(l[idx].clone())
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

/// The error for reading a global whose `let` (or `const`) has not run yet.
#[cold]
#[inline(never)]
fn unset_global(name: &str, span: Span) -> Box<RtError> {
    Box::new(
        RtError::new(format!("`{name}` is used before its definition has run"), span).with_hint(format!(
            "the `let` (or `const`) of `{name}` must run before this is reached"
        )),
    )
}
