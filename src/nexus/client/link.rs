//! The client's connections, with blocking sockets: one reader thread per
//! connection parses what the Nexus sends and updates the shared [`State`]
//! (replies, the Usbor list, identity, pod state from `pss`/`psx`, servo
//! properties from `pHb`, sensors from `sHb`); the interpreter's thread
//! sends requests and waits on the state's condition variable; a pinger
//! thread pings every connection each second and declares the Nexus gone
//! when any request stays unanswered past the timeout (the Nexway's 60 s).
//!
//! What a hostile server can make the client keep is bounded: frames are
//! capped at [`crate::nexus::MAX_MSG_BYTES`], property values are kept only
//! for servos 1..32 and sensors 1..48 of the followed pod, and event
//! queues are capped.

use std::collections::{HashMap, HashSet, VecDeque};
use std::io::{Read, Write};
use std::net::{Shutdown, TcpStream, ToSocketAddrs};
use std::sync::atomic::{AtomicI64, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use crate::nexus::wire::client_msg::{self, ClientElem};
use crate::nexus::wire::reader::ServerReader;
use crate::nexus::wire::server_msg::{self, ErrReply, Identity, PropTag, PsxKind, ServerElem};
use crate::stop::Stop;
use crate::sync::{Interrupt, Wake, Woke};

pub const NEXUS: usize = 0;
pub const USBOR: usize = 1;

const MAX_SERVO_ID: i64 = 32;
const MAX_SENSOR_ID: i64 = 48;
const MAX_EVENTS: usize = 256;

#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Reply {
    Ok,
    Err(ErrReply),
}

/// What the client knows, updated by the reader threads.
#[derive(Default)]
pub struct State {
    /// The pod whose state is followed, and this client's Usbor repName.
    pub pod: i64,
    pub my_rep: Option<String>,
    /// Requests sent and not answered yet, with when they were sent.
    pub pending: HashMap<(usize, i64), Instant>,
    /// Requests whose replies the main thread wants.
    pub wanted: HashSet<(usize, i64)>,
    pub replies: HashMap<(usize, i64), Reply>,
    pub open_ack: [Option<String>; 2],
    pub identify: Option<(String, String)>,
    pub usbors: Option<Vec<String>>,
    pub identity: Option<Identity>,
    /// (property tag index, servo) -> value.
    pub props: HashMap<(usize, i64), i64>,
    pub sensors: HashMap<i64, i64>,
    pub have_phb: bool,
    pub paused: bool,
    /// The pod's activity (`act code`: 0 idle, 1 working, 2 stopping).
    pub act: i64,
    /// Our pod commands (by seq) that have finished, with how many
    /// property heartbeats had arrived by then and when.
    pub finished: HashMap<i64, (u64, Instant)>,
    /// Property heartbeats of the followed pod so far.
    pub phb_count: u64,
    /// The device's property heartbeat interval (`uHb phbi`, 1/64 s; 255 =
    /// off), once reported.
    pub phbi: Option<i64>,
    /// Scripting exceptions on our pod.
    pub psx: VecDeque<PsxKind>,
    /// Why the connection is unusable.
    pub fatal: Option<String>,
    pub closing: bool,
}

pub struct Shared {
    m: Mutex<State>,
    cv: Condvar,
    pub timeout: Duration,
    /// Ctrl-C: a request waiting for its reply gives up (see
    /// [`Link::call`]).
    interrupt: Mutex<Option<Interrupt>>,
}

/// How long a request made after Ctrl-C (the `stp` that stops the pod,
/// `ackFlush`) waits for its reply: the run is ending, and a Nexus that
/// does not answer must not hold it up.
pub const STOP_WAIT: Duration = Duration::from_secs(1);

/// Why a wait ended without its result.
#[derive(Debug, PartialEq, Eq)]
pub enum WaitErr {
    Timeout,
    Fatal(String),
    Interrupted,
}

impl Shared {
    pub fn new(timeout: Duration) -> Arc<Shared> {
        Arc::new(Shared {
            m: Mutex::new(State::default()),
            cv: Condvar::new(),
            timeout,
            interrupt: Mutex::new(None),
        })
    }

    /// Makes every [`Link::call`] end when `flag` is raised, and a raise
    /// wake every wait (they sleep to their deadline, not in slices).
    pub fn set_interrupt(self: &Arc<Self>, flag: Interrupt) {
        let waker: Arc<dyn Wake> = self.clone();
        flag.on_raise(Arc::downgrade(&waker));
        *crate::sync::lock(&self.interrupt) = Some(flag);
    }

