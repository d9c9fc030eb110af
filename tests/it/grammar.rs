//! Keeps `grammar/rsx.ebnf` true to the parser: every `(* example: ... *)`
//! snippet in it must parse with no diagnostic, every `(* rejected: ... *)`
//! snippet must be refused, and every kind of statement the grammar lists
//! must have at least one example in its section.

use rsx::parser::parse;
use rsx::source::FileId;

const GRAMMAR: &str = include_str!("../../grammar/rsx.ebnf");

/// The snippets after `(* TAG:` on each line, up to the last `*)` of that
/// line, with `⏎` standing for a line break; and the line they are on.
fn snippets(tag: &str) -> Vec<(usize, String)> {
    let open = format!("(* {tag}:");
    let mut out = Vec::new();
    for (i, line) in GRAMMAR.lines().enumerate() {
        let Some(at) = line.find(&open) else { continue };
        let rest = &line[at + open.len()..];
        let end = rest
            .rfind("*)")
            .unwrap_or_else(|| panic!("line {}: a `{tag}` comment must end on its line", i + 1));
        out.push((i + 1, rest[..end].trim().replace('⏎', "\n")));
    }
    out
}

#[test]
fn every_example_parses_cleanly() {
    let examples = snippets("example");
    assert!(examples.len() >= 60, "only {} examples found", examples.len());
    let mut failures = Vec::new();
    for (line, src) in &examples {
        let parsed = parse(src, FileId(0));
        if !parsed.diags.is_empty() || parsed.incomplete {
            let msgs: Vec<String> = parsed.diags.iter().map(|d| d.message.clone()).collect();
            failures.push(format!("line {line}: {src:?}: {msgs:?}"));
        }
    }
    assert!(
        failures.is_empty(),
        "examples the parser refuses:\n{}",
        failures.join("\n")
    );
}

#[test]
fn every_rejected_snippet_is_refused() {
    let rejected = snippets("rejected");
    assert!(
        rejected.len() >= 15,
        "only {} rejected snippets found",
        rejected.len()
    );
    let accepted: Vec<String> = rejected
        .iter()
        .filter(|(_, src)| parse(src, FileId(0)).diags.is_empty())
        .map(|(line, src)| format!("line {line}: {src:?}"))
        .collect();
    assert!(
        accepted.is_empty(),
        "snippets the parser accepts:\n{}",
        accepted.join("\n")
    );
}

/// The rule names that the production `name = a | b | ... ;` lists.
fn alternatives(name: &str) -> Vec<String> {
    let start = GRAMMAR
        .lines()
        .position(|l| l.split_whitespace().take(2).eq([name, "="]))
        .unwrap_or_else(|| panic!("no production `{name}`"));
    let mut body = String::new();
    for line in GRAMMAR.lines().skip(start) {
        body.push_str(line);
        body.push(' ');
        if line.trim_end().ends_with(';') {
            break;
        }
    }
    let rhs = body.split_once('=').map(|(_, r)| r).unwrap_or_default();
    rhs.trim()
        .trim_end_matches(';')
        .split('|')
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
        .collect()
}

/// The text from the definition of `name` to the next definition.
fn section(name: &str) -> String {
    let lines: Vec<&str> = GRAMMAR.lines().collect();
    let is_def = |l: &str| {
        let mut w = l.split_whitespace();
        matches!((w.next(), w.next()), (Some(n), Some("=")) if n.chars().all(|c| c.is_ascii_alphanumeric() || c == '_'))
            && !l.starts_with(' ')
    };
    let start = lines
        .iter()
        .position(|l| is_def(l) && l.split_whitespace().next() == Some(name))
        .unwrap_or_else(|| panic!("no production `{name}`"));
    let end = lines[start + 1..]
        .iter()
        .position(|l| is_def(l) && !is_helper(l))
        .map_or(lines.len(), |k| start + 1 + k);
    lines[start..end].join("\n")
}

/// Helper rules defined right under a statement rule belong to its section.
fn is_helper(line: &str) -> bool {
    let name = line.split_whitespace().next().unwrap_or_default();
    matches!(
        name,
        "step_word" | "parameters" | "catch_name" | "count" | "move_group" | "position" | "setting"
    )
}

#[test]
fn every_statement_kind_has_an_example() {
    let mut kinds = alternatives("statement");
    assert!(kinds.len() >= 14, "statement alternatives: {kinds:?}");
    kinds.extend(alternatives("rascal_command"));
    let missing: Vec<&String> = kinds
        .iter()
        .filter(|k| k.as_str() != "rascal_command")
        .filter(|k| !section(k).contains("(* example:"))
        .collect();
    assert!(
        missing.is_empty(),
        "statement rules without an example: {missing:?}"
    );
}
