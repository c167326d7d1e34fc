//! Random scenes and queries, and the checks every planner answer must pass. Shared by the soak
//! test (`crates/prm/tests/soak.rs`: scenes from a seeded ChaCha8 generator) and the `pipeline`
//! fuzz target (`fuzz/fuzz_targets/pipeline.rs`, which includes this file with `#[path]`: scenes
//! from the fuzzer's bytes). Only `twolink-kin`, `-cspace`, `-prm`, `rand` and `rand_chacha` are
//! used, so both builds have what it needs.
//!
//! [`Scenario::draw`] takes its decisions from a [`Draw`] source: an arm (`sim`, `lab` or a
//! custom one with overhangs and narrower limits), up to a few obstacles of every kind but images
//! (circles, rotated rectangles, star-shaped polygons, taught circles, joint boxes; placed
//! anywhere from the base out past the reach), a coarse C-space (collision mode, certified
//! cells, margin, link body), a roadmap (nodes, neighbours or PRM*, joint weights, draw bound,
//! seed), search settings, and queries whose ends are drawn in a free cell (half of them, picked
//! once the C-space is built: [`End::Free`]), uniformly over the limits, on cell centres, on cell
//! boundaries, on the joint limits, at or next to the start, or beyond the limits.
//!
//! [`audit`] runs each query with A* and the random walk (shortcut off and on) on the roadmap and
//! with the grid planner, and checks:
//! - every returned path starts and ends at the query's ends (within the 1e-9 rad at which the
//!   planner takes two configurations for one), every segment of it (and of the
//!   path before shortcutting) passes [`CSpace::segment_free`], and, on a certified C-space,
//!   every configuration along it at steps of at most `dense_step_rad` is free by the exact
//!   geometry ([`twolink_cspace::Checker`], with the margin; the tip alone in `tip` mode);
//! - shortcutting never lengthens a path, and A* on the roadmap is never longer than the random
//!   walk on the same roadmap (both before shortcutting);
//! - each "no path" reason is true: beyond the limits, in collision by the exact geometry, in a
//!   blocked cell; "no path exists" only where the grid planner ([`plan_grid`]) finds none, "too
//!   sparse" and "walk failed" only where it finds one; and the grid planner's yes/no agrees with
//!   an independent breadth-first search over the free cells.
//!
//! A failed check is a *violation*: counted in the [`Tally`] with a description (the soak test
//! fails at the end if there is any; the fuzz target panics at once).

// Each user (the soak test, the fuzz target) uses a different part of this file.
#![allow(dead_code)]

use std::collections::{BTreeMap, VecDeque};
use std::f64::consts::PI;
use std::fmt;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use twolink_cspace::{BodyShape, CSpace, CSpaceParams, CollisionMode, ObstacleSpec, Obstacles};
use twolink_kin::{Arm, ArmParams, JointLimits, JointMetric, JointPos, Link, Point2, Preset, interpolate};
use twolink_prm::{
    Connection, Cost, Method, NoPath, PathPlan, Roadmap, RoadmapParams, SearchParams, Source, plan_grid,
};

/// Where a scenario's decisions come from: a seeded generator (soak) or the fuzzer's bytes.
pub trait Draw {
    /// A number in `[0, 1]`.
    fn unit(&mut self) -> f64;
    /// An integer in `0..n` (`n ≥ 1`).
    fn below(&mut self, n: usize) -> usize;
    /// A seed.
    fn seed(&mut self) -> u64;

    /// A number in `[lo, hi]`.
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
    /// True with probability `p` (false when the source is exhausted and gives 0).
    fn chance(&mut self, p: f64) -> bool {
        self.unit() > 1.0 - p
    }
    /// An integer in `lo..=hi`.
    fn between(&mut self, lo: usize, hi: usize) -> usize {
        lo + self.below(hi - lo + 1)
    }
}

impl Draw for ChaCha8Rng {
    fn unit(&mut self) -> f64 {
        self.random::<f64>()
    }
    fn below(&mut self, n: usize) -> usize {
        self.random_range(0..n)
    }
    fn seed(&mut self) -> u64 {
        self.random()
    }
}

