//! Hostile input: the `rsx` binary on the programs of `tests/hostile/`
//! and on generated ones (random bytes, very long lines, deep nesting of
//! every bracket and block), and the hub and the virtual Nexus fed
//! truncated, oversized and random frames. Every run must end by itself
//! with exit code 0, 1 or 2 and, unless it succeeded, a diagnostic: never
//! a signal, a panic, a backtrace or a hang.

use std::io::{Read, Write};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::nexus_support::{server, Raw};

struct Outcome {
    code: i32,
    stdout: String,
    stderr: String,
}

fn hostile(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/hostile")
        .join(name)
}

/// Runs `rsx ARGS` (through `sh` when `ulimit` is given) with `stdin`,
/// killing it after `limit`: a run that needs longer is a hang.
fn run_with(args: &[&str], stdin: &str, ulimit_kb: Option<u64>, limit: Duration) -> Outcome {
    let exe = env!("CARGO_BIN_EXE_rsx");
    let mut cmd = match ulimit_kb {
        Some(kb) => {
            let mut c = Command::new("sh");
            c.arg("-c")
                .arg(format!("ulimit -v {kb} && exec \"$0\" \"$@\""))
                .arg(exe)
                .args(args);
            c
        }
        None => {
            let mut c = Command::new(exe);
            c.args(args);
            c
        }
    };
    let mut child = cmd
        .env("NO_COLOR", "1")
        .env("RUST_BACKTRACE", "1")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("rsx starts");
    if let Some(mut i) = child.stdin.take() {
        let _ = i.write_all(stdin.as_bytes());
    }
    let mut out = child.stdout.take().expect("stdout");
    let mut err = child.stderr.take().expect("stderr");
    let reader = std::thread::spawn(move || {
        let mut s = Vec::new();
        let _ = out.read_to_end(&mut s);
        s
    });
    let err_reader = std::thread::spawn(move || {
        let mut s = Vec::new();
        let _ = err.read_to_end(&mut s);
        s
    });
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().expect("wait") {
            break s;
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("rsx {args:?} did not end within {limit:?} (a hang)");
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    let stdout = String::from_utf8_lossy(&reader.join().unwrap_or_default()).into_owned();
    let stderr = String::from_utf8_lossy(&err_reader.join().unwrap_or_default()).into_owned();
    let Some(code) = status.code() else {
        panic!("rsx {args:?} was killed by a signal ({status:?}); stderr:\n{stderr}");
    };
    let o = Outcome { code, stdout, stderr };
    assert_sane(&o, args);
    o
}

fn rsx(args: &[&str]) -> Outcome {
    run_with(args, "", None, Duration::from_secs(120))
}

/// Exit 0, 1 or 2; a diagnostic unless it succeeded; no panic.
fn assert_sane(o: &Outcome, args: &[&str]) {
    assert!(
        matches!(o.code, 0..=2),
        "rsx {args:?} exited {}; stderr:\n{}",
        o.code,
        o.stderr
    );
    for bad in [
        "panicked",
        "stack backtrace",
        "internal error",
        "RUST_BACKTRACE",
        "memory allocation of",
    ] {
        assert!(
            !o.stderr.contains(bad),
            "rsx {args:?}: `{bad}` in stderr:\n{}",
            o.stderr
        );
    }
    if o.code != 0 {
        assert!(
            !o.stderr.trim().is_empty(),
            "rsx {args:?} failed without a diagnostic"
        );
    }
}

/// `rsx run --virtual-time FILE ARGS`, expecting `code` and `needle` in
/// stderr.
fn run_case(file: &str, extra: &[&str], code: i32, needle: &str) -> Outcome {
    let path = hostile(file);
    let path = path.to_string_lossy();
    let mut args = vec!["run", "--virtual-time", &path];
    args.extend_from_slice(extra);
    let o = rsx(&args);
    assert_eq!(o.code, code, "{file} {extra:?}: stderr:\n{}", o.stderr);
    assert!(
        o.stderr.contains(needle),
        "{file}: no `{needle}` in:\n{}",
        o.stderr
    );
    o
}

#[test]
fn doubling_is_refused_before_the_allocation() {
    run_case("double_string.rsx", &[], 1, "a string may be at most 256 MiB");
    run_case("double_list.rsx", &[], 1, "the limit is 50000000");
    run_case("double_join.rsx", &[], 1, "a string may be at most 256 MiB");
    run_case("print_shared.rsx", &[], 1, "a string may be at most 256 MiB");
    // Under the address-space limit the issue found the abort with.
    let path = hostile("double_string.rsx");
    let o = run_with(
        &["run", &path.to_string_lossy()],
        "",
        Some(4 * 1024 * 1024),
        Duration::from_secs(120),
    );
    assert_eq!(o.code, 1, "{}", o.stderr);
    assert!(o.stderr.contains("at most 256 MiB"), "{}", o.stderr);
}

#[test]
fn the_size_limit_is_catchable_and_points_at_the_operation() {
    let o = run_case("double_caught.rsx", &[], 0, "");
    assert!(
        o.stdout.contains("caught: the string would be 512 MiB long"),
        "{}",
        o.stdout
    );
    assert!(o.stdout.ends_with("268435456\n"), "{}", o.stdout);
    let o = run_case("double_string.rsx", &[], 1, "double_string.rsx:2:19");
    assert!(o.stderr.contains("s + s"), "{}", o.stderr);
}

#[test]
fn slow_growth_stops_at_max_memory() {
    for file in ["push_forever.rsx", "map_forever.rsx"] {
        // (32 MiB: the limit works the same at any size, and a debug
        // build takes seconds, not minutes, to grow that far.)
        run_case(file, &["--max-memory", "32M"], 1, "out of memory");
    }
    let o = rsx(&[
        "run",
        "--max-memory",
        "lots",
        &hostile("push_forever.rsx").to_string_lossy(),
    ]);
    assert_eq!(o.code, 2, "{}", o.stderr);
}

#[test]
fn steps_and_time_are_bounded() {
    run_case(
        "exponential_calls.rsx",
        &["--max-steps", "100000"],
        1,
        "more than 100000 steps",
    );
    run_case(
        "exponential_calls.rsx",
        &["--timeout", "500"],
        1,
        "longer than 500 ms",
    );
    run_case("endless_loop.rsx", &["--timeout", "300"], 1, "longer than 300 ms");
    run_case(
        "double_nested.rsx",
        &["--max-steps", "5000"],
        1,
        "more than 5000 steps",
    );
    run_case("deep_recursion.rsx", &[], 1, "nested too deeply");
    // A program waiting on the paced robot clock stops at the deadline too.
    let dir = tempfile::tempdir().expect("tempdir");
    let slow = dir.path().join("slow.rsx");
    std::fs::write(&slow, "wait 600\nprint(\"never\")\n").expect("write");
    let start = Instant::now();
    let o = rsx(&["run", "--timeout", "300", &slow.to_string_lossy()]);
    assert_eq!(o.code, 1, "{}", o.stderr);
    assert!(o.stderr.contains("longer than 300 ms"), "{}", o.stderr);
    assert!(!o.stdout.contains("never"));
    assert!(start.elapsed() < Duration::from_secs(20));
}

/// A time limit that expires while the program waits on the paced robot
/// clock (`wait`, `synchronize`) is the same catchable error as in a loop
/// (docs/limits.md), and it stays spent: the next wait fails at once.
#[test]
fn a_timeout_in_a_paced_wait_is_catchable() {
    let dir = tempfile::tempdir().expect("tempdir");
    let prog = dir.path().join("caught.rsx");
    std::fs::write(
        &prog,
        "try wait 100000 catch e print(\"wait:\", e) end\n\
         try synchronize(100000) catch e print(\"synchronize:\", e) end\n\
         try wait 10 catch e print(\"again:\", e) end\n",
    )
    .expect("write");
    let start = Instant::now();
    let o = rsx(&["run", "--timeout", "300", &prog.to_string_lossy()]);
    assert_eq!(o.code, 0, "{}", o.stderr);
    assert_eq!(
        o.stdout,
        "wait: the program ran for longer than 300 ms\n\
         synchronize: the program ran for longer than 300 ms\n\
         again: the program ran for longer than 300 ms\n"
    );
    assert!(start.elapsed() < Duration::from_secs(20));
}

#[test]
fn robot_time_never_overflows_or_saturates() {
    run_case("wait_1e17.rsx", &[], 1, "wait 100000000000000000 is too long");
    run_case("wait_too_long.rsx", &[], 1, "is too long");
    let o = run_case("wait_to_the_end.rsx", &[], 1, "robot time ends in 7 ms");
    assert_eq!(o.stdout, "9223372036854775800\n");
    let o = run_case("synchronize_to_the_end.rsx", &[], 1, "past its end");
    assert_eq!(o.stdout, "");
    // Neither the emitter nor the compiler writes the refused wait.
    let path = hostile("wait_1e17.rsx");
    let path = path.to_string_lossy();
    for args in [vec!["run", "--target", "emit", &path], vec!["compile", &path]] {
        let o = rsx(&args);
        assert_eq!(o.code, 1, "{args:?}: {}", o.stderr);
        assert!(!o.stdout.contains("wait 1000"), "{args:?}: {}", o.stdout);
    }
}

/// What one command does with one hostile file: its exit code and the
/// texts its output must hold (stderr; stdout too when it succeeded).
type Expect = (i32, &'static [&'static str]);

