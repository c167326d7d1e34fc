//! Path shortening, deterministic, every new segment checked by the planner's segment test
//! (`path::segment_ok`: the certified grid where it proves a segment free, else the exact
//! continuous check, so a shortened path may run through the band the certified grid blocks).
//! On a certified grid the steps below first run with the grid's check alone (a few word reads
//! per segment), then again with the exact test on the much shorter result:
//!
//! 1. **Greedy farthest visible.** From waypoint `i`, the farthest later waypoint `j` whose
//!    straight segment from `i` is free and costs no more than the sub-path `i..j` replaces that
//!    sub-path; continue from `j`.
//! 2. **Corner cutting.** At each interior waypoint `v` between `a` and `b`, try the points
//!    `a' = v + t(a − v)`, `b' = v + t(b − v)` for `t = ½, ¼, ⅛, 1/16`: if `a'–b'` is free
//!    (`a–a'` and `b'–b` are parts of the path's own segments) and `a, a', b', b` is cheaper than
//!    `a, v, b` by at least 0.2 % of the path's cost ([`MIN_CUT_GAIN`]), the corner `v` becomes
//!    the two points `a', b'`.
//!    Two passes, then step 1 again.
//!
//! The exact round repeats steps 1 and 2 (with the cut fractions down to 1/64) while the cost
//! drops by more than 0.1 %, at most four times. After the grid's round, its step 1 is local:
//! from each kept waypoint it looks two ahead ([`LOCAL_REACH`]), dropping a waypoint whose
//! neighbours see each other. The grid's round has already joined every pair of waypoints the
//! grid sees; a longer segment that only the exact check proves runs through the band, within
//! the growth bound of an obstacle, and the long candidates the exact rounds would try again are
//! nearly all refused (one distance evaluation or more each): on the bench query they took
//! nearly half of the exact checks' evaluations, and on `scenes/peers` the paths' total length
//! moved by 0.002 % without them. Without the grid's round (a grid that does not certify), step 1
//! looks at every waypoint. The result never costs more than the input
//! (each accepted change lowers the cost). The rounds ask about many segments more than once (a
//! round ends with step 1 on the path the next one starts with): each segment is tested once and
//! its answer kept, and the segments the exact check proved free are handed to the final check
//! of the result, which does not check them again: with them the query's start and goal links
//! that it proved, and the parts of proven segments that corner cuts keep.
//!
//! **Bounded work.** Each corner cut adds a waypoint, and under the tip cost step 1 rarely takes
//! them away again (a curved joint path can have a shorter tip path than the straight joint
//! segment), so unbounded cutting doubled the path each pass (18 → 89 → 216 → … waypoints, and
//! step 1 is quadratic in them). Cutting stops adding waypoints at [`MAX_WAYPOINTS`]; step 1 asks
//! "costs at most the sub-path?" through [`SegmentCost::at_most`], which for the tip length
//! answers from two forward kinematics unless the answer is close.

use std::cell::RefCell;

use twolink_cspace::CSpace;
use twolink_kin::{JointPos, interpolate};

use crate::path::{Proof, Proven, SegmentCost, segment_key, segment_proof};

/// The most waypoints corner cutting grows a path to (a longer input is cut no further).
pub(crate) const MAX_WAYPOINTS: usize = 64;

/// A corner is cut only if that saves at least this share of the path's cost (at the start of the
/// round). Smaller cuts bevel the path into a polyline that hugs the obstacle: on the default
/// scene, cutting for any gain gave 21 waypoints and a 3.356 rad path, and the thesis timing (equal
/// time per segment) then asked 4.5 rad/s of the lab arm (0.77 rad tracking error); at 0.2 % it
/// is 6 waypoints and 3.398 rad (+1.3 %), tracked within 0.050 rad.
const MIN_CUT_GAIN: f64 = 0.002;

/// Relative slack when comparing costs (quadrature noise of the tip length).
const SLACK: f64 = 1e-12;

