//! Name resolution: the syntax tree becomes the slot-addressed [`ir`].
//!
//! The resolver binds every name (frame slot, captured cell, global slot,
//! macro, module member or builtin), hoists top-level `func` and `macro`
//! definitions (and the `func`s of every block, `hoist.rs`), loads imported
//! modules and files (files through the [`Loader`] it is given: it reads
//! nothing itself), and reports the static
//! errors: undeclared names (with a did-you-mean hint), assignment to
//! constants, `break`/`continue` outside loops, `return` outside functions,
//! duplicate definitions and macros that call themselves.
//!
//! A [`Resolver`] keeps its global namespace between calls, so the REPL can
//! resolve one entry at a time against everything defined before.
//!
//! [`ir`]: crate::ir

mod captures;
mod expr;
mod hoist;
mod library;
mod loader;
mod robot;
mod scope;
mod stmt;

pub use library::{Library, StdModule};
pub use loader::{Loader, NoFiles};

use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};
use std::rc::Rc;

use crate::ast::{self, Block, StmtKind};
use crate::diag::Diagnostic;
use crate::ir::{Capture, LocalName, MacroProto, Names, Place, Stmt};
use crate::sig::NativeSig;
use crate::source::{FileId, SourceMap, Span};

use scope::{Local, Scope};

/// What a top-level name is bound to.
#[derive(Clone, Debug)]
pub enum Binding {
    Var { slot: u32, constant: bool, span: Span },
    Func { slot: u32, span: Span },
    Macro { id: u32, span: Span },
    Module { id: u32 },
    Native(&'static NativeSig),
}

/// The top-level names of one file (a program, a module, the REPL).
#[derive(Clone, Debug, Default)]
pub struct Namespace {
    pub names: HashMap<String, Binding>,
    /// Natives private to a standard-library module.
    pub natives: &'static [&'static NativeSig],
    /// The names an `import "file.rsx"` brought, with the file as written.
    pub imported: HashMap<String, String>,
}

/// A loaded module: its names, and what it exports.
#[derive(Debug)]
pub struct ModuleInfo {
    pub name: String,
    pub exports: HashMap<String, Binding>,
}

/// The resolved top-level code of a module, run once on first import.
#[derive(Debug)]
pub struct ModuleInit {
    pub id: u32,
    pub body: Vec<Stmt>,
    pub nslots: u32,
    pub names: Names,
}

/// One resolved program (or REPL entry), ready for the interpreter.
#[derive(Debug)]
pub struct Chunk {
    pub body: Vec<Stmt>,
    pub nslots: u32,
    /// The names of its top-level code's variables (for the debugger).
    pub names: Names,
    /// Total number of global slots after this chunk.
    pub globals: u32,
    pub macros: Vec<(u32, Rc<MacroProto>)>,
    pub modules: Vec<ModuleInit>,
    /// Warnings: what is legal but almost certainly not meant (a statement
    /// that computes a value and drops it). The program runs anyway.
    pub warnings: Vec<Diagnostic>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum FnKind {
    Main,
    Func,
    Macro,
}

#[derive(Debug)]
struct FnCtx {
    kind: FnKind,
    scopes: Vec<Scope>,
    next_slot: u32,
    max_slot: u32,
    captured: HashSet<String>,
    /// Scopes that belong to the top level itself: 1 when the top-level
    /// variables of a program live in registers (`scopes[0]`), else 0.
    top_scopes: usize,
    /// For such a program: the names its functions and macros use, whose
    /// top-level variables stay global.
    shared: HashSet<String>,
    upvals: Vec<(String, Capture, bool)>,
    loop_depth: u32,
    /// The variables of the scopes closed so far (for the debugger).
    names: Vec<LocalName>,
    /// The end of the last statement resolved here (a closing scope's
    /// variables are visible up to it).
    last_end: u32,
}

impl FnCtx {
    fn new(kind: FnKind, captured: HashSet<String>) -> FnCtx {
        FnCtx {
            kind,
            scopes: Vec::new(),
            next_slot: 0,
            max_slot: 0,
            captured,
            top_scopes: 0,
            shared: HashSet::new(),
            upvals: Vec::new(),
            loop_depth: 0,
            names: Vec::new(),
            last_end: 0,
        }
    }

    /// The names of its variables (the scopes still open are visible to
    /// the end) and upvalues, once it is resolved.
    fn into_names(mut self) -> Names {
        for scope in std::mem::take(&mut self.scopes) {
            close_scope(&mut self.names, &scope, u32::MAX);
        }
        Names {
            locals: self.names,
            upvals: self.upvals.into_iter().map(|(n, _, _)| n).collect(),
        }
    }

