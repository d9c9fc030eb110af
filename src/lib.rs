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
//! own. The layers are written once, in the Layers table of
//! `docs/architecture.md` (a code map with the rules each part keeps);
//! `tests/it/layering.rs` reads that table and checks every `crate::` path.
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
pub mod debug;
pub mod diag;
pub mod driver;
pub mod fmt;
pub mod fsutil;
pub mod golden;
pub mod host;
pub mod interp;
pub mod ir;
pub mod lang;
pub mod lexer;
pub mod limits;
pub mod lsp;
pub mod native;
pub mod net;
pub mod nexus;
pub mod parser;
pub mod rascal;
pub mod repl;
pub mod resolve;
pub mod robot;
pub mod run;
pub mod scenario;
pub mod sig;
pub mod sink;
pub mod source;
pub mod stdlib;
pub mod stop;
pub mod sync;
pub mod value;
#[cfg(feature = "viewer")]
pub mod viewer;
pub mod vm;
pub mod vocab;
