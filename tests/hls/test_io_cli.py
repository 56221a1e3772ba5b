#!/usr/bin/env python3
"""CTest check of `poise solve`: output lines, an independent violation check, warm starts,
conversion and bad files. Usage: test_io_cli.py POISE EXAMPLES_DIR"""
import json
import math
import pathlib
import subprocess
import sys
import tempfile

POISE, EXAMPLES = sys.argv[1], pathlib.Path(sys.argv[2])
failures = []


def check(condition, message):
    if not condition:
        failures.append(message)
        print("FAIL:", message)


def run(*args):
    return subprocess.run([POISE, "solve", *map(str, args)], capture_output=True, text=True)


def lines_of(result):
    return [json.loads(line) for line in result.stdout.splitlines() if line.strip()]


def violations(problem, x):
    """||v_k|| recomputed from the JSON file, independently of the C++ code."""
    n = problem["variables"]
    out = []
    for level in problem["levels"]:
        squared = 0.0
        rows = [(row, lo, up) for row, lo, up in
                zip(level.get("A", []), level.get("lower", []), level.get("upper", []))]
        for j, lo, up in zip(*(level.get("bounds", {}).get(key, []) for key in
                               ("index", "lower", "upper"))):
            rows.append(([1.0 if c == j else 0.0 for c in range(n)], lo, up))
        for row, lo, up in rows:
            value = sum(a * xi for a, xi in zip(row, x))
            lo = -math.inf if lo is None else lo
            up = math.inf if up is None else up
            squared += max(lo - value, 0.0, value - up) ** 2
        out.append(math.sqrt(squared))
    return out


