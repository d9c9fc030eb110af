//! One pod of the simulated Usbor and its Scripter (docs/nexus.md, "Scripting"): per
//! client FIFO queues served round-robin, one pod command at a time, each
//! announced with `podCmdStart` and closed with `podCmdFinish`; errors and
//! stops reported in `pss` to every client and in `psx` to the client whose
//! command ran, which then "dumps" (its queue is dropped and further pod
//! commands get 515) until it sends `ackFlush`.
//!
//! Native commands run on the simulated device in real time (scaled by
//! the server's time scale): the Scripter waits for each motion to end
//! before the next command, which is what the real Nexus's hopper flow
//! amounts to for a client. `wait` sleeps in the Nexus and is not paused
//! by `pse`; motion is.

use std::collections::{HashSet, VecDeque};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::{Duration, Instant};

use tokio::sync::{oneshot, watch, Notify};

use super::device::Device;
use super::peer::{broadcast, Clients, Peer};
use crate::nexus::wire::server_msg::{
    self, Act, CmdRef, Pss, Psx, PsxKind, ScriptErr, ScriptPos, ScriptSlot, ServerElem, WaitCount,
};
use crate::rascal::codes;
use crate::rascal::engine::{firmware_error, Exec, ScriptError, Step};
use crate::rascal::native;
use crate::rascal::script::Script;
use crate::robot::pod::PodConfig;
use crate::sync::lock;

/// Most pod commands one client may have queued on one pod.
pub const MAX_QUEUED: usize = 256;
/// The longest motion or wait (about 30 years: `wait 2147483647` fits).
const MAX_SLEEP: Duration = Duration::from_secs(1_000_000_000);
/// Most script bytes one client may have queued on one pod.
pub const MAX_QUEUED_BYTES: usize = 8 << 20;

/// A queued pod command.
#[derive(Clone, Debug)]
pub enum JobKind {
    Quick { name: String, text: String },
    Assign { name: String, text: String },
    Lines { start: i64, end: i64 },
    Macro { name: String, iters: i64 },
}

impl JobKind {
    fn bytes(&self) -> usize {
        match self {
            JobKind::Quick { name, text } | JobKind::Assign { name, text } => name.len() + text.len(),
            JobKind::Macro { name, .. } => name.len(),
            JobKind::Lines { .. } => 0,
        }
    }
}

struct Job {
    kind: JobKind,
    seq: i64,
    peer: Peer,
}

struct ClientQueue {
    conn: u64,
    jobs: VecDeque<Job>,
    bytes: usize,
}

struct Slot {
    script: Arc<Script>,
    script_mod: i64,
    name: String,
    rep: String,
    seq: i64,
}

impl Slot {
    fn empty() -> Slot {
        Slot {
            script: Arc::new(Script::default()),
            script_mod: 1,
            name: String::new(),
            rep: String::new(),
            seq: -1,
        }
    }

    fn wire(&self) -> ScriptSlot {
        ScriptSlot {
            script_mod: self.script_mod,
            script_name: self.name.clone(),
            rep_name: self.rep.clone(),
            seq: self.seq,
            text: self.script.text.clone(),
        }
    }
}

struct Running {
    rep: Arc<str>,
    seq: i64,
    peer: Peer,
    stopping: bool,
    curr: Option<ScriptPos>,
    acks: Vec<oneshot::Sender<()>>,
}

struct State {
    dev: Device,
    queues: Vec<ClientQueue>,
    rr: usize,
    dumping: HashSet<u64>,
    running: Option<Running>,
    main: Slot,
    quick: Slot,
    wait_mod: i64,
    wait_count: i64,
    act: Act,
    /// Late-heartbeat mode: a motion has ended and its property heartbeat
    /// waits until the pod command's `podCmdFinish` has gone out.
    phb_held: bool,
}

pub struct PodCtl {
    pub id: i64,
    clients: Clients,
    state: Mutex<State>,
    wake: Notify,
    events: watch::Sender<u64>,
    start: Instant,
    time_scale: f64,
    /// Send the heartbeat that reports a finished motion this long after
    /// `podCmdFinish` (as a real Usbor does) instead of before it.
    late_phb: Option<Duration>,
}

/// Why a step of a running command did not complete.
enum Halt {
    Stopped,
}

