//! One TCP connection to the server: framing and parsing of what the
//! client sends, the handshake (`<open>`, docs/nexus.md), then the nexus
//! or Usbor handler; a writer task sends what is queued for the client.
//! A connection that sends no `<open>` within 60 s is closed.

use std::net::SocketAddr;
use std::sync::Arc;
use std::time::Duration;

use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::tcp::OwnedWriteHalf;
use tokio::net::TcpStream;
use tokio::sync::Notify;

use super::peer::Peer;
use super::session::{Binding, Conn, NexusConn, Outcome};
use super::state::ServerState;
use super::{nexus_rep, usbor_rep};
use crate::net::outbox::Drain;
use crate::nexus::wire::client_msg::{ClientElem, Incoming, OpenReq};
use crate::nexus::wire::reader::{ClientReader, Received};
use crate::nexus::wire::server_msg::{self, OpenKind, ServerElem};
use crate::rascal::codes;
use crate::sync::lock;

const HANDSHAKE_TIMEOUT: Duration = Duration::from_secs(60);

fn host_name(addr: &SocketAddr) -> String {
    if addr.ip().is_loopback() {
        "localhost".to_string()
    } else {
        addr.ip().to_string()
    }
}

async fn write_loop(mut wr: OwnedWriteHalf, mut rx: Drain<Arc<str>>, log: Option<u64>) {
    while let Some(m) = rx.recv().await {
        if let Some(n) = log {
            eprintln!("#{n} S>C {m}");
        }
        if wr.write_all(m.as_bytes()).await.is_err() {
            break;
        }
        rx.written(m.len());
    }
    let _ = wr.shutdown().await;
}

/// Serves one connection to its end.
pub async fn handle(server: Arc<ServerState>, sock: TcpStream, addr: SocketAddr) {
    let host = host_name(&addr);
    let Some(id) = server.connect(&host) else {
        if server.cfg.log_events {
            eprintln!("rsx nexus: refused {addr}: too many connections");
        }
        return;
    };
    if server.cfg.log_events {
        eprintln!("rsx nexus: #{id} connected from {addr}");
    }
    let (mut rd, wr) = sock.into_split();
    let kill = Arc::new(Notify::new());
    let log = server.cfg.log_wire.then_some(id);
    let (peer, drain) = Peer::new(id, Arc::from(""), Arc::clone(&kill));
    let mut writer = tokio::spawn(write_loop(wr, drain, log));
    let mut c = Conn {
        server: Arc::clone(&server),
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
                    let msg = n.nhb(&c.server, c.id, false);
                    n.next_nhb += n.period;
                    c.peer.send(msg);
                }
            }
            _ = tokio::time::sleep_until(handshake_deadline), if pending => break 'conn,
        }
    }
    if matches!(c.binding, Binding::Usbor) {
        server.remove_usbor_client(id);
    }
    server.disconnect(id);
    drop(c);
    // A stalled client is cut off at once; others get 2 s to take the rest.
    let flushed = !killed
        && tokio::time::timeout(Duration::from_secs(2), &mut writer)
            .await
            .is_ok();
    if !flushed {
        writer.abort();
    }
    if server.cfg.log_events {
        eprintln!(
            "rsx nexus: #{id} closed{}",
            if killed { " (client too slow)" } else { "" }
        );
    }
}

/// Handles one message; false to close the connection.
async fn on_message(c: &mut Conn, received: Received) -> bool {
    if c.server.cfg.log_wire {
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
            if *usbor_name != c.server.usbor.serial || !c.server.usbor_listed() {
                return fail_open(c, id, codes::UNKNOWN_USBOR, Some(usbor_name.clone()));
            }
            (OpenKind::Usbor, my_name)
        }
        OpenReq::Camera { cam_name, .. } => {
            return fail_open(c, id, codes::UNKNOWN_CAMERA, Some(cam_name.clone()));
        }
    };
    let rep = c.server.rep_name(my_name);
    c.peer.rep = Arc::from(rep.as_str());
    c.send(server_msg::one(ServerElem::OpenAck {
        kind,
        rep_name: rep.clone(),
    }));
    c.send(server_msg::ok(id));
    match kind {
        OpenKind::Nexus => {
            c.server
                .set_rep(c.id, format!("Nexus Rep for {rep} @ {}", c.host), true);
            c.binding = Binding::Nexus(NexusConn::new());
        }
        _ => {
            c.server
                .set_rep(c.id, format!("Usbor Rep for {rep} @ {}", c.host), false);
            lock(&c.server.usbor.clients).push(c.peer.clone());
            c.binding = Binding::Usbor;
        }
    }
    if c.server.cfg.log_events {
        eprintln!("rsx nexus: #{} opened {} as {rep}", c.id, kind.tag());
    }
    true
}
