//! `timing = "smooth"`: one jerk-limited motion through all the waypoints of a path, at rest only
//! at the start and the goal.
//!
//! The path's straight segments are followed at constant joint velocity `Vᵢ = cᵢ·Δᵢ` (`Δᵢ` the
//! segment's joint displacement, `cᵢ` its speed in segments per second); near each waypoint `k`
//! the velocity changes from `V_{k−1}` to `V_k` (`V_{−1} = V_n = 0`: the start and the goal) in a
//! **blend** of duration `T_k` centred on the time `t_k` at which the straight-line motion would
//! pass the waypoint:
//!
//! ```text
//! q̇(t) = V_{k−1} + (V_k − V_{k−1})·φ_k(t − t_k + T_k/2),   |t − t_k| ≤ T_k/2
//! ```
//!
//! `φ_k` rises from 0 to 1 with a trapezoidal derivative (an S-curve in velocity: jerk-limited
//! ramps of slope `J`, a plateau `A`), antisymmetric about `T_k/2`, so the motion leaves the line
//! of segment `k−1` and joins the line of segment `k` exactly where they would have been without
//! the blend: outside the blends the reference lies on the straight segments, inside it cuts the
//! corner. Per joint `j`:
//! - velocity is a convex combination of two cruise velocities, each within
//!   `max_velocity_rad_s[j]`;
//! - acceleration is `ΔV_j·φ̇ ≤ |ΔV_j|·A ≤ max_acceleration_rad_s2[j]`;
//! - jerk is `ΔV_j·φ̈ ≤ |ΔV_j|·J ≤ max_jerk_rad_s3[j]`;
//!
//! and velocity and acceleration are continuous everywhere (the blends start and end with zero
//! acceleration). `A` and `J` are the largest the limits allow, and `T_k` is the shortest velocity
//! change with them (`2/√J` when the plateau vanishes, `1/A + A/J` otherwise).
//!
//! **Timing.** Each segment gets the fastest speed `cᵢ` its joints' velocity limits allow, scaled
//! by its corners' [`SmoothShape`] factors; where two blends would overlap inside a segment
//! (`(T_i + T_{i+1})/2 > 1/cᵢ`) the segment's speed is lowered until they fit. For one segment
//! this is the time-optimal jerk-limited rest-to-rest motion along the line (the profile Ruckig
//! computes with phase synchronisation); with several it does not stop at the waypoints.
//!
//! **Corners.** The deviation from the corner grows with the speed change (about `|ΔV|·T/8`); a
//! factor below 1 in [`SmoothShape::corner_scale`] lowers the speed of both segments at that
//! corner (so the blend hugs the corner more tightly), and 0 stops the motion there (two blends
//! through zero velocity: the path's corner exactly). The `plan` pipeline checks the swept
//! reference against the obstacles and tightens the corners where the blend would cut into one.

use twolink_kin::{JointPos, Vector2};

use crate::Sample;
use crate::timing::MotionLimits;

/// How tightly each interior corner is blended: `corner_scale[k − 1]` for waypoint `k`
/// (`1 ≤ k ≤ n − 1`), in `[0, 1]`: 1 the fastest blend, smaller factors slow both neighbouring
/// segments to that fraction of their top speed, 0 stops at the waypoint. Missing entries are 1.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SmoothShape {
    /// Speed factor per interior waypoint.
    pub corner_scale: Vec<f64>,
}

/// One velocity blend: the S-curve `φ` over `[0, duration]`.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
struct Blend {
    /// Centre time `t_k`, seconds.
    center_s: f64,
    /// Duration `T_k`, seconds (0: no velocity change).
    duration_s: f64,
    /// Jerk ramp time of `φ`, seconds.
    ramp_s: f64,
    /// Peak of `φ̇`, 1/s.
    peak: f64,
    /// Slope of the ramps of `φ̇`, 1/s².
    jerk: f64,
    /// Velocity before and after.
    v_in: Vector2,
    v_out: Vector2,
    /// The waypoint it blends around.
    at: JointPos,
}

