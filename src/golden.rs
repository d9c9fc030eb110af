//! The golden-file test runner (`rsx test`).
//!
//! Every `NAME.rsx` under the given paths is run and what it produced is
//! compared with the files beside it: `NAME.stdout` (printed text),
//! `NAME.stderr` (diagnostics, no colour), `NAME.rbx` (emitted plain
//! Rascal), `NAME.trace` (robot commands with robot time) and `NAME.exit`
//! (the exit code). Once a case has expectations (its `NAME.exit`), every
//! stream is checked: a missing file means that stream must be empty. A
//! case without any is *unchecked* and fails the run unless `--bless`
//! writes its files. `--bless` writes the file of every stream that is not
//! empty and removes the file of one that is.
//!
//! Header lines at the top of a case set its arguments (read by
//! [`crate::driver::header`] with the command line's own grammar):
//! `# rsx: --seed 7 --target emit` (flags of `rsx run`), or
//! `# rsx: check` / `# rsx: compile ...` to test another command. A
//! `NAME.toml` whose header is `# rsx: scenario` is a scenario case; the
//! robot programs it names run only through it. Cases always run in
//! virtual time and in-process, each on its own thread with a time limit
//! (one hanging case cannot stall the suite) and in a fresh temporary
//! working directory that holds a copy of the `data/` folder beside the
//! case, so a case reads fixtures as `data/NAME` and may write files
//! without touching the source tree.

use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::Duration;

use crate::driver::args::Command;
use crate::driver::exit::{EXIT_ERROR, EXIT_OK, EXIT_USAGE};
use crate::driver::header::{header_args, header_command};
use crate::driver::options::RunOptions;
use crate::driver::program::Program;
use crate::driver::stack::STACK_SIZE;
use crate::run;
use crate::sink::Captured;
use crate::sync::Interrupt;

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

/// How one case came out.
#[derive(Clone, Debug, PartialEq)]
pub enum Status {
    /// Every stream was as expected.
    Passed,
    /// One entry per mismatching stream (or why the case could not run).
    Failed(Vec<String>),
    /// The case has no expectation files: nothing was checked.
    Unchecked,
    /// `--bless` wrote its files.
    Blessed,
}

#[derive(Debug)]
pub struct CaseResult {
    pub path: PathBuf,
    pub status: Status,
}

#[derive(Debug, Default)]
pub struct Summary {
    pub results: Vec<CaseResult>,
}

impl Summary {
    fn count(&self, f: impl Fn(&Status) -> bool) -> usize {
        self.results.iter().filter(|r| f(&r.status)).count()
    }

    pub fn passed(&self) -> usize {
        self.count(|s| *s == Status::Passed)
    }

    pub fn failed(&self) -> usize {
        self.count(|s| matches!(s, Status::Failed(_)))
    }

    pub fn unchecked(&self) -> usize {
        self.count(|s| *s == Status::Unchecked)
    }

    pub fn blessed(&self) -> usize {
        self.count(|s| *s == Status::Blessed)
    }

    /// Whether the run counts as a success: nothing failed, and nothing
    /// went unchecked.
    pub fn ok(&self) -> bool {
        self.failed() == 0 && self.unchecked() == 0
    }

