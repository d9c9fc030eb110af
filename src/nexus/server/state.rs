//! [`ServerState`]: what all connections of one server share — the rep
//! registry (names and the `repList` of `nHb`), the Usbor with its pods
//! and clients, and the device heartbeat task.

use std::collections::{BTreeMap, HashMap, HashSet};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use super::config::ServerConfig;
use super::device::pod_ident;
use super::peer::{broadcast, Clients};
use super::pod::PodCtl;
use crate::nexus::wire::server_msg::{self, Identity, ServerElem, UHb};
use crate::sync::lock;

/// Heartbeat intervals of the device (in 1/64 s; 255 = off).
#[derive(Clone, Copy, Debug)]
pub struct Intervals {
    pub phbi: i64,
    pub shbi: i64,
    pub uhbi: i64,
}

pub fn valid_interval(v: i64) -> bool {
    (5..=63).contains(&v) || v == 255
}

fn period(v: i64) -> Option<Duration> {
    (v != 255).then(|| Duration::from_micros(v.max(1) as u64 * 15_625))
}

pub struct Usbor {
    pub serial: String,
    pub identity: Identity,
    pub pods: Vec<Arc<PodCtl>>,
    pub clients: Clients,
    pub intervals: Mutex<Intervals>,
}

/// How many `nHb` rep lists of each nexus connection show a connection's
/// "Init Rep" after its `open`: the real Nexus lists it for one to two
/// heartbeats, for the connection itself and for every other nexus
/// connection (the Usbor connections' Init Reps too), then drops it.
const INIT_REP_LISTS: u8 = 2;
/// The longest an Init Rep stays after its `open`, whatever the viewers.
const INIT_REP_MAX: Duration = Duration::from_secs(30);

/// An Init Rep whose connection has opened: the lists still to show it.
struct Linger {
    /// Nexus connection -> how many of its lists are still to show it.
    views: HashMap<u64, u8>,
    until: Instant,
}

#[derive(Default)]
struct Registry {
    name_counts: HashMap<String, u64>,
    /// (connection, 0 = its Init Rep / 1 = the rep it became) -> name, and
    /// for an Init Rep that has been replaced, who is still to see it.
    reps: BTreeMap<(u64, u8), (String, Option<Linger>)>,
    /// The nexus connections (those that get `nHb`).
    viewers: HashSet<u64>,
    rep_mod: i64,
    next_conn: u64,
    open: usize,
}

pub struct ServerState {
    pub cfg: ServerConfig,
    pub start: Instant,
    pub usbor: Usbor,
    reg: Mutex<Registry>,
}

impl ServerState {
    pub fn new(cfg: ServerConfig) -> Arc<ServerState> {
        let start = Instant::now();
        let clients: Clients = Arc::default();
        let (mut out_port, mut adc_port) = (0, 0);
        let mut idents = Vec::new();
        let mut pods = Vec::new();
        for i in 1..=cfg.pods.max(1) as i64 {
            idents.push(pod_ident(i, &cfg.pod, &mut out_port, &mut adc_port));
            pods.push(Arc::new(PodCtl::new(
                i,
                cfg.pod.clone(),
                Arc::clone(&clients),
                start,
                cfg.time_scale,
                cfg.late_heartbeat,
            )));
        }
        let cfnm = if cfg.custom_pod {
            format!("Sim{}", cfg.pod.name).chars().take(12).collect()
        } else {
            "SimClassic".to_string()
        };
        let identity = Identity {
            name: cfg.serial.clone(),
            serial_num: cfg.serial.clone(),
            mver: "1.0.0".into(),
            cfnm,
            cfid: 1,
            pods: idents,
        };
        Arc::new(ServerState {
            usbor: Usbor {
                serial: cfg.serial.clone(),
                identity,
                pods,
                clients,
                intervals: Mutex::new(Intervals {
                    phbi: 20,
                    shbi: 20,
                    uhbi: 63,
                }),
            },
            cfg,
            start,
            reg: Mutex::new(Registry {
                rep_mod: 1,
                ..Registry::default()
            }),
        })
    }

    /// The scripters and the heartbeat task.
    pub fn start_tasks(self: &Arc<Self>) {
        for p in &self.usbor.pods {
            tokio::spawn(Arc::clone(p).scripter());
        }
        tokio::spawn(heartbeats(Arc::clone(self)));
    }

    /// Whether the Usbor is listed yet (see [`ServerConfig::usbor_delay`]).
    pub fn usbor_listed(&self) -> bool {
        self.start.elapsed() >= self.cfg.usbor_delay
    }

    /// Device time (`ubt`, 10 ms ticks, wrapping at 65536).
    pub fn ubt(&self) -> i64 {
        ((self.start.elapsed().as_millis() / 10) % 65536) as i64
    }

