//! Native half of `import msg`, and the messaging builtins `winsock`,
//! `start` and `synchronize(robot, ms)` (docs/messaging.md, the seed
//! paper's §3.1 and §4).
//!
//! A message is a map `{from, to, kind, data, time}` (`to` is nil for a
//! broadcast; `time` is the sender's robot time in ms). Waiting follows the
//! paper's rule: when an expected message does not come within the
//! calculated time, the robot broadcasts `warning` and waits once more;
//! if again nothing comes it broadcasts `task_failure` and `halt`, and
//! every robot stops (exit code 3). Over a real link the calculated time
//! is a deadline of the wall clock, whatever else arrives meanwhile.
//!
//! A lost connection is no error while it may come back: a wait goes on
//! while the link reconnects (and fails with `No connection` only when
//! its time is up with the link still down), and a send waits up to
//! [`REJOIN_WAIT`] for the link to be back. Every blocking call ends
//! within a few tens of ms of Ctrl-C.

use std::task::{ready, Poll};
use std::time::{Duration, Instant};

use indexmap::IndexMap;

use super::json::{from_json, to_json};
use crate::host::Host;
use crate::native::Ctx;
use crate::native::Flow;
use crate::native::{required, NativeDef};
use crate::net::link::LinkError;
use crate::net::report::position_data;
use crate::net::route::{halt_reason, is_halt};
use crate::net::wire::Message;
use crate::net::{Messenger, NetConfig};
use crate::robot::RobotError;
use crate::source::Span;
use crate::value::error::{rt_err, RtError, RtResult, StopKind};
use crate::value::{Key, Value};

pub static NATIVES: &[NativeDef] = &crate::native::table(
    2,
    [
        native!("send", 2, Some(3), send),
        native!("broadcast", 1, Some(2), broadcast),
        native!(flow "recv", 1, Some(1), recv),
        native!(flow "expect", 3, Some(3), expect),
        native!("offer", 1, Some(1), offer),
        native!(flow "next_task", 1, Some(1), next_task),
        native!("task_start", 2, Some(2), task_start),
        native!("task_complete", 2, Some(2), task_complete),
        native!("task_failure", 2, Some(2), task_failure),
        native!("position", 1, Some(1), position),
        native!("name", 0, Some(0), name),
        native!("connected", 0, Some(0), connected),
        native!("last_error", 0, Some(0), last_error),
        native!("stats", 0, Some(0), stats),
    ],
);

/// How long a send waits for a lost connection to come back before it
/// fails with `No connection`: the link notices a silent hub within 3 s
/// and retries at least every 2 s.
pub const REJOIN_WAIT: Duration = Duration::from_secs(5);

/// How long `start()` waits for a busy robot's current task when the call
/// gives no time.
const START_WAIT_MS: i64 = 30_000;

/// The messaging state a program keeps in its host: the connection, once
/// it talks to a hub, and how to reach the hub (`--hub`, `--robot`, a
/// scenario).
#[derive(Default)]
pub struct MsgState {
    pub net: Option<Messenger>,
    pub config: NetConfig,
    /// Why the last `winsock()` failed, or another messaging error that
    /// the program may ask about (`msg.last_error()`).
    pub last_error: Option<String>,
    /// The task id this robot last started on each robot with `start()`
    /// (`synchronize(robot, ms)` waits for that task's completion).
    pub started: std::collections::HashMap<String, serde_json::Value>,
}

/// The host's messaging state.
pub fn st(host: &mut Host) -> &mut MsgState {
    host.ext.slot::<MsgState>()
}

/// How far a call that waits for messages got when the program was
/// suspended (a robot of a virtual-time scenario suspends where it would
/// wait); the call is made again on resumption and goes on from here.
#[derive(Clone, Copy, Debug, Default)]
pub struct Waiting {
    /// The wait in progress: its start and its deadline, in robot time.
    wait: Option<(i64, i64)>,
    /// `expect`'s second round (after the warning).
    second: bool,
    /// `start()` is synchronizing with the busy robot.
    synchronizing: bool,
}