/// Bounds of what [`Scenario::draw`] produces.
#[derive(Clone, Copy, Debug)]
pub struct Options {
    /// Grid step range, degrees.
    pub resolution_deg: [f64; 2],
    /// Only certified `full-link` or `tip` C-spaces (every path can then be checked exactly).
    pub certified_only: bool,
    /// The most obstacles.
    pub max_obstacles: usize,
    /// The most roadmap nodes.
    pub max_nodes: usize,
    /// The most queries.
    pub max_queries: usize,
    /// Step of the dense exact check along a path, radians.
    pub dense_step_rad: f64,
    /// The share of scenarios that search by tip length (slow in debug builds: the grid planner
    /// measures every move's tip path).
    pub tip_cost: f64,
}

impl Options {
    /// The soak test's: certified grids of 2–6°, up to 6 obstacles, 400 nodes, 2 queries,
    /// dense checks every 0.1°.
    pub fn soak() -> Options {
        Options {
            resolution_deg: [2.0, 6.0],
            certified_only: true,
            max_obstacles: 6,
            max_nodes: 400,
            max_queries: 2,
            dense_step_rad: 0.1f64.to_radians(),
            tip_cost: 0.4,
        }
    }

    /// The fuzz target's: every collision mode, grids of 2–10° (each run stays fast), 250 nodes,
    /// 3 queries, dense checks every 0.25°.
    pub fn fuzz() -> Options {
        Options {
            resolution_deg: [2.0, 10.0],
            certified_only: false,
            max_obstacles: 6,
            max_nodes: 250,
            max_queries: 3,
            dense_step_rad: 0.25f64.to_radians(),
            tip_cost: 0.4,
        }
    }
}

/// One random scene with its queries.
#[derive(Clone, Debug)]
pub struct Scenario {
    /// The arm.
    pub arm: Arm,
    /// The obstacles as a scene file would give them (validated by [`audit`]).
    pub obstacles: Vec<ObstacleSpec>,
    /// The C-space build.
    pub cspace: CSpaceParams,
    /// The roadmap build.
    pub roadmap: RoadmapParams,
    /// Seed of the roadmap and of the random walks.
    pub seed: u64,
    /// Search settings (method and shortcut are set per run).
    pub search: SearchParams,
    /// `(start, goal)` pairs.
    pub queries: Vec<(End, End)>,
    /// Step of the dense exact check, radians.
    pub dense_step_rad: f64,
}

impl Scenario {
    /// Draws a scenario within `opts` (see the module doc).
    pub fn draw(d: &mut impl Draw, opts: &Options) -> Scenario {
        let arm = draw_arm(d);
        let n = d.between(0, opts.max_obstacles);
        let obstacles = (0..n).map(|_| draw_obstacle(d, &arm)).collect();
        let [r0, r1] = opts.resolution_deg;
        let resolution_rad = d.range(r0, r1).to_radians();
        let collision = match d.below(10) {
            0..=6 => CollisionMode::FullLink,
            7 | 8 => CollisionMode::Tip,
            _ if opts.certified_only => CollisionMode::FullLink,
            _ => CollisionMode::TipIk,
        };
        let certified = collision != CollisionMode::TipIk && (opts.certified_only || !d.chance(0.15));
        let cspace = CSpaceParams {
            resolution_rad,
            collision,
            margin_m: if d.chance(0.3) { d.range(0.0, 0.05) } else { 0.0 },
            certified,
            // the thesis' 0.5 cm, or coarser (tip-ik's workspace grid)
            workspace_cell_m: if d.chance(0.5) { 0.005 } else { d.range(0.005, 0.03) },
            link_body: if d.chance(0.3) { BodyShape::Capsule } else { BodyShape::Brick },
        };
        let metric = if d.chance(0.3) {
            JointMetric::new([d.range(0.2, 5.0), d.range(0.2, 5.0)]).unwrap_or_default()
        } else {
            JointMetric::default()
        };
        let roadmap = RoadmapParams {
            nodes: d.between(1, opts.max_nodes),
            neighbors: d.between(1, 20),
            connection: if d.chance(0.2) { Connection::PrmStar } else { Connection::Knn },
            metric,
            max_draws: if d.chance(0.1) { Some(d.between(1, 2000) as u64) } else { None },
        };
        let seed = d.seed();
        let search = SearchParams {
            cost: if d.chance(opts.tip_cost) { Cost::Tip } else { Cost::Joint },
            walks: d.between(1, 20),
            walk_steps: d.between(10, 1000),
            walk_edges: d.between(1, 5),
            ..SearchParams::default()
        };
        let queries = (0..d.between(1, opts.max_queries))
            .map(|_| (draw_end(d, &arm, resolution_rad, true), draw_end(d, &arm, resolution_rad, false)))
            .collect();
        Scenario {
            arm,
            obstacles,
            cspace,
            roadmap,
            seed,
            search,
            queries,
            dense_step_rad: opts.dense_step_rad,
        }
    }
}

