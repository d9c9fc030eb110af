//! `--record FILE.mcap` and `--live HOST:PORT` (docs/viewer.md), through
//! the built binary: recordings read back with the `mcap` crate (channels,
//! schemas, message counts, robot times), complete after every kind of
//! stop; the live server read by a WebSocket client that subscribes to a
//! channel and decodes its binary message frames; destinations that
//! cannot be used are usage errors before the program runs.

use std::collections::BTreeMap;
use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use foxglove::messages::{Log, SceneUpdate};
use foxglove::Decode;

struct Out {
    code: Option<i32>,
    stdout: String,
    stderr: String,
}

fn rsx_in(dir: &Path, args: &[&str], stdin: &str) -> Out {
    let mut child = Command::new(env!("CARGO_BIN_EXE_rsx"))
        .args(args)
        .current_dir(dir)
        .env("NO_COLOR", "1")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("rsx runs");
    {
        use std::io::Write;
        let mut input = child.stdin.take().expect("stdin");
        input.write_all(stdin.as_bytes()).expect("write stdin");
    }
    let out = child.wait_with_output().expect("rsx ends");
    Out {
        code: out.status.code(),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

fn temp_with(files: &[(&str, &str)]) -> tempfile::TempDir {
    let dir = tempfile::tempdir().expect("a temporary directory");
    for (name, text) in files {
        std::fs::write(dir.path().join(name), text).expect("write a file");
    }
    dir
}

/// One message of a recording.
#[derive(Clone, Debug)]
struct Msg {
    topic: String,
    log_time: u64,
    data: Vec<u8>,
}

impl Msg {
    fn ms(&self) -> u64 {
        self.log_time / 1_000_000
    }
    fn json(&self) -> serde_json::Value {
        serde_json::from_slice(&self.data).expect("a JSON message")
    }
    fn log(&self) -> Log {
        Log::decode(&self.data[..]).expect("a foxglove.Log")
    }
}

/// A recording read back: its summary (it must have one: the file was
/// finished) and its messages in log-time order.
struct Recording {
    summary: mcap::Summary,
    messages: Vec<Msg>,
}

impl Recording {
    fn read(path: &Path) -> Recording {
        let bytes = std::fs::read(path).expect("the recording exists");
        let summary = mcap::Summary::read(&bytes)
            .expect("a readable recording")
            .expect("a finished recording has its summary");
        let mut messages: Vec<Msg> = mcap::MessageStream::new(&bytes)
            .expect("a readable recording")
            .map(|m| {
                let m = m.expect("a readable message");
                Msg {
                    topic: m.channel.topic.clone(),
                    log_time: m.log_time,
                    data: m.data.into_owned(),
                }
            })
            .collect();
        messages.sort_by_key(|m| m.log_time);
        Recording { summary, messages }
    }

    /// Topic → (message encoding, schema name, schema encoding).
    fn channels(&self) -> BTreeMap<String, (String, String, String)> {
        self.summary
            .channels
            .values()
            .map(|c| {
                let (name, enc) = c
                    .schema
                    .as_ref()
                    .map(|s| (s.name.clone(), s.encoding.clone()))
                    .unwrap_or_default();
                (c.topic.clone(), (c.message_encoding.clone(), name, enc))
            })
            .collect()
    }

    fn on(&self, topic: &str) -> Vec<Msg> {
        self.messages
            .iter()
            .filter(|m| m.topic == topic)
            .cloned()
            .collect()
    }

    fn log_lines(&self, topic: &str) -> Vec<(u64, i32, String)> {
        self.on(topic)
            .iter()
            .map(|m| {
                let l = m.log();
                (m.ms(), l.level, l.message)
            })
            .collect()
    }
}

const INFO: i32 = 2;
const WARNING: i32 = 3;
const ERROR: i32 = 4;

/// Two moves: 700 ms for servo 1 alone (200 ms accelerating, 300 cruising,
/// 200 braking), then servo 1 and a slowed servo 2 together (servo 1 sets
/// the time: 950 ms, 550 of them cruising).
const ARM: &str =
    "print(\"start\")\nmove 1 to 1000\nmaxspd 2 50\nmove 1 to -500, 2 to 800\nprint(\"done\")\n";

#[test]
fn a_recording_has_each_servo_the_log_their_schemas_and_robot_times() {
    let dir = temp_with(&[("arm.rsx", ARM)]);
    let out = rsx_in(
        dir.path(),
        &["run", "--virtual-time", "--record", "arm.mcap", "arm.rsx"],
        "",
    );
    assert_eq!(out.code, Some(0), "{}", out.stderr);
    assert_eq!(out.stdout, "start\ndone\n");
    let rec = Recording::read(&dir.path().join("arm.mcap"));
    let json = |s: &str| ("json".to_string(), s.to_string(), "jsonschema".to_string());
    let channels = rec.channels();
    assert_eq!(
        channels.keys().collect::<Vec<_>>(),
        ["/rsx/log", "/rsx/servo/1", "/rsx/servo/2"],
        "servos 3 to 6 are never used, there is no arena, no message, no training"
    );
    assert_eq!(channels["/rsx/servo/1"], json("rsx.Servo"));
    assert_eq!(channels["/rsx/log"].0, "protobuf");
    assert_eq!(channels["/rsx/log"].1, "foxglove.Log");
    let stats = rec.summary.stats.as_ref().expect("statistics");
    assert_eq!(stats.message_count as usize, rec.messages.len());

    // Servo 1: the first move sampled every 50 ms of robot time from 0 to
    // 700, then the second from 700 to 1650: its start, 18 samples, its end.
    let s1 = rec.on("/rsx/servo/1");
    let times: Vec<u64> = s1.iter().map(Msg::ms).collect();
    let mut expected: Vec<u64> = (0..=14).map(|k| k * 50).collect();
    expected.extend((14..=33).map(|k| k * 50));
    assert_eq!(times, expected);
    let first = s1[0].json();
    assert_eq!(
        (&first["pos"], &first["target"], &first["speed"], &first["moving"]),
        (&0.into(), &1000.into(), &100.into(), &true.into())
    );
    assert_eq!(first["command"], "move 1 to 1000");
    // The cruise from 200 units at 200 ms to 800 at 500 ms at 2000 units/s
    // (100 units every 50 ms); the end is where it went.
    let pos = |m: &Msg| m.json()["pos"].as_i64().unwrap();
    assert_eq!(
        s1[4..=10].iter().map(pos).collect::<Vec<_>>(),
        [200, 300, 400, 500, 600, 700, 800]
    );
    assert_eq!(s1[14].json()["pos"], 1000);
    assert_eq!(s1.last().unwrap().json()["pos"], -500);
    // Positions along a motion only ever approach the target.
    let along: Vec<i64> = s1[14..].iter().map(pos).collect();
    assert!(along.windows(2).all(|w| w[1] <= w[0]), "{along:?}");

    // Servo 2: the property change (what changed, at 700), then its move:
    // its start, 18 samples, its end.
    let s2 = rec.on("/rsx/servo/2");
    assert_eq!(s2.len(), 21);
    let changed = s2[0].json();
    assert_eq!(
        (changed["changed"].as_str(), &changed["speed"], s2[0].ms()),
        (Some("maxspd"), &50.into(), 700)
    );
    assert_eq!(s2.last().unwrap().json()["pos"], 800);

    assert_eq!(
        rec.log_lines("/rsx/log"),
        [(0, INFO, "start".to_string()), (1650, INFO, "done".to_string())]
    );
}

#[test]
fn a_virtual_run_records_the_timeline_of_the_real_run() {
    let dir = temp_with(&[("arm.rsx", ARM)]);
    let v = rsx_in(
        dir.path(),
        &["run", "--virtual-time", "--record", "v.mcap", "arm.rsx"],
        "",
    );
    let started = Instant::now();
    let r = rsx_in(dir.path(), &["run", "--record", "r.mcap", "arm.rsx"], "");
    assert!(
        started.elapsed() >= Duration::from_millis(1650),
        "the real run takes its time"
    );
    assert_eq!((v.code, r.code), (Some(0), Some(0)), "{}{}", v.stderr, r.stderr);
    let (virt, real) = (
        Recording::read(&dir.path().join("v.mcap")),
        Recording::read(&dir.path().join("r.mcap")),
    );
    // The real run streams its motions while they run (a live view draws
    // them as they move), on the same 20 Hz grid of robot time.
    let shown = |rec: &Recording| -> Vec<(String, u64, Vec<u8>)> {
        rec.messages
            .iter()
            .filter(|m| m.topic.starts_with("/rsx/servo/"))
            .map(|m| (m.topic.clone(), m.log_time, m.data.clone()))
            .collect()
    };
    assert_eq!(shown(&virt), shown(&real));
    assert_eq!(virt.log_lines("/rsx/log"), real.log_lines("/rsx/log"));
}

/// One long move, about 2.2 s of robot time: a slowed servo (500 units/s)
/// crossing 1000 units after a short one.
const LONG_MOVE: &str = "move 1 to 30\nmaxspd 1 25\nmove 1 to 1030\n";

/// The samples of servo 1 during the long move of [`LONG_MOVE`], as (robot
/// time ms, pos), checked to be 20 Hz of robot time: its start, a sample
/// at every multiple of 50 ms while it moves, its end.
fn steady_long_move(rec: &Recording) -> Vec<(u64, i64)> {
    let s1 = rec.on("/rsx/servo/1");
    let start = s1
        .iter()
        .position(|m| m.json()["command"] == "move 1 to 1030")
        .expect("the long move's start");
    let samples: Vec<(u64, i64)> = s1[start..]
        .iter()
        .map(|m| (m.ms(), m.json()["pos"].as_i64().unwrap()))
        .collect();
    let (t0, end) = (samples[0].0, samples.last().unwrap().0);
    assert!(end - t0 >= 2000, "a long move: {samples:?}");
    // Every multiple of 50 ms of robot time strictly inside the move.
    let inside: Vec<u64> = samples[1..samples.len() - 1].iter().map(|s| s.0).collect();
    let grid: Vec<u64> = (t0 / 50 + 1..).map(|k| k * 50).take_while(|&t| t < end).collect();
    assert_eq!(inside, grid, "{samples:?}");
    let steps: Vec<u64> = samples.windows(2).map(|w| w[1].0 - w[0].0).collect();
    assert!(steps.iter().all(|&d| d > 0 && d <= 50), "{steps:?}");
    // Along the move, from 30 to 1030 and never back.
    assert_eq!((samples[0].1, samples.last().unwrap().1), (30, 1030));
    assert!(
        samples.windows(2).all(|w| w[0].1 < w[1].1 || w[1].1 == 1030),
        "{samples:?}"
    );
    // Along the motion, only what the plot needs; where it ends, the whole state.
    let along = s1[start + 1].json();
    assert_eq!(
        (along["moving"].clone(), along.get("command")),
        (true.into(), None)
    );
    assert_eq!(s1.last().unwrap().json()["moving"], false);
    samples
}

#[test]
fn a_long_move_is_sampled_at_twenty_hertz_of_robot_time_in_virtual_time_and_paced() {
    let dir = temp_with(&[("long.rsx", LONG_MOVE)]);
    let v = rsx_in(
        dir.path(),
        &["run", "--virtual-time", "--record", "v.mcap", "long.rsx"],
        "",
    );
    let r = rsx_in(dir.path(), &["run", "--record", "r.mcap", "long.rsx"], "");
    assert_eq!((v.code, r.code), (Some(0), Some(0)), "{}{}", v.stderr, r.stderr);
    let virt = steady_long_move(&Recording::read(&dir.path().join("v.mcap")));
    let real = steady_long_move(&Recording::read(&dir.path().join("r.mcap")));
    assert!(virt.len() >= 42, "{virt:?}");
    assert_eq!(virt, real);
}

#[test]
fn the_trace_and_an_error_are_in_the_log_with_their_levels() {
    let prog = "move 1 to 200\nprint(\"then\")\nmove 1 to 5000\nprint(\"never\")\n";
    let dir = temp_with(&[("bad.rsx", prog)]);
    let out = rsx_in(
        dir.path(),
        &[
            "run",
            "--virtual-time",
            "--trace",
            "--record",
            "bad.mcap",
            "bad.rsx",
        ],
        "",
    );
    assert_eq!(out.code, Some(1), "{}", out.stderr);
    let rec = Recording::read(&dir.path().join("bad.mcap"));
    let logs = rec.on("/rsx/log");
    let levels: Vec<i32> = logs.iter().map(|m| m.log().level).collect();
    // The trace line of the first move (debug), the print, the error.
    assert_eq!(levels, [1, INFO, ERROR], "{:?}", rec.log_lines("/rsx/log"));
    assert!(logs[0].log().message.contains("move 1 to 200"));
    let err = logs[2].log();
    assert!(err.message.contains("out of range"), "{}", err.message);
    assert_eq!((err.file.as_str(), err.line), ("bad.rsx", 3));
}

/// The recording of a run that stopped early: finished, with the stop's
/// line last in the log.
fn stopped_recording(args: &[&str], prog: &str, code: i32) -> (Recording, Out) {
    let dir = temp_with(&[("p.rsx", prog)]);
    let mut all = vec!["run", "--record", "p.mcap"];
    all.extend_from_slice(args);
    all.push("p.rsx");
    let out = rsx_in(dir.path(), &all, "");
    assert_eq!(out.code, Some(code), "{}", out.stderr);
    (Recording::read(&dir.path().join("p.mcap")), out)
}

#[test]
fn a_recording_is_complete_after_a_step_or_time_limit() {
    let endless = "let i = 0\nwhile true do\n  move 1 to i % 100\n  i = i + 1\nend\n";
    let (rec, _) = stopped_recording(&["--virtual-time", "--max-steps", "500"], endless, 1);
    assert!(rec.on("/rsx/servo/1").len() >= 400);
    let last = rec.on("/rsx/log").last().unwrap().log();
    assert_eq!(last.level, ERROR);
    assert!(last.message.contains("steps"), "{}", last.message);

    let slow = "maxspd 1 1\nmove 1 to 1000\n";
    let started = Instant::now();
    let (rec, out) = stopped_recording(&["--timeout", "400"], slow, 1);
    let last = rec.on("/rsx/log").last().unwrap().log();
    assert_eq!(last.level, ERROR);
    assert!(last.message.contains("longer than 400 ms"), "{}", last.message);
    assert!(started.elapsed() < Duration::from_secs(20));
    let servo = rec.on("/rsx/servo/1");
    let end = servo.last().unwrap().json();
    let pos = end["pos"].as_i64().unwrap();
    assert!(
        pos > 0 && pos < 1000,
        "stopped part way, at {pos}: {}",
        out.stderr
    );
    assert!(servo.len() >= 3, "samples up to where it stopped");
    // Where it stopped is the last of them: nothing along the rest of the
    // motion it never made.
    let stopped = servo.last().unwrap();
    assert_eq!(stopped.json()["moving"], false);
    assert!(servo.iter().all(|m| m.log_time <= stopped.log_time));
    let before = servo[servo.len() - 2].json()["pos"].as_i64().unwrap();
    assert!(before <= pos, "{before} then {pos}");
}

#[test]
fn a_recording_is_complete_after_ctrl_c() {
    let dir = temp_with(&[("slow.rsx", "print(\"going\")\nmaxspd 1 1\nmove 1 to 1000\n")]);
    let mut child = Command::new(env!("CARGO_BIN_EXE_rsx"))
        .args(["run", "--record", "slow.mcap", "slow.rsx"])
        .current_dir(dir.path())
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("rsx runs");
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    assert_eq!(line, "going\n");
    std::thread::sleep(Duration::from_millis(300));
    let killed = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130));
    let rec = Recording::read(&dir.path().join("slow.mcap"));
    let logs = rec.log_lines("/rsx/log");
    assert_eq!(
        logs.last().map(|l| (l.1, l.2.as_str())),
        Some((WARNING, "interrupted"))
    );
    let servo = rec.on("/rsx/servo/1");
    let end = servo.last().unwrap();
    let pos = end.json()["pos"].as_i64().unwrap();
    assert!(pos > 0 && pos < 1000, "{pos}");
    assert_eq!(end.json()["moving"], false);
    // Streamed at 20 Hz up to where it stopped, nothing after it.
    assert!(servo.iter().all(|m| m.log_time <= end.log_time));
    assert!(servo.len() >= 4, "{}", servo.len());
}

