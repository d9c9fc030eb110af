//! `rsx scenario FILE.toml`: the hub and several robots in one process,
//! each robot an independent interpreter with its own program, pod and
//! world, and one log that interleaves their output and messages with robot
//! time and robot name.
//!
//! With `--virtual-time` the robots share one virtual clock run by a
//! deterministic [`sched::Scheduler`]: runs are byte-identical and take
//! milliseconds. Without it ([`real`]), a real hub listens on a free
//! loopback port (or `--hub mqtt://…` names a broker) and every robot
//! connects to it in real time, exactly as separate `rsx run --hub`
//! processes would.
//!
//! ```toml
//! name = "three agents"
//! seed = 7                      # optional; each robot gets seed + its index
//!
//! [[robot]]
//! name = "A2"
//! program = "a2.rsx"            # paths are relative to this file
//! pod = "arm.toml"              # optional
//! world = "arena.toml"          # optional
//! args = ["1", "2"]             # optional: the program's args()
//! report_every = 1000           # optional: position reports, ms
//! ```

pub mod link;
pub mod real;
pub mod sched;
pub mod timeline;

use std::io::Write;
use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::sync::Arc;

use serde::Deserialize;

use crate::diag;
use crate::driver::exit::{self, EXIT_ERROR, EXIT_OK, EXIT_USAGE};
use crate::driver::options::RunOptions;
use crate::driver::program::{load_program, Loaded, Program};
use crate::driver::target::sim;
use crate::driver::view::{self, View, ViewArgs};
use crate::host::Host;
use crate::interp::Interp;
use crate::net::{HaltSignal, Messenger, NetConfig};
use crate::robot::observe::Level;
use crate::source::SourceMap;
use crate::sync::{Interrupt, Wake};
use crate::vm::Exec;
use link::{LineSink, SchedClock, SimLink};
use sched::{Event, Scheduler};

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    pub name: String,
    pub program: PathBuf,
    /// The program's path as the scenario file writes it (shown in
    /// diagnostics).
    #[serde(skip)]
    pub shown: String,
    pub pod: Option<PathBuf>,
    pub world: Option<PathBuf>,
    #[serde(default)]
    pub args: Vec<String>,
    pub report_every: Option<i64>,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    pub name: Option<String>,
    pub seed: Option<u64>,
    #[serde(rename = "robot")]
    pub robots: Vec<RobotSpec>,
}

/// How to run a scenario.
#[derive(Clone, Debug, Default)]
pub struct ScenarioOptions {
    pub virtual_time: bool,
    pub trace: bool,
    pub seed: Option<u64>,
    pub timeline: Option<PathBuf>,
    pub interrupt: Option<Interrupt>,
    /// Real time only: the MQTT broker to use instead of an embedded hub.
    pub hub: Option<String>,
    /// `--record`, `--live`: what [`run_cli`] opens before the robots start.
    pub view: ViewArgs,
    /// The open recording and live view every robot reports to (each
    /// under its own name).
    pub watch: Option<View>,
}

/// Most robots one scenario may hold (in virtual time every robot is a
/// coroutine of one thread; a real-time scenario allows fewer, see
/// [`real::MAX_REAL_ROBOTS`]).
pub const MAX_ROBOTS: usize = 100_000;

/// Reads and checks a scenario file; paths become relative to its folder.
pub fn load(path: &Path) -> Result<ScenarioFile, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let mut s: ScenarioFile = toml::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    if s.robots.is_empty() {
        return Err(format!(
            "{}: a scenario needs at least one [[robot]]",
            path.display()
        ));
    }
    if s.robots.len() > MAX_ROBOTS {
        return Err(format!("{}: at most {MAX_ROBOTS} robots", path.display()));
    }
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    for (i, r) in s.robots.iter_mut().enumerate() {
        r.shown = r.program.display().to_string();
        if r.name.is_empty()
            || !r
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
        {
            return Err(format!("robot {}: a name is letters, digits, `_` or `-`", i + 1));
        }
        for p in [Some(&mut r.program), r.pod.as_mut(), r.world.as_mut()]
            .into_iter()
            .flatten()
        {
            if p.is_relative() {
                *p = dir.join(&*p);
            }
        }
    }
    for (i, r) in s.robots.iter().enumerate() {
        if s.robots.iter().take(i).any(|o| o.name == r.name) {
            return Err(format!("{}: two robots are named {}", path.display(), r.name));
        }
    }
    Ok(s)
}

