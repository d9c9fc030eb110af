//! The documentation hover shows, read from the text the user reads: the
//! builtins' table of `docs/language.md`, the command table of
//! `docs/rascal.md`, and the comments of `stdlib/NAME.rsx` (the module's
//! first paragraph, its table of native functions or its `# NAME.f(...)`
//! entries, and the comment above each rsx function). The files are built
//! into the binary and indexed once; there is no second copy of the text.

use std::collections::HashMap;
use std::sync::OnceLock;

use crate::ast::StmtKind;
use crate::stdlib::MODULES;

const LANGUAGE_MD: &str = include_str!("../../docs/language.md");
const RASCAL_MD: &str = include_str!("../../docs/rascal.md");

/// What hover shows for one name: its signatures (one per line) and the
/// first paragraph of its documentation.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Doc {
    pub signature: String,
    pub text: String,
}

/// Every documented name.
#[derive(Debug, Default)]
pub struct Index {
    pub builtins: HashMap<String, Doc>,
    /// Rascal commands (`move`, `maxspd`, `wait`, ...).
    pub commands: HashMap<String, Doc>,
    /// A standard module's first paragraph, by module name.
    pub modules: HashMap<String, Doc>,
    /// Standard-library members, by (module, member).
    pub members: HashMap<(String, String), Doc>,
}

/// The index, built on first use.
pub fn index() -> &'static Index {
    static INDEX: OnceLock<Index> = OnceLock::new();
    INDEX.get_or_init(build)
}

fn build() -> Index {
    let mut ix = Index {
        builtins: builtins(LANGUAGE_MD),
        commands: commands(RASCAL_MD),
        ..Index::default()
    };
    for m in MODULES {
        let name = m.name;
        ix.modules.insert(
            name.to_string(),
            Doc {
                signature: format!("import {name}"),
                text: module_paragraph(m.source),
            },
        );
        for (member, doc) in module_members(name, m.source) {
            ix.members.entry((name.to_string(), member)).or_insert(doc);
        }
    }
    ix
}

/// The cells of a Markdown table row (`| a | b |`), trimmed.
fn cells(line: &str) -> Option<Vec<&str>> {
    let inner = line.trim().strip_prefix('|')?.strip_suffix('|')?;
    Some(inner.split('|').map(str::trim).collect())
}

/// The `code` spans of a cell.
fn code_spans(cell: &str) -> Vec<&str> {
    cell.split('`').skip(1).step_by(2).collect()
}

/// The rows of the table under the heading `heading` of a Markdown text.
fn table_rows<'a>(md: &'a str, heading: &str) -> Vec<Vec<&'a str>> {
    md.lines()
        .skip_while(|l| l.trim() != heading)
        .skip(1)
        .skip_while(|l| !l.trim_start().starts_with('|'))
        .take_while(|l| l.trim_start().starts_with('|'))
        .filter_map(cells)
        // The header and the `|---|` line.
        .skip(2)
        .collect()
}

/// `docs/language.md` "## Builtins": `| \`print(a, ...)\` | what it does |`.
fn builtins(md: &str) -> HashMap<String, Doc> {
    let mut out: HashMap<String, Doc> = HashMap::new();
    for row in table_rows(md, "## Builtins") {
        let (Some(sigs), Some(text)) = (row.first(), row.get(1)) else {
            continue;
        };
        for sig in code_spans(sigs) {
            let Some(name) = sig
                .split('(')
                .next()
                .filter(|n| sig.contains('(') && !n.is_empty())
            else {
                continue;
            };
            let doc = out.entry(name.to_string()).or_default();
            add_line(&mut doc.signature, sig);
            if !doc.text.contains(text) {
                add_paragraph(&mut doc.text, text);
            }
        }
    }
    out
}

/// `docs/rascal.md`'s command table: `| \`maxspd\`, \`accel\` | \`maxspd LIST N\` | what it does |`.
fn commands(md: &str) -> HashMap<String, Doc> {
    let mut out = HashMap::new();
    for row in table_rows(md, "## The language in one page") {
        let (Some(words), Some(form), Some(text)) = (row.first(), row.get(1), row.get(2)) else {
            continue;
        };
        let words = code_spans(words);
        let forms = code_spans(form);
        let Some(first) = words.first() else { continue };
        for w in &words {
            if !w.chars().all(|c| c.is_ascii_alphanumeric()) {
                continue;
            }
            // The form is written for the first word of the row.
            let signature = forms
                .iter()
                .map(|f| match f.strip_prefix(first) {
                    Some(rest) => format!("{w}{rest}"),
                    None => f.to_string(),
                })
                .collect::<Vec<_>>()
                .join(" / ");
            out.insert(
                w.to_string(),
                Doc {
                    signature,
                    text: text.to_string(),
                },
            );
        }
    }
    out
}

/// The text of a comment line (`# text` → `text`, `#` → empty).
fn comment_text(line: &str) -> Option<&str> {
    let rest = line.trim_start().strip_prefix('#')?;
    Some(rest.strip_prefix(' ').unwrap_or(rest))
}