#[test]
fn a_scenario_records_every_robot_under_its_name_and_each_message_once() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/three_agents");
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("s.mcap");
    let out = rsx_in(
        &dir,
        &[
            "scenario",
            "--virtual-time",
            "--record",
            file.to_str().unwrap(),
            "scenario.toml",
        ],
        "",
    );
    assert_eq!(out.code, Some(0), "{}", out.stderr);
    let rec = Recording::read(&file);
    let channels = rec.channels();
    for topic in [
        "/rsx/A1/log",
        "/rsx/A2/log",
        "/rsx/A3/log",
        "/rsx/A3/arena",
        "/rsx/messages",
    ] {
        assert!(channels.contains_key(topic), "{topic} in {:?}", channels.keys());
    }
    assert!(channels.keys().any(|t| t.starts_with("/rsx/A3/servo/")));
    assert!(!channels.contains_key("/rsx/log"), "no unprefixed robot topics");
    // Every message the log shows, once, at its sender's robot time.
    let sent: Vec<(u64, String, String)> = out
        .stdout
        .lines()
        .filter_map(|l| {
            let (time, rest) = l.strip_prefix('[')?.split_once("s] ")?;
            let (from, msg) = rest.split_once("  -> ")?;
            let kind = msg.split_whitespace().nth(1)?;
            let ms = (time.trim().parse::<f64>().ok()? * 1000.0).round() as u64;
            Some((ms, from.trim().to_string(), kind.to_string()))
        })
        .collect();
    assert_eq!(sent.len(), 15, "{}", out.stdout);
    let mut recorded: Vec<(u64, String, String)> = rec
        .on("/rsx/messages")
        .iter()
        .map(|m| {
            let j = m.json();
            assert_eq!(j["direction"], "sent");
            (
                m.ms(),
                j["from"].as_str().unwrap().to_string(),
                j["kind"].as_str().unwrap().to_string(),
            )
        })
        .collect();
    let mut sent_sorted = sent.clone();
    sent_sorted.sort();
    recorded.sort();
    assert_eq!(recorded, sent_sorted);
    // The printed lines are in each robot's log.
    let a2 = rec.log_lines("/rsx/A2/log");
    assert_eq!(
        a2.last().map(|l| (l.0, l.2.as_str())),
        Some((12_000, "sent 6 ticks"))
    );
}