fn draw_arm(d: &mut impl Draw) -> Arm {
    match d.below(10) {
        0..=3 => Arm::sim(),
        4..=7 => Arm::lab(),
        _ => {
            let (l1, l2) = (d.range(0.2, 0.8), d.range(0.1, 0.6));
            let mut link = |length_m: f64| Link {
                length_m,
                width_m: d.range(0.01, 0.15),
                overhang_m: if d.chance(0.5) { d.range(0.0, 0.1) } else { 0.0 },
                height_m: 0.05,
                density_kg_m3: 1000.0,
            };
            let links = [link(l1), link(l2)];
            let mut limit = || (d.range(-179.0, -30.0).to_radians(), d.range(30.0, 180.0).to_radians());
            let ((lo1, hi1), (lo2, hi2)) = (limit(), limit());
            let limits = JointLimits { lo: JointPos::new(lo1, lo2), hi: JointPos::new(hi1, hi2) };
            Arm::new(ArmParams { links, limits }).unwrap_or_else(|_| Arm::preset(Preset::Sim))
        }
    }
}

/// A point of the plane at a distance of up to `r_max` from the base, in polar coordinates.
fn polar(d: &mut impl Draw, r_max: f64) -> [f64; 2] {
    let (r, a) = (d.range(0.0, r_max), d.range(-PI, PI));
    [r * a.cos(), r * a.sin()]
}

fn draw_obstacle(d: &mut impl Draw, arm: &Arm) -> ObstacleSpec {
    let reach = arm.reach_max_m() + 0.1;
    let lim = *arm.limits();
    match d.below(5) {
        0 => ObstacleSpec::Circle {
            name: None,
            center_m: polar(d, reach),
            radius_m: if d.chance(0.05) { d.range(1e-4, 5e-3) } else { d.range(0.005, 0.1) },
        },
        1 => ObstacleSpec::Rect {
            name: None,
            center_m: polar(d, reach),
            size_m: [d.range(0.01, 0.3), d.range(0.01, 0.2)],
            angle_deg: d.range(0.0, 180.0),
        },
        2 => {
            // star-shaped about a centre: simple when the angles differ
            let c = polar(d, reach);
            let k = d.between(3, 7);
            let mut angles: Vec<f64> = (0..k).map(|_| d.range(0.0, 2.0 * PI)).collect();
            angles.sort_by(f64::total_cmp);
            let mut vertices_m: Vec<[f64; 2]> = angles
                .iter()
                .map(|a| {
                    let r = d.range(0.02, 0.15);
                    [c[0] + r * a.cos(), c[1] + r * a.sin()]
                })
                .collect();
            if d.chance(0.3) {
                vertices_m.reverse(); // clockwise input is accepted
            }
            ObstacleSpec::Polygon { name: None, vertices_m }
        }
        3 => {
            // three tip contacts on a cylinder, as joint readings through IK
            let c = polar(d, reach);
            let r = d.range(0.02, 0.12);
            let a0 = d.range(-PI, PI);
            let mut joints_rad = Vec::with_capacity(3);
            for k in 0..3 {
                let a = a0 + k as f64 * d.range(0.3, 2.0);
                let p = Point2::new(c[0] + r * a.cos(), c[1] + r * a.sin());
                let q = match arm.ik_valid(p) {
                    Ok(s) if !s.is_empty() => s[d.below(s.len())],
                    // unreachable: any reading (validation may reject the three)
                    _ => JointPos::new(d.range(lim.lo.q1, lim.hi.q1), d.range(lim.lo.q2, lim.hi.q2)),
                };
                joints_rad.push([q.q1, q.q2]);
            }
            ObstacleSpec::TaughtCircle { name: None, joints_rad }
        }
        _ => {
            let min_rad = [d.range(lim.lo.q1, lim.hi.q1), d.range(lim.lo.q2, lim.hi.q2)];
            let max_rad = [min_rad[0] + d.range(0.05, 1.5), min_rad[1] + d.range(0.05, 1.5)];
            ObstacleSpec::JointBox { name: None, min_rad, max_rad }
        }
    }
}

