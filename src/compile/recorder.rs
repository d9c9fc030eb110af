//! The robot target `rsx compile` runs a program on: it validates every
//! command on a simulated pod (so out-of-range motion is caught at compile
//! time) and records the plain Rascal lines, keeping plain macros as
//! `macro … end` definitions and refusing reads of sensors or the clock.

use std::cell::RefCell;
use std::collections::HashSet;
use std::rc::Rc;

use crate::robot::pod::Pod;
use crate::robot::sim::SimRobot;
use crate::robot::{Command, MacroAction, MacroCall, Robot, RobotError};
use crate::source::Span;

/// One line of the compiled script, with the statement it came from.
#[derive(Clone, Debug, PartialEq)]
pub enum Line {
    Cmd(Command, Span),
    /// A call of a plain macro: name as written in the program, count.
    Call(String, i64, Span),
}

/// A recorded plain macro.
#[derive(Clone, Debug)]
pub struct MacroDef {
    pub name: String,
    pub origin: Span,
    pub body: Vec<Line>,
}

/// Where commands go right now.
enum Frame {
    /// Recording the body of this macro (its first run).
    Def(usize),
    /// Running a macro that is already recorded (or a later repetition).
    Quiet,
}

/// What a run recorded; shared with whoever started the run.
#[derive(Default)]
pub struct Recording {
    pub top: Vec<Line>,
    pub defs: Vec<MacroDef>,
    defined: HashSet<String>,
    stack: Vec<(String, Frame)>,
    /// The plain macros called to repeat forever that are running now.
    forever: Vec<String>,
    /// Why a macro call cannot be compiled (reported after its first run).
    refused: Option<String>,
}

pub struct Recorder {
    sim: SimRobot,
    rec: Rc<RefCell<Recording>>,
}

impl Recorder {
    pub fn new(sim: SimRobot, rec: Rc<RefCell<Recording>>) -> Recorder {
        Recorder { sim, rec }
    }

    fn record(&mut self, line: Line) {
        self.rec.borrow_mut().record(line)
    }
}

impl Recording {
    fn record(&mut self, line: Line) {
        match self.stack.last() {
            None => self.top.push(line),
            Some((_, Frame::Def(i))) => {
                if let Some(def) = self.defs.get_mut(*i) {
                    def.body.push(line);
                }
            }
            Some((_, Frame::Quiet)) => {}
        }
    }
}

const SENSOR_REFUSAL: &str =
    "`rsx compile` cannot compile a program that reads a sensor: plain Rascal cannot act on a reading";
const CLOCK_REFUSAL: &str =
    "`rsx compile` cannot compile a program that reads the robot clock: plain Rascal has no clock";

impl Robot for Recorder {
    fn exec(&mut self, cmd: &Command) -> crate::stop::Timed<RobotError> {
        self.exec_at(cmd, Span::default())
    }

    fn exec_at(&mut self, cmd: &Command, origin: Span) -> crate::stop::Timed<RobotError> {
        let ran = self.sim.exec(cmd)?;
        self.record(Line::Cmd(cmd.clone(), origin));
        Ok(ran)
    }

    fn pos(&mut self, servo: i64) -> Result<i64, crate::stop::Stop> {
        self.sim.pos(servo)
    }

    fn prop(&mut self, servo: i64, name: &str) -> Result<i64, crate::stop::Stop> {
        self.sim.prop(servo, name)
    }

    fn sensor(&mut self, _n: i64) -> Result<i64, crate::stop::Stop> {
        Err(crate::stop::Stop::Refused(SENSOR_REFUSAL.to_string()))
    }

    fn now_ms(&self) -> i64 {
        self.sim.now_ms()
    }

    fn read_clock(&mut self) -> Result<i64, crate::stop::Stop> {
        Err(crate::stop::Stop::Refused(CLOCK_REFUSAL.to_string()))
    }

    /// `synchronize(ms)` waits on the robot clock: refused like `time()`.
    fn sleep_ms(&mut self, ms: i64) -> crate::stop::Timed {
        Err(crate::stop::Stop::Refused(format!(
            "`rsx compile` cannot compile synchronize({ms}): it waits on the robot clock (use `wait` for a pause)"
        )))
    }

    fn stop(&mut self) {
        self.sim.stop()
    }

    fn messaging_allowed(&self) -> Result<(), crate::stop::Stop> {
        Err(crate::stop::Stop::Refused(
            "`rsx compile` cannot compile a program that talks to other robots: plain Rascal has no messages"
                .into(),
        ))
    }

    fn label(&self) -> String {
        self.sim.label()
    }

    fn macro_start(&mut self, call: MacroCall<'_>) -> MacroAction {
        self.rec.borrow_mut().macro_start(call)
    }

    fn macro_step(&mut self, name: &str) -> Result<(), RobotError> {
        let mut rec = self.rec.borrow_mut();
        if let Some(why) = rec.refused.take() {
            return Err(RobotError::whole(why));
        }
        rec.macro_step(name);
        if rec.forever.last().is_some_and(|n| n == name) {
            // Its first run is recorded: the later ones are checked here.
            validate_forever(&self.sim.pod, &rec.defs, name).map_err(RobotError::whole)?;
        }
        drop(rec);
        self.sim.macro_step(name)
    }

