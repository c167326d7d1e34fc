//! Path planning on the C-space of a two-link planar arm: the thesis' probabilistic roadmap
//! (SPEC §5), made deterministic, optimal where asked, reusable, and unable to return a
//! colliding path.
//!
//! - [`Roadmap::build`]: nodes on uniformly drawn free grid cells, each joined to its `k` nearest
//!   existing nodes along segments `cspace` accepts (`roadmap.rs`); [`Roadmap::save`] /
//!   [`Roadmap::load`] tie it to the C-space's fingerprint (`file.rs`).
//! - [`Roadmap::query`]: start and goal checked and attached, then A* (optimal on the roadmap for
//!   the `joint` or `tip` cost) or the thesis' goal-directed random walk (`search.rs`),
//!   shortcutting (`shortcut.rs`), and a final check of every segment (`path.rs`); when nothing
//!   is found, a [`NoPath`] reason (`nopath.rs`, decided with the grid planner in `query.rs`).
//! - [`plan_grid`]: A* on the C-space grid itself, 8-connected, resolution-complete (`grid.rs`).
//! - [`plan_direct`]: one cold query from the scene alone, no roadmap and no grid: RRT-Connect
//!   and exact shortcutting in the exact free space ([`ExactFree`]), the grid planner as its
//!   fallback (`direct.rs`).
//! - [`PathPlan::check`]: the same checks and reasons for a path given by hand.
//! - [`RoadmapSpec`] / [`SearchSpec`]: the scene file's `[roadmap]` and `[search]` tables
//!   (`spec.rs`).
//!
//! Every collision answer comes from `twolink-cspace` ([`twolink_cspace::CSpace::segment_free`], `is_free`,
//! `explain`); every distance, interpolation and tip length from `twolink-kin`. Randomness comes
//! only from the generator passed in: the same seed gives the same roadmap and the same walks,
//! bit for bit. Joint angles in radians, tip lengths in metres.
//!
//! ```
//! use rand_chacha::ChaCha8Rng;
//! use rand_chacha::rand_core::SeedableRng;
//! use twolink_cspace::{CSpace, CSpaceParams, ObstacleSpec, Obstacles};
//! use twolink_kin::{Arm, JointPos};
//! use twolink_prm::{Roadmap, RoadmapSpec, SearchSpec};
//!
//! let arm = Arm::sim();
//! let specs = [ObstacleSpec::Circle { name: Some("bottle".into()), center_m: [0.70, 0.10], radius_m: 0.04 }];
//! let obstacles = Obstacles::from_specs(&arm, &specs, ".".as_ref()).unwrap();
//! let cs = CSpace::build(&arm, &obstacles, &CSpaceParams::default()).unwrap();
//!
//! let spec: RoadmapSpec = toml::from_str("nodes = 400\nseed = 7").unwrap();
//! let mut rng = spec.rng();
//! let roadmap = Roadmap::build(&cs, &spec.params().unwrap(), &mut rng).unwrap();
//! assert_eq!(roadmap.stats().nodes, 400);
//!
//! let search = SearchSpec::default().params().unwrap(); // A*, joint cost, shortcut
//! let (start, goal) = (JointPos::new(-0.3, 0.0), JointPos::new(0.6, 0.0));
//! let plan = roadmap.query(&cs, start, goal, &search, &mut rng).unwrap();
//! assert_eq!(plan.waypoints[0], start);
//! assert_eq!(*plan.waypoints.last().unwrap(), goal);
//! assert!(plan.waypoints.windows(2).all(|w| cs.segment_free_exact(w[0], w[1])));
//! // the bottle is in the way of the straight segment: link 2 folds to pass it
//! assert!(!cs.segment_free(start, goal) && plan.segments() >= 2);
//! ```
#![warn(missing_docs)]

mod direct;
mod error;
mod file;
mod fine;
mod grid;
mod knn;
mod nopath;
mod path;
mod query;
mod roadmap;
mod search;
mod shortcut;
mod spec;

pub use direct::{
    Direct, DirectParams, DirectStats, ExactFree, SHORTCUT_PATIENCE, SHORTCUT_TRIES, STEP_RAD,
    TRY_MIN_SAMPLES, plan_direct,
};
pub use error::{Error, Result};
pub use file::FILE_VERSION;
pub use grid::plan_grid;
pub use nopath::{BandAnswer, End, Length, NoPath, Sparse};
pub use path::{PathPlan, Source};
pub use roadmap::{Roadmap, RoadmapStats};
pub use spec::{
    Connection, Cost, Fallback, MAX_NEIGHBORS, MAX_NODES, Method, RoadmapParams, RoadmapSpec, SearchParams,
    SearchSpec, query_rng,
};
