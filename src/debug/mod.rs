//! The debugger: one engine ([`engine`]) observing the VM at instruction
//! boundaries through its hook (`vm::debug`), and two thin front ends —
//! `rsx debug`, gdb-like commands in a terminal ([`term`]), and `rsx dap`,
//! the Debug Adapter Protocol for editors ([`dap`]).
//!
//! - [`lines`]: byte offsets to lines, the statement an instruction
//!   belongs to, the lines that have code;
//! - [`breakpoints`]: lines asked for and where they stop, conditions, hit
//!   conditions;
//! - [`engine`]: the session, where the program stops, the front ends'
//!   trait;
//! - [`inspect`]: frames, scopes, variables (lazily expanded), setting;
//! - [`eval`]: evaluating an expression in a stopped frame, `set`;
//! - [`robot_scope`]: the robot's servos, outputs, sensors, pose, inbox;
//! - [`launch`]: loading a program and running it to its end under the
//!   engine, as `rsx run` would.

pub mod breakpoints;
pub mod dap;
pub mod engine;
pub mod eval;
pub mod inspect;
pub mod launch;
pub mod lines;
pub mod robot_scope;
pub mod term;
