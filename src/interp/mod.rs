//! A running program: the bytecode [`Vm`](crate::vm::Vm) and the
//! [`Host`] it runs against, as the front doors (run, REPL, compile,
//! scenario robots) use them.

use crate::host::Host;
use crate::resolve::Chunk;
use crate::value::Value;
use crate::vm::Vm;

pub use crate::value::error::{RtError, RtResult, StopKind};

pub struct Interp {
    pub vm: Vm,
    /// The robot, sinks, random streams and module state.
    pub host: Host,
}

impl Interp {
    pub fn new(host: Host) -> Interp {
        Interp { vm: Vm::new(), host }
    }

    /// The one way a front door (run, REPL, compile, a scenario robot)
    /// builds a running program from its run options: the host around
    /// `robot` and `out` with the seed, the stop flag, the program's
    /// arguments, how to reach the hub, the step/time budget, and the VM
    /// with the call-depth limit.
    pub fn configured(
        robot: Box<dyn crate::robot::Robot>,
        out: Box<dyn std::io::Write>,
        opts: &crate::run::RunOptions,
        interrupt: std::sync::Arc<std::sync::atomic::AtomicBool>,
    ) -> Interp {
        let mut host = Host::new(robot, out, opts.seed);
        host.set_interrupt(interrupt);
        host.args = opts.args.clone();
        host.files.dir = opts.workdir.clone();
        crate::stdlib::msg::st(&mut host).config = crate::net::NetConfig {
            hub: opts.hub.clone(),
            robot: opts.robot.clone(),
            token: opts.token.clone(),
            report_every: opts.report_every,
        };
        host.budget = opts.budget();
        let mut vm = Vm::new();
        if let Some(depth) = opts.max_depth {
            vm.set_max_depth(depth);
        }
        Interp { vm, host }
    }

    /// Installs what a chunk defines and runs its top-level code. Returns
    /// the value of the last statement when it is an expression (for the
    /// REPL).
    pub fn run_chunk(&mut self, chunk: Chunk) -> RtResult<Option<Value>> {
        self.vm.run_chunk(&mut self.host, &chunk)
    }
}