/// Runs `f` with the waiting state this call kept, and keeps it again
/// when `f` is still pending (the program suspends).
fn resumable<T>(
    cx: &mut Ctx<'_>,
    f: impl FnOnce(&mut Host, &mut Waiting) -> Poll<RtResult<T>>,
) -> Poll<RtResult<T>> {
    let mut w = cx.resume::<Waiting>().unwrap_or_default();
    let r = f(cx.host(), &mut w);
    if r.is_pending() {
        cx.keep(w);
    }
    r
}

/// The default robot name when neither `--robot` nor a scenario gives one.
const DEFAULT_NAME: &str = "robot";

fn no_connection(span: Span) -> Box<RtError> {
    Box::new(
        RtError::new("No connection", span)
            .with_hint("connect first with `winsock(\"host:port\")`, or run with `--hub ADDR`"),
    )
}

fn str_arg(f: &str, v: &Value, span: Span) -> RtResult<String> {
    match v {
        Value::Str(s) => Ok(s.to_string()),
        other => rt_err(format!("`{f}` expects a string, not {}", other.type_name()), span),
    }
}

fn ms_arg(f: &str, v: &Value, span: Span) -> RtResult<i64> {
    match v {
        Value::Int(n) if *n >= 0 => Ok(*n),
        Value::Float(x) if x.is_finite() && *x >= 0.0 => Ok(x.round() as i64),
        other => rt_err(
            format!("`{f}` expects a time of 0 or more ms, not {}", other.repr()),
            span,
        ),
    }
}

/// Connects (or reuses the connection) to the hub at `addr`.
pub fn connect(it: &mut Host, addr: Option<&str>, span: Span) -> RtResult<()> {
    if let Err(s) = it.robot.messaging_allowed() {
        return Err(crate::native::of_stop(it, s, span));
    }
    let addr = match addr.map(str::to_string).or_else(|| st(it).config.hub.clone()) {
        Some(a) => a,
        None => {
            return Err(Box::new(RtError::new("No connection", span).with_hint(
                "give the hub's address: `winsock(\"127.0.0.1:7070\")` or `--hub ADDR`",
            )))
        }
    };
    if let Some(net) = &st(it).net {
        if net.addr == addr || addr.is_empty() {
            // The same hub: a link that is down reconnects by itself.
            return rejoin(it, span, REJOIN_WAIT);
        }
    }
    let name = st(it)
        .config
        .robot
        .clone()
        .unwrap_or_else(|| DEFAULT_NAME.to_string());
    let link = match crate::net::open(&addr, &name, st(it).config.token.clone(), it.halt.clone()) {
        Ok(l) => l,
        // Ctrl-C or a halt while it waited for the broker: the run's stop.
        Err(LinkError::Interrupted) => return Err(crate::native::stopped_in(it, span)),
        Err(e) => {
            let m = e.to_string();
            st(it).last_error = Some(m.clone());
            return Err(Box::new(RtError::new(format!("No connection: {m}"), span)));
        }
    };
    st(it).last_error = None;
    let link: Box<dyn crate::net::Link> = match it.observer.clone() {
        Some(obs) => Box::new(crate::net::observed::ObservedLink::new(link, obs)),
        None => link,
    };
    // The robot's position reports, if it makes them, go over this link too.
    let now = it.robot.now_ms();
    let link = match &st(it).config.reports {
        Some(r) => r.attach(link, now),
        None => link,
    };
    st(it).net = Some(Messenger::new(link, addr));
    Ok(())
}

/// Joins the default hub before the program runs (a robot of a real-time
/// scenario); a failure is left for the program's first message to report.
pub fn join_at_start(it: &mut Host) {
    let _ = connect(it, None, Span::default());
}

/// The messenger, connecting to the default hub on first use; the link
/// may be down (reconnecting).
fn messenger(it: &mut Host, span: Span) -> RtResult<&mut Messenger> {
    if let Err(s) = it.robot.messaging_allowed() {
        return Err(crate::native::of_stop(it, s, span));
    }
    if st(it).net.is_none() {
        if st(it).config.hub.is_some() {
            connect(it, None, span)?;
        } else {
            return Err(no_connection(span));
        }
    }
    st(it).net.as_mut().ok_or_else(|| no_connection(span))
}

