//! The `[[queries]]` of a scene: a start and either a joint goal, an XY goal for the tip (through
//! IK, optionally with the elbow branch), or a hand-given path (`waypoints_rad`, checked, not
//! planned). [`QuerySpec`] is the file form; [`Query`] the validated one.

use serde::{Deserialize, Serialize};
use twolink_kin::{Arm, Elbow, JointPos, Point2};

/// One `[[queries]]` entry as written. Exactly one of `goal_rad`, `goal_xy_m` and
/// `waypoints_rad`; `elbow` only with `goal_xy_m`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QuerySpec {
    /// Optional name, shown in the summary and in messages.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Where the arm starts, `[q1, q2]` radians.
    pub start_rad: [f64; 2],
    /// The goal configuration, `[q1, q2]` radians.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub goal_rad: Option<[f64; 2]>,
    /// The goal of the tip, `[x, y]` metres in the base frame (solved by IK).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub goal_xy_m: Option<[f64; 2]>,
    /// The IK branch for `goal_xy_m`: `"up"` (q2 < 0) or `"down"` (q2 > 0); without it the
    /// valid, collision-free solution closest to the start.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub elbow: Option<Elbow>,
    /// A path given by hand, after the start; the last waypoint is the goal.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub waypoints_rad: Option<Vec<[f64; 2]>>,
}

/// What a query asks for.
#[derive(Clone, Debug, PartialEq)]
pub enum Goal {
    /// Plan to this configuration.
    Joint(JointPos),
    /// Plan to a configuration whose tip is at this point.
    Xy {
        /// The tip goal, metres.
        point: Point2,
        /// The IK branch, if given.
        elbow: Option<Elbow>,
    },
    /// Check this path (start excluded, goal last), do not plan.
    Waypoints(Vec<JointPos>),
}

/// How a query's goal was given, named by its scene-file field (`summary.json` `kind`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum QueryKind {
    /// `goal_rad`: planned to a configuration.
    GoalRad,
    /// `goal_xy_m`: planned to a tip point through IK.
    GoalXyM,
    /// `waypoints_rad`: a hand-given path, checked, not planned.
    WaypointsRad,
}

/// A validated query: finite, start and joint goals inside the joint limits.
#[derive(Clone, Debug, PartialEq)]
pub struct Query {
    /// Optional name.
    pub name: Option<String>,
    /// The start configuration.
    pub start: JointPos,
    /// The goal.
    pub goal: Goal,
}

/// A problem with one field of a query: the field (relative to `queries[k]`) and the message.
pub(crate) type FieldError = (String, String);

fn check_config(arm: &Arm, field: &str, q: [f64; 2]) -> Result<JointPos, FieldError> {
    for (j, v) in q.iter().enumerate() {
        if !v.is_finite() {
            return Err((format!("{field}[{j}]"), format!("{field}[{j}] = {v} must be a finite number")));
        }
    }
    let lim = arm.limits();
    for (j, &v) in q.iter().enumerate() {
        let [lo, hi] = lim.joint(j);
        if !(lo..=hi).contains(&v) {
            return Err((
                format!("{field}[{j}]"),
                format!(
                    "{field}[{j}] = {} rad ({:.2}°) is beyond joint {}'s limits [{:.2}°, {:.2}°]",
                    v,
                    v.to_degrees(),
                    j + 1,
                    lo.to_degrees(),
                    hi.to_degrees()
                ),
            ));
        }
    }
    Ok(JointPos::from(q))
}

impl QuerySpec {
    /// Validates the query against the arm's joint limits. Reachability and collision are not
    /// input errors: they are the query's answer.
    pub(crate) fn validate(&self, arm: &Arm) -> Result<Query, FieldError> {
        let start = check_config(arm, "start_rad", self.start_rad)?;
        let given = [self.goal_rad.is_some(), self.goal_xy_m.is_some(), self.waypoints_rad.is_some()];
        let count = given.iter().filter(|g| **g).count();
        if count != 1 {
            let what = if count == 0 { "is missing" } else { "is given more than once" };
            return Err((
                "goal_rad".into(),
                format!("the goal {what}: give exactly one of goal_rad, goal_xy_m and waypoints_rad"),
            ));
        }
        if self.elbow.is_some() && self.goal_xy_m.is_none() {
            return Err(("elbow".into(), "elbow is only used with goal_xy_m".into()));
        }
        let goal = if let Some(g) = self.goal_rad {
            Goal::Joint(check_config(arm, "goal_rad", g)?)
        } else if let Some([x, y]) = self.goal_xy_m {
            for (j, v) in [x, y].iter().enumerate() {
                if !v.is_finite() {
                    return Err((
                        format!("goal_xy_m[{j}]"),
                        format!("goal_xy_m[{j}] = {v} must be a finite number"),
                    ));
                }
            }
            Goal::Xy { point: Point2::new(x, y), elbow: self.elbow }
        } else {
            let w = self.waypoints_rad.as_deref().unwrap_or_default();
            if w.is_empty() {
                return Err((
                    "waypoints_rad".into(),
                    "waypoints_rad must list at least one waypoint (the goal)".into(),
                ));
            }
            let mut out = Vec::with_capacity(w.len());
            for (i, q) in w.iter().enumerate() {
                out.push(check_config(arm, &format!("waypoints_rad[{i}]"), *q)?);
            }
            Goal::Waypoints(out)
        };
        Ok(Query { name: self.name.clone(), start, goal })
    }
}

impl Query {
    /// A short description for messages: `query 1 ("around the bottle")`.
    pub fn label(&self, index: usize) -> String {
        match &self.name {
            Some(n) => format!("query {index} ({n:?})"),
            None => format!("query {index}"),
        }
    }

    /// How the goal was given.
    pub fn kind(&self) -> QueryKind {
        match self.goal {
            Goal::Joint(_) => QueryKind::GoalRad,
            Goal::Xy { .. } => QueryKind::GoalXyM,
            Goal::Waypoints(_) => QueryKind::WaypointsRad,
        }
    }
}

#[doc(hidden)]
pub fn describe_config(q: JointPos) -> String {
    q.fmt_deg()
}
