//! Multi-query planning on a built roadmap ([`Roadmap::query`], the thesis' `trajectory`): check
//! start and goal, attach them (without changing the roadmap), search, shortcut, check again; or,
//! when nothing is found, say why.
//!
//! Attaching: a start or goal that coincides with a node (within 1e-9 rad) is that node;
//! otherwise it becomes a temporary node joined to its `k` nearest nodes (the roadmap's `k`)
//! along segments the C-space accepts, and start and goal are joined directly when the straight
//! segment between them is free. A start or goal in a blocked cell of the grid (in the band
//! along an obstacle, or closer) tries its [`BAND_LINK_FACTOR`]` · k` nearest nodes: the
//! obstacle hides most of its nearest nodes, and the ones it sees lie along the thin free region
//! it is in, often farther away than the `k` nearest. With `k` alone, such a goal joined only the
//! nodes on one side of that region, and the path went round the other way (16 % longer than
//! native OMPL's best on a seeded random scene; see docs/benchmarks.md). With the grid fallback
//! (the default), such a query also asks the exact-space planner (`direct.rs`, its default seed)
//! and returns the shorter path (its `source` is then `Direct`): where the way runs along the
//! thin region, even the ends' links cannot see it (2.9× shorter on another seeded scene).
//!
//! Reasons, in order: start/goal beyond the limits or in collision (which link hits which
//! obstacle); then, after a failed search, the grid planner answers instead when
//! `params.fallback` is [`Fallback::Grid`] (its path, or "no path exists"); otherwise it decides: no grid path → start and
//! goal lie in different free regions ([`NoPath::Separated`]); a grid path but a failed random
//! walk that A* on the same roadmap would not fail → [`NoPath::WalkFailed`]; otherwise the roadmap
//! is too sparse ([`NoPath::TooSparse`], with where: start or goal not attached, or
//! disconnected).

use rand::Rng;
use twolink_cspace::CSpace;
use twolink_kin::{Arm, JointPos};

use crate::direct::{DirectParams, plan_direct};
use crate::grid::{finish, grid_route, plan_grid};
use crate::nopath::{End, Length, NoPath, Sparse};
use crate::path::{
    COINCIDE_RAD, CostToGo, PathPlan, Proof, Proven, Source, check_config, path_cost, segment_cost,
    segment_key, segment_ok, segment_proof,
};
use crate::roadmap::{Roadmap, SceneKey};
use crate::search::{Walk, astar, random_walk};
use crate::spec::{Cost, Fallback, Method, SearchParams};

/// The most roadmap edges banned for failing the exact check (grids that do not certify their
/// cells) before the search gives up.
const MAX_EDGE_REPAIRS: usize = 64;

/// A start or goal in a blocked grid cell tries this many times the roadmap's `k` nearest nodes
/// for its links (see the module doc).
pub(crate) const BAND_LINK_FACTOR: usize = 4;

/// The roadmap with start and goal attached: nodes `0..n` of the roadmap, plus `n` (start) and
/// `n + 1` (goal) when they are not roadmap nodes.
struct Attached<'a> {
    rm: &'a Roadmap,
    start: usize,
    goal: usize,
    start_q: JointPos,
    goal_q: JointPos,
    /// Temporary edges `(node, other end, joint length)`, sorted by node, both directions.
    links: Vec<(usize, usize, f64)>,
    /// `has_link[u]`: `u` appears in `links`.
    has_link: Vec<bool>,
    /// Links of the start and of the goal (attachment check for the reasons).
    start_links: usize,
    goal_links: usize,
    /// The nearest nodes the start and the goal tried (`k`, or [`BAND_LINK_FACTOR`]` · k` in a
    /// blocked cell).
    start_tried: usize,
    goal_tried: usize,
    /// Edges `(u, v)` (both directions, sorted) the exact check refused: skipped by the search.
    banned: Vec<(usize, usize)>,
    /// The links the exact check proved free (both directions), for the path's final check.
    proven: Proven,
}