    fn lookup(&self, name: &str) -> Option<&Local> {
        self.scopes
            .iter()
            .rev()
            .find_map(|s| s.all(name).rev().find(|l| !l.hidden))
    }
}

/// Records the variables of a scope that closes at byte `to` (hoisted
/// names never declared are left out).
fn close_scope(names: &mut Vec<LocalName>, scope: &Scope, to: u32) {
    for l in scope.iter() {
        if !l.hidden {
            names.push(LocalName {
                name: l.name.clone(),
                slot: l.slot,
                boxed: l.boxed,
                from: l.span,
                to,
            });
        }
    }
}

/// How a name resolved.
enum Found {
    Place(Place, bool),
    Binding(Binding),
}

/// Where a file being resolved lives (for relative imports).
struct FileFrame {
    dir: Option<PathBuf>,
    ns: Namespace,
    defined: HashSet<String>,
    /// An import of this file failed (and said so): names it would have
    /// brought are not reported as undeclared as well.
    broken_import: bool,
}

/// A saved main namespace (see [`Resolver::checkpoint`]).
#[derive(Clone, Debug)]
pub struct Checkpoint(Namespace);

pub struct Resolver {
    /// The main namespace (program or REPL session).
    main: Namespace,
    next_global: u32,
    next_macro: u32,
    modules: Vec<ModuleInfo>,
    module_keys: HashMap<String, u32>,
    /// Reads the files `import "file.rsx"` names.
    loader: Box<dyn Loader>,
    /// The builtins and the standard modules.
    library: &'static Library,
    /// The files being resolved, outermost first: their key and their name
    /// as shown (for the chain of an import cycle).
    loading: Vec<(String, String)>,
    // Per-call state.
    files: Vec<FileFrame>,
    fns: Vec<FnCtx>,
    diags: Vec<Diagnostic>,
    out_macros: Vec<(u32, Rc<MacroProto>)>,
    out_modules: Vec<ModuleInit>,
    macro_calls: HashMap<u32, Vec<(u32, Span)>>,
    macro_names: HashMap<u32, (String, Span)>,
    current_macro: Option<u32>,
    impure_macros: HashSet<u32>,
    /// The number of parameters of each top-level `func`, by its global
    /// slot: a call by name is checked before the program runs.
    func_arity: HashMap<u32, usize>,
    /// Every name reported undeclared, with the use (see
    /// [`Resolver::errors_beside_syntax_errors`]).
    undeclared_log: Vec<(String, Span)>,
    /// See [`Chunk::warnings`].
    warnings: Vec<Diagnostic>,
    depth: u32,
    /// The nesting limit was reported for the current top-level statement.
    too_deep: bool,
    /// The text of every file resolved so far, to quote names as spelled.
    texts: HashMap<FileId, Rc<str>>,
    /// Resolving one whole program (not a REPL session): see
    /// [`Resolver::for_program`].
    program: bool,
}

/// Deepest nesting of statements and expressions the resolver accepts: a
/// backstop. The nesting rule (`parser::nesting`) refuses text deeper than
/// `MAX_NESTING` levels before it is parsed, and a level of text is at
/// most two of the syntax tree (an anonymous function: the expression and
/// its body), so text the rule accepts stays well below this.
const MAX_DEPTH: u32 = 4 * crate::parser::MAX_NESTING as u32;

/// How many of a program's top-level variables live in registers of its
/// main code (the fast place); the ones declared after them are globals,
/// so a file of very many `let`s runs rather than overflow the register
/// file (`vm::lower`'s limit, which temporaries and block variables share).
const TOP_REGISTERS: u32 = 16_384;

impl Resolver {
    /// A resolver for a REPL session (or anything resolved a piece at a
    /// time) that binds the natives of `library`.
    pub fn new(library: &'static Library) -> Resolver {
        Resolver {
            main: Namespace::default(),
            next_global: 0,
            next_macro: 0,
            modules: Vec::new(),
            module_keys: HashMap::new(),
            loader: Box::new(NoFiles),
            library,
            loading: Vec::new(),
            files: Vec::new(),
            fns: Vec::new(),
            diags: Vec::new(),
            out_macros: Vec::new(),
            out_modules: Vec::new(),
            macro_calls: HashMap::new(),
            macro_names: HashMap::new(),
            current_macro: None,
            impure_macros: HashSet::new(),
            func_arity: HashMap::new(),
            undeclared_log: Vec::new(),
            warnings: Vec::new(),
            depth: 0,
            too_deep: false,
            texts: HashMap::new(),
            program: false,
        }
    }

    /// A resolver for one whole program. Its top-level variables that no
    /// function or macro names live in registers of the main frame, like
    /// the locals of a function (a REPL session keeps every top-level
    /// variable global: a later entry may use it).
    pub fn for_program(library: &'static Library) -> Resolver {
        Resolver {
            program: true,
            ..Resolver::new(library)
        }
    }

    /// Every name defined at the top level so far (REPL completion).
    pub fn global_names(&self) -> Vec<String> {
        let mut v: Vec<String> = self.main.names.keys().cloned().collect();
        v.sort();
        v
    }

    /// The top-level variables and functions, with their global slots and
    /// where they are defined (the debugger's globals), by name.
    pub fn global_slots(&self) -> Vec<(String, u32, Span)> {
        let mut v: Vec<(String, u32, Span)> = self
            .main
            .names
            .iter()
            .filter_map(|(n, b)| match b {
                Binding::Var { slot, span, .. } | Binding::Func { slot, span } => {
                    Some((n.clone(), *slot, *span))
                }
                _ => None,
            })
            .collect();
        v.sort_by(|a, b| a.0.cmp(&b.0));
        v
    }

    /// Makes `name` a top-level variable with a global slot of its own
    /// (the debugger evaluates an expression with the stopped frame's
    /// variables put there); undone by [`rollback`](Resolver::rollback).
    pub fn bind_for_debug(&mut self, name: &str) -> u32 {
        let slot = self.new_global();
        self.main.names.insert(
            name.to_string(),
            Binding::Var {
                slot,
                constant: false,
                span: Span::default(),
            },
        );
        slot
    }

    /// Whether the standard module `name` has been imported.
    pub fn imports_module(&self, name: &str) -> bool {
        self.module_keys.contains_key(&format!("std:{name}"))
    }

