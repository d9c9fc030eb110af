//! A stopped program as the front ends see it ([`Stop`]): its frames
//! (function, file, line), their scopes (the frame's locals, the globals,
//! the robot), variables expanded lazily through numbered handles (a list
//! or map gets a handle when it is listed, its items only when the handle
//! is asked for, so a cyclic value never hangs), expressions evaluated in
//! a frame, and variables set.

use std::collections::HashMap;

use crate::source::{FileId, Span};
use crate::value::{Key, Value};
use crate::vm::code::{Code, Kind, LocalInfo, Slot};
use crate::vm::debug::{FrameAt, Paused};

use super::engine::{Session, Why};
use super::lines::statement_at;

/// How much of a value's text is shown (the rest is cut with `…`).
pub const SHOWN_CHARS: usize = 500;
/// How many items of a list or map are listed.
pub const SHOWN_ITEMS: usize = 1000;

/// A stopped program, lent to a front end.
pub struct Stop<'a, 'b> {
    pub session: &'a mut Session,
    pub paused: &'a mut Paused<'b>,
    pub why: Why,
}

/// One frame as shown.
#[derive(Clone, Debug)]
pub struct FrameInfo {
    /// Its index on the frame stack (the id front ends refer to it by).
    pub index: usize,
    pub name: String,
    pub file: FileId,
    /// The file's name as given.
    pub file_name: String,
    /// Its path, absolute when it can be made so.
    pub path: Option<String>,
    pub line: u32,
    pub column: u32,
}

/// A variable as shown.
#[derive(Clone, Debug, PartialEq)]
pub struct Var {
    pub name: String,
    /// As `print` shows it inside a list (strings quoted).
    pub value: String,
    pub type_name: String,
    /// The handle that lists its parts (0: it has none).
    pub reference: u32,
}

/// A frame's scopes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scope {
    Locals,
    Globals,
    Robot,
}

impl Scope {
    /// Its name as shown.
    pub fn name(self) -> &'static str {
        match self {
            Scope::Locals => "Locals",
            Scope::Globals => "Globals",
            Scope::Robot => "Robot",
        }
    }
}

/// A part of the robot scope a front end may show in its own way.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RobotPart {
    /// `servo N`: its position, target, speed and properties.
    Servo(i64),
    /// The messages waiting.
    Inbox,
}

/// What a handle stands for.
#[derive(Clone)]
pub(super) enum Node {
    Locals(usize),
    Globals(usize),
    Robot,
    Value(Value),
    Servo(i64),
    Digouts,
    Sensors,
    Pose,
    Inbox,
}

/// The handles given out since the program stopped (they are good only
/// until it goes on).
#[derive(Default)]
pub struct Handles {
    nodes: Vec<Node>,
}

impl Handles {
    pub(super) fn add(&mut self, n: Node) -> u32 {
        self.nodes.push(n);
        self.nodes.len() as u32
    }

    pub(super) fn get(&self, h: u32) -> Option<&Node> {
        self.nodes.get((h as usize).checked_sub(1)?)
    }

    pub fn clear(&mut self) {
        self.nodes.clear();
    }
}

/// Where a variable visible in a frame lives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Place {
    Local(usize, Slot),
    Upval(usize, usize),
    Global(u32),
}

/// A value's text as shown, cut at [`SHOWN_CHARS`].
pub fn shown(v: &Value) -> String {
    let text = v.repr();
    match text.char_indices().nth(SHOWN_CHARS) {
        Some((at, _)) => format!("{}…", &text[..at]),
        None => text,
    }
}

/// The statement a frame of `code` at instruction `pc` is at (where its
/// position and visible names are taken from).
fn position(code: &Code, pc: usize) -> Span {
    statement_at(code, pc).unwrap_or(code.span)
}

/// A variable visible in a frame: its name, where it lives, where it was
/// declared, the end of its scope.
#[derive(Clone)]
struct Seen {
    name: String,
    slot: Slot,
    from: Span,
    to: u32,
}

/// The variables of `code` visible at `pos`, innermost declaration of
/// each name, in the order they were declared.
fn visible(code: &Code, pos: Span) -> Vec<Seen> {
    let mut by_name: HashMap<&str, &LocalInfo> = HashMap::new();
    for l in code.locals.iter() {
        let seen = l.from.file == pos.file && l.from.start <= pos.start && pos.start <= l.to;
        if !seen {
            continue;
        }
        match by_name.get(&*l.name) {
            Some(prev) if prev.from.start >= l.from.start => {}
            _ => {
                by_name.insert(&l.name, l);
            }
        }
    }
    let mut out: Vec<&LocalInfo> = by_name.into_values().collect();
    out.sort_by_key(|l| l.from.start);
    out.into_iter()
        .map(|l| Seen {
            name: l.name.to_string(),
            slot: l.slot,
            from: l.from,
            to: l.to,
        })
        .collect()
}

