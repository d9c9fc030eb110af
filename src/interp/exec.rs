//! Executing statements.

use super::{Flow, Interp, MAX_CALL_DEPTH};
use crate::ir::{Expr, Place, Stmt};
use crate::source::Span;
use crate::value::error::{rt_err, RtError, RtResult};
use crate::value::{Key, Value};

impl Interp {
    pub(crate) fn exec_block(&mut self, stmts: &[Stmt]) -> RtResult<Flow> {
        for s in stmts {
            match self.exec(s)? {
                Flow::Normal => {}
                other => return Ok(other),
            }
        }
        Ok(Flow::Normal)
    }

    #[inline]
    pub(crate) fn set(&mut self, place: Place, v: Value) {
        match place {
            Place::Local(slot) => self.stack[self.base + slot as usize] = v,
            Place::Cell(slot) => match &self.stack[self.base + slot as usize] {
                Value::Cell(c) => *c.borrow_mut() = v,
                _ => self.stack[self.base + slot as usize] = Interp::new_cell(v),
            },
            Place::Upval(i) => {
                if let Some(c) = &self.closure {
                    if let Some(cell) = c.upvals.get(i as usize) {
                        *cell.borrow_mut() = v;
                    }
                }
            }
            Place::Global(slot) => self.globals[slot as usize] = v,
        }
    }

    /// `let`: like `set`, but a captured variable gets a fresh cell so that
    /// closures made in earlier iterations keep their own.
    #[inline]
    fn init(&mut self, place: Place, v: Value) {
        match place {
            Place::Cell(slot) => self.stack[self.base + slot as usize] = Interp::new_cell(v),
            other => self.set(other, v),
        }
    }

    /// Hot statements here; the rest in [`Interp::exec_cold`].
    pub(crate) fn exec(&mut self, s: &Stmt) -> RtResult<Flow> {
        match s {
            Stmt::Expr(e) => {
                self.eval(e)?;
            }
            Stmt::Let(place, e) => {
                let v = self.eval(e)?;
                self.init(*place, v);
            }
            Stmt::Set(place, e) => {
                let v = self.eval(e)?;
                self.set(*place, v);
            }
            Stmt::If(arms, otherwise) => {
                for (cond, body) in arms {
                    if self.truth(cond)? {
                        return self.exec_block(body);
                    }
                }
                return self.exec_block(otherwise);
            }
            Stmt::Return(e) => {
                let v = match e {
                    Some(e) => self.eval(e)?,
                    None => Value::Nil,
                };
                return Ok(Flow::Return(v));
            }
            _ => return self.exec_cold(s),
        }
        Ok(Flow::Normal)
    }

