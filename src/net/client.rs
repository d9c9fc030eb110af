//! [`TcpLink`]: a robot's blocking connection to the embedded hub over TCP.
//!
//! The program reads the connection itself while it waits in `recv`; the
//! rest of the time a session thread reads frames into the robot's bounded
//! [`Inbox`] (a `halt` stops the program the moment it arrives, even in
//! the middle of a motion), woken by a [`Watch`] only while the program is
//! not reading; a heartbeat thread keeps the robot known to the hub. Every
//! frame is one write, with a write timeout, so a sender never blocks for
//! long on a hub that does not read.
//!
//! The hub sends a heartbeat every second: when nothing at all comes for
//! [`SILENCE`] (three heartbeats) the hub counts as gone, the program hears
//! `No connection` once, and the link reconnects by itself with a growing
//! delay ([`BACKOFF_MIN`] doubling to [`BACKOFF_MAX`]), registering under
//! the same name and offering the same tasks again.
//!
//! The link keeps a directory of the robots that are connected and of the
//! robots the hub expects, so sending to a name that is neither is an
//! error at once, without a round trip.
//!
//! Every message but a periodic `position` report goes at least once: it
//! is numbered within this link's session and kept until the hub
//! acknowledges it, and what was not acknowledged when a connection is
//! lost is sent again, in order, on the next one. The hub routes each
//! number once; a receiver drops a copy all the same (after a hub
//! restart the new hub cannot know what the old one routed).
//!
//! The others' broadcast `position` reports are not sent to the robot
//! until the program first waits for a message (`Frame::Reports`): nobody
//! would take them before, and they are most of a fleet's traffic.
//!
//! Uses `net::wire`, `net::inbox`, `net::link`, `net::watch`.

use std::collections::{HashMap, HashSet, VecDeque};
use std::io::Write;
use std::net::{Shutdown, TcpStream, ToSocketAddrs};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::task::Poll;
use std::time::{Duration, Instant};

use crate::net::halt::HaltSignal;
use crate::net::inbox::{self, Inbox, Stats, SLICE};
use crate::net::link::{LastError, Link, LinkError, Received, Tasks};
use crate::net::readable::Readable;
use crate::net::tasks::{Busy, TaskBoard};
use crate::net::watch::{self, Waiter, Watch};
use crate::net::wire::{self, Frame, Message, Refusal};

/// How long connecting and registering may take.
const CONNECT_TIMEOUT: Duration = Duration::from_secs(3);
/// Heartbeat period (the hub's too).
pub const HEARTBEAT: Duration = Duration::from_secs(1);
/// A hub that sends nothing for this long counts as gone.
pub const SILENCE: Duration = Duration::from_secs(3);
/// A write that takes longer than this ends the connection.
const WRITE_TIMEOUT: Duration = Duration::from_secs(2);
/// Messages that may wait for the hub's acknowledgement, at most: past
/// this a send fails (the hub is not taking them).
pub const UNACKED_MAX: usize = 10_000;
/// How long closing waits for the hub to acknowledge what was sent.
const CLOSE_WAIT: Duration = Duration::from_millis(500);
/// First and longest delay between reconnection attempts.
pub const BACKOFF_MIN: Duration = Duration::from_millis(100);
pub const BACKOFF_MAX: Duration = Duration::from_secs(2);

use crate::sync::{lock, Wake};

/// Why a connection to the hub was not made.
#[derive(Debug, thiserror::Error)]
enum HandshakeError {
    /// The hub answered the hello with a refusal (its code and reason).
    #[error("the hub refused {name}: {reason}")]
    Refused {
        name: String,
        code: Refusal,
        reason: String,
    },
    /// It could not be made; the message says why.
    #[error("{0}")]
    Failed(String),
}

impl HandshakeError {
    /// Whether trying again cannot help: the hub refused what will not
    /// change (the token).
    fn is_final(&self) -> bool {
        matches!(self, HandshakeError::Refused { code, .. } if code.is_final())
    }
}

/// A failure that is only a message.
impl From<String> for HandshakeError {
    fn from(message: String) -> HandshakeError {
        HandshakeError::Failed(message)
    }
}

