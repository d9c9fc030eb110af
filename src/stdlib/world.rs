//! Native half of `import world`: the arena's landmark and distance map,
//! and `goto`, which walks the robot with the program's gait macros.

use indexmap::IndexMap;

use crate::host::Host;
use crate::robot::world::{bearing, World};
use crate::source::Span;
use crate::value::error::{rt_err, RtError, RtResult};
use crate::value::native::Flow;
use crate::value::Ctx;
use crate::value::{required, Key, NativeDef, Value};

pub static NATIVES: &[NativeDef] = &[
    native!("dist", 2, Some(2), dist),
    native!("direction", 2, Some(2), direction),
    native!("travel_time", 2, Some(2), travel_time),
    native!("clear", 2, Some(2), clear),
    native!("landmarks", 0, Some(0), landmarks),
    native!("landmark", 1, Some(1), landmark),
    native!("position", 0, Some(0), position),
    native!("here", 0, Some(0), here),
    native!(flow "goto", 1, Some(2), goto),
];

fn world(it: &Host, span: Span) -> RtResult<World> {
    match it.robot.world() {
        Some(w) => Ok(w.clone()),
        None => rt_err("this robot has no arena (the target has no world map)", span),
    }
}

fn name_arg(v: &Value, span: Span) -> RtResult<String> {
    match v {
        Value::Str(s) => Ok(s.to_string()),
        other => rt_err(
            format!("a landmark name must be a string, not {}", other.type_name()),
            span,
        ),
    }
}

/// The two landmark names `world.f(a, b)` is about.
fn pair([a, b]: &[Value; 2], span: Span) -> RtResult<(String, String)> {
    Ok((name_arg(a, span)?, name_arg(b, span)?))
}

fn err(span: Span) -> impl Fn(String) -> Box<RtError> {
    move |m| Box::new(RtError::new(m, span))
}

fn dist(cx: &mut Ctx<'_>, args: &[Value], span: Span) -> RtResult<Value> {
    let names = required::<2>("world.dist", args, span)?;
    let it = cx.host();
    let w = world(it, span)?;
    let (a, b) = pair(names, span)?;
    w.dist(&a, &b).map(Value::Float).map_err(err(span))
}

fn direction(cx: &mut Ctx<'_>, args: &[Value], span: Span) -> RtResult<Value> {
    let names = required::<2>("world.direction", args, span)?;
    let it = cx.host();
    let w = world(it, span)?;
    let (a, b) = pair(names, span)?;
    w.direction(&a, &b).map(Value::str).map_err(err(span))
}

/// Milliseconds, rounded up.
fn travel_time(cx: &mut Ctx<'_>, args: &[Value], span: Span) -> RtResult<Value> {
    let names = required::<2>("world.travel_time", args, span)?;
    let it = cx.host();
    let w = world(it, span)?;
    let (a, b) = pair(names, span)?;
    let s = w.travel_time(&a, &b).map_err(err(span))?;
    Ok(Value::Int((s * 1000.0).ceil() as i64))
}

fn clear(cx: &mut Ctx<'_>, args: &[Value], span: Span) -> RtResult<Value> {
    let names = required::<2>("world.clear", args, span)?;
    let it = cx.host();
    let w = world(it, span)?;
    let (a, b) = pair(names, span)?;
    w.clear(&a, &b).map(Value::Bool).map_err(err(span))
}

fn landmarks(cx: &mut Ctx<'_>, _: &[Value], span: Span) -> RtResult<Value> {
    let it = cx.host();
    let w = world(it, span)?;
    Ok(Value::list(
        w.landmarks.iter().map(|l| Value::str(&l.name)).collect(),
    ))
}

fn landmark(cx: &mut Ctx<'_>, args: &[Value], span: Span) -> RtResult<Value> {
    let [name] = required::<1>("world.landmark", args, span)?;
    let it = cx.host();
    let w = world(it, span)?;
    let name = name_arg(name, span)?;
    let l = w.landmark_or_err(&name).map_err(err(span))?;
    let mut m = IndexMap::new();
    m.insert(Key::str("name"), Value::str(&l.name));
    m.insert(Key::str("x"), Value::Float(l.x));
    m.insert(Key::str("y"), Value::Float(l.y));
    m.insert(Key::str("kind"), Value::str(l.kind.text()));
    Ok(Value::map(m))
}

fn round3(x: f64) -> f64 {
    (x * 1000.0).round() / 1000.0
}

