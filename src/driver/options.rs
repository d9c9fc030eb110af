//! [`RunOptions`]: everything that configures one run, from the command
//! line, a golden case's header or a scenario file, and the one way a
//! front door turns them into a running program ([`RunOptions::interp`]).

use std::path::PathBuf;

use super::target::TargetSpec;
use crate::host::Host;
use crate::interp::Interp;
use crate::robot::Robot;
use crate::sync::Interrupt;

/// Everything that configures one run.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    pub target: TargetSpec,
    pub seed: u64,
    pub virtual_time: bool,
    pub trace: bool,
    pub pod: Option<PathBuf>,
    pub world: Option<PathBuf>,
    pub robot: Option<String>,
    pub hub: Option<String>,
    pub token: Option<String>,
    pub report_every: Option<i64>,
    /// Limits (`docs/limits.md`): steps, wall time, heap (for the process).
    pub max_steps: Option<u64>,
    /// Most nested calls (`--max-depth`; default 10 000).
    pub max_depth: Option<usize>,
    pub timeout_ms: Option<u64>,
    pub max_memory: Option<usize>,
    /// Set from outside to stop the run (Ctrl-C, a test's time limit).
    pub interrupt: Option<Interrupt>,
    /// Arguments for the program (`args()`).
    pub args: Vec<String>,
    /// Put the simulated robot in the built-in arena when no `--world` is
    /// given (set when the program imports `world`).
    pub arena: bool,
    /// Run the file as plain Rascal, with the Robix host rules (`--rascal`;
    /// `.rbx` and `.rbxScript` files always are).
    pub rascal: bool,
    /// Join the hub before the program runs, not on first use (a robot of
    /// a real-time scenario is on the hub from its start, as in virtual
    /// time, so a `halt` reaches it even if it never sends).
    pub join_hub: bool,
    /// Show a one-line status of the robot's command on stderr while a
    /// real-time run waits for it (set by `rsx run` when stderr is a
    /// terminal).
    pub status_line: bool,
    /// The directory the program's relative file names point into
    /// (`None`: the current directory; `rsx test` gives each case its own).
    pub workdir: Option<PathBuf>,
    /// What watches the run (`--record`, `--live`; see `driver::view`).
    pub observer: Option<crate::robot::observe::Watch>,
}

impl RunOptions {
    /// The step and time budget of one run (applying `--max-memory` to the
    /// process, where it is shared).
    pub fn budget(&self) -> crate::limits::Budget {
        if let Some(bytes) = self.max_memory {
            crate::limits::set_max_memory(bytes);
        }
        let timeout = self.timeout_ms.map(std::time::Duration::from_millis);
        crate::limits::Budget::new(self.max_steps, timeout)
    }

    /// The one way a front door (run, REPL, compile) builds a running
    /// program from its run options: the host around `robot` and `out`
    /// with the seed, the stop flag, the program's arguments and working
    /// directory, how to reach the hub (and the position reports, which
    /// decorate `robot`), the step/time budget, and the VM
    /// with the call-depth limit.
    pub fn interp(
        &self,
        robot: Box<dyn Robot>,
        out: Box<dyn std::io::Write>,
        interrupt: Interrupt,
    ) -> Interp {
        // `--report-every`: the robot reports its position (over the link
        // the program opens).
        let (robot, reports) = crate::net::report::Reports::decorate(robot, self.report_every);
        let mut host = Host::new(robot, out, self.seed);
        host.set_interrupt(interrupt);
        host.args = self.args.clone();
        host.files.dir = self.workdir.clone();
        crate::stdlib::msg::st(&mut host).config = crate::net::NetConfig {
            hub: self.hub.clone(),
            robot: self.robot.clone(),
            token: self.token.clone(),
            reports,
        };
        host.budget = self.budget();
        host.observer = self.observer.as_ref().map(|w| w.0.clone());
        let mut interp = Interp::new(host);
        if let Some(depth) = self.max_depth {
            interp.vm.set_max_depth(depth);
        }
        interp
    }
}
