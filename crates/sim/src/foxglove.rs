//! The messages of a run log: the derived one, [`ControlState`] (its protobuf schema is generated
//! beside the struct by the Foxglove SDK's `#[derive(Encode)]`, named `<lowercase>.<Name>` by it),
//! and the builders of the well-known ones (`foxglove.SceneUpdate`, `foxglove.FrameTransforms`,
//! `foxglove.RawImage`, `foxglove.ImageAnnotations`), in the conventions Foxglove's 3-D, Plot and
//! Image panels read.
//!
//! Planar rotations are quaternions about Z (`θ → (0, 0, sin θ/2, cos θ/2)`); the plane is
//! `z = 0` of the world frame, the arm's base frame. The links sit at the heights `twolink-kin`
//! gives them (link 1 centred on `z = 0`, link 2 above it); obstacles are extruded over the
//! same heights.

use foxglove::Encode;
use foxglove::messages::{
    Color, CubePrimitive, CylinderPrimitive, Duration, KeyValuePair, LinePrimitive, Point3, Pose, Quaternion,
    SceneEntity, SpherePrimitive, Timestamp, TriangleListPrimitive, Vector3, line_primitive,
};
use twolink_kin::{Arm, JointPos, Point2, Vector2};

use crate::scene::{LogScene, ObstacleShape, SceneObstacle};

/// `controlstate.ControlState` (derived): one control step of both joints in one message, what
/// the closed loop computed: the true state and motor torque, the encoder reading, the reference,
/// the 2-DOF PID terms, output and saturation, the feed-forward and the command sent to the plant,
/// and the tip from the true, measured and reference angles. Index 0 is joint 1; every field plots
/// in Foxglove's Plot panel by its path (`/control.q_rad[0]`, `/control.tip_error_m`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Encode)]
pub struct ControlState {
    /// Sample time (simulated).
    pub timestamp: Timestamp,
    /// True joint angles, radians.
    pub q_rad: [f64; 2],
    /// True joint velocities, rad/s.
    pub qd_rad_s: [f64; 2],
    /// Motor torques applied over the step, N·m.
    pub torque_nm: [f64; 2],
    /// What the encoders read, radians.
    pub measured_rad: [f64; 2],
    /// Reference angles, radians.
    pub reference_rad: [f64; 2],
    /// Reference velocities, rad/s.
    pub reference_rad_s: [f64; 2],
    /// Reference accelerations, rad/s².
    pub reference_rad_s2: [f64; 2],
    /// Whether each joint is under control (an uncontrolled joint logs zero terms).
    pub controlled: [bool; 2],
    /// Error `r − y` (reference − measured angle), radians.
    pub error_rad: [f64; 2],
    /// Proportional terms.
    pub p: [f64; 2],
    /// Integral terms.
    pub i: [f64; 2],
    /// Derivative terms.
    pub d: [f64; 2],
    /// Saturated controller outputs.
    pub output: [f64; 2],
    /// Whether each output hit its limit.
    pub saturated: [bool; 2],
    /// Feed-forward torques, N·m.
    pub feedforward_nm: [f64; 2],
    /// Commands sent to the plant (drive units with a drive, N·m without).
    pub command: [f64; 2],
    /// FK of the true joint angles (world frame, `z = 0`), metres.
    pub tip_m: Point3,
    /// FK of the measured joint angles, metres.
    pub tip_measured_m: Point3,
    /// FK of the reference joint angles, metres.
    pub tip_reference_m: Point3,
    /// `|tip − reference tip|`, metres.
    pub tip_error_m: f64,
}

/// Simulated time as a Foxglove timestamp.
pub fn timestamp(t_ns: u64) -> Timestamp {
    Timestamp::new((t_ns / 1_000_000_000) as u32, (t_ns % 1_000_000_000) as u32)
}

/// A rotation by `theta` radians about Z.
pub fn about_z(theta: f64) -> Quaternion {
    let (s, c) = (0.5 * theta).sin_cos();
    Quaternion { x: 0.0, y: 0.0, z: s, w: c }
}

/// A point of the plane at height `z`.
pub fn point(p: Point2, z: f64) -> Point3 {
    Point3 { x: p.x, y: p.y, z }
}

fn pose(x: f64, y: f64, z: f64, theta: f64) -> Option<Pose> {
    Some(Pose { position: Some(Vector3 { x, y, z }), orientation: Some(about_z(theta)) })
}

fn rgba(r: f64, g: f64, b: f64, a: f64) -> Option<Color> {
    Some(Color { r, g, b, a })
}

fn kv(key: &str, value: impl ToString) -> KeyValuePair {
    KeyValuePair { key: key.to_string(), value: value.to_string() }
}

