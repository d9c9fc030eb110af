//! The thread a command runs on: a known stack size whatever `ulimit -s`
//! says, and a panic reported as an internal error rather than a
//! backtrace. `rsx` itself, every golden case and every real-time
//! scenario robot run on one.

use super::exit::EXIT_ERROR;

/// Stack size of a command's thread. The VM does not recurse per rsx
/// call, and comparing, printing and dropping values are loops; only the
/// parser and the lowering recurse, at most once per nesting level (200).
pub const STACK_SIZE: usize = 8 * 1024 * 1024;

/// Runs `f` on a thread of [`STACK_SIZE`]; its exit code, or
/// [`EXIT_ERROR`] when it panicked or could not start.
pub fn run_on_big_stack<F: FnOnce() -> i32 + Send + 'static>(f: F) -> i32 {
    match std::thread::Builder::new().stack_size(STACK_SIZE).spawn(f) {
        Ok(handle) => handle.join().unwrap_or_else(|_| {
            eprintln!("error: internal error (this is a bug in rsx; please report it)");
            EXIT_ERROR
        }),
        Err(e) => {
            eprintln!("error: cannot start the interpreter thread: {e}");
            EXIT_ERROR
        }
    }
}