/// The first paragraph of a stdlib file's opening comment.
fn module_paragraph(source: &str) -> String {
    let mut text = String::new();
    for line in source.lines() {
        match comment_text(line) {
            Some(t) if !t.trim().is_empty() => add_word_run(&mut text, t.trim()),
            _ => break,
        }
    }
    text
}

/// The members a stdlib file documents: its table of native functions
/// (`#   send(to, kind, data)   one robot`), its `# NAME.f(...)` entries,
/// and the comment above each of its rsx functions.
fn module_members(module: &str, source: &str) -> Vec<(String, Doc)> {
    let mut out = native_table(module, source);
    out.extend(entries(module, source));
    out.extend(rsx_functions(module, source));
    out
}

/// `# Native functions (always available as msg.NAME):` and the indented
/// rows under it; a row's text goes on in the lines indented further.
fn native_table(module: &str, source: &str) -> Vec<(String, Doc)> {
    let mut out: Vec<(String, Doc)> = Vec::new();
    let mut lines = source
        .lines()
        .map_while(comment_text)
        .skip_while(|l| !l.starts_with("Native functions"))
        .skip(1);
    let mut text_col = 0;
    for line in lines.by_ref() {
        if line.trim().is_empty() {
            break;
        }
        let indent = line.len() - line.trim_start().len();
        if indent >= text_col && text_col > 0 {
            if let Some((_, doc)) = out.last_mut() {
                add_word_run(&mut doc.text, line.trim());
            }
            continue;
        }
        // `name(args)` then two blanks or more, then its text.
        let body = line.trim_start();
        let Some(close) = body.find(')') else { continue };
        let sig = body.get(..=close).unwrap_or(body);
        let Some(name) = sig.split('(').next().filter(|n| !n.is_empty()) else {
            continue;
        };
        let rest = body.get(close + 1..).unwrap_or("");
        text_col = indent + close + 1 + (rest.len() - rest.trim_start().len());
        out.push((
            name.to_string(),
            Doc {
                signature: format!("{module}.{sig}"),
                text: rest.trim().to_string(),
            },
        ));
    }
    out
}

/// `# qlearn.train(R, goal, ...) -> Q` lines (several for one name) and
/// the indented text under them, up to a blank line. Lines indented further
/// than the text (formulas, option tables) are kept as they are.
fn entries(module: &str, source: &str) -> Vec<(String, Doc)> {
    let prefix = format!("{module}.");
    let mut out: Vec<(String, Doc)> = Vec::new();
    let mut current: Option<(String, Doc, usize)> = None;
    let mut in_text = false;
    let mut last_code = false;
    for line in source.lines() {
        let Some(t) = comment_text(line) else {
            out.extend(current.take().map(|(n, d, _)| (n, d)));
            continue;
        };
        if let Some(rest) = t.strip_prefix(&prefix) {
            let name: String = rest
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            if !name.is_empty() && rest.get(name.len()..).is_some_and(|r| r.starts_with('(')) {
                match &mut current {
                    // Another form of the same entry.
                    Some((n, d, _)) if *n == name && !in_text => add_line(&mut d.signature, t),
                    _ => {
                        out.extend(current.take().map(|(n, d, _)| (n, d)));
                        current = Some((
                            name,
                            Doc {
                                signature: t.to_string(),
                                text: String::new(),
                            },
                            0,
                        ));
                        in_text = false;
                        last_code = false;
                    }
                }
                continue;
            }
        }
        let Some((_, doc, indent)) = &mut current else {
            continue;
        };
        if t.trim().is_empty() {
            out.extend(current.take().map(|(n, d, _)| (n, d)));
            continue;
        }
        let here = t.len() - t.trim_start().len();
        if !in_text {
            // A signature that goes on over the next line.
            if here > 2 && doc.text.is_empty() && doc.signature.ends_with(',') {
                add_line(&mut doc.signature, t);
                continue;
            }
            in_text = true;
            *indent = here;
        }
        // Markdown: an indented code block after a blank line.
        if here > *indent {
            doc.text.push_str(if last_code { "\n    " } else { "\n\n    " });
            doc.text.push_str(t.trim());
            last_code = true;
        } else {
            if last_code {
                doc.text.push_str("\n\n");
            }
            add_word_run(&mut doc.text, t.trim());
            last_code = false;
        }
    }
    out.extend(current.map(|(n, d, _)| (n, d)));
    out
}

/// The rsx functions of a stdlib file: `func name(params)` and the
/// comment right above it.
fn rsx_functions(module: &str, source: &str) -> Vec<(String, Doc)> {
    let parsed = crate::parser::parse(source, crate::source::FileId(0));
    parsed
        .block
        .iter()
        .filter_map(|s| match &s.kind {
            StmtKind::Func(def) => {
                let name = def.name.as_ref()?;
                let params: Vec<&str> = def
                    .params
                    .iter()
                    .map(|p| source.get(p.span.range()).unwrap_or(&p.name))
                    .collect();
                Some((
                    name.name.clone(),
                    Doc {
                        signature: format!("func {module}.{}({})", name.name, params.join(", ")),
                        text: comment_above(source, s.span.start as usize),
                    },
                ))
            }
            _ => None,
        })
        .collect()
}

