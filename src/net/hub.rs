//! The message hub (`rsx hub`): robots connect over TCP, register by name,
//! and the hub routes their messages — to one robot or to all others.
//!
//! It is built to keep live robots talking whatever other clients do: a
//! client that sends garbage or an oversized frame gets an error and is
//! disconnected; one that says nothing for [`HubConfig::silence`] is dropped
//! (heartbeats keep live robots in); one that does not read its messages
//! is dropped the moment its queue (bounded in bytes, `net::outbox`) is
//! full — routing never waits for a client, so a slow one costs the others
//! nothing; connections that never say hello are limited in number (the
//! oldest makes room for a new one). Joins and leaves, drops included, are
//! broadcast as presence frames, each with the session number of the
//! connection it is about (so a late "left" of an old connection cannot
//! hide the robot's new one).
//!
//! A `halt` is kept for the robots it could not reach: every robot that was
//! registered before it and is not connected when it is routed gets it
//! when it registers again (as an MQTT broker keeps it in the session).
//!
//! A hub may be told which robots to expect ([`HubConfig::declared`]): a
//! message to one of those that is not connected (not yet, or not at the
//! moment) waits for it up to [`HubConfig::hold`], then its sender is told
//! it was not delivered. A message to any other robot that is not
//! connected is refused at once.
//!
//! A msg frame whose sender is named right is checked and forwarded as
//! the bytes that came (`net::msg_frame` reads its routing part); one that
//! must change, or that a watcher ([`HubConfig::record`],
//! [`HubConfig::on_message`]) must see, is decoded and encoded again.
//!
//! Uses `net::wire`, `net::msg_frame`, `net::outbox` and `net::route`
//! (tokio for the sockets).

use std::collections::{HashMap, VecDeque};
use std::net::{SocketAddr, ToSocketAddrs};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use subtle::ConstantTimeEq;
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::{TcpListener, TcpStream};
use tokio::sync::Notify;

use crate::net::outbox::{self, Drain, Outbox};
use crate::net::wire::{self, Fault, Frame, Message, Refusal};
use crate::net::{msg_frame, route};
use crate::sync::lock;

/// What a [`Hook`] calls: a routed message and the names it goes to.
pub type HookFn = dyn Fn(&Message, &[String]) + Send + Sync;

/// Called for every routed message with the names it goes to.
#[derive(Clone)]
pub struct Hook(pub Arc<HookFn>);

impl std::fmt::Debug for Hook {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Hook")
    }
}

/// How the hub behaves.
#[derive(Clone, Debug)]
pub struct HubConfig {
    /// When set, every robot must present this token.
    pub token: Option<String>,
    /// Robots bound to a secret of their own (`--robots A1:SECRET`, or a
    /// credentials file): only a client presenting it may register under
    /// that name, and it needs no other token.
    pub secrets: HashMap<String, String>,
    /// How long a name whose connection was lost (no goodbye) stays
    /// reserved for that connection coming back (it presents the resume
    /// key its welcome gave it); a robot with a secret of its own proves
    /// itself instead.
    pub reserve: Duration,
    /// Registered robots, at most.
    pub max_robots: usize,
    /// A client silent this long is disconnected.
    pub silence: Duration,
    /// Time a new client has to register.
    pub hello_timeout: Duration,
    /// Connections that have not said hello yet, at most; a new one past
    /// this closes the oldest.
    pub max_unregistered: usize,
    /// Bytes queued for one client, at most: a client whose queue is full
    /// does not read, and is disconnected.
    pub queue_bytes: usize,
    /// The robots this hub expects: messages to one of them that is not
    /// connected wait for it (up to `hold`).
    pub declared: Vec<String>,
    /// How long a message waits for a declared robot.
    pub hold: Duration,
    /// Bytes that may wait for one declared robot.
    pub hold_bytes: usize,
    /// Print joins, leaves and refusals (and messages, if `log_messages`).
    pub log: bool,
    pub log_messages: bool,
    /// When set, every routed message and its receivers are recorded here
    /// (a real-time scenario draws its timeline from it).
    pub record: Option<MessageLog>,
    /// When set, called for every routed message as it is routed.
    pub on_message: Option<Hook>,
}

/// Routed messages, in order, each with the names it went to.
pub type MessageLog = Arc<Mutex<Vec<(Message, Vec<String>)>>>;

/// How long a message waits for a declared robot that is not connected,
/// unless told otherwise.
pub const DEFAULT_HOLD: Duration = Duration::from_secs(30);

/// How long the name of a lost robot stays reserved for it.
pub const DEFAULT_RESERVE: Duration = Duration::from_secs(30);

/// Registered robots a hub takes, unless told otherwise.
pub const DEFAULT_MAX_ROBOTS: usize = 1024;

/// The shortest token a hub reachable from other machines accepts.
pub const MIN_TOKEN: usize = 16;

