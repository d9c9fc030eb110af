//! The arena as a `foxglove.SceneUpdate` (the `/rsx/arena` topic): the
//! floor, the landmarks with their names (white spots, the black target,
//! the origin), the path the robot has walked and the robot itself, an
//! arrow along its heading. Every update carries the whole scene, so a
//! panel that jumps to any moment shows all of it.
//!
//! Frame `arena`: metres, x east, y north, z up (the arena file's own
//! coordinates); headings are degrees clockwise from north.

use foxglove::messages::{
    ArrowPrimitive, Color, CubePrimitive, CylinderPrimitive, LinePrimitive, Point3, Pose as FoxPose,
    Quaternion, SceneEntity, SceneUpdate, TextPrimitive, Timestamp, Vector3,
};

use crate::robot::world::{LandmarkKind, Pose, World};

/// The frame every entity is in.
pub const FRAME: &str = "arena";

fn color(r: f64, g: f64, b: f64) -> Option<Color> {
    Some(Color { r, g, b, a: 1.0 })
}

fn at(x: f64, y: f64, z: f64) -> Option<FoxPose> {
    Some(FoxPose {
        position: Some(Vector3 { x, y, z }),
        orientation: Some(Quaternion {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        }),
    })
}

/// The rotation about z that points +x along `heading` (degrees clockwise
/// from north, +y).
pub fn heading_quaternion(heading: f64) -> Quaternion {
    let yaw = (90.0 - heading).to_radians();
    Quaternion {
        x: 0.0,
        y: 0.0,
        z: (yaw / 2.0).sin(),
        w: (yaw / 2.0).cos(),
    }
}

fn entity(id: &str, time: Timestamp) -> SceneEntity {
    SceneEntity {
        timestamp: Some(time),
        frame_id: FRAME.to_string(),
        id: id.to_string(),
        ..SceneEntity::default()
    }
}

/// The whole scene with the robot at `pose` after walking `path`.
pub fn arena(world: &World, pose: Pose, path: &[(f64, f64)], time: Timestamp) -> SceneUpdate {
    let (w, h) = (world.area.width, world.area.height);
    let mut floor = entity("floor", time);
    floor.cubes.push(CubePrimitive {
        pose: at(w / 2.0, h / 2.0, -0.005),
        size: Some(Vector3 { x: w, y: h, z: 0.01 }),
        color: color(0.55, 0.55, 0.52),
    });
    let mut marks = entity("landmarks", time);
    let spot = (world.sensor.radius * 2.0).max(0.02);
    for l in &world.landmarks {
        let c = match l.kind {
            LandmarkKind::White => color(0.97, 0.97, 0.95),
            LandmarkKind::Black => color(0.05, 0.05, 0.05),
            LandmarkKind::Origin => color(0.2, 0.45, 0.9),
            LandmarkKind::Plain => color(0.75, 0.7, 0.55),
        };
        marks.cylinders.push(CylinderPrimitive {
            pose: at(l.x, l.y, 0.001),
            size: Some(Vector3 {
                x: spot,
                y: spot,
                z: 0.002,
            }),
            bottom_scale: 1.0,
            top_scale: 1.0,
            color: c,
        });
        marks.texts.push(TextPrimitive {
            pose: at(l.x, l.y, 0.05),
            billboard: true,
            font_size: 14.0,
            scale_invariant: true,
            color: color(1.0, 1.0, 1.0),
            text: l.name.clone(),
        });
    }
    let mut walked = entity("path", time);
    if path.len() > 1 {
        walked.lines.push(LinePrimitive {
            r#type: foxglove::messages::line_primitive::Type::LineStrip as i32,
            pose: at(0.0, 0.0, 0.003),
            thickness: 0.01,
            scale_invariant: false,
            points: path.iter().map(|&(x, y)| Point3 { x, y, z: 0.0 }).collect(),
            color: color(1.0, 0.6, 0.1),
            ..LinePrimitive::default()
        });
    }
    let mut robot = entity("robot", time);
    robot.arrows.push(ArrowPrimitive {
        pose: Some(FoxPose {
            position: Some(Vector3 {
                x: pose.x,
                y: pose.y,
                z: 0.03,
            }),
            orientation: Some(heading_quaternion(pose.heading)),
        }),
        shaft_length: 0.08,
        shaft_diameter: 0.02,
        head_length: 0.05,
        head_diameter: 0.05,
        color: color(0.9, 0.15, 0.1),
    });
    SceneUpdate {
        deletions: Vec::new(),
        entities: vec![floor, marks, walked, robot],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Where the quaternion turns the unit x vector (a rotation about z).
    fn turn_x(q: &Quaternion) -> (f64, f64) {
        let yaw = 2.0 * q.z.atan2(q.w);
        (yaw.cos(), yaw.sin())
    }

    #[test]
    fn the_arrow_points_along_the_heading() {
        let close = |(a, b): (f64, f64), (c, d): (f64, f64)| (a - c).abs() < 1e-9 && (b - d).abs() < 1e-9;
        assert!(close(turn_x(&heading_quaternion(0.0)), (0.0, 1.0)), "north is +y");
        assert!(close(turn_x(&heading_quaternion(90.0)), (1.0, 0.0)), "east is +x");
        assert!(close(turn_x(&heading_quaternion(180.0)), (0.0, -1.0)));
    }

    #[test]
    fn the_scene_has_the_floor_every_landmark_and_the_robot() {
        let world = World::builtin();
        let pose = world.start_pose();
        let update = arena(&world, pose, &[(pose.x, pose.y)], Timestamp::new(1, 0));
        let ids: Vec<&str> = update.entities.iter().map(|e| e.id.as_str()).collect();
        assert_eq!(ids, ["floor", "landmarks", "path", "robot"]);
        assert_eq!(update.entities[1].cylinders.len(), world.landmarks.len());
        assert!(update.entities.iter().all(|e| e.frame_id == FRAME));
        let p = update.entities[3].arrows[0].pose.unwrap().position.unwrap();
        assert_eq!((p.x, p.y), (pose.x, pose.y));
    }
}
