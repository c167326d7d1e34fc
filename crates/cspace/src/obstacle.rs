//! Validated obstacles: the scene's [`ObstacleSpec`]s checked once (every number finite, sizes
//! positive, polygons simple, taught readings not collinear, images readable) and turned into
//! exact geometry: disks, unions of convex polygons (rectangles, triangulated polygons, image
//! pixels) in the workspace, and boxes of joint space. Downstream code is infallible.

use std::path::Path;

use twolink_kin::{Arm, JointPos, Point2, Vector2};

use crate::error::{ObstacleRef, Result};
use crate::fingerprint::Fnv64;
use crate::geom::ConvexPolygon;
use crate::spec::ObstacleSpec;
use crate::{image, polygon, taught};

/// The exact shape of an obstacle. The safety margin is not applied here: it is a distance
/// threshold in every test (an obstacle grown by `m` is the set of points within `m` of it).
#[derive(Clone, Debug, PartialEq)]
pub enum Geometry {
    /// A disk of the workspace.
    Circle {
        /// Centre, metres.
        center: Point2,
        /// Radius, metres (> 0).
        radius_m: f64,
    },
    /// A region of the workspace: the union of convex polygons (one for a rectangle or a convex
    /// polygon; several for a concave polygon or an image).
    Region {
        /// The convex pieces, counter-clockwise.
        pieces: Vec<ConvexPolygon>,
    },
    /// A box of joint space, `min ≤ q ≤ max` (radians).
    JointBox {
        /// Lower corner.
        min: JointPos,
        /// Upper corner.
        max: JointPos,
    },
}

/// How to draw an obstacle, in workspace metres (or joint-space radians for a joint box).
#[derive(Clone, Debug, PartialEq)]
pub enum Outline {
    /// A circle (also a taught circle).
    Circle {
        /// Centre, metres.
        center: Point2,
        /// Radius, metres.
        radius_m: f64,
    },
    /// A closed polygon, counter-clockwise (rectangles and polygons).
    Polygon(Vec<Point2>),
    /// Several closed polygons (the merged pixel rectangles of an image).
    Polygons(Vec<Vec<Point2>>),
    /// A box of joint space, radians: draw it on the C-space picture.
    JointBox {
        /// Lower corner.
        min: JointPos,
        /// Upper corner.
        max: JointPos,
    },
}

impl Outline {
    /// The outline as closed workspace polygons for plotting: a circle as a regular polygon of
    /// `circle_segments` vertices (at least 3), a polygon as itself, an image as its
    /// rectangles. Empty for a joint box (draw [`Outline::JointBox`] on the C-space picture).
    ///
    /// ```
    /// use twolink_cspace::Outline;
    /// use twolink_kin::Point2;
    /// let o = Outline::Circle { center: Point2::new(1.0, 0.0), radius_m: 0.5 };
    /// let p = &o.to_polygons(8)[0];
    /// assert_eq!(p.len(), 8);
    /// assert!(p.iter().all(|v| ((v - Point2::new(1.0, 0.0)).norm() - 0.5).abs() < 1e-12));
    /// ```
    pub fn to_polygons(&self, circle_segments: usize) -> Vec<Vec<Point2>> {
        match self {
            Outline::Circle { center, radius_m } => {
                let n = circle_segments.max(3);
                vec![
                    (0..n)
                        .map(|k| {
                            let a = std::f64::consts::TAU * k as f64 / n as f64;
                            center + Vector2::new(a.cos(), a.sin()) * *radius_m
                        })
                        .collect(),
                ]
            }
            Outline::Polygon(v) => vec![v.clone()],
            Outline::Polygons(v) => v.clone(),
            Outline::JointBox { .. } => Vec::new(),
        }
    }
}

/// One validated obstacle.
#[derive(Clone, Debug, PartialEq)]
pub struct Obstacle {
    name: Option<String>,
    kind: &'static str,
    geometry: Geometry,
    outline: Outline,
    taught_tips: Option<[Point2; 3]>,
    /// Bounding circle of a workspace obstacle (centre, radius), for pruning.
    bounds: Option<(Point2, f64)>,
    canon: u64,
}