/// A robot silent this long counts as gone (the hub drops it, and the
/// others hear that it left): the robot's timeout, which an MQTT robot's
/// keepalive follows too.
pub const DEFAULT_SILENCE: Duration = Duration::from_secs(5);

impl Default for HubConfig {
    fn default() -> Self {
        HubConfig {
            token: None,
            secrets: HashMap::new(),
            reserve: DEFAULT_RESERVE,
            max_robots: DEFAULT_MAX_ROBOTS,
            silence: DEFAULT_SILENCE,
            hello_timeout: Duration::from_secs(5),
            max_unregistered: 64,
            queue_bytes: 8 * 1024 * 1024,
            declared: Vec::new(),
            hold: DEFAULT_HOLD,
            hold_bytes: 1024 * 1024,
            log: false,
            log_messages: false,
            record: None,
            on_message: None,
        }
    }
}

/// A client's queue of encoded frames.
type Out = Outbox<Arc<[u8]>>;

/// A client's queue, with room for at least one frame of the biggest size.
fn out_queue(bytes: usize) -> (Out, Drain<Arc<[u8]>>) {
    outbox::new(bytes.max(wire::MAX_FRAME + 4))
}

struct Client {
    out: Out,
    /// Wakes the client's connection task to hang up (it stalled).
    kick: Arc<Notify>,
    /// Set when the hub dropped the client (so its task announces it).
    kicked: Arc<AtomicBool>,
    tasks: serde_json::Map<String, serde_json::Value>,
    /// Distinguishes a reconnect under the same name.
    serial: u64,
    /// Whether it gets the others' broadcast reports (`route::is_report`):
    /// from its hello, or once it says it reads (`Frame::Reports`).
    reports: bool,
}

/// A message waiting for a declared robot.
struct Held {
    since: Instant,
    bytes: Arc<[u8]>,
    from: String,
    kind: String,
}

#[derive(Default)]
struct Registry {
    clients: HashMap<String, Client>,
    next_serial: u64,
    held: HashMap<String, VecDeque<Held>>,
    /// Robots whose connection was lost (no goodbye) and that have not
    /// registered again, at most [`KNOWN_MAX`]: when, and the resume key
    /// their connection presented.
    lost: HashMap<String, (Instant, Option<String>)>,
    /// A halt each of these robots did not get (they were away when it was
    /// routed): sent when they register again.
    owed_halt: HashMap<String, Arc<[u8]>>,
    /// Each sender's session and the last tracked message number routed:
    /// a number not above it is a copy (sent again after a lost
    /// connection) and is only acknowledged.
    tracked: HashMap<String, (String, u64)>,
    /// Connections that have not registered yet, oldest first.
    unregistered: VecDeque<(u64, Arc<Notify>)>,
}

type Shared = Arc<Mutex<Registry>>;

/// Lost robots the hub remembers (to keep a halt for them), at most.
const KNOWN_MAX: usize = 65_536;

/// Whether an address is one only this machine can reach.
pub fn is_loopback(addr: &SocketAddr) -> bool {
    addr.ip().is_loopback()
}

/// Checks the listen address against the token rule: a hub reachable from
/// other machines needs a token of at least [`MIN_TOKEN`] characters, and a
/// token is never empty.
pub fn check_listen(addr: &SocketAddr, token: &Option<String>) -> Result<(), String> {
    if token.as_deref().is_some_and(str::is_empty) {
        return Err(
            "an empty --token lets anyone in: give a secret of at least one character (or no --token, on loopback only)"
                .to_string(),
        );
    }
    if !is_loopback(addr) {
        match token {
            None => {
                return Err(format!(
                    "refusing to listen on {addr}: other machines could reach it; give --token SECRET (every robot must then present it) or listen on 127.0.0.1"
                ))
            }
            Some(t) if t.chars().count() < MIN_TOKEN => {
                return Err(format!(
                    "refusing to listen on {addr} with a token of {} characters: other machines could guess it; give one of at least {MIN_TOKEN}",
                    t.chars().count()
                ))
            }
            Some(_) => {}
        }
    }
    Ok(())
}

/// The address to listen on: `IP:PORT` or `HOST:PORT` (`localhost:7070`).
pub fn parse_listen(listen: &str) -> Result<SocketAddr, String> {
    if let Ok(a) = listen.parse() {
        return Ok(a);
    }
    let bad = || format!("`{listen}` is not an address like 127.0.0.1:7070 or localhost:7070");
    let mut addrs: Vec<SocketAddr> = listen.to_socket_addrs().map_err(|_| bad())?.collect();
    // IPv4 first, as `localhost` users expect 127.0.0.1.
    addrs.sort_by_key(|a| !a.is_ipv4());
    addrs.into_iter().next().ok_or_else(bad)
}

