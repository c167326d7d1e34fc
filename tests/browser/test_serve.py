"""`plan serve` in a real browser: Debian's Chromium driven by Playwright (never `playwright
install`). Each test drives the page as a person would (mouse drags on the canvases, buttons,
the file picker, the download) and checks the outcome against something independent: every path
the page shows is checked collision-free with the Python binding on the scene the page exports
(the certified grid's segment check and the exact checker at dense samples), the downloaded
scene is run by the `plan` binary and must give the page's path, and no test may log a console
error.

Run by `make test-browser` (part of `make test`); the server binary is `$TWOLINK_PLAN_BIN`
(default `target/debug/plan`). `TWOLINK_SCREENSHOT=docs/img/serve.png` also writes the README's
screenshot.
"""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import tempfile
from pathlib import Path
from typing import Any, Iterator

import numpy as np
import pytest
from playwright.sync_api import Browser, Page, sync_playwright

import twolink

ROOT = Path(__file__).resolve().parents[2]
PLAN = Path(os.environ.get("TWOLINK_PLAN_BIN", ROOT / "target" / "debug" / "plan"))
CHROMIUM = os.environ.get("TWOLINK_CHROMIUM", "/usr/bin/chromium")

# the default scene: the bottle (taught circle) at (0.534, 0.168) m, radius 5 cm, margin 2 cm
BOTTLE = (0.534, 0.168)


@pytest.fixture(scope="module")
def server() -> Iterator[str]:
    proc = subprocess.Popen([str(PLAN), "serve", "--port", "0"], stdout=subprocess.PIPE, text=True)
    assert proc.stdout is not None
    url = proc.stdout.readline().strip()
    assert url.startswith("http://127.0.0.1:") and url.endswith("/"), url
    yield url
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=10) == 0


@pytest.fixture(scope="module")
def browser() -> Iterator[Browser]:
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, headless=True)
        yield b
        b.close()


@pytest.fixture()
def page(browser: Browser, server: str) -> Iterator[Page]:
    ctx = browser.new_context(viewport={"width": 1400, "height": 1000}, accept_downloads=True)
    pg = ctx.new_page()
    errors: list[str] = []
    pg.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    pg.on("pageerror", lambda e: errors.append(str(e)))
    pg.goto(server)
    wait_settled(pg)
    yield pg
    ctx.close()
    assert errors == [], f"console errors: {errors}"


def wait_settled(page: Page, timeout_ms: int = 20000) -> dict[str, Any]:
    """Waits until the answer to the newest request is shown; returns the page's state."""
    page.wait_for_function(
        "() => { const s = window.__twolink; return s.session && s.answer !== null"
        " && s.session.latest.shown >= s.lastRequest && !s.drag; }",
        timeout=timeout_ms,
    )
    return state(page)


def state(page: Page) -> dict[str, Any]:
    result: dict[str, Any] = page.evaluate(
        """() => { const s = window.__twolink; return JSON.parse(JSON.stringify({
            summary: s.answer?.summary ?? null, failed: s.failed, scene: s.scene,
            checks: s.answer?.checks ?? null, fingerprint: s.cs?.fingerprint ?? null,
            motion: s.answer?.motions?.[s.activeQuery] ?? null, t: s.t,
            status: document.getElementById('status').textContent,
            statusClass: document.getElementById('status').className })); }"""
    )
    return result


def px(page: Page, view: str, p: tuple[float, float] | list[float]) -> tuple[float, float]:
    x, y = page.evaluate(f"(p) => window.__twolink.px.{view}(p)", list(p))
    return float(x), float(y)


def tip(q: list[float]) -> tuple[float, float]:
    a1, a2 = 0.45, 0.30  # the lab arm
    return (
        a1 * math.cos(q[0]) + a2 * math.cos(q[0] + q[1]),
        a1 * math.sin(q[0]) + a2 * math.sin(q[0] + q[1]),
    )


def drag(page: Page, view: str, points: list[tuple[float, float]], steps: int = 4) -> None:
    """Presses at the first point and moves through the others (workspace metres or radians)."""
    x, y = px(page, view, points[0])
    page.mouse.move(x, y)
    page.mouse.down()
    for p in points[1:]:
        x, y = px(page, view, p)
        page.mouse.move(x, y, steps=steps)
    page.mouse.up()


def exported_scene(page: Page) -> str:
    text: str = page.evaluate("() => window.__twolink.exportToml()")
    return text


