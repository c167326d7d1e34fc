//! What the server answers a plan request with: the summary document (as `summary.json`), and
//! what the page draws — the arm's geometry, each obstacle's outline, the C-space bitmap
//! (bit-packed, base64), the roadmap on request, the state of every query's start and goal
//! (free, or which link hits which obstacle), and the thinned motions of a run. The C-space and
//! roadmap of recent scenes are kept in a small cache shared by all sessions, so that moving a
//! start or goal costs only the query.

use std::collections::VecDeque;
use std::sync::{Arc, Mutex};

use serde::Serialize;
use serde_json::Value as Json;
use twolink_cspace::{CSpace, Outline};
use twolink_kin::JointPos;

use crate::pipeline::{Prepared, Replanned, replan};
use crate::{Goal, Scene, Summary};

/// Cached preparations (C-space and roadmap), most recent first.
#[derive(Debug, Default)]
pub struct Cache {
    entries: Mutex<VecDeque<(String, Arc<Prepared>)>>,
}

/// How many scenes' C-spaces and roadmaps the server keeps.
const CACHE_SIZE: usize = 16;

impl Cache {
    /// The C-space and roadmap of `scene`, built or from the cache.
    ///
    /// # Errors
    /// As [`Prepared::new`], as one line.
    pub fn prepared(&self, scene: &Scene) -> Result<Arc<Prepared>, String> {
        let s = &scene.spec;
        // everything the C-space and the roadmap depend on (Debug prints every float exactly)
        let key =
            format!("{:?}|{:?}|{:?}|{:?}|{:?}", s.arm, s.cspace, s.obstacles, s.roadmap, scene.base_dir);
        if let Ok(mut e) = self.entries.lock()
            && let Some(pos) = e.iter().position(|(k, _)| *k == key)
        {
            let hit = e.remove(pos);
            if let Some(hit) = hit {
                let p = hit.1.clone();
                e.push_front(hit);
                return Ok(p);
            }
        }
        let p = Arc::new(Prepared::new(scene).map_err(|e| e.to_string())?);
        if let Ok(mut e) = self.entries.lock() {
            e.push_front((key, p.clone()));
            e.truncate(CACHE_SIZE);
        }
        Ok(p)
    }
}

/// The arm as the page draws it.
#[derive(Debug, Serialize)]
pub struct ArmView {
    /// Joint-to-joint and joint-to-tip lengths, metres.
    pub link_lengths_m: [f64; 2],
    /// Body widths, metres.
    pub link_widths_m: [f64; 2],
    /// How far each body extends behind its axis, metres.
    pub link_overhangs_m: [f64; 2],
    /// `[[lo1, hi1], [lo2, hi2]]`, radians.
    pub joint_limits_rad: [[f64; 2]; 2],
    /// Inner and outer radius of the reachable annulus, metres.
    pub reach_m: [f64; 2],
}

/// One obstacle as the page draws it.
#[derive(Debug, Serialize)]
#[serde(tag = "shape", rename_all = "kebab-case")]
pub enum OutlineView {
    /// A disk.
    Circle {
        /// `[x, y]`, metres.
        center_m: [f64; 2],
        /// Metres.
        radius_m: f64,
    },
    /// Closed polygons (one for a rectangle or polygon, several for an image).
    Polygons {
        /// Vertices, metres.
        polygons_m: Vec<Vec<[f64; 2]>>,
    },
    /// A box of joint space.
    JointBox {
        /// Lower corner, radians.
        min_rad: [f64; 2],
        /// Upper corner, radians.
        max_rad: [f64; 2],
    },
}

/// The C-space bitmap: bit `j` of row `i` (row-major, `n2` bits per row, least significant bit
/// first, rows not padded) is 1 when cell `(i, j)` is free.
#[derive(Debug, Serialize)]
pub struct CSpaceView {
    /// `[n1, n2]`.
    pub shape: [usize; 2],
    /// The centre of cell (0, 0), radians.
    pub lo_rad: [f64; 2],
    /// Grid step, radians.
    pub step_rad: f64,
    /// The summary's fingerprint.
    pub fingerprint: String,
    /// The bits, base64.
    pub free_b64: String,
}

