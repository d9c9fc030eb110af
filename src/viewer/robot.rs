//! One robot's topics ([`RobotView`]): the observer a run's robot, output
//! and message link report to, writing what they report to the viewer's
//! channels at robot time (the servos through the viewer's servo writer,
//! [`sampler`](super::sampler)). Channels are made on first use, so a
//! recording has a `/rsx/servo/N` for exactly the servos the program used
//! and an `/rsx/arena` only when there is an arena.

use std::sync::atomic::{AtomicBool, AtomicI64, Ordering};
use std::sync::{Arc, Mutex, OnceLock};
use std::time::Instant;

use foxglove::messages::{log::Level as FoxLevel, Log, SceneUpdate, Timestamp};
use foxglove::{Channel, PartialMetadata, RawChannel};
use serde::Serialize;

use super::sampler::{Job, Outbox};
use super::{nanos, scene, schema, Viewer};
use crate::robot::observe::{Direction, Level, LogLine, Mail, Observer, Run, ServoSample, Training};
use crate::robot::world::{Pose, World};

/// Most points of the robot's path the arena scene draws (the latest).
const PATH_POINTS: usize = 2000;

#[derive(Serialize)]
struct MessageJson<'a> {
    direction: &'static str,
    from: &'a str,
    to: Option<&'a str>,
    kind: &'a str,
    data: &'a serde_json::Value,
    time: i64,
}

#[derive(Serialize)]
struct TrainingJson {
    episode: u64,
    episodes: u64,
    steps: u64,
    episode_steps: u64,
    reward: f64,
}

/// The observer of one robot.
pub struct RobotView {
    viewer: Arc<Viewer>,
    /// `/rsx` or `/rsx/NAME`.
    prefix: String,
    /// The name in log lines.
    name: String,
    /// A robot of a scenario (`/rsx/NAME/...`).
    scenario: bool,
    /// Robot time, ms, as far as it has been reported.
    now: AtomicI64,
    /// The servo writer's jobs, and whether a motion is being streamed.
    servos: Arc<Outbox>,
    streaming: AtomicBool,
    log: Channel<Log>,
    arena: OnceLock<Channel<SceneUpdate>>,
    path: Mutex<Vec<(f64, f64)>>,
    qlearn: OnceLock<Option<Arc<RawChannel>>>,
}

impl RobotView {
    pub(super) fn new(viewer: Arc<Viewer>, name: Option<&str>) -> RobotView {
        let prefix = match name {
            Some(n) => format!("/rsx/{n}"),
            None => "/rsx".to_string(),
        };
        let log = viewer.ctx.channel_builder(format!("{prefix}/log")).build::<Log>();
        let servos = viewer.outbox(prefix.clone());
        RobotView {
            viewer,
            name: name.unwrap_or("rsx").to_string(),
            scenario: name.is_some(),
            prefix,
            now: AtomicI64::new(0),
            servos,
            streaming: AtomicBool::new(false),
            log,
            arena: OnceLock::new(),
            path: Mutex::new(Vec::new()),
            qlearn: OnceLock::new(),
        }
    }

    fn now(&self) -> i64 {
        self.now.load(Ordering::Relaxed)
    }
}

fn write_json(channel: &RawChannel, ms: i64, value: &impl Serialize) {
    if !channel.has_sinks() {
        return;
    }
    if let Ok(bytes) = serde_json::to_vec(value) {
        channel.log_with_meta(&bytes, PartialMetadata::with_log_time(nanos(ms)));
    }
}

/// Robot time as a message's own timestamp.
pub(super) fn stamp(ms: i64) -> Timestamp {
    let ms = u64::try_from(ms).unwrap_or(0);
    Timestamp::new(
        u32::try_from(ms / 1000).unwrap_or(u32::MAX),
        ((ms % 1000) * 1_000_000) as u32,
    )
}

impl Observer for RobotView {
    fn time(&self, ms: i64) {
        self.now.fetch_max(ms, Ordering::Relaxed);
    }

    fn servo(&self, ms: i64, s: &ServoSample) {
        self.servos.push(Job::Sample(ms, s.clone()), false);
    }

    fn started(&self, run: &Run) {
        self.streaming.store(true, Ordering::Relaxed);
        self.servos.push(Job::Started(run.clone(), Instant::now()), true);
    }

    fn ran(&self, run: Run, end: i64) {
        // The end of a streamed motion is shown at once.
        let streamed = self.streaming.swap(false, Ordering::Relaxed);
        self.servos.push(Job::Ran(run, end), streamed);
    }

    fn arena(&self, ms: i64, world: &World, pose: Pose) {
        let channel = self.arena.get_or_init(|| {
            self.viewer
                .ctx
                .channel_builder(format!("{}/arena", self.prefix))
                .build::<SceneUpdate>()
        });
        let Ok(mut path) = self.path.lock() else {
            return;
        };
        if path.len() >= PATH_POINTS {
            path.remove(0);
        }
        path.push((pose.x, pose.y));
        if channel.has_sinks() {
            let update = scene::arena(world, pose, &path, stamp(ms));
            channel.log_with_time(&update, nanos(ms));
        }
    }

    fn log(&self, line: &LogLine<'_>) {
        if !self.log.has_sinks() {
            return;
        }
        let ms = self.now();
        let level = match line.level {
            Level::Debug => FoxLevel::Debug,
            Level::Info => FoxLevel::Info,
            Level::Warning => FoxLevel::Warning,
            Level::Error => FoxLevel::Error,
        };
        let log = Log {
            timestamp: Some(stamp(ms)),
            level: level as i32,
            message: line.text.to_string(),
            name: self.name.clone(),
            file: line.file.unwrap_or_default().to_string(),
            line: line.line,
        };
        self.log.log_with_time(&log, nanos(ms));
    }

    fn message(&self, m: &Mail<'_>) {
        // In a scenario every robot is observed: a message is shown once,
        // by its sender, on the shared `/rsx/messages`.
        if self.scenario && m.direction == Direction::Received {
            return;
        }
        let Some(channel) = self.viewer.messages() else {
            return;
        };
        let json = MessageJson {
            direction: match m.direction {
                Direction::Sent => "sent",
                Direction::Received => "received",
            },
            from: m.from,
            to: m.to,
            kind: m.kind,
            data: m.data,
            time: m.time,
        };
        write_json(channel, self.now(), &json);
    }

    fn training(&self, t: &Training) {
        let channel = self
            .qlearn
            .get_or_init(|| {
                self.viewer
                    .json_channel(&format!("{}/qlearn", self.prefix), &schema::TRAINING)
            })
            .as_ref();
        let Some(channel) = channel else {
            return;
        };
        let json = TrainingJson {
            episode: t.episode,
            episodes: t.episodes,
            steps: t.steps,
            episode_steps: t.episode_steps,
            reward: t.reward,
        };
        write_json(channel, self.now(), &json);
    }
}