/// The messenger with its link up: a link that is down gets
/// [`REJOIN_WAIT`] to come back.
fn net(it: &mut Host, span: Span) -> RtResult<&mut Messenger> {
    messenger(it, span)?;
    rejoin(it, span, REJOIN_WAIT)?;
    messenger(it, span)
}

/// Waits up to `limit` for a link that is down to come back; `No
/// connection` (with why) when it does not.
fn rejoin(it: &mut Host, span: Span, limit: Duration) -> RtResult<()> {
    let end = Instant::now() + limit;
    loop {
        if it.interrupted() {
            return Err(crate::native::stopped_in(it, span));
        }
        let Some(n) = st(it).net.as_ref() else {
            return Err(no_connection(span));
        };
        if n.link.connected() {
            return Ok(());
        }
        if Instant::now() >= end {
            let why = n.link.last_error().map(|e| e.to_string());
            return Err(lost(why, span));
        }
        // The link has no signal for coming back: look again in a slice,
        // woken at once by an interrupt.
        it.interrupt
            .sleep_until(Instant::now() + crate::net::inbox::SLICE);
    }
}

/// `No connection`, with why the link is down as the hint.
fn lost(why: Option<String>, span: Span) -> Box<RtError> {
    match why {
        Some(why) => Box::new(RtError::new("No connection", span).with_hint(format!(
            "{why}; the link keeps trying to reconnect by itself (`try` the call again later)"
        ))),
        None => no_connection(span),
    }
}

/// The error of a link call: the stop when the program was told to stop
/// meanwhile (the link gave up its wait for it, or failed as it was cut
/// off), else `No connection` with why as the hint, or the failure.
fn link_error(it: &Host, e: LinkError, span: Span) -> Box<RtError> {
    if it.interrupted() {
        return crate::native::stopped_in(it, span);
    }
    match e {
        LinkError::Interrupted => crate::native::stopped_in(it, span),
        LinkError::NoConnection(None) => no_connection_error(span),
        LinkError::NoConnection(Some(why)) => Box::new(RtError::new("No connection", span).with_hint(why)),
        LinkError::Failed(m) => Box::new(RtError::new(m, span)),
    }
}

/// `No connection`, no more said.
fn no_connection_error(span: Span) -> Box<RtError> {
    Box::new(RtError::new("No connection", span))
}

fn message_value(m: &Message) -> Value {
    let mut map = IndexMap::new();
    map.insert(Key::str("from"), Value::str(&m.from));
    map.insert(
        Key::str("to"),
        m.to.as_deref().map(Value::str).unwrap_or(Value::Nil),
    );
    map.insert(Key::str("kind"), Value::str(&m.kind));
    map.insert(Key::str("data"), from_json(&m.data));
    map.insert(Key::str("time"), Value::Int(m.time));
    Value::map(map)
}

/// Sends `kind` with `data` to `to` (or everyone).
pub fn send_message(it: &mut Host, to: Option<String>, kind: &str, data: &Value, span: Span) -> RtResult<()> {
    let data = to_json(data).map_err(|m| Box::new(RtError::new(m, span)))?;
    send_json(it, to, kind, data, span)
}

/// [`send_message`] of data already in JSON.
fn send_json(
    it: &mut Host,
    to: Option<String>,
    kind: &str,
    data: serde_json::Value,
    span: Span,
) -> RtResult<()> {
    let time = it.robot.now_ms();
    let messenger = net(it, span)?;
    let msg = Message {
        from: messenger.name().to_string(),
        to,
        kind: kind.to_string(),
        data,
        time,
    };
    messenger.sent += 1;
    let r = messenger.link.send(msg);
    r.map_err(|m| link_error(it, m, span))
}

/// Tells the robot that the time of a wait passed (a decorated robot acts
/// on it: the position reports of `net::report`); its error is the wait's.
pub fn time_passed(it: &mut Host, span: Span) -> RtResult<()> {
    it.robot.time_passed().map_err(|e| match e {
        RobotError::Interrupted => crate::native::stopped_in(it, span),
        RobotError::Refused { message, hint, .. } => {
            let err = RtError::new(message, span);
            Box::new(match hint {
                Some(h) => err.with_hint(h),
                None => err,
            })
        }
    })
}

