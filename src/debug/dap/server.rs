//! The adapter's requests, answered on the program's thread: before the
//! program runs (`initialize`, `launch`, the configuration), while it is
//! stopped (the stack, scopes, variables, evaluate, stepping), while it
//! runs (breakpoints changed, a pause, the end: the reader raises the
//! attention flag so the VM hands them over at its next instruction), and
//! after it has ended (`exited`, `terminated`, then `disconnect`).

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::mpsc::{Receiver, TryRecvError};
use std::sync::Arc;

use serde_json::{json, Value as Json};

use crate::driver::options::RunOptions;
use crate::driver::program::Program;
use crate::driver::target::TargetSpec;
use crate::sink::Sinks;
use crate::sync::Interrupt;

use super::protocol::{
    capabilities, event, put, respond, EvaluateArgs, ExceptionArgs, FrameArgs, LaunchArgs, Output, Request,
    SetBreakpointsArgs, SetVariableArgs, SharedWire, StackArgs, VariablesArgs,
};
use crate::debug::breakpoints::Wanted;
use crate::debug::engine::{Attend, Exceptions, Frontend, Resume, Session, Why};
use crate::debug::inspect::{Scope, Stop, Var};
use crate::debug::launch::{self, Prepared};

/// The only thread a program has.
const THREAD: i64 = 1;

/// The adapter on the program's thread.
pub struct Dap {
    pub wire: SharedWire,
    pub rx: Receiver<Option<Request>>,
    /// Raised by the reader with every request.
    attention: Arc<AtomicBool>,
    /// `launch` said `noDebug`: breakpoints are not set.
    no_debug: bool,
    /// The editor said to end (or went away).
    ending: bool,
}

/// Serves one debugging session; the adapter's exit code.
pub fn serve(
    wire: SharedWire,
    rx: Receiver<Option<Request>>,
    attention: Arc<AtomicBool>,
    interrupt: Interrupt,
) -> i32 {
    let mut dap = Dap {
        wire,
        rx,
        attention,
        no_debug: false,
        ending: false,
    };
    let Some(mut prepared) = dap.until_launched(&interrupt) else {
        return 0;
    };
    if !dap.configure(&mut prepared.session) {
        return 0;
    }
    let mut sinks = dap.sinks();
    let (code, front) = launch::run(prepared, dap, &mut sinks);
    drop(sinks);
    let Some(mut dap) = front else {
        return 0;
    };
    event(&dap.wire, "exited", json!({ "exitCode": code }));
    event(&dap.wire, "terminated", Json::Null);
    dap.after_end();
    0
}

impl Dap {
    fn sinks(&self) -> Sinks {
        Sinks {
            out: Box::new(Output::new(self.wire.clone(), "stdout")),
            err: Box::new(Output::new(self.wire.clone(), "stderr")),
            emit: Box::new(Output::new(self.wire.clone(), "stdout")),
            trace: Box::new(Output::new(self.wire.clone(), "stderr")),
            color: false,
            closed: Default::default(),
        }
    }

    fn next(&mut self) -> Option<Request> {
        match self.rx.recv() {
            Ok(Some(r)) => Some(r),
            _ => {
                self.ending = true;
                None
            }
        }
    }

    /// `initialize` and `launch`; the program loaded, or `None` when the
    /// session ended first (or the program cannot run: said in the
    /// response and a `terminated` event).
    fn until_launched(&mut self, interrupt: &Interrupt) -> Option<Prepared> {
        loop {
            let req = self.next()?;
            match req.command.as_str() {
                "initialize" => respond(&self.wire, &req, Ok(capabilities())),
                "launch" => {
                    let args: LaunchArgs = match req.args() {
                        Ok(a) => a,
                        Err(m) => {
                            respond(&self.wire, &req, Err(m));
                            continue;
                        }
                    };
                    match self.launch(&args, interrupt) {
                        Ok(mut p) => {
                            p.session.attention = self.attention.clone();
                            if args.stop_on_entry && !args.no_debug {
                                p.session.stop_on_entry();
                            }
                            self.no_debug = args.no_debug;
                            respond(&self.wire, &req, Ok(Json::Null));
                            event(&self.wire, "initialized", Json::Null);
                            return Some(p);
                        }
                        Err(m) => {
                            respond(&self.wire, &req, Err(m));
                            event(&self.wire, "terminated", Json::Null);
                        }
                    }
                }
                "disconnect" | "terminate" => {
                    respond(&self.wire, &req, Ok(Json::Null));
                    return None;
                }
                "attach" => respond(
                    &self.wire,
                    &req,
                    Err("rsx's adapter launches programs: `attach` is not supported".to_string()),
                ),
                "threads" => respond(&self.wire, &req, Ok(json!({ "threads": [] }))),
                other => respond(&self.wire, &req, Err(format!("`{other}` before `launch`"))),
            }
        }
    }

