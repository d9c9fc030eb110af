//! [`MqttLink`]: a robot's connection to an MQTT broker (Mosquitto or any
//! MQTT 3.1.1 broker), with the same meaning as the embedded hub. The
//! topics, under a prefix (default `rsx`; `docs/messaging-mqtt.md` is the
//! reference for other clients):
//!
//! | topic | what | QoS, retained |
//! |---|---|---|
//! | `P/inbox/NAME` | messages to robot NAME | 1 (position reports 0) |
//! | `P/all` | broadcasts (receivers skip their own) but position reports | 1 |
//! | `P/position/NAME` | NAME's broadcast position reports, read by robots once they wait for messages | 0 |
//! | `P/presence/NAME` | `{robot, online, session, tasks, reason}`; the last will says `online: false` | 1, retained |
//! | `P/beat/NAME` | a heartbeat every second `{robot, session}` | 0 |
//! | `P/roster` | the robots to expect `{robots: [...], hold_ms}` | 1, retained |
//!
//! A message's payload is the JSON map `{from, to, kind, data, time}` (plus
//! an optional `id`, which receivers use to drop a duplicate after a
//! reconnect). A name is refused when its presence says online and that
//! robot's heartbeats still come. A message to a robot that is not online
//! waits in the sender for up to the roster's hold time when the robot is
//! on the roster (brokers only keep messages for sessions they know);
//! otherwise it is an error at once.
//!
//! The session is persistent (clean session off, one client id per run):
//! with a broker that keeps its state (Mosquitto `persistence true`), a
//! restart loses no QoS 1 message, and the link reconnects by itself with
//! a growing delay.
//!
//! Both ends follow the robot's timeout ([`TIMEOUT`], `?timeout=MS`): the
//! keepalive is derived from it ([`keepalive_for`]), and a broker that
//! sends nothing at all for that long counts as gone (any packet counts,
//! not only a ping's answer, which under load queues behind messages).
//!
//! Uses `net::hub` (its silence rule), `net::inbox`, `net::link`, `net::mqtt_payload` (the payloads), `net::url`,
//! `net::wire`; rumqttc.

use std::collections::{HashMap, HashSet, VecDeque};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::task::Poll;
use std::time::{Duration, Instant};

use rumqttc::{
    AsyncClient, ConnectReturnCode, ConnectionError, Event, EventLoop, LastWill, MqttOptions, Outgoing,
    Packet, QoS, SubscribeFilter, TlsConfiguration, Transport,
};

use crate::net::client::{BACKOFF_MAX, BACKOFF_MIN, HEARTBEAT};
use crate::net::halt::HaltSignal;
use crate::net::inbox::{self, Inbox, Stats};
use crate::net::link::{LastError, Link, LinkError, Received, Tasks};
use crate::net::mqtt_payload::{
    beat_session, decode_presence, decode_roster, encode_beat, encode_message, encode_presence, encode_roster,
};
pub use crate::net::mqtt_payload::{decode_message, Presence, Roster};
use crate::net::route;
use crate::net::tasks::{Busy, TaskBoard};
use crate::net::url::MqttUrl;
use crate::net::wire::{Message, MAX_FRAME};

const CONNECT_TIMEOUT: Duration = Duration::from_secs(5);
/// A step of joining whose answer has not come in [`CONNECT_TIMEOUT`]
/// waits on while the broker is heard, up to this many times as long.
const JOIN_PATIENCE: u32 = 6;
/// A publish the client cannot hand on within this long fails.
const WRITE_TIMEOUT: Duration = Duration::from_secs(2);
/// How long a taken-looking name waits for its owner's heartbeat.
const NAME_CHECK: Duration = Duration::from_millis(2500);
/// Bytes of messages that may wait in the sender for robots not online.
const HOLD_BYTES: usize = 1024 * 1024;
/// The robot's timeout unless the address says (`?timeout=MS`): the
/// hub's silence rule. A robot silent this long counts as gone to the
/// others (the broker's keepalive is derived from it), and a broker that
/// sends nothing at all for this long counts as gone to the robot.
pub const TIMEOUT: Duration = crate::net::hub::DEFAULT_SILENCE;

/// The keepalive of a robot whose timeout is `timeout`: the broker counts
/// a robot gone after one and a half keepalives without a packet from it,
/// so this is the longest whole number of seconds (MQTT's unit) for which
/// that stays within the timeout, at least 1 s. The robot sends a packet
/// at least every second anyway (its heartbeat), so a long keepalive
/// costs nothing while it lives.
pub fn keepalive_for(timeout: Duration) -> Duration {
    let secs = (timeout.as_millis() * 2 / 3 / 1000).clamp(1, 65_535);
    Duration::from_secs(secs as u64)
}

/// The keepalive and the timeout of a broker address.
pub fn timing(url: &MqttUrl) -> (Duration, Duration) {
    let timeout = url.timeout.unwrap_or(TIMEOUT);
    (url.keepalive.unwrap_or_else(|| keepalive_for(timeout)), timeout)
}

/// The largest packet the client takes: a message payload at its limit
/// plus room for the topic and header. A bigger one is read once (up to
/// [`POISON_MAX`]), dropped, counted and acknowledged, so that the broker
/// does not deliver it again and again.
const INCOMING_MAX: usize = MAX_FRAME + 1024;
/// The largest packet read just to drop it; the broker's own
/// `max_packet_size` keeps bigger ones away (docs/messaging-mqtt.md).
const POISON_MAX: usize = 16 * 1024 * 1024;

use crate::sync::{lock, Wake};

/// The topics of one prefix.
#[derive(Clone, Debug)]
pub struct Topics {
    pub prefix: String,
}