/// Every file of `tests/hostile/`, and what `rsx check`, `rsx run` (in
/// virtual time, at most 20 000 steps) and `rsx compile` must do with it.
/// `None` for compile: the program never ends by itself, and `rsx compile`
/// takes no limits. The growing programs (`double_`, `push_`, `map_`,
/// `print_`) have tests of their own above, and are only checked here.
const EXPECTED: &[(&str, Expect, Option<Expect>, Option<Expect>)] = &[
    (
        "bom.rsx",
        (0, &[]),
        Some((0, &["a file with a byte order mark"])),
        Some((0, &["bom.rsx makes no robot command"])),
    ),
    (
        "compile_forever_computed.rsx",
        (0, &[]),
        Some((1, &["more than 20000 steps"])),
        Some((1, &["cannot compile `nod 0`"])),
    ),
    (
        "compile_forever_fails.rsx",
        (0, &[]),
        Some((1, &["position 1500 is out of range for servo 1"])),
        Some((1, &["its run 3 would fail"])),
    ),
    (
        "compile_forever_ok.rsx",
        (0, &[]),
        Some((1, &["more than 20000 steps"])),
        Some((0, &["move 1 to 500\nmove 1 to -500\nend\nsway 0\n"])),
    ),
    (
        "cr_only.rsx",
        (1, &["variable `oops` is not declared", "cr_only.rsx:3:7"]),
        None,
        None,
    ),
    (
        "crlf.rsx",
        (1, &["variable `oops` is not declared", "crlf.rsx:3:7"]),
        None,
        None,
    ),
    (
        "deep_recursion.rsx",
        (0, &[]),
        Some((1, &["calls are nested too deeply (more than 10000)"])),
        Some((1, &["calls are nested too deeply"])),
    ),
    ("double_caught.rsx", (0, &[]), None, None),
    ("double_join.rsx", (0, &[]), None, None),
    ("double_list.rsx", (0, &[]), None, None),
    ("double_nested.rsx", (0, &[]), None, None),
    ("double_string.rsx", (0, &[]), None, None),
    (
        "endless_loop.rsx",
        (0, &[]),
        Some((1, &["more than 20000 steps"])),
        None,
    ),
    (
        "exponential_calls.rsx",
        (0, &[]),
        Some((1, &["more than 20000 steps"])),
        None,
    ),
    (
        "huge_numbers.rsx",
        (
            1,
            &["integer literal is too large", "number literal is out of range"],
        ),
        None,
        None,
    ),
    (
        "initpos_maxpos.rsx",
        (0, &[]),
        Some((1, &["servo 1's initpos 1000 is above the new maxpos 500"])),
        Some((1, &["servo 1's initpos 1000 is above the new maxpos 500"])),
    ),
    (
        "initpos_minpos.rsx",
        (0, &[]),
        Some((1, &["servo 1's initpos -1000 is below the new minpos -500"])),
        Some((1, &["servo 1's initpos -1000 is below the new minpos -500"])),
    ),
    (
        "int_overflow.rsx",
        (0, &[]),
        Some((1, &["integer overflow in `*`"])),
        Some((1, &["integer overflow in `*`"])),
    ),
    (
        "invalid_utf8.rsx",
        (2, &["invalid_utf8.rsx is not UTF-8 text"]),
        None,
        None,
    ),
    (
        "keyword_soup.rsx",
        (
            1,
            &["unexpected `then`", "unexpected `while`", "unterminated string"],
        ),
        None,
        None,
    ),
    ("map_forever.rsx", (0, &[]), None, None),
    ("print_shared.rsx", (0, &[]), None, None),
    ("push_forever.rsx", (0, &[]), None, None),
    (
        "synchronize_to_the_end.rsx",
        (0, &[]),
        Some((1, &["1 ms would run robot time past its end"])),
        Some((1, &["cannot compile synchronize(9223372036854775807)"])),
    ),
    (
        "unterminated_single.rsx",
        (1, &["strings use double quotes"]),
        None,
        None,
    ),
    (
        "unterminated_string.rsx",
        (1, &["unterminated string"]),
        None,
        None,
    ),
    (
        "wait_1e17.rsx",
        (0, &[]),
        Some((1, &["wait 100000000000000000 is too long"])),
        Some((1, &["wait 100000000000000000 is too long"])),
    ),
    (
        "wait_to_the_end.rsx",
        (0, &[]),
        Some((1, &["robot time ends in 7 ms"])),
        Some((1, &["cannot compile synchronize(9223372036854775800)"])),
    ),
    (
        "wait_too_long.rsx",
        (0, &[]),
        Some((1, &["wait 92233720368547759 is too long"])),
        Some((1, &["wait 92233720368547759 is too long"])),
    ),
];

