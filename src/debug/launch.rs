//! Starting a program under the debugger and running it to its end, as
//! `rsx run` would (the same front end, targets, options and exit codes),
//! with the engine attached to its VM.

use std::cell::RefCell;
use std::io::Write as _;
use std::rc::Rc;

use crate::diag::Diagnostic;
use crate::driver::exit::{self, EXIT_ERROR, EXIT_OK, EXIT_USAGE};
use crate::driver::options::RunOptions;
use crate::driver::program::{load_program, Loaded, Program};
use crate::driver::report::report;
use crate::driver::target::TargetSpec;
use crate::interp::{Interp, StopKind};
use crate::sink::Sinks;

use super::engine::{Engine, Frontend, Session, Shared};

/// A program loaded and ready to run under the debugger.
pub struct Prepared {
    pub session: Session,
    interp: Interp,
    main: u32,
}

/// Loads a program and builds its robot; the exit code (its errors
/// reported to `sinks`) when it cannot run.
pub fn prepare(program: &Program, opts: &RunOptions, sinks: &mut Sinks) -> Result<Prepared, i32> {
    if program.is_plain(opts) {
        let msg = "the debugger runs rsx programs; a plain Rascal script (.rbx, .rbxScript, --rascal) is stepped by the Nexus's own engine";
        report(&Default::default(), &[Diagnostic::bare(msg)], sinks);
        return Err(EXIT_USAGE);
    }
    let Loaded {
        sources,
        resolver,
        chunk,
    } = load_program(program).map_err(|r| {
        report(&r.sources, &r.diags, sinks);
        EXIT_ERROR
    })?;
    let interrupt = opts.interrupt.clone().unwrap_or_default();
    let mut opts = opts.clone();
    opts.arena |= resolver.imports_module("world");
    let pod = crate::driver::target::sim::pod(&opts).map_err(|m| {
        report(&sources, &[Diagnostic::bare(m)], sinks);
        EXIT_USAGE
    })?;
    let robot = crate::driver::target::make_robot(&opts, sinks, interrupt.clone()).map_err(|e| {
        report(&sources, &[Diagnostic::bare(e.to_string())], sinks);
        EXIT_ERROR
    })?;
    let out = std::mem::replace(&mut sinks.out, Box::new(std::io::sink()));
    let mut interp: Interp = opts.interp(robot, out, interrupt);
    if opts.trace {
        interp.host.trace = Some(std::mem::replace(&mut sinks.trace, Box::new(std::io::sink())));
    }
    if opts.join_hub {
        crate::stdlib::msg::join_at_start(&mut interp.host);
    }
    let main = match interp.vm.load(&chunk) {
        Ok(m) => m,
        Err(d) => {
            report(&sources, &[*d], sinks);
            return Err(EXIT_ERROR);
        }
    };
    let main_file = sources.files().next().map(|(id, _)| id).unwrap_or_default();
    let mut session = Session::new(sources, resolver, main_file, pod);
    session.learn(interp.vm.functions());
    session.real_arm = matches!(opts.target, TargetSpec::Nexus(_));
    Ok(Prepared {
        session,
        interp,
        main,
    })
}

/// Runs a prepared program with `front` answering its stops; the exit
/// code and the front end back (once the VM has let go of it, which it
/// has when the run is over). Errors go to `sinks.err`, as `rsx run`
/// reports them.
pub fn run<F: Frontend + 'static>(prepared: Prepared, front: F, sinks: &mut Sinks) -> (i32, Option<F>) {
    let Prepared {
        session,
        mut interp,
        main,
    } = prepared;
    let attention = session.attention.clone();
    let watch = session.watch();
    let engine = Rc::new(RefCell::new(Engine::new(session, front)));
    interp.vm.attach(Box::new(Shared(engine.clone())), attention);
    interp.vm.set_watch(&watch);
    let watchdog = interp.host.budget.watchdog(interp.host.interrupt.clone());
    let result = interp.vm.run_main(&mut interp.host, main).map_err(|e| {
        if e.kind == StopKind::Interrupted && interp.host.budget.timed_out() {
            return interp.host.budget.timeout_error(e.span).into();
        }
        e
    });
    drop(watchdog);
    drop(interp.vm.detach());
    let _ = interp.host.out.flush();
    if let Some(t) = interp.host.trace.as_mut() {
        let _ = t.flush();
    }
    if let Some(net) = crate::stdlib::msg::st(&mut interp.host).net.as_mut() {
        net.link.close();
    }
    let code = match result {
        Ok(_) => EXIT_OK,
        Err(e) => {
            interp.host.robot.stop();
            let stop = exit::stopped(&e.kind);
            match &stop.line {
                Some(line) => {
                    let _ = writeln!(sinks.err, "{line}");
                    let _ = sinks.err.flush();
                }
                None => report(&engine.borrow().session.sources, &[e.to_diagnostic()], sinks),
            }
            stop.code
        }
    };
    let front = Rc::try_unwrap(engine).ok().map(|cell| cell.into_inner().front);
    (code, front)
}
