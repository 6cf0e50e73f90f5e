"""Comparing two weight sets on the same scenario: speed against required friction.

The paper's trade-off (section IV): a larger delta lowers the required coefficient of
friction (RCoF) at the price of walking speed. Run the same scenario with two weight
sets and compare what each gives. Writes compare_weights.png when given a file name.

    python examples/compare_weights.py [figure.png]
"""

import dataclasses
import sys

import numpy as np

from slipwalk import Weights, load, simulate
from slipwalk.scenario.metrics import summary

base = load("paper-s1-gamma")  # scenario 1: speed up to 1 m/s and stop; mu_av 0.7
sets = {
    "gamma = 100 (ZMP centring)": Weights(beta=1.0, gamma=100.0, delta=0.0),
    "delta = 100 (low friction)": Weights(beta=1.0, gamma=0.0, delta=100.0),
}
runs = {}
for label, weights in sets.items():
    params = dataclasses.replace(base.params, weights=weights)
    runs[label] = simulate(dataclasses.replace(base, params=params))

print(f"{'weights':28s} {'mean vx [m/s]':>14s} {'max RCoF':>9s} {'step [m]':>9s} {'degraded':>9s}")
for label, run in runs.items():
    m = summary(run)
    print(f"{label:28s} {m['speed']['mean_vx']:14.3f} {m['rcof']['max']:9.3f} "
          f"{m['steps']['length_mean']:9.3f} {m['degraded_samples']:9d}")  # fmt: skip

if len(sys.argv) > 1:
    import matplotlib

    matplotlib.use("Agg")  # headless
    import matplotlib.pyplot as plt

    fig, (ax_v, ax_r) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for label, run in runs.items():
        ax_v.plot(run["t"], run["com_vx"], label=label)
        ax_r.plot(run["t"], np.hypot(run["rcof_x"], run["rcof_y"]), label=label)
    ax_v.step(run["t"], run["vx_ref"], "k--", where="pre", label="command")
    ax_v.set_ylabel("forward speed [m/s]")
    ax_r.set_ylabel("RCoF (norm) [-]")
    ax_r.set_xlabel("time [s]")
    for ax in (ax_v, ax_r):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.savefig(sys.argv[1], dpi=100)
    print(f"wrote {sys.argv[1]}")