    /// Loads the program `launch` names, with its run flags.
    fn launch(&mut self, a: &LaunchArgs, interrupt: &Interrupt) -> Result<Prepared, String> {
        let cwd = a.cwd.as_ref().map(PathBuf::from);
        let within = |p: &str| -> PathBuf {
            match &cwd {
                Some(c) if Path::new(p).is_relative() => c.join(p),
                _ => PathBuf::from(p),
            }
        };
        let program = a
            .program
            .as_deref()
            .ok_or_else(|| "`launch` needs `program`: the .rsx file to debug".to_string())?;
        let program = Program::load(&within(program))?;
        let target = match a.target.as_deref() {
            Some(t) => TargetSpec::parse(t)?,
            None => TargetSpec::Sim,
        };
        if let TargetSpec::Nexus(url) = &target {
            crate::driver::target::nexus::check_url(url)?;
        }
        let opts = RunOptions {
            target,
            seed: a.seed.unwrap_or(0),
            virtual_time: a.virtual_time,
            trace: a.trace,
            pod: a.pod.as_deref().map(within),
            world: a.world.as_deref().map(within),
            robot: a.robot.clone(),
            hub: a.hub.clone(),
            token: a.token.clone(),
            max_steps: a.max_steps,
            max_depth: a.max_depth,
            timeout_ms: a.timeout,
            interrupt: Some(interrupt.clone()),
            args: a.args.clone(),
            workdir: cwd.clone(),
            ..RunOptions::default()
        };
        if let Some(p) = &opts.pod {
            crate::robot::config::load_pod(p)?;
        }
        if let Some(w) = &opts.world {
            crate::robot::world::load_world(w)?;
        }
        let buf = crate::sink::SharedBuf::new();
        let mut sinks = self.sinks();
        sinks.err = Box::new(buf.clone());
        match launch::prepare(&program, &opts, &mut sinks) {
            Ok(p) => Ok(p),
            Err(_) => {
                let text = buf.contents();
                event(
                    &self.wire,
                    "output",
                    json!({ "category": "stderr", "output": text }),
                );
                Err(format!("{} cannot run:\n{}", program.name, text.trim_end()))
            }
        }
    }

    /// The configuration requests, up to `configurationDone`; false when
    /// the session ended first.
    fn configure(&mut self, session: &mut Session) -> bool {
        loop {
            let Some(req) = self.next() else {
                return false;
            };
            match req.command.as_str() {
                "configurationDone" => {
                    respond(&self.wire, &req, Ok(Json::Null));
                    return true;
                }
                "disconnect" | "terminate" => {
                    respond(&self.wire, &req, Ok(Json::Null));
                    return false;
                }
                _ => {
                    if !self.anytime(session, &req) {
                        respond(
                            &self.wire,
                            &req,
                            Err(format!("`{}` before the program runs", req.command)),
                        );
                    }
                }
            }
        }
    }

    /// The requests answered whatever the program is doing; false for
    /// another.
    fn anytime(&mut self, session: &mut Session, req: &Request) -> bool {
        match req.command.as_str() {
            "setBreakpoints" => {
                let r = req.args().map(|a| self.set_breakpoints(session, &a));
                respond(&self.wire, req, r);
            }
            "setExceptionBreakpoints" => {
                let r = req.args().map(|a: ExceptionArgs| {
                    session.exceptions = Exceptions {
                        uncaught: a.filters.iter().any(|f| f == "uncaught"),
                        raised: a.filters.iter().any(|f| f == "raised"),
                    };
                    json!({})
                });
                respond(&self.wire, req, r);
            }
            "threads" => respond(
                &self.wire,
                req,
                Ok(json!({ "threads": [{ "id": THREAD, "name": "main" }] })),
            ),
            "initialize" => respond(&self.wire, req, Ok(capabilities())),
            "configurationDone" => respond(&self.wire, req, Ok(Json::Null)),
            _ => return false,
        }
        true
    }

