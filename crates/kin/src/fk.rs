//! Forward kinematics: elbow, tip, the pose of each link body, and the Jacobian (SPEC §2).

use nalgebra::{Matrix2, Translation2, UnitComplex};

use crate::{Arm, Isometry2, JointPos, Point2, Vector2};

/// The pose of each link frame in the base (world) frame. A link frame has its origin at the
/// link's joint axis and its X axis along the link.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkPoses {
    /// Link 1 frame in the world: rotation `q1` about the base axis.
    pub world_from_link1: Isometry2,
    /// Link 2 frame in the world: at the elbow, rotated by `q1 + q2`.
    pub world_from_link2: Isometry2,
}

impl LinkPoses {
    /// The pose of link `i` (0 or 1).
    ///
    /// # Panics
    /// If `i` is not 0 or 1.
    pub fn get(&self, i: usize) -> Isometry2 {
        match i {
            0 => self.world_from_link1,
            1 => self.world_from_link2,
            _ => panic!("link index {i} out of range (0 or 1)"),
        }
    }
}

impl Arm {
    /// The elbow (joint 2 axis) in the world frame: `a1·(cos q1, sin q1)`.
    #[inline]
    pub fn elbow(&self, q: JointPos) -> Point2 {
        let (s1, c1) = q.q1.sin_cos();
        Point2::new(self.a1() * c1, self.a1() * s1)
    }

    /// The tip (end effector) in the world frame: `elbow + a2·(cos(q1+q2), sin(q1+q2))`.
    ///
    /// ```
    /// use twolink_kin::{Arm, JointPos};
    /// let tip = Arm::sim().tip(JointPos::new(0.0, 0.0));
    /// assert!((tip.x - 0.9).abs() < 1e-15 && tip.y.abs() < 1e-15);
    /// ```
    #[inline]
    pub fn tip(&self, q: JointPos) -> Point2 {
        let (s1, c1) = q.q1.sin_cos();
        let (s12, c12) = (q.q1 + q.q2).sin_cos();
        Point2::new(self.a1() * c1 + self.a2() * c12, self.a1() * s1 + self.a2() * s12)
    }

    /// The pose of both link frames.
    ///
    /// ```
    /// use twolink_kin::{Arm, JointPos, Point2};
    /// let arm = Arm::sim();
    /// let q = JointPos::new(0.3, -1.1);
    /// let poses = arm.link_poses(q);
    /// // the tip is the point (a2, 0) of link 2's frame
    /// let tip = poses.world_from_link2 * Point2::new(arm.a2(), 0.0);
    /// assert!((tip - arm.tip(q)).norm() < 1e-12);
    /// ```
    pub fn link_poses(&self, q: JointPos) -> LinkPoses {
        let elbow = self.elbow(q);
        LinkPoses {
            world_from_link1: Isometry2::from_parts(Translation2::identity(), UnitComplex::new(q.q1)),
            world_from_link2: Isometry2::from_parts(
                Translation2::new(elbow.x, elbow.y),
                UnitComplex::new(q.q1 + q.q2),
            ),
        }
    }

    /// The four corners of each link body in the world frame (counter-clockwise), for drawing and
    /// for collision references.
    pub fn link_corners(&self, q: JointPos) -> [[Point2; 4]; 2] {
        let poses = self.link_poses(q);
        std::array::from_fn(|i| {
            let pose = poses.get(i);
            self.links()[i].body().corners().map(|[x, y]| pose * Point2::new(x, y))
        })
    }

    /// The Jacobian of the tip position with respect to `(q1, q2)`: `ṗ = J(q)·q̇`.
    ///
    /// ```
    /// use twolink_kin::{Arm, JointPos};
    /// let arm = Arm::sim();
    /// let j = arm.jacobian(JointPos::new(0.0, 0.0));
    /// // straight arm along X: both joints move the tip along +Y
    /// assert!((j[(1, 0)] - 0.9).abs() < 1e-15 && (j[(1, 1)] - 0.4).abs() < 1e-15);
    /// ```
    #[inline]
    pub fn jacobian(&self, q: JointPos) -> Matrix2<f64> {
        let (s1, c1) = q.q1.sin_cos();
        let (s12, c12) = (q.q1 + q.q2).sin_cos();
        let (a1, a2) = (self.a1(), self.a2());
        Matrix2::new(-a1 * s1 - a2 * s12, -a2 * s12, a1 * c1 + a2 * c12, a2 * c12)
    }

    /// The tip velocity `J(q)·q̇`, m/s.
    pub fn tip_velocity(&self, q: JointPos, qd: Vector2) -> Vector2 {
        self.jacobian(q) * qd
    }
}
