//! Tab completion: keywords, builtins, names defined so far, module members
//! after `name.`, standard modules after `import` (the completer the
//! language server uses too, [`crate::complete`]), and meta commands.
//!
//! The session refreshes the helper's name lists before every prompt (the
//! line editor owns the helper, so it cannot look at the resolver itself).

use std::collections::HashMap;

use rustyline::completion::{Completer, Pair};
use rustyline::highlight::Highlighter;
use rustyline::hint::Hinter;
use rustyline::validate::Validator;
use rustyline::{Context, Helper};

use crate::complete::{complete, Place, Scope};
use crate::repl::meta::COMMANDS;
use crate::resolve::Resolver;

/// What completion offers; refreshed from the session's resolver.
#[derive(Debug, Default, Clone)]
pub struct ReplHelper {
    /// Top-level names defined so far.
    pub names: Vec<String>,
    /// Members of the modules in scope, by the name they are bound to.
    pub members: HashMap<String, Vec<String>>,
}

impl ReplHelper {
    /// Takes the names the resolver knows now.
    pub fn refresh(&mut self, resolver: &Resolver) {
        self.names = resolver.global_names();
        self.members = self
            .names
            .iter()
            .map(|n| (n.clone(), resolver.module_members(n)))
            .filter(|(_, m)| !m.is_empty())
            .collect();
    }

    /// The start of the word being completed and the candidates for it:
    /// meta commands after `:` at the start of the line, else what the
    /// shared completer ([`crate::complete`]) offers; a word not begun
    /// yet is completed only after `module.` and `import`.
    pub fn candidates(&self, line: &str, pos: usize) -> (usize, Vec<String>) {
        let pos = floor_boundary(line, pos);
        let before = line.get(..pos).unwrap_or("");
        let scope = Scope {
            names: &self.names,
            members: &self.members,
            library: crate::stdlib::library(),
        };
        let c = complete(before, scope);
        let head = before.get(..c.start).unwrap_or("");
        // A meta command at the start of the line.
        if head.trim_start() == ":" {
            let mut v: Vec<String> = COMMANDS
                .iter()
                .map(|m| m.name)
                .filter(|n| n.starts_with(&c.word))
                .map(str::to_string)
                .collect();
            v.sort();
            v.dedup();
            return (c.start, v);
        }
        if head.trim_start().starts_with(':') || (c.place == Place::Word && c.word.is_empty()) {
            return (c.start, Vec::new());
        }
        (c.start, c.items.into_iter().map(|i| i.label).collect())
    }
}

fn floor_boundary(s: &str, mut i: usize) -> usize {
    i = i.min(s.len());
    while i > 0 && !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

impl Completer for ReplHelper {
    type Candidate = Pair;

    fn complete(&self, line: &str, pos: usize, _ctx: &Context<'_>) -> rustyline::Result<(usize, Vec<Pair>)> {
        let (start, words) = self.candidates(line, pos);
        let pairs = words
            .into_iter()
            .map(|w| Pair {
                display: w.clone(),
                replacement: w,
            })
            .collect();
        Ok((start, pairs))
    }
}

impl Hinter for ReplHelper {
    type Hint = String;
}

impl Highlighter for ReplHelper {}

impl Validator for ReplHelper {}

impl Helper for ReplHelper {}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stdlib::MODULES;

    fn helper() -> ReplHelper {
        let mut h = ReplHelper {
            names: vec!["speed".into(), "spin".into(), "wave".into(), "arm".into()],
            members: HashMap::new(),
        };
        h.members
            .insert("arm".into(), vec!["lift".into(), "lower".into(), "grip".into()]);
        h
    }

    #[test]
    fn keywords_builtins_and_names() {
        let h = helper();
        let (start, c) = h.candidates("let s = sp", 10);
        assert_eq!(start, 8);
        assert_eq!(c, vec!["speed", "spin", "split"]);
        let (_, c) = h.candidates("whi", 3);
        assert_eq!(c, vec!["while"]);
        let (_, c) = h.candidates("print(sq", 8);
        assert_eq!(c, vec!["sqrt"]);
        // Case-insensitive like the language.
        let (_, c) = h.candidates("PRI", 3);
        assert_eq!(c, vec!["print"]);
    }

    #[test]
    fn module_members_after_dot() {
        let h = helper();
        let (start, c) = h.candidates("arm.l", 5);
        assert_eq!(start, 4);
        assert_eq!(c, vec!["lift", "lower"]);
        let (_, c) = h.candidates("x = arm.", 8);
        assert_eq!(c, vec!["grip", "lift", "lower"]);
        let (_, c) = h.candidates("nomod.", 6);
        assert!(c.is_empty());
    }

    #[test]
    fn standard_modules_after_import() {
        let h = helper();
        let mut modules: Vec<String> = MODULES.iter().map(|m| m.name.to_string()).collect();
        modules.sort();
        assert_eq!(h.candidates("import ", 7).1, modules);
        // Only modules: no keyword or name follows `import`.
        assert!(h.candidates("IMPORT wh", 9).1.iter().all(|c| modules.contains(c)));
        // `reimport x` is not `import`.
        assert_eq!(h.candidates("reimport wa", 11).1, vec!["wait", "wave"]);
    }

    #[test]
    fn meta_commands() {
        let h = helper();
        let (start, c) = h.candidates(":t", 2);
        assert_eq!(start, 1);
        assert_eq!(c, vec!["time", "trace"]);
        let (_, c) = h.candidates(":load sp", 8);
        assert!(c.is_empty());
    }

    #[test]
    fn cursor_in_the_middle_and_empty_word() {
        let h = helper();
        let (start, c) = h.candidates("wa + 1", 2);
        assert_eq!(start, 0);
        assert_eq!(c, vec!["wait", "wave"]);
        let (_, c) = h.candidates("x + ", 4);
        assert!(c.is_empty());
        // A position inside a multi-byte character does not panic.
        let (_, c) = h.candidates("é", 1);
        assert!(c.is_empty());
    }

    #[test]
    fn refresh_takes_the_resolver_names() {
        let mut sources = crate::source::SourceMap::new();
        let text = "let alpha = 1\nfunc beta() return 2 end";
        let file = sources.add("<t>", None, text);
        let parsed = crate::parser::parse(text, file);
        let mut r = Resolver::new(crate::stdlib::library());
        assert!(r.resolve_main(&parsed.block, file, &mut sources).is_ok());
        let mut h = ReplHelper::default();
        h.refresh(&r);
        assert_eq!(h.candidates("alp", 3).1, vec!["alpha"]);
        assert_eq!(h.candidates("be", 2).1, vec!["beta"]);
    }
}
