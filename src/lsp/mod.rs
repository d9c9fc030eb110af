//! `rsx lsp`: a language server over standard input and output, for any
//! editor that speaks the Language Server Protocol.
//!
//! It is built on `lsp-server` and `lsp-types`, the synchronous scaffold
//! and the protocol types rust-analyzer uses: rsx has no async front end,
//! and a loop that reads a message, answers it and sends the diagnostics
//! of what changed is all a server of one small language needs (messages
//! that arrive together are handled together, so a burst of edits is
//! checked once).
//!
//! - [`server`]: the open documents and the handlers (driven in-process by
//!   the tests and the fuzz target);
//! - [`diagnostics`]: `rsx check`'s diagnostics, as LSP diagnostics;
//! - [`analysis`]: definitions, uses and scopes of a document;
//! - [`hover`], [`completion`], [`symbols`]: what the editor asks for;
//! - [`docs`]: the documentation hover shows, read from `docs/` and
//!   `stdlib/`;
//! - [`plain`]: plain-Rascal documents (`.rbx`);
//! - [`lines`], [`uri`]: UTF-16 positions, `file:` URIs.

pub mod analysis;
pub mod completion;
pub mod diagnostics;
pub mod docs;
pub mod hover;
pub mod lines;
pub mod plain;
pub mod server;
pub mod symbols;
pub mod uri;

use std::panic::{catch_unwind, AssertUnwindSafe};

use lsp_server::{Connection, ErrorCode, Message, Response};

use crate::driver::exit::{EXIT_ERROR, EXIT_OK};
use server::Server;

/// Runs the server on standard input and output until the client says
/// `exit`; the exit code (0 after a `shutdown`, 1 otherwise).
pub fn run() -> i32 {
    let (connection, io) = Connection::stdio();
    let code = serve(&connection);
    drop(connection);
    if let Err(e) = io.join() {
        eprintln!("rsx lsp: {e}");
    }
    code
}

/// The handshake, then the main loop, on any connection.
pub fn serve(connection: &Connection) -> i32 {
    let init = serde_json::json!({
        "capabilities": server::capabilities(),
        "serverInfo": {"name": "rsx", "version": env!("CARGO_PKG_VERSION")},
    });
    let ready = connection
        .initialize_start()
        .and_then(|(id, _params)| connection.initialize_finish(id, init));
    if let Err(e) = ready {
        eprintln!("rsx lsp: {e}");
        return EXIT_ERROR;
    }
    let mut server = Server::new();
    let mut shut_down = false;
    loop {
        let Ok(first) = connection.receiver.recv() else {
            // The client went away without `exit`.
            return EXIT_ERROR;
        };
        let mut batch = vec![first];
        batch.extend(std::iter::from_fn(|| connection.receiver.try_recv().ok()));
        for msg in batch {
            match &msg {
                Message::Request(req) if req.method == "shutdown" => shut_down = true,
                // After `shutdown`, 0; without it, 1 (the protocol's rule).
                Message::Notification(n) if n.method == "exit" => {
                    return if shut_down { EXIT_OK } else { EXIT_ERROR };
                }
                _ => {}
            }
            for out in guarded(&mut server, msg) {
                if connection.sender.send(out).is_err() {
                    return EXIT_ERROR;
                }
            }
        }
        let published = catch_unwind(AssertUnwindSafe(|| server.flush())).unwrap_or_default();
        for out in published {
            if connection.sender.send(out).is_err() {
                return EXIT_ERROR;
            }
        }
    }
}

/// Handles one message; a bug that panics fails that request (an
/// internal error), not the session.
fn guarded(server: &mut Server, msg: Message) -> Vec<Message> {
    let id = match &msg {
        Message::Request(r) => Some(r.id.clone()),
        _ => None,
    };
    match catch_unwind(AssertUnwindSafe(|| server.handle(msg))) {
        Ok(out) => out,
        Err(_) => id
            .map(|id| {
                Message::Response(Response::new_err(
                    id,
                    ErrorCode::InternalError as i32,
                    "internal error (a bug in rsx lsp)".to_string(),
                ))
            })
            .into_iter()
            .collect(),
    }
}
