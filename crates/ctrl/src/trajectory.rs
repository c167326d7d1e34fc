//! A timed joint reference through the waypoints of a path: one point-to-point profile per
//! straight C-space segment, each segment starting and ending at rest, timed by a [`Timing`]
//! policy (SPEC §3).
//!
//! Time runs from 0 (the start pose) to [`Trajectory::duration_s`]. Segment `i` covers
//! `[startᵢ, endᵢ)`; before 0 the reference is the start pose at rest, from the end of the last
//! segment on it is the goal at rest (the thesis' padding of its `finalQ` tables).

use twolink_kin::{JointPos, Vector2};

use crate::error::{Error, Result};
use crate::smooth::{Smooth, SmoothShape};
use crate::spec::MAX_SAMPLES;
use crate::{MotionLimits, Profile, Table, Timing, TrajectorySpec};
use twolink_kin::param::ParamError;

/// The reference at one instant: angles, velocities and accelerations of both joints.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Time, seconds from the start of the trajectory.
    pub t_s: f64,
    /// Joint angles, radians.
    pub q: JointPos,
    /// Joint velocities `[q̇1, q̇2]`, rad/s.
    pub qd: Vector2,
    /// Joint accelerations `[q̈1, q̈2]`, rad/s².
    pub qdd: Vector2,
}

impl Sample {
    /// `q` at rest at time `t_s`.
    pub fn at_rest(t_s: f64, q: JointPos) -> Self {
        Self { t_s, q, qd: Vector2::zeros(), qdd: Vector2::zeros() }
    }
}

/// One straight C-space segment of a trajectory.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    /// When the segment starts, seconds.
    pub start_s: f64,
    /// When it ends (the next one starts), seconds.
    pub end_s: f64,
    /// The waypoint it leaves.
    pub from: JointPos,
    /// The waypoint it reaches.
    pub to: JointPos,
}

impl Segment {
    /// `end_s − start_s`, seconds (0 for a segment that does not move under `distance` or
    /// `limits` timing).
    pub fn duration_s(&self) -> f64 {
        self.end_s - self.start_s
    }

    /// True when either profile over this segment has finite velocities and accelerations: the
    /// segment does not move, or it moves by a finite amount in a time `T > 0` with `|Δq|/T` and
    /// `|Δq|/T²` (times the quintic's factors 30 and 60) finite.
    fn representable(&self) -> bool {
        let t = self.duration_s();
        let d = self.to - self.from;
        let fine = |dq: f64| {
            let a = dq.abs();
            a == 0.0 || (t > 0.0 && (30.0 * a / t).is_finite() && (60.0 * a / (t * t)).is_finite())
        };
        fine(d.q1) && fine(d.q2)
    }
}

/// A timed joint reference. Build with [`Trajectory::new`]; then every query is infallible.
///
/// ```
/// use twolink_ctrl::{Trajectory, TrajectorySpec};
/// use twolink_kin::JointPos;
/// let path = [JointPos::new(0.0, 0.0), JointPos::new(1.0, -1.0)];
/// let traj = Trajectory::new(&path, &TrajectorySpec::default()).unwrap();
/// // thesis timing: 1 segment gets 10 s / 2, the goal is held for the other 5 s
/// assert_eq!(traj.segment_durations_s(), [5.0]);
/// assert_eq!(traj.duration_s(), 10.0);
/// let mid = traj.sample(2.5);
/// assert_eq!(mid.q, JointPos::new(0.5, -0.5));
/// assert_eq!(traj.sample(7.0).q, path[1]);
/// assert_eq!(traj.table().len(), 10_001); // t = 0, 0.001, …, 10 s
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    profile: Profile,
    timing: Timing,
    rate_hz: f64,
    duration_s: f64,
    limits: MotionLimits,
    waypoints: Vec<JointPos>,
    segments: Vec<Segment>,
    /// The motion of `timing = "smooth"` (which then owns [`Trajectory::sample`]).
    smooth: Option<Smooth>,
}