/// A query end, resolved against the built C-space by [`End::resolve`].
#[derive(Clone, Copy, Debug)]
pub enum End {
    /// This configuration.
    At(JointPos),
    /// A point of a free cell: the one at fraction `pick` of the free cells in row-major order,
    /// displaced from its centre by `offset` (fractions of half a cell).
    Free {
        /// Which free cell, in `[0, 1]`.
        pick: f64,
        /// Displacement from the centre, each in `[−1, 1]` half cells.
        offset: [f64; 2],
    },
    /// The query's start moved by `dq1` along joint 1 (clamped to the limits).
    NearStart {
        /// Radians.
        dq1: f64,
    },
}

impl End {
    /// The configuration this end stands for (`start`: the query's resolved start).
    pub fn resolve(&self, cs: &CSpace, start: Option<JointPos>) -> JointPos {
        let lim = cs.limits();
        match *self {
            End::At(q) => q,
            End::Free { pick, offset } => {
                let [n1, n2] = cs.shape();
                let free = cs.free_count();
                if free == 0 {
                    return lim.lo;
                }
                let mut k = ((pick * free as f64) as usize).min(free - 1);
                let [i, j] = (0..n1 * n2)
                    .map(|c| [c / n2, c % n2])
                    .find(|&[i, j]| {
                        let f = cs.is_free_cell(i, j);
                        if f && k == 0 {
                            return true;
                        }
                        k -= usize::from(f);
                        false
                    })
                    .unwrap_or([0, 0]);
                let half = 0.5 * cs.resolution_rad();
                let c = cs.center(i, j) + JointPos::new(offset[0] * half, offset[1] * half);
                JointPos::new(c.q1.clamp(lim.lo.q1, lim.hi.q1), c.q2.clamp(lim.lo.q2, lim.hi.q2))
            }
            End::NearStart { dq1 } => {
                let s = start.unwrap_or(lim.lo);
                JointPos::new((s.q1 + dq1).clamp(lim.lo.q1, lim.hi.q1), s.q2)
            }
        }
    }
}

/// A query end (see the module doc); `is_start`: the query's start (else its goal).
fn draw_end(d: &mut impl Draw, arm: &Arm, step: f64, is_start: bool) -> End {
    let lim = arm.limits();
    let (lo, hi) = (<[f64; 2]>::from(lim.lo), <[f64; 2]>::from(lim.hi));
    let mut q = [d.range(lo[0], hi[0]), d.range(lo[1], hi[1])];
    let cells = |j: usize| ((hi[j] - lo[j]) / step).floor();
    match d.below(20) {
        0..=9 => {
            let pick = d.unit();
            return End::Free { pick, offset: [d.range(-1.0, 1.0), d.range(-1.0, 1.0)] };
        }
        10..=12 => {}
        13 => {
            // a cell centre (a roadmap node, often)
            for j in 0..2 {
                q[j] = lo[j] + d.range(0.0, cells(j)).round() * step;
            }
        }
        14 => {
            // on a cell boundary in one or both joints
            for j in 0..2 {
                if j == 0 || d.chance(0.5) {
                    q[j] = (lo[j] + (d.range(0.0, cells(j)).floor() + 0.5) * step).min(hi[j]);
                }
            }
        }
        15 | 16 => {
            // on a joint limit
            let j = d.below(2);
            q[j] = if d.chance(0.5) { hi[j] } else { lo[j] };
        }
        17 | 18 if !is_start => {
            // next to (or at) the start
            return End::NearStart { dq1: if d.chance(0.5) { d.range(-2.0, 2.0) * step } else { 0.0 } };
        }
        17 | 18 => {}
        _ => {
            // beyond a limit
            let j = d.below(2);
            let e = d.range(1e-9, 0.5);
            q[j] = if d.chance(0.5) { hi[j] + e } else { lo[j] - e };
        }
    }
    End::At(JointPos::from(q))
}