/// Describes an I/O error the way a user should read it (a read timeout is
/// a silent hub, not "Resource temporarily unavailable").
fn io_reason(e: &std::io::Error, what: &str) -> String {
    match e.kind() {
        std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut => match what {
            "read" => format!(
                "the hub is silent (nothing for {} s, not even a heartbeat)",
                SILENCE.as_secs()
            ),
            _ => format!(
                "the hub does not take data (a write took over {} s)",
                WRITE_TIMEOUT.as_secs()
            ),
        },
        std::io::ErrorKind::UnexpectedEof => "the hub closed the connection".to_string(),
        _ => format!("{e}"),
    }
}

#[derive(Default)]
struct Directory {
    connected: HashSet<String>,
    declared: HashSet<String>,
    /// The newest session each robot's presence named: news of an older
    /// one is stale.
    sessions: HashMap<String, u64>,
}

struct Shared {
    name: String,
    addr: String,
    token: Option<String>,
    inbox: Inbox,
    /// The current connection (write side), `None` while down.
    writer: Mutex<Option<TcpStream>>,
    up: AtomicBool,
    closing: AtomicBool,
    /// Set with `closing`; wakes the threads that pause.
    closed: Mutex<bool>,
    closed_cv: Condvar,
    dir: Mutex<Directory>,
    /// Answers to directory queries.
    answers: Mutex<VecDeque<(String, bool, Tasks)>>,
    answered: Condvar,
    /// Why the connection went down, why reconnecting failed, or a message
    /// that could not be delivered.
    last_error: Mutex<Option<LastError>>,
    /// What this robot offered (offered again after a reconnect).
    offered: Mutex<Option<Tasks>>,
    board: TaskBoard,
    /// The current connection's read side, `None` while down. The program
    /// reads it itself while it waits in `recv` (no hand-over between
    /// threads on the way in); the background reader reads it otherwise.
    rd: Mutex<Option<Reader>>,
    in_recv: AtomicBool,
    /// Wakes the background reader for data while the program is not in
    /// `recv`.
    watch: Watch,
    /// The program's sleep in `recv` once nothing came for a slice: woken
    /// by data or by the interrupt.
    readable: Readable,
    born: Instant,
    /// When the hub was last heard, ms after `born`.
    last_heard: AtomicU64,
    /// Messages the program read itself in `recv` (the inbox counts the
    /// others), and connections made again after a loss.
    received: AtomicU64,
    reconnects: AtomicU64,
    /// A secret of this link's own, in every hello: the hub keeps a lost
    /// connection's name for the robot that presents it again.
    resume: String,
    /// This link's session, the number of its next tracked message, and
    /// the tracked messages the hub has not acknowledged (encoded).
    session: String,
    next_n: AtomicU64,
    unacked: Mutex<VecDeque<(u64, Arc<[u8]>)>>,
    /// Each sender's session and the last tracked number taken from it.
    seen: Mutex<HashMap<String, (String, u64)>>,
    /// Set the first time the program waits for a message: from then on
    /// the hub sends this robot the others' broadcast `position` reports
    /// (before, nobody would take them).
    reads: AtomicBool,
}

/// A raise of the program's interrupt ends a wait for the hub's answer
/// or for a message at once (each is one sleep to its deadline).
impl Wake for Shared {
    fn wake(&self) {
        // Under the lock: a wait between its look at the flag and its
        // sleep is not missed.
        drop(lock(&self.answers));
        self.answered.notify_all();
        self.readable.wake();
    }
}

impl Shared {
    fn write(&self, frame: &Frame) -> Result<(), LinkError> {
        self.write_bytes(&wire::encode(frame)?)
    }

    fn write_bytes(&self, bytes: &[u8]) -> Result<(), LinkError> {
        let mut w = lock(&self.writer);
        let Some(s) = w.as_mut() else {
            return Err(self.no_connection());
        };
        if let Err(e) = s.write_all(bytes) {
            // A part of the frame may be out: this connection is done.
            let _ = s.shutdown(Shutdown::Both);
            *w = None;
            self.up.store(false, Ordering::SeqCst);
            let reason = io_reason(&e, "write");
            self.set_error(LastError::Lost(reason.clone()));
            return Err(LinkError::NoConnection(Some(format!(
                "cannot send to the hub: {reason}"
            ))));
        }
        Ok(())
    }