    /// Members a module exports (REPL completion).
    pub fn module_members(&self, module: &str) -> Vec<String> {
        let mut v: Vec<String> = self
            .modules
            .iter()
            .filter(|m| m.name == module)
            .flat_map(|m| m.exports.keys().cloned())
            .collect();
        v.sort();
        v
    }

    /// The top-level names as they are now (REPL: an entry that fails at
    /// run time is rolled back to this).
    pub fn checkpoint(&self) -> Checkpoint {
        Checkpoint(self.main.clone())
    }

    /// Goes back to the names of a [`checkpoint`](Resolver::checkpoint).
    pub fn rollback(&mut self, checkpoint: Checkpoint) {
        self.main = checkpoint.0;
    }

    /// The errors worth reporting beside the syntax errors of a program
    /// whose parse failed: those of the files it imports, and the names it
    /// uses that are declared nowhere. `block` is what the parser
    /// recovered; a name is reported only when every place the text names
    /// it is a use the resolver found undeclared, so a declaration lost in
    /// a statement that did not parse never makes a false report.
    pub fn errors_beside_syntax_errors(
        mut self,
        block: &Block,
        file: FileId,
        sources: &mut SourceMap,
    ) -> Vec<Diagnostic> {
        self.undeclared_log.clear();
        let diags = match self.resolve_main(block, file, sources) {
            Ok(_) => return Vec::new(),
            Err(diags) => diags,
        };
        let mut uses: HashMap<String, usize> = HashMap::new();
        if let Some(f) = sources.get(file) {
            for (tok, _) in crate::lexer::lex(&f.text, file).0 {
                if let crate::lexer::Token::Ident(name) = tok {
                    *uses.entry(name).or_default() += 1;
                }
            }
        }
        let mut reported: HashMap<&str, usize> = HashMap::new();
        for (name, _) in &self.undeclared_log {
            *reported.entry(name.as_str()).or_default() += 1;
        }
        let undeclared: HashSet<Span> = self
            .undeclared_log
            .iter()
            .filter(|(name, _)| uses.get(name) == reported.get(name.as_str()))
            .map(|(_, span)| *span)
            .collect();
        diags
            .into_iter()
            .filter(|d| d.span.is_some_and(|s| s.file != file || undeclared.contains(&s)))
            .collect()
    }

    /// Resolves a whole program (or one REPL entry) against the main
    /// namespace. On error nothing of it is kept.
    pub fn resolve_main(
        &mut self,
        block: &Block,
        file: FileId,
        sources: &mut SourceMap,
    ) -> Result<Chunk, Vec<Diagnostic>> {
        let saved = self.main.clone();
        if let Some(f) = sources.get(file) {
            self.texts.insert(file, f.text.clone());
        }
        let dir = sources
            .get(file)
            .and_then(|f| f.path.as_ref())
            .and_then(|p| p.parent().map(Path::to_path_buf));
        self.diags.clear();
        self.warnings.clear();
        self.out_macros.clear();
        self.out_modules.clear();
        self.macro_calls.clear();
        self.macro_names.clear();
        let ns = std::mem::take(&mut self.main);
        self.files.push(FileFrame {
            dir,
            ns,
            defined: HashSet::new(),
            broken_import: false,
        });
        // A file the program imports may not import the program again.
        let main_key = sources.get(file).and_then(|f| {
            let path = f.path.as_ref()?;
            Some((self.file_key(path), f.name.to_string()))
        });
        let loading = main_key.is_some();
        self.loading.extend(main_key);
        let (body, nslots, names) = self.resolve_file_body(block, sources);
        if loading {
            self.loading.pop();
        }
        let frame = self.files.pop();
        self.main = frame.map(|f| f.ns).unwrap_or_default();
        self.check_macro_cycles();
        let mut warnings = std::mem::take(&mut self.warnings);
        warnings.sort_by_key(|d| d.span.map(|s| (s.file, s.start)));
        if self.diags.is_empty() {
            Ok(Chunk {
                body,
                nslots,
                names,
                globals: self.next_global,
                macros: std::mem::take(&mut self.out_macros),
                modules: std::mem::take(&mut self.out_modules),
                warnings,
            })
        } else {
            self.main = saved;
            let mut d = std::mem::take(&mut self.diags);
            d.extend(warnings);
            d.sort_by_key(|d| d.span.map(|s| (s.file, s.start)));
            Err(d)
        }
    }

