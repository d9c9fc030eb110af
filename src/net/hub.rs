//! The message hub (`rsx hub`): robots connect over TCP, register by name,
//! and the hub routes their messages — to one robot or to all others.
//!
//! It is built to keep live robots talking whatever other clients do: a
//! client that sends garbage or an oversized frame gets an error and is
//! disconnected; one that says nothing for [`HubConfig::silence`] is dropped
//! (heartbeats keep live robots in); one that does not read its messages
//! is dropped when its queue (bounded in bytes) stays full, so it never
//! slows the others; connections that never say hello are limited in
//! number (the oldest makes room for a new one). Joins and leaves, drops
//! included, are broadcast as presence frames.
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
//! Uses `net::wire` and `net::msg_frame` only (tokio for the sockets).

use std::collections::{HashMap, VecDeque};
use std::net::{SocketAddr, ToSocketAddrs};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use subtle::ConstantTimeEq;
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::{TcpListener, TcpStream};
use tokio::sync::{mpsc, Notify, Semaphore, TryAcquireError};

use crate::net::msg_frame;
use crate::net::wire::{self, Frame, Message};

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
    /// A client silent this long is disconnected.
    pub silence: Duration,
    /// Time a new client has to register.
    pub hello_timeout: Duration,
    /// Connections that have not said hello yet, at most; a new one past
    /// this closes the oldest.
    pub max_unregistered: usize,
    /// Bytes queued for one client, at most.
    pub queue_bytes: usize,
    /// How long a client's queue may stay full before it counts as stalled
    /// (it does not read) and is disconnected.
    pub stall: Duration,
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

impl Default for HubConfig {
    fn default() -> Self {
        HubConfig {
            token: None,
            silence: Duration::from_secs(5),
            hello_timeout: Duration::from_secs(5),
            max_unregistered: 64,
            queue_bytes: 8 * 1024 * 1024,
            stall: Duration::from_millis(500),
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

/// A client's queue of encoded frames, bounded in bytes: `room` holds one
/// permit per byte that may still be queued; the writer gives them back.
#[derive(Clone)]
struct Outbox {
    tx: mpsc::UnboundedSender<Arc<[u8]>>,
    room: Arc<Semaphore>,
}

impl Outbox {
    fn new(bytes: usize) -> (Outbox, mpsc::UnboundedReceiver<Arc<[u8]>>) {
        let (tx, rx) = mpsc::unbounded_channel();
        // Room for at least one frame of the biggest size.
        let bytes = bytes.clamp(wire::MAX_FRAME + 4, Semaphore::MAX_PERMITS);
        (
            Outbox {
                tx,
                room: Arc::new(Semaphore::new(bytes)),
            },
            rx,
        )
    }

    /// Queues a frame if there is room now.
    fn try_push(&self, bytes: Arc<[u8]>) -> bool {
        let n = bytes.len() as u32;
        match self.room.try_acquire_many(n) {
            Ok(p) => {
                p.forget();
                if self.tx.send(bytes).is_err() {
                    self.room.add_permits(n as usize);
                }
                true
            }
            Err(_) => false,
        }
    }
}

struct Client {
    out: Outbox,
    /// Wakes the client's connection task to hang up (it stalled).
    kick: Arc<Notify>,
    /// Set when the hub dropped the client (so its task announces it).
    kicked: Arc<AtomicBool>,
    tasks: serde_json::Map<String, serde_json::Value>,
    /// Distinguishes a reconnect under the same name.
    serial: u64,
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
    /// Connections that have not registered yet, oldest first.
    unregistered: VecDeque<(u64, Arc<Notify>)>,
}

type Shared = Arc<Mutex<Registry>>;

fn lock(reg: &Shared) -> std::sync::MutexGuard<'_, Registry> {
    // A poisoned lock only means another connection task panicked; the
    // registry itself is still consistent (every update is one insert or
    // remove), so keep serving.
    reg.lock().unwrap_or_else(|e| e.into_inner())
}

/// Whether an address is one only this machine can reach.
pub fn is_loopback(addr: &SocketAddr) -> bool {
    addr.ip().is_loopback()
}

/// Checks the listen address against the token rule: a hub reachable from
/// other machines needs a token, and a token is never empty.
pub fn check_listen(addr: &SocketAddr, token: &Option<String>) -> Result<(), String> {
    if token.as_deref().is_some_and(str::is_empty) {
        return Err(
            "an empty --token lets anyone in: give a secret of at least one character (or no --token, on loopback only)"
                .to_string(),
        );
    }
    if !is_loopback(addr) && token.is_none() {
        return Err(format!(
            "refusing to listen on {addr}: other machines could reach it; give --token SECRET (every robot must then present it) or listen on 127.0.0.1"
        ));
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
                        c.out.try_push(Arc::from(bytes));
                    }
                }
            }
        }
    }
}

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
    let n = wire::frame_len(prefix)?;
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
        Some(bytes) => wire::decode(body(&bytes)).map(Some),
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

