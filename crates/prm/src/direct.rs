//! The cold single-query planner (`[search] method = "direct"`): one query answered from the
//! scene alone, with no roadmap and no C-space grid, in the exact free space.
//!
//! 1. **Check the ends.** Start and goal inside the limits and exactly collision-free.
//! 2. **The straight segment**, if it is free.
//! 3. **Bidirectional RRT-Connect** (Kuffner & LaValle 2000) in joint space: a tree from the
//!    start and one from the goal; each round draws a configuration uniformly within the joint
//!    limits, extends one tree towards it by at most [`STEP_RAD`], then pulls the other tree
//!    towards the new node as far as free segments allow; the trees swap roles every round. Every
//!    tree edge is a straight segment the exact continuous check accepts
//!    ([`ExactFree::segment_free`]: collision-free at every configuration, not only at samples).
//!    Nearest nodes by the joint metric (a linear scan: the trees stay small in two dimensions).
//! 4. **Several tries.** One RRT-Connect path can go the long way round an obstacle, and no
//!    shortcut brings it back. So up to [`DirectParams::tries`] independent RRT-Connect runs are
//!    made (each from its own stream of the seed; a run after the first stops after four times
//!    the draws the first one needed, at least [`TRY_MIN_SAMPLES`]), each path is shortened by
//!    the greedy pass below, and the cheapest goes on.
//! 5. **Exact shortcutting.** Greedy farthest-visible shortcut (as the roadmap's), then random
//!    partial shortcuts: two points drawn on the path by arc length, joined when the segment
//!    between them is free and shorter (at most [`SHORTCUT_TRIES`] draws, stopping after
//!    [`SHORTCUT_PATIENCE`] draws in a row that gain nothing), then the greedy pass again, then
//!    the roadmap's exact rounds of farthest-visible and corner cutting (`shortcut.rs`). Every
//!    accepted segment passed the exact check, and the result is checked once more before it
//!    goes out.
//!
//! Seeded and deterministic: every draw comes from a ChaCha8 generator seeded with
//! [`DirectParams::seed`] (the scene's `roadmap.seed`), so the same scene and query give the same
//! path, bit for bit. When the trees have not met after [`DirectParams::max_samples`] draws, the
//! answer is `path: None`: the caller then runs the grid planner, whose answer (a path, or "no
//! path exists at this resolution") is the proof.

use rand::{Rng, RngExt};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;
use twolink_cspace::{Contact, ExactSpace};
use twolink_kin::{Arm, JointLimits, JointMetric, JointPos, interpolate};

use crate::nopath::{End, NoPath};
use crate::path::{COINCIDE_RAD, PathPlan, SegmentCost, Source};
use crate::spec::Cost;

/// The longest tree edge one extension adds, radians (joint metric).
pub const STEP_RAD: f64 = 1.0;
/// Draws of random partial shortcuts, at most.
pub const SHORTCUT_TRIES: usize = 200;
/// Random shortcut draws in a row without a gain after which shortcutting stops.
pub const SHORTCUT_PATIENCE: usize = 40;
/// Relative slack when comparing costs.
const SLACK: f64 = 1e-12;
/// The fewest draws a try after the first may take (see [`DirectParams::tries`]).
pub const TRY_MIN_SAMPLES: usize = 100;

/// The exact free space the cold planner searches: the joint limits, an exact check of a
/// configuration and an exact, continuous check of a straight segment.
pub trait ExactFree {
    /// The arm (tip lengths, the `tip` cost).
    fn arm(&self) -> &Arm;
    /// The joint limits.
    fn limits(&self) -> &JointLimits;
    /// True when `q` is inside the limits and collision-free with the margin.
    fn config_free(&self, q: JointPos) -> bool;
    /// True only if every configuration of the closed segment `a`–`b` is inside the limits and
    /// collision-free with the margin.
    fn segment_free(&self, a: JointPos, b: JointPos) -> bool;
    /// What collides at `q` (which link, which obstacle), for the reasons.
    fn contacts(&self, q: JointPos) -> Vec<Contact>;
}