    fn no_connection(&self) -> LinkError {
        LinkError::down(lock(&self.last_error).as_ref())
    }

    fn set_error(&self, e: LastError) {
        *lock(&self.last_error) = Some(e);
    }

    /// Connects, registers and installs the new connection.
    fn handshake(&self) -> Result<(), HandshakeError> {
        let addr = &self.addr;
        let target = addr
            .to_socket_addrs()
            .map_err(|e| format!("bad hub address `{addr}`: {e}"))?
            .next()
            .ok_or_else(|| format!("bad hub address `{addr}`"))?;
        let stream = TcpStream::connect_timeout(&target, CONNECT_TIMEOUT)
            .map_err(|e| format!("cannot reach the hub at {addr}: {e}"))?;
        let _ = stream.set_nodelay(true);
        stream
            .set_write_timeout(Some(WRITE_TIMEOUT))
            .map_err(|e| e.to_string())?;
        stream
            .set_read_timeout(Some(CONNECT_TIMEOUT))
            .map_err(|e| e.to_string())?;
        let mut writer = stream.try_clone().map_err(|e| e.to_string())?;
        let reads = self.reads.load(Ordering::SeqCst);
        let hello = wire::encode(&Frame::Hello {
            name: self.name.clone(),
            token: self.token.clone(),
            resume: Some(self.resume.clone()),
            reports: Some(reads),
        })?;
        writer
            .write_all(&hello)
            .map_err(|e| format!("cannot send to the hub at {addr}: {}", io_reason(&e, "write")))?;
        let mut reader = stream;
        let (robots, declared) = match wire::read_frame(&mut reader) {
            Ok(Some(Frame::Welcome { robots, declared, .. })) => (robots, declared),
            Ok(Some(Frame::Refused { code, reason })) => {
                return Err(HandshakeError::Refused {
                    name: self.name.clone(),
                    code,
                    reason,
                })
            }
            Ok(Some(Frame::Error { reason, .. })) => return Err(format!("the hub said: {reason}").into()),
            Ok(_) => return Err(format!("{addr} did not answer as a hub").into()),
            Err(e) if e.timed_out() => {
                return Err(format!(
                    "no answer from the hub at {addr} within {} s",
                    CONNECT_TIMEOUT.as_secs()
                )
                .into())
            }
            Err(e) => return Err(format!("no answer from the hub at {addr}: {e}").into()),
        };
        reader
            .set_read_timeout(Some(SILENCE))
            .map_err(|e| e.to_string())?;
        {
            let mut d = lock(&self.dir);
            d.connected = robots.into_iter().collect();
            d.declared = declared.into_iter().collect();
        }
        self.heard();
        self.watch.attach(&reader);
        *lock(&self.rd) = Some(Reader {
            buf: std::io::BufReader::with_capacity(64 * 1024, reader),
            current: Some(SILENCE),
        });
        {
            // What the hub has not acknowledged goes again, in order, before
            // anything sent from now on (sends wait for this lock).
            let mut w = lock(&self.writer);
            let again: Vec<Arc<[u8]>> = lock(&self.unacked).iter().map(|(_, b)| b.clone()).collect();
            let mut writer = writer;
            for b in again {
                writer
                    .write_all(&b)
                    .map_err(|e| format!("cannot send to the hub at {addr}: {}", io_reason(&e, "write")))?;
            }
            *w = Some(writer);
        }
        self.up.store(true, Ordering::SeqCst);
        // A program in `recv` hands the connection over when it is done.
        if !self.in_recv.load(Ordering::SeqCst) && !self.watch.arm() {
            self.watch.wake();
        }
        if let Some(tasks) = lock(&self.offered).clone() {
            // The handshake's error is its message (the session thread
            // records it).
            self.write(&Frame::Offer { tasks }).map_err(|e| e.to_string())?;
        }
        // The program began reading while this connection was made.
        if !reads && self.reads.load(Ordering::SeqCst) {
            self.write(&Frame::Reports).map_err(|e| e.to_string())?;
        }
        Ok(())
    }

