//! Completion, the one completer the REPL's Tab key and the language
//! server's `textDocument/completion` share: from the text of the line up
//! to the cursor and the names in scope there, the word being completed
//! and what may stand in its place — keywords, builtins and names,
//! members after `module.`, standard modules after `import`.
//!
//! The caller says which names are in scope (the REPL: its session's
//! top-level names; the server: the names visible at the cursor) and which
//! members each module name has; nothing here looks at a resolver.

use std::collections::HashMap;

use crate::ast::StmtKind;
use crate::lexer::keywords;
use crate::stdlib::{BUILTINS, MODULES};

/// What a candidate is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Kind {
    Keyword,
    Builtin,
    /// A name the caller gave (a variable, function, macro or module).
    Name,
    /// A member of a module, after `module.`.
    Member,
    /// A standard module, after `import`.
    Module,
}

/// Where the cursor is, for the caller's own rules.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Place {
    /// A word of a statement or expression (perhaps empty).
    Word,
    /// After `module.`: the module's name (lower case).
    Member(String),
    /// After `import`.
    Import,
    /// Inside a comment or a string: nothing to complete.
    Text,
}

/// One candidate.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Candidate {
    pub label: String,
    pub kind: Kind,
}

/// What completion offers at a cursor.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Completion {
    /// Byte offset (in the line) where the word being completed starts.
    pub start: usize,
    /// The word typed so far, lower case.
    pub word: String,
    pub place: Place,
    /// Sorted by label, one per label.
    pub items: Vec<Candidate>,
}

/// The names in scope and the members of each module name (lower case).
#[derive(Clone, Copy, Debug)]
pub struct Scope<'a> {
    pub names: &'a [String],
    pub members: &'a HashMap<String, Vec<String>>,
}

/// Completion for a line whose text before the cursor is `before`.
pub fn complete(before: &str, scope: Scope<'_>) -> Completion {
    let start = word_start(before);
    let word = before.get(start..).unwrap_or("").to_ascii_lowercase();
    let head = before.get(..start).unwrap_or("");
    let done = |place: Place, items: Vec<Candidate>| Completion {
        start,
        word: word.clone(),
        place,
        items,
    };
    if in_comment_or_string(head) {
        return done(Place::Text, Vec::new());
    }
    // `module.member`
    if let Some(module_end) = head.strip_suffix('.') {
        let module = module_end
            .get(word_start(module_end)..)
            .unwrap_or("")
            .to_ascii_lowercase();
        let members = scope.members.get(&module).map(Vec::as_slice).unwrap_or(&[]);
        let items = matching(members.iter().map(|m| (m.as_str(), Kind::Member)), &word);
        return done(Place::Member(module), items);
    }
    // `import name`
    if after_import(head) {
        let items = matching(MODULES.iter().map(|m| (m.name, Kind::Module)), &word);
        return done(Place::Import, items);
    }
    let all = keywords()
        .map(|k| (k, Kind::Keyword))
        .chain(BUILTINS.iter().map(|b| (b.name, Kind::Builtin)))
        .chain(scope.names.iter().map(|n| (n.as_str(), Kind::Name)));
    let items = matching(all, &word);
    done(Place::Word, items)
}

/// The standard modules' members, by module name: what each exports, as
/// the resolver has it — its natives (but the `__` ones) and the top-level
/// names of its `stdlib/NAME.rsx` source (but the `_` ones).
pub fn stdlib_members() -> HashMap<String, Vec<String>> {
    MODULES
        .iter()
        .map(|m| {
            let mut names: Vec<String> = m
                .natives
                .iter()
                .filter(|n| !n.name.starts_with("__"))
                .map(|n| n.name.to_string())
                .collect();
            let parsed = crate::parser::parse(m.source, crate::source::FileId(0));
            for s in &parsed.block {
                let name = match &s.kind {
                    StmtKind::Func(def) => def.name.as_ref(),
                    StmtKind::Macro(def) => Some(&def.name),
                    StmtKind::Let { name, .. } => Some(name),
                    _ => None,
                };
                names.extend(name.filter(|n| !n.name.starts_with('_')).map(|n| n.name.clone()));
            }
            names.sort();
            names.dedup();
            (m.name.to_string(), names)
        })
        .collect()
}