/// Serves robots on `listener` until the task is dropped.
pub async fn serve(listener: TcpListener, config: HubConfig) {
    let reg: Shared = Arc::new(Mutex::new(Registry::default()));
    let config = Arc::new(config);
    if !config.declared.is_empty() {
        tokio::spawn(expire_held(reg.clone(), config.clone()));
    }
    let mut next_conn = 0u64;
    loop {
        let (stream, peer) = match listener.accept().await {
            Ok(x) => x,
            Err(_) => {
                // Out of file descriptors and the like: back off a little.
                tokio::time::sleep(Duration::from_millis(50)).await;
                continue;
            }
        };
        next_conn += 1;
        let id = next_conn;
        let evict = Arc::new(Notify::new());
        {
            let mut guard = lock(&reg);
            guard.unregistered.push_back((id, evict.clone()));
            while guard.unregistered.len() > config.max_unregistered.max(1) {
                if let Some((_, oldest)) = guard.unregistered.pop_front() {
                    oldest.notify_one();
                }
            }
        }
        let reg = reg.clone();
        let config = config.clone();
        tokio::spawn(async move {
            handle(stream, peer, id, evict, reg, config).await;
        });
    }
}

/// Tells senders about held messages whose receiver did not come in time.
async fn expire_held(reg: Shared, config: Arc<HubConfig>) {
    let mut tick = tokio::time::interval(Duration::from_millis(200));
    loop {
        tick.tick().await;
        let now = Instant::now();
        let mut notices = Vec::new();
        {
            let mut guard = lock(&reg);
            for (to, queue) in guard.held.iter_mut() {
                while queue
                    .front()
                    .is_some_and(|h| now.duration_since(h.since) >= config.hold)
                {
                    if let Some(h) = queue.pop_front() {
                        notices.push((h.from, to.clone(), h.kind));
                    }
                }
            }
            guard.held.retain(|_, q| !q.is_empty());
            for (from, to, kind) in notices {
                let reason = format!(
                    "{to} did not join within {} s: the `{kind}` message to it was not delivered",
                    config.hold.as_secs_f64()
                );
                if config.log {
                    eprintln!("hub: {reason} (from {from})");
                }
                if let Some(c) = guard.clients.get(&from) {
                    if let Ok(bytes) = wire::encode(&Frame::Undelivered { to, kind, reason }) {
                        c.out.push(Arc::from(bytes));
                    }
                }
            }
        }
    }
}

/// A hello: name, token, resume key, whether it wants reports.
type Hello = (String, Option<String>, Option<String>, bool);

/// A client's read side, buffered (one read call for many small frames).
type ReadSide = tokio::io::BufReader<tokio::net::tcp::OwnedReadHalf>;

