//! The checks every planner answer must pass, on the scenarios of `scenario.rs` (shared the same
//! way by the soak test and the `pipeline` fuzz target).
//!
//! [`audit`] runs each query with A* and the random walk (shortcut off and on) on the roadmap, with
//! A* falling back to the grid planner ([`Fallback::Grid`]), and with the grid planner, and checks:
//! - every returned path starts and ends at the query's ends (within the 1e-9 rad at which the
//!   planner takes two configurations for one), every segment of it (and of the path before
//!   shortcutting) passes the exact continuous check [`CSpace::segment_free_exact`], and, in
//!   both `certified` modes, every configuration along it at steps of at most `dense_step_rad`
//!   is free by the exact point geometry ([`twolink_cspace::Checker`], with the margin; the tip
//!   alone in `tip` and `tip-ik` mode): the independent reference;
//! - shortcutting never lengthens a path, and A* on the roadmap is never longer than the random
//!   walk on the same roadmap (both before shortcutting);
//! - each "no path" reason is true: beyond the limits, in collision by the exact geometry (a
//!   configuration that is exactly free is never refused, whatever its cell); "no path exists"
//!   only where the grid planner ([`plan_grid`]) finds none, "too sparse" and "walk failed" only
//!   where it finds one; with the grid fallback, a path exactly where the grid planner finds
//!   one; on a certified grid, the grid planner's yes/no agrees with an independent
//!   breadth-first search over the free cells, entered from the ends along exactly free
//!   segments; "the repairs gave up" only on a grid that does not certify its cells.
//!
//! A failed check is a *violation*: counted in the [`Tally`] with a description (the soak test
//! fails at the end if there is any; the fuzz target panics at once).

// Each user (the soak test, the fuzz target) uses a different part of this file.
#![allow(dead_code)]

use std::collections::{BTreeMap, VecDeque};
use std::fmt;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use twolink_cspace::{BAND_CLEARANCE_M, CSpace, CollisionMode, EXACT_EPS_M, Obstacles};
use twolink_kin::{JointMetric, JointPos, interpolate};
use twolink_prm::{Cost, Fallback, Method, NoPath, PathPlan, Roadmap, SearchParams, Source, plan_grid};

