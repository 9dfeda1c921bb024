#!/usr/bin/env bash
# Compiles col's libraries with clang-14 -Wthread-safety -Werror=thread-safety (preset `tsa`):
# every COL_GUARDED_BY member touched without its mutex, or COL_REQUIRES function called
# without it, fails the build. Compile only (no tests, no executables). CI runs it from
# deploy/test.sh; run it alone after changing locking.
# Usage: deploy/tsa-check.sh
# Exits non-zero on any thread-safety warning or build failure.
set -euo pipefail
cd "$(dirname "$0")/.."

# Every library target (executables and tests add no locking of their own).
TARGETS=(col_base col_proto col_core col_files col_dds col_dds_clients col_envsim col_replay
  col_replay_client col_replay_service col_learner col_train_lib col_learner_service col_actors
  col_actor_service col_trainer col_launch_lib col_envsim_render col_env_commands col_pilot_record)

export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$PWD}
export CCACHE_NOHASHDIR=${CCACHE_NOHASHDIR:-1}

start=$(date +%s)
cmake --preset tsa >/dev/null
log=$(mktemp)
trap 'rm -f "$log"' EXIT
status=0
cmake --build --preset tsa -j "$(nproc)" --target "${TARGETS[@]}" 2>&1 | tee "$log" || status=$?
# -Werror=thread-safety makes each finding an error; the grep also catches one that is not.
if grep -q 'Wthread-safety' "$log"; then
  echo "tsa-check: thread-safety analysis failed:" >&2
  grep -E '(warning|error):.*Wthread-safety' "$log" >&2 || true
  exit 1
fi
if [[ $status -ne 0 ]]; then
  echo "tsa-check: build failed" >&2
  exit "$status"
fi
echo "tsa-check: ${#TARGETS[@]} library targets clean in $(( $(date +%s) - start )) s"
