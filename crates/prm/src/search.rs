//! Graph searches over dense node indices `0..n`, taking the graph as closures (in the manner of
//! `pathfinding::astar`): [`astar`] (optimal) and [`random_walk`] (the thesis' goal-directed walk).
//! The roadmap query and the grid planner both call them.
//!
//! **The random walk** (thesis §4.3, whose text gives the rules but not D, W or the weights):
//! edges are weighted by how close to the goal they lead (`h`, the cost's lower bound to the
//! goal). A walk starts at the start and keeps its path and the nodes it visited; at each step
//! 1. the candidates are the current node's neighbours the walk has not visited (a revisit is
//!    never taken); if none is left the walk backs up one node (the dead end stays visited);
//! 2. if the goal is a candidate it is taken;
//! 3. otherwise `edges` candidates are drawn at random (without replacement) and the one closest
//!    to the goal is the move; a move closer to the goal than the current node is taken;
//! 4. a move away from the goal makes the walk back up and retry: to the last node of its path
//!    (the current one included) that still has an unvisited neighbour closer to the goal than
//!    itself, where it draws again; only when no node of the path has one is the move away
//!    taken (the way around an obstacle).
//!
//! Each advance, back-up or redraw is one of at most `steps` steps (the thesis' W). `walks`
//! walks (D) are made; of those that reach the goal, the one of least cost is returned (the
//! first on a tie). A walk is thus a goal-greedy depth-first search with random tie-breaking
//! among the drawn edges: within enough steps it reaches the goal whenever the goal is connected.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use rand::{Rng, RngExt};

/// A heap entry: lowest `f` first, then lowest node index (deterministic ties). `f` is kept as
/// the integer key of [`f64::total_cmp`]'s order, computed once per entry rather than at every
/// comparison of the heap.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Open {
    key: i64,
    g: f64,
    node: u32,
}

impl Open {
    fn new(f: f64, g: f64, node: usize) -> Open {
        // as `f64::total_cmp` orders: flip the magnitude bits of negative values
        let bits = f.to_bits() as i64;
        let key = bits ^ (((bits >> 63) as u64) >> 1) as i64;
        Open { key, g, node: node as u32 }
    }
}

impl Eq for Open {}

impl Ord for Open {
    fn cmp(&self, other: &Self) -> Ordering {
        other.key.cmp(&self.key).then_with(|| other.node.cmp(&self.node))
    }
}

impl PartialOrd for Open {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// The least-cost path from any of `sources` (node, initial cost) to `goal`, and its cost.
///
/// `successors(u, out)` pushes `(v, cost of u → v)` for each edge out of `u` (costs ≥ 0);
/// `heuristic(v)` must not overestimate the cost from `v` to `goal` (then the path is optimal;
/// nodes are reopened when a cheaper way is found, so consistency is not required). Nodes are
/// `0..n`. Returns `None` when `goal` cannot be reached.
pub(crate) fn astar(
    n: usize,
    sources: &[(usize, f64)],
    mut successors: impl FnMut(usize, &mut Vec<(usize, f64)>),
    heuristic: impl Fn(usize) -> f64,
    goal: usize,
) -> Option<(Vec<usize>, f64)> {
    const NONE: u32 = u32::MAX;
    let mut g = vec![f64::INFINITY; n];
    let mut parent = vec![NONE; n];
    // sized for a roadmap query's frontier (K neighbours per expanded node)
    let mut heap = BinaryHeap::with_capacity(256);
    for &(s, c) in sources {
        if c < g[s] {
            g[s] = c;
            parent[s] = NONE;
            heap.push(Open::new(c + heuristic(s), c, s));
        }
    }
    let mut out = Vec::with_capacity(32);
    while let Some(Open { g: gu, node, .. }) = heap.pop() {
        let u = node as usize;
        if gu > g[u] {
            continue; // stale entry
        }
        if u == goal {
            let mut path = vec![u];
            let mut x = u;
            while parent[x] != NONE {
                x = parent[x] as usize;
                path.push(x);
            }
            path.reverse();
            return Some((path, gu));
        }
        out.clear();
        successors(u, &mut out);
        for &(v, c) in &out {
            let gv = gu + c;
            if gv < g[v] {
                g[v] = gv;
                parent[v] = node;
                heap.push(Open::new(gv + heuristic(v), gv, v));
            }
        }
    }
    None
}

/// The random walk's parameters (`[search]` `walks`, `walk_steps`, `walk_edges`).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Walk {
    pub walks: usize,
    pub steps: usize,
    pub edges: usize,
}