    fn set_breakpoints(&mut self, session: &mut Session, a: &SetBreakpointsArgs) -> Json {
        let path = a
            .source
            .path
            .clone()
            .or_else(|| a.source.name.clone())
            .unwrap_or_default();
        let wanted: Vec<Wanted> = match (&a.breakpoints, &a.lines) {
            (Some(bs), _) => bs
                .iter()
                .map(|b| Wanted {
                    line: b.line,
                    condition: b.condition.clone(),
                    hits: b.hit_condition.clone(),
                })
                .collect(),
            (None, Some(lines)) => lines
                .iter()
                .map(|&line| Wanted {
                    line,
                    ..Wanted::default()
                })
                .collect(),
            (None, None) => Vec::new(),
        };
        let Some(file) = session.file_of(&path).filter(|_| !self.no_debug) else {
            let why = if self.no_debug {
                "the program runs without debugging".to_string()
            } else {
                format!("{path} is not part of the program")
            };
            let all: Vec<Json> = wanted
                .iter()
                .map(|w| json!({ "verified": false, "line": w.line, "message": why }))
                .collect();
            return json!({ "breakpoints": all });
        };
        let results = session.breakpoints.set_file(file, &wanted, &session.code_lines);
        let all: Vec<Json> = results
            .into_iter()
            .zip(&wanted)
            .map(|(r, w)| match r {
                Ok(b) => {
                    let mut j =
                        json!({ "id": b.id, "verified": b.line.is_some(), "line": b.line.unwrap_or(w.line) });
                    if let Some(m) = b.message() {
                        put(&mut j, "message", json!(m));
                    }
                    j
                }
                Err(m) => json!({ "verified": false, "line": w.line, "message": m }),
            })
            .collect();
        json!({ "breakpoints": all })
    }

    /// After the program has ended: nothing to look at, until the editor
    /// disconnects.
    fn after_end(&mut self) {
        if self.ending {
            return;
        }
        while let Some(req) = self.next() {
            match req.command.as_str() {
                "disconnect" | "terminate" => {
                    respond(&self.wire, &req, Ok(Json::Null));
                    return;
                }
                "threads" => respond(&self.wire, &req, Ok(json!({ "threads": [] }))),
                other => respond(&self.wire, &req, Err(format!("`{other}`: the program has ended"))),
            }
        }
    }
}

fn var_json(v: &Var) -> Json {
    json!({
        "name": v.name,
        "value": v.value,
        "type": v.type_name,
        "variablesReference": v.reference,
    })
}

/// A frame id as the editor gets it (the frame's index + 1: never 0).
fn frame_index(stop: &Stop<'_, '_>, id: Option<i64>) -> usize {
    match id {
        Some(id) if id > 0 => (id - 1) as usize,
        _ => stop.top(),
    }
}

