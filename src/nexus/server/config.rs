//! [`ServerConfig`]: how a server is set up (the flags of `rsx nexus`).
//!
//! Uses the robot model's pod configuration only.

use crate::robot::pod::PodConfig;

/// How a server is set up.
#[derive(Clone, Debug)]
pub struct ServerConfig {
    /// Address to listen on (loopback by default).
    pub listen: String,
    /// The configuration of every pod.
    pub pod: PodConfig,
    /// Whether `pod` came from a file (the config name `idUb` reports).
    pub custom_pod: bool,
    /// How many pods the Usbor has.
    pub pods: usize,
    /// The Usbor's serial number (its name).
    pub serial: String,
    /// Robot time runs this many times faster than real time (tests).
    pub time_scale: f64,
    /// Print every message in and out (stderr).
    pub log_wire: bool,
    /// Print connection events (stderr).
    pub log_events: bool,
    /// Most connections served at once.
    pub max_conns: usize,
    /// Send the property heartbeat that reports a finished motion this long
    /// after `podCmdFinish`, as a real Nexus does (its Usbor reports the
    /// positions after the Nexus has announced the finish); `None`: before.
    pub late_heartbeat: Option<std::time::Duration>,
    /// List the Usbor only this long after the port opens (a real Nexus
    /// finds its Usbor 1–2 s after it starts listening).
    pub usbor_delay: std::time::Duration,
}

impl Default for ServerConfig {
    fn default() -> Self {
        ServerConfig {
            listen: format!("127.0.0.1:{}", crate::nexus::DEFAULT_PORT),
            pod: PodConfig::classic(),
            custom_pod: false,
            pods: 4,
            serial: "SIM00000001".to_string(),
            time_scale: 1.0,
            log_wire: false,
            log_events: false,
            max_conns: 64,
            late_heartbeat: None,
            usbor_delay: std::time::Duration::ZERO,
        }
    }
}
