//! The package's own metadata: `rust-version` is what the build needs (the
//! highest `rust-version` of every package the lock file resolves, dev and
//! build dependencies included), the license it names has its file, and
//! the fields a registry shows are filled in. Read with `cargo metadata`
//! from the lock file, offline, for this machine's platform: a build
//! downloads only the packages its platform needs, so the others (an
//! Android or Windows crate the lock file names) may be absent.

use std::process::Command;

/// The host's target triple, from `rustc -vV`.
fn host() -> String {
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let out = Command::new(rustc).arg("-vV").output().expect("rustc -vV runs");
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    let host = text.lines().find_map(|l| l.strip_prefix("host: "));
    host.expect("rustc -vV names the host").trim().to_string()
}

fn metadata() -> serde_json::Value {
    let cargo = option_env!("CARGO").unwrap_or("cargo");
    let out = Command::new(cargo)
        .args(["metadata", "--format-version", "1", "--locked", "--offline"])
        .args(["--filter-platform", &host()])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("cargo metadata runs");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).expect("cargo metadata's JSON")
}

/// `1.88` and `1.88.0` alike.
fn version(v: &str) -> Vec<u64> {
    let mut parts: Vec<u64> = v.split('.').map(|p| p.parse().unwrap_or(0)).collect();
    parts.resize(3, 0);
    parts
}

#[test]
fn rust_version_is_what_the_build_needs() {
    let m = metadata();
    let resolved: Vec<&str> = m["resolve"]["nodes"]
        .as_array()
        .expect("a resolve graph")
        .iter()
        .filter_map(|n| n["id"].as_str())
        .collect();
    let packages = m["packages"].as_array().expect("packages");
    let ours = packages
        .iter()
        .find(|p| p["name"] == "rsx")
        .and_then(|p| p["rust_version"].as_str())
        .expect("rsx sets rust-version");
    let (needed, by) = packages
        .iter()
        .filter(|p| p["name"] != "rsx" && p["id"].as_str().is_some_and(|id| resolved.contains(&id)))
        .filter_map(|p| Some((p["rust_version"].as_str()?, p["name"].as_str()?)))
        .max_by(|a, b| version(a.0).cmp(&version(b.0)))
        .expect("dependencies with a rust-version");
    assert_eq!(
        version(ours),
        version(needed),
        "Cargo.toml says rust-version {ours}; {by} needs {needed}"
    );
}

#[test]
fn the_license_and_the_registry_fields_are_there() {
    let m = metadata();
    let rsx = m["packages"]
        .as_array()
        .and_then(|ps| ps.iter().find(|p| p["name"] == "rsx"))
        .expect("the rsx package")
        .clone();
    assert_eq!(rsx["license"], "MIT");
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let license = std::fs::read_to_string(root.join("LICENSE")).expect("a LICENSE file");
    assert!(license.starts_with("MIT License"), "{license}");
    assert_eq!(rsx["readme"].as_str().map(|r| root.join(r).is_file()), Some(true));
    for field in ["keywords", "categories"] {
        assert!(rsx[field].as_array().is_some_and(|a| !a.is_empty()), "no {field}");
    }
    assert!(rsx["description"].as_str().is_some_and(|d| !d.is_empty()));
    // MQTT and the viewer are default features that `--no-default-features` leaves out.
    assert_eq!(rsx["features"]["default"], serde_json::json!(["mqtt", "viewer"]));
}
