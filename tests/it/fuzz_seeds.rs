//! Every committed fuzz seed (`fuzz/seeds/`) through the fuzz target it was
//! written for, with the targets' own checks (`fuzz/targets.rs`, shared with
//! `fuzz/fuzz_targets/`): an input that once crashed a target and was added
//! to its seeds stays a regression test of `cargo test`, without
//! cargo-fuzz or a nightly toolchain.

use std::path::{Path, PathBuf};

#[allow(dead_code)]
mod targets {
    include!(concat!(env!("CARGO_MANIFEST_DIR"), "/fuzz/targets.rs"));
}

type Target = (&'static str, fn(&[u8]));

/// Each seed folder and the targets that read it (as `fuzz/README.md` says).
const FOLDERS: &[(&str, &[Target])] = &[
    ("hub", &[("hub_frame", targets::hub_frame)]),
    ("loaders", &[("loaders", targets::loaders)]),
    ("mqtt", &[("mqtt", targets::mqtt)]),
    ("nexus", &[("nexus_wire", targets::nexus_wire)]),
    (
        "rsx",
        &[
            ("parse", targets::parse),
            ("check", targets::check),
            ("run", targets::run),
            ("compile", targets::compile),
            ("lsp", targets::lsp),
            ("fmt", targets::fmt),
        ],
    ),
];

fn seeds() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/seeds")
}

fn files(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file())
        .collect();
    v.sort();
    v
}

/// Replays one folder; the seeds that failed, with why.
fn replay(folder: &str, targets: &[Target]) -> Vec<String> {
    let mut failures = Vec::new();
    let inputs = files(&seeds().join(folder));
    assert!(inputs.len() >= 10, "{folder}: only {} seeds", inputs.len());
    for path in inputs {
        let data = std::fs::read(&path).expect("a seed reads");
        for (name, target) in targets {
            let data = data.clone();
            if let Err(e) = std::panic::catch_unwind(move || target(&data)) {
                let why = e
                    .downcast_ref::<String>()
                    .cloned()
                    .or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_default();
                failures.push(format!("{name} on {}: {why}", path.display()));
            }
        }
    }
    failures
}

#[test]
fn every_seed_folder_has_its_targets() {
    let mut found: Vec<String> = std::fs::read_dir(seeds())
        .expect("fuzz/seeds")
        .filter_map(|e| e.ok())
        .filter(|e| e.path().is_dir())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    found.sort();
    let listed: Vec<&str> = FOLDERS.iter().map(|f| f.0).collect();
    assert_eq!(found, listed);
}

fn replay_folder(folder: &str) {
    let (_, targets) = FOLDERS.iter().find(|f| f.0 == folder).expect("a listed folder");
    let failures = replay(folder, targets);
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

#[test]
fn hub_seeds() {
    replay_folder("hub");
}

#[test]
fn loader_seeds() {
    replay_folder("loaders");
}

#[test]
fn mqtt_seeds() {
    replay_folder("mqtt");
}

#[test]
fn nexus_seeds() {
    replay_folder("nexus");
}

#[test]
fn program_seeds() {
    replay_folder("rsx");
}
