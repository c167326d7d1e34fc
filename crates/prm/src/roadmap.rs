//! The roadmap: [`Roadmap::build`] places nodes on free C-space cells and connects them with
//! edges that `cspace`'s exact supercover check accepts, with the semantics of the thesis' `Init`
//! (SPEC §5):
//!
//! 1. draw a grid cell `(i, j)` uniformly (each index uniform over its range, from the injected
//!    generator: same seed, same roadmap, bit for bit);
//! 2. keep it if it is free and not already a node; its node sits at the cell centre;
//! 3. connect it to its `k` nearest *existing* nodes (joint-space distance of the params'
//!    [`JointMetric`], k-d tree in `knn.rs`; `k` = `neighbors`, or PRM*'s `⌈e(1 + 1/d) ln n⌉`)
//!    whenever [`CSpace::segment_free`] accepts the straight segment; cycles are allowed;
//! 4. stop at `nodes` nodes, when every free cell is a node, or after the draw bound (a partial
//!    roadmap, never a hang: [`RoadmapStats::requested`] then exceeds [`RoadmapStats::nodes`]).
//!
//! A roadmap is tied to the C-space it was built on by `CSpace::fingerprint`; queries and
//! [`Roadmap::load`](crate::Roadmap::load) refuse another scene.

use std::sync::OnceLock;

use rand::{Rng, RngExt};
use serde::{Deserialize, Serialize};
use twolink_cspace::CSpace;
use twolink_kin::{Arm, JointMetric, JointPos};

use crate::knn::Nearest;
use crate::spec::RoadmapParams;
use crate::{Error, Result};

/// Counts that describe a roadmap.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct RoadmapStats {
    /// Nodes placed.
    pub nodes: usize,
    /// Nodes asked for (`roadmap.nodes`); more than `nodes` when the build ran out of free
    /// cells or draws.
    pub requested: usize,
    /// Undirected edges.
    pub edges: usize,
    /// Connected components (an isolated node is one).
    pub components: usize,
    /// Nodes in the largest component.
    pub largest_component: usize,
    /// Nodes without an edge.
    pub isolated: usize,
    /// Cells drawn.
    pub draws: u64,
}

/// What the roadmap knows about the C-space it was built on, for mismatch messages.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct SceneKey {
    pub fingerprint: u64,
    pub shape: [usize; 2],
    pub resolution_rad: f64,
}

impl SceneKey {
    pub fn of(cspace: &CSpace) -> SceneKey {
        SceneKey {
            fingerprint: cspace.fingerprint(),
            shape: cspace.shape(),
            resolution_rad: cspace.resolution_rad(),
        }
    }

    /// What differs between `self` (the roadmap's) and `here`, or `None` when they match.
    pub fn mismatch(&self, here: &SceneKey, theirs: &str) -> Option<String> {
        if self.fingerprint == here.fingerprint {
            return None;
        }
        Some(if (self.resolution_rad - here.resolution_rad).abs() > 1e-12 {
            format!(
                "resolution {}° {theirs}, {}° here",
                twolink_kin::fmt_deg(self.resolution_rad),
                twolink_kin::fmt_deg(here.resolution_rad)
            )
        } else if self.shape != here.shape {
            format!("joint limits give {:?} cells {theirs}, {:?} here", self.shape, here.shape)
        } else {
            format!(
                "the arm, collision settings or obstacles differ (scene fingerprint {:016x} {theirs}, {:016x} here)",
                self.fingerprint, here.fingerprint
            )
        })
    }
}

/// A probabilistic roadmap on a C-space grid: nodes at free cell centres, edges that the
/// C-space's segment check accepts. Immutable once built; queries take `&self`.
#[derive(Clone, Debug)]
pub struct Roadmap {
    pub(crate) scene: SceneKey,
    pub(crate) params: RoadmapParams,
    /// Cell `(i, j)` of each node.
    pub(crate) cells: Vec<[u32; 2]>,
    /// Node positions (cell centres).
    pub(crate) nodes: Vec<JointPos>,
    /// Edges `[a, b]`, `a < b`, sorted.
    pub(crate) edges: Vec<[u32; 2]>,
    /// Adjacency (CSR): the neighbours of node `u` are `adj[offsets[u]..offsets[u + 1]]`, by
    /// index, each with the edge's joint-space length.
    offsets: Vec<u32>,
    adj: Vec<(u32, f64)>,
    /// Each entry of `adj`'s tip path length ([`Arm::tip_segment_length`]), computed by the
    /// first query with the tip cost (a query's A* would otherwise integrate thousands of edges
    /// again; the arm is the C-space's, which queries check by fingerprint).
    tip_lengths: OnceLock<Vec<f64>>,
    pub(crate) nearest: Nearest,
    pub(crate) stats: RoadmapStats,
}

