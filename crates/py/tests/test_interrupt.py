"""Ctrl-C interrupts a long call: it raises KeyboardInterrupt within a fraction of a second.

Each case runs a child Python process that prepares a call taking far longer than the bound
(6-20 s in the dev build `make test` uses on a fast 2026 machine, seconds in a release build;
each call is sized by its work, not by a machine's speed: a 0.5 s call flaked on a fast CI
machine), prints a line
right before making it, and reports whether it ended by KeyboardInterrupt or by finishing. The
test sends SIGINT half a second after that line (the call is inside Rust by then: its argument
conversion takes microseconds) and times the report. A binding that holds the signal until the
call returns reports `finished` (or the interrupt only after the whole call) and fails.

After the interrupt the child makes a short call of the same kind while the abandoned
computation still runs on its worker thread: the binding is still usable.
"""

from __future__ import annotations

import os
import pathlib
import signal
import subprocess
import sys
import textwrap
import threading
import time

import pytest

REPO = pathlib.Path(__file__).resolve().parents[3]
CLUTTER = REPO / "scenes" / "clutter.toml"

# the SIGINT-to-KeyboardInterrupt time allowed (the binding checks for signals every 20 ms)
BOUND_S = 5.0
# the time after the "calling" line before SIGINT is sent
DELAY_S = 0.5

PRELUDE = f"""
import signal, sys, time
import numpy as np
import twolink
# a process started in the background by a non-interactive shell inherits SIGINT ignored, and
# Python then installs no handler: install it, so the test does not depend on how it is started
signal.signal(signal.SIGINT, signal.default_int_handler)
scene = twolink.Scene.from_toml({str(CLUTTER)!r})
"""

# per case: the setup, the long call, and a short call of the same kind made after the interrupt
CASES = {
    # 400 000 nodes on a 0.06° C-space: each edge's supercover crosses ~17x the cells of 1°
    "roadmap": (
        "cs = scene.cspace()\n"
        "fine = twolink.Scene(arm=scene.arm, obstacles=scene.obstacles, resolution_deg=0.06).cspace()",
        "twolink.Roadmap.build(fine, nodes=400_000, neighbors=30)",
        "twolink.Roadmap.build(cs, nodes=50).stats['nodes']",
    ),
    "grid": (
        "fine = twolink.Scene(arm=scene.arm, obstacles=scene.obstacles, resolution_deg=0.06).cspace()\n"
        "q = scene.queries[0]",
        # the tip-cost A* over the 5834 x 5834 cells of 0.06°: 6-9 s (the joint cost finished in 0.48 s)
        "twolink.plan_grid(fine, q['start_rad'], q['goal_rad'], cost='tip')",
        "twolink.plan_grid(scene.cspace(), q['start_rad'], q['goal_rad']).segments",
    ),
    "simulate": (
        "traj = twolink.Trajectory([[0.0, 0.0], [1.0, -0.5]], duration_s=2000.0)\n"
        "short = twolink.Trajectory([[0.0, 0.0], [1.0, -0.5]], duration_s=0.2)",
        "twolink.simulate(traj)",
        "len(twolink.simulate(short)['t_s'])",
    ),
}


def child_source(setup: str, call: str, after: str) -> str:
    return PRELUDE + textwrap.dedent(f"""
{setup}
print("calling", flush=True)
t0 = time.monotonic()
try:
    {call}
except KeyboardInterrupt:
    print(f"interrupted {{time.monotonic() - t0:.3f}}", flush=True)
    print(f"after {{{after}!r}}", flush=True)
    sys.exit(0)
print(f"finished {{time.monotonic() - t0:.3f}}", flush=True)
""")


def read_line(proc: subprocess.Popen[str], timeout_s: float) -> tuple[str, float]:
    """The child's next stdout line and when it came (monotonic); "" on timeout or EOF."""
    got: list[str] = []
    reader = threading.Thread(target=lambda: got.append(proc.stdout.readline() if proc.stdout else ""))
    reader.daemon = True
    reader.start()
    reader.join(timeout_s)
    return (got[0].strip() if got else ""), time.monotonic()


@pytest.mark.skipif(sys.platform == "win32", reason="SIGINT is POSIX")
@pytest.mark.parametrize("name", list(CASES))
def test_ctrl_c_interrupts_a_long_call(name: str) -> None:
    src = child_source(*CASES[name])
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    proc = subprocess.Popen(
        [sys.executable, "-c", src], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env
    )
    try:
        line, _ = read_line(proc, 120.0)
        if line != "calling":
            err = proc.stderr.read() if proc.poll() is not None and proc.stderr else ""
            pytest.fail(f"the child did not start the call: {line!r} {err}")
        time.sleep(DELAY_S)
        assert proc.poll() is None, "the long call ended before the signal: make it longer"
        sent = time.monotonic()
        proc.send_signal(signal.SIGINT)
        line, at = read_line(proc, BOUND_S + 60.0)
        waited = at - sent
        assert line.startswith("interrupted"), f"the call was not interrupted: {line!r} after {waited:.2f} s"
        assert waited < BOUND_S, f"KeyboardInterrupt came {waited:.2f} s after SIGINT"
        inside = float(line.split()[1])
        assert inside < DELAY_S + BOUND_S, f"the call ran {inside:.2f} s: the interrupt waited for its end"
        after, _ = read_line(proc, 120.0)
        assert after.startswith("after ") and after != "after None", f"a call after the interrupt: {after!r}"
        proc.wait(timeout=30)
        err = proc.stderr.read() if proc.stderr else ""
        assert proc.returncode == 0, f"the child exited with {proc.returncode}: {err}"
        assert "panic" not in err.lower(), err
        print(f"{name}: KeyboardInterrupt {waited * 1000:.0f} ms after SIGINT; then {after}")
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