def assert_collision_free(page: Page, waypoints: list[list[float]]) -> None:
    """The page's path on the scene it exports: every segment free by the exact continuous check, and
    the exact checker free at samples 1 mrad apart."""
    scene = twolink.Scene.from_str(exported_scene(page))
    cs = scene.cspace()
    w = np.asarray(waypoints, dtype=float)
    assert len(w) >= 1
    if len(w) > 1:
        assert bool(np.all(cs.segment_free_exact(w[:-1], w[1:]))), w
    dense = [w[0]]
    for a, b in zip(w[:-1], w[1:]):
        n = max(1, int(math.ceil(float(np.linalg.norm(b - a)) / 1e-3)))
        dense.extend(a + (b - a) * (k / n) for k in range(1, n + 1))
    assert bool(np.all(cs.is_free_exact(np.asarray(dense)))), "the path touches an obstacle"


def test_the_default_scene_is_planned_and_drawn(page: Page) -> None:
    s = state(page)
    q = s["summary"]["queries"][0]
    assert q["found"], s["status"]
    assert s["statusClass"] == "good" and s["status"].startswith("path found")
    assert s["summary"]["cspace"]["shape"] == [351, 351]
    assert q["run"] is None  # no simulation until "run"
    assert_collision_free(page, q["waypoints_rad"])
    # the page is labelled for tests and screen readers
    for label in ["Workspace view", "C-space view", "Play", "Pause", "Step forward", "Scrub time",
                  "Download scene", "Load scene file", "Resolution in degrees", "Elbow"]:
        assert page.get_by_label(label).count() >= 1, label


def test_dragging_the_goal_around_the_bottle_replans_collision_free(page: Page) -> None:
    s0 = state(page)
    g0 = tip(s0["summary"]["queries"][0]["goal_rad"])
    # around the bottle: above it, past its far side, below it (elbow up)
    route = [g0, (0.30, 0.45), (0.62, 0.30), (0.66, 0.05), (0.45, -0.25)]
    seen = []
    x, y = px(page, "ws", route[0])
    page.mouse.move(x, y)
    page.mouse.down()
    for p in route[1:]:
        x, y = px(page, "ws", p)
        page.mouse.move(x, y, steps=5)
        page.wait_for_timeout(60)
        seen.append(state(page)["summary"]["queries"][0]["waypoints_rad"])
    page.mouse.up()
    s = wait_settled(page)
    q = s["summary"]["queries"][0]
    assert q["found"], s["status"]
    # the path followed the drag: the goal's tip is where the drag ended
    gx, gy = tip(q["goal_rad"])
    assert math.hypot(gx - route[-1][0], gy - route[-1][1]) < 0.01
    assert q["waypoints_rad"] != s0["summary"]["queries"][0]["waypoints_rad"]
    assert len({json.dumps(w) for w in seen}) >= 2, "the path did not change during the drag"
    assert_collision_free(page, q["waypoints_rad"])


def test_dragging_the_start_replans_collision_free(page: Page) -> None:
    s0 = state(page)
    start = tip(s0["summary"]["queries"][0]["start_rad"])
    drag(page, "ws", [start, (0.68, -0.15), (0.60, -0.30)])
    s = wait_settled(page)
    q = s["summary"]["queries"][0]
    assert q["found"], s["status"]
    sx, sy = tip(q["start_rad"])
    assert math.hypot(sx - 0.60, sy + 0.30) < 0.01
    assert q["start_rad"][1] <= 0.0  # elbow up, as the page's default
    assert_collision_free(page, q["waypoints_rad"])


def test_drawing_and_dragging_an_obstacle_updates_the_cspace_and_the_path(page: Page) -> None:
    s0 = state(page)
    page.get_by_label("Add circle", exact=True).check()
    drag(page, "ws", [(-0.05, 0.45), (0.03, 0.45)])
    s1 = wait_settled(page)
    assert len(s1["scene"]["obstacles"]) == 2
    new = s1["scene"]["obstacles"][1]
    assert new["kind"] == "circle" and abs(new["radius_m"] - 0.08) < 0.01
    assert s1["fingerprint"] != s0["fingerprint"]
    assert s1["summary"]["cspace"]["free_fraction"] < s0["summary"]["cspace"]["free_fraction"]
    # move it across the old path with the select tool; the path changes and stays free
    page.get_by_label("Select and move", exact=True).check()
    drag(page, "ws", [(-0.05, 0.45), (0.05, 0.55), (0.20, 0.60)])
    s2 = wait_settled(page)
    moved = s2["scene"]["obstacles"][1]
    assert abs(moved["center_m"][0] - 0.20) < 0.01 and abs(moved["center_m"][1] - 0.60) < 0.01
    assert s2["fingerprint"] != s1["fingerprint"]
    q = s2["summary"]["queries"][0]
    assert q["found"], s2["status"]
    assert q["waypoints_rad"] != s0["summary"]["queries"][0]["waypoints_rad"]
    assert_collision_free(page, q["waypoints_rad"])
    # delete it again: back to the original C-space
    page.keyboard.press("Delete")
    s3 = wait_settled(page)
    assert s3["fingerprint"] == s0["fingerprint"]