impl Topics {
    pub fn inbox(&self, name: &str) -> String {
        format!("{}/inbox/{name}", self.prefix)
    }
    pub fn all(&self) -> String {
        format!("{}/all", self.prefix)
    }
    /// Where `name` broadcasts its position reports (`+`: everyone's).
    pub fn position(&self, name: &str) -> String {
        format!("{}/position/{name}", self.prefix)
    }
    pub fn presence(&self, name: &str) -> String {
        format!("{}/presence/{name}", self.prefix)
    }
    pub fn beat(&self, name: &str) -> String {
        format!("{}/beat/{name}", self.prefix)
    }
    pub fn roster(&self) -> String {
        format!("{}/roster", self.prefix)
    }
    fn sync(&self, session: &str) -> String {
        format!("{}/sync/{session}", self.prefix)
    }
}

/// The QoS a message travels with: position reports are periodic and the
/// next one replaces a lost one.
pub fn qos_of(kind: &str) -> QoS {
    if kind == "position" {
        QoS::AtMostOnce
    } else {
        QoS::AtLeastOnce
    }
}

/// Ids seen lately, to drop a message delivered twice (QoS 1 is at least
/// once).
#[derive(Default)]
struct Seen {
    set: HashSet<String>,
    order: VecDeque<String>,
}

impl Seen {
    /// True the first time an id is seen.
    fn first(&mut self, id: &str) -> bool {
        if self.set.contains(id) {
            return false;
        }
        self.set.insert(id.to_string());
        self.order.push_back(id.to_string());
        if self.order.len() > 4096 {
            if let Some(old) = self.order.pop_front() {
                self.set.remove(&old);
            }
        }
        true
    }
}

struct HeldOut {
    since: Instant,
    to: String,
    kind: String,
    qos: QoS,
    payload: Vec<u8>,
}

/// How far the first connection got.
#[derive(Default)]
struct Handshake {
    connack: bool,
    refused: Option<String>,
    synced: bool,
    /// A heartbeat for this robot's name from another session.
    other_beat: bool,
    /// Unsubscriptions the broker confirmed (when closing).
    unsubacks: usize,
    /// Subscriptions the broker answered.
    subacks: usize,
    /// This session's own presence came back from the broker (it took it).
    own_presence: bool,
}

struct Shared {
    name: String,
    session: String,
    topics: Topics,
    url: MqttUrl,
    inbox: Inbox,
    up: AtomicBool,
    closing: AtomicBool,
    /// Set once this robot's name is its own (after the first handshake).
    joined: AtomicBool,
    presence: Mutex<HashMap<String, Presence>>,
    roster: Mutex<Roster>,
    held: Mutex<VecDeque<HeldOut>>,
    last_error: Mutex<Option<LastError>>,
    offered: Mutex<Tasks>,
    seen: Mutex<Seen>,
    hs: Mutex<Handshake>,
    hs_changed: Condvar,
    seq: AtomicU64,
    board: TaskBoard,
    /// Ctrl-C or a halt: waits end.
    halt: HaltSignal,
    reconnects: AtomicU64,
    /// Retained messages on message topics, ignored.
    retained: AtomicU64,
    /// Set the first time the program waits for a message: from then on
    /// the robot subscribes to the others' position reports (before,
    /// nobody would take them).
    reads: AtomicBool,
    /// When the broker last delivered a message, ms after `born` (a join
    /// step waits while a busy broker delivers others).
    born: Instant,
    heard: AtomicU64,
}

/// A raise of the program's interrupt ends a wait for the handshake at
/// once (the wait is one sleep to its deadline).
impl Wake for Shared {
    fn wake(&self) {
        // Under the lock: a wait between its look at the flag and its
        // sleep is not missed.
        drop(lock(&self.hs));
        self.hs_changed.notify_all();
    }
}

impl Shared {
    fn set_error(&self, e: LastError) {
        *lock(&self.last_error) = Some(e);
    }

    fn no_connection(&self) -> LinkError {
        LinkError::down(lock(&self.last_error).as_ref())
    }

    fn presence_payload(&self, online: bool, reason: Option<&str>) -> Vec<u8> {
        encode_presence(&Presence {
            robot: self.name.clone(),
            online,
            session: self.session.clone(),
            tasks: if online {
                lock(&self.offered).clone()
            } else {
                Tasks::new()
            },
            reason: reason.map(str::to_string),
        })
    }

    fn hold_time(&self) -> Duration {
        self.url
            .hold
            .or_else(|| lock(&self.roster).hold_ms.map(Duration::from_millis))
            .unwrap_or(crate::net::hub::DEFAULT_HOLD)
    }

    fn online(&self, robot: &str) -> bool {
        lock(&self.presence).get(robot).is_some_and(|p| p.online)
    }

    fn declared(&self, robot: &str) -> bool {
        self.url.robots.iter().any(|r| r == robot) || lock(&self.roster).robots.iter().any(|r| r == robot)
    }
}

/// Hands a publish to the client, waiting a little while its queue is
/// full; the wait ends at once when `stop` is set (Ctrl-C, a halt).
fn publish(
    client: &AsyncClient,
    topic: String,
    qos: QoS,
    retain: bool,
    payload: Vec<u8>,
    stop: &HaltSignal,
) -> Result<(), LinkError> {
    let deadline = Instant::now() + WRITE_TIMEOUT;
    let mut payload = payload;
    loop {
        match client.try_publish(topic.clone(), qos, retain, payload) {
            Ok(()) => return Ok(()),
            Err(rumqttc::ClientError::TryRequest(rumqttc::Request::Publish(_))) if stop.stopping() => {
                return Err(LinkError::Interrupted)
            }
            Err(rumqttc::ClientError::TryRequest(rumqttc::Request::Publish(p)))
                if Instant::now() < deadline =>
            {
                payload = p.payload.to_vec();
                std::thread::sleep(Duration::from_millis(2));
            }
            Err(_) => {
                return Err(LinkError::NoConnection(Some(format!(
                    "the broker does not take messages (nothing went out for {} s)",
                    WRITE_TIMEOUT.as_secs()
                ))))
            }
        }
    }
}