fn assert_expected(o: &Outcome, what: &str, (code, needles): Expect) {
    assert_eq!(
        o.code, code,
        "{what}: stdout:\n{}\nstderr:\n{}",
        o.stdout, o.stderr
    );
    for n in needles {
        assert!(
            o.stderr.contains(n) || (code == 0 && o.stdout.contains(n)),
            "{what}: no `{n}` in:\n{}{}",
            o.stdout,
            o.stderr
        );
    }
}

#[test]
fn every_hostile_file_checks_runs_and_compiles_as_expected() {
    let mut files: Vec<String> = std::fs::read_dir(hostile(""))
        .expect("tests/hostile")
        .filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned()))
        .filter(|n| n.ends_with(".rsx"))
        .collect();
    files.sort();
    let listed: Vec<&str> = EXPECTED.iter().map(|e| e.0).collect();
    assert_eq!(
        files, listed,
        "every file of tests/hostile/ has its expectations here"
    );
    for &(name, check, run, compile) in EXPECTED {
        let f = hostile(name);
        let f = f.to_string_lossy();
        assert_expected(&rsx(&["check", &f]), &format!("check {name}"), check);
        // A file that check refuses runs and compiles to the same error.
        let run = run.or((check.0 != 0).then_some(check));
        let compile = compile.or((check.0 != 0).then_some(check));
        if let Some(e) = run {
            let o = rsx(&[
                "run",
                "--virtual-time",
                "--max-steps",
                "20000",
                "--timeout",
                "10000",
                &f,
            ]);
            assert_expected(&o, &format!("run {name}"), e);
        }
        if let Some(e) = compile {
            assert_expected(&rsx(&["compile", &f]), &format!("compile {name}"), e);
        }
    }
}

