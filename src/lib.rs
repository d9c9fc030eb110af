//! rsx: an interpreter for Rascal eXtended, the Robix RCS-6 robot script
//! language with variables, conditionals, loops, functions, Q-learning and
//! robot-to-robot messaging.
//!
//! A program goes [`source`] → [`lexer`] → [`parser`] ([`ast`]) →
//! [`resolve`] ([`ir`]) → [`vm`] (bytecode, run against a [`host`]) → a
//! [`robot`] target; [`diag`] renders every error and [`stdlib`] holds the
//! builtins and modules.
//!
//! Data flows one way: a module uses only modules of the layers below its
//! own (`tests/it/layering.rs` checks every `crate::` path). Lowest first:
//!
//! 1. [`source`], [`fsutil`]: texts, spans, atomic writes;
//! 2. [`diag`] (diagnostics), [`robot`] (the robot model: commands, pods,
//!    the simulator, clocks);
//! 3. [`lexer`], [`ast`], [`sink`] (output streams), [`rascal`] (the Robix
//!    host rules), [`net`] (the hub, links, the wire), [`limits`],
//!    `viewer` (recordings and the live view, with the `viewer` feature);
//! 4. [`parser`], [`nexus`] (the Nexus protocol, client and server),
//!    [`host`] (what a running program touches: robot, output, random
//!    streams, module state);
//! 5. [`value`] (values, run-time errors, the natives' context), [`fmt`]
//!    (the formatter);
//! 6. [`ir`], [`stdlib`];
//! 7. [`resolve`], [`complete`] (the completer of the REPL and the
//!    language server);
//! 8. [`vm`];
//! 9. [`interp`] (a VM and its host);
//! 10. [`driver`]: what every command shares — exit codes and the one
//!     stop→exit mapping, run options, the target factory, the front end
//!     and its module loader, the command line's grammar;
//! 11. the commands: [`run`], [`compile`], [`repl`], [`lsp`] (the
//!     language server); then [`scenario`]
//!     (its real-time robots are runs), [`golden`] (`rsx test`), and
//!     [`cli`] on top.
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
pub mod complete;
pub mod diag;
pub mod driver;
pub mod fmt;
pub mod fsutil;
pub mod golden;
pub mod host;
pub mod interp;
pub mod ir;
pub mod lexer;
pub mod limits;
pub mod lsp;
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
#[cfg(feature = "viewer")]
pub mod viewer;
pub mod vm;