fn position(cx: &mut Ctx<'_>, _: &[Value], span: Span) -> RtResult<Value> {
    let it = cx.host();
    let w = world(it, span)?;
    let Some(p) = it.robot.pose() else {
        return rt_err("this robot has no pose", span);
    };
    let mut m = IndexMap::new();
    m.insert(Key::str("x"), Value::Float(round3(p.x)));
    m.insert(Key::str("y"), Value::Float(round3(p.y)));
    m.insert(Key::str("heading"), Value::Float(round3(p.heading)));
    m.insert(
        Key::str("at"),
        w.at(p.x, p.y).map(|l| Value::str(&l.name)).unwrap_or(Value::Nil),
    );
    Ok(Value::map(m))
}

fn here(cx: &mut Ctx<'_>, _: &[Value], span: Span) -> RtResult<Value> {
    let it = cx.host();
    let w = world(it, span)?;
    let Some(p) = it.robot.pose() else {
        return rt_err("this robot has no pose", span);
    };
    Ok(w.at(p.x, p.y).map(|l| Value::str(&l.name)).unwrap_or(Value::Nil))
}

/// Most legs `goto` walks before giving up (each leg re-aims at the target).
const MAX_LEGS: usize = 40;

/// Where a walk of `goto` is: the native runs each gait macro and each
/// callback by asking for it and is called again afterwards (it never
/// runs rsx code itself), so it keeps its place here between calls.
struct Walk {
    legs: usize,
    passed: Vec<String>,
    last_at: Option<String>,
    phase: Phase,
}

#[derive(Clone, Copy)]
enum Phase {
    /// Aim at the target for the next leg (or stop).
    Aim,
    /// Take the leg's next step: `left` of them.
    Step { left: i64 },
    /// A step was taken: see where the robot stands.
    Stepped { left: i64 },
    /// The walk is over: check the robot arrived.
    Arrive,
    /// Return what was passed.
    Done,
}

/// Asks for the world's gait macro `name` `count` times (none for 0).
fn gait(cx: &mut Ctx<'_>, name: &str, count: i64, span: Span) -> RtResult<bool> {
    if count <= 0 {
        return Ok(false);
    }
    if !cx.then_macro(name, count) {
        return Err(Box::new(
            RtError::new(
                format!("the world's gait macro `{name}` is not defined in this program"),
                span,
            )
            .with_hint(format!("define it: `macro {name} ... end`")),
        ));
    }
    Ok(true)
}

/// Which turn macro and how many runs of it face the robot `clockwise`
/// degrees further clockwise: `(true, n)` for the counter turn when
/// `both_ways` and the gait has one and it takes fewer runs, else
/// `(false, n)` for the turn macro.
fn aim(g: &crate::robot::world::Gait, clockwise: f64, both_ways: bool) -> (bool, i64) {
    let per_turn = g.turn_angle.abs();
    let full = (360.0 / per_turn).round().max(1.0) as i64;
    let cw = ((clockwise / per_turn).round() as i64).rem_euclid(full);
    let ccw = (full - cw).rem_euclid(full);
    // Runs of the turn macro, and of the counter turn, that get there.
    let (own, other) = if g.turn_angle > 0.0 { (cw, ccw) } else { (ccw, cw) };
    if both_ways && g.counter_turn_macro.is_some() && other < own {
        (true, other)
    } else {
        (false, own)
    }
}

