//! The round-trip property of `rsx compile`: for every program that
//! compiles, running the emitted plain Rascal through rsx gives the same
//! trace (commands and robot times) as running the source. Checked over
//! every example and every golden case: every program that compiles must
//! round-trip. Programs that run until stopped (a macro repeated forever)
//! are interrupted after a few seconds: then both sides must have run
//! until stopped, and the shorter trace must be the start of the longer.
//! A program that `rsx compile` refuses must be one that cannot be
//! compiled (the refusal names `rsx compile`) or that fails when run.

use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::Duration;

use clap::Parser;
use rsx::driver::args::{Cli, Command};
use rsx::driver::stack::STACK_SIZE;
use rsx::run::{self, Program, RunOptions};
use rsx::sink::Captured;
use rsx::sync::Interrupt;

fn options_for(path: &Path, text: &str) -> RunOptions {
    let mut argv = vec!["rsx".to_string(), "run".to_string(), path.display().to_string()];
    let header = rsx::driver::header::header_args(text);
    if !matches!(
        header.first().map(String::as_str),
        Some("check" | "compile" | "run")
    ) {
        argv.extend(header);
    }
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let mut o = match Cli::try_parse_from(&argv).map(|c| c.command) {
        Ok(Command::Run { common, args, .. }) => {
            let mut o = common.options();
            o.args = args;
            o
        }
        _ => RunOptions::default(),
    };
    for p in [&mut o.pod, &mut o.world].into_iter().flatten() {
        if p.is_relative() {
            *p = dir.join(&*p);
        }
    }
    o.target = run::TargetSpec::Sim;
    o.virtual_time = true;
    o.trace = true;
    // What a program writes lands in a scratch directory, never the tree.
    let scratch = std::env::temp_dir().join(format!("rsx-roundtrip-{}", std::process::id()));
    let _ = std::fs::create_dir_all(&scratch);
    o.workdir = Some(scratch);
    o
}

fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rsx") {
            out.push(p);
        }
    }
}

/// docs/rascal.md and a Nexus's own reading: the script is split and
/// classified by the Nexus's rules, every command is one rsx's firmware
/// stand-in accepts, in canonical form (lower case, single spaces, no `:`).
fn nexus_accepts(script: &str, pod: Option<&Path>) -> Result<(), String> {
    use rsx::rascal::engine::{Exec, Step};
    use rsx::rascal::script::Script;
    for line in script.lines() {
        if line.contains(':') || line.contains(';') {
            return Err(format!("separator in `{line}`"));
        }
        if line != line.to_lowercase() || line.contains("  ") || line != line.trim() {
            return Err(format!("not canonical: `{line}`"));
        }
        if line.starts_with("pause") {
            return Err("`pause`".into());
        }
    }
    let config = match pod {
        Some(p) => rsx::robot::config::load_pod(p)?,
        None => rsx::robot::pod::PodConfig::classic(),
    };
    let mut pod = rsx::robot::pod::Pod::new(config);
    let parsed = std::sync::Arc::new(Script::parse(script));
    let mut exec = Exec::lines(parsed.clone(), -1, -1);
    for _ in 0..200_000 {
        match exec.step() {
            Step::Native { cmd } => {
                let text = &cmd.text;
                rsx::rascal::native::run(&mut pod, text).map_err(|e| format!("`{text}`: {e:?}"))?;
            }
            Step::Wait { .. } | Step::Busy => {}
            Step::Error(e) => return Err(format!("{e:?}")),
            Step::Done => return Ok(()),
        }
    }
    // A macro repeated forever: accepted as far as it ran.
    Ok(())
}

enum Verdict {
    Refused,
    Endless,
    Same,
    Differs(String),
}