/// Queues a frame for one client. A full queue is a burst, not yet a
/// stall: the sender waits for room up to [`HubConfig::stall`]; a client
/// whose queue stays full that long does not read and is reported stalled
/// (the sender's own traffic is slowed at most that once).
async fn deliver(out: &Outbox, bytes: Arc<[u8]>, config: &HubConfig) -> bool {
    let n = bytes.len() as u32;
    let permit = match out.room.try_acquire_many(n) {
        Ok(p) => p,
        Err(TryAcquireError::Closed) => return true,
        Err(TryAcquireError::NoPermits) => {
            match tokio::time::timeout(config.stall, out.room.acquire_many(n)).await {
                Ok(Ok(p)) => p,
                Ok(Err(_)) => return true,
                Err(_) => return false,
            }
        }
    };
    permit.forget();
    if out.tx.send(bytes).is_err() {
        // The client is gone already.
        out.room.add_permits(n as usize);
    }
    true
}

/// Sends a frame to every client but `except`; returns those that stalled.
async fn broadcast(reg: &Shared, except: &str, bytes: &Arc<[u8]>, config: &HubConfig) -> Vec<String> {
    let targets: Vec<(String, Outbox)> = lock(reg)
        .clients
        .iter()
        .filter(|(name, _)| name.as_str() != except)
        .map(|(name, c)| (name.clone(), c.out.clone()))
        .collect();
    let mut stalled = Vec::new();
    for (name, out) in targets {
        if !deliver(&out, bytes.clone(), config).await {
            stalled.push(name);
        }
    }
    stalled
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
) -> Option<(String, Option<String>)> {
    let hello = tokio::select! {
        h = tokio::time::timeout(config.hello_timeout, read_frame(reader)) => h,
        _ = evict.notified() => {
            send_now(writer, &Frame::Error { reason: "too many connections that have not said hello".into() }).await;
            return None;
        }
    };
    let reason = match hello {
        Ok(Ok(Some(Frame::Hello { name, token }))) => return Some((name, token)),
        Ok(Ok(None)) => return None,
        Ok(Ok(Some(_))) => "the first frame must be hello".to_string(),
        Ok(Err(e)) => e,
        Err(_) => "no hello in time".to_string(),
    };
    send_now(writer, &Frame::Error { reason }).await;
    None
}

/// The writer of one client: one write per frame (or per batch of frames
/// that queued up meanwhile); heartbeats when idle.
async fn write_loop(
    mut writer: tokio::net::tcp::OwnedWriteHalf,
    mut rx: mpsc::UnboundedReceiver<Arc<[u8]>>,
    room: Arc<Semaphore>,
) {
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
                                Ok(more) => batch.extend_from_slice(&more),
                                Err(_) => break,
                            }
                        }
                        (writer.write_all(&batch).await, batch.len())
                    };
                    room.add_permits(n);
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
    let Some((name, token)) = hello else { return };
    if !token_ok(&config.token, &token) {
        if config.log {
            eprintln!("hub: refused {peer}: bad token");
        }
        send_now(
            &mut writer,
            &Frame::Refused {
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
                reason: "a robot name is 1 to 64 letters, digits, `_` or `-`".into(),
            },
        )
        .await;
        return;
    }
    let (out, rx) = Outbox::new(config.queue_bytes);
    let kick = Arc::new(Notify::new());
    let kicked = Arc::new(AtomicBool::new(false));
    let registered = {
        let mut guard = lock(&reg);
        if guard.clients.contains_key(&name) {
            None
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
            out.try_push(Arc::from(welcome));
            for h in guard.held.remove(&name).unwrap_or_default() {
                out.try_push(h.bytes);
            }
            guard.clients.insert(
                name.clone(),
                Client {
                    out: out.clone(),
                    kick: kick.clone(),
                    kicked: kicked.clone(),
                    tasks: Default::default(),
                    serial,
                },
            );
            Some(serial)
        }
    };
    let Some(serial) = registered else {
        if config.log {
            eprintln!("hub: refused {peer}: the name {name} is taken");
        }
        send_now(
            &mut writer,
            &Frame::Refused {
                reason: format!("the name {name} is taken"),
            },
        )
        .await;
        return;
    };
    if config.log {
        eprintln!("hub: {name} joined from {peer}");
    }
    let writer_task = tokio::spawn(write_loop(writer, rx, out.room.clone()));
    announce(&reg, &name, true, None, &config).await;
    let reason = tokio::select! {
        r = serve_client(&mut reader, &name, &out, &reg, &config) => r,
        _ = kick.notified() => Some("it does not read its messages".to_string()),
    };
    if let Some(r) = &reason {
        if let Ok(bytes) = wire::encode(&Frame::Error { reason: r.clone() }) {
            out.try_push(Arc::from(bytes));
        }
    }
    drop(out);
    let removed = {
        let mut guard = lock(&reg);
        match guard.clients.get(&name) {
            Some(c) if c.serial == serial => {
                guard.clients.remove(&name);
                true
            }
            _ => kicked.load(Ordering::SeqCst),
        }
    };
    // Let the writer flush the last error, then close.
    let writer_abort = writer_task.abort_handle();
    if tokio::time::timeout(Duration::from_secs(1), writer_task)
        .await
        .is_err()
    {
        // Still stuck writing to a client that does not read.
        writer_abort.abort();
    }
    if removed {
        if config.log {
            eprintln!(
                "hub: {name} left{}",
                reason.as_ref().map(|r| format!(" ({r})")).unwrap_or_default()
            );
        }
        announce(&reg, &name, false, reason, &config).await;
    }
}

