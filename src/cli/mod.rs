//! The command line: parses the arguments (with the grammar in
//! [`crate::driver::args`]) and calls into the library; every subcommand
//! is a library function tests can call.

mod fmt;

use std::path::PathBuf;

use clap::Parser;

use crate::driver::args::{Cli, Command, ViewFlags};
use crate::driver::exit::{EXIT_ERROR, EXIT_INTERRUPTED, EXIT_OK, EXIT_USAGE};
use crate::driver::options::RunOptions;
use crate::driver::program::Program;
use crate::driver::target::TargetSpec;
use crate::driver::view::View;
use crate::run;
use crate::sink::Sinks;

pub use crate::driver::stack::{run_on_big_stack, STACK_SIZE};

/// Runs the parsed command line; returns the exit code.
pub fn dispatch(cli: Cli) -> i32 {
    match cli.command {
        Command::Run {
            file,
            output,
            common,
            args,
        } => {
            if output.is_some() && common.target != TargetSpec::Emit {
                return usage_error("`-o FILE` is where `--target emit` writes the Rascal lines: add `--target emit` (or use `rsx compile -o`)");
            }
            let p = match Program::load(&file).and_then(|p| check_files(&common.options()).map(|_| p)) {
                Ok(p) => p,
                Err(msg) => return usage_error(&msg),
            };
            let mut opts = common.options();
            opts.args = args;
            opts.interrupt = Some(ctrl_c_flag());
            opts.status_line = std::io::IsTerminal::is_terminal(&std::io::stderr());
            viewed(&common.view, &mut opts, |opts| {
                with_output(output, |sinks| run::run_program(&p, opts, sinks))
            })
        }
        Command::Compile {
            file,
            output,
            annotate,
            common,
            args,
        } => {
            let mut opts = common.options();
            opts.args = args;
            match Program::load(&file).and_then(|p| check_files(&opts).map(|_| p)) {
                Ok(p) => with_output(output, |sinks| {
                    crate::compile::compile_program(&p, &opts, annotate, sinks)
                }),
                Err(msg) => usage_error(&msg),
            }
        }
        Command::Check { files } => {
            let mut programs = Vec::new();
            for f in &files {
                match Program::load(f) {
                    Ok(p) => programs.push(p),
                    Err(msg) => return usage_error(&msg),
                }
            }
            let code = run::check_programs(&programs, Sinks::stdio());
            // On a terminal, a summary (as `cargo check` gives); piped,
            // nothing: success is the exit code.
            if code == EXIT_OK && std::io::IsTerminal::is_terminal(&std::io::stderr()) {
                let n = programs.len();
                eprintln!("ok: {n} file{}", if n == 1 { "" } else { "s" });
            }
            code
        }
        Command::Lsp => crate::lsp::run(),
        Command::Repl { common, args } => {
            let mut opts = common.options();
            opts.args = args;
            match check_files(&opts) {
                Ok(()) => viewed(&common.view, &mut opts, crate::repl::run),
                Err(msg) => usage_error(&msg),
            }
        }
        Command::Debug { file, common, args } => {
            let p = match Program::load(&file).and_then(|p| check_files(&common.options()).map(|_| p)) {
                Ok(p) => p,
                Err(msg) => return usage_error(&msg),
            };
            let mut opts = common.options();
            opts.args = args;
            opts.interrupt = Some(Default::default());
            crate::debug::term::run(&p, &opts)
        }
        Command::Dap => crate::debug::dap::serve_stdio(),
        Command::Hub {
            listen,
            token,
            token_file,
            credentials,
            max_robots,
            log_messages,
            robots,
            hold,
        } => match crate::driver::serve::hub_identity(
            token,
            token_file.as_deref(),
            credentials.as_deref(),
            &robots,
        ) {
            Ok((token, declared, secrets)) => crate::driver::serve::run_hub(
                &listen,
                crate::net::hub::HubConfig {
                    token,
                    secrets,
                    max_robots,
                    log: true,
                    log_messages,
                    declared,
                    hold: std::time::Duration::from_millis(hold),
                    ..Default::default()
                },
            ),
            Err(msg) => usage_error(&msg),
        },
        Command::Scenario {
            file,
            virtual_time,
            trace,
            seed,
            timeline,
            hub,
            view,
        } => crate::scenario::run_cli(
            &file,
            &crate::scenario::ScenarioOptions {
                virtual_time,
                trace,
                seed,
                timeline,
                interrupt: Some(ctrl_c_flag()),
                hub,
                view: view.args(),
                watch: None,
            },
        ),
        Command::Nexus {
            listen,
            pod,
            pods,
            serial,
            log,
            late_heartbeat,
            usbor_delay,
        } => match pod.as_deref().map(crate::robot::config::load_pod).transpose() {
            Ok(_) => crate::driver::serve::run_nexus(crate::driver::serve::NexusOptions {
                listen,
                pod,
                pods: usize::from(pods),
                serial,
                log,
                late_heartbeat_ms: late_heartbeat,
                usbor_delay_ms: usbor_delay,
            }),
            Err(msg) => usage_error(&msg),
        },
        Command::Fmt { check, rascal, files } => fmt::run(&files, check, rascal),
        Command::Test { paths, bless } => {
            let paths = if paths.is_empty() {
                vec![PathBuf::from("tests/golden")]
            } else {
                paths
            };
            crate::golden::run_cli(&paths, bless)
        }
    }
}

