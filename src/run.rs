//! Running and checking programs: the library side of `rsx run` and
//! `rsx check`, usable from tests with captured output.

use std::path::{Path, PathBuf};

use crate::diag::{self, Diagnostic};
use crate::interp::{Interp, StopKind};
use crate::parser;
use crate::resolve::{Chunk, Resolver};
use crate::robot::clock::{Clock, PacedClock, VirtualClock};
use crate::robot::emit::EmitRobot;
use crate::robot::pod::PodConfig;
use crate::robot::sim::SimRobot;
use crate::robot::Robot;
use crate::sink::Sinks;
use crate::source::SourceMap;

/// Exit codes.
pub const EXIT_OK: i32 = 0;
pub const EXIT_ERROR: i32 = 1;
pub const EXIT_USAGE: i32 = 2;
pub const EXIT_HALT: i32 = 3;
pub const EXIT_INTERRUPTED: i32 = 130;

/// Which robot runs the program.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub enum TargetSpec {
    #[default]
    Sim,
    Emit,
    Nexus(String),
}

impl TargetSpec {
    pub fn parse(s: &str) -> Result<TargetSpec, String> {
        match s {
            "sim" => Ok(TargetSpec::Sim),
            "emit" => Ok(TargetSpec::Emit),
            _ if s.starts_with("nexus://") => Ok(TargetSpec::Nexus(s.to_string())),
            _ => Err(format!(
                "unknown target `{s}`: use sim, emit or nexus://HOST:PORT"
            )),
        }
    }
}

/// Everything that configures one run.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    pub target: TargetSpec,
    pub seed: u64,
    pub virtual_time: bool,
    pub trace: bool,
    pub pod: Option<PathBuf>,
    pub world: Option<PathBuf>,
    pub robot: Option<String>,
    pub hub: Option<String>,
    pub token: Option<String>,
    pub report_every: Option<i64>,
    /// Limits (`docs/limits.md`): steps, wall time, heap (for the process).
    pub max_steps: Option<u64>,
    /// Most nested calls (`--max-depth`; default 10 000).
    pub max_depth: Option<usize>,
    pub timeout_ms: Option<u64>,
    pub max_memory: Option<usize>,
    /// Set from outside to stop the run (Ctrl-C, a test's time limit).
    pub interrupt: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
    /// Arguments for the program (`args()`).
    pub args: Vec<String>,
    /// Put the simulated robot in the built-in arena when no `--world` is
    /// given (set when the program imports `world`).
    pub arena: bool,
    /// Run the file as plain Rascal, with the Robix host rules (`--rascal`;
    /// `.rbx` and `.rbxScript` files always are).
    pub rascal: bool,
    /// Join the hub before the program runs, not on first use (a robot of
    /// a real-time scenario is on the hub from its start, as in virtual
    /// time, so a `halt` reaches it even if it never sends).
    pub join_hub: bool,
    /// Show a one-line status of the robot's command on stderr while a
    /// real-time run waits for it (set by `rsx run` when stderr is a
    /// terminal).
    pub status_line: bool,
    /// The directory the program's relative file names point into
    /// (`None`: the current directory; `rsx test` gives each case its own).
    pub workdir: Option<PathBuf>,
}

impl RunOptions {
    /// The step and time budget of one run (applying `--max-memory` to the
    /// process, where it is shared).
    pub fn budget(&self) -> crate::limits::Budget {
        if let Some(bytes) = self.max_memory {
            crate::limits::set_max_memory(bytes);
        }
        let timeout = self.timeout_ms.map(std::time::Duration::from_millis);
        crate::limits::Budget::new(self.max_steps, timeout)
    }
}

/// A program's text and where it came from.
pub struct Program {
    pub name: String,
    pub path: Option<PathBuf>,
    pub text: String,
}

impl Program {
    /// Reads a program file; the error is a message for the user.
    pub fn load(path: &Path) -> Result<Program, String> {
        let bytes = std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        let mut text =
            String::from_utf8(bytes).map_err(|_| format!("{} is not UTF-8 text", path.display()))?;
        if crate::rascal::file::is_pod_script_path(path) {
            text = crate::rascal::file::read_pod_script(&text)
                .map_err(|e| format!("cannot read {} as a Robix pod script: {e}", path.display()))?
                .text;
        }
        Ok(Program {
            name: path.display().to_string(),
            path: Some(path.to_path_buf()),
            text,
        })
    }

    /// Whether it runs as plain Rascal (`.rbx`, `.rbxScript`, `--rascal`).
    pub fn is_plain(&self, opts: &RunOptions) -> bool {
        opts.rascal
            || self
                .path
                .as_deref()
                .is_some_and(crate::rascal::file::is_plain_path)
    }
}

fn render(sources: &SourceMap, diags: &[Diagnostic], sinks: &mut Sinks) {
    // Diagnostics that cannot be written have nowhere else to go.
    let _ = diag::render_all(sources, diags, sinks.color, &mut sinks.err);
    let _ = sinks.err.flush();
}

/// The arena for a run: `--world FILE`; else the built-in one when the
/// run asks for it (`arena`: the program imports `world`, or the REPL);
/// else none (a stationary robot, whose sensors read 0).
pub fn load_world(opts: &RunOptions) -> Result<Option<crate::robot::world::World>, String> {
    match &opts.world {
        Some(p) => crate::robot::world::load_world(p).map(Some),
        None if opts.arena => Ok(Some(crate::robot::world::World::builtin())),
        None => Ok(None),
    }
}

