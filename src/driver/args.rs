//! The command line's grammar (clap): the subcommands and their flags.
//! `rsx` parses its arguments with it ([`crate::cli`]), and so does a
//! golden case's `# rsx:` header ([`super::header`]), so a header takes
//! exactly the flags of the command it names.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};

use super::options::RunOptions;
use super::target::TargetSpec;

#[derive(Parser, Debug)]
#[command(
    name = "rsx",
    version,
    about = "Rascal eXtended: run, check, compile and test Robix robot programs",
    propagate_version = true
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

/// Flags shared by the commands that run programs.
#[derive(Args, Debug, Clone, Default)]
pub struct CommonArgs {
    /// Robot target: sim (built-in simulator), emit (print plain Rascal) or nexus://HOST:PORT
    #[arg(long, default_value = "sim", value_parser = parse_target)]
    pub target: TargetSpec,
    /// Seed for `random` and learning (runs with the same seed are identical)
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Run robot time as fast as the CPU allows (identical output, no waiting)
    #[arg(long)]
    pub virtual_time: bool,
    /// Print one line per robot command with its robot time (to stderr)
    #[arg(long)]
    pub trace: bool,
    /// Pod configuration file (TOML); default: the Robix Classic pod
    #[arg(long, value_name = "FILE")]
    pub pod: Option<PathBuf>,
    /// Arena/landmark map for the mobile robot (TOML)
    #[arg(long, value_name = "FILE")]
    pub world: Option<PathBuf>,
    /// This robot's name on the message hub
    #[arg(long, value_name = "NAME")]
    pub robot: Option<String>,
    // (The help says whether this rsx was built with MQTT.)
    #[arg(long, value_name = "ADDR", help = crate::net::url::HUB_HELP)]
    pub hub: Option<String>,
    /// Token the hub asks for (when it listens beyond loopback); default: $RSX_HUB_TOKEN
    #[arg(long, value_name = "SECRET")]
    pub token: Option<String>,
    /// Broadcast a `position` report every MS of robot time
    #[arg(long, value_name = "MS")]
    pub report_every: Option<i64>,
    /// Plain Rascal with the Robix host rules: the file (`rsx run`, as .rbx files are), or every entry (`rsx repl`, as `:rascal on`)
    #[arg(long)]
    pub rascal: bool,
    /// Stop the program with an error after N steps (loop iterations and calls)
    #[arg(long, value_name = "N")]
    pub max_steps: Option<u64>,
    /// Most nested calls of functions and macros before an error (default 10000)
    #[arg(long, value_name = "N", value_parser = parse_depth)]
    pub max_depth: Option<usize>,
    /// Stop the program with an error after MS milliseconds of wall time
    #[arg(long, value_name = "MS")]
    pub timeout: Option<u64>,
    /// Most heap the program may use, e.g. 512M or 4G (default 2G)
    #[arg(long, value_name = "SIZE", value_parser = crate::limits::parse_size)]
    pub max_memory: Option<usize>,
    #[command(flatten)]
    pub view: ViewFlags,
}

/// `--record` and `--live` (docs/viewer.md).
#[derive(Args, Debug, Clone, Default)]
pub struct ViewFlags {
    /// Record the run for Foxglove: servo positions, log, arena, messages (an MCAP file)
    #[arg(long, value_name = "FILE.mcap")]
    pub record: Option<PathBuf>,
    /// Serve a live view for Foxglove on HOST:PORT (WebSocket, plain text: loopback unless you name another address)
    #[arg(long, value_name = "HOST:PORT")]
    pub live: Option<String>,
}

impl ViewFlags {
    pub fn args(&self) -> super::view::ViewArgs {
        super::view::ViewArgs {
            record: self.record.clone(),
            live: self.live.clone(),
        }
    }
}

impl CommonArgs {
    pub fn options(&self) -> RunOptions {
        RunOptions {
            target: self.target.clone(),
            seed: self.seed,
            virtual_time: self.virtual_time,
            trace: self.trace,
            pod: self.pod.clone(),
            world: self.world.clone(),
            robot: self.robot.clone(),
            hub: self.hub.clone(),
            token: self
                .token
                .clone()
                .or_else(|| std::env::var("RSX_HUB_TOKEN").ok().filter(|t| !t.is_empty())),
            report_every: self.report_every,
            max_steps: self.max_steps,
            max_depth: self.max_depth,
            timeout_ms: self.timeout,
            max_memory: self.max_memory,
            interrupt: None,
            args: Vec::new(),
            arena: false,
            rascal: self.rascal,
            join_hub: false,
            workdir: None,
            status_line: false,
            observer: None,
        }
    }
}

