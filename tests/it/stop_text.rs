//! Stops are types, not text (`src/stop.rs`): a clock, a robot target or
//! a message link says it was stopped with a variant (`Stop::Interrupted`,
//! `RobotError::Interrupted`, `LinkError::Interrupted`), a native that
//! would wait returns `Flow::Pause`, and nothing finds out how a run
//! stopped by reading an error's message. This test fails when code that
//! recognises a stop by its text comes back: the text `interrupted` is
//! written once (`stop::INTERRUPTED`), and no code compares anything with
//! it but the one reader of another process's last line, where the exit
//! code decides and the text is all there is.

use std::path::{Path, PathBuf};

/// Every `.rs` file under `dir`.
fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            sources(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The lines of `text` that are code outside its unit tests (a file's
/// `mod tests` comes last), without `//` comments; with their numbers.
fn code_lines(text: &str) -> Vec<(usize, String)> {
    text.lines()
        .enumerate()
        .take_while(|(_, l)| l.trim() != "mod tests {")
        .map(|(i, l)| (i + 1, l.split("//").next().unwrap_or("").to_string()))
        .collect()
}

/// What a line that recognises a stop by its text contains.
const FORBIDDEN: &[&str] = &[
    "\"interrupted\"",
    "== INTERRUPTED",
    "INTERRUPTED ==",
    "starts_with(INTERRUPTED",
    "contains(INTERRUPTED",
    "strip_prefix(INTERRUPTED",
    "crate::stop::INTERRUPTED ==",
    "== crate::stop::INTERRUPTED",
];

/// Where a pattern is allowed: the definition of the text, and the reader
/// of a robot process's stderr (`driver::exit::is_stop_line`).
const ALLOWED: &[(&str, &str)] = &[
    ("src/stop.rs", "\"interrupted\""),
    ("src/driver/exit.rs", "== INTERRUPTED"),
];

#[test]
fn no_code_recognises_a_stop_by_its_text() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    sources(&root.join("src"), &mut files);
    assert!(files.len() > 100, "found only {} source files", files.len());
    let mut found = Vec::new();
    for file in &files {
        let rel = file
            .strip_prefix(root)
            .unwrap_or(file)
            .to_string_lossy()
            .replace('\\', "/");
        let text = std::fs::read_to_string(file).unwrap_or_default();
        for (n, line) in code_lines(&text) {
            for pat in FORBIDDEN {
                if line.contains(pat) && !ALLOWED.contains(&(rel.as_str(), *pat)) {
                    found.push(format!("{rel}:{n}: {}", line.trim()));
                }
            }
        }
    }
    assert!(
        found.is_empty(),
        "a stop is recognised by its text (match the variant instead: stop::Stop, \
         RobotError::Interrupted, LinkError::Interrupted, StopKind):\n{}",
        found.join("\n")
    );
}

#[test]
fn the_check_sees_text_matching_where_it_is() {
    let code = "fn f(m: &str) -> bool {\n    m == \"interrupted\" // a stop\n}\n#[cfg(test)]\nmod tests {\n    const T: &str = \"interrupted\";\n}\n";
    let lines = code_lines(code);
    let hits: Vec<usize> = lines
        .iter()
        .filter(|(_, l)| FORBIDDEN.iter().any(|p| l.contains(p)))
        .map(|(n, _)| *n)
        .collect();
    assert_eq!(hits, vec![2], "{lines:?}");
    assert!(!code_lines("// == INTERRUPTED\n")
        .iter()
        .any(|(_, l)| l.contains("INTERRUPTED")));
}