/// How a scene or one planner answer came out.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Class {
    /// The obstacles failed validation (e.g. a self-intersecting polygon).
    SceneRejected,
    /// A path from A* on the roadmap.
    FoundAstar,
    /// A path from the random walk on the roadmap.
    FoundWalk,
    /// A path from the grid planner.
    FoundGrid,
    /// Start or goal beyond the joint limits.
    BeyondLimits,
    /// Start or goal in collision by the exact geometry.
    InCollision,
    /// Start or goal free but in a blocked cell (within the certified bound).
    BlockedCell,
    /// No path exists at this resolution, and the grid planner agrees.
    Separated,
    /// The roadmap is too sparse (the grid planner has a path).
    TooSparse,
    /// The random walk failed where A* finds a path.
    WalkFailed,
}

impl fmt::Display for Class {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Class::SceneRejected => "scene rejected by validation (no queries run)",
            Class::FoundAstar => "found by A* (shortcut off/on)",
            Class::FoundWalk => "found by the random walk (shortcut off/on)",
            Class::FoundGrid => "found by the grid planner",
            Class::BeyondLimits => "start or goal beyond the joint limits",
            Class::InCollision => "start or goal in collision (exact geometry)",
            Class::BlockedCell => "start or goal in a blocked cell (within the certified bound)",
            Class::Separated => "no path exists, grid planner and flood fill agree",
            Class::TooSparse => "roadmap too sparse (the grid planner has a path)",
            Class::WalkFailed => "random walk failed (A* finds a path)",
        })
    }
}

/// Counts over many scenarios.
#[derive(Clone, Debug, Default)]
pub struct Tally {
    /// Scenarios audited.
    pub scenes: u64,
    /// Queries run (each with five planner runs).
    pub queries: u64,
    /// Planner answers.
    pub answers: u64,
    /// Scenes and answers by class.
    pub classes: BTreeMap<Class, u64>,
    /// Paths checked (returned paths and their pre-shortcut forms).
    pub paths_checked: u64,
    /// Configurations checked by the exact geometry along them.
    pub dense_checks: u64,
    /// Paths on uncertified C-spaces, checked by the grid only.
    pub grid_only_paths: u64,
    /// Returned paths that collide (must be 0).
    pub colliding: u64,
    /// Answers contradicting the grid planner or their own reason, or other broken checks (must
    /// be 0).
    pub disagreements: u64,
    /// The first violations, described.
    pub violations: Vec<String>,
}

impl Tally {
    fn add(&mut self, class: Class) {
        *self.classes.entry(class).or_default() += 1;
    }

    fn violation(&mut self, colliding: bool, what: String) {
        if colliding {
            self.colliding += 1;
        } else {
            self.disagreements += 1;
        }
        if self.violations.len() < 20 {
            self.violations.push(what);
        }
    }

    /// True when nothing collided and nothing disagreed.
    pub fn is_clean(&self) -> bool {
        self.colliding == 0 && self.disagreements == 0
    }

    /// The counts as a Markdown table.
    pub fn table(&self) -> String {
        let mut s = String::from("| what | count |\n|---|---:|\n");
        let mut row = |k: &dyn fmt::Display, v: u64| s.push_str(&format!("| {k} | {v} |\n"));
        row(&"scenes", self.scenes);
        row(&"queries", self.queries);
        row(&"planner answers (A*, A* + shortcut, walk, walk + shortcut, grid + shortcut)", self.answers);
        for (c, n) in &self.classes {
            row(c, *n);
        }
        row(&"paths checked (returned and pre-shortcut)", self.paths_checked);
        row(&"configurations checked densely by the exact geometry", self.dense_checks);
        if self.grid_only_paths > 0 {
            row(&"paths on uncertified grids (segment check only)", self.grid_only_paths);
        }
        row(&"**colliding paths**", self.colliding);
        row(&"**disagreements**", self.disagreements);
        s
    }
}

