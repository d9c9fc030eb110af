//! Where a program's files are: the directory its relative file names
//! point into (the current directory, or a case's own temporary directory
//! under `rsx test`) and whether it may write files at all (`rsx compile`
//! produces a script and nothing else).
//!
//! Natives that read or write files by name (`qlearn.save`, `load`,
//! `to_svg`) ask here for the path. Uses nothing else of the crate.

use std::path::{Path, PathBuf};

#[derive(Clone, Debug, Default)]
pub struct Files {
    /// The directory relative names are resolved in; `None`: the process's
    /// current directory.
    pub dir: Option<PathBuf>,
    /// Set when writing is refused: the reason, for the user.
    pub no_writes: Option<String>,
}

impl Files {
    /// The path a program's file name stands for.
    pub fn path(&self, name: &str) -> PathBuf {
        let p = Path::new(name);
        match &self.dir {
            Some(d) if p.is_relative() => d.join(p),
            _ => p.to_path_buf(),
        }
    }

    /// The path to write `name` to, or why the program may not write.
    pub fn writable(&self, name: &str) -> Result<PathBuf, String> {
        match &self.no_writes {
            Some(why) => Err(why.clone()),
            None => Ok(self.path(name)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relative_names_go_into_the_directory() {
        let f = Files {
            dir: Some(PathBuf::from("/tmp/case")),
            no_writes: None,
        };
        assert_eq!(f.path("data/q.json"), PathBuf::from("/tmp/case/data/q.json"));
        assert_eq!(f.path("/abs/q.json"), PathBuf::from("/abs/q.json"));
        assert_eq!(Files::default().path("q.json"), PathBuf::from("q.json"));
    }

    #[test]
    fn writes_can_be_refused() {
        let f = Files {
            dir: None,
            no_writes: Some("no".into()),
        };
        assert_eq!(f.writable("q.json"), Err("no".to_string()));
        assert_eq!(f.path("q.json"), PathBuf::from("q.json"));
    }
}
