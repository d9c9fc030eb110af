//! The Nexus wire dialect (docs/nexus.md, "The protocol in brief"): [`frame`] cuts
//! the byte stream into `<msg>` frames, [`tree`] reads one frame with the
//! token-level rules of the real Nexus/Nexway lexer ([`escape`] for its
//! asymmetric entities), [`client_msg`] and [`server_msg`] are the typed
//! messages of both directions (read and written with [`xml`]), and
//! [`reader`] turns arriving bytes into typed messages.
//!
//! May use: `rascal::codes` and `rascal::javastr` (error codes, Java
//! number rules). Nothing else of the crate.

pub mod client_msg;
pub mod escape;
pub mod frame;
pub mod reader;
pub mod server_msg;
pub mod tree;
pub mod xml;
