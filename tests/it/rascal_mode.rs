//! The plain-Rascal mode from the command line: `.rbx` and `.rbxScript`
//! files, `--rascal` for any file, `rsx check` and `rsx compile` of plain
//! scripts, `--target emit` writing commands as typed.

use std::path::PathBuf;
use std::process::Command;

/// A fresh folder for one test: tests run at once in one process, so each
/// has its own (one test removing a shared folder broke another's files).
fn dir(test: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rsx-rascal-mode-{}-{test}", std::process::id()));
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

fn rsx(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_rsx"))
        .args(args)
        .env("NO_COLOR", "1")
        .output()
        .expect("rsx runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

const POD_SCRIPT: &str = "<!-- Robix Pod Script --> \n\n<podScript version=\"1.0.0\">\n <name>demo</name>\n\n <text>macro React\nMOVE 1 to 800 &amp; &lt;x>\nend\nreact  2\nwait +1\n</text>\n</podScript>\n";

#[test]
fn files_flags_and_subcommands() {
    let d = dir("files");
    let script = d.join("demo.rbxScript");
    std::fs::write(&script, POD_SCRIPT).expect("write");
    let s = script.to_str().expect("path");
    // The firmware stand-in refuses `&`: a Robix code at the place, in the text.
    let (code, _, err) = rsx(&["run", s, "--virtual-time"]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("Robix error 103: End of command expected."), "{err}");
    assert!(err.contains("demo.rbxScript:2:15"), "{err}");
    // `rsx compile` of a Pod GUI file writes its text, once it checks.
    std::fs::write(&script, POD_SCRIPT.replace(" &amp; &lt;x>", "")).expect("write");
    let out = d.join("demo.rbx");
    let o = out.to_str().expect("path");
    let (code, _, err) = rsx(&["compile", s, "-o", o]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&out).expect("written");
    assert_eq!(text, "macro React\nMOVE 1 to 800\nend\nreact  2\nwait +1\n");
    // `--target emit` writes the commands as typed; `react  2` runs once.
    let (code, stdout, err) = rsx(&["run", o, "--target", "emit"]);
    assert_eq!((code, stdout.as_str()), (0, "MOVE 1 to 800\nwait +1\n"), "{err}");
    // `rsx check` walks it; a bad one fails with the Robix error.
    assert_eq!(rsx(&["check", o]).0, 0);
    let bad = d.join("bad.rbx");
    std::fs::write(&bad, "move 1 to 5\nmacro m\n  pause 5\nend\nm 0\n").expect("write");
    let (code, _, err) = rsx(&["check", bad.to_str().expect("path")]);
    assert_eq!(code, 1);
    assert!(err.contains("Robix error 517"), "{err}");
    // Any file with --rascal; the same text as .rsx is another language.
    let txt = d.join("plain.txt");
    std::fs::write(&txt, "macro if\nmove 1 by 10\nend\nif 2\n").expect("write");
    let t = txt.to_str().expect("path");
    let (code, stdout, err) = rsx(&["run", t, "--rascal", "--target", "emit"]);
    assert_eq!(
        (code, stdout.as_str()),
        (0, "move 1 by 10\nmove 1 by 10\n"),
        "{err}"
    );
    let (code, _, err) = rsx(&["run", t, "--target", "emit"]);
    assert_eq!(code, 1);
    assert!(err.contains("rsx run --rascal"), "{err}");
    // An unreadable Pod GUI file is a usage error.
    std::fs::write(&script, "<podScript><text>&#65;</text></podScript>").expect("write");
    let (code, _, err) = rsx(&["run", s]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("as a Robix pod script"), "{err}");
    let _ = std::fs::remove_dir_all(&d);
}

/// The files the Robix Pod GUI reads and refuses (checked against it): an
/// XML declaration before the script is read; a byte order mark before it,
/// or an empty `<text/>`, makes the file unreadable (a usage error).
#[test]
fn pod_scripts_read_and_refused_as_the_pod_gui_does() {
    let d = dir("gui");
    std::fs::create_dir_all(&d).expect("dir");
    let body = "<!-- Robix Pod Script -->\n<podScript version=\"1.0.0\">\n <name>x</name>\n <text>move 1 to 100</text>\n</podScript>\n";
    let cases = [
        (
            "declared.rbxScript",
            format!("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n{body}"),
            0,
            "move 1 to 100\n",
        ),
        ("bom.rbxScript", format!("\u{feff}{body}"), 2, "byte order mark"),
        (
            "bom_declared.rbxScript",
            format!("\u{feff}<?xml version=\"1.0\"?>\n{body}"),
            2,
            "byte order mark",
        ),
        (
            "empty.rbxScript",
            body.replace("<text>move 1 to 100</text>", "<text/>"),
            2,
            "<text/> is empty",
        ),
    ];
    for (name, text, want, said) in cases {
        let path = d.join(name);
        std::fs::write(&path, text).expect("write");
        let (code, stdout, err) = rsx(&["run", path.to_str().expect("path"), "--target", "emit"]);
        assert_eq!(code, want, "{name}: {err}");
        if want == 0 {
            assert_eq!(stdout, said, "{name}");
        } else {
            assert!(err.contains(said), "{name}: {err}");
        }
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_script_that_repeats_forever_stops_on_ctrl_c_and_checks_once() {
    let d = dir("forever");
    std::fs::create_dir_all(&d).expect("dir");
    let f = d.join("sway.rbx");
    std::fs::write(&f, "macro sway\nmove 1 by 10\nmove 1 by -10\nend\nsway 0\n").expect("write");
    // `rsx check` runs the endless repeat once, so it ends.
    assert_eq!(rsx(&["check", f.to_str().expect("path")]).0, 0);
    let mut child = Command::new(env!("CARGO_BIN_EXE_rsx"))
        .args(["run", f.to_str().expect("path")])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("spawn");
    std::thread::sleep(std::time::Duration::from_millis(600));
    // SIGINT, as Ctrl-C sends it.
    let _ = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status();
    let status = child.wait().expect("exits");
    assert_eq!(status.code(), Some(130));
    let _ = std::fs::remove_dir_all(&d);
}