/// A `--max-depth`: at least 1 (0 would allow no call at all, and was
/// once taken for 1).
fn parse_depth(s: &str) -> Result<usize, String> {
    match s.parse::<usize>() {
        Ok(0) => Err("the call depth must be at least 1".into()),
        Ok(n) => Ok(n),
        Err(e) => Err(e.to_string()),
    }
}

/// A `--target`: a nexus:// address must be well-formed, with known
/// options (a usage error otherwise, before anything runs).
fn parse_target(s: &str) -> Result<TargetSpec, String> {
    let t = TargetSpec::parse(s)?;
    if let TargetSpec::Nexus(url) = &t {
        super::target::nexus::check_url(url)?;
    }
    Ok(t)
}

/// The flags of `rsx compile`: only what a compilation uses.
#[derive(Args, Debug, Clone, Default)]
pub struct CompileArgs {
    /// Seed for `random` and learning
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Pod configuration file (TOML) the commands are checked against; default: the Robix Classic pod
    #[arg(long, value_name = "FILE")]
    pub pod: Option<PathBuf>,
    /// Arena/landmark map for the mobile robot (TOML)
    #[arg(long, value_name = "FILE")]
    pub world: Option<PathBuf>,
    /// Stop the compilation with an error after N steps (loop iterations and calls)
    #[arg(long, value_name = "N")]
    pub max_steps: Option<u64>,
    /// Most nested calls of functions and macros before an error (default 10000)
    #[arg(long, value_name = "N", value_parser = parse_depth)]
    pub max_depth: Option<usize>,
    /// Stop the compilation with an error after MS milliseconds of wall time
    #[arg(long, value_name = "MS")]
    pub timeout: Option<u64>,
    /// Most heap the compilation may use, e.g. 512M or 4G (default 2G)
    #[arg(long, value_name = "SIZE", value_parser = crate::limits::parse_size)]
    pub max_memory: Option<usize>,
}