/// An entity that lives until replaced (lifetime zero), locked to `frame_id` when it is not the
/// world.
pub(crate) fn entity(t: Timestamp, frame_id: &str, id: &str) -> SceneEntity {
    SceneEntity {
        timestamp: Some(t),
        frame_id: frame_id.to_string(),
        id: id.to_string(),
        lifetime: Some(Duration::default()),
        frame_locked: frame_id != "world",
        ..SceneEntity::default()
    }
}

/// A line strip (or loop) of plane points at height `z`.
pub(crate) fn line(
    points: impl IntoIterator<Item = Point2>,
    z: f64,
    thickness: f64,
    color: Option<Color>,
    closed: bool,
) -> LinePrimitive {
    let kind = if closed { line_primitive::Type::LineLoop } else { line_primitive::Type::LineStrip };
    LinePrimitive {
        r#type: kind as i32,
        pose: pose(0.0, 0.0, 0.0, 0.0),
        thickness,
        scale_invariant: false,
        points: points.into_iter().map(|p| point(p, z)).collect(),
        color,
        ..LinePrimitive::default()
    }
}

/// The heights obstacles and paths are drawn at: `(floor, top)` of the arm's links.
pub(crate) fn heights(arm: &Arm) -> (f64, f64) {
    let [l1, l2] = arm.links();
    (-0.5 * l1.height_m, l1.height_m + 0.5 * l2.height_m)
}

/// The base and the two link bodies (boxes, with a dark cylinder on each joint axis),
/// frame-locked to `link1`/`link2` so they move with `/tf`.
pub(crate) fn arm_entities(arm: &Arm, t: Timestamp) -> Vec<SceneEntity> {
    let links = arm.links();
    let link = |i: usize, frame: &str, z: f64, rgb: [f64; 3]| {
        let body = links[i].body();
        let h = links[i].height_m;
        let mut e = entity(t, frame, frame);
        e.cubes.push(CubePrimitive {
            pose: pose(body.center_x_m(), 0.0, z, 0.0),
            size: Some(Vector3 { x: 2.0 * body.half_length_m(), y: 2.0 * body.half_width_m, z: h }),
            color: rgba(rgb[0], rgb[1], rgb[2], 0.9),
        });
        e.cylinders.push(CylinderPrimitive {
            pose: pose(0.0, 0.0, z, 0.0),
            size: Some(Vector3 { x: 0.6 * links[i].width_m, y: 0.6 * links[i].width_m, z: 1.2 * h }),
            bottom_scale: 1.0,
            top_scale: 1.0,
            color: rgba(0.2, 0.2, 0.2, 1.0),
        });
        e
    };
    let h1 = links[0].height_m;
    let mut base = entity(t, "world", "base");
    base.cubes.push(CubePrimitive {
        pose: pose(0.0, 0.0, -0.05 - 0.5 * h1, 0.0),
        size: Some(Vector3 { x: 0.2, y: 0.2, z: 0.1 }),
        color: rgba(0.5, 0.5, 0.5, 1.0),
    });
    vec![base, link(0, "link1", 0.0, [0.9, 0.5, 0.1]), link(1, "link2", h1, [0.1, 0.6, 0.3])]
}

const OBSTACLE: [f64; 3] = [0.75, 0.2, 0.2];
const MARGIN_ALPHA: f64 = 0.35;
const CIRCLE_SEGMENTS: usize = 96;

fn circle_points(center: Point2, r: f64) -> impl Iterator<Item = Point2> {
    (0..CIRCLE_SEGMENTS).map(move |k| {
        let a = std::f64::consts::TAU * k as f64 / CIRCLE_SEGMENTS as f64;
        center + Vector2::new(a.cos(), a.sin()) * r
    })
}

/// The boundary of the set of points within `m` of the convex counter-clockwise polygon `piece`:
/// each edge pushed out by `m`, joined by arcs around the vertices.
fn offset_convex(piece: &[Point2], m: f64) -> Vec<Point2> {
    let n = piece.len();
    let mut out = Vec::new();
    for k in 0..n {
        let (prev, v, next) = (piece[(k + n - 1) % n], piece[k], piece[(k + 1) % n]);
        let normal = |a: Point2, b: Point2| {
            let d = (b - a).normalize();
            Vector2::new(d.y, -d.x)
        };
        let (n_in, n_out) = (normal(prev, v), normal(v, next));
        let (a0, mut a1) = (n_in.y.atan2(n_in.x), n_out.y.atan2(n_out.x));
        if a1 < a0 {
            a1 += std::f64::consts::TAU;
        }
        let steps = (((a1 - a0) / std::f64::consts::TAU * CIRCLE_SEGMENTS as f64).ceil() as usize).max(1);
        for s in 0..=steps {
            let a = a0 + (a1 - a0) * s as f64 / steps as f64;
            out.push(v + Vector2::new(a.cos(), a.sin()) * m);
        }
    }
    out
}