    /// Resolves the top level of the file on top of `self.files`:
    /// hoists definitions, resolves statements in order, then the bodies of
    /// top-level functions and macros (which see every global).
    fn resolve_file_body(&mut self, block: &Block, sources: &mut SourceMap) -> (Vec<Stmt>, u32, Names) {
        let captured = captures::names_in_nested_functions(block);
        let mut main = FnCtx::new(FnKind::Main, captured);
        if self.program && self.files.len() == 1 {
            main.shared = captures::names_in_definitions(block);
            main.top_scopes = 1;
            main.scopes.push(Scope::default());
        }
        self.fns.push(main);
        let mut hoisted: Vec<Stmt> = Vec::new();
        let mut deferred_funcs: Vec<(u32, Rc<ast::FuncDef>)> = Vec::new();
        let mut deferred_macros: Vec<(u32, Rc<ast::MacroDef>)> = Vec::new();
        for s in block {
            match &s.kind {
                StmtKind::Func(def) => {
                    if let Some(name) = &def.name {
                        let slot = self.new_global();
                        self.func_arity.insert(slot, def.params.len());
                        if self.define_top(
                            name,
                            Binding::Func {
                                slot,
                                span: name.span,
                            },
                        ) {
                            deferred_funcs.push((slot, def.clone()));
                        }
                    }
                }
                StmtKind::Macro(def) => {
                    let id = self.next_macro;
                    self.next_macro += 1;
                    if self.define_top(
                        &def.name,
                        Binding::Macro {
                            id,
                            span: def.name.span,
                        },
                    ) {
                        let shown = self.spelled(&def.name.name, def.name.span);
                        self.macro_names.insert(id, (shown, def.name.span));
                        deferred_macros.push((id, def.clone()));
                    }
                }
                _ => {}
            }
        }
        let mut body = Vec::new();
        for s in block {
            match &s.kind {
                StmtKind::Func(_) | StmtKind::Macro(_) => {}
                StmtKind::Import(target) => {
                    if let Some(st) = self.import(target, s.span, sources) {
                        body.push(st);
                    }
                }
                _ => self.stmt(s, &mut body),
            }
        }
        for (slot, def) in deferred_funcs {
            let closure = self.function(&def);
            hoisted.push(Stmt::Let(Place::Global(slot), closure));
        }
        let mut protos: Vec<(u32, MacroProto)> = Vec::new();
        for (id, def) in deferred_macros {
            self.current_macro = Some(id);
            let mut proto = self.macro_body(&def);
            self.current_macro = None;
            if self.impure_macros.contains(&id) {
                proto.plain = false;
            }
            protos.push((id, proto));
        }
        // A macro stays plain only if every macro it calls is plain too
        // (a fixpoint: demote until nothing changes).
        loop {
            let plain: HashSet<u32> = protos
                .iter()
                .filter(|(_, p)| p.plain)
                .map(|(id, _)| *id)
                .collect();
            let mut changed = false;
            for (id, p) in protos.iter_mut() {
                if p.plain {
                    let calls = self.macro_calls.get(id).map(Vec::as_slice).unwrap_or(&[]);
                    if calls.iter().any(|(callee, _)| !plain.contains(callee)) {
                        p.plain = false;
                        changed = true;
                    }
                }
            }
            if !changed {
                break;
            }
        }
        for (id, proto) in protos {
            self.out_macros.push((id, Rc::new(proto)));
        }
        let ctx = self.fns.pop();
        hoisted.extend(body);
        match ctx {
            Some(c) => (hoisted, c.max_slot, c.into_names()),
            None => (hoisted, 0, Names::default()),
        }
    }

    fn new_global(&mut self) -> u32 {
        let slot = self.next_global;
        self.next_global += 1;
        slot
    }

    // Never empty: a file frame is pushed for the whole of every resolve call.
    #[allow(clippy::indexing_slicing)]
    fn ns(&mut self) -> &mut FileFrame {
        let last = self.files.len().saturating_sub(1);
        &mut self.files[last]
    }

    /// Declares a top-level definition; false (and a diagnostic) when the
    /// name is already defined in this file.
    fn define_top(&mut self, name: &ast::Ident, binding: Binding) -> bool {
        let frame = self.ns();
        if frame.defined.contains(&name.name) {
            let prev = frame.ns.names.get(&name.name).and_then(binding_span);
            let shown = self.spelled(&name.name, name.span);
            let mut d = Diagnostic::error(format!("`{shown}` is defined twice"), name.span)
                .with_label("second definition");
            if let Some(p) = prev {
                d = d.with_secondary(p, "first defined here");
            }
            self.diags.push(d.with_hint("rename one of them"));
            return false;
        }
        frame.defined.insert(name.name.clone());
        frame.ns.names.insert(name.name.clone(), binding);
        true
    }

    fn error(&mut self, d: Diagnostic) {
        self.diags.push(d);
    }

    // Never empty: the main function context is pushed before anything resolves.
    #[allow(clippy::indexing_slicing)]
    fn ctx(&mut self) -> &mut FnCtx {
        let last = self.fns.len().saturating_sub(1);
        &mut self.fns[last]
    }

    fn push_scope(&mut self) {
        self.ctx().scopes.push(Scope::default());
    }

    fn pop_scope(&mut self) {
        let ctx = self.ctx();
        if let Some(scope) = ctx.scopes.pop() {
            if let Some(first) = scope.iter().map(|l| l.slot).min() {
                ctx.next_slot = first;
            }
            close_scope(&mut ctx.names, &scope, ctx.last_end);
        }
    }

    /// True when declarations go to the global namespace (the top level of
    /// a file, outside any block).
    fn at_top_level(&self) -> bool {
        self.fns.len() == 1 && self.fns.last().is_some_and(|c| c.scopes.len() == c.top_scopes)
    }