impl Obstacle {
    /// Validates one spec. `index` is its position in the scene (for errors); relative image
    /// paths are resolved against `base_dir`.
    ///
    /// # Errors
    /// [`crate::Error::Obstacle`] naming the obstacle and field, or [`crate::Error::Image`].
    pub fn from_spec(arm: &Arm, index: usize, spec: &ObstacleSpec, base_dir: &Path) -> Result<Obstacle> {
        let who = ObstacleRef { index, kind: spec.kind(), name: spec.name().map(str::to_owned) };
        let mut h = Fnv64::new();
        h.write_str(spec.kind());
        let mut taught_tips = None;
        let (geometry, outline) = match spec {
            ObstacleSpec::Circle { center_m, radius_m, .. } => {
                let c = Point2::new(
                    who.finite("center_m[0]", center_m[0])?,
                    who.finite("center_m[1]", center_m[1])?,
                );
                let r = who.positive("radius_m", *radius_m)?;
                for v in [c.x, c.y, r] {
                    h.write_f64(v);
                }
                (Geometry::Circle { center: c, radius_m: r }, Outline::Circle { center: c, radius_m: r })
            }
            ObstacleSpec::Rect { center_m, size_m, angle_deg, .. } => {
                let c = Point2::new(
                    who.finite("center_m[0]", center_m[0])?,
                    who.finite("center_m[1]", center_m[1])?,
                );
                let sx = who.positive("size_m[0]", size_m[0])?;
                let sy = who.positive("size_m[1]", size_m[1])?;
                let a = who.finite("angle_deg", *angle_deg)?;
                for v in [c.x, c.y, sx, sy, a] {
                    h.write_f64(v);
                }
                let (s, co) = a.to_radians().sin_cos();
                let corner = |x: f64, y: f64| c + Vector2::new(co * x - s * y, s * x + co * y);
                let (hx, hy) = (0.5 * sx, 0.5 * sy);
                let v = vec![corner(-hx, -hy), corner(hx, -hy), corner(hx, hy), corner(-hx, hy)];
                (
                    Geometry::Region { pieces: vec![ConvexPolygon::new_unchecked(v.clone())] },
                    Outline::Polygon(v),
                )
            }
            ObstacleSpec::Polygon { vertices_m, .. } => {
                let p = polygon::simple_polygon(&who, vertices_m)?;
                h.write_u64(vertices_m.len() as u64);
                for v in vertices_m {
                    h.write_f64(v[0]);
                    h.write_f64(v[1]);
                }
                (Geometry::Region { pieces: p.pieces }, Outline::Polygon(p.outline))
            }
            ObstacleSpec::TaughtCircle { joints_rad, .. } => {
                let (tips, c, r) = taught::taught_circle(&who, arm, joints_rad)?;
                for q in joints_rad {
                    h.write_f64(q[0]);
                    h.write_f64(q[1]);
                }
                taught_tips = Some(tips);
                (Geometry::Circle { center: c, radius_m: r }, Outline::Circle { center: c, radius_m: r })
            }
            ObstacleSpec::JointBox { min_rad, max_rad, .. } => {
                for j in 0..2 {
                    who.finite(format!("min_rad[{j}]"), min_rad[j])?;
                    who.finite(format!("max_rad[{j}]"), max_rad[j])?;
                    if min_rad[j] >= max_rad[j] {
                        return Err(who.bad_value(
                            format!("max_rad[{j}]"),
                            max_rad[j],
                            format!("must be above min_rad[{j}] = {}", min_rad[j]),
                        ));
                    }
                }
                for v in [min_rad[0], min_rad[1], max_rad[0], max_rad[1]] {
                    h.write_f64(v);
                }
                let (min, max) = (JointPos::from(*min_rad), JointPos::from(*max_rad));
                (Geometry::JointBox { min, max }, Outline::JointBox { min, max })
            }
            ObstacleSpec::Image(spec) => {
                let img = image::load(&who, spec, base_dir)?;
                h.write_u64(img.canon);
                let outlines = img.pieces.iter().map(|p| p.vertices().to_vec()).collect();
                (Geometry::Region { pieces: img.pieces }, Outline::Polygons(outlines))
            }
        };
        let bounds = bounding_circle(&geometry);
        Ok(Obstacle {
            name: who.name,
            kind: who.kind,
            geometry,
            outline,
            taught_tips,
            bounds,
            canon: h.finish(),
        })
    }

    /// The optional name from the scene file.
    pub fn name(&self) -> Option<&str> {
        self.name.as_deref()
    }

    /// The scene-file kind (`"circle"`, `"rect"`, `"polygon"`, `"taught-circle"`, `"joint-box"`,
    /// `"image"`).
    pub fn kind(&self) -> &'static str {
        self.kind
    }

    /// The exact geometry.
    pub fn geometry(&self) -> &Geometry {
        &self.geometry
    }

    /// The outline for drawing.
    pub fn outline(&self) -> &Outline {
        &self.outline
    }

    /// For a taught circle, the three tip points the circle passes through.
    pub fn taught_tips(&self) -> Option<[Point2; 3]> {
        self.taught_tips
    }

    /// True for obstacles of the workspace (everything but a joint box).
    pub fn is_workspace(&self) -> bool {
        !matches!(self.geometry, Geometry::JointBox { .. })
    }

    /// A circle (centre, radius) containing a workspace obstacle; `None` for a joint box (and an
    /// image without occupied pixels).
    pub fn bounding_circle(&self) -> Option<(Point2, f64)> {
        self.bounds
    }

    /// Distance from a workspace point to the obstacle, metres (0 inside); `None` for a joint box.
    ///
    /// ```
    /// use twolink_cspace::{Obstacle, ObstacleSpec};
    /// use twolink_kin::{Arm, Point2};
    /// let spec = ObstacleSpec::Circle { name: None, center_m: [0.5, 0.0], radius_m: 0.1 };
    /// let o = Obstacle::from_spec(&Arm::sim(), 0, &spec, ".".as_ref()).unwrap();
    /// assert!((o.distance_to_point(Point2::new(0.8, 0.0)).unwrap() - 0.2).abs() < 1e-12);
    /// assert_eq!(o.distance_to_point(Point2::new(0.5, 0.05)), Some(0.0));
    /// ```
    pub fn distance_to_point(&self, p: Point2) -> Option<f64> {
        match &self.geometry {
            Geometry::Circle { center, radius_m } => Some(((p - center).norm() - radius_m).max(0.0)),
            Geometry::Region { pieces } => {
                Some(pieces.iter().map(|c| c.distance_to_point(p)).fold(f64::INFINITY, f64::min))
            }
            Geometry::JointBox { .. } => None,
        }
    }

    /// For a joint box: true when `q` lies in the closed box. `None` for workspace obstacles.
    pub fn joint_box_contains(&self, q: JointPos) -> Option<bool> {
        match &self.geometry {
            Geometry::JointBox { min, max } => {
                Some((min.q1..=max.q1).contains(&q.q1) && (min.q2..=max.q2).contains(&q.q2))
            }
            _ => None,
        }
    }

    /// Stable hash of the validated inputs (name excluded).
    pub(crate) fn canon(&self) -> u64 {
        self.canon
    }
}