/// Reads one frame's bytes, length prefix included (as it would be sent
/// on); `Ok(None)` at a clean end of stream.
async fn read_bytes(stream: &mut ReadSide) -> Result<Option<Vec<u8>>, String> {
    let mut prefix = [0u8; 4];
    match stream.read_exact(&mut prefix).await {
        Ok(_) => {}
        Err(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => return Ok(None),
        Err(e) => return Err(e.to_string()),
    }
    let n = wire::frame_len(prefix).map_err(|e| e.to_string())?;
    let mut bytes = Vec::with_capacity(4 + n);
    bytes.extend_from_slice(&prefix);
    bytes.resize(4 + n, 0);
    if let Some(body) = bytes.get_mut(4..) {
        stream.read_exact(body).await.map_err(|e| e.to_string())?;
    }
    Ok(Some(bytes))
}

async fn read_frame(stream: &mut ReadSide) -> Result<Option<Frame>, String> {
    match read_bytes(stream).await? {
        Some(bytes) => wire::decode(body(&bytes)).map(Some).map_err(|e| e.to_string()),
        None => Ok(None),
    }
}

/// A frame's bytes after its length prefix.
fn body(bytes: &[u8]) -> &[u8] {
    bytes.get(4..).unwrap_or_default()
}

fn valid_name(name: &str) -> bool {
    !name.is_empty()
        && name.len() <= 64
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
}

fn token_ok(expected: &Option<String>, given: &Option<String>) -> bool {
    match expected {
        None => true,
        Some(want) => {
            let got = given.as_deref().unwrap_or("");
            // Constant time for equal lengths; the length itself is not secret.
            !want.is_empty() && want.len() == got.len() && bool::from(want.as_bytes().ct_eq(got.as_bytes()))
        }
    }
}

async fn send_now(writer: &mut tokio::net::tcp::OwnedWriteHalf, frame: &Frame) {
    if let Ok(bytes) = wire::encode(frame) {
        let _ = writer.write_all(&bytes).await;
    }
}

/// Sends a frame of `kind` to every client but `except` (a report only to
/// those that read, `route::broadcast_to`); returns those whose queue was
/// full (they do not read: the caller drops them). Never waits.
fn broadcast(reg: &Shared, except: &str, kind: &str, bytes: &Arc<[u8]>) -> Vec<String> {
    let guard = lock(reg);
    let mut stalled = Vec::new();
    for (name, c) in guard.clients.iter() {
        if route::goes_to(except, None, name)
            && route::broadcast_to(kind, c.reports)
            && stalls(&c.out, bytes.clone())
        {
            stalled.push(name.clone());
        }
    }
    stalled
}

/// Queues a frame for a client; true when its queue is full (it does not
/// read). A client whose writer is gone (the connection no longer takes
/// writes: it closed, or ended after its last frames) is not dropped for
/// it: its own task still reads what it sent up to the end (a robot's
/// last reports and its goodbye), then ends.
fn stalls(out: &Out, bytes: Arc<[u8]>) -> bool {
    !out.push(bytes) && !out.closed()
}

/// Drops clients that do not read: each one's own task then announces
/// that it left.
fn drop_clients(reg: &Shared, names: &[String], config: &HubConfig) {
    if names.is_empty() {
        return;
    }
    let mut guard = lock(reg);
    for n in names {
        if let Some(c) = guard.clients.remove(n) {
            c.kicked.store(true, Ordering::SeqCst);
            c.kick.notify_one();
            if config.log {
                eprintln!("hub: {n} dropped: it does not read its messages");
            }
        }
    }
}

/// Waits for the first frame, which must be a hello.
async fn read_hello(
    reader: &mut ReadSide,
    writer: &mut tokio::net::tcp::OwnedWriteHalf,
    evict: &Notify,
    config: &HubConfig,
) -> Option<Hello> {
    let hello = tokio::select! {
        h = tokio::time::timeout(config.hello_timeout, read_frame(reader)) => h,
        _ = evict.notified() => {
            let reason = "too many connections that have not said hello".into();
            send_now(writer, &Frame::Error { code: Fault::Crowded, reason }).await;
            return None;
        }
    };
    let (code, reason) = match hello {
        Ok(Ok(Some(Frame::Hello {
            name,
            token,
            resume,
            reports,
        }))) => return Some((name, token, resume, reports.unwrap_or(true))),
        Ok(Ok(None)) => return None,
        Ok(Ok(Some(_))) => (Fault::NoHello, "the first frame must be hello".to_string()),
        Ok(Err(e)) => (Fault::BadFrame, e),
        Err(_) => (Fault::NoHello, "no hello in time".to_string()),
    };
    send_now(writer, &Frame::Error { code, reason }).await;
    None
}

/// The writer of one client: one write per frame (or per batch of frames
/// that queued up meanwhile); heartbeats when idle.
async fn write_loop(mut writer: tokio::net::tcp::OwnedWriteHalf, mut rx: Drain<Arc<[u8]>>) {
    let mut beat = tokio::time::interval(Duration::from_secs(1));
    loop {
        tokio::select! {
            next = rx.recv() => match next {
                Some(bytes) => {
                    let (result, n) = if rx.is_empty() {
                        (writer.write_all(&bytes).await, bytes.len())
                    } else {
                        let mut batch = bytes.to_vec();
                        while batch.len() < 256 * 1024 {
                            match rx.try_recv() {
                                Some(more) => batch.extend_from_slice(&more),
                                None => break,
                            }
                        }
                        (writer.write_all(&batch).await, batch.len())
                    };
                    rx.written(n);
                    if result.is_err() {
                        break;
                    }
                }
                None => break,
            },
            _ = beat.tick() => {
                if let Ok(bytes) = wire::encode(&Frame::Heartbeat) {
                    if writer.write_all(&bytes).await.is_err() {
                        break;
                    }
                }
            }
        }
    }
    let _ = writer.shutdown().await;
}

async fn handle(
    stream: TcpStream,
    peer: SocketAddr,
    conn: u64,
    evict: Arc<Notify>,
    reg: Shared,
    config: Arc<HubConfig>,
) {
    let _ = stream.set_nodelay(true);
    let (reader, mut writer) = stream.into_split();
    let mut reader = tokio::io::BufReader::with_capacity(64 * 1024, reader);
    let hello = read_hello(&mut reader, &mut writer, &evict, &config).await;
    lock(&reg).unregistered.retain(|(id, _)| *id != conn);
    let Some((name, token, resume, reports)) = hello else {
        return;
    };
    // A robot with a secret of its own presents that; the others the token.
    let own = config.secrets.get(&name).cloned();
    let expected = own.clone().or_else(|| config.token.clone());
    if !token_ok(&expected, &token) {
        if config.log {
            eprintln!("hub: refused {peer}: bad token for {name}");
        }
        send_now(
            &mut writer,
            &Frame::Refused {
                code: Refusal::BadToken,
                reason: "bad token".into(),
            },
        )
        .await;
        return;
    }
    if !valid_name(&name) {
        send_now(
            &mut writer,
            &Frame::Refused {
                code: Refusal::BadName,
                reason: "a robot name is 1 to 64 letters, digits, `_` or `-`".into(),
            },
        )
        .await;
        return;
    }
    let (out, rx) = out_queue(config.queue_bytes);
    let kick = Arc::new(Notify::new());
    let kicked = Arc::new(AtomicBool::new(false));
    // What this connection's robot presents to take its name back after a
    // loss (a secret of its own making); none: nothing to check it by.
    let key = resume.clone();
    let registered = {
        let mut guard = lock(&reg);
        let reserved = match guard.lost.get(&name) {
            // Its own secret proves who it is.
            _ if own.is_some() => None,
            Some((since, Some(k)))
                if since.elapsed() < config.reserve && resume.as_deref() != Some(k.as_str()) =>
            {
                Some(config.reserve.saturating_sub(since.elapsed()))
            }
            _ => None,
        };
        if guard.clients.contains_key(&name) {
            Err((Refusal::Taken, format!("the name {name} is taken")))
        } else if let Some(left) = reserved {
            Err((Refusal::Reserved, format!(
                "the name {name} is reserved for its lost connection for {:.0} s more (a robot of its own secret, `--robots {name}:SECRET`, may take it at once)",
                left.as_secs_f64().ceil()
            )))
        } else if guard.clients.len() >= config.max_robots {
            Err((
                Refusal::Full,
                format!("the hub is full ({} robots)", config.max_robots),
            ))
        } else {
            guard.next_serial += 1;
            let serial = guard.next_serial;
            let others: Vec<String> = guard.clients.keys().cloned().collect();
            // The welcome first, then what waited for this robot, before
            // anything routed to it from now on.
            let welcome = wire::encode(&Frame::Welcome {
                name: name.clone(),
                robots: others,
                declared: config.declared.clone(),
            })
            .unwrap_or_default();
            out.push(Arc::from(welcome));
            for h in guard.held.remove(&name).unwrap_or_default() {
                out.push(h.bytes);
            }
            // A halt it missed while it was away stops it now.
            if let Some(halt) = guard.owed_halt.remove(&name) {
                out.push(halt);
            }
            guard.lost.remove(&name);
            guard.clients.insert(
                name.clone(),
                Client {
                    out: out.clone(),
                    kick: kick.clone(),
                    kicked: kicked.clone(),
                    tasks: Default::default(),
                    serial,
                    reports,
                },
            );
            Ok(serial)
        }
    };
    let serial = match registered {
        Ok(serial) => serial,
        Err((code, reason)) => {
            if config.log {
                eprintln!("hub: refused {peer}: {reason}");
            }
            send_now(&mut writer, &Frame::Refused { code, reason }).await;
            return;
        }
    };
    if config.log {
        eprintln!("hub: {name} joined from {peer}");
    }
    let writer_task = tokio::spawn(write_loop(writer, rx));
    announce(&reg, &name, serial, true, None, &config);
    let mut bye = false;
    let ended = tokio::select! {
        r = serve_client(&mut reader, &name, &out, &reg, &config, &mut bye) => r,
        _ = kick.notified() => Some((Fault::NotReading, "it does not read its messages".to_string())),
    };
    let reason = ended.map(|(code, reason)| {
        if let Ok(bytes) = wire::encode(&Frame::Error {
            code,
            reason: reason.clone(),
        }) {
            out.push(Arc::from(bytes));
        }
        reason
    });
    drop(out);
    let removed = {
        let mut guard = lock(&reg);
        let removed = match guard.clients.get(&name) {
            Some(c) if c.serial == serial => {
                guard.clients.remove(&name);
                true
            }
            _ => kicked.load(Ordering::SeqCst),
        };
        // Gone without a goodbye: it may come back, and a halt routed
        // meanwhile is kept for it.
        if removed && !bye && (guard.lost.len() < KNOWN_MAX || guard.lost.contains_key(&name)) {
            guard.lost.insert(name.clone(), (Instant::now(), key.clone()));
        }
        removed
    };
    if removed {
        if config.log {
            eprintln!(
                "hub: {name} left{}",
                reason.as_ref().map(|r| format!(" ({r})")).unwrap_or_default()
            );
        }
        announce(&reg, &name, serial, false, reason, &config);
    }
    // Let the writer flush the last error, then close.
    let writer_abort = writer_task.abort_handle();
    if tokio::time::timeout(Duration::from_secs(1), writer_task)
        .await
        .is_err()
    {
        // Still stuck writing to a client that does not read.
        writer_abort.abort();
    }
}

/// Tells every other robot that `name` joined or left.
fn announce(
    reg: &Shared,
    name: &str,
    session: u64,
    joined: bool,
    reason: Option<String>,
    config: &HubConfig,
) {
    if let Ok(bytes) = wire::encode(&Frame::Presence {
        robot: name.to_string(),
        joined,
        reason,
        session: Some(session),
    }) {
        let stalled = broadcast(reg, name, "presence", &Arc::from(bytes));
        drop_clients(reg, &stalled, config);
    }
}

/// Reads and routes one client's frames; returns why it ended (`None`
/// for a clean goodbye or close), as the error to send it.
async fn serve_client(
    reader: &mut ReadSide,
    name: &str,
    own: &Out,
    reg: &Shared,
    config: &HubConfig,
    bye: &mut bool,
) -> Option<(Fault, String)> {
    // One timer for the silence rule, moved on only when it goes off (not
    // set and cancelled for every frame): a client is silent when no frame
    // came for `silence` since the hub was last ready to read one.
    let silence = tokio::time::sleep(config.silence);
    tokio::pin!(silence);
    // Whether messages must be decoded in full for a watcher.
    let watched = config.record.is_some() || config.on_message.is_some();
    loop {
        let waiting_since = tokio::time::Instant::now();
        let next = read_bytes(reader);
        tokio::pin!(next);
        let bytes = loop {
            tokio::select! {
                biased;
                r = &mut next => break r,
                () = &mut silence => {
                    let due = waiting_since + config.silence;
                    if tokio::time::Instant::now() >= due {
                        return Some((Fault::Silent, format!("silent for {} s", config.silence.as_secs_f64())));
                    }
                    silence.as_mut().reset(due);
                }
            }
        };
        let bytes: Arc<[u8]> = match bytes {
            Err(e) => return Some((Fault::BadFrame, e)),
            Ok(None) => return None,
            Ok(Some(b)) => Arc::from(b),
        };
        if !watched {
            // A message that already names its sender right goes on as the
            // bytes that came, once it is known to be a valid frame.
            if let Some(head) = msg_frame::head(body(&bytes)) {
                if head.from.0 == name {
                    let to = head.to.as_ref().map(|t| t.0.as_ref());
                    if config.log_messages {
                        eprintln!("hub: {name} -> {} {}", to.unwrap_or("*"), head.kind.0);
                    }
                    route_bytes(name, to, &head.kind.0, bytes.clone(), own, reg, config);
                    continue;
                }
            }
        }
        let frame = match wire::decode(body(&bytes)) {
            Ok(f) => f,
            Err(e) => return Some((Fault::BadFrame, e.to_string())),
        };
        match frame {
            Frame::Heartbeat => {}
            Frame::Bye => {
                *bye = true;
                return None;
            }
            Frame::Msg(mut m) => {
                // A robot speaks only for itself.
                m.from = name.to_string();
                if config.log_messages {
                    eprintln!("hub: {} -> {} {}", m.from, m.to.as_deref().unwrap_or("*"), m.kind);
                }
                route(m, None, own, reg, config);
            }
            Frame::Tracked {
                session,
                n,
                msg: mut m,
            } => {
                let fresh = {
                    let mut guard = lock(reg);
                    let last = guard
                        .tracked
                        .entry(name.to_string())
                        .or_insert_with(|| (session.clone(), 0));
                    if last.0 != session {
                        *last = (session.clone(), 0);
                    }
                    let fresh = n > last.1;
                    last.1 = last.1.max(n);
                    fresh
                };
                if fresh {
                    if config.log_messages {
                        eprintln!("hub: {name} -> {} {}", m.to.as_deref().unwrap_or("*"), m.kind);
                    }
                    if !watched && m.from == name {
                        // Named right: on as the bytes that came.
                        let (to, kind) = (m.to.take(), std::mem::take(&mut m.kind));
                        route_bytes(name, to.as_deref(), &kind, bytes.clone(), own, reg, config);
                    } else {
                        // A robot speaks only for itself.
                        m.from = name.to_string();
                        route(m, Some((session.clone(), n)), own, reg, config);
                    }
                }
                if let Ok(bytes) = wire::encode(&Frame::Ack { session, n }) {
                    own.push(Arc::from(bytes));
                }
            }
            Frame::Offer { tasks } => {
                if let Some(c) = lock(reg).clients.get_mut(name) {
                    c.tasks = tasks;
                }
            }
            Frame::Reports => {
                if let Some(c) = lock(reg).clients.get_mut(name) {
                    c.reports = true;
                }
            }
            Frame::Query { robot } => {
                let answer = {
                    let guard = lock(reg);
                    match guard.clients.get(&robot) {
                        Some(c) => Frame::Directory {
                            robot,
                            connected: true,
                            tasks: c.tasks.clone(),
                        },
                        None => Frame::Directory {
                            robot,
                            connected: false,
                            tasks: Default::default(),
                        },
                    }
                };
                if let Ok(bytes) = wire::encode(&answer) {
                    own.push(Arc::from(bytes));
                }
            }
            other => {
                return Some((
                    Fault::Unexpected,
                    format!("unexpected {} frame", frame_name(&other)),
                ));
            }
        }
    }
}

fn frame_name(f: &Frame) -> &'static str {
    match f {
        Frame::Hello { .. } => "hello",
        Frame::Welcome { .. } => "welcome",
        Frame::Refused { .. } => "refused",
        Frame::Msg(_) => "msg",
        Frame::Tracked { .. } => "tracked",
        Frame::Ack { .. } => "ack",
        Frame::Offer { .. } => "offer",
        Frame::Query { .. } => "query",
        Frame::Directory { .. } => "directory",
        Frame::Presence { .. } => "presence",
        Frame::Undelivered { .. } => "undelivered",
        Frame::Heartbeat => "heartbeat",
        Frame::Error { .. } => "error",
        Frame::Bye => "bye",
        Frame::Reports => "reports",
    }
}

