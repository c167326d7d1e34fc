//! `twolink.plan`: what the `plan` binary does (the root crate's pipeline: C-space → roadmap →
//! queries → trajectories → closed-loop runs → `summary.json`, `cspace.npy`, CSVs, MCAP logs,
//! figures in `out_dir`), returning `summary.json` as a dict.

use std::sync::Arc;

use pyo3::prelude::*;
use twolink::{Options, Overrides, Scene as RootScene, plan as root_plan};

use crate::convert::{self, count, to_py};
use crate::entry::enter;
use crate::scene::Scene;

/// Runs a scene (a path to a scene file, or a `Scene`) into `out_dir` as `plan SCENE --out
/// OUT_DIR` does and returns the summary. `seed`, `plant` and `method` override the scene's
/// `[roadmap] seed`, `[plant] preset` and `[search] method` (the CLI's `--seed`, `--plant`,
/// `--method`); `no_sim` skips the closed-loop runs, `figures=False` the pictures, `svg=False`
/// their SVG copies; `roadmap` reuses a `roadmap.json` of an earlier run. An unsolved query is
/// not an error: its entry says `found: False` and the `reason`. The GIL is released meanwhile.
#[pyfunction]
#[pyo3(signature = (scene, out_dir, *, seed = None, plant = None, method = None, no_sim = false, figures = true,
                    svg = true, roadmap = None))]
#[allow(clippy::too_many_arguments)]
pub fn plan<'py>(
    py: Python<'py>,
    scene: &Bound<'py, PyAny>,
    out_dir: &Bound<'py, PyAny>,
    seed: Option<&Bound<'py, PyAny>>,
    plant: Option<&str>,
    method: Option<&str>,
    no_sim: bool,
    figures: bool,
    svg: bool,
    roadmap: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    enum Source {
        File(std::path::PathBuf),
        Built(Arc<RootScene>),
    }
    let source = match scene.cast::<Scene>() {
        Ok(s) => Source::Built(Arc::clone(&s.get().inner)),
        Err(_) => Source::File(
            convert::path(scene, "scene")
                .map_err(|_| convert::type_error("scene", "a path or a twolink.Scene", scene))?,
        ),
    };
    let out = convert::path(out_dir, "out_dir")?;
    let overrides = Overrides {
        seed: seed.map(|s| count(s, "seed")).transpose()?,
        plant: plant.map(|p| convert::choice(p, "plant")).transpose()?,
        method: method.map(|m| convert::choice(m, "method")).transpose()?,
    };
    let options = Options {
        simulate: !no_sim,
        figures,
        svg,
        roadmap: roadmap.filter(|r| !r.is_none()).map(|r| convert::path(r, "roadmap")).transpose()?,
    };
    let summary = enter(py, move || {
        let loaded;
        let base = match &source {
            Source::File(p) => {
                loaded = RootScene::from_toml(p)?;
                &loaded
            }
            Source::Built(s) => s.as_ref(),
        };
        let overridden;
        let scene = if overrides == Overrides::default() {
            base
        } else {
            overridden = base.with_overrides(&overrides)?;
            &overridden
        };
        Ok(root_plan(scene, &out, &options, &mut ())?)
    })?;
    to_py(py, &summary)
}
