//! `rsx nexus`: a Robix Nexus backed by simulated pods, for the real
//! Nexway software (and the Robix example programs) and for rsx's own
//! `--target nexus://`.
//!
//! One Usbor (serial `SIM00000001` by default) with 4 pods of the configured
//! kind, on loopback port 4575 unless told otherwise. Per connection a
//! reader task (`conn`: framing, parsing, handling as a nexus or Usbor rep
//! over the connection's `session`) and a writer task fed by the
//! connection's `peer` outbox (`net::outbox`, capped in bytes): a client
//! that stops reading is dropped instead of slowing anyone else. What all
//! connections share is the server's `state`. Per pod a Scripter task runs
//! the queued pod commands round-robin across clients ([`pod`]); a Usbor
//! task sends the periodic device heartbeats. The modules' imports form
//! no circle: `conn` → the reps → `session` → `state` → `pod` → `peer`.
//!
//! Deviations from the real Nexus, by design: invalid `setPhbIntvl` /
//! `setShbIntvl` values get error 102 instead of invalidating the Usbor;
//! a teach command applies at once (no motion time); oversized messages
//! (over [`crate::nexus::MAX_MSG_BYTES`]) get error 100.

mod config;
mod conn;
pub mod device;
mod nexus_rep;
mod peer;
pub mod pod;
mod session;
mod state;
mod usbor_rep;

use std::net::SocketAddr;
use std::sync::Arc;

use tokio::net::TcpListener;

pub use config::ServerConfig;
pub use state::ServerState;

async fn bind(cfg: &ServerConfig) -> Result<TcpListener, String> {
    TcpListener::bind(&cfg.listen)
        .await
        .map_err(|e| format!("cannot listen on {}: {e}", cfg.listen))
}

async fn accept_loop(server: Arc<ServerState>, listener: TcpListener) {
    server.start_tasks();
    loop {
        match listener.accept().await {
            Ok((sock, addr)) => {
                let _ = sock.set_nodelay(true);
                tokio::spawn(conn::handle(Arc::clone(&server), sock, addr));
            }
            Err(e) => {
                // Out of file descriptors and the like: wait a little.
                if server.cfg.log_events {
                    eprintln!("rsx nexus: accept failed: {e}");
                }
                tokio::time::sleep(std::time::Duration::from_millis(50)).await;
            }
        }
    }
}

fn runtime() -> Result<tokio::runtime::Runtime, String> {
    tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .map_err(|e| format!("cannot start the server runtime: {e}"))
}

/// Runs a server until the process ends (`rsx nexus`).
pub fn serve(cfg: ServerConfig) -> Result<(), String> {
    let rt = runtime()?;
    rt.block_on(async move {
        let listener = bind(&cfg).await?;
        let addr = listener.local_addr().map_err(|e| e.to_string())?;
        eprintln!(
            "rsx nexus: listening on {addr}: Usbor {} with {} pod(s) of {} servo(s); Ctrl-C stops",
            cfg.serial,
            cfg.pods,
            cfg.pod.servos.len()
        );
        if !addr.ip().is_loopback() {
            eprintln!("rsx nexus: warning: {addr} is reachable from other machines; the Nexus protocol has no authentication");
        }
        accept_loop(ServerState::new(cfg), listener).await;
        Ok(())
    })
}

/// A server running on its own thread (tests, embedding).
pub struct ServerHandle {
    pub addr: SocketAddr,
    stop: Option<tokio::sync::oneshot::Sender<()>>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl ServerHandle {
    /// `nexus://ADDR` for this server.
    pub fn url(&self) -> String {
        format!("nexus://{}", self.addr)
    }
}

impl Drop for ServerHandle {
    fn drop(&mut self) {
        if let Some(s) = self.stop.take() {
            let _ = s.send(());
        }
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// Starts a server on a background thread; returns once it listens.
pub fn spawn(cfg: ServerConfig) -> Result<ServerHandle, String> {
    let rt = runtime()?;
    let listener = rt.block_on(bind(&cfg))?;
    let addr = listener.local_addr().map_err(|e| e.to_string())?;
    let (stop, stopped) = tokio::sync::oneshot::channel::<()>();
    let thread = std::thread::Builder::new()
        .name("rsx-nexus".into())
        .spawn(move || {
            rt.block_on(async move {
                tokio::select! {
                    _ = accept_loop(ServerState::new(cfg), listener) => {}
                    _ = stopped => {}
                }
            });
            rt.shutdown_background();
        })
        .map_err(|e| format!("cannot start the server thread: {e}"))?;
    Ok(ServerHandle {
        addr,
        stop: Some(stop),
        thread: Some(thread),
    })
}
