"""Random arguments of every kind fed to the API: numpy arrays of every dtype and shape (NaN and
inf included), lists, tuples, dicts, strings, None, bools, huge and negative integers. Every call
either answers or raises ValueError, TypeError or a twolink.TwolinkError: never a crash, never
PyO3's PanicException (a BaseException, which the `except` below would not catch).

Examples are limited so that the whole file runs in a few seconds.
"""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import twolink

ALLOWED = (ValueError, TypeError, twolink.TwolinkError)
# derandomized (every random test is seeded) and without a database folder
FAST = settings(max_examples=60, deadline=None, derandomize=True, database=None, suppress_health_check=[HealthCheck.too_slow])

special_floats = st.floats(allow_nan=True, allow_infinity=True, width=64)
any_array = hnp.arrays(
    dtype=hnp.scalar_dtypes(),
    shape=hnp.array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=4),
)
# arrays of the shapes the API takes, with any floats: these get past the shape checks
float_pairs = st.one_of(
    hnp.arrays(np.float64, st.just((2,)), elements=special_floats),
    hnp.arrays(np.float64, st.tuples(st.integers(0, 5), st.just(2)), elements=special_floats),
    hnp.arrays(np.float64, st.just((2,)), elements=st.floats(-4, 4)),
    hnp.arrays(np.float64, st.tuples(st.integers(1, 5), st.just(2)), elements=st.floats(-4, 4)),
    hnp.arrays(np.int64, st.just((2,)), elements=st.integers(-5, 5)),
)
scalars = st.one_of(
    special_floats,
    st.integers(min_value=-(2**70), max_value=2**70),
    st.integers(-3, 3),
    st.booleans(),
    st.none(),
    st.text(max_size=5),
    st.complex_numbers(),
    st.just(2**2000),
)
containers = st.recursive(
    scalars,
    lambda inner: st.one_of(
        st.lists(inner, max_size=4),
        st.tuples(inner, inner),
        st.dictionaries(st.text(max_size=3), inner, max_size=2),
    ),
    max_leaves=8,
)
anything = st.one_of(any_array, float_pairs, scalars, containers)
names = st.one_of(st.sampled_from(["astar", "random-walk", "grid", "joint", "tip", "sim", "lab", "ideal"]), st.text(max_size=6))


def tolerant(f, *args, **kwargs):
    try:
        return f(*args, **kwargs)
    except ALLOWED:
        return None


@pytest.fixture(scope="module")
def world():
    scene = twolink.Scene.from_toml(__import__("conftest").SCENES / "clutter.toml")
    cs = scene.cspace()
    rm = twolink.Roadmap.build(cs, nodes=300, seed=1)
    traj = twolink.Trajectory([[0.0, 0.0], [1.0, -1.0]], duration_s=1.0)
    return scene.arm, cs, rm, traj


@FAST
@given(q=anything)
def test_arm_one_argument(world, q):
    arm = world[0]
    for f in (arm.fk, arm.elbow, arm.ik, arm.within_limits, arm.jacobian, arm.mass_matrix):
        tolerant(f, q)


@FAST
@given(a=anything, b=anything, c=anything)
def test_arm_several_arguments(world, a, b, c):
    arm = world[0]
    tolerant(arm.ik_closest, a, b)
    tolerant(arm.inverse_dynamics, a, b, c)
    tolerant(arm.forward_dynamics, a, b, c)
    tolerant(twolink.Arm, link_lengths_m=a, link_widths_m=b, joint_limits_deg=c)


@FAST
@given(a=anything, b=anything)
def test_cspace_queries(world, a, b):
    cs = world[1]
    for f in (cs.is_free, cs.is_free_exact, cs.explain, cs.clearance, cs.cell_of):
        tolerant(f, a)
    tolerant(cs.segment_free, a, b)
    tolerant(cs.center, a, b)


@FAST
@given(a=anything, b=anything, method=names, cost=names, seed=anything, walks=anything)
def test_planning(world, a, b, method, cost, seed, walks):
    _, cs, rm, _ = world
    tolerant(rm.query, cs, a, b, method=method, cost=cost, seed=seed, walks=walks)
    tolerant(twolink.plan_grid, cs, a, b, cost=cost)
    tolerant(twolink.check_path, cs, a)
    tolerant(rm.query, a, [0.0, 0.0], [1.0, 1.0])


@FAST
@given(nodes=st.one_of(st.integers(-3, 30), anything), seed=anything, weights=anything, draws=anything, connection=names)
def test_roadmap_build(world, nodes, seed, weights, draws, connection):
    cs = world[1]
    if isinstance(nodes, int) and not isinstance(nodes, bool) and nodes > 30:
        nodes = 30  # a roadmap of 10⁷ nodes is a valid request, just not a fast one
    tolerant(twolink.Roadmap.build, cs, nodes=nodes, seed=seed, joint_weights=weights, max_draws=draws, connection=connection)


@FAST
@given(w=anything, duration=anything, rate=anything, t=anything, profile=names, timing=names, vmax=anything)
def test_trajectories(world, w, duration, rate, t, profile, timing, vmax):
    traj = world[3]
    tolerant(traj.sample, t)
    made = tolerant(twolink.Trajectory, w, duration_s=duration, rate_hz=rate, profile=profile, timing=timing, max_velocity_rad_s=vmax)
    if made is not None and made.sample_count <= 20_000:
        assert set(made.table()) >= {"t_s", "q1_rad"}


@FAST
@given(a=anything, b=anything, c=anything, name=st.one_of(st.none(), st.text(max_size=4)))
def test_obstacles_and_scenes(a, b, c, name):
    tolerant(twolink.Obstacle.circle, a, b, name=name)
    tolerant(twolink.Obstacle.rect, a, b, angle_deg=c, name=name)
    tolerant(twolink.Obstacle.polygon, a)
    tolerant(twolink.Obstacle.joint_box, a, b)
    tolerant(twolink.Obstacle.taught_circle, a)
    tolerant(twolink.Scene, resolution_deg=a, margin_m=b, obstacles=c)


@FAST
@given(p=anything, i=anything, r=anything, y=anything, target=anything, limits=anything, aw=names)
def test_control(p, i, r, y, target, limits, aw):
    pid = tolerant(twolink.Pid, p, i, output_limits=limits, anti_windup=aw)
    if pid is not None:
        tolerant(pid.step, r, y)
        tolerant(pid.steps, r, y)
    tolerant(twolink.Pid.preset, aw, p)
    tolerant(twolink.step_metrics, r, y, target=target, initial=p)


@settings(max_examples=15, deadline=None, derandomize=True, database=None)
@given(plant=names, gains=names, seed=anything, arm=st.one_of(st.none(), anything))
def test_simulate(world, plant, gains, seed, arm):
    short = twolink.Trajectory([[0.0, 0.0], [0.5, 0.5]], duration_s=0.05)
    tolerant(twolink.simulate, short, plant=plant, gains=gains, seed=seed, arm=arm)
