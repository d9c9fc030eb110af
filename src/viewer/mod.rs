//! The viewer: a run's recording (`--record FILE.mcap`) and its live view
//! (`--live HOST:PORT`, a Foxglove WebSocket server), both through the
//! official Foxglove SDK. It is an [`Observer`](crate::robot::observe::Observer)
//! of the robot, its output and its messages: the interpreter never sees
//! it. The topics are part of rsx's interface (docs/viewer.md):
//!
//! - `/rsx/servo/N`: JSON, each servo the program uses ([`robot`]);
//! - `/rsx/log`: `foxglove.Log`, printed lines, trace lines, diagnostics;
//! - `/rsx/arena`: `foxglove.SceneUpdate`, the arena and the robot ([`scene`]);
//! - `/rsx/messages`: JSON, the messages between robots;
//! - `/rsx/qlearn`: JSON, training progress.
//!
//! In a scenario every robot's topics carry its name (`/rsx/NAME/servo/1`)
//! and `/rsx/messages` is shared. Times are robot time: nanoseconds from
//! the program's start, on its own clock (virtual or paced).
//!
//! Built only with the `viewer` cargo feature; uses the robot model.

pub mod json;
pub mod robot;
pub mod sampler;
pub mod scene;
pub mod schema;

use std::fs::File;
use std::io::BufWriter;
use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::mpsc::SyncSender;
use std::sync::{Arc, Mutex, OnceLock};
use std::thread::JoinHandle;

use foxglove::{Context, McapWriteOptions, McapWriterHandle, RawChannel, WebSocketServerHandle};

/// Chunks of the recording: small, so a killed process loses little (the
/// `mcap recover` tool reads every whole chunk of an unfinished file).
const CHUNK_BYTES: u64 = 64 * 1024;

/// Where a run shows what its robots do.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Destinations {
    /// `--record FILE.mcap`.
    pub record: Option<PathBuf>,
    /// `--live HOST:PORT`, resolved.
    pub live: Option<SocketAddr>,
}

/// An open recording and live server, shared by every robot of the run.
pub struct Viewer {
    ctx: Arc<Context>,
    mcap: Mutex<Option<McapWriterHandle<BufWriter<File>>>>,
    server: Mutex<Option<WebSocketServerHandle>>,
    /// The live server's address (its port, when port 0 was asked for).
    pub live: Option<SocketAddr>,
    messages: OnceLock<Arc<RawChannel>>,
    /// The servo writer ([`sampler`]): its control end, the flag its
    /// outboxes see once it has stopped, and the thread.
    sampler: SyncSender<sampler::Ctl>,
    closed: Arc<AtomicBool>,
    thread: Mutex<Option<JoinHandle<()>>>,
}

impl Viewer {
    /// Creates the recording and starts the live server. A file that cannot
    /// be created or an address that cannot be bound is an error (the
    /// caller's usage error, before the program runs).
    pub fn open(dest: &Destinations) -> Result<Arc<Viewer>, String> {
        let ctx = Context::new();
        let mcap = match &dest.record {
            Some(path) => Some(create_recording(&ctx, path)?),
            None => None,
        };
        let (server, live) = match dest.live {
            Some(addr) => {
                let handle = ctx
                    .websocket_server()
                    .name("rsx")
                    .bind(addr.ip().to_string(), addr.port())
                    .start_blocking()
                    .map_err(|e| format!("cannot serve the live view on {addr}: {e}"))?;
                let bound = SocketAddr::new(addr.ip(), handle.port());
                (Some(handle), Some(bound))
            }
            None => (None, None),
        };
        let sampler::Running {
            tx: sampler,
            closed,
            thread,
        } = sampler::start(ctx.clone())?;
        Ok(Arc::new(Viewer {
            ctx,
            mcap: Mutex::new(mcap),
            server: Mutex::new(server),
            live,
            messages: OnceLock::new(),
            sampler,
            closed,
            thread: Mutex::new(Some(thread)),
        }))
    }

    /// The observer of one robot: topics under `/rsx`, or `/rsx/NAME` for
    /// a robot of a scenario.
    pub fn robot(self: &Arc<Self>, name: Option<&str>) -> Arc<robot::RobotView> {
        Arc::new(robot::RobotView::new(self.clone(), name))
    }

    /// A JSON channel with its schema on this viewer's context.
    fn json_channel(&self, topic: &str, schema: &(&'static str, &'static str)) -> Option<Arc<RawChannel>> {
        sampler::json_channel(&self.ctx, topic, schema)
    }

    /// A new robot view's outbox to the servo writer.
    fn outbox(&self, prefix: String) -> Arc<sampler::Outbox> {
        sampler::outbox(&self.sampler, &self.closed, prefix)
    }

    /// `/rsx/messages`, made on first use.
    fn messages(&self) -> Option<&Arc<RawChannel>> {
        if self.messages.get().is_none() {
            let ch = self.json_channel("/rsx/messages", &schema::MESSAGE)?;
            let _ = self.messages.set(ch);
        }
        self.messages.get()
    }

    /// Finishes the recording (its summary and index written, the file
    /// flushed) and stops the live server. Later calls do nothing.
    pub fn close(&self) -> Result<(), String> {
        // The servo writer first: what the robots reported is written.
        let thread = self.thread.lock().map(|mut t| t.take()).unwrap_or(None);
        if let Some(thread) = thread {
            let (done, wait) = std::sync::mpsc::sync_channel(1);
            if self.sampler.send(sampler::Ctl::Finish(done)).is_ok() {
                let _ = wait.recv();
            }
            let _ = thread.join();
        }
        let server = self.server.lock().map(|mut s| s.take()).unwrap_or(None);
        if let Some(s) = server {
            s.stop().wait_blocking();
        }
        let mcap = self.mcap.lock().map(|mut m| m.take()).unwrap_or(None);
        match mcap {
            Some(m) => m
                .close()
                .map(|_| ())
                .map_err(|e| format!("cannot finish the recording: {e}")),
            None => Ok(()),
        }
    }
}

impl Drop for Viewer {
    fn drop(&mut self) {
        let _ = self.close();
    }
}

/// Creates (or replaces) the recording at `path`.
fn create_recording(ctx: &Arc<Context>, path: &Path) -> Result<McapWriterHandle<BufWriter<File>>, String> {
    let file =
        File::create(path).map_err(|e| format!("cannot write the recording {}: {e}", path.display()))?;
    ctx.mcap_writer_with_options(write_options())
        .create(BufWriter::new(file))
        .map_err(|e| format!("cannot write the recording {}: {e}", path.display()))
}

/// How a recording is written: in small chunks, not compressed, without
/// CRCs (a CRC of 0 is "not computed" in MCAP; computing them is a fifth of
/// the writer's work per message, benches/viewer.rs).
pub fn write_options() -> McapWriteOptions {
    McapWriteOptions::default()
        .compression(None)
        .chunk_size(Some(CHUNK_BYTES))
        .calculate_chunk_crcs(false)
        .calculate_data_section_crc(false)
}

/// Robot time in ms as a recording's nanoseconds.
fn nanos(ms: i64) -> u64 {
    u64::try_from(ms).unwrap_or(0).saturating_mul(1_000_000)
}