impl Dap {
    /// One request while the program is stopped; `Some` when it resumes.
    fn stopped_request(&mut self, stop: &mut Stop<'_, '_>, req: &Request) -> Option<Resume> {
        let w = self.wire.clone();
        let resume = |r: Resume| {
            respond(&w, req, Ok(json!({ "allThreadsContinued": true })));
            Some(r)
        };
        match req.command.as_str() {
            "continue" => return resume(Resume::Continue),
            "next" => return resume(Resume::Next),
            "stepIn" => return resume(Resume::StepIn),
            "stepOut" => return resume(Resume::StepOut),
            "disconnect" | "terminate" => {
                respond(&self.wire, req, Ok(Json::Null));
                if req.command == "disconnect" {
                    self.ending = true;
                }
                return Some(Resume::Kill);
            }
            "pause" => respond(&self.wire, req, Ok(Json::Null)),
            "stackTrace" => {
                let a: StackArgs = req.args().unwrap_or_default();
                let frames = stop.frames();
                let total = frames.len();
                let start = a.start_frame.unwrap_or(0);
                let levels = a.levels.filter(|&l| l > 0).unwrap_or(total);
                let shown: Vec<Json> = frames
                    .iter()
                    .skip(start)
                    .take(levels)
                    .map(|f| {
                        let short = Path::new(&f.file_name)
                            .file_name()
                            .map(|n| n.to_string_lossy().into_owned())
                            .unwrap_or_else(|| f.file_name.clone());
                        json!({
                            "id": f.index as i64 + 1,
                            "name": f.name,
                            "source": { "name": short, "path": f.path },
                            "line": f.line,
                            "column": f.column,
                        })
                    })
                    .collect();
                respond(
                    &self.wire,
                    req,
                    Ok(json!({ "stackFrames": shown, "totalFrames": total })),
                );
            }
            "scopes" => {
                let a: FrameArgs = req.args().unwrap_or_default();
                let index = frame_index(stop, a.frame_id);
                let scopes: Vec<Json> = stop
                    .scopes(index)
                    .into_iter()
                    .map(|(scope, h)| {
                        let mut s =
                            json!({ "name": scope.name(), "variablesReference": h, "expensive": false });
                        if scope == Scope::Locals {
                            put(&mut s, "presentationHint", json!("locals"));
                        }
                        s
                    })
                    .collect();
                respond(&self.wire, req, Ok(json!({ "scopes": scopes })));
            }
            "variables" => {
                let r = req.args().and_then(|a: VariablesArgs| {
                    stop.variables(a.variables_reference)
                        .map(|vs| json!({ "variables": vs.iter().map(var_json).collect::<Vec<_>>() }))
                        .ok_or_else(|| "no such variables: the program went on".to_string())
                });
                respond(&self.wire, req, r);
            }
            "evaluate" => {
                let r = req.args().and_then(|a: EvaluateArgs| {
                    let index = frame_index(stop, a.frame_id);
                    let text = a.expression.trim();
                    let value = match text.strip_prefix("set ") {
                        Some(rest) if a.context.as_deref() != Some("hover") => {
                            crate::debug::eval::set(stop, index, rest)
                        }
                        _ => stop.evaluate(index, text),
                    }?;
                    let v = stop.var(String::new(), &value);
                    Ok(json!({ "result": v.value, "type": v.type_name, "variablesReference": v.reference }))
                });
                respond(&self.wire, req, r);
            }
            "setVariable" => {
                let r = req.args().and_then(|a: SetVariableArgs| {
                    let v = stop.set_variable(a.variables_reference, &a.name, &a.value)?;
                    Ok(json!({ "value": v.value, "type": v.type_name, "variablesReference": v.reference }))
                });
                respond(&self.wire, req, r);
            }
            "exceptionInfo" => {
                let r = match &stop.why {
                    Why::Exception { message, uncaught } => Ok(json!({
                        "exceptionId": "error",
                        "description": message,
                        "breakMode": if *uncaught { "unhandled" } else { "always" },
                    })),
                    _ => Err("the program did not stop at an error".to_string()),
                };
                respond(&self.wire, req, r);
            }
            _ => {
                if !self.anytime(stop.session, req) {
                    respond(
                        &self.wire,
                        req,
                        Err(format!("`{}` is not supported", req.command)),
                    );
                }
            }
        }
        None
    }
}

impl Frontend for Dap {
    fn stopped(&mut self, stop: &mut Stop<'_, '_>) -> Resume {
        if self.ending {
            return Resume::Kill;
        }
        let _ = stop.paused.host().out.flush();
        let mut body = json!({
            "reason": stop.why.reason(),
            "threadId": THREAD,
            "allThreadsStopped": true,
        });
        match &stop.why {
            Why::Breakpoint(ids) => put(&mut body, "hitBreakpointIds", json!(ids)),
            Why::Exception { message, .. } => {
                put(&mut body, "description", json!("error"));
                put(&mut body, "text", json!(message));
            }
            _ => {}
        }
        if stop.session.real_arm {
            let note = "the arm finished its last command: a stopped program never stops it mid-move\n";
            event(
                &self.wire,
                "output",
                json!({ "category": "console", "output": note }),
            );
        }
        event(&self.wire, "stopped", body);
        loop {
            let Some(req) = self.next() else {
                return Resume::Kill;
            };
            if let Some(r) = self.stopped_request(stop, &req) {
                return r;
            }
        }
    }

    fn attend(&mut self, session: &mut Session) -> Attend {
        let mut what = Attend::Go;
        loop {
            let req = match self.rx.try_recv() {
                Ok(Some(r)) => r,
                Ok(None) | Err(TryRecvError::Disconnected) => {
                    self.ending = true;
                    return Attend::Kill;
                }
                Err(TryRecvError::Empty) => return what,
            };
            match req.command.as_str() {
                "pause" => {
                    respond(&self.wire, &req, Ok(Json::Null));
                    what = Attend::Pause;
                }
                "disconnect" | "terminate" => {
                    respond(&self.wire, &req, Ok(Json::Null));
                    if req.command == "disconnect" {
                        self.ending = true;
                    }
                    return Attend::Kill;
                }
                _ => {
                    if !self.anytime(session, &req) {
                        respond(
                            &self.wire,
                            &req,
                            Err(format!("`{}` while the program runs", req.command)),
                        );
                    }
                }
            }
        }
    }
}

/// Whether a request ends the program at once, wherever it is waiting
/// (a robot command, a message): the reader raises the interrupt for it.
pub fn interrupts(req: &Request) -> bool {
    matches!(req.command.as_str(), "disconnect" | "terminate")
}
