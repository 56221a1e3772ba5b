"""Poise: whole-body humanoid controller with long-term balance constraints (docs/python.md).

    import poise
    from poise import hls                      # the hierarchical least-squares solver
    scenario = poise.Scenario.load(poise.data_dir() / "scenarios" / "reach.yaml")
    run = poise.run(scenario, simulation="physics")
    run.summary["steps"], run.log["hand"]      # summary.json as a dict, per-tick numpy columns

Errors raised by the C++ libraries arrive with their own messages: std::invalid_argument as
ValueError, std::runtime_error as RuntimeError.
"""

import csv
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import _poise
from ._poise import (ClosedLoop, Controller, ControllerConfig, Model, Scenario, Simulator,
                     data_dir, default_model_path, hls)

# `import poise.hls` and `from poise.hls import Problem` work like for a file module.
sys.modules[__name__ + ".hls"] = hls

__all__ = ["ClosedLoop", "Controller", "ControllerConfig", "Model", "Run", "Scenario",
           "Simulator", "data_dir", "default_model_path", "hls", "read_log", "run"]


@dataclass
class Run:
    """One closed-loop run: `summary` is summary.json's content; `log` maps each per-tick field
    (t, com, com_velocity, hand, waypoint, left_held, ..., solve_ms, iterations, controller_ok)
    to a numpy array with one row per control tick ((ticks, 3) for positions and velocities).
    `summary_path` and `log_path` are set when out_dir was given."""

    summary: dict
    log: dict
    summary_path: Path | None = None
    log_path: Path | None = None


def run(scenario, simulation=None, out_dir=None, record_problems_dir=None, progress=False):
    """Runs `scenario` (a Scenario or a path to a YAML file) in closed loop, as `poise run`.

    simulation: "physics" | "ideal" | None (the scenario's own). out_dir: folder for
    summary.json and log.csv (nothing written when None). record_problems_dir: one hls problem
    file per tick. The GIL is released while the run lasts.
    """
    if not isinstance(scenario, Scenario):
        scenario = Scenario.load(str(scenario))
    summary, log, summary_path, log_path = _poise._run(
        scenario, simulation, out_dir, record_problems_dir, progress)
    return Run(summary, log, summary_path, log_path)


def _finish(loop):
    """Ends the run: flushes log.csv, writes summary.json (with out_dir) and returns the Run."""
    return Run(*loop._finish())


ClosedLoop.finish = _finish


def read_log(path):
    """A run's log.csv (all its columns: q_i, v_i, sites, sole forces, ... docs/experiment.md)
    as a dict of 1-D numpy arrays keyed by the header's names."""
    with open(path, newline="") as f:
        header = next(csv.reader(f))
    values = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    if values.shape[1] != len(header):
        raise ValueError(f"{path}: expected {len(header)} columns, got {values.shape[1]}")
    return {name: values[:, i] for i, name in enumerate(header)}
