//! `--target nexus://HOST:PORT[?options]`: a real (or virtual) Robix Nexus,
//! through the client in [`crate::nexus::client`]. Real pods move in real
//! time and report their own configuration, so `--virtual-time` and
//! `--pod` are refused.

use crate::driver::options::RunOptions;
use crate::nexus::client::NexusRobot;
use crate::stop::Stop;
use crate::sync::Interrupt;

/// Checks a `nexus://` address and its options (a usage error otherwise,
/// before anything runs).
pub fn check_url(url: &str) -> Result<(), String> {
    crate::nexus::client::url::parse(url).map(|_| ())
}

/// The robot for `--target nexus://...`: connects to the Nexus
/// ([`Stop::Interrupted`] when Ctrl-C cut that short).
pub fn make(url: &str, opts: &RunOptions, interrupt: Interrupt) -> Result<NexusRobot, Stop> {
    if opts.virtual_time {
        return Err(Stop::Failed(
            "--virtual-time cannot be used with a Nexus target: a real pod moves in real time".into(),
        ));
    }
    if opts.pod.is_some() {
        return Err(Stop::Failed(
            "--pod describes the simulator's pod; a Nexus reports its pods' configuration itself".into(),
        ));
    }
    NexusRobot::connect(url, interrupt)
}
