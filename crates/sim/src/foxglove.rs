//! The messages of a run log and their JSON schemas, in the conventions Foxglove understands:
//! JSON messages described by jsonschema schemas, times as `{sec, nsec}`, planar rotations as
//! quaternions about Z (`θ → (0, 0, sin θ/2, cos θ/2)`).
//!
//! Well-known Foxglove schemas (recognised by name): `foxglove.FrameTransforms` (the frames
//! `world → link1 → link2 → tip`, so the 3-D panel can follow the arm) and `foxglove.SceneUpdate`
//! (boxes for the links, cylinders for the joint axes, the reference tip path). Foxglove has no
//! JSON joint-state schema; ours (`twolink.JointState`) has the fields of ROS `JointState`
//! (`name`, `position`, `velocity`, `effort`) so the Plot panel reads `/joint_states.position[0]`.

use serde::Serialize;
use serde_json::{Value, json};

/// A time as Foxglove writes it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Time {
    /// Whole seconds.
    pub sec: u64,
    /// Nanoseconds, `0..1e9`.
    pub nsec: u32,
}

impl Time {
    /// From nanoseconds.
    pub fn from_ns(ns: u64) -> Self {
        Self { sec: ns / 1_000_000_000, nsec: (ns % 1_000_000_000) as u32 }
    }
}

/// `twolink.JointState`: ROS `JointState` as JSON.
#[derive(Clone, Debug, Serialize)]
pub struct JointState<'a> {
    /// Sample time.
    pub timestamp: Time,
    /// `["joint1", "joint2"]`.
    pub name: [&'a str; 2],
    /// Angles, radians.
    pub position: [f64; 2],
    /// Velocities, rad/s (empty for a measurement that has none).
    pub velocity: &'a [f64],
    /// Joint torques, N·m (empty for a measurement).
    pub effort: &'a [f64],
}

/// `twolink.JointReference`: the reference sample.
#[derive(Clone, Debug, Serialize)]
pub struct JointReference<'a> {
    /// Sample time.
    pub timestamp: Time,
    /// `["joint1", "joint2"]`.
    pub name: [&'a str; 2],
    /// Reference angles, radians.
    pub position: [f64; 2],
    /// Reference velocities, rad/s.
    pub velocity: [f64; 2],
    /// Reference accelerations, rad/s².
    pub acceleration: [f64; 2],
}

/// `twolink.PidState`: both controllers' terms and outputs.
#[derive(Clone, Debug, Serialize)]
pub struct PidTerms<'a> {
    /// Sample time.
    pub timestamp: Time,
    /// `["joint1", "joint2"]`.
    pub name: [&'a str; 2],
    /// Whether each joint is under control (an uncontrolled joint logs zeros).
    pub controlled: [bool; 2],
    /// Error `r − y`, radians.
    pub error: [f64; 2],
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
}

/// A point or vector in 3-D, metres (`foxglove.Vector3` / `foxglove.Point3`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Vector3 {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
}

impl Vector3 {
    /// `(x, y, 0)`.
    pub fn planar(x: f64, y: f64) -> Self {
        Self { x, y, z: 0.0 }
    }
}

/// `twolink.TipPosition`: the measured, true and reference tip in the world frame.
#[derive(Clone, Debug, Serialize)]
pub struct TipPosition<'a> {
    /// Sample time.
    pub timestamp: Time,
    /// `"world"`.
    pub frame_id: &'a str,
    /// FK of the true joint angles.
    pub position: Vector3,
    /// FK of the measured joint angles.
    pub measured: Vector3,
    /// FK of the reference joint angles.
    pub reference: Vector3,
    /// `|position − reference|`, metres.
    pub error_m: f64,
}

/// A unit quaternion (`foxglove.Quaternion`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Quaternion {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
    /// w.
    pub w: f64,
}

impl Quaternion {
    /// A rotation by `theta` radians about Z.
    pub fn about_z(theta: f64) -> Self {
        let (s, c) = (0.5 * theta).sin_cos();
        Self { x: 0.0, y: 0.0, z: s, w: c }
    }
}

/// `foxglove.FrameTransform`.
#[derive(Clone, Debug, Serialize)]
pub struct FrameTransform<'a> {
    /// Sample time.
    pub timestamp: Time,
    /// Parent frame.
    pub parent_frame_id: &'a str,
    /// Child frame.
    pub child_frame_id: &'a str,
    /// The child's origin in the parent frame.
    pub translation: Vector3,
    /// The child's orientation in the parent frame.
    pub rotation: Quaternion,
}

/// `foxglove.FrameTransforms`.
#[derive(Clone, Debug, Serialize)]
pub struct FrameTransforms<'a> {
    /// The transforms.
    pub transforms: Vec<FrameTransform<'a>>,
}

