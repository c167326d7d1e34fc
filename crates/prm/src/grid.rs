//! The grid planner: A* on the C-space grid itself, the resolution-complete answer that decides
//! "no path at this resolution" and gives the optimum PRM paths are measured against.
//!
//! The graph: free cells, joined to their 8 neighbours (no wrap-around at the joint limits). A
//! move along an axis joins two free cells; a diagonal move passes exactly through the corner the
//! two cells share with the two side cells, so `cspace`'s closed supercover check accepts it only
//! when those side cells are free too: that is the rule here (a unit test checks it against
//! [`CSpace::segment_free`] on every diagonal of a cluttered grid). When the resolution does not
//! divide a joint's span, the last row (or column) of cells is centred beyond the upper limit:
//! those cells join the graph at their centres clamped to the limit, and every move to or beside
//! them is checked by [`CSpace::segment_free`] itself (a start or goal on the upper limit may have
//! no other way out). Start and goal join the cells around theirs (their own and the 8
//! neighbours) whose points they see along a free segment, and each other directly when that
//! segment is free. Costs: the joint-space metric, or the tip
//! path length (`Arm::tip_segment_length`); heuristics: the metric distance to the goal, or the
//! straight-line distance between the tips (never more than the tip path). The optimum is over
//! this graph: an 8-connected path is at most `1/cos 22.5° ≈ 1.082` times the shortest
//! continuous path through the same cells, so a shortcut roadmap path can come out shorter.

use twolink_cspace::{BAND_CLEARANCE_M, CSpace};
use twolink_kin::{Arm, JointMetric, JointPos};

use twolink_kin::interpolate;

use crate::End;
use crate::fine::fine_route;
use crate::nopath::NoPath;
use crate::path::{
    COINCIDE_RAD, CostToGo, PathPlan, SegmentCost, Source, check_config, check_segments, grid_certifies,
    segment_cost, segment_ok,
};
use crate::roadmap::usable_cells;
use crate::shortcut::shortcut;
use crate::spec::{Cost, SearchParams};

/// Plans on the C-space grid (see the module doc): the optimal 8-connected grid path for
/// `params.cost`, straight runs merged, then shortcut if `params.shortcut`; the one-waypoint path
/// `[start]` when start and goal coincide (within 1e-9 rad), as [`crate::Roadmap::query`] answers. `metric` is the
/// joint-space metric of the `joint` cost (a roadmap's, or `JointMetric::default()`).
///
/// # Errors
/// [`NoPath::BeyondLimits`], [`NoPath::InCollision`] or [`NoPath::BlockedCell`] for the start
/// or goal; [`NoPath::Separated`] when no grid path exists.
///
/// # Examples
/// ```
/// use twolink_cspace::{CSpace, CSpaceParams, ObstacleSpec, Obstacles};
/// use twolink_kin::{Arm, JointMetric, JointPos};
/// use twolink_prm::{NoPath, SearchParams, plan_grid};
///
/// let arm = Arm::sim();
/// // a wall in joint space from q2 = -3.06 up to 2.5: the way is over its top
/// let specs = [ObstacleSpec::JointBox { name: None, min_rad: [-0.2, -3.06], max_rad: [0.2, 2.5] }];
/// let obstacles = Obstacles::from_specs(&arm, &specs, ".".as_ref()).unwrap();
/// let cs = CSpace::build(&arm, &obstacles, &CSpaceParams::default()).unwrap();
/// let (a, b) = (JointPos::new(-1.0, 0.0), JointPos::new(1.0, 0.0));
/// let p = plan_grid(&cs, &JointMetric::default(), a, b, &SearchParams::default()).unwrap();
/// assert_eq!((p.waypoints[0], *p.waypoints.last().unwrap()), (a, b));
/// assert!(p.waypoints.iter().any(|q| q.q2 > 2.5));
/// assert!(p.joint_length_rad > 2.0 * (1.0f64 + 2.5 * 2.5).sqrt());
/// ```
pub fn plan_grid(
    cspace: &CSpace,
    metric: &JointMetric,
    start: JointPos,
    goal: JointPos,
    params: &SearchParams,
) -> Result<PathPlan, NoPath> {
    check_config(cspace, End::Start, start)?;
    check_config(cspace, End::Goal, goal)?;
    let arm = cspace.checker().arm();
    if metric.distance(start, goal) <= COINCIDE_RAD {
        // as `Roadmap::query` answers: even a free start no straight segment can leave is its own
        // path
        return finish(cspace, metric, arm, vec![start], params, Source::Grid);
    }
    let Some((raw, _)) = grid_route(cspace, metric, params.cost, start, goal)? else {
        return Err(NoPath::separated(cspace));
    };
    finish(cspace, metric, arm, raw, params, Source::Grid)
}

