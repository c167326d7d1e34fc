"""Near-contact queries for scenes/peers (issue 13): goals whose arm is 0.5-6 mm beyond the margin
from a workspace obstacle, by the exact geometry, where the certified grid blocks the cell.

For each scene given, it draws seeded configurations that collide with a workspace obstacle, and
bisects the joint-space segment from a free query end of the scene towards each of them for the
configuration whose clearance beyond the margin is the asked one (1 mm and 4 mm by default). It
keeps those in a blocked grid cell (the poses round one refused) and prints `[[queries]]` blocks
for the scene file (with --append, appends them to it): from the scene's first query's start to
the near-contact goal. The near-contact queries of scenes/peers were made with

    .venv/bin/python benches/peers/near_contact.py --append scenes/peers/*.toml

The answers are not known here: both tools are judged by the dense exact check in `make peers`.
"""

from __future__ import annotations

import argparse
import random
import sys

import twolink


def near_contact(cs: twolink.CSpace, free_q: list[float], hit_q: list[float], target_m: float) -> list[float] | None:
    """The configuration on free_q → hit_q whose clearance beyond the margin is target_m."""
    margin = cs.margin_m

    def slack(t: float) -> float:
        q = [free_q[k] + t * (hit_q[k] - free_q[k]) for k in range(2)]
        return cs.clearance(q) - margin - target_m

    lo, hi = 0.0, 1.0
    if slack(lo) <= 0.0 or slack(hi) >= 0.0:
        return None
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if slack(mid) > 0.0:
            lo = mid
        else:
            hi = mid
    q = [float(free_q[k] + lo * (hit_q[k] - free_q[k])) for k in range(2)]
    # the last free point of the bisection: slack ≥ 0 there, within 1e-12 of the segment's ends
    return q if cs.is_free_exact(q) else None


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenes", nargs="+")
    ap.add_argument("--seed", type=int, default=13)
    ap.add_argument("--clearances-mm", type=float, nargs="+", default=[1.0, 4.0])
    ap.add_argument("--append", action="store_true", help="append the queries to each scene file")
    args = ap.parse_args()
    for path in args.scenes:
        scene = twolink.Scene.from_toml(path)
        cs = scene.cspace()
        queries = scene.queries
        if not queries:
            continue
        start = [float(x) for x in queries[0]["start_rad"]]
        lim = [[float(x) for x in row] for row in cs.limits_rad]
        rng = random.Random(args.seed)
        blocks: list[str] = []
        for target_mm in args.clearances_mm:
            for _ in range(2000):
                hit = [rng.uniform(lim[k][0], lim[k][1]) for k in range(2)]
                # a workspace collision (inside a joint box the clearance is 0 too: explain says
                # "the configuration lies in ..." there)
                if cs.clearance(hit) > 0.0 or any(e.startswith("the configuration") for e in cs.explain(hit)):
                    continue
                q = near_contact(cs, start, hit, target_mm * 1e-3)
                if q is None or cs.is_free(q):
                    continue
                blocks.append(
                    "\n[[queries]]\n"
                    f'name = "near contact: {target_mm:g} mm beyond the margin"\n'
                    f"# by benches/peers/near_contact.py --seed {args.seed}: the arm "
                    f"{(cs.clearance(q) - cs.margin_m) * 1e3:.4f} mm beyond the margin, in a blocked cell\n"
                    f"start_rad = [{float(start[0])!r}, {float(start[1])!r}]\n"
                    f"goal_rad = [{float(q[0])!r}, {float(q[1])!r}]\n"
                )
                break
        if args.append and blocks:
            with open(path, "a", encoding="utf-8") as f:
                f.write("".join(blocks))
        print(f"# {path}", *blocks, sep="\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
