//! The motion vocabulary: what the text of a program and the robot
//! devices share about a motion statement, and nothing else.
//!
//! [`words`] is the one table of Rascal command words ([`words::COMMANDS`])
//! and what each is; [`shape`] is the one shape of a motion statement
//! ([`shape::Statement`] of [`shape::Group`]s and [`shape::Target`]s),
//! generic over the stage that says what a value is. The front end
//! (lexer, parser, resolver, IR) and the devices (`robot`, `rascal`,
//! `nexus`) both use it; it is plain data and uses only the base
//! (`source`), so neither column needs the other for it.

pub mod shape;
pub mod words;