impl Stop<'_, '_> {
    /// The frames, innermost first.
    pub fn frames(&mut self) -> Vec<FrameInfo> {
        let mut out = Vec::new();
        for f in self.paused.frames() {
            if let Some(code) = self.paused.code(f.func) {
                out.push(frame_info(self.session, code, &f));
            }
        }
        out
    }

    /// The variables visible in frame `f`, and the names of its upvalues.
    fn seen(&self, f: &FrameAt) -> (Vec<Seen>, Vec<String>) {
        match self.paused.code(f.func) {
            Some(code) => (
                visible(code, position(code, f.pc)),
                code.upval_names.iter().map(|n| n.to_string()).collect(),
            ),
            None => (Vec::new(), Vec::new()),
        }
    }

    fn frame(&self, index: usize) -> Option<FrameAt> {
        self.paused.frames().into_iter().find(|f| f.index == index)
    }

    /// The innermost frame's index.
    pub fn top(&self) -> usize {
        self.paused.depth().saturating_sub(1)
    }

    /// The scopes of a frame: (which, handle). The robot's is the same for
    /// every frame.
    pub fn scopes(&mut self, index: usize) -> Vec<(Scope, u32)> {
        let h = &mut self.session.handles;
        vec![
            (Scope::Locals, h.add(Node::Locals(index))),
            (Scope::Globals, h.add(Node::Globals(index))),
            (Scope::Robot, h.add(Node::Robot)),
        ]
    }

    /// What a variable's handle lists, for a front end that treats some
    /// parts of the robot scope apart (`None`: a value, or no parts).
    pub fn part(&self, handle: u32) -> Option<RobotPart> {
        match self.session.handles.get(handle)? {
            Node::Servo(n) => Some(RobotPart::Servo(*n)),
            Node::Inbox => Some(RobotPart::Inbox),
            _ => None,
        }
    }

    /// The names visible in frame `index` besides the program's globals
    /// (its locals and upvalues, and the top level's variables kept in
    /// registers), with where they live: innermost last.
    pub(super) fn names(&self, index: usize) -> Vec<(String, Place)> {
        let mut out = Vec::new();
        if index != 0 {
            let main = self
                .frame(0)
                .filter(|f| self.paused.code(f.func).is_some_and(|c| c.kind == Kind::Main));
            if let Some(main) = main {
                for l in self.seen(&main).0 {
                    if l.to == u32::MAX {
                        out.push((l.name, Place::Local(0, l.slot)));
                    }
                }
            }
        }
        if let Some(f) = self.frame(index) {
            let (locals, upvals) = self.seen(&f);
            for (i, n) in upvals.into_iter().enumerate() {
                out.push((n, Place::Upval(index, i)));
            }
            for l in locals {
                out.push((l.name, Place::Local(index, l.slot)));
            }
        }
        out
    }

    /// The name as written where it was declared.
    fn spelled(&self, name: &str, span: Span) -> String {
        let s = self.session.sources.slice(span);
        if s.eq_ignore_ascii_case(name) {
            s.to_string()
        } else {
            name.to_string()
        }
    }

    pub(super) fn read(&self, place: Place) -> Option<Value> {
        match place {
            Place::Local(f, slot) => self.paused.read(f, slot),
            Place::Upval(f, i) => self.paused.upval(f, i),
            Place::Global(slot) => self.paused.global(slot),
        }
    }

    pub(super) fn write(&mut self, place: Place, v: Value) -> bool {
        match place {
            Place::Local(f, slot) => self.paused.write(f, slot, v),
            Place::Upval(f, i) => self.paused.set_upval(f, i, v),
            Place::Global(slot) => self.paused.set_global(slot, v),
        }
    }

    /// A variable for `v` named `name` (a handle when it has parts).
    pub fn var(&mut self, name: String, v: &Value) -> Var {
        let has_parts = match v {
            Value::List(l) => !l.borrow().is_empty(),
            Value::Map(m) => !m.borrow().is_empty(),
            _ => false,
        };
        let reference = if has_parts {
            self.session.handles.add(Node::Value(v.clone()))
        } else {
            0
        };
        Var {
            name,
            value: shown(v),
            type_name: v.type_name().to_string(),
            reference,
        }
    }

