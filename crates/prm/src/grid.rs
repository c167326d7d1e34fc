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
    COINCIDE_RAD, CostToGo, PathPlan, Proven, SegmentCost, Source, check_config, check_segments_but,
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
        return finish(cspace, metric, arm, vec![start], params, Source::Grid, Proven::default());
    }
    let Some((raw, _)) = grid_route(cspace, metric, params.cost, start, goal)? else {
        return Err(NoPath::separated(cspace));
    };
    finish(cspace, metric, arm, raw, params, Source::Grid, Proven::default())
}

/// Shortcuts (if asked), checks and measures a found path. `given`: segments of `raw` the exact
/// check proved free before (see [`shortcut`]).
pub(crate) fn finish(
    cspace: &CSpace,
    metric: &JointMetric,
    arm: &Arm,
    raw: Vec<JointPos>,
    params: &SearchParams,
    source: Source,
    given: Proven,
) -> Result<PathPlan, NoPath> {
    let (waypoints, proven) = if params.shortcut {
        shortcut(cspace, &raw, &SegmentCost { cost: params.cost, metric, arm }, given)
    } else {
        (raw.clone(), given)
    };
    // the planner never returns a colliding path: the exact check of what goes out (once per
    // segment: the shortcut's exact checks count)
    check_segments_but(cspace, &waypoints, &proven)?;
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
    let certifies = cspace.grid_certifies();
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
    /// `now` on the cells that see the goal (a jump stops on them)
    mark: Vec<u32>,
    /// The free cells by rows and by columns less the banned cells, for the jump-point search's
    /// scans when cells are banned.
    rows: Vec<u64>,
    cols: Vec<u64>,
    now: u32,
    heap: std::collections::BinaryHeap<Open>,
}

thread_local! {
    static SCRATCH: std::cell::RefCell<Scratch> = std::cell::RefCell::new(Scratch::default());
}

/// The optimal grid path (start, cell points with straight runs merged, goal), its cost, and the
/// cells it passes, or `None` when the goal cannot be reached. Start and goal must be free;
/// `banned` (sorted) cells are treated as blocked.
///
/// With the joint cost and without the band, the search is a jump-point search (Harabor and
/// Grastien, with the rule that a diagonal cuts no corner): A* over the cells where a straight
/// or diagonal run of free cells turns, found by scanning the runs instead of queueing every cell
/// on them. It returns a path of the same cost as plain A* over every cell (moves of equal cost
/// in another order are pruned, never a cheaper one; a unit test checks the costs against plain
/// A* on random grids). Cells next to the clamped edge, and the cells that see the goal, end
/// every jump and are expanded in all directions; the tip cost, whose moves differ in cost from
/// cell to cell, and the band keep plain A*.
pub(crate) fn grid_path(
    cspace: &CSpace,
    metric: &JointMetric,
    cost: Cost,
    start: JointPos,
    goal: JointPos,
    banned: &[usize],
    band: bool,
) -> Option<(Vec<JointPos>, f64, Vec<usize>)> {
    let jumps = cost == Cost::Joint && !band;
    grid_search(cspace, metric, cost, start, goal, banned, band, jumps)
}

/// The tip cost's bound to `goal` at every cell's point ([`CSpace::point`]): the distance from
/// the tip to the goal's tip, separated. Joint 1 turns the arm rigidly, so
/// `|tip(q1, q2) − g| = |link1_from_world(q1)·g − tip(0, q2)|` (at q1 = 0 link 1's frame is the
/// world's): the goal's tip in link 1's frame is kept per row, `tip(0, q2)` per column.
struct TipBound {
    rows: Vec<[f64; 2]>,
    cols: Vec<[f64; 2]>,
}

