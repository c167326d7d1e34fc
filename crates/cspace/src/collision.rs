//! The exact-geometry checker, and the only module that touches parry: each link body as a parry
//! cuboid posed by `kin`'s FK, each workspace obstacle as parry balls and convex polygons, joint
//! boxes tested directly. It answers, for one configuration, which link meets which obstacle,
//! whether the arm is free with a margin, and the clearance in metres. It is the reference the
//! fast grid builders are tested against, and what the planner's and the `plan` pipeline's
//! checks of a path call. Public signatures speak `twolink` types only; the glam conversions
//! live here.

use std::fmt;

use parry2d_f64::math::{Pose, Vector};
use parry2d_f64::query;
use parry2d_f64::shape::{Ball, Capsule, ConvexPolygon as ParryPolygon, Cuboid, Shape};
use twolink_kin::{Arm, Isometry2, JointPos, LinkPoses, Point2, Vector2};

use crate::geom::{self, ConvexPolygon};

use crate::obstacle::{Geometry, Obstacles};
use crate::spec::BodyShape;

/// The part of the arm in a contact.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Part {
    /// Link 1 (base to elbow).
    Link1,
    /// Link 2 (elbow to tip).
    Link2,
    /// The configuration itself lies in a joint-space box.
    Joints,
    /// The tip point (the only collision body of the `tip` and `tip-ik` modes).
    Tip,
}

impl Part {
    /// 1 or 2 for a link, `None` for a joint-space box.
    pub fn link_number(self) -> Option<u8> {
        match self {
            Part::Link1 => Some(1),
            Part::Link2 => Some(2),
            Part::Joints | Part::Tip => None,
        }
    }
}

impl fmt::Display for Part {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Part::Link1 => "link 1",
            Part::Link2 => "link 2",
            Part::Joints => "the configuration",
            Part::Tip => "the tip",
        })
    }
}

/// One contact: a part of the arm within the margin of an obstacle.
#[derive(Clone, Debug, PartialEq)]
pub struct Contact {
    /// Which part.
    pub part: Part,
    /// Index of the obstacle in the scene's list.
    pub obstacle: usize,
    /// Its kind (`"circle"`, ...).
    pub kind: &'static str,
    /// Its name, if it has one.
    pub name: Option<String>,
    /// Distance between the link body and the obstacle, metres (0 when they touch or overlap,
    /// and for a joint box).
    pub distance_m: f64,
}

impl fmt::Display for Contact {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let what = match self.part {
            Part::Joints => "lies in",
            _ if self.distance_m > 0.0 => "is within the margin of",
            _ => "hits",
        };
        write!(f, "{} {what} obstacles[{}] ({}", self.part, self.obstacle, self.kind)?;
        if let Some(n) = &self.name {
            write!(f, " {n:?}")?;
        }
        write!(f, ")")?;
        if self.distance_m > 0.0 {
            write!(f, " ({:.4} m away)", self.distance_m)?;
        }
        Ok(())
    }
}

/// What the bounding-circle test of an obstacle adds to the distance it must certainly keep
/// before the obstacle is skipped, metres: far above the rounding of the test, far below the
/// exact check's tolerance.
const BOUND_SLACK_M: f64 = 1e-9;

/// A link body in parry: a cuboid centred `offset_x` along the link, or a capsule.
#[derive(Clone, Debug)]
enum LinkShape {
    Cuboid(Cuboid, f64),
    Capsule(Capsule),
}

#[derive(Clone, Debug)]
enum ParryShape {
    Ball(Pose, Ball),
    /// parry's polygon and ours (the closed-form distance uses ours).
    Polygon(ParryPolygon, ConvexPolygon),
}

#[derive(Clone, Debug)]
struct Entry {
    index: usize,
    kind: &'static str,
    name: Option<String>,
    shapes: Vec<ParryShape>,
    /// Bounding circle (centre, radius) for a quick distance lower bound.
    bounds: (Point2, f64),
}

#[derive(Clone, Debug)]
struct JointBox {
    index: usize,
    kind: &'static str,
    name: Option<String>,
    min: JointPos,
    max: JointPos,
}

