//! The message hub (`rsx hub`): robots connect over TCP, register by name,
//! and the hub routes their messages — to one robot or to all others.
//!
//! It is built to keep live robots talking whatever other clients do: a
//! client that sends garbage or an oversized frame gets an error and is
//! disconnected; one that says nothing for [`HubConfig::silence`] is dropped
//! (heartbeats keep live robots in); one that does not read its messages
//! is dropped when its queue is full, so it never slows the others. Joins
//! and leaves are broadcast as presence frames.

use std::collections::HashMap;
use std::net::SocketAddr;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use subtle::ConstantTimeEq;
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::{TcpListener, TcpStream};
use tokio::sync::mpsc;

use crate::net::wire::{self, Frame, Message};

/// How the hub behaves.
#[derive(Clone, Debug)]
pub struct HubConfig {
    /// When set, every robot must present this token.
    pub token: Option<String>,
    /// A client silent this long is disconnected.
    pub silence: Duration,
    /// Time a new client has to register.
    pub hello_timeout: Duration,
    /// Frames queued for one client.
    pub queue: usize,
    /// How long a client's queue may stay full before it counts as stalled
    /// (it does not read) and is disconnected.
    pub stall: Duration,
    /// Print joins, leaves and refusals (and messages, if `log_messages`).
    pub log: bool,
    pub log_messages: bool,
    /// When set, every routed message and its receivers are recorded here
    /// (a real-time scenario draws its timeline from it).
    pub record: Option<MessageLog>,
}

/// Routed messages, in order, each with the names it went to.
pub type MessageLog = Arc<Mutex<Vec<(Message, Vec<String>)>>>;

impl Default for HubConfig {
    fn default() -> Self {
        HubConfig {
            token: None,
            silence: Duration::from_secs(5),
            hello_timeout: Duration::from_secs(5),
            queue: 4096,
            stall: Duration::from_millis(500),
            log: false,
            log_messages: false,
            record: None,
        }
    }
}

struct Client {
    tx: mpsc::Sender<Arc<[u8]>>,
    /// Wakes the client's connection task to hang up (it stalled).
    kick: Arc<tokio::sync::Notify>,
    tasks: serde_json::Map<String, serde_json::Value>,
    /// Distinguishes a reconnect under the same name.
    serial: u64,
}

