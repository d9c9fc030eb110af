//! Plain Rascal documents (`.rbx`, `.rbxScript`), read by the Robix host
//! rules of [`crate::rascal::script`] (not the rsx parser: a plain macro
//! may be named `if`): their macros (the first definition of a name wins,
//! as on a Nexus), the macro runs that name them, and the command words.

use lsp_types::{CompletionItem, CompletionItemKind, DocumentSymbol, SymbolKind};

use super::docs;
use super::lines::Lines;
use crate::rascal::javastr::fold_key;
use crate::rascal::script::{Kind, Script};

/// One macro definition: its name as written and its byte ranges.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Macro {
    pub name: String,
    pub name_range: (usize, usize),
    /// From `macro` to its `end` (or the end of the script).
    pub range: (usize, usize),
}

/// The macros of a plain script and where each is run.
#[derive(Clone, Debug, Default)]
pub struct PlainIndex {
    pub macros: Vec<Macro>,
    /// (byte range of the name, folded name) of every macro run.
    pub runs: Vec<((usize, usize), String)>,
}

/// Byte offsets of UTF-16 offsets (the script's positions), asked for in
/// increasing order.
struct Units<'a> {
    text: &'a str,
    byte: usize,
    units: usize,
}

impl Units<'_> {
    fn byte(&mut self, units: usize) -> usize {
        if units < self.units {
            self.byte = 0;
            self.units = 0;
        }
        while self.units < units {
            let Some(c) = self.text.get(self.byte..).and_then(|t| t.chars().next()) else {
                break;
            };
            self.units += c.len_utf16();
            self.byte += c.len_utf8();
        }
        self.byte
    }
}

impl PlainIndex {
    pub fn new(text: &str) -> PlainIndex {
        let script = Script::parse(text);
        let mut units = Units {
            text,
            byte: 0,
            units: 0,
        };
        let mut ix = PlainIndex::default();
        let mut open: Option<usize> = None;
        let mut seen = std::collections::HashSet::new();
        for c in &script.cmds {
            let start = units.byte(c.start);
            let end = units.byte(c.end).max(start);
            let cmd = text.get(start..end).unwrap_or("");
            match &c.kind {
                Kind::MacroDef { name } => {
                    // `macro` and the blanks after it, then the name.
                    let after = cmd.get(5..).unwrap_or("");
                    let name_start = start + 5 + (after.len() - after.trim_start().len());
                    let name_end = (name_start + name.len()).min(end);
                    if seen.insert(fold_key(name)) {
                        ix.macros.push(Macro {
                            name: name.clone(),
                            name_range: (name_start, name_end),
                            range: (start, text.len()),
                        });
                        open = Some(ix.macros.len() - 1);
                    } else {
                        open = None;
                    }
                }
                Kind::MacroEnd => {
                    if let Some(m) = open.take().and_then(|i| ix.macros.get_mut(i)) {
                        m.range.1 = end;
                    }
                }
                Kind::MacroRef { name, .. } => {
                    let name_end = (start + name.len()).min(end);
                    ix.runs.push(((start, name_end), fold_key(name)));
                }
                _ => {}
            }
        }
        ix
    }

    /// The macro whose name is at byte `offset` (a run's or its own).
    pub fn macro_at(&self, offset: usize) -> Option<&Macro> {
        let inside = |(s, e): (usize, usize)| s <= offset && offset <= e;
        if let Some(m) = self.macros.iter().find(|m| inside(m.name_range)) {
            return Some(m);
        }
        let (_, name) = self.runs.iter().find(|(r, _)| inside(*r))?;
        self.macros.iter().find(|m| fold_key(&m.name) == *name)
    }

    /// Hover: a macro's name, or a command word's documentation.
    pub fn hover(&self, text: &str, offset: usize) -> Option<(String, (usize, usize))> {
        if let Some(m) = self.macro_at(offset) {
            let doc = docs::comment_above(text, m.range.0);
            let mut out = format!("```rascal\nmacro {}\n```", m.name);
            if !doc.is_empty() {
                out.push_str("\n\n");
                out.push_str(&doc);
            }
            return Some((out, m.name_range));
        }
        super::hover::command_at(text, offset)
    }

    pub fn symbols(&self, text: &str, lines: &Lines) -> Vec<DocumentSymbol> {
        self.macros
            .iter()
            .map(|m| {
                #[allow(deprecated)]
                DocumentSymbol {
                    name: m.name.clone(),
                    detail: Some("macro".to_string()),
                    kind: SymbolKind::FUNCTION,
                    tags: None,
                    deprecated: None,
                    range: lines.range(text, m.range.0, m.range.1),
                    selection_range: lines.range(text, m.name_range.0, m.name_range.1),
                    children: None,
                }
            })
            .collect()
    }

    /// The command words and the macros.
    pub fn completion(&self) -> Vec<CompletionItem> {
        let mut out: Vec<CompletionItem> = docs::index()
            .commands
            .iter()
            .map(|(word, d)| CompletionItem {
                label: word.clone(),
                kind: Some(CompletionItemKind::KEYWORD),
                detail: Some(d.signature.clone()),
                ..Default::default()
            })
            .collect();
        out.extend(
            ["macro", "end", "all", "to", "by", "on", "off", "default"].map(|w| CompletionItem {
                label: w.to_string(),
                kind: Some(CompletionItemKind::KEYWORD),
                ..Default::default()
            }),
        );
        out.extend(self.macros.iter().map(|m| CompletionItem {
            label: m.name.clone(),
            kind: Some(CompletionItemKind::METHOD),
            detail: Some(format!("macro {}", m.name)),
            ..Default::default()
        }));
        out.sort_by(|a, b| a.label.cmp(&b.label));
        out.dedup_by(|a, b| a.label == b.label);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn macros_runs_and_the_first_definition() {
        let text = "# Nods.\nmacro Nod; move 2 by 100; end\nnod 2\nmacro if\nwait 1\nend\nmacro nod; end\n";
        let ix = PlainIndex::new(text);
        let names: Vec<&str> = ix.macros.iter().map(|m| m.name.as_str()).collect();
        assert_eq!(names, ["Nod", "if"]);
        let run = text.find("nod 2").unwrap_or(0);
        let m = ix.macro_at(run + 1).map(|m| m.name_range);
        let def = text.find("macro Nod").unwrap_or(0) + 6;
        assert_eq!(m, Some((def, def + 3)));
        let h = ix.hover(text, run).map(|h| h.0).unwrap_or_default();
        assert_eq!(h, "```rascal\nmacro Nod\n```\n\nNods.");
        let w = text.find("wait").unwrap_or(0);
        assert!(ix.hover(text, w).is_some_and(|h| h.0.contains("wait N")));
        // A name after non-ASCII text still lands on its bytes.
        let text = "# é🤖\nmacro wave; end\nwave\n";
        let ix = PlainIndex::new(text);
        let at = text.rfind("wave").unwrap_or(0);
        assert_eq!(
            ix.macro_at(at).map(|m| &text[m.name_range.0..m.name_range.1]),
            Some("wave")
        );
    }
}
