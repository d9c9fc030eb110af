//! The code blocks of README.md and docs/*.md are run and compared, so the
//! documentation cannot drift from what rsx does (the convention is in
//! docs/README.md, "How the examples are checked"):
//!
//! - ```` ```rsx [file=NAME.rsx] [FLAGS] ```` is a complete program; when
//!   the next block is ```` ```output [FLAGS] ```` the program is run with
//!   `rsx run NAME.rsx --virtual-time FLAGS` and what it wrote (stdout and
//!   stderr, as they interleave, no colour) must be that block; otherwise
//!   `rsx check` must accept it. An `output` block with FLAGS right after
//!   another `output` block shows the same program run with those flags.
//! - ```` ```console ```` holds `$ COMMAND` lines, each run with `sh` in a
//!   fresh directory (where `examples/` is the repository's), `rsx` being
//!   the binary under test; the lines up to the next `$` are its output.
//! - ```` ```repl [FLAGS] ```` is a session on a terminal: what follows the
//!   `rsx> ` and `...> ` prompts is typed, a `^C` line is Ctrl-C, the rest
//!   is what the REPL shows.
//! - ```` ```debug [FLAGS] ```` after a program block is an `rsx debug`
//!   session of that program: what follows each `(rsx) ` prompt is piped
//!   in (`rsx debug NAME.rsx --virtual-time FLAGS`), and what it printed
//!   (it echoes each command after its prompt; stdout and stderr, no
//!   colour) must be the block.
//! - ```` ```fmt ```` is a program as someone typed it; the next block is
//!   ```` ```rsx ```` and must be exactly what `rsx fmt` makes of it (and
//!   `rsx fmt` must leave that one as it is).
//! - ```` ```toml pod ```` and ```` ```toml world ```` must be valid pod
//!   and arena files.
//! - ```` ```sh ````, ```` ```text ````, ```` ```toml ````, ```` ```ebnf ````
//!   and ```` ```json ```` are not run; any other block (a bare ```` ``` ````
//!   included) is a failure, so nothing escapes by accident.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// One fenced code block.
pub(crate) struct Block {
    /// `file:line` of the opening fence.
    pub(crate) at: String,
    pub(crate) kind: String,
    /// The info string's words after the kind.
    words: Vec<String>,
    pub(crate) text: String,
}

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The fenced blocks of a Markdown file (fences may be indented, as in a
/// list item; the indentation is removed from the block's lines).
pub(crate) fn blocks(path: &Path) -> Vec<Block> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let shown = path.strip_prefix(repo()).unwrap_or(path).display().to_string();
    let mut out = Vec::new();
    let mut lines = text.lines().enumerate();
    while let Some((n, line)) = lines.next() {
        let indent = line.len() - line.trim_start().len();
        let Some(info) = line.trim_start().strip_prefix("```") else {
            continue;
        };
        let mut words = info.split_whitespace().map(str::to_string);
        let kind = words.next().unwrap_or_default();
        let mut body = String::new();
        for (_, l) in lines.by_ref() {
            if l.trim() == "```" {
                break;
            }
            let cut = l.len() - l.trim_start().len();
            body.push_str(&l[cut.min(indent)..]);
            body.push('\n');
        }
        out.push(Block {
            at: format!("{shown}:{}", n + 1),
            kind,
            words: words.collect(),
            text: body,
        });
    }
    out
}

/// A temporary directory, removed when dropped.
struct TempDir(PathBuf);

