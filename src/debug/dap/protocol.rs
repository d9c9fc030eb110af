//! The Debug Adapter Protocol's wire: messages framed by a
//! `Content-Length` header, requests in, responses and events out, and
//! the argument types of the requests rsx answers (serde types of our
//! own: the `dap` crate is an alpha that refuses requests without
//! `arguments`, which editors send).

use std::io::{self, BufRead, Read, Write};
use std::sync::{Arc, Mutex};

use serde::Deserialize;
use serde_json::{json, Value as Json};

/// The largest message accepted (a request is a few hundred bytes).
pub const MAX_MESSAGE: usize = 16 << 20;

/// A request from the editor.
#[derive(Clone, Debug, Deserialize)]
pub struct Request {
    pub seq: i64,
    pub command: String,
    #[serde(default)]
    pub arguments: Json,
}

impl Request {
    /// The arguments as `T` (a missing or `null` object reads as `{}`).
    pub fn args<T: for<'de> Deserialize<'de>>(&self) -> Result<T, String> {
        let a = if self.arguments.is_null() {
            json!({})
        } else {
            self.arguments.clone()
        };
        serde_json::from_value(a).map_err(|e| format!("bad arguments for `{}`: {e}", self.command))
    }
}

/// Sets `key` of a JSON object.
pub fn put(obj: &mut Json, key: &str, v: Json) {
    if let Some(m) = obj.as_object_mut() {
        m.insert(key.to_string(), v);
    }
}

/// Reads one message's body; `None` at the end of the input. An error
/// for a header or a body that is not one.
pub fn read_message(input: &mut dyn BufRead) -> io::Result<Option<Vec<u8>>> {
    let mut length: Option<usize> = None;
    let mut line = String::new();
    loop {
        line.clear();
        let n = Read::take(&mut *input, 4096).read_line(&mut line)?;
        if n == 0 {
            return Ok(None);
        }
        let l = line.trim_end_matches(['\r', '\n']);
        if l.is_empty() {
            if length.is_some() {
                break;
            }
            continue;
        }
        if let Some((name, value)) = l.split_once(':') {
            if name.trim().eq_ignore_ascii_case("content-length") {
                let n: usize = value
                    .trim()
                    .parse()
                    .map_err(|_| io::Error::new(io::ErrorKind::InvalidData, "a bad Content-Length"))?;
                if n > MAX_MESSAGE {
                    return Err(io::Error::new(io::ErrorKind::InvalidData, "a message too large"));
                }
                length = Some(n);
            }
        }
    }
    let mut body = vec![0; length.unwrap_or(0)];
    input.read_exact(&mut body)?;
    Ok(Some(body))
}

/// Writes one message.
pub fn write_message(out: &mut dyn Write, body: &Json) -> io::Result<()> {
    let text = body.to_string();
    write!(out, "Content-Length: {}\r\n\r\n{text}", text.len())?;
    out.flush()
}

/// Where responses and events go, numbered.
pub struct Wire {
    out: Box<dyn Write + Send>,
    seq: i64,
}

/// The wire, shared by the front end and the program's output.
pub type SharedWire = Arc<Mutex<Wire>>;

impl Wire {
    pub fn shared(out: Box<dyn Write + Send>) -> SharedWire {
        Arc::new(Mutex::new(Wire { out, seq: 0 }))
    }

    fn send(&mut self, mut msg: Json) {
        self.seq += 1;
        put(&mut msg, "seq", json!(self.seq));
        // A client that went away cannot be told.
        let _ = write_message(&mut *self.out, &msg);
    }
}

fn lock(w: &SharedWire) -> std::sync::MutexGuard<'_, Wire> {
    w.lock().unwrap_or_else(|e| e.into_inner())
}

