//! A real Mosquitto broker for the tests: started on a free loopback port
//! with its own configuration and persistence folder, restartable on the
//! same port, stopped when dropped. `.ci/run` installs the `mosquitto` and
//! `mosquitto-clients` packages; when the broker is missing the tests fail
//! with a message saying so (outside CI they first try to install it).

use std::net::TcpListener;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

pub fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

fn find(program: &str) -> Option<PathBuf> {
    let mut dirs: Vec<PathBuf> = std::env::var_os("PATH")
        .map(|p| std::env::split_paths(&p).collect())
        .unwrap_or_default();
    dirs.extend(["/usr/sbin", "/usr/bin", "/usr/local/sbin"].map(PathBuf::from));
    dirs.into_iter().map(|d| d.join(program)).find(|p| p.is_file())
}

/// The path of a Mosquitto program (`mosquitto`, `mosquitto_pub`, …).
pub fn tool(program: &str) -> PathBuf {
    if let Some(p) = find(program) {
        return p;
    }
    if std::env::var_os("CI").is_none() {
        // A developer machine: install the broker once, on demand.
        let _ = Command::new("apt-get")
            .args(["install", "-y", "-qq", "mosquitto", "mosquitto-clients"])
            .env("DEBIAN_FRONTEND", "noninteractive")
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .status();
        if let Some(p) = find(program) {
            return p;
        }
    }
    panic!(
        "`{program}` is not installed: the MQTT tests need a real Mosquitto \
         (Debian packages `mosquitto` and `mosquitto-clients`; .ci/run installs them)"
    );
}

/// A running Mosquitto on 127.0.0.1.
pub struct Broker {
    pub port: u16,
    child: Option<Child>,
    dir: tempfile::TempDir,
    /// Extra configuration lines (users, …).
    extra: String,
}

impl Broker {
    /// Anonymous clients, persistence on.
    pub fn start() -> Broker {
        Broker::start_with("allow_anonymous true\n")
    }

    pub fn start_with(extra: &str) -> Broker {
        let mut b = Broker {
            port: free_port(),
            child: None,
            dir: tempfile::tempdir().unwrap(),
            extra: extra.to_string(),
        };
        b.launch();
        b
    }

    /// A folder for files the configuration refers to.
    pub fn dir(&self) -> &std::path::Path {
        self.dir.path()
    }

    fn launch(&mut self) {
        // Run as root, Mosquitto would become the `mosquitto` user, which
        // cannot read this test's private folder.
        let as_root = std::fs::read_to_string("/proc/self/status")
            .map(|s| {
                s.lines()
                    .any(|l| l.starts_with("Uid:") && l.split_whitespace().nth(1) == Some("0"))
            })
            .unwrap_or(false);
        let user = if as_root { "user root\n" } else { "" };
        let conf = self.dir.path().join("mosquitto.conf");
        let data = self.dir.path().join("data");
        std::fs::create_dir_all(&data).unwrap();
        std::fs::write(
            &conf,
            format!(
                "{user}listener {} 127.0.0.1\nset_tcp_nodelay true\npersistence true\npersistence_location {}/\nautosave_interval 1\nlog_dest stderr\nlog_type error\nlog_type warning\n{}",
                self.port,
                data.display(),
                self.extra
            ),
        )
        .unwrap();
        let child = Command::new(tool("mosquitto"))
            .arg("-c")
            .arg(&conf)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("mosquitto starts");
        self.child = Some(child);
        let end = Instant::now() + Duration::from_secs(10);
        while std::net::TcpStream::connect(("127.0.0.1", self.port)).is_err() {
            assert!(Instant::now() < end, "mosquitto does not listen on {}", self.port);
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    /// `mqtt://127.0.0.1:PORT/PREFIX` plus `query` (`?robots=…`).
    pub fn url(&self, prefix: &str, query: &str) -> String {
        format!("mqtt://127.0.0.1:{}/{prefix}{query}", self.port)
    }

    /// Stops the broker as a service manager would (SIGTERM: it saves its
    /// state) and waits for it to end.
    pub fn stop(&mut self) {
        if let Some(mut c) = self.child.take() {
            let _ = Command::new("kill").arg("-TERM").arg(c.id().to_string()).status();
            let end = Instant::now() + Duration::from_secs(10);
            while c.try_wait().ok().flatten().is_none() && Instant::now() < end {
                std::thread::sleep(Duration::from_millis(20));
            }
            let _ = c.kill();
            let _ = c.wait();
        }
    }

    /// Sends the broker process a signal (`STOP` freezes it, `CONT` lets
    /// it go on).
    pub fn signal(&self, sig: &str) {
        if let Some(c) = &self.child {
            let _ = Command::new("kill")
                .arg(format!("-{sig}"))
                .arg(c.id().to_string())
                .status();
        }
    }

    /// Stops and starts again on the same port with the same state.
    pub fn restart(&mut self) {
        self.stop();
        self.launch();
    }

    /// Runs `mosquitto_sub` for at most `count` messages of `topic` (or
    /// `secs` seconds) and returns them, one `topic payload` per line.
    pub fn sub(&self, topic: &str, count: usize, secs: u32) -> String {
        let out = Command::new(tool("mosquitto_sub"))
            .args(["-h", "127.0.0.1", "-p", &self.port.to_string(), "-v", "-t", topic])
            .args(["-C", &count.to_string(), "-W", &secs.to_string()])
            .output()
            .expect("mosquitto_sub runs");
        String::from_utf8_lossy(&out.stdout).into_owned()
    }

    /// Publishes one message with `mosquitto_pub` (QoS 1).
    pub fn publish(&self, topic: &str, payload: &str) {
        assert!(self.try_publish(topic, payload, false), "mosquitto_pub failed");
    }

    /// Publishes one retained message (QoS 1).
    pub fn publish_retained(&self, topic: &str, payload: &str) {
        assert!(self.try_publish(topic, payload, true), "mosquitto_pub failed");
    }

    /// Publishes one message (QoS 1), from a file (payloads of any size);
    /// whether `mosquitto_pub` succeeded.
    pub fn try_publish(&self, topic: &str, payload: &str, retain: bool) -> bool {
        let file = self.dir.path().join("payload");
        std::fs::write(&file, payload).unwrap();
        let mut c = Command::new(tool("mosquitto_pub"));
        c.args([
            "-h",
            "127.0.0.1",
            "-p",
            &self.port.to_string(),
            "-q",
            "1",
            "-t",
            topic,
        ])
        .arg("-f")
        .arg(&file)
        .stdout(Stdio::null())
        .stderr(Stdio::null());
        if retain {
            c.arg("-r");
        }
        c.status().expect("mosquitto_pub runs").success()
    }
}

impl Drop for Broker {
    fn drop(&mut self) {
        if let Some(mut c) = self.child.take() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}