fn bounding_circle(g: &Geometry) -> Option<(Point2, f64)> {
    match g {
        Geometry::Circle { center, radius_m } => Some((*center, *radius_m)),
        Geometry::Region { pieces } if pieces.is_empty() => None, // an image with no occupied pixel
        Geometry::Region { pieces } => {
            let (lo, hi) =
                pieces.iter().flat_map(|p| p.vertices()).fold(
                    (Vector2::repeat(f64::INFINITY), Vector2::repeat(f64::NEG_INFINITY)),
                    |(lo, hi), v| (lo.inf(&v.coords), hi.sup(&v.coords)),
                );
            let c = Point2::from((lo + hi) * 0.5);
            let r = pieces.iter().flat_map(|p| p.vertices()).map(|v| (v - c).norm()).fold(0.0, f64::max);
            Some((c, r))
        }
        Geometry::JointBox { .. } => None,
    }
}

/// The validated obstacles of a scene, in scene order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Obstacles {
    items: Vec<Obstacle>,
}

impl Obstacles {
    /// Validates every spec (taught circles need the arm for FK). Relative image paths are
    /// resolved against `base_dir` (the scene file's directory).
    ///
    /// # Errors
    /// The first bad obstacle: [`crate::Error::Obstacle`] (index, kind, name, field, problem) or
    /// [`crate::Error::Image`].
    ///
    /// # Examples
    /// ```
    /// use twolink_cspace::{ObstacleSpec, Obstacles};
    /// use twolink_kin::Arm;
    /// let specs = vec![
    ///     ObstacleSpec::Circle { name: None, center_m: [0.45, 0.1], radius_m: 0.04 },
    ///     ObstacleSpec::Rect { name: Some("shelf".into()), center_m: [0.0, 0.55], size_m: [-0.1, 0.05], angle_deg: 0.0 },
    /// ];
    /// let err = Obstacles::from_specs(&Arm::sim(), &specs, ".".as_ref()).unwrap_err();
    /// assert_eq!(err.to_string(), r#"obstacles[1] (rect "shelf"): size_m[0] = -0.1 must be positive"#);
    /// ```
    pub fn from_specs(arm: &Arm, specs: &[ObstacleSpec], base_dir: &Path) -> Result<Obstacles> {
        let items = specs
            .iter()
            .enumerate()
            .map(|(i, s)| Obstacle::from_spec(arm, i, s, base_dir))
            .collect::<Result<_>>()?;
        Ok(Obstacles { items })
    }

    /// From already validated obstacles.
    pub fn from_obstacles(items: Vec<Obstacle>) -> Obstacles {
        Obstacles { items }
    }

    /// The obstacles, in scene order.
    pub fn as_slice(&self) -> &[Obstacle] {
        &self.items
    }

    /// Iterates in scene order.
    pub fn iter(&self) -> std::slice::Iter<'_, Obstacle> {
        self.items.iter()
    }

    /// Number of obstacles.
    pub fn len(&self) -> usize {
        self.items.len()
    }

    /// True when there are none.
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// Obstacle `i`, if any.
    pub fn get(&self, i: usize) -> Option<&Obstacle> {
        self.items.get(i)
    }

    /// Every obstacle's outline, in scene order (for drawing).
    pub fn outlines(&self) -> Vec<&Outline> {
        self.items.iter().map(Obstacle::outline).collect()
    }

    /// The smallest distance from a workspace point to any workspace obstacle, metres
    /// (`f64::INFINITY` when there are none).
    pub fn distance_to_point(&self, p: Point2) -> f64 {
        self.items.iter().filter_map(|o| o.distance_to_point(p)).fold(f64::INFINITY, f64::min)
    }
}

impl<'a> IntoIterator for &'a Obstacles {
    type Item = &'a Obstacle;
    type IntoIter = std::slice::Iter<'a, Obstacle>;
    fn into_iter(self) -> Self::IntoIter {
        self.items.iter()
    }
}