#[test]
fn a_halted_scenario_leaves_a_complete_recording() {
    let waits = "msg.expect(\"B\", \"never\", 1000)\nprint(\"not here\")\n";
    let dir = temp_with(&[
        ("a.rsx", &format!("import msg\n{waits}")),
        ("b.rsx", "move 1 to 300\n"),
        (
            "s.toml",
            "[[robot]]\nname = \"A\"\nprogram = \"a.rsx\"\n\n[[robot]]\nname = \"B\"\nprogram = \"b.rsx\"\n",
        ),
    ]);
    let out = rsx_in(
        dir.path(),
        &["scenario", "--virtual-time", "--record", "h.mcap", "s.toml"],
        "",
    );
    assert_eq!(out.code, Some(3), "{}{}", out.stdout, out.stderr);
    let rec = Recording::read(&dir.path().join("h.mcap"));
    let kinds: Vec<String> = rec
        .on("/rsx/messages")
        .iter()
        .map(|m| m.json()["kind"].as_str().unwrap().to_string())
        .collect();
    assert_eq!(kinds, ["warning", "task_failure", "halt"]);
    let last = rec.log_lines("/rsx/A/log").pop().unwrap();
    assert_eq!(last.1, WARNING);
    assert!(last.2.starts_with("halted: "), "{}", last.2);
    assert_eq!(rec.on("/rsx/B/servo/1").last().unwrap().json()["pos"], 300);
}

