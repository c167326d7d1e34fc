//! The messages of `plan serve`, decoded without trusting them: a scene is a base TOML text with
//! a JSON merge patch (RFC 7386) on top, validated by [`Scene::from_str`] exactly as the CLI
//! validates a file. Every function here answers `Err(one line)` on bad input and never panics
//! (property-tested in `tests/serve.rs` and below).
//!
//! Client → server, one JSON text message each:
//! - `{"op": "plan", "id": 7, "base": "<toml>"?, "patch": {...}?, "pick": {...}?, "simulate": false,
//!   "roadmap": false, "have_cspace": "<fingerprint>"?}`: plan the scene; `pick` first moves a
//!   query's start or goal to the IK solution of a tip point (`{"query": 0, "end": "start" |
//!   "goal", "xy_m": [x, y], "elbow": "up" | "down"}`);
//! - `{"op": "ik", "id": 8, "base"?, "patch"?, "xy_m": [[x, y], ...], "elbow": "up" | "down"}`:
//!   the joint angles of tip points (for a taught circle);
//! - `{"op": "export", "id": 9, "base"?, "patch"?}`: the scene as TOML, validated;
//! - `{"op": "load", "id": 10, "text": "<toml>"}`: a scene file to edit, validated and answered
//!   as the page edits it (its tables as JSON).
//!
//! ```
//! use twolink::serve::protocol::{ClientMessage, decode};
//! let m = decode(r#"{"op": "plan", "id": 3, "patch": {"roadmap": {"seed": 2}}}"#).unwrap();
//! assert!(matches!(m, ClientMessage::Plan(ref p) if p.common.id == 3));
//! assert!(decode("{").unwrap_err().starts_with("bad message:"));
//! ```

use std::path::Path;

use serde::Deserialize;
use serde_json::Value as Json;
use twolink_kin::{Elbow, JointPos, Point2};

use crate::Scene;

/// The largest WebSocket message or request body accepted, bytes.
pub const MAX_MESSAGE_BYTES: usize = 1 << 20;

/// The deepest JSON or TOML nesting accepted in a patch.
const MAX_DEPTH: usize = 16;

/// What every scene-carrying message has.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Common {
    /// The client's request number; answers carry it back.
    pub id: u64,
    /// The scene text the patch applies to; without it, the scene the server was started with.
    #[serde(default)]
    pub base: Option<String>,
    /// A JSON merge patch over the base scene (objects merge, anything else replaces, `null`
    /// removes).
    #[serde(default)]
    pub patch: Option<Json>,
}

/// Which end of a query a pick moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum End {
    /// `start_rad`.
    Start,
    /// The goal (written as `goal_rad`).
    Goal,
}

/// A tip point picked for a query's start or goal.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pick {
    /// The query's index.
    pub query: usize,
    /// Its start or its goal.
    pub end: End,
    /// The tip point, metres.
    pub xy_m: [f64; 2],
    /// The IK branch.
    pub elbow: Elbow,
}

impl Pick {
    /// `"start"` or `"goal"`.
    pub fn end_name(&self) -> &'static str {
        match self.end {
            End::Start => "start",
            End::Goal => "goal",
        }
    }
}

/// `op = "plan"`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct PlanRequest {
    /// Id and scene.
    #[serde(flatten)]
    pub common: Common,
    /// Move a query's end to a tip point first.
    #[serde(default)]
    pub pick: Option<Pick>,
    /// Run the found paths on the plant.
    #[serde(default)]
    pub simulate: bool,
    /// Send the roadmap's nodes and edges.
    #[serde(default)]
    pub roadmap: bool,
    /// The fingerprint of the C-space bitmap the client has: not sent again when unchanged.
    #[serde(default)]
    pub have_cspace: Option<String>,
}

/// `op = "ik"`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct IkRequest {
    /// Id and scene.
    #[serde(flatten)]
    pub common: Common,
    /// Tip points, metres.
    pub xy_m: Vec<[f64; 2]>,
    /// The IK branch.
    pub elbow: Elbow,
}

