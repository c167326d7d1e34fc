//! A planned (or given) path and the checks every path passes before anyone sees it: each
//! waypoint inside the limits and collision-free by the exact geometry (its grid cell does not
//! matter), each segment free to the standard of `cspace`'s exact continuous check (every point
//! keeps more than the margin + ε/2 from every obstacle, in both `certified` modes): proven by
//! [`CSpace::segment_free_exact`], or on a certified grid by the free cells of the segment's
//! supercover ([`CSpace::segment_free`]; a certified free cell keeps more than the margin + ε,
//! [`CERTIFIED_SLACK_M`](twolink_cspace::CERTIFIED_SLACK_M)). The planner's own segment test
//! ([`segment_ok`]) asks the certified grid first and the exact check where the grid cannot
//! prove it.

use serde::{Deserialize, Serialize};
use twolink_cspace::{CSpace, CollisionMode, Contact, SegmentContact};
use twolink_kin::{Arm, JointMetric, JointPos, Point2};

use crate::nopath::{End, NoPath};
use crate::spec::Cost;

/// Configurations closer than this (by the search's joint metric) are the same one, radians: a
/// query whose start and goal coincide is answered by the one-waypoint path, and a start or goal
/// this close to a roadmap node is that node.
pub(crate) const COINCIDE_RAD: f64 = 1e-9;

/// What produced a path.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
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

/// The planner's segment test: collision-free at every configuration, with the margin. The
/// certified grid's supercover check answers first when it proves it (a few word reads);
/// otherwise the exact continuous check of `cspace` ([`CSpace::segment_free_exact`]) decides,
/// so a segment into the band the certified grid blocks, or any segment of a centre-tested
/// grid, is judged by the exact geometry.
#[inline]
pub(crate) fn segment_ok(cspace: &CSpace, a: JointPos, b: JointPos) -> bool {
    segment_proof(cspace, a, b).is_some()
}

/// What proved a segment free in [`segment_ok`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Proof {
    /// The certified grid's supercover check.
    Grid,
    /// The exact continuous check ([`CSpace::segment_free_exact`]).
    Exact,
}

/// [`segment_ok`], saying which check proved the segment free (`None`: not free).
#[inline]
pub(crate) fn segment_proof(cspace: &CSpace, a: JointPos, b: JointPos) -> Option<Proof> {
    if cspace.grid_certifies() && cspace.segment_free(a, b) {
        Some(Proof::Grid)
    } else if cspace.segment_free_exact(a, b) {
        Some(Proof::Exact)
    } else {
        None
    }
}

/// The nearest part–obstacle pair at `q` (`full-link` mode only).
fn nearest(cspace: &CSpace, q: JointPos) -> Option<Box<Contact>> {
    if cspace.params().collision == CollisionMode::FullLink {
        cspace.checker().nearest(q).map(Box::new)
    } else {
        None
    }
}

