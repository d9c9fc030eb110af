//! Incremental readers: feed the bytes as they arrive, get whole typed
//! messages out ([`frame`](super::frame) plus the typed parsers). The
//! server side reads client messages ([`ClientReader`]), the client side
//! server messages ([`ServerReader`]).

use super::client_msg::{self, Incoming};
use super::frame::{Frame, Framer};
use super::server_msg::{self, ServerMsg};
use super::tree::{self, MsgError, ProtoError};
use crate::nexus::{MAX_DEPTH, MAX_MSG_BYTES};
use crate::rascal::codes;

/// A client message as received: its text (for logs) and what it says.
pub struct Received {
    pub text: String,
    pub msg: Incoming,
}

/// Reads what a client sends.
pub struct ClientReader {
    framer: Framer,
}

impl Default for ClientReader {
    fn default() -> Self {
        ClientReader::new()
    }
}

impl ClientReader {
    pub fn new() -> ClientReader {
        ClientReader {
            framer: Framer::new(MAX_MSG_BYTES, MAX_DEPTH),
        }
    }

    /// The messages these bytes complete. A message over the size or depth
    /// limit comes out as error 100 (with its id, if its start shows one).
    pub fn feed(&mut self, bytes: &[u8]) -> Vec<Received> {
        self.framer
            .feed(bytes)
            .into_iter()
            .map(|f| match f {
                Frame::Msg(b) | Frame::Broken(b) => {
                    let text = String::from_utf8_lossy(&b).into_owned();
                    let msg = client_msg::parse(&text);
                    Received { text, msg }
                }
                Frame::Oversized(head) => {
                    let head = String::from_utf8_lossy(&head).into_owned();
                    let msg = Incoming {
                        id: tree::peek_id(&head),
                        elems: Vec::new(),
                        error: Some(ProtoError {
                            code: codes::TOKEN_TOO_LONG,
                            pos: -1,
                            token: None,
                        }),
                    };
                    Received {
                        text: format!("{head}... (too large or too deep, dropped)"),
                        msg,
                    }
                }
            })
            .collect()
    }
}

/// Reads what a server sends; broken and oversized frames are dropped.
pub struct ServerReader {
    framer: Framer,
}

impl Default for ServerReader {
    fn default() -> Self {
        ServerReader::new()
    }
}

impl ServerReader {
    pub fn new() -> ServerReader {
        ServerReader {
            framer: Framer::new(MAX_MSG_BYTES, MAX_DEPTH),
        }
    }

    /// The messages these bytes complete (or why each did not parse).
    pub fn feed(&mut self, bytes: &[u8]) -> Vec<Result<ServerMsg, MsgError>> {
        self.framer
            .feed(bytes)
            .into_iter()
            .filter_map(|f| match f {
                Frame::Msg(b) => Some(server_msg::parse(&String::from_utf8_lossy(&b))),
                Frame::Broken(_) | Frame::Oversized(_) => None,
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn incremental_messages() {
        let mut r = ServerReader::new();
        let s = b"<msg id=\"1\"><OK/></msg><msg><pong time=\"5\"/></msg>";
        let (a, b) = s.split_at(20);
        assert!(r.feed(a).is_empty());
        let got = r.feed(b);
        assert_eq!(got.len(), 2);
        assert!(got.iter().all(|m| m.is_ok()));
        let mut c = ClientReader::new();
        let big = format!("<msg id=\"4\"><x>{}</x></msg>", "y".repeat(MAX_MSG_BYTES));
        let got = c.feed(big.as_bytes());
        assert_eq!(got.len(), 1);
        assert_eq!(got[0].msg.id, Some(4));
        assert_eq!(got[0].msg.error.as_ref().map(|e| e.code), Some(100));
    }
}