/// Triangles (as point triples) of the prism over the convex `pieces` (top face) and the closed
/// `outlines` (side walls), between heights `z0` and `z1`.
fn extrude(outlines: &[Vec<Point2>], pieces: &[Vec<Point2>], z0: f64, z1: f64) -> Vec<Point3> {
    let mut tri = Vec::new();
    for piece in pieces {
        for k in 1..piece.len().saturating_sub(1) {
            for p in [piece[0], piece[k], piece[k + 1]] {
                tri.push(point(p, z1));
            }
        }
    }
    for outline in outlines {
        let n = outline.len();
        for k in 0..n {
            let (a, b) = (outline[k], outline[(k + 1) % n]);
            tri.extend([point(a, z0), point(b, z0), point(b, z1), point(a, z0), point(b, z1), point(a, z1)]);
        }
    }
    tri
}

/// One obstacle as a world-frame entity `obstacle/<name>`: a cylinder, a cube or an extruded
/// region, with its margin as a faint outline on the floor and at the top; the entity's
/// metadata gives its name, kind and scene index. `None` for a joint-space box.
pub(crate) fn obstacle_entity(
    o: &SceneObstacle,
    margin_m: f64,
    arm: &Arm,
    t: Timestamp,
) -> Option<SceneEntity> {
    let (z0, z1) = heights(arm);
    let (h, zc) = (z1 - z0, 0.5 * (z0 + z1));
    let mut e = entity(t, "world", &format!("obstacle/{}", o.name));
    e.metadata = vec![kv("name", &o.name), kv("kind", &o.kind), kv("index", o.index)];
    let color = rgba(OBSTACLE[0], OBSTACLE[1], OBSTACLE[2], 0.9);
    let faint = rgba(OBSTACLE[0], OBSTACLE[1], OBSTACLE[2], MARGIN_ALPHA);
    let margin: Vec<Vec<Point2>> = match &o.shape {
        ObstacleShape::Circle { center, radius_m } => {
            e.cylinders.push(CylinderPrimitive {
                pose: pose(center.x, center.y, zc, 0.0),
                size: Some(Vector3 { x: 2.0 * radius_m, y: 2.0 * radius_m, z: h }),
                bottom_scale: 1.0,
                top_scale: 1.0,
                color,
            });
            vec![circle_points(*center, radius_m + margin_m).collect()]
        }
        ObstacleShape::Rect { center, size_m, angle_rad } => {
            e.cubes.push(CubePrimitive {
                pose: pose(center.x, center.y, zc, *angle_rad),
                size: Some(Vector3 { x: size_m[0], y: size_m[1], z: h }),
                color,
            });
            let (s, c) = angle_rad.sin_cos();
            let corner = |u: f64, v: f64| {
                let (x, y) = (0.5 * u * size_m[0], 0.5 * v * size_m[1]);
                center + Vector2::new(c * x - s * y, s * x + c * y)
            };
            let piece = [corner(-1.0, -1.0), corner(1.0, -1.0), corner(1.0, 1.0), corner(-1.0, 1.0)];
            vec![offset_convex(&piece, margin_m)]
        }
        ObstacleShape::Region { outlines, pieces } => {
            e.triangles.push(TriangleListPrimitive {
                pose: pose(0.0, 0.0, 0.0, 0.0),
                points: extrude(outlines, pieces, z0, z1),
                color,
                ..TriangleListPrimitive::default()
            });
            pieces.iter().map(|p| offset_convex(p, margin_m)).collect()
        }
        ObstacleShape::JointBox { .. } => return None,
    };
    if margin_m > 0.0 {
        for m in &margin {
            for z in [z0, z1] {
                e.lines.push(line(m.iter().copied(), z, 0.003, faint, true));
            }
        }
    }
    Some(e)
}