/// Checks one configuration exactly: finite and inside the limits, and collision-free by the
/// exact geometry of the C-space's collision bodies (both links, or the tip) with its margin,
/// and in no joint box. Its grid cell does not matter: a configuration 0.5 mm from an obstacle
/// is a valid start, goal or waypoint.
pub(crate) fn check_config(cspace: &CSpace, end: End, q: JointPos) -> Result<(), NoPath> {
    let lim = cspace.limits();
    for joint in 0..2 {
        let [lo, hi] = lim.joint(joint);
        let v = q[joint];
        if !(v >= lo && v <= hi) {
            return Err(NoPath::BeyondLimits { end, q, joint, lo, hi });
        }
    }
    let contacts = cspace.contacts_exact(q);
    if !contacts.is_empty() {
        return Err(NoPath::InCollision { end, q, contacts });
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

/// Checks every segment of a path whose waypoints are free, to the exact check's standard of
/// free (every configuration keeps more than `margin + ε/2`): on a certified grid by its free
/// cells when the segment's supercover is all free ([`CSpace::segment_free`]; a certified free
/// cell keeps more than `margin + ε`), else by the exact continuous check
/// ([`CSpace::segment_free_exact`]), whatever the cells say. What the planner returns is
/// collision-free everywhere in both `certified` modes.
pub(crate) fn check_segments(cspace: &CSpace, waypoints: &[JointPos]) -> Result<(), NoPath> {
    check_segments_but(cspace, waypoints, &Proven::default())
}

/// Segments identified by their ends' bits ([`segment_key`]), each proven free by
/// [`CSpace::segment_free_exact`] in this query (Fx: SipHash cost a tenth of the warm query).
pub(crate) type Proven = rustc_hash::FxHashSet<[u64; 4]>;

/// The key of the segment `a → b` in [`Proven`]: the bits of its ends, in order.
pub(crate) fn segment_key(a: JointPos, b: JointPos) -> [u64; 4] {
    [a.q1, a.q2, b.q1, b.q2].map(f64::to_bits)
}

/// [`check_segments`], without running the exact check again on the segments in `proven` (the
/// same check proved them free earlier in the query, on the same ends).
pub(crate) fn check_segments_but(
    cspace: &CSpace,
    waypoints: &[JointPos],
    proven: &Proven,
) -> Result<(), NoPath> {
    for (index, w) in waypoints.windows(2).enumerate() {
        if proven.contains(&segment_key(w[0], w[1])) {
            continue;
        }
        // on a certified grid every segment of a planned path was proven free on its way here
        // (by the grid's free cells, by the exact check, or as part of a longer segment a corner
        // cut shortened), so a refusal is all but impossible. A segment whose supercover is all
        // free cells is free to the exact check's standard (a certified free cell keeps more
        // than `margin + ε`, `CERTIFIED_SLACK_M`): one walk over the grid's words proves it. The
        // rest get the yes/no form of the exact check (each of its samples covers both of its
        // sides), and only a refusal (a hand-given segment through an obstacle, found after a
        // few evaluations) pays for the advancing form as well, which says where the segment
        // stops. A centre-tested grid's paths do fail here (its repairs rely on it), so they go
        // to the advancing form at once
        if cspace.grid_certifies()
            && (cspace.segment_free(w[0], w[1]) || cspace.segment_free_exact(w[0], w[1]))
        {
            continue;
        }
        if let Some(stop) = cspace.segment_contact_exact(w[0], w[1]) {
            return Err(blocked_segment(cspace, index, w[0], w[1], stop));
        }
    }
    Ok(())
}

/// The reason for a segment the exact check stops on: where and what.
fn blocked_segment(
    cspace: &CSpace,
    index: usize,
    from: JointPos,
    to: JointPos,
    stop: SegmentContact,
) -> NoPath {
    let nearest = if stop.contacts.is_empty() { nearest(cspace, stop.at) } else { None };
    NoPath::SegmentBlocked { index, from, to, at: stop.at, contacts: stop.contacts, nearest }
}

/// The cost of one straight segment.
pub(crate) fn segment_cost(cost: Cost, metric: &JointMetric, arm: &Arm, a: JointPos, b: JointPos) -> f64 {
    match cost {
        Cost::Joint => metric.distance(a, b),
        Cost::Tip => arm.tip_segment_length(a, b),
    }
}

/// A segment cost as the shortcutting needs it: the cost, and the cheaper question "costs at
/// most `limit`?" (for the tip length, [`Arm::tip_segment_length_bounds`] answer it without the
/// quadrature unless `limit` lies between them).
#[derive(Clone, Copy)]
pub(crate) struct SegmentCost<'a> {
    pub(crate) cost: Cost,
    pub(crate) metric: &'a JointMetric,
    pub(crate) arm: &'a Arm,
}

impl SegmentCost<'_> {
    /// [`segment_cost`].
    #[inline]
    pub(crate) fn of(&self, a: JointPos, b: JointPos) -> f64 {
        segment_cost(self.cost, self.metric, self.arm, a, b)
    }

    /// `self.of(a, b) <= limit`, the same answer (the quadrature never exceeds the upper bound;
    /// the chord rejects only a `limit` below the true length by more than the quadrature error).
    #[inline]
    pub(crate) fn at_most(&self, a: JointPos, b: JointPos, limit: f64) -> bool {
        if self.cost == Cost::Tip {
            let (lower, upper) = self.arm.tip_segment_length_bounds(a, b);
            if upper <= limit {
                return true;
            }
            if lower > limit * (1.0 + 1e-9) {
                return false;
            }
        }
        self.of(a, b) <= limit
    }
}

/// The heuristic of the searches: a lower bound of the cost from a configuration to the goal
/// that never overestimates it (so A* stays optimal), the one home of the rule: the metric
/// distance for the `joint` cost, the straight-line distance between the two tips for `tip`
/// (the tip path can be no shorter). The roadmap's A* and random walk use it; the grid planner
/// sharpens the `joint` case with its octile distance.
#[derive(Clone, Copy)]
pub(crate) struct CostToGo<'a> {
    cost: Cost,
    metric: JointMetric,
    arm: &'a Arm,
    goal: JointPos,
    goal_tip: Point2,
}

impl<'a> CostToGo<'a> {
    /// The bound to `goal` by `cost`.
    pub(crate) fn new(cost: Cost, metric: &JointMetric, arm: &'a Arm, goal: JointPos) -> Self {
        CostToGo { cost, metric: *metric, arm, goal, goal_tip: arm.tip(goal) }
    }

    /// The bound from `q`.
    #[inline]
    pub(crate) fn at(&self, q: JointPos) -> f64 {
        match self.cost {
            Cost::Joint => self.metric.distance(q, self.goal),
            Cost::Tip => (self.arm.tip(q) - self.goal_tip).norm(),
        }
    }
}

/// The cost of a polyline.
pub(crate) fn path_cost(cost: Cost, metric: &JointMetric, arm: &Arm, path: &[JointPos]) -> f64 {
    path.windows(2).map(|w| segment_cost(cost, metric, arm, w[0], w[1])).sum()
}