    /// Declares a variable; returns the place to initialise.
    fn declare(&mut self, name: &ast::Ident, constant: bool) -> Place {
        if self.at_top_level() {
            if let Some(path) = self.ns().ns.imported.get(&name.name).cloned() {
                // As a `let` above the import is (order does not matter).
                let shown = self.spelled(&name.name, name.span);
                self.error(
                    Diagnostic::error(
                        format!("`{shown}` is defined both in this file and in \"{path}\""),
                        name.span,
                    )
                    .with_label(format!("\"{path}\" defines it"))
                    .with_hint("give it another name; assigning the imported variable changes it"),
                );
                return Place::Global(self.new_global());
            }
            let existing = self.ns().ns.names.get(&name.name).cloned();
            match existing {
                Some(Binding::Var {
                    slot,
                    constant: was_const,
                    span,
                }) => {
                    if was_const {
                        self.constant_declared_again(name, span);
                    }
                    // A second `let` in this file makes a new variable: a
                    // function made before it keeps the first. (A REPL
                    // entry's `let` of an earlier entry's name sets it.)
                    let slot = if self.ns().defined.contains(&name.name) {
                        self.new_global()
                    } else {
                        slot
                    };
                    self.ns().defined.insert(name.name.clone());
                    self.ns().ns.names.insert(
                        name.name.clone(),
                        Binding::Var {
                            slot,
                            constant,
                            span: name.span,
                        },
                    );
                    return Place::Global(slot);
                }
                Some(b @ (Binding::Func { .. } | Binding::Macro { .. }))
                    if self.ns().defined.contains(&name.name) =>
                {
                    let shown = self.spelled(&name.name, name.span);
                    let mut d = Diagnostic::error(
                        format!("`{shown}` is already defined as a {}", binding_kind(&b)),
                        name.span,
                    );
                    if let Some(s) = binding_span(&b) {
                        d = d.with_secondary(s, "defined here");
                    }
                    self.error(d);
                }
                Some(Binding::Module { .. }) => {
                    let shown = self.spelled(&name.name, name.span);
                    self.error(
                        Diagnostic::error(
                            format!("`{shown}` is the name of a module this file imports"),
                            name.span,
                        )
                        .with_label("this would hide the module")
                        .with_hint("give the variable another name"),
                    );
                }
                None if self.register_at_top(&name.name) => return self.declare_top_register(name, constant),
                _ => {}
            }
            let slot = self.new_global();
            self.ns().defined.insert(name.name.clone());
            self.ns().ns.names.insert(
                name.name.clone(),
                Binding::Var {
                    slot,
                    constant,
                    span: name.span,
                },
            );
            return Place::Global(slot);
        }
        if let Some(func) = self.same_scope_func(&name.name) {
            let shown = self.spelled(&name.name, name.span);
            self.error(
                Diagnostic::error(format!("`{shown}` is already defined as a function"), name.span)
                    .with_secondary(func, "defined here"),
            );
        }
        let ctx = self.ctx();
        let boxed = ctx.captured.contains(&name.name);
        // Same scope: the new declaration takes the cell reserved for it
        // when the block started (`hoist.rs`), or reuses the slot (a new
        // cell when it is boxed).
        if let Some(scope) = ctx.scopes.last_mut() {
            let reserved = scope.all(&name.name).any(|l| l.hidden);
            let found = match reserved {
                true => scope.find_mut_where(&name.name, |l| l.hidden),
                false => scope.find_mut(&name.name),
            };
            if let Some(l) = found {
                l.constant = constant;
                l.boxed = boxed;
                l.hidden = false;
                l.func = false;
                return if boxed {
                    Place::Cell(l.slot)
                } else {
                    Place::Local(l.slot)
                };
            }
        }
        let slot = ctx.next_slot;
        ctx.next_slot += 1;
        ctx.max_slot = ctx.max_slot.max(ctx.next_slot);
        if ctx.scopes.is_empty() {
            ctx.scopes.push(Scope::default());
        }
        if let Some(scope) = ctx.scopes.last_mut() {
            scope.push(Local {
                name: name.name.clone(),
                slot,
                boxed,
                constant,
                span: name.span,
                hidden: false,
                func: false,
                precelled: false,
            });
        }
        if boxed {
            Place::Cell(slot)
        } else {
            Place::Local(slot)
        }
    }

    /// Whether a new top-level variable `name` lives in a register.
    fn register_at_top(&self, name: &str) -> bool {
        self.fns
            .last()
            .is_some_and(|c| c.top_scopes == 1 && !c.shared.contains(name) && c.next_slot < TOP_REGISTERS)
    }

    /// A top-level variable of that name living in a register, as a
    /// binding (for the messages about a name already taken).
    fn top_register(&self, name: &str) -> Option<Binding> {
        let ctx = self.fns.first().filter(|c| c.top_scopes == 1)?;
        let l = ctx.scopes.first()?.find(name)?;
        Some(Binding::Var {
            slot: l.slot,
            constant: l.constant,
            span: l.span,
        })
    }

    /// The error for a second `let` of a top-level constant.
    fn constant_declared_again(&mut self, name: &ast::Ident, first: Span) {
        let shown = self.spelled(&name.name, name.span);
        self.error(
            Diagnostic::error(
                format!("`{shown}` is a constant and cannot be declared again"),
                name.span,
            )
            .with_secondary(first, "declared here"),
        );
    }

    /// Declares a top-level variable that lives in a register of the main
    /// frame (the top-level scope, `scopes[0]`).
    fn declare_top_register(&mut self, name: &ast::Ident, constant: bool) -> Place {
        self.ns().defined.insert(name.name.clone());
        let earlier = self
            .ctx()
            .scopes
            .first()
            .and_then(|s| s.find(&name.name))
            .map(|l| (l.constant, l.span));
        if let Some((true, span)) = earlier {
            self.constant_declared_again(name, span);
        }
        let ctx = self.ctx();
        if let Some(l) = ctx.scopes.first_mut().and_then(|s| s.find_mut(&name.name)) {
            l.constant = constant;
            l.span = name.span;
            return Place::Local(l.slot);
        }
        let slot = ctx.next_slot;
        ctx.next_slot += 1;
        ctx.max_slot = ctx.max_slot.max(ctx.next_slot);
        if let Some(scope) = ctx.scopes.first_mut() {
            scope.push(Local {
                name: name.name.clone(),
                slot,
                boxed: false,
                constant,
                span: name.span,
                hidden: false,
                func: false,
                precelled: false,
            });
        }
        Place::Local(slot)
    }