/// Programs made here: random bytes, random tokens, very long lines, and
/// every bracket and block nested far deeper than allowed.
fn generated() -> Vec<(String, Vec<u8>)> {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut out = Vec::new();
    for i in 0..6 {
        let mut bytes = vec![0u8; 2000 + i * 3000];
        rng.fill_bytes(&mut bytes);
        out.push((format!("random_{i}.rsx"), bytes));
    }
    let words = [
        "if", "then", "else", "end", "while", "do", "for", "in", "func", "macro", "(", ")", "[", "]", "{",
        "}", "\"s\"", "1", "x", "=", "+", ",", ":", ";", "\n", "move", "to", "by", "wait", "try", "catch",
        "return",
    ];
    for i in 0..4 {
        let soup: Vec<&str> = (0..3000)
            .map(|_| words[(rng.next_u32() as usize) % words.len()])
            .collect();
        out.push((format!("soup_{i}.rsx"), soup.join(" ").into_bytes()));
    }
    let n = 200_000;
    out.push((
        "long_sum.rsx".into(),
        format!("print({}1)\n", "1 + ".repeat(n)).into_bytes(),
    ));
    out.push((
        "long_name.rsx".into(),
        format!("let {} = 1\n", "a".repeat(1 << 20)).into_bytes(),
    ));
    out.push((
        "long_string.rsx".into(),
        format!("print(len(\"{}\"))\n", "x".repeat(1 << 21)).into_bytes(),
    ));
    out.push((
        "long_comment.rsx".into(),
        format!("# {}\nprint(1)\n", "c".repeat(1 << 21)).into_bytes(),
    ));
    out.push((
        "long_list.rsx".into(),
        format!("print(len([{}0]))\n", "0, ".repeat(n)).into_bytes(),
    ));
    let depth = 50_000;
    let nest = |open: &str, close: &str| format!("print({}1{})\n", open.repeat(depth), close.repeat(depth));
    for (name, open, close) in [
        ("parens", "(", ")"),
        ("brackets", "[", "]"),
        ("not", "not ", ""),
        ("neg", "-", ""),
    ] {
        out.push((format!("deep_{name}.rsx"), nest(open, close).into_bytes()));
    }
    out.push((
        "deep_braces.rsx".into(),
        format!("print({}1{})\n", "{a: ".repeat(depth), "}".repeat(depth)).into_bytes(),
    ));
    out.push((
        "deep_suffix.rsx".into(),
        format!("let a = 1\nprint(a{})\n", ".b[0](1)".repeat(depth)).into_bytes(),
    ));
    for (name, open) in [
        ("if", "if true then\n"),
        ("while", "while false do\n"),
        ("for", "for i = 1 to 1 do\n"),
        ("func", "func f()\n"),
        ("lambda", "let f = func ()\n"),
        ("macro", "macro m\n"),
        ("try", "try\n"),
    ] {
        let text = format!("{}print(1)\n{}", open.repeat(depth), "end\n".repeat(depth));
        out.push((format!("deep_{name}.rsx"), text.into_bytes()));
        // The same without the ends: truncated.
        out.push((format!("open_{name}.rsx"), open.repeat(depth).into_bytes()));
    }
    out
}

