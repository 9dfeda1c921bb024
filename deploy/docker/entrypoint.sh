#!/usr/bin/env bash
# Entry point of the col image: col-entrypoint COMMAND [ARGS...].
#   col-replay | col-learner | col-actor | col-launch
#       runs the role with the DDS flags for this container appended (only the
#       domain for col-launch --discovery-server, which renders its own): profile
#       COL_DDS_PROFILE (default: COL_DS_PROFILE, the Discovery Server client;
#       no shared memory, which cannot cross containers without shared IPC),
#       rendered for interface COL_DDS_INTERFACE (default eth0) and the server in
#       ROS_DISCOVERY_SERVER; domain COL_DDS_DOMAIN. A col-actor without
#       --actor-id gets one from the container's address (unique per replica of
#       a scaled service) and a seed derived from it and COL_SEED.
#   health ROLE [FILE SECONDS]
#       exit 0 while PID 1 runs and, if given, FILE changed within SECONDS.
#   fast-discovery-server ARGS
#       runs the Discovery Server with its UDP-only profile for COL_DDS_INTERFACE.
#   anything else (col-env, col-train, bash) runs as is.
set -euo pipefail

die() { echo "col-entrypoint: $*" >&2; exit 2; }
[[ $# -ge 1 ]] || die "usage: col-entrypoint COMMAND [ARGS...]"
cmd=$1
shift

if [[ $cmd == health ]]; then
  kill -0 1 2>/dev/null || exit 1
  if [[ $# -ge 3 ]]; then
    [[ -f $2 ]] || exit 1
    age=$(($(date +%s) - $(stat -c %Y "$2")))
    ((age <= $3)) || exit 1
  fi
  exit 0
fi

share=${COL_SHARE_DIR:-/usr/local/share/col}  # where the Dockerfile installs profiles and scripts
if [[ $cmd == fast-discovery-server ]]; then
  # UDP only on this container's interface (the server's default transports
  # include shared memory): the discovery-server-process profile, rendered.
  iface=${COL_DDS_INTERFACE:-eth0}
  file=/tmp/col-dds-server.xml
  COL_FASTDDS_DIR=$share/fastdds "$share/netns/dds-profile.sh" discovery-server "$iface" \
    "127.0.0.1:${COL_DS_PORT:-11811}" > "$file" || die "could not render the server's profile"
  exec "$cmd" "$@" -x "discovery-server-process@$file"
fi

case "$cmd" in
  col-replay|col-learner|col-actor|col-launch) ;;
  *) exec "$cmd" "$@" ;;
esac
# col-launch --discovery-server runs the server and renders its children's profile
# itself; it only takes the domain.
if [[ $cmd == col-launch && " $* " == *" --discovery-server "* ]]; then
  exec "$cmd" "$@" --dds-domain "${COL_DDS_DOMAIN:-0}"
fi
profile=${COL_DDS_PROFILE:-${COL_DS_PROFILE:-discovery-server}}
iface=${COL_DDS_INTERFACE:-eth0}
file=/tmp/col-dds-$profile.xml
COL_FASTDDS_DIR=$share/fastdds "$share/netns/dds-profile.sh" "$profile" "$iface" > "$file" ||
  die "could not render DDS profile '$profile' for interface $iface"
extra=(--dds-profile "$profile" --dds-profile-file "$file" --dds-domain "${COL_DDS_DOMAIN:-0}")

if [[ $cmd == col-actor && " $* " != *" --actor-id "* ]]; then
  addr=$(ip -4 -o addr show dev "$iface" | awk '{split($4, p, "/"); print p[1]; exit}')
  [[ -n $addr ]] || die "no IPv4 address on $iface to derive --actor-id from"
  IFS=. read -r _ _ o3 o4 <<< "$addr"
  id=$((o3 * 256 + o4))
  extra+=(--actor-id "$id" --seed "$((${COL_SEED:-0} * 100000 + id))")
  echo "col-entrypoint: col-actor id $id (from $addr)" >&2
fi
exec "$cmd" "$@" "${extra[@]}"
