//! Fleet benchmark (`cargo bench --bench fleet`): N robots, each a real
//! `rsx run` process, report their position at 10 Hz of robot time for 30 s
//! (`--report-every 100`, a program that does `synchronize(100)` in a
//! loop), through the embedded hub (`rsx hub`, its own process) and through
//! Mosquitto (started here on a free port; the Debian package `mosquitto`
//! must be installed). Every report is a broadcast; a robot receives the
//! others' reports only once it waits for messages (docs/messaging.md), so
//! these robots, which never do, receive none, while an observer in this
//! process receives them all. With `readers` every robot also takes every
//! message that came each turn (`msg.recv(0)` until there is none), so
//! each receives every other robot's reports: N² deliveries a second.
//! The observer measures:
//!
//! - delivered/s at the observer, lost reports (each robot sends exactly
//!   one per loop turn: a robot time missing at the observer is lost),
//!   duplicates (a robot time seen twice);
//! - one-way latency p50/p99: a report's arrival time minus its robot time
//!   is its latency plus how far the robot's time has fallen behind the
//!   wall clock so far (robot time is paced to the wall clock, and time
//!   spent computing or waking up late is not made up for, so that lag
//!   only grows); over the smallest such difference of the robot's later
//!   reports it is the delay beyond the fastest report (1 ms resolution);
//! - the steady p99: the same over the reports that arrived while every
//!   robot was on (from the first report of the last robot to join to
//!   the last report of the first robot to end), without the join storm
//!   (N robots starting, every join announced to every other) and the
//!   leaving at the end;
//! - lag: the most a robot's time fell behind the wall clock over the run
//!   (a robot holding its 10 Hz has none);
//! - dead robots (a process that did not end with exit code 0) and the
//!   peak memory (VmHWM) of the hub or broker process.
//!
//! Goals (200 robots): nothing lost, no robot dead, p99 under 100 ms on the
//! hub and under 250 ms on Mosquitto, every robot holding its 10 Hz (lag
//! under one period); a MISSED goal fails the bench (exit code 1, after
//! every run has printed its figures). A robot that cannot join is dead
//! (its program asserts `winsock()`). `FLEET_WHY=1` also prints where the
//! losses are: each robot's missing reports, what the observer's link
//! dropped, the reports robots did not send (link down, `msg.stats()`),
//! the hub's log of leaves and drops.
//!
//! `cargo bench --bench fleet -- hub mosquitto 50 100 200 --secs 30` (the
//! defaults); name only the carriers or counts to run fewer; add `readers`
//! for robots that read every report (the goals are for those that do not).

use std::collections::{BTreeMap, BTreeSet};
use std::net::{TcpListener, TcpStream};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::task::Poll;
use std::time::{Duration, Instant};

use rsx::net::link::Link;
use rsx::net::HaltSignal;

const RSX: &str = env!("CARGO_BIN_EXE_rsx");

/// A robot holds its 10 Hz when its time falls less than one period
/// behind the wall clock over the run.
const LAG_MAX: f64 = 100.0;

/// A child process that is killed when dropped.
struct Killer(Child);

impl Drop for Killer {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// `FLEET_WHY=1`: print where the losses are.
fn why_mode() -> bool {
    std::env::var_os("FLEET_WHY").is_some()
}

fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .map(|a| a.port())
        .expect("a free port")
}

