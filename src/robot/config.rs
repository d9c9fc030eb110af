//! Pod configuration files (TOML).
//!
//! ```toml
//! name = "arm"          # shown in traces
//! digouts = 2
//! sensors = 8
//! jump_speed = 6000     # units per second for `jump`
//! servos = 6            # how many servos (all with default settings) ...
//!
//! [[servo]]             # ... or one table per servo, in order
//! minpos = -1000
//! maxpos = 1000
//! maxspd = 50
//! ```

use std::path::Path;

use serde::Deserialize;

use crate::robot::pod::{PodConfig, ServoConfig, PHYS_MAX, PHYS_MIN, RATE_MAX, RATE_MIN};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PodFile {
    name: Option<String>,
    servos: Option<usize>,
    digouts: Option<usize>,
    sensors: Option<usize>,
    jump_speed: Option<i64>,
    #[serde(default)]
    servo: Vec<ServoConfig>,
}

/// Most servos, digouts or sensors a pod may have (Usbor ids 1..32/48).
const MAX_SERVOS: usize = 32;
const MAX_SENSORS: usize = 48;

/// Reads and validates a pod configuration.
pub fn load_pod(path: &Path) -> Result<PodConfig, String> {
    let text =
        std::fs::read_to_string(path).map_err(|e| format!("cannot read pod file {}: {e}", path.display()))?;
    parse_pod(&text).map_err(|e| format!("{}: {e}", path.display()))
}

pub fn parse_pod(text: &str) -> Result<PodConfig, String> {
    let f: PodFile = toml::from_str(text).map_err(|e| e.to_string())?;
    let classic = PodConfig::classic();
    let servos = if f.servo.is_empty() {
        vec![ServoConfig::default(); f.servos.unwrap_or(classic.servos.len())]
    } else {
        if let Some(n) = f.servos {
            if n != f.servo.len() {
                return Err(format!(
                    "`servos = {n}` but {} [[servo]] tables are given",
                    f.servo.len()
                ));
            }
        }
        f.servo
    };
    if servos.is_empty() || servos.len() > MAX_SERVOS {
        return Err(format!(
            "a pod has 1 to {MAX_SERVOS} servos, not {}",
            servos.len()
        ));
    }
    for (i, s) in servos.iter().enumerate() {
        let n = i + 1;
        if !(PHYS_MIN..=PHYS_MAX).contains(&s.p0pos) {
            return Err(format!(
                "servo {n}: p0pos {} is outside {PHYS_MIN}..{PHYS_MAX}",
                s.p0pos
            ));
        }
        let (lo, hi) = (PHYS_MIN - s.p0pos, PHYS_MAX - s.p0pos);
        for (name, v) in [("minpos", s.minpos), ("maxpos", s.maxpos), ("initpos", s.initpos)] {
            if !(lo..=hi).contains(&v) {
                return Err(format!("servo {n}: {name} {v} is outside {lo}..{hi}"));
            }
        }
        if s.minpos > s.maxpos || s.initpos < s.minpos || s.initpos > s.maxpos {
            return Err(format!("servo {n}: needs minpos <= initpos <= maxpos"));
        }
        for (name, v) in [("maxspd", s.maxspd), ("accel", s.accel), ("decel", s.decel)] {
            if !(RATE_MIN..=RATE_MAX).contains(&v) {
                return Err(format!("servo {n}: {name} {v} is outside {RATE_MIN}..{RATE_MAX}"));
            }
        }
        if !(0..=100).contains(&s.power) {
            return Err(format!("servo {n}: power {} is outside 0..100", s.power));
        }
    }
    let digouts = f.digouts.unwrap_or(classic.digouts);
    let sensors = f.sensors.unwrap_or(classic.sensors);
    if digouts > MAX_SERVOS || sensors > MAX_SENSORS {
        return Err(format!("at most {MAX_SERVOS} digouts and {MAX_SENSORS} sensors"));
    }
    let jump_speed = f.jump_speed.unwrap_or(classic.jump_speed);
    if !(1..=1_000_000).contains(&jump_speed) {
        return Err(format!("jump_speed {jump_speed} is outside 1..1000000"));
    }
    Ok(PodConfig {
        name: f.name.unwrap_or(classic.name),
        servos,
        digouts,
        sensors,
        jump_speed,
    })
}