#[test]
fn the_arena_scene_follows_the_walker() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("w.mcap");
    let out = rsx_in(
        &dir,
        &[
            "run",
            "--virtual-time",
            "--record",
            file.to_str().unwrap(),
            "walker.rsx",
        ],
        "",
    );
    assert_eq!(out.code, Some(0), "{}", out.stderr);
    let rec = Recording::read(&file);
    assert_eq!(rec.channels()["/rsx/arena"].1, "foxglove.SceneUpdate");
    let scenes = rec.on("/rsx/arena");
    assert!(
        scenes.len() > 50,
        "one update per step and turn: {}",
        scenes.len()
    );
    let robot_at = |m: &Msg| {
        let u = SceneUpdate::decode(&m.data[..]).unwrap();
        let ids: Vec<&str> = u.entities.iter().map(|e| e.id.as_str()).collect();
        assert_eq!(ids, ["floor", "landmarks", "path", "robot"]);
        let p = u.entities[3].arrows[0].pose.unwrap().position.unwrap();
        (p.x, p.y)
    };
    // It starts on the origin (0.2, 0.2) and ends back there, having been
    // elsewhere; scene times only move on.
    let first = robot_at(&scenes[0]);
    assert!(
        (first.0 - 0.2).abs() < 1e-9 && (first.1 - 0.2).abs() < 1e-9,
        "{first:?}"
    );
    assert!(scenes.iter().any(|m| robot_at(m).0 > 1.0));
    assert!(scenes.windows(2).all(|w| w[0].log_time <= w[1].log_time));
}

