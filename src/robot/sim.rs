//! The built-in simulator target: one simulated pod and its clock.

use crate::robot::clock::Clock;
use crate::robot::pod::{Pod, PodConfig};
use crate::robot::world::{Pose, World};
use crate::robot::{Command, Robot, RobotError};

pub struct SimRobot {
    pub pod: Pod,
    clock: Box<dyn Clock>,
    /// The arena, for a mobile robot: its gait macros move `pose`.
    world: Option<World>,
    pose: Pose,
}

impl SimRobot {
    pub fn new(config: PodConfig, clock: Box<dyn Clock>) -> SimRobot {
        SimRobot {
            pod: Pod::new(config),
            clock,
            world: None,
            pose: Pose {
                x: 0.0,
                y: 0.0,
                heading: 0.0,
            },
        }
    }

    /// Puts the robot in an arena, at its start landmark.
    pub fn set_world(&mut self, world: Option<World>) {
        if let Some(w) = &world {
            self.pose = w.start_pose();
        }
        self.world = world;
    }

    /// Back to the configured pod and the arena's start.
    pub fn reset(&mut self) {
        self.pod.reset();
        if let Some(w) = &self.world {
            self.pose = w.start_pose();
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
        match &self.world {
            Some(w) if w.sensor.light == n => Ok(w.light_at(self.pose.x, self.pose.y)),
            _ => Ok(0),
        }
    }

    /// A finished run of a gait macro moves the robot in its arena.
    fn macro_step(&mut self, name: &str) -> Result<(), RobotError> {
        let Some(w) = &self.world else { return Ok(()) };
        if name.eq_ignore_ascii_case(&w.gait.step_macro) {
            let h = self.pose.heading.to_radians();
            let (x, y) = (
                self.pose.x + w.gait.step_length * h.sin(),
                self.pose.y + w.gait.step_length * h.cos(),
            );
            let eps = 1e-9;
            if x < -eps || y < -eps || x > w.area.width + eps || y > w.area.height + eps {
                return Err(RobotError::whole(format!(
                    "the robot would step out of the arena (to x {x:.3} m, y {y:.3} m)"
                )));
            }
            self.pose.x = x.clamp(0.0, w.area.width);
            self.pose.y = y.clamp(0.0, w.area.height);
        } else if name.eq_ignore_ascii_case(&w.gait.turn_macro) {
            self.pose.heading = (self.pose.heading + w.gait.turn_angle).rem_euclid(360.0);
        }
        Ok(())
    }

    fn world(&self) -> Option<&World> {
        self.world.as_ref()
    }

    fn pose(&self) -> Option<Pose> {
        self.world.as_ref().map(|_| self.pose)
    }

    fn now_ms(&self) -> i64 {
        self.clock.now()
    }

    fn sleep_ms(&mut self, ms: i64) -> Result<(), String> {
        self.clock.advance(ms)
    }

    fn waited(&mut self, ms: i64) {
        self.clock.passed(ms)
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
