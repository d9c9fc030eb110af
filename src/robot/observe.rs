//! Watching a robot: the [`Observer`] that the recorder (MCAP, the live
//! view) and tests implement, and [`ObservedRobot`], the decorator around
//! any [`Robot`] that reports to it. The interpreter knows nothing of
//! either: a run that records wraps its robot, its output and its message
//! link (`net::observed`); a run that does not pays nothing.
//!
//! What the decorator reports, all in robot time (ms):
//! - every servo a command names: its state when the command starts (with
//!   the command, and the property it changed), along the motion at a
//!   steady [`SAMPLE_MS`] grid of robot time, and where it ended ([`Run`];
//!   on the paced clock the motion is also reported as it starts,
//!   [`Observer::started`], so a live view can show it while it runs);
//! - the arena and the mobile robot's pose, when the pose changes;
//! - robot time itself, so lines and messages reported without a time
//!   ([`Observer::log`], [`Observer::message`]) get the robot's time.
//!
//! Uses the robot model only; the observer gets plain data.

use std::sync::{Arc, Mutex};

use super::command::{Command, Servos, Target};
use super::pod::{Motion, Pod};
use super::world::{Pose, World};
use super::{NativeError, Refusal, Robot, RobotError};
use crate::source::Span;

/// The sampling grid of a motion, in robot time: 20 samples a second.
pub const SAMPLE_MS: i64 = 50;

/// One servo's state at one moment.
#[derive(Clone, Debug, PartialEq)]
pub struct ServoSample {
    /// The servo's number (from 1).
    pub servo: usize,
    pub pos: i64,
    /// Where it is going (its position when it is not moving).
    pub target: i64,
    /// `maxspd`.
    pub speed: i64,
    pub accel: i64,
    pub decel: i64,
    pub minpos: i64,
    pub maxpos: i64,
    pub power: i64,
    pub invert: bool,
    pub moving: bool,
    /// The property the command changed (`maxspd`, `power`, ...).
    pub changed: Option<&'static str>,
    /// The command, on the sample taken when it starts.
    pub command: Option<String>,
}

/// One command on a simulated pod, as an observer samples it: the servos
/// it names as it starts and the motion it starts.
#[derive(Clone, Debug)]
pub struct Run {
    /// Robot time it starts at.
    pub t0: i64,
    /// Each servo the command names as it starts, heading for its target
    /// (without the command: [`Run::report`] adds it).
    pub start: Vec<ServoSample>,
    pub command: Command,
    /// The property the command changes.
    pub changed: Option<&'static str>,
    /// What it moves, if it moves anything.
    pub motion: Option<Motion>,
}

impl Run {
    /// `cmd` on `pod` (its servos already where `motion` takes them) at
    /// robot time `t0`.
    pub fn new(pod: &Pod, cmd: Command, motion: Option<&Motion>, t0: i64) -> Run {
        let start = servos_of(&cmd, pod.servos.len())
            .into_iter()
            .filter_map(|i| {
                let (from, to) = motion
                    .and_then(|m| m.path(i))
                    .unwrap_or_else(|| pod.servos.get(i).map_or((0, 0), |s| (s.pos, s.pos)));
                sample(pod, i, from, to)
            })
            .collect();
        Run {
            t0,
            start,
            changed: changed_by(&cmd),
            command: cmd,
            motion: motion.cloned(),
        }
    }

    /// The moments strictly between the start and `end` where the motion
    /// is sampled: the [`SAMPLE_MS`] grid of robot time (20 Hz), so a
    /// plot's straight lines between the samples draw the profile.
    pub fn sample_times(&self, end: i64) -> impl Iterator<Item = i64> + use<> {
        let end = match &self.motion {
            Some(m) => end.min(self.t0.saturating_add(m.duration_ms())),
            None => self.t0,
        };
        let first = (self.t0 / SAMPLE_MS).saturating_add(1).saturating_mul(SAMPLE_MS);
        std::iter::successors(Some(first), |t| t.checked_add(SAMPLE_MS)).take_while(move |&t| t < end)
    }

