#!/usr/bin/env python3
"""Plots of one `poise run` output folder, after the figures of Sherikov et al. (2014).

    python3 tools/plot_run.py RUN_DIR [--format png]

Reads RUN_DIR/log.csv and RUN_DIR/summary.json (docs/experiment.md) and writes into RUN_DIR:
  top_view.png   footstep rectangles, CoM path, hand path and targets seen from above (Fig. 3)
  x_y_time.png   x and y over time: target, hand, support foot, CoM velocity, pushes (Fig. 4/5)
  solver.png     solve time and solver iterations per control tick (Fig. 2)
Exit codes: 0 done, 1 bad input, 3 matplotlib/numpy missing.
"""

import argparse
import csv
import json
import math
import os
import sys


def load_log(path):
    """Columns of log.csv as lists of floats, keyed by header name."""
    with open(path, newline="") as f:
        reader = csv.reader(f)
        try:
            header = next(reader)
        except StopIteration:
            raise ValueError(f"{path}: empty file, expected a header row")
        columns = {name: [] for name in header}
        for line_number, row in enumerate(reader, start=2):
            if len(row) != len(header):
                raise ValueError(f"{path}:{line_number}: expected {len(header)} values, got {len(row)}")
            for name, value in zip(header, row):
                columns[name].append(float(value))
    return columns


def require(columns, names, path):
    missing = [n for n in names if n not in columns]
    if missing:
        raise ValueError(f"{path}: missing column(s) {', '.join(missing)}")


def push_lines(ax, summary):
    """Pushes as vertical red lines (the paper's convention)."""
    for i, push in enumerate(summary.get("pushes", [])):
        t = push.get("applied_t") or push["t"]
        ax.axvline(t, color="red", linewidth=1.2, label="push" if i == 0 else None)


def target_lines(ax, summary):
    for i, target in enumerate(summary.get("targets", [])[1:]):
        ax.axvline(target["t"], color="0.6", linestyle=":", linewidth=1.0,
                   label="target moves" if i == 0 else None)


def sole_rectangle(plt, centre, yaw, half, **style):
    c, s = math.cos(yaw), math.sin(yaw)
    corners = []
    for sx, sy in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
        x, y = sx * half[0], sy * half[1]
        corners.append((centre[0] + c * x - s * y, centre[1] + s * x + c * y))
    return plt.Polygon(corners, closed=True, fill=False, **style)


def plot_top_view(plt, log, summary, hand, out):
    fig, ax = plt.subplots(figsize=(8, 6))
    half = summary.get("sole_half_size") or [0.1086, 0.069]
    # Initial feet from the first log row, then every touchdown.
    feet = [("left", (log["left_sole_x"][0], log["left_sole_y"][0]), 0.0),
            ("right", (log["right_sole_x"][0], log["right_sole_y"][0]), 0.0)]
    feet += [(f["foot"], f["position"][:2], f.get("yaw", 0.0)) for f in summary.get("footsteps", [])]
    for i, (foot, centre, yaw) in enumerate(feet):
        colour = "tab:blue" if foot == "left" else "tab:orange"
        ax.add_patch(sole_rectangle(plt, centre, yaw, half, edgecolor=colour, linewidth=1.0))
        # The toe: which way the sole faces.
        ax.plot([centre[0], centre[0] + half[0] * math.cos(yaw)],
                [centre[1], centre[1] + half[0] * math.sin(yaw)], color=colour,
                linewidth=0.8)
    # The heading (the floating base's yaw, from its quaternion w, x, y, z) along the CoM path,
    # once a second.
    if all(f"q_{i}" in log for i in (3, 4, 5, 6)):
        t = log["t"]
        next_t, first = 0.0, True
        for k in range(len(t)):
            if t[k] + 1e-9 < next_t:
                continue
            next_t += 1.0
            w, x, y, z = (log[f"q_{i}"][k] for i in (3, 4, 5, 6))
            yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
            ax.annotate("", xy=(log["com_x"][k] + 0.15 * math.cos(yaw),
                                log["com_y"][k] + 0.15 * math.sin(yaw)),
                        xytext=(log["com_x"][k], log["com_y"][k]),
                        arrowprops=dict(arrowstyle="->", color="dimgray", linewidth=0.8))
            if first:
                ax.plot([], [], color="dimgray", linewidth=0.8, label="heading (base), every 1 s")
                first = False
    ax.plot([], [], color="tab:blue", label="left footsteps")
    ax.plot([], [], color="tab:orange", label="right footsteps")
    ax.plot(log["com_x"], log["com_y"], color="black", linewidth=1.2, label="CoM")
    if hand:
        ax.plot(log[hand + "_x"], log[hand + "_y"], color="tab:green", linewidth=1.2,
                label=hand.replace("_", " "))
    for i, target in enumerate(summary.get("targets", [])):
        x, y = target["position"][:2]
        reached = target.get("reached_time") is not None
        ax.plot(x, y, marker="*" if reached else "x", markersize=11, color="tab:red",
                label="target (* reached)" if i == 0 else None)
        ax.annotate(f"{target['t']:g} s", (x, y), textcoords="offset points", xytext=(6, 4),
                    fontsize=8)
    t = log["t"]
    for i, push in enumerate(summary.get("pushes", [])):
        k = min(range(len(t)), key=lambda j: abs(t[j] - push["t"]))
        impulse = push["impulse"]
        scale = 0.01  # m per N*s
        ax.annotate("", xy=(log["com_x"][k], log["com_y"][k]),
                    xytext=(log["com_x"][k] - scale * impulse[0], log["com_y"][k] - scale * impulse[1]),
                    arrowprops=dict(arrowstyle="->", color="red", linewidth=1.5))
        if i == 0:
            ax.plot([], [], color="red", label="push (1 cm per N*s)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(f"{summary.get('scenario', '')}: top view ({summary.get('simulation', '')})")
    ax.grid(True, linewidth=0.3)
    ax.legend(fontsize=8, loc="best")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)