impl TempDir {
    fn new(tag: &str) -> TempDir {
        use std::sync::atomic::{AtomicUsize, Ordering};
        static NEXT: AtomicUsize = AtomicUsize::new(0);
        let n = NEXT.fetch_add(1, Ordering::Relaxed);
        let p = std::env::temp_dir().join(format!("rsx-docs-{tag}-{}-{n}", std::process::id()));
        let _ = std::fs::remove_dir_all(&p);
        std::fs::create_dir_all(&p).expect("a temporary directory");
        TempDir(p)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn rsx_bin() -> &'static str {
    env!("CARGO_BIN_EXE_rsx")
}

/// Runs `sh -c script` in `dir` with stderr merged into stdout and `rsx`
/// on the PATH; returns what it printed.
fn shell(dir: &Path, script: &str) -> String {
    let bin_dir = Path::new(rsx_bin()).parent().expect("the binary's directory");
    let path = format!(
        "{}:{}",
        bin_dir.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let out = Command::new("sh")
        .arg("-c")
        .arg(format!("exec 2>&1\n{script}"))
        .current_dir(dir)
        .env("PATH", path)
        .env("NO_COLOR", "1")
        .stdin(Stdio::null())
        .output()
        .expect("sh runs");
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn quote(s: &str) -> String {
    format!("'{}'", s.replace('\'', r"'\''"))
}

/// Runs a program block; returns what it printed.
fn run_program(program: &Block, flags: &[String]) -> String {
    let mut name = "example.rsx".to_string();
    let mut args: Vec<String> = Vec::new();
    for w in program.words.iter().chain(flags) {
        match w.strip_prefix("file=") {
            Some(f) => name = f.to_string(),
            None => args.push(w.clone()),
        }
    }
    let dir = TempDir::new("run");
    std::fs::write(dir.0.join(&name), &program.text).expect("write the program");
    // `--` and the program's arguments go last.
    let split = args.iter().position(|a| a == "--").unwrap_or(args.len());
    let (flags, rest) = args.split_at(split);
    let mut cmd = vec!["rsx", "run", &name, "--virtual-time"];
    cmd.extend(flags.iter().map(String::as_str));
    cmd.extend(rest.iter().map(String::as_str));
    let line: Vec<String> = cmd.iter().map(|w| quote(w)).collect();
    shell(&dir.0, &line.join(" "))
}

/// Runs a debug block's commands in `rsx debug` on its program; returns
/// what it printed.
fn run_debug(program: &Block, session: &Block) -> String {
    let mut name = "example.rsx".to_string();
    for w in &program.words {
        if let Some(f) = w.strip_prefix("file=") {
            name = f.to_string();
        }
    }
    let dir = TempDir::new("debug");
    std::fs::write(dir.0.join(&name), &program.text).expect("write the program");
    let input: String = session
        .text
        .lines()
        .filter_map(|l| l.strip_prefix("(rsx) ").or_else(|| (l == "(rsx)").then_some("")))
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(dir.0.join("commands.txt"), input).expect("write the commands");
    let mut cmd = vec![
        "rsx".to_string(),
        "debug".to_string(),
        name,
        "--virtual-time".to_string(),
    ];
    cmd.extend(session.words.iter().cloned());
    let line: Vec<String> = cmd.iter().map(|w| quote(w)).collect();
    shell(&dir.0, &format!("{} < commands.txt", line.join(" ")))
}

fn check_program(program: &Block) -> Option<String> {
    let dir = TempDir::new("check");
    std::fs::write(dir.0.join("example.rsx"), &program.text).expect("write the program");
    let out = shell(&dir.0, "rsx check example.rsx && echo CHECKED");
    (!out.ends_with("CHECKED\n")).then(|| format!("`rsx check` refuses it:\n{out}"))
}

/// What `rsx fmt` prints for `text` on its standard input (with its
/// diagnostics, if it has any).
fn format_text(text: &str) -> String {
    use std::io::Write;
    let mut child = Command::new(rsx_bin())
        .arg("fmt")
        .env("NO_COLOR", "1")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("rsx runs");
    if let Some(mut stdin) = child.stdin.take() {
        stdin.write_all(text.as_bytes()).expect("write stdin");
    }
    let out = child.wait_with_output().expect("rsx ends");
    format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

/// Runs the `$ ` lines of a console block; returns the transcript as it
/// should read.
fn run_console(block: &Block) -> String {
    let dir = TempDir::new("console");
    #[cfg(unix)]
    std::os::unix::fs::symlink(repo().join("examples"), dir.0.join("examples")).expect("link examples/");
    let mut out = String::new();
    for line in block.text.lines() {
        if let Some(cmd) = line.strip_prefix("$ ") {
            out.push_str(line);
            out.push('\n');
            out.push_str(&shell(&dir.0, cmd));
        }
    }
    out
}

/// A ```` ```toml pod ```` or ```` ```toml world ```` block must be a valid
/// pod or arena file.
fn check_toml(block: &Block) -> Option<String> {
    let result = match block.words.first().map(String::as_str) {
        Some("pod") => rsx::robot::config::parse_pod(&block.text).map(|_| ()),
        Some("world") => rsx::robot::world::parse_world(&block.text).map(|_| ()),
        _ => Ok(()),
    };
    result
        .err()
        .map(|e| format!("{}: not a valid file: {e}", block.at))
}

fn compare(block: &Block, expected: &str, actual: &str) -> Option<String> {
    if expected == actual {
        return None;
    }
    let mut msg = format!(
        "{}: the {} block differs from what rsx printed\n",
        block.at, block.kind
    );
    for (i, (e, a)) in expected.lines().zip(actual.lines()).enumerate() {
        if e != a {
            msg.push_str(&format!(
                "first difference at line {}:\n  doc: {e:?}\n  rsx: {a:?}\n",
                i + 1
            ));
            break;
        }
    }
    msg.push_str(&format!("--- rsx printed ---\n{actual}--- end ---\n"));
    Some(msg)
}

/// Checks every block of one Markdown file; returns the failures.
fn check_file(path: &Path) -> Vec<String> {
    check_file_counting(path).0
}

/// [`check_file`], and how many blocks were run or checked (an `rsx`,
/// `output`, `console` or `repl` block, or a `toml pod`/`toml world`).
fn check_file_counting(path: &Path) -> (Vec<String>, usize) {
    let blocks = blocks(path);
    let checked = blocks
        .iter()
        .filter(|b| {
            matches!(b.kind.as_str(), "rsx" | "output" | "console" | "repl")
                || (b.kind == "toml" && matches!(b.words.first().map(String::as_str), Some("pod" | "world")))
        })
        .count();
    let mut failures = Vec::new();
    let mut program: Option<&Block> = None;
    let mut prev_kind = String::new();
    for (i, b) in blocks.iter().enumerate() {
        match b.kind.as_str() {
            "fmt" => {
                if blocks.get(i + 1).is_none_or(|n| n.kind != "rsx") {
                    failures.push(format!("{}: a fmt block without an rsx block after it", b.at));
                }
            }
            "rsx" => {
                if prev_kind == "fmt" {
                    let before = blocks.get(i - 1).map_or("", |p| p.text.as_str());
                    failures.extend(compare(b, &b.text, &format_text(before)));
                    failures.extend(compare(b, &b.text, &format_text(&b.text)));
                }
                program = Some(b);
                let followed = blocks
                    .get(i + 1)
                    .is_some_and(|n| n.kind == "output" || n.kind == "debug");
                if !followed {
                    failures.extend(check_program(b).map(|m| format!("{}: {m}", b.at)));
                }
            }
            "output" => match program {
                Some(p) if prev_kind == "rsx" || (prev_kind == "output" && !b.words.is_empty()) => {
                    let actual = run_program(p, &b.words);
                    failures.extend(compare(b, &b.text, &actual));
                }
                _ => failures.push(format!("{}: an output block without a program above it", b.at)),
            },
            "debug" => match program {
                Some(p) if prev_kind == "rsx" || prev_kind == "debug" => {
                    let actual = run_debug(p, b);
                    failures.extend(compare(b, &b.text, &actual));
                }
                _ => failures.push(format!("{}: a debug block without a program above it", b.at)),
            },
            "console" => {
                let actual = run_console(b);
                failures.extend(compare(b, &b.text, &actual));
            }
            "repl" => {
                #[cfg(unix)]
                failures.extend(repl::check(b));
            }
            "toml" => failures.extend(check_toml(b)),
            "sh" | "text" | "ebnf" | "json" | "python" => {}
            other => failures.push(format!(
                "{}: a code block of unknown kind `{other}` (see docs/README.md for the kinds)",
                b.at
            )),
        }
        prev_kind = b.kind.clone();
    }
    (failures, checked)
}

/// Every block of the page is right, and the page has at least one block
/// that is run or checked (a test of a page with none would check nothing).
fn assert_file(rel: &str) {
    let (failures, checked) = check_file_counting(&repo().join(rel));
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
    assert!(
        checked > 0,
        "{rel} has no block that is run or checked: give it an example, or list it in NOTHING_TO_RUN"
    );
}

/// Pages of measurements and design, with no example to run: their test
/// checks that they have none (and no block of an unknown kind).
const NOTHING_TO_RUN: &[&str] = &["architecture.md", "benchmarks.md"];

#[test]
fn pages_of_measurements_and_design_have_nothing_to_run() {
    for page in NOTHING_TO_RUN {
        let (failures, checked) = check_file_counting(&repo().join("docs").join(page));
        assert!(failures.is_empty(), "\n{}", failures.join("\n"));
        assert_eq!(checked, 0, "{page} has examples now: give it a test of its own");
    }
}

#[test]
fn readme() {
    assert_file("README.md");
}

/// Every page of docs/ has its own test below, and no page is missed.
#[test]
fn every_docs_page_is_checked() {
    let mut pages: Vec<String> = std::fs::read_dir(repo().join("docs"))
        .expect("docs/ exists")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".md"))
        .collect();
    pages.sort();
    assert_eq!(pages, DOCS_PAGES, "docs/ pages and the tests in docs_examples.rs");
    for page in NOTHING_TO_RUN {
        assert!(DOCS_PAGES.contains(page), "{page}");
    }
}

const DOCS_PAGES: &[&str] = &[
    "README.md",
    "architecture.md",
    "benchmarks.md",
    "cli.md",
    "debugging.md",
    "editor.md",
    "language.md",
    "limits.md",
    "messaging-mqtt.md",
    "messaging.md",
    "nexus.md",
    "qlearn.md",
    "rascal.md",
    "repl.md",
    "robix.md",
    "robot.md",
    "testing.md",
    "tutorial.md",
    "viewer.md",
];

#[test]
fn docs_readme() {
    assert_file("docs/README.md");
}

#[test]
fn docs_debugging() {
    assert_file("docs/debugging.md");
}

#[test]
fn docs_editor() {
    assert_file("docs/editor.md");
}

#[test]
fn docs_language() {
    assert_file("docs/language.md");
}

#[test]
fn docs_limits() {
    assert_file("docs/limits.md");
}

#[test]
fn docs_messaging_mqtt() {
    assert_file("docs/messaging-mqtt.md");
}

#[test]
fn docs_messaging() {
    assert_file("docs/messaging.md");
}

#[test]
fn docs_nexus() {
    assert_file("docs/nexus.md");
}

#[test]
fn docs_rascal() {
    assert_file("docs/rascal.md");
}

#[test]
fn docs_robix() {
    assert_file("docs/robix.md");
}

#[test]
fn docs_robot() {
    assert_file("docs/robot.md");
}

#[test]
fn docs_viewer() {
    assert_file("docs/viewer.md");
}

#[test]
fn docs_cli() {
    assert_file("docs/cli.md");
}

#[test]
fn docs_qlearn() {
    assert_file("docs/qlearn.md");
}

#[test]
fn docs_repl() {
    assert_file("docs/repl.md");
}

#[test]
fn docs_testing() {
    assert_file("docs/testing.md");
}

#[test]
fn docs_tutorial() {
    assert_file("docs/tutorial.md");
}

/// The project's text points only at its own files: no design notes kept
/// outside the repository (they are not in a clone).
#[test]
fn nothing_points_outside_the_repository() {
    // Spelled in pieces so that this file does not match itself.
    let outside = [
        ["LANGUAGE", ".md"].concat(),
        ["RASCAL", ".md"].concat(),
        ["NEXUS", ".md"].concat(),
        ["PRODUCT", ".md"].concat(),
        ["ARCHITECTURE", ".md"].concat(),
        ["../", "design"].concat(),
        ["shared", "/fixtures"].concat(),
        ["shared", "/design"].concat(),
    ];
    let mut hits = Vec::new();
    let mut stack = vec![repo()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).expect("readable").flatten() {
            let path = entry.path();
            let name = entry.file_name().to_string_lossy().into_owned();
            if name.starts_with('.') || name == "target" || name == "out" {
                continue;
            }
            if path.is_dir() {
                stack.push(path);
            } else if let Ok(text) = std::fs::read_to_string(&path) {
                for (n, line) in text.lines().enumerate() {
                    if outside.iter().any(|o| line.contains(o.as_str())) {
                        hits.push(format!("{}:{}: {line}", path.display(), n + 1));
                    }
                }
            }
        }
    }
    assert!(
        hits.is_empty(),
        "point these at docs/ instead:\n{}",
        hits.join("\n")
    );
}

/// The convention itself: fences are found with their kinds, indented
/// fences lose their indentation, and a wrong output is caught.
#[test]
fn the_checker_finds_blocks_and_differences() {
    let dir = TempDir::new("self");
    let md = dir.0.join("t.md");
    std::fs::write(
        &md,
        "x\n```rsx\nprint(1 + 1)\n```\n```output\n3\n```\n- item\n  ```text\n  a\n  ```\n```\nbare\n```\n",
    )
    .expect("write");
    let b = blocks(&md);
    let kinds: Vec<&str> = b.iter().map(|b| b.kind.as_str()).collect();
    assert_eq!(kinds, ["rsx", "output", "text", ""]);
    assert_eq!(b[2].text, "a\n");
    let failures = check_file(&md);
    assert_eq!(failures.len(), 2, "{failures:?}");
    assert!(
        failures[0].contains("t.md:5") && failures[0].contains("\"2\""),
        "{}",
        failures[0]
    );
    assert!(failures[1].contains("unknown kind"), "{}", failures[1]);
}

#[cfg(unix)]
mod repl {
    //! A ```` ```repl ```` block, typed into `rsx repl` on a pseudo-terminal.

