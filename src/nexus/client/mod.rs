//! `--target nexus://HOST:PORT`: rsx as a Nexway client of a real Robix
//! Nexus (or of `rsx nexus`), implementing [`Robot`].
//!
//! Start-up follows the Nexway (docs/nexus.md, "Start-up"): nexus connection,
//! `identifyNexus` (only Robix XML 1.1.0 is accepted), `refreshNexus` for
//! the Usbor list, then the Usbor connection with `idUb`, `rfUb` and
//! `rfPd` for the pod.
//!
//! Each motion statement is one pod command: its canonical plain Rascal
//! (`Command`'s Display) goes out as a `runQuickScript`, and the statement
//! completes when that command's `podCmdFinish` arrives. There is no
//! batching: the interpreter needs each command's outcome (and `pos()`
//! after it) before it goes on, and an error must point at its own
//! statement. A `psx` error becomes a [`RobotError`] with the Robix code
//! and text, pointed at the argument the Nexus named; the client then
//! sends `ackFlush` as the Nexway does. `pos()`, `prop()` and `sensor()`
//! answer from the latest `pHb`/`sHb`. Robot time is wall-clock time since
//! the connection opened (a real pod cannot run faster).
//!
//! I/O is blocking std::net with reader and pinger threads ([`link`]); the
//! interpreter's thread waits on a condition variable, checking Ctrl-C
//! every 50 ms (then it sends `stp`).

pub mod link;
pub mod url;

use std::sync::Arc;
use std::task::Poll;
use std::time::{Duration, Instant};

use crate::nexus::wire::client_msg::{ClientElem, OpenReq, ScriptReq};
use crate::nexus::wire::server_msg::{PropTag, PsxKind, ScriptErr};
use crate::nexus::RBX_XML_VERSION;
use crate::rascal::codes;
use crate::rascal::native;
use crate::robot::command::{ArgRef, Command};
use crate::robot::command::{PosWord, PropCmd, Servos, Setting, Target};
use crate::robot::pod::PROP_NAMES;
use crate::robot::{NativeError, Refusal, Robot, RobotError};
use crate::stop::Stop;
use crate::sync::Interrupt;

use link::{Link, Reply, Shared, WaitErr, NEXUS, USBOR};

/// How long start-up waits for the Nexus's unsolicited parts (the Usbor
/// list, the first property heartbeat).
const SETTLE: Duration = Duration::from_secs(5);

pub struct NexusRobot {
    url: url::NexusUrl,
    shared: Arc<Shared>,
    nexus: Arc<Link>,
    usbor: Arc<Link>,
    pod: i64,
    servos: usize,
    sensors: usize,
    seq: i64,
    start: Instant,
    interrupt: Interrupt,
    /// Raised to end the pinger (at once).
    pinger_stop: Interrupt,
    /// Our pod command that may still be running (for [`Robot::stop`]).
    in_flight: Option<i64>,
}

/// A property (tag index, servo) and the value a command should leave.
type Expected = ((usize, i64), i64);

/// The heartbeat tags a property command sets.
fn prop_tags(p: PropCmd) -> &'static [PropTag] {
    match p {
        PropCmd::Maxspd => &[PropTag::Mxsp],
        PropCmd::Accel => &[PropTag::Acl],
        PropCmd::Decel => &[PropTag::Dcl],
        PropCmd::Accdec => &[PropTag::Acl, PropTag::Dcl],
        PropCmd::Minpos => &[PropTag::Mnps],
        PropCmd::Maxpos => &[PropTag::Mxps],
        PropCmd::Initpos => &[PropTag::Ntps],
        PropCmd::P0pos => &[PropTag::P0ps],
    }
}

/// Extra time, beyond one heartbeat period, that a property heartbeat may
/// take to arrive after `podCmdFinish`.
const HEARTBEAT_MARGIN: Duration = Duration::from_millis(100);

/// The device's property heartbeat period for `phbi` (1/64 s units;
/// 255 = off: `None`). Until a `uHb` says, the Nexus's start-up value 20.
fn heartbeat_period(phbi: Option<i64>) -> Option<Duration> {
    match phbi.unwrap_or(20) {
        255 => None,
        v => Some(Duration::from_micros(v.clamp(1, 254) as u64 * 15_625)),
    }
}

