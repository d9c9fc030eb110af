//! The arena of the mobile robot (the seed paper's §5.1): a flat area with
//! named landmarks (the origin, white spots, the black target), a light
//! sensor that sees a spot only within a small radius, and a gait: the
//! program's macro for one step forward and its macro for one turn. Running
//! those macros on the simulated pod moves the robot's pose.
//!
//! Coordinates are metres from the south-west corner; headings are degrees
//! clockwise from north (0 = N, 90 = E).
//!
//! ```toml
//! [area]
//! width = 2.0
//! height = 2.0
//!
//! [robot]
//! start = "origin"       # landmark the robot starts on
//! heading = 0.0
//! speed = 0.05           # metres per second, for travel_time
//!
//! [gait]
//! step_macro = "step"    # one step forward ...
//! step_length = 0.05     # ... of this many metres
//! turn_macro = "turn"    # one turn ...
//! turn_angle = 15.0      # ... of this many degrees clockwise
//! counter_turn_macro = "turn_back"  # (optional) one turn the other way
//!
//! [sensor]
//! light = 1              # sensor number of the light sensor
//! radius = 0.10          # sees a spot closer than this (metres)
//! white = 900
//! black = 100
//! ambient = 500
//!
//! [[landmark]]
//! name = "origin"
//! x = 0.2
//! y = 0.2
//! kind = "origin"        # origin | white | black | plain
//! ```
//!
//! Only `area` and each landmark's `name`, `x` and `y` are required; the
//! rest defaults to the built-in arena's values (see
//! [`super::world_file`], which reads the file).

use serde::Deserialize;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LandmarkKind {
    Origin,
    White,
    Black,
    Plain,
}