    /// The servos the command names as it starts, with the command.
    pub fn starts(&self, mut f: impl FnMut(i64, &ServoSample)) {
        let text = self.command.to_string();
        for s in &self.start {
            let mut s = s.clone();
            s.changed = self.changed;
            s.command = Some(text.clone());
            f(self.t0, &s);
        }
    }

    /// The moving servos at robot time `t` along the motion.
    pub fn along(&self, t: i64, mut f: impl FnMut(i64, &ServoSample)) {
        let Some(m) = &self.motion else { return };
        for (i, pos, to) in m.along(t.saturating_sub(self.t0)) {
            if let Some(s) = self.start.iter().find(|s| s.servo == i + 1) {
                let s = ServoSample {
                    pos,
                    target: to,
                    moving: pos != to,
                    ..s.clone()
                };
                f(t, &s);
            }
        }
    }

    /// The servos the command names where the motion ended, at `end`
    /// (nothing when nothing moved).
    pub fn ends(&self, end: i64, mut f: impl FnMut(i64, &ServoSample)) {
        let Some(m) = &self.motion else { return };
        if end <= self.t0 {
            return;
        }
        let along: Vec<(usize, i64)> = m.positions_at(end.saturating_sub(self.t0));
        for s in &self.start {
            let pos = along
                .iter()
                .find(|&&(i, _)| i + 1 == s.servo)
                .map_or(s.pos, |&(_, p)| p);
            let s = ServoSample {
                pos,
                target: pos,
                moving: false,
                ..s.clone()
            };
            f(end, &s);
        }
    }

    /// Every sample of the run that ended at `end`: as it starts, along
    /// its motion ([`Run::sample_times`]) and where it ended.
    pub fn report(&self, end: i64, mut f: impl FnMut(i64, &ServoSample)) {
        self.starts(&mut f);
        for t in self.sample_times(end) {
            self.along(t, &mut f);
        }
        self.ends(end, &mut f);
    }
}

/// How much a line of the log matters.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Level {
    /// Trace lines.
    Debug,
    /// What the program prints.
    Info,
    /// A halt or an interruption.
    Warning,
    /// Diagnostics.
    Error,
}

/// A line of the log, and where in the program it comes from if known.
#[derive(Clone, Copy, Debug)]
pub struct LogLine<'a> {
    pub level: Level,
    pub text: &'a str,
    pub file: Option<&'a str>,
    pub line: u32,
}

/// Whether a message went out or came in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Direction {
    Sent,
    Received,
}

/// A message between robots, as the observer sees it.
#[derive(Clone, Copy, Debug)]
pub struct Mail<'a> {
    pub direction: Direction,
    pub from: &'a str,
    /// `None`: a broadcast.
    pub to: Option<&'a str>,
    pub kind: &'a str,
    pub data: &'a serde_json::Value,
    /// The sender's robot time when it sent it.
    pub time: i64,
}

/// Where a Q-learning training is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Training {
    /// Episodes finished so far, and how many there are.
    pub episode: u64,
    pub episodes: u64,
    /// Moves made so far (Q updates).
    pub steps: u64,
    /// Moves and total reward of the last finished episode.
    pub episode_steps: u64,
    pub reward: f64,
}

