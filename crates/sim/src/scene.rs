//! What a run log shows besides the arm: a plain geometry description of the scene, in the world
//! (base) frame, metres and radians. `sim` does not know obstacles or the C-space (its crate
//! edges are kin and ctrl), so the caller fills this in (the `plan` pipeline does it from
//! `twolink-cspace`'s validated obstacles and grid) and [`McapLog`](crate::McapLog) draws it:
//! the obstacles as named scene entities with their safety margin, the reachable annulus, the
//! planned path, the C-space as an image, and the scene file as metadata.
//!
//! Everything is optional: [`LogScene::default`] is an empty scene (the arm alone, as the Python
//! `simulate` logs it).

use twolink_kin::{JointPos, Point2};

/// The shape of one obstacle.
#[derive(Clone, Debug, PartialEq)]
pub enum ObstacleShape {
    /// A disk (also a taught circle): drawn as a cylinder.
    Circle {
        /// Centre, metres.
        center: Point2,
        /// Radius, metres.
        radius_m: f64,
    },
    /// A rectangle rotated by `angle_rad` (counter-clockwise) about its centre: drawn as a cube.
    Rect {
        /// Centre, metres.
        center: Point2,
        /// Full size along its own x and y axes, metres.
        size_m: [f64; 2],
        /// Rotation about the centre, radians.
        angle_rad: f64,
    },
    /// A region of the plane: the union of convex `pieces` (counter-clockwise), bounded by the
    /// closed `outlines` (a polygon has one, an occupancy image one per merged rectangle): drawn
    /// as triangles over the pieces, extruded along the outlines.
    Region {
        /// Closed boundary polygons, metres.
        outlines: Vec<Vec<Point2>>,
        /// Convex pieces whose union is the region, counter-clockwise, metres.
        pieces: Vec<Vec<Point2>>,
    },
    /// A box of joint space, radians: it has no place in the workspace; the C-space image shows
    /// it (and the log lists it in its metadata).
    JointBox {
        /// Lower corner.
        min: JointPos,
        /// Upper corner.
        max: JointPos,
    },
}

/// One obstacle of the scene.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneObstacle {
    /// The scene's name for it, or `<kind>_<index>` for an unnamed one; the scene entity is
    /// `obstacle/<name>`.
    pub name: String,
    /// The scene's `kind` (`circle`, `rect`, `polygon`, `taught-circle`, `image`, `joint-box`).
    pub kind: String,
    /// Its position in the scene's `[[obstacles]]`.
    pub index: usize,
    /// Its geometry.
    pub shape: ObstacleShape,
}

/// The C-space grid as an image: `free[i * shape[1] + j]` is 1 when cell `(i, j)` (q1 index
/// `i`, q2 index `j`) is free, 0 when it is in collision (the content of `cspace.npy`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CSpaceImage<'a> {
    /// Row-major occupancy, `shape[0]` rows (q1) of `shape[1]` (q2), 1 free, 0 obstacle.
    pub free: &'a [u8],
    /// `[q1 cells, q2 cells]`.
    pub shape: [usize; 2],
    /// The q1 interval the grid covers, radians (cell edges, not centres).
    pub q1_range_rad: [f64; 2],
    /// The q2 interval the grid covers, radians.
    pub q2_range_rad: [f64; 2],
}

impl CSpaceImage<'_> {
    /// The pixel coordinates of `q` in the image the log writes (q1 to the right, q2 up; pixel
    /// edges at integers, so the image spans `[0, shape[0]] × [0, shape[1]]`).
    pub fn pixel_of(&self, q: JointPos) -> [f64; 2] {
        let [n1, n2] = self.shape;
        let [a1, b1] = self.q1_range_rad;
        let [a2, b2] = self.q2_range_rad;
        [(q.q1 - a1) / (b1 - a1) * n1 as f64, (b2 - q.q2) / (b2 - a2) * n2 as f64]
    }
}

/// Everything around the arm a log shows. Build with `..LogScene::default()`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LogScene<'a> {
    /// The obstacles, in scene order.
    pub obstacles: &'a [SceneObstacle],
    /// The safety margin kept from every workspace obstacle, metres (drawn faintly around each).
    pub margin_m: f64,
    /// The planned path's waypoints in joint space (the tip path of the straight joint-space
    /// segments between them is drawn, and the polyline over the C-space image).
    pub planned_path: &'a [JointPos],
    /// The C-space grid.
    pub cspace: Option<CSpaceImage<'a>>,
    /// The scene file that produced the run (as TOML), for the log's metadata and attachment.
    pub scene_toml: Option<&'a str>,
    /// Where the scene came from (a path, or the built-in default's name).
    pub scene_source: Option<&'a str>,
}