impl LandmarkKind {
    pub fn text(self) -> &'static str {
        match self {
            LandmarkKind::Origin => "origin",
            LandmarkKind::White => "white",
            LandmarkKind::Black => "black",
            LandmarkKind::Plain => "plain",
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Landmark {
    pub name: String,
    pub x: f64,
    pub y: f64,
    pub kind: LandmarkKind,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Area {
    pub width: f64,
    pub height: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct RobotStart {
    pub start: String,
    pub heading: f64,
    pub speed: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Gait {
    pub step_macro: String,
    pub step_length: f64,
    pub turn_macro: String,
    pub turn_angle: f64,
    /// The macro for one turn of `turn_angle` the other way, if any.
    pub counter_turn_macro: Option<String>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct LightSensor {
    pub light: i64,
    pub radius: f64,
    pub white: i64,
    pub black: i64,
    pub ambient: i64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct World {
    pub area: Area,
    pub robot: RobotStart,
    pub gait: Gait,
    pub sensor: LightSensor,
    pub landmarks: Vec<Landmark>,
}

/// Where the robot is and which way it faces.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    pub x: f64,
    pub y: f64,
    pub heading: f64,
}

/// The arena built into rsx: 2 m × 2 m, the origin, six white spots and the
/// black target (the seed paper's layout; the paper's distance table is
/// not reproduced, so the coordinates are rsx's own).
pub const DEFAULT_WORLD: &str = include_str!("../../examples/arena.toml");

/// The eight compass directions, clockwise from north.
const COMPASS: [&str; 8] = ["N", "NE", "E", "SE", "S", "SW", "W", "NW"];

impl World {
    pub fn builtin() -> World {
        // The built-in arena is checked by a unit test; should it ever fail to
        // parse, fall back to an empty arena rather than panic.
        parse_world(DEFAULT_WORLD).unwrap_or_else(|_| World {
            area: Area {
                width: 2.0,
                height: 2.0,
            },
            robot: RobotStart {
                start: String::new(),
                heading: 0.0,
                speed: 0.05,
            },
            gait: Gait {
                step_macro: "step".into(),
                step_length: 0.05,
                turn_macro: "turn".into(),
                turn_angle: 15.0,
                counter_turn_macro: None,
            },
            sensor: LightSensor {
                light: 1,
                radius: 0.1,
                white: 900,
                black: 100,
                ambient: 500,
            },
            landmarks: Vec::new(),
        })
    }

    pub fn landmark(&self, name: &str) -> Option<&Landmark> {
        self.landmarks.iter().find(|l| l.name.eq_ignore_ascii_case(name))
    }

    pub fn landmark_or_err(&self, name: &str) -> Result<&Landmark, String> {
        self.landmark(name).ok_or_else(|| {
            let names: Vec<&str> = self.landmarks.iter().map(|l| l.name.as_str()).collect();
            format!(
                "unknown landmark `{name}`; the landmarks are {}",
                names.join(", ")
            )
        })
    }

    pub fn start_pose(&self) -> Pose {
        let (x, y) = self
            .landmark(&self.robot.start)
            .map(|l| (l.x, l.y))
            .unwrap_or((0.0, 0.0));
        Pose {
            x,
            y,
            heading: self.robot.heading,
        }
    }

    /// Straight-line distance between two landmarks, metres.
    pub fn dist(&self, a: &str, b: &str) -> Result<f64, String> {
        let (a, b) = (self.landmark_or_err(a)?, self.landmark_or_err(b)?);
        Ok(((b.x - a.x).powi(2) + (b.y - a.y).powi(2)).sqrt())
    }

    /// Compass direction from `a` to `b` (N, NE, E, ...).
    pub fn direction(&self, a: &str, b: &str) -> Result<&'static str, String> {
        let (la, lb) = (self.landmark_or_err(a)?, self.landmark_or_err(b)?);
        if la.x == lb.x && la.y == lb.y {
            return Err(format!(
                "`{a}` and `{b}` are at the same place: there is no direction"
            ));
        }
        Ok(compass(bearing(la.x, la.y, lb.x, lb.y)))
    }

    /// Seconds to walk from `a` to `b` at the robot's speed.
    pub fn travel_time(&self, a: &str, b: &str) -> Result<f64, String> {
        Ok(self.dist(a, b)? / self.robot.speed)
    }

    /// The landmark within sensor range of a position, if any.
    pub fn seen_at(&self, x: f64, y: f64) -> Option<&Landmark> {
        self.landmarks
            .iter()
            .filter(|l| matches!(l.kind, LandmarkKind::White | LandmarkKind::Black))
            .map(|l| (l, ((l.x - x).powi(2) + (l.y - y).powi(2)).sqrt()))
            .filter(|(_, d)| *d < self.sensor.radius)
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(l, _)| l)
    }

    /// The landmark the robot stands on (within the sensor radius).
    pub fn at(&self, x: f64, y: f64) -> Option<&Landmark> {
        self.landmarks
            .iter()
            .map(|l| (l, ((l.x - x).powi(2) + (l.y - y).powi(2)).sqrt()))
            .filter(|(_, d)| *d < self.sensor.radius)
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(l, _)| l)
    }

    /// The light sensor's reading at a position.
    pub fn light_at(&self, x: f64, y: f64) -> i64 {
        match self.seen_at(x, y).map(|l| l.kind) {
            Some(LandmarkKind::White) => self.sensor.white,
            Some(LandmarkKind::Black) => self.sensor.black,
            _ => self.sensor.ambient,
        }
    }

    /// Whether the straight leg from `a` to `b` keeps clear of every white
    /// spot other than its ends (no spot within the sensor radius of it).
    pub fn clear(&self, a: &str, b: &str) -> Result<bool, String> {
        let (la, lb) = (self.landmark_or_err(a)?, self.landmark_or_err(b)?);
        Ok(self
            .landmarks
            .iter()
            .filter(|l| l.kind == LandmarkKind::White && l.name != la.name && l.name != lb.name)
            .all(|l| segment_distance((la.x, la.y), (lb.x, lb.y), (l.x, l.y)) >= self.sensor.radius))
    }
}

/// Bearing in degrees clockwise from north, 0..360.
pub fn bearing(x0: f64, y0: f64, x1: f64, y1: f64) -> f64 {
    let deg = (x1 - x0).atan2(y1 - y0).to_degrees();
    deg.rem_euclid(360.0)
}

pub fn compass(bearing: f64) -> &'static str {
    let i = ((bearing.rem_euclid(360.0) + 22.5) / 45.0).floor() as usize % COMPASS.len();
    // `i` is below the length; north is the fallback the lint asks for.
    COMPASS.get(i).copied().unwrap_or("N")
}

fn segment_distance(a: (f64, f64), b: (f64, f64), p: (f64, f64)) -> f64 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len2 = dx * dx + dy * dy;
    let t = if len2 == 0.0 {
        0.0
    } else {
        (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2).clamp(0.0, 1.0)
    };
    let (cx, cy) = (a.0 + t * dx, a.1 + t * dy);
    ((p.0 - cx).powi(2) + (p.1 - cy).powi(2)).sqrt()
}

/// Parses and checks a world file.
pub fn parse_world(text: &str) -> Result<World, String> {
    let w = super::world_file::read(text)?;
    let pos = |v: f64, what: &str| -> Result<(), String> {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(format!("{what} must be a positive number, not {v}"))
        }
    };
    pos(w.area.width, "area.width")?;
    pos(w.area.height, "area.height")?;
    pos(w.robot.speed, "robot.speed")?;
    pos(w.gait.step_length, "gait.step_length")?;
    pos(w.sensor.radius, "sensor.radius")?;
    if !w.gait.turn_angle.is_finite() || w.gait.turn_angle == 0.0 || w.gait.turn_angle.abs() > 180.0 {
        return Err("gait.turn_angle must be a non-zero number of degrees up to 180".into());
    }
    if w.landmarks.len() > 10_000 {
        return Err("too many landmarks (at most 10000)".into());
    }
    for l in &w.landmarks {
        if !(0.0..=w.area.width).contains(&l.x) || !(0.0..=w.area.height).contains(&l.y) {
            return Err(format!(
                "landmark `{}` at ({}, {}) is outside the area",
                l.name, l.x, l.y
            ));
        }
    }
    for (i, l) in w.landmarks.iter().enumerate() {
        if w.landmarks
            .iter()
            .take(i)
            .any(|m| m.name.eq_ignore_ascii_case(&l.name))
        {
            return Err(format!("landmark `{}` is named twice", l.name));
        }
    }
    if w.landmark(&w.robot.start).is_none() {
        return Err(format!("robot.start `{}` is not a landmark", w.robot.start));
    }
    Ok(w)
}

pub fn load_world(path: &std::path::Path) -> Result<World, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read world file {}: {e}", path.display()))?;
    parse_world(&text).map_err(|e| format!("{}: {e}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_arena_parses() {
        let w = parse_world(DEFAULT_WORLD).unwrap();
        assert_eq!(
            w.landmarks
                .iter()
                .filter(|l| l.kind == LandmarkKind::White)
                .count(),
            6
        );
        assert_eq!(
            w.landmarks
                .iter()
                .filter(|l| l.kind == LandmarkKind::Black)
                .count(),
            1
        );
        assert_eq!(w.area.width, 2.0);
    }

    #[test]
    fn compass_directions() {
        assert_eq!(compass(bearing(0.0, 0.0, 0.0, 1.0)), "N");
        assert_eq!(compass(bearing(0.0, 0.0, 1.0, 1.0)), "NE");
        assert_eq!(compass(bearing(0.0, 0.0, 1.0, 0.0)), "E");
        assert_eq!(compass(bearing(0.0, 0.0, -1.0, -1.0)), "SW");
    }
}