/// Builds the robot a run uses.
pub fn make_robot(
    opts: &RunOptions,
    sinks: &mut Sinks,
    interrupt: std::sync::Arc<std::sync::atomic::AtomicBool>,
) -> Result<Box<dyn Robot>, String> {
    if let TargetSpec::Nexus(url) = &opts.target {
        return crate::nexus::client::make_robot(url, opts, interrupt);
    }
    let pod = match &opts.pod {
        Some(p) => crate::robot::config::load_pod(p)?,
        None => PodConfig::classic(),
    };
    let clock: Box<dyn Clock> = if opts.virtual_time || opts.target == TargetSpec::Emit {
        Box::new(VirtualClock::new())
    } else {
        Box::new(PacedClock::new(Some(interrupt)))
    };
    let mut sim = SimRobot::new(pod, clock);
    sim.set_world(load_world(opts)?);
    Ok(match &opts.target {
        TargetSpec::Sim => Box::new(sim),
        TargetSpec::Emit => {
            let emit = std::mem::replace(&mut sinks.emit, Box::new(std::io::sink()));
            Box::new(EmitRobot::new(sim, emit))
        }
        TargetSpec::Nexus(url) => return Err(format!("cannot reach {url}")),
    })
}

/// A program parsed and resolved, ready to run.
pub struct Loaded {
    pub sources: SourceMap,
    pub resolver: Resolver,
    pub chunk: Chunk,
}

/// A program that did not parse or resolve: its errors, with the sources
/// to render them against.
pub struct Rejected {
    pub sources: SourceMap,
    pub diags: Vec<Diagnostic>,
}

/// The front end every command shares: lex, parse, resolve.
pub fn load_program(program: &Program) -> Result<Loaded, Rejected> {
    let mut sources = SourceMap::new();
    let file = sources.add(
        program.name.clone(),
        program.path.as_deref(),
        program.text.as_str(),
    );
    let parsed = parser::parse(&program.text, file);
    if !parsed.diags.is_empty() {
        let mut diags = parsed.diags;
        diags.extend(Resolver::imported_file_errors(&parsed.block, file, &mut sources));
        return Err(Rejected { sources, diags });
    }
    let mut resolver = Resolver::for_program();
    match resolver.resolve_main(&parsed.block, file, &mut sources) {
        Ok(chunk) => Ok(Loaded {
            sources,
            resolver,
            chunk,
        }),
        Err(diags) => Err(Rejected { sources, diags }),
    }
}

/// Parses, resolves and runs one program. Returns the exit code.
pub fn run_program(program: &Program, opts: &RunOptions, mut sinks: Sinks) -> i32 {
    if program.is_plain(opts) {
        return crate::rascal::plain::run_program(program, opts, sinks);
    }
    let Loaded {
        sources,
        resolver,
        chunk,
    } = match load_program(program) {
        Ok(l) => l,
        Err(r) => {
            render(&r.sources, &r.diags, &mut sinks);
            return EXIT_ERROR;
        }
    };
    let interrupt = opts.interrupt.clone().unwrap_or_default();
    let mut opts = opts.clone();
    opts.arena |= resolver.imports_module("world");
    let opts = &opts;
    let robot = match make_robot(opts, &mut sinks, interrupt.clone()) {
        Ok(r) => r,
        Err(msg) => {
            render(&sources, &[Diagnostic::bare(msg)], &mut sinks);
            return EXIT_ERROR;
        }
    };
    // A real-time run on a terminal shows what the robot is doing.
    let robot: Box<dyn Robot> = if opts.status_line && !opts.virtual_time && opts.target != TargetSpec::Emit {
        Box::new(crate::robot::status::StatusRobot::new(robot))
    } else {
        robot
    };
    let out = std::mem::replace(&mut sinks.out, Box::new(std::io::sink()));
    let mut interp = Interp::configured(robot, out, opts, interrupt);
    if opts.trace {
        interp.host.trace = Some(std::mem::replace(&mut sinks.trace, Box::new(std::io::sink())));
    }
    if opts.join_hub {
        crate::stdlib::msg::join_at_start(&mut interp.host);
    }
    let watchdog = interp.host.budget.watchdog(interp.host.interrupt.clone());
    let result = interp.run_chunk(chunk).map_err(|e| interp.host.budget.explain(e));
    drop(watchdog);
    let _ = interp.host.out.flush();
    if let Some(t) = interp.host.trace.as_mut() {
        let _ = t.flush();
    }
    if let Some(net) = crate::stdlib::msg::st(&mut interp.host).net.as_mut() {
        net.link.close();
    }
    match result {
        Ok(_) => EXIT_OK,
        Err(e) => {
            interp.host.robot.stop();
            match &e.kind {
                StopKind::Halt(reason) => {
                    let _ = writeln!(sinks.err, "halted: {reason}");
                    EXIT_HALT
                }
                StopKind::Interrupted => {
                    let _ = writeln!(sinks.err, "interrupted");
                    EXIT_INTERRUPTED
                }
                StopKind::Error | StopKind::Yield(_) => {
                    render(&sources, &[e.to_diagnostic()], &mut sinks);
                    EXIT_ERROR
                }
            }
        }
    }
}

/// `rsx check`: parses and resolves every file, reports every error, runs
/// nothing. Returns the exit code.
pub fn check_programs(programs: &[Program], mut sinks: Sinks) -> i32 {
    let mut code = EXIT_OK;
    for program in programs {
        if program.is_plain(&RunOptions::default()) {
            if let Err(e) = crate::rascal::plain::check_program(program, PodConfig::classic()) {
                render(&e.0, &[e.1], &mut sinks);
                code = EXIT_ERROR;
            }
            continue;
        }
        if let Err(r) = load_program(program) {
            render(&r.sources, &r.diags, &mut sinks);
            code = EXIT_ERROR;
        }
    }
    code
}

use std::io::Write as _;