/// Waits up to `ms` of robot time for a message `wanted` accepts; others
/// stay pending. A `halt` ends the program.
pub fn wait_for(
    it: &mut Host,
    ms: i64,
    wanted: &dyn Fn(&Message) -> bool,
    span: Span,
    w: &mut Waiting,
) -> Poll<RtResult<Option<Message>>> {
    let (start, deadline) = match w.wait {
        Some(wait) => wait,
        None => {
            let start = it.robot.now_ms();
            (start, start.saturating_add(ms))
        }
    };
    w.wait = Some((start, deadline));
    let r = wait_until(it, start, deadline, wanted, span);
    if r.is_ready() {
        w.wait = None;
    }
    r
}

/// [`wait_for`] between `start` and `deadline` (robot time). Over a link
/// that takes real time the deadline is an instant of the wall clock, and
/// robot time is moved on to the time that really passed, counted from
/// the start of the wait (so nothing that arrives meanwhile, nor the time
/// taken to look at it, stretches the wait). Each message that arrives is
/// looked at once: the wanted one ends the wait, a `halt` ends the
/// program, the others are kept for later.
fn wait_until(
    it: &mut Host,
    start: i64,
    deadline: i64,
    wanted: &dyn Fn(&Message) -> bool,
    span: Span,
) -> Poll<RtResult<Option<Message>>> {
    let net = messenger(it, span)?;
    if let Some(h) = net.take_pending(&is_halt) {
        return Poll::Ready(Err(Box::new(RtError::halt(halt_reason(&h), span))));
    }
    if let Some(m) = net.take_pending(wanted) {
        return Poll::Ready(Ok(Some(m)));
    }
    let real = net.link.real_time();
    let robot0 = it.robot.now_ms();
    let wall0 = Instant::now();
    let wall_end = wall0 + Duration::from_millis(u64::try_from(deadline - robot0).unwrap_or(0));
    let mut looked = false;
    loop {
        let now = it.robot.now_ms();
        let left = if real {
            i64::try_from(wall_end.saturating_duration_since(Instant::now()).as_millis()).unwrap_or(i64::MAX)
        } else {
            deadline - now
        };
        let over = if real { looked } else { now > start };
        if left <= 0 && over {
            return Poll::Ready(wait_over(it, span));
        }
        looked = true;
        // What acts on robot time (position reports) goes on while the
        // robot waits, and wakes the wait when it is next due.
        time_passed(it, span)?;
        let now = it.robot.now_ms();
        let chunk = match it.robot.next_wake().map(|t| t - now) {
            Some(r) if r > 0 => left.max(0).min(r),
            _ => left.max(0),
        };
        let net = messenger(it, span)?;
        let (got, elapsed) = match net.link.recv(chunk) {
            Ok(Poll::Ready(got)) => got,
            // The wait goes on while the program is suspended.
            Ok(Poll::Pending) => return Poll::Pending,
            Err(m) => return Poll::Ready(Err(link_error(it, m, span))),
        };
        if real {
            // Robot time is the time that passed since the wait began.
            let passed = i64::try_from(wall0.elapsed().as_millis()).unwrap_or(i64::MAX);
            let behind = robot0.saturating_add(passed) - it.robot.now_ms();
            if behind > 0 {
                it.robot.waited(behind);
            }
        } else if elapsed > 0 {
            it.robot.waited(elapsed);
        }
        if it.interrupted() {
            return Poll::Ready(Err(crate::native::stopped_in(it, span)));
        }
        match got {
            Some(m) if is_halt(&m) => {
                return Poll::Ready(Err(Box::new(RtError::halt(halt_reason(&m), span))))
            }
            Some(m) if wanted(&m) => return Poll::Ready(Ok(Some(m))),
            Some(m) => {
                let state = st(it);
                if let Some(old) = state.net.as_mut().and_then(|n| n.keep(m)) {
                    state.last_error = Some(format!(
                        "more than {} messages were waiting to be taken: the oldest (`{}` from {}) was dropped",
                        crate::net::messenger::PENDING_MAX,
                        old.kind,
                        old.from
                    ));
                }
            }
            None if !real && it.robot.now_ms() >= deadline => return Poll::Ready(wait_over(it, span)),
            None => {}
        }
    }
}