/// The cold planner's parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DirectParams {
    /// Seed of the generator (the scene's `roadmap.seed`), default 1.
    pub seed: u64,
    /// Draws before giving up to the grid planner, default 2000 (the first try's budget).
    pub max_samples: usize,
    /// Independent RRT-Connect runs whose cheapest path (after a greedy shortcut) is kept,
    /// default 3; each run after the first takes at most four times the draws of the first, at
    /// least [`TRY_MIN_SAMPLES`], at most `max_samples`. 1 is plain RRT-Connect.
    pub tries: usize,
    /// What shortcutting minimises (default the joint length).
    pub cost: Cost,
    /// Shortcut the path (default true).
    pub shortcut: bool,
    /// The joint metric of nearest neighbours and of the `joint` cost.
    pub metric: JointMetric,
}

impl Default for DirectParams {
    /// The scene defaults: [`crate::RoadmapSpec`]'s seed, [`crate::SearchParams`]' cost and
    /// shortcut, unit joint weights; 2000 samples.
    fn default() -> Self {
        let search = crate::SearchParams::default();
        DirectParams {
            seed: crate::RoadmapSpec::default().seed,
            max_samples: 2000,
            tries: 3,
            cost: search.cost,
            shortcut: search.shortcut,
            metric: JointMetric::default(),
        }
    }
}

/// What the cold planner did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct DirectStats {
    /// Configurations drawn, all tries.
    pub samples: usize,
    /// Tree nodes, both trees, all tries.
    pub nodes: usize,
    /// RRT-Connect runs that found a path.
    pub solved_tries: usize,
}

/// The cold planner's answer: the path, or `None` when the draws ran out (then run the grid
/// planner for the answer and its proof).
#[derive(Clone, Debug, PartialEq)]
pub struct Direct {
    /// The checked, shortcut path (start first, goal last), or `None`.
    pub path: Option<PathPlan>,
    /// Counts.
    pub stats: DirectStats,
}

/// Plans one query in the exact free space (see the module doc).
///
/// # Errors
/// [`NoPath::BeyondLimits`] or [`NoPath::InCollision`] for the start or goal.
pub fn plan_direct(
    space: &impl ExactFree,
    start: JointPos,
    goal: JointPos,
    params: &DirectParams,
) -> Result<Direct, NoPath> {
    check_end(space, End::Start, start)?;
    check_end(space, End::Goal, goal)?;
    let arm = space.arm();
    let metric = params.metric;
    let mut stats = DirectStats::default();
    let cost = SegmentCost { cost: params.cost, metric: &metric, arm };
    let path_cost = |p: &[JointPos]| p.windows(2).map(|w| cost.of(w[0], w[1])).sum::<f64>();
    let free = |a: JointPos, b: JointPos| space.segment_free(a, b);
    // the RRT-Connect path and its greedy shortcut
    let (raw, greedy) = if metric.distance(start, goal) <= COINCIDE_RAD {
        (vec![start], vec![start])
    } else if space.segment_free(start, goal) {
        (vec![start, goal], vec![start, goal])
    } else {
        // the cheapest try: its path, the path's greedy shortcut, that one's cost
        let mut best: Option<(Vec<JointPos>, Vec<JointPos>, f64)> = None;
        let mut budget = params.max_samples;
        for k in 0..params.tries.max(1) {
            let mut rng = ChaCha8Rng::seed_from_u64(params.seed);
            // stream 1 is the shortcut's
            rng.set_stream(if k == 0 { 0 } else { k as u64 + 1 });
            let drawn = stats.samples;
            let found = rrt_connect(space, &metric, start, goal, budget, &mut rng, &mut stats);
            if k == 0 {
                budget = (4 * (stats.samples - drawn)).max(TRY_MIN_SAMPLES).min(params.max_samples);
            }
            // the first try's draws ran out: the grid planner answers
            let Some(p) = found else {
                if k == 0 {
                    break;
                }
                continue;
            };
            stats.solved_tries += 1;
            let g =
                if params.shortcut { crate::shortcut::farthest_visible(&free, &p, &cost) } else { p.clone() };
            let c = path_cost(&g);
            if best.as_ref().is_none_or(|b| c < b.2 * (1.0 - SLACK)) {
                best = Some((p, g, c));
            }
        }
        let Some((p, g, _)) = best else { return Ok(Direct { path: None, stats }) };
        (p, g)
    };
    let waypoints = if params.shortcut && greedy.len() > 2 {
        let mut rng = ChaCha8Rng::seed_from_u64(params.seed);
        rng.set_stream(1);
        let p = shortcut_exact(space, &greedy, &cost, &mut rng);
        crate::shortcut::exact_rounds(p, &free, &cost, &|_| {}, usize::MAX)
    } else {
        greedy
    };
    // never a colliding path: every segment that goes out is checked once more
    if !waypoints.windows(2).all(|w| space.segment_free(w[0], w[1])) {
        return Ok(Direct { path: None, stats });
    }
    Ok(Direct { path: Some(PathPlan::measured(arm, waypoints, raw, Source::Direct)), stats })
}