/// Where a directed message goes.
enum Target {
    Client(Out),
    /// A declared robot that is not connected: the message waits.
    Hold,
    Absent,
}

/// Routes a message the hub decoded (and may have changed): watchers see
/// it, then it goes on encoded again (as a tracked frame when it came as
/// one, so that its receiver can drop a copy).
fn route(m: Message, tracked: Option<(String, u64)>, own: &Out, reg: &Shared, config: &HubConfig) {
    let from = m.from.clone();
    let to = m.to.clone();
    let kind = m.kind.clone();
    if config.record.is_some() || config.on_message.is_some() {
        let receivers: Vec<String> = {
            let guard = lock(reg);
            match &to {
                Some(t) => (guard.clients.contains_key(t) || config.declared.contains(t))
                    .then(|| t.clone())
                    .into_iter()
                    .collect(),
                None => guard
                    .clients
                    .iter()
                    .filter(|(n, c)| route::goes_to(&from, None, n) && route::broadcast_to(&kind, c.reports))
                    .map(|(n, _)| n.clone())
                    .collect(),
            }
        };
        if let Some(hook) = &config.on_message {
            (hook.0)(&m, &receivers);
        }
        if let Some(log) = &config.record {
            lock(log).push((m.clone(), receivers));
        }
    }
    let frame = match tracked {
        Some((session, n)) => Frame::Tracked { session, n, msg: m },
        None => Frame::Msg(m),
    };
    let Ok(bytes) = wire::encode(&frame) else {
        return;
    };
    route_bytes(&from, to.as_deref(), &kind, Arc::from(bytes), own, reg, config);
}

