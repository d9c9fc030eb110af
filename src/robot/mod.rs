//! Robot targets: what runs the commands a program's motion statements
//! produce.
//!
//! The interpreter evaluates a motion statement to a typed [`Command`] and
//! hands it to a [`Robot`]: the simulator ([`sim`]), the plain-Rascal
//! emitter ([`emit`]), or a live Nexus. A command returns when its motion
//! is complete in robot time.

pub mod clock;
pub mod command;
pub mod config;
pub mod emit;
pub mod pod;
pub mod sim;

pub use command::{ArgRef, Command};

/// A command the robot refused, and which argument it is about.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotError {
    pub message: String,
    pub at: ArgRef,
    pub hint: Option<String>,
}

impl RobotError {
    pub fn whole(message: impl Into<String>) -> RobotError {
        RobotError {
            message: message.into(),
            at: ArgRef::Whole,
            hint: None,
        }
    }
}

/// One robot as the interpreter sees it.
pub trait Robot {
    /// Runs one command to completion (robot time advances by its duration).
    fn exec(&mut self, cmd: &Command) -> Result<(), RobotError>;
    /// Current position of a servo.
    fn pos(&mut self, servo: i64) -> Result<i64, String>;
    /// Any servo property by name (`pos`, `minpos`, ... `absi`).
    fn prop(&mut self, servo: i64, name: &str) -> Result<i64, String>;
    /// A sensor reading.
    fn sensor(&mut self, n: i64) -> Result<i64, String>;
    /// Milliseconds of robot time since the program started.
    fn now_ms(&self) -> i64;
    /// Lets `ms` of robot time pass (no motion is running afterwards).
    fn sleep_ms(&mut self, ms: i64) -> Result<(), String>;
    /// Stops all motion (after an error, a halt or Ctrl-C).
    fn stop(&mut self);
    /// The name shown in traces (`pod1`).
    fn label(&self) -> String;
}
