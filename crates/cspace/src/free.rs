//! The exact free space without a grid: [`ExactSpace`] holds the exact checker of an arm among its
//! obstacles and answers the exact point and continuous segment checks of `exact.rs`, as the
//! C-space's [`CSpace::is_free_exact`](crate::CSpace::is_free_exact) and
//! [`CSpace::segment_free_exact`](crate::CSpace::segment_free_exact) do, from the scene alone:
//! nothing of the grid is built (the cold single-query planner of `twolink-prm` searches it).

use twolink_kin::{Arm, JointLimits, JointPos};

use crate::Result;
use crate::collision::{Checker, Contact};
use crate::exact::{self, Bodies};
use crate::obstacle::Obstacles;
use crate::spec::{CSpaceParams, CollisionMode};

/// The exact checks of a scene's arm and obstacles with its `[cspace]` margin, collision mode and
/// link body, over the arm's joint limits; no grid.
#[derive(Clone, Debug)]
pub struct ExactSpace {
    checker: Checker,
    limits: JointLimits,
    bodies: Bodies,
    margin_m: f64,
}

impl ExactSpace {
    /// The checker for `arm` among `obstacles` with the margin, collision mode and link body of
    /// `params` (its resolution is not used; the parameters are validated as for a grid).
    ///
    /// # Errors
    /// [`crate::Error::Param`] as [`CSpaceParams::validate`].
    ///
    /// ```
    /// use twolink_cspace::{CSpace, CSpaceParams, ExactSpace, ObstacleSpec, Obstacles};
    /// use twolink_kin::{Arm, JointPos};
    /// let arm = Arm::sim();
    /// let specs = [ObstacleSpec::Circle { name: None, center_m: [0.6, 0.0], radius_m: 0.05 }];
    /// let obstacles = Obstacles::from_specs(&arm, &specs, ".".as_ref()).unwrap();
    /// let space = ExactSpace::new(&arm, &obstacles, &CSpaceParams::default()).unwrap();
    /// let (up, down) = (JointPos::new(1.5, 0.0), JointPos::new(-1.5, 0.0));
    /// assert!(space.is_free_exact(up) && !space.is_free_exact(JointPos::new(0.0, 0.0)));
    /// assert!(!space.segment_free_exact(up, down));
    /// // the same answers as the C-space's exact checks
    /// let cs = CSpace::build(&arm, &obstacles, &CSpaceParams::default()).unwrap();
    /// let other = JointPos::new(2.5, -1.0);
    /// assert_eq!(space.segment_free_exact(up, other), cs.segment_free_exact(up, other));
    /// ```
    pub fn new(arm: &Arm, obstacles: &Obstacles, params: &CSpaceParams) -> Result<ExactSpace> {
        params.validate()?;
        let bodies = match params.collision {
            CollisionMode::FullLink => Bodies::Links,
            CollisionMode::Tip | CollisionMode::TipIk => Bodies::Tip,
        };
        Ok(ExactSpace {
            checker: Checker::with_link_body(arm, obstacles, params.link_body),
            limits: *arm.limits(),
            bodies,
            margin_m: params.margin_m,
        })
    }

    /// The exact checker.
    pub fn checker(&self) -> &Checker {
        &self.checker
    }

    /// The joint limits.
    pub fn limits(&self) -> &JointLimits {
        &self.limits
    }

    /// The margin, metres.
    pub fn margin_m(&self) -> f64 {
        self.margin_m
    }

    /// As [`CSpace::is_free_exact`](crate::CSpace::is_free_exact).
    pub fn is_free_exact(&self, q: JointPos) -> bool {
        self.limits.contains(q) && exact::point_free(&self.checker, self.bodies, self.margin_m, q)
    }

    /// As [`CSpace::segment_free_exact`](crate::CSpace::segment_free_exact): true only if every
    /// configuration of the closed segment is inside the limits and keeps at least
    /// `margin + ε/2` ([`EXACT_EPS_M`](crate::EXACT_EPS_M)) from every obstacle.
    pub fn segment_free_exact(&self, a: JointPos, b: JointPos) -> bool {
        self.limits.contains(a)
            && self.limits.contains(b)
            && exact::covered(&self.checker, self.bodies, self.margin_m, a, b)
    }

    /// What collides at `q` with the margin: which link (or the tip, or the configuration in a
    /// joint box) meets which obstacle; empty when `q` is free.
    pub fn explain(&self, q: JointPos) -> Vec<Contact> {
        exact::contacts_at(&self.checker, self.bodies, self.margin_m, q)
    }
}