impl Roadmap {
    /// Builds a roadmap on `cspace` (see the module doc for the procedure).
    ///
    /// # Errors
    /// [`Error::Param`] when `params` is out of range ([`RoadmapParams::validate`]). A C-space
    /// without free cells gives an empty roadmap, not an error.
    ///
    /// # Examples
    /// ```
    /// use rand_chacha::ChaCha8Rng;
    /// use rand_chacha::rand_core::SeedableRng;
    /// use twolink_cspace::{CSpace, CSpaceParams, ObstacleSpec, Obstacles};
    /// use twolink_kin::Arm;
    /// use twolink_prm::{Roadmap, RoadmapParams};
    ///
    /// let arm = Arm::sim();
    /// let specs = [ObstacleSpec::Circle { name: None, center_m: [0.6, 0.0], radius_m: 0.05 }];
    /// let obstacles = Obstacles::from_specs(&arm, &specs, ".".as_ref()).unwrap();
    /// let cs = CSpace::build(&arm, &obstacles, &CSpaceParams::default()).unwrap();
    /// let params = RoadmapParams { nodes: 300, ..Default::default() };
    /// let a = Roadmap::build(&cs, &params, &mut ChaCha8Rng::seed_from_u64(1)).unwrap();
    /// let b = Roadmap::build(&cs, &params, &mut ChaCha8Rng::seed_from_u64(1)).unwrap();
    /// assert_eq!(a.stats().nodes, 300);
    /// assert_eq!((a.nodes(), a.edges()), (b.nodes(), b.edges()));     // same seed, same roadmap
    /// assert!(a.edges().iter().all(|&[u, v]| cs.segment_free(a.node(u), a.node(v))));
    /// ```
    pub fn build<R: Rng + ?Sized>(cspace: &CSpace, params: &RoadmapParams, rng: &mut R) -> Result<Roadmap> {
        params.validate()?;
        let [n1, n2] = cspace.shape();
        let [m1, m2] = usable_cells(cspace);
        let free = cspace.free_count();
        // free cells with their centres inside the limits
        let usable_free = if [m1, m2] == [n1, n2] {
            free
        } else {
            (0..m1).map(|i| (0..m2).filter(|&j| cspace.is_free_cell(i, j)).count()).sum()
        };
        let target = params.nodes.min(usable_free);
        let bound = params.draw_bound(m1 * m2, usable_free);
        let mut taken = vec![0u64; (n1 * n2).div_ceil(64)];
        let mut nearest = Nearest::new(params.metric);
        let mut cells = Vec::with_capacity(target);
        let mut nodes = Vec::with_capacity(target);
        let mut edges = Vec::with_capacity(target * params.neighbors.min(64));
        let mut found = Vec::new();
        let mut draws = 0u64;
        let (m1_u32, m2_u32) = (m1 as u32, m2 as u32);
        while nodes.len() < target && draws < bound && m1 > 0 && m2 > 0 {
            draws += 1;
            let i = rng.random_range(0..m1_u32);
            let j = rng.random_range(0..m2_u32);
            let cell = i as usize * n2 + j as usize;
            if taken[cell / 64] >> (cell % 64) & 1 == 1 || !cspace.is_free_cell(i as usize, j as usize) {
                continue;
            }
            taken[cell / 64] |= 1 << (cell % 64);
            let q = cspace.center(i as usize, j as usize);
            let index = nodes.len() as u32;
            let k = params.connection.k(nodes.len() + 1, params.neighbors);
            nearest.nearest(q, k, &mut found);
            for &(_, other) in &found {
                if cspace.segment_free(nodes[other as usize], q) {
                    edges.push([other, index]);
                }
            }
            cells.push([i, j]);
            nodes.push(q);
            nearest.push(q);
        }
        Ok(Roadmap::assemble(SceneKey::of(cspace), *params, cells, nodes, edges, draws, Some(nearest)))
    }

