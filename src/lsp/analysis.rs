//! What the server knows of one `.rsx` document: every definition (with
//! where it is visible) and every use of a name (with what it names),
//! from the parser's tree, by the scope rules of `docs/language.md`
//! ("Names and scope"): a `let` is visible from its statement to the end of
//! its block; the `func`s (and, at the top level, the `macro`s) of a block
//! are hoisted and their bodies see every variable of that block;
//! parameters, loop variables and a `catch` variable live in their body.
//! The names an `import "file.rsx"` brings come from that file (its text as
//! the editor has it, if it is open).
//!
//! Diagnostics do not come from here: they are `rsx check`'s own
//! ([`super::diagnostics`]). This is the index hover, go to definition,
//! completion and document symbols read.

use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};

use crate::ast::{Block, Expr, ExprKind, FuncDef, ImportTarget, RobotStmt, Stmt, StmtKind};
use crate::lexer::Token;
use crate::source::{FileId, SourceMap, Span};

/// What kind of thing a definition defines.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DefKind {
    Var,
    Const,
    Func,
    Macro,
    Param,
    LoopVar,
    CatchVar,
    /// `import NAME` of a standard module.
    Module,
}

/// One definition.
#[derive(Clone, Debug)]
pub struct Def {
    /// Lower case, as the language folds it.
    pub name: String,
    pub kind: DefKind,
    /// The name where it is defined (in the document, or in an imported file).
    pub name_span: Span,
    /// The whole definition: the statement, the function (to its `end`).
    pub decl: Span,
    /// A function's parameters, as spelled.
    pub params: Vec<String>,
    /// Defined by the document's top-level block itself.
    pub top_level: bool,
    /// The named function or macro it is defined in.
    pub container: Option<usize>,
    /// A parameter's function.
    pub owner: Option<usize>,
    /// Where in the document it can be named (byte ranges, ends included);
    /// empty for a definition of an imported file, visible everywhere.
    pub visible: Vec<(u32, u32)>,
}

/// What a use of a name names.
#[derive(Clone, Debug, PartialEq)]
pub enum Target {
    Def(usize),
    Builtin(String),
    /// `module.member` of a standard module.
    Member {
        module: String,
        member: String,
    },
    /// The file of an `import "file.rsx"`.
    File(PathBuf),
}

/// A name in the document and what it names (definitions name
/// themselves).
#[derive(Clone, Debug)]
pub struct Ref {
    pub span: Span,
    pub target: Target,
}

/// The index of one document.
pub struct Analysis {
    /// File 0 is the document; then the files it imports.
    pub sources: SourceMap,
    pub file: FileId,
    pub defs: Vec<Def>,
    pub refs: Vec<Ref>,
    /// The document did not parse: some of it is missing from the tree.
    pub parse_errors: bool,
    /// Names declared anywhere in the text, by its tokens (for completion
    /// in a document that does not parse).
    pub declared_words: Vec<String>,
}

/// How deep the walk goes into nested expressions (the parser's nesting
/// rule keeps real text far below).
const MAX_DEPTH: u32 = 4 * crate::parser::MAX_NESTING as u32;

/// How many files deep imports are followed.
const MAX_IMPORT_DEPTH: usize = 16;

impl Analysis {
    /// Indexes `text`, the document at `path`; `read` gives the text of an
    /// imported file (the editor's, or the disk's).
    pub fn new(text: &str, path: Option<&Path>, read: &dyn Fn(&Path) -> Option<String>) -> Analysis {
        let mut sources = SourceMap::new();
        let file = sources.add("document", path, text);
        let parsed = crate::parser::parse(text, file);
        let mut w = Walker {
            names: HashMap::new(),
            defs: Vec::new(),
            refs: Vec::new(),
            scopes: vec![Vec::new()],
            container: None,
            depth: 0,
            dir: path.and_then(Path::parent).map(Path::to_path_buf),
        };
        let mut seen = HashSet::new();
        if let Some(p) = path {
            seen.insert(p.to_path_buf());
        }
        for s in &parsed.block {
            if let StmtKind::Import(ImportTarget::File(rel, _)) = &s.kind {
                let full = w.dir.clone().unwrap_or_default().join(rel);
                import_file(&mut w, &mut sources, &full, read, &mut seen, 0);
            }
        }
        let end = u32::try_from(text.len()).unwrap_or(u32::MAX);
        w.block(&parsed.block, (0, end), true);
        w.refs.sort_by_key(|r| (r.span.start, r.span.end));
        Analysis {
            sources,
            file,
            defs: w.defs,
            refs: w.refs,
            parse_errors: !parsed.diags.is_empty(),
            declared_words: if parsed.diags.is_empty() {
                Vec::new()
            } else {
                declared_words(text, file)
            },
        }
    }