    /// The report: failures with their differences, unchecked cases, then
    /// `N passed, M failed, K unchecked` (and how many were blessed).
    pub fn report(&self) -> String {
        let mut s = String::new();
        for r in &self.results {
            match &r.status {
                Status::Failed(fs) => {
                    for f in fs {
                        s.push_str(&format!("FAIL {}: {f}\n", r.path.display()));
                    }
                }
                Status::Unchecked => s.push_str(&format!(
                    "UNCHECKED {}: no expectations: run with --bless\n",
                    r.path.display()
                )),
                Status::Passed | Status::Blessed => {}
            }
        }
        s.push_str(&format!(
            "{} passed, {} failed, {} unchecked",
            self.passed(),
            self.failed(),
            self.unchecked()
        ));
        if self.blessed() > 0 {
            s.push_str(&format!(", {} blessed", self.blessed()));
        }
        s.push('\n');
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
    // A scenario's robot programs run only through their scenario.
    let programs: Vec<PathBuf> = out
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .flat_map(|p| scenario_programs(p))
        .collect();
    out.retain(|p| !programs.iter().any(|q| same_file(p, q)));
    out.sort();
    out.dedup();
    Ok(out)
}

/// The programs a scenario case names (paths as the scenario resolves them).
fn scenario_programs(path: &Path) -> Vec<PathBuf> {
    crate::scenario::load(path)
        .map(|s| s.robots.into_iter().map(|r| r.program).collect())
        .unwrap_or_default()
}

fn same_file(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => a == b,
    }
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
    let command = header_command(path, &args)?;
    let interrupt = Interrupt::new();
    let flag = interrupt.clone();
    let full_path = path.to_path_buf();
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let work = work_dir(&dir)?;
    let workdir = work.path().to_path_buf();
    let (tx, rx) = mpsc::channel();
    let spawned = std::thread::Builder::new().stack_size(STACK_SIZE).spawn(move || {
        let cap = Captured::new();
        let program = Program {
            name,
            path: Some(full_path),
            text,
        };
        let exit = match command {
            Command::Run { common, args, .. } => {
                let mut opts = common.options();
                opts.args = args;
                relative_to(&mut opts, &dir);
                opts.virtual_time = true;
                opts.trace = want_trace;
                opts.interrupt = Some(flag);
                opts.workdir = Some(workdir);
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
                    ..Default::default()
                };
                let mut out = Vec::new();
                let mut err = Vec::new();
                let code = match crate::scenario::load(&program.path.clone().unwrap_or_default()) {
                    Ok(sc) => crate::scenario::run_virtual(&sc, &opts, &mut out, &mut err),
                    Err(m) => {
                        err.extend_from_slice(format!("error: {m}\n").as_bytes());
                        EXIT_USAGE
                    }
                };
                use std::io::Write as _;
                let (mut o, mut e) = (cap.out.clone(), cap.err.clone());
                let _ = o.write_all(&out);
                let _ = e.write_all(&err);
                code
            }
            Command::Compile {
                annotate,
                common,
                args,
                ..
            } => {
                let mut opts = common.options();
                opts.args = args;
                relative_to(&mut opts, &dir);
                opts.interrupt = Some(flag);
                opts.workdir = Some(workdir);
                crate::compile::compile_program(&program, &opts, annotate, cap.sinks())
            }
            _ => EXIT_USAGE,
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
    let result = rx.recv_timeout(CASE_TIMEOUT);
    drop(work);
    match result {
        Ok(o) => Ok(o),
        Err(mpsc::RecvTimeoutError::Timeout) => {
            interrupt.raise();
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

/// A fresh working directory for a case in `dir`, holding a copy of
/// `dir/data` when there is one.
fn work_dir(dir: &Path) -> Result<tempfile::TempDir, String> {
    let work = tempfile::Builder::new()
        .prefix("rsx-case-")
        .tempdir()
        .map_err(|e| format!("cannot make a working directory: {e}"))?;
    let data = dir.join("data");
    if data.is_dir() {
        copy_dir(&data, &work.path().join("data"))
            .map_err(|e| format!("cannot copy {}: {e}", data.display()))?;
    }
    Ok(work)
}

fn copy_dir(from: &Path, to: &Path) -> std::io::Result<()> {
    std::fs::create_dir_all(to)?;
    for entry in std::fs::read_dir(from)? {
        let entry = entry?;
        let target = to.join(entry.file_name());
        if entry.file_type()?.is_dir() {
            copy_dir(&entry.path(), &target)?;
        } else {
            std::fs::copy(entry.path(), target)?;
        }
    }
    Ok(())
}

/// Files named in a case's header are relative to the case's directory.
fn relative_to(opts: &mut RunOptions, dir: &Path) {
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

/// The expectation files of a case, by extension.
const STREAMS: [&str; 5] = ["stdout", "stderr", "rbx", "trace", "exit"];

/// Whether a case has expectations at all (bless always writes the exit
/// code).
fn has_expectations(path: &Path) -> bool {
    STREAMS
        .iter()
        .any(|ext| checked(path, ext) && sibling(path, ext).exists())
}

/// Whether stream `ext` of case `path` is compared: not the emitted Rascal
/// of a plain-Rascal case, whose `NAME.rbx` is the case itself.
fn checked(path: &Path, ext: &str) -> bool {
    !(ext == "rbx" && is_plain_case(path))
}

/// Compares (or, with `bless`, writes) one case's expectation files.
pub fn check_case(path: &Path, bless: bool) -> CaseResult {
    let status = match run_case(path) {
        Err(msg) => Status::Failed(vec![msg]),
        Ok(o) if bless => bless_case(path, &o),
        Ok(_) if !has_expectations(path) => Status::Unchecked,
        Ok(o) => compare_case(path, &o),
    };
    CaseResult {
        path: path.to_path_buf(),
        status,
    }
}

fn streams(o: &Outcome) -> [(&'static str, String); 5] {
    [
        ("stdout", o.stdout.clone()),
        ("stderr", o.stderr.clone()),
        ("rbx", o.rbx.clone()),
        ("trace", o.trace.clone()),
        ("exit", format!("{}\n", o.exit)),
    ]
}

/// Every stream against its file; a missing file stands for an empty
/// stream.
fn compare_case(path: &Path, o: &Outcome) -> Status {
    let mut failures = Vec::new();
    for (ext, actual) in streams(o).into_iter().filter(|(ext, _)| checked(path, ext)) {
        let file = sibling(path, ext);
        let expected = match std::fs::read_to_string(&file) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => String::new(),
            Err(e) => {
                failures.push(format!("cannot read {}: {e}", file.display()));
                continue;
            }
        };
        if expected != actual {
            let what = if expected.is_empty() {
                format!("{ext} should be empty (there is no {})", file.display())
            } else {
                format!("{ext} differs")
            };
            failures.push(format!("{what}\n{}", diff(&expected, &actual)));
        }
    }
    if failures.is_empty() {
        Status::Passed
    } else {
        Status::Failed(failures)
    }
}

/// Writes the file of every stream that is not empty (the exit code
/// always) and removes the file of every one that is.
fn bless_case(path: &Path, o: &Outcome) -> Status {
    let mut failures = Vec::new();
    for (ext, actual) in streams(o).into_iter().filter(|(ext, _)| checked(path, ext)) {
        let file = sibling(path, ext);
        let result = if actual.is_empty() {
            match std::fs::remove_file(&file) {
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
                r => r,
            }
        } else {
            std::fs::write(&file, &actual)
        };
        if let Err(e) = result {
            failures.push(format!("cannot write {}: {e}", file.display()));
        }
    }
    if failures.is_empty() {
        Status::Blessed
    } else {
        Status::Failed(failures)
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
            if summary.ok() {
                EXIT_OK
            } else {
                EXIT_ERROR
            }
        }
        Err(msg) => {
            eprintln!("error: {msg}");
            EXIT_USAGE
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
        let p = dir.join(name);
        std::fs::write(&p, text).expect("write");
        p
    }

    fn read(p: &Path) -> Option<String> {
        std::fs::read_to_string(p).ok()
    }

    #[test]
    fn unchecked_then_blessed_then_passing() {
        let dir = tempfile::tempdir().expect("tempdir");
        let case = write(dir.path(), "c.rsx", "print(\"hi\")\n");
        assert_eq!(check_case(&case, false).status, Status::Unchecked);
        // A stale file of a stream that is now empty goes away on bless.
        write(dir.path(), "c.stderr", "old\n");
        assert_eq!(check_case(&case, true).status, Status::Blessed);
        assert_eq!(read(&dir.path().join("c.stdout")).as_deref(), Some("hi\n"));
        assert_eq!(read(&dir.path().join("c.exit")).as_deref(), Some("0\n"));
        assert!(!dir.path().join("c.stderr").exists());
        assert!(!dir.path().join("c.rbx").exists() && !dir.path().join("c.trace").exists());
        assert_eq!(check_case(&case, false).status, Status::Passed);
    }

    #[test]
    fn differences_and_unexpected_output_fail() {
        let dir = tempfile::tempdir().expect("tempdir");
        let case = write(dir.path(), "c.rsx", "print(\"hi\")\nprint(1 // 0)\n");
        write(dir.path(), "c.stdout", "hello\n");
        write(dir.path(), "c.exit", "0\n");
        let Status::Failed(f) = check_case(&case, false).status else {
            panic!("should fail")
        };
        assert_eq!(f.len(), 3, "{f:?}");
        assert!(f[0].starts_with("stdout differs") && f[0].contains("- ") && f[0].contains("hello"));
        assert!(f[1].starts_with("stderr should be empty"), "{}", f[1]);
        assert!(f[2].starts_with("exit differs"), "{}", f[2]);
    }

    #[test]
    fn a_bad_header_fails_the_case() {
        let dir = tempfile::tempdir().expect("tempdir");
        let case = write(dir.path(), "c.rsx", "# rsx: --no-such-flag\nprint(1)\n");
        match check_case(&case, false).status {
            Status::Failed(f) => assert!(f[0].contains("bad `# rsx:` header"), "{f:?}"),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn scenario_programs_are_not_cases_of_their_own() {
        let dir = tempfile::tempdir().expect("tempdir");
        write(
            dir.path(),
            "s.toml",
            "# rsx: scenario\n[[robot]]\nname = \"a\"\nprogram = \"a.rsx\"\n",
        );
        write(dir.path(), "a.rsx", "print(1)\n");
        write(dir.path(), "b.rsx", "print(2)\n");
        write(dir.path(), "pod.toml", "servos = 2\n");
        let found = collect(&[dir.path().to_path_buf()]).expect("collect");
        let names: Vec<String> = found
            .iter()
            .filter_map(|p| p.file_name())
            .map(|n| n.to_string_lossy().into_owned())
            .collect();
        assert_eq!(names, ["b.rsx", "s.toml"]);
    }

    #[test]
    fn a_case_writes_into_its_own_directory_and_reads_its_data() {
        let dir = tempfile::tempdir().expect("tempdir");
        std::fs::create_dir(dir.path().join("data")).expect("data/");
        let rooms = "{\"format\": \"rsx-qlearn\"}";
        write(&dir.path().join("data"), "q.json", rooms);
        let case = write(
            dir.path(),
            "c.rsx",
            "import qlearn\nlet R = qlearn.rooms({\"A\": [\"B\"], \"B\": []}, \"B\")\n\
             let Q = qlearn.train(R, \"B\", 0.8, 5)\nqlearn.save(Q, \"data/q.json\")\n\
             print(qlearn.load(\"data/q.json\") == Q)\n",
        );
        write(dir.path(), "c.stdout", "true\n");
        write(dir.path(), "c.exit", "0\n");
        assert_eq!(check_case(&case, false).status, Status::Passed);
        // The save went to the case's working directory, not beside it.
        assert_eq!(read(&dir.path().join("data/q.json")).as_deref(), Some(rooms));
    }

    #[test]
    fn the_report_counts_every_kind() {
        let s = Summary {
            results: vec![
                CaseResult {
                    path: "a.rsx".into(),
                    status: Status::Passed,
                },
                CaseResult {
                    path: "b.rsx".into(),
                    status: Status::Failed(vec!["stdout differs".into()]),
                },
                CaseResult {
                    path: "c.rsx".into(),
                    status: Status::Unchecked,
                },
            ],
        };
        assert_eq!(
            s.report(),
            "FAIL b.rsx: stdout differs\nUNCHECKED c.rsx: no expectations: run with --bless\n\
             1 passed, 1 failed, 1 unchecked\n"
        );
        assert!(!s.ok());
    }
}