/// Shortcuts (if asked), checks and measures a found path.
pub(crate) fn finish(
    cspace: &CSpace,
    metric: &JointMetric,
    arm: &Arm,
    raw: Vec<JointPos>,
    params: &SearchParams,
    source: Source,
) -> Result<PathPlan, NoPath> {
    let waypoints = if params.shortcut {
        shortcut(cspace, &raw, &SegmentCost { cost: params.cost, metric, arm })
    } else {
        raw.clone()
    };
    // the planner never returns a colliding path: the exact check of what goes out
    check_segments(cspace, &waypoints)?;
    Ok(PathPlan::measured(arm, waypoints, raw, source))
}

/// The most repairs of a grid path that the exact check refuses (centre-tested or `tip-ik`
/// grids only) before the query is reported.
const MAX_REPAIRS: usize = 64;

/// The grid planner's route from `start` to `goal` (both exactly free): `Ok(Some((path,
/// cost)))`, `Ok(None)` when no grid path exists, or [`NoPath::Unrepaired`] when the paths of a
/// grid that does not certify its cells kept failing the exact check. On a certified grid every
/// move is proven by the supercover check and the search runs once; otherwise each found path is
/// checked exactly, the path cell nearest to where it collides is banned, and the search runs
/// again (at most [`MAX_REPAIRS`] times).
pub(crate) fn grid_route(
    cspace: &CSpace,
    metric: &JointMetric,
    cost: Cost,
    start: JointPos,
    goal: JointPos,
) -> Result<Option<(Vec<JointPos>, f64)>, NoPath> {
    let mut banned: Vec<usize> = Vec::new();
    let certifies = grid_certifies(cspace);
    if certifies {
        // the certified grid first; where it has no path, the band of cell centres along the
        // obstacles, then the blocked cells resolved by subdivision (`fine.rs`)
        if let Some((path, total, _)) = grid_path(cspace, metric, cost, start, goal, &banned, false)
            .or_else(|| grid_path(cspace, metric, cost, start, goal, &banned, true))
        {
            return Ok(Some((path, total)));
        }
        let arm = cspace.checker().arm();
        let to_go = CostToGo::new(cost, metric, arm, goal);
        let heuristic = |p: JointPos| to_go.at(p);
        let seg = |a: JointPos, b: JointPos| segment_cost(cost, metric, arm, a, b);
        return match fine_route(cspace, &seg, &heuristic, start, goal) {
            Ok(found) => Ok(Some(found)),
            Err(band) => Err(NoPath::Separated { resolution_rad: cspace.resolution_rad(), band: Some(band) }),
        };
    }
    for _ in 0..=MAX_REPAIRS {
        let Some((path, total, cells)) = grid_path(cspace, metric, cost, start, goal, &banned, false) else {
            return Ok(None);
        };
        let Some(stop) = path.windows(2).find_map(|w| cspace.segment_contact_exact(w[0], w[1])) else {
            return Ok(Some((path, total)));
        };
        let n2 = cspace.shape()[1];
        let Some(&worst) = cells.iter().min_by(|&&a, &&b| {
            let (pa, pb) = (cspace.point(a / n2, a % n2), cspace.point(b / n2, b % n2));
            metric.distance(pa, stop.at).total_cmp(&metric.distance(pb, stop.at))
        }) else {
            // the direct segment was accepted exactly: it cannot fail
            return Err(NoPath::Unrepaired { tries: banned.len(), at: stop.at });
        };
        banned.push(worst);
        banned.sort_unstable();
    }
    let at = interpolate(start, goal, 0.5);
    Err(NoPath::Unrepaired { tries: banned.len(), at })
}

