//! The simulated Robix pod: servos with the property model of docs/robot.md,
//! digital outputs and sensors, and the motion timing model.
//!
//! Timing model (robot time, milliseconds):
//! - `maxspd N` limits a servo to `N * 20` position units per second
//!   (the default 100 gives 2000 units/s, about a full sweep of the default
//!   range -1400..1400 in 1.5 s); `accel N`/`decel N` are `N * 1000`
//!   units/s². A servo's time for distance `d` is the velocity trapezoid
//!   (or triangle, when it never reaches top speed).
//! - `move` is coordinated: every servo of the command starts together, the
//!   slowest one sets the duration and the others are slowed to arrive with it.
//! - `jump` has no profile: each servo slews at the pod's mechanical speed
//!   (`jump_speed`, units/s); the farthest one sets the duration.
//! - Durations are rounded up to whole milliseconds.
//! - Along the way (a motion stopped part way, see [`Motion`]): in a `move`
//!   every servo follows the profile of the slowest one (the first named,
//!   of several as slow), scaled to its own distance, so all arrive
//!   together; in a `jump` each servo slews at
//!   `jump_speed` until it arrives.
//!
//! Every command is checked completely before any state changes, so a
//! rejected command leaves the pod exactly as it was.

use serde::Deserialize;

use crate::robot::command::{ArgRef, Command, Group, Level, Servos, Setting, Target};
use crate::robot::command::{PosWord, PropCmd, MAX_WAIT_TENTHS};
use crate::robot::RobotError;

/// Physical output range of a servo (absolute, p0pos included).
pub const PHYS_MIN: i64 = 800;
pub const PHYS_MAX: i64 = 5400;
pub const RATE_MIN: i64 = 1;
pub const RATE_MAX: i64 = 10_000;
/// Units per second per point of `maxspd`.
pub const SPEED_UNIT: f64 = 20.0;
/// Units per second² per point of `accel`/`decel`.
pub const ACCEL_UNIT: f64 = 1000.0;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum ServoKind {
    /// Ramp ("VT") servo: `move` and `jump`.
    #[default]
    Vt,
    /// Jump servo: `jump` only.
    Jump,
}

/// A servo's configured values (what `default` restores).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ServoConfig {
    pub minpos: i64,
    pub maxpos: i64,
    pub initpos: i64,
    pub p0pos: i64,
    pub maxspd: i64,
    pub accel: i64,
    pub decel: i64,
    pub invert: bool,
    pub power: i64,
    pub kind: ServoKind,
}

