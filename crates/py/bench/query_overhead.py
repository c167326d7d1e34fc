"""The cost of calling a roadmap query from Python, against the same query in Rust.

The Rust side is criterion's `prm/query_astar_shortcut` (benches/prm.rs): the committed scene
scenes/clutter.toml (the `sim` arm among 10 circles and 5 rotated rectangles, C-space at 1°,
full-link, certified), a roadmap of 1000 nodes with K = 15 from seed 1, and the scene's first
query planned with A* on the joint cost and shortcut. This script builds exactly that through the
binding and times `Roadmap.query` with timeit.

    make bench-python                       # a release wheel in .venv-bench, then this script
    cargo bench --bench prm -- prm/query_astar_shortcut   # the Rust number

When criterion's estimate is in target/criterion, the ratio is printed too. Measure on a quiet
machine: both numbers are single-threaded.
"""

import json
import pathlib
import statistics
import timeit

import twolink

REPO = pathlib.Path(__file__).resolve().parents[3]


def main() -> None:
    scene = twolink.Scene.from_toml(REPO / "scenes" / "clutter.toml")
    cs = scene.cspace()
    rm = twolink.Roadmap.build(cs, nodes=1000, neighbors=15, seed=1)
    q = scene.queries[0]
    start, goal = q["start_rad"], q["goal_rad"]
    path = rm.query(start, goal)
    print(f"query {start.tolist()} -> {goal.tolist()}: {path.segments} segments, {path.joint_length_rad:.3f} rad")

    def call() -> None:
        rm.query(start, goal)

    timer = timeit.Timer(call)
    number, _ = timer.autorange()
    runs = [t / number for t in timer.repeat(repeat=15, number=number)]
    best, median = min(runs), statistics.median(runs)
    print(f"python: Roadmap.query  median {median * 1e6:.1f} µs, best {best * 1e6:.1f} µs ({number} calls x 15)")

    # the same call with the arguments as lists (converted on every call)
    listed = timeit.Timer(lambda: rm.query(start.tolist(), goal.tolist()))
    runs_l = [t / number for t in listed.repeat(repeat=15, number=number)]
    print(f"python: with list args median {statistics.median(runs_l) * 1e6:.1f} µs")

    # the fixed cost of a call: converting the arguments, releasing the GIL, building the Path
    trivial = timeit.Timer(lambda: rm.query(start, start))
    n_t, _ = trivial.autorange()
    runs_t = [t / n_t for t in trivial.repeat(repeat=15, number=n_t)]
    print(f"python: a query with start = goal (the fixed cost of the call) median {statistics.median(runs_t) * 1e6:.2f} µs")

    est = REPO / "target" / "criterion" / "prm_query_astar_shortcut" / "new" / "estimates.json"
    if est.exists():
        rust = json.loads(est.read_text())["median"]["point_estimate"] * 1e-9
        print(f"rust:   prm/query_astar_shortcut median {rust * 1e6:.1f} µs (criterion)")
        print(f"ratio:  {median / rust:.2f}x (target: at most 2x)")
    else:
        print("rust:   run `cargo bench --bench prm -- prm/query_astar_shortcut` for the Rust number")


if __name__ == "__main__":
    main()