    /// Handles one frame that is not a message; `Err` when it ends the
    /// connection.
    fn control(&self, frame: Frame) -> Result<(), String> {
        match frame {
            Frame::Directory {
                robot,
                connected,
                tasks,
            } => {
                lock(&self.answers).push_back((robot, connected, tasks));
                self.answered.notify_all();
            }
            Frame::Presence {
                robot,
                joined,
                session,
                ..
            } => {
                let mut d = lock(&self.dir);
                if let Some(s) = session {
                    if d.sessions.get(&robot).is_some_and(|cur| s < *cur) {
                        return Ok(());
                    }
                    d.sessions.insert(robot.clone(), s);
                }
                if joined {
                    d.connected.insert(robot);
                } else {
                    self.board.gone(&robot);
                    d.connected.remove(&robot);
                }
            }
            Frame::Undelivered { reason, .. } => self.set_error(LastError::Other(reason)),
            Frame::Ack { session, n } if session == self.session => {
                let mut u = lock(&self.unacked);
                while u.front().is_some_and(|(m, _)| *m <= n) {
                    u.pop_front();
                }
            }
            Frame::Error { code, reason } => {
                if code.ends_connection() {
                    return Err(format!("the hub said: {reason}"));
                }
                // No code this robot knows: an older hub's word on a message
                // to a robot that was not there (it kept the connection), or
                // a newer hub's. Kept as the last error; if the hub hangs up,
                // reading finds out.
                self.set_error(LastError::Other(reason));
            }
            _ => {}
        }
        Ok(())
    }

    /// Reads the next frame from the connection, waiting up to `wait` for
    /// its first byte (the rest of a frame, written in one piece, follows
    /// at once). `Ok(None)`: nothing came in time.
    fn read_next(&self, r: &mut Reader, wait: Duration) -> Result<Option<(Frame, usize)>, String> {
        use std::io::BufRead;
        if r.buf.buffer().is_empty() {
            // In slices, so that an interrupt ends the wait soon.
            r.timeout(wait.clamp(Duration::from_millis(1), SLICE));
            match r.buf.fill_buf() {
                Ok([]) => return Err("the hub closed the connection".into()),
                Ok(_) => {}
                // A signal (a stop and continue, SIGSTOP/SIGCONT, makes a
                // read with a timeout fail so) is not a lost connection.
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => return Ok(None),
                Err(e)
                    if matches!(
                        e.kind(),
                        std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                    ) =>
                {
                    if self.silent_for() >= SILENCE {
                        return Err(io_reason(&e, "read"));
                    }
                    return Ok(None);
                }
                Err(e) => return Err(io_reason(&e, "read")),
            }
        }
        r.timeout(SILENCE);
        let got = read_sized(&mut r.buf)?.ok_or_else(|| "the hub closed the connection".to_string())?;
        self.heard();
        Ok(Some(got))
    }

    /// How long the hub has said nothing.
    fn silent_for(&self) -> Duration {
        let last = self.last_heard.load(Ordering::Relaxed);
        Duration::from_millis(
            self.born.elapsed().as_millis() as u64 - last.min(self.born.elapsed().as_millis() as u64),
        )
    }

    fn heard(&self) {
        self.last_heard
            .store(self.born.elapsed().as_millis() as u64, Ordering::Relaxed);
    }

    /// The background reader of one connection: it reads only while the
    /// program is not itself reading in `recv`, queues messages in the
    /// inbox, and returns why the connection ended.
    fn read_in_background(&self, waiter: &mut Waiter) -> String {
        loop {
            if self.closing.load(Ordering::SeqCst) {
                return "closed".into();
            }
            if lock(&self.rd).is_none() {
                return "the connection ended".into();
            }
            let woken = waiter.wait(Duration::from_millis(500));
            if self.closing.load(Ordering::SeqCst) {
                return "closed".into();
            }
            if self.in_recv.load(Ordering::SeqCst) {
                continue;
            }
            if !woken {
                if self.silent_for() >= SILENCE {
                    return io_reason(&std::io::ErrorKind::TimedOut.into(), "read");
                }
                continue;
            }
            if let Err(e) = self.read_available() {
                return e;
            }
        }
    }