fn check(path: PathBuf, text: String, stop: Interrupt) -> Verdict {
    let mut opts = options_for(&path, &text);
    opts.interrupt = Some(stop);
    let program = Program {
        name: path.display().to_string(),
        path: Some(path.clone()),
        text,
    };
    let cap = Captured::new();
    if rsx::compile::compile_program(&program, &opts, false, cap.sinks()) != run::EXIT_OK {
        let why = cap.err.contents();
        if why.contains("rsx compile") {
            return Verdict::Refused;
        }
        let source_run = Captured::new();
        return match run::run_program(&program, &opts, source_run.sinks()) {
            run::EXIT_OK => Verdict::Differs(format!(
                "{}: `rsx compile` refused a program that runs:\n{why}",
                path.display()
            )),
            _ => Verdict::Refused,
        };
    }
    let script = cap.emit.contents();
    if let Err(e) = nexus_accepts(&script, opts.pod.as_deref()) {
        return Verdict::Differs(format!(
            "{}: a Nexus would reject the compiled script: {e}\n{script}",
            path.display()
        ));
    }
    let source_run = Captured::new();
    let code_a = run::run_program(&program, &opts, source_run.sinks());
    let plain = Program {
        name: "compiled.rbx".into(),
        path: None,
        text: script.clone(),
    };
    let plain_opts = RunOptions {
        args: Vec::new(),
        ..opts.clone()
    };
    let plain_run = Captured::new();
    let code_b = run::run_program(&plain, &plain_opts, plain_run.sinks());
    let (ta, tb) = (source_run.trace.contents(), plain_run.trace.contents());
    // A step limit counts the steps of each program, and a compiled script
    // takes other steps than its source: stopped by it, both traces are
    // compared as those of programs stopped at different moments.
    let step_limited = |c: &Captured| c.err.contents().contains("the program ran for more than");
    let both_step_limited = code_a == code_b && step_limited(&source_run) && step_limited(&plain_run);
    if (code_a == run::EXIT_INTERRUPTED && code_b == run::EXIT_INTERRUPTED) || both_step_limited {
        // Both ran until stopped, at different moments: one trace is the
        // start of the other (the last line may have been cut off).
        let (short, long) = if ta.len() <= tb.len() {
            (&ta, &tb)
        } else {
            (&tb, &ta)
        };
        let whole = short.rfind('\n').map_or("", |i| &short[..=i]);
        if long.starts_with(whole) {
            return Verdict::Endless;
        }
        return Verdict::Differs(format!(
            "{}: both run until stopped, with different traces",
            path.display()
        ));
    }
    if code_a == run::EXIT_INTERRUPTED || code_b == run::EXIT_INTERRUPTED {
        return Verdict::Differs(format!(
            "{}: only the {} runs until stopped (exit {code_a}/{code_b})",
            path.display(),
            if code_a == run::EXIT_INTERRUPTED {
                "source"
            } else {
                "compiled script"
            }
        ));
    }
    if code_a == run::EXIT_OK && code_b == run::EXIT_OK && ta == tb {
        // The same script in the plain-Rascal mode, with the Robix host rules.
        let rbx_run = Captured::new();
        let rbx_opts = RunOptions {
            rascal: true,
            ..plain_opts.clone()
        };
        let code_c = run::run_program(&plain, &rbx_opts, rbx_run.sinks());
        if code_c == run::EXIT_OK && rbx_run.trace.contents() == ta {
            return Verdict::Same;
        }
        return Verdict::Differs(format!(
            "{}: in the .rbx mode, exit {code_c}\n--- source trace\n{ta}\n--- .rbx trace\n{}\n--- script\n{script}\n{}",
            path.display(),
            rbx_run.trace.contents(),
            rbx_run.err.contents()
        ));
    }
    Verdict::Differs(format!(
        "{}: exit {code_a}/{code_b}\n--- source trace\n{}\n--- compiled trace\n{}\n--- script\n{script}\n{}",
        path.display(),
        source_run.trace.contents(),
        plain_run.trace.contents(),
        plain_run.err.contents()
    ))
}

/// The verdict on one file, its runs stopped after `budget` (then 10 s more
/// to end).
fn verdict_within(path: &Path, text: &str, budget: Duration) -> Verdict {
    let stop = Interrupt::new();
    let flag = stop.clone();
    let (tx, rx) = mpsc::channel();
    let shown = path.display().to_string();
    let (path, text) = (path.to_path_buf(), text.to_string());
    std::thread::Builder::new()
        .stack_size(STACK_SIZE)
        .spawn(move || {
            let _ = tx.send(check(path, text, flag));
        })
        .expect("spawn a checker thread");
    match rx.recv_timeout(budget) {
        Ok(v) => v,
        Err(_) => {
            stop.raise();
            rx.recv_timeout(Duration::from_secs(10))
                .unwrap_or_else(|_| Verdict::Differs(format!("{shown}: does not stop when interrupted")))
        }
    }
}

#[test]
fn compiled_scripts_replay_the_same_trace() {
    let mut cases = Vec::new();
    files(Path::new("examples"), &mut cases);
    files(Path::new("tests/golden"), &mut cases);
    cases.sort();
    let (mut same, mut refused, mut endless) = (0, 0, 0);
    let mut failures = Vec::new();
    for path in cases {
        let Ok(text) = std::fs::read_to_string(&path) else {
            continue;
        };
        // Programs that run until stopped are cut off after 3 s; a program
        // that only one side finished in that time (a slow machine) is
        // given 60 s before the verdict stands.
        let verdict = match verdict_within(&path, &text, Duration::from_secs(3)) {
            Verdict::Differs(why) if why.contains("runs until stopped") => {
                verdict_within(&path, &text, Duration::from_secs(60))
            }
            v => v,
        };
        match verdict {
            Verdict::Refused => refused += 1,
            Verdict::Endless => endless += 1,
            Verdict::Same => same += 1,
            Verdict::Differs(msg) => failures.push(msg),
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    assert!(same + endless > 0, "nothing compiled ({refused} refused)");
    println!("{same} round-tripped, {refused} refused, {endless} run until stopped");
}
