//! The Robix host rules, in one place: how the Robix Nexus (Usbor 1.1.0)
//! splits a plain Rascal script into commands ([`script`]), its macro
//! table and repeat counts, how it runs a script step by step ([`engine`]),
//! its error codes and texts ([`codes`]) and the positions it reports, and
//! a stand-in for the Usbor firmware's parser of native commands
//! ([`native`]). The Java string rules these depend on are in [`javastr`].
//!
//! Two users, so they cannot disagree: the plain-Rascal mode (`.rbx`,
//! `.rbxScript`, `--rascal`; [`plain`], files read by [`file`]) and the
//! virtual Nexus (`rsx nexus`, [`crate::nexus::server`]).
//!
//! May use: `robot` (typed commands and the simulated pod, for native
//! commands), and for [`plain`] only `diag` and `source`. The front doors
//! of the plain-Rascal mode are in [`crate::driver::plain`].

pub mod codes;
pub mod engine;
pub mod file;
pub mod javastr;
pub mod native;
pub mod plain;
pub mod script;