fn check_end(space: &impl ExactFree, end: End, q: JointPos) -> Result<(), NoPath> {
    let lim = space.limits();
    for joint in 0..2 {
        let [lo, hi] = lim.joint(joint);
        let v = q[joint];
        if !(v >= lo && v <= hi) {
            return Err(NoPath::BeyondLimits { end, q, joint, lo, hi });
        }
    }
    if !space.config_free(q) {
        return Err(NoPath::InCollision { end, q, contacts: space.contacts(q) });
    }
    Ok(())
}

struct Tree {
    nodes: Vec<JointPos>,
    parent: Vec<u32>,
}

impl Tree {
    fn new(root: JointPos) -> Tree {
        Tree { nodes: vec![root], parent: vec![0] }
    }

    fn nearest(&self, metric: &JointMetric, q: JointPos) -> usize {
        let mut best = (f64::INFINITY, 0);
        for (i, &p) in self.nodes.iter().enumerate() {
            let d = metric.distance(p, q);
            if d < best.0 {
                best = (d, i);
            }
        }
        best.1
    }

    fn add(&mut self, q: JointPos, parent: usize) -> usize {
        self.nodes.push(q);
        self.parent.push(parent as u32);
        self.nodes.len() - 1
    }

    /// Root first, `u` last.
    fn path_to(&self, mut u: usize) -> Vec<JointPos> {
        let mut out = vec![self.nodes[u]];
        while u != 0 {
            u = self.parent[u] as usize;
            out.push(self.nodes[u]);
        }
        out.reverse();
        out
    }
}

enum Extend {
    Trapped,
    Advanced(usize),
    Reached(usize),
}

fn extend(space: &impl ExactFree, metric: &JointMetric, t: &mut Tree, q: JointPos) -> Extend {
    let near = t.nearest(metric, q);
    let from = t.nodes[near];
    let d = metric.distance(from, q);
    let (to, reached) = if d <= STEP_RAD { (q, true) } else { (interpolate(from, q, STEP_RAD / d), false) };
    if !space.segment_free(from, to) {
        return Extend::Trapped;
    }
    let u = t.add(to, near);
    if reached { Extend::Reached(u) } else { Extend::Advanced(u) }
}

fn rrt_connect<R: Rng + ?Sized>(
    space: &impl ExactFree,
    metric: &JointMetric,
    start: JointPos,
    goal: JointPos,
    max_samples: usize,
    rng: &mut R,
    stats: &mut DirectStats,
) -> Option<Vec<JointPos>> {
    let lim = *space.limits();
    let mut a = Tree::new(start);
    let mut b = Tree::new(goal);
    // `a` is the tree from the start when `a_is_start`
    let mut a_is_start = true;
    for _ in 0..max_samples {
        stats.samples += 1;
        let q =
            JointPos::new(rng.random_range(lim.lo.q1..=lim.hi.q1), rng.random_range(lim.lo.q2..=lim.hi.q2));
        if let Extend::Advanced(u) | Extend::Reached(u) = extend(space, metric, &mut a, q) {
            let target = a.nodes[u];
            // connect: extend `b` towards the new node until it is reached or blocked
            loop {
                match extend(space, metric, &mut b, target) {
                    Extend::Advanced(_) => continue,
                    Extend::Trapped => break,
                    Extend::Reached(v) => {
                        stats.nodes += a.nodes.len() + b.nodes.len();
                        let mut pa = a.path_to(u);
                        let mut pb = b.path_to(v);
                        pb.pop(); // the meeting point, already last in `pa`
                        pb.reverse();
                        pa.extend(pb);
                        if !a_is_start {
                            pa.reverse();
                        }
                        return Some(pa);
                    }
                }
            }
        }
        std::mem::swap(&mut a, &mut b);
        a_is_start = !a_is_start;
    }
    stats.nodes += a.nodes.len() + b.nodes.len();
    None
}