/// `op = "load"`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadRequest {
    /// The request number.
    pub id: u64,
    /// A scene file's text.
    pub text: String,
}

/// One decoded client message.
#[derive(Clone, Debug, PartialEq)]
pub enum ClientMessage {
    /// Validate a scene file to edit.
    Load(LoadRequest),
    /// Plan the scene.
    Plan(PlanRequest),
    /// Solve IK for tip points.
    Ik(IkRequest),
    /// The scene as TOML.
    Export(Common),
}

impl ClientMessage {
    /// The request number.
    pub fn id(&self) -> u64 {
        match self {
            ClientMessage::Plan(p) => p.common.id,
            ClientMessage::Ik(p) => p.common.id,
            ClientMessage::Export(c) => c.id,
            ClientMessage::Load(l) => l.id,
        }
    }
}

/// Decodes one client message.
///
/// # Errors
/// `bad message: ...` naming what is wrong.
pub fn decode(text: &str) -> Result<ClientMessage, String> {
    if text.len() > MAX_MESSAGE_BYTES {
        return Err(format!("bad message: {} bytes, at most {MAX_MESSAGE_BYTES}", text.len()));
    }
    let bad = |e: serde_json::Error| format!("bad message: {e}");
    let mut value: Json = serde_json::from_str(text).map_err(bad)?;
    if depth(&value) > MAX_DEPTH + 4 {
        return Err(format!("bad message: nested deeper than {}", MAX_DEPTH + 4));
    }
    let Some(obj) = value.as_object_mut() else {
        return Err("bad message: expected a JSON object".into());
    };
    let op = match obj.remove("op") {
        Some(Json::String(s)) => s,
        Some(_) => return Err("bad message: `op` must be a string".into()),
        None => return Err("bad message: missing `op` (\"plan\", \"ik\", \"export\" or \"load\")".into()),
    };
    let msg = match op.as_str() {
        "plan" => ClientMessage::Plan(serde_json::from_value(value).map_err(bad)?),
        "ik" => ClientMessage::Ik(serde_json::from_value(value).map_err(bad)?),
        "export" => ClientMessage::Export(serde_json::from_value(value).map_err(bad)?),
        "load" => ClientMessage::Load(serde_json::from_value(value).map_err(bad)?),
        other => {
            return Err(format!(
                "bad message: unknown op {other:?}, expected \"plan\", \"ik\", \"export\" or \"load\""
            ));
        }
    };
    Ok(msg)
}

fn depth(v: &Json) -> usize {
    // iterative, so that a hostile nesting cannot overflow the stack
    let mut max = 0;
    let mut stack = vec![(v, 1usize)];
    while let Some((v, d)) = stack.pop() {
        max = max.max(d);
        match v {
            Json::Array(a) => stack.extend(a.iter().map(|x| (x, d + 1))),
            Json::Object(o) => stack.extend(o.values().map(|x| (x, d + 1))),
            _ => {}
        }
    }
    max
}