/// The comment lines right above the line that holds byte `at`, as one
/// paragraph (a `# rsx:` header line is no part of it).
pub fn comment_above(text: &str, at: usize) -> String {
    let head = text.get(..at.min(text.len())).unwrap_or("");
    let line_start = head.rfind(['\n', '\r']).map_or(0, |i| i + 1);
    let above = head.get(..line_start).unwrap_or("");
    let mut lines: Vec<&str> = Vec::new();
    for line in above.lines().rev() {
        match comment_text(line) {
            Some(t) if !line.trim_start().starts_with("# rsx:") => lines.push(t),
            _ => break,
        }
    }
    let mut out = String::new();
    for l in lines.iter().rev() {
        if l.trim().is_empty() {
            add_paragraph(&mut out, "");
        } else {
            add_word_run(&mut out, l.trim());
        }
    }
    out.trim().to_string()
}

fn add_line(s: &mut String, line: &str) {
    if !s.is_empty() {
        s.push('\n');
    }
    s.push_str(line);
}

fn add_paragraph(s: &mut String, text: &str) {
    if !s.is_empty() {
        s.push_str("\n\n");
    }
    s.push_str(text);
}

/// Continues a paragraph with the words of one more line.
fn add_word_run(s: &mut String, words: &str) {
    if !s.is_empty() && !s.ends_with('\n') {
        s.push(' ');
    }
    s.push_str(words);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stdlib::BUILTINS;

    #[test]
    fn every_builtin_native_and_command_is_documented() {
        let ix = index();
        for b in BUILTINS {
            let b = &b.sig;
            let d = ix.builtins.get(b.name);
            assert!(
                d.is_some_and(|d| !d.text.is_empty()),
                "builtin {} has no doc",
                b.name
            );
        }
        for m in MODULES {
            for n in m
                .natives
                .iter()
                .map(|n| &n.sig)
                .filter(|n| !n.name.starts_with("__"))
            {
                let d = ix.members.get(&(m.name.to_string(), n.name.to_string()));
                assert!(
                    d.is_some_and(|d| !d.text.is_empty() && d.signature.contains(n.name)),
                    "{}.{} has no doc: {d:?}",
                    m.name,
                    n.name
                );
            }
            assert!(ix.modules.get(m.name).is_some_and(|d| d.text.len() > 20));
        }
        for word in crate::vocab::words::native_words().chain(["wait"]) {
            assert!(crate::lexer::keywords().any(|k| k == word));
            let d = ix.commands.get(word);
            assert!(d.is_some_and(|d| !d.text.is_empty()), "command {word} has no doc");
        }
    }

    #[test]
    fn documentation_is_the_docs_text() {
        let ix = index();
        let print = &ix.builtins["print"];
        assert_eq!(print.signature, "print(a, ...)");
        assert!(LANGUAGE_MD.contains(&print.text));
        let range = &ix.builtins["range"];
        assert_eq!(range.signature, "range(n)\nrange(a, b)\nrange(a, b, step)");
        let send = &ix.members[&("msg".to_string(), "send".to_string())];
        assert_eq!(
            (send.signature.as_str(), send.text.as_str()),
            ("msg.send(to, kind, data)", "one robot")
        );
        let goto = &ix.members[&("world".to_string(), "goto".to_string())];
        assert!(goto.text.starts_with("turns and steps") && goto.text.ends_with("as each one is reached"));
        let train = &ix.members[&("qlearn".to_string(), "train".to_string())];
        assert!(train
            .signature
            .starts_with("qlearn.train(R, goal, alpha, episodes) -> Q\nqlearn.train(R, goal, {alpha"));
        assert!(train.text.starts_with("The paper's algorithm"), "{}", train.text);
        let recv_kind = &ix.members[&("msg".to_string(), "recv_kind".to_string())];
        assert_eq!(recv_kind.signature, "func msg.recv_kind(kind, ms)");
        assert_eq!(
            recv_kind.text,
            "Waits for the next message of one kind (from anyone), or nil after ms."
        );
        let accel = &ix.commands["accel"];
        assert_eq!(accel.signature, "accel LIST N");
        assert!(ix.modules["qlearn"]
            .text
            .starts_with("qlearn — tabular Q-learning"));
    }

    #[test]
    fn comment_above_takes_the_comment_block_right_above() {
        let text =
            "# rsx: --seed 1\n# Area of a\n# rectangle.\nfunc area(w, h) return w * h end\n\nfunc f() end\n";
        let at = text.find("func area").unwrap_or(0);
        assert_eq!(comment_above(text, at), "Area of a rectangle.");
        assert_eq!(comment_above(text, text.find("func f").unwrap_or(0)), "");
    }
}
