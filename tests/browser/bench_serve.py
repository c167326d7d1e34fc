"""The speed of `plan serve` as a person feels it, in Debian's Chromium (`make bench-serve`).

Two numbers on the default scene, release binary:
- drag end → new path drawn: from the `pointerup` of a goal drag to the animation frame after the
  answer to the request it sent was drawn (the page's `dragToDraw` metric);
- the WebSocket round trip of a replan while dragging: from sending a plan request to its answer
  arriving and being accepted (the page's `rtt` metric), over every move of the drags.
Also an obstacle drag (the C-space and roadmap are rebuilt on every move) and the server's own
time per answer. Prints a table for docs/benchmarks.md; not a test, asserts nothing.
"""

from __future__ import annotations

import math
import os
import signal
import statistics
import subprocess
import sys
from pathlib import Path

from playwright.sync_api import sync_playwright

ROOT = Path(__file__).resolve().parents[2]
PLAN = Path(os.environ.get("TWOLINK_PLAN_BIN", ROOT / "target" / "release" / "plan"))
DRAGS = int(os.environ.get("TWOLINK_BENCH_DRAGS", "30"))


def pct(xs: list[float], p: float) -> float:
    s = sorted(xs)
    return s[min(len(s) - 1, int(round(p / 100 * (len(s) - 1))))]


def row(name: str, xs: list[float]) -> str:
    return (f"| {name} | {len(xs)} | {statistics.median(xs):.1f} | {pct(xs, 90):.1f} | "
            f"{max(xs):.1f} |")


def main() -> None:
    proc = subprocess.Popen([str(PLAN), "serve", "--port", "0"], stdout=subprocess.PIPE, text=True)
    assert proc.stdout is not None
    url = proc.stdout.readline().strip()
    try:
        with sync_playwright() as p:
            b = p.chromium.launch(executable_path=os.environ.get("TWOLINK_CHROMIUM", "/usr/bin/chromium"))
            page = b.new_page(viewport={"width": 1400, "height": 1000})
            page.goto(url)
            page.wait_for_function("() => window.__twolink.answer !== null")

            def px(q: tuple[float, float]) -> tuple[float, float]:
                x, y = page.evaluate("(p) => window.__twolink.px.ws(p)", list(q))
                return float(x), float(y)

            def settle() -> None:
                page.wait_for_function(
                    "() => { const s = window.__twolink; return s.session.latest.shown >= s.lastRequest"
                    " && s.pendingDragEnd === null; }")
                page.wait_for_timeout(50)

            def reset() -> None:
                page.evaluate("() => { const m = window.__twolink.metrics; m.rtt.length = 0;"
                              " m.server.length = 0; m.dragToDraw.length = 0; }")

            def metrics() -> dict[str, list[float]]:
                m: dict[str, list[float]] = page.evaluate(
                    "() => JSON.parse(JSON.stringify(window.__twolink.metrics))")
                return m

            # goal drags around the bottle, alternating between two routes
            goal = page.evaluate("() => window.__twolink.answer.summary.queries[0].goal_rad")
            a1, a2 = 0.45, 0.30
            g = (a1 * math.cos(goal[0]) + a2 * math.cos(goal[0] + goal[1]),
                 a1 * math.sin(goal[0]) + a2 * math.sin(goal[0] + goal[1]))
            reset()
            here = g
            for k in range(DRAGS):
                there = (0.35, 0.45) if k % 2 == 0 else (0.05, 0.55)
                page.mouse.move(*px(here))
                page.mouse.down()
                page.mouse.move(*px(there), steps=12)
                page.mouse.up()
                settle()
                here = there
            goal_m = metrics()

            # obstacle drags: the bottle's own C-space and roadmap rebuilt on every move
            page.get_by_label("Add circle").check()
            page.mouse.move(*px((-0.3, 0.4)))
            page.mouse.down()
            page.mouse.move(*px((-0.24, 0.4)), steps=3)
            page.mouse.up()
            settle()
            page.get_by_label("Select and move").check()
            reset()
            here = (-0.3, 0.4)
            for k in range(DRAGS // 2):
                there = (-0.3, 0.3) if k % 2 == 0 else (-0.3, 0.4)
                page.mouse.move(*px(here))
                page.mouse.down()
                page.mouse.move(*px(there), steps=12)
                page.mouse.up()
                settle()
                here = there
            obst_m = metrics()
            version = b.version
            b.close()
    finally:
        proc.send_signal(signal.SIGTERM)
        proc.wait(timeout=10)

    print(f"Chromium {version}, {PLAN}, {DRAGS} goal drags and {DRAGS // 2} obstacle drags of 12 moves each")
    print("| what | n | median ms | p90 ms | max ms |")
    print("|---|--:|--:|--:|--:|")
    print(row("goal drag: drag end → path drawn", goal_m["dragToDraw"]))
    print(row("goal drag: WebSocket round trip per replan", goal_m["rtt"]))
    print(row("goal drag: server time per answer", goal_m["server"]))
    print(row("obstacle drag: drag end → path drawn", obst_m["dragToDraw"]))
    print(row("obstacle drag: WebSocket round trip per replan", obst_m["rtt"]))
    print(row("obstacle drag: server time per answer", obst_m["server"]))
    sys.stdout.flush()


if __name__ == "__main__":
    main()
