#!/usr/bin/env python3
"""Compare two runs of compare.py (results.json): per tool, how many answers are identical
(same found/not found and, when found, the same waypoints to 12 decimals), and which differ.

    python benches/peers/diff.py RUN_A/results.json RUN_B/results.json
"""

from __future__ import annotations

import json
import sys
from collections import defaultdict


def answers(path: str) -> dict:
    out = {}
    for sc in json.load(open(path))["scenes"]:
        for q in sc["queries"]:
            for tool, r in q["runs"].items():
                out[(tool, sc["scene"], q["index"])] = (r["found"], r.get("digest"))
        for key, b in sc["ompl_build"].items():
            out[(key + " build", sc["scene"], -1)] = (b["milestones"], b["edges"])
    return out


def main() -> int:
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    a, b = answers(sys.argv[1]), answers(sys.argv[2])
    same, total, differ = defaultdict(int), defaultdict(int), defaultdict(list)
    for key in sorted(set(a) | set(b), key=str):
        tool = key[0]
        total[tool] += 1
        if a.get(key) == b.get(key):
            same[tool] += 1
        else:
            differ[tool].append(f"{key[1]} q{key[2]}" if key[2] >= 0 else key[1])
    print("| tool | identical answers | differing |")
    print("|---|---|---|")
    for tool in sorted(total):
        d = differ[tool]
        shown = ", ".join(d[:6]) + (f", … ({len(d)})" if len(d) > 6 else "")
        print(f"| {tool} | {same[tool]}/{total[tool]} | {shown or '–'} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
