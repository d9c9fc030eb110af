//! The golden-file test runner (`rsx test`).
//!
//! Every `NAME.rsx` under the given paths is run and what it produced is
//! compared with the files beside it: `NAME.stdout` (printed text),
//! `NAME.stderr` (diagnostics, no colour), `NAME.rbx` (emitted plain
//! Rascal), `NAME.trace` (robot commands with robot time) and `NAME.exit`
//! (the exit code). A missing file is not checked; `--bless` writes them.
//!
//! Header lines at the top of a case set its arguments:
//! `# rsx: --seed 7 --target emit` (flags of `rsx run`), or
//! `# rsx: check` / `# rsx: compile ...` to test another command. Cases
//! always run in virtual time and in-process, each on its own thread with a
//! time limit, so one hanging case cannot stall the suite.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc};
use std::time::Duration;

use clap::Parser;

use crate::cli::{Cli, Command, STACK_SIZE};
use crate::run::{self, Program};
use crate::sink::Captured;

/// How long one case may run before it is interrupted.
const CASE_TIMEOUT: Duration = Duration::from_secs(20);

/// What one case produced.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Outcome {
    pub stdout: String,
    pub stderr: String,
    pub rbx: String,
    pub trace: String,
    pub exit: i32,
}

#[derive(Debug)]
pub struct CaseResult {
    pub path: PathBuf,
    /// Empty when the case passed: one entry per mismatching file.
    pub failures: Vec<String>,
}

#[derive(Debug, Default)]
pub struct Summary {
    pub results: Vec<CaseResult>,
}

impl Summary {
    pub fn passed(&self) -> usize {
        self.results.iter().filter(|r| r.failures.is_empty()).count()
    }

    pub fn failed(&self) -> usize {
        self.results.len() - self.passed()
    }

    /// The report: failures with their differences, then `N passed, M failed`.
    pub fn report(&self) -> String {
        let mut s = String::new();
        for r in &self.results {
            for f in &r.failures {
                s.push_str(&format!("FAIL {}: {f}\n", r.path.display()));
            }
        }
        s.push_str(&format!("{} passed, {} failed\n", self.passed(), self.failed()));
        s
    }
}

/// Finds the cases under `paths` (directories are searched recursively).
pub fn collect(paths: &[PathBuf]) -> Result<Vec<PathBuf>, String> {
    let mut out = Vec::new();
    for p in paths {
        if p.is_dir() {
            walk(p, &mut out).map_err(|e| format!("cannot read {}: {e}", p.display()))?;
        } else if p.is_file() {
            out.push(p.clone());
        } else {
            return Err(format!("{} does not exist", p.display()));
        }
    }
    out.sort();
    Ok(out)
}

fn walk(dir: &Path, out: &mut Vec<PathBuf>) -> std::io::Result<()> {
    for entry in std::fs::read_dir(dir)? {
        let path = entry?.path();
        if path.is_dir() {
            walk(&path, out)?;
        } else if path.extension().is_some_and(|e| e == "rsx")
            || is_scenario_case(&path)
            || is_plain_case(&path)
        {
            out.push(path);
        }
    }
    Ok(())
}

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

/// A `NAME.toml` whose header is `# rsx: scenario ...` is a scenario case
/// (other TOML files, such as pod configurations, are not cases).
fn is_scenario_case(path: &Path) -> bool {
    path.extension().is_some_and(|e| e == "toml")
        && std::fs::read_to_string(path)
            .map(|t| header_args(&t).first().map(String::as_str) == Some("scenario"))
            .unwrap_or(false)
}

/// A plain-Rascal case: a `NAME.rbxScript`, or a `NAME.rbx` with no
/// `NAME.rsx` beside it (beside one, `NAME.rbx` is that program's
/// expected emitted Rascal). Its emitted Rascal is not compared (the case
/// file is where it would go): `NAME.trace` pins its commands.
fn is_plain_case(path: &Path) -> bool {
    crate::rascal::file::is_pod_script_path(path)
        || (crate::rascal::file::is_plain_path(path) && !sibling(path, "rsx").exists())
}

fn sibling(path: &Path, ext: &str) -> PathBuf {
    path.with_extension(ext)
}