/// Applies a JSON merge patch (RFC 7386) to a TOML table: objects merge key by key, `null`
/// removes a key, anything else replaces. Numbers keep their JSON kind (integers stay integers).
///
/// # Errors
/// A value TOML cannot hold (`null` inside an array, a number beyond i64 and f64).
pub fn merge_patch(target: &mut toml::Table, patch: &Json) -> Result<(), String> {
    let Json::Object(p) = patch else {
        return Err("patch: expected a JSON object".into());
    };
    for (k, v) in p {
        match v {
            Json::Null => {
                target.remove(k);
            }
            Json::Object(_) => {
                let entry = target.entry(k.clone()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
                if !entry.is_table() {
                    *entry = toml::Value::Table(toml::Table::new());
                }
                if let toml::Value::Table(t) = entry {
                    merge_patch(t, v).map_err(|e| format!("{k}.{}", e.trim_start_matches("patch: ")))?;
                }
            }
            other => {
                target.insert(k.clone(), to_toml(other).map_err(|e| format!("patch: {k}: {e}"))?);
            }
        }
    }
    Ok(())
}

fn to_toml(v: &Json) -> Result<toml::Value, String> {
    Ok(match v {
        Json::Null => return Err("null is only allowed to remove a key".into()),
        Json::Bool(b) => toml::Value::Boolean(*b),
        Json::Number(n) => match (n.as_i64(), n.as_f64()) {
            (Some(i), _) => toml::Value::Integer(i),
            (None, Some(f)) if n.is_f64() => toml::Value::Float(f),
            _ => return Err(format!("the number {n} does not fit TOML")),
        },
        Json::String(s) => toml::Value::String(s.clone()),
        Json::Array(a) => toml::Value::Array(a.iter().map(to_toml).collect::<Result<_, _>>()?),
        Json::Object(o) => {
            let mut t = toml::Table::new();
            for (k, v) in o {
                t.insert(k.clone(), to_toml(v)?);
            }
            toml::Value::Table(t)
        }
    })
}

/// A scene as a request gives it: the TOML text (base with the patch applied) and the validated
/// scene.
#[derive(Debug)]
pub struct RequestScene {
    /// The TOML the scene was validated from (what a download saves).
    pub toml: String,
    /// The validated scene.
    pub scene: Scene,
    table: toml::Table,
}

/// The name errors in a page's scene are reported under (line numbers refer to the TOML an
/// export of the same request gives).
pub const PAGE_SCENE_NAME: &str = "<page scene>";

/// Validates `base` with `patch` applied, as `plan` validates a file named `name`; relative
/// paths are resolved against `base_dir`.
///
/// # Errors
/// One line: the CLI's message for an invalid scene, or what is wrong with the patch.
pub fn scene_from(
    base: &str,
    patch: Option<&Json>,
    name: &str,
    base_dir: &Path,
) -> Result<RequestScene, String> {
    let Some(patch) = patch else {
        let scene = Scene::from_str(base, name.as_ref(), base_dir).map_err(|e| e.to_string())?;
        let table = base.parse::<toml::Table>().map_err(|e| one_line(&e.to_string()))?;
        return Ok(RequestScene { toml: base.to_string(), scene, table });
    };
    // the base alone must be valid TOML; the merged scene is validated as a whole below
    let mut table: toml::Table = base.parse().map_err(|e: toml::de::Error| {
        // let the scene parser word the syntax error with its line and column
        match Scene::from_str(base, name.as_ref(), base_dir) {
            Err(e) => e.to_string(),
            Ok(_) => one_line(&e.to_string()),
        }
    })?;
    merge_patch(&mut table, patch)?;
    let toml = toml::to_string_pretty(&table).map_err(|e| format!("patch: {e}"))?;
    let scene = Scene::from_str(&toml, name.as_ref(), base_dir).map_err(|e| e.to_string())?;
    Ok(RequestScene { toml, scene, table })
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

impl RequestScene {
    /// Moves a query's start or goal to the IK solution of `pick` on the asked branch and
    /// validates the scene again.
    ///
    /// # Errors
    /// An unreachable point (outside the annulus, or beyond the joint limits on that branch), or
    /// a query index out of range.
    pub fn apply_pick(
        self,
        pick: &Pick,
        name: &str,
        base_dir: &Path,
    ) -> Result<(RequestScene, JointPos), String> {
        let what = pick.end_name();
        let n = self.scene.queries.len();
        if pick.query >= n {
            return Err(format!("pick: query {} does not exist (the scene has {n})", pick.query));
        }
        let [x, y] = pick.xy_m;
        if !(x.is_finite() && y.is_finite()) {
            return Err(format!("pick: the {what} point must be finite"));
        }
        let q = self.scene.arm.ik_elbow(Point2::new(x, y), pick.elbow).map_err(|e| {
            let elbow = match pick.elbow {
                Elbow::Up => "up",
                Elbow::Down => "down",
            };
            format!("the {what} ({x:.3}, {y:.3}) m is unreachable with the elbow {elbow}: {e}")
        })?;
        let mut table = self.table;
        let Some(toml::Value::Array(queries)) = table.get_mut("queries") else {
            return Err("pick: the scene has no queries".into());
        };
        let Some(toml::Value::Table(query)) = queries.get_mut(pick.query) else {
            return Err(format!("pick: queries[{}] is not a table", pick.query));
        };
        let pair = toml::Value::Array(vec![toml::Value::Float(q.q1), toml::Value::Float(q.q2)]);
        match pick.end {
            End::Start => {
                query.insert("start_rad".into(), pair);
            }
            End::Goal => {
                query.remove("goal_xy_m");
                query.remove("elbow");
                query.remove("waypoints_rad");
                query.insert("goal_rad".into(), pair);
            }
        }
        let toml = toml::to_string_pretty(&table).map_err(|e| format!("pick: {e}"))?;
        let scene = Scene::from_str(&toml, name.as_ref(), base_dir).map_err(|e| e.to_string())?;
        Ok((RequestScene { toml, scene, table }, q))
    }

    /// The scene's tables as JSON, for the page to edit (`obstacles`, `queries`, the settings).
    /// Non-finite numbers (TOML's `inf`, `nan`) become the strings `"inf"`, `"-inf"`, `"nan"`.
    pub fn to_json(&self) -> Json {
        toml_to_json(&toml::Value::Table(self.table.clone()))
    }
}

fn toml_to_json(v: &toml::Value) -> Json {
    match v {
        toml::Value::String(s) => Json::String(s.clone()),
        toml::Value::Integer(i) => Json::from(*i),
        toml::Value::Float(f) => serde_json::Number::from_f64(*f).map_or_else(
            || {
                Json::String(
                    if f.is_nan() {
                        "nan"
                    } else if *f > 0.0 {
                        "inf"
                    } else {
                        "-inf"
                    }
                    .into(),
                )
            },
            Json::Number,
        ),
        toml::Value::Boolean(b) => Json::Bool(*b),
        toml::Value::Datetime(d) => Json::String(d.to_string()),
        toml::Value::Array(a) => Json::Array(a.iter().map(toml_to_json).collect()),
        toml::Value::Table(t) => Json::Object(t.iter().map(|(k, v)| (k.clone(), toml_to_json(v))).collect()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn a_patch_merges_objects_and_replaces_the_rest() {
        let mut t: toml::Table = "a = 1\n[b]\nc = 2\nd = [1, 2]\n".parse().unwrap_or_default();
        let patch: Json =
            serde_json::from_str(r#"{"a": null, "b": {"c": 3.5, "d": [4]}, "e": "x"}"#).unwrap_or_default();
        assert_eq!(merge_patch(&mut t, &patch), Ok(()));
        let want: toml::Table = "e = \"x\"\n[b]\nc = 3.5\nd = [4]\n".parse().unwrap_or_default();
        assert_eq!(t, want);
    }

    #[test]
    fn a_patched_scene_is_validated_as_the_cli_validates_it() {
        let patch: Json = serde_json::from_str(r#"{"cspace": {"resolution_deg": -1.0}}"#).unwrap_or_default();
        let err = scene_from(crate::DEFAULT_SCENE_TOML, Some(&patch), PAGE_SCENE_NAME, ".".as_ref())
            .err()
            .unwrap_or_default();
        assert!(err.starts_with("<page scene>:") && err.contains("cspace.resolution_deg"), "{err}");
        let patch: Json = serde_json::from_str(r#"{"cspace": {"resolution": 1.0}}"#).unwrap_or_default();
        let err = scene_from(crate::DEFAULT_SCENE_TOML, Some(&patch), PAGE_SCENE_NAME, ".".as_ref())
            .err()
            .unwrap_or_default();
        assert!(err.contains("unknown field `resolution`"), "{err}");
    }

    #[test]
    fn a_pick_moves_the_goal_to_the_asked_branch() {
        let rs = scene_from(crate::DEFAULT_SCENE_TOML, None, PAGE_SCENE_NAME, ".".as_ref());
        let Ok(rs) = rs else { panic!("default scene") };
        let pick = Pick { query: 0, end: End::Goal, xy_m: [0.2, 0.5], elbow: Elbow::Down };
        let Ok((rs, q)) = rs.apply_pick(&pick, PAGE_SCENE_NAME, ".".as_ref()) else { panic!("pick") };
        assert!(q.q2 >= 0.0);
        let tip = rs.scene.arm.tip(q);
        assert!((tip.x - 0.2).abs() < 1e-9 && (tip.y - 0.5).abs() < 1e-9);
        assert_eq!(rs.scene.queries[0].goal, crate::Goal::Joint(q));
        let far = Pick { query: 0, end: End::Start, xy_m: [2.0, 0.0], elbow: Elbow::Up };
        let rs = scene_from(crate::DEFAULT_SCENE_TOML, None, PAGE_SCENE_NAME, ".".as_ref());
        let Ok(rs) = rs else { panic!("default scene") };
        let err = rs.apply_pick(&far, PAGE_SCENE_NAME, ".".as_ref()).err().unwrap_or_default();
        assert!(err.starts_with("the start (2.000, 0.000) m is unreachable"), "{err}");
    }

    fn json_value() -> impl Strategy<Value = Json> {
        let leaf = prop_oneof![
            Just(Json::Null),
            any::<bool>().prop_map(Json::Bool),
            any::<i64>().prop_map(Json::from),
            any::<f64>().prop_map(Json::from),
            "[a-z_]{0,8}".prop_map(Json::String),
        ];
        leaf.prop_recursive(6, 64, 6, |inner| {
            prop_oneof![
                prop::collection::vec(inner.clone(), 0..6).prop_map(Json::Array),
                prop::collection::btree_map(
                    prop_oneof![
                        Just("op".to_string()),
                        Just("id".to_string()),
                        Just("patch".to_string()),
                        Just("cspace".to_string()),
                        Just("obstacles".to_string()),
                        Just("queries".to_string()),
                        Just("kind".to_string()),
                        Just("pick".to_string()),
                        "[a-z_]{1,10}"
                    ],
                    inner,
                    0..6
                )
                .prop_map(|m| Json::Object(m.into_iter().collect())),
            ]
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

        /// Any text decodes to a message or an error, never a panic.
        #[test]
        fn decoding_arbitrary_text_never_panics(s in ".{0,200}") {
            let _ = decode(&s);
        }

        /// Any JSON as a message, and any JSON as a patch over the default scene: a message or a
        /// scene, or a one-line error.
        #[test]
        fn decoding_arbitrary_json_never_panics(v in json_value(), op in prop_oneof![Just("plan"), Just("ik"), Just("export"), Just("load"), Just("x")]) {
            let mut msg = v.clone();
            if let Json::Object(o) = &mut msg {
                o.insert("op".into(), Json::String(op.into()));
                o.insert("id".into(), Json::from(1));
            }
            let _ = decode(&msg.to_string());
            match scene_from(crate::DEFAULT_SCENE_TOML, Some(&v), PAGE_SCENE_NAME, ".".as_ref()) {
                Ok(rs) => prop_assert!(!rs.toml.is_empty()),
                Err(e) => prop_assert!(!e.contains('\n'), "{e}"),
            }
        }

        /// Any pick on the default scene: a pose whose tip is the point, or a reason.
        #[test]
        fn picks_never_panic(x in -1.0f64..1.0, y in -1.0f64..1.0, up in any::<bool>(), start in any::<bool>(), query in 0usize..3) {
            let rs = scene_from(crate::DEFAULT_SCENE_TOML, None, PAGE_SCENE_NAME, ".".as_ref());
            let Ok(rs) = rs else { return Err(TestCaseError::fail("default scene")) };
            let pick = Pick { query, end: if start { End::Start } else { End::Goal }, xy_m: [x, y], elbow: if up { Elbow::Up } else { Elbow::Down } };
            if let Ok((rs, q)) = rs.apply_pick(&pick, PAGE_SCENE_NAME, ".".as_ref()) {
                let tip = rs.scene.arm.tip(q);
                prop_assert!((tip.x - x).abs() < 1e-9 && (tip.y - y).abs() < 1e-9);
            }
        }
    }
}
