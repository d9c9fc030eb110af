//! The built-in simulator target: one simulated pod and its clock.

use crate::robot::clock::Clock;
use crate::robot::pod::{Pod, PodConfig};
use crate::robot::{Command, Robot, RobotError};

pub struct SimRobot {
    pub pod: Pod,
    clock: Box<dyn Clock>,
}

impl SimRobot {
    pub fn new(config: PodConfig, clock: Box<dyn Clock>) -> SimRobot {
        SimRobot {
            pod: Pod::new(config),
            clock,
        }
    }
}

impl Robot for SimRobot {
    fn exec(&mut self, cmd: &Command) -> Result<(), RobotError> {
        let ms = self.pod.apply(cmd)?;
        self.clock.advance(ms as i64).map_err(RobotError::whole)
    }

    fn pos(&mut self, servo: i64) -> Result<i64, String> {
        Ok(self.pod.servo(servo)?.pos)
    }

    fn prop(&mut self, servo: i64, name: &str) -> Result<i64, String> {
        self.pod.prop(servo, name)
    }

    fn sensor(&mut self, n: i64) -> Result<i64, String> {
        if n < 1 || n as usize > self.pod.config.sensors {
            return Err(format!(
                "sensor {n} does not exist: this pod has sensors 1 to {}",
                self.pod.config.sensors
            ));
        }
        Ok(0)
    }

    fn now_ms(&self) -> i64 {
        self.clock.now()
    }

    fn sleep_ms(&mut self, ms: i64) -> Result<(), String> {
        self.clock.advance(ms)
    }

    fn stop(&mut self) {}

    fn label(&self) -> String {
        self.pod.config.name.clone()
    }

    fn reset(&mut self) -> Result<(), RobotError> {
        // Properties back to the configuration, then a real (timed) travel
        // from where the servos are to their initpos.
        let at: Vec<i64> = self.pod.servos.iter().map(|s| s.pos).collect();
        self.pod.reset();
        for (servo, pos) in self.pod.servos.iter_mut().zip(at) {
            servo.pos = pos;
        }
        self.exec(&Command::Restart)
    }

    fn pod(&self) -> Option<&Pod> {
        Some(&self.pod)
    }
}