/// The roadmap's graph.
#[derive(Debug, Serialize)]
pub struct RoadmapView {
    /// Node configurations, radians.
    pub nodes_rad: Vec<[f64; 2]>,
    /// Edges as node index pairs.
    pub edges: Vec<[u32; 2]>,
}

/// Whether a configuration is free, and why not.
#[derive(Debug, Serialize)]
pub struct PoseCheck {
    /// The configuration, radians.
    pub q_rad: [f64; 2],
    /// Free on the C-space grid (what the planner uses).
    pub free: bool,
    /// Why not: which link hits which obstacle.
    pub reason: Option<String>,
}

/// A query's start and goal checked.
#[derive(Debug, Serialize)]
pub struct QueryCheck {
    /// The start.
    pub start: PoseCheck,
    /// The goal configuration, when there is one (an unreachable XY goal has none).
    pub goal: Option<PoseCheck>,
}

/// A run's motion, thinned for drawing: the reference and the measured angles over time.
#[derive(Debug, Serialize)]
pub struct MotionView {
    /// Time, seconds.
    pub t_s: Vec<f64>,
    /// The reference angles, radians.
    pub reference_rad: Vec<[f64; 2]>,
    /// The encoder readings of the run (or the reference, without a run), radians.
    pub measured_rad: Vec<[f64; 2]>,
    /// `reference − true angle`, radians (zero without a run).
    pub error_rad: Vec<[f64; 2]>,
    /// Whether it comes from a closed-loop run.
    pub simulated: bool,
}

/// The most samples of a motion sent to the page.
pub const MOTION_SAMPLES: usize = 1001;

/// The whole answer to a plan request.
#[derive(Debug, Serialize)]
pub struct PlanAnswer {
    /// `summary.json`'s document.
    pub summary: Summary,
    /// The arm.
    pub arm: ArmView,
    /// One per obstacle, in scene order.
    pub outlines: Vec<OutlineView>,
    /// The bitmap, unless the client has this fingerprint.
    pub cspace: Option<CSpaceView>,
    /// The roadmap, when asked.
    pub roadmap: Option<RoadmapView>,
    /// Per query.
    pub checks: Vec<QueryCheck>,
    /// Per query, when found: its motion (the reference only, unless simulated).
    pub motions: Vec<Option<MotionView>>,
    /// The scene's tables as the page edits them.
    pub scene: Json,
}

/// Plans `scene` in memory (the CLI's stages, no files) and assembles the answer.
///
/// # Errors
/// A failing stage, as one line.
pub fn plan_answer(
    cache: &Cache,
    scene: &Scene,
    scene_json: Json,
    simulate: bool,
    roadmap: bool,
    have_cspace: Option<&str>,
) -> Result<PlanAnswer, String> {
    let prepared = cache.prepared(scene)?;
    let Replanned { summary, queries } = replan(scene, &prepared, simulate).map_err(|e| e.to_string())?;
    let cs = &prepared.cspace;
    let cspace = (have_cspace != Some(summary.cspace.fingerprint.as_str())).then(|| cspace_view(cs));
    let roadmap = roadmap.then(|| {
        let prm = &prepared.roadmap;
        RoadmapView {
            nodes_rad: prm.nodes().iter().map(|q| q.to_array()).collect(),
            edges: prm.edges().to_vec(),
        }
    });
    let checks = scene
        .queries
        .iter()
        .zip(&summary.queries)
        .map(|(q, s)| QueryCheck {
            start: pose_check(cs, q.start),
            goal: s
                .goal_rad
                .map(JointPos::from)
                .or(match q.goal {
                    Goal::Joint(g) => Some(g),
                    _ => None,
                })
                .map(|g| pose_check(cs, g)),
        })
        .collect();
    let motions = queries
        .iter()
        .map(|o| {
            o.followed.as_ref().map(|m| match &m.run {
                Some(run) => {
                    let s = thin(&run.samples);
                    MotionView {
                        t_s: s.iter().map(|x| x.t_s).collect(),
                        reference_rad: s.iter().map(|x| x.reference.q.to_array()).collect(),
                        measured_rad: s.iter().map(|x| x.measured.to_array()).collect(),
                        error_rad: s.iter().map(|x| (x.reference.q - x.q).to_array()).collect(),
                        simulated: true,
                    }
                }
                None => {
                    let s = thin(m.table.rows());
                    MotionView {
                        t_s: s.iter().map(|x| x.t_s).collect(),
                        reference_rad: s.iter().map(|x| x.q.to_array()).collect(),
                        measured_rad: s.iter().map(|x| x.q.to_array()).collect(),
                        error_rad: vec![[0.0; 2]; s.len()],
                        simulated: false,
                    }
                }
            })
        })
        .collect();
    Ok(PlanAnswer {
        summary,
        arm: arm_view(scene),
        outlines: scene.obstacles.iter().map(|o| outline_view(o.outline())).collect(),
        cspace,
        roadmap,
        checks,
        motions,
        scene: scene_json,
    })
}