    fn interrupt(&self) -> Option<Interrupt> {
        crate::sync::lock(&self.interrupt).clone()
    }

    pub fn lock(&self) -> MutexGuard<'_, State> {
        crate::sync::lock(&self.m)
    }

    fn fail(&self, why: String) {
        let mut st = self.lock();
        if st.fatal.is_none() && !st.closing {
            st.fatal = Some(why);
        }
        drop(st);
        self.cv.notify_all();
    }

    /// Waits until `f` yields a value, the deadline passes, the connection
    /// fails or `interrupt` is raised (the one given to
    /// [`set_interrupt`](Shared::set_interrupt), which wakes the wait).
    pub fn wait_for<T>(
        &self,
        deadline: Option<Instant>,
        interrupt: Option<&Interrupt>,
        mut f: impl FnMut(&mut State) -> Option<T>,
    ) -> Result<T, WaitErr> {
        let mut st = self.lock();
        loop {
            if let Some(v) = f(&mut st) {
                return Ok(v);
            }
            if let Some(why) = &st.fatal {
                return Err(WaitErr::Fatal(why.clone()));
            }
            if interrupt.is_some_and(|i| i.is_raised()) {
                return Err(WaitErr::Interrupted);
            }
            st = match deadline {
                Some(d) => {
                    let now = Instant::now();
                    if now >= d {
                        return Err(WaitErr::Timeout);
                    }
                    crate::sync::wait_timeout(&self.cv, st, d - now)
                }
                None => crate::sync::wait(&self.cv, st),
            };
        }
    }
}

impl Wake for Shared {
    fn wake(&self) {
        // Under the lock: a wait between its look at the flag and its
        // sleep is not missed.
        drop(self.lock());
        self.cv.notify_all();
    }
}

/// One connection to the Nexus.
pub struct Link {
    pub chan: usize,
    writer: Mutex<TcpStream>,
    sock: TcpStream,
    next_id: AtomicI64,
    shared: Arc<Shared>,
}

fn now_millis() -> i64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_millis() as i64)
}

impl Link {
    /// Connects and starts the reader thread.
    pub fn connect(addr: &str, chan: usize, shared: &Arc<Shared>) -> Result<Arc<Link>, Stop> {
        let addrs: Vec<_> = addr
            .to_socket_addrs()
            .map_err(|e| format!("cannot find the Nexus host `{addr}`: {e}"))?
            .collect();
        let mut last = None;
        let mut sock = None;
        for a in &addrs {
            match TcpStream::connect_timeout(a, Duration::from_secs(10)) {
                Ok(s) => {
                    sock = Some(s);
                    break;
                }
                Err(e) => last = Some(e),
            }
        }
        let Some(sock) = sock else {
            let why = match last {
                Some(e) if e.kind() == std::io::ErrorKind::ConnectionRefused => {
                    "connection refused (is a Nexus running there? `rsx nexus` starts a virtual one)"
                        .to_string()
                }
                Some(e) => e.to_string(),
                None => "no address".to_string(),
            };
            return Err(Stop::Failed(format!(
                "cannot connect to the Nexus at {addr}: {why}"
            )));
        };
        let _ = sock.set_nodelay(true);
        let _ = sock.set_write_timeout(Some(Duration::from_secs(10)));
        let clone = |s: &TcpStream| {
            s.try_clone()
                .map_err(|e| format!("cannot use the connection to {addr}: {e}"))
        };
        let link = Arc::new(Link {
            chan,
            writer: Mutex::new(clone(&sock)?),
            sock: clone(&sock)?,
            next_id: AtomicI64::new(0),
            shared: Arc::clone(shared),
        });
        let reader = Arc::clone(&link);
        std::thread::Builder::new()
            .name("rsx-nexus-reader".into())
            .spawn(move || reader.read_loop(sock))
            .map_err(|e| format!("cannot start the Nexus reader: {e}"))?;
        Ok(link)
    }

    fn write(&self, text: &str) -> Result<(), Stop> {
        let mut w = crate::sync::lock(&self.writer);
        w.write_all(text.as_bytes()).map_err(|e| {
            let why = format!("lost the connection to the Nexus: {e}");
            self.shared.fail(why.clone());
            Stop::Failed(why)
        })
    }

