//! Evaluating an expression in a stopped frame, and `set NAME = EXPR`.
//!
//! The text is parsed as one statement and resolved against the program's
//! names, with the frame's variables (its locals, the upvalues of its
//! closure, the top level's variables kept in registers) bound as globals
//! of their own holding their values; the chunk runs on top of the
//! stopped frames. Evaluating is read-only: it assigns no variable, and it
//! refuses motion statements and macro runs (a function it calls runs as
//! it would, and can change a list it is given). `set` assigns.

use crate::ast::StmtKind;
use crate::ir::Stmt;
use crate::value::Value;

use super::inspect::Stop;

/// What `set` and an evaluation say about text that is neither.
const NOT_AN_EXPRESSION: &str =
    "this is not an expression (evaluating changes nothing; `set NAME = EXPR` changes a variable)";

/// The value of `text` in frame `index`.
pub(super) fn evaluate(stop: &mut Stop<'_, '_>, index: usize, text: &str) -> Result<Value, String> {
    let text = text.trim();
    if text.is_empty() {
        return Err("there is nothing to evaluate".to_string());
    }
    let file = stop.session.sources.add("<evaluate>", None, text.to_string());
    let parsed = crate::parser::parse(text, file);
    if let Some(d) = parsed.diags.first() {
        return Err(d.message.clone());
    }
    let [stmt] = parsed.block.as_slice() else {
        return Err("evaluate one expression at a time".to_string());
    };
    match &stmt.kind {
        StmtKind::Expr(_) => {}
        // A plain name is looked at, never called.
        StmtKind::Bare { name, count: None } => {
            return stop
                .lookup(index, &name.name)
                .ok_or_else(|| format!("there is no variable `{}` here", name.name));
        }
        _ => return Err(NOT_AN_EXPRESSION.to_string()),
    }
    let names = stop.names(index);
    let checkpoint = stop.session.resolver.checkpoint();
    let mut inject = Vec::with_capacity(names.len());
    for (name, place) in names {
        let slot = stop.session.resolver.bind_for_debug(&name);
        inject.push((slot, stop.read(place).unwrap_or_default()));
    }
    let session = &mut *stop.session;
    let chunk = session
        .resolver
        .resolve_main(&parsed.block, file, &mut session.sources);
    session.resolver.rollback(checkpoint);
    let chunk = chunk.map_err(|d| {
        d.first()
            .map(|d| d.message.clone())
            .unwrap_or_else(|| "this does not resolve".to_string())
    })?;
    let moves = chunk
        .body
        .iter()
        .any(|s| matches!(s, Stmt::MacroCall { .. } | Stmt::Robot(_)));
    if moves || !chunk.macros.is_empty() {
        return Err("evaluating does not run macros or move the robot".to_string());
    }
    stop.paused.eval(&chunk, &inject).map_err(|e| e.message.clone())
}

/// `NAME = EXPR` (what follows `set`): assigns the value of `EXPR`, in
/// frame `index`, to the variable `NAME` as that frame sees it; the value.
pub fn set(stop: &mut Stop<'_, '_>, index: usize, text: &str) -> Result<Value, String> {
    let Some((name, expr)) = text.split_once('=') else {
        return Err("write `set NAME = EXPR`".to_string());
    };
    let name = name.trim();
    let is_name = name
        .chars()
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
    if !is_name || expr.starts_with('=') {
        return Err("write `set NAME = EXPR`".to_string());
    }
    let v = stop.evaluate(index, expr)?;
    stop.assign(index, name, v.clone())?;
    Ok(v)
}