impl TipBound {
    fn new(cspace: &CSpace, goal: JointPos) -> TipBound {
        let arm = cspace.checker().arm();
        let [n1, n2] = cspace.shape();
        let g = arm.tip(goal);
        let rows = (0..n1)
            .map(|i| {
                let poses = arm.link_poses(JointPos::new(cspace.point(i, 0).q1, 0.0));
                let g1 = poses.world_from_link1.inverse_transform_point(&g);
                [g1.x, g1.y]
            })
            .collect();
        let cols = (0..n2)
            .map(|j| {
                let t = arm.tip(JointPos::new(0.0, cspace.point(0, j).q2));
                [t.x, t.y]
            })
            .collect();
        TipBound { rows, cols }
    }

    /// The bound at cell `(i, j)`'s point.
    #[inline]
    fn at(&self, i: usize, j: usize) -> f64 {
        let ([x, y], [u, v]) = (self.cols[j], self.rows[i]);
        ((x - u) * (x - u) + (y - v) * (y - v)).sqrt()
    }
}

/// The 8 moves of a cell, `(Δi, Δj)` in cells: the axis moves, then the diagonals.
const MOVES: [(isize, isize); 8] = [(1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1)];

/// [`grid_path`] with the jump-point search on (`jumps`, joint cost only) or off.
#[allow(clippy::too_many_arguments)]
fn grid_search(
    cspace: &CSpace,
    metric: &JointMetric,
    cost: Cost,
    start: JointPos,
    goal: JointPos,
    banned: &[usize],
    band: bool,
    jumps: bool,
) -> Option<(Vec<JointPos>, f64, Vec<usize>)> {
    debug_assert!(!jumps || (cost == Cost::Joint && !band));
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
    let tip_bound = (cost == Cost::Tip).then(|| TipBound::new(cspace, goal));
    let heuristic = |c: usize| -> f64 {
        match cost {
            Cost::Joint if !clamped => {
                let p = point(c);
                let d = p - goal;
                (octile(d.q1, d.q2) - gap).max(to_go.at(p))
            }
            Cost::Joint => to_go.at(point(c)),
            Cost::Tip => tip_bound.as_ref().map_or_else(|| to_go.at(point(c)), |b| b.at(c / n2, c % n2)),
        }
    };
    // the tip cost of each move between regular cells, by column and direction (`MOVES`): a
    // straight joint move's tip path length depends on q2 and the move alone, since joint 1 turns
    // the whole arm rigidly (`Arm::tip_segment_length` of the same move one row over is the same
    // integral), so one row of moves serves every row
    let tip_moves: Vec<[f64; 8]> = if cost == Cost::Tip {
        (0..m2)
            .map(|j| {
                let a = cspace.center(0, j);
                MOVES.map(|(di, dj)| {
                    arm.tip_segment_length(a, a + JointPos::new(di as f64 * step, dj as f64 * step))
                })
            })
            .collect()
    } else {
        Vec::new()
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
            s.mark = vec![0; cells + 1];
            s.now = 0;
        }
        s.now = s.now.wrapping_add(1);
        if s.now == 0 {
            s.stamp.fill(0);
            s.closed.fill(0);
            s.mark.fill(0);
            s.now = 1;
        }
        let now = s.now;
        const NONE: u32 = u32::MAX;
        s.heap.clear();
        let Scratch { stamp, g, parent, closed, mark, rows, cols, heap, .. } = s;
        for &(c, _) in &targets {
            mark[c] = now;
        }
        let mark = &*mark;
        let (rows, cols) = if jumps && banned.is_empty() {
            let ((r, wr), (k, wc)) = (cspace.free_bits_by_row(), cspace.free_bits_by_column());
            (Lines { bits: r, words: wr, count: n1 }, Lines { bits: k, words: wc, count: n2 })
        } else if jumps {
            // a copy without the banned cells
            let ((r, wr), (k, wc)) = (cspace.free_bits_by_row(), cspace.free_bits_by_column());
            rows.clear();
            rows.extend_from_slice(r);
            cols.clear();
            cols.extend_from_slice(k);
            for &c in banned {
                let (i, j) = (c / n2, c % n2);
                rows[i * wr + j / 64] &= !(1u64 << (j % 64));
                cols[j * wc + i / 64] &= !(1u64 << (i % 64));
            }
            (Lines { bits: &rows[..], words: wr, count: n1 }, Lines { bits: &cols[..], words: wc, count: n2 })
        } else {
            (Lines::EMPTY, Lines::EMPTY)
        };
        // the cells that see the goal, and their bounding box [i0, i1, j0, j1]
        let seen_cells: Vec<(isize, isize)> =
            targets.iter().map(|t| ((t.0 / n2) as isize, (t.0 % n2) as isize)).collect();
        let seen_box =
            seen_cells.iter().fold([isize::MAX, isize::MIN, isize::MAX, isize::MIN], |b, &(i, j)| {
                [b[0].min(i), b[1].max(i), b[2].min(j), b[3].max(j)]
            });
        // the jump-point search (`jumps`), on the cells whose 3 × 3 neighbourhood follows the
        // axis / diagonal rule: `open` a free cell in the grid (not banned), `regular` a cell
        // whose neighbours all lie in the usable cells, `stops` a cell a jump ends on
        let open = |i: isize, j: isize| i >= 0 && j >= 0 && rows.bit(i as usize, j as usize);
        let regular = |i: usize, j: usize| i + 2 < m1 && j + 2 < m2;
        let stops = |i: isize, j: isize| {
            let (a, b) = (i as usize, j as usize);
            !regular(a, b) || mark[a * n2 + b] == now
        };
        // a straight jump from the regular cell (i, j) along (di, dj): the first cell with a
        // forced neighbour (a free side cell whose cell behind is blocked), past the regular
        // cells or seeing the goal, or None at a blocked cell (scanned a word at a time)
        let straight = |i: isize, j: isize, di: isize, dj: isize| -> Option<(isize, isize)> {
            let (line, across, at, from, up, limit) = if dj != 0 {
                (&rows, i, j, j as usize, dj > 0, m2.saturating_sub(2))
            } else {
                (&cols, j, i, i as usize, di > 0, m1.saturating_sub(2))
            };
            let k = across as usize;
            let sides = [k.checked_sub(1).map(|a| line.line(a)), line.get(k + 1)];
            let end = scan(line.line(k), sides, from, up, limit);
            // a cell that sees the goal before the end stops the jump first
            let on_line = if dj != 0 {
                (seen_box[0]..=seen_box[1]).contains(&i)
            } else {
                (seen_box[2]..=seen_box[3]).contains(&j)
            };
            if !on_line {
                return match end {
                    Run::Stop(p) => Some(if dj != 0 { (i, p as isize) } else { (p as isize, j) }),
                    Run::Blocked(_) => None,
                };
            }
            let seen = seen_cells
                .iter()
                .filter_map(|&(ti, tj)| {
                    let (on, pos) = if dj != 0 { (ti == i, tj) } else { (tj == j, ti) };
                    let ahead = if up { pos > at } else { pos < at };
                    let before = match end {
                        Run::Stop(p) => {
                            if up {
                                pos <= p as isize
                            } else {
                                pos >= p as isize
                            }
                        }
                        Run::Blocked(p) => {
                            if up {
                                pos < p
                            } else {
                                pos > p
                            }
                        }
                    };
                    (on && ahead && before).then_some(pos)
                })
                .min_by_key(|&pos| (pos - at).abs());
            let pos = match (seen, end) {
                (Some(pos), _) => pos,
                (None, Run::Stop(p)) => p as isize,
                (None, Run::Blocked(_)) => return None,
            };
            Some(if dj != 0 { (i, pos) } else { (pos, j) })
        };
        // a jump from (i, j) along (di, dj) (a diagonal's first step checked by the caller): a
        // diagonal stops where either straight jump from its cell finds a jump point
        let jump = |mut i: isize, mut j: isize, di: isize, dj: isize| -> Option<(isize, isize)> {
            if di == 0 || dj == 0 {
                return straight(i, j, di, dj);
            }
            loop {
                let (x, y) = (i + di, j + dj);
                if !open(x, y) {
                    return None;
                }
                if stops(x, y) || straight(x, y, di, 0).is_some() || straight(x, y, 0, dj).is_some() {
                    return Some((x, y));
                }
                if !(open(x + di, y) && open(x, y + dj)) {
                    return None;
                }
                (i, j) = (x, y);
            }
        };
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
                if jumps {
                    // a jump is a straight or diagonal run of cells: list them all
                    let mut cells_of = Vec::with_capacity(nodes.len());
                    for (k, &c) in nodes.iter().enumerate() {
                        if k > 0 && c != goal_node {
                            let (p, q) = (nodes[k - 1] as isize, c as isize);
                            let w = n2 as isize;
                            let (di, dj) = (q / w - p / w, q % w - p % w);
                            let steps = di.abs().max(dj.abs());
                            debug_assert!(di == 0 || dj == 0 || di.abs() == dj.abs());
                            for s in 1..steps {
                                cells_of
                                    .push(((p / w + s * di.signum()) * w + p % w + s * dj.signum()) as usize);
                            }
                        }
                        cells_of.push(c);
                    }
                    nodes = cells_of;
                }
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
            if jumps && regular(i, j) {
                // the directions a jump-point search continues in from its parent's direction
                // (Harabor and Grastien's pruning for moves that cut no corner): all eight from
                // a source or from a cell next to the clamped edge
                let p = parent[c];
                let (ii, jj) = (i as isize, j as isize);
                let d = if p == NONE || !regular(p as usize / n2, p as usize % n2) {
                    (0, 0)
                } else {
                    let (pi, pj) = ((p as usize / n2) as isize, (p as usize % n2) as isize);
                    ((ii - pi).signum(), (jj - pj).signum())
                };
                let mut dirs = [(0isize, 0isize); 8];
                let mut nd = 0;
                let mut add = |di: isize, dj: isize| {
                    dirs[nd] = (di, dj);
                    nd += 1;
                };
                match d {
                    (0, 0) => {
                        let (u, dn, r, l) =
                            (open(ii + 1, jj), open(ii - 1, jj), open(ii, jj + 1), open(ii, jj - 1));
                        for (ok, di, dj) in [(u, 1, 0), (dn, -1, 0), (r, 0, 1), (l, 0, -1)] {
                            if ok {
                                add(di, dj);
                            }
                        }
                        for (ok, di, dj) in
                            [(u && r, 1, 1), (u && l, 1, -1), (dn && r, -1, 1), (dn && l, -1, -1)]
                        {
                            if ok {
                                add(di, dj);
                            }
                        }
                    }
                    (di, 0) => {
                        let (next, r, l) = (open(ii + di, jj), open(ii, jj + 1), open(ii, jj - 1));
                        if next {
                            add(di, 0);
                            if r {
                                add(di, 1);
                            }
                            if l {
                                add(di, -1);
                            }
                        }
                        if r {
                            add(0, 1);
                        }
                        if l {
                            add(0, -1);
                        }
                    }
                    (0, dj) => {
                        let (next, u, dn) = (open(ii, jj + dj), open(ii + 1, jj), open(ii - 1, jj));
                        if next {
                            add(0, dj);
                            if u {
                                add(1, dj);
                            }
                            if dn {
                                add(-1, dj);
                            }
                        }
                        if u {
                            add(1, 0);
                        }
                        if dn {
                            add(-1, 0);
                        }
                    }
                    (di, dj) => {
                        let (a, b) = (open(ii + di, jj), open(ii, jj + dj));
                        if a {
                            add(di, 0);
                        }
                        if b {
                            add(0, dj);
                        }
                        if a && b {
                            add(di, dj);
                        }
                    }
                }
                for &(di, dj) in &dirs[..nd] {
                    if let Some((x, y)) = jump(ii, jj, di, dj) {
                        let k = (x - ii).abs().max((y - jj).abs()) as f64;
                        let unit = match (di, dj) {
                            (_, 0) => ax1,
                            (0, _) => ax2,
                            _ => diag,
                        };
                        relax!(x as usize * n2 + y as usize, gu + k * unit, cell);
                    }
                }
                continue;
            }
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
            // `$k` indexes `MOVES`
            macro_rules! push {
                ($a:expr, $b:expr, $joint_cost:expr, $k:expr) => {{
                    let d = $a * n2 + $b;
                    let c_ab = match cost {
                        Cost::Joint => $joint_cost,
                        Cost::Tip => tip_moves[j][$k],
                    };
                    relax!(d, gu + c_ab, cell);
                }};
            }
            if fi_up {
                push!(i + 1, j, ax1, 0);
            }
            if fi_dn {
                push!(i - 1, j, ax1, 1);
            }
            if fj_up {
                push!(i, j + 1, ax2, 2);
            }
            if fj_dn {
                push!(i, j - 1, ax2, 3);
            }
            // a diagonal needs both side cells free (the supercover through the shared corner)
            if fi_up && fj_up && free(i + 1, j + 1) {
                push!(i + 1, j + 1, diag, 4);
            }
            if fi_up && fj_dn && free(i + 1, j - 1) {
                push!(i + 1, j - 1, diag, 5);
            }
            if fi_dn && fj_up && free(i - 1, j + 1) {
                push!(i - 1, j + 1, diag, 6);
            }
            if fi_dn && fj_dn && free(i - 1, j - 1) {
                push!(i - 1, j - 1, diag, 7);
            }
        }
        None
    })
}

