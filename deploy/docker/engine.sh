#!/usr/bin/env bash
# A Docker engine of col's own (Debian's docker.io, root, no systemd), which leaves the host's
# firewall and other Docker daemons alone: `dockerd --iptables=false --ip-masq=false
# --bridge=none` with its own socket, pid file, exec root and data root.
#   --iptables=false --ip-masq=false: no rule is added to the host's iptables (no NAT, the
#       FORWARD policy untouched); containers reach each other on compose's user-defined
#       bridge and nothing outside it, which col's topology needs no more than.
#   --bridge=none: no default docker0 bridge (compose's own networks still work).
# The data root stays at a fixed path on local disk so images (the debootstrapped base image,
# the runtime layers) survive between runs: a second run skips debootstrap.
#
# Usage: deploy/docker/engine.sh start|stop|status
#   start   starts the engine unless it answers; prints `export DOCKER_HOST=...` for eval
#   stop    stops the engine this script started (the PID in the pid file), waits for it
#   COL_DOCKER_ROOT   data root (default /var/lib/col-docker)
#   COL_DOCKER_SOCK   socket (default /run/col-docker.sock)
#   COL_DOCKER_RUN    pid file, exec root and log go under here (default /run/col-docker)
set -euo pipefail

root=${COL_DOCKER_ROOT:-/var/lib/col-docker}
sock=${COL_DOCKER_SOCK:-/run/col-docker.sock}
run=${COL_DOCKER_RUN:-/run/col-docker}
pidfile=$run/dockerd.pid
log=$run/dockerd.log
dockerd=${COL_DOCKERD:-/usr/sbin/dockerd}
client=${DOCKER:-/usr/bin/docker}

die() { echo "engine: $*" >&2; exit 1; }
answers() { DOCKER_HOST=unix://$sock "$client" info >/dev/null 2>&1; }
# The PID in the pid file, if that process is our dockerd (never another one with a reused PID).
our_pid() {
  [[ -f $pidfile ]] || return 1
  local pid
  pid=$(cat "$pidfile")
  [[ $pid =~ ^[0-9]+$ ]] || return 1
  tr '\0' ' ' < "/proc/$pid/cmdline" 2>/dev/null | grep -q -- "--pidfile $pidfile" || return 1
  echo "$pid"
}

case "${1:-}" in
  start)
    [[ $(id -u) -eq 0 ]] || die "needs root (dockerd)"
    [[ -x $dockerd ]] || die "$dockerd missing: apt-get install docker.io (deploy/install-deps.sh)"
    if ! answers; then
      mkdir -p "$root" "$run"
      # setsid: the engine outlives the shell that started it, and a Ctrl-C there does not reach it.
      setsid "$dockerd" --iptables=false --ip-masq=false --ip6tables=false --bridge=none \
        --data-root "$root" --exec-root "$run/exec" --pidfile "$pidfile" \
        -H "unix://$sock" --log-level warn > "$log" 2>&1 < /dev/null &
      for _ in $(seq 1 60); do
        answers && break
        kill -0 $! 2>/dev/null || { tail -20 "$log" >&2; die "dockerd exited (log $log)"; }
        sleep 0.5
      done
      answers || { tail -20 "$log" >&2; die "dockerd did not answer on $sock within 30 s"; }
    fi
    echo "export DOCKER_HOST=unix://$sock"
    ;;
  stop)
    pid=$(our_pid) || { echo "engine: not running (no live pid in $pidfile)" >&2; exit 0; }
    kill -TERM "$pid"
    # dockerd stops its containers and its containerd first; give it 30 s, then SIGKILL.
    for _ in $(seq 1 60); do
      kill -0 "$pid" 2>/dev/null || break
      sleep 0.5
    done
    if kill -0 "$pid" 2>/dev/null; then
      echo "engine: dockerd $pid still running after 30 s; SIGKILL" >&2
      kill -KILL "$pid"
    fi
    rm -f "$pidfile"
    # dockerd leaves its host-network namespace bind-mounted (exec/netns/default) after a
    # `docker build --network host`; unmount what is left under its exec root.
    findmnt -rn -o TARGET | grep "^$run/exec/" | sort -r | while read -r m; do umount "$m"; done
    ;;
  status)
    answers && echo "engine: answers on $sock (data root $root)" || { echo "engine: not answering on $sock"; exit 1; }
    ;;
  *) die "usage: engine.sh start|stop|status" ;;
esac
