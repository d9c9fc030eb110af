//! Where `import "file.rsx"` finds its files. The resolver reads nothing
//! itself: it is given a [`Loader`] ([`Resolver::with_loader`]), the
//! driver's reads the file system (`driver::loader::FsLoader`). The path a
//! loader is asked for is the import's, joined to the importing file's
//! folder (to nothing for a program without a file, a REPL entry).

use std::path::Path;

use super::Resolver;

/// The files `import "file.rsx"` can load.
pub trait Loader {
    /// The text of the file at `path`; the error says why it cannot be
    /// read (shown as `cannot read "FILE": ERROR`).
    fn read(&mut self, path: &Path) -> Result<String, String>;
    /// What identifies the file at `path` among the modules loaded so far:
    /// two paths to one file (`a.rsx`, `./a.rsx`) must have one key.
    fn key(&self, path: &Path) -> String;
}

/// The loader of a resolver that was given none: no file can be imported.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoFiles;

impl Loader for NoFiles {
    fn read(&mut self, _path: &Path) -> Result<String, String> {
        Err("no files can be imported here".to_string())
    }

    fn key(&self, path: &Path) -> String {
        path.display().to_string()
    }
}

impl Resolver {
    /// The resolver, loading the files a program imports with `loader`.
    pub fn with_loader(mut self, loader: Box<dyn Loader>) -> Resolver {
        self.loader = loader;
        self
    }

    /// The key of a source file among loaded modules (a standard module's
    /// is `std:NAME`).
    pub(super) fn file_key(&self, path: &Path) -> String {
        format!("file:{}", self.loader.key(path))
    }
}
