//! The swept reference of `timing = "smooth"` against the obstacles: the blends leave the planned
//! (collision-free) straight segments near each waypoint, so every blend is certified free with
//! a sound check, and a corner whose blend cannot be certified is tightened (its neighbouring
//! segments slowed, which pulls the blend towards the corner) until it is, or the motion stops
//! at that waypoint (the planned corner itself).
//!
//! **The check** (ctrl does not know obstacles and cspace does not know trajectories; both meet
//! here). Over a time interval `[a, b]` of a blend, each joint moves at most
//! `δⱼ = v̄ⱼ·(b − a)/2` from its value at the midpoint `m` (`v̄ⱼ` the trajectory's velocity
//! limit, which the smooth timing never exceeds). A point of link 1 then moves at most `r1·δ1`
//! and a point of link 2 at most `a1·δ1 + r2·(δ1 + δ2)` (`r_k` the link body's reach from its
//! axis, for the brick and the capsule alike; the tip: `a1·δ1 + a2·(δ1 + δ2)`), the bound of
//! cspace's certified cells. The interval is free when cspace's exact clearance at `m` exceeds
//! the scene's margin plus that bound; else it is split in two, down to 1 µs, below which it
//! counts as a contact. Joint-box obstacles are checked directly: the interval's box
//! `q(m) ± δ` must not meet them.

use twolink_cspace::{CSpace, CollisionMode, Geometry, Obstacles};
use twolink_ctrl::{SmoothShape, Timing, Trajectory, TrajectorySpec};
use twolink_kin::{Arm, JointPos};

/// Intervals shorter than this that cannot be certified count as contacts, seconds.
const MIN_INTERVAL_S: f64 = 1e-6;
/// Rounding slack on the clearance test, metres.
const SLACK_M: f64 = 1e-9;
/// A corner tightened this many times stops at its waypoint instead.
const MAX_HALVINGS: u32 = 6;

/// What the check did for one smooth trajectory.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SweepReport {
    /// Per interior waypoint (`corner_scale[k − 1]` for waypoint `k`): the speed factor the
    /// corner ended with (1: untouched, 0: the motion stops there).
    pub corner_scale: Vec<f64>,
    /// Rounds of building and checking.
    pub rounds: usize,
    /// Clearance evaluations made.
    pub evaluations: usize,
}

/// The smooth trajectory of `waypoints` with every blend certified collision-free (other timings:
/// [`Trajectory::new`] as is, and an empty report).
///
/// # Errors
/// As [`Trajectory::new`].
pub fn certified_trajectory(
    waypoints: &[JointPos],
    spec: &TrajectorySpec,
    arm: &Arm,
    cspace: &CSpace,
    obstacles: &Obstacles,
) -> twolink_ctrl::Result<(Trajectory, SweepReport)> {
    if spec.timing != Timing::Smooth || waypoints.len() < 3 {
        return Ok((Trajectory::new(waypoints, spec)?, SweepReport::default()));
    }
    let interior = waypoints.len() - 2;
    let mut shape = SmoothShape { corner_scale: vec![1.0; interior] };
    let mut halvings = vec![0u32; interior];
    let sweep = Sweep::new(arm, cspace, obstacles, spec.motion_limits().max_velocity_rad_s);
    let mut report = SweepReport::default();
    loop {
        let traj = Trajectory::smooth(waypoints, spec, &shape)?;
        report.rounds += 1;
        let windows = traj.blend_windows_s();
        let mut tightened = false;
        for k in 1..=interior {
            let [a, b] = windows[k];
            if b <= a || shape.corner_scale[k - 1] == 0.0 {
                continue;
            }
            if !sweep.free(&traj, a, b, &mut report.evaluations) {
                halvings[k - 1] += 1;
                shape.corner_scale[k - 1] =
                    if halvings[k - 1] > MAX_HALVINGS { 0.0 } else { 0.5 * shape.corner_scale[k - 1] };
                tightened = true;
            }
        }
        if !tightened {
            report.corner_scale = shape.corner_scale;
            return Ok((traj, report));
        }
    }
}

struct Sweep<'a> {
    cspace: &'a CSpace,
    tip_only: bool,
    margin_m: f64,
    /// `(r1, a1, r2)` of the motion bound (for the tip: `(0, a1, a2)`).
    reach: (f64, f64, f64),
    max_velocity_rad_s: [f64; 2],
    boxes: Vec<(JointPos, JointPos)>,
}

impl<'a> Sweep<'a> {
    fn new(arm: &Arm, cspace: &'a CSpace, obstacles: &Obstacles, max_velocity_rad_s: [f64; 2]) -> Self {
        let params = cspace.params();
        let tip_only = params.collision != CollisionMode::FullLink;
        let reach = |k: usize| {
            let b = arm.links()[k].body();
            // covers the brick's corner and the capsule's end cap
            b.x_max_m.max(-b.x_min_m) + b.half_width_m
        };
        let reach = if tip_only { (0.0, arm.a1(), arm.a2()) } else { (reach(0), arm.a1(), reach(1)) };
        let boxes = obstacles
            .iter()
            .filter_map(|o| match o.geometry() {
                Geometry::JointBox { min, max } => Some((*min, *max)),
                _ => None,
            })
            .collect();
        Self { cspace, tip_only, margin_m: params.margin_m, reach, max_velocity_rad_s, boxes }
    }

    /// True when the reference over `[a, b]` is certified free.
    fn free(&self, traj: &Trajectory, a: f64, b: f64, evaluations: &mut usize) -> bool {
        let mut stack = vec![(a, b)];
        while let Some((a, b)) = stack.pop() {
            let m = 0.5 * (a + b);
            let q = traj.sample(m).q;
            let h = 0.5 * (b - a);
            let d = [self.max_velocity_rad_s[0] * h, self.max_velocity_rad_s[1] * h];
            if self.boxes.iter().any(|(lo, hi)| (0..2).all(|j| q[j] + d[j] >= lo[j] && q[j] - d[j] <= hi[j]))
            {
                if b - a < MIN_INTERVAL_S || self.in_box(q) {
                    return false;
                }
                stack.push((a, m));
                stack.push((m, b));
                continue;
            }
            *evaluations += 1;
            let checker = self.cspace.checker();
            let clearance = if self.tip_only { checker.tip_clearance(q) } else { checker.clearance(q) };
            if !clearance.is_finite() {
                continue; // no workspace obstacle
            }
            let (r1, a1, r2) = self.reach;
            let bound = (r1 * d[0]).max(a1 * d[0] + r2 * (d[0] + d[1]));
            if clearance > self.margin_m + bound + SLACK_M {
                continue;
            }
            if clearance <= self.margin_m || b - a < MIN_INTERVAL_S {
                return false;
            }
            stack.push((a, m));
            stack.push((m, b));
        }
        true
    }

    fn in_box(&self, q: JointPos) -> bool {
        self.boxes.iter().any(|(lo, hi)| (0..2).all(|j| q[j] >= lo[j] && q[j] <= hi[j]))
    }
}
