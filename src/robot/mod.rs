//! Robot targets: what runs the commands a program's motion statements
//! produce.
//!
//! The interpreter evaluates a motion statement to a typed [`Command`] and
//! hands it to a [`Robot`]: the simulator ([`sim`]), the plain-Rascal
//! emitter ([`emit`]), or a live Nexus. A command returns when its motion
//! is complete in robot time, or at once with `Poll::Pending` when that
//! time passes while the program is suspended (a robot of a virtual-time
//! scenario, see [`Timed`]); a decorator of a robot hands the value on.

pub mod clock;
pub mod command;
pub mod config;
pub mod emit;
pub mod forward;
pub mod observe;
pub mod pod;
#[cfg(test)]
mod pod_rules_tests;
pub mod sim;
pub mod status;
pub mod world;
pub mod world_file;

pub use command::{ArgRef, Command};

use crate::source::Span;
use crate::stop::{Stop, Timed};

/// A macro call as the interpreter reports it to the target.
#[derive(Clone, Copy, Debug)]
pub struct MacroCall<'a> {
    pub name: &'a str,
    pub plain: bool,
    pub count: i64,
    pub origin: Span,
    pub defined: Span,
}

/// What the interpreter does with a macro call (see [`Robot::macro_start`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MacroAction {
    /// Run the body (the normal case).
    Run,
    /// Do not run it at all.
    Skip,
    /// Run the body once, whatever the count (`compile` records a macro
    /// repeated forever from one run).
    Once,
}

/// Why a command did not run to its end: the run was stopped while it
/// ran, or the robot refused it.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RobotError {
    /// The interrupt flag cut the command short (see [`Stop`]); the motion
    /// is left where robot time stopped.
    #[error("{}", crate::stop::INTERRUPTED)]
    Interrupted,
    /// The robot refused the command: why, and which argument it is about.
    #[error("{message}")]
    Refused {
        message: String,
        at: ArgRef,
        hint: Option<String>,
    },
}

impl RobotError {
    /// A refusal of the whole command.
    pub fn whole(message: impl Into<String>) -> RobotError {
        RobotError::Refused {
            message: message.into(),
            at: ArgRef::Whole,
            hint: None,
        }
    }
}

/// A device's stop becomes the command's: an interruption stays one, a
/// refusal or a failure is a refusal of the whole command.
impl From<Stop> for RobotError {
    fn from(s: Stop) -> RobotError {
        match s {
            Stop::Interrupted => RobotError::Interrupted,
            Stop::Refused(m) | Stop::Failed(m) => RobotError::whole(m),
        }
    }
}

/// A native command refused by the device's own parser (the Usbor
/// firmware, or the stand-in for it): the Robix error code, the offset of
/// the offending token in the command text (`ersp`) and the token.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Refusal {
    pub code: i64,
    pub ersp: usize,
    pub ert: Option<String>,
}

/// Why a native command of a plain-Rascal script did not run.
#[derive(Clone, Debug, PartialEq)]
pub enum NativeError {
    /// The device refused it with a Robix error code.
    Device(Refusal),
    /// The target refused it in rsx's own words (the simulator's checks).
    Robot(RobotError),
}

/// One robot as the interpreter sees it.
pub trait Robot {
    /// Runs one command to completion (robot time advances by its
    /// duration), or starts it and says `Pending` when its time passes
    /// while the program is suspended ([`Timed`]).
    fn exec(&mut self, cmd: &Command) -> Timed<RobotError>;
    /// Current position of a servo.
    fn pos(&mut self, servo: i64) -> Result<i64, Stop>;
    /// Any servo property by name (`pos`, `minpos`, ... `absi`).
    fn prop(&mut self, servo: i64, name: &str) -> Result<i64, Stop>;
    /// A sensor reading; [`Stop::Refused`] from a target that cannot
    /// depend on one (`compile`).
    fn sensor(&mut self, n: i64) -> Result<i64, Stop>;
    /// Milliseconds of robot time since the program started.
    fn now_ms(&self) -> i64;
    /// Lets `ms` of robot time pass (no motion is running afterwards), or
    /// says `Pending` when it passes while the program is suspended
    /// ([`Timed`]); [`Stop::Interrupted`] when the interrupt flag cut it
    /// short.
    fn sleep_ms(&mut self, ms: i64) -> Timed;
    /// Stops all motion (after an error, a halt or Ctrl-C).
    fn stop(&mut self);
    /// The name shown in traces (`pod1`).
    fn label(&self) -> String;