    /// Puts the parts together: sorts the edges, builds the adjacency, the k-d tree (unless the
    /// build's, over the same nodes, is given) and the statistics. `edges` must be valid node
    /// pairs without self-loops or duplicates.
    pub(crate) fn assemble(
        scene: SceneKey,
        params: RoadmapParams,
        cells: Vec<[u32; 2]>,
        nodes: Vec<JointPos>,
        mut edges: Vec<[u32; 2]>,
        draws: u64,
        nearest: Option<Nearest>,
    ) -> Roadmap {
        for e in &mut edges {
            if e[0] > e[1] {
                e.swap(0, 1);
            }
        }
        let n = nodes.len();
        if !edges.is_sorted() {
            // a stable counting sort by the first node: the build makes its edges in order of
            // the second node, so this sorts them by (a, b) in O(edges); sort otherwise
            let mut start = vec![0usize; n + 1];
            for &[a, _] in &edges {
                start[a as usize + 1] += 1;
            }
            for u in 0..n {
                start[u + 1] += start[u];
            }
            let mut sorted = vec![[0u32; 2]; edges.len()];
            for &e in &edges {
                sorted[start[e[0] as usize]] = e;
                start[e[0] as usize] += 1;
            }
            edges = sorted;
            if !edges.is_sorted() {
                edges.sort_unstable();
            }
        }
        let mut degree = vec![0u32; n + 1];
        for &[a, b] in &edges {
            degree[a as usize + 1] += 1;
            degree[b as usize + 1] += 1;
        }
        let mut offsets = degree;
        for u in 0..n {
            offsets[u + 1] += offsets[u];
        }
        let mut fill: Vec<u32> = offsets[..n].to_vec();
        let mut adj = vec![(0u32, 0.0); edges.len() * 2];
        // the lower neighbours first, then the higher ones: every list sorted by index
        let lengths: Vec<f64> = edges
            .iter()
            .map(|&[a, b]| params.metric.distance(nodes[a as usize], nodes[b as usize]))
            .collect();
        // edges sorted by (a, b) give each b its lower neighbours a in ascending order
        for (e, &[a, b]) in edges.iter().enumerate() {
            adj[fill[b as usize] as usize] = (a, lengths[e]);
            fill[b as usize] += 1;
        }
        for (e, &[a, b]) in edges.iter().enumerate() {
            adj[fill[a as usize] as usize] = (b, lengths[e]);
            fill[a as usize] += 1;
        }
        let (components, largest_component) = components(n, &edges);
        let isolated = (0..n).filter(|&u| offsets[u] == offsets[u + 1]).count();
        let stats = RoadmapStats {
            nodes: n,
            requested: params.nodes,
            edges: edges.len(),
            components,
            largest_component,
            isolated,
            draws,
        };
        let nearest = nearest.unwrap_or_else(|| Nearest::from_points(params.metric, &nodes));
        Roadmap {
            scene,
            params,
            cells,
            nodes,
            edges,
            offsets,
            adj,
            tip_lengths: OnceLock::new(),
            nearest,
            stats,
        }
    }

    /// The tip path length of every entry of the adjacency, in its order: `adj[k]`'s is `[k]`
    /// (see `tip_lengths`). Each edge is integrated once, for its lower end, and its higher end
    /// finds it by a binary search in the lower end's sorted neighbours.
    pub(crate) fn tip_lengths(&self, arm: &Arm) -> &[f64] {
        self.tip_lengths.get_or_init(|| {
            let mut out = vec![0.0; self.adj.len()];
            for u in 0..self.nodes.len() {
                let (from, to) = (self.offsets[u] as usize, self.offsets[u + 1] as usize);
                for k in from..to {
                    let v = self.adj[k].0 as usize;
                    // every edge is in both ends' lists (`assemble`), so the lower end's entry
                    // is found; integrating again would give the same length
                    let lower = (v < u)
                        .then(|| self.neighbors(v as u32).binary_search_by_key(&(u as u32), |e| e.0).ok())
                        .flatten();
                    out[k] = match lower {
                        Some(at) => out[self.offsets[v] as usize + at],
                        None => arm.tip_segment_length(self.nodes[u], self.nodes[v]),
                    };
                }
            }
            out
        })
    }

    /// Node `u`'s neighbours as [`Roadmap::neighbors`], with their positions in the adjacency
    /// (the index into [`Roadmap::tip_lengths`]).
    pub(crate) fn neighbors_from(&self, u: u32) -> (usize, &[(u32, f64)]) {
        (self.offsets[u as usize] as usize, self.neighbors(u))
    }

    /// Node, edge and component counts.
    pub fn stats(&self) -> &RoadmapStats {
        &self.stats
    }

    /// The parameters it was built with.
    pub fn params(&self) -> &RoadmapParams {
        &self.params
    }

    /// The joint-space metric of its edges.
    pub fn metric(&self) -> &JointMetric {
        &self.params.metric
    }

    /// The node positions (free cell centres), in the order they were placed.
    pub fn nodes(&self) -> &[JointPos] {
        &self.nodes
    }