    /// Sends a message without an id (no reply).
    pub fn notify(&self, elems: &[ClientElem]) -> Result<(), Stop> {
        self.write(&client_msg::write(None, elems))
    }

    /// Sends a request (ids 1..255, wrapping); returns its id.
    pub fn request(&self, elems: &[ClientElem], wanted: bool) -> Result<i64, Stop> {
        let id = self.next_id.fetch_add(1, Ordering::Relaxed) % 255 + 1;
        {
            let mut st = self.shared.lock();
            st.pending.insert((self.chan, id), Instant::now());
            st.replies.remove(&(self.chan, id));
            if wanted {
                st.wanted.insert((self.chan, id));
            }
        }
        self.write(&client_msg::write(Some(id), elems))?;
        Ok(id)
    }

    /// Sends a request and waits for its OK or err, until the Nexus's
    /// timeout or Ctrl-C (then it stops with [`Stop::Interrupted`]).
    pub fn call(&self, elems: &[ClientElem]) -> Result<Reply, Stop> {
        let flag = self.shared.interrupt();
        self.call_within(elems, self.shared.timeout, flag.as_ref())
    }

    /// A request that must go out even after Ctrl-C (stopping the pod):
    /// it waits [`STOP_WAIT`] at most.
    pub fn call_stopping(&self, elems: &[ClientElem]) -> Result<Reply, Stop> {
        self.call_within(elems, STOP_WAIT.min(self.shared.timeout), None)
    }

    fn call_within(
        &self,
        elems: &[ClientElem],
        limit: Duration,
        interrupt: Option<&Interrupt>,
    ) -> Result<Reply, Stop> {
        let id = self.request(elems, true)?;
        let deadline = Instant::now() + limit;
        let key = (self.chan, id);
        let r = self
            .shared
            .wait_for(Some(deadline), interrupt, |st| st.replies.remove(&key));
        self.shared.lock().wanted.remove(&key);
        r.map_err(|e| match e {
            WaitErr::Fatal(why) => Stop::Failed(why),
            WaitErr::Interrupted => Stop::Interrupted,
            WaitErr::Timeout => Stop::Failed(format!(
                "the Nexus did not answer `{}` within {} s",
                elems.first().map_or("?", |e| e.name()),
                limit.as_secs_f64()
            )),
        })
    }

    pub fn ping(&self) -> Result<(), Stop> {
        self.request(&[ClientElem::Ping { time: now_millis() }], false)
            .map(|_| ())
    }

    pub fn close(&self) {
        let _ = self.notify(&[ClientElem::SignOff {
            reason: Some("rsx is done.".into()),
            reason_ex: None,
        }]);
        let _ = self.sock.shutdown(Shutdown::Both);
    }

    fn read_loop(self: Arc<Self>, mut sock: TcpStream) {
        let mut reader = ServerReader::new();
        let mut buf = vec![0u8; 16 * 1024];
        loop {
            let n = match sock.read(&mut buf) {
                Ok(0) => {
                    self.shared.fail("the Nexus closed the connection".into());
                    return;
                }
                Ok(n) => n,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
                Err(e) => {
                    self.shared.fail(format!("lost the connection to the Nexus: {e}"));
                    return;
                }
            };
            // Messages that do not parse are dropped, as the Nexway does.
            for msg in reader
                .feed(buf.get(..n).unwrap_or_default())
                .into_iter()
                .flatten()
            {
                self.absorb(msg);
            }
        }
    }

