#!/usr/bin/env bash
# Cuts host HOST of a netns run off the bridge (its cable unplugged: the
# bridge-side port goes down; the host keeps its own address and processes).
# Usage: link-down.sh --run-id ID HOST     (HOST: 2, host2 or colhost2-ID)
set -euo pipefail
source "$(dirname "$0")/lib.sh"
netns_require_root
[[ $# -eq 3 && $1 == --run-id ]] || netns_die "usage: link-down.sh --run-id ID HOST"
netns_load "$2"
host=$(netns_host_index "$3")
ip -n "$NETNS_BRIDGE_NS" link set "h$host" down
netns_log "host $host of run $NETNS_RUN cut off"
