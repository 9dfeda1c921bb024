"""Shared helpers of col's Python tests: where the binaries are (COL_BIN_DIR, set
by ctest), running them, and a private DDS domain per test process."""

import fcntl
import os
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


_leases = []  # lock files held open for the test process's lifetime


def random_domain():
    """A DDS domain that no other test process on this machine holds while this one
    lives: the exclusive flock on /tmp/col-test-domains/N.lock that the C++ and shell
    tests take too (tests/dds/domain_lease.h); the kernel drops it when the process ends."""
    directory = "/tmp/col-test-domains"
    os.makedirs(directory, exist_ok=True)
    try:
        os.chmod(directory, 0o1777)
    except OSError:
        pass
    first, last = 10, 232
    n = last - first + 1
    start = (os.getpid() * 7919 + len(_leases) * 31) % n
    for i in range(n):
        domain = first + (start + i) % n
        f = open(os.path.join(directory, f"{domain}.lock"), "a")
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            f.close()
            continue
        _leases.append(f)
        return domain
    raise RuntimeError(f"every DDS domain {first}..{last} is held by another process")


@pytest.fixture
def lander_demos(tmp_path):
    path = tmp_path / "lander.pb"
    run_bin("col-env", "record", "--env", "lunar-lander-continuous", "--expert", "heuristic",
            "--episodes", 3, "--seed", 5, "--out", path)
    return path