/// Runs one case in-process and returns what it produced.
pub fn run_case(path: &Path) -> Result<Outcome, String> {
    let text = Program::load(path)?.text;
    let args = header_args(&text);
    let want_trace = args.iter().any(|a| a == "--trace") || sibling(path, "trace").exists();
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let (sub, rest) = match args.first().map(String::as_str) {
        Some(s @ ("run" | "check" | "compile" | "scenario")) => (s.to_string(), args[1..].to_vec()),
        _ => ("run".to_string(), args),
    };
    let mut argv = vec!["rsx".to_string(), sub, path.display().to_string()];
    argv.extend(rest);
    let cli =
        Cli::try_parse_from(&argv).map_err(|e| format!("bad `# rsx:` header: {}", e.to_string().trim()))?;
    let interrupt = Arc::new(AtomicBool::new(false));
    let flag = interrupt.clone();
    let full_path = path.to_path_buf();
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let (tx, rx) = mpsc::channel();
    let spawned = std::thread::Builder::new().stack_size(STACK_SIZE).spawn(move || {
        let cap = Captured::new();
        let program = Program {
            name,
            path: Some(full_path),
            text,
        };
        let exit = match cli.command {
            Command::Run { common, args, .. } => {
                let mut opts = common.options();
                opts.args = args;
                relative_to(&mut opts, &dir);
                opts.virtual_time = true;
                opts.trace = want_trace;
                opts.interrupt = Some(flag);
                run::run_program(&program, &opts, cap.sinks())
            }
            Command::Check { .. } => run::check_programs(std::slice::from_ref(&program), cap.sinks()),
            Command::Scenario { trace, seed, .. } => {
                let opts = crate::scenario::ScenarioOptions {
                    virtual_time: true,
                    trace: trace || want_trace,
                    seed,
                    timeline: None,
                    interrupt: Some(flag),
                    hub: None,
                };
                let mut out = Vec::new();
                let mut err = Vec::new();
                let code = match crate::scenario::load(&program.path.clone().unwrap_or_default()) {
                    Ok(sc) => crate::scenario::run_virtual(&sc, &opts, &mut out, &mut err),
                    Err(m) => {
                        err.extend_from_slice(format!("error: {m}\n").as_bytes());
                        run::EXIT_USAGE
                    }
                };
                use std::io::Write as _;
                let (mut o, mut e) = (cap.out.clone(), cap.err.clone());
                let _ = o.write_all(&out);
                let _ = e.write_all(&err);
                code
            }
            Command::Compile { annotate, common, .. } => {
                let mut opts = common.options();
                relative_to(&mut opts, &dir);
                opts.interrupt = Some(flag);
                crate::compile::compile_program(&program, &opts, annotate, cap.sinks())
            }
            _ => run::EXIT_USAGE,
        };
        let _ = tx.send(Outcome {
            stdout: cap.out.contents(),
            stderr: cap.err.contents(),
            rbx: cap.emit.contents(),
            trace: cap.trace.contents(),
            exit,
        });
    });
    if let Err(e) = spawned {
        return Err(format!("cannot start a thread: {e}"));
    }
    match rx.recv_timeout(CASE_TIMEOUT) {
        Ok(o) => Ok(o),
        Err(mpsc::RecvTimeoutError::Timeout) => {
            interrupt.store(true, Ordering::Relaxed);
            match rx.recv_timeout(Duration::from_secs(5)) {
                Ok(_) => Err(format!("did not finish within {}s", CASE_TIMEOUT.as_secs())),
                Err(_) => Err("hangs and does not stop when interrupted".to_string()),
            }
        }
        Err(mpsc::RecvTimeoutError::Disconnected) => {
            Err("the interpreter crashed (a bug in rsx)".to_string())
        }
    }
}

/// Files named in a case's header are relative to the case's directory.
fn relative_to(opts: &mut run::RunOptions, dir: &Path) {
    for p in [&mut opts.pod, &mut opts.world].into_iter().flatten() {
        if p.is_relative() {
            *p = dir.join(&*p);
        }
    }
}

fn diff(expected: &str, actual: &str) -> String {
    let e: Vec<&str> = expected.lines().collect();
    let a: Vec<&str> = actual.lines().collect();
    let first = e
        .iter()
        .zip(a.iter())
        .position(|(x, y)| x != y)
        .unwrap_or(e.len().min(a.len()));
    let mut s = format!("first difference at line {}\n", first + 1);
    let from = first.saturating_sub(2);
    for (i, line) in e.iter().enumerate().skip(from).take(8) {
        s.push_str(&format!("  - {:>4} | {line}\n", i + 1));
    }
    for (i, line) in a.iter().enumerate().skip(from).take(8) {
        s.push_str(&format!("  + {:>4} | {line}\n", i + 1));
    }
    if expected.ends_with('\n') != actual.ends_with('\n') {
        s.push_str("  (one ends with a newline, the other does not)\n");
    }
    s
}

/// Compares (or, with `bless`, writes) one case's expectation files.
pub fn check_case(path: &Path, bless: bool) -> CaseResult {
    let mut failures = Vec::new();
    match run_case(path) {
        Err(msg) => failures.push(msg),
        Ok(o) => {
            let exit = format!("{}\n", o.exit);
            let files: [(&str, &str); 5] = [
                ("stdout", &o.stdout),
                ("stderr", &o.stderr),
                ("rbx", &o.rbx),
                ("trace", &o.trace),
                ("exit", &exit),
            ];
            let plain = is_plain_case(path);
            for (ext, actual) in files {
                if plain && ext == "rbx" {
                    continue;
                }
                let file = sibling(path, ext);
                if bless {
                    let keep = file.exists() || !actual.is_empty();
                    if keep || ext == "exit" {
                        if let Err(e) = std::fs::write(&file, actual) {
                            failures.push(format!("cannot write {}: {e}", file.display()));
                        }
                    }
                    continue;
                }
                let Ok(expected) = std::fs::read_to_string(&file) else {
                    continue;
                };
                if expected != actual {
                    failures.push(format!("{ext} differs\n{}", diff(&expected, actual)));
                }
            }
        }
    }
    CaseResult {
        path: path.to_path_buf(),
        failures,
    }
}

/// Runs every case under `paths`.
pub fn run_paths(paths: &[PathBuf], bless: bool) -> Result<Summary, String> {
    let cases = collect(paths)?;
    let mut summary = Summary::default();
    for case in cases {
        summary.results.push(check_case(&case, bless));
    }
    Ok(summary)
}

/// `rsx test`: prints the report; exit code 1 when any case failed.
pub fn run_cli(paths: &[PathBuf], bless: bool) -> i32 {
    match run_paths(paths, bless) {
        Ok(summary) => {
            print!("{}", summary.report());
            if summary.failed() > 0 {
                run::EXIT_ERROR
            } else {
                run::EXIT_OK
            }
        }
        Err(msg) => {
            eprintln!("error: {msg}");
            run::EXIT_USAGE
        }
    }
}