def test_more_tools_rectangle_polygon_taught_circle_joint_box(page: Page) -> None:
    page.get_by_label("Add rectangle", exact=True).check()
    drag(page, "ws", [(-0.6, -0.5), (-0.4, -0.4)])
    page.get_by_label("Add polygon", exact=True).check()
    for p in [(-0.6, 0.3), (-0.45, 0.3), (-0.5, 0.45)]:
        x, y = px(page, "ws", p)
        page.mouse.click(x, y)
    x, y = px(page, "ws", (-0.6, 0.3))
    page.mouse.click(x, y)  # the first vertex closes it
    page.get_by_label("Taught circle from three clicks", exact=True).check()
    c, r = (-0.3, -0.55), 0.05
    for a in [0.2, 2.0, 4.0]:
        x, y = px(page, "ws", (c[0] + r * math.cos(a), c[1] + r * math.sin(a)))
        page.mouse.click(x, y)
    page.wait_for_function("() => window.__twolink.scene.obstacles.length === 4")
    page.get_by_label("Add joint box in the C-space", exact=True).check()
    drag(page, "cs", [(-2.5, 2.0), (-2.0, 2.6)])
    s = wait_settled(page)
    kinds = [o["kind"] for o in s["scene"]["obstacles"]]
    assert kinds == ["taught-circle", "rect", "polygon", "taught-circle", "joint-box"], kinds
    assert s["failed"] is None, s["failed"]
    # the taught circle: the server's outline is the circle through the three clicks
    outline = page.evaluate("() => window.__twolink.answer.outlines[3]")
    assert outline["shape"] == "circle"
    assert math.hypot(outline["center_m"][0] - c[0], outline["center_m"][1] - c[1]) < 2e-3
    assert abs(outline["radius_m"] - r) < 2e-3
    q = s["summary"]["queries"][0]
    assert q["found"], s["status"]
    assert_collision_free(page, q["waypoints_rad"])


def test_a_goal_in_the_bottle_or_out_of_reach_shows_why_and_clears_the_path(page: Page) -> None:
    s0 = state(page)
    g0 = tip(s0["summary"]["queries"][0]["goal_rad"])
    drag(page, "ws", [g0, (0.45, 0.30), BOTTLE])
    s = wait_settled(page)
    q = s["summary"]["queries"][0]
    assert not q["found"]
    assert s["statusClass"] == "bad" and s["status"].startswith("no path:"), s["status"]
    assert q["reason"].startswith("goal"), q["reason"]
    assert s["checks"][0]["goal"]["free"] is False
    assert page.evaluate("() => document.getElementById('status').textContent").endswith(q["reason"])
    path_drawn = page.evaluate("() => window.__twolink.answer.summary.queries[0].found")
    assert path_drawn is False
    # out of reach: the pick fails with the reason, and the old path is gone
    drag(page, "ws", [BOTTLE, (0.70, 0.25), (0.78, 0.25)])
    s = wait_settled(page)
    assert s["failed"] is not None and "unreachable" in s["failed"]["error"], s["failed"]
    assert s["statusClass"] == "bad"
    # and back to a good goal: the path returns
    drag(page, "ws", [(0.78, 0.25), (0.30, 0.50)])
    s = wait_settled(page)
    assert s["failed"] is None and s["summary"]["queries"][0]["found"], s["status"]


