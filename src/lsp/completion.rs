//! Completion: the shared completer ([`crate::complete`], the REPL's too)
//! given the names visible at the cursor — and, while the document does
//! not parse, every name it declares — with each candidate's kind and
//! signature.

use std::collections::HashMap;

use lsp_types::{CompletionItem, CompletionItemKind, CompletionTextEdit, Range, TextEdit};

use super::analysis::{Analysis, DefKind};
use super::docs;
use super::hover::signature;
use crate::complete::{complete, stdlib_members, Kind, Scope};

/// The candidates at byte `offset`; `range` turns byte offsets into the
/// range the chosen word replaces.
pub fn completion(a: &Analysis, offset: usize, range: &dyn Fn(usize, usize) -> Range) -> Vec<CompletionItem> {
    let text = a.text(a.file);
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let line_start = text
        .get(..offset)
        .and_then(|t| t.rfind(['\n', '\r']))
        .map_or(0, |i| i + 1);
    let before = text.get(line_start..offset).unwrap_or("");
    let visible = a.visible_at(offset);
    let mut names: Vec<String> = visible.iter().map(|(n, _)| n.clone()).collect();
    names.extend(a.declared_words.iter().cloned());
    let defs: HashMap<&str, usize> = visible.iter().map(|(n, id)| (n.as_str(), *id)).collect();
    // Members: of the standard modules, under the name each is known by
    // here (a name that is something else here has none).
    let mut members = stdlib_members(crate::stdlib::library());
    members.retain(|m, _| {
        defs.get(m.as_str())
            .is_none_or(|id| a.defs.get(*id).is_some_and(|d| d.kind == DefKind::Module))
    });
    let c = complete(
        before,
        Scope {
            names: &names,
            members: &members,
            library: crate::stdlib::library(),
        },
    );
    let replace = range(line_start + c.start, offset);
    let ix = docs::index();
    c.items
        .into_iter()
        .map(|item| {
            let (kind, detail) = match item.kind {
                Kind::Keyword => match ix.commands.get(&item.label) {
                    Some(d) => (CompletionItemKind::KEYWORD, Some(d.signature.clone())),
                    None => (CompletionItemKind::KEYWORD, None),
                },
                Kind::Builtin => (
                    CompletionItemKind::FUNCTION,
                    ix.builtins.get(&item.label).map(|d| d.signature.clone()),
                ),
                Kind::Module => (CompletionItemKind::MODULE, Some(format!("import {}", item.label))),
                Kind::Member => {
                    let module = match &c.place {
                        crate::complete::Place::Member(m) => m.clone(),
                        _ => String::new(),
                    };
                    let d = ix.members.get(&(module, item.label.clone()));
                    (CompletionItemKind::FUNCTION, d.map(|d| d.signature.clone()))
                }
                Kind::Name => match defs.get(item.label.as_str()).and_then(|id| a.defs.get(*id)) {
                    Some(d) => {
                        let kind = match d.kind {
                            DefKind::Func => CompletionItemKind::FUNCTION,
                            DefKind::Macro => CompletionItemKind::METHOD,
                            DefKind::Const => CompletionItemKind::CONSTANT,
                            DefKind::Module => CompletionItemKind::MODULE,
                            _ => CompletionItemKind::VARIABLE,
                        };
                        (kind, Some(signature(a, d)))
                    }
                    None => (CompletionItemKind::VARIABLE, None),
                },
            };
            CompletionItem {
                label: item.label.clone(),
                kind: Some(kind),
                detail,
                text_edit: Some(CompletionTextEdit::Edit(TextEdit {
                    range: replace,
                    new_text: item.label,
                })),
                ..Default::default()
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn labels(text: &str, at: &str) -> Vec<String> {
        let a = Analysis::new(text, None, &|_| None);
        let offset = text.find(at).map_or(text.len(), |i| i + at.len());
        completion(&a, offset, &|_, _| Range::default())
            .into_iter()
            .map(|c| c.label)
            .collect()
    }

    #[test]
    fn names_in_scope_builtins_keywords_and_members() {
        let text = "import msg\nlet speed = 1\nfunc spin(x)\n  let spare = 2\nend\nlet s = sp\n";
        assert_eq!(labels(text, "let s = sp"), ["speed", "spin", "split"]);
        let in_func = labels(text, "let spare = 2\n");
        assert!(in_func.contains(&"x".to_string()) && in_func.contains(&"while".to_string()));
        let members = labels("import msg\nmsg.", "msg.");
        assert!(members.contains(&"send".to_string()) && members.contains(&"recv_kind".to_string()));
        // `msg` as a variable has no members.
        assert!(labels("let msg = 1\nmsg.", "msg.").is_empty());
    }

    #[test]
    fn a_half_typed_function_still_offers_its_names() {
        let text = "func area(width, height)\n  return wid";
        assert_eq!(labels(text, "return wid"), ["width"]);
    }
}