fn refused_reason(code: ConnectReturnCode) -> String {
    match code {
        ConnectReturnCode::BadUserNamePassword => "wrong user name or password".into(),
        // Mosquitto answers a wrong password with this code.
        ConnectReturnCode::NotAuthorized => {
            "not authorized (wrong user name or password, or no access)".into()
        }
        ConnectReturnCode::BadClientId => "the broker refused the client id".into(),
        ConnectReturnCode::ServiceUnavailable => "the broker is unavailable".into(),
        ConnectReturnCode::RefusedProtocolVersion => "the broker does not speak MQTT 3.1.1".into(),
        ConnectReturnCode::Success => "refused".into(),
    }
}

fn describe(e: &ConnectionError) -> String {
    match e {
        ConnectionError::ConnectionRefused(code) => {
            format!("the broker refused the connection: {}", refused_reason(*code))
        }
        ConnectionError::MqttState(rumqttc::StateError::AwaitPingResp) => {
            "the broker is silent (no answer to a ping)".to_string()
        }
        ConnectionError::MqttState(rumqttc::StateError::Io(e)) | ConnectionError::Io(e) => match e.kind() {
            std::io::ErrorKind::ConnectionRefused => "nothing listens there (connection refused)".to_string(),
            std::io::ErrorKind::UnexpectedEof
            | std::io::ErrorKind::ConnectionReset
            | std::io::ErrorKind::BrokenPipe => "the broker closed the connection".to_string(),
            std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut => {
                "the broker does not answer".to_string()
            }
            _ => e.to_string(),
        },
        ConnectionError::NetworkTimeout => "the broker does not answer".to_string(),
        ConnectionError::FlushTimeout => "the broker does not take data".to_string(),
        ConnectionError::Tls(e) => format!("TLS: {e}"),
        other => other.to_string(),
    }
}

fn tls_config() -> Result<TlsConfiguration, String> {
    let mut roots = rustls::RootCertStore::empty();
    match std::env::var_os("RSX_MQTT_CA") {
        Some(path) => {
            let pem = std::fs::read(&path).map_err(|e| {
                format!(
                    "cannot read RSX_MQTT_CA {}: {e}",
                    std::path::Path::new(&path).display()
                )
            })?;
            for cert in rustls_pemfile::certs(&mut &pem[..]) {
                let cert = cert.map_err(|e| format!("RSX_MQTT_CA: not a PEM certificate: {e}"))?;
                roots
                    .add(cert)
                    .map_err(|e| format!("RSX_MQTT_CA: unusable certificate: {e}"))?;
            }
        }
        None => {
            for cert in rustls_native_certs::load_native_certs().certs {
                let _ = roots.add(cert);
            }
        }
    }
    if roots.is_empty() {
        return Err("no CA certificates to check the broker with (set RSX_MQTT_CA to a PEM file)".into());
    }
    // ring, not aws-lc-rs: it builds quickly with no C toolchain beyond
    // cc; it lacks only the post-quantum key exchange, which rustls marks
    // by deprecating this function.
    #[allow(deprecated)]
    let provider = Arc::new(rustls::crypto::ring::default_provider());
    let config = rustls::ClientConfig::builder_with_provider(provider)
        .with_safe_default_protocol_versions()
        .map_err(|e| format!("TLS: {e}"))?
        .with_root_certificates(roots)
        .with_no_client_auth();
    Ok(TlsConfiguration::Rustls(Arc::new(config)))
}

fn session_id() -> String {
    use std::hash::{BuildHasher, Hasher};
    // A random-enough id: the std hasher's per-process random keys, the
    // clock and the process id.
    let mut h = std::collections::hash_map::RandomState::new().build_hasher();
    h.write_u128(
        std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_nanos())
            .unwrap_or(0),
    );
    h.write_u32(std::process::id());
    format!("{:016x}", h.finish())
}

/// The MQTT client options of one robot (or observer).
fn options(url: &MqttUrl, client_id: String, will: Option<LastWill>) -> Result<MqttOptions, String> {
    let mut o = MqttOptions::new(client_id, url.host.clone(), url.port);
    o.set_keep_alive(timing(url).0);
    o.set_clean_session(false);
    o.set_max_packet_size(INCOMING_MAX, INCOMING_MAX);
    o.set_inflight(100);
    if let Some(user) = &url.user {
        o.set_credentials(user.clone(), url.password.clone().unwrap_or_default());
    }
    if let Some(w) = will {
        o.set_last_will(w);
    }
    if url.tls {
        o.set_transport(Transport::tls_with_config(tls_config()?));
    }
    Ok(o)
}

fn network(eventloop: &mut EventLoop) {
    let mut n = rumqttc::NetworkOptions::new();
    n.set_tcp_nodelay(true);
    n.set_connection_timeout(3);
    eventloop.set_network_options(n);
}

/// Prints the warning for a broker beyond this machine without TLS.
fn warn_plain(url: &MqttUrl) {
    if !url.tls && !url.is_loopback() {
        eprintln!(
            "warning: the broker {} is not on this machine and mqtt:// is not encrypted (names, messages and the password travel in clear): use mqtts://",
            url.shown()
        );
    }
}