fn reply_text(e: &crate::nexus::wire::server_msg::ErrReply) -> String {
    e.err_msg
        .clone()
        .unwrap_or_else(|| codes::text(e.ern).to_string())
}

fn expect_ok(r: Result<Reply, Stop>, what: &str) -> Result<(), Stop> {
    match r? {
        Reply::Ok => Ok(()),
        Reply::Err(e) => Err(Stop::Failed(format!(
            "the Nexus refused {what}: {} (error {})",
            reply_text(&e),
            e.ern
        ))),
    }
}

/// A start-up failure, with the connections to close.
fn fail(e: impl Into<Stop>, links: &[&Arc<Link>]) -> (Stop, Vec<Arc<Link>>) {
    (e.into(), links.iter().map(|l| Arc::clone(l)).collect())
}

impl NexusRobot {
    /// Connects to the Nexus named by `url` (`nexus://...`).
    /// [`Stop::Interrupted`] when the interrupt flag (Ctrl-C) was raised
    /// before the robot was ready, whatever the wait it cut short.
    pub fn connect(url_text: &str, interrupt: Interrupt) -> Result<NexusRobot, Stop> {
        let url = url::parse(url_text)?;
        let shared = Shared::new(url.timeout);
        shared.set_interrupt(interrupt.clone());
        shared.lock().pod = url.pod;
        let started = Link::connect(&url.addr, NEXUS, &shared).and_then(|nexus| {
            NexusRobot::start(url, shared, nexus, interrupt.clone()).map_err(|(e, links)| {
                for l in links {
                    l.close();
                }
                e
            })
        });
        started.map_err(|e| {
            if interrupt.is_raised() {
                Stop::Interrupted
            } else {
                e
            }
        })
    }