    use std::time::Duration;

    use rexpect::session::{spawn_with_options, Options};

    use super::{compare, Block, TempDir};

    const PROMPTS: [&str; 2] = ["rsx> ", "...> "];

    /// Splits a transcript line into the prompt and what is typed after it.
    fn typed(line: &str) -> Option<(&'static str, &str)> {
        PROMPTS
            .iter()
            .find_map(|p| line.strip_prefix(p).map(|rest| (*p, rest)))
            .or_else(|| PROMPTS.iter().find(|p| line == p.trim_end()).map(|p| (*p, "")))
    }

    pub fn check(block: &Block) -> Option<String> {
        let home = TempDir::new("repl");
        let mut cmd = std::process::Command::new(super::rsx_bin());
        cmd.arg("repl")
            .args(&block.words)
            .env("TERM", "xterm")
            .env("NO_COLOR", "1")
            .env("HOME", &home.0)
            .env("XDG_DATA_HOME", home.0.join("data"))
            .env_remove("COLUMNS")
            .env_remove("LINES");
        let options = Options::new()
            .timeout_ms(Some(30_000))
            .strip_ansi_escape_codes(true);
        let mut p = match spawn_with_options(cmd, options) {
            Ok(p) => p,
            Err(e) => return Some(format!("{}: the REPL does not start: {e}", block.at)),
        };
        let mut actual = String::new();
        let lines: Vec<&str> = block.text.lines().collect();
        // Everything up to the first prompt is the banner.
        let wait_prompt = |p: &mut rexpect::session::PtySession| -> Result<String, String> {
            p.exp_regex(r"(rsx|\.\.\.)> ")
                .map(|(before, prompt)| format!("{before}{prompt}"))
                .map_err(|e| format!("no prompt: {e}"))
        };
        let mut shown = match wait_prompt(&mut p) {
            Ok(s) => tidy(&s),
            Err(e) => return Some(format!("{}: {e}", block.at)),
        };
        for (i, line) in lines.iter().enumerate() {
            if *line == "^C" {
                continue;
            }
            let Some((_, input)) = typed(line) else {
                continue;
            };
            // The text so far ends with the prompt the line was typed at.
            actual.push_str(&shown);
            actual.push_str(input);
            actual.push('\n');
            let interrupt = lines.get(i + 1) == Some(&"^C");
            let last = i + 1 == lines.len() || lines[i + 1..].iter().all(|l| l.trim().is_empty());
            if last && input.is_empty() {
                break;
            }
            if p.send(input)
                .and_then(|_| p.send("\r"))
                .and_then(|_| p.flush())
                .is_err()
            {
                return Some(format!("{}: cannot type into the REPL", block.at));
            }
            if interrupt {
                std::thread::sleep(Duration::from_millis(500));
                if p.send_control('c').is_err() {
                    return Some(format!("{}: cannot send Ctrl-C", block.at));
                }
                actual.push_str("^C\n");
            }
            shown = match wait_prompt(&mut p) {
                // After Ctrl-C the REPL starts a new line (on a terminal
                // that echoes `^C`, the line after it).
                Ok(s) if interrupt => {
                    let rest = drop_echo(&s, input);
                    rest.strip_prefix('\n').unwrap_or(&rest).to_string()
                }
                Ok(s) => drop_echo(&s, input),
                Err(e) => return Some(format!("{}: after `{input}`: {e}\nso far:\n{actual}", block.at)),
            };
        }
        let _ = p.send_control('d');
        compare(block, &trim_lines(&block.text), &trim_lines(&actual))
    }

    /// Without the spaces at the ends of lines (the last prompt's, say).
    fn trim_lines(s: &str) -> String {
        s.lines().map(|l| format!("{}\n", l.trim_end())).collect()
    }

    /// The terminal's bytes as text (rexpect hands them over one char per
    /// byte), as lines: no carriage returns, no `^C` echo.
    fn tidy(s: &str) -> String {
        let bytes: Vec<u8> = s
            .chars()
            .map(|c| u8::try_from(u32::from(c)).unwrap_or(b'?'))
            .collect();
        String::from_utf8_lossy(&bytes)
            .replace('\r', "")
            .replace("^C\n", "")
            .replace("^C", "")
    }

    /// What the REPL showed after a typed line, without the line editor's
    /// echo of that line.
    fn drop_echo(s: &str, input: &str) -> String {
        let s = tidy(s);
        match s.find(input) {
            Some(at) if s[..at].trim().is_empty() => {
                let rest = &s[at + input.len()..];
                rest.strip_prefix('\n').unwrap_or(rest).to_string()
            }
            _ => s,
        }
    }
}
