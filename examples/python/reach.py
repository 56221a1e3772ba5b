#!/usr/bin/env python3
"""Test 1 of the paper (scenarios/reach.yaml) from Python: runs it and plots the hand path.

    PYTHONPATH=<prefix>/lib/python3.11/dist-packages python3 reach.py [--out hand_path.png]
        [--simulation physics|ideal] [--duration SECONDS]

The figure shows, seen from above, the right hand's path coloured by time, the hand-target
waypoints (with the time each was reached), the footsteps and the CoM path.
"""

import argparse
import sys

import numpy as np

import poise


def outcome(target):
    """How a hand-target waypoint went (summary.json's targets[i])."""
    if target["reached_time"] is not None:
        return f"reached at {target['reached_time']:.2f} s"
    if target["min_error"] is None:
        return "not reached (the run ended first)"
    return f"not reached (closest {target['min_error']:.3f} m)"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="hand_path.png", help="figure file (png, pdf, svg)")
    parser.add_argument("--simulation", choices=["physics", "ideal"], default=None)
    parser.add_argument("--duration", type=float, default=None, help="shorten the run (s)")
    args = parser.parse_args()
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from matplotlib.patches import Rectangle
    except ImportError:
        sys.exit("reach.py: matplotlib missing (Debian: apt-get install python3-matplotlib)")

    scenario = poise.Scenario.load(poise.data_dir() / "scenarios" / "reach.yaml")
    if args.duration is not None:
        scenario.duration = args.duration
    run = poise.run(scenario, simulation=args.simulation)
    summary, log = run.summary, run.log

    figure, axes = plt.subplots(figsize=(9, 5))
    half = summary["sole_half_size"]
    for step in summary["footsteps"]:
        x, y = step["position"][:2]
        corner = np.array([x, y]) - np.array(half)
        angle = np.degrees(step["yaw"])
        axes.add_patch(Rectangle(corner, 2 * half[0], 2 * half[1], angle=angle,
                                 rotation_point="center", fill=False,
                                 color="tab:blue" if step["foot"] == "left" else "tab:red"))
    axes.plot(log["com"][:, 0], log["com"][:, 1], color="0.5", lw=1, label="CoM")
    path = axes.scatter(log["hand"][:, 0], log["hand"][:, 1], c=log["t"], s=2, cmap="viridis",
                        label="right hand")
    figure.colorbar(path, label="t (s)", shrink=0.7)
    for i, target in enumerate(summary["targets"]):
        x, y = target["position"][:2]
        axes.plot(x, y, "k*", ms=10)
        # Alternately above and below: consecutive waypoints are often close.
        axes.annotate(f"from {target['t']:g} s: {outcome(target)}", (x, y),
                      textcoords="offset points", xytext=(6, 6 if i % 2 else -14), fontsize=8)
    axes.set_aspect("equal")
    axes.set_xlabel("x (m)")
    axes.set_ylabel("y (m)")
    axes.set_title(f"{summary['scenario']} ({summary['simulation']}): {summary['steps']} steps, "
                   f"{'fell' if summary['fell'] else 'no fall'}")
    axes.margins(0.12)
    axes.legend(loc="upper left")
    figure.tight_layout()
    figure.savefig(args.out, dpi=120)

    reached = sum(t["reached_time"] is not None for t in summary["targets"])
    print(f"{summary['scenario']}: {summary['ticks']} ticks, {summary['steps']} steps, "
          f"{reached}/{len(summary['targets'])} targets reached, final hand error "
          f"{summary['final_hand_error']:.3f} m, fell: {summary['fell']}; figure: {args.out}")
    return 1 if summary["fell"] else 0


if __name__ == "__main__":
    sys.exit(main())