#[test]
fn training_progress_is_recorded() {
    let prog = "import qlearn\nlet R = qlearn.rooms({\"A\": [\"B\"], \"B\": [\"A\", \"C\"], \"C\": [\"B\"]}, \"C\")\nlet Q = qlearn.train(R, \"C\", 0.8, 20000)\nprint(qlearn.path(Q, \"A\", \"C\"))\n";
    let dir = temp_with(&[("q.rsx", prog)]);
    let out = rsx_in(
        dir.path(),
        &["run", "--virtual-time", "--record", "q.mcap", "q.rsx"],
        "",
    );
    assert_eq!(out.code, Some(0), "{}", out.stderr);
    let rec = Recording::read(&dir.path().join("q.mcap"));
    assert_eq!(rec.channels()["/rsx/qlearn"].1, "rsx.Training");
    let ticks: Vec<serde_json::Value> = rec.on("/rsx/qlearn").iter().map(Msg::json).collect();
    assert!(ticks.len() >= 2, "{ticks:?}");
    let episodes: Vec<u64> = ticks.iter().map(|t| t["episode"].as_u64().unwrap()).collect();
    assert!(episodes.windows(2).all(|w| w[0] <= w[1]), "{episodes:?}");
    let last = ticks.last().unwrap();
    assert_eq!(
        (last["episode"].as_u64(), last["episodes"].as_u64()),
        (Some(20000), Some(20000))
    );
    assert!(last["steps"].as_u64().unwrap() >= 20000);
    // Reaching the goal is worth 100 in `rooms`.
    assert!(last["reward"].as_f64().unwrap() >= 100.0, "{last}");
}