/// Runs `f` with the emitted Rascal going to stdout, or collected and
/// written atomically to `output` when the run succeeds (a failed run
/// leaves an existing file untouched).
fn with_output(output: Option<PathBuf>, f: impl FnOnce(Sinks) -> i32) -> i32 {
    let Some(path) = output else {
        return f(Sinks::stdio());
    };
    let buf = crate::sink::SharedBuf::new();
    let mut sinks = Sinks::stdio();
    sinks.emit = Box::new(buf.clone());
    let code = f(sinks);
    if code != EXIT_OK {
        return code;
    }
    match crate::fsutil::write_atomic(&path, buf.contents().as_bytes()) {
        Ok(()) => code,
        Err(e) => {
            eprintln!("error: cannot write {}: {e}", path.display());
            EXIT_ERROR
        }
    }
}

/// A flag Ctrl-C sets: the running program stops at its next step, stops
/// its robot (a Nexus gets `stp`) and exits with code 130. A second Ctrl-C
/// ends the process at once.
fn ctrl_c_flag() -> crate::sync::Interrupt {
    let flag = crate::sync::Interrupt::new();
    let handler_flag = flag.clone();
    // Without a handler (one is already set) Ctrl-C just ends the process.
    // The handler runs on a thread of its own: a raise wakes every sleeper.
    let _ = ctrlc::set_handler(move || {
        if handler_flag.raise() {
            std::process::exit(EXIT_INTERRUPTED);
        }
    });
    flag
}

/// The pod and world files a run names must be readable and valid: a
/// usage error otherwise (exit code 2), before anything runs.
fn check_files(opts: &RunOptions) -> Result<(), String> {
    if let Some(p) = &opts.pod {
        crate::robot::config::load_pod(p)?;
    }
    if let Some(w) = &opts.world {
        crate::robot::world::load_world(w)?;
    }
    Ok(())
}

/// Runs `f` with the run watched as `flags` ask (`--record`, `--live`):
/// the recording and live server are opened first (a usage error if they
/// cannot be), and closed, the recording complete, however `f` ends.
fn viewed(flags: &ViewFlags, opts: &mut RunOptions, f: impl FnOnce(&RunOptions) -> i32) -> i32 {
    let view = match View::open(&flags.args()) {
        Ok(v) => v,
        Err(msg) => return usage_error(&msg),
    };
    opts.observer = view.as_ref().map(|v| v.robot(None));
    let code = f(opts);
    opts.observer = None;
    match view {
        Some(v) => v.finish(code),
        None => code,
    }
}

fn usage_error(msg: &str) -> i32 {
    eprintln!("error: {msg}");
    EXIT_USAGE
}

/// Parses `std::env::args` and runs the command on a thread of its own
/// (a known stack size whatever `ulimit -s` says, and a panic reported as
/// an internal error rather than a backtrace).
pub fn main_with_args() -> i32 {
    let cli = Cli::parse();
    run_on_big_stack(move || dispatch(cli))
}
