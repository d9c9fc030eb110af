//! Robix Nexus interop (docs/nexus.md).
//!
//! - The wire dialect: [`frame`] cuts the byte stream into `<msg>` frames,
//!   [`tree`] reads one frame with the token-level rules of the real
//!   Nexus/Nexway lexer, [`client_msg`] and [`server_msg`] are the typed
//!   messages of both directions (read and written), [`xml`] writes them,
//!   [`reader`] turns arriving bytes into typed messages.
//! - The Nexus script engine: [`script`] splits and classifies scripts,
//!   [`engine`] runs them step by step, [`firmware`] is the stand-in for
//!   the Usbor firmware's parser of native commands.
//! - [`server`]: `rsx nexus`, a Nexus backed by simulated pods.
//! - [`client`]: `--target nexus://HOST:PORT`, a Nexway-style client that
//!   implements [`crate::robot::Robot`].

pub mod client;
pub mod client_msg;
pub mod codes;
pub mod engine;
pub mod escape;
pub mod firmware;
pub mod frame;
pub mod javastr;
pub mod reader;
pub mod script;
pub mod server;
pub mod server_msg;
pub mod tree;
pub mod xml;

/// Version strings of the Usbor 1.1.0 software this module speaks.
pub const NEXUS_VERSION: &str = "1.1.0";
pub const RBX_XML_VERSION: &str = "1.1.0";
/// Default TCP port of a Nexus.
pub const DEFAULT_PORT: u16 = 4575;
/// Largest `<msg>` either side accepts, in bytes.
pub const MAX_MSG_BYTES: usize = 1 << 20;
/// Deepest element nesting either side accepts (the deepest real message,
/// `msg/idUb/pod/srv/typ`, has 5 levels).
pub const MAX_DEPTH: usize = 16;
