//! A scenario in real time: every robot on its own thread with its own
//! interpreter, talking over the network exactly as separate `rsx run
//! --hub` processes would — through an embedded hub on a free loopback
//! port, or through the MQTT broker given with `--hub mqtt://…`. Every
//! robot of the scenario is declared (messages to one that has not joined
//! yet wait for it).
//!
//! The log is the virtual-time log (`[  1.200s] NAME  text`, message lines
//! `NAME  -> TO kind data`, `finished` / `stopped: …`), with the time
//! since the scenario started, printed as things happen. The timeline is
//! drawn from the same events: messages as the hub or broker routed them,
//! each robot's end where it ended.
//!
//! Uses `run` (to run each program), `net` (hub, MQTT observer), and the
//! scenario's log format and timeline.

use std::io::Write;
use std::sync::{Arc, Mutex};
use std::time::Instant;

use super::sched::Event;
use super::{format_log, prepare, timeline, ScenarioFile, ScenarioOptions};
use crate::driver::exit::{self, EXIT_ERROR, EXIT_USAGE};
use crate::driver::stack::STACK_SIZE;
use crate::net::hub::{Hook, HubConfig, HubHandle};
use crate::net::url::HubAddr;
use crate::net::wire::Message;
use crate::run;

struct Inner {
    out: Box<dyn Write + Send>,
    events: Vec<Event>,
}

/// The shared, live log of a real-time run.
pub struct RealLog {
    start: Instant,
    names: Vec<String>,
    inner: Mutex<Inner>,
}

impl RealLog {
    fn new(names: Vec<String>, out: Box<dyn Write + Send>) -> RealLog {
        RealLog {
            start: Instant::now(),
            names,
            inner: Mutex::new(Inner {
                out,
                events: Vec::new(),
            }),
        }
    }

    /// Milliseconds since the scenario started.
    fn now(&self) -> i64 {
        self.start.elapsed().as_millis().min(i64::MAX as u128) as i64
    }

    /// Prints an event's log lines and keeps it for the timeline.
    fn push(&self, e: Event) {
        let mut inner = crate::sync::lock(&self.inner);
        for line in format_log(std::slice::from_ref(&e), &self.names) {
            let _ = writeln!(inner.out, "{line}");
        }
        let _ = inner.out.flush();
        inner.events.push(e);
    }

    fn message(&self, msg: &Message, receivers: &[String]) {
        let index = |n: &str| self.names.iter().position(|x| x == n);
        let mut msg = msg.clone();
        let time = self.now();
        msg.time = time;
        self.push(Event::Sent {
            time,
            to: receivers.iter().filter_map(|r| index(r)).collect(),
            msg,
        });
    }

    fn events(&self) -> Vec<Event> {
        crate::sync::lock(&self.inner).events.clone()
    }
}

/// A robot's printed (or trace) lines into the log.
struct LogLines {
    log: Arc<RealLog>,
    robot: usize,
    trace: bool,
    buf: Vec<u8>,
}

impl LogLines {
    fn line(&self, bytes: &[u8]) {
        self.log.push(Event::Line {
            time: self.log.now(),
            robot: self.robot,
            text: String::from_utf8_lossy(bytes).into_owned(),
            trace: self.trace,
        });
    }
}