    fn start(
        url: url::NexusUrl,
        shared: Arc<Shared>,
        nexus: Arc<Link>,
        interrupt: Interrupt,
    ) -> Result<NexusRobot, (Stop, Vec<Arc<Link>>)> {
        let at = &url.addr;
        let r = nexus.call(&[ClientElem::Open(OpenReq::Nexus {
            my_name: url.name.clone(),
        })]);
        expect_ok(r, "the connection").map_err(|e| match e {
            Stop::Failed(m) => fail(format!("{m} ({at})"), &[&nexus]),
            other => fail(other, &[&nexus]),
        })?;
        let r = nexus.call(&[ClientElem::IdentifyNexus]);
        expect_ok(r, "identifyNexus").map_err(|e| fail(e, &[&nexus]))?;
        let ident = shared.lock().identify.clone();
        match ident {
            Some((_, v)) if v == RBX_XML_VERSION => {}
            Some((nv, v)) => {
                return Err(fail(
                    format!(
                        "the Nexus at {at} (version {nv}) speaks Robix XML {v}; rsx speaks only Robix XML {RBX_XML_VERSION} (Usbor 1.1.0)"
                    ),
                    &[&nexus],
                ))
            }
            None => return Err(fail(format!("the Nexus at {at} did not say which version it is"), &[&nexus])),
        }
        let r = nexus.call(&[ClientElem::RefreshNexus]);
        expect_ok(r, "refreshNexus").map_err(|e| fail(e, &[&nexus]))?;
        // A Nexus that has just started lists its Usbor a second or two
        // after it opens its port: wait for one (within the timeout) while
        // none is listed, and a little while for the one asked for.
        let named_until = Instant::now() + SETTLE;
        let listed = shared.wait_for(Some(Instant::now() + url.timeout), None, |st| {
            let list = st.usbors.as_ref()?;
            let waiting = match &url.usbor {
                None => list.is_empty(),
                Some(s) => !list.contains(s) && (list.is_empty() || Instant::now() < named_until),
            };
            (!waiting).then(|| list.clone())
        });
        let usbors = match listed {
            Ok(l) => l,
            Err(WaitErr::Fatal(why)) => return Err(fail(why, &[&nexus])),
            Err(_) => match shared.lock().usbors.clone() {
                Some(l) => l,
                None => return Err(fail(format!("the Nexus at {at} sent no Usbor list"), &[&nexus])),
            },
        };
        let serial = match &url.usbor {
            Some(s) if usbors.contains(s) => s.clone(),
            Some(s) => {
                let have = if usbors.is_empty() {
                    "none is connected".to_string()
                } else {
                    format!("it has {}", usbors.join(", "))
                };
                return Err(fail(
                    format!("the Nexus at {at} has no Usbor `{s}` ({have})"),
                    &[&nexus],
                ));
            }
            None => match usbors.first() {
                Some(s) => s.clone(),
                None => {
                    return Err(fail(
                        format!("no Usbor is connected to the Nexus at {at}"),
                        &[&nexus],
                    ))
                }
            },
        };
        let usbor = Link::connect(&url.addr, USBOR, &shared).map_err(|e| fail(e, &[&nexus]))?;
        let both = [&nexus, &usbor];
        let r = usbor.call(&[ClientElem::Open(OpenReq::Usbor {
            my_name: url.name.clone(),
            usbor_name: serial.clone(),
        })]);
        expect_ok(r, &format!("Usbor `{serial}`")).map_err(|e| fail(e, &both))?;
        let rep = shared.lock().open_ack[USBOR].clone();
        shared.lock().my_rep = rep;
        let r = usbor.call(&[ClientElem::IdUb]);
        expect_ok(r, "idUb").map_err(|e| fail(e, &both))?;
        let identity = shared
            .lock()
            .identity
            .clone()
            .ok_or_else(|| fail(format!("Usbor `{serial}` sent no identity"), &both))?;
        let Some(pod) = identity.pods.iter().find(|p| p.id == url.pod) else {
            let ids: Vec<String> = identity.pods.iter().map(|p| p.id.to_string()).collect();
            return Err(fail(
                format!(
                    "Usbor `{serial}` has no pod {} (its pods: {})",
                    url.pod,
                    ids.join(", ")
                ),
                &both,
            ));
        };
        let (servos, sensors) = (pod.servos.len(), pod.sensors.len());
        let r = usbor.call(&[ClientElem::RfUb]);
        expect_ok(r, "rfUb").map_err(|e| fail(e, &both))?;
        let r = usbor.call(&[ClientElem::RfPd { pod: url.pod }]);
        expect_ok(r, "rfPd").map_err(|e| fail(e, &both))?;
        // Positions come with the first property heartbeat.
        let _ = shared.wait_for(Some(Instant::now() + SETTLE), None, |st| {
            st.have_phb.then_some(())
        });
        let pinger_stop = Interrupt::new();
        link::start_pinger(
            Arc::clone(&shared),
            vec![Arc::clone(&nexus), Arc::clone(&usbor)],
            pinger_stop.clone(),
        );
        Ok(NexusRobot {
            pod: url.pod,
            url,
            shared,
            nexus,
            usbor,
            servos,
            sensors,
            seq: 0,
            start: Instant::now(),
            interrupt,
            pinger_stop,
            in_flight: None,
        })
    }

    fn next_seq(&mut self) -> i64 {
        self.seq = if self.seq >= i64::from(i32::MAX) {
            1
        } else {
            self.seq + 1
        };
        self.seq
    }

    /// `ackFlush` after a psx; errors are ignored (the next command reports
    /// a dead connection anyway).
    fn ack_flush(&self) {
        let _ = self
            .usbor
            .call_stopping(&[ClientElem::AckFlush { pod: self.pod }]);
    }

    /// Waits for our command `seq` to finish, briefly (after a psx).
    fn settle(&self, seq: i64) {
        let _ = self.shared.wait_for(Some(Instant::now() + SETTLE), None, |st| {
            st.finished.remove(&seq).map(|_| ())
        });
    }

    /// After our command finished: waits until the pod's properties reflect
    /// it. A real Nexus announces `podCmdFinish` as soon as its Usbor is
    /// idle, and the Usbor reports the new positions in its next property
    /// heartbeat, a little later. The Usbor reports what changed within one
    /// heartbeat period, and the Nexus relays its messages in order, so the
    /// first `pHb` after the finish carries the command's effect; when none
    /// comes within a period (plus a margin) nothing changed. Commands that
    /// cannot change a reported property (`wait`, a move to where a servo
    /// already is) do not wait, and a command whose whole effect the pod
    /// has reported already (every servo at its `to` target, say) waits no
    /// longer. With heartbeats off (`phbi` 255) the pod is asked for a full
    /// report (`rfPd`).
    fn await_report(
        &self,
        cmd: &Command,
        expected: &[Expected],
        phbs_then: u64,
        finished_at: Instant,
    ) -> Result<(), RobotError> {
        if !self.may_change(cmd) {
            return Ok(());
        }
        let phbi = self.shared.lock().phbi;
        let until = match heartbeat_period(phbi) {
            Some(p) => finished_at + p + HEARTBEAT_MARGIN,
            None => {
                let before = self.shared.lock().phb_count;
                let r = self.usbor.call(&[ClientElem::RfPd { pod: self.pod }]);
                expect_ok(r, "rfPd")?;
                return self.await_phb(before, &[], Instant::now() + SETTLE);
            }
        };
        self.await_phb(phbs_then, expected, until)
    }