    /// Node `u`.
    ///
    /// # Panics
    /// If `u` is not a node index.
    pub fn node(&self, u: u32) -> JointPos {
        self.nodes[u as usize]
    }

    /// The C-space cell `(i, j)` of each node.
    pub fn cells(&self) -> &[[u32; 2]] {
        &self.cells
    }

    /// The edges as node index pairs `[a, b]` with `a < b`, sorted.
    pub fn edges(&self) -> &[[u32; 2]] {
        &self.edges
    }

    /// The edges as segments, for drawing.
    pub fn edge_segments(&self) -> impl Iterator<Item = (JointPos, JointPos)> + '_ {
        self.edges.iter().map(|&[a, b]| (self.nodes[a as usize], self.nodes[b as usize]))
    }

    /// The neighbours of node `u` by index, each with the joint-space length of the edge.
    ///
    /// # Panics
    /// If `u` is not a node index.
    pub fn neighbors(&self, u: u32) -> &[(u32, f64)] {
        &self.adj[self.offsets[u as usize] as usize..self.offsets[u as usize + 1] as usize]
    }

    /// The fingerprint of the C-space it was built on ([`CSpace::fingerprint`]).
    pub fn fingerprint(&self) -> u64 {
        self.scene.fingerprint
    }

    /// Checks that the roadmap belongs to `cspace`.
    ///
    /// # Errors
    /// [`Error::SceneMismatch`] naming what differs.
    pub fn check_scene(&self, cspace: &CSpace) -> Result<()> {
        match self.scene.mismatch(&SceneKey::of(cspace), "in the roadmap") {
            None => Ok(()),
            Some(what) => Err(Error::SceneMismatch { path: None, what }),
        }
    }
}

/// The cells per joint whose centres lie inside the joint limits ([`CSpace::usable_cells`]).
pub(crate) fn usable_cells(cspace: &CSpace) -> [usize; 2] {
    cspace.usable_cells()
}

/// Number of connected components and the size of the largest (union–find).
fn components(n: usize, edges: &[[u32; 2]]) -> (usize, usize) {
    let mut parent: Vec<u32> = (0..n as u32).collect();
    fn find(parent: &mut [u32], mut x: u32) -> u32 {
        while parent[x as usize] != x {
            parent[x as usize] = parent[parent[x as usize] as usize];
            x = parent[x as usize];
        }
        x
    }
    for &[a, b] in edges {
        let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
        if ra != rb {
            parent[ra.max(rb) as usize] = ra.min(rb);
        }
    }
    let mut size = vec![0usize; n];
    for x in 0..n as u32 {
        let r = find(&mut parent, x);
        size[r as usize] += 1;
    }
    let components = size.iter().filter(|&&s| s > 0).count();
    (components, size.into_iter().max().unwrap_or(0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn components_by_union_find() {
        assert_eq!(components(0, &[]), (0, 0));
        assert_eq!(components(5, &[[0, 1], [1, 2], [3, 4]]), (2, 3));
        assert_eq!(components(4, &[[2, 3]]), (3, 2));
    }

    #[test]
    fn tip_lengths_are_each_edges_tip_length_both_ways() {
        use rand::SeedableRng;
        use twolink_cspace::{CSpaceParams, ObstacleSpec, Obstacles};
        let arm = Arm::sim();
        let specs = [ObstacleSpec::Circle { name: None, center_m: [0.6, 0.2], radius_m: 0.08 }];
        let obstacles = Obstacles::from_specs(&arm, &specs, ".".as_ref()).unwrap();
        let params = CSpaceParams { resolution_rad: 2f64.to_radians(), ..Default::default() };
        let cs = CSpace::build(&arm, &obstacles, &params).unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let rm = Roadmap::build(&cs, &RoadmapParams { nodes: 300, ..Default::default() }, &mut rng).unwrap();
        let tips = rm.tip_lengths(&arm);
        assert_eq!(tips.len(), 2 * rm.stats().edges);
        for u in 0..rm.nodes.len() as u32 {
            let (from, edges) = rm.neighbors_from(u);
            for (k, &(v, _)) in edges.iter().enumerate() {
                // integrated from the lower end: the reverse direction agrees to rounding
                let want = arm.tip_segment_length(rm.nodes[u as usize], rm.nodes[v as usize]);
                assert!((tips[from + k] - want).abs() <= 1e-12 * want.max(1.0), "{u} → {v}");
            }
        }
        // the cache is filled once: a second call returns the same slice
        assert!(std::ptr::eq(tips, rm.tip_lengths(&arm)));
    }
}