    fn absorb(&self, msg: server_msg::ServerMsg) {
        let mut pong = Vec::new();
        {
            let mut st = self.shared.lock();
            let st = &mut *st;
            for el in msg.elems {
                match el {
                    ServerElem::Ok | ServerElem::Err(_) => {
                        let Some(id) = msg.id else { continue };
                        let key = (self.chan, id);
                        st.pending.remove(&key);
                        if st.wanted.contains(&key) {
                            let r = match el {
                                ServerElem::Err(e) => Reply::Err(e),
                                _ => Reply::Ok,
                            };
                            st.replies.insert(key, r);
                        }
                    }
                    ServerElem::OpenAck { rep_name, .. } => {
                        if let Some(slot) = st.open_ack.get_mut(self.chan) {
                            *slot = Some(rep_name);
                        }
                    }
                    ServerElem::IdentifyNexus {
                        nexus_ver,
                        rbx_xml_ver,
                    } => st.identify = Some((nexus_ver, rbx_xml_ver)),
                    ServerElem::NHb(h) => {
                        if let Some(u) = h.usbors {
                            st.usbors = Some(u.into_iter().take(64).collect());
                        }
                    }
                    ServerElem::IdUb(id) => st.identity = Some(*id),
                    ServerElem::Ping { time } => pong.push(ClientElem::Pong { time }),
                    ServerElem::SignOff { reason } if !st.closing && st.fatal.is_none() => {
                        st.fatal = Some(format!(
                            "the Nexus closed the connection ({})",
                            reason.unwrap_or_default().replace('\n', " ")
                        ));
                    }
                    ServerElem::Pss(p) if p.pod == st.pod => {
                        if let Some(a) = &p.act {
                            st.act = a.code;
                        }
                        if let Some(f) = &p.finish {
                            if st.my_rep.as_deref() == Some(f.rep_name.as_str()) {
                                if st.finished.len() >= MAX_EVENTS {
                                    st.finished.clear();
                                }
                                st.finished.insert(f.seq, (st.phb_count, Instant::now()));
                            }
                        }
                    }
                    ServerElem::Psx(p) if p.pod == st.pod => {
                        if st.psx.len() >= MAX_EVENTS {
                            st.psx.pop_front();
                        }
                        st.psx.push_back(p.kind);
                    }
                    ServerElem::PHb(h) if h.pod == st.pod => {
                        for (tag, pairs) in h.props {
                            for (servo, v) in pairs {
                                if (1..=MAX_SERVO_ID).contains(&servo) {
                                    st.props.insert((tag as usize, servo), v);
                                }
                            }
                        }
                        if let Some(p) = h.pse {
                            st.paused = p != 0;
                        }
                        st.have_phb = true;
                        st.phb_count += 1;
                    }
                    ServerElem::UHb(h) => {
                        if let Some(v) = h.phbi {
                            st.phbi = Some(v);
                        }
                    }
                    ServerElem::SHb(h) if h.pod == st.pod => {
                        for (id, v) in h.sns.unwrap_or_default() {
                            if (1..=MAX_SENSOR_ID).contains(&id) {
                                st.sensors.insert(id, v);
                            }
                        }
                    }
                    _ => {}
                }
            }
        }
        self.shared.cv.notify_all();
        if !pong.is_empty() {
            let _ = self.notify(&pong);
        }
    }
}

/// Pings every link each second until closing; fails the connection when a
/// request has waited longer than the timeout.
pub fn start_pinger(shared: Arc<Shared>, links: Vec<Arc<Link>>, stop: Interrupt) {
    let _ = std::thread::Builder::new()
        .name("rsx-nexus-pinger".into())
        .spawn(move || loop {
            // One sleep a second, ended at once by `stop`.
            if stop.sleep_until(Instant::now() + Duration::from_secs(1)) == Woke::Raised {
                return;
            }
            let late = {
                let st = shared.lock();
                if st.closing || st.fatal.is_some() {
                    return;
                }
                st.pending.values().any(|t| t.elapsed() > shared.timeout)
            };
            if late {
                shared.fail(format!(
                    "the Nexus stopped answering (no reply within {} s)",
                    shared.timeout.as_secs_f64()
                ));
                return;
            }
            for l in &links {
                let _ = l.ping();
            }
        });
}

/// The index of a property tag in [`State::props`].
pub fn tag_index(t: PropTag) -> usize {
    t as usize
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A wait for a reply is one sleep to its deadline: the raise of the
    /// interrupt given to `set_interrupt` is what ends it early (without
    /// the wake it would sleep its 10 s).
    #[test]
    fn a_raise_ends_a_wait_for_a_reply_at_once() {
        let shared = Shared::new(Duration::from_secs(30));
        let flag = Interrupt::new();
        shared.set_interrupt(flag.clone());
        let raiser = flag.raise_after(Duration::from_millis(100));
        let t = Instant::now();
        let r = shared.wait_for(Some(t + Duration::from_secs(10)), Some(&flag), |_| None::<()>);
        let took = t.elapsed();
        let _ = raiser.join();
        assert_eq!(r, Err(WaitErr::Interrupted));
        assert!(
            took >= Duration::from_millis(100),
            "ended before the raise: {took:?}"
        );
        assert!(took < Duration::from_secs(5), "slept on past the raise: {took:?}");
    }
}
