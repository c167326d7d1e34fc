//! How a trajectory's time is shared among the segments of a path (scene `[trajectory] timing`),
//! and the velocity/acceleration limits the `limits` policy and the sample check use.
//!
//! With `n` segments and total duration `D`:
//! - [`Timing::Thesis`]: every segment gets `D/(n + 1)`; the motion ends at `n·D/(n + 1)` and the
//!   rest of `D` holds the goal (what the thesis' appendix 8.5 numbers show: 3 segments of 2.5 s in
//!   10 s, SPEC §3).
//! - [`Timing::Equal`]: every segment gets `D/n`.
//! - [`Timing::Distance`]: segment `i` gets `D·dᵢ/Σd`, `dᵢ` its joint-space length
//!   ([`twolink_kin::JointMetric`], unit weights); all equal if the path has zero length.
//! - [`Timing::Limits`]: each segment gets the shortest time that keeps both joints within the
//!   [`MotionLimits`] (the joints of a segment share its time, so the slower joint sets it). For
//!   a rest-to-rest quintic `T = maxⱼ max(15|Δqⱼ|/(8vⱼ), sqrt((10/√3)|Δqⱼ|/aⱼ))`. `D` is not used:
//!   the trajectory lasts `ΣT`.
//! - [`Timing::Smooth`]: one jerk-limited motion through all waypoints, at rest only at the start
//!   and the goal (`smooth.rs`); it needs `max_velocity_rad_s`, `max_acceleration_rad_s2` and
//!   `max_jerk_rad_s3`, and lasts as long as its motion.

use serde::{Deserialize, Serialize};
use twolink_kin::{JointMetric, JointPos};

use crate::Profile;
use crate::quintic;

/// The timing policy (scene `[trajectory] timing`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Timing {
    /// `D/(n + 1)` per segment, the goal held for the remaining `D/(n + 1)` (the thesis).
    #[default]
    Thesis,
    /// `D/n` per segment.
    Equal,
    /// Proportional to each segment's joint-space length.
    Distance,
    /// The shortest times within the velocity and acceleration limits.
    Limits,
    /// One motion through all the waypoints without stopping, continuous velocity and
    /// acceleration, bounded jerk, (near) minimum time within the limits.
    Smooth,
}

/// Per-joint velocity and acceleration magnitude limits. `f64::INFINITY` means "no limit".
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotionLimits {
    /// `|q̇ⱼ| ≤ max_velocity_rad_s[j]`, rad/s.
    pub max_velocity_rad_s: [f64; 2],
    /// `|q̈ⱼ| ≤ max_acceleration_rad_s2[j]`, rad/s².
    pub max_acceleration_rad_s2: [f64; 2],
}

impl Default for MotionLimits {
    /// No limits.
    fn default() -> Self {
        Self::NONE
    }
}

impl MotionLimits {
    /// No velocity or acceleration limit.
    pub const NONE: Self =
        Self { max_velocity_rad_s: [f64::INFINITY; 2], max_acceleration_rad_s2: [f64::INFINITY; 2] };

    /// True when at least one of the four limits is finite.
    pub fn is_limited(&self) -> bool {
        self.max_velocity_rad_s.iter().chain(&self.max_acceleration_rad_s2).any(|v| v.is_finite())
    }
}

impl Timing {
    /// The duration of each of the `waypoints.len() − 1` segments, seconds, in path order.
    ///
    /// `duration_s` is the total `D` (unused by [`Timing::Limits`]). For [`Timing::Limits`] with
    /// [`Profile::Linear`] only the velocity limits can be met (the linear profile's velocity
    /// steps at the ends); [`crate::TrajectorySpec::validate`] rejects that combination. A segment
    /// that does not move gets 0 under `Distance` and `Limits`. [`Timing::Smooth`] does not split
    /// its time by segments (its blends span the waypoints, and it needs the jerk limit): here it
    /// gets the `Limits` durations; [`crate::Trajectory::segment_durations_s`] has its own.
    ///
    /// ```
    /// use twolink_ctrl::{MotionLimits, Profile, Timing};
    /// use twolink_kin::JointPos;
    /// let path = [JointPos::new(0.0, 0.0), JointPos::new(1.0, 0.0), JointPos::new(1.0, 3.0)];
    /// assert_eq!(Timing::Thesis.segment_durations_s(&path, 9.0, Profile::Quintic, &MotionLimits::NONE), [3.0, 3.0]);
    /// assert_eq!(Timing::Distance.segment_durations_s(&path, 8.0, Profile::Quintic, &MotionLimits::NONE), [2.0, 6.0]);
    /// ```
    pub fn segment_durations_s(
        self,
        waypoints: &[JointPos],
        duration_s: f64,
        profile: Profile,
        limits: &MotionLimits,
    ) -> Vec<f64> {
        let n = waypoints.len().saturating_sub(1);
        let segments = waypoints.windows(2);
        match self {
            Timing::Thesis => vec![duration_s / (n as f64 + 1.0); n],
            Timing::Equal => vec![duration_s / n as f64; n],
            Timing::Distance => {
                let metric = JointMetric::default();
                let d: Vec<f64> = segments.map(|w| metric.distance(w[0], w[1])).collect();
                let total: f64 = d.iter().sum();
                if total > 0.0 {
                    d.iter().map(|di| duration_s * di / total).collect()
                } else {
                    vec![duration_s / n as f64; n]
                }
            }
            Timing::Limits | Timing::Smooth => segments
                .map(|w| {
                    let dq = w[1] - w[0];
                    (0..2)
                        .map(|j| {
                            let (v, a) = (limits.max_velocity_rad_s[j], limits.max_acceleration_rad_s2[j]);
                            match profile {
                                Profile::Quintic => quintic::min_duration_s(dq[j], v, a),
                                Profile::Linear => dq[j].abs() / v,
                            }
                        })
                        .fold(0.0, f64::max)
                })
                .collect(),
        }
    }
}