    #[inline(never)]
    fn exec_cold(&mut self, s: &Stmt) -> RtResult<Flow> {
        match s {
            Stmt::Expr(e) => {
                self.eval(e)?;
            }
            Stmt::Bare(e, span) => {
                self.bare(e, *span)?;
            }
            Stmt::Let(place, e) => {
                let v = self.eval(e)?;
                self.init(*place, v);
            }
            Stmt::Set(place, e) => {
                let v = self.eval(e)?;
                self.set(*place, v);
            }
            Stmt::SetIndex(set) => {
                let (obj, idx, val, span) = &**set;
                let o = self.eval(obj)?;
                let i = self.eval(idx)?;
                let v = self.eval(val)?;
                self.set_index(&o, i, v, *span)?;
            }
            Stmt::SetField(set) => {
                let (obj, name, val, span) = &**set;
                let o = self.eval(obj)?;
                let v = self.eval(val)?;
                match &o {
                    Value::Map(m) => {
                        m.borrow_mut().insert(Key::Str(name.clone()), v);
                    }
                    other => {
                        return rt_err(
                            format!(
                                "cannot set field `{name}` on {}: only maps have fields",
                                other.a_type_name()
                            ),
                            *span,
                        )
                    }
                }
            }
            Stmt::If(arms, otherwise) => {
                for (cond, body) in arms {
                    if self.truth(cond)? {
                        return self.exec_block(body);
                    }
                }
                return self.exec_block(otherwise);
            }
            Stmt::While(cond, body) => {
                while self.truth(cond)? {
                    self.check_interrupt(Span::default())?;
                    match self.exec_block(body)? {
                        Flow::Break => break,
                        Flow::Return(v) => return Ok(Flow::Return(v)),
                        Flow::Normal | Flow::Continue => {}
                    }
                }
            }
            Stmt::ForRange(f) => {
                return self.for_range(f.var, &f.from, &f.to, f.step.as_ref(), &f.body, f.span)
            }
            Stmt::ForIn(f) => return self.for_in(f.var, &f.iter, &f.body, f.span),
            Stmt::Break => return Ok(Flow::Break),
            Stmt::Continue => return Ok(Flow::Continue),
            Stmt::Return(e) => {
                let v = match e {
                    Some(e) => self.eval(e)?,
                    None => Value::Nil,
                };
                return Ok(Flow::Return(v));
            }
            Stmt::Try(t) => {
                let crate::ir::Try { body, var, handler } = &**t;
                let depth = self.depth;
                let macros = self.macro_stack.len();
                let (base, closure) = (self.base, self.closure.clone());
                let stack_len = self.stack.len();
                match self.exec_block(body) {
                    Ok(flow) => return Ok(flow),
                    Err(e) if e.catchable() => {
                        // Unwind to this frame.
                        self.depth = depth;
                        self.macro_stack.truncate(macros);
                        self.base = base;
                        self.closure = closure;
                        self.stack.truncate(stack_len);
                        if let Some(place) = var {
                            self.init(*place, Value::str(&e.message));
                        }
                        return self.exec_block(handler);
                    }
                    Err(e) => return Err(e),
                }
            }
            Stmt::MacroCall { id, count, span } => self.macro_call(*id, count.as_ref(), *span)?,
            Stmt::InitModule(id) => self.init_module(*id)?,
            Stmt::Robot(r) => self.robot_stmt(r)?,
        }
        Ok(Flow::Normal)
    }

    /// A bare variable statement: calls it if it holds a function.
    pub(crate) fn bare(&mut self, e: &Expr, span: Span) -> RtResult<Value> {
        let v = self.eval(e)?;
        if v.is_callable() {
            let base = self.stack.len();
            return self.call_at(v, base, 0, span);
        }
        Ok(v)
    }

    fn for_range(
        &mut self,
        var: Place,
        from: &Expr,
        to: &Expr,
        step: Option<&Expr>,
        body: &[Stmt],
        span: Span,
    ) -> RtResult<Flow> {
        let from_v = self.eval(from)?;
        let to_v = self.eval(to)?;
        let step_v = match step {
            Some(s) => self.eval(s)?,
            None => Value::Int(1),
        };
        match (&from_v, &to_v, &step_v) {
            (Value::Int(a), Value::Int(b), Value::Int(st)) => {
                let (mut i, end, st) = (*a, *b, *st);
                if st == 0 {
                    return rt_err("`for` step is 0: the loop would never end", span);
                }
                loop {
                    if (st > 0 && i > end) || (st < 0 && i < end) {
                        break;
                    }
                    self.init(var, Value::Int(i));
                    self.check_interrupt(span)?;
                    match self.exec_block(body)? {
                        Flow::Break => break,
                        Flow::Return(v) => return Ok(Flow::Return(v)),
                        Flow::Normal | Flow::Continue => {}
                    }
                    i = match i.checked_add(st) {
                        Some(n) => n,
                        None => break,
                    };
                }
            }
            _ => {
                let num = |v: &Value| match v {
                    Value::Int(n) => Some(*n as f64),
                    Value::Float(x) => Some(*x),
                    _ => None,
                };
                let (Some(a), Some(b), Some(st)) = (num(&from_v), num(&to_v), num(&step_v)) else {
                    return rt_err(
                        format!(
                            "`for` needs numbers, got {}, {} and step {}",
                            from_v.type_name(),
                            to_v.type_name(),
                            step_v.type_name()
                        ),
                        span,
                    );
                };
                if st == 0.0 || !st.is_finite() {
                    return rt_err("`for` step must be a non-zero number", span);
                }
                let mut k: f64 = 0.0;
                loop {
                    let x = a + k * st;
                    if (st > 0.0 && x > b) || (st < 0.0 && x < b) {
                        break;
                    }
                    self.init(var, Value::Float(x));
                    self.check_interrupt(span)?;
                    match self.exec_block(body)? {
                        Flow::Break => break,
                        Flow::Return(v) => return Ok(Flow::Return(v)),
                        Flow::Normal | Flow::Continue => {}
                    }
                    k += 1.0;
                }
            }
        }
        Ok(Flow::Normal)
    }