/// What watches a robot. Every method has a default that ignores the
/// event, so an observer implements only what it shows. Methods without a
/// time stand at the robot time last given to [`Observer::time`].
pub trait Observer: Send + Sync {
    /// Robot time has reached `ms` (never called with an earlier time).
    fn time(&self, ms: i64) {
        let _ = ms;
    }
    /// A servo's state at robot time `ms`.
    fn servo(&self, ms: i64, sample: &ServoSample) {
        let _ = (ms, sample);
    }
    /// A command on a simulated pod starts a motion on the paced clock,
    /// before its robot time passes: the motion may be shown while it
    /// runs. [`Observer::ran`] follows when it has ended.
    fn started(&self, run: &Run) {
        let _ = run;
    }
    /// A command on a simulated pod has run, its motion (if any) ending at
    /// robot time `end` (where it stopped, when it was interrupted). The
    /// default reports [`Run::report`]'s samples to [`Observer::servo`].
    fn ran(&self, run: Run, end: i64) {
        run.report(end, |t, s| self.servo(t, s));
    }
    /// The mobile robot stands at `pose` in `world` at robot time `ms`.
    fn arena(&self, ms: i64, world: &World, pose: Pose) {
        let _ = (ms, world, pose);
    }
    /// A line of output, a trace line or a diagnostic.
    fn log(&self, line: &LogLine<'_>) {
        let _ = line;
    }
    /// A message sent or received.
    fn message(&self, mail: &Mail<'_>) {
        let _ = mail;
    }
    /// Progress of a Q-learning training.
    fn training(&self, t: &Training) {
        let _ = t;
    }
}

/// An observer shared by whoever reports to it.
pub type Shared = Arc<dyn Observer>;

/// An observer in a run's options (which are `Debug`).
#[derive(Clone)]
pub struct Watch(pub Shared);

impl std::fmt::Debug for Watch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Watch(..)")
    }
}

/// The servos (indexes from 0) a command names.
fn servos_of(cmd: &Command, count: usize) -> Vec<usize> {
    let mut out = Vec::new();
    let mut add = |list: &Servos| match list {
        Servos::All(()) => out.extend(0..count),
        Servos::List(items) => out.extend(
            items
                .iter()
                .filter_map(|&n| usize::try_from(n).ok()?.checked_sub(1))
                .filter(|&i| i < count),
        ),
    };
    match cmd {
        Command::Move { groups, .. } => groups.iter().for_each(|g| add(&g.servos)),
        Command::Prop { servos, .. } | Command::Invert { servos, .. } | Command::Power { servos, .. } => {
            add(servos)
        }
        Command::Restart => add(&Servos::All(())),
        Command::Digout { .. } | Command::Wait { .. } => {}
    }
    out.sort_unstable();
    out.dedup();
    out
}

/// The property a command changes, if it is a property command.
fn changed_by(cmd: &Command) -> Option<&'static str> {
    match cmd {
        Command::Prop { prop, .. } => Some(prop.text()),
        Command::Invert { .. } => Some("invert"),
        Command::Power { .. } => Some("power"),
        _ => None,
    }
}

/// Where servo `i` (from 0), now at `pos`, goes in `cmd`, if it moves
/// (`prop` reads a reported property).
fn target_of(cmd: &Command, i: usize, pos: i64, prop: &mut impl FnMut(&str) -> Option<i64>) -> Option<i64> {
    let Command::Move { groups, .. } = cmd else {
        return None;
    };
    let names = |list: &Servos| match list {
        Servos::All(()) => true,
        Servos::List(items) => items.iter().any(|&n| usize::try_from(n).ok() == Some(i + 1)),
    };
    // The last group that names the servo decides, as in the pod.
    match &groups.iter().rev().find(|g| names(&g.servos))?.target {
        Target::To(p) => Some(*p),
        Target::By(d) => Some(pos.saturating_add(*d)),
        Target::Word(w, ()) => prop(w.text()),
    }
}

/// A servo's sample from the pod's state, at `pos` heading for `target`.
fn sample(pod: &Pod, i: usize, pos: i64, target: i64) -> Option<ServoSample> {
    let s = pod.servos.get(i)?;
    Some(ServoSample {
        servo: i + 1,
        pos,
        target,
        speed: s.maxspd,
        accel: s.accel,
        decel: s.decel,
        minpos: s.minpos,
        maxpos: s.maxpos,
        power: s.power,
        invert: s.invert,
        moving: pos != target,
        changed: None,
        command: None,
    })
}