    /// Runs a native command of a plain-Rascal script (`.rbx` mode) as
    /// typed: `text` is the trimmed command, `parsed` what the firmware
    /// stand-in read it as (or why it refused it). A target with a real
    /// firmware behind it (a Nexus) sends `text` and lets the device judge;
    /// the others run the parsed command.
    fn exec_native(&mut self, text: &str, parsed: Result<&Command, &Refusal>) -> Timed<NativeError> {
        let _ = text;
        match parsed {
            Ok(cmd) => self.exec(cmd).map_err(NativeError::Robot),
            Err(r) => Err(NativeError::Device(r.clone())),
        }
    }

    /// Runs one command produced by the statement at `origin`. Targets that
    /// record where commands come from (`compile --annotate`) override it.
    fn exec_at(&mut self, cmd: &Command, origin: Span) -> Timed<RobotError> {
        let _ = origin;
        self.exec(cmd)
    }

    /// Robot time for `time()`; a target may refuse with
    /// [`Stop::Refused`] (`compile` does, since a compiled script cannot
    /// depend on the clock), which ends the program: `try` cannot catch
    /// it, so a program cannot go on differently from a run.
    fn read_clock(&mut self) -> Result<i64, Stop> {
        Ok(self.now_ms())
    }

    /// Whether the program may talk to other robots on this target
    /// (`compile` refuses with [`Stop::Refused`]: a plain script cannot
    /// depend on messages).
    fn messaging_allowed(&self) -> Result<(), Stop> {
        Ok(())
    }

    /// `ms` of robot time passed while the program waited for a message
    /// (the time is already gone: nothing sleeps).
    fn waited(&mut self, ms: i64) {
        // Nothing is left to wait for, so whether the sleep would suspend
        // does not matter (a target whose clock suspends overrides this).
        let _ = self.sleep_ms(ms);
    }

    /// The robot time of a command, or of a wait for a message, has
    /// passed: the interpreter says so once a command's time is over (after
    /// a suspension too) and as a wait for a message goes on. A decorator
    /// that acts on robot time acts here (`net::report`'s position
    /// reports); what it returns is the command's (or the wait's) error.
    fn time_passed(&mut self) -> Result<(), RobotError> {
        Ok(())
    }

    /// The robot time at which this target next wants
    /// [`time_passed`](Robot::time_passed), if any: a long wait for a
    /// message wakes then.
    fn next_wake(&self) -> Option<i64> {
        None
    }

    /// A macro is about to run `count` times (`count <= 0`: forever).
    /// `plain` is true when its body is plain Rascal (constant commands and
    /// calls of plain macros only); `origin` is the call, `defined` the
    /// macro's definition.
    fn macro_start(&mut self, call: MacroCall<'_>) -> MacroAction {
        let _ = call;
        MacroAction::Run
    }

    /// One run of a macro's body finished (called once per repetition).
    fn macro_step(&mut self, name: &str) -> Result<(), RobotError> {
        let _ = name;
        Ok(())
    }

    /// All repetitions of a macro call finished (or stopped on an error).
    fn macro_end(&mut self, name: &str) {
        let _ = name;
    }

    /// Back to the start of a session (the REPL's `:reset`): every servo
    /// travels to its initpos (a command: [`Timed`] as [`exec`](Robot::exec)
    /// is). Targets that keep the servo properties themselves (the
    /// simulator) also restore their configured values.
    fn reset(&mut self) -> Timed<RobotError> {
        self.exec(&Command::Restart)
    }

    /// The simulated pod behind this target, if there is one (the REPL's
    /// `:servos` table).
    fn pod(&self) -> Option<&pod::Pod> {
        None
    }

    /// How many servos the pod has, when the target knows (a simulated
    /// pod, a Nexus pod).
    fn servo_count(&self) -> Option<usize> {
        self.pod().map(|p| p.servos.len())
    }

    /// The arena of a mobile robot, if the target has one.
    fn world(&self) -> Option<&world::World> {
        None
    }

    /// The mobile robot's current pose in its arena.
    fn pose(&self) -> Option<world::Pose> {
        None
    }

    /// The motion the last command started on a simulated pod, and the
    /// robot time it started at (what an observer samples, see
    /// [`observe`]).
    fn motion(&self) -> Option<(&pod::Motion, i64)> {
        None
    }

    /// Asks a target whose commands take real time (a simulated pod on the
    /// paced clock) to call `hook` with each motion and the robot time it
    /// starts at, as it starts: an observer can then show it while it runs
    /// (see [`observe`]). Other targets ignore it.
    fn watch_motions(&mut self, hook: MotionHook) {
        let _ = hook;
    }
}

/// What [`Robot::watch_motions`] calls: the pod (its servos already at the
/// motion's targets), the command, its motion, and the robot time it
/// starts at.
pub type MotionHook = Box<dyn FnMut(&pod::Pod, &Command, &pod::Motion, i64) + Send>;
