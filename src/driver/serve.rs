//! The servers' front doors: `rsx hub` (the message hub robots connect
//! to, [`crate::net::hub`]) and `rsx nexus` (a virtual Robix Nexus,
//! [`crate::nexus::server`]): checking what they were asked for, serving,
//! and the exit code.

use super::exit::{EXIT_ERROR, EXIT_OK, EXIT_USAGE};
use crate::net::hub;
use crate::nexus::server;

/// The hub's token (`--token`, the first line of `--token-file`, or
/// `$RSX_HUB_TOKEN`), the robots it expects and their own secrets (from
/// `--robots NAME:SECRET` and `--credentials FILE`, lines `NAME:SECRET`;
/// `#` starts a comment).
#[allow(clippy::type_complexity)]
pub fn hub_identity(
    token: Option<String>,
    token_file: Option<&std::path::Path>,
    credentials: Option<&std::path::Path>,
    robots: &[String],
) -> Result<
    (
        Option<String>,
        Vec<String>,
        std::collections::HashMap<String, String>,
    ),
    String,
> {
    let read = |p: &std::path::Path| {
        std::fs::read_to_string(p).map_err(|e| format!("cannot read {}: {e}", p.display()))
    };
    let token = match (token, token_file) {
        (Some(t), _) => Some(t),
        (None, Some(f)) => Some(read(f)?.lines().next().unwrap_or("").trim().to_string()),
        (None, None) => std::env::var("RSX_HUB_TOKEN").ok().filter(|t| !t.is_empty()),
    };
    let mut entries: Vec<(String, String)> = Vec::new();
    if let Some(f) = credentials {
        for (n, line) in read(f)?.lines().enumerate() {
            let line = line.split('#').next().unwrap_or("").trim();
            if line.is_empty() {
                continue;
            }
            entries.push((line.to_string(), format!("{}:{}", f.display(), n + 1)));
        }
    }
    entries.extend(robots.iter().map(|r| (r.clone(), "--robots".to_string())));
    let mut declared = Vec::new();
    let mut secrets = std::collections::HashMap::new();
    for (entry, at) in entries {
        let (name, secret) = match entry.split_once(':') {
            Some((n, s)) => (n.trim().to_string(), Some(s.trim().to_string())),
            None => (entry.trim().to_string(), None),
        };
        if let Some(secret) = secret {
            if secret.chars().count() < hub::MIN_TOKEN {
                return Err(format!(
                    "{at}: the secret of {name} has {} characters; give one of at least {}",
                    secret.chars().count(),
                    hub::MIN_TOKEN
                ));
            }
            secrets.insert(name.clone(), secret);
        }
        if !declared.contains(&name) {
            declared.push(name);
        }
    }
    Ok((token, declared, secrets))
}

/// `rsx hub`: serves until killed. Returns an exit code.
pub fn run_hub(listen: &str, config: hub::HubConfig) -> i32 {
    let addr = match hub::parse_listen(listen) {
        Ok(a) => a,
        Err(e) => {
            eprintln!("error: {e}");
            return EXIT_USAGE;
        }
    };
    if let Err(e) = hub::check_listen(&addr, &config.token) {
        eprintln!("error: {e}");
        return EXIT_USAGE;
    }
    let rt = match tokio::runtime::Builder::new_current_thread().enable_all().build() {
        Ok(rt) => rt,
        Err(e) => {
            eprintln!("error: cannot start the hub: {e}");
            return EXIT_ERROR;
        }
    };
    rt.block_on(async move {
        match tokio::net::TcpListener::bind(addr).await {
            Ok(listener) => {
                let shown = listener.local_addr().map(|a| a.to_string()).unwrap_or_default();
                eprintln!("hub: listening on {shown}");
                if !config.declared.is_empty() {
                    eprintln!(
                        "hub: expecting {} (messages wait up to {} s for them)",
                        config.declared.join(", "),
                        config.hold.as_secs_f64()
                    );
                }
                hub::serve(listener, config).await;
                EXIT_OK
            }
            Err(e) => {
                eprintln!("error: cannot listen on {addr}: {e}");
                EXIT_ERROR
            }
        }
    })
}

/// What `rsx nexus` was asked for on the command line.
#[derive(Clone, Debug, Default)]
pub struct NexusOptions {
    pub listen: String,
    pub pod: Option<std::path::PathBuf>,
    pub pods: usize,
    pub serial: String,
    pub log: bool,
    pub late_heartbeat_ms: Option<u64>,
    pub usbor_delay_ms: u64,
}

/// `rsx nexus`: builds the configuration, runs the server; exit code.
pub fn run_nexus(o: NexusOptions) -> i32 {
    let config = match &o.pod {
        Some(p) => match crate::robot::config::load_pod(p) {
            Ok(c) => c,
            Err(e) => {
                eprintln!("error: {e}");
                return EXIT_USAGE;
            }
        },
        None => crate::robot::pod::PodConfig::classic(),
    };
    if o.serial.is_empty() || o.serial.chars().any(|c| c == '"' || c.is_control()) {
        eprintln!("error: the serial number must be plain text");
        return EXIT_USAGE;
    }
    let cfg = server::ServerConfig {
        listen: o.listen,
        custom_pod: o.pod.is_some(),
        pod: config,
        pods: o.pods,
        serial: o.serial,
        log_wire: o.log,
        log_events: true,
        late_heartbeat: o.late_heartbeat_ms.map(std::time::Duration::from_millis),
        usbor_delay: std::time::Duration::from_millis(o.usbor_delay_ms),
        ..server::ServerConfig::default()
    };
    match server::serve(cfg) {
        Ok(()) => EXIT_OK,
        Err(e) => {
            eprintln!("error: {e}");
            EXIT_ERROR
        }
    }
}
