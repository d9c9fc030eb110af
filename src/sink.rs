//! Output destinations: a program's printed text, diagnostics, emitted
//! Rascal and traces each go to a writer; tests capture them in memory.

use std::cell::RefCell;
use std::io::{self, Write};
use std::rc::Rc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// Most bytes a [`SharedBuf`] holds; writing more fails, so a runaway
/// program cannot fill memory with captured output.
pub const CAPTURE_LIMIT: usize = 16 * 1024 * 1024;

/// An in-memory writer whose contents stay readable after it is handed out.
#[derive(Clone, Debug, Default)]
pub struct SharedBuf(Rc<RefCell<Vec<u8>>>);

impl SharedBuf {
    pub fn new() -> SharedBuf {
        SharedBuf::default()
    }

    /// Everything written so far, as text (invalid UTF-8 replaced).
    pub fn contents(&self) -> String {
        String::from_utf8_lossy(&self.0.borrow()).into_owned()
    }

    pub fn is_empty(&self) -> bool {
        self.0.borrow().is_empty()
    }
}

impl Write for SharedBuf {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let mut v = self.0.borrow_mut();
        if v.len() + buf.len() > CAPTURE_LIMIT {
            return Err(io::Error::other(format!(
                "captured output is over its limit of {} MiB",
                CAPTURE_LIMIT / (1024 * 1024)
            )));
        }
        v.extend_from_slice(buf);
        Ok(buf.len())
    }

    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

/// The four output streams of one run.
pub struct Sinks {
    /// `print` output.
    pub out: Box<dyn Write>,
    /// Diagnostics.
    pub err: Box<dyn Write>,
    /// Emitted plain Rascal (`--target emit`, `compile`).
    pub emit: Box<dyn Write>,
    /// `--trace` lines.
    pub trace: Box<dyn Write>,
    /// Colour in diagnostics.
    pub color: bool,
    /// Set once a write to standard output found it closed.
    pub closed: Closed,
}

/// Whether standard output was found closed (a broken pipe, as in
/// `rsx run x.rsx --target emit | head -5`). A run whose output nobody
/// reads any more ends quietly with exit code 0, as command-line tools do,
/// instead of reporting the failed write as an error of the program.
#[derive(Clone, Debug, Default)]
pub struct Closed(Arc<AtomicBool>);

impl Closed {
    pub fn is_set(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }

    /// A writer that passes everything to `inner` and notes a broken pipe
    /// here (the error itself still goes back to the caller, which stops).
    pub fn watch<W: Write + 'static>(&self, inner: W) -> Box<dyn Write> {
        Box::new(Watched {
            inner,
            closed: self.clone(),
        })
    }

    fn note<T>(&self, r: io::Result<T>) -> io::Result<T> {
        if let Err(e) = &r {
            if e.kind() == io::ErrorKind::BrokenPipe {
                self.0.store(true, Ordering::Relaxed);
            }
        }
        r
    }
}

/// A writer whose broken pipe is noted in a [`Closed`].
struct Watched<W> {
    inner: W,
    closed: Closed,
}

impl<W: Write> Write for Watched<W> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let r = self.inner.write(buf);
        self.closed.note(r)
    }

    fn flush(&mut self) -> io::Result<()> {
        let r = self.inner.flush();
        self.closed.note(r)
    }
}

impl Sinks {
    /// Standard output for program text, Rascal and... standard error for
    /// diagnostics and traces.
    pub fn stdio() -> Sinks {
        let closed = Closed::default();
        Sinks {
            out: closed.watch(io::LineWriter::new(io::stdout())),
            err: Box::new(io::stderr()),
            emit: closed.watch(io::LineWriter::new(io::stdout())),
            trace: Box::new(io::stderr()),
            color: crate::diag::stderr_wants_color(),
            closed,
        }
    }
}

/// Captured streams (tests and the golden runner).
#[derive(Clone, Default)]
pub struct Captured {
    pub out: SharedBuf,
    pub err: SharedBuf,
    pub emit: SharedBuf,
    pub trace: SharedBuf,
}

impl Captured {
    pub fn new() -> Captured {
        Captured::default()
    }

    pub fn sinks(&self) -> Sinks {
        Sinks {
            out: Box::new(self.out.clone()),
            err: Box::new(self.err.clone()),
            emit: Box::new(self.emit.clone()),
            trace: Box::new(self.trace.clone()),
            color: false,
            closed: Closed::default(),
        }
    }
}

/// A writer that passes everything to `inner` and shows each whole line
/// to an observer at `level` (a recording's `/rsx/log`): `print` output at
/// info, trace lines at debug.
pub struct ObservedLines {
    inner: Box<dyn Write>,
    obs: crate::robot::observe::Shared,
    level: crate::robot::observe::Level,
    buf: Vec<u8>,
}

impl ObservedLines {
    pub fn new(
        inner: Box<dyn Write>,
        obs: crate::robot::observe::Shared,
        level: crate::robot::observe::Level,
    ) -> ObservedLines {
        ObservedLines {
            inner,
            obs,
            level,
            buf: Vec::new(),
        }
    }

    fn line(&self, bytes: &[u8]) {
        let text = String::from_utf8_lossy(bytes);
        self.obs.log(&crate::robot::observe::LogLine {
            level: self.level,
            text: &text,
            file: None,
            line: 0,
        });
    }
}

impl Write for ObservedLines {
    fn write(&mut self, data: &[u8]) -> io::Result<usize> {
        let n = self.inner.write(data)?;
        let written = data.get(..n).unwrap_or(data);
        let mut rest = written;
        while let Some(i) = rest.iter().position(|&b| b == b'\n') {
            let (head, tail) = rest.split_at(i);
            if self.buf.is_empty() {
                self.line(head);
            } else {
                self.buf.extend_from_slice(head);
                let line = std::mem::take(&mut self.buf);
                self.line(&line);
            }
            rest = tail.get(1..).unwrap_or_default();
        }
        // A line longer than the capture limit is shown in pieces.
        if self.buf.len() + rest.len() > CAPTURE_LIMIT {
            let line = std::mem::take(&mut self.buf);
            self.line(&line);
        }
        self.buf.extend_from_slice(rest);
        Ok(n)
    }

    fn flush(&mut self) -> io::Result<()> {
        if !self.buf.is_empty() {
            let line = std::mem::take(&mut self.buf);
            self.line(&line);
        }
        self.inner.flush()
    }
}

#[cfg(test)]
mod tests {
    use std::sync::{Arc, Mutex};

    use super::*;
    use crate::robot::observe::{Level, LogLine, Observer};

    #[derive(Default)]
    struct Lines(Mutex<Vec<String>>);

    impl Observer for Lines {
        fn log(&self, line: &LogLine<'_>) {
            assert_eq!(line.level, Level::Info);
            self.0.lock().unwrap().push(line.text.to_string());
        }
    }

    #[test]
    fn observed_lines_pass_the_text_on_and_show_whole_lines() {
        let out = SharedBuf::new();
        let seen = Arc::new(Lines::default());
        let mut w = ObservedLines::new(Box::new(out.clone()), seen.clone(), Level::Info);
        w.write_all(b"one\ntw").unwrap();
        w.write_all(b"o\n\nthree").unwrap();
        assert_eq!(*seen.0.lock().unwrap(), ["one", "two", ""]);
        w.flush().unwrap();
        assert_eq!(*seen.0.lock().unwrap(), ["one", "two", "", "three"]);
        assert_eq!(out.contents(), "one\ntwo\n\nthree");
    }
}