def plot_xy_time(plt, log, summary, hand, out):
    fig, axes = plt.subplots(2, 1, figsize=(10, 7), sharex=True)
    t = log["t"]
    for ax, axis in zip(axes, ("x", "y")):
        if "target_" + axis in log:
            ax.step(t, log["target_" + axis], where="post", color="tab:red", label="target")
        if hand:
            ax.plot(t, log[f"{hand}_{axis}"], color="tab:green", label="hand")
        ax.plot(t, log["support_" + axis], color="tab:blue", label="support foot")
        ax.plot(t, log["com_" + axis], color="black", linewidth=0.8, label="CoM")
        ax.set_ylabel(f"{axis} (m)")
        velocity = ax.twinx()
        velocity.plot(t, log["com_v" + axis], color="tab:purple", linewidth=0.8, alpha=0.7)
        velocity.set_ylabel(f"CoM velocity {axis} (m/s)", color="tab:purple")
        push_lines(ax, summary)
        target_lines(ax, summary)
        ax.grid(True, linewidth=0.3)
        lines, labels = ax.get_legend_handles_labels()
        ax.legend(lines + [plt.Line2D([], [], color="tab:purple")], labels + ["CoM velocity"],
                  fontsize=8, loc="upper left")
    axes[0].set_title(f"{summary.get('scenario', '')}: positions over time")
    axes[1].set_xlabel("t (s)")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)


def plot_solver(plt, log, summary, out):
    fig, axes = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    t = log["t"]
    solver = summary.get("solver", {})
    axes[0].plot(t, log["solve_ms"], color="tab:blue", linewidth=0.7, label="solve")
    if "tick_ms" in log:
        axes[0].plot(t, log["tick_ms"], color="0.5", linewidth=0.5, alpha=0.7, label="whole tick")
    axes[0].set_ylabel("time (ms)")
    axes[0].set_title(f"{summary.get('scenario', '')}: solve time per tick "
                      f"(mean {solver.get('mean_ms', float('nan')):.3f} ms, "
                      f"max {solver.get('max_ms', float('nan')):.2f} ms)")
    axes[1].step(t, log["iterations"], where="post", color="tab:orange", linewidth=0.7)
    axes[1].set_ylabel("iterations")
    axes[1].set_xlabel("t (s)")
    for ax in axes:
        push_lines(ax, summary)
        ax.grid(True, linewidth=0.3)
    axes[0].legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run_dir", help="output folder of `poise run`")
    args = parser.parse_args(argv)

    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as e:
        # python3-matplotlib installs for Debian's interpreter; a python3 earlier on PATH (pyenv,
        # a venv) may not see it, so try Debian's before giving up.
        debian_python = "/usr/bin/python3"
        if os.path.realpath(sys.executable) != os.path.realpath(debian_python) and \
                os.access(debian_python, os.X_OK) and not os.environ.get("POISE_PLOT_REEXEC"):
            os.environ["POISE_PLOT_REEXEC"] = "1"
            os.execv(debian_python, [debian_python, os.path.abspath(__file__)] + argv)
        print(f"plot_run: matplotlib is missing ({e}); install python3-matplotlib", file=sys.stderr)
        return 3

    log_path = os.path.join(args.run_dir, "log.csv")
    summary_path = os.path.join(args.run_dir, "summary.json")
    try:
        with open(summary_path) as f:
            summary = json.load(f)
        log = load_log(log_path)
        require(log, ["t", "com_x", "com_y", "com_vx", "com_vy", "support_x", "support_y",
                      "left_sole_x", "left_sole_y", "right_sole_x", "right_sole_y", "solve_ms",
                      "iterations"], log_path)
        if not log["t"]:
            raise ValueError(f"{log_path}: no rows")
        hand = summary.get("hand_site")
        if hand:
            require(log, [hand + "_x", hand + "_y"], log_path)
    except (OSError, ValueError, json.JSONDecodeError) as e:
        print(f"plot_run: {e}", file=sys.stderr)
        return 1

    outputs = [os.path.join(args.run_dir, name)
               for name in ("top_view.png", "x_y_time.png", "solver.png")]
    plot_top_view(plt, log, summary, hand, outputs[0])
    plot_xy_time(plt, log, summary, hand, outputs[1])
    plot_solver(plt, log, summary, outputs[2])
    for path in outputs:
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
