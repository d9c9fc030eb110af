//! The built-in simulator target: one simulated pod and its clock.
//!
//! A command runs to completion while robot time advances by its duration.
//! When the clock is interrupted (Ctrl-C) part way, the motion is left in
//! progress where robot time stopped, as on a real pod: the servos are
//! where their profile had taken them, and they go on moving if robot time
//! passes, until [`Robot::stop`] stops them where they are.

use crate::robot::clock::Clock;
use crate::robot::pod::{Motion, Pod, PodConfig};
use crate::robot::world::{Pose, World};
use crate::robot::{Command, MotionHook, Robot, RobotError};
use crate::stop::Timed;

pub struct SimRobot {
    pub pod: Pod,
    clock: Box<dyn Clock>,
    /// The arena, for a mobile robot: its gait macros move `pose`.
    world: Option<World>,
    pose: Pose,
    /// A motion that was interrupted and not stopped yet, with the robot
    /// time it started at.
    moving: Option<(Motion, i64)>,
    /// The motion of the last command, with its start (for observers).
    last: Option<(Motion, i64)>,
    /// Told of each motion as it starts, on a paced clock (for observers).
    hook: Option<MotionHook>,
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
            moving: None,
            last: None,
            hook: None,
        }
    }

    /// Brings the servos of a motion in progress to where it is now (at its
    /// targets once it is over).
    fn settle(&mut self) {
        if let Some((motion, start)) = &self.moving {
            let elapsed = self.clock.now().saturating_sub(*start);
            self.pod.stop_motion(motion, elapsed);
            if motion.is_over(elapsed) {
                self.moving = None;
            }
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
        self.moving = None;
        self.pod.reset();
        if let Some(w) = &self.world {
            self.pose = w.start_pose();
        }
    }
}

/// Milliseconds of robot time left after `now` before the clock would
/// overflow.
fn time_left(now: i64) -> u64 {
    i64::MAX.abs_diff(now.max(0))
}

impl Robot for SimRobot {
    fn exec(&mut self, cmd: &Command) -> Timed<RobotError> {
        // A new command starts from where an interrupted motion stopped.
        self.stop();
        self.last = None;
        let start = self.clock.now();
        let ms = self.pod.apply_within(cmd, time_left(start))?;
        self.last = self.pod.take_motion().map(|m| (m, start));
        if let (Some(hook), Some((m, start)), true) = (&mut self.hook, &self.last, self.clock.paced()) {
            hook(&self.pod, cmd, m, *start);
        }
        // `apply_within` keeps `ms` within what is left of robot time.
        self.clock
            .advance(i64::try_from(ms).unwrap_or(i64::MAX))
            .map_err(|e| {
                if let Some(m) = &self.last {
                    self.moving = Some(m.clone());
                    self.settle();
                }
                RobotError::from(e)
            })
    }

    fn pos(&mut self, servo: i64) -> Result<i64, crate::stop::Stop> {
        self.settle();
        Ok(self.pod.servo(servo)?.pos)
    }

    fn prop(&mut self, servo: i64, name: &str) -> Result<i64, crate::stop::Stop> {
        self.settle();
        Ok(self.pod.prop(servo, name)?)
    }

