//! The servo writer: one thread of the viewer that turns what each robot
//! reports of its servos into `/rsx/.../servo/N` messages, so the robot's
//! own thread only hands over small plain data ([`Job`]s) and goes on.
//!
//! Each robot view has an [`Outbox`]; the robot pushes its jobs into it
//! (no message, no wake-up per job) and the thread takes them all at once
//! when a batch is full, when a motion starts on the paced clock, and at
//! least every [`IDLE`] otherwise. An outbox holds at most [`CAP`] jobs: a
//! robot that reports faster than the thread writes waits for it.
//!
//! A run (a command on a simulated pod) is written as [`Run::report`]
//! samples it. A motion reported as it starts (the paced clock,
//! [`Job::Started`]) is streamed instead: its start at once, then a sample
//! every 50 ms of robot time as the wall clock reaches it (so a live view
//! draws it while it moves), and the rest up to where it ended with its
//! end when the robot reports that it has ended.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError, SyncSender};
use std::sync::{Arc, Condvar, Mutex};
use std::time::{Duration, Instant};

use foxglove::{Context, PartialMetadata, RawChannel};

use super::{json, nanos, schema};
use crate::robot::observe::{Run, ServoSample};

/// Jobs a robot hands over at once, when it reports quickly.
pub const BATCH: usize = 256;
/// Most jobs waiting in an outbox.
pub const CAP: usize = 16 * BATCH;
/// The longest a job waits when nothing else wakes the thread.
pub const IDLE: Duration = Duration::from_millis(20);
/// How far a streamed sample trails the wall clock: a motion interrupted
/// (Ctrl-C) ends where the robot's clock noticed, and the robot reports
/// that end within this, so nothing is streamed past it.
pub const LAG: Duration = Duration::from_millis(20);

/// What a robot reports of its servos.
pub enum Job {
    /// A servo's state at a robot time (a target without a simulated pod).
    Sample(i64, ServoSample),
    /// A motion starting on the paced clock at the wall-clock instant.
    Started(Run, Instant),
    /// A run that ended at a robot time.
    Ran(Run, i64),
}

/// One robot view's jobs on their way to the thread.
pub struct Outbox {
    /// `/rsx` or `/rsx/NAME`.
    prefix: String,
    jobs: Mutex<Vec<Job>>,
    /// Signalled when the thread has taken the jobs (or has stopped).
    taken: Condvar,
    closed: Arc<AtomicBool>,
    wake: SyncSender<Ctl>,
}

impl Outbox {
    /// Hands `job` over; `now`: wake the thread at once (a live view waits
    /// for it). Waits while the outbox is full; drops the job once the
    /// viewer is closed.
    pub fn push(&self, job: Job, now: bool) {
        let Ok(mut jobs) = self.jobs.lock() else {
            return;
        };
        while jobs.len() >= CAP && !self.closed.load(Ordering::Acquire) {
            jobs = match self.taken.wait(jobs) {
                Ok(j) => j,
                Err(_) => return,
            };
        }
        if self.closed.load(Ordering::Acquire) {
            return;
        }
        jobs.push(job);
        let full = jobs.len() == BATCH;
        drop(jobs);
        if now || full {
            // A full control channel means the thread is awake already.
            let _ = self.wake.try_send(Ctl::Wake);
        }
    }

    /// Every job waiting, in order.
    fn take(&self) -> Vec<Job> {
        let Ok(mut jobs) = self.jobs.lock() else {
            return Vec::new();
        };
        let out = std::mem::take(&mut *jobs);
        self.taken.notify_all();
        out
    }
}

/// What wakes the thread besides the clock.
pub enum Ctl {
    /// A new robot view.
    View(Arc<Outbox>),
    /// Jobs are waiting.
    Wake,
    /// Write everything waiting, then say so and stop.
    Finish(SyncSender<()>),
}

/// The thread's side of the viewer.
pub struct Sampler {
    ctx: Arc<Context>,
    closed: Arc<AtomicBool>,
    views: Vec<View>,
}

/// One robot view as the thread writes it.
struct View {
    outbox: Arc<Outbox>,
    /// Servo N's channel at N - 1, made on first use.
    channels: Vec<Option<Arc<RawChannel>>>,
    buf: Vec<u8>,
    /// The motion being streamed.
    stream: Option<Stream>,
}

/// A motion streamed while it runs.
struct Stream {
    run: Run,
    /// The wall-clock instant of its start.
    at: Instant,
    /// The robot times of the samples along it not yet written.
    times: std::iter::Peekable<Box<dyn Iterator<Item = i64> + Send>>,
    /// The robot time of the last sample written.
    last: i64,
}

impl Stream {
    /// When the next sample is due on the wall clock ([`LAG`] after robot
    /// time has reached it).
    fn due(&mut self) -> Option<Instant> {
        let t = *self.times.peek()?;
        let ms = u64::try_from(t.saturating_sub(self.run.t0)).unwrap_or(0);
        self.at.checked_add(Duration::from_millis(ms))?.checked_add(LAG)
    }
}

/// The running thread: its control end, the flag that tells the outboxes
/// it has stopped, and its handle.
pub struct Running {
    pub tx: SyncSender<Ctl>,
    pub closed: Arc<AtomicBool>,
    pub thread: std::thread::JoinHandle<()>,
}