#[test]
fn the_repl_records_its_session() {
    let dir = temp_with(&[]);
    let out = rsx_in(
        dir.path(),
        &["repl", "--virtual-time", "--record", "r.mcap"],
        "move 2 to 400\nprint(\"hi\")\nmove 2 to 9999\n:quit\n",
    );
    // Piped, a session with a failed entry exits 1.
    assert_eq!(out.code, Some(1), "{}", out.stderr);
    let rec = Recording::read(&dir.path().join("r.mcap"));
    assert_eq!(rec.on("/rsx/servo/2").last().unwrap().json()["pos"], 400);
    let logs = rec.log_lines("/rsx/log");
    assert!(logs.iter().any(|l| l.1 == INFO && l.2 == "hi"), "{logs:?}");
    assert!(
        logs.iter().any(|l| l.1 == ERROR && l.2.contains("out of range")),
        "{logs:?}"
    );
}

#[test]
fn a_destination_that_cannot_be_used_is_a_usage_error_before_the_program_runs() {
    let dir = temp_with(&[("p.rsx", "print(\"ran\")\n")]);
    let taken = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let busy = taken.local_addr().unwrap().to_string();
    for args in [
        &["run", "--virtual-time", "--record", "no/such/dir/x.mcap", "p.rsx"][..],
        &["run", "--virtual-time", "--record", ".", "p.rsx"],
        &["run", "--virtual-time", "--live", &busy, "p.rsx"],
        &["run", "--virtual-time", "--live", "not an address", "p.rsx"],
        &["repl", "--virtual-time", "--record", "no/such/dir/x.mcap"],
    ] {
        let out = rsx_in(dir.path(), args, "print(\"ran\")\n");
        assert_eq!(out.code, Some(2), "{args:?}: {}", out.stderr);
        assert!(out.stderr.starts_with("error: "), "{args:?}: {}", out.stderr);
        assert!(!out.stdout.contains("ran"), "{args:?} ran the program");
    }
    let sc = temp_with(&[
        ("s.toml", "[[robot]]\nname = \"A\"\nprogram = \"p.rsx\"\n"),
        ("p.rsx", "print(\"ran\")\n"),
    ]);
    let out = rsx_in(
        sc.path(),
        &["scenario", "--virtual-time", "--live", &busy, "s.toml"],
        "",
    );
    assert_eq!(out.code, Some(2), "{}", out.stderr);
    assert!(!out.stdout.contains("ran"));
}

/// A child process killed when the test ends, however it ends.
struct Running(Child);