    /// The text of a file of the analysis.
    pub fn text(&self, file: FileId) -> &str {
        self.sources.text(file)
    }

    /// The innermost name at byte `offset` of the document (a name ends
    /// where the cursor may stand right after it).
    pub fn at(&self, offset: usize) -> Option<&Ref> {
        let off = u32::try_from(offset).unwrap_or(u32::MAX);
        let upto = self.refs.partition_point(|r| r.span.start <= off);
        self.refs
            .get(..upto)
            .unwrap_or(&[])
            .iter()
            .rev()
            .take(64)
            .filter(|r| r.span.end >= off)
            .min_by_key(|r| r.span.end - r.span.start)
    }

    /// The names that can be used at byte `offset` of the document, and
    /// the definition of each (the innermost).
    pub fn visible_at(&self, offset: usize) -> Vec<(String, usize)> {
        let off = u32::try_from(offset).unwrap_or(u32::MAX);
        // For each name: the definition whose visibility starts last.
        let mut best: HashMap<&str, (usize, u32)> = HashMap::new();
        for (id, d) in self.defs.iter().enumerate() {
            let from = if d.name_span.file != self.file {
                Some(0)
            } else {
                d.visible
                    .iter()
                    .filter(|(s, e)| *s <= off && off <= *e)
                    .map(|(s, _)| *s)
                    .max()
            };
            let Some(from) = from else { continue };
            let slot = best.entry(d.name.as_str()).or_insert((id, from));
            if slot.1 <= from {
                *slot = (id, from);
            }
        }
        let mut out: Vec<(String, usize)> =
            best.into_iter().map(|(n, (id, _))| (n.to_string(), id)).collect();
        out.sort();
        out
    }

    /// The text a span covers, as spelled.
    pub fn spelled(&self, span: Span) -> &str {
        self.sources.slice(span)
    }
}

/// Reads one imported file and defines its top-level names (and those of
/// the files it imports) in the outermost scope.
fn import_file(
    w: &mut Walker,
    sources: &mut SourceMap,
    path: &Path,
    read: &dyn Fn(&Path) -> Option<String>,
    seen: &mut HashSet<PathBuf>,
    depth: usize,
) {
    if depth >= MAX_IMPORT_DEPTH || !seen.insert(path.to_path_buf()) {
        return;
    }
    let Some(text) = read(path) else { return };
    let file = sources.add(path.display().to_string(), Some(path), text.as_str());
    let parsed = crate::parser::parse(&text, file);
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    for s in &parsed.block {
        let (name, kind, params) = match &s.kind {
            StmtKind::Func(def) => match &def.name {
                Some(n) => (n, DefKind::Func, spelled_params(&text, def)),
                None => continue,
            },
            StmtKind::Macro(def) => (&def.name, DefKind::Macro, Vec::new()),
            StmtKind::Let { name, constant, .. } => (
                name,
                if *constant { DefKind::Const } else { DefKind::Var },
                Vec::new(),
            ),
            StmtKind::Import(ImportTarget::File(rel, _)) => {
                import_file(w, sources, &dir.join(rel), read, seen, depth + 1);
                continue;
            }
            _ => continue,
        };
        if name.name.starts_with('_') {
            continue;
        }
        let id = w.push(Def {
            name: name.name.clone(),
            kind,
            name_span: name.span,
            decl: s.span,
            params,
            top_level: false,
            container: None,
            owner: None,
            visible: Vec::new(),
        });
        w.declare(&name.name, id);
    }
}

fn spelled_params(text: &str, def: &FuncDef) -> Vec<String> {
    def.params
        .iter()
        .map(|p| text.get(p.span.range()).unwrap_or(&p.name).to_string())
        .collect()
}