    /// The variables a handle lists (`None`: no such handle).
    pub fn variables(&mut self, handle: u32) -> Option<Vec<Var>> {
        let node = self.session.handles.get(handle)?.clone();
        Some(match node {
            Node::Locals(index) => self.locals(index),
            Node::Globals(index) => self.globals(index),
            Node::Value(v) => self.parts(&v),
            Node::Robot => super::robot_scope::robot(self),
            Node::Servo(n) => super::robot_scope::servo(self, n),
            Node::Digouts => super::robot_scope::digouts(self),
            Node::Sensors => super::robot_scope::sensors(self),
            Node::Pose => super::robot_scope::pose(self),
            Node::Inbox => super::robot_scope::inbox(self),
        })
    }

    fn locals(&mut self, index: usize) -> Vec<Var> {
        let Some(f) = self.frame(index) else {
            return Vec::new();
        };
        let mut out = Vec::new();
        let (locals, upvals) = self.seen(&f);
        for (i, n) in upvals.into_iter().enumerate() {
            let v = self.paused.upval(index, i).unwrap_or_default();
            out.push(self.var(n, &v));
        }
        for l in locals {
            let v = self.paused.read(index, l.slot).unwrap_or_default();
            let name = self.spelled(&l.name, l.from);
            out.push(self.var(name, &v));
        }
        out
    }

    fn globals(&mut self, index: usize) -> Vec<Var> {
        let mut out = Vec::new();
        let main_regs: Vec<(String, Place)> = if index == 0 {
            Vec::new()
        } else {
            self.names(index)
                .into_iter()
                .filter(|(_, p)| matches!(p, Place::Local(0, _)))
                .collect()
        };
        for (name, place) in main_regs {
            let v = self.read(place).unwrap_or_default();
            out.push(self.var(name, &v));
        }
        for (name, slot, span) in self.session.resolver.global_slots() {
            let Some(v) = self.paused.global(slot) else {
                continue;
            };
            // Functions are not variables to look at.
            if matches!(v, Value::Func(_) | Value::Native(_)) {
                continue;
            }
            let name = self.spelled(&name, span);
            out.push(self.var(name, &v));
        }
        out
    }

    /// The items of a list or the entries of a map.
    fn parts(&mut self, v: &Value) -> Vec<Var> {
        let items: Vec<(String, Value)> = match v {
            Value::List(l) => l
                .borrow()
                .iter()
                .take(SHOWN_ITEMS)
                .enumerate()
                .map(|(i, v)| (format!("[{i}]"), v.clone()))
                .collect(),
            Value::Map(m) => m
                .borrow()
                .iter()
                .take(SHOWN_ITEMS)
                .map(|(k, v)| (k.to_value().repr(), v.clone()))
                .collect(),
            _ => Vec::new(),
        };
        items.into_iter().map(|(n, v)| self.var(n, &v)).collect()
    }

    /// Sets the variable `name` listed by `handle` to the value of
    /// `expr` (evaluated in the innermost frame, or the frame of the
    /// scope); the variable as it is now.
    pub fn set_variable(&mut self, handle: u32, name: &str, expr: &str) -> Result<Var, String> {
        let node = self
            .session
            .handles
            .get(handle)
            .cloned()
            .ok_or_else(|| "that variable is gone: the program went on".to_string())?;
        let frame = match node {
            Node::Locals(i) | Node::Globals(i) => i,
            _ => self.top(),
        };
        let v = self.evaluate(frame, expr)?;
        match &node {
            Node::Locals(_) | Node::Globals(_) => {
                self.assign(frame, name, v.clone())?;
            }
            Node::Value(Value::List(l)) => {
                let i: usize = name
                    .trim_start_matches('[')
                    .trim_end_matches(']')
                    .parse()
                    .map_err(|_| format!("`{name}` is not an item of the list"))?;
                let mut items = l.borrow_mut();
                let slot = items
                    .get_mut(i)
                    .ok_or_else(|| format!("the list has no item {i}"))?;
                *slot = v.clone();
            }
            Node::Value(Value::Map(m)) => {
                let mut entries = m.borrow_mut();
                let key = entries
                    .keys()
                    .find(|k| k.to_value().repr() == name)
                    .cloned()
                    .ok_or_else(|| format!("the map has no entry {name}"))?;
                entries.insert(key, v.clone());
            }
            _ => return Err("only variables, list items and map entries can be set".to_string()),
        }
        Ok(self.var(name.to_string(), &v))
    }