impl Drop for Running {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

#[test]
fn the_live_view_serves_a_subscribed_servo_as_binary_frames() {
    use foxglove::ws_protocol::server::ServerMessage;
    use tungstenite::client::IntoClientRequest;
    use tungstenite::Message;

    let prog = "print(\"up\")\nfor i = 1 to 20 do\n  move 1 to 800\n  move 1 to -800\nend\n";
    let dir = temp_with(&[("live.rsx", prog)]);
    let mut child = Running(
        Command::new(env!("CARGO_BIN_EXE_rsx"))
            .args(["run", "--live", "127.0.0.1:0", "live.rsx"])
            .current_dir(dir.path())
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("rsx runs"),
    );
    let mut err = BufReader::new(child.0.stderr.take().unwrap());
    let mut line = String::new();
    err.read_line(&mut line).unwrap();
    let url = line
        .trim()
        .strip_prefix("live: Foxglove WebSocket server on ")
        .unwrap_or_else(|| panic!("the address on stderr: {line}"))
        .to_string();
    assert!(url.starts_with("ws://127.0.0.1:"), "{url}");
    let mut request = url.as_str().into_client_request().unwrap();
    request
        .headers_mut()
        .insert("sec-websocket-protocol", "foxglove.sdk.v1".parse().unwrap());
    let (mut ws, _) = tungstenite::connect(request).expect("the live server answers");
    if let tungstenite::stream::MaybeTlsStream::Plain(s) = ws.get_ref() {
        s.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
    }
    let subscribe = |id: u64| {
        let sub = serde_json::json!({
            "op": "subscribe",
            "subscriptions": [{"id": 7, "channelId": id}],
        });
        Message::text(sub.to_string())
    };
    let deadline = Instant::now() + Duration::from_secs(30);
    let mut channel = None;
    let mut samples: Vec<(u64, serde_json::Value)> = Vec::new();
    let mut arrived: Vec<Instant> = Vec::new();
    while samples.len() < 30 {
        assert!(Instant::now() < deadline, "no servo frames in time");
        match ws.read().expect("a frame") {
            Message::Text(text) => match ServerMessage::parse_json(text.as_str()) {
                Ok(ServerMessage::Advertise(ad)) => {
                    for c in &ad.channels {
                        if c.topic == "/rsx/servo/1" {
                            assert_eq!(c.encoding, "json");
                            assert_eq!(c.schema_name, "rsx.Servo");
                            channel = Some(c.id);
                            ws.send(subscribe(c.id)).unwrap();
                        }
                    }
                }
                // A channel advertised a moment ago may not be known to
                // the connection yet: ask again.
                Ok(ServerMessage::Status(st)) if st.message.starts_with("Unknown channel ID") => {
                    std::thread::sleep(Duration::from_millis(50));
                    ws.send(subscribe(channel.expect("a channel was advertised")))
                        .unwrap();
                }
                _ => {}
            },
            Message::Binary(bytes) => {
                if let Ok(ServerMessage::MessageData(m)) = ServerMessage::parse_binary(&bytes) {
                    assert_eq!(m.subscription_id, 7);
                    let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
                    samples.push((m.log_time / 1_000_000, v));
                    arrived.push(Instant::now());
                }
            }
            _ => {}
        }
    }
    assert!(channel.is_some());
    assert!(samples.iter().all(|(_, v)| v["servo"] == 1));
    // Live, at 20 Hz of robot time along the motion.
    let times: Vec<u64> = samples.iter().map(|(t, _)| *t).collect();
    assert!(times.windows(2).all(|w| w[0] <= w[1]), "{times:?}");
    assert!(
        times.windows(2).filter(|w| w[1] - w[0] == 50).count() >= 20,
        "{times:?}"
    );
    let positions: Vec<i64> = samples.iter().map(|(_, v)| v["pos"].as_i64().unwrap()).collect();
    assert!(positions.iter().all(|p| (-800..=800).contains(p)));
    assert!(
        positions.iter().any(|&p| p != 800 && p != -800),
        "intermediate positions"
    );
    // Streamed while the servo moves: the samples along a motion come as
    // robot time reaches them, not all at once when it has ended.
    let (mut robot, mut wall, mut pairs) = (0u64, Duration::ZERO, 0);
    for k in 1..samples.len() {
        let ((t1, a), (t2, b)) = (&samples[k - 1], &samples[k]);
        let along = |v: &serde_json::Value| v["moving"] == true && v.get("command").is_none();
        if along(a) && along(b) && a["target"] == b["target"] {
            robot += t2 - t1;
            wall += arrived[k] - arrived[k - 1];
            pairs += 1;
        }
    }
    assert!(pairs >= 15, "{times:?}");
    assert!(
        wall.as_millis() as u64 * 2 >= robot,
        "{pairs} samples along motions {robot} ms of robot time apart came within {wall:?}"
    );
}

#[test]
fn the_layout_shows_topics_rsx_writes() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("editors/foxglove/rsx.json");
    let layout: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let configs = layout["configById"].as_object().unwrap();
    // Every panel of the arrangement is configured, and the four kinds
    // the docs promise are there.
    fn panels(node: &serde_json::Value, out: &mut Vec<String>) {
        match node {
            serde_json::Value::String(id) => out.push(id.clone()),
            serde_json::Value::Object(m) => {
                for key in ["first", "second"] {
                    if let Some(n) = m.get(key) {
                        panels(n, out);
                    }
                }
            }
            _ => {}
        }
    }
    let mut ids = Vec::new();
    panels(&layout["layout"], &mut ids);
    ids.sort();
    let mut configured: Vec<String> = configs.keys().cloned().collect();
    configured.sort();
    assert_eq!(ids, configured);
    let kinds: Vec<&str> = ids.iter().map(|id| id.split('!').next().unwrap()).collect();
    assert_eq!(kinds, ["3D", "Plot", "RawMessages", "RosOut"]);
    // Their topics are rsx's.
    let rsx_topic = |t: &str| {
        ["/rsx/log", "/rsx/arena", "/rsx/messages", "/rsx/qlearn"].contains(&t)
            || t.strip_prefix("/rsx/servo/")
                .is_some_and(|n| n.parse::<u32>().is_ok())
    };
    let mut topics: Vec<String> = Vec::new();
    for (id, c) in configs {
        match id.split('!').next().unwrap() {
            "Plot" => {
                for p in c["paths"].as_array().unwrap() {
                    let v = p["value"].as_str().unwrap();
                    let (topic, field) = v.split_once('.').unwrap();
                    assert_eq!(field, "pos");
                    topics.push(topic.to_string());
                }
            }
            "3D" => topics.extend(c["topics"].as_object().unwrap().keys().cloned()),
            "RosOut" => topics.push(c["topicToRender"].as_str().unwrap().to_string()),
            "RawMessages" => topics.push(c["topicPath"].as_str().unwrap().to_string()),
            other => panic!("unexpected panel {other}"),
        }
    }
    assert!(topics.iter().all(|t| rsx_topic(t)), "{topics:?}");
    assert!(topics.contains(&"/rsx/servo/1".to_string()) && topics.contains(&"/rsx/arena".to_string()));
}