/// The exact collision checker of an arm among its obstacles.
#[derive(Clone, Debug)]
pub struct Checker {
    arm: Arm,
    links: [LinkShape; 2],
    reach: [f64; 2],
    /// Per link, a capsule that holds its body, in the link frame: the axis from `(x0, 0)` to
    /// `(x1, 0)` and a radius (the brick's half-width, or the capsule's own).
    axes: [(f64, f64, f64); 2],
    /// Link 2's body as points and a radius (the body lies within `radius` of their convex
    /// hull), in the link frame: the brick's corners and 0, or the capsule's axis ends and its
    /// radius; with each point's angle `atan2(y, x)`. The exact check bounds the body's speed by
    /// theirs (`exact::motion_along`).
    link2_points: SpeedPoints,
    /// The tip as such a point, `(a2, 0)` in link 2's frame.
    tip_points: SpeedPoints,
    entries: Vec<Entry>,
    boxes: Vec<JointBox>,
}

/// Points of a body in its link frame, `(x, y, atan2(y, x))`, and a radius: the body lies
/// within `radius` of the points' convex hull.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SpeedPoints {
    pub points: [(f64, f64, f64); 4],
    pub count: usize,
    pub radius: f64,
}

impl SpeedPoints {
    pub(crate) fn new(pts: &[[f64; 2]], radius: f64) -> SpeedPoints {
        let mut points = [(0.0, 0.0, 0.0); 4];
        for (p, &[x, y]) in points.iter_mut().zip(pts) {
            *p = (x, y, y.atan2(x));
        }
        SpeedPoints { points, count: pts.len().min(4), radius }
    }
}

fn vec2(p: Point2) -> Vector {
    Vector::new(p.x, p.y)
}

impl Checker {
    /// Builds the parry shapes.
    ///
    /// ```
    /// use twolink_cspace::{Checker, ObstacleSpec, Obstacles, Part};
    /// use twolink_kin::{Arm, JointPos};
    /// let arm = Arm::sim();
    /// let specs = [ObstacleSpec::Circle { name: Some("bottle".into()), center_m: [0.25, 0.0], radius_m: 0.03 }];
    /// let obstacles = Obstacles::from_specs(&arm, &specs, ".".as_ref()).unwrap();
    /// let checker = Checker::new(&arm, &obstacles);
    /// let hit = checker.contacts(JointPos::new(0.0, 0.0), 0.0);
    /// assert_eq!(hit.len(), 1);
    /// assert_eq!((hit[0].part, hit[0].obstacle), (Part::Link1, 0));
    /// assert_eq!(hit[0].to_string(), r#"link 1 hits obstacles[0] (circle "bottle")"#);
    /// // arm pointing straight up: 0.25 m clear of the bottle's edge minus the link's half width
    /// let c = checker.clearance(JointPos::new(std::f64::consts::FRAC_PI_2, 0.0));
    /// assert!((c - (0.25 - 0.05 - 0.03)).abs() < 1e-9);
    /// ```
    pub fn new(arm: &Arm, obstacles: &Obstacles) -> Checker {
        Checker::with_link_body(arm, obstacles, BodyShape::Brick)
    }