#[derive(Default)]
struct Registry {
    clients: HashMap<String, Client>,
    next_serial: u64,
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
/// other machines needs a token.
pub fn check_listen(addr: &SocketAddr, token: &Option<String>) -> Result<(), String> {
    if !is_loopback(addr) && token.is_none() {
        return Err(format!(
            "refusing to listen on {addr}: other machines could reach it; give --token SECRET (every robot must then present it) or listen on 127.0.0.1"
        ));
    }
    Ok(())
}

/// Serves robots on `listener` until the task is dropped.
pub async fn serve(listener: TcpListener, config: HubConfig) {
    let reg: Shared = Arc::new(Mutex::new(Registry::default()));
    let config = Arc::new(config);
    loop {
        let (stream, peer) = match listener.accept().await {
            Ok(x) => x,
            Err(_) => {
                // Out of file descriptors and the like: back off a little.
                tokio::time::sleep(Duration::from_millis(50)).await;
                continue;
            }
        };
        let reg = reg.clone();
        let config = config.clone();
        tokio::spawn(async move {
            handle(stream, peer, reg, config).await;
        });
    }
}

async fn read_frame(stream: &mut tokio::net::tcp::OwnedReadHalf) -> Result<Option<Frame>, String> {
    let mut prefix = [0u8; 4];
    match stream.read_exact(&mut prefix).await {
        Ok(_) => {}
        Err(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => return Ok(None),
        Err(e) => return Err(e.to_string()),
    }
    let n = wire::frame_len(prefix)?;
    let mut body = vec![0u8; n];
    stream.read_exact(&mut body).await.map_err(|e| e.to_string())?;
    wire::decode(&body).map(Some)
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
            want.len() == got.len() && bool::from(want.as_bytes().ct_eq(got.as_bytes()))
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
async fn deliver(tx: &mpsc::Sender<Arc<[u8]>>, bytes: Arc<[u8]>, config: &HubConfig) -> bool {
    match tx.try_send(bytes) {
        Ok(()) => true,
        Err(mpsc::error::TrySendError::Closed(_)) => true,
        Err(mpsc::error::TrySendError::Full(bytes)) => {
            matches!(
                tokio::time::timeout(config.stall, tx.send(bytes)).await,
                Ok(Ok(())) | Ok(Err(_))
            )
        }
    }
}

/// Sends a frame to every client but `except`; returns those that stalled.
async fn broadcast(reg: &Shared, except: &str, bytes: &Arc<[u8]>, config: &HubConfig) -> Vec<String> {
    let targets: Vec<(String, mpsc::Sender<Arc<[u8]>>)> = lock(reg)
        .clients
        .iter()
        .filter(|(name, _)| name.as_str() != except)
        .map(|(name, c)| (name.clone(), c.tx.clone()))
        .collect();
    let mut stalled = Vec::new();
    for (name, tx) in targets {
        if !deliver(&tx, bytes.clone(), config).await {
            stalled.push(name);
        }
    }
    stalled
}

fn drop_clients(reg: &Shared, names: &[String], config: &HubConfig) {
    if names.is_empty() {
        return;
    }
    let mut guard = lock(reg);
    for n in names {
        if let Some(c) = guard.clients.remove(n) {
            c.kick.notify_one();
            if config.log {
                eprintln!("hub: {n} dropped: it does not read its messages");
            }
        }
    }
}

async fn handle(stream: TcpStream, peer: SocketAddr, reg: Shared, config: Arc<HubConfig>) {
    let _ = stream.set_nodelay(true);
    let (mut reader, mut writer) = stream.into_split();
    let hello = tokio::time::timeout(config.hello_timeout, read_frame(&mut reader)).await;
    let (name, token) = match hello {
        Ok(Ok(Some(Frame::Hello { name, token }))) => (name, token),
        Ok(Ok(None)) => return,
        Ok(Ok(Some(_))) => {
            send_now(
                &mut writer,
                &Frame::Error {
                    reason: "the first frame must be hello".into(),
                },
            )
            .await;
            return;
        }
        Ok(Err(e)) => {
            send_now(&mut writer, &Frame::Error { reason: e }).await;
            return;
        }
        Err(_) => {
            send_now(
                &mut writer,
                &Frame::Error {
                    reason: "no hello in time".into(),
                },
            )
            .await;
            return;
        }
    };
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
    let (tx, mut rx) = mpsc::channel::<Arc<[u8]>>(config.queue);
    let kick = Arc::new(tokio::sync::Notify::new());
    let registered = {
        let mut guard = lock(&reg);
        if guard.clients.contains_key(&name) {
            None
        } else {
            guard.next_serial += 1;
            let serial = guard.next_serial;
            let others: Vec<String> = guard.clients.keys().cloned().collect();
            guard.clients.insert(
                name.clone(),
                Client {
                    tx: tx.clone(),
                    kick: kick.clone(),
                    tasks: Default::default(),
                    serial,
                },
            );
            Some((serial, others))
        }
    };
    let (serial, others) = match registered {
        Some(x) => x,
        None => {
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
        }
    };
    if config.log {
        eprintln!("hub: {name} joined from {peer}");
    }
    // The writer: one write per frame; heartbeats when idle.
    let writer_task = tokio::spawn(async move {
        let mut beat = tokio::time::interval(Duration::from_secs(1));
        loop {
            tokio::select! {
                next = rx.recv() => match next {
                    Some(bytes) => {
                        // Frames that queued up meanwhile go out in the same
                        // write (each frame is still written whole).
                        let result = if rx.is_empty() {
                            writer.write_all(&bytes).await
                        } else {
                            let mut batch = bytes.to_vec();
                            while batch.len() < 256 * 1024 {
                                match rx.try_recv() {
                                    Ok(more) => batch.extend_from_slice(&more),
                                    Err(_) => break,
                                }
                            }
                            writer.write_all(&batch).await
                        };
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
    });
    let _ = tx
        .send(Arc::from(
            wire::encode(&Frame::Welcome {
                name: name.clone(),
                robots: others,
            })
            .unwrap_or_default(),
        ))
        .await;
    if let Ok(bytes) = wire::encode(&Frame::Presence {
        robot: name.clone(),
        joined: true,
    }) {
        let stalled = broadcast(&reg, &name, &Arc::from(bytes), &config).await;
        drop_clients(&reg, &stalled, &config);
    }
    let reason = tokio::select! {
        r = serve_client(&mut reader, &name, &tx, &reg, &config) => r,
        _ = kick.notified() => Some("it does not read its messages".to_string()),
    };
    if let Some(r) = &reason {
        if let Ok(bytes) = wire::encode(&Frame::Error { reason: r.clone() }) {
            let _ = tx.try_send(Arc::from(bytes));
        }
    }
    drop(tx);
    let removed = {
        let mut guard = lock(&reg);
        match guard.clients.get(&name) {
            Some(c) if c.serial == serial => {
                guard.clients.remove(&name);
                true
            }
            _ => false,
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
                reason.map(|r| format!(" ({r})")).unwrap_or_default()
            );
        }
        if let Ok(bytes) = wire::encode(&Frame::Presence {
            robot: name.clone(),
            joined: false,
        }) {
            let stalled = broadcast(&reg, &name, &Arc::from(bytes), &config).await;
            drop_clients(&reg, &stalled, &config);
        }
    }
}

/// Reads and routes one client's frames; returns why it ended (`None`
/// for a clean goodbye or close).
async fn serve_client(
    reader: &mut tokio::net::tcp::OwnedReadHalf,
    name: &str,
    own: &mpsc::Sender<Arc<[u8]>>,
    reg: &Shared,
    config: &HubConfig,
) -> Option<String> {
    loop {
        let frame = match tokio::time::timeout(config.silence, read_frame(reader)).await {
            Err(_) => return Some(format!("silent for {} s", config.silence.as_secs())),
            Ok(Err(e)) => return Some(e),
            Ok(Ok(None)) => return None,
            Ok(Ok(Some(f))) => f,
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
                    let _ = own.try_send(Arc::from(bytes));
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
        Frame::Heartbeat => "heartbeat",
        Frame::Error { .. } => "error",
        Frame::Bye => "bye",
    }
}

async fn route(m: Message, own: &mpsc::Sender<Arc<[u8]>>, reg: &Shared, config: &HubConfig) {
    let from = m.from.clone();
    let to = m.to.clone();
    if let Some(log) = &config.record {
        let receivers: Vec<String> = match &to {
            Some(t) => lock(reg)
                .clients
                .contains_key(t)
                .then(|| t.clone())
                .into_iter()
                .collect(),
            None => lock(reg)
                .clients
                .keys()
                .filter(|n| **n != from)
                .cloned()
                .collect(),
        };
        if let Ok(mut log) = log.lock() {
            log.push((m.clone(), receivers));
        }
    }
    let Ok(bytes) = wire::encode(&Frame::Msg(m)) else {
        return;
    };
    let bytes: Arc<[u8]> = Arc::from(bytes);
    match to {
        None => {
            let stalled = broadcast(reg, &from, &bytes, config).await;
            drop_clients(reg, &stalled, config);
        }
        Some(target) => {
            let tx = lock(reg).clients.get(&target).map(|c| c.tx.clone());
            match tx {
                Some(tx) => {
                    if !deliver(&tx, bytes, config).await {
                        drop_clients(reg, &[target], config);
                    }
                }
                None => {
                    if let Ok(err) = wire::encode(&Frame::Error {
                        reason: format!("no robot named {target} is connected"),
                    }) {
                        let _ = own.try_send(Arc::from(err));
                    }
                }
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
        let std_listener =
            std::net::TcpListener::bind(addr).map_err(|e| format!("cannot listen on {addr}: {e}"))?;
        let local = std_listener.local_addr().map_err(|e| e.to_string())?;
        check_listen(&local, &config.token)?;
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

/// `rsx hub`: serves until killed. Returns an exit code.
pub fn run_hub(listen: &str, config: HubConfig) -> i32 {
    let addr: SocketAddr = match listen.parse() {
        Ok(a) => a,
        Err(_) => {
            eprintln!("error: `{listen}` is not an address like 127.0.0.1:7070");
            return crate::run::EXIT_USAGE;
        }
    };
    if let Err(e) = check_listen(&addr, &config.token) {
        eprintln!("error: {e}");
        return crate::run::EXIT_USAGE;
    }
    let rt = match tokio::runtime::Builder::new_current_thread().enable_all().build() {
        Ok(rt) => rt,
        Err(e) => {
            eprintln!("error: cannot start the hub: {e}");
            return crate::run::EXIT_ERROR;
        }
    };
    rt.block_on(async move {
        match TcpListener::bind(addr).await {
            Ok(listener) => {
                let shown = listener.local_addr().map(|a| a.to_string()).unwrap_or_default();
                eprintln!("hub: listening on {shown}");
                serve(listener, config).await;
                crate::run::EXIT_OK
            }
            Err(e) => {
                eprintln!("error: cannot listen on {addr}: {e}");
                crate::run::EXIT_ERROR
            }
        }
    })
}