fn time_schema(description: &str) -> Value {
    json!({
        "type": "object", "title": "time", "description": description,
        "properties": {
            "sec": {"type": "integer", "minimum": 0},
            "nsec": {"type": "integer", "minimum": 0, "maximum": 999_999_999}
        },
        "required": ["sec", "nsec"]
    })
}

fn pair(item: &str, description: &str) -> Value {
    json!({"type": "array", "items": {"type": item}, "description": description})
}

fn vector3_schema(title: &str, description: &str) -> Value {
    json!({
        "title": title, "type": "object", "description": description,
        "properties": {"x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}},
        "required": ["x", "y", "z"]
    })
}

fn quaternion_schema(description: &str) -> Value {
    json!({
        "title": "foxglove.Quaternion", "type": "object", "description": description,
        "properties": {
            "x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}, "w": {"type": "number"}
        },
        "required": ["x", "y", "z", "w"]
    })
}

fn color_schema() -> Value {
    json!({
        "title": "foxglove.Color", "type": "object", "description": "RGBA colour, each 0..1",
        "properties": {
            "r": {"type": "number"}, "g": {"type": "number"}, "b": {"type": "number"}, "a": {"type": "number"}
        },
        "required": ["r", "g", "b", "a"]
    })
}

fn pose_schema() -> Value {
    json!({
        "title": "foxglove.Pose", "type": "object", "description": "Position and orientation",
        "properties": {
            "position": vector3_schema("foxglove.Vector3", "Position"),
            "orientation": quaternion_schema("Orientation")
        },
        "required": ["position", "orientation"]
    })
}

fn object(title: &str, description: &str, properties: Value) -> Value {
    let required: Vec<String> =
        properties.as_object().map(|m| m.keys().cloned().collect()).unwrap_or_default();
    json!({"title": title, "description": description, "type": "object", "properties": properties, "required": required})
}

/// `(name, jsonschema)` of `twolink.JointState`.
pub fn joint_state_schema() -> (&'static str, Value) {
    let name = "twolink.JointState";
    (
        name,
        object(
            name,
            "Joint states with the fields of ROS sensor_msgs/JointState",
            json!({
                "timestamp": time_schema("Sample time (simulated)"),
                "name": pair("string", "Joint names"),
                "position": pair("number", "Joint angles, rad"),
                "velocity": pair("number", "Joint velocities, rad/s (empty if not measured)"),
                "effort": pair("number", "Joint torques, N·m (empty if not measured)")
            }),
        ),
    )
}

/// `(name, jsonschema)` of `twolink.JointReference`.
pub fn joint_reference_schema() -> (&'static str, Value) {
    let name = "twolink.JointReference";
    (
        name,
        object(
            name,
            "The joint reference the controllers follow",
            json!({
                "timestamp": time_schema("Sample time (simulated)"),
                "name": pair("string", "Joint names"),
                "position": pair("number", "Reference angles, rad"),
                "velocity": pair("number", "Reference velocities, rad/s"),
                "acceleration": pair("number", "Reference accelerations, rad/s²")
            }),
        ),
    )
}

/// `(name, jsonschema)` of `twolink.PidState`.
pub fn pid_schema() -> (&'static str, Value) {
    let name = "twolink.PidState";
    (
        name,
        object(
            name,
            "Per-joint 2-DOF PID terms, output and saturation",
            json!({
                "timestamp": time_schema("Sample time (simulated)"),
                "name": pair("string", "Joint names"),
                "controlled": pair("boolean", "Whether the joint is under control"),
                "error": pair("number", "Error r - y, rad"),
                "p": pair("number", "Proportional terms"),
                "i": pair("number", "Integral terms"),
                "d": pair("number", "Derivative terms"),
                "output": pair("number", "Saturated controller outputs"),
                "saturated": pair("boolean", "Whether the output hit its limit"),
                "feedforward_nm": pair("number", "Feed-forward torques, N·m"),
                "command": pair("number", "Commands sent to the plant")
            }),
        ),
    )
}

/// `(name, jsonschema)` of `twolink.TipPosition`.
pub fn tip_schema() -> (&'static str, Value) {
    let name = "twolink.TipPosition";
    (
        name,
        object(
            name,
            "The arm's tip in the world frame, metres",
            json!({
                "timestamp": time_schema("Sample time (simulated)"),
                "frame_id": {"type": "string", "description": "Frame of the positions"},
                "position": vector3_schema("foxglove.Vector3", "FK of the true joint angles"),
                "measured": vector3_schema("foxglove.Vector3", "FK of the measured joint angles"),
                "reference": vector3_schema("foxglove.Vector3", "FK of the reference joint angles"),
                "error_m": {"type": "number", "description": "Distance of the true tip from the reference tip, m"}
            }),
        ),
    )
}

/// `(name, jsonschema)` of `foxglove.FrameTransforms`.
pub fn frame_transforms_schema() -> (&'static str, Value) {
    let name = "foxglove.FrameTransforms";
    let transform = object(
        "foxglove.FrameTransform",
        "A transform between two reference frames: translation first, then rotation",
        json!({
            "timestamp": time_schema("Timestamp of transform"),
            "parent_frame_id": {"type": "string", "description": "Name of the parent frame"},
            "child_frame_id": {"type": "string", "description": "Name of the child frame"},
            "translation": vector3_schema("foxglove.Vector3", "The child frame's origin in the parent frame"),
            "rotation": quaternion_schema("The child frame's orientation in the parent frame")
        }),
    );
    (
        name,
        object(
            name,
            "An array of FrameTransform messages",
            json!({"transforms": {"type": "array", "items": transform, "description": "Array of transforms"}}),
        ),
    )
}

/// `(name, jsonschema)` of `foxglove.SceneUpdate`, with the primitives this crate uses (cubes,
/// cylinders, lines) described and the others as arrays.
pub fn scene_update_schema() -> (&'static str, Value) {
    let name = "foxglove.SceneUpdate";
    let cube = object(
        "foxglove.CubePrimitive",
        "A box",
        json!({
            "pose": pose_schema(),
            "size": vector3_schema("foxglove.Vector3", "Size along each axis, m"),
            "color": color_schema()
        }),
    );
    let cylinder = object(
        "foxglove.CylinderPrimitive",
        "A cylinder along Z",
        json!({
            "pose": pose_schema(),
            "size": vector3_schema("foxglove.Vector3", "Bounding box size, m"),
            "bottom_scale": {"type": "number"},
            "top_scale": {"type": "number"},
            "color": color_schema()
        }),
    );
    let line = object(
        "foxglove.LinePrimitive",
        "A line strip, loop or list",
        json!({
            "type": {"type": "integer", "description": "0 LINE_STRIP, 1 LINE_LOOP, 2 LINE_LIST"},
            "pose": pose_schema(),
            "thickness": {"type": "number"},
            "scale_invariant": {"type": "boolean"},
            "points": {"type": "array", "items": vector3_schema("foxglove.Point3", "A point")},
            "color": color_schema(),
            "colors": {"type": "array", "items": color_schema()},
            "indices": {"type": "array", "items": {"type": "integer"}}
        }),
    );
    let any = || json!({"type": "array", "items": {"type": "object"}});
    let entity = object(
        "foxglove.SceneEntity",
        "A visual element of a 3-D scene",
        json!({
            "timestamp": time_schema("Timestamp of the entity"),
            "frame_id": {"type": "string", "description": "Frame of reference"},
            "id": {"type": "string", "description": "Replaces any prior entity with this id"},
            "lifetime": {
                "type": "object", "title": "duration",
                "properties": {"sec": {"type": "integer"}, "nsec": {"type": "integer"}},
                "required": ["sec", "nsec"]
            },
            "frame_locked": {"type": "boolean", "description": "Follow frame_id as it moves"},
            "metadata": any(),
            "arrows": any(),
            "cubes": {"type": "array", "items": cube},
            "spheres": any(),
            "cylinders": {"type": "array", "items": cylinder},
            "lines": {"type": "array", "items": line},
            "triangles": any(),
            "texts": any(),
            "models": any()
        }),
    );
    let deletion = object(
        "foxglove.SceneEntityDeletion",
        "Deletes entities",
        json!({
            "timestamp": time_schema("Timestamp of the deletion"),
            "type": {"type": "integer", "description": "0 MATCHING_ID, 1 ALL"},
            "id": {"type": "string"}
        }),
    );
    (
        name,
        object(
            name,
            "An update to the entities displayed in a 3D scene",
            json!({
                "deletions": {"type": "array", "items": deletion, "description": "Scene entities to delete"},
                "entities": {"type": "array", "items": entity, "description": "Scene entities to add or replace"}
            }),
        ),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn times_split_into_seconds_and_nanoseconds() {
        assert_eq!(Time::from_ns(2_500_000_001), Time { sec: 2, nsec: 500_000_001 });
        assert_eq!(Time::from_ns(0), Time { sec: 0, nsec: 0 });
    }

    #[test]
    fn planar_quaternions_are_unit_and_double_cover() {
        for theta in [-3.0, -0.5, 0.0, 1.0, 3.1] {
            let q = Quaternion::about_z(theta);
            assert!((q.z * q.z + q.w * q.w - 1.0).abs() < 1e-15);
            assert!((2.0 * q.z.atan2(q.w) - theta).abs() < 1e-12);
        }
    }

    #[test]
    fn schemas_are_titled_and_require_their_properties() {
        for (name, schema) in [
            joint_state_schema(),
            joint_reference_schema(),
            pid_schema(),
            tip_schema(),
            frame_transforms_schema(),
            scene_update_schema(),
        ] {
            assert_eq!(schema["title"], name);
            let props: Vec<&String> = schema["properties"].as_object().unwrap().keys().collect();
            let required: Vec<&str> =
                schema["required"].as_array().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
            assert_eq!(props.len(), required.len(), "{name}");
        }
    }
}
