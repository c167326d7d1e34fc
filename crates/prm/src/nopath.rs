//! Why a query found no path ([`NoPath`]): a typed reason whose `Display` is the one sentence a
//! run summary's `reason` field carries.

use std::fmt;

use twolink_cspace::Contact;
use twolink_kin::JointPos;

use crate::spec::Cost;

/// Which configuration of a query or of a given path a reason is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum End {
    /// The start.
    Start,
    /// The goal.
    Goal,
    /// Waypoint `k` of a given path (0 is the start).
    Waypoint(usize),
}

impl fmt::Display for End {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            End::Start => f.write_str("start"),
            End::Goal => f.write_str("goal"),
            End::Waypoint(k) => write!(f, "waypoint {k}"),
        }
    }
}

/// Where a roadmap search lost the way although the C-space grid has a path.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sparse {
    /// No straight segment from the start to any of its `k` nearest nodes is free.
    StartNotAttached {
        /// The nodes tried.
        k: usize,
    },
    /// No straight segment from the goal to any of its `k` nearest nodes is free.
    GoalNotAttached {
        /// The nodes tried.
        k: usize,
    },
    /// Start and goal are attached to different components of the roadmap.
    Disconnected,
}

impl fmt::Display for Sparse {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Sparse::StartNotAttached { k } => {
                write!(
                    f,
                    "the start sees none of its {k} nearest roadmap nodes along a free straight segment"
                )
            }
            Sparse::GoalNotAttached { k } => {
                write!(f, "the goal sees none of its {k} nearest roadmap nodes along a free straight segment")
            }
            Sparse::Disconnected => {
                f.write_str("start and goal attach to different components of the roadmap")
            }
        }
    }
}

/// A path length by a cost, for messages: `joint length 2.345 rad`, `tip length 0.812 m`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Length {
    /// The cost it is measured by.
    pub cost: Cost,
    /// Radians (joint) or metres (tip).
    pub value: f64,
}

impl fmt::Display for Length {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.cost {
            Cost::Joint => write!(f, "joint length {:.3} rad", self.value),
            Cost::Tip => write!(f, "tip length {:.3} m", self.value),
        }
    }
}

fn list(c: &[Contact]) -> String {
    c.iter().map(ToString::to_string).collect::<Vec<_>>().join("; ")
}

fn near(c: &Option<Box<Contact>>) -> String {
    match c {
        Some(c) => format!(
            ", {:.4} m from obstacles[{}] ({}{}), inside the grid's safety bound",
            c.distance_m,
            c.obstacle,
            c.kind,
            c.name.as_ref().map(|n| format!(" {n:?}")).unwrap_or_default()
        ),
        None => String::new(),
    }
}