use crate::scenario::Scenario;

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
    /// A path from the grid planner after A* on the roadmap found none ([`Fallback::Grid`]).
    FoundFallback,
    /// Start or goal beyond the joint limits.
    BeyondLimits,
    /// Start or goal in collision by the exact geometry.
    InCollision,
    /// Start or goal free but in a blocked cell (no longer said: such ends are planned from).
    BlockedCell,
    /// A centre-tested or `tip-ik` grid whose paths kept failing the exact check.
    Unrepaired,
    /// A roadmap path where the grid planner has none (an end joined through the band).
    ThroughBand,
    /// A grid planner path through the squares of resolved blocked cells, where the flood fill
    /// over cells and cell centres finds none (the path is checked densely like every other).
    ThroughSquares,
    /// No path exists at this resolution, and the grid planner agrees.
    Separated,
    /// As `Separated`, and proven to keep no path with the band's clearance.
    SeparatedProven,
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
            Class::FoundFallback => "found by the grid fallback after A* found none",
            Class::BeyondLimits => "start or goal beyond the joint limits",
            Class::InCollision => "start or goal in collision (exact geometry)",
            Class::BlockedCell => "start or goal in a blocked cell (within the certified bound)",
            Class::Unrepaired => "uncertified grid: paths kept failing the exact check",
            Class::ThroughBand => "roadmap path where the grid has none (an end joined through the band)",
            Class::ThroughSquares => "grid path through resolved squares, none through cells and centres",
            Class::Separated => "no path exists, grid planner and flood fill agree",
            Class::SeparatedProven => "of them proven: no path keeps the band's clearance",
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
    /// Queries run (each with six planner runs).
    pub queries: u64,
    /// Planner answers.
    pub answers: u64,
    /// Scenes and answers by class.
    pub classes: BTreeMap<Class, u64>,
    /// Paths checked (returned paths and their pre-shortcut forms).
    pub paths_checked: u64,
    /// Configurations checked by the exact geometry along them.
    pub dense_checks: u64,
    /// Paths on uncertified C-spaces (checked exactly and densely like the others).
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
        row(
            &"planner answers (A*, A* + shortcut, walk, walk + shortcut, A* + shortcut + grid fallback, grid + shortcut)",
            self.answers,
        );
        for (c, n) in &self.classes {
            row(c, *n);
        }
        row(&"paths checked (returned and pre-shortcut)", self.paths_checked);
        row(&"configurations checked densely by the exact geometry", self.dense_checks);
        if self.grid_only_paths > 0 {
            row(&"of them on uncertified grids", self.grid_only_paths);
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
        let params =
            |method, shortcut| SearchParams { method, shortcut, fallback: Fallback::None, ..s.search };
        let reference = plan_grid(&cs, rm.metric(), a, b, &params(Method::Grid, false));
        if let Ok(p) = &reference {
            check_path(&cs, &rm, s, p, (a, b), t, &format!("{label} (grid planner, shortcut off)"));
        }
        let ends_ok = matches!(reference, Ok(_) | Err(NoPath::Separated { .. }));
        let certifies = cs.grid_certifies();
        if certifies && ends_ok {
            // the flood fill over cells and cell centres: where it finds a path, so must the
            // grid planner; the planner may find more through the squares of resolved blocked
            // cells (narrower than a cell)
            match (reference.is_ok(), grid_connected(&cs, rm.metric(), a, b)) {
                (false, true) => t.violation(
                    false,
                    format!("{label}: the grid planner finds none, the flood fill finds a path"),
                ),
                (true, false) => t.add(Class::ThroughSquares),
                _ => {}
            }
        }
        let mut raw_cost = [None; 2];
        for (method, shortcut, fallback) in [
            (Method::Astar, false, Fallback::None),
            (Method::Astar, true, Fallback::None),
            (Method::RandomWalk, false, Fallback::None),
            (Method::RandomWalk, true, Fallback::None),
            (Method::Astar, true, Fallback::Grid),
            (Method::Grid, true, Fallback::None),
        ] {
            t.answers += 1;
            let run = format!(
                "{label} ({}, shortcut {}, fallback {})",
                method.as_str(),
                if shortcut { "on" } else { "off" },
                fallback.as_str()
            );
            let answer =
                rm.query(&cs, a, b, &SearchParams { fallback, ..params(method, shortcut) }, &mut rng);
            match &answer {
                Ok(p) => {
                    let (class, source) = match method {
                        Method::Astar if fallback == Fallback::Grid && p.source == Source::Grid => {
                            (Class::FoundFallback, Source::Grid)
                        }
                        // an end in the band: the exact-space planner's path when shorter
                        Method::Astar if fallback == Fallback::Grid && p.source == Source::Direct => {
                            (Class::FoundFallback, Source::Direct)
                        }
                        Method::Astar => (Class::FoundAstar, Source::Astar),
                        Method::RandomWalk => (Class::FoundWalk, Source::RandomWalk),
                        _ => (Class::FoundGrid, Source::Grid),
                    };
                    t.add(class);
                    if p.source != source {
                        t.violation(false, format!("{run}: the path's source is {:?}", p.source));
                    }
                    check_path(&cs, &rm, s, p, (a, b), t, &run);
                    // a roadmap path where the grid planner has none: allowed only when an end
                    // joins the roadmap along an exact segment through the band of blocked cells
                    // (the path is checked exactly above); never for the grid planner itself
                    if let Err(r) = &reference
                        && (method == Method::Grid || !matches!(r, NoPath::Separated { .. }))
                    {
                        t.violation(false, format!("{run}: a path, but the grid planner says {r:?}"));
                    } else if reference.is_err() {
                        t.add(Class::ThroughBand);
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
                    if let NoPath::Separated { band: Some(b), .. } = e
                        && b.proven
                    {
                        t.add(Class::SeparatedProven);
                    }
                    if fallback == Fallback::Grid && reference.is_ok() {
                        t.violation(false, format!("{run}: says {e:?} though the grid planner has a path"));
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
        NoPath::Unrepaired { .. } => Class::Unrepaired,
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
        NoPath::BlockedCell { q, .. } => {
            Some(format!("says {q} is in a blocked cell: exactly free ends are never refused"))
        }
        NoPath::Unrepaired { .. } if cs.grid_certifies() => {
            Some("says the repairs gave up on a certified grid".to_string())
        }
        NoPath::Unrepaired { .. } => None,
        NoPath::BeyondLimits { .. } | NoPath::InCollision { .. } | NoPath::Separated { .. } => {
            same_as_reference()
        }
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
    let uncertified = !cs.params().certified;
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
        if uncertified {
            t.grid_only_paths += 1;
        }
        for (i, w) in path.windows(2).enumerate() {
            if !cs.segment_free_exact(w[0], w[1]) {
                t.violation(
                    true,
                    format!("{run}: {what} segment {i} {} → {} fails the exact segment check", w[0], w[1]),
                );
                return;
            }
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
        if path.len() == 1 && !is_free_exact(cs, path[0]) {
            t.violation(true, format!("{run}: the single-waypoint {what} collides"));
        }
    }
    let (short, long) = (cost(s, rm, &p.waypoints), cost(s, rm, &p.raw));
    if short > long * (1.0 + 1e-9) + 1e-12 {
        t.violation(false, format!("{run}: shortcutting lengthened the path from {long} to {short}"));
    }
}

/// Whether the graph the grid planner searches joins `a` and `b`, by a breadth-first search
/// written independently of the planner's A*: first over the free cells, each at its centre
/// clamped to the joint limits (the last row and column are centred beyond the upper limit when
/// the step does not divide the span), a move allowed when [`CSpace::segment_free`] accepts the
/// segment between the two points; then, when that finds no path, again with the band: blocked
/// cells whose point keeps [`BAND_CLEARANCE_M`] from the obstacles (the exact clearance, less
/// the margin), where a move touching a band cell must keep that clearance along its segment
/// ([`CSpace::segment_clear_exact`]). `a` and `b` join the nodes whose points they see along an
/// exactly free segment ([`CSpace::segment_free_exact`]) in the nearest ring around their own
/// cell (up to 8 rings out) that has any, and each other when they see each other or coincide
/// (within 1e-9 rad by `metric`).
pub fn grid_connected(cs: &CSpace, metric: &JointMetric, a: JointPos, b: JointPos) -> bool {
    if metric.distance(a, b) <= 1e-9 || cs.segment_free_exact(a, b) {
        return true;
    }
    bfs(cs, a, b, false) || bfs(cs, a, b, true)
}

fn bfs(cs: &CSpace, a: JointPos, b: JointPos, band: bool) -> bool {
    let [n1, n2] = cs.shape();
    let hi = cs.limits().hi;
    let point = |i: usize, j: usize| {
        let c = cs.center(i, j);
        JointPos::new(c.q1.min(hi.q1), c.q2.min(hi.q2))
    };
    let is_band = |i: usize, j: usize| {
        band && !cs.is_free_cell(i, j) && {
            let p = point(i, j);
            crate::scenario::exact_slack(cs, p) > BAND_CLEARANCE_M + EXACT_EPS_M
        }
    };
    let node = |i: usize, j: usize| cs.is_free_cell(i, j) || is_band(i, j);
    let near = |i: usize, j: usize| {
        let rows = i.saturating_sub(1)..=(i + 1).min(n1 - 1);
        rows.flat_map(move |x| (j.saturating_sub(1)..=(j + 1).min(n2 - 1)).map(move |y| [x, y]))
    };
    let around = |q: JointPos| -> Vec<[usize; 2]> {
        let Some([i, j]) = cs.cell_of(q) else { return Vec::new() };
        for r in 1..=8usize {
            let v: Vec<[usize; 2]> = (i.saturating_sub(r)..=(i + r).min(n1 - 1))
                .flat_map(|x| (j.saturating_sub(r)..=(j + r).min(n2 - 1)).map(move |y| [x, y]))
                .filter(|&[x, y]| x.abs_diff(i).max(y.abs_diff(j)) == r || (r == 1 && x == i && y == j))
                .filter(|&[x, y]| node(x, y) && cs.segment_free_exact(q, point(x, y)))
                .collect();
            if !v.is_empty() {
                return v;
            }
        }
        Vec::new()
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
            if seen[x * n2 + y] || !node(x, y) {
                continue;
            }
            let ok = if cs.is_free_cell(i, j) && cs.is_free_cell(x, y) {
                cs.segment_free(p, point(x, y))
            } else {
                cs.segment_clear_exact(p, point(x, y), BAND_CLEARANCE_M)
            };
            if ok {
                seen[x * n2 + y] = true;
                queue.push_back([x, y]);
            }
        }
    }
    around(b).iter().any(|&[i, j]| seen[i * n2 + j])
}
