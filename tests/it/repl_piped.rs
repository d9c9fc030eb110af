//! `rsx repl` with piped standard input, as golden-like cases: every
//! `tests/repl/NAME.in` is fed to the built binary and what it wrote is
//! compared with `NAME.out` (stdout), `NAME.err` (stderr; a missing file
//! means stderr must be empty) and `NAME.exit` (the exit code; missing means
//! 0). A first line `# args: FLAGS` adds flags after `rsx repl
//! --virtual-time`. The cases run in `tests/repl/`, so `:load FILE` is
//! relative to it. `RSX_BLESS=1` writes the expectation files instead, and
//! then fails, so that a run with it set can never pass as a check.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

struct Run {
    stdout: String,
    stderr: String,
    code: i32,
}

fn run_case(dir: &Path, input: &[u8], args: &[String]) -> Run {
    let home = tempdir();
    // A Nexus target runs in real time (`--virtual-time` is refused there).
    let nexus = args.iter().any(|a| a.starts_with("nexus://"));
    let mut child = Command::new(env!("CARGO_BIN_EXE_rsx"))
        .arg("repl")
        .args(if nexus { None } else { Some("--virtual-time") })
        .args(args)
        .current_dir(dir)
        .env("NO_COLOR", "1")
        .env("XDG_DATA_HOME", &home)
        .env("HOME", &home)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the rsx binary starts");
    {
        let mut stdin = child.stdin.take().expect("stdin is piped");
        // The REPL may end before it has read everything (`:quit`, a
        // target that cannot be reached): a broken pipe is no failure.
        let _ = stdin.write_all(input);
    }
    let out = child.wait_with_output().expect("the REPL finishes");
    let _ = fs::remove_dir_all(&home);
    Run {
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
        code: out.status.code().unwrap_or(-1),
    }
}

fn tempdir() -> PathBuf {
    use std::sync::atomic::{AtomicU32, Ordering};
    static N: AtomicU32 = AtomicU32::new(0);
    let p = std::env::temp_dir().join(format!(
        "rsx-repl-piped-{}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::SeqCst)
    ));
    fs::create_dir_all(&p).expect("a temporary directory");
    p
}

fn header_args(input: &str) -> Vec<String> {
    input
        .lines()
        .next()
        .and_then(|l| l.strip_prefix("# args:"))
        .map(|a| a.split_whitespace().map(str::to_string).collect())
        .unwrap_or_default()
}

fn read_or(path: &Path, default: &str) -> String {
    fs::read_to_string(path).unwrap_or_else(|_| default.to_string())
}

#[test]
fn piped_cases() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/repl");
    let bless = std::env::var_os("RSX_BLESS").is_some();
    let mut cases: Vec<PathBuf> = fs::read_dir(&dir)
        .expect("tests/repl exists")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "in"))
        .collect();
    cases.sort();
    assert!(cases.len() >= 8, "expected the REPL cases in {}", dir.display());
    let mut failures = Vec::new();
    for case in &cases {
        let input = fs::read_to_string(case).expect("case input is text");
        let run = run_case(&dir, input.as_bytes(), &header_args(&input));
        let (out, err, exit) = (
            case.with_extension("out"),
            case.with_extension("err"),
            case.with_extension("exit"),
        );
        if bless {
            fs::write(&out, &run.stdout).expect("write .out");
            if run.stderr.is_empty() {
                let _ = fs::remove_file(&err);
            } else {
                fs::write(&err, &run.stderr).expect("write .err");
            }
            if run.code == 0 {
                let _ = fs::remove_file(&exit);
            } else {
                fs::write(&exit, format!("{}\n", run.code)).expect("write .exit");
            }
            failures.push(format!("{}: blessed", case.display()));
            continue;
        }
        let name = case
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let want_out = read_or(&out, "");
        let want_err = read_or(&err, "");
        let want_exit: i32 = read_or(&exit, "0")
            .trim()
            .parse()
            .expect("NAME.exit holds a number");
        if run.stdout != want_out {
            failures.push(format!(
                "{name}: stdout differs\n--- expected\n{want_out}--- got\n{}",
                run.stdout
            ));
        }
        if run.stderr != want_err {
            failures.push(format!(
                "{name}: stderr differs\n--- expected\n{want_err}--- got\n{}",
                run.stderr
            ));
        }
        if run.code != want_exit {
            failures.push(format!("{name}: exit code {} (expected {want_exit})", run.code));
        }
    }
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