/// The most rings of cells around a start or goal searched for cells it sees along an exactly
/// free segment (ring 1 is its own cell and the 8 around it; further rings only when the nearer
/// ones give none, e.g. for a configuration in the band the certified grid blocks).
pub(crate) const ATTACH_RINGS: usize = 8;

/// The free cells `q` sees along a free segment ([`segment_ok`]): the first ring around its cell
/// (up to [`ATTACH_RINGS`]) that has any, with the segment costs.
pub(crate) fn attach(
    cspace: &CSpace,
    q: JointPos,
    banned: &[usize],
    band: bool,
    seg: &impl Fn(JointPos, JointPos) -> f64,
) -> Vec<(usize, f64)> {
    let Some([i, j]) = cspace.cell_of(q) else { return Vec::new() };
    let [n1, n2] = cspace.shape();
    let mut v = Vec::new();
    for r in 1..=ATTACH_RINGS {
        let (a0, a1) = (i.saturating_sub(r), (i + r).min(n1 - 1));
        let (b0, b1) = (j.saturating_sub(r), (j + r).min(n2 - 1));
        for a in a0..=a1 {
            for b in b0..=b1 {
                let ring = a.abs_diff(i).max(b.abs_diff(j));
                if !(ring == r || (r == 1 && ring == 0)) {
                    continue;
                }
                let c = a * n2 + b;
                let node = cspace.is_free_cell(a, b) || (band && cspace.band_region(a, b).is_some());
                if !node || banned.binary_search(&c).is_ok() {
                    continue;
                }
                let p = cspace.point(a, b);
                if segment_ok(cspace, q, p) {
                    v.push((c, seg(q, p)));
                }
            }
        }
        if !v.is_empty() || (a0 == 0 && b0 == 0 && a1 == n1 - 1 && b1 == n2 - 1) {
            break;
        }
    }
    v
}

/// An entry of an A* open list (the grid search's, and the last stage's in `fine.rs`): least
/// `f` first, then the deeper (larger `g`), then the lower node (deterministic).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Open<N = u32> {
    pub(crate) f: f64,
    pub(crate) g: f64,
    pub(crate) cell: N,
}

impl<N: Ord> Eq for Open<N> {}

impl<N: Ord> Ord for Open<N> {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        o.f.total_cmp(&self.f).then_with(|| self.g.total_cmp(&o.g)).then_with(|| o.cell.cmp(&self.cell))
    }
}

impl<N: Ord> PartialOrd for Open<N> {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}

/// Per-thread search buffers, reused across queries: a cell's `g` and parent are valid only when
/// its stamp is the current search's (no clearing of 123 201 cells per query).
#[derive(Default)]
struct Scratch {
    stamp: Vec<u32>,
    g: Vec<f64>,
    parent: Vec<u32>,
    closed: Vec<u32>,
    now: u32,
    heap: std::collections::BinaryHeap<Open>,
}

thread_local! {
    static SCRATCH: std::cell::RefCell<Scratch> = std::cell::RefCell::new(Scratch::default());
}