def test_run_on_the_lab_plant_then_play_pause_step_and_scrub(page: Page) -> None:
    page.get_by_label("Plant", exact=True).select_option("lab")
    wait_settled(page)
    page.get_by_label("Run on the plant", exact=True).click()
    page.wait_for_function(
        "() => window.__twolink.answer?.motions?.[0]?.simulated === true", timeout=60000
    )
    s = wait_settled(page)
    run = s["summary"]["queries"][0]["run"]
    assert run["plant"] == "lab" and not run["collided"]
    m = s["motion"]
    duration = m["t_s"][-1]
    assert abs(duration - run["duration_s"]) < 1e-9
    assert len(m["t_s"]) == len(m["measured_rad"]) == len(m["error_rad"]) > 100
    assert max(abs(e) for e in np.asarray(m["error_rad"]).ravel()) <= max(run["max_abs_error_rad"]) + 1e-12
    page.get_by_label("Play", exact=True).click()
    page.wait_for_timeout(600)
    page.get_by_label("Pause", exact=True).click()
    t1 = state(page)["t"]
    assert 0.2 < t1 < duration
    page.wait_for_timeout(300)
    assert state(page)["t"] == t1  # paused
    page.get_by_label("Step forward", exact=True).click()
    t2 = state(page)["t"]
    # the page's rule (app.js `step`): the sample at or before t + 1 ns, then the next one (a
    # paused time a rounding below a sample is at that sample)
    i1 = int(np.searchsorted(m["t_s"], t1 + 1e-9, side="right"))
    assert t2 == pytest.approx(m["t_s"][i1]), (t1, t2)
    page.get_by_label("Step back", exact=True).click()
    page.get_by_label("Step back", exact=True).click()
    assert state(page)["t"] < t2
    page.get_by_label("Scrub time", exact=True).fill("500")
    t = state(page)["t"]
    assert t == pytest.approx(duration / 2, rel=1e-6)
    assert page.evaluate("() => document.getElementById('time').value") == f"{t:.2f} s"
    shot = os.environ.get("TWOLINK_SCREENSHOT")
    if shot:
        page.set_viewport_size({"width": 1280, "height": 720})
        page.wait_for_timeout(200)
        page.screenshot(path=shot)


def test_the_downloaded_scene_runs_unchanged_with_plan(page: Page) -> None:
    # edit first, so the download carries the page's changes
    s0 = state(page)
    g0 = tip(s0["summary"]["queries"][0]["goal_rad"])
    drag(page, "ws", [g0, (-0.2, 0.45)])
    page.get_by_label("Seed", exact=True).fill("7")
    page.get_by_label("Seed", exact=True).dispatch_event("change")
    s = wait_settled(page)
    with page.expect_download() as info:
        page.get_by_label("Download scene", exact=True).click()
    with tempfile.TemporaryDirectory() as tmp:
        saved = Path(tmp) / "scene.toml"
        info.value.save_as(saved)
        assert info.value.suggested_filename == "scene.toml"
        text = saved.read_text()
        assert "seed = 7" in text
        out = Path(tmp) / "out"
        r = subprocess.run([str(PLAN), str(saved), "--out", str(out), "--no-sim", "--no-figures", "--quiet"],
                           capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        summary = json.loads((out / "summary.json").read_text())
    mine = s["summary"]["queries"][0]
    theirs = summary["queries"][0]
    assert theirs["found"] == mine["found"] is True
    assert theirs["waypoints_rad"] == mine["waypoints_rad"]  # bit for bit
    assert theirs["goal_rad"] == mine["goal_rad"]
    assert summary["cspace"]["fingerprint"] == s["summary"]["cspace"]["fingerprint"]


def test_loading_a_scene_file_and_a_bad_one(page: Page) -> None:
    page.get_by_label("Load scene file", exact=True).set_input_files(str(ROOT / "scenes" / "shapes.toml"))
    page.wait_for_function("() => window.__twolink.base !== null")
    s = wait_settled(page)
    assert s["summary"]["scene_name"] is not None
    assert len(s["scene"]["obstacles"]) >= 4
    for k, q in enumerate(s["summary"]["queries"]):
        if q["found"]:
            page.get_by_label("Query", exact=True).select_option(str(k))
            assert_collision_free(page, q["waypoints_rad"])
    with tempfile.TemporaryDirectory() as tmp:
        bad = Path(tmp) / "bad.toml"
        bad.write_text("[arm]\nlink_lengths_m = [0.5, -0.4]\n")
        page.get_by_label("Load scene file", exact=True).set_input_files(str(bad))
        page.wait_for_function("() => document.getElementById('status').textContent.startsWith('cannot load')")
    status = page.evaluate("() => document.getElementById('status').textContent")
    assert "arm.link_lengths_m[1] = -0.4 is out of range" in status


def test_bad_settings_show_the_cli_message_and_the_server_goes_on(page: Page) -> None:
    page.get_by_label("Margin in metres", exact=True).fill("-1")
    page.get_by_label("Margin in metres", exact=True).dispatch_event("change")
    s = wait_settled(page)
    assert s["failed"] is not None and "cspace.margin_m" in s["failed"]["error"], s["failed"]
    page.get_by_label("Margin in metres", exact=True).fill("0.03")
    page.get_by_label("Margin in metres", exact=True).dispatch_event("change")
    s = wait_settled(page)
    assert s["failed"] is None and s["summary"]["cspace"]["margin_m"] == 0.03