impl Blend {
    /// `(φ, φ̇, φ̈)` and `ψ = ∫φ` at `τ ∈ [0, T]`.
    #[inline]
    fn shape(&self, tau: f64) -> (f64, f64, f64, f64) {
        let (t, tj, a, j) = (self.duration_s, self.ramp_s, self.peak, self.jerk);
        let half = 0.5 * t;
        if tau > half {
            // antisymmetry: φ(τ) = 1 − φ(T − τ), ψ(τ) = τ − T/2 + ψ(T − τ)
            let (p, pd, pdd, s) = self.shape(t - tau);
            return (1.0 - p, pd, -pdd, tau - half + s);
        }
        if tau < tj {
            (0.5 * j * tau * tau, j * tau, j, j * tau * tau * tau / 6.0)
        } else {
            let u = tau - tj;
            let p0 = 0.5 * j * tj * tj;
            (p0 + a * u, a, 0.0, j * tj * tj * tj / 6.0 + p0 * u + 0.5 * a * u * u)
        }
    }

    fn start_s(&self) -> f64 {
        self.center_s - 0.5 * self.duration_s
    }

    fn end_s(&self) -> f64 {
        self.center_s + 0.5 * self.duration_s
    }
}

/// The shortest S-curve for a velocity change `dv` (per joint) within the limits: `(T, ramp,
/// peak, jerk)` of `φ`. No change gives `T = 0`.
fn blend_shape(dv: Vector2, limits: &MotionLimits, jerk: [f64; 2]) -> (f64, f64, f64, f64) {
    let mut a = f64::INFINITY;
    let mut j = f64::INFINITY;
    for k in 0..2 {
        let d = dv[k].abs();
        if d > 0.0 {
            a = a.min(limits.max_acceleration_rad_s2[k] / d);
            j = j.min(jerk[k] / d);
        }
    }
    if !a.is_finite() && !j.is_finite() {
        return (0.0, 0.0, 0.0, 0.0);
    }
    if a * a / j >= 1.0 || !a.is_finite() {
        // no plateau: two ramps reaching √J
        let peak = j.sqrt();
        let ramp = 1.0 / peak;
        (2.0 * ramp, ramp, peak, j)
    } else if !j.is_finite() {
        (1.0 / a, 0.0, a, f64::INFINITY)
    } else {
        (1.0 / a + a / j, a / j, a, j)
    }
}

/// The timed motion of [`crate::Timing::Smooth`]. Built by [`crate::Trajectory::new`] (or
/// [`crate::Trajectory::smooth`] with a [`SmoothShape`]).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Smooth {
    blends: Vec<Blend>,
    duration_s: f64,
    goal: JointPos,
    start: JointPos,
    /// Per input waypoint: its first and last blend (a stop has two, a repeated waypoint shares
    /// its predecessor's).
    corner_blends: Vec<[usize; 2]>,
}

