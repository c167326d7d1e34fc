"""Seeded random scenes for a check beyond scenes/peers: `native.py` runs them like the peers.

Each scene: the `sim` or `lab` arm; 3-8 workspace obstacles (circles, rotated rectangles,
triangles) placed within the arm's reach; C-space at 1°, full-link, certified; the peers'
roadmap and search tables. Its queries: 4 pairs of random configurations at least 5 mm clear
beyond the margin (by the exact geometry; the pair may have no path), then the near-contact goals
of `near_contact.py` (0.7 and 3 mm beyond the margin by default) from the first query's start.
Scene `k` is drawn from `random.Random(first + k)`: the same seed gives the same file.

    .venv/bin/python benches/peers/random_scenes.py --first 100 --count 12
    .venv/bin/python benches/peers/native.py --out benches/peers/out/random-run \\
        benches/peers/out/random/*.toml

The scenes go to benches/peers/out/random/ (not committed); `native.py` needs them under the
repository. The answers are not known here: every tool's paths are judged by the dense exact
check, and "no path" by all tools agreeing (OMPL's planners run to their time limit).
"""

from __future__ import annotations

import argparse
import math
import random
import sys
from pathlib import Path

import twolink

from near_contact import near_contact

ROOT = Path(__file__).resolve().parents[2]

TABLES = """
[roadmap]
nodes = 1000
neighbors = 15
seed = 1

[search]
method = "astar"
cost = "joint"
shortcut = true
"""


def obstacle(rng: random.Random, k: int, reach_m: float) -> str:
    r, th = rng.uniform(0.25, 0.95) * reach_m, rng.uniform(-math.pi, math.pi)
    cx, cy = r * math.cos(th), r * math.sin(th)
    kind = rng.choice(["circle", "circle", "rect", "rect", "polygon"])
    head = f'[[obstacles]]\nkind = "{kind}"\nname = "o{k}"\n'
    if kind == "circle":
        return head + f"center_m = [{cx:.4f}, {cy:.4f}]\nradius_m = {rng.uniform(0.02, 0.08):.4f}\n"
    if kind == "rect":
        w, h, a = rng.uniform(0.04, 0.3), rng.uniform(0.03, 0.1), rng.uniform(0.0, 180.0)
        return head + f"center_m = [{cx:.4f}, {cy:.4f}]\nsize_m = [{w:.4f}, {h:.4f}]\nangle_deg = {a:.2f}\n"
    s, a0 = rng.uniform(0.04, 0.12), rng.uniform(0.0, 2.0 * math.pi)
    vs = ", ".join(f"[{cx + s * math.cos(a0 + 2.1 * j):.4f}, {cy + s * math.sin(a0 + 2.1 * j):.4f}]" for j in range(3))
    return head + f"vertices_m = [{vs}]\n"


def query(name: str, start: list[float], goal: list[float]) -> str:
    return (
        f'\n[[queries]]\nname = "{name}"\n'
        f"start_rad = [{start[0]!r}, {start[1]!r}]\ngoal_rad = [{goal[0]!r}, {goal[1]!r}]\n"
    )


def scene(seed: int, clearances_mm: list[float]) -> str:
    rng = random.Random(seed)
    arm = rng.choice(["sim", "lab"])
    reach = {"sim": 0.9, "lab": 0.75}[arm]
    text = (
        f'# by benches/peers/random_scenes.py, seed {seed}\nname = "random {seed}"\n\n'
        f'[arm]\npreset = "{arm}"\n\n[cspace]\nresolution_deg = 1.0\ncollision = "full-link"\n'
        "certified = true\n\n"
        + "\n".join(obstacle(rng, k, reach) for k in range(rng.randint(3, 8)))
        + TABLES
    )
    cs = twolink.Scene.from_str(text + query("probe", [0.0, 0.0], [0.1, 0.0])).cspace()
    lim = [[float(x) for x in row] for row in cs.limits_rad]
    free: list[list[float]] = []
    for _ in range(10_000):
        if len(free) == 8:
            break
        q = [rng.uniform(*lim[0]), rng.uniform(*lim[1])]
        if cs.clearance(q) > cs.margin_m + 0.005 and cs.is_free_exact(q):
            free.append(q)
    queries = [query(f"random {j}", free[2 * j], free[2 * j + 1]) for j in range(len(free) // 2)]
    if free:
        for target_mm in clearances_mm:
            for _ in range(2000):
                hit = [rng.uniform(*lim[0]), rng.uniform(*lim[1])]
                if cs.clearance(hit) > 0.0 or any(e.startswith("the configuration") for e in cs.explain(hit)):
                    continue
                q = near_contact(cs, free[0], hit, target_mm * 1e-3)
                if q is not None and not cs.is_free(q):
                    queries.append(query(f"near contact: {target_mm:g} mm beyond the margin", free[0], q))
                    break
    return text + "".join(queries)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--first", type=int, default=100, help="seed of the first scene")
    ap.add_argument("--count", type=int, default=12)
    ap.add_argument("--clearances-mm", type=float, nargs="+", default=[0.7, 3.0])
    ap.add_argument("--out", type=Path, default=ROOT / "benches/peers/out/random")
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    for seed in range(args.first, args.first + args.count):
        path = args.out / f"r{seed}.toml"
        path.write_text(scene(seed, args.clearances_mm), encoding="utf-8")
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