/// Builds the scenario's C-space and roadmap, runs every query with every method and checks the
/// answers (see the module doc); `label` names the scenario in violations.
pub fn audit(s: &Scenario, t: &mut Tally, label: &str) {
    t.scenes += 1;
    let Ok(obstacles) = Obstacles::from_specs(&s.arm, &s.obstacles, ".".as_ref()) else {
        t.add(Class::SceneRejected);
        return;
    };
    let cs = match CSpace::build(&s.arm, &obstacles, &s.cspace) {
        Ok(cs) => cs,
        Err(e) => return t.violation(false, format!("{label}: the C-space build failed: {e}")),
    };
    let mut rng = ChaCha8Rng::seed_from_u64(s.seed);
    let rm = match Roadmap::build(&cs, &s.roadmap, &mut rng) {
        Ok(rm) => rm,
        Err(e) => return t.violation(false, format!("{label}: the roadmap build failed: {e}")),
    };
    if let Some([u, v]) = rm.edges().iter().find(|&&[u, v]| !cs.segment_free(rm.node(u), rm.node(v))) {
        t.violation(false, format!("{label}: roadmap edge {u}–{v} is not free"));
    }
    for (k, (a, b)) in s.queries.iter().enumerate() {
        let a = a.resolve(&cs, None);
        let b = b.resolve(&cs, Some(a));
        t.queries += 1;
        let label = format!("{label}, query {k} from {a} to {b}");
        let params = |method, shortcut| SearchParams { method, shortcut, ..s.search };
        let reference = plan_grid(&cs, rm.metric(), a, b, &params(Method::Grid, false));
        if let Ok(p) = &reference {
            check_path(&cs, &rm, s, p, (a, b), t, &format!("{label} (grid planner, shortcut off)"));
        }
        let ends_ok = matches!(reference, Ok(_) | Err(NoPath::Separated { .. }));
        if ends_ok && reference.is_ok() != grid_connected(&cs, rm.metric(), a, b) {
            let says = if reference.is_ok() { "a path" } else { "none" };
            t.violation(
                false,
                format!("{label}: the grid planner finds {says}, the flood fill does not agree"),
            );
        }
        let mut raw_cost = [None; 2];
        for (method, shortcut) in [
            (Method::Astar, false),
            (Method::Astar, true),
            (Method::RandomWalk, false),
            (Method::RandomWalk, true),
            (Method::Grid, true),
        ] {
            t.answers += 1;
            let run =
                format!("{label} ({}, shortcut {})", method.as_str(), if shortcut { "on" } else { "off" });
            let answer = rm.query(&cs, a, b, &params(method, shortcut), &mut rng);
            match &answer {
                Ok(p) => {
                    t.add(match method {
                        Method::Astar => Class::FoundAstar,
                        Method::RandomWalk => Class::FoundWalk,
                        _ => Class::FoundGrid,
                    });
                    let source = match method {
                        Method::Astar => Source::Astar,
                        Method::RandomWalk => Source::RandomWalk,
                        _ => Source::Grid,
                    };
                    if p.source != source {
                        t.violation(false, format!("{run}: the path's source is {:?}", p.source));
                    }
                    check_path(&cs, &rm, s, p, (a, b), t, &run);
                    if reference.is_err() {
                        t.violation(false, format!("{run}: a path, but the grid planner says {reference:?}"));
                    }
                    if !shortcut {
                        raw_cost[usize::from(method == Method::RandomWalk)] = Some(cost(s, &rm, &p.raw));
                    }
                }
                Err(e) => {
                    let class = classify(e);
                    if let Some(c) = class {
                        t.add(c);
                    }
                    if let Some(problem) = check_reason(&cs, s, e, class, &reference) {
                        t.violation(false, format!("{run}: {problem}"));
                    }
                }
            }
        }
        if let [Some(astar), Some(walk)] = raw_cost
            && astar > walk * (1.0 + 1e-9) + 1e-12
        {
            t.violation(false, format!("{label}: A* ({astar}) is longer than the random walk ({walk})"));
        }
    }
}