fn thin<T: Copy>(v: &[T]) -> Vec<T> {
    if v.len() <= MOTION_SAMPLES {
        return v.to_vec();
    }
    let stride = v.len().div_ceil(MOTION_SAMPLES - 1);
    let mut out: Vec<T> = v.iter().step_by(stride).copied().collect();
    if !(v.len() - 1).is_multiple_of(stride)
        && let Some(last) = v.last()
    {
        out.push(*last);
    }
    out
}

fn pose_check(cs: &CSpace, q: JointPos) -> PoseCheck {
    let free = cs.is_free(q);
    let reason = (!free).then(|| match cs.explain(q).first() {
        Some(c) => format!("{c}"),
        None => "too close to an obstacle for a certified cell".to_string(),
    });
    PoseCheck { q_rad: q.to_array(), free, reason }
}

/// The arm's drawing geometry.
pub fn arm_view(scene: &Scene) -> ArmView {
    let arm = &scene.arm;
    let l = arm.links();
    let lim = arm.limits();
    ArmView {
        link_lengths_m: [l[0].length_m, l[1].length_m],
        link_widths_m: [l[0].width_m, l[1].width_m],
        link_overhangs_m: [l[0].overhang_m, l[1].overhang_m],
        joint_limits_rad: [lim.joint(0), lim.joint(1)],
        reach_m: [arm.reach_min_m(), arm.reach_max_m()],
    }
}

fn outline_view(o: &Outline) -> OutlineView {
    let pts = |p: &[twolink_kin::Point2]| p.iter().map(|v| [v.x, v.y]).collect::<Vec<_>>();
    match o {
        Outline::Circle { center, radius_m } => {
            OutlineView::Circle { center_m: [center.x, center.y], radius_m: *radius_m }
        }
        Outline::Polygon(p) => OutlineView::Polygons { polygons_m: vec![pts(p)] },
        Outline::Polygons(ps) => OutlineView::Polygons { polygons_m: ps.iter().map(|p| pts(p)).collect() },
        Outline::JointBox { min, max } => {
            OutlineView::JointBox { min_rad: min.to_array(), max_rad: max.to_array() }
        }
    }
}

/// The bit-packed, base64 C-space bitmap.
pub fn cspace_view(cs: &CSpace) -> CSpaceView {
    let [n1, n2] = cs.shape();
    let mut bits = vec![0u8; (n1 * n2).div_ceil(8)];
    for i in 0..n1 {
        for j in 0..n2 {
            if cs.is_free_cell(i, j) {
                let k = i * n2 + j;
                bits[k / 8] |= 1 << (k % 8);
            }
        }
    }
    let lo = cs.center(0, 0);
    CSpaceView {
        shape: [n1, n2],
        lo_rad: lo.to_array(),
        step_rad: cs.resolution_rad(),
        fingerprint: format!("{:016x}", cs.fingerprint()),
        free_b64: base64(&bits),
    }
}

/// Standard base64 with padding (RFC 4648).
pub fn base64(bytes: &[u8]) -> String {
    const ABC: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [chunk[0], chunk.get(1).copied().unwrap_or(0), chunk.get(2).copied().unwrap_or(0)];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for (k, shift) in [18, 12, 6, 0].into_iter().enumerate() {
            if k <= chunk.len() {
                out.push(char::from(ABC[((n >> shift) & 63) as usize]));
            } else {
                out.push('=');
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc_4648_test_vectors() {
        for (i, o) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(i.as_bytes()), o);
        }
    }
}
