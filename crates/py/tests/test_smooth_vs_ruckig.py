"""`timing = "smooth"` against Ruckig (PyPI), the open-source anchor of jerk-limited time-optimal
motion (issue 17).

- One segment: Ruckig's time-optimal jerk-limited rest-to-rest motion is a lower bound of the
  smooth motion's duration. Where Ruckig's phase-synchronised motion stays on the line (as ours
  does) and reaches a velocity limit, the two are equal; where the move is too short to reach it,
  ours is up to 1 % slower (its blends are not the optimal profile then). Where Ruckig cannot
  stay on the line it falls back to time synchronisation and leaves it, and is only a bound.
- Several waypoints: the smooth motion does not stop at the interior ones, and is faster than
  Ruckig's optimum that stops at each of them."""

import numpy as np
import pytest
from ruckig import InputParameter, Result, Ruckig, Synchronization
from ruckig import Trajectory as RuckigTrajectory

import twolink


def ruckig_rest_to_rest(a, b, v, acc, jerk):
    """Ruckig's time-optimal rest-to-rest motion from `a` to `b`, joints kept in phase where
    possible: its duration, and how far (rad) it strays from the line `a`–`b`."""
    otg, inp, out = Ruckig(2), InputParameter(2), RuckigTrajectory(2)
    inp.current_position, inp.target_position = list(a), list(b)
    inp.current_velocity = inp.current_acceleration = [0.0, 0.0]
    inp.target_velocity = inp.target_acceleration = [0.0, 0.0]
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = list(v), list(acc), list(jerk)
    inp.synchronization = Synchronization.Phase
    assert otg.calculate(inp, out) in (Result.Working, Result.Finished)
    d = np.subtract(b, a)
    off = max(
        abs(d[0] * (out.at_time(t)[0][1] - a[1]) - d[1] * (out.at_time(t)[0][0] - a[0])) / np.linalg.norm(d)
        for t in np.linspace(0.0, out.duration, 101)
    )
    return out.duration, off


def ruckig_rest_to_rest_s(a, b, v, acc, jerk):
    return ruckig_rest_to_rest(a, b, v, acc, jerk)[0]


def smooth(waypoints, v, acc, jerk):
    return twolink.Trajectory(
        np.asarray(waypoints, dtype=float),
        timing="smooth",
        max_velocity_rad_s=v,
        max_acceleration_rad_s2=acc,
        max_jerk_rad_s3=jerk,
    )


def test_one_segment_is_ruckigs_time_optimal_motion():
    on_line = 0
    for seed in range(40):
        rng = np.random.default_rng(seed)
        a, b = rng.uniform(-2.5, 2.5, size=(2, 2))
        v, acc = rng.uniform(0.5, 2.0, 2), rng.uniform(0.5, 12.0, 2)
        jerk = acc * rng.uniform(2.0, 20.0, 2)
        ours = smooth([a, b], v, acc, jerk).motion_end_s
        theirs, off_rad = ruckig_rest_to_rest(a, b, v, acc, jerk)
        assert ours >= theirs * (1 - 1e-9), seed
        if off_rad < 1e-9:
            on_line += 1
            assert ours <= theirs * 1.01, seed
            table = smooth([a, b], v, acc, jerk).table()
            at_limit = max(np.abs(table[f"qd{j + 1}_rad_s"]).max() / v[j] for j in range(2)) > 1 - 1e-9
            if at_limit:
                assert ours == pytest.approx(theirs, rel=1e-6), seed
    # most draws keep Ruckig on the line, so the equality is what is tested
    assert on_line >= 20


def test_the_default_path_beats_ruckigs_stops_at_every_waypoint():
    # the default scene's planned path (plan's summary.json), and the lab drive's deliverable
    # limits (PlantModel::deliverable_limits, docs/control.md)
    path = [[0.0, 0.0], [0.287979, -1.151917], [0.457331, -1.511891], [0.726749, -1.789372],
            [0.953318, -1.880047], [2.094395, -1.570796]]  # fmt: skip
    v, acc, jerk = [1.571, 1.571], [1.236, 11.89], [8.24, 79.2]
    ours = smooth(path, v, acc, jerk).motion_end_s
    stops = sum(ruckig_rest_to_rest_s(path[k], path[k + 1], v, acc, jerk) for k in range(len(path) - 1))
    limits = twolink.Trajectory(
        np.asarray(path), timing="limits", max_velocity_rad_s=v, max_acceleration_rad_s2=acc
    ).motion_end_s
    print(f"smooth {ours:.3f} s, Ruckig stopping at each waypoint {stops:.3f} s, limits {limits:.3f} s")
    assert ours < 0.7 * stops
