//! rsx: an interpreter for Rascal eXtended, the Robix RCS-6 robot script
//! language with variables, conditionals, loops, functions, Q-learning and
//! robot-to-robot messaging.
//!
//! Data flows one way: [`source`] → [`lexer`] → [`parser`] ([`ast`]) →
//! resolve → interp → robot targets. [`diag`] renders every error.

pub mod ast;
pub mod diag;
pub mod lexer;
pub mod parser;
pub mod source;
