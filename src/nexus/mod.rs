//! Robix Nexus interop: the Usbor 1.1.0 TCP protocol from both sides (docs/nexus.md, docs/robix.md).
//!
//! - [`wire`]: the dialect on the wire — cutting the byte stream into
//!   `<msg>` frames, reading one frame with the token rules of the real
//!   Nexus/Nexway lexer, and the typed messages of both directions.
//! - [`client`]: `--target nexus://HOST:PORT`, a Nexway-style client that
//!   implements [`crate::robot::Robot`].
//! - [`server`]: `rsx nexus`, a virtual Nexus whose pods run scripts with
//!   the Robix host rules of [`crate::rascal`] on simulated pods.
//!
//! May use: `rascal` (host rules, error codes, the firmware stand-in),
//! `robot` (commands, the simulated pod). Nothing above.

pub mod client;
pub mod server;
pub mod wire;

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