#[test]
fn generated_hostile_programs_end_sanely() {
    let dir = tempfile::tempdir().expect("tempdir");
    for (name, bytes) in generated() {
        let path = dir.path().join(&name);
        std::fs::write(&path, &bytes).expect("write");
        let p = path.to_string_lossy();
        // `rsx run` parses and resolves as `rsx check` does (the same
        // front end, the same diagnostics), then runs what passed.
        let o = rsx(&[
            "run",
            "--virtual-time",
            "--max-steps",
            "1000000",
            "--timeout",
            "10000",
            &p,
        ]);
        // (A chain of `-` folds into one number: it nests nothing.)
        if name.starts_with("deep_") && name != "deep_neg.rsx" {
            assert!(o.stderr.contains("nested too deeply"), "{name}: {}", o.stderr);
        }
    }
}

#[test]
fn the_repl_survives_doubling_recursion_and_huge_loops() {
    let input = "let s = \"ab\"\nwhile true do s = s + s end\nprint(len(s))\n\
                 func f(n) return f(n + 1) end\nf(0)\n\
                 let i = 0\nwhile true do i = i + 1 end\n\
                 let l = range(100000000)\n\
                 print(\"still here\", i > 0)\n";
    let o = run_with(
        &["repl", "--max-steps", "1000000"],
        input,
        None,
        Duration::from_secs(120),
    );
    assert_eq!(o.code, 1, "{}", o.stderr);
    assert!(o.stdout.contains("268435456\n"), "{}", o.stdout);
    assert!(o.stdout.ends_with("still here true\n"), "{}", o.stdout);
    for needle in [
        "at most 256 MiB",
        "nested too deeply",
        "more than 1000000 steps",
        "the limit is 50000000",
    ] {
        assert!(o.stderr.contains(needle), "no `{needle}` in:\n{}", o.stderr);
    }
    // Each entry has the whole budget: a second long loop runs again.
    let input = "let i = 0\nwhile true do i = i + 1 end\nprint(i)\nwhile true do i = i + 1 end\nprint(i)\n";
    let o = run_with(
        &["repl", "--max-steps", "10000"],
        input,
        None,
        Duration::from_secs(60),
    );
    // (The walker counts a loop's steps before each run of its body, the
    // VM at the jump back: the body runs N or N + 1 times.)
    let counts: Vec<u64> = o.stdout.lines().filter_map(|l| l.parse().ok()).collect();
    assert!(
        matches!(counts.as_slice(), [a, b] if (10_000..=10_001).contains(a) && *b == 2 * a),
        "{}",
        o.stdout
    );
}