/// A wait whose time is up: nothing came (`nil`), or `No connection` when
/// the link is still down. Messages dropped unread meanwhile are told in
/// the trace.
fn wait_over(it: &mut Host, span: Span) -> RtResult<Option<Message>> {
    trace_drops(it);
    let Some(n) = st(it).net.as_ref() else {
        return Err(no_connection(span));
    };
    if n.link.connected() {
        return Ok(None);
    }
    let why = n.link.last_error().map(|e| e.to_string());
    Err(lost(why, span))
}

/// With `--trace`: a line when messages were dropped unread since the
/// last such line.
fn trace_drops(it: &mut Host) {
    if it.trace.is_none() {
        return;
    }
    let now = it.robot.now_ms();
    let label = it.robot.label();
    let Some(net) = st(it).net.as_mut() else {
        return;
    };
    let s = net.stats();
    if s.dropped <= net.told_drops {
        return;
    }
    let new = s.dropped - net.told_drops;
    net.told_drops = s.dropped;
    let kinds: Vec<String> = s.dropped_kinds.iter().map(|(k, n)| format!("{k} {n}")).collect();
    let line = format!(
        "[{:>7.3}s] {label}  {new} messages dropped unread ({} so far: {})\n",
        now as f64 / 1000.0,
        s.dropped,
        kinds.join(", ")
    );
    if let Some(t) = it.trace.as_mut() {
        // A trace that cannot be written must not stop the robot.
        let _ = std::io::Write::write_all(t, line.as_bytes());
    }
}

/// The paper's protocol around one expected message: wait `ms`; on a miss
/// broadcast `warning` and wait `ms` once more; on a second miss broadcast
/// `task_failure` and `halt`, and halt.
pub fn expect_message(
    it: &mut Host,
    from: &str,
    kind: &str,
    ms: i64,
    wanted: &dyn Fn(&Message) -> bool,
    span: Span,
    w: &mut Waiting,
) -> Poll<RtResult<Message>> {
    if !w.second {
        if let Some(m) = ready!(wait_for(it, ms, wanted, span, w))? {
            return Poll::Ready(Ok(m));
        }
        let mut warning = IndexMap::new();
        warning.insert(Key::str("waiting_for"), Value::str(from));
        warning.insert(Key::str("kind"), Value::str(kind));
        warning.insert(Key::str("after_ms"), Value::Int(ms));
        send_message(it, None, "warning", &Value::map(warning), span)?;
        w.second = true;
    }
    if let Some(m) = ready!(wait_for(it, ms, wanted, span, w))? {
        return Poll::Ready(Ok(m));
    }
    let me = st(it)
        .net
        .as_ref()
        .map(|n| n.name().to_string())
        .unwrap_or_default();
    let error = format!("no `{kind}` from {from} within {ms} ms, twice");
    let mut failure = IndexMap::new();
    failure.insert(Key::str("id"), Value::str(&format!("wait:{from}:{kind}")));
    failure.insert(Key::str("error"), Value::str(&error));
    send_message(it, None, "task_failure", &Value::map(failure), span)?;
    let mut halt = IndexMap::new();
    halt.insert(Key::str("reason"), Value::str(&error));
    send_message(it, None, "halt", &Value::map(halt), span)?;
    Poll::Ready(Err(Box::new(RtError::halt(format!("{error} (from {me})"), span))))
}

fn send(cx: &mut Ctx<'_>, args: &[Value], span: Span) -> RtResult<Value> {
    let [to, kind] = required::<2>("send", args, span)?;
    let to = str_arg("send", to, span)?;
    let kind = str_arg("send", kind, span)?;
    let it = cx.host();
    send_message(it, Some(to), &kind, args.get(2).unwrap_or(&Value::Nil), span)?;
    Ok(Value::Nil)
}

fn broadcast(cx: &mut Ctx<'_>, args: &[Value], span: Span) -> RtResult<Value> {
    let [kind] = required::<1>("broadcast", args, span)?;
    let kind = str_arg("broadcast", kind, span)?;
    let it = cx.host();
    send_message(it, None, &kind, args.get(1).unwrap_or(&Value::Nil), span)?;
    Ok(Value::Nil)
}

