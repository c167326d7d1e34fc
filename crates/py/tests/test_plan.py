"""twolink.plan: what the CLI does, checked against the files it wrote and against the same
stages called one by one through the binding."""

import json

import numpy as np
import pytest
from mcap.reader import make_reader

import twolink
from conftest import SCENES, assert_path_free

THESIS = SCENES / "thesis-boxes.toml"


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("plan") / "out"
    summary = twolink.plan(THESIS, out, figures=False)
    return out, summary


def test_summary_is_summary_json(run):
    out, summary = run
    assert summary == json.loads((out / "summary.json").read_text())
    assert summary["version"] == twolink.__version__
    assert summary["files"] == sorted(p.name for p in out.iterdir())
    assert set(summary["timing_ms"]) >= {"cspace", "roadmap", "queries"}


def test_outputs_match_the_stages_called_one_by_one(run):
    out, summary = run
    scene = twolink.Scene.from_toml(THESIS)
    cs = scene.cspace()
    grid = np.load(out / "cspace.npy")
    assert grid.dtype == np.uint8
    np.testing.assert_array_equal(grid, cs.free_mask().astype(np.uint8))
    assert summary["cspace"]["shape"] == list(cs.shape) and summary["cspace"]["fingerprint"] == cs.fingerprint
    tables = scene.to_dict()
    rm = twolink.Roadmap.build(cs, **tables["roadmap"])
    assert {k: summary["roadmap"][k] for k in ("nodes", "edges", "components")} == {
        k: rm.stats[k] for k in ("nodes", "edges", "components")
    }
    loaded = twolink.Roadmap.load(out / "roadmap.json", cs)
    np.testing.assert_array_equal(loaded.edges, rm.edges)
    # query 0 is planned with the scene's random walk and tip cost, drawing from the roadmap's
    # seed as the pipeline does: the same path, bit for bit
    q0 = scene.queries[0]
    p = rm.query(q0["start_rad"], q0["goal_rad"], **tables["search"])
    s0 = summary["queries"][0]
    assert s0["found"] and s0["source"] == "random-walk" and s0["reason"] is None
    np.testing.assert_array_equal(np.array(s0["waypoints_rad"]), p.waypoints)
    assert (s0["joint_length_rad"], s0["tip_length_m"]) == (p.joint_length_rad, p.tip_length_m)
    assert_path_free(cs, p.waypoints, q0["start_rad"], q0["goal_rad"])
    # query 1 is the thesis' path given by hand: checked, not planned
    q1 = scene.queries[1]
    given = twolink.check_path(cs, np.vstack([q1["start_rad"], q1["waypoints_rad"]]))
    s1 = summary["queries"][1]
    assert s1["kind"] == "waypoints_rad" and s1["source"] == "given"
    np.testing.assert_array_equal(np.array(s1["waypoints_rad"]), given.waypoints)
    # the reference columns of trajectory_0.csv are the Trajectory's table
    data = np.loadtxt(out / "trajectory_0.csv", delimiter=",", skiprows=1)
    table = twolink.Trajectory(p, **tables["trajectory"]).table()
    np.testing.assert_array_equal(data[:, :7], np.column_stack(list(table.values())))
    assert s0["trajectory"]["samples"] == len(table["t_s"])


def test_run_logs_read_back(run):
    out, summary = run
    with open(out / "run_0.mcap", "rb") as f:
        s = make_reader(f).get_summary()
    topics = {c.topic for c in s.channels.values()}
    assert {"/control", "/joint_states", "/tf", "/arm"} <= topics
    assert summary["queries"][0]["run"]["plant"] == "ideal"


def test_overrides_and_a_scene_object(tmp_path):
    scene = twolink.Scene.from_toml(THESIS)
    summary = twolink.plan(scene, tmp_path / "grid", method="grid", seed=7, no_sim=True, figures=False)
    assert summary["roadmap"]["seed"] == 7
    assert summary["queries"][0]["source"] == "grid"
    assert not any(f.endswith(".mcap") for f in summary["files"])
    assert summary["queries"][0]["run"] is None


def test_unsolved_queries_are_answers_not_errors(tmp_path):
    text = THESIS.read_text().replace("goal_rad = [-1.5707963267948966, -1.5707963267948966]", "goal_rad = [0.5, 1.0]")
    scene = twolink.Scene.from_str(text, path="blocked.toml")
    summary = twolink.plan(scene, tmp_path / "out", no_sim=True, figures=False)
    q = summary["queries"][0]
    assert not q["found"] and q["waypoints_rad"] == []
    assert q["reason"].startswith("goal (0.500000, 1.000000) rad is in collision: the configuration lies in obstacles[0]")


def test_plan_input_errors(tmp_path):
    with pytest.raises(FileNotFoundError):
        twolink.plan(tmp_path / "missing.toml", tmp_path / "out")
    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(OSError):
        twolink.plan(THESIS, blocker / "out", no_sim=True, figures=False)
    with pytest.raises(ValueError, match="method: unknown variant"):
        twolink.plan(THESIS, tmp_path / "out", method="dijkstra")
    with pytest.raises(TypeError, match="scene: expected a path or a twolink.Scene"):
        twolink.plan(42, tmp_path / "out")
    bad = tmp_path / "bad.toml"
    bad.write_text("[search]\nmethod = 'bfs'\n")
    with pytest.raises(twolink.SceneError, match=r"bad.toml:2:10: .*unknown variant `bfs`"):
        twolink.plan(bad, tmp_path / "out")
