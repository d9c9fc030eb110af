//! Running and checking programs: the library side of `rsx run` and
//! `rsx check`, usable from tests with captured output. The pieces they
//! share with the other commands are in [`crate::driver`]; the ones their
//! callers name are re-exported here.

use std::io::Write as _;

use crate::diag::Diagnostic;
use crate::driver::exit;
use crate::driver::report::report;
use crate::driver::view;
use crate::interp::Interp;
use crate::robot::observe::Level;
use crate::robot::pod::PodConfig;
use crate::sink::Sinks;

pub use crate::driver::exit::{EXIT_ERROR, EXIT_HALT, EXIT_INTERRUPTED, EXIT_OK, EXIT_USAGE};
pub use crate::driver::options::RunOptions;
pub use crate::driver::program::{load_program, Loaded, Program, Rejected};
pub use crate::driver::target::TargetSpec;

/// Parses, resolves and runs one program. Returns the exit code.
pub fn run_program(program: &Program, opts: &RunOptions, mut sinks: Sinks) -> i32 {
    if program.is_plain(opts) {
        return crate::driver::plain::run_program(program, opts, sinks);
    }
    let Loaded {
        sources,
        resolver,
        mut chunk,
    } = match load_program(program) {
        Ok(l) => l,
        Err(r) => {
            report(&r.sources, &r.diags, &mut sinks);
            view::observe_diagnostics(view::observer(opts).as_ref(), &r.sources, &r.diags);
            return EXIT_ERROR;
        }
    };
    report(&sources, &std::mem::take(&mut chunk.warnings), &mut sinks);
    let interrupt = opts.interrupt.clone().unwrap_or_default();
    let mut opts = opts.clone();
    opts.arena |= resolver.imports_module("world");
    let opts = &opts;
    let robot = match crate::driver::target::make_robot(opts, &mut sinks, interrupt.clone()) {
        Ok(r) => r,
        // Ctrl-C while connecting to the robot (a Nexus that does not answer).
        Err(stop @ crate::stop::Stop::Interrupted) => {
            report(&sources, &[Diagnostic::bare(stop.to_string())], &mut sinks);
            return EXIT_INTERRUPTED;
        }
        Err(stop) => {
            let msg = stop.to_string();
            let diags = [Diagnostic::bare(msg)];
            report(&sources, &diags, &mut sinks);
            view::observe_diagnostics(view::observer(opts).as_ref(), &sources, &diags);
            return EXIT_ERROR;
        }
    };
    // A real-time run on a terminal shows what the robot is doing.
    let robot = crate::driver::target::with_status_line(robot, opts);
    // `--record`, `--live`: the robot, the output and the trace observed.
    let robot = view::observed_robot(robot, opts);
    let out = std::mem::replace(&mut sinks.out, Box::new(std::io::sink()));
    let out = view::observed_lines(out, opts, Level::Info);
    let mut interp: Interp = opts.interp(robot, out, interrupt);
    if opts.trace {
        let trace = std::mem::replace(&mut sinks.trace, Box::new(std::io::sink()));
        interp.host.trace = Some(view::observed_lines(trace, opts, Level::Debug));
    }
    if opts.join_hub {
        crate::stdlib::msg::join_at_start(&mut interp.host);
    }
    let result = interp.run_limited(chunk);
    let _ = interp.host.out.flush();
    if let Some(t) = interp.host.trace.as_mut() {
        let _ = t.flush();
    }
    if let Some(net) = crate::stdlib::msg::st(&mut interp.host).net.as_mut() {
        net.link.close();
    }
    match result {
        Ok(_) => EXIT_OK,
        Err(e) => {
            interp.host.robot.stop();
            if sinks.closed.is_set() {
                // Nobody reads the output any more (`| head`): end quietly.
                return EXIT_OK;
            }
            let stop = exit::stopped(&e.kind);
            let obs = view::observer(opts);
            match &stop.line {
                Some(line) => {
                    let _ = writeln!(sinks.err, "{line}");
                    view::observe_stop(obs.as_ref(), line);
                }
                None => {
                    let diags = [e.to_diagnostic()];
                    report(&sources, &diags, &mut sinks);
                    view::observe_diagnostics(obs.as_ref(), &sources, &diags);
                }
            }
            stop.code
        }
    }
}

/// `rsx check`: parses, resolves and compiles to bytecode every file (so a
/// limit of one function's size is found too), reports every error, runs
/// nothing. Returns the exit code.
pub fn check_programs(programs: &[Program], mut sinks: Sinks) -> i32 {
    let mut code = EXIT_OK;
    for program in programs {
        if program.is_plain(&RunOptions::default()) {
            if let Err(e) = crate::driver::plain::check_program(program, PodConfig::classic()) {
                report(&e.0, &[e.1], &mut sinks);
                code = EXIT_ERROR;
            }
            continue;
        }
        match load_program(program) {
            Err(r) => {
                report(&r.sources, &r.diags, &mut sinks);
                code = EXIT_ERROR;
            }
            Ok(loaded) => {
                report(&loaded.sources, &loaded.chunk.warnings, &mut sinks);
                if let Err(d) = crate::vm::Vm::new(crate::stdlib::NATIVES).load(&loaded.chunk) {
                    report(&loaded.sources, &[*d], &mut sinks);
                    code = EXIT_ERROR;
                }
            }
        }
    }
    code
}

/// Runs `text` as the program `name` in virtual time and returns its
/// exit code with what it printed on standard output and on standard
/// error (the library's tests of whole programs).
#[cfg(test)]
pub(crate) fn run_captured(name: &str, text: String) -> (i32, String, String) {
    let cap = crate::sink::Captured::new();
    let code = run_program(
        &Program {
            name: name.into(),
            path: None,
            text,
        },
        &RunOptions {
            virtual_time: true,
            ..RunOptions::default()
        },
        cap.sinks(),
    );
    (code, cap.out.contents(), cap.err.contents())
}