/// Sends an encoded msg frame from `from` on: to `to`, or to every other
/// robot when `to` is `None`.
fn route_bytes(
    from: &str,
    to: Option<&str>,
    kind: &str,
    bytes: Arc<[u8]>,
    own: &Out,
    reg: &Shared,
    config: &HubConfig,
) {
    if route::is_halt_kind(kind) {
        keep_halt(reg, from, to, &bytes);
    }
    let Some(target) = to else {
        let stalled = broadcast(reg, from, kind, &bytes);
        drop_clients(reg, &stalled, config);
        return;
    };
    let declared = || config.declared.iter().any(|d| d == target);
    let where_to = {
        let mut guard = lock(reg);
        match guard.clients.get(target) {
            Some(c) => Target::Client(c.out.clone()),
            None if declared() => {
                let queue = guard.held.entry(target.to_string()).or_default();
                let waiting: usize = queue.iter().map(|h| h.bytes.len()).sum();
                if waiting + bytes.len() <= config.hold_bytes {
                    queue.push_back(Held {
                        since: Instant::now(),
                        bytes: bytes.clone(),
                        from: from.to_string(),
                        kind: kind.to_string(),
                    });
                    Target::Hold
                } else {
                    Target::Absent
                }
            }
            None => Target::Absent,
        }
    };
    match where_to {
        Target::Client(out) => {
            if stalls(&out, bytes) {
                drop_clients(reg, &[target.to_string()], config);
            }
        }
        Target::Hold => {}
        Target::Absent => {
            let reason = if declared() {
                format!("too many messages wait for {target}: the `{kind}` message was not delivered")
            } else {
                format!("no robot named {target} is connected")
            };
            if let Ok(err) = wire::encode(&Frame::Undelivered {
                to: target.to_string(),
                kind: kind.to_string(),
                reason,
            }) {
                own.push(Arc::from(err));
            }
        }
    }
}