with tempfile.TemporaryDirectory() as tmp:
    tmp = pathlib.Path(tmp)
    files = sorted(EXAMPLES.glob("*.json")) + sorted(EXAMPLES.glob("*.dat"))
    check(len(files) >= 3, f"expected at least 3 examples, found {files}")
    # .dat examples are checked through their JSON conversion.
    as_json = {}
    for f in files:
        if f.suffix == ".dat":
            converted = tmp / (f.stem + ".json")
            r = run(f, "--write", converted)
            check(r.returncode == 0, f"convert {f}: {r.stderr}")
            as_json[f] = converted
        else:
            as_json[f] = f

    result = run(*files)
    check(result.returncode == 0, f"solve examples exit {result.returncode}: {result.stderr}")
    reports = lines_of(result)
    check(len(reports) == len(files), f"{len(reports)} lines for {len(files)} files")
    for f, report in zip(files, reports):
        problem = json.loads(as_json[f].read_text())
        for key in ("file", "status", "x", "level_violation", "iterations", "certificate",
                    "solve_us", "start"):
            check(key in report, f"{f.name}: no '{key}' in {report}")
        check(report["status"] == "optimal", f"{f.name}: status {report['status']}")
        # The certificate's worst relative KKT residual (docs/hls.md): met for an optimum.
        check(0.0 <= report["certificate"] <= 1e-7, f"{f.name}: certificate {report['certificate']}")
        check(len(report["x"]) == problem["variables"], f"{f.name}: x size")
        expected = violations(problem, report["x"])
        got = report["level_violation"]
        check(len(got) == len(expected) and
              all(abs(a - b) <= 1e-7 * (1 + abs(b)) for a, b in zip(got, expected)),
              f"{f.name}: level_violation {got}, recomputed {expected}")
        if "solution" in problem:
            check(report.get("reference", {}).get("max_abs_diff", 1.0) < 1e-7,
                  f"{f.name}: x {report['x']} differs from the file's solution "
                  f"{problem['solution']}")
    # hierarchy.json is the demo: its middle level is infeasible.
    demo = next(r for f, r in zip(files, reports) if f.name == "hierarchy.json")
    check(demo["level_violation"][0] < 1e-9 and abs(demo["level_violation"][1] - 0.5) < 1e-7,
          f"hierarchy.json violations {demo['level_violation']}")

    # Warm start from the previous file when the shapes agree; cold with a note otherwise.
    demo_file, dat_file = EXAMPLES / "hierarchy.json", EXAMPLES / "limits.dat"
    reports = lines_of(run(demo_file, demo_file, dat_file))
    check([r["start"] for r in reports][:2] == ["cold", "previous"], f"starts {reports}")
    check(reports[1]["x"] == reports[0]["x"] or
          max(abs(a - b) for a, b in zip(reports[0]["x"], reports[1]["x"])) < 1e-9,
          "warm-started x differs")
    check("start_note" in reports[2] and reports[2]["start"] in ("cold", "file_guess"),
          f"shape change not reported: {reports[2]}")
    reports = lines_of(run(demo_file, demo_file, dat_file, "--cold"))
    check(all(r["start"] == "cold" for r in reports), f"--cold starts {reports}")
    reports = lines_of(run(demo_file, "--max-iterations", "1"))
    check(reports and reports[0]["iterations"] <= 1, f"--max-iterations: {reports}")

    # --repeat K solves each file K times from the same start; --stats adds a summary line.
    reports = lines_of(run(demo_file, demo_file, dat_file, "--repeat", "3", "--stats"))
    check(len(reports) == 4 and "stats" in reports[-1], f"--stats lines: {reports}")
    if len(reports) == 4 and "stats" in reports[-1]:
        stats, per_file = reports[-1]["stats"], reports[:3]
        check(all(r.get("repeat") == 3 for r in per_file), f"--repeat not reported: {per_file}")
        check(stats["count"] == 3 and stats["optimal"] == 3, f"stats counts {stats}")
        times = sorted(r["solve_us"] for r in per_file)
        check(abs(stats["max_us"] - times[-1]) <= 0.1 and abs(stats["median_us"] - times[1]) <= 0.1,
              f"stats {stats} vs per-file times {times}")
        check(stats["iterations_max"] == max(r["iterations"] for r in per_file), f"{stats}")
    check(run(demo_file, "--repeat", "0").returncode != 0, "--repeat 0 accepted")

    # Conversion JSON -> LexLS -> JSON solves to the same x.
    for f in files:
        if f.suffix != ".json":
            continue
        dat, back = tmp / (f.stem + "_c.dat"), tmp / (f.stem + "_c.json")
        check(run(f, "--write", dat).returncode == 0, f"write {dat}")
        check(run(dat, "--write", back).returncode == 0, f"write {back}")
        a, b, c = lines_of(run(f, dat, back, "--cold"))
        check(max(abs(p - q) for p, q in zip(a["x"], b["x"])) < 1e-9 and
              max(abs(p - q) for p, q in zip(a["x"], c["x"])) < 1e-9,
              f"{f.name}: x changed through conversion: {a['x']} {b['x']} {c['x']}")
    stored = tmp / "with_solution.dat"
    check(run(demo_file, "--write", stored, "--with-solution").returncode == 0, "--with-solution")
    text = stored.read_text()
    check("#Solution" in text and "#HierType\n210" in text, "--with-solution output")

    # Bad files: non-zero exit, message naming file and place, good files still solved.
    bad_json = tmp / "bad.json"
    bad_json.write_text('{"variables": 3, "levels": [{"A": [[1, 2]], "lower": [0], '
                        '"upper": [0]}]}')
    bad_dat = tmp / "bad.dat"
    bad_dat.write_text("#HierType\n200\n#nVar\n2\n#nObj\n1\n#nCtr\n1\n#ObjType\n200\n"
                       "#OBJECTIVE 0\n1 x 0 1\n")
    r = run(bad_json, demo_file)
    check(r.returncode != 0, "bad.json accepted")
    check("bad.json: levels[0].A[0]: expected 3 numbers, got 2" in r.stderr, f"stderr {r.stderr}")
    check(len(lines_of(r)) == 1, "the good file after a bad one was not solved")
    r = run(bad_dat)
    check(r.returncode != 0 and "bad.dat:12: expected a number, got 'x'" in r.stderr,
          f"bad.dat: exit {r.returncode}, stderr {r.stderr}")
    r = run(tmp / "missing.json")
    check(r.returncode != 0 and "missing.json" in r.stderr, "missing file")
    garbage = tmp / "garbage.dat"
    garbage.write_bytes(bytes(range(256)) * 4)
    r = run(garbage)
    check(r.returncode == 1 and "garbage.dat" in r.stderr, f"garbage: {r.returncode} {r.stderr}")

print("OK" if not failures else f"{len(failures)} failures")
sys.exit(1 if failures else 0)
