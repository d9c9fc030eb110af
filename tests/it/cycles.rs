//! Memory that is freed, reference cycles included, and stacks given back
//! after a deep recursion is caught: the `rsx` binary (whose counting
//! allocator `--max-memory` reads) in its own process, with programs that
//! would need many times their limit if nothing were freed.

use std::io::Write;
use std::process::{Command, Stdio};

/// Runs `rsx run ARGS FILE` on `program`; exit code, stdout and stderr.
fn run(program: &str, args: &[&str]) -> (Option<i32>, String, String) {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("cycles.rsx");
    let mut f = std::fs::File::create(&path).expect("temp file");
    f.write_all(program.as_bytes()).expect("write program");
    drop(f);
    let out = Command::new(env!("CARGO_BIN_EXE_rsx"))
        .arg("run")
        .args(args)
        .arg(&path)
        .env("NO_COLOR", "1")
        .stdin(Stdio::null())
        .output()
        .expect("run rsx");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn cycles_made_three_million_times_stay_within_64_mib() {
    // Each turn leaves two cycles: a nested function that calls itself
    // (its closure holds the cell that holds it) and a list that holds
    // itself (a map that holds itself is freed the same way: the unit
    // tests of `value::cycles`). Unfreed, they would take about 600 MiB;
    // cycles still in use stay whole.
    let program = r#"
func mk(k)
  func g(n)
    if n == 0 then return k end
    return g(n - 1)
  end
  return g(2)
end
let keep = [0]
push(keep, keep)
let alive = mk(5)
func keeper()
  func h(n)
    if n == 0 then return "h" end
    return h(n - 1)
  end
  return h
end
let h = keeper()
let t = 0
for i = 1 to 3000000 do
  t = t + mk(i % 3)
  let l = [i]
  push(l, l)
  if i % 1000000 == 0 then keep[0] = keep[0] + 1 end
end
print(t, alive, keep[0], len(keep[1][1][1]), h(10))
"#;
    let (code, out, err) = run(program, &["--max-memory", "64M"]);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(out, "3000000 5 3 2 h\n");
}

#[test]
fn a_big_list_in_a_cycle_is_freed_before_the_heap_is_full() {
    // 400 lists of 100 000 items each in a cycle: 640 MiB unfreed, with
    // too few containers made for their count alone to start a pass.
    let program = r#"
let n = 0
for i = 1 to 400 do
  let l = range(100000)
  push(l, l)
  n = n + len(l)
end
print(n)
"#;
    let (code, out, err) = run(program, &["--max-memory", "64M"]);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(out, "40000400\n");
}

#[test]
fn after_a_deep_recursion_is_caught_the_program_goes_on() {
    // The recursion fills the 64 MiB with stack; once it is caught the
    // stacks are given back, so a 16 MiB list fits, and it can happen again.
    let program = r#"
func d(n)
  if n == 0 then return 0 end
  return d(n - 1) + 1
end
for round = 1 to 2 do
  try
    print(d(10000000))
  catch e
    print("caught:", e)
  end
  print(len(range(1000000)))
end
"#;
    let (code, out, err) = run(program, &["--max-memory", "64M", "--max-depth", "100000000"]);
    assert_eq!(code, Some(0), "{err}");
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 4, "{out}");
    for pair in lines.chunks(2) {
        assert!(
            pair.first()
                .is_some_and(|l| l.starts_with("caught: out of memory")),
            "{out}"
        );
        assert_eq!(pair.get(1).copied(), Some("1000000"), "{out}");
    }
}