impl Smooth {
    /// Times `waypoints` (at least 2, finite) within `limits` and `jerk` (all finite, positive).
    pub(crate) fn new(
        waypoints: &[JointPos],
        limits: &MotionLimits,
        jerk: [f64; 2],
        shape: &SmoothShape,
    ) -> Self {
        // corners, skipping repeated waypoints; a stop corner appears twice
        let mut pts: Vec<JointPos> = Vec::with_capacity(waypoints.len() + 2);
        let mut caps: Vec<f64> = Vec::with_capacity(waypoints.len());
        let mut stop_after: Vec<bool> = Vec::with_capacity(waypoints.len());
        let mut pt_of: Vec<usize> = Vec::with_capacity(waypoints.len());
        for (k, w) in waypoints.iter().enumerate() {
            if pts.last() == Some(w) {
                pt_of.push(pts.len() - 1);
                continue;
            }
            pt_of.push(pts.len());
            pts.push(*w);
            let interior = k > 0 && k + 1 < waypoints.len();
            let scale = if interior { shape.corner_scale.get(k - 1).copied().unwrap_or(1.0) } else { 1.0 };
            let scale = if scale.is_finite() { scale.clamp(0.0, 1.0) } else { 1.0 };
            caps.push(scale);
            stop_after.push(interior && scale == 0.0);
        }
        // segments: (from, to); a stop inserts a zero-length segment at its waypoint
        let mut seg_from: Vec<JointPos> = Vec::new();
        let mut seg_to: Vec<JointPos> = Vec::new();
        let mut seg_cap: Vec<f64> = Vec::new();
        for i in 0..pts.len().saturating_sub(1) {
            let cap = |k: usize| if caps[k] == 0.0 { 1.0 } else { caps[k] };
            seg_from.push(pts[i]);
            seg_to.push(pts[i + 1]);
            seg_cap.push(cap(i).min(cap(i + 1)));
            if stop_after[i + 1] {
                seg_from.push(pts[i + 1]);
                seg_to.push(pts[i + 1]);
                seg_cap.push(0.0);
            }
        }
        let n = seg_from.len();
        let start = waypoints[0];
        let goal = waypoints[waypoints.len() - 1];
        // blend indices of each corner: stops before it shift it by one each
        let mut first_blend = Vec::with_capacity(pts.len());
        let mut shift = 0;
        for stop in &stop_after {
            first_blend.push(first_blend.len() + shift);
            if *stop {
                shift += 1;
            }
        }
        let corner_blends: Vec<[usize; 2]> =
            pt_of.iter().map(|&p| [first_blend[p], first_blend[p] + usize::from(stop_after[p])]).collect();
        if n == 0 {
            return Self { blends: Vec::new(), duration_s: 0.0, goal, start, corner_blends };
        }
        let delta: Vec<Vector2> = (0..n).map(|i| seg_to[i].to_vector() - seg_from[i].to_vector()).collect();
        // top speed of each segment (segments per second)
        let top: Vec<f64> = (0..n)
            .map(|i| {
                let mut c = f64::INFINITY;
                for (d, v) in delta[i].iter().zip(limits.max_velocity_rad_s) {
                    if d.abs() > 0.0 {
                        c = c.min(v / d.abs());
                    }
                }
                if c.is_finite() { c * seg_cap[i] } else { 0.0 }
            })
            .collect();
        let mut speed = top.clone();
        let velocity = |speed: &[f64], i: usize| -> Vector2 {
            if i == 0 || i > n { Vector2::zeros() } else { delta[i - 1] * speed[i - 1] }
        };
        let shapes = |speed: &[f64]| -> Vec<(f64, f64, f64, f64)> {
            (0..=n).map(|k| blend_shape(velocity(speed, k + 1) - velocity(speed, k), limits, jerk)).collect()
        };
        let mut sh = shapes(&speed);
        'fit: for round in 0..60 {
            let mut ok = true;
            for i in 0..n {
                if speed[i] == 0.0 {
                    continue;
                }
                let need = 0.5 * (sh[i].0 + sh[i + 1].0);
                let have = 1.0 / speed[i];
                if need > have {
                    ok = false;
                    // T·c grows like c² (acceleration-bound) to c^1.5 (jerk-bound)
                    speed[i] *= (have / need).powf(0.6) * 0.999;
                }
            }
            if ok {
                break 'fit;
            }
            if round % 20 == 19 {
                // a slow fixed point: shrink every speed, which always ends in a fit (segment
                // time ∝ 1/λ, blend time at most ∝ √λ)
                speed.iter_mut().for_each(|c| *c *= 0.7);
            }
            sh = shapes(&speed);
        }
        // final guard: shrink until every segment holds its blends
        loop {
            sh = shapes(&speed);
            let bad = (0..n).any(|i| speed[i] > 0.0 && 0.5 * (sh[i].0 + sh[i + 1].0) > 1.0 / speed[i]);
            if !bad {
                break;
            }
            speed.iter_mut().for_each(|c| *c *= 0.9);
        }
        let mut blends = Vec::with_capacity(n + 1);
        let mut center = 0.5 * sh[0].0;
        for k in 0..=n {
            let (duration_s, ramp_s, peak, jerk) = sh[k];
            let at = if k < n { seg_from[k] } else { seg_to[n - 1] };
            blends.push(Blend {
                center_s: center,
                duration_s,
                ramp_s,
                peak,
                jerk,
                v_in: velocity(&speed, k),
                v_out: velocity(&speed, k + 1),
                at,
            });
            if k < n {
                center += if speed[k] > 0.0 { 1.0 / speed[k] } else { 0.5 * (sh[k].0 + sh[k + 1].0) };
            }
        }
        let duration_s = blends[n].end_s();
        Self { blends, duration_s, goal, start, corner_blends }
    }

    /// When the motion ends (at the goal, at rest), seconds from the start.
    pub(crate) fn duration_s(&self) -> f64 {
        self.duration_s
    }

    /// Per input waypoint, when the straight-line motion passes it: 0 for the start, the end of
    /// the motion for the goal, the blend's centre in between (non-decreasing).
    pub(crate) fn passing_times_s(&self) -> Vec<f64> {
        let last = self.corner_blends.len().saturating_sub(1);
        self.corner_blends
            .iter()
            .enumerate()
            .map(|(k, b)| match k {
                0 => 0.0,
                _ if k == last => self.duration_s,
                _ => self.blends.get(b[0]).map_or(0.0, |x| x.center_s.clamp(0.0, self.duration_s)),
            })
            .collect()
    }

    /// Per input waypoint, the time window `[start, end]` in which the motion is blending near
    /// it (seconds; empty windows `[t, t]` where it passes straight through).
    pub(crate) fn blend_windows_s(&self) -> Vec<[f64; 2]> {
        self.corner_blends
            .iter()
            .map(|b| match (self.blends.get(b[0]), self.blends.get(b[1])) {
                (Some(x), Some(y)) => [x.start_s().max(0.0), y.end_s().min(self.duration_s)],
                _ => [0.0, 0.0],
            })
            .collect()
    }

    /// The largest `|q̇ⱼ|` and `|q̈ⱼ|` of the motion (cruise velocities; blend peaks).
    pub(crate) fn peaks(&self) -> ([f64; 2], [f64; 2]) {
        let mut v = [0.0f64; 2];
        let mut a = [0.0f64; 2];
        for b in &self.blends {
            for j in 0..2 {
                v[j] = v[j].max(b.v_out[j].abs());
                a[j] = a[j].max((b.v_out[j] - b.v_in[j]).abs() * b.peak);
            }
        }
        (v, a)
    }

    /// The reference at `t_s`: the start before 0 (and for NaN), the goal from the end on.
    #[inline]
    pub(crate) fn sample(&self, t_s: f64) -> Sample {
        if t_s.is_nan() || t_s <= 0.0 || self.blends.is_empty() {
            return Sample::at_rest(t_s, self.start);
        }
        if t_s >= self.duration_s {
            return Sample::at_rest(t_s, self.goal);
        }
        // the last blend starting at or before t
        let k = self.blends.partition_point(|b| b.start_s() <= t_s).saturating_sub(1);
        let b = &self.blends[k];
        let dt = t_s - b.center_s;
        if t_s < b.end_s() && b.duration_s > 0.0 {
            let tau = (t_s - b.start_s()).clamp(0.0, b.duration_s);
            let (phi, pd, _, psi) = b.shape(tau);
            let dv = b.v_out - b.v_in;
            let q = b.at.to_vector() + b.v_in * (tau - 0.5 * b.duration_s) + dv * psi;
            return Sample { t_s, q: JointPos::from_vector(q), qd: b.v_in + dv * phi, qdd: dv * pd };
        }
        // on the straight line after blend k
        let q = b.at.to_vector() + b.v_out * dt;
        Sample { t_s, q: JointPos::from_vector(q), qd: b.v_out, qdd: Vector2::zeros() }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn limits(v: f64, a: f64) -> MotionLimits {
        MotionLimits { max_velocity_rad_s: [v; 2], max_acceleration_rad_s2: [a; 2] }
    }

    /// The time-optimal 1-D rest-to-rest jerk-limited motion over `d` (the standard cases).
    fn optimal_time(d: f64, v: f64, a: f64, j: f64) -> f64 {
        // full profile: accelerate to v with plateau a
        let t_acc = |vp: f64| if vp * j >= a * a { vp / a + a / j } else { 2.0 * (vp / j).sqrt() };
        let d_at = |vp: f64| vp * t_acc(vp); // distance of accelerate+decelerate to peak vp, no cruise
        if d_at(v) <= d {
            return 2.0 * t_acc(v) + (d - d_at(v)) / v;
        }
        // bisection on the peak velocity
        let (mut lo, mut hi) = (0.0, v);
        for _ in 0..200 {
            let m = 0.5 * (lo + hi);
            if d_at(m) > d { hi = m } else { lo = m }
        }
        2.0 * t_acc(lo)
    }

    #[test]
    fn one_segment_is_the_time_optimal_s_curve() {
        for (d, v, a, j) in
            [(1.0, 1.0, 2.0, 10.0), (0.05, 1.0, 2.0, 10.0), (0.3, 1.0, 2.0, 10.0), (3.0, 0.5, 5.0, 4.0)]
        {
            let path = [JointPos::new(0.0, 0.0), JointPos::new(d, 0.5 * d)];
            let s = Smooth::new(&path, &limits(v, a), [j; 2], &SmoothShape::default());
            let t = optimal_time(d, v, a, j);
            assert!((s.duration_s() - t).abs() < 2e-3 * t, "d {d}: {} vs {t}", s.duration_s());
            let end = s.sample(s.duration_s() - 1e-12);
            assert!((end.q.q1 - d).abs() < 1e-9 && end.qd.norm() < 1e-6);
        }
    }

    #[test]
    fn continuous_within_limits_and_on_the_lines_outside_the_blends() {
        let path = [
            JointPos::new(0.0, 0.0),
            JointPos::new(1.0, 0.2),
            JointPos::new(1.2, -1.0),
            JointPos::new(-0.5, -1.1),
        ];
        let (v, a, j) = (0.8, 2.0, 8.0);
        let s = Smooth::new(&path, &limits(v, a), [j; 2], &SmoothShape::default());
        let dt = 1e-4;
        let mut prev = s.sample(0.0);
        let mut t = dt;
        while t < s.duration_s() + 0.1 {
            let x = s.sample(t);
            for k in 0..2 {
                assert!(x.qd[k].abs() <= v * (1.0 + 1e-9), "v at {t}");
                assert!(x.qdd[k].abs() <= a * (1.0 + 1e-9), "a at {t}");
                // continuity: velocity from the position difference, acceleration from velocity
                assert!(((x.q[k] - prev.q[k]) / dt - 0.5 * (x.qd[k] + prev.qd[k])).abs() < 1e-3, "q̇ at {t}");
                assert!((x.qd[k] - prev.qd[k]).abs() <= a * dt * (1.0 + 1e-6) + 1e-12, "q̇ jump at {t}");
                assert!((x.qdd[k] - prev.qdd[k]).abs() <= j * dt * (1.0 + 1e-6) + 1e-12, "q̈ jump at {t}");
            }
            prev = x;
            t += dt;
        }
        assert_eq!(s.sample(1e9).q, path[3]);
        // it never stops inside: speed stays positive
        let w = s.blend_windows_s();
        assert_eq!(w.len(), 4);
        for t in (1..100).map(|i| w[0][1] + (w[3][0] - w[0][1]) * i as f64 / 100.0) {
            assert!(s.sample(t).qd.norm() > 1e-3, "stopped at {t}");
        }
    }

    #[test]
    fn a_zero_corner_scale_stops_exactly_at_the_waypoint() {
        let path = [JointPos::new(0.0, 0.0), JointPos::new(1.0, 0.0), JointPos::new(1.0, 1.0)];
        let stop = SmoothShape { corner_scale: vec![0.0] };
        let s = Smooth::new(&path, &limits(1.0, 2.0), [10.0; 2], &stop);
        // the path passes the corner: some sample is on it, at rest
        assert_eq!(s.blends.len(), 4);
        let x = s.sample(s.blends[1].end_s());
        assert!((x.q.q1 - 1.0).abs() < 1e-9 && x.q.q2.abs() < 1e-9 && x.qd.norm() < 1e-9, "{x:?}");
        let fast = Smooth::new(&path, &limits(1.0, 2.0), [10.0; 2], &SmoothShape::default());
        assert!(fast.duration_s() < s.duration_s());
    }
}