/// The names after `let`, `const`, `func`, `macro` and `for`, and a
/// function's parameters, by the tokens alone.
fn declared_words(text: &str, file: FileId) -> Vec<String> {
    let (tokens, _) = crate::lexer::lex(text, file);
    let mut out = Vec::new();
    // After `func`: 1; after its name: 2; inside its parameters: 3.
    let mut func = 0;
    let mut prev: Option<&Token> = None;
    for (t, _) in &tokens {
        if let (Some(Token::Let | Token::Const | Token::Func | Token::Macro | Token::For), Token::Ident(n)) =
            (prev, t)
        {
            out.push(n.clone());
        }
        func = match (func, t) {
            (_, Token::Func) => 1,
            (1, Token::Ident(_)) => 2,
            (1 | 2, Token::LParen) => 3,
            (3, Token::Ident(n)) => {
                out.push(n.clone());
                3
            }
            (3, Token::Comma) => 3,
            _ => 0,
        };
        prev = Some(t);
    }
    out.sort();
    out.dedup();
    out
}

struct Walker {
    defs: Vec<Def>,
    refs: Vec<Ref>,
    /// Each name's definitions in scope, innermost last.
    names: HashMap<String, Vec<usize>>,
    /// The names each open scope declared, innermost last.
    scopes: Vec<Vec<String>>,
    container: Option<usize>,
    depth: u32,
    dir: Option<PathBuf>,
}

/// What a block's walk gathered for its hoisted functions: the variables
/// of the block (their bodies see them all) and the bodies' ranges.
#[derive(Default)]
struct BlockVars {
    vars: Vec<usize>,
    bodies: Vec<(u32, u32)>,
}

impl Walker {
    fn push(&mut self, d: Def) -> usize {
        self.defs.push(d);
        self.defs.len() - 1
    }

    fn declare(&mut self, name: &str, id: usize) {
        if let Some(s) = self.scopes.last_mut() {
            s.push(name.to_string());
            self.names.entry(name.to_string()).or_default().push(id);
        }
    }

    fn lookup(&self, name: &str) -> Option<usize> {
        self.names.get(name).and_then(|ids| ids.last()).copied()
    }

    fn open_scope(&mut self) {
        self.scopes.push(Vec::new());
    }

    fn close_scope(&mut self) {
        for name in self.scopes.pop().unwrap_or_default() {
            if let Some(ids) = self.names.get_mut(&name) {
                ids.pop();
            }
        }
    }

    fn reference(&mut self, span: Span, target: Target) {
        self.refs.push(Ref { span, target });
    }

    fn define(&mut self, def: Def) -> usize {
        let (span, name) = (def.name_span, def.name.clone());
        let id = self.push(def);
        self.declare(&name, id);
        self.reference(span, Target::Def(id));
        id
    }

    fn new_def(&self, name: &crate::ast::Ident, kind: DefKind, decl: Span, visible: (u32, u32)) -> Def {
        Def {
            name: name.name.clone(),
            kind,
            name_span: name.span,
            decl,
            params: Vec::new(),
            top_level: false,
            container: self.container,
            owner: None,
            visible: vec![visible],
        }
    }

    /// A block whose text runs over `region`.
    fn block(&mut self, block: &Block, region: (u32, u32), top: bool) {
        self.open_scope();
        let mut vars = BlockVars::default();
        let mut hoisted: Vec<(&FuncDef, usize)> = Vec::new();
        let mut macros: Vec<(&Block, Span, usize)> = Vec::new();
        for s in block {
            match &s.kind {
                StmtKind::Func(def) => {
                    if let Some(name) = &def.name {
                        let mut d = self.new_def(name, DefKind::Func, def.span, region);
                        d.params = def.params.iter().map(|p| p.name.clone()).collect();
                        d.top_level = top;
                        let id = self.define(d);
                        hoisted.push((def, id));
                        vars.bodies.push(body_region(def));
                    }
                }
                StmtKind::Macro(def) => {
                    let mut d = self.new_def(&def.name, DefKind::Macro, def.span, region);
                    d.top_level = top;
                    let id = self.define(d);
                    macros.push((&def.body, def.span, id));
                    vars.bodies.push((def.name.span.end, def.span.end));
                }
                _ => {}
            }
        }
        for s in block {
            self.stmt(s, region, top, &mut vars);
        }
        for (def, id) in hoisted {
            self.function(def, Some(id));
        }
        for (body, span, id) in macros {
            let saved = self.container.replace(id);
            let start = self.defs.get(id).map_or(span.start, |d| d.name_span.end);
            self.block(body, (start, span.end), false);
            self.container = saved;
        }
        for v in vars.vars {
            if let Some(d) = self.defs.get_mut(v) {
                d.visible.extend(vars.bodies.iter().copied());
            }
        }
        self.close_scope();
    }

