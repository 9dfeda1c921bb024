"""A run folder's metrics.csv and episodes.csv as columns of numpy arrays."""

import csv
import os

import numpy as np


def _column(values):
    try:
        return np.array([float(v) if v != "" else np.nan for v in values], dtype=np.float64)
    except ValueError:
        return np.array(values, dtype=object)


def read_csv_columns(path):
    """{column name: numpy array} of a CSV file with a header row. Numeric
    columns are float64 (empty cells NaN), others object arrays of strings."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise ValueError(f"{path}: empty file (no header row)")
    header, body = rows[0], rows[1:]
    for i, r in enumerate(body):
        if len(r) != len(header):
            raise ValueError(f"{path}: row {i + 2} has {len(r)} cells, the header {len(header)}")
    return {name: _column([r[j] for r in body]) for j, name in enumerate(header)}


class Run:
    """A run folder read back: metrics and episodes as columns."""

    def __init__(self, run_dir, metrics, episodes):
        self.run_dir = run_dir
        self.metrics = metrics    # {column: array}, one entry per metrics.csv row
        self.episodes = episodes  # {column: array}, one entry per episode

    def __repr__(self):
        n = len(next(iter(self.metrics.values()), []))
        m = len(next(iter(self.episodes.values()), []))
        return f"Run({self.run_dir!r}: {n} metrics rows, {m} episodes)"


def read_run(run_dir):
    """Reads RUN_DIR/metrics.csv and RUN_DIR/episodes.csv (either may be absent:
    its columns are then empty). FileNotFoundError when the folder has neither."""
    if not os.path.isdir(run_dir):
        raise FileNotFoundError(f"{run_dir}: no such run folder")
    found = {}
    for name in ("metrics", "episodes"):
        path = os.path.join(run_dir, name + ".csv")
        found[name] = read_csv_columns(path) if os.path.exists(path) else {}
    if not found["metrics"] and not found["episodes"]:
        raise FileNotFoundError(f"{run_dir}: neither metrics.csv nor episodes.csv")
    return Run(run_dir, found["metrics"], found["episodes"])