/// `[  1.200s] NAME  ` with the name padded to the widest.
fn prefix(time: i64, name: &str, width: usize) -> String {
    format!("[{:>8.3}s] {name:<width$}  ", time as f64 / 1000.0)
}

/// The log lines of a run (what `rsx scenario` prints), in order.
pub fn format_log(events: &[Event], names: &[String]) -> Vec<String> {
    let width = names.iter().map(String::len).max().unwrap_or(2);
    let mut out = Vec::new();
    for e in events {
        match e {
            Event::Line {
                time,
                robot,
                text,
                trace,
            } => {
                let name = names.get(*robot).map(String::as_str).unwrap_or("?");
                if *trace {
                    // Drop the interpreter's own time stamp.
                    let cmd = text.split_once("] ").map(|(_, r)| r).unwrap_or(text);
                    out.push(format!("{}| {cmd}", prefix(*time, name, width)));
                } else {
                    out.push(format!("{}{text}", prefix(*time, name, width)));
                }
            }
            Event::Sent { time, msg, .. } => {
                let to = msg.to.as_deref().unwrap_or("*");
                let data = if msg.data.is_null() {
                    String::new()
                } else {
                    format!(" {}", crate::stdlib::json::from_json(&msg.data).repr())
                };
                out.push(format!(
                    "{}-> {to} {}{data}",
                    prefix(*time, &msg.from, width),
                    msg.kind
                ));
            }
            Event::Wait { .. } => {}
            Event::Finished {
                time,
                robot,
                code,
                reason,
            } => {
                let name = names.get(*robot).map(String::as_str).unwrap_or("?");
                let what = match (code, reason) {
                    (0, _) => "finished".to_string(),
                    (_, Some(r)) => format!("stopped: {r}"),
                    (c, None) => format!("stopped (exit {c})"),
                };
                out.push(format!("{}{what}", prefix(*time, name, width)));
            }
        }
    }
    out
}

/// What one robot needs to run.
struct Prepared {
    name: String,
    program: Program,
    opts: RunOptions,
}

fn prepare(s: &ScenarioFile, opts: &ScenarioOptions) -> Result<Vec<Prepared>, String> {
    let base = opts.seed.or(s.seed).unwrap_or(0);
    s.robots
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let mut program = Program::load(&r.program)?;
            program.name = r.shown.clone();
            Ok(Prepared {
                name: r.name.clone(),
                program,
                opts: RunOptions {
                    seed: base.wrapping_add(i as u64),
                    virtual_time: opts.virtual_time,
                    trace: opts.trace,
                    pod: r.pod.clone(),
                    world: r.world.clone(),
                    robot: Some(r.name.clone()),
                    report_every: r.report_every,
                    args: r.args.clone(),
                    observer: opts.watch.as_ref().map(|v| v.robot(Some(&r.name))),
                    ..RunOptions::default()
                },
            })
        })
        .collect()
}

/// A robot of a virtual-time scenario: its program loaded on its own VM
/// and host, or why it could not be.
enum Robot {
    Ready {
        interp: Box<Interp>,
        main: u32,
        sources: SourceMap,
        started: bool,
    },
    /// It could not start (its program or files are bad); its exit code and
    /// reason, given when its turn comes.
    Failed(i32, Option<String>),
    Finished,
}