/// Answers `req`: a body, or an error message.
pub fn respond(w: &SharedWire, req: &Request, body: Result<Json, String>) {
    let mut msg = json!({
        "type": "response",
        "request_seq": req.seq,
        "command": req.command,
    });
    match body {
        Ok(b) => {
            put(&mut msg, "success", json!(true));
            if !b.is_null() {
                put(&mut msg, "body", b);
            }
        }
        Err(m) => {
            put(&mut msg, "success", json!(false));
            put(&mut msg, "message", json!(m));
            put(&mut msg, "body", json!({ "error": { "id": 1, "format": m } }));
        }
    }
    lock(w).send(msg);
}

/// Sends an event.
pub fn event(w: &SharedWire, name: &str, body: Json) {
    let mut msg = json!({ "type": "event", "event": name });
    if !body.is_null() {
        put(&mut msg, "body", body);
    }
    lock(w).send(msg);
}

/// The program's output as `output` events of a category (`stdout`,
/// `stderr`, `console`), a line at a time.
pub struct Output {
    wire: SharedWire,
    category: &'static str,
    buf: Vec<u8>,
}

impl Output {
    pub fn new(wire: SharedWire, category: &'static str) -> Output {
        Output {
            wire,
            category,
            buf: Vec::new(),
        }
    }

    fn send(&mut self, upto: usize) {
        let text: Vec<u8> = self.buf.drain(..upto).collect();
        if !text.is_empty() {
            let s = String::from_utf8_lossy(&text).into_owned();
            event(
                &self.wire,
                "output",
                json!({ "category": self.category, "output": s }),
            );
        }
    }
}

impl Write for Output {
    fn write(&mut self, data: &[u8]) -> io::Result<usize> {
        self.buf.extend_from_slice(data);
        if let Some(nl) = self.buf.iter().rposition(|&b| b == b'\n') {
            self.send(nl + 1);
        } else if self.buf.len() > 64 * 1024 {
            let n = self.buf.len();
            self.send(n);
        }
        Ok(data.len())
    }

    fn flush(&mut self) -> io::Result<()> {
        let n = self.buf.len();
        self.send(n);
        Ok(())
    }
}

impl Drop for Output {
    fn drop(&mut self) {
        let _ = self.flush();
    }
}

/// `launch`'s arguments: the program and the `rsx run` flags.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(rename_all = "camelCase", default)]
pub struct LaunchArgs {
    pub program: Option<String>,
    pub args: Vec<String>,
    pub cwd: Option<String>,
    pub stop_on_entry: bool,
    pub no_debug: bool,
    pub virtual_time: bool,
    pub target: Option<String>,
    pub pod: Option<String>,
    pub world: Option<String>,
    pub hub: Option<String>,
    pub robot: Option<String>,
    pub token: Option<String>,
    pub seed: Option<u64>,
    pub trace: bool,
    pub max_steps: Option<u64>,
    pub max_depth: Option<usize>,
    pub timeout: Option<u64>,
}

impl LaunchArgs {
    /// The fields `launch` takes, as an editor writes them (the VS Code
    /// extension's launch attributes are these).
    pub const FIELDS: &'static [&'static str] = &[
        "program",
        "args",
        "cwd",
        "stopOnEntry",
        "noDebug",
        "virtualTime",
        "target",
        "pod",
        "world",
        "hub",
        "robot",
        "token",
        "seed",
        "trace",
        "maxSteps",
        "maxDepth",
        "timeout",
    ];
}

#[derive(Clone, Debug, Default, Deserialize)]
#[serde(rename_all = "camelCase", default)]
pub struct SourceArg {
    pub path: Option<String>,
    pub name: Option<String>,
}

#[derive(Clone, Debug, Default, Deserialize)]
#[serde(rename_all = "camelCase", default)]
pub struct SourceBreakpoint {
    pub line: u32,
    pub condition: Option<String>,
    pub hit_condition: Option<String>,
}

#[derive(Clone, Debug, Default, Deserialize)]
#[serde(rename_all = "camelCase", default)]
pub struct SetBreakpointsArgs {
    pub source: SourceArg,
    pub breakpoints: Option<Vec<SourceBreakpoint>>,
    /// The old form: lines only.
    pub lines: Option<Vec<u32>>,
}