/// Starts the thread writing to `ctx`'s servo channels.
pub fn start(ctx: Arc<Context>) -> Result<Running, String> {
    let (tx, rx) = std::sync::mpsc::sync_channel(64);
    let closed = Arc::new(AtomicBool::new(false));
    let mut sampler = Sampler {
        ctx,
        closed: closed.clone(),
        views: Vec::new(),
    };
    let handle = std::thread::Builder::new()
        .name("rsx-viewer".into())
        .spawn(move || sampler.run(&rx))
        .map_err(|e| format!("cannot start the viewer: {e}"))?;
    Ok(Running {
        tx,
        closed,
        thread: handle,
    })
}

/// A robot view's outbox, known to the thread.
pub fn outbox(tx: &SyncSender<Ctl>, closed: &Arc<AtomicBool>, prefix: String) -> Arc<Outbox> {
    let outbox = Arc::new(Outbox {
        prefix,
        jobs: Mutex::new(Vec::new()),
        taken: Condvar::new(),
        closed: closed.clone(),
        wake: tx.clone(),
    });
    let _ = tx.send(Ctl::View(outbox.clone()));
    outbox
}

impl Sampler {
    fn run(&mut self, rx: &Receiver<Ctl>) {
        loop {
            let worked = self.sweep();
            let now = Instant::now();
            let wait = match self.next_due() {
                Some(due) => due.saturating_duration_since(now).min(IDLE),
                None => IDLE,
            };
            let ctl = if worked {
                rx.try_recv().ok()
            } else {
                match rx.recv_timeout(wait) {
                    Ok(c) => Some(c),
                    Err(RecvTimeoutError::Timeout) => None,
                    Err(RecvTimeoutError::Disconnected) => return self.finish(None),
                }
            };
            match ctl {
                Some(Ctl::View(outbox)) => self.add(outbox),
                Some(Ctl::Finish(done)) => return self.finish(Some(done)),
                Some(Ctl::Wake) | None => {}
            }
        }
    }

    fn add(&mut self, outbox: Arc<Outbox>) {
        self.views.push(View {
            outbox,
            channels: Vec::new(),
            buf: Vec::new(),
            stream: None,
        });
    }

    /// Writes what is waiting, then closes the outboxes (a robot still
    /// reporting is not kept waiting) and says so.
    fn finish(&mut self, done: Option<SyncSender<()>>) {
        while self.sweep() {}
        self.closed.store(true, Ordering::Release);
        for v in &self.views {
            v.outbox.take();
        }
        if let Some(done) = done {
            let _ = done.send(());
        }
    }

    /// Writes every job waiting and every streamed sample due; whether
    /// there were jobs.
    fn sweep(&mut self) -> bool {
        let mut worked = false;
        let ctx = self.ctx.clone();
        for v in &mut self.views {
            let jobs = v.outbox.take();
            worked |= !jobs.is_empty();
            for job in jobs {
                v.job(&ctx, job);
            }
            v.stream_due(&ctx, Instant::now());
        }
        worked
    }

    fn next_due(&mut self) -> Option<Instant> {
        self.views
            .iter_mut()
            .filter_map(|v| v.stream.as_mut()?.due())
            .min()
    }
}

impl View {
    fn job(&mut self, ctx: &Arc<Context>, job: Job) {
        match job {
            Job::Sample(ms, s) => self.write(ctx, ms, &s),
            Job::Started(run, at) => {
                run.starts(|t, s| self.write(ctx, t, s));
                let times: Box<dyn Iterator<Item = i64> + Send> = Box::new(run.sample_times(i64::MAX));
                self.stream = Some(Stream {
                    last: run.t0,
                    run,
                    at,
                    times: times.peekable(),
                });
            }
            Job::Ran(run, end) => match self.stream.take() {
                Some(st) if st.run.t0 == run.t0 => {
                    for t in st.times.take_while(|&t| t < end) {
                        st.run.along(t, |t, s| self.write(ctx, t, s));
                    }
                    // Where it stopped, never before what was streamed (the
                    // robot was slow to report an interruption): the
                    // samples stay in order.
                    let last = st.last;
                    st.run.ends(end, |t, s| self.write(ctx, t.max(last), s));
                }
                _ => run.report(end, |t, s| self.write(ctx, t, s)),
            },
        }
    }

    /// Writes the streamed samples due by `now`.
    fn stream_due(&mut self, ctx: &Arc<Context>, now: Instant) {
        let Some(mut st) = self.stream.take() else {
            return;
        };
        while st.due().is_some_and(|due| due <= now) {
            if let Some(t) = st.times.next() {
                st.run.along(t, |t, s| self.write(ctx, t, s));
                st.last = t;
            }
        }
        self.stream = Some(st);
    }

    fn write(&mut self, ctx: &Arc<Context>, ms: i64, s: &ServoSample) {
        let n = s.servo;
        if self.channels.len() < n {
            self.channels.resize(n, None);
        }
        let Some(slot) = n.checked_sub(1).and_then(|i| self.channels.get_mut(i)) else {
            return;
        };
        if slot.is_none() {
            *slot = json_channel(ctx, &format!("{}/servo/{n}", self.outbox.prefix), &schema::SERVO);
        }
        let Some(channel) = slot.as_deref() else {
            return;
        };
        if channel.has_sinks() {
            json::servo(&mut self.buf, s);
            channel.log_with_meta(&self.buf, PartialMetadata::with_log_time(nanos(ms)));
        }
    }
}

/// A JSON channel with its schema on `ctx`.
pub fn json_channel(
    ctx: &Arc<Context>,
    topic: &str,
    schema: &(&'static str, &'static str),
) -> Option<Arc<RawChannel>> {
    ctx.channel_builder(topic)
        .message_encoding("json")
        .schema(foxglove::Schema::new(schema.0, "jsonschema", schema.1.as_bytes()))
        .build_raw()
        .ok()
}
