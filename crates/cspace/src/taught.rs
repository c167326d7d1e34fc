//! The taught circle (SPEC §4, thesis §5.2): the tip touches a cylinder at three points, the three
//! joint readings go through FK, and the circle through the three tip points comes from the
//! determinant formulas of the general circle equation `A(x² + y²) + Bx + Cy + D = 0`:
//!
//! ```text
//!     | x1 y1 1 |        | x1²+y1² y1 1 |       | x1²+y1² x1 1 |        | x1²+y1² x1 y1 |
//! A = | x2 y2 1 |  B = − | x2²+y2² y2 1 |   C = | x2²+y2² x2 1 |  D = − | x2²+y2² x2 y2 |
//!     | x3 y3 1 |        | x3²+y3² y3 1 |       | x3²+y3² x3 1 |        | x3²+y3² x3 y3 |
//! ```
//!
//! centre `(−B/2A, −C/2A)`, radius `sqrt((B² + C² − 4AD)/4A²)`. The thesis prints `B` without its
//! minus sign (a typo: with it the centre lands mirrored in x); the cofactor expansion of the
//! 4×4 determinant has it, and the unit tests check the centre against points on known circles.

use twolink_kin::{Arm, JointPos, Point2};

use crate::error::{ObstacleRef, Result};

/// Readings whose triangle is flatter than this (height over longest side) are "nearly
/// collinear": the circle through them would be more than ~125 times wider than the points'
/// spread and swing wildly with encoder noise.
pub const MIN_FLATNESS: f64 = 1e-3;

/// The circle through three points: `(centre, radius)`, or `None` when they are nearly collinear
/// (see [`MIN_FLATNESS`]) or coincide.
///
/// ```
/// use twolink_cspace::circle_through;
/// use twolink_kin::Point2;
/// let (c, r) = circle_through([Point2::new(2.0, 0.0), Point2::new(1.0, 1.0), Point2::new(0.0, 0.0)]).unwrap();
/// assert!((c - Point2::new(1.0, 0.0)).norm() < 1e-12 && (r - 1.0).abs() < 1e-12);
/// assert!(circle_through([Point2::new(0.0, 0.0), Point2::new(1.0, 1.0), Point2::new(2.0, 2.0)]).is_none());
/// ```
pub fn circle_through(p: [Point2; 3]) -> Option<(Point2, f64)> {
    let longest =
        [(p[0], p[1]), (p[1], p[2]), (p[2], p[0])].iter().map(|(a, b)| (a - b).norm()).fold(0.0, f64::max);
    if longest == 0.0 {
        return None;
    }
    // Work relative to the first point: the formulas are translation-invariant, and this keeps
    // the squares small.
    let o = p[0].coords;
    let q = p.map(|v| v - o);
    let s = q.map(|v| v.x * v.x + v.y * v.y);
    let det3 = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let a = det3([[q[0].x, q[0].y, 1.0], [q[1].x, q[1].y, 1.0], [q[2].x, q[2].y, 1.0]]);
    // |A| is twice the triangle's area; its height over the longest side is |A| / longest².
    if a.abs() / (longest * longest) < MIN_FLATNESS {
        return None;
    }
    let b = -det3([[s[0], q[0].y, 1.0], [s[1], q[1].y, 1.0], [s[2], q[2].y, 1.0]]);
    let c = det3([[s[0], q[0].x, 1.0], [s[1], q[1].x, 1.0], [s[2], q[2].x, 1.0]]);
    let d = -det3([[s[0], q[0].x, q[0].y], [s[1], q[1].x, q[1].y], [s[2], q[2].x, q[2].y]]);
    let centre = Point2::new(-b / (2.0 * a), -c / (2.0 * a)) + o;
    let r_sq = (b * b + c * c - 4.0 * a * d) / (4.0 * a * a);
    Some((centre, r_sq.max(0.0).sqrt()))
}

/// Validates three joint readings (field `joints_rad`) and returns the tip points and the circle.
pub(crate) fn taught_circle(
    who: &ObstacleRef,
    arm: &Arm,
    joints: &[[f64; 2]],
) -> Result<([Point2; 3], Point2, f64)> {
    if joints.len() != 3 {
        return Err(
            who.bad_field("joints_rad", format!("needs exactly 3 joint readings, got {}", joints.len()))
        );
    }
    let mut tips = [Point2::origin(); 3];
    for (k, q) in joints.iter().enumerate() {
        for (c, &v) in q.iter().enumerate() {
            who.finite(format!("joints_rad[{k}][{c}]"), v)?;
        }
        let q = JointPos::new(q[0], q[1]);
        if !arm.within_limits(q) {
            return Err(who.bad_field(
                format!("joints_rad[{k}]"),
                format!("= [{}, {}] is beyond the joint limits: not a reading the arm can give", q.q1, q.q2),
            ));
        }
        tips[k] = arm.tip(q);
    }
    let (centre, radius) = circle_through(tips).ok_or_else(|| {
        who.bad_field(
            "joints_rad",
            format!(
                "the three tip points ({:.4}, {:.4}), ({:.4}, {:.4}), ({:.4}, {:.4}) m are (nearly) collinear or \
                 coincide: touch the cylinder at three points spread around it",
                tips[0].x, tips[0].y, tips[1].x, tips[1].y, tips[2].x, tips[2].y
            ),
        )
    })?;
    Ok((tips, centre, radius))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn centre_and_radius_of_points_on_known_circles() {
        for (cx, cy, r) in [(0.45, 0.10, 0.04), (-0.3, 0.6, 0.2), (1e3, -2e3, 0.5)] {
            let at = |t: f64| Point2::new(cx + r * t.cos(), cy + r * t.sin());
            let (c, rr) = circle_through([at(0.3), at(1.9), at(4.0)]).unwrap();
            let tol = 1e-9 * (1.0 + cx.abs() + cy.abs());
            assert!((c - Point2::new(cx, cy)).norm() < tol, "{c} vs ({cx}, {cy})");
            assert!((rr - r).abs() < tol);
        }
    }

    #[test]
    fn collinear_and_coincident_points_are_rejected() {
        let p = Point2::new(0.3, 0.2);
        assert!(circle_through([p, p, p]).is_none());
        assert!(circle_through([p, p, Point2::new(0.5, 0.1)]).is_none());
        // 1 µm off a 10 cm line
        assert!(
            circle_through([Point2::new(0.0, 0.0), Point2::new(0.05, 1e-6), Point2::new(0.1, 0.0)]).is_none()
        );
    }

    #[test]
    fn taught_readings_go_through_fk() {
        let arm = Arm::sim();
        let who = ObstacleRef { index: 3, kind: "taught-circle", name: Some("bottle".into()) };
        let j = [[0.10, 1.20], [0.25, 1.00], [0.18, 0.80]];
        let (tips, c, r) = taught_circle(&who, &arm, &j).unwrap();
        for (t, q) in tips.iter().zip(j) {
            assert!((t - arm.tip(JointPos::new(q[0], q[1]))).norm() < 1e-15);
            assert!(((t - c).norm() - r).abs() < 1e-12);
        }
        let e = taught_circle(&who, &arm, &[[0.1, 0.2], [0.1, 0.2], [0.1, 0.2]]).unwrap_err().to_string();
        assert!(
            e.starts_with(r#"obstacles[3] (taught-circle "bottle"): joints_rad the three tip points"#),
            "{e}"
        );
        let e = taught_circle(&who, &arm, &[[0.1, 0.2]]).unwrap_err().to_string();
        assert!(e.contains("exactly 3"), "{e}");
    }
}
