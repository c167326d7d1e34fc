"""twolink: collision-free motion planning and control for two-joint planar (SCARA-like) arms.

The arm model (FK, IK, dynamics), obstacles and the full-link C-space, a seeded probabilistic
roadmap with A* and the thesis' random walk, the grid planner, quintic trajectories, PID
control, a physics plant with MCAP logs, and the ``plan`` pipeline, all from the Rust crates of
the twolink workspace (``twolink._twolink``), with numpy arrays in and out.

Angles are radians, lengths metres, times seconds. A configuration ``q`` is ``[q1, q2]``; a batch
of them an ``(n, 2)`` array.

>>> import twolink
>>> arm = twolink.Arm.sim()
>>> arm.fk([0.0, 0.0]).tolist()
[0.9, 0.0]
"""

from ._twolink import (
    Arm,
    CollisionError,
    CSpace,
    NoPathError,
    Obstacle,
    ParameterError,
    Path,
    Pid,
    Roadmap,
    Scene,
    SceneError,
    Trajectory,
    TwolinkError,
    UnreachableError,
    __version__,
    check_path,
    identify,
    plan,
    plan_grid,
    plan_query,
    simulate,
    step_metrics,
    step_test,
    tune,
)

__all__ = [
    "Arm",
    "CSpace",
    "CollisionError",
    "NoPathError",
    "Obstacle",
    "ParameterError",
    "Path",
    "Pid",
    "Roadmap",
    "Scene",
    "SceneError",
    "Trajectory",
    "TwolinkError",
    "UnreachableError",
    "__version__",
    "check_path",
    "identify",
    "plan",
    "plan_grid",
    "plan_query",
    "simulate",
    "step_metrics",
    "step_test",
    "tune",
]
