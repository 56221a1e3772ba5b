#!/usr/bin/env python3
"""CTest check of `poise pushmap` on a tiny grid (2 pushes, short runs): the parallel run writes
map.json, the table and the heat maps; --emit-jobs writes commands that, run by a shell,
let --collect rebuild the same map; bad grids and folders are named.
Usage: test_pushmap_cli.py POISE SCENARIOS_DIR"""
import json
import pathlib
import subprocess
import sys
import tempfile

POISE, SCENARIOS = sys.argv[1], pathlib.Path(sys.argv[2])
SCENARIO = SCENARIOS / "pushmap_walk.yaml"
GRID = ["--magnitudes", "15", "--directions", "2", "--instants", "0.4", "--observe", "0.2",
        "--simulation", "ideal"]
failures = []


def check(condition, message):
    if not condition:
        failures.append(message)
        print("FAIL:", message)


def poise(*args):
    return subprocess.run([POISE, "pushmap", *map(str, args)], capture_output=True, text=True)


def has_matplotlib():
    return subprocess.run(["/usr/bin/python3", "-c", "import matplotlib, numpy"],
                          capture_output=True).returncode == 0


with tempfile.TemporaryDirectory() as tmp:
    tmp = pathlib.Path(tmp)
    local = tmp / "local"
    result = poise(SCENARIO, *GRID, "--jobs", "2", "--out", local)
    check(result.returncode == 0, f"pushmap exit {result.returncode}: {result.stderr}")
    check("| 15 N*s |" in result.stdout, f"no totals table in: {result.stdout}")
    check("2/2 runs" in result.stderr, f"no progress in: {result.stderr}")
    data = json.loads((local / "map.json").read_text())
    check(data["simulation"] == "ideal", "map.json simulation")
    check(len(data["cells"]) == 2, f"{len(data['cells'])} cells, expected 2")
    for cell, direction in zip(data["cells"], (0.0, 180.0)):
        check(cell["finished"], f"cell {cell} not finished")
        check(cell["direction_deg"] == direction, f"cell direction {cell['direction_deg']}")
        check(cell["survived"] == (cell["fall_after"] is None), f"cell {cell} inconsistent")
        summary = json.loads((local / cell["dir"] / "summary.json").read_text())
        check(abs(summary["duration"] - 0.6) < 1e-9, f"run duration {summary['duration']}")
        check(not (local / cell["dir"] / "log.csv").exists(), "a summary-only run wrote log.csv")
        pushes = summary["pushes"]
        check(len(pushes) == 1 and abs(pushes[0]["t"] - 0.4) < 1e-9, f"pushes {pushes}")
        impulse = pushes[0]["impulse"]
        expected = [15.0, 0.0, 0.0] if direction == 0.0 else [-15.0, 0.0, 0.0]
        check(all(abs(a - b) < 1e-9 for a, b in zip(impulse, expected)), f"impulse {impulse}")
    total = data["totals"][0]
    check(total["jobs"] == 2 and total["finished"] == 2, f"totals {total}")
    if has_matplotlib():
        for name in ("pushmap.png", "pushmap_15.png"):
            png = local / name
            check(png.exists() and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", f"{name} missing")

    # Emit, run the commands with a shell, collect: the same outcomes.
    emitted = tmp / "emitted"
    commands = tmp / "jobs.txt"
    result = poise(SCENARIO, *GRID, "--out", emitted, "--emit-jobs", commands)
    check(result.returncode == 0, f"--emit-jobs exit {result.returncode}: {result.stderr}")
    lines = commands.read_text().splitlines()
    check(len(lines) == 2, f"{len(lines)} commands, expected 2")
    check(all(line.startswith(str(pathlib.Path(POISE).resolve()) + " run ") and "--push" in line
              for line in lines), f"commands: {lines}")
    check(not (emitted / "map.json").exists(), "--emit-jobs ran something")
    partial = poise("--collect", emitted, "--no-plots")
    check(partial.returncode != 0, "collect of unfinished runs succeeded")
    for line in lines:
        run = subprocess.run(line, shell=True, capture_output=True, text=True)
        check(run.returncode == 0, f"emitted command failed: {line}: {run.stderr}")
    result = poise("--collect", emitted, "--no-plots")
    check(result.returncode == 0, f"--collect exit {result.returncode}: {result.stderr}")
    collected = json.loads((emitted / "map.json").read_text())
    for a, b in zip(data["cells"], collected["cells"]):
        check((a["survived"], a["fall_after"], a["steps"]) == (b["survived"], b["fall_after"], b["steps"]),
              f"collected {b} differs from the local run {a}")

    # Bad input.
    result = poise(SCENARIO, "--magnitudes", "15,-2", "--out", tmp / "bad")
    check(result.returncode != 0 and "magnitudes" in result.stderr, f"bad magnitude: {result.stderr}")
    result = poise("--collect", tmp / "nothing")
    check(result.returncode != 0 and "jobs.json" in result.stderr, f"bad collect: {result.stderr}")
    result = poise()
    check(result.returncode != 0 and "SCENARIO" in result.stderr, f"no scenario: {result.stderr}")

if failures:
    print(f"{len(failures)} failure(s)")
    sys.exit(1)
print("poise pushmap: all checks passed")