    /// Reads a frame the connection has while the program does not read
    /// it, and any more already buffered; then waits to be told of more.
    fn read_available(&self) -> Result<(), String> {
        let mut first = true;
        loop {
            let mut guard = lock(&self.rd);
            let Some(r) = guard.as_mut() else {
                return Err("the connection ended".into());
            };
            if self.in_recv.load(Ordering::SeqCst) || (!first && r.buf.buffer().is_empty()) {
                break;
            }
            first = false;
            match self.read_next(r, Duration::from_millis(1))? {
                Some((Frame::Msg(m), size)) => {
                    // Into the inbox before the read side is free again, so
                    // a `recv` reading it next cannot overtake this message.
                    self.board.note(&m);
                    self.inbox.push(m, size);
                }
                Some((Frame::Tracked { session, n, msg }, size)) => match self.first_copy(session, n, msg) {
                    Some(m) => {
                        self.board.note(&m);
                        self.inbox.push(m, size);
                    }
                    None => self.inbox.duplicate(),
                },
                Some((frame, _)) => {
                    drop(guard);
                    self.control(frame)?;
                }
                None => break,
            }
        }
        self.watch.rearm();
        Ok(())
    }

    /// A tracked message the first time its number comes from its sender's
    /// session; `None` for a copy.
    fn first_copy(&self, session: String, n: u64, m: Message) -> Option<Message> {
        let mut seen = lock(&self.seen);
        match seen.get_mut(&m.from) {
            Some(last) if last.0 == session => {
                if n <= last.1 {
                    return None;
                }
                last.1 = n;
            }
            _ => {
                seen.insert(m.from.clone(), (session, n));
            }
        }
        Some(m)
    }

    fn down(&self, reason: &str) {
        let was_up = self.up.swap(false, Ordering::SeqCst);
        self.watch.detach();
        if let Some(s) = lock(&self.writer).take() {
            let _ = s.shutdown(Shutdown::Both);
        }
        *lock(&self.rd) = None;
        // The background reader notices at once.
        self.watch.wake();
        if was_up && !self.closing.load(Ordering::SeqCst) {
            self.set_error(LastError::Lost(reason.to_string()));
        }
    }

    /// Sleeps up to `d`, woken at once when the link is closed; returns
    /// false when it was. One wake-up per pause, not one per slice: a
    /// fleet of robot processes on one machine pays for every wake-up of
    /// each (a 20 ms slice was 50 a second per robot, 10 000 for 200).
    fn pause(&self, d: Duration) -> bool {
        let end = Instant::now() + d;
        let mut closed = lock(&self.closed);
        while !*closed {
            let left = end.saturating_duration_since(Instant::now());
            if left.is_zero() {
                break;
            }
            closed = crate::sync::wait_timeout(&self.closed_cv, closed, left);
        }
        !*closed
    }
}

/// Reads one frame and its size on the wire.
fn read_sized(r: &mut impl std::io::Read) -> Result<Option<(Frame, usize)>, String> {
    let mut prefix = [0u8; 4];
    match r.read_exact(&mut prefix) {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => return Ok(None),
        Err(e) => return Err(io_reason(&e, "read")),
    }
    let n = wire::frame_len(prefix).map_err(|e| e.to_string())?;
    let mut body = vec![0u8; n];
    r.read_exact(&mut body).map_err(|e| io_reason(&e, "read"))?;
    wire::decode(&body)
        .map(|f| Some((f, n + 4)))
        .map_err(|e| e.to_string())
}