    /// Finds a variable in function context `k` or the ones enclosing it,
    /// adding upvalues on the way.
    fn find_var(&mut self, k: usize, name: &str) -> Option<(Place, bool)> {
        let f = self.fns.get(k)?;
        if let Some(l) = f.lookup(name) {
            let place = if l.boxed {
                Place::Cell(l.slot)
            } else {
                Place::Local(l.slot)
            };
            return Some((place, l.constant));
        }
        if let Some((i, (_, _, constant))) = f.upvals.iter().enumerate().find(|(_, (n, _, _))| n == name) {
            return Some((Place::Upval(i as u32), *constant));
        }
        if k == 0 {
            return None;
        }
        let (outer, constant) = self.find_var(k - 1, name)?;
        let capture = match outer {
            Place::Cell(slot) => Capture::Cell(slot),
            Place::Upval(i) => Capture::Upval(i),
            // Not boxed: cannot happen (every name used in a nested function
            // is boxed), and globals are never found here.
            Place::Local(_) | Place::Global(_) => return None,
        };
        let upvals = &mut self.fns.get_mut(k)?.upvals;
        upvals.push((name.to_string(), capture, constant));
        Some((Place::Upval((upvals.len() - 1) as u32), constant))
    }

    fn lookup(&mut self, name: &str) -> Option<Found> {
        let k = self.fns.len().checked_sub(1)?;
        if let Some((p, c)) = self.find_var(k, name) {
            return Some(Found::Place(p, c));
        }
        let frame = self.files.last()?;
        if let Some(b) = frame.ns.names.get(name) {
            return Some(match b {
                Binding::Var { slot, constant, .. } => Found::Place(Place::Global(*slot), *constant),
                other => Found::Binding(other.clone()),
            });
        }
        if let Some(&n) = frame.ns.natives.iter().find(|n| n.name == name) {
            return Some(Found::Binding(Binding::Native(n)));
        }
        self.library
            .builtin(name)
            .map(|n| Found::Binding(Binding::Native(n)))
    }

    /// Names visible here, for did-you-mean hints.
    fn visible_names(&self) -> Vec<String> {
        let mut names: Vec<String> = Vec::new();
        for ctx in &self.fns {
            for scope in &ctx.scopes {
                names.extend(scope.iter().filter(|l| !l.hidden).map(|l| l.name.clone()));
            }
        }
        if let Some(frame) = self.files.last() {
            names.extend(frame.ns.names.keys().cloned());
            names.extend(frame.ns.natives.iter().map(|n| n.name.to_string()));
        }
        names.extend(self.library.builtins.iter().map(|n| n.name.to_string()));
        names
    }

    fn suggest(&self, name: &str) -> Option<String> {
        let mut best: Option<(f64, String)> = None;
        for cand in self.visible_names() {
            if cand == name {
                continue;
            }
            let score = strsim::jaro_winkler(name, &cand);
            if score > 0.8 && best.as_ref().is_none_or(|(s, _)| score > *s) {
                best = Some((score, cand));
            }
        }
        best.map(|(_, n)| format!("did you mean `{n}`?"))
    }

    fn undeclared(&mut self, name: &str, span: Span, what: Undeclared) {
        if self.files.last().is_some_and(|f| f.broken_import) {
            return;
        }
        self.undeclared_log.push((name.to_string(), span));
        let shown = self.spelled(name, span);
        let mut d = Diagnostic::error(format!("{} `{shown}` is not declared", what.word()), span)
            .with_label("not declared");
        let later = self.declared_later(name, span);
        if let Some((at, line)) = later {
            d = d.with_secondary(at, "declared here, after the use").with_hint(format!(
                "`{shown}` is declared on line {line}, below this use: a variable exists from its `let` on (move the `let` up)"
            ));
        } else if ["null", "none", "undefined", "nul", "nothing"].contains(&name) {
            d = d.with_hint("rsx writes `nil` for \"no value\"");
        } else if self.library.module(name).is_some() {
            d = d.with_hint(format!(
                "`{shown}` is a standard module: import it first: `import {name}`"
            ));
        } else if let Some(h) = self.suggest(name) {
            d = d.with_hint(h);
        } else if what == Undeclared::Variable {
            d = d.with_hint(format!("declare it first: `let {shown} = ...`"));
        }
        self.error(d);
    }

    /// The `let` or `const` of `name` in the file of `span`, after it, with
    /// its line: a variable used above its declaration.
    fn declared_later(&self, name: &str, span: Span) -> Option<(Span, usize)> {
        let text = self.texts.get(&span.file)?;
        let (tokens, _) = crate::lexer::lex(text, span.file);
        let at = tokens.windows(2).find_map(|w| match w {
            [(crate::lexer::Token::Let | crate::lexer::Token::Const, _), (crate::lexer::Token::Ident(n), s)]
                if n == name && s.start > span.start =>
            {
                Some(*s)
            }
            _ => None,
        })?;
        let line = text.get(..at.start as usize)?.matches('\n').count() + 1;
        Some((at, line))
    }

