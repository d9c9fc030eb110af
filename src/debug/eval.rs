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

/// An evaluated text (or what is wrong with it), kept for the next time it is evaluated with the
/// same names visible (a breakpoint's condition, a watch): compiling again
/// would add a function, a source and global slots every time.
#[derive(Clone, Debug)]
pub(super) enum Compiled {
    /// A plain name: looked at, never called.
    Name(String),
    /// A chunk loaded into the VM (its function), and the global slots
    /// the visible names were bound to, in their order.
    Chunk { main: u32, slots: Vec<u32> },
}

/// The most texts kept (then the cache starts again).
const KEPT: usize = 1024;

/// The value of `text` in frame `index`.
pub(super) fn evaluate(stop: &mut Stop<'_, '_>, index: usize, text: &str) -> Result<Value, String> {
    let text = text.trim();
    if text.is_empty() {
        return Err("there is nothing to evaluate".to_string());
    }
    let names = stop.names(index);
    let key = (
        text.to_string(),
        names.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>(),
    );
    let compiled = match stop.session.evals.get(&key) {
        Some(c) => c.clone(),
        None => {
            // What is wrong with a text is kept too: a condition that does
            // not compile is not compiled again at every hit.
            let c = compile(stop, text, &names);
            if stop.session.evals.len() >= KEPT {
                stop.session.evals.clear();
            }
            stop.session.evals.insert(key, c.clone());
            c
        }
    };
    match compiled? {
        Compiled::Name(name) => stop
            .lookup(index, &name)
            .ok_or_else(|| format!("there is no variable `{name}` here")),
        Compiled::Chunk { main, slots } => {
            let inject: Vec<(u32, Value)> = slots
                .iter()
                .zip(&names)
                .map(|(slot, (_, place))| (*slot, stop.read(*place).unwrap_or_default()))
                .collect();
            stop.paused
                .run_loaded(main, &inject)
                .map_err(|e| e.message.clone())
        }
    }
}

/// Parses, checks and resolves `text` with `names` bound, and loads it.
fn compile(
    stop: &mut Stop<'_, '_>,
    text: &str,
    names: &[(String, super::inspect::Place)],
) -> Result<Compiled, String> {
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
        StmtKind::Bare { name, count: None } => return Ok(Compiled::Name(name.name.clone())),
        _ => return Err(NOT_AN_EXPRESSION.to_string()),
    }
    let checkpoint = stop.session.resolver.checkpoint();
    let slots: Vec<u32> = names
        .iter()
        .map(|(name, _)| stop.session.resolver.bind_for_debug(name))
        .collect();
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
    let main = stop.paused.load(&chunk).map_err(|d| d.message.clone())?;
    Ok(Compiled::Chunk { main, slots })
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

#[cfg(test)]
mod tests {
    use crate::debug::breakpoints::Wanted;
    use crate::debug::engine::{Attend, Frontend, Resume, Session};
    use crate::debug::inspect::Stop;
    use crate::driver::options::RunOptions;
    use crate::driver::program::Program;

    /// At each stop: how many functions the VM has after evaluating the
    /// watch, and its value.
    #[derive(Default)]
    struct Watcher(Vec<(u32, String)>);

    fn functions(stop: &Stop<'_, '_>) -> u32 {
        (0..).find(|&i| stop.paused.code(i).is_none()).unwrap_or(0)
    }

    impl Frontend for Watcher {
        fn stopped(&mut self, at: &mut Stop<'_, '_>) -> Resume {
            let top = at.top();
            let v = match at.evaluate(top, "i * 10 + len(xs)") {
                Ok(v) => super::super::inspect::shown(&v),
                Err(e) => e,
            };
            // A text that does not compile is not compiled again either.
            let bad = at.evaluate(top, "i +");
            self.0.push((functions(at), format!("{v} {}", bad.is_err())));
            Resume::Continue
        }
        fn attend(&mut self, _: &mut Session) -> Attend {
            Attend::Go
        }
    }

    #[test]
    fn a_watch_and_a_condition_are_compiled_once() {
        let program = Program {
            name: "loop.rsx".to_string(),
            path: None,
            text: "let xs = [1, 2]\nfor i = 1 to 5 do\n  let y = i\nend\n".to_string(),
        };
        let opts = RunOptions {
            virtual_time: true,
            ..RunOptions::default()
        };
        let captured = crate::sink::Captured::new();
        let mut sinks = captured.sinks();
        let Ok(mut prepared) = crate::debug::launch::prepare(&program, &opts, &mut sinks) else {
            panic!("the program loads: {}", captured.err.contents());
        };
        let session = &mut prepared.session;
        let file = session.file_of("loop.rsx").expect("the file");
        let wanted = Wanted {
            line: 3,
            condition: Some("i % 2 == 1 and len(xs) > 1".to_string()),
            hits: None,
        };
        session
            .breakpoints
            .add(file, &wanted, &session.code_lines)
            .expect("a breakpoint");
        let (code, front) = crate::debug::launch::run(prepared, Watcher::default(), &mut sinks);
        assert_eq!(code, 0, "{}", captured.err.contents());
        let seen = front.expect("the front end").0;
        let values: Vec<&str> = seen.iter().map(|(_, v)| v.as_str()).collect();
        assert_eq!(values, ["12 true", "32 true", "52 true"]);
        let counts: Vec<u32> = seen.iter().map(|(n, _)| *n).collect();
        assert!(
            counts.windows(2).all(|w| w[0] == w[1]),
            "functions added: {counts:?}"
        );
    }
}
