//! The pod's rules, each at its boundary: what a property command accepts
//! and refuses (rates, `p0pos`, the limits and `initpos` against each other
//! and against where the servo is), the range of a move, a jump servo, a
//! servo without power, `power` and `wait` at their ends, a command that
//! would run past the end of robot time, reading properties, and `reset`.
//! Refusals are checked by their message, so a check that passes for the
//! wrong reason (a later check refusing instead) fails here.
//!
//! Unit tests of `robot::pod` so that `cargo mutants -C --lib -- robot::`
//! sees them (docs/benchmarks.md, "The suite against planted bugs").

use crate::rascal::native;
use crate::robot::command::{Command, MAX_WAIT_TENTHS};
use crate::robot::pod::{Pod, PodConfig, ServoKind};
use crate::robot::RobotError;

fn classic() -> Pod {
    Pod::new(PodConfig::classic())
}

/// Runs one Robix command; its duration in ms, or the refusal's message.
fn run(pod: &mut Pod, text: &str) -> Result<u64, String> {
    let cmd = match native::parse(text, pod.servos.len(), pod.digouts.len()) {
        Ok((cmd, _)) => cmd,
        Err(e) => panic!("`{text}` does not parse: {e:?}"),
    };
    apply(pod, &cmd)
}

fn apply(pod: &mut Pod, cmd: &Command) -> Result<u64, String> {
    pod.apply(cmd).map_err(|e| match e {
        RobotError::Refused { message, .. } => message,
        // A pod never stops by itself (only a clock does).
        RobotError::Interrupted => panic!("a pod stopped by itself"),
    })
}

/// Runs commands that must be accepted.
fn ok(pod: &mut Pod, texts: &[&str]) {
    for text in texts {
        if let Err(e) = run(pod, text) {
            panic!("`{text}` was refused: {e}");
        }
    }
}

/// `text` must be refused with exactly `message`, leaving the pod as it was.
fn refused(pod: &mut Pod, text: &str, message: &str) {
    let before = pod.clone();
    assert_eq!(run(pod, text), Err(message.to_string()), "`{text}`");
    assert_eq!(*pod, before, "`{text}` changed the pod");
}

#[test]
fn rates_are_1_to_10000_and_default_restores_the_configured_one() {
    let mut pod = classic();
    ok(&mut pod, &["maxspd 1 1", "accel 2 10000", "decel 3 5000"]);
    assert_eq!(
        (pod.servos[0].maxspd, pod.servos[1].accel, pod.servos[2].decel),
        (1, 10000, 5000)
    );
    refused(
        &mut pod,
        "maxspd 1 0",
        "maxspd 0 is out of range: it must be 1..10000",
    );
    refused(
        &mut pod,
        "accel 1 10001",
        "accel 10001 is out of range: it must be 1..10000",
    );
    ok(&mut pod, &["maxspd 1 default"]);
    assert_eq!(pod.servos[0].maxspd, 100);
}

#[test]
fn p0pos_keeps_every_limit_inside_the_physical_range() {
    let mut pod = classic();
    // 3200 - 1400 = 1800 and 3200 + 1400 = 4600: inside 800..5400.
    ok(&mut pod, &["p0pos 1 3200"]);
    assert_eq!(pod.servos[0].p0pos, 3200);
    refused(
        &mut pod,
        "p0pos 1 700",
        "p0pos 700 is out of range: it must be 800..5400",
    );
    refused(
        &mut pod,
        "p0pos 1 2000",
        "p0pos 2000 would put servo 1's minpos -1400 outside the physical range 800..5400",
    );
    // Only the top end is out: 3500 + 2000 > 5400 (3500 - 2000 would not be).
    ok(&mut pod, &["p0pos 2 3000", "maxpos 2 2000"]);
    refused(
        &mut pod,
        "p0pos 2 3500",
        "p0pos 3500 would put servo 2's maxpos 2000 outside the physical range 800..5400",
    );
}

#[test]
fn limits_are_inside_the_physical_range_around_p0pos() {
    let mut pod = classic();
    // p0pos 3000: -2200..2400.
    ok(&mut pod, &["minpos 1 -2200", "maxpos 1 2400"]);
    assert_eq!((pod.servos[0].minpos, pod.servos[0].maxpos), (-2200, 2400));
    assert_eq!(pod.servos[0].initpos, 0, "setting the limits leaves initpos");
    refused(
        &mut pod,
        "minpos 1 -2201",
        "minpos -2201 is out of range: with p0pos 3000 it must be -2200..2400",
    );
    refused(
        &mut pod,
        "maxpos 1 2401",
        "maxpos 2401 is out of range: with p0pos 3000 it must be -2200..2400",
    );
    refused(
        &mut pod,
        "initpos 1 2401",
        "initpos 2401 is out of range: with p0pos 3000 it must be -2200..2400",
    );
    ok(&mut pod, &["minpos 1 default", "maxpos 1 default"]);
    assert_eq!((pod.servos[0].minpos, pod.servos[0].maxpos), (-1400, 1400));
}

