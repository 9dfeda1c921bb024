#!/usr/bin/env bash
# Plugs host HOST of a netns run back into the bridge (undoes link-down.sh).
# Usage: link-up.sh --run-id ID HOST     (HOST: 2, host2 or colhost2-ID)
set -euo pipefail
source "$(dirname "$0")/lib.sh"
netns_require_root
[[ $# -eq 3 && $1 == --run-id ]] || netns_die "usage: link-up.sh --run-id ID HOST"
netns_load "$2"
host=$(netns_host_index "$3")
ip -n "$NETNS_BRIDGE_NS" link set "h$host" up
netns_log "host $host of run $NETNS_RUN back on the bridge"
