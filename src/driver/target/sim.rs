//! `--target sim`: the built-in simulator, with the run's pod and arena,
//! paced in real time or in virtual time (`--virtual-time`). `emit`,
//! `rsx compile` and scenario robots build their simulator from the same
//! pieces ([`pod`], [`load_world`]).

use crate::driver::options::RunOptions;
use crate::robot::clock::{Clock, PacedClock, VirtualClock};
use crate::robot::pod::PodConfig;
use crate::robot::sim::SimRobot;
use crate::robot::world::World;
use crate::sync::Interrupt;

/// The pod a run's simulator has: `--pod FILE`, else the Robix Classic pod.
pub fn pod(opts: &RunOptions) -> Result<PodConfig, String> {
    match &opts.pod {
        Some(p) => crate::robot::config::load_pod(p),
        None => Ok(PodConfig::classic()),
    }
}

/// The arena for a run: `--world FILE`; else the built-in one when the
/// run asks for it (`arena`: the program imports `world`, or the REPL);
/// else none (a stationary robot, whose sensors read 0).
pub fn load_world(opts: &RunOptions) -> Result<Option<World>, String> {
    match &opts.world {
        Some(p) => crate::robot::world::load_world(p).map(Some),
        None if opts.arena => Ok(Some(World::builtin())),
        None => Ok(None),
    }
}

/// A simulator with the run's pod and arena on `clock`.
pub fn simulator(opts: &RunOptions, clock: Box<dyn Clock>) -> Result<SimRobot, String> {
    let mut sim = SimRobot::new(pod(opts)?, clock);
    sim.set_world(load_world(opts)?);
    Ok(sim)
}

/// The simulator of `--target sim`: paced unless `--virtual-time`.
pub fn make(opts: &RunOptions, interrupt: Interrupt) -> Result<SimRobot, String> {
    let clock: Box<dyn Clock> = if opts.virtual_time {
        Box::new(VirtualClock::new())
    } else {
        Box::new(PacedClock::new(Some(interrupt)))
    };
    simulator(opts, clock)
}