impl Trajectory {
    /// Times the path `waypoints` (start first, goal last) as `spec` says.
    ///
    /// Waypoints are not checked against joint limits here (this crate does not know the arm);
    /// [`Table::check`] does that for every sample.
    ///
    /// # Errors
    /// As [`TrajectorySpec::validate`]; [`Error::TooFewWaypoints`] for fewer than 2 waypoints;
    /// [`Error::NonFiniteWaypoint`]; [`ParamError::Invalid`] (field `trajectory.rate_hz`) when a
    /// `limits` trajectory would need more than 10⁷ samples, or (field `trajectory.duration_s`)
    /// when a segment that moves gets so little time, or moves so far, that its velocity or
    /// acceleration is not a finite number (a `duration_s` of 1e-300 s, waypoints 1e308 rad apart).
    pub fn new(waypoints: &[JointPos], spec: &TrajectorySpec) -> Result<Self> {
        Self::smooth(waypoints, spec, &SmoothShape::default())
    }

    /// As [`Trajectory::new`]; under `timing = "smooth"` with each interior corner blended as
    /// `shape` says (the `plan` pipeline tightens the corners whose blend would meet an
    /// obstacle). Other timings ignore `shape`.
    ///
    /// ```
    /// use twolink_ctrl::{SmoothShape, Timing, Trajectory, TrajectorySpec};
    /// use twolink_kin::JointPos;
    /// let spec = TrajectorySpec {
    ///     timing: Timing::Smooth,
    ///     max_velocity_rad_s: Some([1.0, 1.0]),
    ///     max_acceleration_rad_s2: Some([2.0, 2.0]),
    ///     max_jerk_rad_s3: Some([10.0, 10.0]),
    ///     ..TrajectorySpec::default()
    /// };
    /// let path = [JointPos::new(0.0, 0.0), JointPos::new(1.0, 0.0), JointPos::new(1.0, 1.0)];
    /// let fast = Trajectory::new(&path, &spec).unwrap();
    /// let tight = Trajectory::smooth(&path, &spec, &SmoothShape { corner_scale: vec![0.5] }).unwrap();
    /// assert!(fast.duration_s() < tight.duration_s());
    /// // at rest only at the ends: moving at the corner's passing time
    /// let t = fast.segments()[0].end_s;
    /// assert!(fast.sample(t).qd.norm() > 0.1);
    /// assert_eq!(fast.sample(fast.duration_s()).q, path[2]);
    /// ```
    ///
    /// # Errors
    /// As [`Trajectory::new`].
    pub fn smooth(waypoints: &[JointPos], spec: &TrajectorySpec, shape: &SmoothShape) -> Result<Self> {
        spec.validate()?;
        if waypoints.len() < 2 {
            return Err(Error::TooFewWaypoints { count: waypoints.len() });
        }
        if let Some((index, q)) = waypoints.iter().enumerate().find(|(_, q)| !q.is_finite()) {
            return Err(Error::NonFiniteWaypoint { index, q1: q.q1, q2: q.q2 });
        }
        let limits = spec.motion_limits();
        let smooth = (spec.timing == Timing::Smooth)
            .then(|| Smooth::new(waypoints, &limits, spec.jerk_limits(), shape));
        let durations = match &smooth {
            Some(s) => s.passing_times_s().windows(2).map(|w| w[1] - w[0]).collect(),
            None => spec.timing.segment_durations_s(waypoints, spec.duration_s, spec.profile, &limits),
        };
        let mut bounds = Vec::with_capacity(durations.len() + 1);
        bounds.push(0.0);
        for (i, t) in durations.iter().enumerate() {
            bounds.push(bounds[i] + t);
        }
        let n = durations.len();
        if matches!(spec.timing, Timing::Equal | Timing::Distance) {
            // the motion ends exactly at duration_s, not an ulp off; the sums before it may
            // round past it (a last segment that does not move would get −1.8e-15 s)
            for b in &mut bounds {
                *b = b.min(spec.duration_s);
            }
            bounds[n] = spec.duration_s;
        }
        let segments: Vec<Segment> = waypoints
            .windows(2)
            .zip(bounds.windows(2))
            .map(|(w, b)| Segment { start_s: b[0], end_s: b[1], from: w[0], to: w[1] })
            .collect();
        if let Some((index, seg)) = segments.iter().enumerate().find(|(_, s)| !s.representable()) {
            return Err(Error::from(ParamError::Invalid {
                field: "trajectory.duration_s".into(),
                problem: format!(
                    "segment {index} from {} to {} would last {} s: too short (or too long a move) for \
                     its velocity and acceleration to be finite numbers",
                    seg.from,
                    seg.to,
                    seg.duration_s()
                ),
            }));
        }
        if let Some(s) = &smooth {
            // the passing times sum to the motion's end, not an ulp off
            bounds[n] = s.duration_s();
        }
        let duration_s = match spec.timing {
            Timing::Limits | Timing::Smooth => bounds[n],
            _ => spec.duration_s,
        };
        if duration_s * spec.rate_hz > MAX_SAMPLES {
            return Err(Error::from(ParamError::Invalid {
                field: "trajectory.rate_hz".into(),
                problem: format!(
                    "the limits give a {duration_s} s trajectory, more than {MAX_SAMPLES:e} samples at {} Hz",
                    spec.rate_hz
                ),
            }));
        }
        Ok(Self {
            profile: spec.profile,
            timing: spec.timing,
            rate_hz: spec.rate_hz,
            duration_s,
            limits,
            waypoints: waypoints.to_vec(),
            segments,
            smooth,
        })
    }