/// Why no path was returned. `Display` gives one lowercase sentence without a trailing period.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum NoPath {
    /// A configuration is NaN or beyond the joint limits.
    #[error("{end} {q} is beyond the joint limits: q{} must lie in [{lo:.6}, {hi:.6}] rad", joint + 1)]
    BeyondLimits {
        /// Which configuration.
        end: End,
        /// The configuration.
        q: JointPos,
        /// 0 or 1: the first joint out of range.
        joint: usize,
        /// Its lower limit, radians.
        lo: f64,
        /// Its upper limit, radians.
        hi: f64,
    },
    /// A configuration collides (exact geometry): which link hits which obstacle.
    #[error("{end} {q} is in collision: {}", list(.contacts))]
    InCollision {
        /// Which configuration.
        end: End,
        /// The configuration.
        q: JointPos,
        /// Every contact, by obstacle (at least one).
        contacts: Vec<Contact>,
    },
    /// A configuration is collision-free but its C-space cell is blocked: closer to an obstacle
    /// than the certified grid's bound (or, on a centre-tested grid, its cell centre collides).
    #[error("{end} {q} lies in a blocked cell of the C-space grid{}", near(.nearest))]
    BlockedCell {
        /// Which configuration.
        end: End,
        /// The configuration.
        q: JointPos,
        /// The nearest obstacle, if any.
        nearest: Option<Box<Contact>>,
    },
    /// A segment of a given path is not free.
    #[error(
        "segment {index} from {from} to {to} is blocked near {at}: {}",
        if contacts.is_empty() { format!("it crosses a blocked C-space cell{}", near(.nearest)) } else { list(.contacts) }
    )]
    SegmentBlocked {
        /// The segment, from 0 (waypoint `index` to waypoint `index + 1`).
        index: usize,
        /// Its first end.
        from: JointPos,
        /// Its second end.
        to: JointPos,
        /// The first blocked configuration found along it.
        at: JointPos,
        /// What collides there (exact geometry); empty when only the grid cell is blocked.
        contacts: Vec<Contact>,
        /// The nearest obstacle at `at` when `contacts` is empty.
        nearest: Option<Box<Contact>>,
    },
    /// The grid planner found no path: start and goal lie in different free regions of the
    /// C-space grid, so no path exists at this resolution; on a certified grid, `band` says what
    /// the blocked cells add ([`BandAnswer`]).
    #[error(
        "no path exists: start and goal lie in different free regions of the C-space grid (at {:.4}° resolution){}",
        resolution_rad.to_degrees(),
        band.map(|b| b.to_string()).unwrap_or_default()
    )]
    Separated {
        /// The grid resolution, radians.
        resolution_rad: f64,
        /// What the band of blocked cells adds; `None` when the grid does not certify its cells.
        band: Option<BandAnswer>,
    },
    /// The roadmap does not connect start and goal although the grid does.
    #[error(
        "the roadmap of {nodes} nodes is too sparse: {detail}, but the C-space grid has a path ({grid}); build the roadmap with more nodes (roadmap.nodes) or neighbours (roadmap.neighbors)"
    )]
    TooSparse {
        /// Roadmap nodes.
        nodes: usize,
        /// Where it fails.
        detail: Sparse,
        /// The grid planner's optimum.
        grid: Length,
    },
    /// The random walk failed although A* finds a path on the same roadmap.
    #[error(
        "the random walk found no path in {walks} walks of at most {steps} steps, though A* on the same roadmap finds one ({astar}); raise search.walks or search.walk_steps, or use search.method = \"astar\""
    )]
    WalkFailed {
        /// Walks made (D).
        walks: usize,
        /// Steps per walk (W).
        steps: usize,
        /// A*'s path on the same roadmap.
        astar: Length,
    },
    /// The roadmap was built for another scene than the C-space given to the query.
    #[error("the roadmap was built for a different scene: {what}")]
    WrongScene {
        /// What differs.
        what: String,
    },
    /// A given path has no waypoint.
    #[error("the path has no waypoints")]
    Empty,
    /// The paths found on a grid that does not certify its cells (centre-tested, or `tip-ik`)
    /// kept failing the exact check, and the repairs gave up.
    #[error(
        "no collision-free path found: the grid's paths cross obstacles between its cell centres (last near {at}) and {tries} repairs did not help; build the C-space with cspace.certified = true"
    )]
    Unrepaired {
        /// Cells or edges banned before giving up.
        tries: usize,
        /// Where the last refused path collided.
        at: JointPos,
    },
}

/// What the blocked cells of a certified grid add to "no path exists" (`fine.rs`): neither
/// the cell centres that keep `clearance_m` clear ([`twolink_cspace::CSpace::band_region`]) nor
/// the squares of the blocked cells, resolved as the search reached them, have a way through.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BandAnswer {
    /// The clearance, metres ([`twolink_cspace::BAND_CLEARANCE_M`], or more on a coarse grid).
    pub clearance_m: f64,
    /// True when it is proven that no path keeps `clearance_m` clear of the obstacles outside
    /// the 3 × 3 cells around each end: every way between them crosses a blocked cell that keeps
    /// less everywhere ([`twolink_cspace::BandResolver::cell_excluded`]), or (with `pocket`) a
    /// square of one.
    pub proven: bool,
    /// Squares per joint of a resolved blocked cell.
    pub subdivision: usize,
    /// Blocked cells the search resolved into squares before it gave up, or (with `pocket`) the
    /// flood that proved it; 0 when proven from the cells alone.
    pub resolved_cells: usize,
    /// When proven by the squares: the end whose pocket is closed (every way out of the cells
    /// around it crosses squares of blocked cells that keep less than `clearance_m` everywhere).
    pub pocket: Option<End>,
}