/// Shortens `path` (at least one waypoint) with the two steps of the module doc, by the segment
/// cost `cost`.
///
/// Also returns the segments the exact continuous check proved free on the way (keys of
/// [`segment_key`]): the final check of the result need not run that check on them again.
///
/// `given` holds segments of `path` the exact check proved before (a query's start and goal
/// links): with the segments proved here, and the parts of proven segments that a corner cut
/// keeps (`a–a'` of a proven `a–v`: every configuration of the part is one of the whole's, to
/// rounding of `a'`, ulps against the check's ε/2 of slack), they are handed back.
pub(crate) fn shortcut(
    cspace: &CSpace,
    path: &[JointPos],
    cost: &SegmentCost,
    given: Proven,
) -> (Vec<JointPos>, Proven) {
    let mut p = path.to_vec();
    // after the grid's global pass, the exact rounds' step 1 looks two waypoints ahead
    let mut reach = usize::MAX;
    if cspace.grid_certifies() {
        let grid = |a: JointPos, b: JointPos| cspace.segment_free(a, b);
        p = round(&p, &grid, cost, &CUTS[..4], &|_: Part| {}, usize::MAX);
        reach = LOCAL_REACH;
    }
    // `segment_ok`, remembering what the exact check proved
    let proven = RefCell::new(given);
    let ok = |a: JointPos, b: JointPos| match segment_proof(cspace, a, b) {
        Some(Proof::Exact) => {
            proven.borrow_mut().insert(segment_key(a, b));
            true
        }
        Some(Proof::Grid) => true,
        None => false,
    };
    let part = |(whole, part): Part| {
        let mut proven = proven.borrow_mut();
        if proven.contains(&segment_key(whole.0, whole.1)) {
            proven.insert(segment_key(part.0, part.1));
        }
    };
    let p = exact_rounds(p, &ok, cost, &part, reach);
    (p, proven.into_inner())
}

/// A segment a corner cut keeps part of, and the part: `((a, v), (a, a'))` or `((v, b), (b', b))`.
pub(crate) type Part = ((JointPos, JointPos), (JointPos, JointPos));

/// The exact rounds of the module doc with the segment test `free`: steps 1 and 2 (cut fractions
/// down to 1/64) while the cost drops by more than 0.1 %, at most four times, step 1 looking at
/// most `reach` waypoints ahead. Never costs more than `path`. The roadmap's and the grid's
/// shortcutting end with it, and so does `direct`'s. `part` hears of each part of a segment that
/// a corner cut keeps.
pub(crate) fn exact_rounds(
    mut p: Vec<JointPos>,
    free: &impl Fn(JointPos, JointPos) -> bool,
    cost: &SegmentCost,
    part: &impl Fn(Part),
    reach: usize,
) -> Vec<JointPos> {
    let total = |p: &[JointPos]| p.windows(2).map(|w| cost.of(w[0], w[1])).sum::<f64>();
    // the rounds ask about the same segments again (a round ends with step 1 on the path the
    // next begins with, and a failed corner cut is tried again): each is checked once
    let known = RefCell::new(rustc_hash::FxHashMap::default());
    let free = |a: JointPos, b: JointPos| {
        let key = segment_key(a, b);
        if let Some(&f) = known.borrow().get(&key) {
            return f;
        }
        let f = free(a, b);
        known.borrow_mut().insert(key, f);
        f
    };
    let mut c = total(&p);
    for _ in 0..4 {
        let next = round(&p, &free, cost, &CUTS, part, reach);
        let cn = total(&next);
        if cn < c * (1.0 - SLACK) {
            p = next;
        }
        if cn >= c * (1.0 - 1e-3) {
            break;
        }
        c = cn;
    }
    p
}

/// How far ahead step 1 of the exact rounds looks once the grid's round has run: two waypoints,
/// so it drops a waypoint whose neighbours see each other (see the module doc).
const LOCAL_REACH: usize = 2;

/// The cut fractions of step 2.
const CUTS: [f64; 6] = [0.5, 0.25, 0.125, 0.0625, 0.03125, 0.015625];

