//! The front end every command shares: a program's text and where it came
//! from ([`Program`]), and lexing, parsing and resolving it
//! ([`load_program`]).

use std::path::{Path, PathBuf};

use super::loader::FsLoader;
use super::options::RunOptions;
use crate::diag::Diagnostic;
use crate::parser;
use crate::resolve::{Chunk, Resolver};
use crate::source::SourceMap;

/// A program's text and where it came from.
pub struct Program {
    pub name: String,
    pub path: Option<PathBuf>,
    pub text: String,
}

impl Program {
    /// Reads a program file; the error is a message for the user.
    pub fn load(path: &Path) -> Result<Program, String> {
        let bytes = std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        let mut text =
            String::from_utf8(bytes).map_err(|_| format!("{} is not UTF-8 text", path.display()))?;
        if crate::rascal::file::is_pod_script_path(path) {
            text = crate::rascal::file::read_pod_script(&text)
                .map_err(|e| format!("cannot read {} as a Robix pod script: {e}", path.display()))?
                .text;
        }
        Ok(Program {
            name: path.display().to_string(),
            path: Some(path.to_path_buf()),
            text,
        })
    }

    /// Whether it runs as plain Rascal (`.rbx`, `.rbxScript`, `--rascal`).
    pub fn is_plain(&self, opts: &RunOptions) -> bool {
        opts.rascal
            || self
                .path
                .as_deref()
                .is_some_and(crate::rascal::file::is_plain_path)
    }

    /// A source map holding just this program, and its file id.
    pub fn sources(&self) -> (SourceMap, crate::source::FileId) {
        let mut sources = SourceMap::new();
        let file = sources.add(self.name.clone(), self.path.as_deref(), self.text.as_str());
        (sources, file)
    }
}

/// A program parsed and resolved, ready to run.
pub struct Loaded {
    pub sources: SourceMap,
    pub resolver: Resolver,
    pub chunk: Chunk,
}

/// A program that did not parse or resolve: its errors, with the sources
/// to render them against.
pub struct Rejected {
    pub sources: SourceMap,
    pub diags: Vec<Diagnostic>,
}

/// Lexes, parses and resolves a program (its imports from the file
/// system).
pub fn load_program(program: &Program) -> Result<Loaded, Rejected> {
    let (mut sources, file) = program.sources();
    let parsed = parser::parse(&program.text, file);
    if !parsed.diags.is_empty() {
        let mut diags = parsed.diags;
        let resolver = Resolver::for_program(crate::stdlib::library()).with_loader(Box::new(FsLoader));
        diags.extend(resolver.errors_beside_syntax_errors(&parsed.block, file, &mut sources));
        diags.sort_by_key(|d| d.span.map(|s| (s.file, s.start)));
        return Err(Rejected { sources, diags });
    }
    let mut resolver = Resolver::for_program(crate::stdlib::library()).with_loader(Box::new(FsLoader));
    match resolver.resolve_main(&parsed.block, file, &mut sources) {
        Ok(chunk) => Ok(Loaded {
            sources,
            resolver,
            chunk,
        }),
        Err(diags) => Err(Rejected { sources, diags }),
    }
}
