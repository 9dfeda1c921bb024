#!/usr/bin/env bash
# col's docker-compose topology, run for real on a Docker engine this test starts
# (deploy/docker/engine.sh: Debian's dockerd with --iptables=false --ip-masq=false
# --bridge=none, its own socket, exec root and pid file; the data root stays at
# COL_DOCKER_ROOT, default /var/lib/col-docker, so the debootstrapped base image is reused).
#   1. the image builds from the portable preset's binaries (--bin-dir, inside the repository,
#      as `docker build --build-arg COL_PREBUILT=...`), on debian:12 made by base-image.sh
#      when the engine has none; the image's ldd check finds every library it links;
#   2. deploy/docker-compose.yml with deploy/topology.env (a short CoL run: fewer pre-training
#      steps, batch 64) comes up: demonstrations recorded, discovery server, replay, learner,
#      two actors and the evaluator;
#   3. training progresses: the learner's metrics.csv has RL (train-phase) rows with updates and env steps,
#      and evaluation rows; every actor replica's training episodes reach the learner's
#      episodes.csv acting with weights (policy_version >= 1);
#   4. scaled to three actors, the third replica's episodes arrive, acting with weights;
#   5. one actor's process killed (SIGKILL, as a crash): the restart policy restarts the
#      container and its episodes arrive again, acting with weights, after the restart;
#   6. stopped, the replay reports inserts from the actors and no rejected chunk;
#   7. down -v: no container, network or volume of the project is left, the image is
#      removed, the engine stopped with no mount left, and the host's iptables and ip6tables
#      rules are exactly as before; no new network interface is left on the host.
# Kept in the data root between runs, as caches: debian:12 (-slim) and col-runtime:cache.
# Fails (never skips) without root, docker.io, docker-compose or debootstrap.
# Cleans up everything it made, also on failure; the compose logs of a failed run are kept
# in $COL_BINARY_DIR/Testing/docker (or /tmp/col-docker-test-logs).
#
# Usage: docker_test.sh --bin-dir DIR   (DIR: the portable preset's bin folder, under the repo)
set -euo pipefail

bin_dir=
while [[ $# -gt 0 ]]; do
  case "$1" in
    --bin-dir) bin_dir=$2; shift 2 ;;
    *) echo "docker_test: unknown argument '$1'" >&2; exit 2 ;;
  esac
done

src=${COL_SOURCE_DIR:-$(cd "$(dirname "$0")/../.." && pwd)}
fail() { echo "docker_test FAIL: $*" >&2; exit 1; }
note() { echo "docker_test $(date +%T) $*" >&2; }

[[ $(id -u) -eq 0 ]] || fail "needs root (dockerd, debootstrap; CI runs as root)"
[[ -x /usr/sbin/dockerd && -x /usr/bin/docker ]] || fail "docker.io missing (deploy/install-deps.sh)"
command -v docker-compose >/dev/null || fail "docker-compose missing (deploy/install-deps.sh)"
[[ -n $bin_dir ]] || fail "--bin-dir is required"
bin_dir=$(realpath "$bin_dir")
for b in col-replay col-learner col-actor col-env col-train col-launch; do
  [[ -x $bin_dir/$b ]] || fail "$bin_dir/$b not built (cmake --preset portable && cmake --build --preset portable)"
