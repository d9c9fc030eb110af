//! Document symbols: the functions and macros of a document (a function's
//! own functions nested under it) and its top-level constants and
//! variables.

use std::collections::HashMap;

use lsp_types::{DocumentSymbol, SymbolKind};

use super::analysis::{Analysis, DefKind};
use super::hover::signature;
use super::lines::Lines;

/// The outline of a document.
pub fn symbols(a: &Analysis, lines: &Lines) -> Vec<DocumentSymbol> {
    let mut by_container: HashMap<Option<usize>, Vec<usize>> = HashMap::new();
    for (id, d) in a.defs.iter().enumerate() {
        if d.name_span.file == a.file {
            by_container.entry(d.container).or_default().push(id);
        }
    }
    children(a, lines, &by_container, None, 0)
}

/// Nested at most this deep (the nesting rule keeps real text far
/// below).
const MAX_DEPTH: usize = 64;

fn children(
    a: &Analysis,
    lines: &Lines,
    by_container: &HashMap<Option<usize>, Vec<usize>>,
    container: Option<usize>,
    depth: usize,
) -> Vec<DocumentSymbol> {
    let text = a.text(a.file);
    let mut out = Vec::new();
    for &id in by_container.get(&container).map(Vec::as_slice).unwrap_or(&[]) {
        let Some(d) = a.defs.get(id) else { continue };
        let kind = match d.kind {
            DefKind::Func | DefKind::Macro => SymbolKind::FUNCTION,
            DefKind::Const if d.top_level => SymbolKind::CONSTANT,
            DefKind::Var if d.top_level => SymbolKind::VARIABLE,
            _ => continue,
        };
        let nested = if depth < MAX_DEPTH && matches!(d.kind, DefKind::Func | DefKind::Macro) {
            children(a, lines, by_container, Some(id), depth + 1)
        } else {
            Vec::new()
        };
        let detail = match d.kind {
            DefKind::Func | DefKind::Macro => signature(a, d),
            DefKind::Const => "const".to_string(),
            _ => "let".to_string(),
        };
        #[allow(deprecated)]
        out.push(DocumentSymbol {
            name: a.spelled(d.name_span).to_string(),
            detail: Some(detail),
            kind,
            tags: None,
            deprecated: None,
            range: lines.range(text, d.decl.start as usize, d.decl.end as usize),
            selection_range: lines.range(text, d.name_span.start as usize, d.name_span.end as usize),
            children: (!nested.is_empty()).then_some(nested),
        });
    }
    out.sort_by_key(|s| (s.range.start.line, s.range.start.character));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn functions_macros_and_top_level_names() {
        let text = "const MAX = 3\nlet speed = 1\nfunc outer(a)\n  let inner_var = 2\n  func inner() end\nend\nmacro Wave\n  move 1 to 10\nend\nif speed then let hidden = 1 end\n";
        let a = Analysis::new(text, None, &|_| None);
        let s = symbols(&a, &Lines::new(text));
        let names: Vec<(&str, SymbolKind)> = s.iter().map(|s| (s.name.as_str(), s.kind)).collect();
        assert_eq!(
            names,
            [
                ("MAX", SymbolKind::CONSTANT),
                ("speed", SymbolKind::VARIABLE),
                ("outer", SymbolKind::FUNCTION),
                ("Wave", SymbolKind::FUNCTION),
            ]
        );
        let inner = s[2].children.as_deref().unwrap_or(&[]);
        assert_eq!(inner.len(), 1);
        assert_eq!(inner[0].name, "inner");
        assert_eq!(s[2].detail.as_deref(), Some("func outer(a)"));
        assert_eq!(s[2].range.start.line, 2);
        assert_eq!(s[2].range.end.line, 5);
    }
}
