//! rsx: an interpreter for Rascal eXtended, the Robix RCS-6 robot script
//! language with variables, conditionals, loops, functions, Q-learning and
//! robot-to-robot messaging.
//!
//! Data flows one way: [`source`] → [`lexer`] → [`parser`] ([`ast`]) →
//! [`resolve`] ([`ir`]) → [`interp`] → [`robot`] targets. [`diag`] renders
//! every error; [`stdlib`] holds the builtins and modules.
//!
//! Outside tests the library may not `unwrap`, `expect` or index with `[]`:
//! a script, a file or a peer reaches most of this code, and a wrong
//! assumption there must become a diagnostic, never a panic.

#![cfg_attr(
    not(test),
    deny(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)
)]

pub mod ast;
pub mod cli;
pub mod compile;
pub mod diag;
pub mod fsutil;
pub mod golden;
pub mod host;
pub mod interp;
pub mod ir;
pub mod lexer;
pub mod limits;
pub mod net;
pub mod nexus;
pub mod parser;
pub mod rascal;
pub mod repl;
pub mod resolve;
pub mod robot;
pub mod run;
pub mod scenario;
pub mod sink;
pub mod source;
pub mod stdlib;
pub mod value;
pub mod vm;