fn is_word_char(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// Where the word that ends `text` starts.
fn word_start(text: &str) -> usize {
    text.char_indices()
        .rev()
        .take_while(|(_, c)| is_word_char(*c))
        .last()
        .map(|(i, _)| i)
        .unwrap_or(text.len())
}

/// Whether `head` ends with the word `import` and a blank.
fn after_import(head: &str) -> bool {
    if !head.ends_with(char::is_whitespace) {
        return false;
    }
    let trimmed = head.trim_end();
    let start = word_start(trimmed);
    trimmed
        .get(start..)
        .is_some_and(|w| w.eq_ignore_ascii_case("import"))
}

/// Whether the end of `line` is inside a `#` comment or a string (strings
/// are on one line and have the escapes `\"` and `\\`).
pub fn in_comment_or_string(line: &str) -> bool {
    let mut in_string = false;
    let mut chars = line.chars();
    while let Some(c) = chars.next() {
        match c {
            '"' => in_string = !in_string,
            '\\' if in_string => {
                chars.next();
            }
            '#' if !in_string => return true,
            _ => {}
        }
    }
    in_string
}

/// The candidates starting with `prefix`, sorted, one per label (the
/// first kind given wins).
fn matching<'a>(items: impl Iterator<Item = (&'a str, Kind)>, prefix: &str) -> Vec<Candidate> {
    let mut seen = std::collections::HashSet::new();
    let mut v: Vec<Candidate> = items
        .filter(|(s, _)| s.starts_with(prefix) && seen.insert(*s))
        .map(|(label, kind)| Candidate {
            label: label.to_string(),
            kind,
        })
        .collect();
    v.sort_by(|a, b| a.label.cmp(&b.label));
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    fn labels(c: &Completion) -> Vec<&str> {
        c.items.iter().map(|c| c.label.as_str()).collect()
    }

    #[test]
    fn words_members_imports_and_text() {
        let names = vec!["speed".to_string(), "msg".to_string()];
        let members = stdlib_members();
        let scope = Scope {
            names: &names,
            members: &members,
        };
        let c = complete("let s = sp", scope);
        assert_eq!((c.start, c.word.as_str(), &c.place), (8, "sp", &Place::Word));
        assert_eq!(labels(&c), ["speed", "split"]);
        assert_eq!(c.items[0].kind, Kind::Name);
        assert_eq!(c.items[1].kind, Kind::Builtin);
        let c = complete("msg.se", scope);
        assert_eq!(c.place, Place::Member("msg".into()));
        assert_eq!(labels(&c), ["send"]);
        let c = complete("  X = World.", scope);
        assert!(
            labels(&c).contains(&"goto") && labels(&c).contains(&"nearest"),
            "{c:?}"
        );
        let c = complete("import q", scope);
        assert_eq!((labels(&c), &c.place), (vec!["qlearn"], &Place::Import));
        assert_eq!(complete("print(\"sp", scope).place, Place::Text);
        assert_eq!(complete("x = 1 # sp", scope).place, Place::Text);
        assert_eq!(
            labels(&complete("print(\"a\\\"#\", sp", scope)),
            ["speed", "split"]
        );
    }

    #[test]
    fn stdlib_members_hold_natives_and_rsx_functions() {
        let m = stdlib_members();
        let msg = m.get("msg").cloned().unwrap_or_default();
        assert!(msg.contains(&"send".to_string()) && msg.contains(&"recv_kind".to_string()));
        let q = m.get("qlearn").cloned().unwrap_or_default();
        assert!(q.contains(&"train".to_string()), "{q:?}");
    }
}