/// A virtual Nexus (`rsx nexus`) on a free loopback port, stopped when
/// dropped.
struct Nexus(Child, u16);

impl Nexus {
    fn start() -> Nexus {
        let port = std::net::TcpListener::bind("127.0.0.1:0")
            .and_then(|l| l.local_addr())
            .map(|a| a.port())
            .expect("a free port");
        let pod = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/arm.toml");
        let child = Command::new(env!("CARGO_BIN_EXE_rsx"))
            .args(["nexus", "--listen", &format!("127.0.0.1:{port}")])
            .args(["--pods", "2", "--serial", "TEST0000042", "--pod", pod])
            .stderr(Stdio::null())
            .spawn()
            .expect("the virtual Nexus starts");
        let nexus = Nexus(child, port);
        let end = Instant::now() + Duration::from_secs(20);
        while std::net::TcpStream::connect(("127.0.0.1", port)).is_err() {
            assert!(Instant::now() < end, "the virtual Nexus listens");
            std::thread::sleep(Duration::from_millis(50));
        }
        nexus
    }
}

impl Drop for Nexus {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

#[test]
fn a_nexus_target_records_the_servo_states_it_reports() {
    let nexus = Nexus::start();
    let dir = temp_with(&[(
        "arm.rsx",
        "move 1 to 100, 2 by 50\nmaxspd 1 30\nmove 1 to 300\nprint(pos(1))\n",
    )]);
    let target = format!("nexus://127.0.0.1:{}?usbor=TEST0000042&pod=2", nexus.1);
    let out = rsx_in(
        dir.path(),
        &["run", "--target", &target, "--record", "nx.mcap", "arm.rsx"],
        "",
    );
    assert_eq!(out.code, Some(0), "{}", out.stderr);
    assert_eq!(out.stdout, "300\n");
    let rec = Recording::read(&dir.path().join("nx.mcap"));
    let state = |m: &Msg| {
        let j = m.json();
        let n = |k: &str| j[k].as_i64().unwrap_or(i64::MIN);
        (
            n("pos"),
            n("target"),
            n("speed"),
            j["moving"] == true,
            j["command"].as_str().map(String::from),
        )
    };
    let s1: Vec<_> = rec.on("/rsx/servo/1").iter().map(state).collect();
    let cmd = |s: &str| Some(s.to_string());
    // Each command: the reported state when it starts, heading for its
    // target, and when it has ended (the arm's maxspd is 150).
    let mut want = vec![
        (0, 100, 150, true, cmd("move 1 to 100, 2 by 50")),
        (100, 100, 150, false, None),
        (100, 100, 150, false, cmd("maxspd 1 30")),
        (100, 100, 30, false, None),
        (100, 300, 30, true, cmd("move 1 to 300")),
        (300, 300, 30, false, None),
    ];
    if s1.len() + 1 == want.len() {
        // On a loaded machine the Nexus may report the new speed only with
        // the next command: the end of `maxspd` then looks like its start
        // and is not published again (a sample is published on a change).
        want.remove(3);
    }
    assert_eq!(s1, want);
    let s2: Vec<_> = rec.on("/rsx/servo/2").iter().map(state).collect();
    assert_eq!(
        s2,
        [
            (0, 50, 100, true, cmd("move 1 to 100, 2 by 50")),
            (50, 50, 100, false, None)
        ]
    );
    let times: Vec<u64> = rec.on("/rsx/servo/1").iter().map(Msg::ms).collect();
    assert!(times.windows(2).all(|w| w[0] <= w[1]), "{times:?}");
    assert!(
        times.last() > times.first(),
        "the moves take robot time: {times:?}"
    );
}