/// The thesis' goal-directed random walk (see the module doc) from `start` to `goal` over nodes
/// `0..n`: `neighbors(u, out)` pushes the neighbours of `u`, `h(v)` ranks them (lower is closer
/// to the goal), `cost(path)` ranks the walks that arrive. Returns the best arriving walk.
#[allow(clippy::too_many_arguments)]
pub(crate) fn random_walk<R: Rng + ?Sized>(
    n: usize,
    start: usize,
    goal: usize,
    mut neighbors: impl FnMut(usize, &mut Vec<usize>),
    h: impl Fn(usize) -> f64,
    cost: impl Fn(&[usize]) -> f64,
    p: Walk,
    rng: &mut R,
) -> Option<Vec<usize>> {
    if start == goal {
        return Some(vec![start]);
    }
    // visited[v] == walk number + 1 when v was visited in the current walk (no clearing)
    let mut visited = vec![0u32; n];
    let mut best: Option<(f64, Vec<usize>)> = None;
    // the path: node, its h, and whether it is known to have no unvisited closer neighbour
    let mut path: Vec<(usize, f64, bool)> = Vec::new();
    let mut cand = Vec::new();
    let mut scratch = Vec::new();
    for walk in 0..p.walks {
        let mark = walk as u32 + 1;
        path.clear();
        path.push((start, h(start), false));
        visited[start] = mark;
        let mut arrived = false;
        for _ in 0..p.steps {
            let Some(&(cur, h_cur, _)) = path.last() else { break };
            cand.clear();
            neighbors(cur, &mut cand);
            cand.retain(|&v| visited[v] != mark);
            if cand.is_empty() {
                path.pop();
                continue;
            }
            if cand.contains(&goal) {
                path.push((goal, 0.0, false));
                arrived = true;
                break;
            }
            // draw `edges` of them (a partial Fisher–Yates shuffle), keep the closest
            let m = p.edges.min(cand.len());
            for i in 0..m {
                let j = i + rng.random_range(0..(cand.len() - i) as u32) as usize;
                cand.swap(i, j);
            }
            let (mut next, mut h_next) = (cand[0], h(cand[0]));
            for &v in &cand[1..m] {
                let hv = h(v);
                if hv < h_next || (hv == h_next && v < next) {
                    (next, h_next) = (v, hv);
                }
            }
            if h_next >= h_cur {
                // moving away: back up to the last node of the path that can still descend
                let mut resume = None;
                for k in (0..path.len()).rev() {
                    let (u, hu, exhausted) = path[k];
                    if exhausted {
                        continue;
                    }
                    scratch.clear();
                    neighbors(u, &mut scratch);
                    if scratch.iter().any(|&v| visited[v] != mark && h(v) < hu) {
                        resume = Some(k);
                        break;
                    }
                    path[k].2 = true; // visited only grows: it stays exhausted
                }
                if let Some(k) = resume {
                    path.truncate(k + 1);
                    continue;
                }
            }
            visited[next] = mark;
            path.push((next, h_next, false));
        }
        if arrived {
            let nodes: Vec<usize> = path.iter().map(|x| x.0).collect();
            let c = cost(&nodes);
            if best.as_ref().is_none_or(|(bc, _)| c < *bc) {
                best = Some((c, nodes));
            }
        }
    }
    best.map(|(_, p)| p)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// The heap's integer keys order entries as `f64::total_cmp` does (then by node), for
    /// values of every sign, zeros of both signs, infinities and NaN.
    #[test]
    fn open_keys_order_as_total_cmp() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut fs = vec![0.0, -0.0, 1.0, -1.0, f64::INFINITY, f64::NEG_INFINITY, f64::NAN, -f64::NAN];
        fs.extend([f64::MIN_POSITIVE, -f64::MIN_POSITIVE, 5e-324, -5e-324, f64::MAX, f64::MIN]);
        fs.extend((0..200).map(|_| (rng.random::<f64>() - 0.5) * 10f64.powi(rng.random_range(-8..8))));
        for (i, &a) in fs.iter().enumerate() {
            for (j, &b) in fs.iter().enumerate() {
                let (x, y) = (Open::new(a, 0.0, i), Open::new(b, 0.0, j));
                // the heap pops the greatest: the lowest f, then the lowest node
                let want = b.total_cmp(&a).then_with(|| j.cmp(&i));
                assert_eq!(x.cmp(&y), want, "{a} vs {b}");
            }
        }
    }

    /// A w × h 4-connected lattice with some nodes removed.
    fn lattice(w: usize, h: usize, blocked: &[usize]) -> impl Fn(usize, &mut Vec<(usize, f64)>) + '_ {
        move |u, out| {
            let (x, y) = (u % w, u / w);
            let mut push = |v: usize| {
                if !blocked.contains(&v) {
                    out.push((v, 1.0));
                }
            };
            if x > 0 {
                push(u - 1);
            }
            if x + 1 < w {
                push(u + 1);
            }
            if y > 0 {
                push(u - w);
            }
            if y + 1 < h {
                push(u + w);
            }
        }
    }

    #[test]
    fn astar_is_optimal_around_a_wall() {
        // 5 × 5, a wall at x = 2 for y = 0..=3: from (0,0) to (4,0) the way is over y = 4
        let blocked = [2, 7, 12, 17];
        let succ = lattice(5, 5, &blocked);
        let manhattan = |u: usize| ((u % 5) as f64 - 4.0).abs() + (u / 5) as f64;
        let (path, cost) = astar(25, &[(0, 0.0)], &succ, manhattan, 4).unwrap();
        assert_eq!(cost, 12.0);
        assert_eq!(path.len(), 13);
        assert_eq!((path[0], path[12]), (0, 4));
        // with a zero heuristic (Dijkstra) the same cost
        assert_eq!(astar(25, &[(0, 0.0)], &succ, |_| 0.0, 4).unwrap().1, 12.0);
        // closed off
        let succ = lattice(5, 5, &[2, 7, 12, 17, 22]);
        assert!(astar(25, &[(0, 0.0)], succ, |_| 0.0, 4).is_none());
    }

    #[test]
    fn random_walk_arrives_and_is_never_better_than_astar() {
        let blocked = [2, 7, 12, 17];
        let succ = lattice(5, 5, &blocked);
        let nb = |u: usize, out: &mut Vec<usize>| {
            let mut v = Vec::new();
            succ(u, &mut v);
            out.extend(v.into_iter().map(|x| x.0));
        };
        let h = |u: usize| ((u % 5) as f64 - 4.0).abs() + (u / 5) as f64;
        let cost = |p: &[usize]| (p.len() - 1) as f64;
        let p = Walk { walks: 20, steps: 200, edges: 2 };
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let path = random_walk(25, 0, 4, nb, h, cost, p, &mut rng).unwrap();
        assert_eq!((path[0], *path.last().unwrap()), (0, 4));
        assert!(path.windows(2).all(|w| {
            let mut v = Vec::new();
            succ(w[0], &mut v);
            v.iter().any(|x| x.0 == w[1])
        }));
        assert!(cost(&path) >= 12.0);
        // same seed, same walk
        let again = random_walk(25, 0, 4, nb, h, cost, p, &mut ChaCha8Rng::seed_from_u64(3)).unwrap();
        assert_eq!(path, again);
        // unreachable: no walk arrives
        let closed = [2, 7, 12, 17, 22];
        let succ2 = lattice(5, 5, &closed);
        let nb2 = |u: usize, out: &mut Vec<usize>| {
            let mut v = Vec::new();
            succ2(u, &mut v);
            out.extend(v.into_iter().map(|x| x.0));
        };
        assert!(random_walk(25, 0, 4, nb2, h, cost, p, &mut rng).is_none());
    }
}
