//! A planned (or given) path and the checks every path passes before anyone sees it: each
//! waypoint inside the limits, collision-free by the exact checker and in a free grid cell, each
//! segment accepted by `cspace`'s supercover check ([`CSpace::segment_free`]). With a certified
//! C-space that makes every point of every segment collision-free.

use serde::Serialize;
use twolink_cspace::{CSpace, CollisionMode, Contact};
use twolink_kin::{Arm, JointMetric, JointPos, interpolate};

use crate::nopath::{End, NoPath};
use crate::spec::Cost;

/// Configurations closer than this (by the search's joint metric) are the same one, radians: a
/// query whose start and goal coincide is answered by the one-waypoint path, and a start or goal
/// this close to a roadmap node is that node.
pub(crate) const COINCIDE_RAD: f64 = 1e-9;

/// What produced a path.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Source {
    /// A* on the roadmap.
    Astar,
    /// The thesis' random walk on the roadmap.
    RandomWalk,
    /// A* on the C-space grid.
    Grid,
    /// Given by hand (`waypoints_rad`) and checked.
    Given,
    /// The cold single-query planner (RRT-Connect in the exact free space, `direct.rs`).
    Direct,
}

/// A collision-free path: waypoints from the start to the goal joined by straight joint-space
/// segments, each accepted by the C-space's segment check.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PathPlan {
    /// Start first, goal last (a single waypoint when start and goal coincide).
    pub waypoints: Vec<JointPos>,
    /// The path before shortcutting (equal to `waypoints` without it); for a grid path, the
    /// cell-by-cell path with straight runs merged.
    pub raw: Vec<JointPos>,
    /// Joint-space length of `waypoints` with unit weights, radians.
    pub joint_length_rad: f64,
    /// Length of the tip's path along `waypoints`, metres.
    pub tip_length_m: f64,
    /// What produced it.
    pub source: Source,
}

impl PathPlan {
    /// Number of straight segments.
    pub fn segments(&self) -> usize {
        self.waypoints.len().saturating_sub(1)
    }

    /// The length by `cost`: `joint_length_rad` or `tip_length_m`.
    pub fn length(&self, cost: Cost) -> f64 {
        match cost {
            Cost::Joint => self.joint_length_rad,
            Cost::Tip => self.tip_length_m,
        }
    }

    /// Checks a path given by hand (start first, goal last) and measures it: the same checks
    /// and reasons as a planned path (which waypoint or segment, which link hits which
    /// obstacle).
    ///
    /// # Errors
    /// The first problem found: [`NoPath::Empty`], [`NoPath::BeyondLimits`],
    /// [`NoPath::InCollision`], [`NoPath::BlockedCell`] for a waypoint, or
    /// [`NoPath::SegmentBlocked`].
    ///
    /// # Examples
    /// ```
    /// use twolink_cspace::{CSpace, CSpaceParams, ObstacleSpec, Obstacles};
    /// use twolink_kin::{Arm, JointPos};
    /// use twolink_prm::{NoPath, PathPlan, Source};
    ///
    /// let arm = Arm::sim();
    /// let specs = [ObstacleSpec::JointBox { name: None, min_rad: [-0.5, -0.5], max_rad: [0.5, 0.5] }];
    /// let obstacles = Obstacles::from_specs(&arm, &specs, ".".as_ref()).unwrap();
    /// let cs = CSpace::build(&arm, &obstacles, &CSpaceParams::default()).unwrap();
    /// let around = vec![JointPos::new(-1.0, 0.0), JointPos::new(0.0, 1.2), JointPos::new(1.0, 0.0)];
    /// let p = PathPlan::check(&cs, around).unwrap();
    /// assert_eq!((p.segments(), p.source), (2, Source::Given));
    /// assert!((p.joint_length_rad - 2.0 * 2.44f64.sqrt()).abs() < 1e-12);
    /// let through = vec![JointPos::new(-1.0, 0.0), JointPos::new(1.0, 0.0)];
    /// let e = PathPlan::check(&cs, through).unwrap_err();
    /// assert!(matches!(e, NoPath::SegmentBlocked { index: 0, .. }));
    /// assert!(e.to_string().contains("the configuration lies in obstacles[0] (joint-box)"), "{e}");
    /// ```
    pub fn check(cspace: &CSpace, waypoints: Vec<JointPos>) -> Result<PathPlan, NoPath> {
        check_path(cspace, &waypoints)?;
        Ok(PathPlan::measured(cspace.checker().arm(), waypoints.clone(), waypoints, Source::Given))
    }