/// Tells every other robot that `name` joined or left.
async fn announce(reg: &Shared, name: &str, joined: bool, reason: Option<String>, config: &HubConfig) {
    if let Ok(bytes) = wire::encode(&Frame::Presence {
        robot: name.to_string(),
        joined,
        reason,
    }) {
        let stalled = broadcast(reg, name, &Arc::from(bytes), config).await;
        drop_clients(reg, &stalled, config);
    }
}

/// Reads and routes one client's frames; returns why it ended (`None`
/// for a clean goodbye or close).
async fn serve_client(
    reader: &mut ReadSide,
    name: &str,
    own: &Outbox,
    reg: &Shared,
    config: &HubConfig,
) -> Option<String> {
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
                        return Some(format!("silent for {} s", config.silence.as_secs_f64()));
                    }
                    silence.as_mut().reset(due);
                }
            }
        };
        let bytes: Arc<[u8]> = match bytes {
            Err(e) => return Some(e),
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
                    route_bytes(name, to, &head.kind.0, bytes.clone(), own, reg, config).await;
                    continue;
                }
            }
        }
        let frame = match wire::decode(body(&bytes)) {
            Ok(f) => f,
            Err(e) => return Some(e),
        };
        match frame {
            Frame::Heartbeat => {}
            Frame::Bye => return None,
            Frame::Msg(mut m) => {
                // A robot speaks only for itself.
                m.from = name.to_string();
                if config.log_messages {
                    eprintln!("hub: {} -> {} {}", m.from, m.to.as_deref().unwrap_or("*"), m.kind);
                }
                route(m, own, reg, config).await;
            }
            Frame::Offer { tasks } => {
                if let Some(c) = lock(reg).clients.get_mut(name) {
                    c.tasks = tasks;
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
                    own.try_push(Arc::from(bytes));
                }
            }
            other => {
                return Some(format!("unexpected {} frame", frame_name(&other)));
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
        Frame::Offer { .. } => "offer",
        Frame::Query { .. } => "query",
        Frame::Directory { .. } => "directory",
        Frame::Presence { .. } => "presence",
        Frame::Undelivered { .. } => "undelivered",
        Frame::Heartbeat => "heartbeat",
        Frame::Error { .. } => "error",
        Frame::Bye => "bye",
    }
}

/// Where a directed message goes.
enum Target {
    Client(Outbox),
    /// A declared robot that is not connected: the message waits.
    Hold,
    Absent,
}

/// Routes a message the hub decoded (and may have changed): watchers see
/// it, then it goes on encoded again.
async fn route(m: Message, own: &Outbox, reg: &Shared, config: &HubConfig) {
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
                None => guard.clients.keys().filter(|n| **n != from).cloned().collect(),
            }
        };
        if let Some(hook) = &config.on_message {
            (hook.0)(&m, &receivers);
        }
        if let Some(log) = &config.record {
            if let Ok(mut log) = log.lock() {
                log.push((m.clone(), receivers));
            }
        }
    }
    let Ok(bytes) = wire::encode(&Frame::Msg(m)) else {
        return;
    };
    route_bytes(&from, to.as_deref(), &kind, Arc::from(bytes), own, reg, config).await;
}

/// Sends an encoded msg frame from `from` on: to `to`, or to every other
/// robot when `to` is `None`.
async fn route_bytes(
    from: &str,
    to: Option<&str>,
    kind: &str,
    bytes: Arc<[u8]>,
    own: &Outbox,
    reg: &Shared,
    config: &HubConfig,
) {
    let Some(target) = to else {
        let stalled = broadcast(reg, from, &bytes, config).await;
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
            if !deliver(&out, bytes, config).await {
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
                own.try_push(Arc::from(err));
            }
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