#[derive(Clone, Debug, Default, Deserialize)]
#[serde(rename_all = "camelCase", default)]
pub struct ExceptionArgs {
    pub filters: Vec<String>,
}

#[derive(Clone, Debug, Default, Deserialize)]
#[serde(rename_all = "camelCase", default)]
pub struct FrameArgs {
    pub frame_id: Option<i64>,
}

#[derive(Clone, Debug, Default, Deserialize)]
#[serde(rename_all = "camelCase", default)]
pub struct StackArgs {
    pub start_frame: Option<usize>,
    pub levels: Option<usize>,
}

#[derive(Clone, Debug, Default, Deserialize)]
#[serde(rename_all = "camelCase", default)]
pub struct VariablesArgs {
    pub variables_reference: u32,
}

#[derive(Clone, Debug, Default, Deserialize)]
#[serde(rename_all = "camelCase", default)]
pub struct EvaluateArgs {
    pub expression: String,
    pub frame_id: Option<i64>,
    pub context: Option<String>,
}

#[derive(Clone, Debug, Default, Deserialize)]
#[serde(rename_all = "camelCase", default)]
pub struct SetVariableArgs {
    pub variables_reference: u32,
    pub name: String,
    pub value: String,
}

/// What rsx's adapter can do, as `initialize` answers.
pub fn capabilities() -> Json {
    json!({
        "supportsConfigurationDoneRequest": true,
        "supportsConditionalBreakpoints": true,
        "supportsHitConditionalBreakpoints": true,
        "supportsEvaluateForHovers": true,
        "supportsSetVariable": true,
        "supportsExceptionInfoRequest": true,
        "supportsTerminateRequest": true,
        "supportTerminateDebuggee": true,
        "exceptionBreakpointFilters": [
            { "filter": "uncaught", "label": "Uncaught errors", "default": true,
              "description": "Stop where an error no `try` handles is raised" },
            { "filter": "raised", "label": "Every raised error", "default": false,
              "description": "Stop where any error is raised, handled or not" }
        ]
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_are_framed_by_their_length() {
        let mut out = Vec::new();
        write_message(&mut out, &json!({"a": 1})).expect("write");
        assert_eq!(out, b"Content-Length: 7\r\n\r\n{\"a\":1}");
        let mut two = out.clone();
        two.extend_from_slice(b"Content-Length: 2\r\nX-Other: y\r\n\r\n{}");
        let mut input: &[u8] = &two;
        assert_eq!(
            read_message(&mut input).expect("one").as_deref(),
            Some(&b"{\"a\":1}"[..])
        );
        assert_eq!(
            read_message(&mut input).expect("two").as_deref(),
            Some(&b"{}"[..])
        );
        assert_eq!(read_message(&mut input).expect("end"), None);
        let mut huge: &[u8] = b"Content-Length: 999999999999\r\n\r\n";
        assert!(read_message(&mut huge).is_err());
    }

    #[test]
    fn every_launch_field_is_read() {
        let blank = format!("{:?}", LaunchArgs::default());
        for f in LaunchArgs::FIELDS {
            let mut read = None;
            for v in [json!("x"), json!(["x"]), json!(true), json!(7)] {
                if let Ok(a) = serde_json::from_value::<LaunchArgs>(json!({ *f: v })) {
                    if format!("{a:?}") != blank {
                        read = Some(a);
                    }
                }
            }
            assert!(read.is_some(), "`{f}` is not a field of launch");
        }
        let a: LaunchArgs = serde_json::from_value(json!({ "nosuch": 1 })).expect("others are ignored");
        assert_eq!(format!("{a:?}"), blank);
    }

    #[test]
    fn a_request_without_arguments_reads_as_empty_ones() {
        let r: Request = serde_json::from_str(r#"{"seq":3,"type":"request","command":"configurationDone"}"#)
            .expect("a request");
        let a: StackArgs = r.args().expect("empty arguments");
        assert_eq!(a.levels, None);
    }
}
