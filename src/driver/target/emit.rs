//! `--target emit`: the simulator in virtual time, writing every command
//! as a plain Rascal line to the run's emit sink (stdout, or `-o FILE`).

use crate::driver::options::RunOptions;
use crate::robot::clock::VirtualClock;
use crate::robot::emit::EmitRobot;
use crate::sink::Sinks;

/// The robot of `--target emit`; it takes `sinks.emit`.
pub fn make(opts: &RunOptions, sinks: &mut Sinks) -> Result<EmitRobot, String> {
    let sim = super::sim::simulator(opts, Box::new(VirtualClock::new()))?;
    let emit = std::mem::replace(&mut sinks.emit, Box::new(std::io::sink()));
    Ok(EmitRobot::new(sim, emit))
}