    fn macro_end(&mut self, name: &str) {
        let mut rec = self.rec.borrow_mut();
        if rec.forever.last().is_some_and(|n| n == name) {
            rec.forever.pop();
        }
        rec.macro_end(name);
        drop(rec);
        self.sim.macro_end(name)
    }

    fn pod(&self) -> Option<&Pod> {
        self.sim.pod()
    }

    fn world(&self) -> Option<&crate::robot::world::World> {
        self.sim.world()
    }

    fn pose(&self) -> Option<crate::robot::world::Pose> {
        self.sim.pose()
    }
}

impl Recording {
    fn macro_start(&mut self, call: MacroCall<'_>) -> MacroAction {
        let MacroCall {
            name,
            plain,
            count,
            origin,
            defined,
        } = call;
        let quiet = matches!(self.stack.last(), Some((_, Frame::Quiet)));
        if count <= 0 && !plain {
            // It would have to be unrolled forever.
            self.refused = Some(format!(
                "`rsx compile` cannot compile `{name} {count}`: it repeats `{name}` forever, and `{name}` is not plain Rascal (it computes), so it cannot stay a macro"
            ));
            return MacroAction::Once;
        }
        if count <= 0 {
            self.forever.push(name.to_string());
        }
        if !plain {
            // Inlined: its commands land where the call is.
            if quiet {
                self.stack.push((name.to_string(), Frame::Quiet));
            }
            return MacroAction::Run;
        }
        if !quiet {
            self.record(Line::Call(name.to_string(), count, origin));
        }
        let frame = if !quiet && self.defined.insert(name.to_string()) {
            self.defs.push(MacroDef {
                name: name.to_string(),
                origin: defined,
                body: Vec::new(),
            });
            Frame::Def(self.defs.len() - 1)
        } else {
            Frame::Quiet
        };
        self.stack.push((name.to_string(), frame));
        // A macro repeated forever is recorded from one run.
        if count <= 0 {
            MacroAction::Once
        } else {
            MacroAction::Run
        }
    }

    fn macro_step(&mut self, name: &str) {
        if let Some((n, frame)) = self.stack.last_mut() {
            if n == name && matches!(frame, Frame::Def(_)) {
                *frame = Frame::Quiet;
            }
        }
    }

    fn macro_end(&mut self, name: &str) {
        if self.stack.last().is_some_and(|(n, _)| n == name) {
            self.stack.pop();
        }
    }
}

/// Most commands [`validate_forever`] replays for one call.
const MAX_REPLAY: usize = 1_000_000;

/// Checks that the plain macro `name`, called to repeat forever, can: its
/// recorded body runs again and again on a copy of `pod` (the state after
/// its first run) until the pod is in a state it was in after an earlier
/// run — from there every run repeats one already checked — or a run fails.
fn validate_forever(pod: &Pod, defs: &[MacroDef], name: &str) -> Result<(), String> {
    let mut pod = pod.clone();
    let state = |p: &Pod| format!("{:?} {:?}", p.servos, p.digouts);
    let mut seen = HashSet::new();
    seen.insert(state(&pod));
    let mut budget = MAX_REPLAY;
    for run in 2.. {
        match replay(&mut pod, defs, name, &mut budget) {
            Ok(Replay::Done) => {}
            // A forever repeat inside (checked on its own) never returns.
            Ok(Replay::Forever) => return Ok(()),
            Err(e) if budget == 0 => {
                return Err(format!(
                    "`rsx compile` cannot check that `{name} 0` can repeat forever: {e}"
                ))
            }
            Err(e) => {
                return Err(format!(
                    "`{name} 0` repeats `{name}` forever, but its run {run} would fail: {e}"
                ))
            }
        }
        if !seen.insert(state(&pod)) {
            return Ok(());
        }
    }
    Ok(())
}

enum Replay {
    Done,
    /// Reached a call that repeats forever.
    Forever,
}

fn replay(pod: &mut Pod, defs: &[MacroDef], name: &str, budget: &mut usize) -> Result<Replay, String> {
    let Some(def) = defs.iter().find(|d| d.name == name) else {
        return Ok(Replay::Done);
    };
    for line in &def.body {
        match line {
            Line::Cmd(cmd, _) => {
                *budget = budget.checked_sub(1).ok_or(format!(
                    "it runs more than {MAX_REPLAY} commands without repeating a state"
                ))?;
                pod.apply(cmd).map_err(|e| e.to_string())?;
            }
            Line::Call(_, count, _) if *count <= 0 => return Ok(Replay::Forever),
            Line::Call(inner, count, _) => {
                for _ in 0..*count {
                    *budget = budget.checked_sub(1).ok_or(format!(
                        "it runs more than {MAX_REPLAY} commands without repeating a state"
                    ))?;
                    if let Replay::Forever = replay(pod, defs, inner, budget)? {
                        return Ok(Replay::Forever);
                    }
                }
            }
        }
    }
    Ok(Replay::Done)
}