    /// A function's parameters and body; `id` is a named function's
    /// definition.
    fn function(&mut self, def: &FuncDef, id: Option<usize>) {
        let region = body_region(def);
        let saved = self.container;
        if id.is_some() {
            self.container = id;
        }
        self.open_scope();
        for p in &def.params {
            let mut d = self.new_def(p, DefKind::Param, def.span, region);
            d.owner = id;
            self.define(d);
        }
        self.block(&def.body, region, false);
        self.close_scope();
        self.container = saved;
    }

    fn stmt(&mut self, s: &Stmt, region: (u32, u32), top: bool, vars: &mut BlockVars) {
        let after = (s.span.end, region.1);
        match &s.kind {
            StmtKind::Expr(e) | StmtKind::Return(Some(e)) => self.expr(e),
            StmtKind::Let {
                name,
                value,
                constant,
            } => {
                if let Some(v) = value {
                    self.expr(v);
                }
                let kind = if *constant { DefKind::Const } else { DefKind::Var };
                let mut d = self.new_def(name, kind, s.span, after);
                d.top_level = top;
                let id = self.define(d);
                vars.vars.push(id);
            }
            StmtKind::Assign { target, value } => {
                self.expr(target);
                self.expr(value);
            }
            StmtKind::If { arms, otherwise } => {
                let mut starts: Vec<u32> = arms.iter().skip(1).map(|(c, _)| c.span.start).collect();
                starts.push(
                    otherwise
                        .as_ref()
                        .and_then(|b| b.first())
                        .map_or(s.span.end, |st| st.span.start),
                );
                for ((cond, body), end) in arms.iter().zip(starts) {
                    self.expr(cond);
                    self.block(body, (cond.span.end, end), false);
                }
                if let Some(b) = otherwise {
                    let start = arms
                        .last()
                        .and_then(|(c, body)| body.last().map(|st| st.span.end).or(Some(c.span.end)))
                        .unwrap_or(s.span.start);
                    self.block(b, (start, s.span.end), false);
                }
            }
            StmtKind::While { cond, body } => {
                self.expr(cond);
                self.block(body, (cond.span.end, s.span.end), false);
            }
            StmtKind::ForRange {
                var,
                from,
                to,
                step,
                body,
            } => {
                self.expr(from);
                self.expr(to);
                let mut header = to.span.end;
                if let Some(st) = step {
                    self.expr(st);
                    header = st.span.end;
                }
                self.loop_body(var, s.span, header, body);
            }
            StmtKind::ForIn { var, iter, body } => {
                self.expr(iter);
                self.loop_body(var, s.span, iter.span.end, body);
            }
            StmtKind::Import(ImportTarget::Module(name)) => {
                let mut d = self.new_def(name, DefKind::Module, s.span, after);
                d.top_level = top;
                let id = self.define(d);
                vars.vars.push(id);
            }
            StmtKind::Import(ImportTarget::File(rel, span)) => {
                let full = self.dir.clone().unwrap_or_default().join(rel);
                self.reference(*span, Target::File(full));
            }
            StmtKind::Try { body, var, handler } => {
                let handler_start = handler.first().map_or(s.span.end, |h| h.span.start);
                let body_end = var.as_ref().map_or(handler_start, |v| v.span.start);
                self.block(body, (s.span.start, body_end), false);
                self.open_scope();
                let start = var.as_ref().map_or(body_end, |v| v.span.end);
                if let Some(v) = var {
                    let d = self.new_def(v, DefKind::CatchVar, v.span, (start, s.span.end));
                    self.define(d);
                }
                self.block(handler, (start, s.span.end), false);
                self.close_scope();
            }
            StmtKind::Bare { name, count } => {
                self.name(&name.name, name.span);
                if let Some(c) = count {
                    self.expr(c);
                }
            }
            StmtKind::Robot(r) => self.robot(r),
            // Named ones are hoisted by the block.
            StmtKind::Func(_) | StmtKind::Macro(_) => {}
            StmtKind::Return(None)
            | StmtKind::Break
            | StmtKind::Continue
            | StmtKind::Pause
            | StmtKind::Error => {}
        }
    }

    fn loop_body(&mut self, var: &crate::ast::Ident, span: Span, header: u32, body: &Block) {
        self.open_scope();
        let d = self.new_def(var, DefKind::LoopVar, span, (header, span.end));
        self.define(d);
        self.block(body, (header, span.end), false);
        self.close_scope();
    }