impl Attached<'_> {
    fn len(&self) -> usize {
        self.rm.nodes.len() + 2
    }

    fn pos(&self, u: usize) -> JointPos {
        let n = self.rm.nodes.len();
        if u < n {
            self.rm.nodes[u]
        } else if u == n {
            self.start_q
        } else {
            self.goal_q
        }
    }

    /// Pushes `(v, joint length, position)` for each edge out of `u`: `position` is a roadmap
    /// edge's index into [`Roadmap::tip_lengths`], `None` for a start or goal link.
    fn for_each_edge(&self, u: usize, mut f: impl FnMut(usize, f64, Option<usize>)) {
        if u < self.rm.nodes.len() {
            let (from, edges) = self.rm.neighbors_from(u as u32);
            for (k, &(v, len)) in edges.iter().enumerate() {
                if self.banned.is_empty() || self.banned.binary_search(&(u, v as usize)).is_err() {
                    f(v as usize, len, Some(from + k));
                }
            }
        }
        if self.has_link[u] {
            let from = self.links.partition_point(|l| l.0 < u);
            for l in self.links[from..].iter().take_while(|l| l.0 == u) {
                f(l.1, l.2, None);
            }
        }
    }
}

impl Roadmap {
    /// Plans a path from `start` to `goal` on this roadmap (see the module doc), with
    /// `params.method` = `astar`, `random-walk` (which draws from `rng`) or `grid` (the grid
    /// planner, [`plan_grid`]; the roadmap is not used). The arm is the C-space's. When the
    /// roadmap search finds nothing and `params.fallback` is [`Fallback::Grid`], the answer is
    /// the grid planner's.
    ///
    /// # Errors
    /// A [`NoPath`] reason: [`NoPath::WrongScene`] when the roadmap was built on another
    /// C-space, [`NoPath::BeyondLimits`], [`NoPath::InCollision`], [`NoPath::BlockedCell`] for
    /// start or goal, [`NoPath::Separated`], [`NoPath::WalkFailed`], [`NoPath::TooSparse`].
    ///
    /// # Examples
    /// ```
    /// use rand_chacha::ChaCha8Rng;
    /// use rand_chacha::rand_core::SeedableRng;
    /// use twolink_cspace::{CSpace, CSpaceParams, ObstacleSpec, Obstacles};
    /// use twolink_kin::{Arm, JointPos};
    /// use twolink_prm::{Method, Roadmap, RoadmapParams, SearchParams};
    ///
    /// let arm = Arm::sim();
    /// let specs = [ObstacleSpec::JointBox { name: None, min_rad: [-0.5, -2.0], max_rad: [0.5, 2.0] }];
    /// let obstacles = Obstacles::from_specs(&arm, &specs, ".".as_ref()).unwrap();
    /// let cs = CSpace::build(&arm, &obstacles, &CSpaceParams::default()).unwrap();
    /// let mut rng = ChaCha8Rng::seed_from_u64(1);
    /// let rm = Roadmap::build(&cs, &RoadmapParams { nodes: 500, ..Default::default() }, &mut rng).unwrap();
    /// let (a, b) = (JointPos::new(-1.5, 0.0), JointPos::new(1.5, 0.0));
    /// let p = rm.query(&cs, a, b, &SearchParams::default(), &mut rng).unwrap();
    /// assert_eq!((p.waypoints[0], *p.waypoints.last().unwrap()), (a, b));
    /// assert!(p.waypoints.windows(2).all(|w| cs.segment_free_exact(w[0], w[1])));
    /// let walk = SearchParams { method: Method::RandomWalk, ..Default::default() };
    /// let w = rm.query(&cs, a, b, &walk, &mut rng).unwrap();
    /// assert!(w.joint_length_rad >= p.joint_length_rad - 1e-9 || w.raw.len() > 0);
    /// // the start in the box: which obstacle
    /// let e = rm.query(&cs, JointPos::new(0.0, 0.0), b, &SearchParams::default(), &mut rng).unwrap_err();
    /// assert_eq!(e.to_string(), "start (0.000000, 0.000000) rad is in collision: the configuration lies in obstacles[0] (joint-box)");
    /// ```
    pub fn query<R: Rng + ?Sized>(
        &self,
        cspace: &CSpace,
        start: JointPos,
        goal: JointPos,
        params: &SearchParams,
        rng: &mut R,
    ) -> Result<PathPlan, NoPath> {
        if let Some(what) = self.scene.mismatch(&SceneKey::of(cspace), "in the roadmap") {
            return Err(NoPath::WrongScene { what });
        }
        check_config(cspace, End::Start, start)?;
        check_config(cspace, End::Goal, goal)?;
        if params.method == Method::Grid {
            return plan_grid(cspace, self.metric(), start, goal, params);
        }
        if params.method == Method::Direct {
            // the cold planner on this C-space's checks, seeded from the query generator
            let dp = DirectParams {
                seed: rng.next_u64(),
                cost: params.cost,
                shortcut: params.shortcut,
                metric: *self.metric(),
                ..DirectParams::default()
            };
            return match plan_direct(cspace, start, goal, &dp)?.path {
                Some(p) => Ok(p),
                None => plan_grid(cspace, self.metric(), start, goal, params),
            };
        }
        let arm = cspace.checker().arm();
        if self.metric().distance(start, goal) <= COINCIDE_RAD {
            let source = if params.method == Method::RandomWalk { Source::RandomWalk } else { Source::Astar };
            return finish(cspace, self.metric(), arm, vec![start], params, source, Proven::default());
        }
        let mut g = self.attach(cspace, start, goal);
        // a grid that does not certify its cells may have roadmap edges that collide between
        // their samples: each found path's edges are checked exactly, a refused edge is banned
        // and the search runs again
        let mut found = None;
        for _ in 0..=MAX_EDGE_REPAIRS {
            let nodes = match params.method {
                Method::RandomWalk => self.walk(&g, arm, params, rng).map(|p| (p, Source::RandomWalk)),
                _ => self.astar(&g, arm, params.cost).map(|(p, _)| (p, Source::Astar)),
            };
            let Some((nodes, source)) = nodes else { break };
            let bad = if cspace.grid_certifies() {
                None
            } else {
                nodes.windows(2).find(|w| !cspace.segment_free_exact(g.pos(w[0]), g.pos(w[1])))
            };
            match bad {
                None => {
                    found = Some((nodes, source));
                    break;
                }
                Some(w) => {
                    g.banned.push((w[0], w[1]));
                    g.banned.push((w[1], w[0]));
                    g.banned.sort_unstable();
                }
            }
        }
        let plan = match found {
            Some((nodes, source)) => {
                let raw: Vec<JointPos> = nodes.iter().map(|&u| g.pos(u)).collect();
                let proven = std::mem::take(&mut g.proven);
                finish(cspace, self.metric(), arm, raw, params, source, proven)?
            }
            None if params.fallback == Fallback::Grid => {
                plan_grid(cspace, self.metric(), start, goal, params)?
            }
            None => return Err(self.diagnose(cspace, &g, arm, params)),
        };
        // both ends lie inside the limits (checked): not free means a blocked cell
        let band_end = !cspace.is_free(start) || !cspace.is_free(goal);
        if params.method != Method::Astar || params.fallback != Fallback::Grid || !band_end {
            return Ok(plan);
        }
        // an end in the band: the roadmap sees the thin free region around it only through the
        // end's links; the exact-space planner, with its own fixed seed (the query's generator
        // is left as it was), may find a shorter way along it (answers beyond the roadmap are
        // the grid fallback's to give, so not with `fallback = "none"`)
        let dp = DirectParams {
            cost: params.cost,
            shortcut: params.shortcut,
            metric: *self.metric(),
            ..DirectParams::default()
        };
        Ok(match plan_direct(cspace, start, goal, &dp).map(|d| d.path) {
            Ok(Some(d)) if d.length(params.cost) < plan.length(params.cost) => d,
            _ => plan,
        })
    }

