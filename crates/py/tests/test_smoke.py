"""Import, version, the public names and the exception tree."""

import re

import pytest

import twolink
from conftest import REPO


def test_version_is_the_workspace_version():
    cargo = (REPO / "Cargo.toml").read_text()
    version = re.search(r'\[workspace\.package\][^\[]*?version = "([^"]+)"', cargo, re.S).group(1)
    assert twolink.__version__ == version


def test_public_names_are_exported():
    for name in twolink.__all__:
        assert hasattr(twolink, name), name
    assert set(twolink._twolink.__all__) == set(twolink.__all__)


def test_exception_tree():
    assert issubclass(twolink.TwolinkError, Exception)
    for cls in (twolink.SceneError, twolink.ParameterError, twolink.UnreachableError, twolink.NoPathError):
        assert issubclass(cls, twolink.TwolinkError)
        assert not issubclass(cls, (ValueError, TypeError))
    assert issubclass(twolink.CollisionError, twolink.NoPathError)
    assert twolink.CollisionError.__module__ == "twolink"
    assert twolink.CollisionError.__name__ == "CollisionError"


def test_exceptions_carry_their_reason(default_scene, default_cs):
    rm = twolink.Roadmap.build(default_cs, nodes=200)
    start = default_scene.queries[0]["start_rad"]
    # the bottle's first taught reading puts the tip on the bottle: the goal collides
    with pytest.raises(twolink.CollisionError) as e:
        rm.query(start, [0.9798, -1.6167])
    assert isinstance(e.value, twolink.NoPathError)
    assert e.value.reason == str(e.value)
    assert e.value.reason.startswith("goal (0.979800, -1.616700) rad is in collision: link 2 hits obstacles[0]")


def test_classes_are_final_and_frozen(default_cs):
    with pytest.raises(TypeError):
        class _Sub(twolink.Arm):  # noqa: F841
            pass
    with pytest.raises(AttributeError):
        default_cs.shape = (1, 1)