impl Write for LogLines {
    fn write(&mut self, data: &[u8]) -> std::io::Result<usize> {
        self.buf.extend_from_slice(data);
        while let Some(i) = self.buf.iter().position(|&b| b == b'\n') {
            let mut line: Vec<u8> = self.buf.drain(..=i).collect();
            line.pop();
            self.line(&line);
        }
        if self.buf.len() > crate::sink::CAPTURE_LIMIT {
            return Err(std::io::Error::other("a line of output is too long"));
        }
        Ok(data.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        if !self.buf.is_empty() {
            let line = std::mem::take(&mut self.buf);
            self.line(&line);
        }
        Ok(())
    }
}

/// What a robot's end says in the log, from its exit code and what it
/// wrote to stderr; and the stderr left for the user (diagnostics).
fn ending(code: i32, err: &str) -> (Option<String>, String) {
    let mut reason = None;
    let mut rest = String::new();
    for line in err.lines() {
        if exit::is_stop_line(code, line) {
            reason = Some(line.to_string());
        } else {
            rest.push_str(line);
            rest.push('\n');
        }
    }
    if code == EXIT_ERROR && reason.is_none() {
        reason = rest
            .lines()
            .find_map(|l| l.strip_prefix("Error: "))
            .or_else(|| rest.lines().find_map(|l| l.strip_prefix("error: ")))
            .map(str::to_string);
    }
    (reason, rest)
}

/// `url` with the scenario's robots as its roster.
#[cfg(feature = "mqtt")]
fn with_roster(url: &str, names: &[String]) -> String {
    if url.contains("robots=") {
        return url.to_string();
    }
    let sep = if url.contains('?') { '&' } else { '?' };
    format!("{url}{sep}robots={}", names.join(","))
}

/// Runs a scenario in real time; returns the exit code. The log goes to
/// `out` as it happens, robots' diagnostics to `err` at the end.
/// Most robots of a real-time scenario: each runs on a thread of its own
/// with its own connection to the hub.
pub const MAX_REAL_ROBOTS: usize = 256;

pub fn run_real(
    s: &ScenarioFile,
    opts: &ScenarioOptions,
    out: Box<dyn Write + Send>,
    err: &mut dyn Write,
) -> i32 {
    if s.robots.len() > MAX_REAL_ROBOTS {
        let _ = writeln!(
            err,
            "error: a real-time scenario runs at most {MAX_REAL_ROBOTS} robots (each is a thread with its own connection); run this one with --virtual-time"
        );
        return EXIT_USAGE;
    }
    let prepared = match prepare(s, opts) {
        Ok(p) => p,
        Err(m) => {
            let _ = writeln!(err, "error: {m}");
            return EXIT_USAGE;
        }
    };
    let names: Vec<String> = prepared.iter().map(|p| p.name.clone()).collect();
    let log = Arc::new(RealLog::new(names.clone(), out));
    let hook = {
        let log = log.clone();
        Hook(Arc::new(move |m: &Message, to: &[String]| log.message(m, to)))
    };
    // The hub or broker, and the address the robots use.
    let given = opts.hub.as_deref().map(|h| crate::net::url::parse(h, None));
    #[cfg(feature = "mqtt")]
    let mut _observer = None;
    let mut _hub = None;
    let addr = match given {
        Some(Err(m)) => {
            let _ = writeln!(err, "error: {m}");
            return EXIT_USAGE;
        }
        #[cfg(not(feature = "mqtt"))]
        Some(Ok(HubAddr::Mqtt(_))) => {
            let _ = writeln!(err, "error: {}", crate::net::url::WITHOUT_MQTT);
            return EXIT_ERROR;
        }
        #[cfg(feature = "mqtt")]
        Some(Ok(HubAddr::Mqtt(url))) => match crate::net::mqtt::Observer::start(&url, hook) {
            Ok(o) => {
                _observer = Some(o);
                with_roster(opts.hub.as_deref().unwrap_or_default(), &names)
            }
            Err(m) => {
                let _ = writeln!(err, "error: {m}");
                return EXIT_ERROR;
            }
        },
        Some(Ok(HubAddr::Tcp(_))) => {
            let _ = writeln!(
                err,
                "error: a real-time scenario runs its own hub; --hub takes an mqtt:// or mqtts:// broker"
            );
            return EXIT_USAGE;
        }
        None => {
            let config = HubConfig {
                declared: names.clone(),
                on_message: Some(hook),
                ..HubConfig::default()
            };
            match HubHandle::start("127.0.0.1:0", config) {
                Ok(h) => {
                    let a = h.addr.to_string();
                    _hub = Some(h);
                    a
                }
                Err(m) => {
                    let _ = writeln!(err, "error: {m}");
                    return EXIT_ERROR;
                }
            }
        }
    };
    let mut handles = Vec::new();
    for (id, p) in prepared.into_iter().enumerate() {
        let addr = addr.clone();
        let interrupt = opts.interrupt.clone();
        let log = log.clone();
        let spawned = std::thread::Builder::new()
            .name(format!("rsx-robot-{}", p.name))
            .stack_size(STACK_SIZE)
            .spawn(move || {
                let mut o = p.opts.clone();
                o.hub = Some(addr);
                o.interrupt = interrupt;
                o.join_hub = true;
                let captured = crate::sink::SharedBuf::new();
                let lines = |trace| {
                    Box::new(LogLines {
                        log: log.clone(),
                        robot: id,
                        trace,
                        buf: Vec::new(),
                    })
                };
                let sinks = crate::sink::Sinks {
                    out: lines(false),
                    err: Box::new(captured.clone()),
                    emit: Box::new(std::io::sink()),
                    trace: lines(true),
                    color: false,
                    closed: crate::sink::Closed::default(),
                };
                let code = run::run_program(&p.program, &o, sinks);
                let (reason, rest) = ending(code, &captured.contents());
                log.push(Event::Finished {
                    time: log.now(),
                    robot: id,
                    code,
                    reason,
                });
                (code, rest)
            });
        match spawned {
            Ok(h) => handles.push(h),
            Err(e) => {
                let _ = writeln!(err, "error: cannot start a robot thread: {e}");
                return EXIT_ERROR;
            }
        }
    }
    let mut codes = Vec::new();
    for h in handles {
        match h.join() {
            Ok((code, rest)) => {
                let _ = err.write_all(rest.as_bytes());
                codes.push(code);
            }
            Err(_) => codes.push(EXIT_ERROR),
        }
    }
    drop(_hub);
    #[cfg(feature = "mqtt")]
    drop(_observer);
    if let Some(path) = &opts.timeline {
        let svg = timeline::render(&log.events(), &names, s.name.as_deref().unwrap_or("scenario"));
        if let Err(e) = crate::fsutil::write_atomic(path, svg.as_bytes()) {
            let _ = writeln!(err, "error: cannot write {}: {e}", path.display());
            return EXIT_ERROR;
        }
    }
    exit::combined(&codes)
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::driver::exit::{EXIT_HALT, EXIT_INTERRUPTED, EXIT_OK};

    #[test]
    fn a_robots_end_reads_as_in_virtual_time() {
        let (r, rest) = ending(EXIT_HALT, "halted: no `go` from A1 (from A3)\n");
        assert_eq!(r.as_deref(), Some("halted: no `go` from A1 (from A3)"));
        assert_eq!(rest, "");
        let (r, rest) = ending(EXIT_ERROR, "Error: No connection\n   ╭─[ a.rsx:1:1 ]\n");
        assert_eq!(r.as_deref(), Some("No connection"));
        assert!(rest.starts_with("Error: No connection"));
        assert_eq!(ending(EXIT_OK, "").0, None);
        // The exit code decides what the line is: the same text from a
        // robot that failed is only output.
        let (r, rest) = ending(EXIT_INTERRUPTED, "interrupted\n");
        assert_eq!((r.as_deref(), rest.as_str()), (Some("interrupted"), ""));
        let (r, rest) = ending(EXIT_OK, "halted: no\ninterrupted\n");
        assert_eq!((r, rest.as_str()), (None, "halted: no\ninterrupted\n"));
    }

    #[test]
    #[cfg(feature = "mqtt")]
    fn the_roster_joins_the_broker_address() {
        let names = vec!["A1".to_string(), "A2".to_string()];
        assert_eq!(with_roster("mqtt://h/p", &names), "mqtt://h/p?robots=A1,A2");
        assert_eq!(
            with_roster("mqtt://h/p?hold=5", &names),
            "mqtt://h/p?hold=5&robots=A1,A2"
        );
        assert_eq!(with_roster("mqtt://h?robots=X", &names), "mqtt://h?robots=X");
    }
}