impl CompileArgs {
    pub fn options(&self) -> RunOptions {
        RunOptions {
            seed: self.seed,
            virtual_time: true,
            pod: self.pod.clone(),
            world: self.world.clone(),
            max_steps: self.max_steps,
            max_depth: self.max_depth,
            timeout_ms: self.timeout,
            max_memory: self.max_memory,
            ..RunOptions::default()
        }
    }
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Run a program (on the simulator unless --target says otherwise)
    Run {
        /// The program: an .rsx program, or a plain Rascal script (.rbx, .rbxScript, or any file with --rascal)
        file: PathBuf,
        /// With --target emit: write the Rascal lines here instead of stdout
        #[arg(short, long, value_name = "FILE")]
        output: Option<PathBuf>,
        #[command(flatten)]
        common: CommonArgs,
        /// Arguments for the program, after `--` (read with `args()`)
        #[arg(last = true, value_name = "ARGS")]
        args: Vec<String>,
    },
    /// Compile a program to a whole plain Rascal script for the Robix Nexway
    Compile {
        /// The .rsx program (a plain .rbx or .rbxScript script is checked and written unchanged)
        file: PathBuf,
        /// Write the script here (atomically) instead of to stdout
        #[arg(short, long, value_name = "OUT.rbx")]
        output: Option<PathBuf>,
        /// Add a `# file:line` comment before each line
        #[arg(long)]
        annotate: bool,
        #[command(flatten)]
        common: CompileArgs,
        /// Arguments for the program, after `--` (read with `args()`)
        #[arg(last = true, value_name = "ARGS")]
        args: Vec<String>,
    },
    /// Parse and resolve programs; report every error; run nothing
    Check {
        /// The programs: .rsx programs, or plain Rascal scripts (.rbx, .rbxScript)
        #[arg(required = true, value_name = "FILES")]
        files: Vec<PathBuf>,
    },
    /// A language server on standard input and output (diagnostics, hover, go to definition, completion)
    Lsp,
    /// Interactive control of a robot: type statements and see results line by line
    Repl {
        #[command(flatten)]
        common: CommonArgs,
        /// Arguments the session's `args()` returns
        #[arg(last = true, value_name = "ARGS")]
        args: Vec<String>,
    },
    /// Debug a program in the terminal: breakpoints, stepping, variables, the robot
    Debug {
        /// The .rsx program
        file: PathBuf,
        #[command(flatten)]
        common: CommonArgs,
        /// Arguments for the program, after `--` (read with `args()`)
        #[arg(last = true, value_name = "ARGS")]
        args: Vec<String>,
    },
    /// The Debug Adapter Protocol on stdin and stdout, for editors (VS Code launches it)
    Dap,
    /// Run the message hub robots connect to
    Hub {
        /// Address to listen on (a non-loopback address needs --token)
        #[arg(long, default_value = "127.0.0.1:7070", value_name = "ADDR")]
        listen: String,
        /// Every robot must present this token (at least 16 characters beyond loopback); default: $RSX_HUB_TOKEN
        #[arg(long, value_name = "SECRET")]
        token: Option<String>,
        /// Read the token from the first line of FILE (kept off the command line)
        #[arg(long, value_name = "FILE", conflicts_with = "token")]
        token_file: Option<PathBuf>,
        /// Robots with secrets of their own: lines `NAME:SECRET` (expected, as with --robots)
        #[arg(long, value_name = "FILE")]
        credentials: Option<PathBuf>,
        /// Registered robots at most
        #[arg(long, value_name = "N", default_value_t = crate::net::hub::DEFAULT_MAX_ROBOTS)]
        max_robots: usize,
        /// Also log every message routed
        #[arg(long)]
        log_messages: bool,
        /// The robots to expect (A1,A2,A3): a message to one not connected waits for it; NAME:SECRET binds a name to its own secret
        #[arg(long, value_name = "NAMES", value_delimiter = ',')]
        robots: Vec<String>,
        /// How long a message waits for an expected robot, in ms
        #[arg(long, value_name = "MS", default_value_t = 30000)]
        hold: u64,
    },
    /// Start the hub and several robots (each with its own program, pod and world) and interleave their logs
    Scenario {
        /// The scenario file (TOML)
        file: PathBuf,
        /// One shared virtual clock: identical output on every run, no waiting
        #[arg(long)]
        virtual_time: bool,
        /// Log every robot command too
        #[arg(long)]
        trace: bool,
        /// Base seed (each robot gets seed + its index)
        #[arg(long)]
        seed: Option<u64>,
        /// Draw the run as a timeline (SVG)
        #[arg(long, value_name = "FILE.svg")]
        timeline: Option<PathBuf>,
        // (The help says whether this rsx was built with MQTT.)
        #[arg(long, value_name = "URL", help = crate::net::url::BROKER_HELP)]
        hub: Option<String>,
        #[command(flatten)]
        view: ViewFlags,
    },
    /// Run a virtual Robix Nexus (Usbor 1.1.0 protocol) backed by simulated pods
    Nexus {
        /// Address to listen on (loopback unless you say otherwise)
        #[arg(long, default_value = "127.0.0.1:4575", value_name = "ADDR")]
        listen: String,
        /// Pod configuration file (TOML) for every pod; default: the Robix Classic pod
        #[arg(long, value_name = "FILE")]
        pod: Option<PathBuf>,
        /// Number of pods on the simulated Usbor
        #[arg(long, default_value_t = 4, value_parser = clap::value_parser!(u8).range(1..=16))]
        pods: u8,
        /// Serial number (name) of the simulated Usbor
        #[arg(long, default_value = "SIM00000001")]
        serial: String,
        /// Print every message in and out (stderr)
        #[arg(long)]
        log: bool,
        /// Report a finished motion's positions MS after podCmdFinish, as a real Nexus does
        #[arg(long, value_name = "MS")]
        late_heartbeat: Option<u64>,
        /// List the Usbor only MS after the port opens, as a real Nexus does
        #[arg(long, value_name = "MS", default_value_t = 0)]
        usbor_delay: u64,
    },
    /// Format programs in the canonical layout: in place, or standard input to standard output
    Fmt {
        /// Rewrite nothing: list the files that would change (exit 1 if any)
        #[arg(long)]
        check: bool,
        /// Read standard input as plain Rascal (left as it is), as .rbx files are
        #[arg(long)]
        rascal: bool,
        /// The programs (none, or `-`: standard input to standard output)
        files: Vec<PathBuf>,
    },
    /// Run golden-file tests: every NAME.rsx against NAME.stdout/.stderr/.rbx/.trace/.exit
    Test {
        /// Test files or directories (default: tests/golden)
        paths: Vec<PathBuf>,
        /// Write the expectation files from what the programs produce
        #[arg(long)]
        bless: bool,
    },
}
