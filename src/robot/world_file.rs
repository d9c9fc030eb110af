//! Reading an arena file (`--world FILE`, docs/robot.md, "The arena file"):
//! every key that has a sensible default may be left out, and every key
//! that is missing without one is reported at once, not one per run.

use serde::Deserialize;

use super::world::{Area, Gait, Landmark, LandmarkKind, LightSensor, RobotStart, World};

#[derive(Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawArea {
    width: Option<f64>,
    height: Option<f64>,
}

#[derive(Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRobot {
    start: Option<String>,
    heading: Option<f64>,
    speed: Option<f64>,
}

#[derive(Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawGait {
    step_macro: Option<String>,
    step_length: Option<f64>,
    turn_macro: Option<String>,
    turn_angle: Option<f64>,
    counter_turn_macro: Option<String>,
}

#[derive(Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSensor {
    light: Option<i64>,
    radius: Option<f64>,
    white: Option<i64>,
    black: Option<i64>,
    ambient: Option<i64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLandmark {
    name: Option<String>,
    x: Option<f64>,
    y: Option<f64>,
    kind: Option<LandmarkKind>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawWorld {
    area: Option<RawArea>,
    #[serde(default)]
    robot: RawRobot,
    #[serde(default)]
    gait: RawGait,
    #[serde(default)]
    sensor: RawSensor,
    #[serde(rename = "landmark", default)]
    landmarks: Vec<RawLandmark>,
}

/// The defaults of the keys that may be left out: those of the built-in
/// arena (`examples/arena.toml`).
pub const DEFAULT_START: &str = "origin";
pub const DEFAULT_SPEED: f64 = 0.087;
pub const DEFAULT_STEP_LENGTH: f64 = 0.05;
pub const DEFAULT_TURN_ANGLE: f64 = 15.0;

/// The world of a file's text, before its values are checked; every key
/// that is required and missing is named in one error.
pub fn read(text: &str) -> Result<World, String> {
    let raw: RawWorld = toml::from_str(text).map_err(|e| e.to_string())?;
    let mut missing: Vec<String> = Vec::new();
    fn need(v: Option<f64>, key: &str, missing: &mut Vec<String>) -> f64 {
        if v.is_none() {
            missing.push(key.to_string());
        }
        v.unwrap_or(0.0)
    }
    let area = raw.area.unwrap_or_default();
    let area = Area {
        width: need(area.width, "area.width", &mut missing),
        height: need(area.height, "area.height", &mut missing),
    };
    let mut landmarks = Vec::with_capacity(raw.landmarks.len());
    for (i, l) in raw.landmarks.into_iter().enumerate() {
        let which = match &l.name {
            Some(n) => format!("landmark `{n}`"),
            None => format!("landmark {}", i + 1),
        };
        if l.name.is_none() {
            missing.push(format!("{which}: name"));
        }
        let x = need(l.x, &format!("{which}: x"), &mut missing);
        let y = need(l.y, &format!("{which}: y"), &mut missing);
        landmarks.push(Landmark {
            name: l.name.unwrap_or_default(),
            x,
            y,
            kind: l.kind.unwrap_or(LandmarkKind::Plain),
        });
    }
    if !missing.is_empty() {
        let n = missing.len();
        return Err(format!(
            "{n} required key{} missing: {}",
            if n == 1 { " is" } else { "s are" },
            missing.join(", ")
        ));
    }
    let (r, g, s) = (raw.robot, raw.gait, raw.sensor);
    Ok(World {
        area,
        robot: RobotStart {
            start: r.start.unwrap_or_else(|| DEFAULT_START.into()),
            heading: r.heading.unwrap_or(0.0),
            speed: r.speed.unwrap_or(DEFAULT_SPEED),
        },
        gait: Gait {
            step_macro: g.step_macro.unwrap_or_else(|| "step".into()),
            step_length: g.step_length.unwrap_or(DEFAULT_STEP_LENGTH),
            turn_macro: g.turn_macro.unwrap_or_else(|| "turn".into()),
            turn_angle: g.turn_angle.unwrap_or(DEFAULT_TURN_ANGLE),
            counter_turn_macro: g.counter_turn_macro,
        },
        sensor: LightSensor {
            light: s.light.unwrap_or(1),
            radius: s.radius.unwrap_or(0.10),
            white: s.white.unwrap_or(900),
            black: s.black.unwrap_or(100),
            ambient: s.ambient.unwrap_or(500),
        },
        landmarks,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_missing_key_is_named_at_once() {
        let e = read("[area]\nwidth = 2.0\n[[landmark]]\nname = \"a\"\n[[landmark]]\nx = 1.0\ny = 1.0\n")
            .err()
            .unwrap_or_default();
        assert_eq!(
            e,
            "4 required keys are missing: area.height, landmark `a`: x, landmark `a`: y, landmark 2: name"
        );
        let e = read("").err().unwrap_or_default();
        assert_eq!(e, "2 required keys are missing: area.width, area.height");
    }

    #[test]
    fn the_rest_has_the_built_in_arena_s_defaults() {
        let w =
            read("[area]\nwidth = 1.0\nheight = 1.0\n[[landmark]]\nname = \"origin\"\nx = 0.5\ny = 0.5\n")
                .expect("a world");
        assert_eq!(w.robot.start, "origin");
        assert_eq!((w.robot.heading, w.robot.speed), (0.0, 0.087));
        assert_eq!(
            (w.gait.step_macro.as_str(), w.gait.turn_macro.as_str()),
            ("step", "turn")
        );
        assert_eq!((w.gait.step_length, w.gait.turn_angle), (0.05, 15.0));
        assert_eq!(w.gait.counter_turn_macro, None);
        assert_eq!(
            (
                w.sensor.light,
                w.sensor.radius,
                w.sensor.white,
                w.sensor.black,
                w.sensor.ambient
            ),
            (1, 0.10, 900, 100, 500)
        );
        assert_eq!(w.landmarks[0].kind, LandmarkKind::Plain);
        // An unknown key is still an error.
        assert!(read("[area]\nwidth = 1.0\nheight = 1.0\nwidht = 2.0\n").is_err());
    }
}
