"""The GIL is released during heavy calls: another Python thread keeps running.

A ticker thread records the time of each of its iterations (it sleeps 1 ms between them). While
the main thread is inside a call that holds the GIL, the ticker cannot run at all, so the middle
of the call would see no ticks; with the GIL released it ticks throughout. The control test shows
that the measurement does see a call that holds the GIL.
"""

import math
import re
import threading
import time

import pytest

import twolink


def ticks_during(call):
    ticks = []
    stop = threading.Event()

    def ticker():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    t = threading.Thread(target=ticker)
    t.start()
    time.sleep(0.05)  # the ticker is running
    start = time.perf_counter()
    call()
    end = time.perf_counter()
    stop.set()
    t.join()
    margin = 0.1 * (end - start)
    inside = [x for x in ticks if start + margin < x < end - margin]
    return end - start, len(inside)


@pytest.mark.parametrize(
    "name",
    ["roadmap", "cspace", "grid"],
)
def test_heavy_calls_release_the_gil(name, clutter, clutter_cs):
    # each call is sized by its work, with a margin of 7-19x over the 0.1 s floor on a fast 2026
    # machine (dev build): calls of 0.3-0.5 s there were too close to the floor for slower CI
    # runs to be sure of and faster ones to keep.
    # The C-space build is optimised even in dev builds, and a 0.05° grid of the clutter scene
    # took 63 ms: an 800-vertex star beside it (400 convex pieces) on a 0.04° grid keeps the call
    # long (0.69 s there)
    star = [
        [0.5 + r * math.cos(2 * math.pi * k / 800), 0.3 + r * math.sin(2 * math.pi * k / 800)]
        for k, r in ((k, 0.06 if k % 2 else 0.03) for k in range(800))
    ]
    finer = twolink.Scene(
        arm=clutter.arm, obstacles=[*clutter.obstacles, twolink.Obstacle.polygon(star)], resolution_deg=0.04
    )
    q = clutter.queries[1]
    # one long call each (many short calls would let the ticker run between them anyway)
    calls = {
        # 60 000 nodes: 1.9 s there
        "roadmap": lambda: twolink.Roadmap.build(clutter_cs, nodes=60000),
        "cspace": lambda: finer.cspace(),
        # the clutter scene's second query on a 0.05° grid: 1.8 s there (its first took 0.49 s)
        "grid": lambda: twolink.plan_grid(grid_cs, q["start_rad"], q["goal_rad"]),
    }
    if name == "grid":
        grid_cs = twolink.Scene(arm=clutter.arm, obstacles=clutter.obstacles, resolution_deg=0.05).cspace()
    elapsed, inside = ticks_during(calls[name])
    assert elapsed > 0.1, f"the call should take a while to measure anything ({elapsed:.3f} s)"
    # 1 ms sleeps: dozens per 100 ms of call, where a held GIL allows none
    assert inside >= max(5, elapsed * 20), f"{inside} ticks in {elapsed:.3f} s: the GIL was held"


def test_the_measurement_sees_a_held_gil():
    # a regular expression with catastrophic backtracking runs inside the re engine holding the
    # GIL; the ticker stops while it runs
    pattern = re.compile(r"(a|aa)+$")
    n = 20
    while True:  # calibrate: the time grows by about 1.6× per character
        t = time.perf_counter()
        pattern.match("a" * n + "b")
        if time.perf_counter() - t > 0.1:
            break
        n += 1
    text = "a" * (n + 3) + "b"  # about 0.4 s
    elapsed, inside = ticks_during(lambda: pattern.match(text))
    assert elapsed > 0.2, f"the control should take a while ({elapsed:.3f} s)"
    assert inside <= 2, f"{inside} ticks while the GIL was held"