    fn robot(&mut self, r: &RobotStmt) {
        for e in r.values() {
            self.expr(e);
        }
    }

    fn name(&mut self, name: &str, span: Span) {
        if let Some(id) = self.lookup(name) {
            self.reference(span, Target::Def(id));
        } else if crate::stdlib::builtin(name).is_some() {
            self.reference(span, Target::Builtin(name.to_string()));
        }
    }

    fn expr(&mut self, e: &Expr) {
        if self.depth >= MAX_DEPTH {
            return;
        }
        self.depth += 1;
        match &e.kind {
            ExprKind::Name(n) => self.name(n, e.span),
            ExprKind::List(items) => items.iter().for_each(|x| self.expr(x)),
            ExprKind::Map(kvs) => kvs.iter().for_each(|(k, v)| {
                self.expr(k);
                self.expr(v);
            }),
            ExprKind::Unary(_, x) => self.expr(x),
            ExprKind::Binary(..) => {
                // A left-leaning chain, walked in a loop: a flat chain of
                // any length is one level deep.
                let mut rights = Vec::new();
                let mut left = e;
                while let ExprKind::Binary(_, a, b) = &left.kind {
                    rights.push(&**b);
                    left = a;
                }
                self.expr(left);
                for r in rights.into_iter().rev() {
                    self.expr(r);
                }
            }
            ExprKind::Call(f, args) => {
                self.expr(f);
                args.iter().for_each(|a| self.expr(a));
            }
            ExprKind::Index(a, i) => {
                self.expr(a);
                self.expr(i);
            }
            ExprKind::Field(obj, field) => {
                self.expr(obj);
                if let ExprKind::Name(m) = &obj.kind {
                    let module = match self.lookup(m) {
                        Some(id) => self.defs.get(id).filter(|d| d.kind == DefKind::Module).map(|_| m),
                        None => crate::stdlib::module(m).map(|_| m),
                    };
                    if let Some(module) = module {
                        self.reference(
                            field.span,
                            Target::Member {
                                module: module.clone(),
                                member: field.name.clone(),
                            },
                        );
                    }
                }
            }
            ExprKind::Func(def) => self.function(def, None),
            ExprKind::Nil
            | ExprKind::Bool(_)
            | ExprKind::Int(_)
            | ExprKind::Float(_)
            | ExprKind::Str(_)
            | ExprKind::Error => {}
        }
        self.depth -= 1;
    }
}

