//! One TCP connection to the server: framing and parsing of what the
//! client sends, the handshake (`<open>`, docs/nexus.md), then the nexus
//! or Usbor handler; a writer task sends what is queued for the client.
//! A connection that sends no `<open>` within 60 s is closed.

use std::net::SocketAddr;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::Duration;

use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::tcp::OwnedWriteHalf;
use tokio::net::TcpStream;
use tokio::sync::{mpsc, Notify};

use super::hub::{lock, Hub, Peer};
use super::{nexus_rep, usbor_rep};
use crate::nexus::wire::client_msg::{ClientElem, ElemInfo, Incoming, OpenReq};
use crate::nexus::wire::reader::{ClientReader, Received};
use crate::nexus::wire::server_msg::{self, OpenKind, ServerElem};
use crate::nexus::wire::tree::ProtoError;
use crate::rascal::codes;

const HANDSHAKE_TIMEOUT: Duration = Duration::from_secs(60);

/// What a connection is bound to.
pub enum Binding {
    Pending,
    Nexus(nexus_rep::NexusConn),
    Usbor,
}

/// The result of handling one element.
pub enum Outcome {
    Done,
    /// Stop processing the message and answer with this error.
    Fail(ProtoError),
    /// Close the connection (after what was queued has been written).
    Close,
}

/// Work deferred until after the reply to a message.
pub enum Post {
    Wake(usize),
    FullHeartbeats(usize),
    UsborHeartbeat,
}

pub struct Conn {
    pub hub: Arc<Hub>,
    pub id: u64,
    pub host: String,
    pub peer: Peer,
    pub binding: Binding,
    pub post: Vec<Post>,
}

impl Conn {
    pub fn send(&self, msg: impl Into<Arc<str>>) {
        self.peer.send(msg);
    }
}

fn host_name(addr: &SocketAddr) -> String {
    if addr.ip().is_loopback() {
        "localhost".to_string()
    } else {
        addr.ip().to_string()
    }
}

async fn write_loop(
    mut wr: OwnedWriteHalf,
    mut rx: mpsc::UnboundedReceiver<Arc<str>>,
    queued: Arc<AtomicUsize>,
    log: Option<u64>,
) {
    while let Some(m) = rx.recv().await {
        if let Some(n) = log {
            eprintln!("#{n} S>C {m}");
        }
        if wr.write_all(m.as_bytes()).await.is_err() {
            break;
        }
        queued.fetch_sub(m.len(), Ordering::Relaxed);
    }
    let _ = wr.shutdown().await;
}

/// Serves one connection to its end.
pub async fn handle(hub: Arc<Hub>, sock: TcpStream, addr: SocketAddr) {
    let host = host_name(&addr);
    let Some(id) = hub.connect(&host) else {
        if hub.cfg.log_events {
            eprintln!("rsx nexus: refused {addr}: too many connections");
        }
        return;
    };
    if hub.cfg.log_events {
        eprintln!("rsx nexus: #{id} connected from {addr}");
    }
    let (mut rd, wr) = sock.into_split();
    let (tx, rx) = mpsc::unbounded_channel();
    let queued = Arc::new(AtomicUsize::new(0));
    let kill = Arc::new(Notify::new());
    let log = hub.cfg.log_wire.then_some(id);
    let mut writer = tokio::spawn(write_loop(wr, rx, Arc::clone(&queued), log));
    let peer = Peer::new(id, Arc::from(""), tx, queued, Arc::clone(&kill));
    let mut c = Conn {
        hub: Arc::clone(&hub),
        id,
        host,
        peer,
        binding: Binding::Pending,
        post: Vec::new(),
    };
    let mut reader = ClientReader::new();
    let mut buf = vec![0u8; 16 * 1024];
    let handshake_deadline = tokio::time::Instant::now() + HANDSHAKE_TIMEOUT;
    let mut killed = false;
    'conn: loop {
        let nhb_due = match &c.binding {
            Binding::Nexus(n) => Some(n.next_nhb),
            _ => None,
        };
        let pending = matches!(c.binding, Binding::Pending);
        tokio::select! {
            r = rd.read(&mut buf) => {
                let n = match r {
                    Ok(0) | Err(_) => break 'conn,
                    Ok(n) => n,
                };
                for received in reader.feed(buf.get(..n).unwrap_or_default()) {
                    if !on_message(&mut c, received).await {
                        break 'conn;
                    }
                }
            }
            _ = kill.notified() => {
                killed = true;
                break 'conn;
            }
            _ = tokio::time::sleep_until(nhb_due.unwrap_or(handshake_deadline)), if nhb_due.is_some() => {
                if let Binding::Nexus(n) = &mut c.binding {
                    let msg = n.nhb(&c.hub, c.id, false);
                    n.next_nhb += n.period;
                    c.peer.send(msg);
                }
            }
            _ = tokio::time::sleep_until(handshake_deadline), if pending => break 'conn,
        }
    }
    if matches!(c.binding, Binding::Usbor) {
        hub.remove_usbor_client(id);
    }
    hub.disconnect(id);
    drop(c);
    // A stalled client is cut off at once; others get 2 s to take the rest.
    let flushed = !killed
        && tokio::time::timeout(Duration::from_secs(2), &mut writer)
            .await
            .is_ok();
    if !flushed {
        writer.abort();
    }
    if hub.cfg.log_events {
        eprintln!(
            "rsx nexus: #{id} closed{}",
            if killed { " (client too slow)" } else { "" }
        );
    }
}