#[test]
fn minpos_stays_at_or_below_maxpos_the_position_and_initpos() {
    let mut pod = classic();
    // Servo 1 at 0 with initpos 0: minpos 0 is allowed, 1 is not.
    ok(&mut pod, &["minpos 1 0"]);
    assert_eq!(pod.servos[0].minpos, 0);
    refused(&mut pod, "minpos 1 1", "servo 1 is at 0, below the new minpos 1");
    // At 200, initpos still 0.
    ok(&mut pod, &["minpos 1 default", "move 1 to 200"]);
    refused(
        &mut pod,
        "minpos 1 100",
        "servo 1's initpos 0 is below the new minpos 100",
    );
    // Everything at 500: minpos may equal maxpos, not pass it.
    ok(
        &mut pod,
        &["maxpos 2 500", "initpos 2 500", "move 2 to 500", "minpos 2 500"],
    );
    assert_eq!((pod.servos[1].minpos, pod.servos[1].maxpos), (500, 500));
    refused(
        &mut pod,
        "minpos 2 501",
        "minpos 501 is above servo 2's maxpos 500",
    );
}

#[test]
fn maxpos_stays_at_or_above_minpos_the_position_and_initpos() {
    let mut pod = classic();
    ok(&mut pod, &["maxpos 1 0"]);
    assert_eq!(pod.servos[0].maxpos, 0);
    refused(
        &mut pod,
        "maxpos 1 -1",
        "servo 1 is at 0, above the new maxpos -1",
    );
    ok(&mut pod, &["maxpos 1 default", "move 1 to -200"]);
    refused(
        &mut pod,
        "maxpos 1 -100",
        "servo 1's initpos 0 is above the new maxpos -100",
    );
    ok(
        &mut pod,
        &[
            "minpos 2 -500",
            "initpos 2 -500",
            "move 2 to -500",
            "maxpos 2 -500",
        ],
    );
    assert_eq!((pod.servos[1].minpos, pod.servos[1].maxpos), (-500, -500));
    refused(
        &mut pod,
        "maxpos 2 -501",
        "maxpos -501 is below servo 2's minpos -500",
    );
}

#[test]
fn initpos_is_within_the_limits_ends_included() {
    let mut pod = classic();
    ok(&mut pod, &["initpos 1 -1400"]);
    assert_eq!(pod.servos[0].initpos, -1400);
    ok(&mut pod, &["initpos 1 1400"]);
    assert_eq!(pod.servos[0].initpos, 1400);
    assert_eq!((pod.servos[0].minpos, pod.servos[0].maxpos), (-1400, 1400));
    refused(
        &mut pod,
        "initpos 1 -1401",
        "initpos -1401 is outside servo 1's limits (minpos -1400, maxpos 1400)",
    );
    refused(
        &mut pod,
        "initpos 1 1401",
        "initpos 1401 is outside servo 1's limits (minpos -1400, maxpos 1400)",
    );
    ok(&mut pod, &["initpos 1 default"]);
    assert_eq!(pod.servos[0].initpos, 0);
}

#[test]
fn a_move_reaches_either_limit_and_no_further_and_names_its_servo() {
    let mut pod = classic();
    ok(&mut pod, &["move 2 to -1400"]);
    assert_eq!(pod.servos[1].pos, -1400);
    ok(&mut pod, &["move 2 to 1400"]);
    assert_eq!(pod.servos[1].pos, 1400);
    refused(
        &mut pod,
        "move 2 to -1401",
        "position -1401 is out of range for servo 2 (minpos -1400, maxpos 1400)",
    );
    refused(
        &mut pod,
        "move 1 to 0, 2 by 1",
        "position 1401 is out of range for servo 2 (minpos -1400, maxpos 1400)",
    );
}

#[test]
fn a_jump_servo_only_jumps() {
    let mut config = PodConfig::classic();
    config.servos[2].kind = ServoKind::Jump;
    let mut pod = Pod::new(config);
    refused(
        &mut pod,
        "move 3 to 600",
        "servo 3 is a jump servo: it cannot `move`",
    );
    // 600 units at the pod's 6000 units/s.
    assert_eq!(run(&mut pod, "jump 3 to 600"), Ok(100));
    // A ramp servo does both.
    assert_eq!(run(&mut pod, "jump 1 to 600"), Ok(100));
    assert_eq!(run(&mut pod, "move 1 to 0").map(|ms| ms > 100), Ok(true));
}

#[test]
fn power_is_0_to_100_and_a_servo_without_it_stays_where_it_is() {
    let mut pod = classic();
    ok(&mut pod, &["power 1 0", "power 2 100", "power 3 60"]);
    assert_eq!(
        (pod.servos[0].power, pod.servos[1].power, pod.servos[2].power),
        (0, 100, 60)
    );
    refused(
        &mut pod,
        "power 1 101",
        "power 101 is out of range: power is a percentage 0..100 (or on/off)",
    );
    // Servo 1 has no power: a move to where it is is no move.
    assert_eq!(run(&mut pod, "move 1 to 0"), Ok(0));
    refused(&mut pod, "move 1 to 10", "servo 1 has no power and cannot move");
}