/// The session: read in the background until the connection is lost,
/// then reconnect with backoff, until the link is closed.
fn session(shared: Arc<Shared>, mut waiter: Waiter) {
    loop {
        let reason = shared.read_in_background(&mut waiter);
        shared.down(&reason);
        let mut delay = BACKOFF_MIN;
        loop {
            if !shared.pause(delay) {
                return;
            }
            match shared.handshake() {
                Ok(()) => {
                    shared.reconnects.fetch_add(1, Ordering::Relaxed);
                    break;
                }
                Err(e) => {
                    let fatal = e.is_final();
                    shared.set_error(LastError::Lost(e.to_string()));
                    if fatal {
                        return;
                    }
                    delay = (delay * 2).min(BACKOFF_MAX);
                }
            }
        }
    }
}

/// The read side of a connection, buffered, with its current timeout.
struct Reader {
    buf: std::io::BufReader<TcpStream>,
    current: Option<Duration>,
}

impl Reader {
    fn timeout(&mut self, d: Duration) {
        if self.current != Some(d) {
            let _ = self.buf.get_ref().set_read_timeout(Some(d));
            self.current = Some(d);
        }
    }
}

pub struct TcpLink {
    shared: Arc<Shared>,
}

impl TcpLink {
    /// Connects to the hub at `addr` and registers as `name`.
    pub fn connect(
        addr: &str,
        name: &str,
        token: Option<String>,
        halt: HaltSignal,
    ) -> Result<TcpLink, LinkError> {
        Self::connect_with(addr, name, token, halt, inbox::DEFAULT_LIMIT)
    }

    /// [`connect`](Self::connect) with an inbox of `limit` bytes.
    pub fn connect_with(
        addr: &str,
        name: &str,
        token: Option<String>,
        halt: HaltSignal,
        limit: usize,
    ) -> Result<TcpLink, LinkError> {
        let (watch, waiter) = watch::new().map_err(|e| format!("cannot watch a connection: {e}"))?;
        let interrupt = halt.flag();
        let readable = Readable::new().map_err(|e| format!("cannot watch a connection: {e}"))?;
        let shared = Arc::new(Shared {
            name: name.to_string(),
            addr: addr.to_string(),
            token,
            inbox: Inbox::new(limit, halt),
            writer: Mutex::new(None),
            up: AtomicBool::new(false),
            closing: AtomicBool::new(false),
            closed: Mutex::new(false),
            closed_cv: Condvar::new(),
            dir: Mutex::default(),
            answers: Mutex::default(),
            answered: Condvar::new(),
            last_error: Mutex::new(None),
            offered: Mutex::new(None),
            board: TaskBoard::default(),
            rd: Mutex::new(None),
            in_recv: AtomicBool::new(false),
            watch,
            readable,
            born: Instant::now(),
            last_heard: Default::default(),
            received: Default::default(),
            reconnects: Default::default(),
            resume: crate::net::key::session_key(),
            session: crate::net::key::session_key(),
            next_n: AtomicU64::new(1),
            unacked: Mutex::default(),
            seen: Mutex::default(),
            reads: AtomicBool::new(false),
        });
        let waker: Arc<dyn Wake> = shared.clone();
        interrupt.on_raise(Arc::downgrade(&waker));
        shared.handshake().map_err(|e| e.to_string())?;
        {
            let shared = shared.clone();
            std::thread::Builder::new()
                .name("rsx-link-reader".into())
                .spawn(move || session(shared, waiter))
                .map_err(|e| e.to_string())?;
        }
        {
            let shared = shared.clone();
            std::thread::Builder::new()
                .name("rsx-link-heartbeat".into())
                .spawn(move || {
                    while shared.pause(HEARTBEAT) {
                        if shared.up.load(Ordering::SeqCst) {
                            let _ = shared.write(&Frame::Heartbeat);
                        }
                    }
                })
                .map_err(|e| e.to_string())?;
        }
        Ok(TcpLink { shared })
    }

    /// Bytes received and not yet taken.
    pub fn inbox_bytes(&self) -> usize {
        self.shared.inbox.bytes()
    }

    /// Tracked messages the hub has not acknowledged yet.
    pub fn unacked(&self) -> usize {
        lock(&self.shared.unacked).len()
    }
}

impl Link for TcpLink {
    fn name(&self) -> &str {
        &self.shared.name
    }

    fn connected(&self) -> bool {
        self.shared.up.load(Ordering::SeqCst)
    }