    /// As [`Checker::new`] with the link bodies of the given shape (bricks or capsules).
    pub fn with_link_body(arm: &Arm, obstacles: &Obstacles, shape: BodyShape) -> Checker {
        let links = arm.links().map(|l| {
            let b = l.body();
            match shape {
                BodyShape::Brick => LinkShape::Cuboid(
                    Cuboid::new(Vector::new(b.half_length_m(), b.half_width_m)),
                    b.center_x_m(),
                ),
                BodyShape::Capsule => LinkShape::Capsule(Capsule::new(
                    Vector::new(b.x_min_m, 0.0),
                    Vector::new(b.x_max_m, 0.0),
                    b.half_width_m,
                )),
            }
        });
        let reach = arm.links().map(|l| {
            let b = l.body();
            match shape {
                BodyShape::Brick => b.reach_m(),
                BodyShape::Capsule => b.x_min_m.abs().max(b.x_max_m.abs()) + b.half_width_m,
            }
        });
        let axes = links.each_ref().map(|l| match l {
            LinkShape::Cuboid(c, x) => (x - c.half_extents.x, x + c.half_extents.x, c.half_extents.y),
            LinkShape::Capsule(c) => (c.segment.a.x, c.segment.b.x, c.radius),
        });
        let mut entries = Vec::new();
        let mut boxes = Vec::new();
        for (index, o) in obstacles.iter().enumerate() {
            let (kind, name) = (o.kind(), o.name().map(str::to_owned));
            match o.geometry() {
                Geometry::Circle { center, radius_m } => entries.push(Entry {
                    index,
                    kind,
                    name,
                    shapes: vec![ParryShape::Ball(
                        Pose::from_translation(vec2(*center)),
                        Ball::new(*radius_m),
                    )],
                    bounds: (*center, *radius_m),
                }),
                Geometry::Region { pieces } => {
                    let shapes = pieces
                        .iter()
                        .map(|p| {
                            let pts: Vec<Vector> = p.vertices().iter().map(|v| vec2(*v)).collect();
                            match ParryPolygon::from_convex_polyline_unmodified(pts.clone())
                                .or_else(|| ParryPolygon::from_convex_hull(&pts))
                            {
                                Some(poly) => ParryShape::Polygon(poly, p.clone()),
                                // a sliver parry cannot represent: its bounding disk (conservative)
                                None => {
                                    let (c, r) = p.bounding_circle();
                                    ParryShape::Ball(Pose::from_translation(vec2(c)), Ball::new(r.max(1e-12)))
                                }
                            }
                        })
                        .collect();
                    let bounds = o.bounding_circle().unwrap_or((Point2::origin(), f64::INFINITY));
                    entries.push(Entry { index, kind, name, shapes, bounds });
                }
                Geometry::JointBox { min, max } => {
                    boxes.push(JointBox { index, kind, name, min: *min, max: *max })
                }
            }
        }
        let body2 = arm.links()[1].body();
        let link2_points = match shape {
            BodyShape::Brick => SpeedPoints::new(&body2.corners(), 0.0),
            BodyShape::Capsule => {
                SpeedPoints::new(&[[body2.x_min_m, 0.0], [body2.x_max_m, 0.0]], body2.half_width_m)
            }
        };
        let tip_points = SpeedPoints::new(&[[arm.a2(), 0.0]], 0.0);
        Checker { arm: *arm, links, reach, axes, link2_points, tip_points, entries, boxes }
    }

    /// The arm the checker was built for.
    pub fn arm(&self) -> &Arm {
        &self.arm
    }

    #[cfg(test)]
    fn link_pose(&self, world_from_link: Isometry2, link: usize) -> Pose {
        let offset_x = match &self.links[link] {
            LinkShape::Cuboid(_, x) => *x,
            LinkShape::Capsule(_) => 0.0,
        };
        let offset = world_from_link * Point2::new(offset_x, 0.0);
        Pose::new(vec2(offset), world_from_link.rotation.angle())
    }

    /// Distance between link `link` (at `world_from_link`) and an obstacle entry, metres (0 when
    /// they intersect), in closed form (no GJK):
    /// - a ball (a circle obstacle), in the link's frame: the distance from its centre to the
    ///   brick (the rectangle `|x − x_c| ≤ h_x`, `|y| ≤ h_y`) or to the capsule's axis segment,
    ///   less the radii;
    /// - a convex polygon: the separating-axis test, then the smallest vertex–edge distance
    ///   (`geom::convex_distance`) against the brick's four corners, or against the capsule's axis
    ///   segment less its radius.
    ///
    /// `brick` caches the brick's world corners and outward normals for the next obstacle.
    fn distance(
        &self,
        link: usize,
        world_from_link: &Isometry2,
        brick: &mut Option<([Point2; 4], [Vector2; 4])>,
        e: &Entry,
    ) -> f64 {
        self.distance_of(link, world_from_link, brick, e, false)
    }