#[test]
fn a_wait_is_0_to_the_nexus_limit() {
    let mut pod = classic();
    let wait = |tenths| Command::Wait { tenths };
    assert_eq!(apply(&mut pod, &wait(0)), Ok(0));
    assert_eq!(apply(&mut pod, &wait(5)), Ok(500));
    assert_eq!(
        apply(&mut pod, &wait(MAX_WAIT_TENTHS)),
        Ok(MAX_WAIT_TENTHS as u64 * 100)
    );
    assert_eq!(
        apply(&mut pod, &wait(-1)),
        Err("wait -1 is invalid: the time must be 0 or more tenths of a second".into())
    );
    assert_eq!(
        apply(&mut pod, &wait(MAX_WAIT_TENTHS + 1)),
        Err(format!(
            "wait {} is too long: at most {MAX_WAIT_TENTHS} tenths of a second (24.8 days)",
            MAX_WAIT_TENTHS + 1
        ))
    );
}

#[test]
fn a_command_may_end_exactly_where_robot_time_does() {
    let mut pod = classic();
    let wait = Command::Wait { tenths: 5 };
    assert_eq!(pod.apply_within(&wait, 500).ok(), Some(500));
    assert_eq!(pod.apply_within(&wait, 501).ok(), Some(500));
    let Err(RobotError::Refused { message, .. }) = pod.apply_within(&wait, 499) else {
        panic!("a 500 ms wait with 499 ms left was not refused");
    };
    assert!(
        message.starts_with("this command takes 500 ms, but robot time ends in 499 ms"),
        "{message}"
    );
}

#[test]
fn prop_reads_each_property_of_the_servo_it_names() {
    let mut pod = classic();
    ok(
        &mut pod,
        &[
            "minpos 2 -1000",
            "maxpos 2 1200",
            "initpos 2 300",
            "p0pos 2 3100",
            "maxspd 2 90",
        ],
    );
    ok(
        &mut pod,
        &[
            "accel 2 11",
            "decel 2 12",
            "invert 2 on",
            "power 2 70",
            "move 2 to -700",
        ],
    );
    let read = |name: &str| pod.prop(2, name);
    let want = [
        ("pos", -700),
        ("minpos", -1000),
        ("maxpos", 1200),
        ("initpos", 300),
        ("p0pos", 3100),
        ("maxspd", 90),
        ("accel", 11),
        ("decel", 12),
        ("invert", 1),
        ("pinned", 0),
        ("power", 70),
        ("absi", 0),
        ("MAXSPD", 90),
    ];
    for (name, value) in want {
        assert_eq!(read(name), Ok(value), "{name}");
    }
    assert_eq!(pod.prop(1, "pos"), Ok(0), "servo 1 has not moved");
    assert!(read("speed").is_err_and(|e| e.starts_with("unknown servo property `speed`")));
    assert_eq!(
        pod.prop(7, "pos"),
        Err("servo 7 does not exist: this pod has servos 1 to 6".into())
    );
    assert_eq!(
        pod.prop(0, "pos"),
        Err("servo 0 does not exist: this pod has servos 1 to 6".into())
    );
}

#[test]
fn pinned_is_1_at_either_limit_only() {
    let mut pod = classic();
    assert_eq!(pod.prop(1, "pinned"), Ok(0));
    ok(&mut pod, &["move 1 to -1400"]);
    assert_eq!(pod.prop(1, "pinned"), Ok(1));
    ok(&mut pod, &["move 1 to 1399"]);
    assert_eq!(pod.prop(1, "pinned"), Ok(0));
    ok(&mut pod, &["move 1 to 1400"]);
    assert_eq!(pod.prop(1, "pinned"), Ok(1));
}

#[test]
fn reset_restores_the_configured_pod() {
    let mut pod = classic();
    let fresh = pod.clone();
    ok(
        &mut pod,
        &["move 1 to 500", "maxspd 2 40", "power 3 off", "digout 1 on"],
    );
    assert_ne!(pod, fresh);
    pod.reset();
    assert_eq!(pod, fresh);
}

/// Of servos that take exactly as long, the first named paces the motion
/// (the one the others follow part way).
#[test]
fn on_a_tie_the_first_servo_named_paces_the_motion() {
    let mut pod = classic();
    // Mirror images, 4000 units/s² up and 16000 down and the reverse, take
    // the same time over the same distance: 2000 / 2000 + 2000 / 8000 +
    // 2000 / 32000 = 1.3125 s (every term exact, so a tie to the bit).
    ok(
        &mut pod,
        &[
            "move 1,2 to -1000",
            "accel 1 4",
            "decel 1 16",
            "accel 2 16",
            "decel 2 4",
        ],
    );
    assert_eq!(run(&mut pod, "move 1,2 to 1000"), Ok(1313));
    let Some(m) = pod.take_motion() else {
        panic!("the move left no motion");
    };
    // Servo 1's profile: 4000 * t² / 2 for its first 0.5 s (servo 2's would
    // be 125 + 2000 * 0.075 = 275 units at 0.2 s).
    assert_eq!(m.positions_at(200), vec![(0, -1000 + 80), (1, -1000 + 80)]);
}