    /// A name as the user spelled it at `span` (the lexer folds names to
    /// lower case; messages quote them as written). Falls back to `name`
    /// when the span does not cover exactly that name.
    fn spelled(&self, name: &str, span: Span) -> String {
        self.texts
            .get(&span.file)
            .and_then(|t| t.get(span.range()))
            .filter(|s| s.eq_ignore_ascii_case(name))
            .unwrap_or(name)
            .to_string()
    }

    /// Whether the text right after `span` starts with `c` (no blank
    /// between): `lower(2)` rather than `lower (2)`.
    fn followed_by(&self, span: Span, c: char) -> bool {
        self.texts
            .get(&span.file)
            .and_then(|t| t.get(span.range().end..))
            .is_some_and(|rest| rest.starts_with(c))
    }

    fn enter(&mut self, span: Span) -> bool {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            // One report per top-level statement: the other branches that
            // go as deep are the same problem.
            if !self.too_deep {
                self.too_deep = true;
                self.error(
                    Diagnostic::error("this is nested too deeply", span).with_hint(format!(
                        "rsx accepts up to {MAX_DEPTH} levels of nested expressions and blocks"
                    )),
                );
            }
            return false;
        }
        true
    }

    fn leave(&mut self) {
        self.depth -= 1;
        if self.depth == 0 {
            self.too_deep = false;
        }
    }

    /// Detects macros that call themselves, directly or through others.
    fn check_macro_cycles(&mut self) {
        let ids: Vec<u32> = {
            let mut v: Vec<u32> = self.macro_calls.keys().copied().collect();
            v.sort();
            v
        };
        let mut reported: HashSet<u32> = HashSet::new();
        for start in ids {
            // Depth-first search for a path back to `start`.
            let mut stack: Vec<(u32, Vec<(u32, Span)>)> = vec![(start, Vec::new())];
            let mut seen: HashSet<u32> = HashSet::new();
            while let Some((m, path)) = stack.pop() {
                let calls = self.macro_calls.get(&m).cloned().unwrap_or_default();
                for (callee, span) in calls {
                    let mut p = path.clone();
                    p.push((callee, span));
                    if callee == start {
                        if reported.insert(start) {
                            self.report_cycle(start, &p);
                            // The other macros of this cycle are not
                            // reported again for the same cycle.
                            reported.extend(p.iter().map(|(id, _)| *id));
                        }
                        continue;
                    }
                    if seen.insert(callee) {
                        stack.push((callee, p));
                    }
                }
            }
        }
    }

    fn report_cycle(&mut self, start: u32, path: &[(u32, Span)]) {
        let name = |id: u32, r: &Resolver| r.macro_names.get(&id).map(|(n, _)| n.clone()).unwrap_or_default();
        let first_call = path.first().map(|(_, s)| *s);
        let Some(span) = first_call else { return };
        let start_name = name(start, self);
        let chain: Vec<String> = std::iter::once(start_name.clone())
            .chain(path.iter().map(|(id, _)| name(*id, self)))
            .collect();
        let msg = if path.len() == 1 {
            format!("macro `{start_name}` calls itself")
        } else {
            format!("macro `{start_name}` calls itself through {}", chain.join(" → "))
        };
        let mut d = Diagnostic::error(msg, span)
            .with_label("this call leads back to the macro")
            .with_note("Rascal: \"Cannot call the same macro in its own definition.\"");
        if let Some((_, def)) = self.macro_names.get(&start) {
            d = d.with_secondary(*def, "macro defined here");
        }
        d = d.with_hint("use a `func` for recursion, or a loop");
        self.error(d);
    }
}

fn binding_span(b: &Binding) -> Option<Span> {
    match b {
        Binding::Var { span, .. } | Binding::Func { span, .. } | Binding::Macro { span, .. } => Some(*span),
        _ => None,
    }
}

fn binding_kind(b: &Binding) -> &'static str {
    match b {
        Binding::Var { constant: true, .. } => "constant",
        Binding::Var { .. } => "variable",
        Binding::Func { .. } => "function",
        Binding::Macro { .. } => "macro",
        Binding::Module { .. } => "module",
        Binding::Native(_) => "builtin function",
    }
}

pub(crate) use stmt::ModuleSource;

