//! Random scenes and queries for the planner: [`Scenario::draw`] takes its decisions from a
//! [`Draw`] source, a seeded ChaCha8 generator (the soak test, `crates/prm/tests/soak.rs`) or the
//! fuzzer's bytes (the `pipeline` fuzz target, `fuzz/fuzz_targets/pipeline.rs`, which includes
//! this file and `audit.rs` with `#[path]`). Only `twolink-kin`, `-cspace`, `-prm`, `rand` and
//! `rand_chacha` are used, so both builds have what it needs.
//!
//! A scenario: an arm (`sim`, `lab` or a custom one with overhangs and narrower limits), up to a
//! few obstacles of every kind but images (circles, rotated rectangles, star-shaped polygons,
//! taught circles, joint boxes; placed anywhere from the base out past the reach), a coarse
//! C-space (collision mode, certified cells, margin, link body), a roadmap (nodes, neighbours or
//! PRM*, joint weights, draw bound, seed), search settings, and queries whose ends are drawn in
//! a free cell (a third of them, picked once the C-space is built: [`End::Free`]), near contact
//! (0.5–6 mm from an obstacle by the exact geometry, usually in a blocked cell:
//! [`End::NearContact`]), uniformly over the limits, on cell centres, on cell boundaries, on the joint limits, at or next to the start, or
//! beyond the limits.

// Each user (the soak test, the fuzz target) uses a different part of this file.
#![allow(dead_code)]

use std::f64::consts::PI;

use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use twolink_cspace::{BodyShape, CSpace, CSpaceParams, CollisionMode, ObstacleSpec};
use twolink_kin::{Arm, ArmParams, JointLimits, JointMetric, JointPos, Link, Point2, Preset};
use twolink_prm::{Connection, Cost, RoadmapParams, SearchParams};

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
    /// Only certified `full-link` or `tip` C-spaces.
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
    /// The soak test's: grids of 2–6° in every collision mode, certified or not (every returned
    /// path is checked exactly in both), up to 6 obstacles, 400 nodes, 2 queries, dense checks
    /// every 0.1°.
    pub fn soak() -> Options {
        Options {
            resolution_deg: [2.0, 6.0],
            certified_only: false,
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
    /// Near contact: from the point of a free cell ([`End::Free`] with no offset) along the
    /// joint-space direction `angle`, the configuration where the exact clearance (links or tip,
    /// less the margin) first falls to `clearance_m` (0.5–6 mm), found by bisection towards the
    /// first colliding sample (steps of half a cell, at most 40 cells out): exactly free, but
    /// usually in a blocked cell. The free cell's point when nothing collides along the ray.
    NearContact {
        /// Which free cell, in `[0, 1]`.
        pick: f64,
        /// Direction in the joint plane, radians.
        angle: f64,
        /// Target clearance, metres.
        clearance_m: f64,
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
            End::NearContact { pick, angle, clearance_m } => {
                let from = End::Free { pick, offset: [0.0, 0.0] }.resolve(cs, None);
                near_contact(cs, from, angle, clearance_m)
            }
            End::NearStart { dq1 } => {
                let s = start.unwrap_or(lim.lo);
                JointPos::new((s.q1 + dq1).clamp(lim.lo.q1, lim.hi.q1), s.q2)
            }
        }
    }
}

/// The exact clearance at `q` less the margin (the links, or the tip in `tip`/`tip-ik` mode), or
/// −1 inside a joint box or beyond the limits.
pub fn exact_slack(cs: &CSpace, q: JointPos) -> f64 {
    if !cs.limits().contains(q) || !cs.checker().contacts(q, -1.0).is_empty() {
        return -1.0;
    }
    let c = match cs.params().collision {
        CollisionMode::FullLink => cs.checker().clearance(q),
        _ => cs.checker().tip_clearance(q),
    };
    c - cs.params().margin_m
}

/// See [`End::NearContact`].
fn near_contact(cs: &CSpace, from: JointPos, angle: f64, clearance_m: f64) -> JointPos {
    let step = 0.5 * cs.resolution_rad();
    let dir = JointPos::new(step * angle.cos(), step * angle.sin());
    if exact_slack(cs, from) <= clearance_m {
        return from;
    }
    let mut lo = from;
    for _ in 0..80 {
        let hi = lo + dir;
        if exact_slack(cs, hi) <= clearance_m {
            let mut hi = hi;
            for _ in 0..60 {
                let mid = twolink_kin::interpolate(lo, hi, 0.5);
                if exact_slack(cs, mid) > clearance_m {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            return lo;
        }
        lo = hi;
    }
    from
}

/// A query end (see the module doc); `is_start`: the query's start (else its goal).
fn draw_end(d: &mut impl Draw, arm: &Arm, step: f64, is_start: bool) -> End {
    let lim = arm.limits();
    let (lo, hi) = (<[f64; 2]>::from(lim.lo), <[f64; 2]>::from(lim.hi));
    let mut q = [d.range(lo[0], hi[0]), d.range(lo[1], hi[1])];
    let cells = |j: usize| ((hi[j] - lo[j]) / step).floor();
    match d.below(20) {
        0..=6 => {
            let pick = d.unit();
            return End::Free { pick, offset: [d.range(-1.0, 1.0), d.range(-1.0, 1.0)] };
        }
        7..=9 => {
            let pick = d.unit();
            let angle = d.range(-PI, PI);
            return End::NearContact { pick, angle, clearance_m: d.range(0.0005, 0.006) };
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