/// Where a function's parameters and body can be named: from after its
/// parameter list (or its name) to its `end`.
fn body_region(def: &FuncDef) -> (u32, u32) {
    let start = def
        .params
        .last()
        .map(|p| p.span.end)
        .or(def.name.as_ref().map(|n| n.span.end))
        .unwrap_or(def.span.start);
    (start, def.span.end)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn analyse(text: &str) -> Analysis {
        Analysis::new(text, None, &|_| None)
    }

    /// The definition the name at the `n`-th occurrence of `word` names.
    fn target_of(a: &Analysis, text: &str, word: &str, n: usize) -> Option<Target> {
        let at = text.match_indices(word).nth(n).map(|(i, _)| i)?;
        a.at(at + 1).map(|r| r.target.clone())
    }

    fn def_line(a: &Analysis, t: Option<Target>) -> Option<(DefKind, u32)> {
        match t? {
            Target::Def(id) => a.defs.get(id).map(|d| (d.kind, d.name_span.start)),
            _ => None,
        }
    }

    #[test]
    fn names_resolve_by_the_scope_rules() {
        let text =
            "let x = 1\nfunc f(x)\n  return x + y\nend\nlet y = f(x)\nfor i = 1 to 3 do print(i) end\n";
        let a = analyse(text);
        let x_top = text.find("x =").map(|i| i as u32);
        let param = text.find("f(x)").map(|i| i as u32 + 2);
        // Inside f, x is the parameter; y is the top-level y declared below
        // (a hoisted function sees every variable of its block).
        assert_eq!(
            def_line(&a, target_of(&a, text, "x", 2)),
            param.map(|p| (DefKind::Param, p))
        );
        assert_eq!(
            def_line(&a, target_of(&a, text, "y", 0)),
            text.find("y =").map(|i| (DefKind::Var, i as u32))
        );
        // Below, x is the top-level one; f the function.
        assert_eq!(
            def_line(&a, target_of(&a, text, "x", 3)),
            x_top.map(|p| (DefKind::Var, p))
        );
        assert_eq!(
            def_line(&a, target_of(&a, text, "f", 1)),
            text.find("f(").map(|i| (DefKind::Func, i as u32))
        );
        assert_eq!(
            target_of(&a, text, "print", 0),
            Some(Target::Builtin("print".into()))
        );
        assert_eq!(
            def_line(&a, target_of(&a, text, "i)", 0)).map(|d| d.0),
            Some(DefKind::LoopVar)
        );
    }

    #[test]
    fn macros_and_constants_are_definitions_too() {
        let text = "const MAX = 3\nmacro Wave\n  move 1 to MAX\nend\nwave 2\nprint(max)\n";
        let a = analyse(text);
        let max_decl = text.find("MAX =").map(|i| i as u32);
        let wave_decl = text.find("Wave").map(|i| i as u32);
        // `MAX` inside the macro and `max` below (names fold case) are the
        // constant; `wave 2` is the macro `Wave`.
        assert_eq!(
            def_line(&a, target_of(&a, text, "MAX", 1)),
            max_decl.map(|p| (DefKind::Const, p))
        );
        assert_eq!(
            def_line(&a, target_of(&a, text, "max)", 0)),
            max_decl.map(|p| (DefKind::Const, p))
        );
        assert_eq!(
            def_line(&a, target_of(&a, text, "wave 2", 0)),
            wave_decl.map(|p| (DefKind::Macro, p))
        );
    }

    #[test]
    fn visible_names_follow_blocks() {
        let text = "let a = 1\nif a then\n  let b = 2\n  \nend\n\nfunc g(p)\n  \nend\nlet c = 3\n";
        let a = analyse(text);
        let names = |at: usize| {
            let mut v: Vec<String> = a.visible_at(at).into_iter().map(|(n, _)| n).collect();
            v.sort();
            v
        };
        let in_if = text.find("  \nend").unwrap_or(0) + 1;
        assert_eq!(names(in_if), ["a", "b", "g"]);
        let after_if = text.find("\n\nfunc").unwrap_or(0) + 1;
        assert_eq!(names(after_if), ["a", "g"]);
        let in_g = text.find("  \nend\nlet c").unwrap_or(0) + 1;
        assert_eq!(names(in_g), ["a", "c", "g", "p"]);
    }

    #[test]
    fn members_modules_and_imports() {
        let text = "import msg\nmsg.send(\"a\", \"k\", 1)\nimport \"lib.rsx\"\nprint(area(1, 2))\n";
        let lib = "# Area.\nfunc area(w, h)\n  return w * h\nend\nlet _private = 1\n";
        let a = Analysis::new(text, Some(Path::new("/p/main.rsx")), &|p| {
            (p == Path::new("/p/lib.rsx")).then(|| lib.to_string())
        });
        assert_eq!(
            target_of(&a, text, "send", 0),
            Some(Target::Member {
                module: "msg".into(),
                member: "send".into()
            })
        );
        assert_eq!(
            def_line(&a, target_of(&a, text, "msg", 1)).map(|d| d.0),
            Some(DefKind::Module)
        );
        assert_eq!(
            target_of(&a, text, "lib.rsx", 0),
            Some(Target::File(PathBuf::from("/p/lib.rsx")))
        );
        let Some(Target::Def(id)) = target_of(&a, text, "area", 0) else {
            panic!("area is not found")
        };
        let d = &a.defs[id];
        assert_eq!(
            (d.kind, a.spelled(d.name_span), d.params.clone()),
            (DefKind::Func, "area", vec!["w".into(), "h".into()])
        );
        assert!(!a.visible_at(0).iter().any(|(n, _)| n == "_private"));
    }

    #[test]
    fn a_flat_chain_of_a_hundred_thousand_terms_is_walked_in_a_loop() {
        let text = format!("let x = 1\nprint({}x)\n", "x + ".repeat(100_000));
        let a = analyse(&text);
        assert_eq!(
            a.refs.iter().filter(|r| r.target == Target::Def(0)).count(),
            100_002
        );
    }

    #[test]
    fn a_half_typed_program_still_gives_its_declared_names() {
        let text = "func area(width, h\nlet speed = \n";
        let a = analyse(text);
        assert!(a.parse_errors);
        assert_eq!(a.declared_words, ["area", "h", "speed", "width"]);
    }
}