fn wait_listening(addr: &str, what: &str) {
    let end = Instant::now() + Duration::from_secs(10);
    while TcpStream::connect(addr).is_err() {
        assert!(Instant::now() < end, "{what} does not listen on {addr}");
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// The command that starts the hub or the broker: in a session of its own
/// (`setsid`, when there is one), as it would run on a machine of its own.
/// Linux groups a session's processes for the scheduler (autogroup), so in
/// the bench's session the one thread of the hub or of Mosquitto would get
/// a share of the CPU beside 200 robot processes (measured: Mosquitto
/// runnable, using 4 % of a core, its sockets 1.4 MB behind), and the bench
/// would measure how the robots starve it.
fn server(exe: &str) -> Command {
    let setsid = ["/usr/bin/setsid", "/bin/setsid"]
        .into_iter()
        .find(|p| std::path::Path::new(p).is_file());
    match setsid {
        // setsid runs the program in place (same process id) when, as
        // here, it is not a process group leader.
        Some(s) => {
            let mut c = Command::new(s);
            c.arg(exe);
            c
        }
        None => Command::new(exe),
    }
}

/// The hub as its own process; its address.
fn hub(robots: usize, dir: &std::path::Path) -> (Killer, String) {
    let addr = format!("127.0.0.1:{}", free_port());
    let log = std::fs::File::create(dir.join("hub.log")).expect("the hub's log is created");
    let child = server(RSX)
        .args([
            "hub",
            "--listen",
            &addr,
            "--max-robots",
            &(robots + 8).to_string(),
        ])
        .stdout(Stdio::null())
        .stderr(log)
        .spawn()
        .expect("rsx hub starts");
    wait_listening(&addr, "the hub");
    (Killer(child), addr)
}

/// Mosquitto on a free port; its `mqtt://` address.
fn mosquitto(dir: &std::path::Path) -> (Killer, String) {
    let exe = [
        "/usr/sbin/mosquitto",
        "/usr/bin/mosquitto",
        "/usr/local/sbin/mosquitto",
    ]
    .into_iter()
    .find(|p| std::path::Path::new(p).is_file())
    .unwrap_or_else(|| panic!("mosquitto is not installed (Debian package `mosquitto`)"));
    let port = free_port();
    let conf = dir.join("m.conf");
    std::fs::write(
        &conf,
        format!(
            "listener {port} 127.0.0.1\nallow_anonymous true\nset_tcp_nodelay true\nmax_packet_size 66560\nsys_interval 1\n"
        ),
    )
    .expect("the broker's config is written");
    let child = server(exe)
        .arg("-c")
        .arg(&conf)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("mosquitto starts");
    wait_listening(&format!("127.0.0.1:{port}"), "mosquitto");
    (Killer(child), format!("mqtt://127.0.0.1:{port}/fleet"))
}

/// Peak resident memory of a process, in MiB.
fn peak_mib(pid: u32) -> f64 {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.split_whitespace().next())
        .and_then(|kb| kb.parse::<f64>().ok())
        .map_or(0.0, |kb| kb / 1024.0)
}

fn percentile(v: &mut [f64], p: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(((v.len().max(1) - 1) as f64 * p) as usize)
        .copied()
        .unwrap_or(0.0)
}

/// What the observer saw: (robot, robot time, arrival in ms since the start).
type Seen = Vec<(String, i64, f64)>;

struct Run {
    delivered_per_s: f64,
    lost: usize,
    duplicates: usize,
    dead: usize,
    p50: f64,
    p99: f64,
    /// p99 while every robot was on (see the module's doc).
    steady_p99: f64,
    peak_mib: f64,
    /// The most a robot's time fell behind the wall clock, ms.
    lag: f64,
}

fn observe(
    mut link: Box<dyn Link + Send>,
    start: Instant,
    done: Arc<AtomicBool>,
) -> std::thread::JoinHandle<(Seen, rsx::net::inbox::Stats)> {
    std::thread::spawn(move || {
        let mut seen = Seen::new();
        let mut quiet_since: Option<Instant> = None;
        loop {
            match link.recv(200) {
                Ok(Poll::Ready((Some(m), _))) => {
                    quiet_since = None;
                    if m.kind == "position" {
                        seen.push((m.from, m.time, start.elapsed().as_secs_f64() * 1000.0));
                    }
                }
                // A TCP link never says Pending; it would be nothing yet.
                Ok(Poll::Ready((None, _)) | Poll::Pending) | Err(_) => {
                    if done.load(Ordering::Relaxed) {
                        // The robots are done: what is still on the way
                        // arrives within a second.
                        let q = *quiet_since.get_or_insert_with(Instant::now);
                        if q.elapsed() > Duration::from_secs(1) {
                            return (seen, link.stats());
                        }
                    }
                }
            }
        }
    })
}

/// A robot process; what it prints goes to NAME.out and NAME.err in `dir`
/// (a pipe nobody reads until the end would stop a robot that says much).
fn robot(addr: &str, name: &str, file: &std::path::Path, dir: &std::path::Path) -> Child {
    let out = std::fs::File::create(dir.join(format!("{name}.out"))).expect("a robot's output file");
    let err = std::fs::File::create(dir.join(format!("{name}.err"))).expect("a robot's error file");
    Command::new(RSX)
        .args(["run", "--robot", name, "--hub", addr, "--report-every", "100"])
        .arg(file)
        .stdout(out)
        .stderr(err)
        .spawn()
        .expect("a robot starts")
}

fn fleet(carrier: &str, n: usize, secs: u64, readers: bool) -> Run {
    let dir = tempfile::tempdir().expect("a temporary directory");
    let steps = secs * 10;
    let file = dir.path().join("reporter.rsx");
    let read = if readers {
        "  while msg.recv(0) != nil do\n  end\n"
    } else {
        ""
    };
    std::fs::write(
        &file,
        format!("import msg\nassert(winsock(), msg.last_error())\nfor i = 1 to {steps} do\n  synchronize(100)\n{read}end\nprint(msg.stats())\n"),
    )
    .expect("the robot program is written");
    let (server, addr) = match carrier {
        "hub" => hub(n, dir.path()),
        _ => mosquitto(dir.path()),
    };
    let observer: Box<dyn Link + Send> = match carrier {
        "hub" => Box::new(
            rsx::net::client::TcpLink::connect(&addr, "OBS", None, HaltSignal::default())
                .expect("the observer joins"),
        ),
        _ => {
            let url = match rsx::net::url::parse(&addr, None) {
                Ok(rsx::net::url::HubAddr::Mqtt(u)) => u,
                other => panic!("bad broker URL: {other:?}"),
            };
            Box::new(
                rsx::net::mqtt::MqttLink::connect(&url, "OBS", HaltSignal::default())
                    .expect("the observer joins"),
            )
        }
    };
    // The broker's own count of messages it dropped (a client's queue
    // full), when the Mosquitto clients are installed.
    let sys = (why_mode() && carrier != "hub")
        .then(|| {
            let port = addr.rsplit(':').next()?.split('/').next()?.to_string();
            let out = std::fs::File::create(dir.path().join("sys.txt")).ok()?;
            Command::new("mosquitto_sub")
                .args(["-p", &port, "-v", "-t", "$SYS/broker/publish/messages/dropped"])
                .stdout(out)
                .stderr(Stdio::null())
                .spawn()
                .ok()
                .map(Killer)
        })
        .flatten();
    let start = Instant::now();
    let done = Arc::new(AtomicBool::new(false));
    let seen = observe(observer, start, done.clone());
    let mut robots = Vec::new();
    for i in 0..n {
        robots.push(robot(&addr, &format!("R{i}"), &file, dir.path()));
        // A fleet does not start in one instant.
        std::thread::sleep(Duration::from_millis(5));
    }
    let failures = Arc::new(Mutex::new(Vec::<String>::new()));
    let mut dead = 0;
    for (i, mut r) in robots.into_iter().enumerate() {
        let status: ExitStatus = r.wait().expect("a robot ends");
        if !status.success() {
            dead += 1;
            let err = std::fs::read_to_string(dir.path().join(format!("R{i}.err"))).unwrap_or_default();
            if let Ok(mut f) = failures.lock() {
                f.push(format!("R{i}: {status}: {}", err.lines().last().unwrap_or("")));
            }
        }
    }
    done.store(true, Ordering::Relaxed);
    let peak = peak_mib(server.0.id());
    let (seen, obs_stats) = seen.join().expect("the observer ends");
    drop(sys);
    drop(server);
    let why = why_mode();
    if let Ok(sys) = std::fs::read_to_string(dir.path().join("sys.txt")) {
        eprintln!("  broker: {}", sys.lines().last().unwrap_or("(no $SYS count)"));
    }
    if why {
        eprintln!("  observer: {obs_stats:?}");
        let (mut sent, mut missed) = (0, 0);
        for i in 0..n {
            let out = std::fs::read_to_string(dir.path().join(format!("R{i}.out"))).unwrap_or_default();
            let count = |key: &str| -> u64 {
                out.split(&format!("\"{key}\": "))
                    .nth(1)
                    .and_then(|r| r.split([',', '}']).next())
                    .and_then(|v| v.trim().parse().ok())
                    .unwrap_or(0)
            };
            sent += count("reports");
            missed += count("reports_missed");
        }
        eprintln!("  robots: {sent} reports sent, {missed} due while their link was down");
        for i in 0..n {
            let p = dir.path().join(format!("R{i}"));
            let out = std::fs::read_to_string(p.with_extension("out")).unwrap_or_default();
            let err = std::fs::read_to_string(p.with_extension("err")).unwrap_or_default();
            if !err.trim().is_empty() || !out.contains("\"reports_missed\": 0") {
                eprintln!("  R{i}: {} | {}", out.trim(), err.trim().replace('\n', " / "));
            }
        }
        if let Ok(log) = std::fs::read_to_string(dir.path().join("hub.log")) {
            for line in log.lines().filter(|l| !l.contains(" joined from ")).take(20) {
                eprintln!("  hub: {line}");
            }
        }
    }
    if let Ok(f) = failures.lock() {
        for line in f.iter().take(5) {
            eprintln!("  dead: {line}");
        }
    }
    if why {
        let mut per_s = BTreeMap::<u64, usize>::new();
        for (_, _, at) in &seen {
            *per_s.entry((*at / 1000.0) as u64).or_default() += 1;
        }
        eprintln!(
            "  arrivals per second at the observer: {:?}",
            per_s.values().collect::<Vec<_>>()
        );
    }
    let mut by_robot: BTreeMap<&str, Vec<(i64, f64)>> = BTreeMap::new();
    for (from, time, at) in &seen {
        by_robot.entry(from).or_default().push((*time, *at));
    }
    // While every robot was on: from the last robot's first report to
    // the first robot's last one.
    let on_from = by_robot
        .values()
        .map(|r| r.iter().map(|(_, at)| *at).fold(f64::INFINITY, f64::min))
        .fold(0.0, f64::max);
    let on_to = by_robot
        .values()
        .map(|r| r.iter().map(|(_, at)| *at).fold(0.0, f64::max))
        .fold(f64::INFINITY, f64::min);
    let (mut lost, mut duplicates) = (0, 0);
    let mut lat = Vec::new();
    let mut steady = Vec::new();
    let mut lags = Vec::new();
    for i in 0..n {
        let name = format!("R{i}");
        let reports = by_robot.get(name.as_str()).map(Vec::as_slice).unwrap_or(&[]);
        let distinct: BTreeSet<i64> = reports.iter().map(|(t, _)| *t).collect();
        lost += (steps as usize).saturating_sub(distinct.len());
        if why && distinct.len() < steps as usize {
            let missing: Vec<i64> = (1..=steps as i64)
                .map(|i| i * 100)
                .filter(|t| !distinct.contains(t))
                .take(12)
                .collect();
            eprintln!("  {name} lost {}: {missing:?}", steps as usize - distinct.len());
        }
        duplicates += reports.len() - distinct.len();
        let mut by_time: Vec<(i64, f64)> = reports.to_vec();
        by_time.sort_by_key(|(t, _)| *t);
        let mut offsets: Vec<f64> = by_time.iter().map(|(t, at)| at - *t as f64).collect();
        // The offset is the latency plus the robot's lag so far, which
        // only grows: over the smallest offset from here on, it is the
        // latency beyond the fastest report.
        let mut floor = f64::INFINITY;
        for (o, (_, at)) in offsets.iter_mut().zip(&by_time).rev() {
            floor = floor.min(*o);
            lat.push(*o - floor);
            if (on_from..=on_to).contains(at) {
                steady.push(*o - floor);
            }
            *o = floor;
        }
        if let (Some(first), Some(last)) = (offsets.first(), offsets.last()) {
            lags.push(last - first);
        }
    }
    let first = seen.iter().map(|s| s.2).fold(f64::INFINITY, f64::min);
    let last = seen.iter().map(|s| s.2).fold(0.0, f64::max);
    Run {
        delivered_per_s: seen.len() as f64 / ((last - first) / 1000.0).max(1e-3),
        lost,
        duplicates,
        dead,
        p50: percentile(&mut lat, 0.5),
        p99: percentile(&mut lat, 0.99),
        steady_p99: percentile(&mut steady, 0.99),
        peak_mib: peak,
        lag: lags.iter().copied().fold(0.0, f64::max),
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).filter(|a| a != "--bench").collect();
    let mut secs = 30;
    let mut carriers = Vec::new();
    let mut counts = Vec::new();
    let mut readers = false;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--secs" => secs = it.next().and_then(|s| s.parse().ok()).expect("--secs N"),
            "hub" | "mosquitto" => carriers.push(a.clone()),
            "readers" => readers = true,
            n => counts.push(
                n.parse::<usize>()
                    .unwrap_or_else(|_| panic!("unknown argument `{n}`")),
            ),
        }
    }
    if carriers.is_empty() {
        carriers = vec!["hub".into(), "mosquitto".into()];
    }
    if counts.is_empty() {
        counts = vec![50, 100, 200];
    }
    println!(
        "fleet: N robots (separate processes) reporting position at 10 Hz for {secs} s, every report to {}",
        if readers {
            "all (every robot reads)"
        } else {
            "the observer (robots that never read get none)"
        }
    );
    let mut missed = Vec::new();
    for carrier in &carriers {
        for &n in &counts {
            let r = fleet(carrier, n, secs, readers);
            println!(
                "  {carrier:<9} {n:>4} robots  {:>8.0} delivered/s  lost {:>5}  dup {:>3}  dead {:>3}  p50 {:>7.1} ms  p99 {:>7.1} ms  steady p99 {:>7.1} ms  lag {:>6.0} ms  {} {:>6.1} MiB",
                r.delivered_per_s,
                r.lost,
                r.duplicates,
                r.dead,
                r.p50,
                r.p99,
                r.steady_p99,
                r.lag,
                if carrier == "hub" { "hub" } else { "broker" },
                r.peak_mib
            );
            if n >= 200 && !readers {
                let limit = if carrier == "hub" { 100.0 } else { 250.0 };
                let met = r.lost == 0 && r.dead == 0 && r.p99 < limit && r.lag < LAG_MAX;
                println!(
                    "    goal (0 lost, 0 dead, p99 < {limit} ms, lag < {LAG_MAX} ms): {}",
                    if met { "met" } else { "MISSED" }
                );
                if !met {
                    missed.push(format!("{carrier} {n}"));
                }
            }
        }
    }
    if !missed.is_empty() {
        eprintln!("goals missed: {}", missed.join(", "));
        std::process::exit(1);
    }
}