impl Default for ServoConfig {
    fn default() -> Self {
        ServoConfig {
            minpos: -1400,
            maxpos: 1400,
            initpos: 0,
            p0pos: 3000,
            maxspd: 100,
            accel: 10,
            decel: 10,
            invert: false,
            power: 100,
            kind: ServoKind::Vt,
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct PodConfig {
    pub name: String,
    pub servos: Vec<ServoConfig>,
    pub digouts: usize,
    pub sensors: usize,
    /// Mechanical slew speed of `jump`, units per second.
    pub jump_speed: i64,
}

impl PodConfig {
    /// The Robix "Classic" pod: 6 ramp servos, 2 digouts, 8 sensors.
    pub fn classic() -> PodConfig {
        PodConfig {
            name: "pod1".to_string(),
            servos: vec![ServoConfig::default(); 6],
            digouts: 2,
            sensors: 8,
            jump_speed: 6000,
        }
    }
}

/// One servo's live state.
#[derive(Clone, Debug, PartialEq)]
pub struct Servo {
    pub config: ServoConfig,
    pub pos: i64,
    pub minpos: i64,
    pub maxpos: i64,
    pub initpos: i64,
    pub p0pos: i64,
    pub maxspd: i64,
    pub accel: i64,
    pub decel: i64,
    pub invert: bool,
    pub power: i64,
}

impl Servo {
    fn new(config: &ServoConfig) -> Servo {
        Servo {
            config: config.clone(),
            pos: config.initpos,
            minpos: config.minpos,
            maxpos: config.maxpos,
            initpos: config.initpos,
            p0pos: config.p0pos,
            maxspd: config.maxspd,
            accel: config.accel,
            decel: config.decel,
            invert: config.invert,
            power: config.power,
        }
    }

    pub fn pinned(&self) -> bool {
        self.pos == self.minpos || self.pos == self.maxpos
    }

    /// Seconds a profiled move of `dist` units takes on this servo alone.
    fn ramp_seconds(&self, dist: i64) -> f64 {
        let d = dist.unsigned_abs() as f64;
        if d == 0.0 {
            return 0.0;
        }
        let v = self.maxspd as f64 * SPEED_UNIT;
        let a = self.accel as f64 * ACCEL_UNIT;
        let b = self.decel as f64 * ACCEL_UNIT;
        let ramp = v * v / (2.0 * a) + v * v / (2.0 * b);
        if d >= ramp {
            d / v + v / (2.0 * a) + v / (2.0 * b)
        } else {
            let peak = (2.0 * d * a * b / (a + b)).sqrt();
            peak / a + peak / b
        }
    }
}

/// The names `prop(servo, name)` accepts, in Robix order.
pub const PROP_NAMES: &[&str] = &[
    "pos", "minpos", "maxpos", "initpos", "p0pos", "maxspd", "accel", "decel", "invert", "pinned", "power",
    "absi",
];

#[derive(Clone, Debug, PartialEq)]
pub struct Pod {
    pub config: PodConfig,
    pub servos: Vec<Servo>,
    pub digouts: Vec<bool>,
    /// The motion the last command started (see [`Pod::take_motion`]).
    motion: Option<Motion>,
}

/// The motion of one command: where each servo set out from and where it is
/// going, and the profile that takes it there.
#[derive(Clone, Debug, PartialEq)]
pub struct Motion {
    /// (servo index, from, to), for the servos that move.
    servos: Vec<(usize, i64, i64)>,
    /// Exact duration in seconds (the command's time is this rounded up).
    seconds: f64,
    profile: Profile,
}

#[derive(Clone, Debug, PartialEq)]
enum Profile {
    /// Constant slew speed, units per second, for each servo.
    Jump(f64),
    /// The pacing servo's velocity trapezoid over `dist` units: every servo
    /// covers the same fraction of its distance at the same moment.
    Ramp { dist: f64, v: f64, a: f64, b: f64 },
}

impl Motion {
    /// Whether the motion is over `ms` into it.
    pub fn is_over(&self, ms: i64) -> bool {
        ms as f64 / 1000.0 >= self.seconds
    }

    /// The motion's length in robot time (its command's duration).
    pub fn duration_ms(&self) -> i64 {
        ((self.seconds * 1e6).round() / 1000.0).ceil() as i64
    }

    /// Where servo `index` (from 0) set out from and where it is going, if
    /// it moves in this motion.
    pub fn path(&self, index: usize) -> Option<(i64, i64)> {
        self.servos
            .iter()
            .find(|&&(i, _, _)| i == index)
            .map(|&(_, from, to)| (from, to))
    }

    /// Each servo's position `ms` into the motion (at its target once the
    /// motion is over).
    pub fn positions_at(&self, ms: i64) -> Vec<(usize, i64)> {
        self.along(ms).map(|(i, pos, _)| (i, pos)).collect()
    }

    /// Each moving servo `ms` into the motion: its index, its position and
    /// its target (what [`Motion::positions_at`] collects, without a `Vec`).
    pub fn along(&self, ms: i64) -> impl Iterator<Item = (usize, i64, i64)> + '_ {
        let t = (ms.max(0) as f64 / 1000.0).min(self.seconds);
        let done = t >= self.seconds;
        self.servos.iter().map(move |&(i, from, to)| {
            if done {
                return (i, to, to);
            }
            let d = (to - from) as f64;
            let covered = match self.profile {
                Profile::Jump(speed) => (speed * t).min(d.abs()) * d.signum(),
                Profile::Ramp { dist, v, a, b } => d * (ramp_distance(dist, v, a, b, t) / dist),
            };
            // Never past the target (float noise near the end).
            let pos = (from as f64 + covered).round() as i64;
            (i, pos.clamp(from.min(to), from.max(to)), to)
        })
    }
}

/// Distance covered after `t` seconds of a velocity trapezoid (or triangle)
/// over `dist` units with top speed `v`, acceleration `a` and deceleration
/// `b` (the shape of [`Servo::ramp_seconds`]).
fn ramp_distance(dist: f64, v: f64, a: f64, b: f64, t: f64) -> f64 {
    if dist <= 0.0 {
        return 0.0;
    }
    let ramp = v * v / (2.0 * a) + v * v / (2.0 * b);
    // Top speed reached, or the peak of the triangle.
    let peak = if dist >= ramp {
        v
    } else {
        (2.0 * dist * a * b / (a + b)).sqrt()
    };
    let (t_acc, t_dec) = (peak / a, peak / b);
    let d_acc = peak * peak / (2.0 * a);
    let t_cruise = (dist - d_acc - peak * peak / (2.0 * b)).max(0.0) / peak;
    let total = t_acc + t_cruise + t_dec;
    if t <= t_acc {
        a * t * t / 2.0
    } else if t <= t_acc + t_cruise {
        d_acc + peak * (t - t_acc)
    } else if t < total {
        let left = total - t;
        dist - b * left * left / 2.0
    } else {
        dist
    }
}

/// The end of robot time: the clock counts milliseconds in an `i64`.
pub const MAX_TIME_MS: u64 = i64::MAX as u64;

/// A command that would run robot time past [`MAX_TIME_MS`] (`room` ms
/// are left).
fn past_the_end(at: ArgRef, ms: u64, room: u64) -> RobotError {
    err(
        at,
        format!(
            "this command takes {ms} ms, but robot time ends in {room} ms (it counts milliseconds up to {MAX_TIME_MS})"
        ),
    )
}

fn err(at: ArgRef, message: impl Into<String>) -> RobotError {
    RobotError::Refused {
        message: message.into(),
        at,
        hint: None,
    }
}

impl Pod {
    pub fn new(config: PodConfig) -> Pod {
        let servos = config.servos.iter().map(Servo::new).collect();
        let digouts = vec![false; config.digouts];
        Pod {
            config,
            servos,
            digouts,
            motion: None,
        }
    }

    /// Back to the configured state (all properties and positions).
    pub fn reset(&mut self) {
        *self = Pod::new(self.config.clone());
    }

    pub fn servo(&self, n: i64) -> Result<&Servo, String> {
        usize::try_from(n)
            .ok()
            .and_then(|i| i.checked_sub(1))
            .and_then(|i| self.servos.get(i))
            .ok_or_else(|| self.servo_range_msg(n))
    }

    fn servo_range_msg(&self, n: i64) -> String {
        format!(
            "servo {n} does not exist: this pod has servos 1 to {}",
            self.servos.len()
        )
    }

    /// Reads a property by name (`prop(servo, name)`).
    pub fn prop(&self, n: i64, name: &str) -> Result<i64, String> {
        let s = self.servo(n)?;
        Ok(match name.to_ascii_lowercase().as_str() {
            "pos" => s.pos,
            "minpos" => s.minpos,
            "maxpos" => s.maxpos,
            "initpos" => s.initpos,
            "p0pos" => s.p0pos,
            "maxspd" => s.maxspd,
            "accel" => s.accel,
            "decel" => s.decel,
            "invert" => s.invert as i64,
            "pinned" => s.pinned() as i64,
            "power" => s.power,
            "absi" => 0,
            other => {
                return Err(format!(
                    "unknown servo property `{other}`; the properties are {}",
                    PROP_NAMES.join(", ")
                ))
            }
        })
    }

    /// Resolves a list to servo indexes (0-based), checking range and
    /// duplicates. `seen` carries servos named by earlier groups.
    fn indexes(
        &self,
        list: &Servos,
        group: usize,
        count: usize,
        seen: &mut Vec<usize>,
        what: &str,
    ) -> Result<Vec<usize>, RobotError> {
        match list {
            Servos::All(()) => {
                let all: Vec<usize> = (0..count).collect();
                if let Some(dup) = all.iter().find(|i| seen.contains(i)) {
                    return Err(err(
                        ArgRef::Servo { group, item: 0 },
                        format!("{what} {} appears twice in this command", dup + 1),
                    ));
                }
                seen.extend(&all);
                Ok(all)
            }
            Servos::List(items) => {
                let mut out = Vec::with_capacity(items.len());
                for (item, &n) in items.iter().enumerate() {
                    let at = ArgRef::Servo { group, item };
                    let idx = usize::try_from(n)
                        .ok()
                        .and_then(|i| i.checked_sub(1))
                        .filter(|&i| i < count)
                        .ok_or_else(|| {
                            err(
                                at,
                                format!("{what} {n} does not exist: this pod has {what}s 1 to {count}"),
                            )
                        })?;
                    if seen.contains(&idx) {
                        return Err(err(at, format!("{what} {n} appears twice in this command")));
                    }
                    seen.push(idx);
                    out.push(idx);
                }
                Ok(out)
            }
        }
    }

    fn servo_indexes(
        &self,
        list: &Servos,
        group: usize,
        seen: &mut Vec<usize>,
    ) -> Result<Vec<usize>, RobotError> {
        self.indexes(list, group, self.servos.len(), seen, "servo")
    }

    /// Checks and performs one command; returns how long it takes in
    /// milliseconds of robot time. On error nothing has changed. The servos
    /// are put at their targets at once; [`Pod::take_motion`] tells how
    /// they get there, for a target that stops them part way.
    pub fn apply(&mut self, cmd: &Command) -> Result<u64, RobotError> {
        self.apply_within(cmd, MAX_TIME_MS)
    }

    /// [`apply`](Pod::apply) for a robot clock that has `room` ms left
    /// before it would overflow: a command that would take longer is
    /// refused like any other invalid command.
    pub fn apply_within(&mut self, cmd: &Command, room: u64) -> Result<u64, RobotError> {
        let previous = self.motion.take();
        let result = self.apply_checked(cmd, room);
        if result.is_err() {
            self.motion = previous;
        }
        result
    }

    fn apply_checked(&mut self, cmd: &Command, room: u64) -> Result<u64, RobotError> {
        match cmd {
            Command::Move { jump, groups } => self.apply_move(*jump, groups, room),
            Command::Prop { prop, servos, value } => {
                let idx = self.servo_indexes(servos, 0, &mut Vec::new())?;
                let at = ArgRef::Value { group: 0 };
                let mut next = self.servos.clone();
                // `servo_indexes` gives only servos the pod has.
                for &i in &idx {
                    if let Some(s) = next.get_mut(i) {
                        set_prop(s, *prop, *value, i + 1).map_err(|m| err(at, m))?;
                    }
                }
                self.servos = next;
                Ok(0)
            }
            Command::Invert { servos, on } => {
                let idx = self.servo_indexes(servos, 0, &mut Vec::new())?;
                for i in idx {
                    if let Some(s) = self.servos.get_mut(i) {
                        s.invert = *on;
                    }
                }
                Ok(0)
            }
            Command::Power { servos, level } => {
                let idx = self.servo_indexes(servos, 0, &mut Vec::new())?;
                let p = match level {
                    Level::On => 100,
                    Level::Off => 0,
                    Level::Percent(p) => *p,
                };
                if !(0..=100).contains(&p) {
                    return Err(err(
                        ArgRef::Value { group: 0 },
                        format!("power {p} is out of range: power is a percentage 0..100 (or on/off)"),
                    ));
                }
                for i in idx {
                    if let Some(s) = self.servos.get_mut(i) {
                        s.power = p;
                    }
                }
                Ok(0)
            }
            Command::Digout { list, on } => {
                let count = self.digouts.len();
                let idx = self.indexes(list, 0, count, &mut Vec::new(), "digout")?;
                for i in idx {
                    if let Some(d) = self.digouts.get_mut(i) {
                        *d = *on;
                    }
                }
                Ok(0)
            }
            Command::Wait { tenths } => {
                if *tenths < 0 {
                    return Err(err(
                        ArgRef::Value { group: 0 },
                        format!("wait {tenths} is invalid: the time must be 0 or more tenths of a second"),
                    ));
                }
                if *tenths > MAX_WAIT_TENTHS {
                    return Err(RobotError::Refused {
                        message: format!(
                            "wait {tenths} is too long: at most {MAX_WAIT_TENTHS} tenths of a second (24.8 days)"
                        ),
                        at: ArgRef::Value { group: 0 },
                        hint: Some("the Robix Nexus refuses longer waits (Robix error 101); use several".into()),
                    });
                }
                let at = ArgRef::Value { group: 0 };
                let Some(ms) = u64::try_from(*tenths)
                    .ok()
                    .and_then(|t| t.checked_mul(100))
                    .filter(|&ms| ms <= MAX_TIME_MS)
                else {
                    return Err(err(
                        at,
                        format!(
                            "wait {tenths} is too long: robot time counts milliseconds up to {MAX_TIME_MS}, so a wait is at most {} tenths",
                            MAX_TIME_MS / 100
                        ),
                    ));
                };
                if ms > room {
                    return Err(past_the_end(at, ms, room));
                }
                Ok(ms)
            }
            Command::Restart => {
                let targets: Vec<(usize, i64)> = self
                    .servos
                    .iter()
                    .enumerate()
                    .map(|(i, s)| (i, s.initpos))
                    .collect();
                self.travel(false, &targets, room)
            }
        }
    }

    fn apply_move(&mut self, jump: bool, groups: &[Group], room: u64) -> Result<u64, RobotError> {
        let mut seen = Vec::new();
        let mut targets: Vec<(usize, i64)> = Vec::new();
        for (g, group) in groups.iter().enumerate() {
            let idx = self.servo_indexes(&group.servos, g, &mut seen)?;
            let at = ArgRef::Value { group: g };
            for (i, s) in idx.iter().filter_map(|&i| Some((i, self.servos.get(i)?))) {
                let n = i + 1;
                if !jump && s.config.kind == ServoKind::Jump {
                    return Err(RobotError::Refused {
                        message: format!("servo {n} is a jump servo: it cannot `move`"),
                        at: ArgRef::Servo { group: g, item: 0 },
                        hint: Some("use `jump` for this servo".into()),
                    });
                }
                let target = match group.target {
                    Target::To(v) => v,
                    Target::By(d) => s
                        .pos
                        .checked_add(d)
                        .ok_or_else(|| err(at, "position overflows"))?,
                    Target::Word(PosWord::Minpos, ()) => s.minpos,
                    Target::Word(PosWord::Maxpos, ()) => s.maxpos,
                    Target::Word(PosWord::Initpos, ()) => s.initpos,
                };
                if target < s.minpos || target > s.maxpos {
                    return Err(RobotError::Refused {
                        message: format!(
                            "position {target} is out of range for servo {n} (minpos {}, maxpos {})",
                            s.minpos, s.maxpos
                        ),
                        at,
                        hint: None,
                    });
                }
                if s.power == 0 && target != s.pos {
                    return Err(RobotError::Refused {
                        message: format!("servo {n} has no power and cannot move"),
                        at: ArgRef::Servo { group: g, item: 0 },
                        hint: Some(format!("switch it on first: `power {n} on`")),
                    });
                }
                targets.push((i, target));
            }
        }
        self.travel(jump, &targets, room)
    }

    /// The motion the last [`apply`](Pod::apply) started, if it moved
    /// anything (once: it is taken).
    pub fn take_motion(&mut self) -> Option<Motion> {
        self.motion.take()
    }

    /// Puts the servos of `motion` where they are `ms` into it (a motion
    /// stopped part way).
    pub fn stop_motion(&mut self, motion: &Motion, ms: i64) {
        for (i, pos) in motion.positions_at(ms) {
            if let Some(s) = self.servos.get_mut(i) {
                s.pos = pos;
            }
        }
    }

    /// Moves servos to their targets; returns the duration in ms (a
    /// motion longer than `room` ms is refused before anything moves).
    fn travel(&mut self, jump: bool, targets: &[(usize, i64)], room: u64) -> Result<u64, RobotError> {
        let jump_speed = self.config.jump_speed.max(1) as f64;
        let mut seconds: f64 = 0.0;
        let mut profile = Profile::Jump(jump_speed);
        for (s, &(_, target)) in targets.iter().filter_map(|t| Some((self.servos.get(t.0)?, t))) {
            let d = target - s.pos;
            let t = if jump {
                d.unsigned_abs() as f64 / jump_speed
            } else {
                s.ramp_seconds(d)
            };
            if t > seconds && !jump {
                profile = Profile::Ramp {
                    dist: d.unsigned_abs() as f64,
                    v: s.maxspd as f64 * SPEED_UNIT,
                    a: s.accel as f64 * ACCEL_UNIT,
                    b: s.decel as f64 * ACCEL_UNIT,
                };
            }
            seconds = seconds.max(t);
        }
        // Round to whole microseconds first, so that float noise in an
        // exact duration (0.425 s computed as 0.42500000000000004) does not
        // round up to the next millisecond.
        let ms = ((seconds * 1e6).round() / 1000.0).ceil();
        if !(0.0..=room as f64).contains(&ms) {
            return Err(past_the_end(ArgRef::Whole, ms as u64, room));
        }
        let moving: Vec<(usize, i64, i64)> = targets
            .iter()
            .filter_map(|&(i, target)| Some((i, self.servos.get(i)?.pos, target)))
            .filter(|&(_, pos, target)| pos != target)
            .collect();
        if !moving.is_empty() && seconds > 0.0 {
            self.motion = Some(Motion {
                servos: moving,
                seconds,
                profile,
            });
        }
        for &(i, target) in targets {
            if let Some(s) = self.servos.get_mut(i) {
                s.pos = target;
            }
        }
        Ok(ms as u64)
    }
}

fn set_prop(s: &mut Servo, prop: PropCmd, value: Setting, n: usize) -> Result<(), String> {
    let rate = |v: Setting, configured: i64, name: &str| -> Result<i64, String> {
        match v {
            Setting::Default(()) => Ok(configured),
            Setting::Value(x) if (RATE_MIN..=RATE_MAX).contains(&x) => Ok(x),
            Setting::Value(x) => Err(format!(
                "{name} {x} is out of range: it must be {RATE_MIN}..{RATE_MAX}"
            )),
        }
    };
    match prop {
        PropCmd::Maxspd => s.maxspd = rate(value, s.config.maxspd, "maxspd")?,
        PropCmd::Accel => s.accel = rate(value, s.config.accel, "accel")?,
        PropCmd::Decel => s.decel = rate(value, s.config.decel, "decel")?,
        PropCmd::Accdec => {
            s.accel = rate(value, s.config.accel, "accdec")?;
            s.decel = rate(value, s.config.decel, "accdec")?;
        }
        PropCmd::P0pos => {
            let v = match value {
                Setting::Default(()) => s.config.p0pos,
                Setting::Value(v) => v,
            };
            if !(PHYS_MIN..=PHYS_MAX).contains(&v) {
                return Err(format!(
                    "p0pos {v} is out of range: it must be {PHYS_MIN}..{PHYS_MAX}"
                ));
            }
            for (name, x) in [("minpos", s.minpos), ("maxpos", s.maxpos), ("initpos", s.initpos)] {
                if !(PHYS_MIN..=PHYS_MAX).contains(&(v + x)) {
                    return Err(format!(
                        "p0pos {v} would put servo {n}'s {name} {x} outside the physical range {PHYS_MIN}..{PHYS_MAX}"
                    ));
                }
            }
            s.p0pos = v;
        }
        PropCmd::Minpos | PropCmd::Maxpos | PropCmd::Initpos => {
            let (name, configured) = match prop {
                PropCmd::Minpos => ("minpos", s.config.minpos),
                PropCmd::Maxpos => ("maxpos", s.config.maxpos),
                _ => ("initpos", s.config.initpos),
            };
            let v = match value {
                Setting::Default(()) => configured,
                Setting::Value(v) => v,
            };
            let (lo, hi) = (PHYS_MIN - s.p0pos, PHYS_MAX - s.p0pos);
            if !(lo..=hi).contains(&v) {
                return Err(format!(
                    "{name} {v} is out of range: with p0pos {} it must be {lo}..{hi}",
                    s.p0pos
                ));
            }
            match prop {
                PropCmd::Minpos => {
                    if v > s.maxpos {
                        return Err(format!("minpos {v} is above servo {n}'s maxpos {}", s.maxpos));
                    }
                    if s.pos < v {
                        return Err(format!("servo {n} is at {}, below the new minpos {v}", s.pos));
                    }
                    if s.initpos < v {
                        return Err(format!(
                            "servo {n}'s initpos {} is below the new minpos {v}",
                            s.initpos
                        ));
                    }
                    s.minpos = v;
                }
                PropCmd::Maxpos => {
                    if v < s.minpos {
                        return Err(format!("maxpos {v} is below servo {n}'s minpos {}", s.minpos));
                    }
                    if s.pos > v {
                        return Err(format!("servo {n} is at {}, above the new maxpos {v}", s.pos));
                    }
                    if s.initpos > v {
                        return Err(format!(
                            "servo {n}'s initpos {} is above the new maxpos {v}",
                            s.initpos
                        ));
                    }
                    s.maxpos = v;
                }
                _ => {
                    if v < s.minpos || v > s.maxpos {
                        return Err(format!(
                            "initpos {v} is outside servo {n}'s limits (minpos {}, maxpos {})",
                            s.minpos, s.maxpos
                        ));
                    }
                    s.initpos = v;
                }
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mv(servos: Vec<i64>, target: Target) -> Command {
        Command::Move {
            jump: false,
            groups: vec![Group {
                servos: Servos::List(servos),
                target,
                at: (),
            }],
        }
    }

    #[test]
    fn trapezoid_timing() {
        let mut pod = Pod::new(PodConfig::classic());
        // 1000 units at 2000 u/s with 10000 u/s² ramps: 0.5 + 0.1 + 0.1 s.
        assert_eq!(pod.apply(&mv(vec![1], Target::To(1000))).unwrap(), 700);
        assert_eq!(pod.servos[0].pos, 1000);
        // Short move: triangle profile.
        let t = pod.apply(&mv(vec![1], Target::By(-100))).unwrap();
        assert_eq!(t, 200);
    }

    /// `accel` shapes the start of a move and `decel` its end, in the
    /// duration and in where a servo is part way (a motion stopped early).
    #[test]
    fn acceleration_and_deceleration_each_shape_their_own_end() {
        let mut pod = Pod::new(PodConfig::classic());
        pod.servos[0].pos = -1400;
        pod.servos[0].accel = 5; // 5000 units/s²: 0.4 s to top speed, 400 units
        pod.servos[0].decel = 20; // 20000 units/s²: 0.1 s from it, 100 units
                                  // 2800 units: 0.4 + (2800 - 500) / 2000 + 0.1 = 1.65 s.
        assert_eq!(pod.apply(&mv(vec![1], Target::To(1400))).unwrap(), 1650);
        let m = pod.take_motion().unwrap();
        let at = |ms| m.positions_at(ms)[0].1 + 1400;
        // Speeding up: 5000 * t² / 2.
        assert_eq!(at(200), 100);
        assert_eq!(at(400), 400);
        // At top speed.
        assert_eq!(at(1000), 400 + 1200);
        assert_eq!(at(1550), 2700);
        // Slowing down: 2800 - 20000 * (1.65 - t)² / 2.
        assert_eq!(at(1600), 2775);
        assert_eq!(at(1640), 2799);
        assert!(!m.is_over(1649) && m.is_over(1650));
        assert_eq!(m.duration_ms(), 1650, "the motion lasts as long as its command");
        assert_eq!(at(1650), 2800);
        // Too short for top speed: a triangle, the peak where the two
        // ramps meet (p = sqrt(2 * 200 * 5000 * 20000 / 25000) = 1264.9).
        pod.servos[0].accel = 20;
        pod.servos[0].decel = 5;
        assert_eq!(pod.apply(&mv(vec![1], Target::By(-200))).unwrap(), 317);
        let m = pod.take_motion().unwrap();
        assert_eq!(m.duration_ms(), 317);
        // The fast ramp first now: 20000 * t² / 2 after 50 ms.
        assert_eq!(m.positions_at(50)[0].1, 1400 - 25);
    }

    /// Where a move is part way through, from its formula, against the same
    /// motion stepped through in slices of 1 µs, for distances on both
    /// sides of where a move first reaches top speed.
    #[test]
    fn positions_agree_with_a_stepped_motion_around_the_top_speed_threshold() {
        // Distance covered after `t` s: speed up at `a` (up to `v`) until
        // stopping at `b` takes all the distance left, then slow down.
        fn stepped(d: f64, v: f64, a: f64, b: f64, t: f64) -> f64 {
            let dt = 1e-6;
            let (mut x, mut s) = (0.0f64, 0.0f64);
            for _ in 0..(t / dt).round() as u64 {
                let s_next = if s * s / (2.0 * b) >= d - x {
                    (s - b * dt).max(0.0)
                } else {
                    (s + a * dt).min(v)
                };
                x += (s + s_next) / 2.0 * dt;
                s = s_next;
            }
            x.min(d)
        }
        for (maxspd, accel, decel) in [(100, 10, 10), (100, 5, 20), (40, 10, 3)] {
            let v = maxspd as f64 * SPEED_UNIT;
            let (a, b) = (accel as f64 * ACCEL_UNIT, decel as f64 * ACCEL_UNIT);
            let threshold = v * v / (2.0 * a) + v * v / (2.0 * b);
            for k in [0.5, 0.9, 1.1, 2.0] {
                let d = (threshold * k).round();
                let mut servo = Pod::new(PodConfig::classic()).servos[0].clone();
                (servo.maxspd, servo.accel, servo.decel) = (maxspd, accel, decel);
                let total = servo.ramp_seconds(d as i64);
                for f in [0.1, 0.3, 0.5, 0.7, 0.9] {
                    let t = total * f;
                    let want = stepped(d, v, a, b, t);
                    let got = ramp_distance(d, v, a, b, t);
                    assert!(
                        (got - want).abs() < 0.5,
                        "maxspd {maxspd} accel {accel} decel {decel}, {d} units at {t} s: {got}, stepped {want}"
                    );
                }
            }
        }
    }

    /// A jump slews every servo at `jump_speed` until it arrives: part way
    /// through, each has gone speed × time towards its target.
    #[test]
    fn a_jump_slews_at_jump_speed_until_each_servo_arrives() {
        let mut pod = Pod::new(PodConfig::classic());
        pod.servos[0].pos = 0;
        pod.servos[1].pos = 0;
        let jump = Command::Move {
            jump: true,
            groups: vec![
                Group {
                    servos: Servos::List(vec![1]),
                    target: Target::To(1200),
                    at: (),
                },
                Group {
                    servos: Servos::List(vec![2]),
                    target: Target::To(-300),
                    at: (),
                },
            ],
        };
        // 1200 units at 6000 units/s: 200 ms, set by the farther servo.
        assert_eq!(pod.apply(&jump).unwrap(), 200);
        let m = pod.take_motion().unwrap();
        let at = |ms| m.positions_at(ms);
        assert_eq!(at(0), vec![(0, 0), (1, 0)]);
        assert_eq!(at(25), vec![(0, 150), (1, -150)]);
        assert_eq!(at(100), vec![(0, 600), (1, -300)]);
        assert_eq!(at(200), vec![(0, 1200), (1, -300)]);
    }

    #[test]
    fn rejects_without_changing() {
        let mut pod = Pod::new(PodConfig::classic());
        let before = pod.clone();
        assert!(pod.apply(&mv(vec![1, 7], Target::To(0))).is_err());
        assert!(pod.apply(&mv(vec![1, 1], Target::To(0))).is_err());
        assert!(pod.apply(&mv(vec![2], Target::To(1500))).is_err());
        assert_eq!(pod, before);
    }
    /// A move's duration from its formula against the same motion stepped
    /// through in small slices of time (speed up at `accel` until top speed
    /// or until it must slow down at `decel` to stop on the target), for
    /// distances on both sides of where a move first reaches top speed,
    /// with `accel` and `decel` equal and not, and after a `maxspd` change.
    #[test]
    fn durations_agree_with_a_stepped_motion_around_the_top_speed_threshold() {
        // Speeds up (or keeps top speed) in steps of `dt` until stopping
        // from the speed reached takes all the distance left; stopping
        // from speed `s` at `b` takes `s / b`.
        fn stepped(d: f64, v: f64, a: f64, b: f64) -> f64 {
            let dt = 1e-6;
            let (mut x, mut s, mut t) = (0.0f64, 0.0f64, 0.0f64);
            while s * s / (2.0 * b) < d - x {
                let s_next = (s + a * dt).min(v);
                x += (s + s_next) / 2.0 * dt;
                s = s_next;
                t += dt;
            }
            t + s / b
        }
        let mut servo = Pod::new(PodConfig::classic()).servos[0].clone();
        for (maxspd, accel, decel) in [(100, 10, 10), (100, 5, 20), (100, 20, 5), (40, 10, 3)] {
            servo.maxspd = maxspd;
            servo.accel = accel;
            servo.decel = decel;
            let v = maxspd as f64 * SPEED_UNIT;
            let (a, b) = (accel as f64 * ACCEL_UNIT, decel as f64 * ACCEL_UNIT);
            let threshold = v * v / (2.0 * a) + v * v / (2.0 * b);
            for k in [0.25, 0.5, 0.75, 0.9, 0.99, 1.01, 1.1, 1.5, 2.0, 4.0] {
                let d = (threshold * k).round().max(1.0);
                let want = stepped(d, v, a, b);
                let got = servo.ramp_seconds(d as i64);
                assert!(
                    (got - want).abs() < 2e-4,
                    "maxspd {maxspd} accel {accel} decel {decel}, {d} units: {got} s, stepped {want} s"
                );
                assert_eq!(servo.ramp_seconds(-(d as i64)), got, "the way back takes as long");
            }
        }
    }
}
