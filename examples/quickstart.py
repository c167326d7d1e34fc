"""twolink from Python in one page: an arm among obstacles, its C-space, a roadmap, a planned path,
a quintic trajectory, and the closed loop on the lab plant.

    python examples/quickstart.py [OUT_DIR]

With OUT_DIR, the run is also logged to OUT_DIR/run.mcap (open it in Foxglove).
"""

import pathlib
import sys

import numpy as np

import twolink

# The lab arm (a1 = 0.45 m, a2 = 0.30 m) with a bottle and a shelf in its workspace.
arm = twolink.Arm.lab()
scene = twolink.Scene(
    arm=arm,
    obstacles=[
        twolink.Obstacle.circle([0.37, 0.43], 0.04, name="bottle"),
        twolink.Obstacle.rect([-0.30, -0.50], [0.30, 0.05], angle_deg=20.0, name="shelf"),
    ],
    margin_m=0.02,
)

# Kinematics: the tip at q = (0, π/2), and back by IK (both branches, inside the limits).
tip = arm.fk([0.0, np.pi / 2])
print("tip at (0, π/2):", tip.round(4), "IK solutions:", arm.ik(tip).round(4).tolist())

# The C-space with collision of the whole links: True = free, row ↔ q1.
cs = scene.cspace()
print(f"C-space {cs.shape}, {cs.free_fraction:.1%} free")

# A seeded roadmap, queried with A* and shortened.
roadmap = twolink.Roadmap.build(cs, nodes=1000, seed=1)
start, goal = np.array([0.0, 0.0]), np.array([2 * np.pi / 3, -np.pi / 2])
print("the straight segment is free:", cs.segment_free(start, goal), "- at the middle:", cs.explain((start + goal) / 2))
path = roadmap.query(start, goal)
print(f"path: {path.segments} segments, {path.joint_length_rad:.3f} rad, tip travels {path.tip_length_m:.3f} m")
assert np.all(cs.segment_free_exact(path.waypoints[:-1], path.waypoints[1:]))

# A quintic trajectory through the waypoints (the thesis' timing), and the closed loop on the
# lab plant (friction, drive, encoders, noise) with the thesis' lab PID gains.
traj = twolink.Trajectory(path.waypoints, duration_s=10.0)
table = traj.table()
print(f"trajectory: {len(table['t_s'])} rows, peak joint 1 speed {np.abs(table['qd1_rad_s']).max():.3f} rad/s")
out = pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else None
if out:
    out.mkdir(parents=True, exist_ok=True)
run = twolink.simulate(traj, arm=arm, plant="lab", gains="lab", mcap_path=out / "run.mcap" if out else None)
err = np.abs(np.column_stack([run["e1_rad"], run["e2_rad"]])).max(axis=0)
print(f"tracking: max error {err[0]:.4f} rad (joint 1), {err[1]:.4f} rad (joint 2)")

# Did the measured motion stay clear of the obstacles?
measured = np.column_stack([run["q1_meas_rad"], run["q2_meas_rad"]])
print("measured motion collision-free:", bool(np.all(cs.is_free_exact(measured[::10]))))