pub struct MqttLink {
    shared: Arc<Shared>,
    client: AsyncClient,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl MqttLink {
    /// Connects to the broker and joins as `name`.
    /// [`LinkError::Interrupted`] when the run's interrupt flag (Ctrl-C, a
    /// halt) ended the wait for the broker.
    pub fn connect(url: &MqttUrl, name: &str, halt: HaltSignal) -> Result<MqttLink, LinkError> {
        warn_plain(url);
        let session = session_id();
        let topics = Topics {
            prefix: url.prefix.clone(),
        };
        let shared = Arc::new(Shared {
            name: name.to_string(),
            session: session.clone(),
            topics: topics.clone(),
            url: url.clone(),
            inbox: Inbox::new(inbox::DEFAULT_LIMIT, halt.clone()),
            up: AtomicBool::new(false),
            closing: AtomicBool::new(false),
            joined: AtomicBool::new(false),
            presence: Mutex::default(),
            roster: Mutex::new(Roster {
                robots: url.robots.clone(),
                hold_ms: url.hold.map(|d| d.as_millis() as u64),
            }),
            held: Mutex::default(),
            last_error: Mutex::new(None),
            offered: Mutex::default(),
            seen: Mutex::default(),
            hs: Mutex::default(),
            hs_changed: Condvar::new(),
            seq: AtomicU64::new(0),
            board: TaskBoard::default(),
            halt,
            reconnects: AtomicU64::new(0),
            retained: AtomicU64::new(0),
            reads: AtomicBool::new(false),
            born: Instant::now(),
            heard: AtomicU64::new(0),
        });
        let waker: Arc<dyn Wake> = shared.clone();
        shared.halt.flag().on_raise(Arc::downgrade(&waker));
        let will = LastWill::new(
            topics.presence(name),
            shared.presence_payload(false, Some("connection lost")),
            QoS::AtLeastOnce,
            true,
        );
        let opts = options(url, format!("rsx-{name}-{session}"), Some(will))?;
        let (client, mut eventloop) = AsyncClient::new(opts, 1024);
        network(&mut eventloop);
        let thread = {
            let shared = shared.clone();
            let client = client.clone();
            std::thread::Builder::new()
                .name("rsx-mqtt".into())
                .spawn(move || event_thread(shared, client, eventloop))
                .map_err(|e| e.to_string())?
        };
        let mut link = MqttLink {
            shared,
            client,
            thread: Some(thread),
        };
        if let Err(e) = link.join() {
            link.close();
            return Err(e);
        }
        Ok(link)
    }

    /// Waits until `done` holds for the handshake, or `limit` passes with
    /// no message from the broker: a broker that is busy (a fleet
    /// joining at once sends every robot every other's presence) but
    /// delivers other packets meanwhile is waited for, up to
    /// [`JOIN_PATIENCE`] times `limit`.
    fn wait_hs(&self, limit: Duration, done: impl Fn(&Handshake) -> bool) -> Result<bool, LinkError> {
        self.wait_hs_within(limit, JOIN_PATIENCE, done)
    }

    /// [`wait_hs`](Self::wait_hs), waiting for a busy broker up to
    /// `patience` times `limit` (1: not at all).
    fn wait_hs_within(
        &self,
        limit: Duration,
        patience: u32,
        done: impl Fn(&Handshake) -> bool,
    ) -> Result<bool, LinkError> {
        let start = Instant::now();
        let mut deadline = start + limit;
        let last = start + limit * patience.max(1);
        let mut hs = lock(&self.shared.hs);
        loop {
            if let Some(r) = &hs.refused {
                return Err(LinkError::Failed(r.clone()));
            }
            if done(&hs) {
                return Ok(true);
            }
            if self.shared.halt.stopping() {
                return Err(LinkError::Interrupted);
            }
            let now = Instant::now();
            if now >= deadline {
                // Heard within the limit: busy, not silent.
                let heard =
                    self.shared.born + Duration::from_millis(self.shared.heard.load(Ordering::Relaxed));
                if heard + limit <= now || now >= last {
                    return Ok(false);
                }
                deadline = (heard + limit).min(last);
            }
            let left = deadline.saturating_duration_since(now);
            hs = crate::sync::wait_timeout(&self.shared.hs_changed, hs, left);
        }
    }

    /// The first handshake: connect, learn who is online, check the name,
    /// then subscribe to this robot's messages and say it is online.
    fn join(&mut self) -> Result<(), LinkError> {
        let sh = self.shared.clone();
        let shown = sh.url.shown();
        let name = &sh.name;
        if !self.wait_hs(CONNECT_TIMEOUT, |h| h.connack)? {
            return Err(LinkError::Failed(format!("no answer from the broker at {shown}")));
        }
        let t = &sh.topics;
        self.client
            .try_subscribe_many(vec![
                SubscribeFilter::new(t.presence("+"), QoS::AtLeastOnce),
                SubscribeFilter::new(t.roster(), QoS::AtLeastOnce),
                SubscribeFilter::new(t.beat(name), QoS::AtMostOnce),
                SubscribeFilter::new(t.sync(&sh.session), QoS::AtLeastOnce),
            ])
            .map_err(|e| format!("cannot subscribe at {shown}: {e}"))?;
        // Retained records come right after the subscription, so once this
        // comes back every presence record has arrived.
        publish(
            &self.client,
            t.sync(&sh.session),
            QoS::AtLeastOnce,
            false,
            b"{}".to_vec(),
            &sh.halt,
        )?;
        if !self.wait_hs(CONNECT_TIMEOUT, |h| h.synced)? {
            return Err(LinkError::Failed(format!(
                "the broker at {shown} does not deliver messages"
            )));
        }
        let holder = lock(&sh.presence)
            .get(name.as_str())
            .filter(|p| p.online && p.session != sh.session)
            .is_some();
        if holder && self.wait_hs_within(NAME_CHECK, 1, |h| h.other_beat)? {
            return Err(LinkError::Failed(format!(
                "the broker refused {name}: the name {name} is taken (a robot of that name is online)"
            )));
        }
        self.client
            .try_subscribe_many(vec![
                SubscribeFilter::new(t.inbox(name), QoS::AtLeastOnce),
                SubscribeFilter::new(t.all(), QoS::AtLeastOnce),
            ])
            .map_err(|e| format!("cannot subscribe at {shown}: {e}"))?;
        // Both subscriptions answered, neither refused.
        if !self.wait_hs(CONNECT_TIMEOUT, |h| h.subacks >= 2)? {
            return Err(LinkError::Failed(format!(
                "the broker at {shown} does not answer subscriptions"
            )));
        }
        sh.joined.store(true, Ordering::SeqCst);
        if !sh.url.robots.is_empty() {
            let roster = lock(&sh.roster).clone();
            publish(
                &self.client,
                t.roster(),
                QoS::AtLeastOnce,
                true,
                encode_roster(&roster),
                &sh.halt,
            )?;
        }
        publish(
            &self.client,
            t.presence(name),
            QoS::AtLeastOnce,
            true,
            sh.presence_payload(true, None),
            &sh.halt,
        )?;
        // A broker whose access control refuses this name drops the record
        // without a word (MQTT 3.1.1): it must come back.
        if !self.wait_hs(CONNECT_TIMEOUT, |h| h.own_presence)? {
            return Err(LinkError::Failed(format!(
                "the broker at {shown} does not take {name}'s presence (access control: may this user use the name {name}?)"
            )));
        }
        sh.up.store(true, Ordering::SeqCst);
        Ok(())
    }

    /// Bytes received and not yet taken.
    pub fn inbox_bytes(&self) -> usize {
        self.shared.inbox.bytes()
    }
}

/// Runs the client's event loop: routes what arrives, sends heartbeats,
/// expires held messages, and reconnects with backoff.
fn event_thread(shared: Arc<Shared>, client: AsyncClient, mut eventloop: EventLoop) {
    let Ok(rt) = tokio::runtime::Builder::new_current_thread().enable_all().build() else {
        let mut hs = lock(&shared.hs);
        hs.refused = Some("cannot start the MQTT client".into());
        shared.hs_changed.notify_all();
        return;
    };
    rt.block_on(async move {
        // Heartbeats and expiry run beside the event loop.
        tokio::spawn(ticker(shared.clone(), client.clone()));
        let timeout = timing(&shared.url).1;
        let mut delay = BACKOFF_MIN;
        // When the broker last sent anything (a packet of any kind).
        let mut heard = tokio::time::Instant::now();
        loop {
            // The silence rule below is the only one: rumqttc's own (no
            // answer to the last ping by the next one) would count a
            // broker gone whose answer queues behind the messages it
            // sends a busy robot.
            eventloop.state.await_pingresp = false;
            let polled = if eventloop.network.is_some() {
                // The silence rule: nothing at all from the broker for the
                // timeout. The robot hears its own heartbeat every second
                // from a live broker, and under load every message counts
                // too: a ping's answer queued behind them does not make a
                // busy broker silent.
                match tokio::time::timeout_at(heard + timeout, eventloop.poll()).await {
                    Ok(r) => r.map_err(|e| (describe(&e), oversized(&e))),
                    Err(_) => {
                        // Dropping the poll half way loses at most a QoS 0
                        // packet on a connection that is given up anyway;
                        // QoS 1 ones go again on the next.
                        eventloop.clean();
                        Err((
                            format!(
                                "the broker is silent (nothing for {} s)",
                                timeout.as_secs_f64()
                            ),
                            None,
                        ))
                    }
                }
            } else {
                eventloop.poll().await.map_err(|e| (describe(&e), oversized(&e)))
            };
            match polled {
                Ok(ev) => {
                    if let Event::Incoming(_) = ev {
                        heard = tokio::time::Instant::now();
                    }
                    if let Event::Incoming(Packet::Publish(_)) = ev {
                        // Delivering messages: busy. (Not a ping's answer:
                        // a broker that answers pings and drops this
                        // robot's presence, say, is not busy.)
                        let ms = shared.born.elapsed().as_millis().min(u64::MAX as u128) as u64;
                        shared.heard.store(ms, Ordering::Relaxed);
                    }
                    if matches!(ev, Event::Incoming(Packet::ConnAck(_))) {
                        // A bigger limit (to drop a poison message) holds
                        // for the connection that reads it only.
                        let out = eventloop.mqtt_options.max_packet_size();
                        eventloop.mqtt_options.set_max_packet_size(INCOMING_MAX, out.max(INCOMING_MAX));
                    } else {
                        delay = BACKOFF_MIN;
                    }
                    if on_event(&shared, &client, ev) {
                        return;
                    }
                }
                Err((reason, over)) => {
                    if shared.closing.load(Ordering::SeqCst) {
                        return;
                    }
                    if let Some(n) = over {
                        if n <= POISON_MAX {
                            // Read it on the next connection, to drop it and
                            // acknowledge it (else it comes back forever).
                            eventloop.mqtt_options.set_max_packet_size(n + 16, INCOMING_MAX);
                        } else {
                            shared.set_error(LastError::Other(format!(
                                "the broker delivers a message of {n} bytes, over the {POISON_MAX} bytes this robot reads: set the broker's max_packet_size (docs/messaging-mqtt.md)"
                            )));
                        }
                    }
                    let first = !lock(&shared.hs).connack;
                    if first {
                        // Refused or unreachable on the first try: the
                        // caller reports it.
                        let mut hs = lock(&shared.hs);
                        hs.refused = Some(format!(
                            "cannot join the broker at {}: {reason}",
                            shared.url.shown()
                        ));
                        shared.hs_changed.notify_all();
                        return;
                    }
                    // The reason first: a program that sees the link down
                    // reads it at once.
                    if over.is_none() {
                        shared.set_error(LastError::Lost(reason.to_string()));
                    }
                    shared.up.store(false, Ordering::SeqCst);
                    tokio::time::sleep(delay).await;
                    delay = (delay * 2).min(BACKOFF_MAX);
                    heard = tokio::time::Instant::now();
                }
            }
        }
    });
}

/// The size of an incoming packet over the client's limit, when that is
/// what ended the connection.
fn oversized(e: &ConnectionError) -> Option<usize> {
    match e {
        ConnectionError::MqttState(rumqttc::StateError::Deserialization(
            rumqttc::mqttbytes::Error::PayloadSizeLimitExceeded(n),
        )) => Some(*n),
        _ => None,
    }
}

/// Every heartbeat period: a heartbeat, and held messages that expired.
async fn ticker(shared: Arc<Shared>, client: AsyncClient) {
    let mut beat = tokio::time::interval(HEARTBEAT);
    loop {
        beat.tick().await;
        if shared.closing.load(Ordering::SeqCst) {
            return;
        }
        if shared.up.load(Ordering::SeqCst) {
            let _ = client.try_publish(
                shared.topics.beat(&shared.name),
                QoS::AtMostOnce,
                false,
                encode_beat(&shared.name, &shared.session),
            );
        }
        expire_held(&shared);
    }
}

/// Drops held messages whose robot did not come in time.
fn expire_held(shared: &Shared) {
    let hold = shared.hold_time();
    let mut held = lock(&shared.held);
    while held.front().is_some_and(|h| h.since.elapsed() >= hold) {
        if let Some(h) = held.pop_front() {
            shared.set_error(LastError::Other(format!(
                "{} did not join within {} s: the `{}` message to it was not delivered",
                h.to,
                hold.as_secs_f64(),
                h.kind
            )));
        }
    }
}

/// Handles one event; returns true when the thread should end.
fn on_event(shared: &Arc<Shared>, client: &AsyncClient, ev: Event) -> bool {
    match ev {
        Event::Incoming(Packet::ConnAck(ack)) => {
            let first = {
                let mut hs = lock(&shared.hs);
                let first = !hs.connack;
                hs.connack = true;
                shared.hs_changed.notify_all();
                first
            };
            if !first && shared.joined.load(Ordering::SeqCst) {
                shared.reconnects.fetch_add(1, Ordering::Relaxed);
                rejoin(shared, client, ack.session_present);
            }
        }
        Event::Incoming(Packet::Publish(p)) => on_publish(shared, client, &p.topic, &p.payload, p.retain),
        Event::Incoming(Packet::UnsubAck(_)) => {
            lock(&shared.hs).unsubacks += 1;
            shared.hs_changed.notify_all();
        }
        Event::Incoming(Packet::SubAck(ack)) => {
            let mut hs = lock(&shared.hs);
            hs.subacks += 1;
            let denied = ack
                .return_codes
                .iter()
                .any(|c| matches!(c, rumqttc::SubscribeReasonCode::Failure));
            if denied && !shared.joined.load(Ordering::SeqCst) && hs.refused.is_none() {
                hs.refused = Some(format!(
                    "the broker at {} refused {}'s subscriptions (access control: may this user use the name {}?)",
                    shared.url.shown(),
                    shared.name,
                    shared.name
                ));
            }
            shared.hs_changed.notify_all();
        }
        Event::Outgoing(Outgoing::Disconnect) => return shared.closing.load(Ordering::SeqCst),
        _ => {}
    }
    false
}

/// After a reconnect: subscribe again if the broker forgot the session,
/// and say this robot is online again (its last will may have said not).
fn rejoin(shared: &Shared, client: &AsyncClient, session_present: bool) {
    let t = &shared.topics;
    if !session_present {
        let _ = client.try_subscribe_many(vec![
            SubscribeFilter::new(t.presence("+"), QoS::AtLeastOnce),
            SubscribeFilter::new(t.roster(), QoS::AtLeastOnce),
            SubscribeFilter::new(t.beat(&shared.name), QoS::AtMostOnce),
            SubscribeFilter::new(t.inbox(&shared.name), QoS::AtLeastOnce),
            SubscribeFilter::new(t.all(), QoS::AtLeastOnce),
        ]);
        if shared.reads.load(Ordering::SeqCst) {
            let _ = client.try_subscribe(t.position("+"), QoS::AtMostOnce);
        }
    }
    let _ = client.try_publish(
        t.presence(&shared.name),
        QoS::AtLeastOnce,
        true,
        shared.presence_payload(true, None),
    );
    shared.up.store(true, Ordering::SeqCst);
}

fn on_publish(shared: &Arc<Shared>, client: &AsyncClient, topic: &str, payload: &[u8], retained: bool) {
    let t = &shared.topics;
    let Some(rest) = topic.strip_prefix(&t.prefix).and_then(|r| r.strip_prefix('/')) else {
        return;
    };
    let broadcast = rest == "all" || rest.starts_with("position/");
    if broadcast || rest.strip_prefix("inbox/") == Some(shared.name.as_str()) {
        if payload.len() > MAX_FRAME {
            // Acknowledged (rumqttc does, once this returns) and dropped.
            let kind = decode_message(payload)
                .map(|(m, _)| m.kind)
                .unwrap_or_else(|| "?".into());
            shared.inbox.refused(&kind);
            shared.set_error(LastError::Other(format!(
                "a `{kind}` message of {} bytes on {topic} is over the {MAX_FRAME}-byte limit: dropped",
                payload.len()
            )));
            return;
        }
        if retained {
            // Only presence is retained: a retained message would be obeyed
            // by every robot that joins, long after it was sent.
            shared.retained.fetch_add(1, Ordering::Relaxed);
            shared.set_error(LastError::Other(format!(
                "a retained message on {topic} was ignored"
            )));
            return;
        }
        let Some((mut msg, id)) = decode_message(payload) else {
            shared.set_error(LastError::Other(format!(
                "a message on {topic} is not a message map (ignored)"
            )));
            return;
        };
        // The broker delivers broadcasts to their sender too.
        msg.to = (!broadcast).then(|| shared.name.clone());
        if !route::goes_to(&msg.from, msg.to.as_deref(), &shared.name) {
            return;
        }
        if let Some(id) = id {
            if !lock(&shared.seen).first(&format!("{}|{id}", msg.from)) {
                shared.inbox.duplicate();
                return;
            }
        }
        shared.board.note(&msg);
        // Never waits: a full inbox drops its oldest messages (counted),
        // so the event loop goes on answering the broker's pings.
        shared.inbox.push(msg, payload.len());
    } else if let Some(robot) = rest.strip_prefix("presence/") {
        let Some(record) = decode_presence(robot, payload) else {
            return;
        };
        let mut dir = lock(&shared.presence);
        if !record.online {
            // A will of an older session must not hide a newer one.
            if let Some(cur) = dir.get(robot) {
                if cur.online && !record.session.is_empty() && cur.session != record.session {
                    return;
                }
            }
        }
        let online = record.online;
        if online && robot == shared.name && record.session == shared.session {
            lock(&shared.hs).own_presence = true;
            shared.hs_changed.notify_all();
        }
        if !online {
            shared.board.gone(robot);
        }
        dir.insert(robot.to_string(), record);
        drop(dir);
        if online {
            flush_held(shared, client, robot);
        }
    } else if rest == "roster" {
        if let Some(r) = decode_roster(payload) {
            *lock(&shared.roster) = r;
        }
    } else if rest.strip_prefix("beat/") == Some(shared.name.as_str()) {
        let other = beat_session(payload).is_some_and(|s| s != shared.session);
        if other {
            lock(&shared.hs).other_beat = true;
            shared.hs_changed.notify_all();
        }
    } else if rest.strip_prefix("sync/") == Some(shared.session.as_str()) {
        lock(&shared.hs).synced = true;
        shared.hs_changed.notify_all();
    }
}

/// Sends what waited for `robot`, now online.
fn flush_held(shared: &Shared, client: &AsyncClient, robot: &str) {
    let ready: Vec<HeldOut> = {
        let mut held = lock(&shared.held);
        let (go, stay): (VecDeque<_>, VecDeque<_>) = held.drain(..).partition(|h| h.to == robot);
        *held = stay;
        go.into_iter().collect()
    };
    for h in ready {
        let _ = client.try_publish(shared.topics.inbox(robot), h.qos, false, h.payload);
    }
}

impl Link for MqttLink {
    fn name(&self) -> &str {
        &self.shared.name
    }