/// A robot whose commands, motions and pose an [`Observer`] sees.
pub struct ObservedRobot {
    inner: Box<dyn Robot>,
    obs: Shared,
    pose: Option<Pose>,
    /// The run of the command running, if its motion was reported as it
    /// started (the hook of [`Robot::watch_motions`]).
    running: Arc<Mutex<Option<Run>>>,
}

impl ObservedRobot {
    /// Wraps `inner`; the arena (if any) is reported at once.
    pub fn new(inner: Box<dyn Robot>, obs: Shared) -> ObservedRobot {
        let mut r = ObservedRobot {
            inner,
            obs,
            pose: None,
            running: Arc::default(),
        };
        let (running, obs) = (r.running.clone(), r.obs.clone());
        r.inner
            .watch_motions(Box::new(move |pod: &Pod, cmd: &Command, m: &Motion, t0: i64| {
                let run = Run::new(pod, cmd.clone(), Some(m), t0);
                obs.started(&run);
                if let Ok(mut now) = running.lock() {
                    *now = Some(run);
                }
            }));
        r.obs.time(r.inner.now_ms());
        r.report_pose();
        r
    }

    fn report_pose(&mut self) {
        let (Some(world), Some(pose)) = (self.inner.world(), self.inner.pose()) else {
            return;
        };
        if self.pose != Some(pose) {
            self.pose = Some(pose);
            self.obs.arena(self.inner.now_ms(), world, pose);
        }
    }

    /// Runs one command on the inner robot and reports it.
    fn around<T>(&mut self, cmd: Option<&Command>, f: impl FnOnce(&mut dyn Robot) -> T) -> T {
        let t0 = self.inner.now_ms();
        // A target without a simulated pod (a Nexus) is seen through what
        // it reports: its servos before the command and after it.
        let before = match cmd {
            Some(cmd) if self.inner.pod().is_none() => self.reported(cmd, true),
            _ => Vec::new(),
        };
        let out = f(self.inner.as_mut());
        match cmd {
            Some(cmd) if self.inner.pod().is_none() => self.report_reported(cmd, t0, &before),
            Some(cmd) => self.report(cmd, t0),
            None => self.obs.time(self.inner.now_ms()),
        }
        out
    }

    /// The reported state of the servos `cmd` names (those the target has
    /// reported): heading for the command's targets (before it runs), or
    /// standing where they are (after it).
    fn reported(&mut self, cmd: &Command, heading: bool) -> Vec<ServoSample> {
        let Some(count) = self.inner.servo_count() else {
            return Vec::new();
        };
        let mut out = Vec::new();
        for i in servos_of(cmd, count) {
            let n = i64::try_from(i + 1).unwrap_or(i64::MAX);
            let mut prop = |name: &str| self.inner.prop(n, name).ok();
            let Some(pos) = prop("pos") else { continue };
            let mut s = ServoSample {
                servo: i + 1,
                pos,
                target: pos,
                speed: prop("maxspd").unwrap_or(0),
                accel: prop("accel").unwrap_or(0),
                decel: prop("decel").unwrap_or(0),
                minpos: prop("minpos").unwrap_or(0),
                maxpos: prop("maxpos").unwrap_or(0),
                power: prop("power").unwrap_or(0),
                invert: prop("invert").unwrap_or(0) != 0,
                moving: false,
                changed: None,
                command: None,
            };
            if heading {
                if let Some(target) = target_of(cmd, i, pos, &mut prop) {
                    s.target = target;
                    s.moving = target != pos;
                }
            }
            out.push(s);
        }
        out
    }

    /// A command on a target without a simulated pod: the reported state
    /// of its servos when it started (`before`, heading for its targets)
    /// and when it ended.
    fn report_reported(&mut self, cmd: &Command, t0: i64, before: &[ServoSample]) {
        let text = cmd.to_string();
        let changed = changed_by(cmd);
        for s in before {
            let mut s = s.clone();
            s.changed = changed;
            s.command = Some(text.clone());
            self.obs.servo(t0, &s);
        }
        let now = self.inner.now_ms();
        if now > t0 {
            for s in self.reported(cmd, false) {
                self.obs.servo(now, &s);
            }
        }
        self.obs.time(now);
    }

