//! [`TcpLink`]: a robot's blocking connection to a hub over TCP.
//!
//! A reader thread turns frames into a queue the interpreter waits on (and
//! raises the halt flag the moment a `halt` message arrives, so a robot in
//! the middle of a motion stops at once); a heartbeat thread keeps the
//! robot known to the hub. Every frame is one write.

use std::io::Write;
use std::net::{Shutdown, TcpStream, ToSocketAddrs};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use crate::net::link::{Link, Tasks};
use crate::net::wire::{self, Frame, Message};
use crate::net::HaltSignal;

/// How long connecting and registering may take.
const CONNECT_TIMEOUT: Duration = Duration::from_secs(3);
/// Heartbeat period.
const HEARTBEAT: Duration = Duration::from_secs(1);

enum Incoming {
    Msg(Message),
    Directory(String, bool, Tasks),
    Closed(String),
}

pub struct TcpLink {
    name: String,
    writer: Arc<Mutex<TcpStream>>,
    rx: Receiver<Incoming>,
    alive: Arc<AtomicBool>,
    /// Messages that arrived while waiting for a directory answer.
    early: std::collections::VecDeque<Message>,
    closed_reason: Option<String>,
}

fn write_frame(w: &Mutex<TcpStream>, frame: &Frame) -> Result<(), String> {
    let bytes = wire::encode(frame)?;
    let mut s = w.lock().map_err(|_| "the connection is broken".to_string())?;
    s.write_all(&bytes)
        .map_err(|e| format!("cannot send to the hub: {e}"))
}

impl TcpLink {
    /// Connects to the hub at `addr` and registers as `name`.
    pub fn connect(
        addr: &str,
        name: &str,
        token: Option<String>,
        halt: HaltSignal,
    ) -> Result<TcpLink, String> {
        let target = addr
            .to_socket_addrs()
            .map_err(|e| format!("bad hub address `{addr}`: {e}"))?
            .next()
            .ok_or_else(|| format!("bad hub address `{addr}`"))?;
        let stream = TcpStream::connect_timeout(&target, CONNECT_TIMEOUT)
            .map_err(|e| format!("cannot reach the hub at {addr}: {e}"))?;
        let _ = stream.set_nodelay(true);
        let writer = Arc::new(Mutex::new(stream.try_clone().map_err(|e| e.to_string())?));
        write_frame(
            &writer,
            &Frame::Hello {
                name: name.to_string(),
                token,
            },
        )?;
        let mut reader = stream;
        reader
            .set_read_timeout(Some(CONNECT_TIMEOUT))
            .map_err(|e| e.to_string())?;
        match wire::read_frame(&mut reader) {
            Ok(Some(Frame::Welcome { .. })) => {}
            Ok(Some(Frame::Refused { reason })) => return Err(format!("the hub refused {name}: {reason}")),
            Ok(Some(Frame::Error { reason })) => return Err(format!("the hub said: {reason}")),
            Ok(_) => return Err("the hub did not answer as a hub".to_string()),
            Err(e) => return Err(format!("no answer from the hub at {addr}: {e}")),
        }
        reader.set_read_timeout(None).map_err(|e| e.to_string())?;
        let (tx, rx) = mpsc::channel();
        let alive = Arc::new(AtomicBool::new(true));
        {
            let alive = alive.clone();
            std::thread::Builder::new()
                .name("rsx-link-reader".into())
                .spawn(move || read_loop(reader, tx, alive, halt))
                .map_err(|e| e.to_string())?;
        }
        {
            let alive = alive.clone();
            let writer = writer.clone();
            std::thread::Builder::new()
                .name("rsx-link-heartbeat".into())
                .spawn(move || {
                    while alive.load(Ordering::Relaxed) {
                        std::thread::sleep(HEARTBEAT);
                        if write_frame(&writer, &Frame::Heartbeat).is_err() {
                            break;
                        }
                    }
                })
                .map_err(|e| e.to_string())?;
        }
        Ok(TcpLink {
            name: name.to_string(),
            writer,
            rx,
            alive,
            early: Default::default(),
            closed_reason: None,
        })
    }

    fn closed(&mut self, reason: String) -> String {
        self.alive.store(false, Ordering::Relaxed);
        let msg = format!("No connection: {reason}");
        self.closed_reason = Some(msg.clone());
        msg
    }
}