    /// Assigns `v` to the variable `name` as frame `index` sees it.
    pub fn assign(&mut self, index: usize, name: &str, v: Value) -> Result<(), String> {
        let key = name.to_ascii_lowercase();
        let local = self
            .names(index)
            .into_iter()
            .rev()
            .find(|(n, _)| *n == key)
            .map(|(_, p)| p);
        let place = match local {
            Some(p) => p,
            None => self
                .session
                .resolver
                .global_slots()
                .into_iter()
                .find(|(n, _, _)| *n == key)
                .map(|(_, slot, _)| Place::Global(slot))
                .ok_or_else(|| format!("there is no variable `{name}` here"))?,
        };
        if matches!(place, Place::Global(slot) if self.paused.global(slot).is_none()) {
            return Err(format!("`{name}` is not defined yet"));
        }
        if self.write(place, v) {
            Ok(())
        } else {
            Err(format!("`{name}` cannot be set here"))
        }
    }

    /// Evaluates an expression in frame `index`.
    pub fn evaluate(&mut self, index: usize, text: &str) -> Result<Value, String> {
        super::eval::evaluate(self, index, text)
    }

    /// Looks a value up by a path of names as a front end shows it (`x`,
    /// `xs[2]`): for the terminal's `print` of a plain name.
    pub fn lookup(&self, index: usize, name: &str) -> Option<Value> {
        let key = name.to_ascii_lowercase();
        if let Some((_, p)) = self.names(index).into_iter().rev().find(|(n, _)| *n == key) {
            return self.read(p);
        }
        self.session
            .resolver
            .global_slots()
            .into_iter()
            .find(|(n, _, _)| *n == key)
            .and_then(|(_, slot, _)| self.paused.global(slot))
    }

    /// The item of a map by key (for the robot scope's messages).
    pub fn map_get(m: &Value, key: &str) -> Option<Value> {
        match m {
            Value::Map(m) => m.borrow().get(&Key::str(key)).cloned(),
            _ => None,
        }
    }
}

/// The frame's function name, file and line.
fn frame_info(session: &mut Session, code: &Code, f: &FrameAt) -> FrameInfo {
    let pos = position(code, f.pc);
    let file = pos.file;
    let line = session.line(file, pos.start);
    let line_start = session.index.start_of(&session.sources, file, line).unwrap_or(0);
    let column = session
        .sources
        .text(file)
        .get(line_start as usize..pos.start as usize)
        .map(|s| s.chars().count() as u32 + 1)
        .unwrap_or(1);
    let name = match code.kind {
        Kind::Main => "main".to_string(),
        Kind::Func => code.name.to_string(),
        Kind::Macro { .. } => format!("macro {}", code.name),
        Kind::Module => format!("module {}", session.sources.name(file)),
    };
    let src = session.sources.get(file);
    let path = src.and_then(|s| s.path.as_ref()).map(|p| {
        std::fs::canonicalize(p)
            .unwrap_or_else(|_| p.clone())
            .display()
            .to_string()
    });
    FrameInfo {
        index: f.index,
        name,
        file,
        file_name: session.sources.name(file).to_string(),
        path,
        line,
        column,
    }
}

/// Which of the breakpoints `ids` reached here stop: their conditions
/// are evaluated in the innermost frame and their hit counts counted. An
/// error for a condition that fails.
pub(super) fn breakpoints_hit(
    session: &mut Session,
    paused: &mut Paused<'_>,
    ids: &[u32],
) -> Result<Vec<u32>, String> {
    let mut hit = Vec::new();
    for &id in ids {
        let Some(bp) = session.breakpoints.get_mut(id) else {
            continue;
        };
        let condition = bp.condition.clone();
        if let Some(cond) = condition {
            let mut stop = Stop {
                session,
                paused,
                why: Why::Pause,
            };
            let top = stop.top();
            let v = stop
                .evaluate(top, &cond)
                .map_err(|e| format!("the condition `{cond}` of breakpoint {id} failed: {e}"))?;
            session.handles.clear();
            if !v.truthy() {
                continue;
            }
        }
        let Some(bp) = session.breakpoints.get_mut(id) else {
            continue;
        };
        bp.count += 1;
        if bp.hits.is_none_or(|h| h.holds(bp.count)) {
            hit.push(id);
        }
    }
    Ok(hit)
}