fn classify(e: &NoPath) -> Option<Class> {
    Some(match e {
        NoPath::BeyondLimits { .. } => Class::BeyondLimits,
        NoPath::InCollision { .. } => Class::InCollision,
        NoPath::BlockedCell { .. } => Class::BlockedCell,
        NoPath::Separated { .. } => Class::Separated,
        NoPath::TooSparse { .. } => Class::TooSparse,
        NoPath::WalkFailed { .. } => Class::WalkFailed,
        _ => return None,
    })
}

/// Why the reason `e` is wrong, if it is.
fn check_reason(
    cs: &CSpace,
    s: &Scenario,
    e: &NoPath,
    class: Option<Class>,
    reference: &Result<PathPlan, NoPath>,
) -> Option<String> {
    let same_as_reference = || match reference {
        Err(r) if classify(r) == class => None,
        _ => Some(format!("says {e:?} but the grid planner says {reference:?}")),
    };
    match e {
        NoPath::BeyondLimits { q, .. } if s.arm.limits().contains(*q) => {
            Some(format!("says {q} is beyond the limits, but it is within them"))
        }
        NoPath::InCollision { q, .. } if is_free_exact(cs, *q) => {
            Some(format!("says {q} is in collision, but the exact geometry says it is free"))
        }
        NoPath::BlockedCell { q, .. } if cs.is_free(*q) => {
            Some(format!("says {q} is in a blocked cell, but the cell is free"))
        }
        NoPath::BeyondLimits { .. }
        | NoPath::InCollision { .. }
        | NoPath::BlockedCell { .. }
        | NoPath::Separated { .. } => same_as_reference(),
        NoPath::TooSparse { .. } | NoPath::WalkFailed { .. } => match reference {
            Ok(_) => None,
            Err(r) => Some(format!("says {e:?} but the grid planner finds no path ({r:?})")),
        },
        other => Some(format!("unexpected reason {other:?}")),
    }
}

/// The search cost of a polyline (the roadmap's metric, or the tip length).
fn cost(s: &Scenario, rm: &Roadmap, path: &[JointPos]) -> f64 {
    match s.search.cost {
        Cost::Joint => rm.metric().path_length(path),
        Cost::Tip => s.arm.tip_path_length(path),
    }
}

/// True when `q` is collision-free by the exact geometry: the links (`full-link`) or the tip
/// (`tip`, `tip-ik`) against the workspace obstacles with the margin (touching collides), and
/// outside every joint box.
pub fn is_free_exact(cs: &CSpace, q: JointPos) -> bool {
    let (checker, margin) = (cs.checker(), cs.params().margin_m);
    match cs.params().collision {
        CollisionMode::FullLink => checker.is_free_exact(q, margin),
        // distances are never negative: with a margin of −1 only joint boxes are contacts
        _ => checker.tip_clearance(q) > margin && checker.contacts(q, -1.0).is_empty(),
    }
}

/// The first configuration along `a`–`b` (steps of at most `step` in either joint, both ends
/// included) that is not free by the exact geometry, and the number of configurations checked.
pub fn dense_collision(cs: &CSpace, a: JointPos, b: JointPos, step: f64) -> (Option<JointPos>, u64) {
    let d = b - a;
    let n = (d.q1.abs().max(d.q2.abs()) / step).ceil().max(1.0) as usize;
    for k in 0..=n {
        let q = interpolate(a, b, k as f64 / n as f64);
        if !is_free_exact(cs, q) {
            return (Some(q), k as u64 + 1);
        }
    }
    (None, n as u64 + 1)
}