    fn for_in(&mut self, var: Place, iter: &Expr, body: &[Stmt], span: Span) -> RtResult<Flow> {
        let it = self.eval(iter)?;
        // Iterate over a snapshot so the body may change the collection.
        let items: Vec<Value> = match &it {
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
        };
        for v in items {
            self.init(var, v);
            self.check_interrupt(span)?;
            match self.exec_block(body)? {
                Flow::Break => break,
                Flow::Return(v) => return Ok(Flow::Return(v)),
                Flow::Normal | Flow::Continue => {}
            }
        }
        Ok(Flow::Normal)
    }

    /// Runs the macro called `name` (as `name count`), if the program
    /// defines one; `Ok(false)` when it does not.
    pub fn call_macro_named(&mut self, name: &str, count: i64, span: Span) -> RtResult<bool> {
        let Some(id) = self
            .macros
            .iter()
            .position(|m| m.as_ref().is_some_and(|m| m.name == name))
        else {
            return Ok(false);
        };
        let count = Expr::Const(Value::Int(count));
        self.macro_call(id as u32, Some(&count), span)?;
        Ok(true)
    }

    fn macro_call(&mut self, id: u32, count: Option<&Expr>, span: Span) -> RtResult<()> {
        let Some(proto) = self.macros.get(id as usize).cloned().flatten() else {
            return rt_err("this macro is not defined", span);
        };
        let times = match count {
            None => 1,
            Some(e) => match self.eval(e)? {
                Value::Int(n) => n,
                Value::Float(x) if x.is_finite() => x.round() as i64,
                other => {
                    return rt_err(
                        format!(
                            "a macro's repeat count must be a number, not {}",
                            other.type_name()
                        ),
                        span,
                    )
                }
            },
        };
        if self.macro_stack.contains(&id) {
            return Err(Box::new(
                RtError::new(format!("macro `{}` calls itself", proto.name), span)
                    .with_hint("Rascal: \"Cannot call the same macro in its own definition.\""),
            ));
        }
        if self.depth >= MAX_CALL_DEPTH {
            return rt_err("calls are nested too deeply", span);
        }
        let call = crate::robot::MacroCall {
            name: &proto.name,
            plain: proto.plain,
            count: times,
            origin: span,
            defined: proto.span,
        };
        let times = match self.host.robot.macro_start(call) {
            crate::robot::MacroAction::Skip => return Ok(()),
            crate::robot::MacroAction::Once => 1,
            crate::robot::MacroAction::Run => times,
        };
        self.macro_stack.push(id);
        self.depth += 1;
        let base = self.stack.len();
        self.stack.resize(base + proto.nslots as usize, Value::Nil);
        let saved = (self.base, self.closure.take());
        self.base = base;
        let mut n: i64 = 0;
        let result = loop {
            // A count of 0 or less repeats until the program is stopped.
            if times > 0 && n >= times {
                break Ok(());
            }
            n += 1;
            if let Err(e) = self.check_interrupt(span) {
                break Err(e);
            }
            match self.exec_block(&proto.body) {
                Ok(_) => {}
                Err(mut e) => {
                    e.push_frame(&format!("macro `{}`", proto.name), span);
                    break Err(e);
                }
            }
            if let Err(e) = self.host.robot.macro_step(&proto.name) {
                break Err(Box::new(RtError::new(e.message, span)));
            }
        };
        self.host.robot.macro_end(&proto.name);
        self.stack.truncate(base);
        self.base = saved.0;
        self.closure = saved.1;
        self.depth -= 1;
        self.macro_stack.pop();
        result
    }

    pub(crate) fn set_index(&mut self, o: &Value, i: Value, v: Value, span: Span) -> RtResult<()> {
        match o {
            Value::List(l) => {
                let mut l = l.borrow_mut();
                let idx = list_index(&i, l.len(), "list", span)?;
                l[idx] = v;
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
}

/// An index into a list or string (`what`; negative counts from the end)
/// checked against `len`.
pub(crate) fn list_index(i: &Value, len: usize, what: &str, span: Span) -> RtResult<usize> {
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
