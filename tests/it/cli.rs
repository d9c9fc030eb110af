//! The command line's exit codes and flags, through the built binary:
//! usage errors (an unreadable or invalid `--pod`/`--world`, a bad
//! `nexus://` option, `-o` without `--target emit`) exit 2 before anything
//! runs; `rsx compile` offers only the flags it uses, writes no files and
//! writes its script atomically with `-o` and is bounded by the limits of
//! `rsx run`; `rsx check` of several files; the README's command table lists every
//! flag of the rows that spell their flags out.

use std::path::Path;
use std::process::{Command, Stdio};

struct Out {
    code: Option<i32>,
    stdout: String,
    stderr: String,
}

fn rsx_in(dir: &Path, args: &[&str]) -> Out {
    let out = Command::new(env!("CARGO_BIN_EXE_rsx"))
        .args(args)
        .current_dir(dir)
        .env("NO_COLOR", "1")
        .stdin(Stdio::null())
        .output()
        .expect("rsx runs");
    Out {
        code: out.status.code(),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

fn temp_with(files: &[(&str, &str)]) -> tempfile::TempDir {
    let dir = tempfile::tempdir().expect("a temporary directory");
    for (name, text) in files {
        std::fs::write(dir.path().join(name), text).expect("write a file");
    }
    dir
}

const MOVE: (&str, &str) = ("m.rsx", "move 1 to 100\nprint(\"moved\")\n");

#[test]
fn unreadable_or_invalid_pod_and_world_files_are_usage_errors() {
    let dir = temp_with(&[MOVE, ("bad.toml", "servos = \"six\"\n")]);
    for args in [
        &["run", "--virtual-time", "--pod", "missing.toml", "m.rsx"][..],
        &["run", "--virtual-time", "--pod", "bad.toml", "m.rsx"],
        &["run", "--virtual-time", "--world", "missing.toml", "m.rsx"],
        &["run", "--virtual-time", "--world", "bad.toml", "m.rsx"],
        &["compile", "--pod", "missing.toml", "m.rsx"],
        &["compile", "--world", "bad.toml", "m.rsx"],
        &["repl", "--pod", "missing.toml"],
        &["nexus", "--pod", "missing.toml"],
        &["nexus", "--pod", "bad.toml"],
    ] {
        let o = rsx_in(dir.path(), args);
        assert_eq!(o.code, Some(2), "{args:?}: {}", o.stderr);
        assert!(
            o.stderr.contains(".toml"),
            "{args:?}: names the file: {}",
            o.stderr
        );
        assert!(o.stdout.is_empty(), "{args:?}: nothing ran: {}", o.stdout);
    }
}

#[test]
fn bad_nexus_addresses_are_usage_errors() {
    let dir = temp_with(&[MOVE]);
    for target in [
        "nexus://localhost:4575?bogus=1",
        "nexus://localhost:4575?pod=x",
        "nexus://localhost:99999",
        "nexus://",
    ] {
        let o = rsx_in(dir.path(), &["run", "--target", target, "m.rsx"]);
        assert_eq!(o.code, Some(2), "{target}: {}", o.stderr);
        assert!(o.stdout.is_empty());
    }
}

#[test]
fn output_file_needs_target_emit() {
    let dir = temp_with(&[MOVE]);
    let o = rsx_in(dir.path(), &["run", "--virtual-time", "-o", "x.rbx", "m.rsx"]);
    assert_eq!(o.code, Some(2), "{}", o.stderr);
    assert!(o.stderr.contains("--target emit"), "{}", o.stderr);
    assert!(!dir.path().join("x.rbx").exists(), "no file is created");

    let o = rsx_in(dir.path(), &["run", "--target", "emit", "-o", "x.rbx", "m.rsx"]);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    assert_eq!(o.stdout, "moved\n", "the program's output stays on stdout");
    let rbx = std::fs::read_to_string(dir.path().join("x.rbx")).expect("x.rbx written");
    assert_eq!(rbx, "move 1 to 100\n");
}

#[test]
fn compile_offers_only_the_flags_it_uses() {
    let o = rsx_in(Path::new("."), &["compile", "--help"]);
    assert_eq!(o.code, Some(0));
    for used in [
        "--output",
        "--annotate",
        "--seed",
        "--pod",
        "--world",
        "--max-steps",
        "--max-depth",
        "--timeout",
        "--max-memory",
    ] {
        assert!(o.stdout.contains(used), "{used}: {}", o.stdout);
    }
    for unused in [
        "--target",
        "--hub",
        "--robot",
        "--token",
        "--report-every",
        "--virtual-time",
        "--trace",
    ] {
        assert!(!o.stdout.contains(unused), "{unused} is offered: {}", o.stdout);
    }
    let dir = temp_with(&[MOVE]);
    let o = rsx_in(dir.path(), &["compile", "--target", "emit", "m.rsx"]);
    assert_eq!(o.code, Some(2), "{}", o.stderr);
}

/// `rsx compile` takes the limits of `rsx run` (docs/limits.md): a
/// program that never ends, grows without bound or recurses too deeply
/// stops with the limit's error, exit 1 and no script.
#[test]
fn compile_is_bounded_by_the_limits_of_run() {
    let dir = temp_with(&[
        ("forever.rsx", "while true do end\n"),
        ("grow.rsx", "let l = []\nwhile true do push(l, [1, 2, 3]) end\n"),
        ("deep.rsx", "func d(n) return d(n + 1) end\nmove 1 to 10\nd(0)\n"),
    ]);
    for (args, said) in [
        (
            &["compile", "--max-steps", "5000", "forever.rsx"][..],
            "more than 5000 steps",
        ),
        (
            &["compile", "--timeout", "200", "forever.rsx"],
            "longer than 200 ms",
        ),
        (&["compile", "--max-memory", "64M", "grow.rsx"], "out of memory"),
        (&["compile", "--max-depth", "50", "deep.rsx"], "more than 50"),
    ] {
        let o = rsx_in(dir.path(), args);
        assert_eq!(o.code, Some(1), "{args:?}: {}", o.stderr);
        assert!(o.stderr.contains(said), "{args:?}: {}", o.stderr);
        assert!(o.stdout.is_empty(), "{args:?}: no script: {}", o.stdout);
    }
}

/// The limits of one function's size (docs/limits.md) are errors before
/// anything runs, `rsx check` included, at the use that does not fit; the
/// field names are counted on their own (other constants do not count).
#[test]
fn function_size_limits_are_found_before_anything_runs() {
    let mut fields = String::from("print(\"ran\")\nlet m = {}\n");
    let mut one_field = String::from("let m = {}\n");
    let mut funcs = String::from("print(\"ran\")\nlet l = []\n");
    for i in 0..=65_536 {
        fields.push_str(&format!("m.f{i} = 1\n"));
        one_field.push_str(&format!("m.f = \"s{i}\"\n"));
        funcs.push_str(&format!("push(l, func () return {i} end)\n"));
    }
    one_field.push_str("print(m.f)\n");
    let dir = temp_with(&[
        ("fields.rsx", &fields),
        ("one.rsx", &one_field),
        ("funcs.rsx", &funcs),
    ]);
    for (cmd, file, said, at) in [
        (
            "check",
            "fields.rsx",
            "at most 65536 different field names",
            "fields.rsx:65539:1",
        ),
        (
            "check",
            "funcs.rsx",
            "at most 65536 functions directly in its body",
            "funcs.rsx:65539:9",
        ),
    ] {
        let o = rsx_in(dir.path(), &[cmd, file]);
        assert_eq!(o.code, Some(1), "{cmd} {file}: {}", o.stderr);
        assert!(
            o.stderr.contains(said) && o.stderr.contains(at),
            "{cmd} {file}: {}",
            o.stderr
        );
        assert!(o.stdout.is_empty(), "nothing ran: {}", o.stdout);
    }
    let o = rsx_in(dir.path(), &["run", "one.rsx"]);
    assert_eq!((o.code, o.stdout.as_str()), (Some(0), "s65536\n"), "{}", o.stderr);
}

/// `--max-depth 0` would allow no call at all (it once allowed one): it
/// is refused as a usage error, before anything runs.
#[test]
fn max_depth_zero_is_a_usage_error() {
    let dir = temp_with(&[MOVE]);
    for cmd in ["run", "compile"] {
        let o = rsx_in(dir.path(), &[cmd, "--max-depth", "0", "m.rsx"]);
        assert_eq!(o.code, Some(2), "{cmd}: {}", o.stderr);
        assert!(o.stderr.contains("at least 1"), "{cmd}: {}", o.stderr);
        assert!(o.stdout.is_empty(), "{cmd}: {}", o.stdout);
    }
    let o = rsx_in(
        dir.path(),
        &["run", "--max-depth", "1", "--virtual-time", "m.rsx"],
    );
    assert_eq!(o.code, Some(0), "{}", o.stderr);
}

#[test]
fn compile_writes_no_files_and_output_is_atomic() {
    let dir = temp_with(&[
        (
            "save.rsx",
            "import qlearn\nmove 1 to 100\nlet R = qlearn.rooms({\"A\": [\"B\"], \"B\": []}, \"B\")\n\
             qlearn.save(qlearn.train(R, \"B\", 0.8, 5), \"q.json\")\n",
        ),
        MOVE,
        ("args.rsx", "move 1 to int(args()[0])\n"),
    ]);
    let o = rsx_in(dir.path(), &["compile", "save.rsx"]);
    assert_eq!(o.code, Some(1), "{}", o.stderr);
    assert!(o.stderr.contains("writes no files"), "{}", o.stderr);
    assert!(!dir.path().join("q.json").exists());

    // -o: written when compilation succeeds, left alone when it fails.
    std::fs::write(dir.path().join("out.rbx"), "old\n").expect("write");
    let o = rsx_in(dir.path(), &["compile", "save.rsx", "-o", "out.rbx"]);
    assert_eq!(o.code, Some(1));
    assert_eq!(
        std::fs::read_to_string(dir.path().join("out.rbx"))
            .ok()
            .as_deref(),
        Some("old\n")
    );
    let o = rsx_in(dir.path(), &["compile", "m.rsx", "-o", "out.rbx"]);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    assert!(o.stdout.is_empty(), "the script goes to the file: {}", o.stdout);
    assert_eq!(
        std::fs::read_to_string(dir.path().join("out.rbx"))
            .ok()
            .as_deref(),
        Some("move 1 to 100\n")
    );
    let names: Vec<String> = std::fs::read_dir(dir.path())
        .expect("readable")
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(names.is_empty(), "no temporary files left: {names:?}");

    // The program's arguments after `--`.
    let o = rsx_in(dir.path(), &["compile", "args.rsx", "--", "250"]);
    assert_eq!(
        (o.code, o.stdout.as_str()),
        (Some(0), "move 1 to 250\n"),
        "{}",
        o.stderr
    );
}

#[test]
fn check_reports_every_file() {
    let dir = temp_with(&[
        ("ok.rsx", "print(1)\n"),
        ("a.rsx", "print(undeclared_a)\n"),
        ("b.rsx", "print(1\n"),
    ]);
    let o = rsx_in(dir.path(), &["check", "ok.rsx", "a.rsx", "b.rsx"]);
    assert_eq!(o.code, Some(1), "{}", o.stderr);
    assert!(
        o.stderr.contains("a.rsx:1:7") && o.stderr.contains("undeclared_a"),
        "{}",
        o.stderr
    );
    assert!(o.stderr.contains("b.rsx:"), "{}", o.stderr);
    assert!(o.stdout.is_empty(), "check runs nothing");
    let o = rsx_in(dir.path(), &["check", "ok.rsx", "ok.rsx"]);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    let o = rsx_in(dir.path(), &["check", "ok.rsx", "missing.rsx"]);
    assert_eq!(o.code, Some(2), "{}", o.stderr);
}

/// The README's command table lists every flag of the commands whose row
/// spells out their flags (`rsx nexus`, `rsx hub`, `rsx scenario`): a flag
/// added to `--help` and not to the table fails here.
#[test]
fn the_readme_command_table_lists_every_flag() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let readme = std::fs::read_to_string(root.join("README.md")).expect("README.md");
    for cmd in ["nexus", "hub", "scenario"] {
        let row = readme
            .lines()
            .find(|l| l.starts_with(&format!("| `rsx {cmd} ")))
            .unwrap_or_else(|| panic!("no README row for rsx {cmd}"));
        let help = rsx_in(root, &[cmd, "--help"]);
        assert_eq!(help.code, Some(0), "{}", help.stderr);
        let flags: Vec<&str> = help
            .stdout
            .lines()
            .filter_map(|l| {
                l.trim_start()
                    .split([' ', ',', '='])
                    .find(|w| w.starts_with("--"))
            })
            .filter(|f| !matches!(*f, "--help" | "--version"))
            .collect();
        assert!(flags.len() >= 3, "rsx {cmd} --help: {}", help.stdout);
        for flag in flags {
            let listed = row
                .split(|c: char| !(c.is_ascii_alphanumeric() || c == '-'))
                .any(|w| w == flag);
            assert!(listed, "README's rsx {cmd} row lacks {flag}:\n{row}");
        }
    }
}
