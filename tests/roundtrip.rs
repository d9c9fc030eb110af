//! The round-trip property of `rsx compile`: for every program that
//! compiles, running the emitted plain Rascal through rsx gives the same
//! trace (commands and robot times) as running the source. Checked over
//! every example and every golden case.

use std::path::{Path, PathBuf};

use clap::Parser;
use rsx::cli::{Cli, Command};
use rsx::run::{self, Program, RunOptions};
use rsx::sink::Captured;

fn options_for(path: &Path, text: &str) -> RunOptions {
    let mut argv = vec!["rsx".to_string(), "run".to_string(), path.display().to_string()];
    let header = rsx::golden::header_args(text);
    if !matches!(
        header.first().map(String::as_str),
        Some("check" | "compile" | "run")
    ) {
        argv.extend(header);
    }
    match Cli::try_parse_from(&argv).map(|c| c.command) {
        Ok(Command::Run { common, args, .. }) => {
            let mut o = common.options();
            o.args = args;
            o.target = run::TargetSpec::Sim;
            o.virtual_time = true;
            o.trace = true;
            o
        }
        _ => RunOptions {
            virtual_time: true,
            trace: true,
            ..RunOptions::default()
        },
    }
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

#[test]
fn compiled_scripts_replay_the_same_trace() {
    let mut cases = Vec::new();
    files(Path::new("examples"), &mut cases);
    files(Path::new("tests/golden"), &mut cases);
    cases.sort();
    let (mut compiled, mut refused) = (0, 0);
    let mut failures = Vec::new();
    for path in &cases {
        let Ok(text) = std::fs::read_to_string(path) else {
            continue;
        };
        let opts = options_for(path, &text);
        let program = Program {
            name: path.display().to_string(),
            path: Some(path.clone()),
            text: text.clone(),
        };
        let cap = Captured::new();
        if rsx::compile::compile_program(&program, &opts, false, cap.sinks()) != run::EXIT_OK {
            refused += 1;
            continue;
        }
        compiled += 1;
        let script = cap.emit.contents();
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
        if code_a != run::EXIT_OK
            || code_b != run::EXIT_OK
            || source_run.trace.contents() != plain_run.trace.contents()
        {
            failures.push(format!(
                "{}: exit {code_a}/{code_b}\n--- source trace\n{}\n--- compiled trace\n{}\n--- script\n{script}\n{}",
                path.display(),
                source_run.trace.contents(),
                plain_run.trace.contents(),
                plain_run.err.contents()
            ));
        }
    }
    assert!(
        compiled >= 3,
        "only {compiled} programs compiled ({refused} refused)"
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