/// Step 1 (looking at most `reach` waypoints ahead), two passes of step 2, step 1 again, with the
/// segment test `free`.
fn round(
    path: &[JointPos],
    free: &impl Fn(JointPos, JointPos) -> bool,
    cost: &SegmentCost,
    cuts: &[f64],
    part: &impl Fn(Part),
    reach: usize,
) -> Vec<JointPos> {
    let mut p = farthest_visible_within(free, path, cost, reach);
    let total: f64 = p.windows(2).map(|w| cost.of(w[0], w[1])).sum();
    let min_gain = total * MIN_CUT_GAIN;
    for _ in 0..2 {
        let before = p.len();
        p = cut_corners(free, &p, cost, cuts, min_gain, part);
        if p.len() == before {
            break;
        }
    }
    farthest_visible_within(free, &p, cost, reach)
}

/// Step 1: from each kept waypoint, the farthest later one joined by a free straight segment that
/// costs no more than the sub-path it replaces.
pub(crate) fn farthest_visible(
    free: &impl Fn(JointPos, JointPos) -> bool,
    path: &[JointPos],
    cost: &SegmentCost,
) -> Vec<JointPos> {
    farthest_visible_within(free, path, cost, usize::MAX)
}

/// [`farthest_visible`] looking at most `reach` waypoints ahead of each kept one.
fn farthest_visible_within(
    free: &impl Fn(JointPos, JointPos) -> bool,
    path: &[JointPos],
    cost: &SegmentCost,
    reach: usize,
) -> Vec<JointPos> {
    let n = path.len();
    if n <= 2 {
        return path.to_vec();
    }
    let mut prefix = Vec::with_capacity(n);
    prefix.push(0.0);
    for w in path.windows(2) {
        let last = prefix[prefix.len() - 1];
        prefix.push(last + cost.of(w[0], w[1]));
    }
    let mut out = Vec::with_capacity(n);
    out.push(path[0]);
    let mut i = 0;
    while i < n - 1 {
        let mut j = (n - 1).min(i.saturating_add(reach));
        while j > i + 1 {
            let sub = prefix[j] - prefix[i];
            if cost.at_most(path[i], path[j], sub * (1.0 + SLACK)) && free(path[i], path[j]) {
                break;
            }
            j -= 1;
        }
        out.push(path[j]);
        i = j;
    }
    out
}

/// Step 2, one pass; a corner is cut only while the result stays within [`MAX_WAYPOINTS`].
fn cut_corners(
    free: &impl Fn(JointPos, JointPos) -> bool,
    path: &[JointPos],
    cost: &SegmentCost,
    cuts: &[f64],
    min_gain: f64,
    part: &impl Fn(Part),
) -> Vec<JointPos> {
    if path.len() <= 2 {
        return path.to_vec();
    }
    let mut out = Vec::with_capacity((2 * path.len()).min(MAX_WAYPOINTS));
    out.push(path[0]);
    for k in 1..path.len() - 1 {
        // the corner's predecessor is the last point kept (possibly a cut point)
        let a = out[out.len() - 1];
        let (v, b) = (path[k], path[k + 1]);
        // kept so far, the corner as two points, and the rest of the path
        if out.len() + 2 + (path.len() - k - 1) > MAX_WAYPOINTS {
            out.push(v);
            continue;
        }
        let old = cost.of(a, v) + cost.of(v, b);
        let mut cut = None;
        for &t in cuts {
            let (a2, b2) = (interpolate(v, a, t), interpolate(v, b, t));
            let new = cost.of(a, a2) + cost.of(a2, b2) + cost.of(b2, b);
            // `a–a'` and `b'–b` lie on `a–v` and `v–b`, which the path already passed: only the
            // new segment is checked (and every returned path goes through the final check)
            if new < old - min_gain && free(a2, b2) {
                cut = Some((a2, b2));
                break;
            }
        }
        match cut {
            Some((a2, b2)) => {
                part(((a, v), (a, a2)));
                part(((v, b), (b2, b)));
                out.push(a2);
                out.push(b2);
            }
            None => out.push(v),
        }
    }
    out.push(path[path.len() - 1]);
    out
}
