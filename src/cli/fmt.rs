//! `rsx fmt [--check] [FILE...]`: files are rewritten in place (atomically,
//! and only when their layout changes); no file, or `-`, formats standard
//! input to standard output. `--check` rewrites nothing and lists the
//! files that would change. Exit codes: 0 when all is formatted (or, with
//! `--check`, already was), 1 when `--check` found a file that would
//! change, 2 when a file cannot be read or written or a program does not
//! parse (reported with the usual diagnostic; such a file is never
//! rewritten). Plain Rascal (`.rbx`, `.rbxScript`, `--rascal`) is left as
//! it is (docs/editor.md says why).

use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use crate::diag;
use crate::driver::exit::{EXIT_ERROR, EXIT_OK, EXIT_USAGE};
use crate::fmt::{format_source, Kind};
use crate::source::SourceMap;

/// How one input came out.
enum Outcome {
    Same,
    Changed,
    Failed,
}

pub fn run(files: &[PathBuf], check: bool, rascal: bool) -> i32 {
    let stdin_only = [PathBuf::from("-")];
    let files = if files.is_empty() { &stdin_only[..] } else { files };
    let mut failed = false;
    let mut changed = false;
    for f in files {
        let outcome = if f.as_os_str() == "-" {
            one_stdin(check, rascal)
        } else {
            one_file(f, check, rascal)
        };
        match outcome {
            Outcome::Same => {}
            Outcome::Changed => changed = true,
            Outcome::Failed => failed = true,
        }
    }
    if failed {
        EXIT_USAGE
    } else if check && changed {
        EXIT_ERROR
    } else {
        EXIT_OK
    }
}

fn kind_of(path: Option<&Path>, rascal: bool) -> Kind {
    match path {
        _ if rascal => Kind::Rascal,
        Some(p) => Kind::for_path(p),
        None => Kind::Rsx,
    }
}

/// Formats `text`; a program that does not parse is reported on stderr.
fn formatted(name: &str, path: Option<&Path>, text: &str, kind: Kind) -> Option<String> {
    match format_source(text, kind) {
        Ok(out) => Some(out),
        Err(diags) => {
            let mut sources = SourceMap::new();
            sources.add(name, path, text);
            let stderr = std::io::stderr();
            let _ = diag::render_all(&sources, &diags, diag::stderr_wants_color(), &mut stderr.lock());
            None
        }
    }
}

fn one_stdin(check: bool, rascal: bool) -> Outcome {
    let mut bytes = Vec::new();
    if let Err(e) = std::io::stdin().read_to_end(&mut bytes) {
        eprintln!("error: cannot read standard input: {e}");
        return Outcome::Failed;
    }
    let Ok(text) = String::from_utf8(bytes) else {
        eprintln!("error: standard input is not UTF-8 text");
        return Outcome::Failed;
    };
    let Some(out) = formatted("<stdin>", None, &text, kind_of(None, rascal)) else {
        return Outcome::Failed;
    };
    if check {
        if out == text {
            return Outcome::Same;
        }
        println!("<stdin>");
        return Outcome::Changed;
    }
    let stdout = std::io::stdout();
    let mut lock = stdout.lock();
    match lock.write_all(out.as_bytes()).and_then(|_| lock.flush()) {
        Ok(()) => Outcome::Same,
        Err(e) => {
            eprintln!("error: cannot write standard output: {e}");
            Outcome::Failed
        }
    }
}

fn one_file(path: &Path, check: bool, rascal: bool) -> Outcome {
    let shown = path.display().to_string();
    let text = match std::fs::read(path) {
        Ok(bytes) => match String::from_utf8(bytes) {
            Ok(t) => t,
            Err(_) => {
                eprintln!("error: {shown} is not UTF-8 text");
                return Outcome::Failed;
            }
        },
        Err(e) => {
            eprintln!("error: cannot read {shown}: {e}");
            return Outcome::Failed;
        }
    };
    let kind = kind_of(Some(path), rascal);
    if kind == Kind::Rascal {
        eprintln!("note: {shown} is plain Rascal: left as it is");
        return Outcome::Same;
    }
    let Some(out) = formatted(&shown, Some(path), &text, kind) else {
        return Outcome::Failed;
    };
    if out == text {
        return Outcome::Same;
    }
    if check {
        println!("{shown}");
        return Outcome::Changed;
    }
    match crate::fsutil::write_atomic(path, out.as_bytes()) {
        Ok(()) => Outcome::Changed,
        Err(e) => {
            eprintln!("error: cannot write {shown}: {e}");
            Outcome::Failed
        }
    }
}
