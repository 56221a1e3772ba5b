#!/usr/bin/env python3
"""Top view of a point-mass walk written by poise_walk_demo: CoM, CoP, footstep CoP boxes.

Usage: plot_walk.py PREFIX OUT.png   (reads PREFIX_samples.csv and PREFIX_steps.csv)
"""
import csv
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Polygon  # noqa: E402


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def rectangle(x, y, yaw, hx, hy):
    c, s = math.cos(yaw), math.sin(yaw)
    return [(x + c * px - s * py, y + s * px + c * py)
            for px, py in ((-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy))]


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    prefix, out = sys.argv[1], sys.argv[2]
    samples = read(prefix + "_samples.csv")
    steps = read(prefix + "_steps.csv")
    t = [float(r["t"]) for r in samples]
    col = {k: [float(r[k]) for r in samples] for k in ("com_x", "com_y", "cop_x", "cop_y")}

    fig, (top, side) = plt.subplots(2, 1, figsize=(11, 8), gridspec_kw={"height_ratios": [3, 2]})
    for i, s in enumerate(steps):
        colour = "tab:blue" if s["foot"] == "left" else "tab:red"
        box = rectangle(float(s["x"]), float(s["y"]), float(s["yaw"]), float(s["half_x"]),
                        float(s["half_y"]))
        top.add_patch(Polygon(box, closed=True, fill=False, edgecolor=colour, lw=1.2))
        top.annotate(str(i - 2) if i >= 2 else "", (float(s["x"]), float(s["y"])), fontsize=7,
                     ha="center", va="center", color=colour)
    top.plot(col["cop_x"], col["cop_y"], color="tab:orange", lw=1.0, label="CoP")
    top.plot(col["com_x"], col["com_y"], color="black", lw=1.6, label="CoM")
    top.plot([], [], color="tab:blue", label="left foot CoP box")
    top.plot([], [], color="tab:red", label="right foot CoP box")
    top.set_aspect("equal")
    top.set_xlabel("x [m]")
    top.set_ylabel("y [m]")
    top.set_title("Point-mass walk (poise_walk_demo): 0.2 m/s, 0.3 m/s push left at 4.1 s, "
                  "stop at 7.5 s")
    top.legend(loc="upper left", fontsize=8)
    top.grid(alpha=0.3)

    side.plot(t, col["com_y"], color="black", label="CoM y")
    side.plot(t, col["cop_y"], color="tab:orange", label="CoP y")
    side.plot(t, col["com_x"], color="gray", ls="--", label="CoM x")
    side.set_xlabel("t [s]")
    side.set_ylabel("[m]")
    side.legend(loc="upper left", fontsize=8)
    side.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print("wrote", out)


if __name__ == "__main__":
    main()