    fn await_phb(&self, seen: u64, expected: &[Expected], until: Instant) -> Result<(), RobotError> {
        match self.shared.wait_for(Some(until), Some(&self.interrupt), |st| {
            let reached = !expected.is_empty() && expected.iter().all(|(k, v)| st.props.get(k) == Some(v));
            (st.phb_count > seen || reached).then_some(())
        }) {
            Ok(()) | Err(WaitErr::Timeout) => Ok(()),
            Err(WaitErr::Interrupted) => Err(RobotError::Interrupted),
            Err(WaitErr::Fatal(why)) => Err(RobotError::whole(why)),
        }
    }

    /// The property values `cmd` leaves when it does exactly what it says,
    /// from the values reported before it: the servos of a move at their
    /// targets, a set property at its value; empty when that is not known.
    fn expected_effect(&self, cmd: &Command) -> Vec<Expected> {
        let st = self.shared.lock();
        let known = |tag: PropTag, servo: i64| st.props.get(&(link::tag_index(tag), servo)).copied();
        let ids = |s: &Servos| -> Vec<i64> {
            match s {
                Servos::All(()) => (1..=self.servos as i64).collect(),
                Servos::List(v) => v.clone(),
            }
        };
        let mut out = Vec::new();
        match cmd {
            Command::Move { groups, .. } => {
                for g in groups {
                    for n in ids(&g.servos) {
                        let v = match g.target {
                            Target::To(v) => Some(v),
                            Target::By(d) => known(PropTag::Pos, n).and_then(|p| p.checked_add(d)),
                            Target::Word(PosWord::Minpos, ()) => known(PropTag::Mnps, n),
                            Target::Word(PosWord::Maxpos, ()) => known(PropTag::Mxps, n),
                            Target::Word(PosWord::Initpos, ()) => known(PropTag::Ntps, n),
                        };
                        match v {
                            Some(v) => out.push(((link::tag_index(PropTag::Pos), n), v)),
                            None => return Vec::new(),
                        }
                    }
                }
            }
            Command::Prop {
                prop,
                servos,
                value: Setting::Value(v),
            } => {
                for n in ids(servos) {
                    for t in prop_tags(*prop) {
                        out.push(((link::tag_index(*t), n), *v));
                    }
                }
            }
            _ => {}
        }
        out
    }

    /// Whether `cmd` may change a property the pod reports, judged from
    /// the last values reported (only sure "no" answers count).
    fn may_change(&self, cmd: &Command) -> bool {
        let st = self.shared.lock();
        let known = |tag: PropTag, servo: i64| st.props.get(&(link::tag_index(tag), servo)).copied();
        let ids = |s: &Servos| -> Vec<i64> {
            match s {
                Servos::All(()) => (1..=self.servos as i64).collect(),
                Servos::List(v) => v.clone(),
            }
        };
        match cmd {
            Command::Wait { .. } => false,
            Command::Move { groups, .. } => groups.iter().any(|g| match g.target {
                Target::To(v) => ids(&g.servos).iter().any(|&n| known(PropTag::Pos, n) != Some(v)),
                Target::By(0) => false,
                _ => true,
            }),
            Command::Prop {
                prop,
                servos,
                value: Setting::Value(v),
            } => {
                let tags = prop_tags(*prop);
                ids(servos)
                    .iter()
                    .any(|&n| tags.iter().any(|&t| known(t, n) != Some(*v)))
            }
            _ => true,
        }
    }

