//! Pass-through methods for robot decorators.
//!
//! A decorator (the status line, the observer, the position reports)
//! wraps another robot and changes what a few of its methods do; every
//! other method must reach the inner robot unchanged, or a decorator hides
//! what it wraps (a default method of [`Robot`](super::Robot) answering
//! for it: no pod, no world, a motion hook dropped). [`forward!`] writes
//! those methods, one line per decorator instead of a copy of each.

/// Writes [`Robot`](super::Robot) methods that call the same method of the
/// decorator's field `$inner`, inside an `impl Robot for ...` block:
/// `forward!(inner: pos, prop, label);`. Every method of the trait has an
/// arm, so a decorator lists all it does not write itself.
macro_rules! forward {
    ($inner:tt: $($method:ident),* $(,)?) => {
        $( $crate::robot::forward::forward!(@ $inner $method); )*
    };
    (@ $i:tt exec) => {
        fn exec(&mut self, cmd: &$crate::robot::Command) -> $crate::stop::Timed<$crate::robot::RobotError> {
            self.$i.exec(cmd)
        }
    };
    (@ $i:tt exec_at) => {
        fn exec_at(
            &mut self,
            cmd: &$crate::robot::Command,
            origin: $crate::source::Span,
        ) -> $crate::stop::Timed<$crate::robot::RobotError> {
            self.$i.exec_at(cmd, origin)
        }
    };
    (@ $i:tt exec_native) => {
        fn exec_native(
            &mut self,
            text: &str,
            parsed: Result<&$crate::robot::Command, &$crate::robot::Refusal>,
        ) -> $crate::stop::Timed<$crate::robot::NativeError> {
            self.$i.exec_native(text, parsed)
        }
    };
    (@ $i:tt pos) => {
        fn pos(&mut self, servo: i64) -> Result<i64, $crate::stop::Stop> {
            self.$i.pos(servo)
        }
    };
    (@ $i:tt prop) => {
        fn prop(&mut self, servo: i64, name: &str) -> Result<i64, $crate::stop::Stop> {
            self.$i.prop(servo, name)
        }
    };
    (@ $i:tt sensor) => {
        fn sensor(&mut self, n: i64) -> Result<i64, $crate::stop::Stop> {
            self.$i.sensor(n)
        }
    };
    (@ $i:tt now_ms) => {
        fn now_ms(&self) -> i64 {
            self.$i.now_ms()
        }
    };
    (@ $i:tt sleep_ms) => {
        fn sleep_ms(&mut self, ms: i64) -> $crate::stop::Timed {
            self.$i.sleep_ms(ms)
        }
    };
    (@ $i:tt stop) => {
        fn stop(&mut self) {
            self.$i.stop()
        }
    };
    (@ $i:tt label) => {
        fn label(&self) -> String {
            self.$i.label()
        }
    };
    (@ $i:tt read_clock) => {
        fn read_clock(&mut self) -> Result<i64, $crate::stop::Stop> {
            self.$i.read_clock()
        }
    };
    (@ $i:tt messaging_allowed) => {
        fn messaging_allowed(&self) -> Result<(), $crate::stop::Stop> {
            self.$i.messaging_allowed()
        }
    };
    (@ $i:tt waited) => {
        fn waited(&mut self, ms: i64) {
            self.$i.waited(ms)
        }
    };
    (@ $i:tt time_passed) => {
        fn time_passed(&mut self) -> Result<(), $crate::robot::RobotError> {
            self.$i.time_passed()
        }
    };
    (@ $i:tt next_wake) => {
        fn next_wake(&self) -> Option<i64> {
            self.$i.next_wake()
        }
    };
    (@ $i:tt macro_start) => {
        fn macro_start(&mut self, call: $crate::robot::MacroCall<'_>) -> $crate::robot::MacroAction {
            self.$i.macro_start(call)
        }
    };
    (@ $i:tt macro_step) => {
        fn macro_step(&mut self, name: &str) -> Result<(), $crate::robot::RobotError> {
            self.$i.macro_step(name)
        }
    };
    (@ $i:tt macro_end) => {
        fn macro_end(&mut self, name: &str) {
            self.$i.macro_end(name)
        }
    };
    (@ $i:tt reset) => {
        fn reset(&mut self) -> $crate::stop::Timed<$crate::robot::RobotError> {
            self.$i.reset()
        }
    };
    (@ $i:tt pod) => {
        fn pod(&self) -> Option<&$crate::robot::pod::Pod> {
            self.$i.pod()
        }
    };
    (@ $i:tt servo_count) => {
        fn servo_count(&self) -> Option<usize> {
            self.$i.servo_count()
        }
    };
    (@ $i:tt world) => {
        fn world(&self) -> Option<&$crate::robot::world::World> {
            self.$i.world()
        }
    };
    (@ $i:tt pose) => {
        fn pose(&self) -> Option<$crate::robot::world::Pose> {
            self.$i.pose()
        }
    };
    (@ $i:tt motion) => {
        fn motion(&self) -> Option<(&$crate::robot::pod::Motion, i64)> {
            self.$i.motion()
        }
    };
    (@ $i:tt watch_motions) => {
        fn watch_motions(&mut self, hook: $crate::robot::MotionHook) {
            self.$i.watch_motions(hook)
        }
    };
}

pub(crate) use forward;

#[cfg(test)]
mod tests {
    use crate::robot::clock::VirtualClock;
    use crate::robot::pod::PodConfig;
    use crate::robot::sim::SimRobot;
    use crate::robot::{Command, Robot};

    /// A decorator that writes nothing itself.
    struct Plain(Box<dyn Robot>);

    impl Robot for Plain {
        super::forward!(0: exec, pos, prop, sensor, now_ms, sleep_ms, stop, label, pod, servo_count, motion);
    }

    #[test]
    fn a_forwarded_method_answers_as_the_inner_robot_does() {
        let sim = || SimRobot::new(PodConfig::classic(), Box::new(VirtualClock::new()));
        let mut r = Plain(Box::new(sim()));
        let mut inner = sim();
        assert_eq!(r.label(), inner.label());
        assert_eq!(r.servo_count(), inner.servo_count());
        assert!(r.pod().is_some());
        assert!(r.exec(&Command::Restart).is_ok());
        assert!(r.sleep_ms(250).is_ok());
        assert!(inner.exec(&Command::Restart).is_ok());
        assert!(inner.sleep_ms(250).is_ok());
        assert_eq!(r.now_ms(), inner.now_ms());
        assert_eq!(r.now_ms(), 250, "the wait passed on the inner robot's clock");
        assert_eq!(r.pos(1).ok(), inner.pos(1).ok());
    }
}
