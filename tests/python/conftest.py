"""Shared fixtures: the `poise` command of this build and the source tree (set by CTest)."""

import os
import pathlib
import subprocess

import pytest


@pytest.fixture(scope="session")
def poise_cli():
    """Runs the `poise` command; returns the CompletedProcess (text mode)."""
    executable = os.environ.get("POISE_EXECUTABLE")
    if not executable:
        pytest.skip("POISE_EXECUTABLE not set (run through ctest)")

    def run(*args, check=False):
        return subprocess.run([executable, *map(str, args)], capture_output=True, text=True,
                              check=check)

    return run


@pytest.fixture(scope="session")
def source_dir():
    return pathlib.Path(os.environ.get("POISE_SOURCE_DIR",
                                       pathlib.Path(__file__).resolve().parents[2]))