    fn sensor(&mut self, n: i64) -> Result<i64, crate::stop::Stop> {
        if n < 1 || n as usize > self.pod.config.sensors {
            return Err(crate::stop::Stop::Failed(format!(
                "sensor {n} does not exist: this pod has sensors 1 to {}",
                self.pod.config.sensors
            )));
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
        } else if w
            .gait
            .counter_turn_macro
            .as_deref()
            .is_some_and(|m| name.eq_ignore_ascii_case(m))
        {
            self.pose.heading = (self.pose.heading - w.gait.turn_angle).rem_euclid(360.0);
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

    fn sleep_ms(&mut self, ms: i64) -> Timed {
        let left = time_left(self.clock.now());
        if u64::try_from(ms).is_ok_and(|ms| ms > left) {
            return Err(crate::stop::Stop::Failed(format!(
                "{ms} ms would run robot time past its end: {left} ms are left (it counts milliseconds up to {})",
                i64::MAX
            )));
        }
        let r = self.clock.advance(ms);
        self.settle();
        r
    }

    fn waited(&mut self, ms: i64) {
        self.clock.passed(ms);
        self.settle();
    }

    /// Stops a motion in progress where it is now.
    fn stop(&mut self) {
        self.settle();
        self.moving = None;
    }

    fn label(&self) -> String {
        self.pod.config.name.clone()
    }

    fn reset(&mut self) -> Timed<RobotError> {
        // Properties back to the configuration, then a real (timed) travel
        // from where the servos are to their initpos.
        self.stop();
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

    fn motion(&self) -> Option<(&Motion, i64)> {
        self.last.as_ref().map(|(m, start)| (m, *start))
    }

    fn watch_motions(&mut self, hook: MotionHook) {
        self.hook = Some(hook);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::command::{Group, Servos, Target};

    /// Robot time that is interrupted (like Ctrl-C) when it reaches `at`.
    struct InterruptAt {
        now: i64,
        at: i64,
    }

    impl Clock for InterruptAt {
        fn now(&self) -> i64 {
            self.now
        }

        fn advance(&mut self, ms: i64) -> Timed {
            let end = self.now.saturating_add(ms.max(0));
            if self.now < self.at && end > self.at {
                self.now = self.at;
                return Err(crate::stop::Stop::Interrupted);
            }
            self.now = end;
            Ok(std::task::Poll::Ready(()))
        }
    }

    fn robot(interrupt_at: i64) -> SimRobot {
        SimRobot::new(
            PodConfig::classic(),
            Box::new(InterruptAt {
                now: 0,
                at: interrupt_at,
            }),
        )
    }

    fn motion(jump: bool, groups: &[(i64, Target)]) -> Command {
        Command::Move {
            jump,
            groups: groups
                .iter()
                .map(|&(servo, target)| Group {
                    servos: Servos::List(vec![servo]),
                    target,
                    at: (),
                })
                .collect(),
        }
    }

    /// `move 1 to 1000` (700 ms: 100 ms accelerating, 500 ms at 2000
    /// units/s, 100 ms braking), interrupted at `at` ms.
    fn interrupted_at(at: i64) -> SimRobot {
        let mut r = robot(at);
        let e = r.exec(&motion(false, &[(1, Target::To(1000))]));
        assert_eq!(e, Err(RobotError::Interrupted));
        assert_eq!(r.now_ms(), at);
        r
    }

    #[test]
    fn an_interrupted_move_stops_along_its_profile() {
        // Halfway in time is halfway in distance (the profile is symmetric).
        assert_eq!(interrupted_at(350).pos(1), Ok(500));
        // Accelerating: 10000 units/s² for 40 ms is 8 units.
        assert_eq!(interrupted_at(40).pos(1), Ok(8));
        // Cruising: 100 units of ramp, then 2000 units/s for 200 ms.
        assert_eq!(interrupted_at(300).pos(1), Ok(400));
        // Braking, 50 ms before the end: 12.5 units short.
        assert_eq!(interrupted_at(650).pos(1), Ok(988));
    }

    #[test]
    fn an_uninterrupted_move_arrives() {
        let mut r = robot(10_000);
        assert!(r.exec(&motion(false, &[(1, Target::To(1000))])).is_ok());
        assert_eq!((r.pos(1), r.now_ms()), (Ok(1000), 700));
    }

    #[test]
    fn coordinated_servos_stop_at_the_same_fraction() {
        let mut r = robot(350);
        let cmd = motion(false, &[(1, Target::To(1000)), (2, Target::To(-500))]);
        assert!(r.exec(&cmd).is_err());
        assert_eq!((r.pos(1), r.pos(2), r.pos(3)), (Ok(500), Ok(-250), Ok(0)));
    }

    #[test]
    fn an_interrupted_jump_stops_where_it_slewed_to() {
        // 6000 units/s for 100 ms.
        let mut r = robot(100);
        assert!(r.exec(&motion(true, &[(1, Target::To(1200))])).is_err());
        assert_eq!(r.pos(1), Ok(600));
    }

    #[test]
    fn stop_ends_an_interrupted_motion_where_it_is() {
        // Not stopped: the motion goes on while robot time passes.
        let mut r = interrupted_at(350);
        assert!(r.sleep_ms(1000).is_ok());
        assert_eq!(r.pos(1), Ok(1000));
        // Stopped: it stays where it was.
        let mut r = interrupted_at(350);
        r.stop();
        assert!(r.sleep_ms(1000).is_ok());
        assert_eq!(r.pos(1), Ok(500));
        // The next command starts from there.
        assert!(r.exec(&motion(false, &[(1, Target::By(100))])).is_ok());
        assert_eq!((r.pos(1), r.now_ms()), (Ok(600), 1550));
        assert_eq!(r.pod.servos[0].pos, 600);
    }

    #[test]
    fn ctrl_c_on_the_paced_clock_leaves_the_servo_part_way() {
        use crate::robot::clock::PacedClock;
        let flag = crate::sync::Interrupt::new();
        let mut r = SimRobot::new(
            PodConfig::classic(),
            Box::new(PacedClock::new(Some(flag.clone()))),
        );
        // maxspd 1: 20 units/s, so 1000 units take 50 s of robot time.
        let slow = Command::Prop {
            prop: crate::robot::command::PropCmd::Maxspd,
            servos: Servos::List(vec![1]),
            value: crate::robot::command::Setting::Value(1),
        };
        assert!(r.exec(&slow).is_ok());
        let setter = flag.raise_after(std::time::Duration::from_millis(100));
        let e = r.exec(&motion(false, &[(1, Target::To(1000))]));
        let _ = setter.join();
        assert!(e.is_err());
        r.stop();
        let pos = r.pos(1).unwrap_or(-1);
        assert!(pos > 0 && pos < 1000, "servo 1 at {pos} after {} ms", r.now_ms());
        // Where it stopped is where robot time stopped along the profile.
        // (20 units/s after 2 ms of accelerating: 0.02 units per ms.)
        let expected = r.now_ms() as f64 * 0.02 - 0.02;
        assert!((pos as f64 - expected).abs() <= 1.0, "{pos} vs {expected}");
    }
}
