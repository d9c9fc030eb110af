//! The module loader the driver gives the resolver: `import "file.rsx"`
//! reads the file system, and two paths to one file are one module (their
//! canonical path is the key).

use std::path::Path;

use crate::resolve::{Loader, Resolver};

/// Files from the file system.
#[derive(Clone, Copy, Debug, Default)]
pub struct FsLoader;

impl Loader for FsLoader {
    fn read(&mut self, path: &Path) -> Result<String, String> {
        std::fs::read_to_string(path).map_err(|e| e.to_string())
    }

    fn key(&self, path: &Path) -> String {
        let canonical = path.canonicalize().unwrap_or_else(|_| path.to_path_buf());
        canonical.display().to_string()
    }
}

/// A resolver that imports files from the file system.
pub fn resolver() -> Resolver {
    Resolver::new(crate::stdlib::library()).with_loader(Box::new(FsLoader))
}

#[cfg(test)]
mod tests {
    use std::cell::RefCell;
    use std::collections::HashMap;
    use std::path::PathBuf;
    use std::rc::Rc;

    use super::*;
    use crate::resolve::NoFiles;
    use crate::source::SourceMap;

    /// Files held in memory; records every path it was asked to read.
    struct Mem {
        files: HashMap<PathBuf, String>,
        asked: Rc<RefCell<Vec<PathBuf>>>,
    }

    impl Loader for Mem {
        fn read(&mut self, path: &Path) -> Result<String, String> {
            self.asked.borrow_mut().push(path.to_path_buf());
            self.files
                .get(path)
                .cloned()
                .ok_or_else(|| "not in memory".to_string())
        }

        fn key(&self, path: &Path) -> String {
            path.display().to_string()
        }
    }

    fn resolve(resolver: &mut Resolver, text: &str) -> Result<(), String> {
        let mut sources = SourceMap::new();
        let file = sources.add("main.rsx", Some(Path::new("prog/main.rsx")), text);
        let parsed = crate::parser::parse(text, file);
        assert!(parsed.diags.is_empty());
        resolver
            .resolve_main(&parsed.block, file, &mut sources)
            .map(|_| ())
            .map_err(|d| d.iter().map(|d| d.message.clone()).collect::<Vec<_>>().join("; "))
    }

    #[test]
    fn imports_go_through_the_loader_the_resolver_is_given() {
        let asked = Rc::new(RefCell::new(Vec::new()));
        let files = HashMap::from([(
            PathBuf::from("prog/lib.rsx"),
            "func twice(x)\n  return 2 * x\nend\n".into(),
        )]);
        let mem = Mem {
            files,
            asked: asked.clone(),
        };
        let mut r = Resolver::new(crate::stdlib::library()).with_loader(Box::new(mem));
        let text = "import \"lib.rsx\"\nimport \"lib.rsx\"\nprint(twice(2))\n";
        assert_eq!(resolve(&mut r, text), Ok(()));
        // Relative to the importing file's folder, and read once.
        assert_eq!(*asked.borrow(), [PathBuf::from("prog/lib.rsx")]);
        assert_eq!(
            resolve(&mut r, "import \"gone.rsx\"\n"),
            Err("cannot read \"gone.rsx\": not in memory".to_string())
        );
    }

    #[test]
    fn without_a_loader_no_file_can_be_imported() {
        let mut r = Resolver::new(crate::stdlib::library()).with_loader(Box::new(NoFiles));
        assert_eq!(
            resolve(&mut r, "import \"lib.rsx\"\n"),
            Err("cannot read \"lib.rsx\": no files can be imported here".to_string())
        );
        assert_eq!(
            resolve(&mut Resolver::new(crate::stdlib::library()), "import qlearn\n"),
            Ok(())
        );
    }
}
