//! `rsx scenario` in real time, through its embedded hub and through a
//! real Mosquitto: the same log as in virtual time (time stamps and
//! message lines; only the times differ), and a timeline.

#[cfg(feature = "mqtt")]
use crate::mqtt_support::Broker;
use crate::net_process::rsx;

/// The log lines of a run, without their time stamps, and the time of the
/// line that contains `marker`.
fn lines(out: &str, marker: &str) -> (Vec<String>, Option<f64>) {
    let mut at = None;
    let mut v = Vec::new();
    for l in out.lines() {
        let (stamp, rest) = l.split_once("] ").unwrap_or(("", l));
        if rest.contains(marker) && at.is_none() {
            at = stamp
                .trim_start_matches('[')
                .trim()
                .trim_end_matches('s')
                .parse()
                .ok();
        }
        v.push(rest.to_string());
    }
    v.sort();
    (v, at)
}

fn scenario(args: &[&str]) -> (i32, String, String) {
    let out = rsx().arg("scenario").args(args).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn check_fault_log(real: &str, virt: &str) {
    let (r, halt_at) = lines(real, "-> * halt");
    let (v, _) = lines(virt, "-> * halt");
    assert_eq!(r, v, "real time:\n{real}\nvirtual time:\n{virt}");
    // Warning after 1.5 s, failure and halt after 3 s: within 10 %.
    let at = halt_at.expect("a halt line");
    assert!((2.9..=3.3).contains(&at), "halt at {at} s:\n{real}");
}

#[test]
fn a_real_time_scenario_logs_what_virtual_time_logs() {
    let toml = "tests/golden/scenario/fault.toml";
    let (code, virt, _) = scenario(&[toml, "--virtual-time"]);
    assert_eq!(code, 3);
    let (code, real, err) = scenario(&[toml]);
    assert_eq!(code, 3, "{err}");
    check_fault_log(&real, &virt);
}

#[cfg(feature = "mqtt")]
#[test]
fn a_real_time_scenario_runs_over_mosquitto_with_its_timeline() {
    let broker = Broker::start();
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("fault.svg");
    let toml = "tests/golden/scenario/fault.toml";
    let (_, virt, _) = scenario(&[toml, "--virtual-time"]);
    let url = broker.url("scen", "");
    let (code, real, err) = scenario(&[toml, "--hub", &url, "--timeline", svg.to_str().unwrap()]);
    assert_eq!(code, 3, "{err}");
    check_fault_log(&real, &virt);
    let picture = std::fs::read_to_string(&svg).unwrap();
    // The halt arrow is drawn with its kind in its tooltip (a label is left
    // out where it would cover another one: the failure sent at the same
    // moment may take its place).
    assert!(
        picture.contains("waiter → quiet: halt at"),
        "a halt arrow:\n{picture}"
    );
    // The quiet robot's end is drawn where it ended (about 3 s), not at 0.
    assert!(picture.contains("quiet stopped at 3."), "{picture}");
}