/// Greedy farthest-visible shortcut, random partial shortcuts, greedy again (module doc); `path`
/// has had the first greedy pass.
fn shortcut_exact<R: Rng + ?Sized>(
    space: &impl ExactFree,
    path: &[JointPos],
    seg: &SegmentCost,
    rng: &mut R,
) -> Vec<JointPos> {
    let cost = |a: JointPos, b: JointPos| seg.of(a, b);
    let mut p = path.to_vec();
    let mut idle = 0;
    for _ in 0..SHORTCUT_TRIES {
        if p.len() < 3 || idle >= SHORTCUT_PATIENCE {
            break;
        }
        idle += 1;
        // two points on the path by arc length (joint metric): segment i at fraction s, segment j at t
        let lengths: Vec<f64> = p.windows(2).map(|w| cost(w[0], w[1])).collect();
        let total: f64 = lengths.iter().sum();
        if total <= 0.0 {
            break;
        }
        let (mut x, mut y) = (rng.random_range(0.0..total), rng.random_range(0.0..total));
        if x > y {
            std::mem::swap(&mut x, &mut y);
        }
        let at = |s: f64| {
            let mut acc = 0.0;
            for (i, &l) in lengths.iter().enumerate() {
                if s <= acc + l || i == lengths.len() - 1 {
                    let f = if l > 0.0 { ((s - acc) / l).clamp(0.0, 1.0) } else { 0.0 };
                    return (i, interpolate(p[i], p[i + 1], f));
                }
                acc += l;
            }
            unreachable!("a path of at least one segment")
        };
        let ((i, qa), (j, qb)) = (at(x), at(y));
        if i == j {
            continue;
        }
        // the sub-path qa → p[i+1] → … → p[j] → qb replaced by the straight segment qa → qb
        let old = cost(qa, p[i + 1]) + (i + 1..j).map(|k| cost(p[k], p[k + 1])).sum::<f64>() + cost(p[j], qb);
        if cost(qa, qb) < old * (1.0 - SLACK) && space.segment_free(qa, qb) {
            let mut next = Vec::with_capacity(p.len());
            next.extend_from_slice(&p[..=i]);
            next.push(qa);
            next.push(qb);
            next.extend_from_slice(&p[j + 1..]);
            next.dedup_by(|a, b| (*a - *b).q1.abs() + (*a - *b).q2.abs() == 0.0);
            p = next;
            idle = 0;
        }
    }
    crate::shortcut::farthest_visible(&|a, b| space.segment_free(a, b), &p, seg)
}

/// A built C-space as the cold planner's space: its exact checks (not its grid).
impl ExactFree for twolink_cspace::CSpace {
    fn arm(&self) -> &Arm {
        self.checker().arm()
    }

    fn limits(&self) -> &JointLimits {
        twolink_cspace::CSpace::limits(self)
    }

    fn config_free(&self, q: JointPos) -> bool {
        self.is_free_exact(q)
    }

    fn segment_free(&self, a: JointPos, b: JointPos) -> bool {
        self.segment_free_exact(a, b)
    }

    fn contacts(&self, q: JointPos) -> Vec<Contact> {
        self.explain(q)
    }
}

/// The exact free space of a scene without a grid: what `method = "direct"` searches.
impl ExactFree for ExactSpace {
    fn arm(&self) -> &Arm {
        self.checker().arm()
    }

    fn limits(&self) -> &JointLimits {
        ExactSpace::limits(self)
    }

    fn config_free(&self, q: JointPos) -> bool {
        self.is_free_exact(q)
    }

    fn segment_free(&self, a: JointPos, b: JointPos) -> bool {
        self.segment_free_exact(a, b)
    }

    fn contacts(&self, q: JointPos) -> Vec<Contact> {
        self.explain(q)
    }
}