    fn connected(&self) -> bool {
        self.shared.up.load(Ordering::SeqCst)
    }

    fn send(&mut self, mut msg: Message) -> Result<(), LinkError> {
        let sh = &self.shared;
        if !self.connected() {
            return Err(sh.no_connection());
        }
        msg.from = sh.name.clone();
        let id = format!("{}-{}", sh.session, sh.seq.fetch_add(1, Ordering::Relaxed));
        let payload = encode_message(&msg, &id)?;
        if payload.len() > MAX_FRAME {
            return Err(LinkError::Failed(format!(
                "the message is {} bytes; the limit is {MAX_FRAME} bytes",
                payload.len()
            )));
        }
        let qos = qos_of(&msg.kind);
        if let Some(to) = &msg.to {
            // A robot that joined a moment ago: its presence may still be
            // on the way.
            let deadline = Instant::now() + Duration::from_secs(1);
            while !sh.online(to) && !sh.declared(to) && *to != sh.name && Instant::now() < deadline {
                if sh.halt.stopping() {
                    return Err(LinkError::Interrupted);
                }
                std::thread::sleep(Duration::from_millis(5));
            }
        }
        sh.board.note(&msg);
        let topic = match &msg.to {
            None if route::is_report(&msg.kind) => sh.topics.position(&sh.name),
            None => sh.topics.all(),
            Some(to) if *to == sh.name || sh.online(to) => sh.topics.inbox(to),
            Some(to) if sh.declared(to) => {
                let mut held = lock(&sh.held);
                let waiting: usize = held.iter().map(|h| h.payload.len()).sum();
                if waiting + payload.len() > HOLD_BYTES {
                    return Err(LinkError::Failed(format!(
                        "too many messages wait for robots that are not online ({to})"
                    )));
                }
                held.push_back(HeldOut {
                    since: Instant::now(),
                    to: to.clone(),
                    kind: msg.kind.clone(),
                    qos,
                    payload,
                });
                drop(held);
                // It may have come online meanwhile.
                if sh.online(to) {
                    flush_held(sh, &self.client, to);
                }
                return Ok(());
            }
            Some(to) => return Err(LinkError::Failed(format!("no robot named {to} is connected"))),
        };
        publish(&self.client, topic, qos, false, payload, &sh.halt)
    }