    fn stop_running(&self, seq: i64) {
        if self
            .usbor
            .call_stopping(&[ClientElem::Stp { pod: self.pod }])
            .is_ok()
        {
            let _ = self.shared.wait_for(Some(Instant::now() + SETTLE), None, |st| {
                let done = st.finished.remove(&seq);
                st.psx.clear();
                done.map(|_| ())
            });
        }
        self.ack_flush();
    }

    fn property(&self, servo: i64, tag: PropTag) -> Result<i64, Stop> {
        if servo < 1 || servo > self.servos as i64 {
            return Err(Stop::Failed(format!(
                "servo {servo} does not exist: this pod has servos 1 to {}",
                self.servos
            )));
        }
        self.shared
            .lock()
            .props
            .get(&(link::tag_index(tag), servo))
            .copied()
            .ok_or_else(|| {
                Stop::Failed(format!(
                    "the Nexus has not reported servo {servo}'s {} yet",
                    tag.prop_name()
                ))
            })
    }
}

/// Which argument of `cmd` (as sent, canonical text) the Nexus's error
/// position `start` names.
fn error_arg(cmd: &Command, text: &str, start: i64) -> ArgRef {
    if let Command::Wait { .. } = cmd {
        return ArgRef::Value { group: 0 };
    }
    let Ok((_, offs)) = native::parse(text, 32, 32) else {
        return ArgRef::Whole;
    };
    for (group, (items, value)) in offs.iter().enumerate() {
        if let Some(item) = items.iter().position(|&o| o as i64 == start) {
            return ArgRef::Servo { group, item };
        }
        if *value as i64 == start {
            return ArgRef::Value { group };
        }
    }
    ArgRef::Whole
}

fn script_error(cmd: &Command, text: &str, e: &ScriptErr) -> RobotError {
    let msg = e
        .err_msg
        .clone()
        .unwrap_or_else(|| codes::text(e.ern).to_string());
    let tok = match &e.ert {
        Some(t) if !t.is_empty() => format!(" at `{t}`"),
        _ => String::new(),
    };
    RobotError::Refused {
        message: format!("Robix error {}: {msg}{tok}", e.ern),
        at: error_arg(cmd, text, e.at.start),
        hint: Some(format!("the Nexus refused `{text}`")),
    }
}

/// Why a pod command failed.
enum Failure {
    /// The Nexus (or its Usbor) refused it: a script error.
    Refused(ScriptErr),
    Other(RobotError),
}

impl NexusRobot {
    /// Runs `text` as one quick script and waits until it has finished and
    /// the pod has reported its effect (`cmd`, when known, says which).
    fn run_quick(&mut self, text: &str, cmd: Option<&Command>) -> Result<(), Failure> {
        let seq = self.next_seq();
        let expected = cmd.map(|c| self.expected_effect(c)).unwrap_or_default();
        {
            let mut st = self.shared.lock();
            st.psx.clear();
            st.finished.remove(&seq);
        }
        let req = ClientElem::RunQuickScript(ScriptReq {
            pod: self.pod,
            seq,
            script_name: "rsx".into(),
            text: text.to_string(),
        });
        let other = |e: String| Failure::Other(RobotError::whole(e));
        let stopped = |e: Stop| Failure::Other(RobotError::from(e));
        let mut reply = self.usbor.call(std::slice::from_ref(&req)).map_err(stopped)?;
        if matches!(&reply, Reply::Err(e) if e.ern == codes::RESYNC) {
            // The Nexus still holds an exception for us: acknowledge, retry once.
            self.ack_flush();
            reply = self.usbor.call(&[req]).map_err(stopped)?;
        }
        if let Reply::Err(e) = reply {
            return Err(other(format!(
                "the Nexus refused `{text}`: error {}: {}",
                e.ern,
                reply_text(&e)
            )));
        }
        self.in_flight = Some(seq);
        let outcome = self.shared.wait_for(None, Some(&self.interrupt), |st| {
            if let Some(p) = st.psx.pop_front() {
                return Some(Err(p));
            }
            st.finished.remove(&seq).map(Ok)
        });
        let r = match outcome {
            Ok(Ok((phbs, at))) => {
                self.in_flight = None;
                let report = match cmd {
                    Some(c) => self.await_report(c, &expected, phbs, at),
                    None => self.await_report(&Command::Restart, &[], phbs, at),
                };
                report.map_err(Failure::Other)
            }
            Ok(Err(psx)) => {
                self.ack_flush();
                self.settle(seq);
                Err(match psx {
                    PsxKind::Err(e) => Failure::Refused(e),
                    PsxKind::Stopped { stopper } => {
                        other(format!("`{text}` was stopped on the Nexus (by {stopper})"))
                    }
                })
            }
            Err(WaitErr::Interrupted) => {
                self.stop_running(seq);
                Err(Failure::Other(RobotError::Interrupted))
            }
            Err(WaitErr::Fatal(why)) => Err(other(why)),
            Err(WaitErr::Timeout) => Err(other("timed out".into())),
        };
        self.in_flight = None;
        r
    }
}