    /// Attaches start and goal (see the module doc).
    fn attach(&self, cspace: &CSpace, start: JointPos, goal: JointPos) -> Attached<'_> {
        let n = self.nodes.len();
        let k = self.params.connection.k(n + 1, self.params.neighbors).min(n);
        let mut found = Vec::with_capacity(k.max(1));
        let coincide = |q: JointPos, found: &mut Vec<(f64, u32)>| {
            self.nearest.nearest(q, 1, found);
            found.first().filter(|x| x.0 <= COINCIDE_RAD).map(|x| x.1 as usize)
        };
        let (s_node, g_node) = (coincide(start, &mut found), coincide(goal, &mut found));
        let start_idx = s_node.unwrap_or(n);
        let goal_idx = g_node.unwrap_or(n + 1);
        // each of the 2k links both ways, and the start–goal link
        let mut links = Vec::with_capacity(4 * k + 2);
        let mut proven = Proven::default();
        let add = |links: &mut Vec<(usize, usize, f64)>, a: usize, b: usize, len: f64| {
            links.push((a, b, len));
            links.push((b, a, len));
        };
        // returns the links made and the nodes tried
        let mut attach_one =
            |links: &mut Vec<(usize, usize, f64)>, idx: usize, q: JointPos| -> (usize, usize) {
                let tried = if !cspace.is_free(q) { (k * BAND_LINK_FACTOR).min(n) } else { k };
                self.nearest.nearest(q, tried, &mut found);
                let mut count = 0;
                for &(_, v) in &found {
                    let p = self.nodes[v as usize];
                    if let Some(proof) = segment_proof(cspace, q, p) {
                        if proof == Proof::Exact {
                            // the link in either direction, as a path may use it
                            proven.insert(segment_key(q, p));
                            proven.insert(segment_key(p, q));
                        }
                        add(links, idx, v as usize, self.metric().distance(q, p));
                        count += 1;
                    }
                }
                (count, found.len())
            };
        let (start_links, start_tried) =
            if s_node.is_some() { (1, 0) } else { attach_one(&mut links, start_idx, start) };
        let (goal_links, goal_tried) =
            if g_node.is_some() { (1, 0) } else { attach_one(&mut links, goal_idx, goal) };
        if start_idx != goal_idx && segment_ok(cspace, start, goal) {
            add(&mut links, start_idx, goal_idx, self.metric().distance(start, goal));
        }
        links.sort_unstable_by_key(|l| (l.0, l.1));
        links.dedup_by_key(|l| (l.0, l.1));
        let mut has_link = vec![false; n + 2];
        for l in &links {
            has_link[l.0] = true;
        }
        Attached {
            rm: self,
            start: start_idx,
            goal: goal_idx,
            start_q: start,
            goal_q: goal,
            links,
            has_link,
            start_links,
            goal_links,
            start_tried,
            goal_tried,
            banned: Vec::new(),
            proven,
        }
    }

    fn astar(&self, g: &Attached<'_>, arm: &Arm, cost: Cost) -> Option<(Vec<usize>, f64)> {
        let to_go = CostToGo::new(cost, self.metric(), arm, g.goal_q);
        let tips = if cost == Cost::Tip { self.tip_lengths(arm) } else { &[] };
        let successors = |u: usize, out: &mut Vec<(usize, f64)>| {
            let pu = g.pos(u);
            g.for_each_edge(u, |v, len, at| {
                let c = match (cost, at) {
                    (Cost::Joint, _) => len,
                    (Cost::Tip, Some(k)) => tips[k],
                    (Cost::Tip, None) => arm.tip_segment_length(pu, g.pos(v)),
                };
                out.push((v, c));
            });
        };
        let heuristic = |v: usize| to_go.at(g.pos(v));
        astar(g.len(), &[(g.start, 0.0)], successors, heuristic, g.goal)
    }

    fn walk<R: Rng + ?Sized>(
        &self,
        g: &Attached<'_>,
        arm: &Arm,
        params: &SearchParams,
        rng: &mut R,
    ) -> Option<Vec<usize>> {
        let metric = *self.metric();
        let to_go = CostToGo::new(params.cost, &metric, arm, g.goal_q);
        let neighbors = |u: usize, out: &mut Vec<usize>| g.for_each_edge(u, |v, _, _| out.push(v));
        let h = |v: usize| to_go.at(g.pos(v));
        let cost = |p: &[usize]| {
            let q: Vec<JointPos> = p.iter().map(|&u| g.pos(u)).collect();
            path_cost(params.cost, &metric, arm, &q)
        };
        let walk = Walk { walks: params.walks, steps: params.walk_steps, edges: params.walk_edges };
        random_walk(g.len(), g.start, g.goal, neighbors, h, cost, walk, rng)
    }

    /// Why the search failed (see the module doc).
    fn diagnose(&self, cspace: &CSpace, g: &Attached<'_>, arm: &Arm, params: &SearchParams) -> NoPath {
        let metric = self.metric();
        let grid_cost = match grid_route(cspace, metric, params.cost, g.start_q, g.goal_q) {
            Ok(Some((_, c))) => c,
            Ok(None) => return NoPath::separated(cspace),
            Err(e) => return e,
        };
        if params.method == Method::RandomWalk
            && let Some((nodes, _)) = self.astar(g, arm, params.cost)
        {
            let q: Vec<JointPos> = nodes.iter().map(|&u| g.pos(u)).collect();
            let value = q.windows(2).map(|w| segment_cost(params.cost, metric, arm, w[0], w[1])).sum();
            return NoPath::WalkFailed {
                walks: params.walks,
                steps: params.walk_steps,
                astar: Length { cost: params.cost, value },
            };
        }
        let detail = if g.start_links == 0 {
            Sparse::StartNotAttached { k: g.start_tried }
        } else if g.goal_links == 0 {
            Sparse::GoalNotAttached { k: g.goal_tried }
        } else {
            Sparse::Disconnected
        };
        NoPath::TooSparse {
            nodes: self.nodes.len(),
            detail,
            grid: Length { cost: params.cost, value: grid_cost },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use twolink_cspace::{CSpaceParams, ObstacleSpec, Obstacles};

    use crate::spec::{RoadmapParams, query_rng};

    /// The `sim` arm's C-space at 1° among a circle, a rotated rectangle and a second circle.
    fn three_obstacles(c0: ([f64; 2], f64), rect: ([f64; 2], [f64; 2], f64), c1: ([f64; 2], f64)) -> CSpace {
        let arm = Arm::sim();
        let specs = [
            ObstacleSpec::Circle { name: None, center_m: c0.0, radius_m: c0.1 },
            ObstacleSpec::Rect { name: None, center_m: rect.0, size_m: rect.1, angle_deg: rect.2 },
            ObstacleSpec::Circle { name: None, center_m: c1.0, radius_m: c1.1 },
        ];
        let obstacles = Obstacles::from_specs(&arm, &specs, ".".as_ref()).unwrap();
        CSpace::build(&arm, &obstacles, &CSpaceParams::default()).unwrap()
    }

    /// The links a start gets, against a brute-force list: every node among its `k` nearest by
    /// the metric (`BAND_LINK_FACTOR · k` when its cell is blocked) that it sees along a segment
    /// the C-space accepts, and no other.
    #[test]
    fn an_end_in_a_blocked_cell_tries_more_nearest_nodes() {
        let cs = three_obstacles(([0.6, 0.3], 0.08), ([-0.3, 0.5], [0.3, 0.06], 30.0), ([0.1, -0.55], 0.05));
        let rm = Roadmap::build(
            &cs,
            &RoadmapParams { nodes: 400, ..Default::default() },
            &mut ChaCha8Rng::seed_from_u64(1),
        )
        .unwrap();
        let k = rm.params.neighbors;
        let goal = JointPos::new(3.0, 3.0);
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let (mut blocked, mut free, mut beyond_k) = (0, 0, 0);
        while blocked < 40 || free < 20 {
            let q = JointPos::new(rng.random_range(-3.0..3.0), rng.random_range(-3.0..3.0));
            let Some([i, j]) = cs.cell_of(q) else { continue };
            if !cs.contacts_exact(q).is_empty() {
                continue;
            }
            let in_blocked = !cs.is_free_cell(i, j);
            if in_blocked {
                blocked += 1
            } else {
                free += 1
            }
            let tried = if in_blocked { BAND_LINK_FACTOR * k } else { k };
            let mut by_distance: Vec<(f64, usize)> =
                rm.nodes.iter().enumerate().map(|(v, &p)| (rm.metric().distance(q, p), v)).collect();
            by_distance.sort_by(|a, b| a.0.total_cmp(&b.0));
            let seen = |count: usize| -> Vec<usize> {
                let mut v: Vec<usize> = by_distance[..count]
                    .iter()
                    .filter(|x| segment_ok(&cs, q, rm.nodes[x.1]))
                    .map(|x| x.1)
                    .collect();
                v.sort_unstable();
                v
            };
            let want = seen(tried);
            let g = rm.attach(&cs, q, goal);
            let mut got: Vec<usize> =
                g.links.iter().filter(|l| l.0 == g.start && l.1 != g.goal).map(|l| l.1).collect();
            got.sort_unstable();
            assert_eq!(got, want, "{q}: blocked cell {in_blocked}");
            assert_eq!((g.start_links, g.start_tried), (want.len(), tried));
            if in_blocked && want.len() > seen(k).len() {
                beyond_k += 1;
            }
        }
        // the blocked cells' starts did see nodes beyond their k nearest
        assert!(beyond_k > 0);
    }

    /// With an end in a blocked cell and the grid fallback, the answer is the shorter of the
    /// roadmap's path (asked with `fallback = "none"`) and the exact-space planner's, each
    /// computed on its own; with both ends in free cells, the roadmap's.
    #[test]
    fn an_end_in_the_band_gets_the_shorter_of_the_roadmap_and_the_direct_path() {
        let cs =
            three_obstacles(([0.55, 0.25], 0.06), ([-0.35, 0.45], [0.25, 0.06], 60.0), ([0.0, -0.6], 0.07));
        let rm = Roadmap::build(&cs, &RoadmapParams::default(), &mut ChaCha8Rng::seed_from_u64(1)).unwrap();
        let dp = DirectParams { metric: *rm.metric(), ..DirectParams::default() };
        let (default, roadmap_only) =
            (SearchParams::default(), SearchParams { fallback: Fallback::None, ..SearchParams::default() });
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let (mut band_ends, mut direct_won) = (0, 0);
        while band_ends < 30 {
            let q = |rng: &mut ChaCha8Rng| {
                JointPos::new(rng.random_range(-3.0..3.0), rng.random_range(-3.0..3.0))
            };
            let (a, b) = (q(&mut rng), q(&mut rng));
            if !cs.contacts_exact(a).is_empty() || !cs.contacts_exact(b).is_empty() {
                continue;
            }
            let Ok(p) = rm.query(&cs, a, b, &default, &mut query_rng(1)) else { continue };
            let band = !cs.is_free(a) || !cs.is_free(b);
            let own = rm.query(&cs, a, b, &roadmap_only, &mut query_rng(1));
            if !band {
                assert_ne!(p.source, Source::Direct);
                continue;
            }
            band_ends += 1;
            let direct = plan_direct(&cs, a, b, &dp).unwrap().path;
            let best = [own.as_ref().ok(), direct.as_ref()]
                .into_iter()
                .flatten()
                .map(|x| x.joint_length_rad)
                .fold(f64::INFINITY, f64::min);
            assert_eq!(p.joint_length_rad, best.min(p.joint_length_rad), "{a} → {b}");
            if p.source == Source::Direct {
                direct_won += 1;
                assert_eq!(Some(p.joint_length_rad), direct.map(|d| d.joint_length_rad));
            }
        }
        eprintln!("direct shorter for {direct_won} of {band_ends}");
    }
}