/// The optimal grid path (start, cell points with straight runs merged, goal), its cost, and the
/// cells it passes, or `None` when the goal cannot be reached. Start and goal must be free;
/// `banned` (sorted) cells are treated as blocked.
pub(crate) fn grid_path(
    cspace: &CSpace,
    metric: &JointMetric,
    cost: Cost,
    start: JointPos,
    goal: JointPos,
    banned: &[usize],
    band: bool,
) -> Option<(Vec<JointPos>, f64, Vec<usize>)> {
    let arm = cspace.checker().arm();
    let [n1, n2] = cspace.shape();
    // cells from row m1 / column m2 on have their centres beyond the upper limit (see the module
    // doc): they join the graph at their centres clamped to the limits
    let [m1, m2] = usable_cells(cspace);
    let cells = n1 * n2;
    let goal_node = cells; // a virtual node
    let point = |c: usize| cspace.point(c / n2, c % n2);
    let seg = |a: JointPos, b: JointPos| segment_cost(cost, metric, arm, a, b);
    let sources = attach(cspace, start, banned, band, &seg);
    let direct = segment_ok(cspace, start, goal);
    // the cells that see the goal, sorted for a binary search, with the cost to the goal
    let mut targets: Vec<(usize, f64)> = attach(cspace, goal, banned, band, &seg);
    targets.sort_unstable_by_key(|t| t.0);
    if direct {
        let path = vec![start, goal];
        return Some((path, seg(start, goal), Vec::new()));
    }
    // different free regions: no grid path (labelled once per C-space)
    let region = |c: usize| {
        if band { cspace.band_region(c / n2, c % n2) } else { cspace.region(c / n2, c % n2) }
    };
    let mut goal_regions: Vec<u32> = targets.iter().filter_map(|t| region(t.0)).collect();
    goal_regions.sort_unstable();
    if !sources.iter().filter_map(|s| region(s.0)).any(|r| goal_regions.binary_search(&r).is_ok()) {
        return None;
    }
    let step = cspace.resolution_rad();
    let [w1, w2] = metric.weights();
    let (ax1, ax2) = (w1 * step, w2 * step);
    let diag = metric.distance(JointPos::ZERO, JointPos::new(step, step));
    // the octile distance in cells is the exact 8-connected cost in free space; to a continuous
    // goal reached by a straight segment from a target cell it may overestimate by at most
    // (octile − straight) of that last segment: subtract the largest such gap
    let octile = |d1: f64, d2: f64| {
        let (u, v) = (d1.abs() / step, d2.abs() / step);
        let k = u.min(v);
        k * diag + (u - k) * ax1 + (v - k) * ax2
    };
    // a move between clamped edge points costs its straight length, which can be less than the
    // octile distance of its displacement: with clamped cells the plain metric distance is the
    // heuristic
    let clamped = m1 < n1 || m2 < n2;
    let gap = targets
        .iter()
        .map(|t| {
            let d = point(t.0) - goal;
            octile(d.q1, d.q2) - metric.distance(point(t.0), goal)
        })
        .fold(0.0f64, f64::max);
    let to_go = CostToGo::new(cost, metric, arm, goal);
    let heuristic = |c: usize| -> f64 {
        let p = point(c);
        match cost {
            Cost::Joint if !clamped => {
                let d = p - goal;
                (octile(d.q1, d.q2) - gap).max(to_go.at(p))
            }
            _ => to_go.at(p),
        }
    };
    let is_banned = |c: usize| !banned.is_empty() && banned.binary_search(&c).is_ok();
    let free = |a: usize, b: usize| cspace.is_free_cell(a, b) && !is_banned(a * n2 + b);
    SCRATCH.with(|s| {
        let s = &mut *s.borrow_mut();
        if s.stamp.len() < cells + 1 {
            s.stamp = vec![0; cells + 1];
            s.g = vec![0.0; cells + 1];
            s.parent = vec![0; cells + 1];
            s.closed = vec![0; cells + 1];
            s.now = 0;
        }
        s.now = s.now.wrapping_add(1);
        if s.now == 0 {
            s.stamp.fill(0);
            s.closed.fill(0);
            s.now = 1;
        }
        let now = s.now;
        const NONE: u32 = u32::MAX;
        s.heap.clear();
        let Scratch { stamp, g, parent, closed, heap, .. } = s;
        macro_rules! relax {
            ($v:expr, $gv:expr, $from:expr) => {{
                let (v, gv): (usize, f64) = ($v, $gv);
                if stamp[v] != now || gv < g[v] {
                    stamp[v] = now;
                    g[v] = gv;
                    parent[v] = $from;
                    let h = if v == goal_node { 0.0 } else { heuristic(v) };
                    heap.push(Open { f: gv + h, g: gv, cell: v as u32 });
                }
            }};
        }
        for &(c, c0) in &sources {
            relax!(c, c0, NONE);
        }
        while let Some(Open { g: gu, cell, .. }) = heap.pop() {
            let c = cell as usize;
            if closed[c] == now || gu > g[c] {
                continue;
            }
            closed[c] = now;
            if c == goal_node {
                let mut nodes = vec![c];
                let mut x = c;
                while parent[x] != NONE {
                    x = parent[x] as usize;
                    nodes.push(x);
                }
                nodes.reverse();
                let mut path = vec![start];
                path.extend(nodes.iter().filter(|&&c| c != goal_node).map(|&c| point(c)));
                path.push(goal);
                let edge = |c: usize| c / n2 >= m1 || c % n2 >= m2;
                let cells_on: Vec<usize> = nodes.iter().copied().filter(|&c| c != goal_node).collect();
                return Some((merge_runs(&nodes, n2, path, edge), gu, cells_on));
            }
            if let Ok(k) = targets.binary_search_by_key(&c, |t| t.0) {
                relax!(goal_node, gu + targets[k].1, cell);
            }
            let (i, j) = (c / n2, c % n2);
            if band {
                // with the band: moves between free cells as below, any other move between
                // free or band cells when the exact check keeps it BAND_CLEARANCE_M clear
                let fc = cspace.is_free_cell(i, j);
                for a in i.saturating_sub(1)..=(i + 1).min(n1 - 1) {
                    for b in j.saturating_sub(1)..=(j + 1).min(n2 - 1) {
                        let d = a * n2 + b;
                        if d == c || is_banned(d) {
                            continue;
                        }
                        let fd = cspace.is_free_cell(a, b);
                        let ok = if fc && fd {
                            free_move(cspace, [m1, m2], i, j, a, b)
                        } else {
                            cspace.band_region(a, b).is_some()
                                && cspace.segment_clear_exact(point(c), point(d), BAND_CLEARANCE_M)
                        };
                        if ok {
                            relax!(d, gu + seg(point(c), point(d)), cell);
                        }
                    }
                }
                continue;
            }
            if i + 1 >= m1 || j + 1 >= m2 {
                // next to or in the clamped edge cells: every move checked as a segment
                for a in i.saturating_sub(1)..=(i + 1).min(n1 - 1) {
                    for b in j.saturating_sub(1)..=(j + 1).min(n2 - 1) {
                        let d = a * n2 + b;
                        if d != c && free(a, b) && segment_ok_grid(cspace, point(c), point(d)) {
                            relax!(d, gu + seg(point(c), point(d)), cell);
                        }
                    }
                }
                continue;
            }
            let (up_i, up_j, dn_i, dn_j) = (i + 1 < n1, j + 1 < n2, i > 0, j > 0);
            let (fi_up, fi_dn) = (up_i && free(i + 1, j), dn_i && free(i - 1, j));
            let (fj_up, fj_dn) = (up_j && free(i, j + 1), dn_j && free(i, j - 1));
            macro_rules! push {
                ($a:expr, $b:expr, $joint_cost:expr) => {{
                    let d = $a * n2 + $b;
                    let c_ab = match cost {
                        Cost::Joint => $joint_cost,
                        Cost::Tip => arm.tip_segment_length(point(c), point(d)),
                    };
                    relax!(d, gu + c_ab, cell);
                }};
            }
            if fi_up {
                push!(i + 1, j, ax1);
            }
            if fi_dn {
                push!(i - 1, j, ax1);
            }
            if fj_up {
                push!(i, j + 1, ax2);
            }
            if fj_dn {
                push!(i, j - 1, ax2);
            }
            // a diagonal needs both side cells free (the supercover through the shared corner)
            if fi_up && fj_up && free(i + 1, j + 1) {
                push!(i + 1, j + 1, diag);
            }
            if fi_up && fj_dn && free(i + 1, j - 1) {
                push!(i + 1, j - 1, diag);
            }
            if fi_dn && fj_up && free(i - 1, j + 1) {
                push!(i - 1, j + 1, diag);
            }
            if fi_dn && fj_dn && free(i - 1, j - 1) {
                push!(i - 1, j - 1, diag);
            }
        }
        None
    })
}