fn frame(body: &[u8]) -> Vec<u8> {
    let mut out = (body.len() as u32).to_be_bytes().to_vec();
    out.extend_from_slice(body);
    out
}

#[test]
fn the_hub_survives_truncated_oversized_and_random_frames() {
    use rsx::net::client::TcpLink;
    use rsx::net::hub::{HubConfig, HubHandle};
    use rsx::net::link::Link;
    use rsx::net::HaltSignal;

    let h = HubHandle::start("127.0.0.1:0", HubConfig::default()).expect("hub starts");
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut random = vec![0u8; 5000];
    rng.fill_bytes(&mut random);
    let hello = frame(br#"{"type":"hello","name":"X"}"#);
    let attacks: Vec<Vec<u8>> = vec![
        hello[..3].to_vec(),
        hello[..10].to_vec(),
        (64 * 1024 + 1u32).to_be_bytes().to_vec(),
        u32::MAX.to_be_bytes().to_vec(),
        frame(b"{not json"),
        frame(&[0xff; 100]),
        [
            hello.clone(),
            frame(br#"{"type":"msg","from":"X","kind":"k","data":"#),
        ]
        .concat(),
        [
            hello.clone(),
            (1u32 << 20).to_be_bytes().to_vec(),
            vec![b'x'; 1000],
        ]
        .concat(),
        random,
    ];
    for bytes in &attacks {
        let mut s = TcpStream::connect(h.addr).expect("connects");
        let _ = s.write_all(bytes);
        let _ = s.shutdown(std::net::Shutdown::Write);
    }
    // Robots still register and talk.
    let addr = h.addr.to_string();
    let mut a = TcpLink::connect(&addr, "A", None, HaltSignal::default()).expect("A connects");
    let mut b = TcpLink::connect(&addr, "B", None, HaltSignal::default()).expect("B connects");
    let m = rsx::net::wire::Message {
        from: String::new(),
        to: Some("B".into()),
        kind: "ping".into(),
        data: serde_json::json!(1),
        time: 0,
    };
    a.send(m).expect("sends");
    let end = Instant::now() + Duration::from_secs(10);
    let mut got = false;
    while !got && Instant::now() < end {
        if let Ok(std::task::Poll::Ready((Some(m), _))) = b.recv(200) {
            got = m.kind == "ping";
        }
    }
    assert!(got, "B never got the ping after the attacks");
}

#[test]
fn the_nexus_survives_truncated_oversized_and_random_messages() {
    let srv = server(1.0);
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut random = vec![0u8; 20_000];
    rng.fill_bytes(&mut random);
    let big = format!(
        "<msg id=\"9\"><x>{}</x></msg>",
        "y".repeat(rsx::nexus::MAX_MSG_BYTES + 10)
    );
    let deep = format!("<msg>{}", "<a>".repeat(10_000));
    let attacks: Vec<Vec<u8>> = vec![
        b"<msg id=\"1\"><open><nexus myName=\"x\"".to_vec(),
        b"<msg id=\"1\"><open><usbor myName=\"x\" usborName=\"SIM00000001\"/></open></msg><msg id=\"2\"><runQuickScript pod=\"1\">move 1 to ".to_vec(),
        big.into_bytes(),
        deep.into_bytes(),
        b"</msg></msg></msg><<<>>>&&&;;\x00\xff".to_vec(),
        random,
    ];
    for bytes in &attacks {
        let mut s = TcpStream::connect(srv.addr).expect("connects");
        let _ = s.write_all(bytes);
        let _ = s.shutdown(std::net::Shutdown::Write);
        // Read what it answers until it closes or goes quiet.
        let _ = s.set_read_timeout(Some(Duration::from_millis(300)));
        let mut buf = [0u8; 65536];
        while matches!(s.read(&mut buf), Ok(n) if n > 0) {}
    }
    // A well-behaved client still gets through.
    let mut r = Raw::connect(srv.addr);
    r.send("<msg id=\"1\"><open><nexus myName=\"after\"/></open></msg><msg id=\"2\"><identifyNexus/></msg>");
    r.wait_for("<nexusVer>1.1.0</nexusVer>", 10.0);
}
