//! `rsx dap`: the Debug Adapter Protocol over standard input and output,
//! as VS Code and other editors launch adapters. A reader thread takes the
//! requests off standard input and hands them to the program's thread
//! (raising the VM's attention flag, so a running program sees them at its
//! next instruction; `disconnect` and `terminate` also raise the interrupt,
//! which ends a wait); the program's thread answers them ([`server`]) and
//! writes the responses, the events and the program's output
//! ([`protocol`]).

pub mod protocol;
pub mod server;

use std::io;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::sync::Arc;

use crate::sync::Interrupt;
use protocol::{read_message, Request, Wire};

/// Serves one session on stdin and stdout; the exit code.
pub fn serve_stdio() -> i32 {
    let wire = Wire::shared(Box::new(io::stdout()));
    let (tx, rx) = mpsc::channel::<Option<Request>>();
    let attention = Arc::new(AtomicBool::new(false));
    let interrupt = Interrupt::new();
    let (a, i) = (attention.clone(), interrupt.clone());
    // The reader ends with the input; the process does not wait for it.
    std::thread::spawn(move || {
        let stdin = io::stdin();
        let mut input = stdin.lock();
        read_requests(&mut input, &tx, &a, &i);
    });
    server::serve(wire, rx, attention, interrupt)
}

/// Hands every request read from `input` to the program's thread, then
/// `None` at the end of the input (or at input that is not the protocol).
pub fn read_requests(
    input: &mut dyn io::BufRead,
    tx: &mpsc::Sender<Option<Request>>,
    attention: &AtomicBool,
    interrupt: &Interrupt,
) {
    loop {
        match read_message(input) {
            Ok(Some(body)) => {
                // A message that is not a request has no `seq` to answer.
                let Ok(req) = serde_json::from_slice::<Request>(&body) else {
                    continue;
                };
                if server::interrupts(&req) {
                    interrupt.raise();
                }
                if tx.send(Some(req)).is_err() {
                    return;
                }
                attention.store(true, Ordering::SeqCst);
            }
            Ok(None) | Err(_) => {
                interrupt.raise();
                let _ = tx.send(None);
                attention.store(true, Ordering::SeqCst);
                return;
            }
        }
    }
}