/// Handles one message; false to close the connection.
async fn on_message(c: &mut Conn, received: Received) -> bool {
    if c.hub.cfg.log_wire {
        eprintln!("#{} C>S {}", c.id, received.text);
    }
    let inc = received.msg;
    if matches!(c.binding, Binding::Pending) {
        return open(c, inc);
    }
    let mut failure = None;
    let mut close = false;
    for (el, info) in &inc.elems {
        let outcome = match &mut c.binding {
            Binding::Nexus(_) => nexus_rep::handle(c, el, info),
            Binding::Usbor => usbor_rep::handle(c, el, info).await,
            Binding::Pending => Outcome::Done,
        };
        match outcome {
            Outcome::Done => {}
            Outcome::Fail(e) => {
                failure = Some(e);
                break;
            }
            Outcome::Close => {
                close = true;
                break;
            }
        }
    }
    if close {
        return false;
    }
    if let Some(id) = inc.id {
        match failure.as_ref().or(inc.error.as_ref()) {
            Some(e) => c.send(server_msg::proto_err(id, e)),
            None => c.send(server_msg::ok(id)),
        }
    }
    for p in std::mem::take(&mut c.post) {
        usbor_rep::post(c, p);
    }
    true
}

fn fail_open(c: &Conn, id: i64, code: i64, token: Option<String>) -> bool {
    // The real InitRep swaps code and position: the code is in `ermp`.
    c.send(server_msg::err(
        id,
        -1,
        code,
        token,
        Some(codes::text(code).to_string()),
    ));
    false
}

/// The first message: it must be an `<open>` with an id.
fn open(c: &mut Conn, inc: Incoming) -> bool {
    let Some(id) = inc.id else {
        return fail_open(c, 0, codes::NOT_RECOGNIZED, None);
    };
    let req = match (&inc.error, inc.elems.as_slice()) {
        (None, [(ClientElem::Open(req), _)]) => req.clone(),
        _ => return fail_open(c, id, codes::NOT_RECOGNIZED, None),
    };
    let (kind, my_name) = match &req {
        OpenReq::Nexus { my_name } => (OpenKind::Nexus, my_name),
        OpenReq::Usbor { my_name, usbor_name } => {
            if *usbor_name != c.hub.usbor.serial || !c.hub.usbor_listed() {
                return fail_open(c, id, codes::UNKNOWN_USBOR, Some(usbor_name.clone()));
            }
            (OpenKind::Usbor, my_name)
        }
        OpenReq::Camera { cam_name, .. } => {
            return fail_open(c, id, codes::UNKNOWN_CAMERA, Some(cam_name.clone()));
        }
    };
    let rep = c.hub.rep_name(my_name);
    c.peer.rep = Arc::from(rep.as_str());
    c.send(server_msg::one(ServerElem::OpenAck {
        kind,
        rep_name: rep.clone(),
    }));
    c.send(server_msg::ok(id));
    match kind {
        OpenKind::Nexus => {
            c.hub
                .set_rep(c.id, format!("Nexus Rep for {rep} @ {}", c.host), true);
            c.binding = Binding::Nexus(nexus_rep::NexusConn::new());
        }
        _ => {
            c.hub
                .set_rep(c.id, format!("Usbor Rep for {rep} @ {}", c.host), false);
            lock(&c.hub.usbor.clients).push(c.peer.clone());
            c.binding = Binding::Usbor;
        }
    }
    if c.hub.cfg.log_events {
        eprintln!("rsx nexus: #{} opened {} as {rep}", c.id, kind.tag());
    }
    true
}

/// An element this connection does not take: 124 at its name.
pub fn unexpected(el: &ClientElem, info: &ElemInfo) -> Outcome {
    Outcome::Fail(ProtoError::new(codes::UNEXPECTED_ELEMENT, info.pos, el.name()))
}

/// The server's answer to `signOff`.
pub fn sign_off(c: &Conn, reason: &Option<String>) -> Outcome {
    let text = match reason {
        Some(r) => format!("Connection closed by peer.\n Reason: {r}"),
        None => "Connection closed by peer.".to_string(),
    };
    c.send(server_msg::one(ServerElem::SignOff { reason: Some(text) }));
    Outcome::Close
}
