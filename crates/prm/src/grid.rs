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

use twolink_cspace::CSpace;
use twolink_kin::{Arm, JointMetric, JointPos};

use crate::End;
use crate::nopath::NoPath;
use crate::path::{COINCIDE_RAD, PathPlan, Source, check_config, check_segments, segment_cost};
use crate::roadmap::usable_cells;
use crate::search::astar;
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
        // as `Roadmap::query` answers: even a free start on the edge of a blocked cell, which no
        // straight segment can leave, is its own path
        return finish(cspace, metric, arm, vec![start], params, Source::Grid);
    }
    let Some((raw, _)) = grid_path(cspace, metric, params.cost, start, goal) else {
        return Err(NoPath::Separated { resolution_rad: cspace.resolution_rad() });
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
        shortcut(cspace, &raw, |a, b| segment_cost(params.cost, metric, arm, a, b))
    } else {
        raw.clone()
    };
    // the planner never returns a colliding path: check again what goes out
    check_segments(cspace, &raw)?;
    check_segments(cspace, &waypoints)?;
    Ok(PathPlan::measured(arm, waypoints, raw, source))
}

/// The optimal grid path (start, cell points with straight runs merged, goal) and its cost, or
/// `None` when the goal cannot be reached. Start and goal must be free.
pub(crate) fn grid_path(
    cspace: &CSpace,
    metric: &JointMetric,
    cost: Cost,
    start: JointPos,
    goal: JointPos,
) -> Option<(Vec<JointPos>, f64)> {
    let arm = cspace.checker().arm();
    let [n1, n2] = cspace.shape();
    // cells from row m1 / column m2 on have their centres beyond the upper limit (see the module
    // doc): they join the graph at their centres clamped to the limits
    let [m1, m2] = usable_cells(cspace);
    let cells = n1 * n2;
    let goal_node = cells; // a virtual node
    let hi = cspace.limits().hi;
    let point = |c: usize| {
        let q = cspace.center(c / n2, c % n2);
        JointPos::new(q.q1.min(hi.q1), q.q2.min(hi.q2))
    };
    let seg = |a: JointPos, b: JointPos| segment_cost(cost, metric, arm, a, b);
    let around = |q: JointPos| -> Vec<(usize, f64)> {
        let Some([i, j]) = cspace.cell_of(q) else { return Vec::new() };
        let mut v = Vec::new();
        for a in i.saturating_sub(1)..=(i + 1).min(n1 - 1) {
            for b in j.saturating_sub(1)..=(j + 1).min(n2 - 1) {
                let p = point(a * n2 + b);
                if cspace.is_free_cell(a, b) && cspace.segment_free(q, p) {
                    v.push((a * n2 + b, seg(q, p)));
                }
            }
        }
        v
    };
    let mut sources = around(start);
    if cspace.segment_free(start, goal) {
        sources.push((goal_node, seg(start, goal)));
    }
    // the cells that see the goal, sorted for a binary search, with the cost to the goal
    let mut targets: Vec<(usize, f64)> =
        around(goal).into_iter().map(|(c, _)| (c, seg(point(c), goal))).collect();
    targets.sort_unstable_by_key(|t| t.0);
    let step = cspace.resolution_rad();
    let axis = [
        metric.distance(JointPos::ZERO, JointPos::new(step, 0.0)),
        metric.distance(JointPos::ZERO, JointPos::new(0.0, step)),
    ];
    let diag = metric.distance(JointPos::ZERO, JointPos::new(step, step));
    let goal_tip = arm.tip(goal);
    let heuristic = |c: usize| -> f64 {
        if c == goal_node {
            return 0.0;
        }
        match cost {
            Cost::Joint => metric.distance(point(c), goal),
            Cost::Tip => (arm.tip(point(c)) - goal_tip).norm(),
        }
    };
    let successors = |c: usize, out: &mut Vec<(usize, f64)>| {
        if c == goal_node {
            return;
        }
        if let Ok(k) = targets.binary_search_by_key(&c, |t| t.0) {
            out.push((goal_node, targets[k].1));
        }
        let (i, j) = (c / n2, c % n2);
        if i + 1 >= m1 || j + 1 >= m2 {
            // next to or in the clamped edge cells: every move checked as a segment
            for a in i.saturating_sub(1)..=(i + 1).min(n1 - 1) {
                for b in j.saturating_sub(1)..=(j + 1).min(n2 - 1) {
                    let d = a * n2 + b;
                    if d != c && cspace.is_free_cell(a, b) && cspace.segment_free(point(c), point(d)) {
                        out.push((d, seg(point(c), point(d))));
                    }
                }
            }
            return;
        }
        let free = |a: usize, b: usize| cspace.is_free_cell(a, b);
        let up_i = i + 1 < n1;
        let up_j = j + 1 < n2;
        let (dn_i, dn_j) = (i > 0, j > 0);
        let (fi_up, fi_dn) = (up_i && free(i + 1, j), dn_i && free(i - 1, j));
        let (fj_up, fj_dn) = (up_j && free(i, j + 1), dn_j && free(i, j - 1));
        let mut push = |a: usize, b: usize, joint_cost: f64| {
            let d = a * n2 + b;
            let c_ab = match cost {
                Cost::Joint => joint_cost,
                Cost::Tip => arm.tip_segment_length(point(c), point(d)),
            };
            out.push((d, c_ab));
        };
        if fi_up {
            push(i + 1, j, axis[0]);
        }
        if fi_dn {
            push(i - 1, j, axis[0]);
        }
        if fj_up {
            push(i, j + 1, axis[1]);
        }
        if fj_dn {
            push(i, j - 1, axis[1]);
        }
        // a diagonal needs both side cells free (the supercover through the shared corner)
        if fi_up && fj_up && free(i + 1, j + 1) {
            push(i + 1, j + 1, diag);
        }
        if fi_up && fj_dn && free(i + 1, j - 1) {
            push(i + 1, j - 1, diag);
        }
        if fi_dn && fj_up && free(i - 1, j + 1) {
            push(i - 1, j + 1, diag);
        }
        if fi_dn && fj_dn && free(i - 1, j - 1) {
            push(i - 1, j - 1, diag);
        }
    };
    let (nodes, total) = astar(cells + 1, &sources, successors, heuristic, goal_node)?;
    let mut path = vec![start];
    path.extend(nodes.iter().filter(|&&c| c != goal_node).map(|&c| point(c)));
    path.push(goal);
    let edge = |c: usize| c / n2 >= m1 || c % n2 >= m2;
    Some((merge_runs(&nodes, n2, path, edge), total))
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
        let (path, total) = grid_path(&cs, &m, Cost::Joint, a, b).unwrap();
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
