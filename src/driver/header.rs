//! A case's `# rsx:` header: the leading comment lines that give a golden
//! case (or any program the test suites run) its command and flags,
//! parsed with the command line's own grammar ([`super::args`]).
//!
//! `# rsx: --seed 7 --target emit` (flags of `rsx run`), or
//! `# rsx: check` / `# rsx: compile ...` / `# rsx: scenario` to name
//! another command; words in "double quotes" stay together.

use std::path::Path;

use clap::Parser;

use super::args::{Cli, Command};

/// The arguments a case's header sets.
pub fn header_args(text: &str) -> Vec<String> {
    let mut args = Vec::new();
    for line in text.lines() {
        let t = line.trim();
        if let Some(rest) = t.strip_prefix("# rsx:") {
            args.extend(split_args(rest));
        } else if !t.is_empty() && !t.starts_with('#') {
            break;
        }
    }
    args
}

/// Splits on whitespace, keeping "double-quoted" words together.
fn split_args(s: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    let mut any = false;
    for c in s.chars() {
        match c {
            '"' => {
                quoted = !quoted;
                any = true;
            }
            c if c.is_whitespace() && !quoted => {
                if any {
                    out.push(std::mem::take(&mut cur));
                    any = false;
                }
            }
            c => {
                cur.push(c);
                any = true;
            }
        }
    }
    if any {
        out.push(cur);
    }
    out
}

/// The command a header's arguments ask for on the case at `path`, parsed
/// as `rsx SUB PATH FLAGS...` would be (`SUB` is `run` unless the header
/// starts with `check`, `compile` or `scenario`).
pub fn header_command(path: &Path, args: &[String]) -> Result<Command, String> {
    let (sub, rest) = match args.first().map(String::as_str) {
        Some(s @ ("run" | "check" | "compile" | "scenario")) => {
            (s.to_string(), args.get(1..).unwrap_or_default())
        }
        _ => ("run".to_string(), args),
    };
    let mut argv = vec!["rsx".to_string(), sub, path.display().to_string()];
    argv.extend(rest.iter().cloned());
    let cli =
        Cli::try_parse_from(&argv).map_err(|e| format!("bad `# rsx:` header: {}", e.to_string().trim()))?;
    Ok(cli.command)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn headers_are_the_leading_comment_lines() {
        let text = "# rsx: --seed 7\n#   plain comment\n\n# rsx: --target emit \"-- a b\"\nprint(1)\n# rsx: --trace\n";
        assert_eq!(header_args(text), ["--seed", "7", "--target", "emit", "-- a b"]);
        assert!(header_args("print(1)\n# rsx: --seed 1\n").is_empty());
        assert_eq!(split_args(r#" a  "b c" "" d"#), ["a", "b c", "", "d"]);
    }

    #[test]
    fn a_header_names_its_command_and_flags() {
        let words = |s: &str| header_args(s);
        match header_command(Path::new("c.rsx"), &words("# rsx: --seed 7 -- a\n")) {
            Ok(Command::Run {
                common, args, file, ..
            }) => {
                assert_eq!(
                    (common.seed, args, file),
                    (7, vec!["a".to_string()], "c.rsx".into())
                );
            }
            other => panic!("{other:?}"),
        }
        assert!(matches!(
            header_command(Path::new("c.rsx"), &words("# rsx: check\n")),
            Ok(Command::Check { .. })
        ));
        let bad = header_command(Path::new("c.rsx"), &words("# rsx: --no-such-flag\n"));
        assert!(bad.is_err_and(|e| e.starts_with("bad `# rsx:` header: ")));
    }
}