    fn recv(&mut self, ms: i64) -> Result<Poll<Received>, LinkError> {
        let start = Instant::now();
        let elapsed = || start.elapsed().as_millis().min(i64::MAX as u128) as i64;
        if !self.shared.reads.swap(true, Ordering::SeqCst) {
            // Down, the reconnection subscribes.
            let _ = self
                .client
                .try_subscribe(self.shared.topics.position("+"), QoS::AtMostOnce);
        }
        // Down or not: the event loop reconnects meanwhile.
        let m = self.shared.inbox.take(Duration::from_millis(ms.max(0) as u64));
        Ok(Poll::Ready((m, elapsed())))
    }

    fn query(&mut self, robot: &str) -> Result<Option<Tasks>, LinkError> {
        if !self.connected() {
            return Err(self.shared.no_connection());
        }
        Ok(lock(&self.shared.presence)
            .get(robot)
            .filter(|p| p.online)
            .map(|p| p.tasks.clone()))
    }

    fn offer(&mut self, tasks: Tasks) -> Result<(), LinkError> {
        *lock(&self.shared.offered) = tasks;
        publish(
            &self.client,
            self.shared.topics.presence(&self.shared.name),
            QoS::AtLeastOnce,
            true,
            self.shared.presence_payload(true, None),
            &self.shared.halt,
        )
    }