fn recv(cx: &mut Ctx<'_>, args: &[Value], span: Span) -> RtResult<Flow> {
    let [ms] = required::<1>("recv", args, span)?;
    let ms = ms_arg("recv", ms, span)?;
    let m = resumable(cx, |it, w| wait_for(it, ms, &|_| true, span, w));
    Flow::of(m.map_ok(|m| m.map(|m| message_value(&m)).unwrap_or(Value::Nil)))
}

fn expect(cx: &mut Ctx<'_>, args: &[Value], span: Span) -> RtResult<Flow> {
    let [from, kind, ms] = required::<3>("expect", args, span)?;
    let from = str_arg("expect", from, span)?;
    let kind = str_arg("expect", kind, span)?;
    let ms = ms_arg("expect", ms, span)?;
    let (f, k) = (from.clone(), kind.clone());
    let m = resumable(cx, |it, w| {
        expect_message(
            it,
            &from,
            &kind,
            ms,
            &move |m| m.from == f && m.kind == k,
            span,
            w,
        )
    });
    Flow::of(m.map_ok(|m| message_value(&m)))
}

/// `offer({option: [selections] or nil, ...})`: the tasks `start` may ask
/// of this robot.
fn offer(cx: &mut Ctx<'_>, args: &[Value], span: Span) -> RtResult<Value> {
    let [tasks] = required::<1>("offer", args, span)?;
    let it = cx.host();
    let serde_json::Value::Object(tasks) = to_json(tasks).map_err(|m| Box::new(RtError::new(m, span)))?
    else {
        return rt_err("`offer` expects a map of task types to their selections", span);
    };
    let messenger = net(it, span)?;
    messenger
        .link
        .offer(tasks)
        .map_err(|e| Box::new(RtError::new(e.to_string(), span)))?;
    Ok(Value::Nil)
}

/// `next_task(ms)`: waits for a `task_start` addressed to this robot (from
/// `start()`) and returns it; nil when none comes in time.
fn next_task(cx: &mut Ctx<'_>, args: &[Value], span: Span) -> RtResult<Flow> {
    let [ms] = required::<1>("next_task", args, span)?;
    let ms = ms_arg("next_task", ms, span)?;
    let me = net(cx.host(), span)?.name().to_string();
    let m = resumable(cx, |it, w| {
        wait_for(
            it,
            ms,
            &move |m| {
                m.kind == "task_start" && m.data.get("robot").and_then(|r| r.as_str()) == Some(me.as_str())
            },
            span,
            w,
        )
    });
    Flow::of(m.map_ok(|m| m.map(|m| from_json(&m.data)).unwrap_or(Value::Nil)))
}

fn event(it: &mut Host, kind: &str, fields: &[(&str, Value)], span: Span) -> RtResult<Value> {
    let me = net(it, span)?.name().to_string();
    let mut m = IndexMap::new();
    for (k, v) in fields {
        m.insert(Key::str(k), v.clone());
    }
    m.insert(Key::str("robot"), Value::str(&me));
    send_message(it, None, kind, &Value::map(m), span)?;
    Ok(Value::Nil)
}

fn task_start(cx: &mut Ctx<'_>, args: &[Value], span: Span) -> RtResult<Value> {
    let [id, kind] = required::<2>("task_start", args, span)?;
    let fields = [("id", id.clone()), ("type", kind.clone())];
    event(cx.host(), "task_start", &fields, span)
}

fn task_complete(cx: &mut Ctx<'_>, args: &[Value], span: Span) -> RtResult<Value> {
    let [id, kind] = required::<2>("task_complete", args, span)?;
    let fields = [("id", id.clone()), ("type", kind.clone())];
    event(cx.host(), "task_complete", &fields, span)
}

fn task_failure(cx: &mut Ctx<'_>, args: &[Value], span: Span) -> RtResult<Value> {
    let [id, error] = required::<2>("task_failure", args, span)?;
    let fields = [("id", id.clone()), ("error", error.clone())];
    event(cx.host(), "task_failure", &fields, span)
}

