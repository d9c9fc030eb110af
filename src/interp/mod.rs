//! A running program: the bytecode [`Vm`](crate::vm::Vm) and the
//! [`Host`] it runs against, as the front doors (run, REPL, compile,
//! scenario robots) use them. The front doors build one from their run
//! options with `driver::options::RunOptions::interp`.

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
        Interp {
            vm: Vm::new(crate::stdlib::NATIVES),
            host,
        }
    }

    /// Installs what a chunk defines and runs its top-level code. Returns
    /// the value of the last statement when it is an expression (for the
    /// REPL).
    pub fn run_chunk(&mut self, chunk: Chunk) -> RtResult<Option<Value>> {
        self.vm.run_chunk(&mut self.host, &chunk)
    }

    /// [`run_chunk`](Interp::run_chunk) under the host's time limit: a
    /// watchdog raises the interrupt flag when the time is up (so a
    /// program waiting for its robot or a message stops too), and the
    /// interruption it caused is reported as the timeout.
    pub fn run_limited(&mut self, chunk: Chunk) -> RtResult<Option<Value>> {
        let watchdog = self.host.budget.watchdog(self.host.interrupt.clone());
        let result = self.run_chunk(chunk).map_err(|e| {
            if e.kind == StopKind::Interrupted && self.host.budget.timed_out() {
                return self.host.budget.timeout_error(e.span).into();
            }
            e
        });
        drop(watchdog);
        result
    }
}
