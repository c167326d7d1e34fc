//! Joint-space distance and straight-line interpolation, and the tip path length of a
//! joint-space segment: the one place every crate gets them from.

use crate::{Arm, JointPos, Result};

/// A weighted Euclidean joint-space metric: `d(a, b) = sqrt((w1·Δq1)² + (w2·Δq2)²)`, radians when
/// the weights are 1.
///
/// Because the weights scale the axes, `d` is the plain Euclidean distance between
/// [`JointMetric::scale`]d points, which is what a k-d tree needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointMetric {
    weights: [f64; 2],
}

impl Default for JointMetric {
    /// Unit weights.
    fn default() -> Self {
        Self { weights: [1.0, 1.0] }
    }
}

impl JointMetric {
    /// A metric with the given per-joint weights.
    ///
    /// # Errors
    /// [`Error::Param`](crate::Error::Param) (field `joint_weights[i]`) unless both weights
    /// are finite and positive.
    ///
    /// # Examples
    /// ```
    /// use twolink_kin::{JointMetric, JointPos};
    /// let m = JointMetric::new([2.0, 1.0]).unwrap();
    /// assert_eq!(m.distance(JointPos::new(0.0, 0.0), JointPos::new(1.5, 4.0)), 5.0);
    /// assert!(JointMetric::new([0.0, 1.0]).is_err());
    /// ```
    pub fn new(weights: [f64; 2]) -> Result<Self> {
        for (i, &w) in weights.iter().enumerate() {
            crate::param::positive(format!("joint_weights[{i}]"), w)?;
        }
        Ok(Self { weights })
    }

    /// The weights.
    pub fn weights(&self) -> [f64; 2] {
        self.weights
    }

    /// The distance between two configurations.
    #[inline]
    pub fn distance(&self, a: JointPos, b: JointPos) -> f64 {
        self.distance_sq(a, b).sqrt()
    }

    /// The squared distance between two configurations.
    #[inline]
    pub fn distance_sq(&self, a: JointPos, b: JointPos) -> f64 {
        let d1 = self.weights[0] * (a.q1 - b.q1);
        let d2 = self.weights[1] * (a.q2 - b.q2);
        d1 * d1 + d2 * d2
    }

    /// `q` in the coordinates where this metric is Euclidean: `[w1·q1, w2·q2]`.
    #[inline]
    pub fn scale(&self, q: JointPos) -> [f64; 2] {
        [self.weights[0] * q.q1, self.weights[1] * q.q2]
    }

    /// The length of a polyline of configurations (0 for fewer than two).
    ///
    /// ```
    /// use twolink_kin::{JointMetric, JointPos};
    /// let path = [JointPos::new(0.0, 0.0), JointPos::new(3.0, 4.0), JointPos::new(3.0, 0.0)];
    /// assert_eq!(JointMetric::default().path_length(&path), 9.0);
    /// ```
    pub fn path_length(&self, path: &[JointPos]) -> f64 {
        path.windows(2).map(|w| self.distance(w[0], w[1])).sum()
    }
}

/// The point at fraction `t ∈ [0, 1]` of the straight joint-space segment from `a` to `b`
/// (`t = 0` gives `a`, `t = 1` gives `b` exactly, and each joint stays between its two ends: a
/// joint that does not move keeps its value bit for bit).
///
/// ```
/// use twolink_kin::{interpolate, JointPos};
/// let (a, b) = (JointPos::new(0.1, 0.2), JointPos::new(0.3, -0.7));
/// assert_eq!(interpolate(a, b, 0.0), a);
/// assert_eq!(interpolate(a, b, 1.0), b);
/// let c = JointPos::new(0.9, -0.07380680521300881);
/// assert!((1..100).all(|k| interpolate(c, JointPos::new(1.2, c.q2), k as f64 / 100.0).q2 == c.q2));
/// ```
#[inline]
pub fn interpolate(a: JointPos, b: JointPos, t: f64) -> JointPos {
    JointPos::new(lerp(a.q1, b.q1, t), lerp(a.q2, b.q2, t))
}

#[inline]
fn lerp(a: f64, b: f64, t: f64) -> f64 {
    // Exact at both ends (unlike a + t·(b − a) at t = 1), and never outside [a, b]: rounding
    // could put (1 − t)·a + t·a an ulp off a, and a point of a segment one ulp into a joint box
    // that the segment itself only touches from outside (cspace's exact segment check decides
    // from the ends, so every interpolated point must stay between them). `max`/`min`, not
    // `clamp`, which panics on NaN bounds.
    let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
    ((1.0 - t) * a + t * b).max(lo).min(hi)
}