/// The example of the task: two lines, one result.
#[test]
fn piped_lines_share_state() {
    let dir = std::env::temp_dir();
    let run = run_case(&dir, b"let x = 2\nprint(x * 21)\n", &[]);
    assert_eq!(run.stdout, "42\n");
    assert_eq!(run.stderr, "");
    assert_eq!(run.code, 0);
}

/// Piped mode writes no prompt and no terminal control codes.
#[test]
fn piped_output_has_no_prompts_or_escapes() {
    let dir = std::env::temp_dir();
    let run = run_case(&dir, b"1 + 1\nfunc f()\nreturn 1\nend\nnosuch\n", &[]);
    assert_eq!(run.stdout, "2\n");
    for text in [&run.stdout, &run.stderr] {
        assert!(!text.contains("rsx>"), "{text}");
        assert!(!text.contains("...>"), "{text}");
        assert!(!text.contains('\x1b'), "{text:?}");
    }
    assert!(run.stderr.contains("unknown command `nosuch`"), "{}", run.stderr);
    assert_eq!(run.code, 1);
}

/// Input that is not UTF-8 is reported with its line and the REPL goes on.
#[test]
fn piped_invalid_utf8_line() {
    let dir = std::env::temp_dir();
    let run = run_case(&dir, b"print(1)\n\xff\xfe\nprint(2)\n", &[]);
    assert_eq!(run.stdout, "1\n2\n");
    assert!(
        run.stderr.contains("line 2 of the input is not UTF-8"),
        "{}",
        run.stderr
    );
    assert_eq!(run.code, 1);
}

/// A target that cannot be reached is an error before the first line.
#[test]
fn unreachable_target_is_an_error() {
    let dir = std::env::temp_dir();
    let run = run_case(
        &dir,
        b"print(1)\n",
        &["--target".into(), "nexus://127.0.0.1:9".into()],
    );
    assert_eq!(run.stdout, "");
    assert!(
        run.stderr
            .starts_with("error: cannot connect to the Nexus at 127.0.0.1:9"),
        "{}",
        run.stderr
    );
    assert_eq!(run.code, 1);
}

/// Ctrl-C (SIGINT) stops a piped session that is running a loop: the
/// loop is reported as interrupted and the exit code is 130.
#[cfg(unix)]
#[test]
fn sigint_stops_a_piped_session() {
    use std::io::{BufRead, BufReader};
    let home = tempdir();
    let mut child = Command::new(env!("CARGO_BIN_EXE_rsx"))
        .args(["repl", "--virtual-time"])
        .env("NO_COLOR", "1")
        .env("HOME", &home)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the rsx binary starts");
    let mut stdin = child.stdin.take().expect("stdin is piped");
    stdin
        .write_all(b"print(\"start\" + \"ed\"); while true do end\nprint(\"not reached\")\n")
        .expect("write");
    let mut out = BufReader::new(child.stdout.take().expect("stdout is piped"));
    let mut first = String::new();
    out.read_line(&mut first).expect("the first line");
    assert_eq!(first, "started\n");
    std::thread::sleep(std::time::Duration::from_millis(200));
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(status.success());
    let output = child.wait_with_output().expect("the REPL ends");
    let _ = fs::remove_dir_all(&home);
    let mut rest = String::new();
    let _ = std::io::Read::read_to_string(&mut out, &mut rest);
    assert_eq!(rest, "", "nothing runs after the interrupt");
    assert!(String::from_utf8_lossy(&output.stderr).contains("interrupted"));
    assert_eq!(output.status.code(), Some(130));
    drop(stdin);
}

/// A long session frees what each line needed to parse: 3 000 lines that
/// each make a list stay within a heap limit of 24 MiB (the parser used to
/// leave about 19 KB behind a line, chumsky's recursive rules being a
/// reference cycle: 57 MB here, and `range` refused as out of memory from
/// about line 1 300 on).
#[test]
fn a_long_session_frees_what_each_line_parsed() {
    let dir = std::env::temp_dir();
    let input = "let x = range(10)\n".repeat(3000) + "print(len(x))\n";
    let args = ["--max-memory".to_string(), "24m".to_string()];
    let r = run_case(&dir, input.as_bytes(), &args);
    assert_eq!((r.code, r.stdout.as_str()), (0, "10\n"), "{}", r.stderr);
    assert_eq!(r.stderr, "");
}
