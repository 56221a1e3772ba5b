#!/usr/bin/env python3
"""Heat maps of one `poise pushmap` folder.

    python3 tools/plot_pushmap.py MAP_DIR [--figure FILE]

Reads MAP_DIR/map.json (docs/experiment.md, "Push maps") and writes into MAP_DIR:
  pushmap_<magnitude>.png  per magnitude: push direction (rows) x push instant (columns), the
                           colour is the fall time after the push, survivors green with "ok",
                           those that took N recovery steps (N >= map.json's
                           multi_step_recovery) light green with "okN"
  pushmap.png              all magnitudes side by side (the README figure)
--figure FILE also copies the combined figure to FILE.
Exit codes: 0 done, 1 bad input, 3 matplotlib/numpy missing.
"""

import argparse
import json
import os
import shutil
import sys


def load_map(path):
    with open(path) as f:
        data = json.load(f)
    for key in ("grid", "cells", "totals"):
        if key not in data:
            raise ValueError(f"{path}: missing key '{key}'")
    grid = data["grid"]
    for key in ("magnitudes", "directions", "instants", "observe"):
        if key not in grid:
            raise ValueError(f"{path}: grid: missing key '{key}'")
    return data


def cell_grid(data, magnitude):
    """Rows: directions, columns: instants. Values: (kind, number): ("fell", fall time after the
    push), ("ok", None), ("okN", N recovery steps >= 2), ("x", None) not finished."""
    grid = data["grid"]
    directions = [360.0 * d / grid["directions"] for d in range(grid["directions"])]
    instants = grid["instants"]
    values = [[("x", None) for _ in instants] for _ in directions]
    for cell in data["cells"]:
        if abs(cell["magnitude"] - magnitude) > 1e-9:
            continue
        row = min(range(len(directions)), key=lambda i: abs(directions[i] - cell["direction_deg"]))
        col = min(range(len(instants)), key=lambda i: abs(instants[i] - cell["instant"]))
        if not cell["finished"]:
            values[row][col] = ("x", None)
        elif cell["survived"]:
            if cell.get("multi_step"):
                values[row][col] = ("okN", cell["recovery_steps"])
            else:
                values[row][col] = ("ok", None)
        else:
            values[row][col] = ("fell", cell.get("fall_after") or 0.0)
    return directions, instants, values


def draw(ax, plt, data, magnitude, show_colorbar):
    import numpy as np
    directions, instants, values = cell_grid(data, magnitude)
    observe = data["grid"]["observe"]
    image = np.full((len(directions), len(instants)), np.nan)
    for r, row in enumerate(values):
        for c, (kind, fall) in enumerate(row):
            if kind == "fell":
                image[r, c] = max(0.0, fall)
    cmap = plt.get_cmap("inferno").copy()
    cmap.set_bad(color="#7cc47c")  # survivors (and unfinished runs, marked "?")
    mesh = ax.imshow(np.ma.masked_invalid(image), cmap=cmap, vmin=0.0, vmax=observe,
                     aspect="auto", origin="lower")
    for r, row in enumerate(values):
        for c, (kind, value) in enumerate(row):
            if kind == "okN":
                ax.add_patch(plt.Rectangle((c - 0.5, r - 0.5), 1.0, 1.0, color="#c8ecc8",
                                           linewidth=0))
                text = f"ok{value}"
            else:
                text = "ok" if kind == "ok" else "?" if kind == "x" else f"{value:.1f}"
            colour = "black" if kind != "fell" or value > 0.6 * observe else "white"
            ax.text(c, r, text, ha="center", va="center", fontsize=7, color=colour)
    ax.set_xticks(range(len(instants)))
    ax.set_xticklabels([f"{t:.2f}" for t in instants], rotation=45, fontsize=7)
    ax.set_yticks(range(len(directions)))
    ax.set_yticklabels([f"{d:g}°" for d in directions], fontsize=7)
    ax.set_xlabel("push instant (s)", fontsize=8)
    ax.set_ylabel("push direction (0° = +x, CCW)", fontsize=8)
    total = next((t for t in data["totals"] if abs(t["magnitude"] - magnitude) < 1e-9), None)
    survived = f"{total['survived']}/{total['jobs']}" if total else "?"
    multi = f", {total['multi_step']} in ≥ {data['multi_step_recovery']} steps" \
        if total and "multi_step" in total and "multi_step_recovery" in data else ""
    ax.set_title(f"{magnitude:g} N·s: {survived} survive{multi}", fontsize=9)
    if show_colorbar:
        bar = plt.colorbar(mesh, ax=ax)
        bar.set_label(f"fall time after the push (s); green: no fall within {observe:g} s "
                      f"(okN: after N recovery steps)", fontsize=7)
        bar.ax.tick_params(labelsize=7)
    return mesh


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("map_dir", help="output folder of `poise pushmap`")
    parser.add_argument("--figure", help="also copy the combined figure here")
    args = parser.parse_args(argv)

    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        import numpy  # noqa: F401
    except ImportError as e:
        debian_python = "/usr/bin/python3"
        if os.path.realpath(sys.executable) != os.path.realpath(debian_python) and \
                os.access(debian_python, os.X_OK) and not os.environ.get("POISE_PLOT_REEXEC"):
            os.environ["POISE_PLOT_REEXEC"] = "1"
            os.execv(debian_python, [debian_python, os.path.abspath(__file__)] + argv)
        print(f"plot_pushmap: matplotlib is missing ({e}); install python3-matplotlib",
              file=sys.stderr)
        return 3

    map_path = os.path.join(args.map_dir, "map.json")
    try:
        data = load_map(map_path)
    except (OSError, ValueError, json.JSONDecodeError) as e:
        print(f"plot_pushmap: {e}", file=sys.stderr)
        return 1

    title = f"{data.get('scenario', '')} ({data.get('simulation') or 'scenario simulation'}), " \
            f"pushes on the {data['grid'].get('site', 'torso')}"
    magnitudes = data["grid"]["magnitudes"]
    for m in magnitudes:
        fig, ax = plt.subplots(figsize=(6.4, 4.8))
        draw(ax, plt, data, m, show_colorbar=True)
        fig.suptitle(title, fontsize=9)
        fig.tight_layout()
        fig.savefig(os.path.join(args.map_dir, f"pushmap_{m:g}.png"), dpi=110)
        plt.close(fig)

    fig, axes = plt.subplots(1, len(magnitudes), figsize=(3.3 * len(magnitudes) + 1.0, 3.8),
                             squeeze=False)
    mesh = None
    for ax, m in zip(axes[0], magnitudes):
        mesh = draw(ax, plt, data, m, show_colorbar=False)
    for ax in axes[0][1:]:
        ax.set_ylabel("")
    bar = fig.colorbar(mesh, ax=list(axes[0]), fraction=0.02, pad=0.01)
    bar.set_label(f"fall time after push (s); green: no fall in {data['grid']['observe']:g} s "
                  f"(okN: after N recovery steps)", fontsize=7)
    bar.ax.tick_params(labelsize=7)
    fig.suptitle(title, fontsize=10)
    combined = os.path.join(args.map_dir, "pushmap.png")
    fig.savefig(combined, dpi=110, bbox_inches="tight")
    plt.close(fig)
    if args.figure:
        shutil.copyfile(combined, args.figure)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