impl PodCtl {
    pub fn new(
        id: i64,
        config: PodConfig,
        clients: Clients,
        start: Instant,
        time_scale: f64,
        late_phb: Option<Duration>,
    ) -> PodCtl {
        PodCtl {
            id,
            clients,
            state: Mutex::new(State {
                dev: Device::new(config),
                queues: Vec::new(),
                rr: 0,
                dumping: HashSet::new(),
                running: None,
                main: Slot::empty(),
                quick: Slot::empty(),
                wait_mod: 1,
                wait_count: 0,
                act: Act::idle(),
                phb_held: false,
            }),
            wake: Notify::new(),
            events: watch::channel(0).0,
            start,
            time_scale: if time_scale > 0.0 { time_scale } else { 1.0 },
            late_phb,
        }
    }

    fn st(&self) -> MutexGuard<'_, State> {
        lock(&self.state)
    }

    fn ubt(&self) -> i64 {
        ((self.start.elapsed().as_millis() / 10) % 65536) as i64
    }

    /// Device time to real time; capped at [`MAX_SLEEP`].
    fn scaled(&self, ms: u64) -> Duration {
        Duration::try_from_secs_f64(ms as f64 / 1000.0 / self.time_scale)
            .unwrap_or(MAX_SLEEP)
            .min(MAX_SLEEP)
    }

    fn pss(&self, p: Pss) -> String {
        server_msg::one(ServerElem::Pss(Box::new(Pss { pod: self.id, ..p })))
    }

    fn bump(&self) {
        self.events.send_modify(|v| *v = v.wrapping_add(1));
    }

    /// Queues a pod command; `Err(code)` when the client is dumping (515)
    /// or has too much queued (130).
    pub fn queue(&self, peer: &Peer, seq: i64, kind: JobKind) -> Result<(), i64> {
        let mut st = self.st();
        if st.dumping.contains(&peer.conn) {
            return Err(codes::RESYNC);
        }
        let q = match st.queues.iter().position(|q| q.conn == peer.conn) {
            Some(i) => st.queues.get_mut(i),
            None => {
                st.queues.push(ClientQueue {
                    conn: peer.conn,
                    jobs: VecDeque::new(),
                    bytes: 0,
                });
                st.queues.last_mut()
            }
        };
        // There is a queue now (found or just pushed).
        let Some(q) = q else {
            return Err(codes::CANNOT_NOW);
        };
        let n = kind.bytes();
        if q.jobs.len() >= MAX_QUEUED || q.bytes + n > MAX_QUEUED_BYTES {
            return Err(codes::CANNOT_NOW);
        }
        q.bytes += n;
        q.jobs.push_back(Job {
            kind,
            seq,
            peer: peer.clone(),
        });
        Ok(())
    }

    /// Lets the Scripter look at the queues.
    pub fn wake(&self) {
        self.wake.notify_one();
    }

    pub fn is_dumping(&self, conn: u64) -> bool {
        self.st().dumping.contains(&conn)
    }

    pub fn ack_flush(&self, conn: u64) {
        self.st().dumping.remove(&conn);
    }

    fn dump(st: &mut State, conn: u64) {
        st.dumping.insert(conn);
        if let Some(q) = st.queues.iter_mut().find(|q| q.conn == conn) {
            q.jobs.clear();
            q.bytes = 0;
        }
    }

    pub fn remove_client(&self, conn: u64) {
        let mut st = self.st();
        st.queues.retain(|q| q.conn != conn);
        st.dumping.remove(&conn);
    }

    /// The full scripting state (answer to `rfPd`).
    pub fn full_pss(&self) -> String {
        let st = self.st();
        self.pss(Pss {
            act: Some(st.act.clone()),
            main: Some(st.main.wire()),
            quick: Some(st.quick.wire()),
            wait: Some(WaitCount {
                wait_mod: st.wait_mod,
                count: st.wait_count,
            }),
            ..Pss::default()
        })
    }

    /// Full property and sensor heartbeats (the device's answer to `rfPd`).
    pub fn full_heartbeats(&self) -> (String, String) {
        let mut st = self.st();
        let ubt = self.ubt();
        let p = st
            .dev
            .phb(self.id, Instant::now(), ubt, true)
            .map(|h| server_msg::one(ServerElem::PHb(h)));
        let s = server_msg::one(ServerElem::SHb(st.dev.shb(self.id, ubt)));
        (p.unwrap_or_default(), s)
    }

    /// A periodic property heartbeat: sent when something changed. In
    /// late-heartbeat mode a motion that has ended is reported only after
    /// its pod command's `podCmdFinish`.
    pub fn heartbeat(&self, ubt: i64) {
        let mut st = self.st();
        if self.late_phb.is_some()
            && (st.phb_held || st.dev.remaining(Instant::now()) == Some(Duration::ZERO))
        {
            return;
        }
        self.send_phb(&mut st, ubt);
    }

    fn send_phb(&self, st: &mut State, ubt: i64) {
        if let Some(h) = st.dev.phb(self.id, Instant::now(), ubt, false) {
            broadcast(&self.clients, &server_msg::one(ServerElem::PHb(h)));
        }
    }

    /// `stp`: stops the running pod command (nothing when idle). The
    /// receiver fires once the command has finished.
    pub fn stop(&self, stopper: &str) -> Option<oneshot::Receiver<()>> {
        let mut st = self.st();
        let (tx, rx) = oneshot::channel();
        let (curr, peer) = {
            let running = st.running.as_mut()?;
            running.acks.push(tx);
            if running.stopping {
                return Some(rx);
            }
            running.stopping = true;
            (running.curr.clone(), running.peer.clone())
        };
        st.act = Act::stopping();
        broadcast(
            &self.clients,
            &self.pss(Pss {
                act: Some(Act::stopping()),
                curr,
                ..Pss::default()
            }),
        );
        peer.send(server_msg::one(ServerElem::Psx(Psx {
            pod: self.id,
            kind: PsxKind::Stopped {
                stopper: stopper.to_string(),
            },
        })));
        Self::dump(&mut st, peer.conn);
        st.dev.stop_motion(Instant::now());
        drop(st);
        self.bump();
        Some(rx)
    }

    /// The last client left: stop and forget everything queued.
    pub fn stop_all(&self, stopper: &str) {
        self.st().queues.clear();
        let _ = self.stop(stopper);
    }

    /// `pse`: pauses the device, only while a script is working.
    pub fn pause(&self) {
        let mut st = self.st();
        if st.running.is_some() {
            st.dev.pause(Instant::now());
            // The device reports its pause flag at once.
            self.send_phb(&mut st, self.ubt());
        }
        drop(st);
        self.bump();
    }

    /// `upse`: always forwarded.
    pub fn unpause(&self) {
        let mut st = self.st();
        st.dev.unpause(Instant::now());
        self.send_phb(&mut st, self.ubt());
        drop(st);
        self.bump();
    }

    /// Runs one native command at once (teach commands, `pwrServos`).
    /// Returns the firmware error, if any (the Nexus does not report it).
    pub fn immediate(&self, text: &str) -> Result<(), native::FwError> {
        let mut st = self.st();
        let r = native::run(&mut st.dev.pod, text.trim()).map(|_| ());
        self.send_phb(&mut st, self.ubt());
        r
    }

    /// The Scripter: runs queued pod commands one at a time, forever.
    pub async fn scripter(self: Arc<Self>) {
        let mut events = self.events.subscribe();
        let mut finishing = false;
        loop {
            let job = self.advance(finishing);
            finishing = job.is_some();
            let Some(job) = job else {
                self.wake.notified().await;
                continue;
            };
            self.run_job(job, &mut events).await;
        }
    }

    /// Ends the running pod command (when `finishing`) and starts the next
    /// job, round-robin over the clients, in one `pss` as the Nexus does:
    /// `podCmdFinish` then `podCmdStart` with no activity change between
    /// two commands, `act` idle or working otherwise.
    fn advance(self: &Arc<Self>, finishing: bool) -> Option<(JobKind, Arc<str>)> {
        let mut st = self.st();
        let done = if finishing { st.running.take() } else { None };
        let mut next = None;
        let n = st.queues.len();
        for k in 0..n {
            let i = (st.rr + k) % n;
            let Some(q) = st.queues.get_mut(i) else {
                continue;
            };
            let Some(job) = q.jobs.pop_front() else {
                continue;
            };
            q.bytes = q.bytes.saturating_sub(job.kind.bytes());
            st.rr = i + 1;
            next = Some(job);
            break;
        }
        if done.is_none() && next.is_none() {
            return None;
        }
        let mut p = Pss::default();
        if let Some(r) = &done {
            p.finish = Some(CmdRef {
                pod_cmd_mod: None,
                rep_name: r.rep.to_string(),
                seq: r.seq,
            });
            st.wait_count = 0;
        }
        if let Some(job) = &next {
            p.start = Some(CmdRef {
                pod_cmd_mod: None,
                rep_name: job.peer.rep.to_string(),
                seq: job.seq,
            });
        }
        let act = match (&done, &next) {
            (Some(_), None) => Some(Act::idle()),
            (None, Some(_)) => Some(Act::working()),
            _ => None,
        };
        if let Some(a) = &act {
            st.act = a.clone();
        }
        p.act = act;
        broadcast(&self.clients, &self.pss(p));
        if let Some(r) = done {
            for a in r.acks {
                let _ = a.send(());
            }
        }
        if st.phb_held {
            self.send_late_phb();
        }
        let job = next?;
        let rep = Arc::clone(&job.peer.rep);
        st.running = Some(Running {
            rep: Arc::clone(&rep),
            seq: job.seq,
            peer: job.peer,
            stopping: false,
            curr: None,
            acks: Vec::new(),
        });
        Some((job.kind, rep))
    }

    /// The held heartbeat, a little after `podCmdFinish`.
    fn send_late_phb(self: &Arc<Self>) {
        let delay = self.late_phb.unwrap_or_default();
        let me = Arc::clone(self);
        tokio::spawn(async move {
            tokio::time::sleep(delay).await;
            let mut st = me.st();
            st.phb_held = false;
            me.send_phb(&mut st, me.ubt());
        });
    }

    fn set_slot(&self, st: &mut State, quick: bool, name: String, text: &str, rep: &str) {
        let seq = st.running.as_ref().map_or(-1, |r| r.seq);
        let old = if quick { &st.quick } else { &st.main };
        let slot = Slot {
            script: Arc::new(Script::parse(text)),
            script_mod: old.script_mod + 1,
            name,
            rep: rep.to_string(),
            seq,
        };
        let wire = slot.wire();
        let p = if quick {
            st.quick = slot;
            Pss {
                quick: Some(wire),
                ..Pss::default()
            }
        } else {
            st.main = slot;
            Pss {
                main: Some(wire),
                ..Pss::default()
            }
        };
        broadcast(&self.clients, &self.pss(p));
    }

    async fn run_job(&self, (kind, rep): (JobKind, Arc<str>), ev: &mut watch::Receiver<u64>) {
        let (exec, quick, script_mod) = {
            let mut st = self.st();
            match kind {
                JobKind::Assign { name, text } => {
                    self.set_slot(&mut st, false, name, &text, &rep);
                    return;
                }
                JobKind::Quick { name, text } => {
                    self.set_slot(&mut st, true, name, &text, &rep);
                    (
                        Exec::lines(Arc::clone(&st.quick.script), -1, -1),
                        true,
                        st.quick.script_mod,
                    )
                }
                JobKind::Lines { start, end } => (
                    Exec::lines(Arc::clone(&st.main.script), start, end),
                    false,
                    st.main.script_mod,
                ),
                JobKind::Macro { name, iters } => match Exec::call(Arc::clone(&st.main.script), &name, iters)
                {
                    Ok(e) => (e, false, st.main.script_mod),
                    Err(e) => {
                        let m = st.main.script_mod;
                        self.report(&mut st, e, false, m);
                        return;
                    }
                },
            }
        };
        let _ = self.run_exec(exec, quick, script_mod, ev).await;
    }

    fn stopping(&self) -> bool {
        self.st().running.as_ref().is_none_or(|r| r.stopping)
    }

    async fn run_exec(
        &self,
        mut exec: Exec,
        quick: bool,
        script_mod: i64,
        ev: &mut watch::Receiver<u64>,
    ) -> Result<(), Halt> {
        let at = |span: crate::rascal::script::Span| ScriptPos {
            quick,
            script_mod,
            start: span.start,
            end: span.end,
            line: span.line,
            column: span.column,
        };
        loop {
            if self.stopping() {
                return Err(Halt::Stopped);
            }
            match exec.step() {
                Step::Done => return Ok(()),
                // Endless empty macros: let everything else run.
                Step::Busy => tokio::time::sleep(Duration::from_millis(1)).await,
                Step::Error(e) => {
                    let mut st = self.st();
                    if !st.running.as_ref().is_none_or(|r| r.stopping) {
                        self.report(&mut st, e, quick, script_mod);
                    }
                    return Ok(());
                }
                Step::Native { cmd: c } => {
                    {
                        let mut st = self.st();
                        if st.running.as_ref().is_none_or(|r| r.stopping) {
                            return Err(Halt::Stopped);
                        }
                        let from = st.dev.positions();
                        match native::run(&mut st.dev.pod, &c.text) {
                            Err(fw) => {
                                let e = firmware_error(&c, &fw);
                                self.report(&mut st, e, quick, script_mod);
                                return Ok(());
                            }
                            Ok(ms) => {
                                st.phb_held = false;
                                st.dev.start_motion(from, self.scaled(ms), Instant::now());
                                let pos = at(c.whole());
                                if let Some(r) = st.running.as_mut() {
                                    r.curr = Some(pos.clone());
                                }
                                broadcast(
                                    &self.clients,
                                    &self.pss(Pss {
                                        curr: Some(pos),
                                        ..Pss::default()
                                    }),
                                );
                            }
                        }
                    }
                    self.wait_motion(ev).await?;
                    let mut st = self.st();
                    st.dev.finish_motion();
                    if self.late_phb.is_some() {
                        st.phb_held = true;
                    } else {
                        self.send_phb(&mut st, self.ubt());
                    }
                }
                Step::Wait { cmd: c, tenths, ms } => {
                    {
                        let mut st = self.st();
                        st.wait_mod += 1;
                        st.wait_count = tenths;
                        let pos = at(c.whole());
                        if let Some(r) = st.running.as_mut() {
                            r.curr = Some(pos.clone());
                        }
                        broadcast(
                            &self.clients,
                            &self.pss(Pss {
                                curr: Some(pos),
                                wait: Some(WaitCount {
                                    wait_mod: st.wait_mod,
                                    count: tenths,
                                }),
                                ..Pss::default()
                            }),
                        );
                    }
                    let d = self.scaled(ms);
                    let r = self.sleep(d, ev).await;
                    self.st().wait_count = 0;
                    r?;
                }
            }
        }
    }

    /// Waits for the current motion to end (pauses stop its clock).
    async fn wait_motion(&self, ev: &mut watch::Receiver<u64>) -> Result<(), Halt> {
        loop {
            ev.borrow_and_update();
            let left = {
                let st = self.st();
                if st.running.as_ref().is_none_or(|r| r.stopping) {
                    return Err(Halt::Stopped);
                }
                st.dev.remaining(Instant::now())
            };
            match left {
                Some(d) if d.is_zero() => return Ok(()),
                Some(d) => {
                    tokio::select! {
                        _ = tokio::time::sleep(d) => {}
                        r = ev.changed() => if r.is_err() { return Err(Halt::Stopped) },
                    }
                }
                None => {
                    if ev.changed().await.is_err() {
                        return Err(Halt::Stopped);
                    }
                }
            }
        }
    }

    /// Sleeps `d` unless stopped (pauses do not count).
    async fn sleep(&self, d: Duration, ev: &mut watch::Receiver<u64>) -> Result<(), Halt> {
        let deadline = tokio::time::Instant::now() + d;
        loop {
            ev.borrow_and_update();
            if self.stopping() {
                return Err(Halt::Stopped);
            }
            tokio::select! {
                _ = tokio::time::sleep_until(deadline) => return Ok(()),
                r = ev.changed() => if r.is_err() { return Err(Halt::Stopped) },
            }
        }
    }

    /// Reports a script error: `pss` to all, `psx` to the issuer, who dumps.
    fn report(&self, st: &mut State, e: ScriptError, quick: bool, script_mod: i64) {
        let err = ScriptErr {
            at: ScriptPos {
                quick,
                script_mod,
                start: e.span.start,
                end: e.span.end,
                line: e.span.line,
                column: e.span.column,
            },
            ern: e.code,
            ert: e.token,
            err_msg: Some(codes::text(e.code).to_string()),
        };
        // The Nexus repeats the command it last reported before the error.
        let curr = st.running.as_ref().and_then(|r| r.curr.clone());
        broadcast(
            &self.clients,
            &self.pss(Pss {
                curr,
                err: Some(err.clone()),
                ..Pss::default()
            }),
        );
        if let Some(r) = &st.running {
            let peer = r.peer.clone();
            peer.send(server_msg::one(ServerElem::Psx(Psx {
                pod: self.id,
                kind: PsxKind::Err(err),
            })));
            Self::dump(st, peer.conn);
        }
    }
}