/// True when the grid graph joins the free cells `(i, j)` and `(a, b)` (8-neighbours; `m` the
/// usable cells): an axis move, or a diagonal whose two side cells are free too; next to the
/// clamped edge cells, the supercover check of the segment between their points.
pub(crate) fn free_move(cspace: &CSpace, m: [usize; 2], i: usize, j: usize, a: usize, b: usize) -> bool {
    let [m1, m2] = m;
    if i + 1 >= m1 || j + 1 >= m2 || a + 1 >= m1 || b + 1 >= m2 {
        cspace.segment_free(cspace.point(i, j), cspace.point(a, b))
    } else {
        a == i || b == j || (cspace.is_free_cell(a, j) && cspace.is_free_cell(i, b))
    }
}

/// A move between the points of two free cells next to the clamped edge: the grid's supercover
/// check (the move is part of the grid graph exactly when it accepts it).
fn segment_ok_grid(cspace: &CSpace, a: JointPos, b: JointPos) -> bool {
    cspace.segment_free(a, b)
}

/// Drops the interior points of straight runs of equal grid moves (the same geometric path);
/// `edge(c)`: cell `c` sits at its clamped centre, so a run through it is not straight.
fn merge_runs(
    nodes: &[usize],
    n2: usize,
    path: Vec<JointPos>,
    edge: impl Fn(usize) -> bool,
) -> Vec<JointPos> {
    // path = [start, point(nodes[0]), ..., point(nodes[m-2]), goal] where nodes[m-1] is the
    // goal node: a point k (1-based in path) is interior to a run when the moves into and out
    // of it are the same grid step
    let m = path.len();
    let cell = |k: usize| nodes[k - 1]; // path index k ∈ 1..m-1 ↔ nodes[k-1]
    let mut out = Vec::with_capacity(m);
    out.push(path[0]);
    for (k, &q) in path.iter().enumerate().take(m - 1).skip(1) {
        let interior = k >= 2 && k + 2 < m && {
            let (a, b, c) = (cell(k - 1), cell(k), cell(k + 1));
            let step = |x: usize, y: usize| {
                let (x, y) = (x as i64, y as i64);
                ((y / n2 as i64) - (x / n2 as i64), (y % n2 as i64) - (x % n2 as i64))
            };
            step(a, b) == step(b, c) && !(edge(a) || edge(b) || edge(c))
        };
        if !interior {
            out.push(q);
        }
    }
    out.push(path[m - 1]);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use twolink_cspace::{CSpaceParams, ObstacleSpec, Obstacles};

    fn cluttered() -> CSpace {
        let arm = Arm::sim();
        let mut specs = Vec::new();
        for k in 0..4 {
            let a = k as f64 * 1.6;
            specs.push(ObstacleSpec::Circle {
                name: None,
                center_m: [0.6 * a.cos(), 0.6 * a.sin()],
                radius_m: 0.05,
            });
        }
        let obstacles = Obstacles::from_specs(&arm, &specs, ".".as_ref()).unwrap();
        let params = CSpaceParams { resolution_rad: 3f64.to_radians(), ..Default::default() };
        CSpace::build(&arm, &obstacles, &params).unwrap()
    }

    #[test]
    fn diagonal_rule_is_the_supercover_check() {
        let cs = cluttered();
        let [n1, n2] = usable_cells(&cs);
        assert_eq!((cs.shape(), [n1, n2]), ([118, 118], [117, 117])); // 3° does not divide 350°
        let mut accepted = [0usize; 2];
        for i in 0..n1 - 1 {
            for j in 0..n2 {
                for dj in [-1i64, 1] {
                    let b = j as i64 + dj;
                    if b < 0 || b >= n2 as i64 {
                        continue;
                    }
                    let b = b as usize;
                    if !(cs.is_free_cell(i, j) && cs.is_free_cell(i + 1, b)) {
                        continue;
                    }
                    let rule = cs.is_free_cell(i + 1, j) && cs.is_free_cell(i, b);
                    let check = cs.segment_free(cs.center(i, j), cs.center(i + 1, b));
                    assert_eq!(rule, check, "diagonal ({i}, {j}) → ({}, {b})", i + 1);
                    accepted[usize::from(rule)] += 1;
                }
            }
        }
        // both outcomes occur on this grid
        assert!(accepted[0] > 0 && accepted[1] > 0, "{accepted:?}");
    }

    #[test]
    fn grid_path_is_optimal_against_dijkstra_and_free() {
        let cs = cluttered();
        let m = JointMetric::default();
        // from the folded-down corridor (q2 ≈ −2.8) across the circles' bands to q2 ≈ 2.8
        let (a, b) = (JointPos::new(-2.5, -2.8), JointPos::new(2.6, 2.8));
        assert!(cs.is_free(a) && cs.is_free(b) && !cs.segment_free(a, b));
        let (path, total, _) = grid_path(&cs, &m, Cost::Joint, a, b, &[], false).unwrap();
        // the merged path has the same length as the cost A* found
        assert!((m.path_length(&path) - total).abs() < 1e-9);
        assert!(path.windows(2).all(|w| cs.segment_free(w[0], w[1])));
        // an independent Dijkstra over the cells, moves accepted by cspace's segment check
        let [n1, n2] = usable_cells(&cs);
        let (sa, sb) = (cs.cell_of(a).unwrap(), cs.cell_of(b).unwrap());
        let mut dist = vec![f64::INFINITY; n1 * n2];
        // non-negative floats order like their bit patterns
        let mut heap = std::collections::BinaryHeap::new();
        let s0 = sa[0] * n2 + sa[1];
        dist[s0] = m.distance(a, cs.center(sa[0], sa[1]));
        heap.push(std::cmp::Reverse((dist[s0].to_bits(), s0)));
        while let Some(std::cmp::Reverse((d, u))) = heap.pop() {
            if f64::from_bits(d) > dist[u] {
                continue;
            }
            let (i, j) = (u / n2, u % n2);
            for (di, dj) in [(-1i64, -1i64), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)] {
                let (x, y) = (i as i64 + di, j as i64 + dj);
                if x < 0 || y < 0 || x >= n1 as i64 || y >= n2 as i64 {
                    continue;
                }
                let v = x as usize * n2 + y as usize;
                let (p, q) = (cs.center(i, j), cs.center(x as usize, y as usize));
                let dv = dist[u] + m.distance(p, q);
                if cs.is_free_cell(x as usize, y as usize) && cs.segment_free(p, q) && dv < dist[v] {
                    dist[v] = dv;
                    heap.push(std::cmp::Reverse((dv.to_bits(), v)));
                }
            }
        }
        let dijkstra = dist[sb[0] * n2 + sb[1]] + m.distance(cs.center(sb[0], sb[1]), b);
        // A* may also enter through a neighbour cell of the goal's: never worse
        assert!(
            total <= dijkstra + 1e-9 && total > dijkstra - 3.0 * cs.resolution_rad(),
            "{total} vs {dijkstra}"
        );
        let p = plan_grid(&cs, &m, a, b, &SearchParams { shortcut: false, ..Default::default() }).unwrap();
        assert!((p.joint_length_rad - total).abs() < 1e-9);
        let s = plan_grid(&cs, &m, a, b, &SearchParams::default()).unwrap();
        assert!(s.joint_length_rad <= total + 1e-12);
    }
}