    /// [`Checker::distance`], or with `signed` the signed distance: negative when they overlap,
    /// at least as large as minus the penetration depth (exactly that for polygons and for a
    /// circle whose centre lies outside the link body; `−radius` when it lies inside).
    fn distance_of(
        &self,
        link: usize,
        world_from_link: &Isometry2,
        brick: &mut Option<([Point2; 4], [Vector2; 4])>,
        e: &Entry,
        signed: bool,
    ) -> f64 {
        let clamp = |d: f64| if signed { d } else { d.max(0.0) };
        e.shapes
            .iter()
            .map(|s| match s {
                ParryShape::Ball(p, b) => {
                    let local = world_from_link
                        .inverse_transform_point(&Point2::new(p.translation.x, p.translation.y));
                    let d = match &self.links[link] {
                        LinkShape::Cuboid(c, offset_x) => {
                            let dx = ((local.x - offset_x).abs() - c.half_extents.x).max(0.0);
                            let dy = (local.y.abs() - c.half_extents.y).max(0.0);
                            dx.hypot(dy)
                        }
                        LinkShape::Capsule(c) => {
                            let (x0, x1) =
                                (c.segment.a.x.min(c.segment.b.x), c.segment.a.x.max(c.segment.b.x));
                            (local.x - local.x.clamp(x0, x1)).hypot(local.y) - c.radius
                        }
                    };
                    clamp(d - b.radius)
                }
                ParryShape::Polygon(_, poly) => match &self.links[link] {
                    LinkShape::Cuboid(c, offset_x) => {
                        let (corners, normals) = brick.get_or_insert_with(|| {
                            let (hx, hy) = (c.half_extents.x, c.half_extents.y);
                            // counter-clockwise; edge k's outward normal is R·(x̂, ŷ, −x̂, −ŷ)[k]
                            let corners = [(hx, -hy), (hx, hy), (-hx, hy), (-hx, -hy)]
                                .map(|(x, y)| world_from_link * Point2::new(offset_x + x, y));
                            let r = world_from_link.rotation;
                            let (x, y) = (Vector2::new(r.re, r.im), Vector2::new(-r.im, r.re));
                            (corners, [x, y, -x, -y])
                        });
                        if signed {
                            geom::convex_signed_distance(
                                &corners[..],
                                &normals[..],
                                poly.vertices(),
                                poly.normals(),
                            )
                        } else {
                            geom::convex_distance(&corners[..], &normals[..], poly.vertices(), poly.normals())
                        }
                    }
                    LinkShape::Capsule(c) => {
                        let (a, b) = (
                            world_from_link * Point2::new(c.segment.a.x, c.segment.a.y),
                            world_from_link * Point2::new(c.segment.b.x, c.segment.b.y),
                        );
                        clamp(geom::segment_convex_distance(a, b, poly.vertices(), poly.normals()) - c.radius)
                    }
                },
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// Each link's axis capsule's axis in the world at `poses` (see `axes`).
    fn axis_ends(&self, poses: &LinkPoses) -> [geom::Segment; 2] {
        [0, 1].map(|k| {
            let w = poses.get(k);
            let (x0, x1, _) = self.axes[k];
            geom::Segment::new(w * Point2::new(x0, 0.0), w * Point2::new(x1, 0.0))
        })
    }

    /// True when entry `e` is certainly at least `d` from link `link`, whose axis capsule has the
    /// world axis `axis`: its bounding circle keeps `d` from the capsule (a few flops, no square
    /// root; the body lies in the capsule, the entry in its circle).
    ///
    /// The disk about the axis' middle that holds the capsule answers first for most entries
    /// (no division); the capsule test only where that disk reaches the circle.
    #[inline]
    fn beyond(&self, link: usize, axis: &geom::Segment, e: &Entry, d: f64) -> bool {
        let reach = d + self.axes[link].2 + e.bounds.1;
        if reach <= 0.0 {
            return true;
        }
        let (x0, x1, _) = self.axes[link];
        let disk = reach + 0.5 * (x1 - x0);
        (e.bounds.0 - axis.middle()).norm_squared() >= disk * disk
            || axis.distance_sq(e.bounds.0) >= reach * reach
    }

    /// The same distance by parry's GJK for every shape (the reference the closed form is tested
    /// against).
    #[cfg(test)]
    fn distance_parry(&self, link: usize, world_from_link: &Isometry2, e: &Entry) -> f64 {
        let body: &dyn Shape = match &self.links[link] {
            LinkShape::Cuboid(c, _) => c,
            LinkShape::Capsule(c) => c,
        };
        let pose = self.link_pose(*world_from_link, link);
        e.shapes
            .iter()
            .map(|s| {
                let (pos2, shape): (Pose, &dyn Shape) = match s {
                    ParryShape::Ball(p, b) => (*p, b),
                    ParryShape::Polygon(poly, _) => (Pose::identity(), poly),
                };
                query::distance(&pose, body, &pos2, shape).map(|d| d.distance).unwrap_or(0.0)
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// Every part of the arm at `q` within `margin_m` of an obstacle (touching counts), and every
    /// joint box containing `q`; sorted by obstacle index, then part. Empty when `q` is free.
    pub fn contacts(&self, q: JointPos, margin_m: f64) -> Vec<Contact> {
        let mut out = self.workspace_contacts(q, margin_m, false);
        for b in &self.boxes {
            if (b.min.q1..=b.max.q1).contains(&q.q1) && (b.min.q2..=b.max.q2).contains(&q.q2) {
                out.push(Contact {
                    part: Part::Joints,
                    obstacle: b.index,
                    kind: b.kind,
                    name: b.name.clone(),
                    distance_m: 0.0,
                });
            }
        }
        out.sort_by_key(|c| (c.obstacle, c.part));
        out
    }

    fn workspace_contacts(&self, q: JointPos, margin_m: f64, first_only: bool) -> Vec<Contact> {
        let poses = self.arm.link_poses(q);
        let ends = self.axis_ends(&poses);
        let mut out = Vec::new();
        for e in &self.entries {
            for (link, &ends) in ends.iter().enumerate() {
                // bounding-circle lower bound on the distance
                if self.beyond(link, &ends, e, margin_m + BOUND_SLACK_M) {
                    continue;
                }
                let d = self.distance(link, &poses.get(link), &mut None, e);
                if d <= margin_m {
                    out.push(Contact {
                        part: if link == 0 { Part::Link1 } else { Part::Link2 },
                        obstacle: e.index,
                        kind: e.kind,
                        name: e.name.clone(),
                        distance_m: d,
                    });
                    if first_only {
                        return out;
                    }
                }
            }
        }
        out
    }

    /// The first contact of [`Checker::contacts`], or `None` when `q` is free: which link hits
    /// which obstacle.
    pub fn explain(&self, q: JointPos, margin_m: f64) -> Option<Contact> {
        self.contacts(q, margin_m).into_iter().next()
    }

    /// True when no link is within `margin_m` of a workspace obstacle (touching is a collision)
    /// and `q` lies in no joint box.
    pub fn is_free_exact(&self, q: JointPos, margin_m: f64) -> bool {
        !self
            .boxes
            .iter()
            .any(|b| (b.min.q1..=b.max.q1).contains(&q.q1) && (b.min.q2..=b.max.q2).contains(&q.q2))
            && self.workspace_contacts(q, margin_m, true).is_empty()
    }

    /// The smallest distance between the link bodies and the workspace obstacles at `q`, metres
    /// (0 when they touch or overlap). A configuration inside a joint box has clearance 0; with
    /// no workspace obstacles the clearance is `f64::INFINITY`.
    pub fn clearance(&self, q: JointPos) -> f64 {
        self.nearest(q).map_or(f64::INFINITY, |c| c.distance_m)
    }

    /// The nearest (part, obstacle) pair at `q` and its distance: a joint box containing `q`
    /// first, else the closest link–workspace-obstacle pair. `None` without obstacles.
    pub fn nearest(&self, q: JointPos) -> Option<Contact> {
        if let Some(b) = self
            .boxes
            .iter()
            .find(|b| (b.min.q1..=b.max.q1).contains(&q.q1) && (b.min.q2..=b.max.q2).contains(&q.q2))
        {
            return Some(Contact {
                part: Part::Joints,
                obstacle: b.index,
                kind: b.kind,
                name: b.name.clone(),
                distance_m: 0.0,
            });
        }
        let poses = self.arm.link_poses(q);
        let mut best: Option<Contact> = None;
        for e in &self.entries {
            for link in 0..2 {
                let d = self.distance(link, &poses.get(link), &mut None, e);
                if best.as_ref().is_none_or(|b| d < b.distance_m) {
                    best = Some(Contact {
                        part: if link == 0 { Part::Link1 } else { Part::Link2 },
                        obstacle: e.index,
                        kind: e.kind,
                        name: e.name.clone(),
                        distance_m: d,
                    });
                }
            }
        }
        best
    }

    /// The largest distance of a body point of each link from its joint axis, metres: a rotation
    /// of link `k` by `dθ` moves no point of it further than `reach()[k]·|dθ|`.
    pub(crate) fn reach(&self) -> [f64; 2] {
        self.reach
    }

    /// Link 2's body as points and a radius (see the field).
    pub(crate) fn link2_points(&self) -> &SpeedPoints {
        &self.link2_points
    }

    /// The tip as a point of link 2 (see [`Checker::link2_points`]).
    pub(crate) fn tip_points(&self) -> &SpeedPoints {
        &self.tip_points
    }

    /// The joint boxes as `(min, max)` pairs, in scene order.
    pub(crate) fn joint_boxes(&self) -> impl Iterator<Item = (JointPos, JointPos)> + '_ {
        self.boxes.iter().map(|b| (b.min, b.max))
    }

    /// The contacts of the joint boxes containing `q`.
    pub(crate) fn box_contacts(&self, q: JointPos) -> Vec<Contact> {
        (0..self.boxes.len())
            .filter(|&i| {
                let b = &self.boxes[i];
                (b.min.q1..=b.max.q1).contains(&q.q1) && (b.min.q2..=b.max.q2).contains(&q.q2)
            })
            .map(|i| self.box_contact(i))
            .collect()
    }

    /// The contact with the joint box at position `i` of [`Checker::joint_boxes`].
    pub(crate) fn box_contact(&self, i: usize) -> Contact {
        let b = &self.boxes[i];
        Contact { part: Part::Joints, obstacle: b.index, kind: b.kind, name: b.name.clone(), distance_m: 0.0 }
    }

    /// The distance of each link body at `q` to the nearest workspace obstacle, metres, each
    /// capped at `cap[k]`: `min(true distance, cap)`, a lower bound that is exact below the cap.
    /// Obstacles whose bounding circle is farther than the best distance so far are skipped.
    #[cfg(test)]
    pub(crate) fn link_distances(&self, q: JointPos, cap: [f64; 2]) -> [f64; 2] {
        self.link_distances_of(q, cap, false)
    }

    /// The distance of each link body at `q` to the nearest workspace obstacle, metres, each
    /// capped at `cap[k]`: `min(true distance, cap)`, a lower bound that is exact below the cap.
    /// Obstacles whose bounding circle is farther than the best distance so far are skipped.
    /// With `signed`, the signed distances of [`Checker::distance_of`] (each at least the true
    /// signed distance, so at most the true distance plus nothing when apart: exact below the
    /// cap when positive).
    pub(crate) fn link_distances_of(&self, q: JointPos, cap: [f64; 2], signed: bool) -> [f64; 2] {
        self.link_distances_within(q, cap, signed, f64::NEG_INFINITY)
    }

    /// As [`Checker::link_distances_of`], but once a link's distance is known to be at most
    /// `floor` the search stops: the result then says only that some link is within `floor`
    /// (that link's value is at most `floor`, the other's is not measured further). A segment
    /// check asks only whether each link keeps more than the margin and its tolerance.
    pub(crate) fn link_distances_within(
        &self,
        q: JointPos,
        cap: [f64; 2],
        signed: bool,
        floor: f64,
    ) -> [f64; 2] {
        let poses = self.arm.link_poses(q);
        let axes = self.axis_ends(&poses);
        let mut best = cap;
        for link in 0..2 {
            let mut pose = None;
            let world_from_link = poses.get(link);
            for e in &self.entries {
                if self.beyond(link, &axes[link], e, best[link] + BOUND_SLACK_M) {
                    continue;
                }
                best[link] = best[link].min(self.distance_of(link, &world_from_link, &mut pose, e, signed));
                if best[link] <= floor {
                    return best;
                }
            }
        }
        best
    }

    /// The distance of the tip at `q` to the nearest workspace obstacle, metres (0 inside),
    /// capped at `cap` as [`Checker::link_distances`].
    pub(crate) fn tip_distance(&self, q: JointPos, cap: f64) -> f64 {
        let tip = self.arm.tip(q);
        let ball = Ball::new(0.0);
        let pos = Pose::from_translation(vec2(tip));
        let mut best = cap;
        for e in &self.entries {
            if (e.bounds.0 - tip).norm() - e.bounds.1 >= best {
                continue;
            }
            for s in &e.shapes {
                let (pos2, shape): (Pose, &dyn Shape) = match s {
                    ParryShape::Ball(p, b) => (*p, b),
                    ParryShape::Polygon(poly, _) => (Pose::identity(), poly),
                };
                let d = query::distance(&pos, &ball, &pos2, shape).map(|d| d.distance).unwrap_or(0.0);
                best = best.min(d);
            }
        }
        best
    }

    /// As [`Checker::tip_distance`], but where the tip lies inside an obstacle, minus its depth
    /// there (the least depth over the convex pieces containing it): the signed distance.
    pub(crate) fn tip_signed_distance(&self, q: JointPos, cap: f64) -> f64 {
        let d = self.tip_distance(q, cap);
        if d > 0.0 {
            return d;
        }
        let tip = self.arm.tip(q);
        let mut best = 0.0f64;
        for e in &self.entries {
            for s in &e.shapes {
                let depth = match s {
                    ParryShape::Ball(p, b) => {
                        b.radius - (Point2::new(p.translation.x, p.translation.y) - tip).norm()
                    }
                    ParryShape::Polygon(_, poly) => poly
                        .vertices()
                        .iter()
                        .zip(poly.normals())
                        .map(|(v, n)| (v - tip).dot(n))
                        .fold(f64::INFINITY, f64::min),
                };
                best = best.min(-depth);
            }
        }
        best
    }

    /// Every workspace obstacle within `margin_m` of the tip at `q` (touching counts), as
    /// [`Part::Tip`] contacts, by obstacle index.
    pub(crate) fn tip_contacts(&self, q: JointPos, margin_m: f64) -> Vec<Contact> {
        let tip = self.arm.tip(q);
        let ball = Ball::new(0.0);
        let pos = Pose::from_translation(vec2(tip));
        let mut out = Vec::new();
        for e in &self.entries {
            if (e.bounds.0 - tip).norm() - e.bounds.1 > margin_m {
                continue;
            }
            let d = e
                .shapes
                .iter()
                .map(|s| {
                    let (pos2, shape): (Pose, &dyn Shape) = match s {
                        ParryShape::Ball(p, b) => (*p, b),
                        ParryShape::Polygon(poly, _) => (Pose::identity(), poly),
                    };
                    query::distance(&pos, &ball, &pos2, shape).map(|d| d.distance).unwrap_or(0.0)
                })
                .fold(f64::INFINITY, f64::min);
            if d <= margin_m {
                out.push(Contact {
                    part: Part::Tip,
                    obstacle: e.index,
                    kind: e.kind,
                    name: e.name.clone(),
                    distance_m: d,
                });
            }
        }
        out
    }

    /// Distance from the tip at `q` to the nearest workspace obstacle, metres (0 inside), for the
    /// `tip` collision mode; `f64::INFINITY` without workspace obstacles.
    pub fn tip_clearance(&self, q: JointPos) -> f64 {
        let tip = Ball::new(0.0);
        let pos = Pose::from_translation(vec2(self.arm.tip(q)));
        self.entries
            .iter()
            .flat_map(|e| &e.shapes)
            .map(|s| {
                let (pos2, shape): (Pose, &dyn Shape) = match s {
                    ParryShape::Ball(p, b) => (*p, b),
                    ParryShape::Polygon(poly, _) => (Pose::identity(), poly),
                };
                query::distance(&pos, &tip, &pos2, shape).map(|d| d.distance).unwrap_or(0.0)
            })
            .fold(f64::INFINITY, f64::min)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::ObstacleSpec;

    /// The closed-form link–obstacle distances agree with parry's GJK (the independent
    /// reference) over a 61 × 61 grid of configurations, for bricks and capsules, both arms,
    /// balls and a rotated rectangle near and far: to 1e-9 m for bricks, to 1e-7 m for capsules
    /// (GJK's own tolerance on a rounded shape), and always on whether they touch.
    #[test]
    fn closed_form_distances_match_gjk() {
        let specs = [
            ObstacleSpec::Circle { name: None, center_m: [0.45, 0.2], radius_m: 0.05 },
            ObstacleSpec::Circle { name: None, center_m: [-0.2, 0.6], radius_m: 0.12 },
            ObstacleSpec::Circle { name: None, center_m: [0.05, -0.3], radius_m: 0.02 },
            ObstacleSpec::Rect { name: None, center_m: [-0.5, -0.4], size_m: [0.2, 0.1], angle_deg: 30.0 },
            // a concave L, split into convex pieces
            ObstacleSpec::Polygon {
                name: None,
                vertices_m: vec![
                    [0.3, -0.5],
                    [0.6, -0.5],
                    [0.6, -0.2],
                    [0.5, -0.2],
                    [0.5, -0.4],
                    [0.3, -0.4],
                ],
            },
        ];
        for arm in [Arm::sim(), Arm::lab()] {
            let obstacles = Obstacles::from_specs(&arm, &specs, ".".as_ref()).unwrap();
            for shape in [BodyShape::Brick, BodyShape::Capsule] {
                let checker = Checker::with_link_body(&arm, &obstacles, shape);
                let (mut worst, mut touching) = (0.0f64, 0usize);
                for i in 0..61 {
                    for j in 0..61 {
                        let q = JointPos::new(-3.0 + 0.1 * f64::from(i), -3.0 + 0.1 * f64::from(j));
                        let poses = arm.link_poses(q);
                        for link in 0..2 {
                            for e in &checker.entries {
                                let fast = checker.distance(link, &poses.get(link), &mut None, e);
                                let gjk = checker.distance_parry(link, &poses.get(link), e);
                                worst = worst.max((fast - gjk).abs());
                                touching += usize::from(gjk == 0.0);
                                assert_eq!(fast == 0.0, gjk == 0.0, "{q:?} link {link}: {fast} vs {gjk}");
                            }
                        }
                        // the nearest distances with the bounding-circle skips: the minimum over
                        // every entry, and capped below it
                        let every = [0, 1].map(|link| {
                            checker
                                .entries
                                .iter()
                                .map(|e| checker.distance(link, &poses.get(link), &mut None, e))
                                .fold(f64::INFINITY, f64::min)
                        });
                        assert_eq!(checker.link_distances(q, [f64::INFINITY; 2]), every, "{q:?}");
                        let cap = [0.5 * every[0] + 0.01, 0.5 * every[1] + 0.01];
                        let capped = checker.link_distances(q, cap);
                        for k in 0..2 {
                            assert_eq!(capped[k], every[k].min(cap[k]), "{q:?} link {k}");
                        }
                        // with a floor: stops only at a link within it, and says so
                        let floor = 0.5 * (every[0].min(every[1])) + 0.002;
                        let d = checker.link_distances_within(q, [f64::INFINITY; 2], false, floor);
                        let within = every[0] <= floor || every[1] <= floor;
                        assert_eq!(d[0] <= floor || d[1] <= floor, within, "{q:?} floor {floor}");
                        if !within {
                            assert_eq!(d, every, "{q:?}");
                        }
                        let contacts = checker.contacts(q, 0.02);
                        for link in 0..2 {
                            let near = checker
                                .entries
                                .iter()
                                .filter(|e| checker.distance(link, &poses.get(link), &mut None, e) <= 0.02);
                            let part = if link == 0 { Part::Link1 } else { Part::Link2 };
                            assert_eq!(
                                near.count(),
                                contacts.iter().filter(|c| c.part == part).count(),
                                "{q:?} link {link}"
                            );
                        }
                    }
                }
                let tolerance = if shape == BodyShape::Brick { 1e-9 } else { 1e-7 };
                assert!(worst < tolerance, "{shape:?}: worst difference {worst} m");
                assert!(touching > 0, "the grid reaches intersecting poses too");
            }
        }
    }
}
