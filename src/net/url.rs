//! Hub addresses: `HOST:PORT` is the embedded hub (`rsx hub`);
//! `mqtt://[USER[:PASS]@]HOST[:PORT][/PREFIX][?robots=A,B&hold=MS&timeout=MS&keepalive=S]` and
//! `mqtts://…` (TLS) are an MQTT broker. A password comes from the URL or
//! from `RSX_MQTT_PASSWORD`, and is never shown: [`MqttUrl::shown`] is
//! the address without it.
//!
//! Uses nothing else of rsx.

use std::net::ToSocketAddrs;
use std::time::Duration;

/// What an `mqtt://` address gets from an rsx built without the `mqtt`
/// feature (`cargo build --no-default-features`).
pub const WITHOUT_MQTT: &str = "this rsx was built without MQTT (cargo's default feature `mqtt`): \
     mqtt:// and mqtts:// addresses need a build with it";

/// The `--hub` flag's help.
#[cfg(feature = "mqtt")]
pub const HUB_HELP: &str = "Message hub address (HOST:PORT of `rsx hub`, or mqtt://… / mqtts://… for a broker), the default for `winsock()`";
#[cfg(not(feature = "mqtt"))]
pub const HUB_HELP: &str =
    "Message hub address (HOST:PORT of `rsx hub`; built without MQTT), the default for `winsock()`";

/// The help of `rsx scenario --hub`.
#[cfg(feature = "mqtt")]
pub const BROKER_HELP: &str =
    "Real time: talk through this MQTT broker (mqtt://…) instead of an embedded hub";
#[cfg(not(feature = "mqtt"))]
pub const BROKER_HELP: &str =
    "Real time: talk through an MQTT broker instead of an embedded hub (built without MQTT)";

/// The shortest and longest `?timeout=MS`: at least the 1 s heartbeat
/// and the 1 s shortest keepalive, at most what a keepalive can express.
pub const TIMEOUT_MIN_MS: u64 = 1500;
pub const TIMEOUT_MAX_MS: u64 = 65_535_000;

/// Where a robot's messages go.
#[derive(Clone, Debug, PartialEq)]
pub enum HubAddr {
    /// The embedded hub at `HOST:PORT`.
    Tcp(String),
    Mqtt(MqttUrl),
}

/// An MQTT broker and how to use it.
#[derive(Clone, PartialEq)]
pub struct MqttUrl {
    pub tls: bool,
    pub host: String,
    pub port: u16,
    pub user: Option<String>,
    pub password: Option<String>,
    /// Topic prefix (default `rsx`), without a trailing `/`.
    pub prefix: String,
    /// The robots to expect (`?robots=A1,A2`): published as the roster.
    pub robots: Vec<String>,
    /// How long a message waits for an expected robot (`?hold=MS`).
    pub hold: Option<Duration>,
    /// The robot's timeout (`?timeout=MS`): a broker that sends nothing
    /// at all for this long counts as gone, and the keepalive is derived
    /// from it so that the broker counts a silent robot gone within it.
    pub timeout: Option<Duration>,
    /// The MQTT keepalive (`?keepalive=S`, whole seconds), overriding the
    /// one derived from the timeout: the broker counts this robot gone
    /// after one and a half of it.
    pub keepalive: Option<Duration>,
}

impl std::fmt::Debug for MqttUrl {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // Never the password.
        f.write_str(&self.shown())
    }
}

impl MqttUrl {
    /// The address as it may be printed: no password.
    pub fn shown(&self) -> String {
        let scheme = if self.tls { "mqtts" } else { "mqtt" };
        let user = self.user.as_deref().map(|u| format!("{u}@")).unwrap_or_default();
        format!("{scheme}://{user}{}:{}/{}", self.host, self.port, self.prefix)
    }

    /// Whether the broker is on this machine.
    pub fn is_loopback(&self) -> bool {
        if self.host.eq_ignore_ascii_case("localhost") {
            return true;
        }
        match (self.host.as_str(), self.port).to_socket_addrs() {
            Ok(addrs) => {
                let addrs: Vec<_> = addrs.collect();
                !addrs.is_empty() && addrs.iter().all(|a| a.ip().is_loopback())
            }
            Err(_) => false,
        }
    }
}

