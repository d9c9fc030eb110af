//! Motion statements: the evaluated arguments in registers become a typed
//! robot command, which runs on the host's robot; a refusal points back at
//! the argument it is about.

use std::task::Poll;

use crate::ast::{Statement, SwitchCmd};
use crate::host::Host;
use crate::robot::command::{ArgRef, Command, Group, Level, Servos, Setting, Target};
use crate::robot::RobotError;
use crate::source::Span;
use crate::value::error::{rt_err, RtError, RtResult};
use crate::value::Value;
use crate::vocab::shape::Args;

use super::code::Code;
use super::Machine;

/// Source spans of a command's arguments, per group: the servo items and
/// the value.
type ArgSpans = Vec<(Vec<Span>, Span)>;

/// Motion values are integers: floats round to the nearest (halves away
/// from zero).
pub(crate) fn to_motion_int(v: &Value, what: &str, span: Span) -> RtResult<i64> {
    match v {
        Value::Int(n) => Ok(*n),
        Value::Float(x) if x.is_finite() && x.abs() < 9.0e18 => Ok(x.round() as i64),
        Value::Float(x) => rt_err(crate::value::ops::motion_range_error(what, *x), span),
        other => rt_err(
            format!("{what} must be a number, not {}", other.type_name()),
            span,
        ),
    }
}

/// A command whose robot said `Pending` (its time passes while the program
/// is suspended, see [`crate::stop::Timed`]): what is left to do once the
/// program resumes (the trace line, telling the robot the time passed),
/// with the robot time it started at.
///
/// It is the motion instruction's continuation, not a second way to
/// suspend: the robot's `Pending` alone decides that. The instruction is
/// run again on resume, and it must then finish this command rather than
/// start it anew, so the machine keeps this (as a native keeps its state
/// with `Ctx::keep`) in `Machine::after_robot`.
pub(crate) struct AfterCommand {
    start: i64,
    line: String,
    span: Span,
}

impl Machine {
    /// Runs motion statement `idx` of `code`, its arguments at `base`.
    /// When the robot says its time passes while the program is suspended
    /// it is pending (the program suspends), and finishes the command when
    /// run again after the suspension.
    pub(super) fn robot_op(
        &mut self,
        host: &mut Host,
        code: &Code,
        idx: u16,
        base: usize,
    ) -> Poll<RtResult<()>> {
        if let Some(after) = self.after_robot.take() {
            return Poll::Ready(finish_command(host, after));
        }
        let Some(shape) = code.robots.get(idx as usize) else {
            return Poll::Ready(rt_err("internal error: unknown motion statement", code.span));
        };
        let args = self.stack.get(base..).unwrap_or(&[]);
        let (cmd, spans) = command(&shape.kind, args)?;
        let (start, ran) = start_command(host, &cmd, &spans, shape.span)?;
        let after = AfterCommand {
            start,
            line: cmd.to_string(),
            span: shape.span,
        };
        if ran.is_pending() {
            self.after_robot = Some(after);
            return Poll::Pending;
        }
        Poll::Ready(finish_command(host, after))
    }
}

fn arg(args: &[Value], i: u32) -> &Value {
    const NIL: &Value = &Value::Nil;
    args.get(i as usize).unwrap_or(NIL)
}

/// A servo (or digout: `what`) list.
fn list(l: &Servos<Args>, args: &[Value], what: &str) -> RtResult<(Servos, Vec<Span>)> {
    match l {
        Servos::All(span) => Ok((Servos::All(()), vec![*span])),
        Servos::List(items) => {
            let mut out = Vec::with_capacity(items.len());
            let mut spans = Vec::with_capacity(items.len());
            for a in items.iter() {
                let n = match arg(args, a.index) {
                    Value::Int(n) => *n,
                    other => {
                        return rt_err(
                            format!("a {what} number must be an int, not {}", other.type_name()),
                            a.span,
                        )
                    }
                };
                out.push(n);
                spans.push(a.span);
            }
            Ok((Servos::List(out), spans))
        }
    }
}

fn on_off(v: &Value, what: &str, span: Span) -> RtResult<bool> {
    match v {
        Value::Bool(b) => Ok(*b),
        Value::Int(0) => Ok(false),
        Value::Int(1) => Ok(true),
        other => Err(Box::new(
            RtError::new(format!("{what} needs `on` or `off`, not {}", other.repr()), span)
                .with_hint("Rascal: \"State expected: on, off.\""),
        )),
    }
}