/// The static part of a run's scene: the obstacles, the reachable annulus and the planned path
/// (the tip path of its straight joint-space segments, the waypoints as spheres).
pub(crate) fn scene_entities(arm: &Arm, scene: &LogScene<'_>, t: Timestamp) -> Vec<SceneEntity> {
    let (z0, z1) = heights(arm);
    let mut out: Vec<SceneEntity> =
        scene.obstacles.iter().filter_map(|o| obstacle_entity(o, scene.margin_m, arm, t)).collect();

    let mut annulus = entity(t, "world", "reach");
    annulus.metadata = vec![kv("reach_min_m", arm.reach_min_m()), kv("reach_max_m", arm.reach_max_m())];
    let (r0, r1) = (arm.reach_min_m(), arm.reach_max_m());
    let ring = |r: f64| circle_points(Point2::origin(), r).collect::<Vec<_>>();
    let (inner, outer) = (ring(r0), ring(r1));
    let mut tri = Vec::with_capacity(6 * CIRCLE_SEGMENTS);
    for k in 0..CIRCLE_SEGMENTS {
        let k1 = (k + 1) % CIRCLE_SEGMENTS;
        for p in [inner[k], outer[k], outer[k1], inner[k], outer[k1], inner[k1]] {
            tri.push(point(p, z0 - 0.001));
        }
    }
    annulus.triangles.push(TriangleListPrimitive {
        pose: pose(0.0, 0.0, 0.0, 0.0),
        points: tri,
        color: rgba(0.3, 0.5, 0.9, 0.08),
        ..TriangleListPrimitive::default()
    });
    for r in [inner, outer] {
        annulus.lines.push(line(r, z0, 0.002, rgba(0.3, 0.5, 0.9, 0.5), true));
    }
    out.push(annulus);

    if !scene.planned_path.is_empty() {
        let mut planned = entity(t, "world", "planned_path");
        let tips = planned_tip_path(arm, scene.planned_path);
        planned.lines.push(line(tips, z1, 0.004, rgba(0.1, 0.7, 0.2, 0.9), false));
        for w in scene.planned_path {
            planned.spheres.push(SpherePrimitive {
                pose: pose(arm.tip(*w).x, arm.tip(*w).y, z1, 0.0),
                size: Some(Vector3 { x: 0.015, y: 0.015, z: 0.015 }),
                color: rgba(0.1, 0.7, 0.2, 1.0),
            });
        }
        out.push(planned);
    }
    out
}

/// The tip path of the straight joint-space segments between `waypoints`, one point per degree
/// of the longer joint's travel (at least one per segment).
pub fn planned_tip_path(arm: &Arm, waypoints: &[JointPos]) -> Vec<Point2> {
    let mut out = Vec::new();
    if let Some(first) = waypoints.first() {
        out.push(arm.tip(*first));
    }
    for w in waypoints.windows(2) {
        let d = w[1] - w[0];
        let n = ((d.q1.abs().max(d.q2.abs()) / 1f64.to_radians()).ceil() as usize).max(1);
        for k in 1..=n {
            out.push(arm.tip(w[0] + d * (k as f64 / n as f64)));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn timestamps_split_into_seconds_and_nanoseconds() {
        let t = timestamp(2_500_000_001);
        assert_eq!((t.sec(), t.nsec()), (2, 500_000_001));
        assert_eq!(t.total_nanos(), 2_500_000_001);
    }

    #[test]
    fn planar_quaternions_are_unit_and_double_cover() {
        for theta in [-3.0, -0.5, 0.0, 1.0, 3.1] {
            let q = about_z(theta);
            assert!((q.z * q.z + q.w * q.w - 1.0).abs() < 1e-15);
            assert!((2.0 * q.z.atan2(q.w) - theta).abs() < 1e-12);
        }
    }

    #[test]
    fn the_margin_outline_keeps_its_distance_from_the_piece() {
        // every offset point is exactly m from the unit square (distance to a convex polygon)
        let sq = [Point2::new(0.0, 0.0), Point2::new(1.0, 0.0), Point2::new(1.0, 1.0), Point2::new(0.0, 1.0)];
        let m = 0.1;
        let out = offset_convex(&sq, m);
        assert!(out.len() >= 8);
        for p in out {
            let dx = (-p.x).max(p.x - 1.0).max(0.0);
            let dy = (-p.y).max(p.y - 1.0).max(0.0);
            assert!(((dx * dx + dy * dy).sqrt() - m).abs() < 1e-12, "{p:?}");
        }
    }

    #[test]
    fn the_planned_tip_path_starts_and_ends_at_the_waypoints() {
        let arm = Arm::lab();
        let w = [JointPos::ZERO, JointPos::new(1.0, -0.5), JointPos::new(2.0, -1.5)];
        let path = planned_tip_path(&arm, &w);
        assert_eq!(path[0], arm.tip(w[0]));
        assert_eq!(*path.last().unwrap(), arm.tip(w[2]));
        // 1 rad and 1 rad of the longer joint: 58 points per segment, plus the start
        assert_eq!(path.len(), 1 + 58 + 58);
    }
}
