"""Shared helpers of col's Python tests: where the binaries are (COL_BIN_DIR, set
by ctest), running them, and a private DDS domain per test process."""

import os
import random
import subprocess

import pytest

BIN = os.environ.get("COL_BIN_DIR", os.path.join(os.path.dirname(__file__), "../../build/release/bin"))
SOURCE = os.environ.get("COL_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "../.."))


def run_bin(name, *args, timeout=300):
    """Runs a col binary; returns its stdout; fails the test on a non-zero exit."""
    p = subprocess.run([os.path.join(BIN, name), *map(str, args)], capture_output=True,
                       text=True, timeout=timeout)
    assert p.returncode == 0, f"{name} {' '.join(map(str, args))}: exit {p.returncode}\n{p.stderr}"
    return p.stdout


def random_domain():
    """A DDS domain for this test process (the range tests/dds uses)."""
    return 100 + random.SystemRandom().randrange(133)


@pytest.fixture
def lander_demos(tmp_path):
    path = tmp_path / "lander.pb"
    run_bin("col-env", "record", "--env", "lunar-lander-continuous", "--expert", "heuristic",
            "--episodes", 3, "--seed", 5, "--out", path)
    return path
