//! `nexus://HOST:PORT[?usbor=SERIAL&pod=N&name=NAME&timeout=SECS]`: where a
//! Nexus is and what to drive on it.

use std::time::Duration;

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct NexusUrl {
    /// `HOST:PORT` (the port defaults to 4575).
    pub addr: String,
    /// The Usbor's serial; `None` = the first one the Nexus lists.
    pub usbor: Option<String>,
    /// Pod number, 1-based.
    pub pod: i64,
    /// `myName` in the handshake.
    pub name: String,
    /// How long to wait for a reply before giving up (Nexway: 60 s).
    pub timeout: Duration,
}

/// Reads a target URL; the error is a message for the user.
pub fn parse(url: &str) -> Result<NexusUrl, String> {
    let rest = url
        .strip_prefix("nexus://")
        .ok_or_else(|| format!("`{url}` is not a nexus:// address"))?;
    let (hostport, query) = match rest.split_once('?') {
        Some((h, q)) => (h, Some(q)),
        None => (rest, None),
    };
    let hostport = hostport.trim_end_matches('/');
    if hostport.is_empty() {
        return Err(format!("`{url}` has no host: use nexus://HOST:PORT"));
    }
    let has_port = if let Some(v6) = hostport.strip_prefix('[') {
        v6.contains("]:")
    } else {
        hostport.contains(':')
    };
    let addr = if has_port {
        let port = hostport.rsplit(':').next().unwrap_or("");
        if port.parse::<u16>().is_err() {
            return Err(format!("`{url}`: `{port}` is not a port number"));
        }
        hostport.to_string()
    } else {
        format!("{hostport}:{}", crate::nexus::DEFAULT_PORT)
    };
    let mut u = NexusUrl {
        addr,
        usbor: None,
        pod: 1,
        name: "rsx".to_string(),
        timeout: Duration::from_secs(60),
    };
    for pair in query.unwrap_or("").split('&').filter(|p| !p.is_empty()) {
        let (k, v) = pair.split_once('=').unwrap_or((pair, ""));
        match k {
            "usbor" if !v.is_empty() => u.usbor = Some(v.to_string()),
            "pod" => {
                u.pod = v
                    .parse()
                    .ok()
                    .filter(|p| (1..=255).contains(p))
                    .ok_or_else(|| format!("`{url}`: pod must be a number 1..255, not `{v}`"))?
            }
            "name" if !v.is_empty() && !v.contains('"') => u.name = v.to_string(),
            "timeout" => {
                let s: f64 = v
                    .parse()
                    .ok()
                    .filter(|s: &f64| *s > 0.0 && *s <= 3600.0)
                    .ok_or_else(|| format!("`{url}`: timeout must be seconds (0..3600], not `{v}`"))?;
                u.timeout = Duration::from_secs_f64(s);
            }
            _ => {
                return Err(format!(
                    "`{url}`: unknown or empty setting `{pair}` (known: usbor=SERIAL, pod=N, name=NAME, timeout=SECS)"
                ))
            }
        }
    }
    Ok(u)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn urls() {
        let u = parse("nexus://localhost").unwrap();
        assert_eq!((u.addr.as_str(), u.pod, u.usbor), ("localhost:4575", 1, None));
        let u = parse("nexus://127.0.0.1:9000?usbor=ABC&pod=3&timeout=0.5").unwrap();
        assert_eq!(
            (u.addr.as_str(), u.pod, u.usbor.as_deref()),
            ("127.0.0.1:9000", 3, Some("ABC"))
        );
        assert_eq!(u.timeout, Duration::from_millis(500));
        assert_eq!(parse("nexus://[::1]:5").unwrap().addr, "[::1]:5");
        assert_eq!(parse("nexus://[::1]").unwrap().addr, "[::1]:4575");
        assert!(parse("nexus://h:x").is_err());
        assert!(parse("nexus://h?pod=0").is_err());
        assert!(parse("nexus://h?color=red").is_err());
        assert!(parse("nexus://").is_err());
    }
}