fn position(cx: &mut Ctx<'_>, args: &[Value], span: Span) -> RtResult<Value> {
    let [landmark] = required::<1>("position", args, span)?;
    let it = cx.host();
    let name = net(it, span)?.name().to_string();
    let data = to_json(landmark)
        .and_then(|landmark| position_data(&*it.robot, landmark, Some(&name)))
        .map_err(|m| Box::new(RtError::new(m, span)))?;
    send_json(it, None, "position", data, span)?;
    Ok(Value::Nil)
}

fn name(cx: &mut Ctx<'_>, _: &[Value], _: Span) -> RtResult<Value> {
    let it = cx.host();
    Ok(match &st(it).net {
        Some(n) => Value::str(n.name()),
        None => Value::str(st(it).config.robot.as_deref().unwrap_or(DEFAULT_NAME)),
    })
}

fn connected(cx: &mut Ctx<'_>, _: &[Value], _: Span) -> RtResult<Value> {
    let it = cx.host();
    Ok(Value::Bool(
        st(it).net.as_ref().is_some_and(|n| n.link.connected()),
    ))
}

/// `last_error()`: why the last `winsock()` failed, or the last thing that
/// went wrong on the connection (lost, a message not delivered); nil when
/// nothing did.
fn last_error(cx: &mut Ctx<'_>, _: &[Value], _: Span) -> RtResult<Value> {
    let state = st(cx.host());
    let e = state.last_error.clone().or_else(|| {
        state
            .net
            .as_ref()
            .and_then(|n| n.link.last_error())
            .map(|e| e.to_string())
    });
    Ok(e.map(|e| Value::str(&e)).unwrap_or(Value::Nil))
}

/// `stats()`: what this robot's messaging counted — `sent`, `received`,
/// `dropped` (unread: the inbox or the pending queue was full, or the
/// message was over the size limit), `dropped_kinds` (by kind),
/// `oversized`, `duplicates` (delivered twice, dropped), `reconnects`,
/// and `pending` (received, not taken yet).
fn stats(cx: &mut Ctx<'_>, _: &[Value], span: Span) -> RtResult<Value> {
    let it = cx.host();
    let (reports, missed) = st(it).config.reports.as_ref().map_or((0, 0), |r| r.counts());
    let net = messenger(it, span)?;
    let s = net.stats();
    let mut kinds = IndexMap::new();
    for (k, n) in &s.dropped_kinds {
        kinds.insert(Key::str(k), count(*n));
    }
    let mut m = IndexMap::new();
    m.insert(Key::str("sent"), count(net.sent));
    m.insert(Key::str("reports"), count(reports));
    m.insert(Key::str("reports_missed"), count(missed));
    m.insert(Key::str("received"), count(s.received));
    m.insert(Key::str("dropped"), count(s.dropped));
    m.insert(Key::str("dropped_kinds"), Value::map(kinds));
    m.insert(Key::str("oversized"), count(s.oversized));
    m.insert(Key::str("duplicates"), count(s.duplicates));
    m.insert(Key::str("reconnects"), count(s.reconnects));
    m.insert(Key::str("pending"), count(net.pending.len() as u64));
    Ok(Value::map(m))
}

fn count(n: u64) -> Value {
    Value::Int(i64::try_from(n).unwrap_or(i64::MAX))
}

/// `winsock(addr)`: true when connected.
pub fn winsock(cx: &mut Ctx<'_>, args: &[Value], span: Span) -> RtResult<Value> {
    let it = cx.host();
    let addr = match args.first() {
        None | Some(Value::Nil) => None,
        Some(v) => Some(str_arg("winsock", v, span)?),
    };
    match connect(it, addr.as_deref(), span) {
        Ok(()) => Ok(Value::Bool(true)),
        // Ctrl-C or a halt while it joined is the run's stop, not a
        // connection that failed.
        Err(e) if matches!(e.kind, StopKind::Interrupted | StopKind::Halt(_)) => Err(e),
        Err(_) => Ok(Value::Bool(false)),
    }
}