    fn send(&mut self, mut msg: Message) -> Result<(), LinkError> {
        msg.from = self.shared.name.clone();
        if let Some(to) = msg.to.clone() {
            let known = {
                let d = lock(&self.shared.dir);
                d.connected.contains(&to) || d.declared.contains(&to) || to == self.shared.name
            };
            // Not in the directory: it may have joined a moment ago (its
            // presence not read yet), so ask the hub before calling it absent.
            if !known && self.connected() {
                if self.query(&to)?.is_none() {
                    return Err(LinkError::Failed(format!("no robot named {to} is connected")));
                }
                lock(&self.shared.dir).connected.insert(to);
            }
        }
        let sh = &self.shared;
        if !crate::net::route::must_arrive(&msg.kind) {
            sh.write(&Frame::Msg(msg.clone()))?;
            sh.board.note(&msg);
            return Ok(());
        }
        sh.board.note(&msg);
        let n = sh.next_n.fetch_add(1, Ordering::Relaxed);
        let bytes: Arc<[u8]> = Arc::from(wire::encode(&Frame::Tracked {
            session: sh.session.clone(),
            n,
            msg,
        })?);
        // A window of messages in flight: a sender ahead of the hub by
        // that many waits for its acknowledgements.
        let end = Instant::now() + WRITE_TIMEOUT;
        loop {
            let mut u = lock(&sh.unacked);
            if u.len() < UNACKED_MAX {
                u.push_back((n, bytes.clone()));
                break;
            }
            drop(u);
            if sh.inbox.stopping() {
                return Err(LinkError::Interrupted);
            }
            if Instant::now() >= end {
                return Err(LinkError::NoConnection(Some(format!(
                    "{UNACKED_MAX} messages wait for the hub to acknowledge them (for over {} s)",
                    WRITE_TIMEOUT.as_secs()
                ))));
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        match sh.write_bytes(&bytes) {
            Ok(()) => Ok(()),
            // Kept: it goes again when the link is back.
            Err(_) if !sh.closing.load(Ordering::SeqCst) => Ok(()),
            Err(e) => Err(e),
        }
    }

    fn busy(&self, robot: &str) -> Option<Busy> {
        self.shared.board.busy(robot)
    }

    fn recv(&mut self, ms: i64) -> Result<Poll<Received>, LinkError> {
        let start = Instant::now();
        let elapsed = || start.elapsed().as_millis().min(i64::MAX as u128) as i64;
        let sh = &self.shared;
        if !sh.reads.swap(true, Ordering::SeqCst) {
            // Down, the next hello says so.
            let _ = sh.write(&Frame::Reports);
        }
        // What the background reader queued comes first.
        if let Some(m) = sh.inbox.take(Duration::ZERO) {
            return Ok(Poll::Ready((Some(m), elapsed())));
        }
        let deadline = start + Duration::from_millis(ms.max(0) as u64);
        sh.in_recv.store(true, Ordering::SeqCst);
        sh.watch.disarm();
        // Nothing came in the last slice read: sleep instead of reading on.
        let mut quiet = false;
        let result = loop {
            if sh.inbox.stopping() {
                break None;
            }
            let left = deadline.saturating_duration_since(Instant::now());
            let mut guard = lock(&sh.rd);
            let Some(r) = guard.as_mut() else {
                // Down: the session thread reconnects meanwhile, and the
                // wait goes on (in slices) until the time is up.
                drop(guard);
                match sh.inbox.take(left.min(SLICE)) {
                    Some(m) => break Some(m),
                    None if left.is_zero() => break None,
                    None => continue,
                }
            };
            // The background reader may have queued something meanwhile.
            if let Some(m) = sh.inbox.take(Duration::ZERO) {
                break Some(m);
            }
            if quiet && r.buf.buffer().is_empty() {
                // One sleep until data comes, the time is up, the hub has
                // been silent for too long, or the interrupt wakes it.
                let silence = SILENCE.saturating_sub(sh.silent_for());
                sh.readable.wait(r.buf.get_ref(), left.min(silence));
                if sh.inbox.stopping() {
                    break None;
                }
            }
            quiet = false;
            match sh.read_next(r, left) {
                Ok(Some((Frame::Tracked { session, n, msg }, _))) => {
                    drop(guard);
                    match sh.first_copy(session, n, msg) {
                        Some(m) => {
                            sh.board.note(&m);
                            if crate::net::route::is_halt(&m) {
                                sh.inbox.raise_halt(&m);
                            }
                            sh.received.fetch_add(1, Ordering::Relaxed);
                            break Some(m);
                        }
                        None => sh.inbox.duplicate(),
                    }
                }
                Ok(Some((Frame::Msg(m), _))) => {
                    drop(guard);
                    sh.board.note(&m);
                    if crate::net::route::is_halt(&m) {
                        sh.inbox.raise_halt(&m);
                    }
                    sh.received.fetch_add(1, Ordering::Relaxed);
                    break Some(m);
                }
                Ok(Some((frame, _))) => {
                    drop(guard);
                    if let Err(e) = sh.control(frame) {
                        sh.down(&e);
                    }
                }
                Ok(None) => quiet = true,
                Err(e) => {
                    drop(guard);
                    sh.down(&e);
                }
            }
            if left.is_zero() {
                break None;
            }
        };
        let buffered = match lock(&sh.rd).as_mut() {
            Some(r) => {
                // The background reader reads with the silence timeout.
                r.timeout(SILENCE);
                !r.buf.buffer().is_empty()
            }
            None => false,
        };
        sh.in_recv.store(false, Ordering::SeqCst);
        // The background reader takes over: woken by data that comes (or
        // came meanwhile), or now for what is already buffered.
        if !sh.watch.arm() || buffered {
            sh.watch.wake();
        }
        Ok(Poll::Ready((result, elapsed())))
    }

    fn query(&mut self, robot: &str) -> Result<Option<Tasks>, LinkError> {
        lock(&self.shared.answers).clear();
        self.shared.write(&Frame::Query {
            robot: robot.to_string(),
        })?;
        let deadline = Instant::now() + CONNECT_TIMEOUT;
        let mut answers = lock(&self.shared.answers);
        loop {
            if let Some(i) = answers.iter().position(|(r, ..)| r == robot) {
                let (_, connected, tasks) = answers.remove(i).unwrap_or_default();
                return Ok(connected.then_some(tasks));
            }
            if self.shared.inbox.stopping() {
                return Err(LinkError::Interrupted);
            }
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return Err(LinkError::NoConnection(Some("the hub does not answer".into())));
            }
            answers = crate::sync::wait_timeout(&self.shared.answered, answers, left);
        }
    }

    fn offer(&mut self, tasks: Tasks) -> Result<(), LinkError> {
        *lock(&self.shared.offered) = Some(tasks.clone());
        self.shared.write(&Frame::Offer { tasks })
    }

    fn last_error(&self) -> Option<LastError> {
        lock(&self.shared.last_error).clone()
    }

    fn stats(&self) -> Stats {
        let mut s = self.shared.inbox.stats();
        s.received += self.shared.received.load(Ordering::Relaxed);
        s.reconnects = self.shared.reconnects.load(Ordering::Relaxed);
        s
    }

    fn close(&mut self) {
        // What was sent reaches the hub first (while it answers).
        let end = Instant::now() + CLOSE_WAIT;
        while self.connected() && self.unacked() > 0 && Instant::now() < end {
            std::thread::sleep(Duration::from_millis(2));
        }
        if self.shared.closing.swap(true, Ordering::SeqCst) {
            return;
        }
        *lock(&self.shared.closed) = true;
        self.shared.closed_cv.notify_all();
        let _ = self.shared.write(&Frame::Bye);
        self.shared.up.store(false, Ordering::SeqCst);
        if let Some(s) = lock(&self.shared.writer).take() {
            let _ = s.shutdown(Shutdown::Both);
        }
        *lock(&self.shared.rd) = None;
        self.shared.inbox.shut();
        self.shared.watch.wake();
    }
}

impl Drop for TcpLink {
    fn drop(&mut self) {
        self.close();
    }
}