impl Resolver {
    /// `import name` / `import "file.rsx"`: loads (once) and binds.
    fn import(&mut self, target: &ast::ImportTarget, span: Span, sources: &mut SourceMap) -> Option<Stmt> {
        if !self.at_top_level() {
            self.error(Diagnostic::error(
                "`import` is allowed only at the top level of a file",
                span,
            ));
            return None;
        }
        match target {
            ast::ImportTarget::Module(name) => {
                let library = self.library;
                let Some(def) = library.module(&name.name) else {
                    let shown = self.spelled(&name.name, name.span);
                    let mut d =
                        Diagnostic::error(format!("there is no standard module `{shown}`"), name.span);
                    let known: Vec<&str> = library.modules.iter().map(|m| m.name).collect();
                    d = d.with_hint(format!("the standard modules are {}", known.join(", ")));
                    self.error(d);
                    return None;
                };
                let taken = self
                    .ns()
                    .ns
                    .names
                    .get(&name.name)
                    .filter(|b| !matches!(b, Binding::Module { .. }))
                    .cloned()
                    .or_else(|| self.top_register(&name.name));
                if let Some(b) = taken {
                    let shown = self.spelled(&name.name, name.span);
                    let mut d = Diagnostic::error(
                        format!("`{shown}` is already a {} in this file", binding_kind(&b)),
                        name.span,
                    )
                    .with_label("the module would take its name")
                    .with_hint(format!(
                        "rename the {}: the module is always `{shown}`",
                        binding_kind(&b)
                    ));
                    if let Some(s) = binding_span(&b) {
                        d = d.with_secondary(s, "declared here");
                    }
                    self.error(d);
                    return None;
                }
                let key = format!("std:{}", def.name);
                let Some(id) = self.load_module(key, ModuleSource::Std(def), span, sources) else {
                    self.ns().broken_import = true;
                    return None;
                };
                let binding = Binding::Module { id };
                self.ns().ns.names.insert(name.name.clone(), binding);
                Some(Stmt::InitModule(id))
            }
            ast::ImportTarget::File(path, pspan) => {
                let base = self.files.last().and_then(|f| f.dir.clone()).unwrap_or_default();
                let full = base.join(path);
                let key = self.file_key(&full);
                let Some(id) = self.load_module(key, ModuleSource::File(full, path.clone()), *pspan, sources)
                else {
                    self.ns().broken_import = true;
                    return None;
                };
                let exports: Vec<(String, Binding)> = self
                    .modules
                    .get(id as usize)
                    .map(|m| m.exports.iter().map(|(k, v)| (k.clone(), v.clone())).collect())
                    .unwrap_or_default();
                for (name, b) in exports {
                    if self.ns().defined.contains(&name) {
                        let here = self.ns().ns.names.get(&name).and_then(binding_span);
                        let shown = here.map_or_else(|| name.clone(), |s| self.spelled(&name, s));
                        self.error(Diagnostic::error(
                            format!("`{shown}` is defined both in this file and in \"{path}\""),
                            *pspan,
                        ));
                        continue;
                    }
                    self.ns().ns.imported.insert(name.clone(), path.clone());
                    self.ns().ns.names.insert(name, b);
                }
                Some(Stmt::InitModule(id))
            }
        }
    }
}

/// What a name that is not declared was used as.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Undeclared {
    Variable,
    Function,
}

impl Undeclared {
    /// The word for it in the error.
    fn word(self) -> &'static str {
        match self {
            Undeclared::Variable => "variable",
            Undeclared::Function => "function",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The places the top-level `let`s of `src` initialise.
    fn lets(resolver: &mut Resolver, src: &str) -> Vec<Place> {
        let mut sources = SourceMap::new();
        let file = sources.add("t.rsx", None, src);
        let parsed = crate::parser::parse(src, file);
        assert!(parsed.diags.is_empty(), "{:?}", parsed.diags);
        let chunk = resolver.resolve_main(&parsed.block, file, &mut sources);
        let Ok(chunk) = chunk else { panic!("{chunk:?}") };
        chunk
            .body
            .iter()
            .filter_map(|s| match s {
                Stmt::Let(p, _) => Some(*p),
                _ => None,
            })
            .collect()
    }

    const SRC: &str =
        "let s = 0\nlet g = 1\nfunc f() return g end\nmacro m; print(h); end\nlet h = 2\nlet s = 3\n";

    #[test]
    fn a_programs_top_level_variables_live_in_registers_unless_a_definition_names_them() {
        let places = lets(&mut Resolver::for_program(crate::stdlib::library()), SRC);
        // The function first (hoisted), then s, g, h and s again.
        assert!(
            matches!(
                places.as_slice(),
                [
                    Place::Global(_),
                    Place::Local(a),
                    Place::Global(_),
                    Place::Global(_),
                    Place::Local(b)
                ] if a == b
            ),
            "{places:?}"
        );
    }

    /// Past `TOP_REGISTERS` top-level variables the rest are globals, and
    /// a program of that many `let`s runs (it used to overflow `main`'s
    /// registers).
    #[test]
    fn a_program_of_very_many_lets_keeps_the_first_in_registers_and_runs() {
        let n = TOP_REGISTERS as usize + 2;
        let mut src: String = (0..n).map(|i| format!("let v{i} = {i}\n")).collect();
        let places = lets(&mut Resolver::for_program(crate::stdlib::library()), &src);
        assert_eq!(places.len(), n);
        assert!(places[..TOP_REGISTERS as usize]
            .iter()
            .all(|p| matches!(p, Place::Local(_))));
        assert!(
            places[TOP_REGISTERS as usize..]
                .iter()
                .all(|p| matches!(p, Place::Global(_))),
            "{:?}",
            &places[TOP_REGISTERS as usize..]
        );
        src.push_str(&format!("v0 = v{} + v1\nprint(v0, v{})\n", n - 1, n - 2));
        let cap = crate::sink::Captured::new();
        let code = crate::run::run_program(
            &crate::run::Program {
                name: "lets.rsx".into(),
                path: None,
                text: src,
            },
            &crate::run::RunOptions::default(),
            cap.sinks(),
        );
        assert_eq!(code, 0, "{}", cap.err.contents());
        assert_eq!(cap.out.contents(), format!("{} {}\n", n, n - 2));
    }

    #[test]
    fn a_repl_session_keeps_every_top_level_variable_global() {
        let places = lets(&mut Resolver::new(crate::stdlib::library()), SRC);
        assert!(places.iter().all(|p| matches!(p, Place::Global(_))), "{places:?}");
    }
}