/// `goto(landmark [, on_pass])`: turns toward the landmark and steps along
/// the straight leg with the gait macros, re-aiming after each part of the
/// way, until the robot stands on it. Returns the landmarks passed in order
/// (ending with the target); `on_pass(name)` is called as each is reached.
fn goto(cx: &mut Ctx<'_>, args: &[Value], span: Span) -> RtResult<Flow> {
    let [target_name] = required::<1>("world.goto", args, span)?;
    let w = world(cx.host(), span)?;
    let target_name = name_arg(target_name, span)?;
    let target = w.landmark_or_err(&target_name).map_err(err(span))?.clone();
    let callback = args.get(1).filter(|v| !matches!(v, Value::Nil));
    if let Some(cb) = callback {
        if !cb.is_callable() {
            return rt_err("the second argument of `goto` must be a function", span);
        }
    }
    let step = w.gait.step_length;
    let mut walk = match cx.resume::<Walk>() {
        Some(walk) => walk,
        None => Walk {
            legs: 0,
            passed: Vec::new(),
            last_at: cx
                .host()
                .robot
                .pose()
                .and_then(|p| w.at(p.x, p.y).map(|l| l.name.clone())),
            phase: Phase::Aim,
        },
    };
    // Asks for a run of rsx code (a macro, the callback), keeps the walk
    // at `next`, and returns to be called again when it is done.
    macro_rules! then {
        ($next:expr) => {{
            walk.phase = $next;
            cx.keep(walk);
            return Ok(Flow::Again);
        }};
    }
    loop {
        match walk.phase {
            Phase::Aim => {
                let Some(p) = cx.host().robot.pose() else {
                    return rt_err("this robot has no pose", span);
                };
                let d = ((target.x - p.x).powi(2) + (target.y - p.y).powi(2)).sqrt();
                if walk.legs >= MAX_LEGS || d <= step / 2.0 {
                    walk.phase = Phase::Arrive;
                    continue;
                }
                walk.legs += 1;
                let want = bearing(p.x, p.y, target.x, target.y);
                let clockwise = (want - p.heading).rem_euclid(360.0);
                let total = (d / step).round() as i64;
                // Walk half the way (all of it when close), then aim again.
                let k = if total > 4 { total / 2 } else { total.max(1) };
                // The counter turn when it is shorter and the program has
                // it (it is optional), else the turn macro.
                let (counter, turns) = aim(&w.gait, clockwise, true);
                if let Some(name) = (counter && turns > 0)
                    .then_some(w.gait.counter_turn_macro.as_deref())
                    .flatten()
                {
                    if cx.then_macro(name, turns) {
                        then!(Phase::Step { left: k });
                    }
                }
                let (_, turns) = aim(&w.gait, clockwise, false);
                if gait(cx, &w.gait.turn_macro, turns, span)? {
                    then!(Phase::Step { left: k });
                }
                walk.phase = Phase::Step { left: k };
            }
            Phase::Step { left } if left <= 0 => walk.phase = Phase::Aim,
            Phase::Step { left } => {
                if gait(cx, &w.gait.step_macro, 1, span)? {
                    then!(Phase::Stepped { left });
                }
                walk.phase = Phase::Stepped { left };
            }
            Phase::Stepped { left } => {
                walk.phase = Phase::Step { left: left - 1 };
                if let Some(p) = cx.host().robot.pose() {
                    let now = w.at(p.x, p.y).map(|l| l.name.clone());
                    let reached = now.clone().filter(|_| now != walk.last_at);
                    walk.last_at = now;
                    if let Some(n) = reached {
                        walk.passed.push(n.clone());
                        if let Some(cb) = callback {
                            cx.then_call(cb, vec![Value::str(&n)]);
                            then!(Phase::Step { left: left - 1 });
                        }
                    }
                }
            }
            Phase::Arrive => {
                let arrived = cx
                    .host()
                    .robot
                    .pose()
                    .map(|p| ((target.x - p.x).powi(2) + (target.y - p.y).powi(2)).sqrt() <= step)
                    .unwrap_or(false);
                if !arrived {
                    return rt_err(format!("the robot could not reach `{target_name}`"), span);
                }
                walk.phase = Phase::Done;
                if walk.passed.last() != Some(&target.name) {
                    walk.passed.push(target.name.clone());
                    if let Some(cb) = callback {
                        cx.then_call(cb, vec![Value::str(&target.name)]);
                        then!(Phase::Done);
                    }
                }
            }
            Phase::Done => {
                return Ok(Flow::Value(Value::list(
                    walk.passed.iter().map(|n| Value::str(n)).collect(),
                )));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::aim;
    use crate::robot::world::Gait;

    fn gait(turn_angle: f64, counter: bool) -> Gait {
        Gait {
            step_macro: "step".into(),
            step_length: 0.05,
            turn_macro: "turn".into(),
            turn_angle,
            counter_turn_macro: counter.then(|| "back".into()),
        }
    }

    #[test]
    fn the_shorter_way_round_when_the_gait_turns_both_ways() {
        // From heading 90 to 0: 270 degrees clockwise.
        assert_eq!(aim(&gait(30.0, false), 270.0, true), (false, 9));
        assert_eq!(aim(&gait(30.0, true), 270.0, true), (true, 3));
        assert_eq!(aim(&gait(30.0, true), 270.0, false), (false, 9));
        assert_eq!(aim(&gait(30.0, true), 90.0, true), (false, 3));
        // Half way round: the turn macro; already facing it: no turn.
        assert_eq!(aim(&gait(30.0, true), 180.0, true), (false, 6));
        assert_eq!(aim(&gait(30.0, true), 0.0, true), (false, 0));
        assert_eq!(aim(&gait(30.0, true), 359.0, true), (false, 0));
        // A turn macro that turns counter-clockwise.
        assert_eq!(aim(&gait(-30.0, false), 270.0, true), (false, 3));
        assert_eq!(aim(&gait(-30.0, true), 90.0, true), (true, 3));
    }
}
