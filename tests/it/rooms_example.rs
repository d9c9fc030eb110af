//! Runs the headline example, `examples/rooms.rsx`, as a user would (the
//! `rsx` binary, in a fresh directory) and checks what it prints and the
//! two files it leaves: the shared map and the policy drawing.

use std::path::Path;
use std::process::Command;

use rsx::stdlib::qlearn::persist;

/// The normalized Q of the published 6-room tutorial (alpha = gamma = 0.8),
/// rows A..F (from), columns A..F (to), 0 where there is no door.
const TUTORIAL: [[i64; 6]; 6] = [
    [0, 0, 0, 0, 80, 0],
    [0, 0, 0, 64, 0, 100],
    [0, 0, 0, 64, 0, 0],
    [0, 80, 51, 0, 80, 0],
    [64, 0, 0, 64, 0, 100],
    [0, 80, 0, 0, 80, 100],
];

#[test]
fn rooms_example_learns_the_tutorial_table_and_shares_it() {
    let dir = tempfile::tempdir().expect("a temporary directory");
    let example = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/rooms.rsx");
    let out = Command::new(env!("CARGO_BIN_EXE_rsx"))
        .arg("run")
        .arg(&example)
        .args(["--", "."])
        .current_dir(dir.path())
        .output()
        .expect("rsx runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "exit {:?}\n{stdout}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        out.stderr.is_empty(),
        "no progress bar or noise when stderr is not a terminal"
    );

    // The printed normalized table, row by row.
    let lines: Vec<&str> = stdout.lines().collect();
    let at = lines
        .iter()
        .position(|l| l.starts_with("Normalized Q"))
        .expect("a normalized table");
    for (i, row) in TUTORIAL.iter().enumerate() {
        let cells: Vec<&str> = lines[at + 2 + i].split_whitespace().collect();
        assert_eq!(cells[0], ["A", "B", "C", "D", "E", "F"][i]);
        for (j, want) in row.iter().enumerate() {
            let got = if cells[j + 1] == "-" {
                0
            } else {
                cells[j + 1].parse().expect("a number")
            };
            assert_eq!(got, *want, "row {}, column {j}", cells[0]);
        }
    }
    assert!(
        stdout.contains("From room C, the agent's start: C -> D -> B -> F"),
        "{stdout}"
    );
    assert!(stdout.contains("  A: A -> E -> F\n"), "{stdout}");

    // The shared map holds the same (un-normalized) values: 500 / 400 / 320 / 256.
    let map = persist::load(&dir.path().join("rooms.qmap.json")).expect("the map loads");
    let t = map.normalized();
    let g = &t.graph;
    for (i, row) in TUTORIAL.iter().enumerate() {
        for (j, want) in row.iter().enumerate() {
            let got = g.action(i, j).map_or(0, |a| t.q[a] as i64);
            assert_eq!(got, *want);
        }
    }
    assert_eq!(map.meta.alpha, Some(0.8));
    assert_eq!(map.meta.episodes, Some(1000));
    assert_eq!(map.meta.goal.as_deref(), Some("F"));

    let svg = std::fs::read_to_string(dir.path().join("rooms.svg")).expect("the drawing");
    assert!(svg.starts_with("<svg xmlns=\"http://www.w3.org/2000/svg\""));
    assert!(svg.trim_end().ends_with("</svg>"));
    // Nothing else is left behind (no temporary files).
    let mut names: Vec<String> = std::fs::read_dir(dir.path())
        .expect("readable")
        .map(|e| e.expect("an entry").file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["rooms.qmap.json", "rooms.svg"]);
}

/// Without an argument the two files go into `out/`, as the README's first
/// command does (`-- .` above: the current folder).
#[test]
fn rooms_example_writes_into_out_by_default() {
    let dir = tempfile::tempdir().expect("a temporary directory");
    std::fs::create_dir(dir.path().join("out")).expect("out/");
    let example = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/rooms.rsx");
    let out = Command::new(env!("CARGO_BIN_EXE_rsx"))
        .args(["run", "--virtual-time"])
        .arg(&example)
        .current_dir(dir.path())
        .output()
        .expect("rsx runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}");
    assert!(
        stdout
            .contains("Saved the shared map to out/rooms.qmap.json and the policy drawing to out/rooms.svg"),
        "{stdout}"
    );
    assert!(dir.path().join("out/rooms.qmap.json").is_file());
    assert!(dir.path().join("out/rooms.svg").is_file());
    assert!(!dir.path().join("rooms.svg").exists());
}
