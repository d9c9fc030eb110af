//! The VS Code extension's TextMate grammar (`editors/vscode/syntaxes/`)
//! names the words of the language itself: every keyword of the lexer and
//! every builtin has its scope there, and nothing else does. (The
//! grammar's own tests, on snippet files, run under node from `.ci/run`;
//! this needs no node.)

use std::collections::BTreeSet;

use serde_json::Value;

fn grammar() -> Value {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/editors/vscode/syntaxes/rsx.tmLanguage.json"
    );
    let text = std::fs::read_to_string(path).expect("the grammar is there");
    serde_json::from_str(&text).expect("the grammar is JSON")
}

/// The words of a `(?i)\b(?:a|b|c)\b` pattern.
fn words(pattern: &str) -> Vec<String> {
    let inner = pattern
        .split("(?:")
        .nth(1)
        .and_then(|p| p.split(')').next())
        .unwrap_or_else(|| panic!("a word list: {pattern}"));
    inner.split('|').map(String::from).collect()
}

/// The words of every `match` under repository key `key`.
fn repository_words(g: &Value, key: &str) -> BTreeSet<String> {
    let rule = &g["repository"][key];
    let patterns = rule["patterns"]
        .as_array()
        .cloned()
        .unwrap_or_else(|| vec![rule.clone()]);
    patterns
        .iter()
        .filter_map(|p| p["match"].as_str())
        .filter(|m| m.contains("(?:"))
        .flat_map(words)
        .collect()
}

#[test]
fn the_grammar_has_every_keyword_and_builtin() {
    let g = grammar();
    assert_eq!(g["scopeName"], "source.rsx");
    let mut in_grammar: BTreeSet<String> = ["keyword", "command", "constant"]
        .iter()
        .flat_map(|k| repository_words(&g, k))
        .collect();
    // Words with rules of their own.
    in_grammar.extend(["macro", "import"].map(String::from));
    let lexer: BTreeSet<String> = rsx::lexer::keywords().map(|k| k.to_string()).collect();
    assert_eq!(in_grammar, lexer);
    let builtins: BTreeSet<String> = rsx::stdlib::BUILTINS.iter().map(|b| b.name.to_string()).collect();
    assert_eq!(repository_words(&g, "call"), builtins);
}
