"""examples/quickstart.py runs, and what it prints holds."""

import subprocess
import sys

from mcap.reader import make_reader

from conftest import REPO


def test_quickstart_runs(tmp_path):
    out = subprocess.run(
        [sys.executable, str(REPO / "examples" / "quickstart.py"), str(tmp_path)],
        check=True,
        capture_output=True,
        text=True,
        timeout=300,
    ).stdout
    assert "the straight segment is free: False" in out and 'link 2 hits obstacles[0] (circle "bottle")' in out
    # the planned path is asserted exactly free inside the quickstart; the motion the lab plant
    # actually made (its measured angles) must stay clear as well
    assert "measured motion collision-free: True" in out
    with open(tmp_path / "run.mcap", "rb") as f:
        # a 10 s run at 1 kHz: 2501 /control, 1001 /joint_states and /tf, the scene and trails
        assert make_reader(f).get_summary().statistics.message_count > 4_000


def test_readme_python_example_runs(tmp_path):
    text = (REPO / "README.md").read_text()
    start = text.index("```python\nimport numpy as np")
    code = text[start + len("```python\n") : text.index("```", start + 10)]
    (tmp_path / "scenes").symlink_to(REPO / "scenes")
    subprocess.run([sys.executable, "-c", code], cwd=tmp_path, check=True, timeout=300)
    assert (tmp_path / "run.mcap").exists() and (tmp_path / "out" / "summary.json").exists()
