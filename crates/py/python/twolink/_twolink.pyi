"""Type stubs of the extension module ``twolink._twolink`` (hand-written; checked against the
built module by ``python -m mypy.stubtest twolink._twolink``).

Conventions: angles in radians, lengths in metres, times in seconds. ``q`` is a configuration
``[q1, q2]`` (shape ``(2,)``) or a batch ``(n, 2)``; results come back in the shape given. Every
array argument also takes lists and tuples, and integer arrays; a wrong type raises
``TypeError``, a wrong shape or a NaN/inf ``ValueError``, naming the argument.
"""

import os
from typing import Any, Literal, Sequence, Union, final

import numpy as np
from numpy.typing import ArrayLike, NDArray

__version__: str
__all__ = [
    "__version__",
    "TwolinkError",
    "SceneError",
    "ParameterError",
    "UnreachableError",
    "NoPathError",
    "CollisionError",
    "Arm",
    "Obstacle",
    "Scene",
    "CSpace",
    "Roadmap",
    "Path",
    "Trajectory",
    "Pid",
    "plan_grid",
    "plan_query",
    "check_path",
    "step_metrics",
    "simulate",
    "plan",
    "step_test",
    "identify",
    "tune",
]

_F = NDArray[np.float64]
_B = NDArray[np.bool_]
_PathLike = Union[str, os.PathLike[str]]
_Real = Union[float, int, np.floating[Any], np.integer[Any]]
_Int = Union[int, np.integer[Any]]

class TwolinkError(Exception):
    """The base class of every error twolink raises."""

class SceneError(TwolinkError):
    """A scene is invalid; the message names the file, line and field."""

    path: str | None
    line: int | None
    column: int | None
    field: str | None

class ParameterError(TwolinkError):
    """A parameter is out of range or inconsistent (the message names it)."""

class UnreachableError(TwolinkError):
    """A workspace point has no valid IK solution."""

class NoPathError(TwolinkError):
    """No collision-free path; ``reason`` says why."""

    reason: str

class CollisionError(NoPathError):
    """The start, goal, a waypoint or a segment is in collision."""

