//! The target factory: the robot a run's `--target` names. Each target is
//! one module here ([`sim`], [`emit`], [`nexus`]); a new target is a new
//! module, a [`TargetSpec`] variant and its arm in [`TargetSpec::parse`]
//! and [`make_robot`].

pub mod emit;
pub mod nexus;
pub mod sim;

use super::options::RunOptions;
use crate::robot::Robot;
use crate::sink::Sinks;
use crate::stop::Stop;
use crate::sync::Interrupt;

/// Which robot runs the program.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub enum TargetSpec {
    #[default]
    Sim,
    Emit,
    Nexus(String),
}

impl TargetSpec {
    /// A `--target` value (a `nexus://` address is not checked here: see
    /// [`nexus::check_url`]).
    pub fn parse(s: &str) -> Result<TargetSpec, String> {
        match s {
            "sim" => Ok(TargetSpec::Sim),
            "emit" => Ok(TargetSpec::Emit),
            _ if s.starts_with("nexus://") => Ok(TargetSpec::Nexus(s.to_string())),
            _ => Err(format!(
                "unknown target `{s}`: use sim, emit or nexus://HOST:PORT"
            )),
        }
    }

    /// How the REPL's banner names the target.
    pub fn name(&self) -> String {
        match self {
            TargetSpec::Sim => "simulator".to_string(),
            TargetSpec::Emit => "emit".to_string(),
            TargetSpec::Nexus(url) => url.clone(),
        }
    }
}

/// Builds the robot a run uses. `interrupt` stops a paced clock's waits
/// (and a Nexus's, whose start-up it can cut short: [`Stop::Interrupted`]);
/// `emit` takes `sinks.emit` for its Rascal lines.
pub fn make_robot(
    opts: &RunOptions,
    sinks: &mut Sinks,
    interrupt: Interrupt,
) -> Result<Box<dyn Robot>, Stop> {
    match &opts.target {
        TargetSpec::Sim => Ok(Box::new(sim::make(opts, interrupt)?)),
        TargetSpec::Emit => Ok(Box::new(emit::make(opts, sinks)?)),
        TargetSpec::Nexus(url) => Ok(Box::new(nexus::make(url, opts, interrupt)?)),
    }
}

/// `robot`, showing on stderr what it is doing while a real-time run on a
/// terminal waits for it (`--status-line`; never for `emit`, whose time
/// is virtual).
pub fn with_status_line(robot: Box<dyn Robot>, opts: &RunOptions) -> Box<dyn Robot> {
    if opts.status_line && !opts.virtual_time && opts.target != TargetSpec::Emit {
        Box::new(crate::robot::status::StatusRobot::new(robot))
    } else {
        robot
    }
}
