//! `--record FILE.mcap` and `--live HOST:PORT` (docs/viewer.md): opening
//! the recording and the live server before anything runs (a file that
//! cannot be written or an address that cannot be bound is a usage
//! error), the observer each robot reports to, and putting it around a
//! run's robot, output and trace. A run with neither flag has no observer
//! and nothing is wrapped.
//!
//! Built without the `viewer` cargo feature, the flags are refused.

use std::io::Write;
use std::path::PathBuf;
use std::sync::Arc;

use super::options::RunOptions;
use crate::diag::Diagnostic;
use crate::robot::observe::{Level, LogLine, ObservedRobot, Shared, Watch};
use crate::robot::Robot;
use crate::source::SourceMap;

/// What the command line asked to show.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ViewArgs {
    pub record: Option<PathBuf>,
    pub live: Option<String>,
}

impl ViewArgs {
    pub fn any(&self) -> bool {
        self.record.is_some() || self.live.is_some()
    }
}

/// The open recording and live server of one command.
#[derive(Clone)]
pub struct View {
    #[cfg(feature = "viewer")]
    viewer: Arc<crate::viewer::Viewer>,
}

impl std::fmt::Debug for View {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("View(..)")
    }
}

/// The warning for a live view other machines can reach.
pub fn exposed_warning(addr: &std::net::SocketAddr) -> String {
    format!(
        "warning: the live view on {addr} is reachable from other machines: the Foxglove WebSocket protocol is plain text without authentication (anyone there can watch the run); serve it on 127.0.0.1 unless you mean to"
    )
}

impl View {
    /// Opens what `args` asks for (`None` when it asks for nothing). The
    /// error is a usage error's message. On success with `--live`, says on
    /// stderr where the server listens (and warns when it is reachable
    /// from other machines).
    pub fn open(args: &ViewArgs) -> Result<Option<View>, String> {
        if !args.any() {
            return Ok(None);
        }
        #[cfg(feature = "viewer")]
        {
            let live = match &args.live {
                Some(l) => Some(crate::net::hub::parse_listen(l).map_err(|e| format!("--live: {e}"))?),
                None => None,
            };
            let dest = crate::viewer::Destinations {
                record: args.record.clone(),
                live,
            };
            let viewer = crate::viewer::Viewer::open(&dest)?;
            if let Some(addr) = viewer.live {
                if !crate::net::hub::is_loopback(&addr) {
                    eprintln!("{}", exposed_warning(&addr));
                }
                eprintln!("live: Foxglove WebSocket server on ws://{addr}");
            }
            Ok(Some(View { viewer }))
        }
        #[cfg(not(feature = "viewer"))]
        {
            Err(
                "--record and --live need the viewer, and this rsx was built without it (cargo feature `viewer`)"
                    .to_string(),
            )
        }
    }

    /// The observer of one robot (`name`: a robot of a scenario).
    pub fn robot(&self, name: Option<&str>) -> Watch {
        #[cfg(feature = "viewer")]
        {
            Watch(self.viewer.robot(name))
        }
        #[cfg(not(feature = "viewer"))]
        {
            let _ = name;
            Watch(Arc::new(Nothing))
        }
    }

    /// Finishes the recording and stops the live server.
    pub fn close(&self) -> Result<(), String> {
        #[cfg(feature = "viewer")]
        {
            self.viewer.close()
        }
        #[cfg(not(feature = "viewer"))]
        {
            Ok(())
        }
    }

    /// Closes the view after a command that ended with `code`: a recording
    /// that cannot be finished turns a success into an error.
    pub fn finish(&self, code: i32) -> i32 {
        match self.close() {
            Ok(()) => code,
            Err(e) => {
                eprintln!("error: {e}");
                if code == super::exit::EXIT_OK {
                    super::exit::EXIT_ERROR
                } else {
                    code
                }
            }
        }
    }
}

/// An observer that shows nothing (a build without the viewer never
/// makes a [`View`], so never one of these either).
#[cfg(not(feature = "viewer"))]
struct Nothing;

#[cfg(not(feature = "viewer"))]
impl crate::robot::observe::Observer for Nothing {}

/// The run's observer, if it has one.
pub fn observer(opts: &RunOptions) -> Option<Shared> {
    opts.observer.as_ref().map(|w| w.0.clone())
}

/// `robot`, observed when the run has an observer.
pub fn observed_robot(robot: Box<dyn Robot>, opts: &RunOptions) -> Box<dyn Robot> {
    match observer(opts) {
        Some(obs) => Box::new(ObservedRobot::new(robot, obs)),
        None => robot,
    }
}

/// A writer whose lines the run's observer sees at `level`.
pub fn observed_lines(w: Box<dyn Write>, opts: &RunOptions, level: Level) -> Box<dyn Write> {
    match observer(opts) {
        Some(obs) => Box::new(crate::sink::ObservedLines::new(w, obs, level)),
        None => w,
    }
}

/// Shows diagnostics to the observer (at error level, with their file
/// and line).
pub fn observe_diagnostics(obs: Option<&Shared>, sources: &SourceMap, diags: &[Diagnostic]) {
    let Some(obs) = obs else { return };
    for d in diags {
        let text = match &d.hint {
            Some(h) => format!("{}\nhint: {h}", d.message),
            None => d.message.clone(),
        };
        let (file, line) = match d.span {
            Some(s) => (Some(sources.name(s.file)), sources.line_col(s.file, s.start).0),
            None => (None, 0),
        };
        obs.log(&LogLine {
            level: Level::Error,
            text: &text,
            file,
            line: u32::try_from(line).unwrap_or(0),
        });
    }
}

/// Shows the line a stopped program ends with (`halted: …`,
/// `interrupted`) to the observer.
pub fn observe_stop(obs: Option<&Shared>, line: &str) {
    if let Some(obs) = obs {
        obs.log(&LogLine {
            level: Level::Warning,
            text: line,
            file: None,
            line: 0,
        });
    }
}