@final
class Arm:
    """A validated two-link arm (twolink-kin)."""

    def __new__(
        cls,
        preset: Literal["sim", "lab", "real"] = ...,
        *,
        link_lengths_m: ArrayLike | None = ...,
        link_widths_m: ArrayLike | None = ...,
        link_overhangs_m: ArrayLike | None = ...,
        link_heights_m: ArrayLike | None = ...,
        link_densities_kg_m3: ArrayLike | None = ...,
        joint_limits_deg: ArrayLike | None = ...,
    ) -> Arm: ...
    @staticmethod
    def preset(name: Literal["sim", "lab", "real"]) -> Arm: ...
    @staticmethod
    def sim() -> Arm: ...
    @staticmethod
    def lab() -> Arm: ...
    @property
    def link_lengths_m(self) -> _F: ...
    @property
    def link_widths_m(self) -> _F: ...
    @property
    def link_overhangs_m(self) -> _F: ...
    @property
    def link_masses_kg(self) -> _F: ...
    @property
    def joint_limits_rad(self) -> _F:
        """``[[lo1, hi1], [lo2, hi2]]``."""
    @property
    def reach_m(self) -> tuple[float, float]:
        """(inner, outer) radius of the reachable annulus."""
    def fk(self, q: ArrayLike) -> _F:
        """The tip: (2,) -> (2,), (n, 2) -> (n, 2)."""
    def elbow(self, q: ArrayLike) -> _F: ...
    def ik(self, xy: ArrayLike) -> _F:
        """The valid IK solutions (k, 2), k = 0..2, q2 >= 0 first."""
    def ik_closest(self, xy: ArrayLike, current: ArrayLike) -> _F:
        """The valid solution closest to ``current``; raises UnreachableError."""
    def within_limits(self, q: ArrayLike) -> bool | _B: ...
    def jacobian(self, q: ArrayLike) -> _F: ...
    def mass_matrix(self, q: ArrayLike) -> _F: ...
    def inverse_dynamics(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> _F: ...
    def forward_dynamics(self, q: ArrayLike, qd: ArrayLike, tau: ArrayLike) -> _F: ...
    def __eq__(self, other: object, /) -> bool: ...
    def __ne__(self, other: object, /) -> bool: ...

@final
class Obstacle:
    """One [[obstacles]] entry of a scene."""

    @staticmethod
    def circle(center_m: ArrayLike, radius_m: _Real, *, name: str | None = ...) -> Obstacle: ...
    @staticmethod
    def rect(
        center_m: ArrayLike, size_m: ArrayLike, *, angle_deg: _Real | None = ..., name: str | None = ...
    ) -> Obstacle: ...
    @staticmethod
    def polygon(vertices_m: ArrayLike, *, name: str | None = ...) -> Obstacle: ...
    @staticmethod
    def taught_circle(joints_rad: ArrayLike, *, name: str | None = ...) -> Obstacle: ...
    @staticmethod
    def joint_box(min_rad: ArrayLike, max_rad: ArrayLike, *, name: str | None = ...) -> Obstacle: ...
    @property
    def kind(self) -> str: ...
    @property
    def name(self) -> str | None: ...
    def to_dict(self) -> dict[str, Any]: ...
    def __eq__(self, other: object, /) -> bool: ...
    def __ne__(self, other: object, /) -> bool: ...

@final
class Scene:
    """A validated scene: a TOML file, text, the default, or built in code."""

    def __new__(
        cls,
        *,
        arm: Arm | None = ...,
        obstacles: Sequence[Obstacle] | None = ...,
        resolution_deg: _Real | None = ...,
        collision: Literal["full-link", "tip", "tip-ik"] | None = ...,
        margin_m: _Real | None = ...,
        certified: bool | None = ...,
        link_body: Literal["brick", "capsule"] | None = ...,
        name: str | None = ...,
    ) -> Scene: ...
    @staticmethod
    def from_toml(path: _PathLike) -> Scene: ...
    @staticmethod
    def from_str(text: str, *, path: _PathLike | None = ..., base_dir: _PathLike | None = ...) -> Scene: ...
    @staticmethod
    def default() -> Scene: ...
    @property
    def arm(self) -> Arm: ...
    @property
    def obstacles(self) -> list[Obstacle]: ...
    @property
    def name(self) -> str | None: ...
    @property
    def path(self) -> str: ...
    @property
    def resolution_deg(self) -> float: ...
    @property
    def collision(self) -> str: ...
    @property
    def margin_m(self) -> float: ...
    @property
    def certified(self) -> bool: ...
    @property
    def queries(self) -> list[dict[str, Any]]:
        """Dicts: name, start_rad, goal_rad, goal_xy_m, elbow, waypoints_rad (absent ones None)."""
    def to_toml(self) -> str: ...
    def to_dict(self) -> dict[str, Any]: ...
    def collision_geometry(self) -> dict[str, Any]: ...
    def cspace(self) -> CSpace: ...

@final
class CSpace:
    """The C-space grid (row <-> q1) and the exact checker."""

    @property
    def shape(self) -> tuple[int, int]: ...
    @property
    def resolution_rad(self) -> float: ...
    @property
    def free_fraction(self) -> float: ...
    @property
    def free_count(self) -> int: ...
    @property
    def limits_rad(self) -> _F: ...
    @property
    def collision(self) -> str: ...
    @property
    def margin_m(self) -> float: ...
    @property
    def certified(self) -> bool: ...
    @property
    def fingerprint(self) -> str: ...
    def free_mask(self) -> _B:
        """bool (n1, n2), True = free."""
    def is_free(self, q: ArrayLike) -> bool | _B: ...
    def is_free_exact(self, q: ArrayLike) -> bool | _B: ...
    def segment_free(self, a: ArrayLike, b: ArrayLike) -> bool | _B: ...
    def segment_free_exact(self, a: ArrayLike, b: ArrayLike) -> bool | _B: ...
    def explain(self, q: ArrayLike) -> list[str]: ...
    def clearance(self, q: ArrayLike) -> float: ...
    def cell_of(self, q: ArrayLike) -> tuple[int, int] | None: ...
    def center(self, i: _Int, j: _Int) -> _F: ...

@final
class Path:
    """A collision-free path, start first, goal last."""

    @property
    def waypoints(self) -> _F: ...
    @property
    def raw(self) -> _F: ...
    @property
    def joint_length_rad(self) -> float: ...
    @property
    def tip_length_m(self) -> float: ...
    @property
    def segments(self) -> int: ...
    @property
    def source(self) -> str: ...
    @property
    def start(self) -> _F: ...
    @property
    def goal(self) -> _F: ...
    def __len__(self) -> int: ...

@final
class Roadmap:
    """A seeded probabilistic roadmap on a C-space; its queries run on that C-space."""

    @staticmethod
    def build(
        cs: CSpace,
        *,
        nodes: _Int | None = ...,
        neighbors: _Int | None = ...,
        seed: _Int | None = ...,
        connection: Literal["knn", "prm-star"] | None = ...,
        joint_weights: ArrayLike | None = ...,
        max_draws: _Int | None = ...,
    ) -> Roadmap: ...
    @staticmethod
    def load(path: _PathLike, cs: CSpace) -> Roadmap: ...
    def save(self, path: _PathLike) -> None: ...
    @property
    def stats(self) -> dict[str, Any]: ...
    @property
    def nodes(self) -> _F: ...
    @property
    def edges(self) -> NDArray[np.int64]: ...
    @property
    def cspace(self) -> CSpace: ...
    def query(
        self,
        start: ArrayLike,
        goal: ArrayLike,
        *,
        method: Literal["astar", "random-walk", "grid", "direct"] | None = ...,
        cost: Literal["joint", "tip"] | None = ...,
        shortcut: bool | None = ...,
        fallback: Literal["none", "grid"] | None = ...,
        seed: _Int | None = ...,
        walks: _Int | None = ...,
        walk_steps: _Int | None = ...,
        walk_edges: _Int | None = ...,
    ) -> Path: ...

def plan_grid(
    cs: CSpace,
    start: ArrayLike,
    goal: ArrayLike,
    *,
    cost: Literal["joint", "tip"] | None = ...,
    shortcut: bool | None = ...,
    joint_weights: ArrayLike | None = ...,
) -> Path: ...
def plan_query(
    scene_or_cspace: Scene | CSpace,
    start: ArrayLike,
    goal: ArrayLike,
    *,
    method: Literal["direct", "grid"] = ...,
    cost: Literal["joint", "tip"] | None = ...,
    shortcut: bool | None = ...,
    seed: _Int | None = ...,
    joint_weights: ArrayLike | None = ...,
) -> Path: ...
def check_path(cs: CSpace, waypoints: ArrayLike) -> Path: ...

@final
class Trajectory:
    """A timed joint reference through waypoints (twolink-ctrl)."""

    def __new__(
        cls,
        waypoints: ArrayLike | Path,
        *,
        duration_s: _Real | None = ...,
        profile: Literal["linear", "quintic"] = ...,
        timing: Literal["thesis", "equal", "distance", "limits", "smooth"] = ...,
        rate_hz: _Real | None = ...,
        max_velocity_rad_s: ArrayLike | None = ...,
        max_acceleration_rad_s2: ArrayLike | None = ...,
        max_jerk_rad_s3: ArrayLike | None = ...,
    ) -> Trajectory: ...
    def table(self) -> dict[str, _F]:
        """Columns t_s, q1_rad, qd1_rad_s, qdd1_rad_s2, q2_rad, qd2_rad_s, qdd2_rad_s2."""
    def sample(self, t_s: _Real | ArrayLike) -> dict[str, Any]:
        """A scalar time gives q, qd, qdd of shape (2,); n times give (n, 2)."""
    def torque(self, arm: Arm) -> dict[str, _F]: ...
    @property
    def duration_s(self) -> float: ...
    @property
    def motion_end_s(self) -> float: ...
    @property
    def segment_durations_s(self) -> _F: ...
    @property
    def waypoints(self) -> _F: ...
    @property
    def rate_hz(self) -> float: ...
    @property
    def sample_count(self) -> int: ...
    @property
    def profile(self) -> str: ...
    @property
    def timing(self) -> str: ...

@final
class Pid:
    """One joint's discrete 2-DOF PID controller (has state)."""

    def __new__(
        cls,
        p: _Real | None = ...,
        i: _Real | None = ...,
        d: _Real | None = ...,
        *,
        n: _Real | None = ...,
        b: _Real | None = ...,
        c: _Real | None = ...,
        output_limits: tuple[_Real, _Real] | None = ...,
        anti_windup: Literal["none", "clamping", "back-calculation"] = ...,
        kb: _Real | None = ...,
        integrator_method: Literal["forward-euler", "backward-euler", "trapezoidal"] = ...,
        filter_method: Literal["forward-euler", "backward-euler", "trapezoidal"] = ...,
        integrator_ic: _Real | None = ...,
        filter_ic: _Real | None = ...,
        sample_time_s: _Real | None = ...,
    ) -> Pid: ...
    @staticmethod
    def preset(name: Literal["sim", "lab", "real"], joint: _Int, *, sample_time_s: _Real | None = ...) -> Pid: ...
    def step(self, r: _Real, y: _Real) -> dict[str, Any]:
        """One sample: u, p, i, d, saturated."""
    def steps(self, r: ArrayLike, y: ArrayLike) -> dict[str, NDArray[Any]]: ...
    def reset(self) -> None: ...
    @property
    def state(self) -> dict[str, float]: ...
    def set_state(self, integrator: _Real, filter: _Real) -> None: ...
    @property
    def sample_time_s(self) -> float: ...
    @property
    def params(self) -> dict[str, Any]: ...

def step_metrics(t_s: ArrayLike, y: ArrayLike, *, target: _Real, initial: _Real | None = ...) -> dict[str, Any]: ...
def simulate(
    traj: Trajectory,
    *,
    arm: Arm | None = ...,
    plant: Literal["lab", "real", "ideal"] = ...,
    gains: Literal["lab", "real", "sim"] = ...,
    feedforward: bool = ...,
    seed: _Int | None = ...,
    mcap_path: _PathLike | None = ...,
) -> dict[str, _F]: ...
def step_test(
    joint: _Int,
    target_rad: _Real,
    *,
    plant: Literal["lab", "real", "ideal"] | dict[str, Any] | None = ...,
    gains: Literal["lab", "real", "sim"] | dict[str, Any] | _PathLike | None = ...,
    other: Literal["held", "free"] = ...,
    duration_s: _Real | None = ...,
    arm: Arm | None = ...,
) -> dict[str, _F]: ...
def identify(log: _PathLike | dict[str, ArrayLike], *, arm: Arm | None = ...) -> dict[str, Any]: ...
def tune(
    scene_or_plant: _PathLike | Scene | Literal["lab", "real", "ideal"] | dict[str, Any] | None = ...,
    *,
    out_dir: _PathLike | None = ...,
    overshoot_pct: _Real | None = ...,
    settling_s: _Real | None = ...,
) -> dict[str, Any]: ...
def plan(
    scene: _PathLike | Scene,
    out_dir: _PathLike,
    *,
    seed: _Int | None = ...,
    plant: Literal["lab", "real", "ideal"] | None = ...,
    method: Literal["astar", "random-walk", "grid", "direct"] | None = ...,
    no_sim: bool = ...,
    figures: bool = ...,
    svg: bool = ...,
    roadmap: _PathLike | None = ...,
) -> dict[str, Any]: ...