/// Lines of bits (the rows or the columns of the grid): line `k` is `bits[k·words ..
/// (k + 1)·words]`, `count` lines.
#[derive(Clone, Copy)]
struct Lines<'a> {
    bits: &'a [u64],
    words: usize,
    count: usize,
}

impl<'a> Lines<'a> {
    const EMPTY: Lines<'static> = Lines { bits: &[], words: 0, count: 0 };

    fn line(&self, k: usize) -> &'a [u64] {
        &self.bits[k * self.words..(k + 1) * self.words]
    }

    fn get(&self, k: usize) -> Option<&'a [u64]> {
        (k < self.count).then(|| self.line(k))
    }

    /// Bit `b` of line `k` (false outside).
    fn bit(&self, k: usize, b: usize) -> bool {
        k < self.count && b < self.words * 64 && (self.bits[k * self.words + b / 64] >> (b % 64)) & 1 == 1
    }
}

/// Where a straight run of free cells along a line ends ([`scan`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Run {
    /// At a free cell that is a jump point: a forced neighbour, or the scan's limit.
    Stop(usize),
    /// Before this blocked cell (−1: past the line's start).
    Blocked(isize),
}

/// Scans the line `line` from cell `from` (exclusive) upwards (`up`) or downwards for the first
/// cell that is blocked, or is free with a forced neighbour, or (upwards) reaches `limit`: a
/// cell is forced when a side line (`sides`, `None` outside the grid: all blocked) is free beside
/// it and blocked one cell behind. A word of 64 cells per step. Bits past the line's cells
/// must be clear.
fn scan(line: &[u64], sides: [Option<&[u64]>; 2], from: usize, up: bool, limit: usize) -> Run {
    let word = |l: Option<&[u64]>, w: usize| l.and_then(|l| l.get(w)).copied().unwrap_or(0);
    // side bit p free and its bit behind (p − 1 upwards, p + 1 downwards) blocked
    let forced = |w: usize| -> u64 {
        let mut f = 0;
        for s in sides {
            let cur = word(s, w);
            let behind = if up {
                (cur << 1) | if w > 0 { word(s, w - 1) >> 63 } else { 0 }
            } else {
                (cur >> 1) | (word(s, w + 1) << 63)
            };
            f |= cur & !behind;
        }
        f
    };
    if up {
        let first = from + 1;
        let mut w = first / 64;
        let mut mask = !0u64 << (first % 64);
        while w < line.len() {
            let limit_mask = match limit.checked_sub(w * 64) {
                Some(k) if k < 64 => !0u64 << k,
                Some(_) => 0,
                None => !0,
            };
            let blocked = !line[w];
            let ev = (blocked | forced(w) | limit_mask) & mask;
            if ev != 0 {
                let p = w * 64 + ev.trailing_zeros() as usize;
                return if blocked >> (p % 64) & 1 == 1 { Run::Blocked(p as isize) } else { Run::Stop(p) };
            }
            w += 1;
            mask = !0;
        }
        Run::Blocked((line.len() * 64) as isize)
    } else {
        let Some(first) = from.checked_sub(1) else { return Run::Blocked(-1) };
        let mut w = first / 64;
        let mut mask = !0u64 >> (63 - first % 64);
        loop {
            let blocked = !line[w];
            let ev = (blocked | forced(w)) & mask;
            if ev != 0 {
                let p = w * 64 + 63 - ev.leading_zeros() as usize;
                return if blocked >> (p % 64) & 1 == 1 { Run::Blocked(p as isize) } else { Run::Stop(p) };
            }
            if w == 0 {
                return Run::Blocked(-1);
            }
            w -= 1;
            mask = !0;
        }
    }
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
    fn tip_bound_is_the_tip_distance_to_the_goal_at_every_cell() {
        let cs = cluttered();
        let arm = cs.checker().arm();
        let [n1, n2] = cs.shape();
        for goal in [JointPos::new(2.6, 2.8), JointPos::new(-1.0, 0.3)] {
            let bound = TipBound::new(&cs, goal);
            let g = arm.tip(goal);
            for (i, j) in (0..n1).flat_map(|i| (0..n2).map(move |j| (i, j))) {
                let want = (arm.tip(cs.point(i, j)) - g).norm();
                assert!((bound.at(i, j) - want).abs() < 1e-12, "({i}, {j}): {} vs {want}", bound.at(i, j));
            }
        }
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
        let arm = cs.checker().arm();
        // from the folded-down corridor (q2 ≈ −2.8) across the circles' bands to q2 ≈ 2.8
        let (a, b) = (JointPos::new(-2.5, -2.8), JointPos::new(2.6, 2.8));
        assert!(cs.is_free(a) && cs.is_free(b) && !cs.segment_free(a, b));
        // both costs: the tip cost's moves come from a table by column, its bound from one by row
        // and one by column; the Dijkstra below measures every move with the arm itself
        for (cost, slack) in
            [(Cost::Joint, 3.0 * cs.resolution_rad()), (Cost::Tip, 3.0 * cs.resolution_rad() * 0.9)]
        {
            let (path, total, _) = grid_path(&cs, &m, cost, a, b, &[], false).unwrap();
            let measure = |p: &[JointPos]| crate::path::path_cost(cost, &m, arm, p);
            // the merged path has the same cost as the A* found
            assert!((measure(&path) - total).abs() < 1e-9, "{cost:?}");
            assert!(path.windows(2).all(|w| cs.segment_free(w[0], w[1])));
            // an independent Dijkstra over the cells, moves accepted by cspace's segment check
            let [n1, n2] = usable_cells(&cs);
            let (sa, sb) = (cs.cell_of(a).unwrap(), cs.cell_of(b).unwrap());
            let mut dist = vec![f64::INFINITY; n1 * n2];
            // non-negative floats order like their bit patterns
            let mut heap = std::collections::BinaryHeap::new();
            let s0 = sa[0] * n2 + sa[1];
            dist[s0] = segment_cost(cost, &m, arm, a, cs.center(sa[0], sa[1]));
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
                    let dv = dist[u] + segment_cost(cost, &m, arm, p, q);
                    if cs.is_free_cell(x as usize, y as usize) && cs.segment_free(p, q) && dv < dist[v] {
                        dist[v] = dv;
                        heap.push(std::cmp::Reverse((dv.to_bits(), v)));
                    }
                }
            }
            let dijkstra = dist[sb[0] * n2 + sb[1]] + segment_cost(cost, &m, arm, cs.center(sb[0], sb[1]), b);
            // A* may also enter through a neighbour cell of the goal's: never worse
            assert!(total <= dijkstra + 1e-9 && total > dijkstra - slack, "{cost:?}: {total} vs {dijkstra}");
            let params = SearchParams { cost, shortcut: false, ..Default::default() };
            let p = plan_grid(&cs, &m, a, b, &params).unwrap();
            assert!((measure(&p.waypoints) - total).abs() < 1e-9);
            let s = plan_grid(&cs, &m, a, b, &SearchParams { shortcut: true, ..params }).unwrap();
            assert!(measure(&s.waypoints) <= total + 1e-12);
        }
    }

    #[test]
    fn jump_point_search_costs_what_plain_astar_costs() {
        use rand::{RngExt, SeedableRng};
        let arm = Arm::sim();
        let m = JointMetric::new([1.0, 0.7]).unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let (mut compared, mut found, mut routed, mut cells) = (0, 0, 0, [0usize; 2]);
        for scene in 0..24 {
            let specs: Vec<ObstacleSpec> = (0..rng.random_range(3..11))
                .map(|_| {
                    let (a, r) = (rng.random_range(-3.2..3.2f64), rng.random_range(0.3..0.85));
                    ObstacleSpec::Circle {
                        name: None,
                        center_m: [r * a.cos(), r * a.sin()],
                        radius_m: rng.random_range(0.03..0.14),
                    }
                })
                .collect();
            let obstacles = Obstacles::from_specs(&arm, &specs, ".".as_ref()).unwrap();
            // 3° and 7° leave clamped edge cells (they do not divide 350°), 2.5° does not
            let deg = [3.0, 2.5, 7.0][scene % 3];
            let params = CSpaceParams { resolution_rad: f64::to_radians(deg), ..Default::default() };
            let cs = CSpace::build(&arm, &obstacles, &params).unwrap();
            let [n1, n2] = cs.shape();
            for k in 0..30 {
                // every third query from the last two rows of cells (the clamped edge cells
                // and their neighbours), where they are free
                let (lo, hi) = (cs.limits().lo, cs.limits().hi);
                let edge = k % 3 == 0;
                let mut q = |edge: bool| {
                    for _ in 0..200 {
                        let q1 = if edge {
                            hi.q1 - rng.random_range(0.0..2.0 * params.resolution_rad)
                        } else {
                            rng.random_range(lo.q1..=hi.q1)
                        };
                        let p = JointPos::new(q1, rng.random_range(lo.q2..=hi.q2));
                        if cs.is_free(p) {
                            return p;
                        }
                    }
                    loop {
                        let p =
                            JointPos::new(rng.random_range(lo.q1..=hi.q1), rng.random_range(lo.q2..=hi.q2));
                        if cs.is_free(p) {
                            return p;
                        }
                    }
                };
                // a pair the straight segment cannot join, when one is found in a few draws
                let (mut a, mut b) = (q(edge), q(false));
                for _ in 0..20 {
                    if !segment_ok(&cs, a, b) {
                        break;
                    }
                    (a, b) = (q(edge), q(false));
                }
                // some free cells banned, as the repairs of a centre-tested grid ban them
                let mut banned: Vec<usize> = (0..rng.random_range(0..40usize))
                    .map(|_| rng.random_range(0..n1 * n2))
                    .filter(|&c| cs.is_free_cell(c / n2, c % n2))
                    .collect();
                banned.sort_unstable();
                banned.dedup();
                let plain = grid_search(&cs, &m, Cost::Joint, a, b, &banned, false, false);
                let jps = grid_search(&cs, &m, Cost::Joint, a, b, &banned, false, true);
                compared += 1;
                match (&plain, &jps) {
                    (None, None) => {}
                    (Some((_, cp, cells_p)), Some((path, cj, cells_j))) => {
                        found += 1;
                        assert!(
                            (cp - cj).abs() <= 1e-9 * (1.0 + cp),
                            "scene {scene} {a} → {b}: {cp} vs {cj}"
                        );
                        // the jump path lists every cell it passes: consecutive cells are neighbours
                        assert!(cells_j.windows(2).all(|w| {
                            let (x, y) = (w[0] / n2, w[0] % n2);
                            let (u, v) = (w[1] / n2, w[1] % n2);
                            x.abs_diff(u) <= 1 && y.abs_diff(v) <= 1 && w[0] != w[1]
                        }));
                        assert!(cells_j.iter().all(|c| banned.binary_search(c).is_err()));
                        assert!(path.windows(2).all(|w| segment_ok(&cs, w[0], w[1])));
                        cells[0] += cells_p.len();
                        cells[1] += cells_j.len();
                        routed += usize::from(!cells_j.is_empty());
                    }
                    _ => panic!(
                        "scene {scene} {a} → {b}: plain {} vs jumps {}",
                        plain.is_some(),
                        jps.is_some()
                    ),
                }
            }
        }
        assert_eq!(compared, 24 * 30);
        // both outcomes are common, and most paths go through cells (not one straight segment)
        assert!(found > compared / 4 && found < compared, "{found} of {compared}");
        assert!(routed > found / 2 && cells[1] > 10 * routed, "{routed} of {found}, {cells:?}");
    }

    #[test]
    fn scan_finds_the_first_event_cell_by_cell() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        for case in 0..4000 {
            let n = rng.random_range(1..200usize);
            let words = n.div_ceil(64);
            let density = rng.random_range(0.5..1.0f64);
            let make = |rng: &mut rand_chacha::ChaCha8Rng| {
                let mut v = vec![0u64; words];
                for b in 0..n {
                    if rng.random_bool(density) {
                        v[b / 64] |= 1 << (b % 64);
                    }
                }
                v
            };
            let line = make(&mut rng);
            let (a, b) = (make(&mut rng), make(&mut rng));
            let sides = [Some(&a[..]).filter(|_| case % 5 != 0), Some(&b[..]).filter(|_| case % 7 != 0)];
            let from = rng.random_range(0..n);
            let up = rng.random_bool(0.5);
            let limit = rng.random_range(0..n + 2);
            let bit = |l: Option<&[u64]>, p: isize| {
                p >= 0 && (p as usize) < n && l.is_some_and(|l| l[p as usize / 64] >> (p % 64) & 1 == 1)
            };
            // the reference: one cell at a time
            let d: isize = if up { 1 } else { -1 };
            let mut p = from as isize;
            let want = loop {
                p += d;
                if !bit(Some(&line), p) {
                    break Run::Blocked(if up && p >= n as isize { (words * 64) as isize } else { p });
                }
                let forced = sides.iter().any(|&s| bit(s, p) && !bit(s, p - d));
                if forced || (up && p as usize >= limit) {
                    break Run::Stop(p as usize);
                }
            };
            let got = scan(&line, sides, from, up, limit);
            // a blocked end past the last cell is reported at the padded end: both mean "no stop"
            let same = match (want, got) {
                (Run::Blocked(w), Run::Blocked(g)) => w == g || (w >= n as isize && g >= n as isize),
                _ => want == got,
            };
            assert!(same, "case {case}: n {n} from {from} up {up} limit {limit}: {want:?} vs {got:?}");
        }
    }
}