impl std::fmt::Display for BandAnswer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mm = self.clearance_m * 1e3;
        if let (true, Some(end)) = (self.proven, self.pocket) {
            write!(
                f,
                ", and no path keeps {mm:.1} mm clear of the obstacles beyond the cells around its ends: every way out of the cells around the {end} crosses squares of blocked cells ({} × {} per cell, {} cells resolved) that keep less everywhere",
                self.subdivision, self.subdivision, self.resolved_cells
            )
        } else if self.proven {
            write!(
                f,
                ", and no path keeps {mm:.1} mm clear of the obstacles beyond the cells around its ends: every way between them crosses blocked cells that keep less everywhere"
            )
        } else {
            write!(
                f,
                "; no way through its blocked cells' centres clears the obstacles by {mm:.1} mm, and none was found through {} blocked cells resolved into {} × {} squares (a narrower passage is not ruled out)",
                self.resolved_cells, self.subdivision, self.subdivision
            )
        }
    }
}

impl NoPath {
    /// "No path exists" on a grid that does not certify its cells (no band).
    pub(crate) fn separated(cspace: &twolink_cspace::CSpace) -> NoPath {
        NoPath::Separated { resolution_rad: cspace.resolution_rad(), band: None }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use twolink_cspace::Part;

    #[test]
    fn sentences() {
        let c = Contact {
            part: Part::Link2,
            obstacle: 1,
            kind: "rect",
            name: Some("shelf".into()),
            distance_m: 0.0,
        };
        let r =
            NoPath::InCollision { end: End::Start, q: JointPos::new(0.0, 1.0), contacts: vec![c.clone()] };
        assert_eq!(
            r.to_string(),
            r#"start (0.000000, 1.000000) rad is in collision: link 2 hits obstacles[1] (rect "shelf")"#
        );
        let r = NoPath::BlockedCell {
            end: End::Goal,
            q: JointPos::new(0.0, 1.0),
            nearest: Some(Box::new(Contact { distance_m: 0.0123, ..c })),
        };
        assert_eq!(
            r.to_string(),
            r#"goal (0.000000, 1.000000) rad lies in a blocked cell of the C-space grid, 0.0123 m from obstacles[1] (rect "shelf"), inside the grid's safety bound"#
        );
        let r = NoPath::Separated { resolution_rad: 1f64.to_radians(), band: None };
        assert_eq!(
            r.to_string(),
            "no path exists: start and goal lie in different free regions of the C-space grid (at 1.0000° resolution)"
        );
        let band =
            BandAnswer { clearance_m: 5e-4, proven: true, subdivision: 32, resolved_cells: 0, pocket: None };
        let r = NoPath::Separated { resolution_rad: 1f64.to_radians(), band: Some(band) };
        assert!(r.to_string().ends_with(
            "(at 1.0000° resolution), and no path keeps 0.5 mm clear of the obstacles beyond the cells around its ends: every way between them crosses blocked cells that keep less everywhere"
        ));
        let pocket = BandAnswer { resolved_cells: 9, pocket: Some(End::Goal), ..band };
        let r = NoPath::Separated { resolution_rad: 1f64.to_radians(), band: Some(pocket) };
        assert!(r.to_string().ends_with(
            "(at 1.0000° resolution), and no path keeps 0.5 mm clear of the obstacles beyond the cells around its ends: every way out of the cells around the goal crosses squares of blocked cells (32 × 32 per cell, 9 cells resolved) that keep less everywhere"
        ));
        let band = BandAnswer { proven: false, resolved_cells: 513, ..band };
        let r = NoPath::Separated { resolution_rad: 1f64.to_radians(), band: Some(band) };
        assert!(r.to_string().ends_with(
            "(at 1.0000° resolution); no way through its blocked cells' centres clears the obstacles by 0.5 mm, and none was found through 513 blocked cells resolved into 32 × 32 squares (a narrower passage is not ruled out)"
        ));
        let r = NoPath::TooSparse {
            nodes: 50,
            detail: Sparse::Disconnected,
            grid: Length { cost: Cost::Joint, value: 2.5 },
        };
        assert!(r.to_string().starts_with("the roadmap of 50 nodes is too sparse: start and goal attach to different components of the roadmap, but the C-space grid has a path (joint length 2.500 rad)"));
        assert_eq!(End::Waypoint(3).to_string(), "waypoint 3");
    }
}
