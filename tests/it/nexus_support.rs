//! Shared helpers for the Nexus tests: reading the wire captures in
//! tests/fixtures/nexus (captures of a real Nexus).

use std::path::PathBuf;

/// Direction of a captured line.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dir {
    ToServer,
    ToClient,
}

/// One captured message (or EOF) of a connection.
#[derive(Clone, Debug)]
pub struct Line {
    pub conn: u32,
    pub dir: Dir,
    pub ms: u64,
    /// The message with `\n` escapes turned back into newlines; `None` for EOF.
    pub msg: Option<String>,
}

pub fn fixture_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/nexus")
        .join(name)
}

pub const FIXTURES: [&str; 4] = [
    "raw_nexus_session.trace",
    "raw_usbor_session.trace",
    "client_trace_quick.trace",
    "client_trace_full.trace",
];

fn unescape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    let mut it = s.chars();
    while let Some(c) = it.next() {
        if c == '\\' {
            match it.next() {
                Some('n') => out.push('\n'),
                Some('r') => out.push('\r'),
                Some('t') => out.push('\t'),
                Some(o) => {
                    out.push('\\');
                    out.push(o);
                }
                None => out.push('\\'),
            }
        } else {
            out.push(c);
        }
    }
    out
}

/// The wire lines of a capture, in order.
pub fn read(name: &str) -> Vec<Line> {
    let text = std::fs::read_to_string(fixture_path(name)).expect("fixture readable");
    let mut out = Vec::new();
    for raw in text.lines() {
        let (conn, rest) = match raw.strip_prefix("WIRE #") {
            Some(r) => {
                let (n, rest) = r.split_once(' ').expect("connection number");
                (n.parse().expect("number"), rest)
            }
            None => (1, raw),
        };
        let dir = if let Some(r) = rest.strip_prefix("C>S ") {
            (Dir::ToServer, r)
        } else if let Some(r) = rest.strip_prefix("S>C ") {
            (Dir::ToClient, r)
        } else {
            continue;
        };
        let (dir, rest) = dir;
        let Some(r) = rest.strip_prefix('[') else { continue };
        let (ms, body) = r.split_once(']').expect("time");
        let ms: u64 = ms.trim().parse().expect("ms");
        let body = body.trim_start();
        let msg = if body == "EOF" {
            None
        } else if body.starts_with("<msg") {
            Some(unescape(body))
        } else {
            continue;
        };
        out.push(Line { conn, dir, ms, msg });
    }
    out
}

/// The skeleton of a message: element names and attribute names in
/// order, the request id and the error code, without other values.
pub fn shape(msg: &str) -> String {
    let root = rsx::nexus::wire::tree::parse_frame(msg).expect("parses");
    let mut s = String::new();
    fn walk(e: &rsx::nexus::wire::tree::Elem, s: &mut String, depth: usize) {
        s.push('<');
        s.push_str(&e.name);
        for a in &e.attrs {
            s.push(' ');
            s.push_str(&a.name);
            if (depth == 0 && a.name == "id") || a.name == "ern" || a.name == "code" {
                s.push('=');
                s.push_str(&a.value);
            }
        }
        s.push('>');
        for c in &e.children {
            walk(c, s, depth + 1);
        }
    }
    walk(&root, &mut s, 0);
    s
}

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::time::{Duration, Instant};

use rsx::nexus::server::{self, ServerConfig, ServerHandle};
use rsx::nexus::wire::frame::{Frame, Framer};

/// An in-process server on an ephemeral loopback port.
pub fn server(time_scale: f64) -> ServerHandle {
    server_with(ServerConfig {
        listen: "127.0.0.1:0".into(),
        time_scale,
        ..ServerConfig::default()
    })
}

pub fn server_with(cfg: ServerConfig) -> ServerHandle {
    server::spawn(cfg).expect("server starts")
}

/// A raw test client: sends text, collects whole server messages.
pub struct Raw {
    pub sock: TcpStream,
    framer: Framer,
    pub got: Vec<String>,
    /// How far `wait_for` has looked.
    seen: usize,
    pub eof: bool,
}

impl Raw {
    pub fn connect(addr: SocketAddr) -> Raw {
        let sock = TcpStream::connect(addr).expect("connects");
        sock.set_read_timeout(Some(Duration::from_millis(10)))
            .expect("timeout");
        Raw {
            sock,
            framer: Framer::new(rsx::nexus::MAX_MSG_BYTES, rsx::nexus::MAX_DEPTH),
            got: Vec::new(),
            seen: 0,
            eof: false,
        }
    }

    pub fn send(&mut self, text: &str) {
        let _ = self.sock.write_all(text.as_bytes());
    }

    /// Reads whatever has arrived.
    pub fn pump(&mut self) {
        let mut buf = [0u8; 65536];
        loop {
            match self.sock.read(&mut buf) {
                Ok(0) => {
                    self.eof = true;
                    return;
                }
                Ok(n) => {
                    for f in self.framer.feed(&buf[..n]) {
                        if let Frame::Msg(b) = f {
                            self.got.push(String::from_utf8(b).expect("utf-8"));
                        }
                    }
                }
                Err(_) => return,
            }
        }
    }

    /// Waits (up to `secs`) for a not yet seen message containing `needle`.
    pub fn wait_for(&mut self, needle: &str, secs: f64) -> String {
        let end = Instant::now() + Duration::from_secs_f64(secs);
        loop {
            while self.seen < self.got.len() {
                self.seen += 1;
                if self.got[self.seen - 1].contains(needle) {
                    return self.got[self.seen - 1].clone();
                }
            }
            if Instant::now() > end || self.eof {
                panic!(
                    "no message with `{needle}` within {secs} s; got:\n{}",
                    self.got.join("\n")
                );
            }
            self.pump();
        }
    }

    /// Reads for `secs` and returns what came.
    pub fn drain(&mut self, secs: f64) -> Vec<String> {
        let start = self.got.len();
        let end = Instant::now() + Duration::from_secs_f64(secs);
        while Instant::now() < end && !self.eof {
            self.pump();
        }
        self.seen = self.got.len();
        self.got[start..].to_vec()
    }

    /// Opens a Usbor connection as `name` and waits for the OK.
    pub fn usbor(addr: SocketAddr, name: &str) -> Raw {
        let mut r = Raw::connect(addr);
        r.send(&format!(
            "<msg id=\"1\"><open><usbor myName=\"{name}\" usborName=\"SIM00000001\"/></open></msg>"
        ));
        r.wait_for("<msg id=\"1\"><OK/>", 5.0);
        r
    }
}