/// `synchronize(robot, ms)`: waits for `robot` to report its current task
/// complete, with `ms` as the calculated limit (warning, then failure and
/// halt). Returns the completion's data.
pub fn synchronize_with(
    it: &mut Host,
    robot: &str,
    ms: i64,
    span: Span,
    w: &mut Waiting,
) -> Poll<RtResult<Value>> {
    let r = robot.to_string();
    // The task this robot started there, if it did: an older completion
    // from that robot does not count.
    let task = st(it).started.get(robot).cloned();
    let m = ready!(expect_message(
        it,
        robot,
        "task_complete",
        ms,
        &move |m| {
            m.from == r
                && m.kind == "task_complete"
                && task.as_ref().is_none_or(|id| m.data.get("id") == Some(id))
        },
        span,
        w,
    ))?;
    st(it).started.remove(robot);
    Poll::Ready(Ok(from_json(&m.data)))
}

/// `synchronize(robot, ms)` from its arguments.
pub fn synchronize_robot(cx: &mut Ctx<'_>, args: &[Value], span: Span) -> RtResult<Flow> {
    let [robot, ms] = required::<2>("synchronize", args, span)?;
    let robot = str_arg("synchronize", robot, span)?;
    let ms = ms_arg("synchronize", ms, span)?;
    Flow::of(resumable(cx, |it, w| synchronize_with(it, &robot, ms, span, w)))
}

/// `start(robot, option, selection)`: the paper's Start function.
pub fn start(cx: &mut Ctx<'_>, args: &[Value], span: Span) -> RtResult<Flow> {
    Flow::of(resumable(cx, |it, w| start_task(it, args, span, w)))
}

fn start_task(it: &mut Host, args: &[Value], span: Span, w: &mut Waiting) -> Poll<RtResult<Value>> {
    let [robot, option, selection] = required::<3>("start", args, span)?;
    let robot = str_arg("start", robot, span)?;
    let fail = |m: &str| Box::new(RtError::new(m, span));
    let tasks = {
        let Ok(messenger) = net(it, span) else {
            return Poll::Ready(Err(fail("No connection")));
        };
        match messenger.link.query(&robot) {
            Ok(Some(t)) => t,
            Err(_) if it.interrupted() => return Poll::Ready(Err(crate::native::stopped_in(it, span))),
            Ok(None) | Err(_) => return Poll::Ready(Err(fail("No connection"))),
        }
    };
    let option = match option {
        Value::Str(s) => s.to_string(),
        _ => return Poll::Ready(Err(fail("Error user option"))),
    };
    let Some(selections) = tasks.get(&option) else {
        return Poll::Ready(Err(fail("Error user option")));
    };
    let sel_json = to_json(selection).map_err(|_| fail("Error user selection"))?;
    let valid = match selections {
        serde_json::Value::Null => !sel_json.is_null(),
        serde_json::Value::Array(items) => items.contains(&sel_json),
        other => other == &sel_json,
    };
    if !valid {
        return Poll::Ready(Err(fail("Error user selection")));
    }
    // Synchronize: a robot busy with another task finishes it first (with
    // the calculated time `ms`, the paper's warning, failure and halt).
    let ms = match args.get(3) {
        None | Some(Value::Nil) => START_WAIT_MS,
        Some(v) => ms_arg("start", v, span)?,
    };
    if !w.synchronizing {
        if let Some(task) = net(it, span)?.link.busy(&robot) {
            st(it).started.insert(robot.clone(), task.id);
            w.synchronizing = true;
        }
    }
    if w.synchronizing {
        ready!(synchronize_with(it, &robot, ms, span, w))?;
    }
    // Then winsock.
    connect(it, None, span).or_else(|_| {
        if st(it).net.is_some() {
            Ok(())
        } else {
            Err(fail("No connection"))
        }
    })?;
    let me = net(it, span)?.name().to_string();
    let mut data = IndexMap::new();
    data.insert(Key::str("id"), selection.clone());
    data.insert(Key::str("type"), Value::str(&option));
    data.insert(Key::str("robot"), Value::str(&robot));
    data.insert(Key::str("by"), Value::str(&me));
    send_message(it, None, "task_start", &Value::map(data), span)?;
    st(it).started.insert(robot, sel_json);
    Poll::Ready(Ok(Value::Bool(true)))
}