fn percent_decode(s: &str) -> Result<String, String> {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while let Some(&b) = bytes.get(i) {
        if b == b'%' {
            let hex = s
                .get(i + 1..i + 3)
                .and_then(|h| u8::from_str_radix(h, 16).ok())
                .ok_or_else(|| "a `%` in the address must be followed by two hex digits".to_string())?;
            out.push(hex);
            i += 3;
        } else {
            out.push(b);
            i += 1;
        }
    }
    String::from_utf8(out).map_err(|_| "the address is not UTF-8 after %-decoding".to_string())
}

fn valid_prefix(p: &str) -> bool {
    !p.is_empty()
        && p.len() <= 200
        && p.split('/').all(|level| {
            !level.is_empty()
                && level
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-' || c == '.')
        })
}

/// Parses a hub address. `env_password` is `RSX_MQTT_PASSWORD` (passed in
/// so tests need not touch the environment).
pub fn parse(addr: &str, env_password: Option<String>) -> Result<HubAddr, String> {
    let (tls, rest) = if let Some(r) = addr.strip_prefix("mqtt://") {
        (false, r)
    } else if let Some(r) = addr.strip_prefix("mqtts://") {
        (true, r)
    } else if addr.contains("://") {
        let scheme = addr.split("://").next().unwrap_or("");
        return Err(format!(
            "unknown hub address scheme `{scheme}://`: use HOST:PORT (rsx hub), mqtt:// or mqtts://"
        ));
    } else {
        return Ok(HubAddr::Tcp(addr.to_string()));
    };
    let shown_scheme = if tls { "mqtts://" } else { "mqtt://" };
    let (rest, query) = match rest.split_once('?') {
        Some((r, q)) => (r, Some(q)),
        None => (rest, None),
    };
    let (authority, path) = match rest.split_once('/') {
        Some((a, p)) => (a, p.trim_end_matches('/')),
        None => (rest, ""),
    };
    let (userinfo, hostport) = match authority.rsplit_once('@') {
        Some((u, h)) => (Some(u), h),
        None => (None, authority),
    };
    let (user, password) = match userinfo {
        None => (None, None),
        Some(u) => match u.split_once(':') {
            Some((name, pass)) => (Some(percent_decode(name)?), Some(percent_decode(pass)?)),
            None => (Some(percent_decode(u)?), None),
        },
    };
    let password = password.or(env_password.filter(|p| !p.is_empty()));
    let default_port = if tls { 8883 } else { 1883 };
    let (host, port) = if let Some(h) = hostport.strip_prefix('[') {
        // [::1]:1883
        let (h, after) = h
            .split_once(']')
            .ok_or_else(|| format!("`{shown_scheme}{hostport}`: an IPv6 host ends with `]`"))?;
        let port = match after.strip_prefix(':') {
            Some(p) => p.parse().map_err(|_| format!("`{p}` is not a port"))?,
            None if after.is_empty() => default_port,
            None => return Err(format!("`{shown_scheme}{hostport}` is not HOST:PORT")),
        };
        (h.to_string(), port)
    } else {
        match hostport.rsplit_once(':') {
            Some((h, p)) => (
                h.to_string(),
                p.parse::<u16>()
                    .map_err(|_| format!("`{p}` is not a port (1 to 65535)"))?,
            ),
            None => (hostport.to_string(), default_port),
        }
    };
    if host.is_empty() {
        return Err(format!(
            "`{shown_scheme}…` needs a host: {shown_scheme}HOST[:PORT]"
        ));
    }
    if port == 0 {
        return Err("port 0 is not a broker's port".to_string());
    }
    let prefix = if path.is_empty() {
        "rsx".to_string()
    } else {
        path.to_string()
    };
    if !valid_prefix(&prefix) {
        return Err(format!(
            "`{prefix}` is not a topic prefix: levels of letters, digits, `_`, `-` or `.` separated by `/`"
        ));
    }
    let mut robots = Vec::new();
    let mut hold = None;
    let mut keepalive = None;
    let mut timeout = None;
    for pair in query.unwrap_or("").split('&').filter(|p| !p.is_empty()) {
        let (k, v) = pair.split_once('=').unwrap_or((pair, ""));
        match k {
            "robots" => {
                robots = v
                    .split(',')
                    .filter(|n| !n.is_empty())
                    .map(percent_decode)
                    .collect::<Result<_, _>>()?
            }
            "hold" => {
                let ms: u64 = v
                    .parse()
                    .map_err(|_| format!("`hold={v}`: the time a message waits is in ms"))?;
                hold = Some(Duration::from_millis(ms));
            }
            "keepalive" => {
                let secs: u64 = v
                    .parse()
                    .ok()
                    .filter(|s| (1..=65535).contains(s))
                    .ok_or_else(|| {
                        format!("`keepalive={v}`: the MQTT keepalive is 1 to 65535 whole seconds")
                    })?;
                keepalive = Some(Duration::from_secs(secs));
            }
            "timeout" => {
                let ms: u64 = v
                    .parse()
                    .ok()
                    .filter(|ms| (TIMEOUT_MIN_MS..=TIMEOUT_MAX_MS).contains(ms))
                    .ok_or_else(|| {
                        format!(
                            "`timeout={v}`: the robot's timeout is {TIMEOUT_MIN_MS} to {TIMEOUT_MAX_MS} ms"
                        )
                    })?;
                timeout = Some(Duration::from_millis(ms));
            }
            other => {
                return Err(format!(
                    "unknown option `{other}` in the hub address (robots, hold, timeout, keepalive)"
                ))
            }
        }
    }
    Ok(HubAddr::Mqtt(MqttUrl {
        tls,
        host,
        port,
        user,
        password,
        prefix,
        robots,
        hold,
        timeout,
        keepalive,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mqtt(s: &str) -> MqttUrl {
        match parse(s, None).unwrap() {
            HubAddr::Mqtt(u) => u,
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn plain_addresses_are_the_embedded_hub() {
        assert_eq!(
            parse("127.0.0.1:7070", None).unwrap(),
            HubAddr::Tcp("127.0.0.1:7070".into())
        );
        assert!(parse("http://x", None).is_err());
    }

    #[test]
    fn mqtt_urls() {
        let u = mqtt("mqtt://broker");
        assert_eq!(
            (u.host.as_str(), u.port, u.prefix.as_str(), u.tls),
            ("broker", 1883, "rsx", false)
        );
        let u = mqtt("mqtts://al%40lab:p%3Ass@broker.lab:9999/lab/fleet/?robots=A1,A2&hold=5000");
        assert_eq!(u.user.as_deref(), Some("al@lab"));
        assert_eq!(u.password.as_deref(), Some("p:ss"));
        assert_eq!((u.port, u.prefix.as_str(), u.tls), (9999, "lab/fleet", true));
        assert_eq!(u.robots, vec!["A1", "A2"]);
        assert_eq!(u.hold, Some(Duration::from_secs(5)));
        assert_eq!((u.timeout, u.keepalive), (None, None));
        let u = mqtt("mqtt://h?timeout=8000&keepalive=2");
        assert_eq!(u.timeout, Some(Duration::from_secs(8)));
        assert_eq!(u.keepalive, Some(Duration::from_secs(2)));
        assert_eq!(mqtt("mqtts://h").port, 8883);
        assert_eq!(mqtt("mqtt://[::1]:1884").host, "::1");
        assert!(mqtt("mqtt://localhost:1").is_loopback());
        assert!(!mqtt("mqtt://192.0.2.1").is_loopback());
    }

    #[test]
    fn the_password_is_never_shown() {
        let u = mqtt("mqtt://user:hunter2@h:1");
        assert!(!u.shown().contains("hunter2"));
        assert!(!format!("{u:?}").contains("hunter2"));
        let from_env = match parse("mqtt://user@h", Some("envpw".into())).unwrap() {
            HubAddr::Mqtt(u) => u,
            _ => unreachable!(),
        };
        assert_eq!(from_env.password.as_deref(), Some("envpw"));
    }

    #[test]
    fn bad_urls_are_explained() {
        for bad in [
            "mqtt://",
            "mqtt://h:x",
            "mqtt://h:0",
            "mqtt://h/a+b",
            "mqtt://h/a//b",
            "mqtt://h?x=1",
            "mqtt://h?hold=soon",
            "mqtt://h?timeout=1000",
            "mqtt://h?timeout=soon",
            "mqtt://h?keepalive=0",
            "mqtt://u:%zz@h",
        ] {
            assert!(parse(bad, None).is_err(), "{bad}");
        }
    }
}