done
prebuilt=$(realpath --relative-to="$src" "$bin_dir")
[[ $prebuilt != ../* ]] || fail "--bin-dir must be inside $src (the build context)"

export DOCKER=/usr/bin/docker  # Debian's client; a newer one first on PATH also works
run=$(od -An -N3 -tx1 /dev/urandom | tr -d ' \n')
project=coltest$run
image=col:test-$run
work=$(mktemp -d "/tmp/col-docker-test-$run.XXXX")
export COL_DOCKER_ROOT=${COL_DOCKER_ROOT:-/var/lib/col-docker}
export COL_DOCKER_SOCK=/run/col-docker-test-$run.sock
export COL_DOCKER_RUN=/run/col-docker-test-$run
export DOCKER_HOST=unix://$COL_DOCKER_SOCK
test_deadline=$((SECONDS + 900))

# Two engines must not share a data root: refuse if another dockerd already uses this one.
for cmdline in /proc/[0-9]*/cmdline; do
  args=$(tr '\0' ' ' 2>/dev/null < "$cmdline" || true)
  if [[ $args == *dockerd* && $args == *"--data-root $COL_DOCKER_ROOT "* ]]; then
    fail "a dockerd already uses $COL_DOCKER_ROOT ($(dirname "$cmdline")); stop it or set COL_DOCKER_ROOT"
  fi
done

iptables-save 2>/dev/null | grep -v '^#' > "$work/iptables.before" || true
ip6tables-save 2>/dev/null | grep -v '^#' > "$work/ip6tables.before" || true
ip -o link show | awk -F': ' '{print $2}' | sort > "$work/links.before"

compose=(docker-compose --project-name "$project" --env-file "$src/deploy/topology.env"
         -f "$src/deploy/docker-compose.yml")
engine_started=0
ok=0
cleanup() {
  set +e
  if ((engine_started)); then
    if ((ok == 0)); then
      local keep=${COL_BINARY_DIR:-/tmp}/Testing/docker
      [[ -n ${COL_BINARY_DIR:-} ]] || keep=/tmp/col-docker-test-logs
      mkdir -p "$keep"
      "${compose[@]}" logs --no-color > "$keep/compose-$run.log" 2>&1
      cp "$work"/*.csv "$keep/" 2>/dev/null
      echo "docker_test: compose logs kept in $keep/compose-$run.log" >&2
    fi
    "${compose[@]}" --profile setup down -v --remove-orphans --timeout 10 >/dev/null 2>&1
    "$DOCKER" image rm -f "$image" >/dev/null 2>&1
    "$DOCKER" image prune -f >/dev/null 2>&1
    "$src/deploy/docker/engine.sh" stop
  fi
  rm -rf "$work" "$COL_DOCKER_RUN" "$COL_DOCKER_SOCK"
}
trap cleanup EXIT

note "starting the engine on $COL_DOCKER_SOCK (data root $COL_DOCKER_ROOT)"
engine_started=1
"$src/deploy/docker/engine.sh" start >/dev/null
"$src/deploy/docker/base-image.sh"

note "building $image from $prebuilt"
t0=$SECONDS
# The runtime stage alone first, kept tagged as col-runtime:cache in the engine's data root
# (as debian:12 is): a later run reuses its apt layer instead of downloading it again.
(cd "$src" && timeout 300 "$DOCKER" build --network host --force-rm -q -f deploy/docker/Dockerfile \
   --target runtime -t col-runtime:cache .) > "$work/build.log" 2>&1 ||
  { tail -30 "$work/build.log" >&2; fail "docker build --target runtime"; }
(cd "$src" && timeout 300 "$DOCKER" build --network host --force-rm -q -f deploy/docker/Dockerfile \
   --build-arg COL_PREBUILT="$prebuilt" -t "$image" .) >> "$work/build.log" 2>&1 ||
  { tail -30 "$work/build.log" >&2; fail "docker build"; }
size=$("$DOCKER" image inspect -f '{{.Size}}' "$image")
note "image built in $((SECONDS - t0)) s, $((size / 1000000)) MB"

# A short CoL run that never reaches its budget while the test watches (as netns_test).
set -a
# shellcheck source=/dev/null
source "$src/deploy/topology.env"
set +a
export COL_IMAGE=$image
# A budget the run never reaches while the test watches (unpaced actors, before the compose
# replay blocked inserts, reached 10^7 while a loaded machine was still scaling to three).
export COL_LEARNER_FLAGS="$COL_LEARNER_FLAGS --pretrain-steps 30 --env-steps 1000000000 --min-replay-size 200 --batch-size 64"
export COL_REPLAY_FLAGS="$COL_REPLAY_FLAGS --min-size 200 --samples-per-insert 64"
export COL_EVALUATOR_FLAGS="${COL_EVALUATOR_FLAGS/--eval-every-updates 1000/--eval-every-updates 200}"
export COL_EVALUATOR_FLAGS="${COL_EVALUATOR_FLAGS/--eval-episodes $COL_EVAL_EPISODES/--eval-episodes 2}"
export COL_LEARNER_FLAGS="${COL_LEARNER_FLAGS/--eval-episodes $COL_EVAL_EPISODES/--eval-episodes 2}"
[[ $COL_EVALUATOR_FLAGS == *"--eval-episodes 2"* && $COL_LEARNER_FLAGS == *"--eval-episodes 2"* ]] ||
  fail "topology.env's --eval-episodes flags changed shape; update this test"

note "recording demonstrations"
"${compose[@]}" run --rm demos > "$work/demos.log" 2>&1 || { cat "$work/demos.log" >&2; fail "demos"; }
note "up: discovery, replay, learner, 2 actors, evaluator"
"${compose[@]}" up -d --scale actor=2 > "$work/up.log" 2>&1 || { cat "$work/up.log" >&2; fail "up"; }

# wait_for SECONDS DESCRIPTION COMMAND...: polls COMMAND until it succeeds, never past the
# test's own deadline (ctest's timeout is above it, so the trap always runs).
wait_for() {
  local limit=$1 what=$2
  shift 2
  local deadline=$((SECONDS + limit))
  ((deadline < test_deadline)) || deadline=$test_deadline
  until "$@"; do
    ((SECONDS < deadline)) || fail "after ${limit}s: $what"
    sleep 2
  done
  note "ok: $what"
}
# The learner's files, read through the running container.
fetch() {
  "${compose[@]}" exec -T learner cat /data/run/metrics.csv > "$work/metrics.csv" 2>/dev/null || return 1
  "${compose[@]}" exec -T learner cat /data/run/episodes.csv > "$work/episodes.csv" 2>/dev/null || return 1
}
# column NAME of FILE's header -> its 1-based index
col() { head -1 "$2" | tr ',' '\n' | grep -n -x "$1" | cut -d: -f1; }
# Actor ids of the running actor replicas, as their entry point logged them.
actor_ids() {
  "${compose[@]}" logs --no-color actor 2>/dev/null |
    sed -n 's/.*col-entrypoint: col-actor id \([0-9]*\) .*/\1/p' | sort -un
}
# rows of episodes.csv by actor ID (training, not evaluation) acting with weights, with
# wall_time >= SINCE (unix seconds)
weighted_episodes() {
  local id=$1 since=${2:-0}
  local a e v w
  a=$(col actor_id "$work/episodes.csv") e=$(col evaluation "$work/episodes.csv")
  v=$(col policy_version "$work/episodes.csv") w=$(col wall_time "$work/episodes.csv")
  awk -F, -v id="$id" -v since="$since" -v a="$a" -v e="$e" -v v="$v" -v w="$w" \
    'NR > 1 && $a == id && $e == 0 && $v >= 1 && $w + 0 >= since {n++} END {print n + 0}' \
    "$work/episodes.csv"
}
every_actor_has_weights() {
  local want=$1 since=${2:-0} ids id
  fetch || return 1
  ids=$(actor_ids)
  [[ $(wc -w <<< "$ids") -ge $want ]] || return 1
  for id in $ids; do
    (($(weighted_episodes "$id" "$since") >= 1)) || return 1
  done
}
rl_and_eval_rows() {
  fetch || return 1
  local p u s e
  p=$(col phase "$work/metrics.csv") u=$(col updates "$work/metrics.csv")
  s=$(col env_steps "$work/metrics.csv") e=$(col eval_return_mean "$work/metrics.csv")
  [[ -n $p && -n $e ]] || return 1
  awk -F, -v p="$p" -v u="$u" -v s="$s" -v e="$e" \
    'NR > 1 && $p == "train" && $u > 0 && $s > 0 {rl++} NR > 1 && $e != "" {ev++}
     END {exit !(rl >= 1 && ev >= 1)}' "$work/metrics.csv"
}

wait_for 240 "every actor's training episodes reach the learner acting with weights (2 actors)" \
  every_actor_has_weights 2
wait_for 240 "metrics.csv has RL (train-phase) rows (updates, env steps) and evaluation rows" rl_and_eval_rows
# The rates of the RL rows so far, as tests/integration/compose_host_bench.sh prints them for the
# same topology and flags without containers (docs/performance.md compares the two).
sleep 20
fetch || fail "metrics.csv not readable"
note "measured in containers (2 actors): $(awk -F, -f "$src/tests/integration/rl_rates.awk" "$work/metrics.csv")"

note "scaling to 3 actors"
"${compose[@]}" up -d --no-recreate --scale actor=3 > "$work/scale.log" 2>&1 ||
  { cat "$work/scale.log" >&2; fail "scale to 3"; }
wait_for 180 "3 actor replicas, each one's episodes acting with weights" every_actor_has_weights 3

victim=$("${compose[@]}" ps -q actor | awk 'NR == 1')
[[ -n $victim ]] || fail "no actor container to kill"
victim_id=$("$DOCKER" logs "$victim" 2>&1 | sed -n 's/.*col-actor id \([0-9]*\) .*/\1/p' | awk 'NR == 1')
[[ -n $victim_id ]] || fail "actor container $victim logged no actor id"
pid=$("$DOCKER" inspect -f '{{.State.Pid}}' "$victim")
[[ $pid =~ ^[1-9][0-9]*$ ]] || fail "actor container $victim has no process"
restarts_before=$("$DOCKER" inspect -f '{{.RestartCount}}' "$victim")
killed_at=$(date +%s)
note "killing actor $victim_id (container ${victim:0:12}, pid $pid) with SIGKILL"
kill -KILL "$pid"
restarted() {
  local state
  state=$("$DOCKER" inspect -f '{{.RestartCount}} {{.State.Running}} {{.State.Pid}}' "$victim") || return 1
  read -r count running newpid <<< "$state"
  ((count > restarts_before)) && [[ $running == true && $newpid != "$pid" ]]
}
wait_for 60 "the killed actor's container restarted by its restart policy" restarted
victim_back() { fetch && (($(weighted_episodes "$victim_id" "$killed_at") >= 1)); }
wait_for 180 "the restarted actor $victim_id's episodes arrive again, acting with weights" victim_back

note "stopping the topology"
"${compose[@]}" stop --timeout 20 > "$work/stop.log" 2>&1 || { cat "$work/stop.log" >&2; fail "stop"; }
line=$("${compose[@]}" logs --no-color replay 2>/dev/null | grep "col-replay stopped:" | tail -1)
[[ -n $line ]] || fail "col-replay did not log its stop (clean SIGTERM exit)"
inserts=$(sed -n 's/.*stopped: \([0-9]*\) inserts.*/\1/p' <<< "$line")
rejected=$(sed -n 's/.*, \([0-9]*\) rejected chunks.*/\1/p' <<< "$line")
((${inserts:-0} > 0)) || fail "the replay got no transitions: $line"
[[ ${rejected:-x} == 0 ]] || fail "the replay rejected chunks: $line"
note "ok: replay: $line"

"${compose[@]}" --profile setup down -v --remove-orphans --timeout 10 > "$work/down.log" 2>&1 ||
  { cat "$work/down.log" >&2; fail "down"; }
left=$("$DOCKER" ps -a -q --filter "label=com.docker.compose.project=$project")
[[ -z $left ]] || fail "containers left after down: $left"
left=$("$DOCKER" network ls -q --filter "label=com.docker.compose.project=$project")
[[ -z $left ]] || fail "networks left after down: $left"
left=$("$DOCKER" volume ls -q --filter "label=com.docker.compose.project=$project")
[[ -z $left ]] || fail "volumes left after down: $left"
"$DOCKER" image rm "$image" >/dev/null || fail "could not remove $image"
# Untagged layers of earlier runtime stages; debian:12 and col-runtime:cache stay as caches.
"$DOCKER" image prune -f >/dev/null
"$src/deploy/docker/engine.sh" stop
engine_started=0
[[ ! -e $COL_DOCKER_RUN/dockerd.pid ]] || fail "the engine's pid file is left"
left=$(findmnt -rn -o TARGET | grep -e "^$COL_DOCKER_RUN" -e "^$COL_DOCKER_ROOT" || true)
[[ -z $left ]] || fail "mounts left by the engine: $left"

iptables-save 2>/dev/null | grep -v '^#' > "$work/iptables.after" || true
ip6tables-save 2>/dev/null | grep -v '^#' > "$work/ip6tables.after" || true
diff "$work/iptables.before" "$work/iptables.after" >&2 || fail "the host's iptables rules changed"
diff "$work/ip6tables.before" "$work/ip6tables.after" >&2 || fail "the host's ip6tables rules changed"
ip -o link show | awk -F': ' '{print $2}' | sort > "$work/links.after"
new=$(comm -13 "$work/links.before" "$work/links.after")
[[ -z $new ]] || fail "network interfaces left on the host: $new"
ok=1
note "PASS"