    /// The reference at time `t_s` (any value): the start at rest before 0 (and for NaN), the goal
    /// at rest from [`Trajectory::motion_end_s`] on.
    #[inline]
    pub fn sample(&self, t_s: f64) -> Sample {
        if let Some(s) = &self.smooth {
            return s.sample(t_s);
        }
        let Some(seg) = self.segment_at(t_s) else {
            return if t_s >= self.motion_end_s() {
                Sample::at_rest(t_s, self.goal())
            } else {
                Sample::at_rest(t_s, self.start())
            };
        };
        let (t, dur) = (t_s - seg.start_s, seg.duration_s());
        let j1 = self.profile.eval(seg.from.q1, seg.to.q1, dur, t);
        let j2 = self.profile.eval(seg.from.q2, seg.to.q2, dur, t);
        Sample {
            t_s,
            q: JointPos::new(j1.q, j2.q),
            qd: Vector2::new(j1.qd, j2.qd),
            qdd: Vector2::new(j1.qdd, j2.qdd),
        }
    }

    /// The segment covering `t_s` (`start ≤ t < end`), if any.
    fn segment_at(&self, t_s: f64) -> Option<&Segment> {
        if !(t_s >= 0.0 && t_s < self.motion_end_s()) {
            return None;
        }
        let count = self.segments.partition_point(|s| s.start_s <= t_s);
        // count ≥ 1 because the first segment starts at 0 ≤ t; the segment found ends after t
        // because t is before the motion's end.
        self.segments.get(count.saturating_sub(1))
    }

    /// The sampled table at [`Trajectory::rate_hz`]: rows `t_k = k / rate_hz` for
    /// `k = 0, 1, …, ⌈duration_s · rate_hz⌉` ([`Trajectory::sample_count`] rows; the last one at
    /// `duration_s` when the count rounded `duration_s · rate_hz` down by less than 1e-9).
    ///
    /// The first row is `t = 0` (the start pose), as in the thesis' `finalQ` tables, whose row
    /// `t = 0.001 s` holds the appendix 8.5 check values. The thesis' tables stop at
    /// `sumTime − 1/dec` (10 000 rows); ours add the row `t = duration_s` so that the table ends
    /// on the goal at rest under every timing policy (10 001 rows by default).
    ///
    /// Every row is [`Trajectory::sample`] at its time, except the linear profile's
    /// accelerations: its velocity steps at each waypoint, and in a table sampled at `rate_hz`
    /// that step is an acceleration of `Δq̇ · rate_hz` for one sample, so row `k` carries
    /// `q̈_k = (q̇_k − q̇_{k−1}) · rate_hz` (`q̇_{−1} = 0`). That is the torque spike of the thesis'
    /// fig. 3.5; the quintic's rows carry its exact accelerations.
    pub fn table(&self) -> Table {
        let rows = self.sample_count();
        let mut out = Vec::with_capacity(rows);
        let mut prev_qd = Vector2::zeros();
        for k in 0..rows {
            let t = k as f64 / self.rate_hz;
            // the last row is at duration_s at the latest, even when the row count rounded down
            let t = if k + 1 == rows { t.max(self.duration_s) } else { t };
            let mut s = self.sample(t);
            if self.profile == Profile::Linear {
                s.qdd = (s.qd - prev_qd) * self.rate_hz;
                prev_qd = s.qd;
            }
            out.push(s);
        }
        Table::from_rows(self.rate_hz, out)
    }