    fn last_error(&self) -> Option<LastError> {
        lock(&self.shared.last_error).clone()
    }

    fn busy(&self, robot: &str) -> Option<Busy> {
        self.shared.board.busy(robot)
    }

    fn stats(&self) -> Stats {
        let mut s = self.shared.inbox.stats();
        let retained = self.shared.retained.load(Ordering::Relaxed);
        s.received += retained;
        s.dropped += retained;
        if retained > 0 {
            s.dropped_kinds.insert("(retained)".into(), retained);
        }
        s.reconnects = self.shared.reconnects.load(Ordering::Relaxed);
        s
    }

    fn close(&mut self) {
        let sh = self.shared.clone();
        if sh.closing.swap(true, Ordering::SeqCst) {
            return;
        }
        // After Ctrl-C (a stop with no halt reason) the goodbye is sent but
        // not waited for: the run ends within a moment even when the
        // broker does not answer.
        let hurry = sh.halt.stopping() && sh.halt.reason().is_none();
        if sh.up.swap(false, Ordering::SeqCst) {
            let t = &sh.topics;
            let _ = self.client.try_publish(
                t.presence(&sh.name),
                QoS::AtLeastOnce,
                true,
                sh.presence_payload(false, Some("left")),
            );
            // The session stays on the broker; with no subscriptions
            // nothing piles up for it. Disconnect once the broker has
            // taken all that.
            let mut topics = vec![
                t.inbox(&sh.name),
                t.all(),
                t.presence("+"),
                t.roster(),
                t.beat(&sh.name),
            ];
            if sh.reads.load(Ordering::SeqCst) {
                topics.push(t.position("+"));
            }
            let n = topics.len();
            for topic in topics {
                let _ = self.client.try_unsubscribe(topic);
            }
            if !hurry {
                let _ = self.wait_hs_within(Duration::from_secs(1), 1, |h| h.unsubacks >= n);
            }
        }
        let _ = self.client.try_disconnect();
        sh.inbox.shut();
        if let Some(t) = self.thread.take() {
            let wait = if hurry {
                Duration::from_millis(100)
            } else {
                Duration::from_secs(2)
            };
            let deadline = Instant::now() + wait;
            while !t.is_finished() && Instant::now() < deadline {
                std::thread::sleep(Duration::from_millis(5));
            }
            if t.is_finished() {
                let _ = t.join();
            }
        }
    }
}

impl Drop for MqttLink {
    fn drop(&mut self) {
        self.close();
    }
}

/// Watches every message of a prefix without taking part (a real-time
/// scenario draws and logs its run from it).
pub struct Observer {
    client: AsyncClient,
    closing: Arc<AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl Observer {
    /// Subscribes to every message under `url`'s prefix and calls `hook`
    /// with each message and the robots it goes to.
    pub fn start(url: &MqttUrl, hook: crate::net::hub::Hook) -> Result<Observer, String> {
        warn_plain(url);
        let topics = Topics {
            prefix: url.prefix.clone(),
        };
        let mut opts = options(url, format!("rsx-observer-{}", session_id()), None)?;
        opts.set_clean_session(true);
        let (client, mut eventloop) = AsyncClient::new(opts, 64);
        network(&mut eventloop);
        client
            .try_subscribe_many(vec![
                SubscribeFilter::new(topics.inbox("+"), QoS::AtLeastOnce),
                SubscribeFilter::new(topics.all(), QoS::AtLeastOnce),
                SubscribeFilter::new(topics.position("+"), QoS::AtMostOnce),
                SubscribeFilter::new(topics.presence("+"), QoS::AtLeastOnce),
            ])
            .map_err(|e| e.to_string())?;
        let closing = Arc::new(AtomicBool::new(false));
        let (ready_tx, ready_rx) = std::sync::mpsc::channel::<Result<(), String>>();
        let thread = {
            let closing = closing.clone();
            let shown = url.shown();
            std::thread::Builder::new()
                .name("rsx-mqtt-observer".into())
                .spawn(move || {
                    let Ok(rt) = tokio::runtime::Builder::new_current_thread().enable_all().build() else {
                        let _ = ready_tx.send(Err("cannot start the MQTT client".into()));
                        return;
                    };
                    rt.block_on(async move {
                        let mut online: HashSet<String> = HashSet::new();
                        let mut ready = Some(ready_tx);
                        loop {
                            match eventloop.poll().await {
                                Ok(Event::Incoming(Packet::SubAck(_))) => {
                                    if let Some(r) = ready.take() {
                                        let _ = r.send(Ok(()));
                                    }
                                }
                                Ok(Event::Incoming(Packet::Publish(p))) => {
                                    observe(&topics, &p.topic, &p.payload, &mut online, &hook)
                                }
                                Ok(_) => {}
                                Err(e) => {
                                    if closing.load(Ordering::SeqCst) {
                                        return;
                                    }
                                    if let Some(r) = ready.take() {
                                        let _ = r.send(Err(format!(
                                            "cannot join the broker at {shown}: {}",
                                            describe(&e)
                                        )));
                                        return;
                                    }
                                    tokio::time::sleep(BACKOFF_MAX).await;
                                }
                            }
                        }
                    });
                })
                .map_err(|e| e.to_string())?
        };
        let mut obs = Observer {
            client,
            closing,
            thread: Some(thread),
        };
        match ready_rx.recv_timeout(CONNECT_TIMEOUT) {
            Ok(Ok(())) => Ok(obs),
            Ok(Err(e)) => {
                obs.stop();
                Err(e)
            }
            Err(_) => {
                obs.stop();
                Err(format!("no answer from the broker at {}", url.shown()))
            }
        }
    }

    /// Stops watching.
    pub fn stop(&mut self) {
        self.closing.store(true, Ordering::SeqCst);
        let _ = self.client.try_disconnect();
        if let Some(t) = self.thread.take() {
            let deadline = Instant::now() + Duration::from_secs(2);
            while !t.is_finished() && Instant::now() < deadline {
                std::thread::sleep(Duration::from_millis(5));
            }
            if t.is_finished() {
                let _ = t.join();
            }
        }
    }
}

impl Drop for Observer {
    fn drop(&mut self) {
        self.stop();
    }
}

fn observe(
    topics: &Topics,
    topic: &str,
    payload: &[u8],
    online: &mut HashSet<String>,
    hook: &crate::net::hub::Hook,
) {
    let Some(rest) = topic
        .strip_prefix(&topics.prefix)
        .and_then(|r| r.strip_prefix('/'))
    else {
        return;
    };
    if let Some(robot) = rest.strip_prefix("presence/") {
        match decode_presence(robot, payload) {
            Some(p) if p.online => {
                online.insert(robot.to_string());
            }
            _ => {
                online.remove(robot);
            }
        }
        return;
    }
    let Some((mut msg, _)) = decode_message(payload) else {
        return;
    };
    msg.to = if rest == "all" || rest.starts_with("position/") {
        None
    } else if let Some(to) = rest.strip_prefix("inbox/") {
        Some(to.to_string())
    } else {
        return;
    };
    let mut receivers: Vec<String> = match &msg.to {
        // A directed message is seen whether or not its robot is online.
        Some(to) => vec![to.clone()],
        None => route::receivers(&msg.from, None, online.iter().map(String::as_str))
            .map(str::to_string)
            .collect(),
    };
    receivers.sort();
    (hook.0)(&msg, &receivers);
}