impl Robot for NexusRobot {
    fn exec(&mut self, cmd: &Command) -> crate::stop::Timed<RobotError> {
        let text = cmd.to_string();
        // A live robot's command is over when it returns.
        self.run_quick(&text, Some(cmd))
            .map(Poll::Ready)
            .map_err(|f| match f {
                Failure::Refused(e) => script_error(cmd, &text, &e),
                Failure::Other(e) => e,
            })
    }

    /// Plain Rascal goes to the Nexus as typed, and its Usbor judges it.
    fn exec_native(
        &mut self,
        text: &str,
        parsed: Result<&Command, &Refusal>,
    ) -> crate::stop::Timed<NativeError> {
        self.run_quick(text, parsed.ok())
            .map(Poll::Ready)
            .map_err(|f| match f {
                Failure::Refused(e) => NativeError::Device(Refusal {
                    code: e.ern,
                    ersp: usize::try_from(e.at.start).unwrap_or(0),
                    ert: e.ert.filter(|t| !t.is_empty()),
                }),
                Failure::Other(e) => NativeError::Robot(e),
            })
    }

    fn pos(&mut self, servo: i64) -> Result<i64, Stop> {
        self.property(servo, PropTag::Pos)
    }

    fn prop(&mut self, servo: i64, name: &str) -> Result<i64, Stop> {
        match PropTag::from_prop_name(name) {
            Some(t) => self.property(servo, t),
            None => Err(Stop::Failed(format!(
                "unknown servo property `{name}`; the properties are {}",
                PROP_NAMES.join(", ")
            ))),
        }
    }

    fn sensor(&mut self, n: i64) -> Result<i64, Stop> {
        if n < 1 || n > self.sensors as i64 {
            return Err(Stop::Failed(format!(
                "sensor {n} does not exist: this pod has sensors 1 to {}",
                self.sensors
            )));
        }
        self.shared
            .lock()
            .sensors
            .get(&n)
            .copied()
            .ok_or_else(|| Stop::Failed(format!("the Nexus has not reported sensor {n} yet")))
    }

    fn now_ms(&self) -> i64 {
        self.start.elapsed().as_millis() as i64
    }

    fn sleep_ms(&mut self, ms: i64) -> crate::stop::Timed {
        // A time beyond the clock's range waits until interrupted.
        let until = Instant::now().checked_add(Duration::from_millis(ms.max(0) as u64));
        match self.shared.wait_for(until, Some(&self.interrupt), |_| None::<()>) {
            Err(WaitErr::Timeout) | Ok(()) => Ok(Poll::Ready(())),
            Err(WaitErr::Interrupted) => Err(Stop::Interrupted),
            Err(WaitErr::Fatal(why)) => Err(Stop::Failed(why)),
        }
    }

    /// Stops our pod command if one may still run. After Ctrl-C the
    /// command has been stopped already (`stp`, then `ackFlush`), so no
    /// second `stp` goes out, as with the Nexway.
    fn stop(&mut self) {
        if self.in_flight.take().is_some() && self.shared.lock().fatal.is_none() {
            let _ = self.usbor.call_stopping(&[ClientElem::Stp { pod: self.pod }]);
        }
    }

    fn label(&self) -> String {
        format!("pod{}", self.pod)
    }

    fn servo_count(&self) -> Option<usize> {
        Some(self.servos)
    }
}

impl Drop for NexusRobot {
    fn drop(&mut self) {
        self.pinger_stop.raise();
        self.shared.lock().closing = true;
        self.usbor.close();
        self.nexus.close();
        let _ = &self.url;
    }
}