fn check_path(
    cs: &CSpace,
    rm: &Roadmap,
    s: &Scenario,
    p: &PathPlan,
    (a, b): (JointPos, JointPos),
    t: &mut Tally,
    run: &str,
) {
    let exact = cs.params().certified;
    // the ends exactly, or within the 1e-9 rad at which the planner takes two configurations
    // for one (a goal that close to the start or to a roadmap node is that configuration)
    let (first, last) = (p.waypoints.first(), p.waypoints.last());
    let at =
        |w: Option<&JointPos>, q: JointPos| w.is_some_and(|&w| w == q || rm.metric().distance(w, q) <= 1e-9);
    if !at(first, a) || !at(last, b) {
        t.violation(false, format!("{run}: the path runs from {first:?} to {last:?}"));
    }
    for (what, path) in [("path", &p.waypoints), ("pre-shortcut path", &p.raw)] {
        t.paths_checked += 1;
        if !exact {
            t.grid_only_paths += 1;
        }
        for (i, w) in path.windows(2).enumerate() {
            if !cs.segment_free(w[0], w[1]) {
                t.violation(
                    true,
                    format!("{run}: {what} segment {i} {} → {} fails the segment check", w[0], w[1]),
                );
                return;
            }
            if exact {
                let (hit, checked) = dense_collision(cs, w[0], w[1], s.dense_step_rad);
                t.dense_checks += checked;
                if let Some(q) = hit {
                    let c = cs.explain(q);
                    t.violation(
                        true,
                        format!("{run}: {what} segment {i} {} → {} collides at {q}: {c:?}", w[0], w[1]),
                    );
                    return;
                }
            }
        }
        if path.len() == 1 && exact && !is_free_exact(cs, path[0]) {
            t.violation(true, format!("{run}: the single-waypoint {what} collides"));
        }
    }
    let (short, long) = (cost(s, rm, &p.waypoints), cost(s, rm, &p.raw));
    if short > long * (1.0 + 1e-9) + 1e-12 {
        t.violation(false, format!("{run}: shortcutting lengthened the path from {long} to {short}"));
    }
}

/// Whether the 8-connected grid graph the grid planner searches joins `a` and `b`: a
/// breadth-first search over the free cells, each at its centre clamped to the joint limits (the
/// last row and column are centred beyond the upper limit when the step does not divide the
/// span), a move allowed when [`CSpace::segment_free`] accepts the segment between the two
/// points; `a` and `b` join the free cells around their own whose points they see, and each other
/// when they see each other or coincide (within 1e-9 rad by `metric`). Written independently of
/// the planner's A*.
pub fn grid_connected(cs: &CSpace, metric: &JointMetric, a: JointPos, b: JointPos) -> bool {
    if metric.distance(a, b) <= 1e-9 || cs.segment_free(a, b) {
        return true;
    }
    let [n1, n2] = cs.shape();
    let hi = cs.limits().hi;
    let point = |i: usize, j: usize| {
        let c = cs.center(i, j);
        JointPos::new(c.q1.min(hi.q1), c.q2.min(hi.q2))
    };
    let near = |i: usize, j: usize| {
        let rows = i.saturating_sub(1)..=(i + 1).min(n1 - 1);
        rows.flat_map(move |x| (j.saturating_sub(1)..=(j + 1).min(n2 - 1)).map(move |y| [x, y]))
    };
    let around = |q: JointPos| -> Vec<[usize; 2]> {
        let Some([i, j]) = cs.cell_of(q) else { return Vec::new() };
        near(i, j).filter(|&[x, y]| cs.is_free_cell(x, y) && cs.segment_free(q, point(x, y))).collect()
    };
    let mut seen = vec![false; n1 * n2];
    let mut queue = VecDeque::new();
    for [i, j] in around(a) {
        seen[i * n2 + j] = true;
        queue.push_back([i, j]);
    }
    while let Some([i, j]) = queue.pop_front() {
        let p = point(i, j);
        for [x, y] in near(i, j) {
            if !seen[x * n2 + y] && cs.is_free_cell(x, y) && cs.segment_free(p, point(x, y)) {
                seen[x * n2 + y] = true;
                queue.push_back([x, y]);
            }
        }
    }
    around(b).iter().any(|&[i, j]| seen[i * n2 + j])
}
