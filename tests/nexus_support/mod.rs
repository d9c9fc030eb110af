//! Shared helpers for the Nexus tests: reading the wire captures in
//! tests/fixtures/nexus (copied from shared/fixtures/nexus).
#![allow(dead_code)]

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
    let root = rsx::nexus::tree::parse_frame(msg).expect("parses");
    let mut s = String::new();
    fn walk(e: &rsx::nexus::tree::Elem, s: &mut String, depth: usize) {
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
