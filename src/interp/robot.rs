//! Evaluating motion statements into typed robot commands and running them.

use super::Interp;
use crate::ast::SwitchCmd;
use crate::ir::{Expr, GroupIr, ListIr, PosIr, RobotIr, RobotIrKind};
use crate::robot::command::{ArgRef, Command, Group, Level, Servos, Setting, Target};
use crate::source::Span;
use crate::value::error::{rt_err, RtError, RtResult};
use crate::value::Value;

/// Source spans of a command's arguments, per group: the servo items and
/// the value.
pub(crate) type ArgSpans = Vec<(Vec<Span>, Span)>;

/// Motion values are integers: floats round to the nearest (halves away
/// from zero).
pub(crate) fn to_motion_int(v: &Value, what: &str, span: Span) -> RtResult<i64> {
    match v {
        Value::Int(n) => Ok(*n),
        Value::Float(x) if x.is_finite() && x.abs() < 9.0e18 => Ok(x.round() as i64),
        Value::Float(_) => rt_err(format!("{what} is not a finite number"), span),
        other => rt_err(
            format!("{what} must be a number, not {}", other.type_name()),
            span,
        ),
    }
}

impl Interp {
    /// Evaluates a servo (or digout: `what`) list.
    fn eval_list(&mut self, l: &ListIr, what: &str) -> RtResult<(Servos, Vec<Span>)> {
        match l {
            ListIr::All(span) => Ok((Servos::All, vec![*span])),
            ListIr::Items(items) => {
                let mut out = Vec::with_capacity(items.len());
                let mut spans = Vec::with_capacity(items.len());
                for (e, span) in items {
                    let v = self.eval(e)?;
                    let n = match v {
                        Value::Int(n) => n,
                        other => {
                            return rt_err(
                                format!("a {what} number must be an int, not {}", other.type_name()),
                                *span,
                            )
                        }
                    };
                    out.push(n);
                    spans.push(*span);
                }
                Ok((Servos::List(out), spans))
            }
        }
    }

    fn eval_value(&mut self, e: &Expr, what: &str, span: Span) -> RtResult<i64> {
        let v = self.eval(e)?;
        to_motion_int(&v, what, span)
    }

    fn on_off(&mut self, e: &Expr, what: &str, span: Span) -> RtResult<bool> {
        match self.eval(e)? {
            Value::Bool(b) => Ok(b),
            Value::Int(0) => Ok(false),
            Value::Int(1) => Ok(true),
            other => rt_err(format!("{what} needs `on` or `off`, not {}", other.repr()), span)
                .map_err(|e| Box::new(e.with_hint("Rascal: \"State expected: on, off.\""))),
        }
    }

    /// Evaluates a motion statement to its command, with the spans of its
    /// arguments (per group: servo spans, value span).
    pub(crate) fn eval_command(&mut self, r: &RobotIr) -> RtResult<(Command, ArgSpans)> {
        Ok(match &r.kind {
            RobotIrKind::Move { jump, groups } => {
                let mut out = Vec::with_capacity(groups.len());
                let mut spans = Vec::with_capacity(groups.len());
                for GroupIr {
                    servos,
                    relative,
                    value,
                    value_span,
                } in groups
                {
                    let (servos, servo_spans) = self.eval_list(servos, "servo")?;
                    let target = match value {
                        PosIr::Word(w) => Target::Word(*w),
                        PosIr::Expr(e) => {
                            let v = self.eval_value(e, "a position", *value_span)?;
                            if *relative {
                                Target::By(v)
                            } else {
                                Target::To(v)
                            }
                        }
                    };
                    out.push(Group { servos, target });
                    spans.push((servo_spans, *value_span));
                }
                (
                    Command::Move {
                        jump: *jump,
                        groups: out,
                    },
                    spans,
                )
            }
            RobotIrKind::Prop { prop, servos, value } => {
                let (servos, servo_spans) = self.eval_list(servos, "servo")?;
                let value = match value {
                    None => Setting::Default,
                    Some(e) => Setting::Value(self.eval_value(e, prop.text(), r.value_span)?),
                };
                (
                    Command::Prop {
                        prop: *prop,
                        servos,
                        value,
                    },
                    vec![(servo_spans, r.value_span)],
                )
            }
            RobotIrKind::Switch { cmd, list, value } => {
                let what = if *cmd == SwitchCmd::Digout {
                    "digout"
                } else {
                    "servo"
                };
                let (list, spans) = self.eval_list(list, what)?;
                let cmd = match cmd {
                    SwitchCmd::Invert => Command::Invert {
                        servos: list,
                        on: self.on_off(value, "invert", r.value_span)?,
                    },
                    SwitchCmd::Digout => Command::Digout {
                        list,
                        on: self.on_off(value, "digout", r.value_span)?,
                    },
                    SwitchCmd::Power => {
                        let level = match self.eval(value)? {
                            Value::Bool(true) => Level::On,
                            Value::Bool(false) => Level::Off,
                            other => Level::Percent(to_motion_int(&other, "power", r.value_span)?),
                        };
                        Command::Power { servos: list, level }
                    }
                };
                (cmd, vec![(spans, r.value_span)])
            }
            RobotIrKind::Wait(e) => {
                let tenths = self.eval_value(e, "wait", r.value_span)?;
                (Command::Wait { tenths }, vec![(Vec::new(), r.value_span)])
            }
            RobotIrKind::Restart => (Command::Restart, Vec::new()),
        })
    }

    pub(crate) fn robot_stmt(&mut self, r: &RobotIr) -> RtResult<()> {
        let (cmd, spans) = self.eval_command(r)?;
        self.run_command(&cmd, &spans, r.span)
    }

    /// Runs one command on the robot, mapping a refusal back to the source.
    pub(crate) fn run_command(
        &mut self,
        cmd: &Command,
        spans: &[(Vec<Span>, Span)],
        span: Span,
    ) -> RtResult<()> {
        if self.host.interrupted() {
            return Err(super::stop_error(&self.host, span));
        }
        let start = self.host.robot.now_ms();
        match self.host.robot.exec_at(cmd, span) {
            Ok(()) => {
                if let Some(t) = self.host.trace.as_mut() {
                    let line = format!(
                        "[{:>7.3}s] {}  {}\n",
                        start as f64 / 1000.0,
                        self.host.robot.label(),
                        cmd
                    );
                    // A trace that cannot be written must not stop the robot.
                    let _ = t.write_all(line.as_bytes());
                }
                crate::stdlib::msg::report_position_if_due(&mut self.host, span)
            }
            Err(e) => {
                let at = match e.at {
                    ArgRef::Whole => span,
                    ArgRef::Servo { group, item } => spans
                        .get(group)
                        .and_then(|(s, _)| s.get(item).or(s.first()))
                        .copied()
                        .unwrap_or(span),
                    ArgRef::Value { group } => spans.get(group).map(|(_, v)| *v).unwrap_or(span),
                };
                if e.message == "interrupted" {
                    return Err(super::stop_error(&self.host, at));
                }
                let mut err = RtError::new(e.message, at);
                if let Some(h) = e.hint {
                    err = err.with_hint(h);
                }
                Err(Box::new(err))
            }
        }
    }
}