    /// The samples of a command that started at `t0`: its servos when it
    /// started, along its motion, and where they are now.
    fn report(&mut self, cmd: &Command, t0: i64) {
        let now = self.inner.now_ms();
        let Some(pod) = self.inner.pod() else {
            self.obs.time(now);
            return;
        };
        // The motion this command started. One that was interrupted ends
        // now, where its servos stopped; one that arrived at its own
        // length's end (a robot in a virtual-time scenario returns before
        // its clock has moved).
        let motion: Option<&Motion> = self
            .inner
            .motion()
            .filter(|&(_, start)| start == t0)
            .map(|(m, _)| m);
        let arrived = |m: &Motion| {
            m.along(i64::MAX)
                .all(|(i, _, to)| pod.servos.get(i).is_none_or(|s| s.pos == to))
        };
        let end = match motion {
            Some(m) if arrived(m) => now.max(t0.saturating_add(m.duration_ms())),
            _ => now,
        };
        let started = self.running.lock().ok().and_then(|mut r| r.take());
        let run = match started {
            Some(run) if run.t0 == t0 => run,
            _ => Run::new(pod, cmd.clone(), motion, t0),
        };
        self.obs.ran(run, end);
        self.obs.time(end);
    }
}

impl Robot for ObservedRobot {
    // `watch_motions` is not forwarded: the observer holds its inner
    // robot's motion hook, and a second hook would replace it.
    crate::robot::forward::forward!(
        inner: pos, prop, sensor, label, read_clock, messaging_allowed, time_passed, next_wake, macro_start, macro_end, pod, servo_count, world, pose, motion,
    );
    fn exec(&mut self, cmd: &Command) -> crate::stop::Timed<RobotError> {
        self.around(Some(cmd), |r| r.exec(cmd))
    }
    fn exec_at(&mut self, cmd: &Command, origin: Span) -> crate::stop::Timed<RobotError> {
        self.around(Some(cmd), |r| r.exec_at(cmd, origin))
    }
    fn exec_native(
        &mut self,
        text: &str,
        parsed: Result<&Command, &Refusal>,
    ) -> crate::stop::Timed<NativeError> {
        self.around(parsed.ok(), |r| r.exec_native(text, parsed))
    }
    fn now_ms(&self) -> i64 {
        let t = self.inner.now_ms();
        self.obs.time(t);
        t
    }
    fn sleep_ms(&mut self, ms: i64) -> crate::stop::Timed {
        let t0 = self.inner.now_ms();
        let r = self.inner.sleep_ms(ms);
        // A robot of a virtual-time scenario sleeps after it returns.
        let now = self.inner.now_ms();
        self.obs.time(if r.is_ok() {
            now.max(t0.saturating_add(ms))
        } else {
            now
        });
        r
    }
    fn stop(&mut self) {
        self.inner.stop();
        self.obs.time(self.inner.now_ms());
    }
    fn waited(&mut self, ms: i64) {
        self.around(None, |r| r.waited(ms))
    }
    fn macro_step(&mut self, name: &str) -> Result<(), RobotError> {
        let r = self.inner.macro_step(name);
        self.report_pose();
        r
    }
    fn reset(&mut self) -> crate::stop::Timed<RobotError> {
        let r = self.around(Some(&Command::Restart), |r| r.reset());
        self.report_pose();
        r
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Mutex;

    use super::*;
    use crate::robot::clock::VirtualClock;
    use crate::robot::command::{Group, PropCmd, Setting, Target};
    use crate::robot::pod::PodConfig;
    use crate::robot::sim::SimRobot;
    use std::task::Poll;

    #[derive(Default)]
    struct Probe {
        samples: Mutex<Vec<(i64, ServoSample)>>,
        time: Mutex<i64>,
    }

    impl Observer for Probe {
        fn time(&self, ms: i64) {
            *self.time.lock().unwrap() = ms;
        }
        fn servo(&self, ms: i64, s: &ServoSample) {
            self.samples.lock().unwrap().push((ms, s.clone()));
        }
    }

    fn robot() -> (ObservedRobot, Arc<Probe>) {
        let probe = Arc::new(Probe::default());
        let sim = SimRobot::new(PodConfig::classic(), Box::new(VirtualClock::new()));
        (ObservedRobot::new(Box::new(sim), probe.clone()), probe)
    }

    fn mv(servo: i64, to: i64) -> Command {
        Command::Move {
            jump: false,
            groups: vec![Group {
                servos: Servos::List(vec![servo]),
                target: Target::To(to),
                at: (),
            }],
        }
    }

    #[test]
    fn a_move_is_sampled_at_twenty_hertz_of_robot_time() {
        let (mut r, probe) = robot();
        // 700 ms: 200 ms accelerating (10000 units/s² up to 2000 units/s),
        // 300 ms cruising, 200 ms braking.
        assert_eq!(r.exec(&mv(1, 1000)), Ok(Poll::Ready(())));
        let samples = probe.samples.lock().unwrap();
        let times: Vec<i64> = samples.iter().map(|(t, _)| *t).collect();
        assert_eq!(times, (0..=14).map(|k| k * 50).collect::<Vec<_>>());
        let (_, first) = &samples[0];
        assert_eq!((first.pos, first.target, first.moving), (0, 1000, true));
        assert_eq!(first.command.as_deref(), Some("move 1 to 1000"));
        let pos: Vec<i64> = samples.iter().map(|(_, s)| s.pos).collect();
        assert_eq!(
            pos,
            [0, 13, 50, 113, 200, 300, 400, 500, 600, 700, 800, 888, 950, 988, 1000]
        );
        assert!(samples[1..14]
            .iter()
            .all(|(_, s)| s.moving && s.command.is_none()));
        let (_, last) = samples.last().unwrap();
        assert_eq!((last.pos, last.target, last.moving), (1000, 1000, false));
        assert_eq!(*probe.time.lock().unwrap(), 700);
    }

    /// Where the straight lines between `samples` (time, position) are at
    /// robot time `t`.
    fn drawn(samples: &[(i64, i64)], t: i64) -> f64 {
        let k = samples
            .partition_point(|&(s, _)| s <= t)
            .clamp(1, samples.len() - 1);
        let ((t1, p1), (t2, p2)) = (samples[k - 1], samples[k]);
        if t2 == t1 {
            return p2 as f64;
        }
        p1 as f64 + (p2 - p1) as f64 * (t - t1) as f64 / (t2 - t1) as f64
    }

    /// Runs `cmds` and checks, for every ms of every motion and each servo
    /// it moves, that the plot of its samples is the simulator's profile:
    /// within what a chord of the 50 ms grid can miss of a ramp's parabola
    /// (a·Δ²/8, and a unit of rounding), with a sample at least every 50 ms.
    fn the_samples_draw_the_profile(setup: &[Command], cmds: &[Command]) {
        let (mut r, probe) = robot();
        for c in setup {
            assert_eq!(r.exec(c), Ok(Poll::Ready(())));
        }
        for cmd in cmds {
            probe.samples.lock().unwrap().clear();
            let t0 = r.now_ms();
            assert_eq!(r.exec(cmd), Ok(Poll::Ready(())));
            let (m, start) = r.motion().map(|(m, s)| (m.clone(), s)).unwrap();
            assert_eq!(start, t0);
            let samples = probe.samples.lock().unwrap().clone();
            for (servo, _) in m.positions_at(0) {
                let s = &r.pod().unwrap().servos[servo];
                let a = (s.accel.max(s.decel) * 1000) as f64;
                let tol = a * 0.05 * 0.05 / 8.0 + 1.0;
                let mine: Vec<(i64, i64)> = samples
                    .iter()
                    .filter(|(_, x)| x.servo == servo + 1)
                    .map(|(t, x)| (*t, x.pos))
                    .collect();
                assert_eq!(mine.first().map(|x| x.0), Some(t0));
                assert_eq!(mine.last().map(|x| x.0), Some(t0 + m.duration_ms()));
                assert!(mine.windows(2).all(|w| w[0].0 < w[1].0), "{mine:?}");
                assert!(mine.windows(2).all(|w| w[1].0 - w[0].0 <= SAMPLE_MS), "{mine:?}");
                for ms in 0..=m.duration_ms() {
                    let truth = m.positions_at(ms).iter().find(|x| x.0 == servo).unwrap().1;
                    let plot = drawn(&mine, t0 + ms);
                    assert!(
                        (plot - truth as f64).abs() <= tol,
                        "{cmd}: servo {} at {ms} ms is at {truth}, drawn at {plot:.1} ({mine:?})",
                        servo + 1
                    );
                }
            }
        }
    }

    fn set(prop: PropCmd, servo: i64, value: i64) -> Command {
        Command::Prop {
            prop,
            servos: Servos::List(vec![servo]),
            value: Setting::Value(value),
        }
    }

    fn moves(jump: bool, targets: &[(i64, i64)]) -> Command {
        Command::Move {
            jump,
            groups: targets
                .iter()
                .map(|&(servo, to)| Group {
                    servos: Servos::List(vec![servo]),
                    target: Target::To(to),
                    at: (),
                })
                .collect(),
        }
    }

    #[test]
    fn the_samples_of_a_move_draw_its_velocity_trapezoid() {
        the_samples_draw_the_profile(
            &[],
            &[
                mv(1, 1000),
                mv(1, -1333),
                moves(false, &[(1, 0), (2, 777)]),
                mv(2, 765),
            ],
        );
    }

    #[test]
    fn the_samples_of_uneven_ramps_a_triangle_and_a_slowed_servo_draw_their_profile() {
        the_samples_draw_the_profile(
            &[
                set(PropCmd::Accel, 1, 3),
                set(PropCmd::Decel, 1, 25),
                set(PropCmd::Maxspd, 2, 7),
            ],
            &[
                mv(1, 1300),
                mv(1, 1250),
                moves(false, &[(1, -200), (2, 400), (3, -90)]),
            ],
        );
    }

    #[test]
    fn the_samples_of_a_jump_draw_each_servo_slewing_to_its_target() {
        the_samples_draw_the_profile(&[], &[moves(true, &[(1, 1200), (2, -300), (3, 600)])]);
    }

    #[test]
    fn a_property_command_reports_what_it_changed() {
        let (mut r, probe) = robot();
        let cmd = Command::Prop {
            prop: PropCmd::Maxspd,
            servos: Servos::List(vec![2, 3]),
            value: Setting::Value(40),
        };
        assert_eq!(r.exec(&cmd), Ok(Poll::Ready(())));
        let samples = probe.samples.lock().unwrap();
        assert_eq!(samples.len(), 2);
        assert!(samples
            .iter()
            .all(|(t, s)| *t == 0 && s.speed == 40 && s.changed == Some("maxspd")));
        assert_eq!(samples[1].1.servo, 3);
    }

    #[test]
    fn a_command_that_does_not_move_has_one_sample_per_servo() {
        let (mut r, probe) = robot();
        assert_eq!(r.exec(&mv(4, 0)), Ok(Poll::Ready(())));
        assert_eq!(r.exec(&Command::Wait { tenths: 3 }), Ok(Poll::Ready(())));
        let samples = probe.samples.lock().unwrap();
        assert_eq!(samples.len(), 1);
        assert_eq!(
            (samples[0].0, samples[0].1.servo, samples[0].1.moving),
            (0, 4, false)
        );
        assert_eq!(*probe.time.lock().unwrap(), 300);
    }
}
