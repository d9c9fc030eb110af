//! The driver: the pieces every front door (`rsx run`, `check`,
//! `compile`, `repl`, `scenario`, `test`, `hub`, `nexus`) shares, in one
//! place, so the commands cannot drift apart:
//!
//! - [`exit`]: the exit codes and the one mapping from why a program
//!   stopped to its exit code;
//! - [`options`]: [`RunOptions`](options::RunOptions), and building the
//!   interpreter from them;
//! - [`target`]: the target factory (`sim`, `emit`, `nexus://`), one
//!   module per target;
//! - [`program`]: a program's text and the front end (parse, resolve);
//! - [`loader`]: the module loader the resolver is given (file imports);
//! - [`plain`]: running, checking and compiling plain Rascal;
//! - [`args`], [`header`]: the command line's grammar, and a case's
//!   `# rsx:` header parsed with it;
//! - [`stack`]: the thread a command runs on;
//! - [`serve`]: `rsx hub` and `rsx nexus`;
//! - [`report`]: writing diagnostics to a run's sinks;
//! - [`view`]: `--record` and `--live`, and observing a run for them.
//!
//! The driver sits above the interpreter and every robot target and
//! below the commands (`run`, `compile`, `repl`, `scenario`, `golden`,
//! `cli`); nothing under it may use it (`tests/it/layering.rs`).

pub mod args;
pub mod exit;
pub mod header;
pub mod loader;
pub mod options;
pub mod plain;
pub mod program;
pub mod report;
pub mod serve;
pub mod stack;
pub mod target;
pub mod view;
