"""Reading a friction map: friction measured on a grid of floor cells, walked over.

A friction map often comes as a grid (from a tribometer, or a perception module that
classifies the floor). slipwalk takes friction on the floor as rectangular patches; each
cell of the map that differs from the floor's nominal friction becomes one patch. The MPC
then reads the friction under each planned footstep and shortens its steps before the
slippery cells.

    python examples/friction_map.py [map.csv]

A map file is CSV: the first row holds the cells' x edges [m] (nx + 1 values), the
second their y edges [m] (ny + 1), then one row of nx values mu_av per y cell. Without a
file, a built-in map with an oily stretch across the path is used.
"""

import csv
import dataclasses
import sys

import numpy as np

from slipwalk import load, simulate
from slipwalk.mpc.friction import Patch, Terrain


def read_map(path: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """x edges (nx + 1,) [m], y edges (ny + 1,) [m], mu (ny, nx) from a map CSV."""
    with open(path, newline="") as f:
        rows = [[float(c) for c in row] for row in csv.reader(f) if row]
    x_edges, y_edges, mu = np.array(rows[0]), np.array(rows[1]), np.array(rows[2:])
    if mu.shape != (len(y_edges) - 1, len(x_edges) - 1):
        raise SystemExit(
            f"{path}: {mu.shape} mu values for {len(x_edges) - 1} x {len(y_edges) - 1} cells"
        )
    return x_edges, y_edges, mu


def patches(x_edges, y_edges, mu, nominal: float) -> Terrain:
    """One patch per cell whose friction differs from the floor's ``nominal``."""
    cells = [
        Patch((x_edges[i], x_edges[i + 1]), (y_edges[j], y_edges[j + 1]), float(mu[j, i]))
        for j in range(mu.shape[0])
        for i in range(mu.shape[1])
        if mu[j, i] != nominal
    ]
    return Terrain(tuple(cells))


if len(sys.argv) > 1:
    x_edges, y_edges, mu = read_map(sys.argv[1])
else:  # 1 m cells from x = 0 to 8 m, 1 m wide across the path; cells 3 and 4: oily
    x_edges, y_edges = np.arange(0.0, 9.0), np.array([-0.5, 0.5])
    mu = np.full((1, 8), 0.56)
    mu[0, 3:5] = 0.23

base = load("paper-s2")  # 1 m/s, beta = 1, gamma = 100, delta = 1
nominal = 0.56  # [-] mu_av everywhere off the map's slippery cells
scenario = dataclasses.replace(
    base,
    name="friction-map",
    duration=8.0,
    friction=dataclasses.replace(base.friction, times=(0.0,), mu=(nominal,)),
    terrain=patches(x_edges, y_edges, mu, nominal),
)
run = simulate(scenario)

half = scenario.params.robot.half_foot  # (2,) [m] the sole around its centre
feet = zip(run.footsteps["x"], run.footsteps["y"], strict=True)
x_prev = None
for i, (x, y) in enumerate(feet):
    under = scenario.terrain.foot(np.array([x, y]), half, nominal)  # lowest under the sole
    step = f"length {x - x_prev:.2f} m" if x_prev is not None else "initial stance foot"
    print(f"foot {i:2d} at x = {x:5.2f} m, {step}, mu under the sole {under:.2f}")
    x_prev = x
print(f"required friction above the floor's: {int(run['ground_exceeded'].sum())} samples; "
      f"degraded plans: {int(run['degraded'].sum())}")  # fmt: skip
assert run["ground_exceeded"].sum() == 0
