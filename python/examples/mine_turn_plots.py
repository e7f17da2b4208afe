"""The plots of `cosim run scenarios/mine_turn.ron` (paths.svg, slip.svg,
errors.svg, k.svg of out/mine_turn/), redrawn with matplotlib from Python.

    pip install ./python matplotlib
    python python/examples/mine_turn_plots.py [OUT_DIR]     # default out/mine_turn_py/

Writes paths.png, slip.png, errors.png and k.png. Everything plotted is a
column of cosim.run(...).trace (trace.csv); nothing is computed here but
the ratio k = α/γ that k.svg shows.
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only: no display needed
import matplotlib.pyplot as plt
import numpy as np

import cosim

REPO = Path(__file__).resolve().parents[2]
MODELS = {"replay": "replay (measured slip)", "ideal": "ideal (no slip)", "percentage": "percentage model"}


def main(out: Path) -> None:
    run = cosim.run(REPO / "scenarios" / "mine_turn.ron")
    t = run.trace
    s = run.summary
    steady = t["t_s"] >= 10.0  # the scenario's analysis.steady_after_s
    out.mkdir(parents=True, exist_ok=True)

    # Paths: the physics against the three kinematic models.
    fig, ax = plt.subplots(figsize=(6.5, 6))
    ax.plot(t["x_m"], t["y_m"], color="black", lw=2.5, label="physics (rapier2d)")
    for m, label in MODELS.items():
        ax.plot(t[f"{m}_x_m"], t[f"{m}_y_m"], lw=1.2, ls="--" if m != "replay" else "-", label=label)
    ax.set(xlabel="x (m)", ylabel="y (m)", title=f"{s['scenario']}: rear-axle midpoint paths")
    ax.set_aspect("equal")
    ax.legend(loc="center", fontsize=8)
    fig.savefig(out / "paths.png", dpi=120, bbox_inches="tight")

    # Slip angles α (rear) and β (front) and the steering angle γ.
    fig, ax = plt.subplots(figsize=(8, 4))
    ax.plot(t["t_s"], t["alpha_deg"], label="α rear slip")
    ax.plot(t["t_s"], t["beta_deg"], label="β front slip")
    ax.set(xlabel="t (s)", ylabel="slip angle (deg)", title="Slip angles over wet concrete, gravel and mud")
    ax2 = ax.twinx()
    ax2.plot(t["t_s"], t["gamma_deg"], color="grey", lw=0.8, label="γ steering")
    ax2.set_ylabel("γ (deg)")
    ax.legend(loc="upper left", fontsize=8)
    ax2.legend(loc="upper right", fontsize=8)
    fig.savefig(out / "slip.png", dpi=120, bbox_inches="tight")

    # Position errors of each model against the physics path.
    fig, ax = plt.subplots(figsize=(8, 4))
    for m, label in MODELS.items():
        ax.semilogy(t["t_s"], np.maximum(t[f"{m}_error_m"], 1e-6), label=label)
    ax.set(xlabel="t (s)", ylabel="position error (m)", title="Model path minus physics path")
    ax.legend(fontsize=8)
    fig.savefig(out / "errors.png", dpi=120, bbox_inches="tight")

    # k = slip / γ over the steady part, against the fitted percentages.
    fig, ax = plt.subplots(figsize=(8, 4))
    g = t["gamma_deg"].where(steady)
    ax.plot(t["t_s"], t["alpha_deg"] / g, label="k_α = α/γ")
    ax.plot(t["t_s"], t["beta_deg"] / g, label="k_β = β/γ")
    ax.axhline(s["k_alpha"], ls=":", color="C0", label=f"fitted k_α = {s['k_alpha']:.4f}")
    ax.axhline(s["k_beta"], ls=":", color="C1", label=f"fitted k_β = {s['k_beta']:.4f}")
    ax.set(xlabel="t (s)", ylabel="k (fraction of γ)", title="Is slip a fixed percentage of γ?")
    ax.legend(fontsize=8)
    fig.savefig(out / "k.png", dpi=120, bbox_inches="tight")

    print(f"{s['scenario']}: PER measured {s['per_measured']:.5f}, "
          f"predicted {s['per_predicted']:.5f}, percentage {s['per_percentage']:.5f}")
    print(f"plots in {out}/")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else REPO / "out" / "mine_turn_py")