/// Builds robot `id` of a virtual-time scenario: its clock, messages and
/// output go through `sched`, and wherever it would wait its program is
/// suspended.
fn prepare_robot(
    p: Prepared,
    id: usize,
    sched: &Rc<Scheduler>,
    halt: HaltSignal,
    err: &mut Vec<u8>,
) -> Robot {
    let fail = |sources: &SourceMap, diags: &[diag::Diagnostic], err: &mut Vec<u8>| {
        let _ = diag::render_all(sources, diags, false, err);
        Robot::Failed(EXIT_ERROR, Some("error".to_string()))
    };
    let Loaded {
        sources,
        resolver,
        mut chunk,
    } = match load_program(&p.program) {
        Ok(l) => l,
        Err(r) => return fail(&r.sources, &r.diags, err),
    };
    let _ = diag::render_all(&sources, &std::mem::take(&mut chunk.warnings), false, err);
    let mut opts = p.opts.clone();
    opts.arena |= resolver.imports_module("world");
    let clock = Box::new(SchedClock {
        sched: sched.clone(),
        id,
    });
    let sim = match sim::simulator(&opts, clock) {
        Ok(s) => s,
        Err(m) => return fail(&sources, &[diag::Diagnostic::bare(m)], err),
    };
    // `--record`, `--live`: the robot, its output and its trace observed.
    let robot = view::observed_robot(Box::new(sim), &opts);
    // `report_every`: the robot reports its position over its link.
    let (robot, reports) = crate::net::report::Reports::decorate(robot, p.opts.report_every);
    let out = view::observed_lines(
        Box::new(LineSink::new(sched.clone(), id, false)),
        &opts,
        Level::Info,
    );
    let mut interp = Interp::new(Host::new(robot, out, p.opts.seed));
    interp.host.set_halt(halt);
    interp.host.args = p.opts.args.clone();
    interp.host.observer = view::observer(&opts);
    if p.opts.trace {
        let trace = Box::new(LineSink::new(sched.clone(), id, true));
        interp.host.trace = Some(view::observed_lines(trace, &opts, Level::Debug));
    }
    crate::stdlib::msg::st(&mut interp.host).config = NetConfig {
        hub: Some("scenario".into()),
        robot: Some(p.name.clone()),
        token: None,
        reports: reports.clone(),
    };
    let link = SimLink {
        sched: sched.clone(),
        id,
        name: p.name.clone(),
    };
    let link: Box<dyn crate::net::Link> = match view::observer(&opts) {
        Some(obs) => Box::new(crate::net::observed::ObservedLink::new(Box::new(link), obs)),
        None => Box::new(link),
    };
    let link = match &reports {
        Some(r) => r.attach(link, 0),
        None => link,
    };
    crate::stdlib::msg::st(&mut interp.host).net = Some(Messenger::new(link, "scenario".into()));
    let main = match interp.vm.load(&chunk) {
        Ok(main) => main,
        Err(d) => return fail(&sources, &[*d], err),
    };
    Robot::Ready {
        interp: Box::new(interp),
        main,
        sources,
        started: false,
    }
}

/// Runs robot `id` until its program ends or is suspended; its exit code
/// and reason once it has ended.
fn step_robot(robot: &mut Robot, err: &mut Vec<u8>) -> Option<(i32, Option<String>)> {
    let (interp, main, sources, started) = match robot {
        Robot::Ready {
            interp,
            main,
            sources,
            started,
        } => (interp, *main, sources, started),
        Robot::Failed(code, reason) => {
            let end = (*code, reason.take());
            *robot = Robot::Finished;
            return Some(end);
        }
        Robot::Finished => return Some((EXIT_OK, None)),
    };
    let result = if *started {
        interp.vm.resume(&mut interp.host)
    } else {
        *started = true;
        interp.vm.start(&mut interp.host, main)
    };
    let end = match result {
        Ok(Exec::Paused) => return None,
        Ok(Exec::Done(_)) => (EXIT_OK, None),
        Err(e) => {
            interp.host.robot.stop();
            let stop = exit::stopped(&e.kind);
            let obs = interp.host.observer.clone();
            if let Some(line) = &stop.line {
                view::observe_stop(obs.as_ref(), line);
            }
            let reason = stop.line.or_else(|| {
                let d = e.to_diagnostic();
                let _ = diag::render(sources, &d, false, err);
                view::observe_diagnostics(obs.as_ref(), sources, std::slice::from_ref(&d));
                Some(e.message.clone())
            });
            (stop.code, reason)
        }
    };
    interp.host.flush();
    *robot = Robot::Finished;
    Some(end)
}