    /// A new connection from `host`; `None` when too many are open.
    pub fn connect(&self, host: &str) -> Option<u64> {
        let mut r = lock(&self.reg);
        if r.open >= self.cfg.max_conns {
            return None;
        }
        r.open += 1;
        r.next_conn += 1;
        let id = r.next_conn;
        r.reps.insert((id, 0), (format!("Init Rep for {host}"), None));
        r.rep_mod += 1;
        Some(id)
    }

    pub fn disconnect(&self, conn: u64) {
        let mut r = lock(&self.reg);
        r.open = r.open.saturating_sub(1);
        let before = r.reps.len();
        r.reps.retain(|(c, _), _| *c != conn);
        if r.reps.len() != before {
            r.rep_mod += 1;
        }
        r.viewers.remove(&conn);
        for (_, linger) in r.reps.values_mut() {
            if let Some(l) = linger {
                l.views.remove(&conn);
            }
        }
    }

    /// `myName-k`, k counting per name over the server's life.
    pub fn rep_name(&self, my_name: &str) -> String {
        let mut r = lock(&self.reg);
        let k = r.name_counts.entry(my_name.to_string()).or_insert(0);
        let name = format!("{my_name}-{k}");
        *k += 1;
        name
    }

    /// Connection `conn` opened as the rep `desc` (a nexus connection when
    /// `nexus`): its Init Rep stays for the next lists of every nexus
    /// connection ([`INIT_REP_LISTS`]).
    pub fn set_rep(&self, conn: u64, desc: String, nexus: bool) {
        let mut r = lock(&self.reg);
        if nexus {
            r.viewers.insert(conn);
        }
        let views: HashMap<u64, u8> = r.viewers.iter().map(|v| (*v, INIT_REP_LISTS)).collect();
        if let Some((_, linger)) = r.reps.get_mut(&(conn, 0)) {
            linger.get_or_insert(Linger {
                views,
                until: Instant::now() + INIT_REP_MAX,
            });
        }
        r.reps.insert((conn, 1), (desc, None));
        r.rep_mod += 1;
    }

    /// The rep list nexus connection `viewer` shows next, and the list's
    /// modification counter. An Init Rep every viewer has shown often
    /// enough leaves the list after this one.
    pub fn reps(&self, viewer: u64) -> (i64, Vec<String>) {
        let mut r = lock(&self.reg);
        let list = (r.rep_mod, r.reps.values().map(|(n, _)| n.clone()).collect());
        let now = Instant::now();
        for (_, linger) in r.reps.values_mut() {
            if let Some(l) = linger {
                if let Some(n) = l.views.get_mut(&viewer) {
                    *n = n.saturating_sub(1);
                }
                l.views.retain(|_, n| *n > 0);
            }
        }
        let before = r.reps.len();
        r.reps.retain(|_, (_, linger)| {
            linger
                .as_ref()
                .is_none_or(|l| !l.views.is_empty() && now < l.until)
        });
        if r.reps.len() != before {
            r.rep_mod += 1;
        }
        list
    }

    pub fn uhb(&self) -> String {
        let iv = *lock(&self.usbor.intervals);
        server_msg::one(ServerElem::UHb(UHb {
            phbi: Some(iv.phbi),
            shbi: Some(iv.shbi),
            uhbi: Some(iv.uhbi),
            ubt: Some(self.ubt()),
        }))
    }

    /// A Usbor client has gone; the last one leaving stops every pod.
    pub fn remove_usbor_client(&self, conn: u64) {
        let last = {
            let mut c = lock(&self.usbor.clients);
            c.retain(|p| p.conn != conn);
            c.is_empty()
        };
        for p in &self.usbor.pods {
            p.remove_client(conn);
            if last {
                p.stop_all("Usbor");
            }
        }
    }
}

/// Periodic device heartbeats: `pHb` with what changed, `uHb`. The
/// simulated sensors always read 0, so `sHb` only answers `rfPd`.
async fn heartbeats(server: Arc<ServerState>) {
    let mut tick = tokio::time::interval(Duration::from_millis(50));
    tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
    let (mut last_p, mut last_u) = (Instant::now(), Instant::now());
    loop {
        tick.tick().await;
        if lock(&server.usbor.clients).is_empty() {
            continue;
        }
        let iv = *lock(&server.usbor.intervals);
        let now = Instant::now();
        if period(iv.phbi).is_some_and(|p| now.duration_since(last_p) >= p) {
            last_p = now;
            for p in &server.usbor.pods {
                p.heartbeat(server.ubt());
            }
        }
        if period(iv.uhbi).is_some_and(|p| now.duration_since(last_u) >= p) {
            last_u = now;
            broadcast(&server.usbor.clients, &server.uhb());
        }
    }
}
