//! The `emit` target: every command is written as one line of plain Rascal.
//! A simulated pod underneath keeps positions and limits, so `pos()` answers
//! and invalid commands are refused exactly as on the simulator.

use std::io::Write;

use crate::robot::sim::SimRobot;
use crate::robot::{Command, Robot, RobotError};
use crate::stop::Timed;

pub struct EmitRobot {
    sim: SimRobot,
    out: Box<dyn Write>,
}

impl EmitRobot {
    pub fn new(sim: SimRobot, out: Box<dyn Write>) -> EmitRobot {
        EmitRobot { sim, out }
    }
}

impl Robot for EmitRobot {
    fn exec(&mut self, cmd: &Command) -> Timed<RobotError> {
        let ran = self.sim.exec(cmd)?;
        writeln!(self.out, "{cmd}")
            .and_then(|_| self.out.flush())
            .map_err(|e| RobotError::whole(format!("cannot write the emitted Rascal: {e}")))?;
        Ok(ran)
    }

    /// Plain Rascal is emitted as typed (what a Nexus sends its firmware).
    fn exec_native(
        &mut self,
        text: &str,
        parsed: Result<&Command, &crate::robot::Refusal>,
    ) -> Timed<crate::robot::NativeError> {
        let ran = self.sim.exec_native(text, parsed)?;
        writeln!(self.out, "{text}")
            .and_then(|_| self.out.flush())
            .map_err(|e| {
                crate::robot::NativeError::Robot(RobotError::whole(format!(
                    "cannot write the emitted Rascal: {e}"
                )))
            })?;
        Ok(ran)
    }

    fn pos(&mut self, servo: i64) -> Result<i64, crate::stop::Stop> {
        self.sim.pos(servo)
    }

    fn prop(&mut self, servo: i64, name: &str) -> Result<i64, crate::stop::Stop> {
        self.sim.prop(servo, name)
    }

    fn sensor(&mut self, n: i64) -> Result<i64, crate::stop::Stop> {
        self.sim.sensor(n)
    }

    fn now_ms(&self) -> i64 {
        self.sim.now_ms()
    }

    fn sleep_ms(&mut self, ms: i64) -> Timed {
        self.sim.sleep_ms(ms)
    }

    fn waited(&mut self, ms: i64) {
        self.sim.waited(ms)
    }

    fn stop(&mut self) {
        self.sim.stop()
    }

    fn label(&self) -> String {
        self.sim.label()
    }

    fn pod(&self) -> Option<&crate::robot::pod::Pod> {
        self.sim.pod()
    }

    fn macro_step(&mut self, name: &str) -> Result<(), RobotError> {
        self.sim.macro_step(name)
    }

    fn world(&self) -> Option<&crate::robot::world::World> {
        self.sim.world()
    }

    fn pose(&self) -> Option<crate::robot::world::Pose> {
        self.sim.pose()
    }

    fn motion(&self) -> Option<(&crate::robot::pod::Motion, i64)> {
        self.sim.motion()
    }
}