fn read_loop(mut stream: TcpStream, tx: mpsc::Sender<Incoming>, alive: Arc<AtomicBool>, halt: HaltSignal) {
    loop {
        match wire::read_frame(&mut stream) {
            Ok(Some(Frame::Msg(m))) => {
                if m.kind == "halt" {
                    let reason = m
                        .data
                        .get("reason")
                        .and_then(|r| r.as_str())
                        .map(str::to_string)
                        .unwrap_or_else(|| format!("halt from {}", m.from));
                    halt.raise(format!("{} (from {})", reason, m.from));
                }
                if tx.send(Incoming::Msg(m)).is_err() {
                    break;
                }
            }
            Ok(Some(Frame::Directory {
                robot,
                connected,
                tasks,
            })) => {
                if tx.send(Incoming::Directory(robot, connected, tasks)).is_err() {
                    break;
                }
            }
            Ok(Some(Frame::Error { reason })) => {
                // A message to a robot that is not there: not fatal.
                if reason.starts_with("no robot named") {
                    continue;
                }
                let _ = tx.send(Incoming::Closed(reason));
                break;
            }
            Ok(Some(_)) => {}
            Ok(None) => {
                let _ = tx.send(Incoming::Closed("the hub closed the connection".into()));
                break;
            }
            Err(e) => {
                let _ = tx.send(Incoming::Closed(e));
                break;
            }
        }
    }
    alive.store(false, Ordering::Relaxed);
}

impl Link for TcpLink {
    fn name(&self) -> &str {
        &self.name
    }

    fn connected(&self) -> bool {
        self.alive.load(Ordering::Relaxed)
    }

    fn send(&mut self, msg: Message) -> Result<(), String> {
        if let Some(r) = &self.closed_reason {
            return Err(r.clone());
        }
        write_frame(&self.writer, &Frame::Msg(msg)).map_err(|e| self.closed(e))
    }

    fn recv(&mut self, ms: i64) -> Result<(Option<Message>, i64), String> {
        if let Some(m) = self.early.pop_front() {
            return Ok((Some(m), 0));
        }
        if let Some(r) = &self.closed_reason {
            return Err(r.clone());
        }
        let start = Instant::now();
        let deadline = start + Duration::from_millis(ms.max(0) as u64);
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            let elapsed = || start.elapsed().as_millis().min(i64::MAX as u128) as i64;
            match self.rx.recv_timeout(left) {
                Ok(Incoming::Msg(m)) => return Ok((Some(m), elapsed())),
                Ok(Incoming::Directory(..)) => continue,
                Ok(Incoming::Closed(reason)) => return Err(self.closed(reason)),
                Err(RecvTimeoutError::Timeout) => return Ok((None, elapsed())),
                Err(RecvTimeoutError::Disconnected) => return Err(self.closed("the connection ended".into())),
            }
        }
    }

    fn query(&mut self, robot: &str) -> Result<Option<Tasks>, String> {
        if let Some(r) = &self.closed_reason {
            return Err(r.clone());
        }
        write_frame(
            &self.writer,
            &Frame::Query {
                robot: robot.to_string(),
            },
        )
        .map_err(|e| self.closed(e))?;
        let deadline = Instant::now() + CONNECT_TIMEOUT;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            match self.rx.recv_timeout(left) {
                Ok(Incoming::Directory(r, connected, tasks)) if r == robot => {
                    return Ok(connected.then_some(tasks));
                }
                Ok(Incoming::Directory(..)) => {}
                Ok(Incoming::Msg(m)) => self.early.push_back(m),
                Ok(Incoming::Closed(reason)) => return Err(self.closed(reason)),
                Err(_) => return Err(self.closed("the hub does not answer".into())),
            }
        }
    }

    fn offer(&mut self, tasks: Tasks) -> Result<(), String> {
        write_frame(&self.writer, &Frame::Offer { tasks }).map_err(|e| self.closed(e))
    }

    fn close(&mut self) {
        let _ = write_frame(&self.writer, &Frame::Bye);
        self.alive.store(false, Ordering::Relaxed);
        if let Ok(s) = self.writer.lock() {
            let _ = s.shutdown(Shutdown::Both);
        }
    }
}

impl Drop for TcpLink {
    fn drop(&mut self) {
        self.close();
    }
}