    /// A path with its lengths measured (no checks).
    pub(crate) fn measured(
        arm: &Arm,
        waypoints: Vec<JointPos>,
        raw: Vec<JointPos>,
        source: Source,
    ) -> PathPlan {
        PathPlan {
            joint_length_rad: JointMetric::default().path_length(&waypoints),
            tip_length_m: arm.tip_path_length(&waypoints),
            waypoints,
            raw,
            source,
        }
    }
}

/// What collides at `q` by the exact geometry of the whole links (`cspace.explain`), in the
/// `full-link` mode; in the `tip` and `tip-ik` modes the links are not collision bodies, so only
/// the grid speaks and this is empty.
fn contacts(cspace: &CSpace, q: JointPos) -> Vec<Contact> {
    if cspace.params().collision == CollisionMode::FullLink { cspace.explain(q) } else { Vec::new() }
}

/// The nearest link–obstacle pair at `q` (`full-link` mode only, as [`contacts`]).
fn nearest(cspace: &CSpace, q: JointPos) -> Option<Box<Contact>> {
    if cspace.params().collision == CollisionMode::FullLink {
        cspace.checker().nearest(q).map(Box::new)
    } else {
        None
    }
}

/// Checks one configuration: finite and inside the limits, collision-free by the exact checker
/// (with the C-space's margin; `full-link` mode), and in a free grid cell.
pub(crate) fn check_config(cspace: &CSpace, end: End, q: JointPos) -> Result<(), NoPath> {
    let lim = cspace.limits();
    for joint in 0..2 {
        let [lo, hi] = lim.joint(joint);
        let v = q[joint];
        if !(v >= lo && v <= hi) {
            return Err(NoPath::BeyondLimits { end, q, joint, lo, hi });
        }
    }
    let contacts = contacts(cspace, q);
    if !contacts.is_empty() {
        return Err(NoPath::InCollision { end, q, contacts });
    }
    if !cspace.is_free(q) {
        return Err(NoPath::BlockedCell { end, q, nearest: nearest(cspace, q) });
    }
    Ok(())
}

/// Checks every waypoint and every segment of a path.
pub(crate) fn check_path(cspace: &CSpace, waypoints: &[JointPos]) -> Result<(), NoPath> {
    let n = waypoints.len();
    if n == 0 {
        return Err(NoPath::Empty);
    }
    for (k, &q) in waypoints.iter().enumerate() {
        let end = match k {
            0 => End::Start,
            k if k == n - 1 => End::Goal,
            k => End::Waypoint(k),
        };
        check_config(cspace, end, q)?;
    }
    check_segments(cspace, waypoints)
}

/// Checks every segment of a path whose waypoints are free.
pub(crate) fn check_segments(cspace: &CSpace, waypoints: &[JointPos]) -> Result<(), NoPath> {
    for (index, w) in waypoints.windows(2).enumerate() {
        if !cspace.segment_free(w[0], w[1]) {
            return Err(blocked_segment(cspace, index, w[0], w[1]));
        }
    }
    Ok(())
}

/// Finds where a segment the grid rejects is blocked and what is there: the first sample (steps
/// of at most Δ/8) that collides by the exact geometry, else the first in a blocked cell.
fn blocked_segment(cspace: &CSpace, index: usize, from: JointPos, to: JointPos) -> NoPath {
    let d = to - from;
    let span = d.q1.abs().max(d.q2.abs());
    let steps = ((span / (cspace.resolution_rad() / 8.0)).ceil() as usize).max(1);
    let samples = || (0..=steps).map(|s| interpolate(from, to, s as f64 / steps as f64));
    if let Some((at, contacts)) = samples().map(|q| (q, contacts(cspace, q))).find(|(_, c)| !c.is_empty()) {
        return NoPath::SegmentBlocked { index, from, to, at, contacts, nearest: None };
    }
    // only within the grid's safety bound, or only a corner of a blocked cell is touched
    let at = samples().find(|&q| !cspace.is_free(q)).unwrap_or_else(|| interpolate(from, to, 0.5));
    NoPath::SegmentBlocked { index, from, to, at, contacts: Vec::new(), nearest: nearest(cspace, at) }
}

/// The cost of one straight segment.
pub(crate) fn segment_cost(cost: Cost, metric: &JointMetric, arm: &Arm, a: JointPos, b: JointPos) -> f64 {
    match cost {
        Cost::Joint => metric.distance(a, b),
        Cost::Tip => arm.tip_segment_length(a, b),
    }
}

/// The cost of a polyline.
pub(crate) fn path_cost(cost: Cost, metric: &JointMetric, arm: &Arm, path: &[JointPos]) -> f64 {
    path.windows(2).map(|w| segment_cost(cost, metric, arm, w[0], w[1])).sum()
}