impl Arm {
    /// The length, metres, of the curve the tip traces along the straight joint-space segment
    /// from `a` to `b`: `∫₀¹ |J(q(s))·(b − a)| ds`, by composite 3-point Gauss–Legendre
    /// quadrature on pieces of at most 0.05 rad (relative error well below 1e-9 for smooth parts).
    ///
    /// ```
    /// use twolink_kin::{Arm, JointPos};
    /// let arm = Arm::sim();
    /// // joint 1 alone sweeps the tip along a circle of radius 0.9 m
    /// let len = arm.tip_segment_length(JointPos::new(0.0, 0.0), JointPos::new(1.0, 0.0));
    /// assert!((len - 0.9).abs() < 1e-12);
    /// ```
    ///
    /// The tip speed along the segment depends on q2 alone (joint 1 turns the arm rigidly): with
    /// `d = b − a`, `|J(q)·d|² = a1²·d1² + a2²·(d1 + d2)² + 2·a1·a2·d1·(d1 + d2)·cos q2`, and
    /// q2 moves by the same step from node to node, so the cosines follow by rotation: a few
    /// multiplications a node (the tests hold the length to a dense chord sum of forward
    /// kinematics).
    pub fn tip_segment_length(&self, a: JointPos, b: JointPos) -> f64 {
        let d = b - a;
        let span = d.q1.abs().max(d.q2.abs());
        if span == 0.0 {
            return 0.0;
        }
        let (a1, a2) = (self.a1(), self.a2());
        let d12 = d.q1 + d.q2;
        let (base, cross) = (a1 * a1 * d.q1 * d.q1 + a2 * a2 * d12 * d12, 2.0 * a1 * a2 * d.q1 * d12);
        let pieces = (span / 0.05).ceil().max(1.0) as usize;
        let h = 1.0 / pieces as f64;
        // Gauss–Legendre nodes/weights on [-1, 1]
        const X: [f64; 3] = [-0.774_596_669_241_483_4, 0.0, 0.774_596_669_241_483_4];
        const W: [f64; 3] = [5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0];
        // q2 at a node advances by h·d2 from piece to piece: each node's cosine follows by a
        // rotation (cos, sin of the step once), not one `cos` per node; the rotation's rounding
        // grows by an ulp or so per piece, far below the quadrature's own error
        let (step_sin, step_cos) = (h * d.q2).sin_cos();
        let mut sum = 0.0;
        for (x, w) in X.iter().zip(W) {
            let (mut sin, mut cos) = interpolate(a, b, 0.5 * h * (1.0 + x)).q2.sin_cos();
            let mut part = 0.0;
            for _ in 0..pieces {
                // rounding can take a vanishing speed's square a hair below 0
                part += (base + cross * cos).max(0.0).sqrt();
                (sin, cos) = (sin * step_cos + cos * step_sin, cos * step_cos - sin * step_sin);
            }
            sum += w * part;
        }
        0.5 * h * sum
    }

    /// Bounds on [`Arm::tip_segment_length`] at the cost of two forward kinematics, `(lower,
    /// upper)`: the chord `|tip(b) − tip(a)|` below, and `a1·|Δq1| + a2·|Δq1 + Δq2|` above (the
    /// tip speed `a1·q̇1 + a2·(q̇1 + q̇2)` in perpendicular directions never exceeds it, so neither
    /// does any quadrature node of the length, whose weights sum to 1).
    ///
    /// ```
    /// use twolink_kin::{Arm, JointPos};
    /// let arm = Arm::sim();
    /// let (a, b) = (JointPos::new(0.2, -1.0), JointPos::new(1.4, 0.5));
    /// let (lo, hi) = arm.tip_segment_length_bounds(a, b);
    /// let len = arm.tip_segment_length(a, b);
    /// assert!(lo <= len && len <= hi);
    /// ```
    #[inline]
    pub fn tip_segment_length_bounds(&self, a: JointPos, b: JointPos) -> (f64, f64) {
        let d = b - a;
        let upper = self.a1() * d.q1.abs() + self.a2() * (d.q1 + d.q2).abs();
        ((self.tip(b) - self.tip(a)).norm(), upper)
    }

    /// The tip path length of a joint-space polyline, metres.
    pub fn tip_path_length(&self, path: &[JointPos]) -> f64 {
        path.windows(2).map(|w| self.tip_segment_length(w[0], w[1])).sum()
    }
}
