//! The scene as a run log draws it: `twolink-cspace`'s validated obstacles and C-space grid
//! turned into `twolink-sim`'s plain geometry ([`twolink_sim::LogScene`]), which `sim` cannot
//! compute itself (its crate edges are kin and ctrl). Built once per `plan` run; each query's
//! log adds its planned path.

use twolink_cspace::{CSpace, Geometry, ObstacleSpec, Outline};
use twolink_kin::{JointPos, Point2};
use twolink_sim::{CSpaceImage, LogScene, ObstacleShape, SceneObstacle};

use crate::Scene;

/// The owned parts of a [`LogScene`]: the obstacles, the grid, the scene file.
#[derive(Clone, Debug)]
pub(crate) struct LogSceneParts {
    obstacles: Vec<SceneObstacle>,
    margin_m: f64,
    free: Vec<u8>,
    shape: [usize; 2],
    q1_range_rad: [f64; 2],
    q2_range_rad: [f64; 2],
    toml: Option<String>,
    source: String,
}

impl LogSceneParts {
    /// The obstacles of `scene` (named as in the scene, `<kind>_<index>` when unnamed) and the
    /// grid of `cspace`.
    pub(crate) fn new(scene: &Scene, cspace: &CSpace) -> LogSceneParts {
        let obstacles = scene
            .obstacles
            .iter()
            .enumerate()
            .map(|(index, o)| {
                let kind = o.kind().to_string();
                let name = o.name().map_or_else(|| format!("{kind}_{index}"), str::to_owned);
                let shape = match (scene.spec.obstacles.get(index), o.geometry(), o.outline()) {
                    (Some(ObstacleSpec::Rect { center_m, size_m, angle_deg, .. }), _, _) => {
                        ObstacleShape::Rect {
                            center: Point2::new(center_m[0], center_m[1]),
                            size_m: *size_m,
                            angle_rad: angle_deg.to_radians(),
                        }
                    }
                    (_, Geometry::Circle { center, radius_m }, _) => {
                        ObstacleShape::Circle { center: *center, radius_m: *radius_m }
                    }
                    (_, Geometry::JointBox { min, max }, _) => {
                        ObstacleShape::JointBox { min: *min, max: *max }
                    }
                    (_, Geometry::Region { pieces }, outline) => ObstacleShape::Region {
                        outlines: match outline {
                            Outline::Polygon(v) => vec![v.clone()],
                            Outline::Polygons(v) => v.clone(),
                            other => other.to_polygons(96),
                        },
                        pieces: pieces.iter().map(|p| p.vertices().to_vec()).collect(),
                    },
                };
                SceneObstacle { name, kind, index, shape }
            })
            .collect();
        let [n1, n2] = cspace.shape();
        let half = 0.5 * cspace.resolution_rad();
        let (lo, hi) = (cspace.center(0, 0), cspace.center(n1.saturating_sub(1), n2.saturating_sub(1)));
        LogSceneParts {
            obstacles,
            margin_m: scene.cspace.margin_m,
            free: cspace.to_u8(),
            shape: [n1, n2],
            q1_range_rad: [lo.q1 - half, hi.q1 + half],
            q2_range_rad: [lo.q2 - half, hi.q2 + half],
            toml: toml::to_string(&scene.spec).ok(),
            source: scene.path.display().to_string(),
        }
    }

    /// The log's scene with `planned_path` (a query's waypoints).
    pub(crate) fn with_path<'a>(&'a self, planned_path: &'a [JointPos]) -> LogScene<'a> {
        LogScene {
            obstacles: &self.obstacles,
            margin_m: self.margin_m,
            planned_path,
            cspace: Some(CSpaceImage {
                free: &self.free,
                shape: self.shape,
                q1_range_rad: self.q1_range_rad,
                q2_range_rad: self.q2_range_rad,
            }),
            scene_toml: self.toml.as_deref(),
            scene_source: Some(&self.source),
        }
    }
}