/// Runs a scenario in virtual time; returns the exit code. The log goes to
/// `out`, robots' diagnostics to `err`. Every robot is a coroutine on this
/// thread: the scheduler picks who runs, and a robot runs until it would
/// wait.
pub fn run_virtual(
    s: &ScenarioFile,
    opts: &ScenarioOptions,
    out: &mut dyn Write,
    err: &mut dyn Write,
) -> i32 {
    let prepared = match prepare(s, opts) {
        Ok(p) => p,
        Err(m) => {
            let _ = writeln!(err, "error: {m}");
            return EXIT_USAGE;
        }
    };
    let names: Vec<String> = prepared.iter().map(|p| p.name.clone()).collect();
    let interrupt = opts.interrupt.clone().unwrap_or_default();
    let halts: Vec<HaltSignal> = names.iter().map(|_| HaltSignal::new(Interrupt::new())).collect();
    let sched = Rc::new(Scheduler::new(names.clone(), halts.clone()));
    let mut errs: Vec<Vec<u8>> = vec![Vec::new(); names.len()];
    let mut robots: Vec<Robot> = prepared
        .into_iter()
        .enumerate()
        .map(|(id, p)| {
            let halt = halts.get(id).cloned().unwrap_or_default();
            match errs.get_mut(id) {
                Some(e) => prepare_robot(p, id, &sched, halt, e),
                None => Robot::Failed(EXIT_ERROR, None),
            }
        })
        .collect();
    // Ctrl-C stops every robot (the one running sees it at its next step),
    // from the thread that raises it: nothing watches in between.
    let fanout: Arc<dyn Wake> = Arc::new(Fanout(halts.clone()));
    interrupt.on_raise(Arc::downgrade(&fanout));
    if interrupt.is_raised() {
        fanout.wake();
    }
    let mut codes = vec![EXIT_OK; names.len()];
    while let Some(id) = sched.pick() {
        let (Some(robot), Some(e)) = (robots.get_mut(id), errs.get_mut(id)) else {
            break;
        };
        match step_robot(robot, e) {
            None => sched.suspended(id),
            Some((code, reason)) => {
                if let Some(c) = codes.get_mut(id) {
                    *c = code;
                }
                sched.finish(id, code, reason);
            }
        }
    }
    drop(fanout);
    drop(robots);
    for e in &errs {
        let _ = err.write_all(e);
    }
    let events = sched.take_events();
    for line in format_log(&events, &names) {
        let _ = writeln!(out, "{line}");
    }
    if let Some(path) = &opts.timeline {
        let svg = timeline::render(&events, &names, s.name.as_deref().unwrap_or("scenario"));
        if let Err(e) = crate::fsutil::write_atomic(path, svg.as_bytes()) {
            let _ = writeln!(err, "error: cannot write {}: {e}", path.display());
            return EXIT_ERROR;
        }
    }
    exit::combined(&codes)
}

/// `rsx scenario`: returns the exit code.
pub fn run_cli(path: &Path, opts: &ScenarioOptions) -> i32 {
    let s = match load(path) {
        Ok(s) => s,
        Err(m) => {
            eprintln!("error: {m}");
            return EXIT_USAGE;
        }
    };
    let watch = match View::open(&opts.view) {
        Ok(v) => v,
        Err(m) => {
            eprintln!("error: {m}");
            return EXIT_USAGE;
        }
    };
    let opts = &ScenarioOptions {
        watch: watch.clone(),
        ..opts.clone()
    };
    let code = if opts.virtual_time {
        let mut out = std::io::stdout();
        let mut err = std::io::stderr();
        run_virtual(&s, opts, &mut out, &mut err)
    } else {
        let mut err = std::io::stderr();
        real::run_real(&s, opts, Box::new(std::io::stdout()), &mut err)
    };
    match watch {
        Some(v) => v.finish(code),
        None => code,
    }
}

/// Interrupts every robot of a virtual-time scenario when the scenario
/// is interrupted: each robot's flag is raised without a halt reason.
struct Fanout(Vec<HaltSignal>);

impl Wake for Fanout {
    fn wake(&self) {
        for h in &self.0 {
            h.flag().raise();
        }
    }
}