/// The command a motion statement's shape and arguments make, with the
/// spans of its arguments.
fn command(kind: &Statement<Args>, args: &[Value]) -> RtResult<(Command, ArgSpans)> {
    Ok(match kind {
        Statement::Move { jump, groups } => {
            let mut out = Vec::with_capacity(groups.len());
            let mut spans = Vec::with_capacity(groups.len());
            for g in groups.iter() {
                let (servos, servo_spans) = list(&g.servos, args, "servo")?;
                let (target, value_span) = match &g.target {
                    Target::Word(w, span) => (Target::Word(*w, ()), *span),
                    Target::To(a) => (
                        Target::To(to_motion_int(arg(args, a.index), "a position", a.span)?),
                        a.span,
                    ),
                    Target::By(a) => (
                        Target::By(to_motion_int(arg(args, a.index), "a position", a.span)?),
                        a.span,
                    ),
                };
                out.push(Group {
                    servos,
                    target,
                    at: (),
                });
                spans.push((servo_spans, value_span));
            }
            (
                Command::Move {
                    jump: *jump,
                    groups: out,
                },
                spans,
            )
        }
        Statement::Prop { prop, servos, value } => {
            let (servos, servo_spans) = list(servos, args, "servo")?;
            let (value, value_span) = match value {
                Setting::Default(span) => (Setting::Default(()), *span),
                Setting::Value(a) => (
                    Setting::Value(to_motion_int(arg(args, a.index), prop.text(), a.span)?),
                    a.span,
                ),
            };
            (
                Command::Prop {
                    prop: *prop,
                    servos,
                    value,
                },
                vec![(servo_spans, value_span)],
            )
        }
        Statement::Switch { cmd, list: l, value } => {
            let what = if *cmd == SwitchCmd::Digout {
                "digout"
            } else {
                "servo"
            };
            let (l, spans) = list(l, args, what)?;
            let v = arg(args, value.index);
            let value_span = value.span;
            let cmd = match cmd {
                SwitchCmd::Invert => Command::Invert {
                    servos: l,
                    on: on_off(v, "invert", value_span)?,
                },
                SwitchCmd::Digout => Command::Digout {
                    list: l,
                    on: on_off(v, "digout", value_span)?,
                },
                SwitchCmd::Power => {
                    let level = match v {
                        Value::Bool(true) => Level::On,
                        Value::Bool(false) => Level::Off,
                        other => Level::Percent(to_motion_int(other, "power", value_span)?),
                    };
                    Command::Power { servos: l, level }
                }
            };
            (cmd, vec![(spans, value_span)])
        }
        Statement::Wait(a) => {
            let tenths = to_motion_int(arg(args, a.index), "wait", a.span)?;
            (Command::Wait { tenths }, vec![(Vec::new(), a.span)])
        }
        Statement::Restart => (Command::Restart, Vec::new()),
    })
}

/// What is left of a command once its robot time has passed: a halt that
/// came meanwhile, the trace line, and telling the robot that the time
/// passed.
fn finish_command(host: &mut Host, after: AfterCommand) -> RtResult<()> {
    if host.interrupted() {
        return Err(crate::native::stopped_in(host, after.span));
    }
    if let Some(t) = host.trace.as_mut() {
        let line = format!(
            "[{:>7.3}s] {}  {}\n",
            after.start as f64 / 1000.0,
            host.robot.label(),
            after.line
        );
        // A trace that cannot be written must not stop the robot.
        let _ = t.write_all(line.as_bytes());
    }
    // A decorated robot acts on the time that passed (position reports).
    host.robot
        .time_passed()
        .map_err(|e| robot_error(host, e, after.span))
}

/// Starts one command on the robot (it returns when its motion is done,
/// or at once, `Pending`, on a clock that suspends the program); its start
/// time and whether its time has passed. A refusal points back at the
/// argument it is about.
fn start_command(
    host: &mut Host,
    cmd: &Command,
    spans: &[(Vec<Span>, Span)],
    span: Span,
) -> RtResult<(i64, Poll<()>)> {
    if host.interrupted() {
        return Err(crate::native::stopped_in(host, span));
    }
    let start = host.robot.now_ms();
    match host.robot.exec_at(cmd, span) {
        Ok(ran) => Ok((start, ran)),
        Err(RobotError::Interrupted) => Err(crate::native::stopped_in(host, span)),
        Err(RobotError::Refused { message, at, hint }) => {
            let at = match at {
                ArgRef::Whole => span,
                ArgRef::Servo { group, item } => spans
                    .get(group)
                    .and_then(|(s, _)| s.get(item).or(s.first()))
                    .copied()
                    .unwrap_or(span),
                ArgRef::Value { group } => spans.get(group).map(|(_, v)| *v).unwrap_or(span),
            };
            Err(refused(message, hint, at))
        }
    }
}

/// The error of a robot that refused at `at` (its message and hint).
fn refused(message: String, hint: Option<String>, at: Span) -> Box<RtError> {
    let mut err = RtError::new(message, at);
    if let Some(h) = hint {
        err = err.with_hint(h);
    }
    Box::new(err)
}

/// The run-time error of a robot command that did not run to its end at
/// `span`: a stop of the run (a halt, Ctrl-C, the time limit: the host
/// says which) or the robot's refusal.
pub(super) fn robot_error(host: &crate::host::Host, e: RobotError, span: Span) -> Box<RtError> {
    match e {
        RobotError::Interrupted => crate::native::stopped_in(host, span),
        RobotError::Refused { message, hint, .. } => refused(message, hint, span),
    }
}