/// Keeps a halt for the robots it goes to whose connection was lost:
/// they get it when they register again.
fn keep_halt(reg: &Shared, from: &str, to: Option<&str>, bytes: &Arc<[u8]>) {
    let mut guard = lock(reg);
    let Registry { lost, owed_halt, .. } = &mut *guard;
    for name in route::receivers(from, to, lost.keys().map(String::as_str)) {
        if !owed_halt.contains_key(name) {
            owed_halt.insert(name.to_string(), bytes.clone());
        }
    }
}

/// A hub running on its own thread (for `rsx scenario`, tests, benches).
pub struct HubHandle {
    pub addr: SocketAddr,
    shutdown: Option<tokio::sync::oneshot::Sender<()>>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl HubHandle {
    /// Binds `addr` (port 0 for any free port) and starts serving.
    pub fn start(addr: &str, config: HubConfig) -> Result<HubHandle, String> {
        let want = parse_listen(addr)?;
        check_listen(&want, &config.token)?;
        let std_listener =
            std::net::TcpListener::bind(want).map_err(|e| format!("cannot listen on {addr}: {e}"))?;
        let local = std_listener.local_addr().map_err(|e| e.to_string())?;
        std_listener.set_nonblocking(true).map_err(|e| e.to_string())?;
        let (tx, rx) = tokio::sync::oneshot::channel::<()>();
        let thread = std::thread::Builder::new()
            .name("rsx-hub".into())
            .spawn(move || {
                // One thread: a message's hops (read, route, write) need no
                // wake-up across threads, which keeps the round trip short.
                let Ok(rt) = tokio::runtime::Builder::new_current_thread().enable_all().build() else {
                    return;
                };
                rt.block_on(async move {
                    let Ok(listener) = TcpListener::from_std(std_listener) else {
                        return;
                    };
                    tokio::select! {
                        _ = serve(listener, config) => {}
                        _ = rx => {}
                    }
                });
                rt.shutdown_timeout(Duration::from_millis(200));
            })
            .map_err(|e| e.to_string())?;
        Ok(HubHandle {
            addr: local,
            shutdown: Some(tx),
            thread: Some(thread),
        })
    }

    /// Stops the hub; connected robots see their connection close.
    pub fn stop(mut self) {
        self.stop_inner();
    }

    fn stop_inner(&mut self) {
        if let Some(tx) = self.shutdown.take() {
            let _ = tx.send(());
        }
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

impl Drop for HubHandle {
    fn drop(&mut self) {
        self.stop_inner();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn some(s: &str) -> Option<String> {
        Some(s.to_string())
    }

    /// Only the real token opens the hub: not one of the same length that
    /// differs in one byte (first, middle or last), not a prefix of it, not
    /// it with more after it, not an empty one and not none.
    #[test]
    fn only_the_exact_token_is_accepted() {
        let want = some("s3cret-token");
        assert!(token_ok(&want, &some("s3cret-token")));
        for wrong in [
            "t3cret-token",
            "s3cret_token",
            "s3cret-tokeN",
            "s3cret-toke",
            "s3cret-token!",
            "s",
            "",
        ] {
            assert!(!token_ok(&want, &some(wrong)), "{wrong:?} is accepted");
        }
        assert!(!token_ok(&want, &None), "no token is accepted");
        // An empty expected token lets nobody in, not even with an empty one.
        assert!(!token_ok(&some(""), &some("")));
        assert!(!token_ok(&some(""), &None));
        // No token set: everyone is let in, with or without one.
        assert!(token_ok(&None, &None));
        assert!(token_ok(&None, &some("anything")));
    }

    fn addr(s: &str) -> SocketAddr {
        s.parse().unwrap()
    }

    /// Loopback needs no token; any other address a token of at least
    /// MIN_TOKEN characters (counted as characters, not bytes); an empty
    /// token is refused everywhere.
    #[test]
    fn the_listen_address_decides_the_token_needed() {
        let local = addr("127.0.0.1:7070");
        let local6 = addr("[::1]:7070");
        let public = addr("0.0.0.0:7070");
        assert!(is_loopback(&local) && is_loopback(&local6) && !is_loopback(&public));
        assert_eq!(check_listen(&local, &None), Ok(()));
        assert_eq!(check_listen(&local6, &some("x")), Ok(()));
        let empty = check_listen(&local, &some("")).unwrap_err();
        assert!(empty.contains("empty --token"), "{empty}");
        assert!(check_listen(&public, &some(""))
            .unwrap_err()
            .contains("empty --token"));
        let none = check_listen(&public, &None).unwrap_err();
        assert!(none.contains("give --token SECRET"), "{none}");
        let exact = "x".repeat(MIN_TOKEN);
        assert_eq!(check_listen(&public, &Some(exact.clone())), Ok(()));
        let short = check_listen(&public, &Some(exact[1..].to_string())).unwrap_err();
        assert!(
            short.contains(&format!("a token of {} characters", MIN_TOKEN - 1)),
            "{short}"
        );
        // 15 characters of two bytes each: 30 bytes, still too short.
        let wide = "é".repeat(MIN_TOKEN - 1);
        assert!(check_listen(&public, &Some(wide)).is_err());
        assert_eq!(check_listen(&public, &Some("é".repeat(MIN_TOKEN))), Ok(()));
    }
}