    /// The number of rows of [`Trajectory::table`]: `⌈duration_s · rate_hz⌉ + 1` (a product within
    /// 1e-9 of an integer counts as that integer), and at least 2 (the start and the goal) unless
    /// the trajectory lasts 0 s (a `limits` trajectory that does not move: one row).
    pub fn sample_count(&self) -> usize {
        let x = self.duration_s * self.rate_hz;
        let r = x.round();
        let last = if (x - r).abs() <= 1e-9 * r.max(1.0) { r } else { x.ceil() };
        let last = if self.duration_s > 0.0 { last.max(1.0) } else { last };
        last as usize + 1
    }

    /// Total duration of the reference, seconds: `duration_s` of the spec, or the sum of the
    /// segment times under `limits` timing.
    pub fn duration_s(&self) -> f64 {
        self.duration_s
    }

    /// When the last segment ends and the goal is reached, seconds (`n·D/(n + 1)` under the
    /// thesis timing).
    pub fn motion_end_s(&self) -> f64 {
        self.segments.last().map_or(0.0, |s| s.end_s)
    }

    /// The duration of each segment, seconds, in path order.
    pub fn segment_durations_s(&self) -> Vec<f64> {
        self.segments.iter().map(Segment::duration_s).collect()
    }

    /// The segments, in path order.
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    /// The waypoints, start first, goal last.
    pub fn waypoints(&self) -> &[JointPos] {
        &self.waypoints
    }

    /// The first waypoint.
    pub fn start(&self) -> JointPos {
        self.waypoints[0]
    }

    /// The last waypoint.
    pub fn goal(&self) -> JointPos {
        self.waypoints[self.waypoints.len() - 1]
    }

    /// The profile of every segment.
    pub fn profile(&self) -> Profile {
        self.profile
    }

    /// The timing policy it was built with.
    pub fn timing(&self) -> Timing {
        self.timing
    }

    /// The sample rate of [`Trajectory::table`], Hz.
    pub fn rate_hz(&self) -> f64 {
        self.rate_hz
    }

    /// The velocity/acceleration limits of the spec (infinite where none was given).
    pub fn motion_limits(&self) -> &MotionLimits {
        &self.limits
    }

    /// The analytic peak `|q̇ⱼ|` of each segment, rad/s: `[[seg0 j1, seg0 j2], …]` (under
    /// `smooth` timing, whose blends span the waypoints, the peak of the whole motion for every
    /// segment).
    pub fn peak_velocities_rad_s(&self) -> Vec<[f64; 2]> {
        match &self.smooth {
            Some(s) => vec![s.peaks().0; self.segments.len()],
            None => self.segment_peaks(Profile::peak_velocity),
        }
    }

    /// The analytic peak `|q̈ⱼ|` inside each segment, rad/s² (0 for the linear profile, see
    /// [`Profile::peak_acceleration`]; under `smooth` timing the peak of the whole motion).
    pub fn peak_accelerations_rad_s2(&self) -> Vec<[f64; 2]> {
        match &self.smooth {
            Some(s) => vec![s.peaks().1; self.segments.len()],
            None => self.segment_peaks(Profile::peak_acceleration),
        }
    }

    /// Under `smooth` timing, per waypoint, the time window `[start, end]` (seconds) in which the
    /// motion blends near it and so leaves the straight segments; empty for other timings.
    pub fn blend_windows_s(&self) -> Vec<[f64; 2]> {
        self.smooth.as_ref().map_or_else(Vec::new, Smooth::blend_windows_s)
    }

    /// `peak(profile, Δq, T)` of each joint in each segment; 0 for a zero-length segment.
    fn segment_peaks(&self, peak: impl Fn(Profile, f64, f64) -> f64) -> Vec<[f64; 2]> {
        self.segments
            .iter()
            .map(|s| {
                let dq = s.to - s.from;
                let t = s.duration_s();
                if t > 0.0 {
                    [peak(self.profile, dq.q1, t), peak(self.profile, dq.q2, t)]
                } else {
                    [0.0, 0.0]
                }
            })
            .collect()
    }
}
