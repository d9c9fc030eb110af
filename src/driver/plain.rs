//! The front doors' plain-Rascal half: `rsx run`, `rsx check` and
//! `rsx compile` of a plain-Rascal program (`.rbx`, `.rbxScript`,
//! `--rascal`), stepped by the Nexus's own engine through
//! [`crate::rascal::plain::Runner`].

use std::io::Write;
use std::sync::Arc;

use super::exit::{self, EXIT_ERROR, EXIT_OK};
use super::options::RunOptions;
use super::program::Program;
use super::report::report;
use crate::diag::Diagnostic;
use crate::interp::StopKind;
use crate::rascal::engine::Exec;
use crate::rascal::plain::{Ended, Runner};
use crate::rascal::script::Script;
use crate::robot::clock::VirtualClock;
use crate::robot::pod::PodConfig;
use crate::robot::sim::SimRobot;
use crate::sink::Sinks;
use crate::source::SourceMap;
use crate::sync::Interrupt;

/// `rsx run` of a plain-Rascal program; the exit code.
pub fn run_program(program: &Program, opts: &RunOptions, mut sinks: Sinks) -> i32 {
    let (sources, file) = program.sources();
    let interrupt = opts.interrupt.clone().unwrap_or_default();
    let robot = match super::target::make_robot(opts, &mut sinks, interrupt.clone()) {
        Ok(r) => r,
        // Ctrl-C while connecting to the robot (a Nexus that does not answer).
        Err(stop @ crate::stop::Stop::Interrupted) => {
            report(&sources, &[Diagnostic::bare(stop.to_string())], &mut sinks);
            return exit::EXIT_INTERRUPTED;
        }
        Err(stop) => {
            let msg = stop.to_string();
            report(&sources, &[Diagnostic::bare(msg)], &mut sinks);
            return EXIT_ERROR;
        }
    };
    // A real-time run on a terminal shows what the robot is doing.
    let robot = super::target::with_status_line(robot, opts);
    // `--record`, `--live`: the robot and the trace observed.
    let mut robot = super::view::observed_robot(robot, opts);
    let exec = Exec::lines(Arc::new(Script::parse(&program.text)), -1, -1);
    let mut trace = opts.trace.then(|| {
        let t = std::mem::replace(&mut sinks.trace, Box::new(std::io::sink()));
        super::view::observed_lines(t, opts, crate::robot::observe::Level::Debug)
    });
    let ended = Runner {
        robot: robot.as_mut(),
        trace: trace.as_mut().map(|t| t.as_mut() as &mut dyn Write),
        interrupt: &interrupt,
    }
    .run(exec, file);
    if let Some(t) = trace.as_mut() {
        let _ = t.flush();
    }
    match ended {
        Ended::Done => EXIT_OK,
        Ended::Interrupted => {
            robot.stop();
            let stop = exit::stopped(&StopKind::Interrupted);
            if let Some(line) = &stop.line {
                let _ = writeln!(sinks.err, "{line}");
                super::view::observe_stop(super::view::observer(opts).as_ref(), line);
            }
            stop.code
        }
        Ended::Failed(_) if sinks.closed.is_set() => {
            // Nobody reads the output any more (`| head`): end quietly.
            robot.stop();
            EXIT_OK
        }
        Ended::Failed(d) => {
            robot.stop();
            let diags = [*d];
            report(&sources, &diags, &mut sinks);
            super::view::observe_diagnostics(super::view::observer(opts).as_ref(), &sources, &diags);
            EXIT_ERROR
        }
    }
}

/// `rsx check` of a plain-Rascal program: walks it as the Nexus would run
/// it, on a simulated pod in virtual time with nothing printed (a macro
/// repeated forever runs once), and reports the first error it would stop
/// at; `Ok` when it would run to its end.
pub fn check_program(program: &Program, pod: PodConfig) -> Result<(), Box<(SourceMap, Diagnostic)>> {
    let (sources, file) = program.sources();
    let mut sim = SimRobot::new(pod, Box::new(VirtualClock::new()));
    let exec = Exec::lines(Arc::new(Script::parse(&program.text)), -1, -1).forever_once();
    let never = Interrupt::new();
    let ended = Runner {
        robot: &mut sim,
        trace: None,
        interrupt: &never,
    }
    .run(exec, file);
    match ended {
        Ended::Failed(d) => Err(Box::new((sources, *d))),
        _ => Ok(()),
    }
}

/// `rsx compile` of a plain-Rascal program: it is plain already, so it is
/// written out as it is (a `.rbxScript` as its text), once [`check_program`]
/// has walked it to its end without an error.
pub fn compile_program(program: &Program, opts: &RunOptions, mut sinks: Sinks) -> i32 {
    let pod = match super::target::sim::pod(opts) {
        Ok(p) => p,
        Err(m) => {
            report(&SourceMap::new(), &[Diagnostic::bare(m)], &mut sinks);
            return EXIT_ERROR;
        }
    };
    if let Err(e) = check_program(program, pod) {
        report(&e.0, &[e.1], &mut sinks);
        return EXIT_ERROR;
    }
    match sinks
        .emit
        .write_all(program.text.as_bytes())
        .and_then(|_| sinks.emit.flush())
    {
        Ok(()) => EXIT_OK,
        Err(_) if sinks.closed.is_set() => EXIT_OK,
        Err(e) => {
            let d = Diagnostic::bare(format!("cannot write the script: {e}"));
            report(&SourceMap::new(), &[d], &mut sinks);
            EXIT_ERROR
        }
    }
}
