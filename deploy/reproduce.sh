#!/usr/bin/env bash
# Reproduces the paper's results with col-train (deploy/reproduce.py has the details):
#   deploy/reproduce.sh table1|ablations|buffers|sparse|quadrotor|all [--seeds 0-2]
#       [--env-steps N] [--jobs J] [--out DIR]
# Records the demonstrations, runs the grid of methods x seeds (resumable: the same
# command again skips finished runs and continues interrupted ones), then writes
# OUT/results.md and OUT/figures/. Needs a Release build (deploy/quickstart.sh builds one).
set -euo pipefail
exec /usr/bin/python3 "$(dirname "$0")/reproduce.py" "$@"
